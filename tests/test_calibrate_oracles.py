"""Calibration statistics against exact constants, closed forms and replayed MCMC steps.

* least squares: sigma^2 = RSS / (n - p) and cov = sigma^2 (D^T D)^-1 with D by independent
  central differences; 95 % intervals with the 97.5 % normal quantile;
* diagnostics: split R-hat, the integrated autocorrelation time, posterior summaries and
  acceptance rates as exact numbers on fixed inputs, and tau on AR(1) chains;
* predictions: the band's quantiles and draws without replacement on a known sample;
* DRAM: each stage's accept/reject decision replayed with the sampler's own random stream
  against the closed-form acceptance probabilities (Haario et al. 2006; Tierney & Mira 1999)
  on an asymmetric target, the inverse-gamma noise update with an informative prior, and the
  moments of a long chain on a skewed target within bounds from its effective sample size.
"""

import math

import numpy as np
import pytest
from scipy import stats

from hemkit.calibrate import FitProblem, Record, fit
from hemkit.calibrate.diagnostics import (
    acceptance_rate,
    autocorrelation,
    effective_sample_size,
    integrated_autocorr_time,
    rhat,
    summarize,
)
from hemkit.calibrate.dram import dram
from hemkit.calibrate.predict import predict

from .tolerances import CLOSED_FORM

# ------------------------------------------------------------------ least squares


@pytest.fixture(scope="module")
def lsq():
    """A 3-parameter fit (one nonlinear) on 40 noisy samples: n - p = 37 makes the dof visible."""
    u = 1.8e6 * np.sin(np.linspace(0.0, 4 * np.pi, 40))
    names = ["remanence_polarization", "inverse_susceptibility", "coercive_mean"]
    opts = dict(grid=8, rates="athermal", method="slow_input")
    prob = FitProblem(Record(u, np.zeros(u.size)), "pzt_180deg_smith2005", names, **opts)
    truth = prob.values(prob.z0() + 0.03)
    recs = prob.synthetic_records(truth, 0.01, seed=3)
    res = fit(recs, "pzt_180deg_smith2005", names, **opts)
    return res


def test_lsq_noise_sigma_has_the_n_minus_p_correction(lsq):
    rss = float(lsq.residuals @ lsq.residuals)
    n, p = lsq.residuals.size, len(lsq.names)
    (sigma,) = lsq.sigma.values()
    np.testing.assert_allclose(sigma**2, rss / (n - p), rtol=1e-10)
    np.testing.assert_allclose(lsq.rmse[next(iter(lsq.rmse))], math.sqrt(rss / n), rtol=1e-12)


def test_lsq_covariance_is_sigma2_times_the_inverse_normal_matrix(lsq):
    """D = d prediction / dz by central differences (step 1e-4), independent of hemkit's Jacobian."""
    prob, z = lsq.problem, lsq.z
    d = np.empty((prob.data().size, z.size))
    for k in range(z.size):
        h = 1e-4 * max(1.0, abs(z[k]))
        zp, zm = z.copy(), z.copy()
        zp[k] += h
        zm[k] -= h
        d[:, k] = (prob.predict(zp) - prob.predict(zm)) / (2 * h)
    rss = float(lsq.residuals @ lsq.residuals)
    cov = rss / (d.shape[0] - z.size) * np.linalg.inv(d.T @ d)
    np.testing.assert_allclose(lsq.covariance_z, cov, rtol=2e-4, atol=2e-4 * np.abs(np.diag(cov)).max())


def test_lsq_intervals_use_the_two_sided_95_percent_quantile(lsq):
    q = stats.norm.ppf(0.975)
    sd_z = np.sqrt(np.diag(lsq.covariance_z))
    for k, spec in enumerate(lsq.problem.specs):
        a, b = (float(spec.from_z(lsq.z[k] + s * q * sd_z[k])) for s in (-1, 1))
        np.testing.assert_allclose(lsq.intervals[spec.name], (min(a, b), max(a, b)), rtol=1e-13)
        np.testing.assert_allclose(lsq.std[spec.name], abs(spec.dx_dz(lsq.z[k])) * sd_z[k], rtol=1e-13)


# ------------------------------------------------------------------ calibration Jacobian


