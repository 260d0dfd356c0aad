"""The SMA bender's heat balance, its experiment's noise and the Laplace estimate (issue 22).

Closed forms: the steady state T_inf + gamma u^2 / h and its inverse, the step response of
the discrete heat balance T_k = T_ss + (T_inf - T_ss) / (1 + h dt)^k, one step with latent heat
by hand; the generated thermocouple and angle noise against their settings (chi-square
bounds); the Laplace posterior's noise variance RSS / (n - 3), its AR(1) inflation and its
97.5 % quantile, with the Jacobian by independent central differences; the lag-1
autocorrelation it reports recovers a known AR(1) coefficient of either sign, pairs samples
within a record only, and a negative one does not narrow the intervals.
"""

import math

import numpy as np
import pytest
from scipy import stats

import hemkit as hk
from hemkit.bender import (
    HeatBalance,
    ThermalData,
    estimate_heat_balance,
    heat_balance_temperature,
    make_experiment,
    thermal_residuals,
)

from .tolerances import CLOSED_FORM

HB = HeatBalance(h=0.35, H=12.0, gamma=180.0, T_inf=295.0)  # h != 1, H != 0: every term matters


def test_steady_state_current_and_temperature_are_inverse_closed_forms():
    t_ss = HB.steady_temperature(0.3)
    np.testing.assert_allclose(t_ss, 295.0 + 180.0 * 0.09 / 0.35, **CLOSED_FORM)
    np.testing.assert_allclose(HB.current_for_temperature(t_ss), 0.3, **CLOSED_FORM)
    np.testing.assert_allclose(
        HB.current_for_temperature(340.0), math.sqrt(0.35 * 45.0 / 180.0), **CLOSED_FORM
    )


def test_heat_balance_step_with_latent_heat_by_hand():
    """(T + dt (h T_inf + gamma u^2 + L e) + H dX) / (1 + h dt) with dX = -0.02 (reverse transformation)."""
    got = HB.advance(310.0, 0.4, -0.02, 0.05, extra_rate=1.5)
    want = (310.0 + 0.05 * (0.35 * 295.0 + 180.0 * 0.16 + 1.5) + 12.0 * -0.02) / (1.0 + 0.35 * 0.05)
    np.testing.assert_allclose(got, want, **CLOSED_FORM)


def _data(n=400, dt=0.05, current=0.3, dm=None, temperature=None):
    u = np.full(n, current)
    dmv = np.zeros(n) if dm is None else dm
    temp = np.zeros(n) if temperature is None else temperature
    return ThermalData(dt, u, temp, dmv, 295.0)


def test_estimator_recursion_is_the_discrete_step_response():
    d = _data()
    q = (HB.h, HB.H, HB.gamma)
    t_ss = HB.steady_temperature(0.3)
    k = np.arange(d.current.size)
    want = t_ss + (295.0 - t_ss) / (1.0 + HB.h * d.dt) ** k
    np.testing.assert_allclose(heat_balance_temperature(q, d), want, rtol=1e-13)


def test_estimator_recursion_with_latent_heat_matches_the_plant_step():
    n = 60
    dm = -0.01 * np.exp(-(((np.arange(n) - 30) / 8.0) ** 2))
    d = _data(n=n, dm=dm, current=0.0)
    d.current[10:] = 0.45
    temps = [295.0]
    for k in range(1, n):
        temps.append(HB.advance(temps[-1], d.current[k], dm[k], d.dt))
    np.testing.assert_allclose(heat_balance_temperature((HB.h, HB.H, HB.gamma), d), temps, rtol=1e-13)


def test_generated_records_carry_each_sensors_own_noise():
    """Thermocouple sd 0.3 K, angle sd 0.1 deg (unequal): sample sds within 5 % (3000 samples).

    The relative standard error of a sample sd is 1/sqrt(2 n) = 1.3 %.
    """
    exp = make_experiment(grid=hk.GridParams(8, 8), seed=3, temperature_noise_std=0.3, angle_noise_std=0.1)
    rec = exp.thermal_record(current=0.32, heat_time=15.0, cool_time=15.0)
    truth = exp.plant.simulate(np.r_[np.full(1500, 0.32), np.zeros(1500)])  # the hidden plant, noise-free
    dt_noise = rec.temperature - truth.temperature
    da_noise = rec.angle - truth.angle
    assert dt_noise.size == 3001
    assert abs(dt_noise.std(ddof=1) / 0.3 - 1.0) < 0.05
    assert abs(da_noise.std(ddof=1) / 0.1 - 1.0) < 0.05
    assert abs(dt_noise.mean()) < 4 * 0.3 / math.sqrt(3000)


