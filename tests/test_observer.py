"""Temperature observer (4.26): convergence, stability limits, reset."""

import numpy as np
import pytest

from hemkit import GridParams, ParameterError
from hemkit.bender import SmaBender
from hemkit.controllers import TemperatureObserver, observer_gain_limit


@pytest.fixture(scope="module")
def bender():
    return SmaBender.from_preset(grid=GridParams(8, 8), dt=0.04)


def _track(bender, gain, t0_error, current=0.31, seconds=8.0):
    """Plant and observer (same model) under a constant current; observer starts t0_error off."""
    plant = bender.initial_state()
    obs = TemperatureObserver(bender, gain=gain, initial_temperature=bender.thermal.T_inf + t0_error)
    err = []
    for _ in range(int(seconds / bender.dt)):
        theta, plant = bender.step(current, plant)
        obs.update(current, theta)
        err.append(obs.temperature - plant.temperature)
    return np.array(err), plant


def test_converges_from_wrong_initial_temperature(bender):
    e_l, plant = _track(bender, 0.5, -15.0)
    assert 5.0 < plant.angle < 55.0  # ends inside the transformation, where theta depends on T
    assert abs(e_l[0]) > 10.0
    assert np.max(np.abs(e_l[-25:])) < 0.5


def test_angle_feedback_speeds_convergence(bender):
    """Through the transformation L (theta - theta_o) adds to h; without L only h acts."""
    e_l, _ = _track(bender, 0.5, -15.0)
    e_0, _ = _track(bender, 0.0, -15.0)
    n = int(3.0 / bender.dt)
    assert np.abs(e_l[n:]).mean() < 0.7 * np.abs(e_0[n:]).mean()


def test_without_phase_change_error_decays_at_rate_h(bender):
    """Below A_s, dtheta/dT = 0: e_{k+1} = e_k / (1 + h dt) whatever L."""
    e, _ = _track(bender, 4.0, 10.0, current=0.0, seconds=2.0)
    h, dt = bender.thermal.h, bender.dt
    expect = 10.0 / (1 + h * dt) ** np.arange(1, e.size + 1)
    np.testing.assert_allclose(e, expect, rtol=1e-9)


def test_unstable_gains_rejected(bender):
    with pytest.raises(ParameterError, match="unstable.*L >= 0"):
        TemperatureObserver(bender, gain=-0.5)
    limit = observer_gain_limit(bender)
    assert np.isfinite(limit) and limit > 0
    with pytest.raises(ParameterError, match="unstable at the step"):
        TemperatureObserver(bender, gain=1.01 * limit)
    TemperatureObserver(bender, gain=0.99 * limit)  # just inside is accepted


def test_limit_is_where_the_discrete_error_map_loses_contraction(bender):
    """At L = limit the multiplier (1 - dt L g_max)/(1 + h dt) equals -1."""
    g = bender.angle_temperature_slope()
    lim = observer_gain_limit(bender)
    mult = (1 - bender.dt * lim * g) / (1 + bender.thermal.h * bender.dt)
    np.testing.assert_allclose(mult, -1.0, rtol=1e-12)


def test_reset_restores_initial_state(bender):
    obs = TemperatureObserver(bender, gain=1.0, initial_temperature=300.0)
    for _ in range(5):
        obs.update(0.3, 5.0)
    assert obs.temperature != 300.0
    obs.reset()
    assert obs.temperature == 300.0 and obs.state.martensite_rate == 0.0


def test_observability_limit_inside_the_band_and_the_heat_balance_fallback(bender):
    """Martensite below A_s: the angle does not depend on T. A constant angle mismatch dtheta
    drives the plain observer to T_ss + L dtheta / h (closed form of 0 = -h (T - T_ss) + L dtheta);
    with the observability weight it follows the heat-balance recursion from the current alone,
    T_{k+1} = (T_k + dt (h T_inf + gamma u^2)) / (1 + h dt), to round-off."""
    hb = bender.thermal
    u = hb.current_for_temperature(315.0)  # T_ss = 315 K, below A_s at the bias stress
    gain, offset = 0.5, 2.0  # K/(s deg), deg
    plain = TemperatureObserver(bender, gain=gain, initial_temperature=300.0)
    gated = TemperatureObserver(bender, gain=gain, initial_temperature=300.0, observability_slope=0.05)
    assert gated.local_slope() == 0.0
    theta0 = plain.state.angle
    temp = 300.0
    for _ in range(int(20.0 / bender.dt)):  # 20 s = 15 time constants 1/h
        plain.update(u, theta0 + offset)
        gated.update(u, theta0 + offset)
        temp = (temp + bender.dt * (hb.h * hb.T_inf + hb.gamma * u * u)) / (1 + hb.h * bender.dt)
    assert plain.state.angle == pytest.approx(theta0, abs=1e-12)  # still in the band
    assert plain.temperature == pytest.approx(315.0 + gain * offset / hb.h, abs=0.05)
    assert gated.temperature == pytest.approx(temp, abs=1e-9)
    assert temp == pytest.approx(315.0, abs=0.01)


