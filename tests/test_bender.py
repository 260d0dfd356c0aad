"""SMA bender: heat balance, geometry, inverse, experiment generator, estimation, SMC bounds."""

import dataclasses
import doctest
import importlib
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit import GridParams, ParameterError
from hemkit.bender import (
    BenderExperiment,
    ExperimentSettings,
    HeatBalance,
    SmaBender,
    estimate_heat_balance,
    fit_heat_balance,
    list_bender_presets,
    load_bender_preset,
    make_experiment,
    prepare_thermal_data,
    sine_reference,
    square_reference,
    thermal_sum_of_squares,
    tracking_metrics,
)
from hemkit.controllers import BenderSlidingModeController, PIController, TemperatureObserver

from .tolerances import HEAT_BALANCE_IDENTITY

G8 = GridParams(8, 8)


@pytest.fixture(scope="module")
def bender():
    return SmaBender.from_preset(grid=G8, dt=0.02)


def test_preset_and_wire_derivation():
    assert "niti_bender_illustrative" in list_bender_presets()
    p = load_bender_preset()
    hb = p["thermal"]
    d = p["geometry"].wire_diameter
    area = math.pi * d * d / 4
    w = p["raw"]["wire"]
    assert_allclose(hb.h, 4 * w["film_coefficient"] / (w["density"] * w["specific_heat"] * d), rtol=1e-14)
    # one latent heat per material: the SMA model's T0 eps_T s per unit mass, over c
    mat = hk.load_preset("sma_niti_illustrative").material
    latent = mat.reference_temperature * mat.transformation_strain * mat.stress_temperature_slope
    assert_allclose(hb.H, latent / w["density"] / w["specific_heat"], rtol=1e-14)
    assert 18.0 < hb.H < 20.0  # 15.9 J/g / 837 J/(kg K) = 19.0 K
    sma = hk.ShapeMemoryAlloy.from_preset(grid=G8)
    th = hk.ThermalShapeMemoryAlloy(sma, hk.SmaThermalParams(1.0, 1.0, 293.0))
    assert_allclose(hb.H, th.latent_heat_rise, rtol=1e-12)  # the bender and the model agree
    assert_allclose(hb.gamma, w["resistivity"] / (w["density"] * w["specific_heat"] * area**2), rtol=1e-14)


def test_preset_rejects_unknown_keys(tmp_path):
    f = tmp_path / "b.toml"
    f.write_text('[bender]\nsma_preset = "sma_niti_illustrative"\nfoo = 1\n[geometry]\n[wire]\n')
    with pytest.raises(ParameterError, match="foo"):
        load_bender_preset(f)


def test_heat_balance_validation():
    with pytest.raises(ParameterError, match="h"):
        HeatBalance(h=-1.0, H=1.0, gamma=1.0, T_inf=293.0)
    hb = HeatBalance(h=0.5, H=10.0, gamma=400.0, T_inf=293.0)
    assert_allclose(hb.steady_temperature(hb.current_for_temperature(330.0)), 330.0, rtol=1e-14)
    with pytest.raises(ParameterError, match="below T_inf"):
        hb.current_for_temperature(280.0)


def test_steady_state_under_constant_current(bender):
    """Below A_s (no phase change) the temperature settles at T_inf + gamma u^2 / h."""
    hb = bender.thermal
    u = 0.2
    assert hb.steady_temperature(u) < 330.0  # below the reverse transformation at 100 MPa
    r = bender.simulate(np.full(int(40 / bender.dt), u))
    assert_allclose(r.temperature[-1], hb.T_inf + hb.gamma * u * u / hb.h, rtol=0, atol=1e-6)
    assert np.ptp(r.martensite) < 1e-9  # no phase change (m = the grid's density mass throughout)


def test_steady_state_after_full_transformation(bender):
    """Through the transformation, once x_M stops changing the same steady state holds."""
    hb = bender.thermal
    u = 0.36
    r = bender.simulate(np.full(int(40 / bender.dt), u))
    assert r.martensite[-1] < 1e-3 * r.martensite[0]
    assert_allclose(r.temperature[-1], hb.steady_temperature(u), atol=1e-3)
    assert r.angle[-1] > 55.0