def test_lsq_jacobian_matches_central_differences_for_every_parameter():
    """The analytic columns of the linear coefficients (1/eta enters as 1/x) vs differences.

    Kills lsq.inverse-amplitude-sign (a sign slip there leaves every standard deviation
    unchanged; only correlations flip).
    """
    from hemkit.calibrate import FitProblem, Record
    from hemkit.calibrate.lsq import jacobian

    u = 1.8e6 * np.sin(np.linspace(0.0, 4 * np.pi, 80))
    names = ["remanence_polarization", "inverse_susceptibility", "coercive_mean"]
    prob = FitProblem(Record(u, np.zeros(u.size)), "pzt_180deg_smith2005", names, grid=8, rates="athermal",
                      method="slow_input")  # fmt: skip
    assert prob.n_nonlinear == 1  # P_R and 1/eta are linear coefficients, F_c_bar is not
    z = prob.z0() + 0.05  # off the reference point
    w = np.full(prob.data().size, 2.0)
    jac = jacobian(prob, z, w)
    for k in range(z.size):
        h = 1e-4 * max(1.0, abs(z[k]))
        zp, zm = z.copy(), z.copy()
        zp[k] += h
        zm[k] -= h
        col = -w * (prob.predict(zp) - prob.predict(zm)) / (2 * h)
        tol = dict(rtol=1e-4, atol=1e-9 * np.abs(col).max())
        np.testing.assert_allclose(jac[:, k], col, **tol, err_msg=prob.names[k])


# ------------------------------------------------------------------ diagnostics on fixed inputs

CHAINS = np.array([[1.0, 3.0, 2.0, 5.0, 4.0, 4.0, 6.0, 7.0],
                   [2.0, 2.0, 0.0, 1.0, 3.0, 5.0, 2.0, 4.0]])  # fmt: skip


def test_split_rhat_by_hand():
    """Four half-chains of n = 4: means 2.75, 5.25, 1.25, 3.5; within variances by hand."""
    halves = [[1, 3, 2, 5], [4, 4, 6, 7], [2, 2, 0, 1], [3, 5, 2, 4]]
    n = 4
    means = [sum(h) / n for h in halves]
    within = [sum((x - m) ** 2 for x in h) / (n - 1) for h, m in zip(halves, means, strict=True)]
    w = sum(within) / 4
    grand = sum(means) / 4
    b = n * sum((m - grand) ** 2 for m in means) / (4 - 1)
    want = math.sqrt(((n - 1) / n * w + b / n) / w)
    np.testing.assert_allclose(rhat(CHAINS), want, **CLOSED_FORM)


def test_autocorrelation_and_autocorr_time_by_hand():
    x = np.array([0.3, -1.2, 2.0, 0.5, -0.7, 1.1, -0.4, 0.9, -2.2, 1.6])
    d = x - x.mean()
    rho = np.array([d[: d.size - k] @ d[k:] for k in range(d.size)]) / (d @ d)
    np.testing.assert_allclose(autocorrelation(x), rho, rtol=1e-12, atol=1e-15)
    taus = 2.0 * np.cumsum(rho) - 1.0  # tau(M) = 1 + 2 sum_{k=1..M} rho_k
    window = next(m for m in range(taus.size) if m >= 5.0 * taus[m])
    np.testing.assert_allclose(integrated_autocorr_time(x), max(taus[window], 1.0 / x.size), **CLOSED_FORM)
    np.testing.assert_allclose(effective_sample_size(x), x.size / integrated_autocorr_time(x), **CLOSED_FORM)


@pytest.mark.parametrize("phi", [0.5, 0.2])
def test_autocorr_time_of_ar1_chains(phi):
    """tau = (1 + phi)/(1 - phi) for AR(1) (3 and 1.5): 4 chains x 50000 within 5 %.

    The estimator's standard deviation is about tau sqrt((2 M + 1) / N) (M the window), 1.2 %
    and 0.9 % here; counting rho_0 twice would add 1 to tau (33 % and 67 %).
    """
    rng = np.random.default_rng(11)
    e = rng.standard_normal((4, 50000))
    x = np.empty_like(e)
    x[:, 0] = e[:, 0] / math.sqrt(1 - phi * phi)
    for k in range(1, e.shape[1]):
        x[:, k] = phi * x[:, k - 1] + e[:, k]
    tau = (1 + phi) / (1 - phi)
    assert abs(integrated_autocorr_time(x) / tau - 1.0) < 0.05


