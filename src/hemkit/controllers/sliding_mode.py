"""Sliding mode control of the inverse-compensated rod actuator (seed sec. 4.3).

With the inverse applied, the rod (4.3) reads dy/dt = a y + b u + b e (4.4), u the desired
material strain and e = eps_mat[eps_mat^-1[u]] - u the inversion error (a strain; the seed's
(4.4) prints e with an extra factor b, see docs/seed-errata.md). Surface (4.5)-(4.7)
s = lam y1 + y2, y2 = y - y_d, y1 = int y2; equivalent control (4.10)
u_eq = (dy_d - a y - lam y2)/b; switching (4.11) u = u_eq - K sign(s)/b with K = eta + e_max
(4.13), where e_max bounds |b e|. Then d(s^2/2)/dt = s (b e - K sign s) <= -eta |s| (4.8).

Three switching laws share one compiled function (``_kernels.closedloop.smc_law``), used by
the Python :meth:`step` and by the compiled loop alike:

- :class:`SlidingModeController`: -K sign(s) (the seed's law);
- :class:`BoundaryLayerController`: -K sat(s/phi), continuous inside the band |s| < phi;
- :class:`SuperTwistingController`: -alpha |s|^(1/2) sign(s) + v, dv/dt = -beta sign(s)
  (Levant's second-order sliding mode, the seed's sec. 4.6 future work).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .._kernels import closedloop as _k
from .._validate import as_finite_array, check_finite, check_int, check_positive
from ..actuators import RodActuator
from ..exceptions import ParameterError
from .base import ControllerBase

__all__ = [
    "BoundaryLayerController",
    "EmaxResult",
    "SlidingModeController",
    "SuperTwistingController",
    "estimate_e_max",
]


class SlidingModeController(ControllerBase):
    """Classic sliding mode control (seed eq. 4.13) for dy/dt = a y + b u + b e.

    Parameters
    ----------
    actuator : RodActuator
        Supplies a [1/s] and b [1/s] (the model the controller assumes).
    lam : float
        lambda > 0 [1/s] of the surface (4.5).
    eta : float
        eta > 0 [1/s] of the reaching condition (4.8) (strain per second).
    e_max : float
        Bound on |b e| [1/s], >= 0; the switching gain is K = eta + e_max (4.13).
    anti_windup : bool, default False
        Conditional integration: in :func:`hemkit.loop.simulate_closed_loop`, an update whose
        inverse saturated (the target strain out of reach) does not add to the integral y1
        (nor, for super-twisting, to v), so the integral does not wind up over an unreachable
        trough. Not in the seed (False reproduces it); see docs/control.md for the effect.

    Raises
    ------
    ParameterError
        If ``actuator`` is not a RodActuator or ``anti_windup`` is not a bool.

    Notes
    -----
    The integral (4.7) is the backward rectangle y1(t) = y1(t_prev) + (t - t_prev) y2(t); the
    first call starts it at 0 (the seed matches the initial output to the reference).
    ``step`` returns ``(u, info)`` with u the desired material strain [-] (the inverse's
    target) and ``info = {'surface': s, 'u_eq': ..., 'integral': y1}``.

    Examples
    --------
    >>> c = SlidingModeController(RodActuator(-1e5, 1e5), lam=10.0, eta=1e-3, e_max=0.5)
    >>> u, info = c.step(0.0, (3e-4, 0.0), 3.1e-4)
    >>> info["surface"] > 0, u < 3.1e-4 * 1.0
    (True, True)
    """

    law = _k.LAW_SIGN

    def __init__(self, actuator: RodActuator, *, lam: float, eta: float, e_max: float,
                 anti_windup: bool = False):
        if not isinstance(anti_windup, bool | np.bool_):
            raise ParameterError(f"anti_windup must be True or False, got {anti_windup!r}")
        self.anti_windup = bool(anti_windup)
        if not isinstance(actuator, RodActuator):
            raise ParameterError(f"actuator must be a RodActuator, got {type(actuator).__name__}")
        self.actuator = actuator
        self.lam = check_positive("lam (lambda of eq. 4.5)", lam)
        self.eta = check_positive("eta (eq. 4.8)", eta)
        self.e_max = check_positive("e_max (bound on |b e|, eq. 4.13)", e_max, allow_zero=True)
        self._initial = np.zeros(_k.N_CSTATE)
        self.reset()

    @property
    def gain(self) -> float:
        """K = eta + e_max [1/s] (eq. 4.13)."""
        return self.eta + self.e_max

    def parameters(self) -> np.ndarray:
        """The kernel's parameter vector (a, b, lam, K, phi, alpha, beta)."""
        p = np.zeros(_k.N_PARAMS)
        p[_k.P_A] = self.actuator.a
        p[_k.P_B] = self.actuator.b
        p[_k.P_LAM] = self.lam
        p[_k.P_K] = self.gain
        p[_k.P_PHI] = 1.0
        p[_k.P_ANTI_WINDUP] = 1.0 if self.anti_windup else 0.0
        return p

    def evaluate(self, t: float, reference, measurement: float):
        """(u, s, new_state) without committing."""
        t = check_finite("t", t)
        r = as_finite_array("reference", reference, ndim=1)
        if r.shape != (2,):
            raise ParameterError(f"reference must be (y_d, dy_d/dt), got shape {r.shape}")
        y = check_finite("measurement", measurement)
        new = np.empty_like(self._state)
        u, s = _k.smc_law(self.law, self.parameters(), self._state, t, r[0], r[1], y, new)
        return float(u), float(s), new

    def step(self, t: float, reference, measurement: float) -> tuple[float, dict]:
        """Control u [-] at ``t`` [s]; ``reference = (y_d, dy_d/dt)``; commits the state."""
        u, s, new = self.evaluate(t, reference, measurement)
        yd, dyd = (float(v) for v in reference)
        y = float(measurement)
        self._state = new
        u_eq = (dyd - self.actuator.a * y - self.lam * (y - yd)) / self.actuator.b
        return u, {"surface": s, "u_eq": u_eq, "integral": float(new[0])}

    def band(self, period: float) -> float:
        """Width of the quasi-sliding band K * period [-] a sampled sign law can hold s in."""
        return self.gain * check_positive("period", period)

    def __repr__(self) -> str:
        aw = ", anti_windup=True" if self.anti_windup else ""
        return f"{type(self).__name__}(lam={self.lam!r}, eta={self.eta!r}, e_max={self.e_max!r}{aw})"