def test_heating_and_cooling_time_constants(bender):
    """63.2 % of the step is reached after 1/h (up to the O(h dt) of implicit Euler)."""
    hb = bender.thermal
    u = 0.2
    dt = bender.dt
    n = int(20 / dt)
    r = bender.simulate(np.full(n, u))
    rise = (r.temperature - hb.T_inf) / (hb.steady_temperature(u) - hb.T_inf)
    t63 = r.timepts[np.argmax(rise >= 1 - math.exp(-1))]
    assert abs(t63 - 1 / hb.h) <= hb.h * dt / hb.h + dt  # (1 + h dt/2)/h within a step
    cool = bender.simulate(np.zeros(n), initial_state=r.final_state)
    fall = (cool.temperature - hb.T_inf) / (cool.temperature[0] - hb.T_inf)
    t37 = cool.timepts[np.argmax(fall <= math.exp(-1))]
    assert abs(t37 - 1 / hb.h) <= 2 * dt


def test_discrete_energy_balance_through_transformation(bender):
    """T_{k+1}(1 + h dt) - T_k = dt (h T_inf + gamma u^2) + H (m_{k+1} - m_k) every step."""
    hb = bender.thermal
    dt = bender.dt
    u = np.r_[np.full(300, 0.35), np.zeros(300)]
    r = bender.simulate(u)
    lhs = r.temperature[1:] * (1 + hb.h * dt) - r.temperature[:-1]
    rhs = dt * (hb.h * hb.T_inf + hb.gamma * u**2) + hb.H * np.diff(r.martensite)
    assert np.ptp(r.martensite) > 0.9  # the run does transform
    assert_allclose(lhs, rhs, **HEAT_BALANCE_IDENTITY)


def test_geometry_stress_and_angle_consistent(bender):
    g = bender.geometry
    s = bender.initial_state()
    assert_allclose(s.stress, g.stress_at_angle(s.angle), rtol=1e-12)
    lo, hi = bender.angle_range()
    # full austenite: eps = sigma/E_A (density mass ~ 1), sigma = sigma_b + k (eps_0 - eps)
    e_a = bender.model.material.austenite_modulus
    mass = bender.model.weights.sum()
    k = g.stress_stiffness
    sigma = (g.bias_stress + k * g.zero_angle_strain) / (1 + k * mass / e_a)
    assert_allclose(hi, np.degrees(g.lever * (g.zero_angle_strain - sigma * mass / e_a)), rtol=1e-12)
    assert lo < 10.0 and hi > 50.0  # the seed's 10-50 deg references are reachable


def test_negative_current_rejected(bender):
    s = bender.initial_state()
    with pytest.raises(ParameterError, match="current must be >= 0"):
        bender.step(-0.01, s)
    with pytest.raises(ParameterError, match=r"currents\[1\]"):
        bender.simulate([0.1, -0.2])


def test_unreachable_reference_rejected(bender):
    lo, hi = bender.angle_range()
    with pytest.raises(ParameterError, match="unreachable"):
        bender.check_reference([10.0, hi + 1.0])
    ex = BenderExperiment(bender, ExperimentSettings(sample_rate=1 / bender.dt), seed=0)
    pi = PIController(kp=0.01, ki=0.01, output_max=0.45)
    with pytest.raises(ParameterError, match="unreachable"):
        ex.run(pi, lambda t: (np.full(t.size, hi + 5.0), np.zeros(t.size)), 1.0)


def test_controller_current_outside_limits_rejected(bender):
    ex = BenderExperiment(bender, ExperimentSettings(sample_rate=1 / bender.dt), seed=0)

    class Bad:
        def reset(self):
            pass

        def step(self, t, reference, measurement):
            return -0.1, {}

    with pytest.raises(ParameterError, match="controller returned current"):
        ex.run(Bad(), sine_reference(0.1), 0.5)


