"""The nanopositioning stage of seed eq. (5.2): one class for the plant and the adaptive loop.

dy1/dt = y2, dy2/dt = a2 y2 + a1 y1 + w with the forcing w = (b/eta) u - b P_R + P_B[u]
(:meth:`NanopositioningStage.forcing`). The Chapter 5 adaptive loop also integrates the
prediction filter H = 1/(s + lambda) of (5.24) with the stage: its state K obeys
K' = -lambda K + a1 y1 + (a2 + lambda) y2 + f0, and :meth:`NanopositioningStage.discretize`
with ``filter_pole=lambda`` returns that augmented system's step (state (y1, y2, K), forcings
(F, f0) with F the stage force and f0 = F - P_B its known part).
:meth:`NanopositioningStage.loop_system` builds the same augmentation for any n-state
:class:`~hemkit.plants.linear.LinearActuator` driven by the stage force (a distributed
plant's reduced form), the stage staying the controller's design model.

Before issue 21 there were two classes (``actuators.NanopositioningStage`` and
``controllers.adaptive.AdaptiveStage``) with bit-identical ZOH matrices; ``AdaptiveStage`` is
now a constructor of this class under its old keyword names.
"""

from __future__ import annotations

import numpy as np

from .._validate import check_choice, check_finite, check_positive
from ..exceptions import ParameterError
from .linear import DISCRETIZATIONS, LinearActuator, zoh

__all__ = ["AdaptiveStage", "NanopositioningStage", "STAGE_DISCRETIZATIONS", "stage_zoh_matrices"]

#: The stage's discretisations: the actuator ones plus the explicit Euler step the adaptive
#: loop offers as a baseline (``simulate_adaptive(integrator='euler')``).
STAGE_DISCRETIZATIONS = {**DISCRETIZATIONS, "explicit_euler": "x_{k+1} = (I + hF) x_k + h G w_k"}


