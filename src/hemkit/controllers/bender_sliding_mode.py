"""Sliding mode control of the SMA bender on the observer dynamics (seed eqs. 4.26-4.27, [8]).

Design, following sec. 4.3 with the temperature as the controlled state:

1. Inverse: the HEM inverse of the bender gives the temperature T_d that produces the
   reference angle theta_d one step ahead of the observer's phase state
   (``SmaBender.temperature_for_angle``).
2. Surface (4.5)-(4.7) on the temperature error: y2 = T_o - T_d, y1 = int y2, s = lam y1 + y2.
3. Model (4.27): dT_o/dt = -h_bar Tt + H_bar F + L th + gamma_bar v + d, with Tt = T_o - T_inf,
   F = dx_M+,o/dt + dx_M-,o/dt, th = theta - theta_o, the virtual input v = u^2 [A^2] and the
   uncertain line d = -Dh Tt + DH F + Dgamma v.
4. Equivalent control (4.10): v_eq = (dT_d/dt + h_bar Tt - H_bar F - L th - lam y2) / gamma_bar.
5. Switching (4.11): v = v_eq - K sign(s) / gamma_bar. With |d| <= |Dh||Tt| + |DH||F| + |Dgamma| |v|
   and |v| <= |v_eq| + K/gamma_bar, the reaching condition (4.8) s ds/dt <= -eta |s| holds if
   K (1 - |Dgamma|/gamma_bar) >= eta + |Dh||Tt| + |DH||F| + |Dgamma||v_eq|, i.e.
   K = (eta + |Dh||Tt| + |DH||F| + |Dgamma||v_eq|) / (1 - |Dgamma|/gamma_bar)  (|Dgamma| < gamma_bar).
   Dh, DH, Dgamma are the half-widths of the 95 % posterior intervals (sec. 4.5.1).
6. Current: u = sqrt(clip(v, 0, u_max^2)) (Joule heating cannot cool: v < 0 gives u = 0).

Options that make the surface slide (issue 23; not in the seed, all off by default):

- ``rate_limited``: T_d from the inverse restricted to the temperatures the wire can reach
  within a step, T_d,k in [T_d,k-1 - r_cool dt, T_d,k-1 + r_heat dt] with the nominal
  r_cool = h_bar (T_d,k-1 - T_inf) (no current) and r_heat = gamma_bar u_max^2 - r_cool (full
  current), the rule of :func:`hemkit.inverse.invert_rate_limited` (closest reachable level;
  where the angle is flat in T, inside the hysteresis band, the full-rate ramp towards it).
  Without it T_d jumps across the band (tens of K) when the reference turns.
- ``anti_windup``: conditional integration of y2: y1 is frozen on the step after one whose v
  fell outside [0, u_max^2] (the current saturated) unless y2 drives s towards 0
  (sign(y2) != sign(s)).
- ``angle_integral`` k_theta [1/s]: the inverse is asked for theta_d + k_theta int(theta_d -
  theta) dt (the measured angle; clipped to the bender's range, integrated conditionally as
  y1). The surface only drives T_o to T_d; a nominal-vs-true mismatch of the heat balance or the
  HEM leaves an angle offset (theta - theta_o = (h_bar Tt - gamma_bar u^2)/L at rest) that only
  an integral of the angle error removes.

The bound reported per step is b = |Dh||Tt| + |DH||F| + |Dgamma| u^2 at the applied current,
to compare with the true uncertain term (``BenderExperiment`` records it).
"""

from __future__ import annotations

import math

import numpy as np

from .._validate import as_finite_array, check_finite, check_positive
from ..exceptions import ParameterError
from .observer import TemperatureObserver

__all__ = ["BenderSlidingModeController"]