def test_temperature_inverse_hits_the_angle(bender):
    s = bender.initial_state()
    for _ in range(int(3.0 / bender.dt)):  # heat into the transformation
        _, s = bender.step(0.33, s)
    target = s.angle + 3.0
    t_d, reached = bender.temperature_for_angle(target, s)
    assert reached
    theta, _ = bender.step_temperature(t_d, s)
    assert abs(theta - target) < 0.3


def test_experiment_hides_true_parameters_and_is_seeded():
    a = make_experiment(grid=G8, seed=4, sample_rate=50.0)
    b = make_experiment(grid=G8, seed=4, sample_rate=50.0)
    assert not np.allclose(a.true_thermal.as_array(), a.nominal.thermal.as_array())
    assert_allclose(a.true_thermal.as_array(), b.true_thermal.as_array(), rtol=0)
    t0 = a.nominal.model.material.reference_temperature
    assert a.plant.model.material.reference_temperature == t0 + a.settings.reference_temperature_error
    r1 = a.thermal_record(heat_time=2.0, cool_time=1.0)
    r2 = b.thermal_record(heat_time=2.0, cool_time=1.0)
    assert_allclose(r1.temperature, r2.temperature, rtol=0)
    assert np.std(r1.temperature - r1.temperature.mean()) > 0


def test_sum_of_squares_minimal_at_truth_without_noise():
    ex = make_experiment(grid=G8, seed=2, sample_rate=50.0, temperature_noise_std=0.0)
    d = prepare_thermal_data(ex.thermal_record(heat_time=6.0, cool_time=6.0), ex.nominal, oracle=True)
    q = ex.true_thermal.as_array()
    assert thermal_sum_of_squares(q, d) < 1e-16
    assert thermal_sum_of_squares(q * [1.02, 1, 1], d) > 1.0
    assert thermal_sum_of_squares(-q, d) == math.inf


@pytest.fixture(scope="module")
def repeated_posteriors():
    """Ten generated experiments, each estimated from its heating/cooling record (oracle F)."""
    out = []
    for seed in range(10):
        ex = make_experiment(grid=G8, seed=seed, sample_rate=50.0)
        d = prepare_thermal_data(ex.thermal_record(heat_time=6.0, cool_time=6.0), ex.nominal, oracle=True)
        out.append((ex, estimate_heat_balance(d, ex.nominal.thermal.as_array(), n_samples=2000, seed=seed)))
    return out


def test_interval_coverage_in_repeated_experiments(repeated_posteriors):
    """With an exact estimation model the 95 % intervals cover the truth ~95 % of the time.

    P(X <= 6) for X ~ Binomial(10, 0.95) is 1e-3: a failure means the intervals are too narrow.
    """
    cov = np.array([post.covers(ex.true_thermal.as_array()) for ex, post in repeated_posteriors])
    assert (cov.sum(axis=0) >= 7).all(), cov.sum(axis=0)
    assert all(
        0.2 < post.noise_std / ex.settings.temperature_noise_std < 1.5 for ex, post in repeated_posteriors
    )


def test_dram_agrees_with_laplace(repeated_posteriors):
    """The sampler's chain (calibration's DRAM) and the Gaussian approximation agree here."""
    ex, post = repeated_posteriors[3]
    assert post.method == "dram" and post.samples.shape == (1600, 3)
    d = prepare_thermal_data(ex.thermal_record(heat_time=6.0, cool_time=6.0), ex.nominal, oracle=True)
    lap = estimate_heat_balance(d, ex.nominal.thermal.as_array(), sampler="laplace")
    sd = np.sqrt(np.diag(lap.cov))
    assert (np.abs(post.mean - lap.mean) < 0.5 * sd).all()
    assert_allclose(np.diff(post.interval, axis=1)[:, 0], np.diff(lap.interval, axis=1)[:, 0], rtol=0.3)
    with pytest.raises(ParameterError, match="unknown sampler"):
        estimate_heat_balance(d, ex.nominal.thermal.as_array(), sampler="mcmc")


