"""Posterior sampling of an exactly Gaussian linear problem, and prediction bands (issue 22).

Fitting only the nuisance offset a and drift b of a record (the 180-degree model itself fixed)
is a linear model y = m + a + b (t - t_0) + e. With a known measurement sigma and the flat prior
the posterior is exactly N(beta_hat, sigma^2 (X^T X)^-1) (X = [1, t - t_0], beta_hat the
ordinary least squares of y - m), and with AR(1) errors at lag-1 correlation rho it is
N(beta_GLS, sigma^2 (X^T R^-1 X)^-1), R_ij = rho^|i - j| (the dense matrix, not the
whitening recursion). The model part m is the problem's own prediction at a = b = 0 (what is
tested is the statistics on top of it). Bounds come from the sampling distribution: batch means
of 40 batches give each moment's standard error; each check asserts how large a bias its 4
standard errors can see (5 % of a mean, in posterior standard deviations, and of a variance in
the slow test; 12 % / 25 % in the default run's shorter chain). The first-stage acceptance of
a random walk N(x, s^2 Sigma) on a Gaussian target has the closed form
E_R[2 Phi(-s sqrt(R) / 2)], R ~ chi^2_d (for d = 1 the classical (2/pi) arctan(2/s)); with
adaptation off and s^2 = 2.38^2/d it is checked within 4 standard errors (sized to see a 20 %
error).
"""

import math
import warnings

import numpy as np
import pytest
from scipy import integrate, stats

from hemkit.calibrate import FitProblem, Record, fit, sample_posterior, simulate_samples
from hemkit.calibrate.data import Nuisance
from hemkit.calibrate.dram import Posterior

P180 = "pzt_180deg_smith2005"
OPTS = dict(grid=4, rates="athermal", method="slow_input")
N_OBS = 40
TIMES = np.linspace(0.0, 2.0, N_OBS)
FIELD = 1.8e6 * np.sin(2 * np.pi * TIMES / 1.3) * np.minimum(1.0, 0.3 + TIMES / 2)
SIG = 0.02
A_TRUE, B_TRUE = 0.05, -0.03


def problem(noise, sigma):
    rec = Record(FIELD, np.zeros(N_OBS), timepts=TIMES, sigma=(sigma,),
                 nuisance=Nuisance(offset=True, drift=True))  # fmt: skip
    with warnings.catch_warnings():  # zero outputs would trip the unit-slip warning
        warnings.simplefilter("ignore")
        prob0 = FitProblem(rec, P180, [], **OPTS)
    base = prob0.predict(np.zeros(2))
    y = base + A_TRUE + B_TRUE * (TIMES - TIMES[0]) + noise
    return prob0.with_records([rec.replace(outputs=y)]), base, y


def batch_se(x, n_batches=40):
    """Standard error of the mean of a correlated series from batch means."""
    b = x[: x.size - x.size % n_batches].reshape(n_batches, -1).mean(axis=1)
    return b.std(ddof=1) / math.sqrt(n_batches)


def check_gaussian(samples, mean, cov, resolution):
    """Whitened samples: means 0 and variances 1 within 4 batch standard errors.

    ``resolution`` = (mean, variance): the bias each check is sized to see (4 SE below it).
    """
    lc = np.linalg.cholesky(cov)
    w = np.linalg.solve(lc, (samples - mean).T).T
    for k in range(w.shape[1]):
        se_m, se_v = batch_se(w[:, k]), batch_se(w[:, k] ** 2)
        assert 4 * se_m < resolution[0] and 4 * se_v < resolution[1]
        assert abs(w[:, k].mean()) < 4 * se_m
        assert abs(np.mean(w[:, k] ** 2) - 1.0) < 4 * se_v
    se_c = batch_se(w[:, 0] * w[:, 1])
    assert abs(np.mean(w[:, 0] * w[:, 1])) < 4 * se_c