def test_summary_moments_and_central_interval_by_hand():
    flat = np.arange(1001.0) / 1000.0  # quantiles at 0.025 / 0.975 are exact on this grid
    s = summarize(flat.reshape(1, -1, 1), ["a"], level=0.95)["a"]
    assert s["lower"] == pytest.approx(0.025, abs=1e-15) and s["upper"] == pytest.approx(0.975, abs=1e-15)
    np.testing.assert_allclose(s["mean"], 0.5, **CLOSED_FORM)
    var = sum((v - 0.5) ** 2 for v in flat) / 1000  # n - 1 = 1000
    np.testing.assert_allclose(s["std"], math.sqrt(var), **CLOSED_FORM)
    s90 = summarize(flat.reshape(1, -1, 1), ["a"], level=0.9)["a"]
    assert (s90["lower"], s90["upper"]) == (pytest.approx(0.05, abs=1e-15), pytest.approx(0.95, abs=1e-15))


def test_acceptance_rate_counts_moves():
    c = np.array([[0.0, 1.0], [0.0, 1.0], [0.5, 1.0], [0.5, 1.0], [0.5, 2.0]])
    assert acceptance_rate(c) == 0.5  # 2 moves in 4 transitions (one moves one coordinate only)


# ------------------------------------------------------------------ prediction bands


def test_prediction_band_quantiles_on_a_known_sample():
    s = (np.arange(1001.0) / 1000.0)[:, None]
    bands = predict(lambda z: np.array([z[0], 2.0 * z[0]]), s, n_draws=1001, level=0.95, seed=4)
    np.testing.assert_array_equal(np.sort(bands.draws[:, 0]), s[:, 0])  # every sample once
    np.testing.assert_allclose(bands.lower, [0.025, 0.05], rtol=0, atol=1e-15)
    np.testing.assert_allclose(bands.upper, [0.975, 1.95], rtol=0, atol=1e-15)
    np.testing.assert_allclose(bands.mean, [0.5, 1.0], rtol=1e-14)


def test_prediction_draws_are_distinct_samples():
    s = np.arange(50.0)[:, None]
    bands = predict(lambda z: z, s, n_draws=40, seed=9)
    assert np.unique(bands.draws[:, 0]).size == 40


def test_prediction_noise_has_the_given_standard_deviation():
    """Zero-spread model + noise_std 0.3 on 4000 x 1 draws: sample sd within 4 % (chi^2 bound)."""
    s = np.zeros((4000, 1))
    bands = predict(lambda z: np.zeros(3), s, n_draws=4000, noise_std=np.array([0.3, 0.3, 0.3]), seed=2)
    sd = bands.draws.std(axis=0, ddof=1)
    # sd/sigma - 1 has standard error 1/sqrt(2 (n - 1)) = 0.011: 4 % is > 3.5 standard errors
    assert np.all(np.abs(sd / 0.3 - 1.0) < 0.04)


# ------------------------------------------------------------------ DRAM, replayed step by step


def _log_target(z):
    """An asymmetric 1-D target: a gamma(3, 0.5) density on z > 0 (log, up to a constant)."""
    return 2.0 * math.log(z) - z / 0.5 if z > 0 else -math.inf


def _replay(seed, x0, prop_sd, dr_scale):
    """One DRAM iteration redone by hand from the sampler's own random stream; the expected new x."""
    rng = np.random.default_rng(seed)
    lp = _log_target
    y1 = x0 + prop_sd * rng.standard_normal(1)[0]
    a1 = 0.0 if y1 <= 0 else min(1.0, math.exp(lp(y1) - lp(x0)))
    if rng.random() < a1:
        return y1, 1
    y2 = x0 + dr_scale * prop_sd * rng.standard_normal(1)[0]
    if y2 <= 0:
        return x0, 0
    a12 = 0.0 if y1 <= 0 else min(1.0, math.exp(lp(y1) - lp(y2)))  # alpha1(y2 -> y1)
    if a12 >= 1.0:
        return x0, 0
    q21 = math.exp(-0.5 * ((y1 - y2) / prop_sd) ** 2)  # q1(y2 -> y1)
    q01 = math.exp(-0.5 * ((y1 - x0) / prop_sd) ** 2)  # q1(x -> y1)
    alpha2 = min(1.0, math.exp(lp(y2) - lp(x0)) * q21 * (1 - a12) / (q01 * (1 - a1)))
    return (y2, 2) if rng.random() < alpha2 else (x0, 0)