class BoundaryLayerController(SlidingModeController):
    """Sliding mode with the boundary layer: -K sat(s/phi) instead of -K sign(s).

    Parameters
    ----------
    actuator, lam, eta, e_max
        As :class:`SlidingModeController`.
    phi : float
        Boundary-layer width [-] (strain units of s), > 0. Inside |s| < phi the law is
        linear; outside it equals the sign law, so (4.8) holds outside the layer.
    """

    law = _k.LAW_SATURATION

    def __init__(self, actuator: RodActuator, *, lam: float, eta: float, e_max: float, phi: float,
                 anti_windup: bool = False):
        self.phi = check_positive("phi (boundary layer width)", phi)
        super().__init__(actuator, lam=lam, eta=eta, e_max=e_max, anti_windup=anti_windup)

    def parameters(self) -> np.ndarray:
        """The kernel's parameter vector."""
        p = super().parameters()
        p[_k.P_PHI] = self.phi
        return p

    def __repr__(self) -> str:
        return (
            f"BoundaryLayerController(lam={self.lam!r}, eta={self.eta!r}, e_max={self.e_max!r}, "
            f"phi={self.phi!r}{', anti_windup=True' if self.anti_windup else ''})"
        )


class SuperTwistingController(SlidingModeController):
    """Super-twisting (second-order) sliding mode: w = -alpha |s|^(1/2) sign(s) + v, dv/dt = -beta sign(s).

    Parameters
    ----------
    actuator, lam
        As :class:`SlidingModeController`.
    alpha : float
        [1/s^(1/2)] (strain^(1/2) per second), > 0.
    beta : float
        [1/s^2] (strain per second^2), > 0.

    Notes
    -----
    With ds/dt = w + b e and |d(b e)/dt| <= L, the usual sufficient gains are
    alpha = 1.5 sqrt(L), beta = 1.1 L (Levant 2003; :meth:`from_bound`). The law is continuous
    in time (v integrates the sign), which is what removes the chatter of the sign law.
    """

    law = _k.LAW_SUPER_TWISTING

    def __init__(self, actuator: RodActuator, *, lam: float, alpha: float, beta: float,
                 anti_windup: bool = False):
        self.alpha = check_positive("alpha (super-twisting)", alpha)
        self.beta = check_positive("beta (super-twisting)", beta)
        super().__init__(actuator, lam=lam, eta=1.0, e_max=0.0, anti_windup=anti_windup)

    @classmethod
    def from_bound(cls, actuator: RodActuator, *, lam: float, rate_bound: float,
                   anti_windup: bool = False) -> SuperTwistingController:
        """Gains alpha = 1.5 sqrt(L), beta = 1.1 L from a bound L on |d(b e)/dt| [1/s^2]."""
        lip = check_positive("rate_bound", rate_bound)
        return cls(actuator, lam=lam, alpha=1.5 * math.sqrt(lip), beta=1.1 * lip, anti_windup=anti_windup)

    def parameters(self) -> np.ndarray:
        """The kernel's parameter vector."""
        p = super().parameters()
        p[_k.P_ALPHA] = self.alpha
        p[_k.P_BETA] = self.beta
        return p

    def __repr__(self) -> str:
        aw = ", anti_windup=True" if self.anti_windup else ""
        return f"SuperTwistingController(lam={self.lam!r}, alpha={self.alpha!r}, beta={self.beta!r}{aw})"