def stage1_acceptance(s, d):
    """E_R[2 Phi(-s sqrt(R)/2)], R ~ chi^2_d: RW Metropolis on N(0, I) with step N(0, s^2 I)."""
    val, _ = integrate.quad(lambda r: 2 * stats.norm.cdf(-s * math.sqrt(r) / 2) * stats.chi2.pdf(r, d),
                            0, np.inf)  # fmt: skip
    return val


def test_stage1_acceptance_closed_form_is_the_classical_one_in_one_dimension():
    for s in (0.5, 2.38, 4.0):
        assert stage1_acceptance(s, 1) == pytest.approx(2 / math.pi * math.atan(2 / s), rel=1e-8)


def known_sigma_run(n, seed):
    rng = np.random.default_rng(5)
    prob, base, y = problem(SIG * rng.standard_normal(N_OBS), SIG)
    fr = fit(prob)
    post = sample_posterior(fr, n, burn_in=1000, seed=seed, adapt_start=n)  # no adaptation
    return prob, base, y, post


@pytest.fixture(scope="module")
def known_sigma_posterior():
    return known_sigma_run(12000, 1)


def exact_posterior(base, y):
    x = np.column_stack([np.ones(N_OBS), TIMES - TIMES[0]])
    return np.linalg.lstsq(x, y - base, rcond=None)[0], SIG**2 * np.linalg.inv(x.T @ x)


def test_known_sigma_posterior_is_the_exact_gaussian(known_sigma_posterior):
    # 12000 samples (default run): the bounds see a 12 % bias of a mean (in posterior
    # standard deviations) and 25 % of a variance; the slow test below sees 5 % of both
    prob, base, y, post = known_sigma_posterior
    assert post.names == list(prob.names) and post.sigma2 is None
    check_gaussian(post.flat, *exact_posterior(base, y), resolution=(0.12, 0.25))


@pytest.mark.slow
def test_known_sigma_posterior_moments_within_five_percent():
    prob, base, y, post = known_sigma_run(80000, 3)
    check_gaussian(post.flat, *exact_posterior(base, y), resolution=(0.05, 0.05))


def test_known_sigma_first_stage_acceptance_has_its_closed_form(known_sigma_posterior):
    prob, base, y, post = known_sigma_posterior
    chain = post.chains[0]
    want = stage1_acceptance(2.38 / math.sqrt(2), 2)
    n = chain.samples.shape[0]
    # the indicators are Bernoulli(alpha(x_i)) along a correlated chain: binomial variance
    # inflated by the chain's largest integrated autocorrelation time (from batch means)
    mean, cov = exact_posterior(base, y)
    sc = np.array([sp.scale for sp in prob.specs])
    w = np.linalg.solve(np.linalg.cholesky(cov / np.outer(sc, sc)), (chain.samples - mean / sc).T).T
    tau = max(n * batch_se(w[:, k]) ** 2 / w[:, k].var() for k in range(2))
    se = math.sqrt(want * (1 - want) * tau / n)
    assert 1.0 < tau < 20.0 and 4 * se < 0.2 * want  # sees a 20 % error of the probability
    assert abs(chain.stage_acceptance[0] - want) < 4 * se
    # the delayed-rejection stage adds moves on top of the first stage
    assert chain.stage_acceptance[1] > 0.02
    assert chain.acceptance_rate == pytest.approx(sum(chain.stage_acceptance), rel=1e-12)


def test_ar1_posterior_is_the_generalised_least_squares_gaussian():
    rng = np.random.default_rng(8)
    rho0 = 0.6
    e = np.empty(N_OBS)
    e[0] = rng.standard_normal()
    for k in range(1, N_OBS):  # stationary AR(1) of unit marginal variance
        e[k] = rho0 * e[k - 1] + math.sqrt(1 - rho0**2) * rng.standard_normal()
    prob, base, y = problem(SIG * e, SIG)
    fr = fit(prob)
    rho = fr.autocorrelation["polarization"]
    assert 0.3 < rho < 0.9
    n = 4000
    post = sample_posterior(fr, n, burn_in=500, seed=2, noise="ar1", adapt_start=n)
    x = np.column_stack([np.ones(N_OBS), TIMES - TIMES[0]])
    lag = np.abs(np.subtract.outer(np.arange(N_OBS), np.arange(N_OBS)))
    r_inv = np.linalg.inv(rho**lag)
    cov = SIG**2 * np.linalg.inv(x.T @ r_inv @ x)
    beta = cov @ x.T @ r_inv @ (y - base) / SIG**2
    # 4000 samples: sized to see a 20 % bias of a mean (in sd) and 30 % of a variance
    check_gaussian(post.flat, beta, cov, resolution=(0.2, 0.3))
    # the white-noise posterior would be visibly narrower in the drift
    white = SIG**2 * np.linalg.inv(x.T @ x)
    assert white[1, 1] < 0.8 * cov[1, 1]