def test_observability_weight_passes_the_correction_in_the_transformation_range(bender):
    """Heating through the transformation the local slope g >> g_0: the weight g / (g + g_0)
    is near 1 and both observers agree closely."""
    plain = TemperatureObserver(bender, gain=0.5, initial_temperature=bender.thermal.T_inf)
    gated = TemperatureObserver(bender, gain=0.5, initial_temperature=bender.thermal.T_inf,
                                observability_slope=0.05)  # fmt: skip
    plant = bender.initial_state()
    for _ in range(int(8.0 / bender.dt)):
        theta, plant = bender.step(0.31, plant)
        plain.update(0.31, theta)
        gated.update(0.31, theta)
    assert 5.0 < plant.angle < 55.0  # inside the transformation
    g = gated.local_slope()
    assert g / (g + 0.05) > 0.9
    assert abs(gated.temperature - plain.temperature) < 0.5
    assert abs(gated.temperature - plant.temperature) < 0.5
    with pytest.raises(ParameterError, match="observability_slope"):
        TemperatureObserver(bender, gain=0.5, observability_slope=0.0)


def band_hold_run(gain=2.0):
    """The generated experiment held in the reversal band after a current drop.

    Hidden plant, noisy sensor (0.1 deg), nominal = datasheet, 8 x 8 grid, 50 Hz, the
    observer at half the rate: 20 s at 0.33 A, then 0.30 A; the last 5 s of 45 averaged.
    Returns the plain and the weighted observer's mean (T_o - T [K], y - theta_o [deg]), the
    heat-balance offset gamma_bar u^2/h_bar - gamma u^2/h [K] and the nominal thermal
    parameters. ``tools/numbers_sma.py`` quotes this run in docs/sma-bender.md.
    """
    from hemkit.bender import make_experiment

    ex = make_experiment(grid=GridParams(8, 8), seed=1, sample_rate=50.0)
    nom = ex.nominal.thermal
    nb = ex.nominal.with_dt(2 * ex.dt)
    obs = {"plain": TemperatureObserver(nb, gain=gain),
           "weighted": TemperatureObserver(nb, gain=gain, observability_slope=0.1)}  # fmt: skip
    plant, u_lo = ex.plant.initial_state(), 0.30
    rng = np.random.default_rng(0)
    res = {k: [] for k in obs}
    for k in range(int(45.0 / nb.dt)):
        u = 0.33 if k * nb.dt < 20.0 else u_lo
        for _ in range(2):
            _, plant = ex.plant.step(u, plant)
        y = plant.angle + 0.1 * rng.standard_normal()
        for name, o in obs.items():
            o.update(u, y)
            if k * nb.dt >= 40.0:
                res[name].append((o.state.temperature - plant.temperature, y - o.state.angle))
    plain, weighted = (np.mean(res[k], axis=0) for k in obs)
    hb_offset = nom.gamma * u_lo**2 / nom.h - ex.true_thermal.gamma * u_lo**2 / ex.true_thermal.h
    return plain, weighted, hb_offset, nom


def test_fallback_removes_the_band_offset_on_the_generated_experiment():
    """Hidden plant, noisy sensor, nominal = datasheet: hold in the reversal band after a current drop.

    The plain observer settles LΔθ/h̄ below the heat-balance fixed point (Δθ = θ - θ_o, the
    nominal's different phase history); the weighted one sits at the heat-balance offset
    γ̄u²/h̄ - γu²/h of the nominal parameters (examples/bender_observer_band.py, 16 x 16).
    """
    gain = 2.0
    plain, weighted, hb_offset, nom = band_hold_run(gain)
    assert abs(plain[1]) > 0.1  # an angle mismatch the band hides from the observer
    assert abs(plain[0] - (hb_offset + gain * plain[1] / nom.h)) < 0.1
    assert abs(weighted[0] - hb_offset) < 0.05
    assert abs(plain[0] - hb_offset) > 5 * abs(weighted[0] - hb_offset)