@pytest.fixture(scope="module")
def laplace():
    """An exactly known heat balance + AR(1) noise (rho 0.4): the Laplace estimate and its inputs."""
    n, dt = 1500, 0.05
    rng = np.random.default_rng(17)
    u = np.where((np.arange(n) // 300) % 2 == 0, 0.35, 0.05)
    dm = -0.004 * np.sin(np.arange(n) / 40.0)
    d0 = ThermalData(dt, u, np.zeros(n), dm, 295.0)
    q_true = np.array([HB.h, HB.H, HB.gamma])
    e = rng.standard_normal(n)
    noise = np.empty(n)
    noise[0] = e[0]
    for k in range(1, n):
        noise[k] = 0.4 * noise[k - 1] + e[k]
    data = ThermalData(dt, u, heat_balance_temperature(q_true, d0) + 0.2 * noise, dm, 295.0)
    post = estimate_heat_balance(data, q_true * np.array([1.2, 0.8, 1.1]), sampler="laplace")
    return data, post


def test_laplace_noise_variance_has_three_degrees_of_freedom(laplace):
    data, post = laplace
    r = thermal_residuals(post.mean, data)
    np.testing.assert_allclose(post.noise_std**2, (r @ r) / (r.size - 3), rtol=1e-8)


def test_laplace_covariance_is_inflated_by_the_ar1_factor(laplace):
    data, post = laplace
    r = thermal_residuals(post.mean, data)
    rho = float(r[1:] @ r[:-1]) / float(r @ r)
    assert 0.3 < rho < 0.5
    np.testing.assert_allclose(post.residual_autocorrelation, rho, rtol=1e-8)
    jac = np.empty((r.size, 3))
    for k in range(3):
        h = 1e-5 * post.mean[k]
        qp, qm = post.mean.copy(), post.mean.copy()
        qp[k] += h
        qm[k] -= h
        jac[:, k] = (thermal_residuals(qp, data) - thermal_residuals(qm, data)) / (2 * h)
    s2 = (r @ r) / (r.size - 3)
    cov = (1 + rho) / (1 - rho) * s2 * np.linalg.inv(jac.T @ jac)
    np.testing.assert_allclose(post.cov, cov, rtol=1e-4)


def test_laplace_interval_uses_the_two_sided_quantile(laplace):
    _, post = laplace
    half = stats.norm.ppf(0.975) * np.sqrt(np.diag(post.cov))
    np.testing.assert_allclose(
        post.interval, np.column_stack([post.mean - half, post.mean + half]), rtol=1e-12
    )


def test_wire_heat_balance_from_the_lumped_wire_equation():
    """h = 4 h_c / (rho c D), H = L / c, gamma = rho_e / (rho c A^2), A = pi D^2 / 4."""
    from hemkit.bender import wire_heat_balance

    d, rho, c, lat, rho_e, hc = 2.0e-4, 6450.0, 837.0, 24.2e3, 8e-7, 150.0
    hb = wire_heat_balance(diameter=d, density=rho, specific_heat=c, latent_heat=lat, resistivity=rho_e,
                           film_coefficient=hc, ambient_temperature=300.0)  # fmt: skip
    area = math.pi * d * d / 4
    np.testing.assert_allclose([hb.h, hb.H, hb.gamma, hb.T_inf],
                               [4 * hc / (rho * c * d), lat / c, rho_e / (rho * c * area**2), 300.0],
                               rtol=1e-13)  # fmt: skip


def test_references_are_the_closed_forms():
    from hemkit.bender import sine_reference, square_reference

    t = np.linspace(0.0, 12.0, 61)
    y, dy = sine_reference(0.2, low=12.0, high=44.0)(t)
    w = 2 * math.pi * 0.2
    np.testing.assert_allclose(y, 28.0 - 16.0 * np.cos(w * t), rtol=1e-14)
    np.testing.assert_allclose(dy, 16.0 * w * np.sin(w * t), rtol=1e-13, atol=1e-13)
    y, dy = square_reference(0.1, low=12.0, high=44.0)(np.array([0.0, 4.9, 5.1, 9.9, 10.1, 14.9, 15.1]))
    np.testing.assert_array_equal(y, [12.0, 12.0, 44.0, 44.0, 12.0, 12.0, 44.0])
    np.testing.assert_array_equal(dy, np.zeros(7))


def test_thermal_sum_of_squares_is_the_residual_norm(laplace):
    from hemkit.bender import thermal_sum_of_squares

    data, post = laplace
    r = thermal_residuals(post.mean, data)
    np.testing.assert_allclose(thermal_sum_of_squares(post.mean, data), r @ r, rtol=1e-14)
    assert thermal_sum_of_squares([-1.0, 1.0, 1.0], data) == math.inf


def test_closed_loop_measurement_noise_is_the_angle_sensors_and_independent_of_the_thermocouple():
    """run(): measured - true angle has sd angle_noise_std (7.5 % bound on 1001 samples: 3.4 se)."""
    from hemkit.bender import sine_reference
    from hemkit.controllers import PIController

    exp = make_experiment(grid=hk.GridParams(8, 8), seed=5, temperature_noise_std=0.3, angle_noise_std=0.15)
    c = PIController(kp=0.002, ki=0.001, output_max=exp.settings.current_max)
    resp = exp.run(c, sine_reference(0.1), 10.0)
    noise = resp.measured_angle - resp.angle
    assert noise.size == 1001
    assert abs(noise.std(ddof=1) / 0.15 - 1.0) < 0.075
    assert abs(noise.mean()) < 4 * 0.15 / math.sqrt(noise.size)
    rec = exp.thermal_record(current=0.32, heat_time=10.0, cool_time=10.0)
    truth = exp.plant.simulate(np.r_[np.full(1000, 0.32), np.zeros(1000)])
    dt_noise, da_noise = rec.temperature - truth.temperature, rec.angle - truth.angle
    assert abs(np.corrcoef(dt_noise, da_noise)[0, 1]) < 4 / math.sqrt(dt_noise.size)


def test_hac_covariance_is_the_newey_west_sandwich(laplace):
    """covariance='hac' equals a hand-written Bartlett double sum over lags <= ceil(1/(h dt)).

    Naive reference: finite-difference Jacobian, scores J_k r_k, an explicit loop over lags.
    On AR(1) noise with rho = 0.4 its variances exceed the white-noise ones (> 1.5 here; the
    long-run ratio is at most (1 + rho)/(1 - rho) = 2.33, and the Bartlett estimate over
    L = 58 lags of 1500 samples scatters about it); on white noise they do not (next test).
    """
    data, _ = laplace
    q_true = np.array([HB.h, HB.H, HB.gamma])
    start = q_true * np.array([1.2, 0.8, 1.1])
    post = estimate_heat_balance(data, start, sampler="laplace", covariance="hac")
    r = thermal_residuals(post.mean, data)
    jac = _fd_jacobian(post.mean, data)
    lags = math.ceil(1.0 / (post.mean[0] * data.dt))
    omega = np.zeros((3, 3))
    for i in range(r.size):  # row i of the double sum, its lags |i - j| <= L at once
        j = np.arange(max(0, i - lags), min(r.size, i + lags + 1))
        w = (1 - np.abs(i - j) / (lags + 1)) * r[i] * r[j]
        omega += np.outer(jac[i], w @ jac[j])
    a_inv = np.linalg.inv(jac.T @ jac)
    np.testing.assert_allclose(post.cov, a_inv @ omega @ a_inv, rtol=1e-4)
    ratio = np.diag(post.cov) / np.diag((r @ r) / (r.size - 3) * a_inv)
    assert (ratio > 1.5).all(), ratio
    with pytest.raises(hk.ParameterError, match="unknown covariance"):
        estimate_heat_balance(data, q_true, sampler="laplace", covariance="bartlett")


def test_hac_covariance_stays_near_the_white_one_on_white_noise():
    data, q_true = _ar1_record(0.0, 1500, seed=5)  # white noise of sd 0.2 K
    hac = estimate_heat_balance(data, q_true, sampler="laplace", covariance="hac")
    white = estimate_heat_balance(data, q_true, sampler="laplace")
    ratio = np.diag(hac.cov) / np.diag(white.cov) * white.likelihood_inflation
    assert (ratio > 0.6).all() and (ratio < 1.5).all(), ratio


def _ar1_record(phi, n, seed, std=0.2):
    """A record of the exactly known heat balance plus AR(1) noise e_k = phi e_{k-1} + w_k."""
    dt = 0.05
    u = np.where((np.arange(n) // 300) % 2 == 0, 0.35, 0.05)
    dm = -0.004 * np.sin(np.arange(n) / 40.0)
    w = np.random.default_rng(seed).standard_normal(n)
    e = np.empty(n)
    e[0] = w[0] / math.sqrt(1 - phi * phi)  # stationary start
    for k in range(1, n):
        e[k] = phi * e[k - 1] + w[k]
    q_true = np.array([HB.h, HB.H, HB.gamma])
    clean = heat_balance_temperature(q_true, ThermalData(dt, u, np.zeros(n), dm, 295.0))
    return ThermalData(dt, u, clean + std * e, dm, 295.0), q_true


def _fd_jacobian(q, data):
    """d(residuals)/d(h, H, gamma) at ``q`` by central differences (relative step 1e-5)."""
    jac = np.empty((data.temperature.size, 3))
    for k in range(3):
        h = 1e-5 * q[k]
        qp, qm = q.copy(), q.copy()
        qp[k] += h
        qm[k] -= h
        jac[:, k] = (thermal_residuals(qp, data) - thermal_residuals(qm, data)) / (2 * h)
    return jac


def _white_covariance(post, data):
    """s^2 (J^T J)^-1 at the estimate, J by central differences (independent of the estimator)."""
    r = thermal_residuals(post.mean, data)
    jac = _fd_jacobian(post.mean, data)
    return (r @ r) / (r.size - 3) * np.linalg.inv(jac.T @ jac)


def test_negative_lag1_autocorrelation_is_reported_and_does_not_narrow_the_intervals():
    # AR(1) with phi = -0.3, n = 3000: the estimate's sd is sqrt((1 - phi^2)/n) = 0.017
    data, q_true = _ar1_record(-0.3, 3000, seed=23)
    post = estimate_heat_balance(data, q_true * np.array([1.2, 0.8, 1.1]), sampler="laplace")
    assert -0.36 < post.residual_autocorrelation < -0.24
    assert post.likelihood_inflation == 1.0  # (1 + rho)/(1 - rho) = 0.54 would narrow them
    np.testing.assert_allclose(post.cov, _white_covariance(post, data), rtol=1e-4)


def test_lag1_autocorrelation_of_white_noise_is_small_but_not_clipped_to_zero():
    data, q_true = _ar1_record(0.0, 1500, seed=9)  # its estimate is negative (-0.03)
    post = estimate_heat_balance(data, q_true, sampler="laplace")
    r = thermal_residuals(post.mean, data)
    rho = float(r[1:] @ r[:-1]) / float(r @ r)  # by hand, one record
    assert rho != 0.0 and abs(rho) < 4 / math.sqrt(r.size)
    np.testing.assert_allclose(post.residual_autocorrelation, rho, rtol=1e-8)
    plus = max(rho, 0.0)
    np.testing.assert_allclose(post.likelihood_inflation, (1 + plus) / (1 - plus), rtol=1e-12)


def test_lag1_autocorrelation_pairs_samples_within_each_record_only():
    # two independent records whose boundary samples (last of the first, first of the second)
    # carry the same large error: an end-to-end sum would count that pair
    a, q_true = _ar1_record(0.4, 1500, seed=31)
    b, _ = _ar1_record(0.4, 1500, seed=32)
    a.temperature[-1] += 3.0
    b.temperature[0] += 3.0
    post = estimate_heat_balance([a, b], q_true, sampler="laplace")
    ra, rb = thermal_residuals(post.mean, a), thermal_residuals(post.mean, b)
    den = ra @ ra + rb @ rb
    within = (ra[1:] @ ra[:-1] + rb[1:] @ rb[:-1]) / den
    end_to_end = within + ra[-1] * rb[0] / den
    assert end_to_end - within > 0.05  # the boundary pair matters here
    np.testing.assert_allclose(post.residual_autocorrelation, within, rtol=1e-8)
    assert 0.3 < within < 0.5