class NanopositioningStage(LinearActuator):
    """Second-order stage of seed eq. (5.2), state (y1, y2) = (displacement, velocity).

    Parameters
    ----------
    a1 : float
        Stiffness term [1/s^2] (negative for a stable spring).
    a2 : float
        Damping term [1/s] (negative).
    b : float, default 1
        Input gain (seed b) [m/s^2 per unit polarization], > 0.
    eta : float, default 1.031e7
        eta of (5.2) [V m/C], > 0: the field enters as (b/eta) u.
    remanence_polarization : float, default 1
        P_R of (5.2) [C/m^2].

    Examples
    --------
    >>> st = NanopositioningStage(a1=-5.4, a2=-1.2, b=1.0, eta=1.031e7, remanence_polarization=1.0)
    >>> float(st.forcing(1.031e7, 0.5))  # (b/eta) u - b P_R + P_B
    0.5
    >>> ad, bd = st.discretize(0.05, "zoh", filter_pole=0.1)
    >>> ad.shape, bd.shape
    ((3, 3), (3, 2))
    """

    def __init__(self, a1: float, a2: float, b: float = 1.0, eta: float = 1.031e7,
                 remanence_polarization: float = 1.0, *, _names=("a1", "a2", "b", "eta")):  # fmt: skip
        vals = {"a1": check_finite(_names[0], a1), "a2": check_finite(_names[1], a2),
                "b": check_positive(_names[2], b), "eta": check_positive(_names[3], eta),
                "remanence_polarization": check_finite("remanence_polarization",
                                                       remanence_polarization)}  # fmt: skip
        for k, v in vals.items():
            object.__setattr__(self, k, v)
        super().__init__(np.array([[0.0, 1.0], [vals["a1"], vals["a2"]]]), np.array([0.0, 1.0]),
                         np.array([1.0, 0.0]))  # fmt: skip

    # the Chapter 5 names of the same numbers
    position_coefficient = property(lambda self: self.a1, doc="a1 [1/s^2].")
    velocity_coefficient = property(lambda self: self.a2, doc="a2 [1/s].")
    input_gain = property(lambda self: self.b, doc="b.")
    inverse_susceptibility = property(lambda self: self.eta, doc="eta [V m/C].")

    def forcing(self, u, polarization_integral):
        """W = (b/eta) u - b P_R + P_B[u] (u the field, P_B the weighted integral (5.3))."""
        return (
            self.b / self.eta * np.asarray(u)
            - self.b * self.remanence_polarization
            + np.asarray(polarization_integral)
        )

    def filter_system(self, filter_pole: float) -> tuple[np.ndarray, np.ndarray]:
        """(F, G) of the stage with the prediction filter state K, forcings (F_stage, f0)."""
        lam = check_positive("filter_pole", filter_pole)
        a1, a2 = self.a1, self.a2
        f = np.array([[0.0, 1.0, 0.0], [a1, a2, 0.0], [a1, a2 + lam, -lam]])
        g = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
        return f, g

    def loop_system(self, filter_pole: float, plant: LinearActuator | None = None):
        """(F, G, C) of a plant driven by the stage force with this stage's prediction filter.

        The adaptive law keeps this stage as its design model: the filter state K obeys
        K' = -lambda K + a1 y1 + (a2 + lambda) y2 + f0 with this stage's a1, a2 and the
        *measured* displacement y1 = c x and velocity y2 = c F_p x of ``plant``
        (dx/dt = F_p x + G_p w, w the force (b/eta) u - b P_R + P_B). The augmented state is
        (x, K), the forcings (w, f0), and C (2, n + 1) gives (y1, y2). Without ``plant`` the
        plant is this stage (n = 2, the matrices of :meth:`filter_system`).

        Parameters
        ----------
        filter_pole : float
            lambda [1/s], > 0.
        plant : LinearActuator, optional
            n-state plant whose output is a displacement [m] with relative degree >= 2 from
            the force (c G_p = 0), so that its velocity is c F_p x.

        Returns
        -------
        F : ndarray (n + 1, n + 1)
        G : ndarray (n + 1, 2)
        C : ndarray (2, n + 1)

        Raises
        ------
        ParameterError
            If ``plant`` is not a LinearActuator, has a feedthrough D != 0, or its output has
            c G_p != 0 (the velocity would jump with the force).

        Examples
        --------
        >>> st = NanopositioningStage(-5.4, -1.2)
        >>> f, g, c = st.loop_system(0.1)
        >>> bool((f == st.filter_system(0.1)[0]).all()), c.tolist()
        (True, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        """
        lam = check_positive("filter_pole", filter_pole)
        p = self if plant is None else plant
        if not isinstance(p, LinearActuator):
            raise ParameterError(
                f"plant must be a LinearActuator (dx/dt = F x + G w), got {type(p).__name__}"
            )
        fp, gp, cp = p.state_matrix, p.input_vector, p.output_vector
        if p.feedthrough != 0.0:
            raise ParameterError(
                f"the plant's output has a feedthrough D = {p.feedthrough:.6g}: a measured displacement "
                "cannot respond instantly to the force; reduce without the static correction "
                "(DistributedRod.reduce(n, static_correction=False)) or keep more modes"
            )
        cg = float(cp @ gp)
        if abs(cg) > 1e-12 * float(np.abs(cp).sum() * np.abs(gp).sum()):
            raise ParameterError(
                f"the plant's output must have relative degree >= 2 from the force (C G = 0, a "
                f"displacement), got C G = {cg:.6g}: its velocity C F x would jump with the force"
            )
        cv = cp @ fp
        n = fp.shape[0]
        f = np.zeros((n + 1, n + 1))
        f[:n, :n] = fp
        f[n, :n] = self.a1 * cp + (self.a2 + lam) * cv
        f[n, n] = -lam
        g = np.zeros((n + 1, 2))
        g[:n, 0] = gp
        g[n, 1] = 1.0
        c = np.zeros((2, n + 1))
        c[0, :n] = cp
        c[1, :n] = cv
        return f, g, c

    def discretize(self, h: float, method: str = "implicit_euler", filter_pole: float | None = None,
                   plant: LinearActuator | None = None):  # fmt: skip
        """(Phi, Gamma) of one step ``h`` [s]; with ``filter_pole`` the filter-augmented system.

        ``method`` is one of :data:`STAGE_DISCRETIZATIONS`. Without ``filter_pole`` Gamma has
        shape (2,) (one forcing) as for every :class:`LinearActuator`; with it (3, 2), or
        (n + 1, 2) for an n-state ``plant`` under this stage's filter (:meth:`loop_system`).
        """
        if filter_pole is None and method != "explicit_euler":
            return super().discretize(h, method)
        h = check_positive("h", h)
        check_choice("discretization", method, STAGE_DISCRETIZATIONS)
        if filter_pole is None:
            f, g = self.state_matrix, self.input_vector
        elif plant is None:
            f, g = self.filter_system(filter_pole)
        else:
            f, g, _ = self.loop_system(filter_pole, plant)
        n = f.shape[0]
        if method == "zoh":
            return zoh(f, g, h)
        if method == "explicit_euler":
            return np.eye(n) + h * f, h * g
        if method == "trapezoidal":  # as LinearActuator.discretize, for the filter-augmented system too
            m = np.eye(n) - 0.5 * h * f
            return np.linalg.solve(m, np.eye(n) + 0.5 * h * f), h * np.linalg.solve(m, g)
        phi = np.linalg.solve(np.eye(n) - h * f, np.eye(n))
        return phi, h * (phi @ g)

    def __repr__(self) -> str:
        return (f"NanopositioningStage(a1={self.a1!r}, a2={self.a2!r}, b={self.b!r}, eta={self.eta!r}, "
                f"remanence_polarization={self.remanence_polarization!r})")  # fmt: skip


def AdaptiveStage(position_coefficient: float, velocity_coefficient: float, input_gain: float = 1.0,  # noqa: N802
                  inverse_susceptibility: float = 1.031e7,
                  remanence_polarization: float = 1.0) -> NanopositioningStage:  # fmt: skip
    """The stage (5.2) under the Chapter 5 names (a1, a2, b, eta, P_R); P_R must be > 0 here."""
    check_positive("remanence_polarization", remanence_polarization)
    return NanopositioningStage(
        position_coefficient, velocity_coefficient, input_gain, inverse_susceptibility,
        remanence_polarization,
        _names=("position_coefficient", "velocity_coefficient", "input_gain", "inverse_susceptibility"),
    )


def stage_zoh_matrices(stage: NanopositioningStage, dt: float, filter_pole: float | None = None):
    """Exact ZOH matrices (ad, bd) of the stage (5.2), optionally with the filter state K.

    ``bd`` is always 2-D: (2, 1) without the filter, (3, 2) with it (inputs (F, f0), see
    :meth:`NanopositioningStage.discretize`).

    Examples
    --------
    >>> ad, bd = stage_zoh_matrices(AdaptiveStage(-5.4, -1.2), 0.05)
    >>> ad.shape, bd.shape
    ((2, 2), (2, 1))
    """
    dt = check_positive("dt", dt)
    if filter_pole is None:
        ad, bd = stage.discretize(dt, "zoh")
        return ad, bd[:, None]
    return stage.discretize(dt, "zoh", filter_pole)