def test_dram_each_stage_decision_matches_the_closed_form_acceptance():
    """400 single iterations from x = 1.2 with a wide first proposal (sd 3; second stage 0.6)."""
    x0, sd, dr = 1.2, 3.0, 0.2
    stages = {0: 0, 1: 0, 2: 0}
    for seed in range(400):
        ch = dram(lambda z: np.array([_log_target(z[0])]), [x0], [[sd * sd]], n_samples=1, kind="loglik",
                  lower=[0.0], dr_scale=dr, seed=seed, adapt_start=10**6)  # fmt: skip
        want, stage = _replay(seed, x0, sd, dr)
        assert ch.samples[0, 0] == pytest.approx(want, rel=1e-14), seed
        stages[stage] += 1
        assert ch.stage_acceptance == (float(stage == 1), float(stage == 2))
    assert stages[1] > 40 and stages[2] > 40 and stages[0] > 40  # every branch was exercised


def test_dram_noise_variance_update_with_an_informative_prior():
    """sigma^2 ~ IG((n0 + n)/2, (n0 s0^2 + SS)/2), s0^2 the given sigma2; log target -SS/(2 sigma^2)."""
    n_obs, n0, s0 = 20.0, 6.0, 0.7

    def ss(z):
        return np.array([3.0 + 40.0 * (z[0] - 0.2) ** 2])

    for seed in range(5):
        ch = dram(ss, [0.3], [[0.01]], n_samples=1, kind="ss", n_obs=[n_obs], sigma2=[s0], prior_n0=n0,
                  seed=seed)  # fmt: skip
        x = ch.samples[0, 0]
        # replay the stream: stage-1 draws, maybe stage 2, then the gamma variate
        rng = np.random.default_rng(seed)
        y1 = 0.3 + 0.1 * rng.standard_normal(1)[0]
        a1 = min(1.0, math.exp(-0.5 * (ss([y1])[0] - ss([0.3])[0]) / s0))
        if not rng.random() < a1:
            y2 = 0.3 + 0.02 * rng.standard_normal(1)[0]
            a12 = min(1.0, math.exp(-0.5 * (ss([y1])[0] - ss([y2])[0]) / s0))
            if a12 < 1.0:
                rng.random()
        g = rng.gamma(0.5 * (n0 + n_obs))
        s2 = 0.5 * (n0 * s0 + ss([x])[0]) / g
        np.testing.assert_allclose(ch.sigma2[0, 0], s2, rtol=1e-13)
        np.testing.assert_allclose(ch.log_target[0], -0.5 * ss([x])[0] / s2, rtol=1e-13)


@pytest.mark.slow  # 80000 DRAM steps; the stage decisions are checked exactly by the replay test
def test_dram_chain_moments_on_a_skewed_target():
    """gamma(3, 0.5): mean 1.5, variance 0.75; bounds 4 standard errors from the chain's ESS.

    With 80000 samples the bound on the mean is about 2 %, on the variance about 7 %.
    """
    ch = dram(lambda z: np.array([_log_target(z[0])]), [1.0], [[0.5]], n_samples=80000, kind="loglik",
              lower=[0.0], seed=21)  # fmt: skip
    x = ch.samples[2000:, 0]
    ess = effective_sample_size(x)
    assert ess > 10000
    se_mean = math.sqrt(0.75 / ess)
    assert abs(x.mean() - 1.5) < 4 * se_mean
    # var of the sample variance for a gamma(k) target: sigma^4 (2 + 6/k) / n_eff
    se_var = 0.75 * math.sqrt((2 + 6 / 3.0) / ess)
    assert abs(x.var(ddof=1) - 0.75) < 4 * se_var
    assert 4 * se_mean < 0.05 * 1.5 and 4 * se_var < 0.1 * 0.75  # the bounds can see a 5 % / 10 % bias
