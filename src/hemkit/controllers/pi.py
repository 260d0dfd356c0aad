"""PI control of the bender angle with anti-windup, and its step-test tuning (seed sec. 4.5.2).

u = sat(u_0 + k_p e + I), e = theta_d - theta, u_0 a fixed bias (the operating point), with the
back-calculation anti-windup
dI/dt = k_i e + (u - v)/T_t, v the unsaturated command and T_t the tracking time, so the
integral stops growing while the actuator is saturated (u = 0: passive cooling, u = u_max).

Tuning procedure (what a user with a bench would do, :func:`tune_pi`):

1. hold a current u_0 that puts the bender mid-range, step it to u_1 and record the angle
   (``BenderExperiment.step_test``);
2. fit a first-order-plus-dead-time model theta = theta_0 + K (u_1 - u_0)(1 - exp(-(t - t_s - D)/tau))
   for t > t_s + D (least squares on the noisy record);
3. apply Skogestad's SIMC rules: k_p = tau / (K (tau_c + D)), T_i = min(tau, 4 (tau_c + D)),
   k_i = k_p / T_i, with the closed-loop time constant tau_c = max(D, tau/4) by default
   ("tight" SIMC is tau_c = D; the floor keeps a near-zero dead time from giving an infinite
   gain) and the anti-windup tracking time T_t = T_i;
4. bias u_0 = (u_0 + u_1)/2 of the step test, the operating point the model was fitted at (the
   integral then only corrects the offset from it instead of winding up from u = 0);
5. on the bench, raise k_p and k_i together (factors 2, 4, ...) while the RMS error on a test
   reference improves by >= 10 % and the current chatter stays acceptable (:func:`refine_pi`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import as_finite_array, check_finite, check_positive
from ..exceptions import ParameterError
from .base import ControllerBase

__all__ = ["PIController", "PITuning", "refine_pi", "tune_pi"]


class PIController(ControllerBase):
    """PI control with back-calculation anti-windup and output limits.

    Parameters
    ----------
    kp : float
        k_p [output per unit error], >= 0 (bender: A/deg).
    ki : float
        k_i [output per unit error per s], >= 0.
    output_max : float
        Upper limit (bender: u_max [A]).
    output_min : float
        Lower limit, default 0 (no negative current).
    tracking_time : float, optional
        T_t [s] of the anti-windup; default T_i = k_p / k_i (or 1 s if k_i = 0).
    bias : float
        u_0 added to the PI terms (operating point), default 0.

    Raises
    ------
    ParameterError
        If ``output_min >= output_max``.

    Notes
    -----
    The integral is advanced by the time since the previous call (0 at the first call), so
    the same controller works at any sample rate. ``info``: 'error', 'integral', 'unsaturated'.

    Examples
    --------
    >>> c = PIController(kp=0.01, ki=0.02, output_max=0.45)
    >>> u0, _ = c.step(0.0, (30.0, 0.0), 20.0)
    >>> u1, _ = c.step(0.01, (30.0, 0.0), 20.0)
    >>> round(u0, 4), u1 > u0
    (0.1, True)
    >>> c.reset(); c.step(0.0, (30.0, 0.0), 20.0)[0] == u0
    True
    """

    def __init__(
        self,
        *,
        kp: float,
        ki: float,
        output_max: float,
        output_min: float = 0.0,
        tracking_time: float | None = None,
        bias: float = 0.0,
    ):
        self.bias = check_finite("bias", bias)
        self.kp = check_positive("kp", kp, allow_zero=True)
        self.ki = check_positive("ki", ki, allow_zero=True)
        self.output_max = check_finite("output_max", output_max)
        self.output_min = check_finite("output_min", output_min)
        if self.output_min >= self.output_max:
            raise ParameterError(f"output_min ({self.output_min}) must be < output_max ({self.output_max})")
        tt = (
            (self.kp / self.ki if self.ki > 0 and self.kp > 0 else 1.0)
            if tracking_time is None
            else tracking_time
        )
        self.tracking_time = check_positive("tracking_time [s]", tt)
        self._initial = np.array([0.0, np.nan, 0.0, 0.0])  # integral, t_prev, e_prev, saturation excess
        self.reset()

    def step(self, t: float, reference, measurement: float) -> tuple[float, dict]:
        """Output at ``t`` [s] for ``reference = (theta_d, dtheta_d/dt)`` and the measurement."""
        t = check_finite("t", t)
        r = as_finite_array("reference", reference, ndim=1)
        y = check_finite("measurement", measurement)
        integral, t_prev, e_prev, excess = (float(x) for x in self._state)
        if not math.isnan(t_prev):
            dt = t - t_prev
            if dt <= 0:
                raise ParameterError(f"t must increase between calls: {t!r} after {t_prev!r}")
            integral += dt * (self.ki * e_prev + excess / self.tracking_time)
        e = float(r[0]) - y
        v = float(self.bias + self.kp * e + integral)
        u = min(max(v, self.output_min), self.output_max)
        self._state = np.array([integral, t, e, u - v])
        return u, {"error": e, "integral": integral, "unsaturated": v}


@dataclass(frozen=True)
class PITuning:
    """Result of :func:`tune_pi`: fitted FOPDT model and SIMC gains.

    Attributes
    ----------
    gain : float
        K [deg/A].
    time_constant : float
        tau [s].
    delay : float
        D [s].
    closed_loop_time_constant : float
        tau_c [s].
    kp, ki : float
        [A/deg], [A/(deg s)].
    tracking_time : float
        T_t [s].
    bias : float
        u_0 [A], the operating point (mean current of the step test).
    """

    gain: float
    time_constant: float
    delay: float
    closed_loop_time_constant: float
    kp: float
    ki: float
    tracking_time: float
    bias: float = 0.0

    def controller(self, output_max: float) -> PIController:
        """The tuned :class:`PIController`."""
        return PIController(
            kp=self.kp, ki=self.ki, output_max=output_max, tracking_time=self.tracking_time, bias=self.bias
        )


def tune_pi(
    timepts, current, angle, step_time: float, *, closed_loop_time_constant: float | None = None
) -> PITuning:
    """SIMC PI gains from an open-loop current step (procedure in the module docstring).

    Parameters
    ----------
    timepts, current, angle : array_like, shape (n,)
        The step record (t [s], u [A], measured theta [deg]).
    step_time : float
        t_s [s] of the step.
    closed_loop_time_constant : float, optional
        tau_c [s]; default max(D, tau/4).

    Raises
    ------
    ParameterError
        If the arrays differ in shape, there are no samples on both sides of ``step_time``, the
        current does not step there, or the identified gain is not positive.
    """
    from scipy.optimize import least_squares

    t = as_finite_array("timepts", timepts, ndim=1)
    u = as_finite_array("current", current, ndim=1)
    y = as_finite_array("angle", angle, ndim=1)
    if not (t.shape == u.shape == y.shape):
        raise ParameterError(
            f"timepts, current, angle must have one shape, got {t.shape}, {u.shape}, {y.shape}"
        )
    ts = check_finite("step_time", step_time)
    before, after = t < ts, t > ts
    if before.sum() < 2 or after.sum() < 5:
        raise ParameterError("the record needs samples before and after step_time")
    du = float(np.median(u[after]) - np.median(u[before]))
    if du == 0:
        raise ParameterError("the current does not change at step_time")
    y0 = float(np.mean(y[before][-max(2, before.sum() // 4) :]))
    ta, ya = t[after] - ts, y[after]

    def model(p):
        k, tau, d = p
        x = np.clip(ta - d, 0.0, None)
        return y0 + k * du * (1.0 - np.exp(-x / tau))

    span = float(ta[-1])
    k0 = (float(np.mean(ya[-max(5, ya.size // 10) :])) - y0) / du
    fit = least_squares(
        lambda p: model(p) - ya,
        [k0, span / 5, span / 20],
        bounds=([-np.inf, 1e-3, 0.0], [np.inf, 10 * span, span]),
    )
    k, tau, d = (float(v) for v in fit.x)
    if k <= 0:
        raise ParameterError(f"the step response has a non-positive gain K = {k:.4g} deg/A; check the record")
    tc = (
        max(d, tau / 4)
        if closed_loop_time_constant is None
        else check_positive("closed_loop_time_constant", closed_loop_time_constant)
    )
    kp = tau / (k * (tc + d))
    ti = min(tau, 4 * (tc + d))
    bias = 0.5 * float(np.median(u[before]) + np.median(u[after]))
    return PITuning(k, tau, d, tc, kp, kp / ti, ti, bias)


def refine_pi(
    tuning: PITuning,
    evaluate,
    *,
    factors=(1, 2, 4, 8, 16, 32, 64),
    improvement: float = 0.1,
    max_chatter: float = float("inf"),
) -> tuple[PITuning, list]:
    """Step 5 of the procedure: raise the SIMC gains on the bench while it pays off.

    Multiplies k_p and k_i (T_i kept) by each factor in turn and keeps the last one whose
    ``evaluate(tuning) -> (rms_error, chatter)`` improved the RMS error by at least the fraction
    ``improvement`` over the previous kept one while ``chatter`` (e.g. the RMS current change per
    sample [A]) stays below ``max_chatter``; stops at the first factor that does not.

    Returns
    -------
    (PITuning, list of (factor, rms_error, chatter))
    """
    import dataclasses

    best, best_rms, log = tuning, math.inf, []
    for f in factors:
        cand = dataclasses.replace(tuning, kp=tuning.kp * f, ki=tuning.ki * f)
        rms, chatter = evaluate(cand)
        log.append((float(f), float(rms), float(chatter)))
        if chatter > max_chatter or rms > (1.0 - improvement) * best_rms:
            break
        best, best_rms = cand, rms
    return best, log