def _smc(ex, post, uncertainty, every=2):
    nb = ex.nominal.with_dt(ex.dt * every)
    obs = TemperatureObserver(nb, gain=1.0, thermal=post.heat_balance(ex.nominal.thermal.T_inf))
    return BenderSlidingModeController(
        obs, uncertainty, lam=4.0, eta=1.0, current_max=ex.settings.current_max
    )


def test_bound_covers_true_uncertain_term_when_intervals_cover(repeated_posteriors):
    """The analytic bound of (4.27) dominates the true term whenever |q - q_bar| <= Delta."""
    ex, post = repeated_posteriors[0]
    delta = np.abs(ex.true_thermal.as_array() - post.mean) * 1.0001
    r = ex.run(_smc(ex, post, delta), sine_reference(0.1), 4.0, control_every=2)
    m = tracking_metrics(r, t_start=0.0)
    assert m.bound_exceeded == 0.0
    smaller = ex.run(_smc(ex, post, 0.5 * delta), sine_reference(0.1), 4.0, control_every=2)
    assert tracking_metrics(smaller, t_start=0.0).bound_exceeded > 0.0


def test_controller_reset_reproducible(repeated_posteriors):
    ex, post = repeated_posteriors[1]
    smc = _smc(ex, post, post.half_widths)
    a = ex.run(smc, square_reference(0.5), 2.0, control_every=2)
    b = ex.run(smc, square_reference(0.5), 2.0, control_every=2)
    assert_allclose(a.current, b.current, rtol=0, atol=0)
    assert_allclose(a.info["surface"], b.info["surface"], rtol=0, atol=0, equal_nan=True)
    with pytest.raises(ParameterError, match="observer steps"):
        ex.run(smc, square_reference(0.5), 0.2, control_every=1)


def test_smc_rejects_unreachable_reference_and_bad_bounds(repeated_posteriors):
    ex, post = repeated_posteriors[0]
    smc = _smc(ex, post, post.half_widths)
    hi = ex.nominal.angle_range()[1]
    with pytest.raises(ParameterError, match="unreachable"):
        smc.step(0.0, (hi + 1.0, 0.0), 0.0)
    with pytest.raises(ParameterError, match="Dgamma"):
        _smc(ex, post, [0.0, 0.0, 2 * post.mean[2]])
    with pytest.raises(ParameterError, match="three values"):
        _smc(ex, post, [0.0, -1.0, 0.0])


def test_metrics_overshoot_of_square_wave():
    t = np.linspace(0, 20, 2001)
    ref = square_reference(0.1)(t)[0]
    y = ref.copy()
    y[(t > 10) & (t < 11)] = 8.5  # 1.5 deg below 10 after the 50 -> 10 edge at 10 s
    from hemkit.bender import BenderResponse

    r = BenderResponse(t, y, t, t, t, np.zeros_like(t), reference=ref, measured_angle=y)
    m = tracking_metrics(r, t_start=3.0)
    assert_allclose(m.overshoot_down, [1.5, 0.0])  # edges at 10 s and 20 s (the last sample)
    assert_allclose(m.overshoot_up, [0.0, 0.0])
    assert math.isnan(m.bound_exceeded)


