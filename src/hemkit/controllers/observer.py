"""Temperature observer of the SMA bender (seed eq. 4.26).

dT_o/dt = -h (T_o - T_inf) + H (dx_M+,o/dt + dx_M-,o/dt) + gamma u^2 + L (theta - theta_o):
the nominal bender (its HEM phase fractions and heat balance) simulated alongside the plant
and corrected by the angle error with gain L [K/(s deg)].

Stability. Near an operating point the angle depends on temperature through the quasi-static
slope g = dtheta/dT >= 0 [deg/K] (heating shortens the wire, the angle grows), so the error
e = T_o - T obeys de/dt = -(h + L g) e: every L >= 0 is stable, and L < 0 is unstable wherever
|L| g > h. The observer steps by dt with the correction explicit, e_{k+1} = (1 - dt L g) e_k /
(1 + h dt), which is stable for all g in [0, g_max] iff 0 <= L < (2 + h dt) / (dt g_max), with
g_max the bender's largest slope (``SmaBender.angle_temperature_slope``). Gains outside are
rejected.

Observability. Inside the hysteresis band (fully martensitic below A_s on heating, fully
austenitic above M_s on cooling) the angle does not depend on T: g = 0 and the angle error
carries no information about e. A persistent angle mismatch dtheta there (parameter error,
sensor offset, a different phase history) then drives T_o to the fixed point of
0 = -h (T_o - T_ss) + L dtheta, i.e. an offset L dtheta / h from the heat-balance steady state
T_ss = T_inf + gamma u^2 / h (docs/sma-bender.md sec. 8). With ``observability_slope`` g_0 the
correction is weighted by g / (g + g_0), g the local slope one step ahead: inside the band the
observer runs on what is observable there, the heat-balance prediction from the applied
current, and in the transformation range (g >> g_0) it corrects as before. The weight is in
[0, 1], so the stability bound above still holds.
"""

from __future__ import annotations

from .._validate import check_finite, check_positive
from ..exceptions import ParameterError
from ..plants.bender import BenderState, SmaBender
from ..plants.bender_params import HeatBalance

__all__ = ["TemperatureObserver", "observer_gain_limit"]


def observer_gain_limit(bender: SmaBender, thermal: HeatBalance | None = None) -> float:
    """Largest stable gain L [K/(s deg)]: (2 + h dt) / (dt g_max) (module docstring)."""
    hb = bender.thermal if thermal is None else thermal
    g = bender.angle_temperature_slope()
    return (2.0 + hb.h * bender.dt) / (bender.dt * g) if g > 0 else float("inf")


class TemperatureObserver:
    """Observer (4.26): nominal phase fractions and temperature corrected by L (theta - theta_o).

    Parameters
    ----------
    bender : SmaBender
        The nominal bender stepped at the observer's (= controller's) period ``bender.dt`` [s].
    gain : float
        L [K/(s deg)], 0 <= L < :func:`observer_gain_limit`.
    thermal : HeatBalance, optional
        The nominal heat balance (h_bar, H_bar, gamma_bar), e.g. posterior means; default the
        bender's own.
    initial_temperature : float, optional
        T_o(0) [K]; default T_inf.
    observability_slope : float, optional
        g_0 [deg/K] > 0: weight the correction by g / (g + g_0) with g = |theta(T_o + 1 K) -
        theta(T_o - 1 K)| / 2 K one step ahead of the observer's state (module docstring);
        default None, the plain correction of (4.26).

    Raises
    ------
    ParameterError
        If ``bender`` is not a SmaBender, ``thermal`` not a HeatBalance, or the gain L is negative
        or above the stability limit (2 + h dt)/(dt g_max) of the explicit step
        (:func:`observer_gain_limit`).

    Examples
    --------
    >>> from hemkit import GridParams
    >>> b = SmaBender.from_preset(grid=GridParams(8, 8), dt=0.04)
    >>> obs = TemperatureObserver(b, gain=1.0, initial_temperature=300.0)
    >>> s = obs.update(0.0, 0.0)
    >>> 293.0 < s.temperature < 300.0  # relaxes towards T_inf without current
    True
    """

    def __init__(
        self,
        bender: SmaBender,
        *,
        gain: float,
        thermal: HeatBalance | None = None,
        initial_temperature: float | None = None,
        observability_slope: float | None = None,
    ):
        if not isinstance(bender, SmaBender):
            raise ParameterError(f"bender must be a SmaBender, got {type(bender).__name__}")
        self.bender = bender
        self.thermal = bender.thermal if thermal is None else thermal
        if not isinstance(self.thermal, HeatBalance):
            raise ParameterError(f"thermal must be a HeatBalance, got {type(self.thermal).__name__}")
        lg = check_finite("gain L [K/(s deg)]", gain)
        limit = observer_gain_limit(bender, self.thermal)
        if lg < 0:
            raise ParameterError(
                f"observer gain L = {lg!r} K/(s deg) is unstable: with dtheta/dT >= 0 the error obeys "
                f"de/dt = -(h + L dtheta/dT) e, which grows where |L| dtheta/dT > h; use L >= 0"
            )
        if lg >= limit:
            raise ParameterError(
                f"observer gain L = {lg!r} K/(s deg) is unstable at the step dt = {bender.dt!r} s: the "
                f"explicit correction needs L < (2 + h dt)/(dt g_max) = {limit:.4g} with g_max = "
                f"{bender.angle_temperature_slope():.4g} deg/K; lower L or the observer step"
            )
        self.gain = lg
        self.observability_slope = (None if observability_slope is None
                                    else check_positive("observability_slope [deg/K]", observability_slope))
        self.dt = bender.dt
        t0 = self.thermal.T_inf if initial_temperature is None else initial_temperature
        self.initial_temperature = check_positive("initial_temperature [K]", t0)
        self.reset()

    def reset(self) -> None:
        """Back to the initial state (nominal martensite at the initial temperature)."""
        self.state: BenderState = self.bender.initial_state(temperature=self.initial_temperature)

    @property
    def temperature(self) -> float:
        """T_o [K]."""
        return self.state.temperature

    def update(self, current: float, measured_angle: float) -> BenderState:
        """Advance one step dt with the current [A] applied over it and the newest angle [deg].

        The correction L (theta - theta_o) uses the measured angle at the end of the step and
        the observer's angle at its start (explicit, see the module docstring).
        """
        th = check_finite("measured_angle [deg]", measured_angle)
        corr = self.gain * (th - self.state.angle)
        if self.observability_slope is not None and corr != 0.0:
            g = self.local_slope()
            corr *= g / (g + self.observability_slope)
        _, self.state = self.bender.step(current, self.state, thermal=self.thermal, extra_rate=corr)
        return self.state

    def local_slope(self, delta: float = 1.0) -> float:
        """|theta(T_o + delta) - theta(T_o - delta)| / (2 delta) [deg/K] one step ahead (read-only).

        0 inside the hysteresis band, where the angle does not depend on the temperature.
        """
        t = self.state.temperature
        hi, _ = self.bender.step_temperature(t + delta, self.state)
        lo, _ = self.bender.step_temperature(max(t - delta, 1.0), self.state)
        return abs(hi - lo) / (2.0 * delta)
