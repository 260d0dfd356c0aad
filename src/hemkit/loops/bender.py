"""The simulated bender laboratory: a hidden plant, sensors, closed-loop runs, references.

:class:`BenderExperiment` draws a "true" bender about the nominal one (seed sec. 4.5: the
heat-balance parameters are uncertain), records heating/cooling and step tests with sensor
noise and runs a controller against it (:meth:`BenderExperiment.run`). The reference signals
of seed Fig. 4.7 and the tracking metrics of the ch4 comparison are here too.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._validate import as_finite_array, check_int, check_positive
from ..exceptions import ParameterError
from ..params import GridParams
from ..plants.bender import BenderResponse, SmaBender, _Recorder
from ..plants.bender_params import ExperimentSettings, HeatBalance, load_bender_preset

__all__ = [
    "BenderExperiment",
    "StepRecord",
    "ThermalRecord",
    "TrackingMetrics",
    "make_experiment",
    "sine_reference",
    "square_reference",
    "tracking_metrics",
]


# ----------------------------------------------------------------------------- experiment
@dataclass(frozen=True)
class ThermalRecord:
    """A heating/cooling record for estimating (h, H, gamma).

    Attributes
    ----------
    timepts : ndarray
        t [s] at the sample rate.
    current : ndarray
        u [A] over the step ending at each sample.
    temperature : ndarray
        Measured T [K] (thermocouple noise).
    angle : ndarray
        Measured theta [deg].
    true_martensite : ndarray or None
        The hidden plant's m(t) [-] (simulation only: an oracle to check the estimator).
    """

    timepts: np.ndarray
    current: np.ndarray
    temperature: np.ndarray
    angle: np.ndarray
    true_martensite: np.ndarray | None = None


@dataclass(frozen=True)
class StepRecord:
    """An open-loop current step (for PI tuning): t [s], u [A], measured theta [deg]."""

    timepts: np.ndarray
    current: np.ndarray
    angle: np.ndarray
    step_time: float


class BenderExperiment:
    """A simulated laboratory: a hidden "true" bender, a noisy sensor, limits and a clock.

    Parameters
    ----------
    nominal : SmaBender
        The bender the user believes they have (its dt must be 1/sample_rate).
    settings : ExperimentSettings
    seed : int
        Seed of the generator drawing the true parameters and the noise.
    true_thermal : HeatBalance, optional
        Override the drawn true heat balance.

    Raises
    ------
    ParameterError
        If the nominal bender's ``dt`` is not ``1 / settings.sample_rate`` or ``seed`` is not
        a non-negative integer.

    Notes
    -----
    The true (h, H, gamma) are the nominal ones times (1 + relative_std * N(0, 1)) (clipped
    at +-3 std) and the true wire's T0 is shifted by ``reference_temperature_error``. A
    controller never sees :attr:`plant`; it gets noisy angles.
    """

    def __init__(
        self,
        nominal: SmaBender,
        settings: ExperimentSettings | None = None,
        *,
        seed: int = 0,
        true_thermal: HeatBalance | None = None,
    ):
        self.settings = ExperimentSettings() if settings is None else settings
        if abs(nominal.dt * self.settings.sample_rate - 1.0) > 1e-9:
            raise ParameterError(
                f"the nominal bender steps by {nominal.dt!r} s but the sample rate is "
                f"{self.settings.sample_rate!r} Hz; build it with dt = 1/sample_rate"
            )
        self.nominal = nominal
        self.seed = check_int("seed", seed, minimum=0)
        rng = np.random.default_rng(self.seed)
        st = self.settings
        z = np.clip(rng.standard_normal(3), -3.0, 3.0)
        hb = nominal.thermal
        drawn = hb.replace(
            h=hb.h * (1 + st.relative_std_h * z[0]),
            H=hb.H * (1 + st.relative_std_H * z[1]),
            gamma=hb.gamma * (1 + st.relative_std_gamma * z[2]),
        )
        self.true_thermal = drawn if true_thermal is None else true_thermal
        t0 = nominal.model.material.reference_temperature + st.reference_temperature_error
        self.plant = nominal.replace(thermal=self.true_thermal, reference_temperature=t0)
        self._noise_seed = int(rng.integers(2**31))

    @property
    def dt(self) -> float:
        """Sample period [s]."""
        return self.nominal.dt

    def _rng(self, stream: int):
        return np.random.default_rng([self._noise_seed, stream])

    def thermal_record(
        self, *, current: float = 0.32, heat_time: float = 15.0, cool_time: float = 15.0, stream: int = 0
    ) -> ThermalRecord:
        """Heat at constant ``current`` [A] for ``heat_time`` [s], then cool at u = 0."""
        n1 = int(round(check_positive("heat_time", heat_time) / self.dt))
        n2 = int(round(check_positive("cool_time", cool_time) / self.dt))
        u = np.r_[np.full(n1, self.plant._check_current(current)), np.zeros(n2)]
        if current > self.settings.current_max:
            raise ParameterError(
                f"current {current!r} A exceeds current_max = {self.settings.current_max!r} A"
            )
        r = self.plant.simulate(u)
        rng = self._rng(1000 + stream)
        st = self.settings
        n = r.timepts.size
        return ThermalRecord(
            r.timepts,
            r.current,
            r.temperature + st.temperature_noise_std * rng.standard_normal(n),
            r.angle + st.angle_noise_std * rng.standard_normal(n),
            r.martensite,
        )

    def step_test(
        self,
        *,
        current_before: float,
        current_after: float,
        duration: float = 20.0,
        step_time: float = 10.0,
        stream: int = 0,
    ) -> StepRecord:
        """Open-loop current step (the PI tuning experiment), measured angle."""
        n = int(round(check_positive("duration", duration) / self.dt))
        k = int(round(check_positive("step_time", step_time) / self.dt))
        for v in (current_before, current_after):
            if not 0 <= v <= self.settings.current_max:
                raise ParameterError(
                    f"step currents must lie in [0, {self.settings.current_max}] A, got {v!r}"
                )
        u = np.where(np.arange(n) < k, current_before, current_after).astype(float)
        r = self.plant.simulate(u)
        noise = self.settings.angle_noise_std * self._rng(2000 + stream).standard_normal(r.timepts.size)
        return StepRecord(r.timepts, r.current, r.angle + noise, k * self.dt)

    def run(
        self,
        controller,
        reference,
        duration: float,
        *,
        control_every: int = 1,
        stream: int = 0,
        label: str = "",
    ) -> BenderResponse:
        """Run a closed loop on the hidden plant with a noisy angle sensor.

        ``controller.step(t, (theta_d, dtheta_d/dt), theta_measured)`` is called every
        ``control_every`` samples, the current held in between (zero-order hold).

        Parameters
        ----------
        controller
            A :class:`~hemkit.controllers.Controller`; it is ``reset()`` first. Its current
            must lie in [0, current_max] (controllers saturate themselves; no silent clipping).
        reference : callable
            ``reference(t) -> (theta_d [deg], dtheta_d/dt [deg/s])`` for an array t.
        duration : float
            [s].
        control_every : int
            Controller period in samples (the seed's SMC ran ~4x slower than its PI loop).
        """
        n = int(round(check_positive("duration", duration) / self.dt)) + 1
        every = check_int("control_every", control_every)
        t = self.dt * np.arange(n)
        yd, dyd = (as_finite_array("reference(t)", v, ndim=1) for v in reference(t))
        self.nominal.check_reference(yd)
        noise = self.settings.angle_noise_std * self._rng(3000 + stream).standard_normal(n)
        controller.reset()
        s = self.plant.initial_state()
        rec = _Recorder(n)
        meas = np.empty(n)
        info: dict[str, np.ndarray] = {}
        u = 0.0
        umax = self.settings.current_max
        rec.put(0, s, 0.0)
        lag = self.dt / (self.settings.angle_lag + self.dt)
        sensed = s.angle
        for k in range(n):
            sensed = s.angle if lag == 1.0 else sensed + lag * (s.angle - sensed)  # lag 0: exact
            meas[k] = sensed + noise[k]
            if k % every == 0:
                u, inf = controller.step(float(t[k]), (float(yd[k]), float(dyd[k])), float(meas[k]))
                if not (0.0 <= u <= umax * (1 + 1e-12)):
                    raise ParameterError(
                        f"controller returned current {u!r} A at t = {t[k]:.4g} s; the "
                        f"experiment accepts [0, {umax}] A"
                    )
                for key, v in inf.items():
                    info.setdefault(key, np.full(n, np.nan))[k] = v
                truth = self._uncertain_term(controller, u)
                if truth is not None:
                    info.setdefault("uncertain_true", np.full(n, np.nan))[k] = truth
            if k + 1 < n:
                _, s = self.plant.step(u, s)
                rec.put(k + 1, s, u)
        return rec.response(t, s, measured_angle=meas, reference=yd, info=info, label=label)

    def _uncertain_term(self, controller, u):
        """The true value of the uncertain line of (4.27) at the controller's observer state."""
        obs = getattr(controller, "observer", None)
        nom = getattr(controller, "nominal_thermal", None)
        if obs is None or nom is None:
            return None
        tr = self.true_thermal
        tt = obs.state.temperature - nom.T_inf
        return (
            -(tr.h - nom.h) * tt + (tr.H - nom.H) * obs.state.martensite_rate + (tr.gamma - nom.gamma) * u * u
        )


def make_experiment(
    preset: str | Path = "niti_bender_illustrative",
    *,
    grid: GridParams | None = None,
    seed: int = 0,
    **settings,
) -> BenderExperiment:
    """A :class:`BenderExperiment` on the preset's nominal bender (dt = 1/sample_rate)."""
    p = load_bender_preset(preset)
    st = dataclasses.replace(p["experiment"], **settings) if settings else p["experiment"]
    nominal = SmaBender.from_preset(preset, grid=grid, dt=1.0 / st.sample_rate)
    return BenderExperiment(nominal, st, seed=seed)



# ----------------------------------------------------------------------------- references, metrics
def sine_reference(frequency: float, *, low: float = 10.0, high: float = 50.0):
    """theta_d(t) = mid - amp cos(2 pi f t) [deg] (starts at ``low``), with its derivative."""
    f = check_positive("frequency [Hz]", frequency)
    mid, amp = 0.5 * (low + high), 0.5 * (high - low)
    w = 2.0 * math.pi * f

    def ref(t):
        t = np.asarray(t, dtype=float)
        return mid - amp * np.cos(w * t), amp * w * np.sin(w * t)

    return ref


def square_reference(frequency: float, *, low: float = 10.0, high: float = 50.0):
    """Square wave [deg] with its derivative 0 (the edges are not differentiable).

    ``low`` for the first half period, then ``high``: for 0.1 Hz the 50 -> 10 deg edges fall
    at 10 and 20 s as in seed Fig. 4.7(c).
    """
    period = 1.0 / check_positive("frequency [Hz]", frequency)

    def ref(t):
        t = np.asarray(t, dtype=float)
        return np.where((t % period) < 0.5 * period, low, high), np.zeros_like(t)

    return ref


@dataclass(frozen=True)
class TrackingMetrics:
    """Tracking figures of one closed-loop bender run (true angle, t >= ``t_start``).

    Attributes
    ----------
    rms_error, max_error : float
        [deg].
    overshoot_down, overshoot_up : ndarray
        [deg] beyond the new level after each falling / rising reference edge (empty if none).
    bound_exceeded : float
        Fraction of controller samples where |true uncertain term of (4.27)| > the bound (NaN
        without a bound).
    current_chatter : float
        RMS of the sample-to-sample current change [A].
    """

    rms_error: float
    max_error: float
    overshoot_down: np.ndarray
    overshoot_up: np.ndarray
    bound_exceeded: float
    current_chatter: float


def tracking_metrics(resp: BenderResponse, *, t_start: float = 3.0) -> TrackingMetrics:
    """:class:`TrackingMetrics` of a closed-loop response.

    Raises
    ------
    ParameterError
        If ``resp`` is not a closed-loop response (it has no reference).
    """
    if resp.reference is None:
        raise ParameterError("tracking_metrics needs a closed-loop response")
    t, y, r = resp.timepts, resp.angle, resp.reference
    m = t >= t_start
    e = (y - r)[m]
    jumps = np.flatnonzero(np.abs(np.diff(r)) > 1.0) + 1
    down, up = [], []
    for i, j in enumerate(jumps):
        if t[j] < t_start:
            continue
        end = jumps[i + 1] if i + 1 < jumps.size else t.size
        seg = y[j:end]
        if r[j] < r[j - 1]:
            down.append(max(float(np.max(r[j] - seg)), 0.0))
        else:
            up.append(max(float(np.max(seg - r[j])), 0.0))
    b, d = resp.info.get("bound"), resp.info.get("uncertain_true")
    if b is None or d is None:
        frac = math.nan
    else:
        ok = np.isfinite(b) & np.isfinite(d)
        frac = float(np.mean(np.abs(d[ok]) > b[ok])) if ok.any() else math.nan
    return TrackingMetrics(
        float(np.sqrt(np.mean(e * e))),
        float(np.max(np.abs(e))),
        np.array(down),
        np.array(up),
        frac,
        float(np.sqrt(np.mean(np.diff(resp.current) ** 2))),
    )