@pytest.mark.parametrize(
    "name",
    [
        "hemkit.plants.bender",
        "hemkit.plants.bender_params",
        "hemkit.controllers.pi",
        "hemkit.controllers.observer",
    ],
)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    res = doctest.testmod(mod, extraglobs={"np": np}, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0 and res.failed == 0


def test_bender_shim_reexports_every_room():
    """hemkit.bender keeps the old import paths: each name is the object of its new room."""
    import hemkit.bender as shim

    rooms = [
        importlib.import_module(f"hemkit.{m}")
        for m in ("plants.bender", "plants.bender_params", "loops.bender", "calibrate.thermal")
    ]
    homes = {name: room for room in rooms for name in room.__all__}
    assert set(shim.__all__) == set(homes)  # nothing lost, nothing extra
    for name in shim.__all__:
        assert getattr(shim, name) is getattr(homes[name], name), name
    assert hk.plants.SmaBender is shim.SmaBender and hk.loops.make_experiment is shim.make_experiment


def test_plant_uses_the_sma_models_heat_balance(bender):
    """Each plant step (ThermalShapeMemoryAlloy) equals the written-out scheme the observer uses.

    Compared step by step from the same state: over many steps the thermally activated rates
    amplify round-off differences (same arithmetic, other order).
    """
    s = bender.initial_state()
    for u in np.r_[np.full(150, 0.35), np.zeros(100)]:
        _, a = bender.step(u, s)
        _, b = bender.step(u, s, thermal=bender.thermal)
        assert_allclose(
            [a.temperature, a.angle, a.martensite],
            [b.temperature, b.angle, b.martensite],
            rtol=1e-12,
            atol=1e-12,
        )
        s = a
    p = bender.thermal.to_sma_thermal_params()
    assert (p.convection_rate, p.latent_heat_rise, p.joule_coefficient) == (
        bender.thermal.h,
        bender.thermal.H,
        bender.thermal.gamma,
    )
    assert HeatBalance.from_sma_thermal_params(p, 0.0) == bender.thermal


def test_second_heating_only_raises_the_angle():
    """Heat, cool, heat again under the bias stress: twinned martensite formed on cooling carries
    no strain, so the angle cannot dip before it rises (the model without the twinned phase dipped
    0.27 deg here: its M- layers reverted first and lengthened the wire)."""
    b = SmaBender.from_preset(grid=G8, dt=0.05)
    t = 0.05 * np.arange(1801)
    r = b.simulate(np.where((t % 45) < 22.5, 0.3, 0.0)[1:])
    second = r.angle[(t >= 45) & (t < 67.5)]
    assert second[0] - second.min() < 1e-3
    assert second.max() - second[0] > 20.0  # it did actuate
    assert r.martensite[t.searchsorted(45.0)] > 0.5  # and had re-transformed on cooling


def _sign_changes(s):
    s = np.asarray(s)
    sg = np.sign(s[~np.isnan(s) & (s != 0)])
    return int(np.count_nonzero(sg[1:] != sg[:-1]))


SLIDING = {"rate_limited": True, "anti_windup": True, "boundary_layer": 1.0, "angle_integral": 0.5}


def test_rate_limited_desired_temperature_stays_within_the_wires_rates(repeated_posteriors):
    """T_d moves per step by at most h_bar (T_d - T_inf) dt down and (gamma_bar u_max^2 - that) dt up.

    The seed's inverse jumps across the hysteresis band when the square wave turns (contrast).
    """
    ex, post = repeated_posteriors[0]
    nom = post.heat_balance(ex.nominal.thermal.T_inf)
    runs = {}
    for name, opts in (("seed", {}), ("limited", {"rate_limited": True})):
        nb = ex.nominal.with_dt(ex.dt * 2)
        c = BenderSlidingModeController(TemperatureObserver(nb, gain=1.0, thermal=nom),
                                        post.half_widths, lam=4.0, eta=1.0,
                                        current_max=ex.settings.current_max, **opts)  # fmt: skip
        r = ex.run(c, square_reference(0.25), 6.0, control_every=2)
        runs[name] = r.info["desired_temperature"][::2]
    td = runs["limited"]
    dt = 2 * ex.dt
    cool = nom.h * (td[:-1] - nom.T_inf) * dt
    heat = nom.gamma * ex.settings.current_max**2 * dt - cool
    d = np.diff(td)
    assert (d <= heat + 1e-9).all() and (-d <= cool + 1e-9).all()
    assert d.max() > 0.5 * heat.max() and (-d).max() > 0.5 * cool[np.argmax(-d)]  # it does ramp at the rate
    d0 = np.diff(runs["seed"])
    assert np.abs(d0).max() > 3 * max(heat.max(), cool.max())


@pytest.mark.slow
def test_sliding_smc_slides_and_removes_the_steady_state_error():
    """Constant 30 deg on the 16 x 16 grid: s changes sign and |theta - theta_d| <= 0.2 deg at rest.

    The seed's law (no anti-windup, jumps of T_d, integral on the temperature only) settles with
    s of one sign and an angle offset of the nominal-vs-true mismatch (contrast).
    """
    ex = make_experiment(seed=1)
    d = prepare_thermal_data(ex.thermal_record(current=0.35, heat_time=15.0, cool_time=15.0), ex.nominal)
    post = estimate_heat_balance(d, ex.nominal.thermal.as_array(), sampler="laplace")
    nom = post.heat_balance(ex.nominal.thermal.T_inf)
    nb = ex.nominal.with_dt(ex.dt * 4)
    ref = lambda t: (np.full(np.shape(t), 30.0), np.zeros(np.shape(t)))  # noqa: E731
    out = {}
    for name, opts in (("seed", {}), ("sliding", SLIDING)):
        c = BenderSlidingModeController(TemperatureObserver(nb, gain=4.0, thermal=nom),
                                        post.half_widths, lam=4.0, eta=1.0,
                                        current_max=ex.settings.current_max, **opts)  # fmt: skip
        r = ex.run(c, ref, 30.0, control_every=4)
        last = r.timepts >= 25.0
        out[name] = (_sign_changes(r.info["surface"][r.timepts >= 15.0]), np.mean(r.angle[last] - 30.0))
    assert out["sliding"][0] >= 10, out
    assert abs(out["sliding"][1]) <= 0.2, out
    assert out["seed"][0] == 0 and abs(out["seed"][1]) > 0.5, out


def test_angle_sensor_lag_is_a_first_order_filter():
    """ExperimentSettings.angle_lag: the noiseless reading is the implicit-Euler low-pass of theta."""
    from scipy.signal import lfilter

    ex = make_experiment(grid=G8, seed=2, sample_rate=50.0, angle_noise_std=0.0, angle_lag=0.2)
    pi = PIController(kp=0.05, ki=0.02, output_max=ex.settings.current_max, bias=0.3)
    r = ex.run(pi, square_reference(0.25), 4.0)
    a = ex.dt / (0.2 + ex.dt)
    want = lfilter([a], [1.0, a - 1.0], r.angle, zi=[(1 - a) * r.angle[0]])[0]
    assert_allclose(r.measured_angle, want, rtol=0, atol=1e-12)
    assert np.abs(r.measured_angle - r.angle).max() > 1.0  # the lag matters on this run
    ex0 = make_experiment(grid=G8, seed=2, sample_rate=50.0, angle_noise_std=0.0)
    r0 = ex0.run(pi, square_reference(0.25), 4.0)
    assert_allclose(r0.measured_angle, r0.angle, rtol=0, atol=0)
    with pytest.raises(ParameterError, match="angle_lag"):
        make_experiment(grid=G8, angle_lag=-0.1)


def test_phase_step_sees_the_temperature_after_its_latent_heat(bender):
    """The plant's phase step runs at T_{k+1} (what a thermocouple records), not at T*.

    Oracle: the SMA model stepped by hand at (sigma_k, T_{k+1}) gives the plant's fractions;
    at the explicit T* = (T_k + dt (h T_inf + gamma u^2)) / (1 + h dt) it does not.
    """
    hb, dt = bender.thermal, bender.dt
    s = bender.initial_state()
    gaps, worst_at_t, best_at_tstar = [], 0.0, 0.0
    for u in np.r_[np.full(300, 0.35), np.zeros(300)]:
        _, new = bender.step(u, s)
        t_star = (s.temperature + dt * (hb.h * hb.T_inf + hb.gamma * u * u)) / (1 + hb.h * dt)
        x_at_t = bender.model.integrals(bender.model.step((s.stress, new.temperature), s.hem)[1]).sum()
        x_at_star = bender.model.integrals(bender.model.step((s.stress, t_star), s.hem)[1]).sum()
        x_plant = bender.model.integrals(new.hem).sum()
        worst_at_t = max(worst_at_t, abs(x_at_t - x_plant))
        best_at_tstar = max(best_at_tstar, abs(x_at_star - x_plant))
        gaps.append(abs(new.temperature - t_star))
        s = new
    mass = float(bender.model.weights.sum())
    assert max(gaps) > 0.1  # the latent heat of a step moves T by > 0.1 K somewhere
    assert worst_at_t / mass < 1e-9
    assert best_at_tstar / mass > 1e-4


def test_replaying_the_recorded_temperature_gives_the_plants_phase_change():
    """Noise-free record, nominal = true material: prepare_thermal_data's F is the plant's."""
    ex = make_experiment(
        grid=G8, seed=3, sample_rate=50.0, temperature_noise_std=0.0, reference_temperature_error=0.0
    )
    rec = ex.thermal_record(heat_time=6.0, cool_time=6.0)
    d = prepare_thermal_data(rec, ex.nominal, smooth=1, sensitivity=False)
    o = prepare_thermal_data(rec, ex.nominal, oracle=True)
    assert np.abs(o.martensite_change).max() > 0.01  # the record transforms
    assert_allclose(d.martensite_change, o.martensite_change, rtol=0, atol=1e-9)
    given = prepare_thermal_data(rec, ex.nominal, driving_temperature=rec.temperature, sensitivity=False)
    assert_allclose(given.martensite_change, o.martensite_change, rtol=0, atol=1e-9)
    with pytest.raises(ParameterError, match="driving_temperature must have shape"):
        prepare_thermal_data(rec, ex.nominal, driving_temperature=rec.temperature[1:])


def test_fitted_temperature_offset_absorbs_the_wires_T0_error():
    """A T0 error d of the wire: delta = -d is fitted and (h, H, gamma) come out right.

    Noise-free record, so the only error in F is the T0 error; delta = -1 K is a node of the
    sensitivity replays. Without the offset (F taken as exact) H is off by more than 1 %.
    """
    ex = make_experiment(
        grid=G8, seed=4, sample_rate=50.0, temperature_noise_std=0.0, reference_temperature_error=1.0
    )
    rec = ex.thermal_record(heat_time=6.0, cool_time=6.0)
    q0, truth = ex.nominal.thermal.as_array(), ex.true_thermal.as_array()
    fitted = estimate_heat_balance(prepare_thermal_data(rec, ex.nominal, smooth=1), q0, sampler="laplace")
    plain = estimate_heat_balance(
        prepare_thermal_data(rec, ex.nominal, smooth=1, sensitivity=False), q0, sampler="laplace"
    )
    assert plain.temperature_offset is None and fitted.temperature_offset.shape == (3,)
    assert abs(fitted.temperature_offset[0] + 1.0) < 0.05
    assert_allclose(fitted.mean, truth, rtol=2e-3)
    assert abs(plain.mean[1] / truth[1] - 1) > 0.01


def test_two_pass_influence_predicts_how_the_whole_fit_moves_with_the_record():
    """The propagated influence B_2 + D B_1 of fit_heat_balance (a generated regressor) against
    rerunning both passes on a perturbed record.

    The perturbation (+0.3 K on samples 5-14, before the transformation starts; the first pass's
    F is unchanged, checked) reaches the second pass only through the first estimate and the
    second fit itself, so to first order the rerun moves theta_2 by (B_2 + D B_1) eps. The
    second pass's own influence B_2 (the old intervals' assumption that F is known) misses the
    D B_1 part: measured errors 0.43 sd against 0.018 sd with the propagation, for a move of
    up to 1.14 sd (16x16, 25 Hz).
    """
    from hemkit.calibrate import thermal as th

    ex = make_experiment(grid=GridParams(16, 16), seed=3, sample_rate=25.0)
    rec = ex.thermal_record(current=0.35, heat_time=6.0, cool_time=6.0)
    q0 = ex.nominal.thermal.as_array()
    prep = [prepare_thermal_data(rec, ex.nominal)]
    one = estimate_heat_balance(prep, q0, sampler="laplace")
    theta1 = np.r_[one.mean, one.temperature_offset[0]]
    fit = th._least_squares_fit(th._recentred([rec], prep, ex.nominal, theta1), q0, 4)
    new = th._two_pass_influence([rec], prep, ex.nominal, q0, theta1, fit)
    old = th._influence(fit[2])
    eps = np.zeros(rec.temperature.size)
    eps[5:15] = 0.3
    moved = dataclasses.replace(rec, temperature=rec.temperature + eps)
    dm_moved = prepare_thermal_data(moved, ex.nominal).martensite_change
    assert np.abs(dm_moved - prep[0].martensite_change).max() < 1e-12
    post = fit_heat_balance(moved, ex.nominal, q0, sampler="laplace", propagate=False)
    shift = np.r_[post.mean, post.temperature_offset[0]] - (fit[0] + np.r_[0, 0, 0, theta1[3]])
    sd = np.sqrt(np.diag(np.linalg.inv(fit[2].T @ fit[2]) * (fit[1] @ fit[1]) / (fit[1].size - 4)))
    assert np.abs(shift / sd).max() > 0.3  # the perturbation matters
    err_new = np.abs((shift - new @ eps) / sd).max()
    err_old = np.abs((shift - old @ eps) / sd).max()
    assert err_new < 0.04 and err_new < 0.5 * err_old, (err_new, err_old)


@pytest.mark.slow
def test_heat_balance_intervals_cover_in_repeated_experiments_with_the_models_own_F():
    """Issue 23: with F from the nominal HEM (not the plant's) the 95 % intervals still cover.

    30 generated experiments (seeds 100-129 of examples/bender_coverage_study.py: the preset's
    16x16 grid at 100 Hz, one 12 s + 12 s record each, fit_heat_balance). Each parameter must
    be covered in >= 27 of 30: P(>= 27 | true coverage 0.75) = 0.037, so a 75 % method fails
    (before issue 23: 74/52/74 %). These seeds give 28/27/28 with the propagated re-centring
    (27/27/27 without it), at the bound for H; over all 50 seeds of the study the coverage is
    94/90/94 % (docs/sma-bender.md sec. 4).
    """
    covered = np.zeros(3, dtype=int)
    for seed in range(100, 130):
        ex = make_experiment(seed=seed)
        rec = ex.thermal_record(current=0.35, heat_time=12.0, cool_time=12.0)
        post = fit_heat_balance(rec, ex.nominal, ex.nominal.thermal.as_array(), sampler="laplace")
        covered += post.covers(ex.true_thermal.as_array())
    assert (covered >= 27).all(), covered


@pytest.mark.slow
def test_two_pass_fit_recovers_an_offset_between_the_replay_nodes():
    """fit_heat_balance re-centres the replays at the first delta: a 0.6 K T0 error (not a node
    of the +-1 K replays) is recovered, and (h, H, gamma) with it (noise-free record, the
    preset's 16x16 grid at 100 Hz; on an 8x8 grid the lumpy F makes the offset model poor)."""
    ex = make_experiment(seed=4, temperature_noise_std=0.0, reference_temperature_error=0.6)
    rec = ex.thermal_record(heat_time=12.0, cool_time=12.0)
    q0, truth = ex.nominal.thermal.as_array(), ex.true_thermal.as_array()
    post = fit_heat_balance(rec, ex.nominal, q0, smooth=1, sampler="laplace")
    assert abs(post.temperature_offset[0] + 0.6) < 0.03
    assert_allclose(post.mean, truth, rtol=1e-3)
    one = estimate_heat_balance(prepare_thermal_data(rec, ex.nominal, smooth=1), q0, sampler="laplace")
    assert abs(one.temperature_offset[0] + 0.6) > 0.03  # the first pass alone is off between nodes
    assert np.max(np.abs(one.mean / truth - 1)) > np.max(np.abs(post.mean / truth - 1))
