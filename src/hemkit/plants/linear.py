"""Lumped linear actuator dynamics driven by a hysteresis model's output.

:class:`RodActuator` is the massless damped-spring rod of seed eq. (4.3),
dy/dt = a y + b eps_mat[E], with a = -(A + s_E L k)/(s_E L c) and b = A/(s_E L c); the stage
of eq. (5.2) is :class:`hemkit.plants.stage.NanopositioningStage`.

Both are linear systems dx/dt = F x + G w in a scalar forcing w (the material strain for the
rod, the field/polarization forcing for the stage), observed through y = C x + D w (D = 0 for
the lumped plants; the reduced distributed rod, :mod:`hemkit.plants.distributed`, carries its
static correction in D). Three one-step discretisations over a step h, all of the form
x_{k+1} = Phi x_k + Gamma w_{k+1}:

- ``'implicit_euler'`` (seed eqs. 4.24-4.25): Phi = (I - h F)^{-1}, Gamma = h (I - h F)^{-1} G;
- ``'zoh'``: the exact solution when w is held constant over the step (w_{k+1} on
  (t_k, t_{k+1}]): Phi = expm(F h), Gamma = int_0^h expm(F s) ds G, from one augmented
  matrix exponential (valid for singular F);
- ``'trapezoidal'``: x_{k+1} - x_k = h F (x_k + x_{k+1})/2 + h G w_{k+1}: Phi = (I - hF/2)^{-1}
  (I + hF/2), Gamma = h (I - hF/2)^{-1} G. A-stable and, for an undamped mechanical system,
  energy-conserving (the Newmark average-acceleration rule; docs/distributed-plant.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_finite_array, check_choice, check_finite, check_positive
from ..exceptions import ParameterError
from ..params import ActuatorParams

__all__ = ["DISCRETIZATIONS", "LinearActuator", "RodActuator", "zoh"]

#: Discretisations by name.
DISCRETIZATIONS = {
    "implicit_euler": "x_{k+1} = (I - hF)^{-1} (x_k + h G w_{k+1}) (seed eqs. 4.24-4.25)",
    "zoh": "exact for w held constant over the step (matrix exponential)",
    "trapezoidal": "x_{k+1} - x_k = h F (x_k + x_{k+1})/2 + h G w_{k+1} (energy-conserving)",
}


@dataclass(frozen=True)
class LinearActuator:
    """dx/dt = F x + G w, y = C x: a linear plant driven by a scalar forcing w.

    Attributes
    ----------
    state_matrix : ndarray, shape (n, n)
        F [1/s].
    input_vector : ndarray, shape (n,)
        G (units of x per unit w per second).
    output_vector : ndarray, shape (n,)
        C: y = C x + D w.
    feedthrough : float, default 0
        D (units of y per unit w): the direct term, e.g. a reduced model's static correction.

    Raises
    ------
    ParameterError
        If the state matrix is not square or a vector does not have n entries.
    """

    state_matrix: np.ndarray
    input_vector: np.ndarray
    output_vector: np.ndarray
    feedthrough: float = 0.0

    def __post_init__(self):
        f = as_finite_array("state_matrix", self.state_matrix)
        if f.ndim != 2 or f.shape[0] != f.shape[1]:
            raise ParameterError(f"state_matrix must be square (n, n), got shape {f.shape}")
        n = f.shape[0]
        g = as_finite_array("input_vector", self.input_vector, ndim=1)
        c = as_finite_array("output_vector", self.output_vector, ndim=1)
        for name, v in (("input_vector", g), ("output_vector", c)):
            if v.shape != (n,):
                raise ParameterError(f"{name} must have shape ({n},), got {v.shape}")
        object.__setattr__(self, "state_matrix", f)
        object.__setattr__(self, "input_vector", g)
        object.__setattr__(self, "output_vector", c)
        object.__setattr__(self, "feedthrough", check_finite("feedthrough", self.feedthrough))

    @property
    def n_states(self) -> int:
        """Number of states n."""
        return self.state_matrix.shape[0]

    @property
    def static_gain(self) -> float:
        """DC gain -C F^{-1} G + D: the steady output per unit constant forcing (inf if F is singular)."""
        try:
            xs = np.linalg.solve(self.state_matrix, self.input_vector)
        except np.linalg.LinAlgError:
            return float("inf")
        return float(-(self.output_vector @ xs) + self.feedthrough)

    def equilibrium_state(self, output: float) -> np.ndarray:
        """The equilibrium state x (F x + G w = 0 for a constant w) whose output C x + D w is ``output``.

        The loop starts the plant here (the seed starts the rod on the reference, y(0) = y_d(0)).
        x = -F^{-1} G w with w = output / static_gain, so a reduced model with a static
        correction D starts in the modal projection of the full mesh's equilibrium (not in the
        state whose C x alone is ``output``). For one state with C = 1 and D = 0 this is exactly
        ``[output]``.

        Raises
        ------
        ParameterError
            When no equilibrium has a non-zero output (F singular, or a zero static gain).
        """
        y = check_finite("output", output)
        try:
            xs = -np.linalg.solve(self.state_matrix, self.input_vector)
        except np.linalg.LinAlgError:
            xs = None
        gain = None if xs is None else float(self.output_vector @ xs) + self.feedthrough  # D = 0: C xs
        if not gain:
            if self.n_states == 1 and self.output_vector[0] != 0.0:  # a = 0: any x is an equilibrium (w = 0)
                return np.array([y / self.output_vector[0]])
            raise ParameterError("the plant has no equilibrium with a non-zero output (F singular?)")
        return (xs / gain) * y

    def frequency_response(self, omega) -> np.ndarray:
        """G(j omega) = C (j omega I - F)^{-1} G + D at angular frequencies ``omega`` [rad/s]."""
        w = as_finite_array("omega", omega, ndim=1)
        n = self.n_states
        out = np.empty(w.size, dtype=complex)
        for i, wi in enumerate(w):
            out[i] = self.output_vector @ np.linalg.solve(1j * wi * np.eye(n) - self.state_matrix,
                                                          self.input_vector) + self.feedthrough  # fmt: skip
        return out

    def discretize(self, h: float, method: str = "implicit_euler") -> tuple[np.ndarray, np.ndarray]:
        """(Phi, Gamma) of x_{k+1} = Phi x_k + Gamma w_{k+1} over a step ``h`` [s].

        Parameters
        ----------
        h : float
            Step [s], > 0.
        method : {'implicit_euler', 'zoh', 'trapezoidal'}

        Returns
        -------
        Phi : ndarray, shape (n, n)
        Gamma : ndarray, shape (n,)

        Examples
        --------
        >>> act = RodActuator(a=-2.0, b=3.0)
        >>> phi, gam = act.discretize(0.5)
        >>> float(phi[0, 0]), float(gam[0])  # 1/(1 + 1), 0.5*3/(1 + 1)
        (0.5, 0.75)
        """
        h = check_positive("h", h)
        check_choice("discretization", method, DISCRETIZATIONS)
        f, g = self.state_matrix, self.input_vector
        n = self.n_states
        if method == "implicit_euler":
            m = np.eye(n) - h * f
            phi = np.linalg.solve(m, np.eye(n))
            return phi, h * (phi @ g)
        if method == "trapezoidal":
            m = np.eye(n) - 0.5 * h * f
            return np.linalg.solve(m, np.eye(n) + 0.5 * h * f), h * np.linalg.solve(m, g)
        return zoh(f, g, h)

    def simulate(self, timepts, forcing, initial_state=None, method: str = "implicit_euler") -> np.ndarray:
        """States driven by ``forcing`` (w_k at ``timepts``); returns (n, n_times).

        Step k -> k+1 uses w_{k+1} (held over the step for 'zoh').
        """
        from .._validate import check_timepts

        t = check_timepts(timepts)
        w = as_finite_array("forcing", forcing, ndim=1)
        if w.size != t.size:
            raise ParameterError(f"forcing has {w.size} samples but timepts has {t.size}; they must match")
        x0 = (
            np.zeros(self.n_states)
            if initial_state is None
            else as_finite_array("initial_state", initial_state)
        )
        if x0.shape != (self.n_states,):
            raise ParameterError(f"initial_state must have shape ({self.n_states},), got {x0.shape}")
        out = np.empty((self.n_states, t.size))
        out[:, 0] = x0
        cache: dict[float, tuple] = {}
        for k in range(t.size - 1):
            h = float(t[k + 1] - t[k])
            key = round(h, 15)
            if key not in cache:
                cache[key] = self.discretize(h, method)
            phi, gam = cache[key]
            out[:, k + 1] = phi @ out[:, k] + gam * w[k + 1]
        return out


class RodActuator(LinearActuator):
    """The lumped rod actuator of seed eq. (4.3): dy/dt = a y + b eps_mat[E].

    Parameters
    ----------
    a : float
        [1/s], < 0 for a stable rod; a = -(A + s_E L k)/(s_E L c).
    b : float
        [1/s], > 0; b = A/(s_E L c).

    Examples
    --------
    >>> import hemkit as hk
    >>> p = hk.load_preset("pzt_90deg_smith2005")
    >>> rod = RodActuator.from_params(p.actuator, p.material.elastic_compliance)
    >>> round(rod.a), round(rod.b)
    (-113717, 112367)
    """

    def __init__(self, a: float, b: float):
        a = check_finite("a", a)
        b = check_positive("b", b)
        super().__init__(np.array([[a]]), np.array([b]), np.array([1.0]))

    @property
    def a(self) -> float:
        """A [1/s]."""
        return float(self.state_matrix[0, 0])

    @property
    def b(self) -> float:
        """B [1/s]."""
        return float(self.input_vector[0])

    @property
    def static_gain(self) -> float:
        """-b/a: the steady output per unit material strain (inf if a = 0)."""
        return -self.b / self.a if self.a != 0 else float("inf")

    @classmethod
    def from_physical(cls, area: float, length: float, elastic_compliance: float, stiffness: float,
                      damping: float) -> RodActuator:  # fmt: skip
        """Rod from A [m^2], L [m], s_E [1/Pa], k [N/m], c [N s/m] (eq. 4.3)."""
        p = ActuatorParams(area, length, stiffness, damping)
        return cls(*p.coefficients(elastic_compliance))

    @classmethod
    def from_params(cls, params: ActuatorParams, elastic_compliance: float) -> RodActuator:
        """Rod from a preset's ``[actuator]`` section and the material's s_E [1/Pa]."""
        if not isinstance(params, ActuatorParams):
            raise ParameterError(f"params must be an ActuatorParams, got {type(params).__name__}")
        return cls(*params.coefficients(elastic_compliance))

    @classmethod
    def from_preset(cls, preset="pzt_90deg_smith2005") -> RodActuator:
        """Rod from a preset (name, TOML path or Preset) with an ``[actuator]`` section."""
        from ..params import Preset, load_preset

        p = preset if isinstance(preset, Preset) else load_preset(preset)
        if p.actuator is None:
            raise ParameterError(f"preset {p.name!r} has no [actuator] section")
        return cls.from_params(p.actuator, p.material.elastic_compliance)

    def __repr__(self) -> str:
        return f"RodActuator(a={self.a!r}, b={self.b!r})"


def zoh(f: np.ndarray, g: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order hold of dx/dt = F x + G w over ``h``: (Phi, Gamma).

    expm([[F, G], [0, 0]] h) = [[Phi, Gamma], [0, I]], valid for singular F. ``g`` is a vector
    (one forcing, Gamma of shape (n,)) or an (n, m) matrix (m forcings, Gamma (n, m)).

    Examples
    --------
    dx/dt = -2 x + w over h = 0.5 s: Phi = exp(-1), Gamma = (1 - exp(-1))/2:

    >>> phi, gamma = zoh(np.array([[-2.0]]), np.array([1.0]), 0.5)
    >>> phi, gamma
    (array([[0.36787944]]), array([0.31606028]))
    """
    from scipy.linalg import expm

    n = f.shape[0]
    gm = g.reshape(n, -1)
    m = gm.shape[1]
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = f * h
    aug[:n, n:] = gm * h
    e = expm(aug)
    gam = e[:n, n:].copy()
    return e[:n, :n].copy(), (gam[:, 0].copy() if g.ndim == 1 else gam)