class EmaxResult:
    """Result of :func:`estimate_e_max`.

    Attributes
    ----------
    e_max : float
        The final bound on |b e| [1/s].
    history : list of (e_max_used, measured_max_abs_be)
    converged : bool
        True if the last run's measured max |b e| did not exceed the bound it used.
    response : ClosedLoopResponse
        The last run.
    """

    def __init__(self, e_max, history, converged, response):
        self.e_max = e_max
        self.history = history
        self.converged = converged
        self.response = response

    def __repr__(self) -> str:
        return f"EmaxResult(e_max={self.e_max!r}, converged={self.converged}, runs={len(self.history)})"


def estimate_e_max(run: Callable, *, initial: float, safety: float = 1.0, max_runs: int = 10,
                   measure: Callable | None = None) -> EmaxResult:  # fmt: skip
    """The seed's e_max procedure (sec. 4.4.1): start low, simulate, raise the bound, repeat.

    Parameters
    ----------
    run : callable
        ``run(e_max) -> ClosedLoopResponse`` (e.g. a closure over
        :func:`hemkit.loop.simulate_closed_loop` building the controller with that e_max).
    initial : float
        The first (low) guess [1/s], > 0.
    safety : float, default 1
        The next bound is ``safety * max|b e|`` of the last run (>= 1).
    max_runs : int, default 10
    measure : callable, optional
        ``measure(response) -> float``, the measured bound; default ``response.max_abs_be``
        (max |b e| over all steps). E.g. ``lambda r: r.actuator_gain *
        r.max_abs_inversion_error_feasible`` leaves out the steps where the inverse saturated.

    Returns
    -------
    EmaxResult
        Stops when max |b e| <= e_max of that run (the bound held) or after ``max_runs``.

    Raises
    ------
    ParameterError
        If ``safety < 1``.
    """
    e = check_positive("initial", initial)
    safety = check_finite("safety", safety)
    if safety < 1.0:
        raise ParameterError(f"safety must be >= 1, got {safety!r}")
    max_runs = check_int("max_runs", max_runs)
    history = []
    resp = None
    for _ in range(max_runs):
        resp = run(e)
        measured = float(resp.max_abs_be if measure is None else measure(resp))
        history.append((e, measured))
        if measured <= e:
            return EmaxResult(e, history, True, resp)
        e = safety * measured
    return EmaxResult(e, history, False, resp)