# ------------------------------------------------------------------------ prediction bands
@pytest.fixture(scope="module")
def pr_problem():
    rec = Record(FIELD, np.zeros(N_OBS), timepts=TIMES)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return FitProblem(rec, P180, ["remanence_polarization"], **OPTS)


def hand_posterior(prob, pr_values, sigma2):
    spec = prob.specs[0]
    z = np.log(np.asarray(pr_values) / spec.initial)  # the documented log transform
    return Posterior(prob.names, z[None, :, None], np.asarray(pr_values)[None, :, None],
                     np.asarray(sigma2, float)[None, :, None], ["polarization"], [],
                     problem=prob)  # fmt: skip


def outputs_at(prob, pr, t, u):
    import dataclasses

    from hemkit.models.registry import model_class

    p = prob.preset
    mat = dataclasses.replace(p.material, remanence_polarization=pr)
    model = model_class(p.kind).from_preset(dataclasses.replace(p, material=mat), grid=prob.grid,
                                            rates=prob.rates, method=prob.method)  # fmt: skip
    return model.simulate(t, u).outputs


PR = [0.21, 0.26, 0.3, 0.33, 0.41]
T_NEW = np.linspace(0.0, 1.0, 400)
U_NEW = 1.5e6 * np.sin(2 * np.pi * 3 * T_NEW)


def test_simulate_samples_band_is_the_quantiles_of_the_sampled_models(pr_problem):
    post = hand_posterior(pr_problem, PR, [1e-6] * 5)
    bands = simulate_samples(post, T_NEW, U_NEW, n_draws=10)  # more draws than samples: all used
    draws = np.array([outputs_at(pr_problem, v, T_NEW, U_NEW) for v in PR])
    assert np.ptp(draws[:, 0, :], axis=0).max() > 0.05  # P_R matters
    assert bands.draws == pytest.approx(draws, rel=1e-12, abs=1e-15)
    assert bands.mean == pytest.approx(draws.mean(axis=0), rel=1e-12, abs=1e-15)
    lo, hi = np.quantile(draws, [0.025, 0.975], axis=0)
    assert bands.lower == pytest.approx(lo, rel=1e-12, abs=1e-15)
    assert bands.upper == pytest.approx(hi, rel=1e-12, abs=1e-15)


def test_simulate_samples_noise_is_the_posterior_mean_standard_deviation(pr_problem):
    s2 = np.array([1.0, 1.0, 1.0, 1.0, 100.0]) * 1e-6  # E sigma = 2.8e-3, sqrt(E sigma^2) = 4.56e-3
    post = hand_posterior(pr_problem, PR, s2)
    clean = simulate_samples(post, T_NEW, U_NEW, n_draws=10).draws
    noisy = simulate_samples(post, T_NEW, U_NEW, n_draws=10, noise=True).draws
    r = (noisy - clean).ravel()
    sd = float(np.mean(np.sqrt(s2)))
    # chi-square bound on the sample variance of 2000 N(0, sd^2) values (both sides)
    lo, hi = stats.chi2.ppf([1e-4, 1 - 1e-4], r.size) / r.size
    assert lo * sd**2 < np.mean(r**2) < hi * sd**2
    assert not (lo * 4.56e-3**2 < np.mean(r**2))  # the other reading is outside the bound