class BenderSlidingModeController:
    """SMC of the bender angle on the observer model (4.27) with Bayesian bounds.

    Parameters
    ----------
    observer : TemperatureObserver
        Runs at the controller's period (its bender's dt) with the nominal heat balance
        (h_bar, H_bar, gamma_bar), e.g. the posterior means.
    uncertainty : array_like, shape (3,)
        (Dh [1/s], DH [K], Dgamma [K/(A^2 s)]) >= 0, Dgamma < gamma_bar.
    lam : float
        lambda > 0 [1/s] of the surface.
    eta : float
        eta > 0 [K/s] of the reaching condition.
    current_max : float
        u_max [A].
    boundary_layer : float
        phi >= 0 [K]: sat(s/phi) instead of sign(s) inside |s| < phi (0: the seed's sign law).
    rate_limited : bool
        Rate-limited desired temperature (module docstring); default False (the seed's inverse).
    anti_windup : bool
        Conditional integration of the surface integral; default False.
    angle_integral : float
        k_theta >= 0 [1/s] of the angle-error integral on the inverse's target; default 0.

    Raises
    ------
    ParameterError
        If ``observer`` is not a TemperatureObserver, ``uncertainty`` is not three values >= 0, or
        Dgamma >= gamma (the sign of the control gain would be uncertain).

    Notes
    -----
    ``step(t, (theta_d, dtheta_d/dt), theta)`` first advances the observer with the current
    applied since the previous call and the new measurement, then evaluates the law. The
    derivative dT_d/dt is the backward difference of T_d (0 at the first call). ``info``:
    'surface', 'desired_temperature', 'observer_temperature', 'observer_angle', 'bound',
    'gain', 'reached' (1 if the inverse found T_d inside its bracket).
    """

    def __init__(
        self,
        observer: TemperatureObserver,
        uncertainty,
        *,
        lam: float,
        eta: float,
        current_max: float,
        boundary_layer: float = 0.0,
        rate_limited: bool = False,
        anti_windup: bool = False,
        angle_integral: float = 0.0,
    ):
        if not isinstance(observer, TemperatureObserver):
            raise ParameterError(f"observer must be a TemperatureObserver, got {type(observer).__name__}")
        self.observer = observer
        self.nominal_thermal = observer.thermal
        d = as_finite_array("uncertainty (Dh, DH, Dgamma)", uncertainty, ndim=1)
        if d.shape != (3,) or (d < 0).any():
            raise ParameterError(f"uncertainty must be three values >= 0 (Dh, DH, Dgamma), got {d!r}")
        if d[2] >= self.nominal_thermal.gamma:
            raise ParameterError(
                f"Dgamma = {d[2]!r} must be < gamma_bar = {self.nominal_thermal.gamma!r}: otherwise the "
                "sign of the control gain is uncertain and no switching gain satisfies (4.8)"
            )
        self.uncertainty = d
        self.lam = check_positive("lam [1/s]", lam)
        self.eta = check_positive("eta [K/s]", eta)
        self.current_max = check_positive("current_max [A]", current_max)
        self.boundary_layer = check_positive("boundary_layer [K]", boundary_layer, allow_zero=True)
        self.rate_limited = bool(rate_limited)
        self.anti_windup = bool(anti_windup)
        self.angle_integral = check_positive("angle_integral [1/s]", angle_integral, allow_zero=True)
        self.angle_range = observer.bender.angle_range()
        self.reset()

    def reset(self) -> None:
        """Back to the initial state (observer included)."""
        self.observer.reset()
        self._started = False
        self._u = 0.0
        self._t = math.nan
        self._y1 = 0.0
        self._td = math.nan
        self._ei = 0.0  # int (theta_d - theta) dt
        self._sat = 0  # -1 / +1: the previous step's v fell below 0 / above u_max^2

    def step(self, t: float, reference, measurement: float) -> tuple[float, dict]:
        """Current u [A] at ``t`` [s]; ``reference = (theta_d, dtheta_d/dt)`` [deg, deg/s]."""
        t = check_finite("t", t)
        r = as_finite_array("reference", reference, ndim=1)
        y = check_finite("measurement", measurement)
        lo, hi = self.angle_range
        if not lo <= r[0] <= hi:
            raise ParameterError(
                f"reference angle {float(r[0])!r} deg is unreachable: the bender spans "
                f"[{lo:.4g}, {hi:.4g}] deg between full martensite and full austenite"
            )
        obs = self.observer
        if self._started:
            dt = t - self._t
            if abs(dt - obs.dt) > 1e-6 * obs.dt:
                raise ParameterError(
                    f"the controller is called every {dt!r} s but its observer steps by {obs.dt!r} s; "
                    "build the observer's bender with dt = the control period"
                )
            obs.update(self._u, y)
        st = obs.state
        hb = self.nominal_thermal
        if self._started and self.angle_integral > 0:
            e = float(r[0]) - y
            # conditional: frozen while the current saturated in the direction the error asks for
            if not ((self._sat > 0 and e > 0) or (self._sat < 0 and e < 0)):
                self._ei += obs.dt * e
        target = float(r[0]) + self.angle_integral * self._ei
        if not lo <= target <= hi:  # the integral cannot ask for more than the bender spans
            target = min(max(target, lo), hi)
            if self.angle_integral > 0:
                self._ei = (target - float(r[0])) / self.angle_integral
        if self.rate_limited and self._started:
            cool = hb.h * max(self._td - hb.T_inf, 0.0)
            heat = max(hb.gamma * self.current_max**2 - cool, 0.0)
            td, reached = obs.bender.temperature_for_angle(
                target, st, t_min=self._td - cool * obs.dt, t_max=self._td + heat * obs.dt
            )
        else:
            td, reached = obs.bender.temperature_for_angle(target, st)
        dtd = (td - self._td) / obs.dt if self._started else 0.0
        y2 = st.temperature - td
        if self._started:
            s_prev = self.lam * self._y1 + y2
            if not (self.anti_windup and self._sat != 0 and np.sign(y2) == np.sign(s_prev)):
                self._y1 += obs.dt * y2
        s = self.lam * self._y1 + y2
        tt = st.temperature - hb.T_inf
        f = st.martensite_rate
        th = y - st.angle
        v_eq = (dtd + hb.h * tt - hb.H * f - obs.gain * th - self.lam * y2) / hb.gamma
        dh, dbig, dg = self.uncertainty
        k = (self.eta + dh * abs(tt) + dbig * abs(f) + dg * abs(v_eq)) / (1.0 - dg / hb.gamma)
        sw = np.sign(s) if self.boundary_layer == 0 else min(max(s / self.boundary_layer, -1.0), 1.0)
        v = v_eq - k * sw / hb.gamma
        self._sat = -1 if v < 0.0 else (1 if v > self.current_max**2 else 0)
        u = math.sqrt(min(max(v, 0.0), self.current_max**2))
        self._u, self._t, self._td, self._started = u, t, td, True
        bound = dh * abs(tt) + dbig * abs(f) + dg * u * u
        return u, {
            "surface": s,
            "desired_temperature": td,
            "observer_temperature": st.temperature,
            "observer_angle": st.angle,
            "bound": bound,
            "gain": k,
            "reached": float(reached),
            "target_angle": target,
        }
