"""DRAM sampler, diagnostics, posterior sampling of fits, prediction bands, plots and the CLI."""

import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hemkit.calibrate import (
    FitProblem,
    Record,
    dram,
    effective_sample_size,
    fit,
    integrated_autocorr_time,
    predict,
    rhat,
    sample_posterior,
    simulate_samples,
)
from hemkit.exceptions import ParameterError

from .tolerances import SAMPLER_MOMENTS

P180 = "pzt_180deg_smith2005"
OPTS = dict(grid=8, rates="athermal", method="slow_input")
TRUTH = dict(remanence_polarization=0.3, coercive_mean=7.581e5, interaction_std=1.2217e5)


def loop(n=150):
    s = np.linspace(0.0, 1.0, n)
    return 1.8e6 * np.sin(4 * np.pi * s) * np.minimum(1.0, 0.3 + s)


@pytest.fixture(scope="module")
def small_fit():
    u = loop()
    prob0 = FitProblem(Record(u, np.zeros(u.size)), P180, list(TRUTH), **OPTS)
    return fit(prob0.with_records(prob0.synthetic_records(TRUTH, 2e-3, seed=11)))


# ---------------------------------------------------------------------------- DRAM


def test_dram_samples_a_correlated_gaussian(rng):
    a = rng.standard_normal((3, 3))
    cov = a @ a.T + 0.5 * np.eye(3)
    prec = np.linalg.inv(cov)
    mean = np.array([1.0, -2.0, 0.5])
    ch = dram(
        lambda x: (x - mean) @ prec @ (x - mean),
        mean,
        np.eye(3) * 0.1,
        n_samples=30000,
        n_obs=1,
        sigma2=1.0,
        update_sigma=False,
        seed=1,
    )
    s = ch.samples[5000:]
    assert_allclose(s.mean(axis=0), mean, atol=SAMPLER_MOMENTS * np.sqrt(np.diag(cov)).max())
    assert_allclose(np.cov(s.T), cov, rtol=SAMPLER_MOMENTS, atol=SAMPLER_MOMENTS * np.abs(cov).max())
    assert 0.1 < ch.stage_acceptance[0] < 0.6  # adapted to a sensible first-stage scale
    assert ch.stage_acceptance[1] > 0  # delayed rejection moves some rejected iterations


def test_dram_conjugate_noise_variance_matches_regression_posterior(rng):
    """Linear model y = a + b x + e: the sampled (a, b, sigma^2) match the exact posterior."""
    n = 80
    x = np.linspace(-1, 1, n)
    y = 1.0 + 2.0 * x + 0.3 * rng.standard_normal(n)
    design = np.c_[np.ones(n), x]
    beta, ss_min = np.linalg.lstsq(design, y, rcond=None)[:2]
    ch = dram(
        lambda p: float(np.sum((y - design @ p) ** 2)),
        beta,
        np.eye(2) * 1e-3,
        n_samples=30000,
        n_obs=n,
        seed=2,
    )
    s = ch.samples[5000:]
    s2 = ch.sigma2[5000:, 0]
    # flat prior on beta, 1/sigma^2 prior: sigma^2 | y ~ IG((n - p)/2, SS_min/2), beta | y ~ t
    exact_mean_s2 = ss_min[0] / (n - 2 - 2)
    assert s2.mean() == pytest.approx(exact_mean_s2, rel=SAMPLER_MOMENTS)
    exact_cov = ss_min[0] / (n - 2 - 2) * np.linalg.inv(design.T @ design)
    assert_allclose(s.mean(axis=0), beta, atol=0.1 * np.sqrt(np.diag(exact_cov)).max() * 3)
    assert_allclose(
        np.cov(s.T), exact_cov, rtol=3 * SAMPLER_MOMENTS, atol=3 * SAMPLER_MOMENTS * exact_cov.max()
    )


def test_dram_reproducible_and_respects_bounds():
    def f(x):
        return float(np.sum(x**2))

    a = dram(
        f,
        [0.5],
        [[1.0]],
        n_samples=2000,
        n_obs=1,
        sigma2=1.0,
        update_sigma=False,
        lower=[0.0],
        upper=[1.0],
        seed=7,
    )
    b = dram(
        f,
        [0.5],
        [[1.0]],
        n_samples=2000,
        n_obs=1,
        sigma2=1.0,
        update_sigma=False,
        lower=[0.0],
        upper=[1.0],
        seed=7,
    )
    assert_allclose(a.samples, b.samples, rtol=0, atol=0)
    assert a.samples.min() >= 0.0 and a.samples.max() <= 1.0


def test_dram_bad_input():
    with pytest.raises(ParameterError, match="n_obs"):
        dram(lambda x: 1.0, [0.0], n_samples=10)
    with pytest.raises(ParameterError, match="outside the bounds"):
        dram(lambda x: 1.0, [2.0], n_samples=10, n_obs=1, lower=[0.0], upper=[1.0])
    with pytest.raises(ParameterError, match="not finite at x0"):
        dram(lambda x: np.nan, [0.0], n_samples=10, n_obs=1)


# ---------------------------------------------------------------------------- diagnostics


def test_autocorrelation_time_of_ar1(rng):
    phi = 0.8
    n = 200000
    e = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = 0.0
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    exact = (1 + phi) / (1 - phi)  # 9
    assert integrated_autocorr_time(x) == pytest.approx(exact, rel=0.1)
    assert effective_sample_size(x) == pytest.approx(n / exact, rel=0.1)


def test_rhat_detects_unmixed_chains(rng):
    good = rng.standard_normal((4, 2000))
    assert rhat(good) == pytest.approx(1.0, abs=0.01)
    bad = good + np.arange(4)[:, None]
    assert rhat(bad) > 1.5


# ---------------------------------------------------------------------------- posterior of a fit


def test_posterior_agrees_with_lsq_and_covers_truth(small_fit):
    post = sample_posterior(small_fit, 2500, chains=2, seed=3)
    s = post.summary()
    for n in TRUTH:
        assert s[n]["mean"] == pytest.approx(small_fit.values[n], abs=0.5 * small_fit.std[n])
        assert s[n]["std"] == pytest.approx(small_fit.std[n], rel=0.35)
        assert s[n]["rhat"] < 1.1
    assert post.samples.shape == (2, 2000, 3)
    assert 0.2 < post.acceptance_rate < 0.95
    sig = np.sqrt(post.sigma2).mean()
    assert sig == pytest.approx(2e-3, rel=0.2)
    again = sample_posterior(small_fit, 2500, chains=2, seed=3, executor=ThreadPoolExecutor(1))
    assert_allclose(post.samples, again.samples, rtol=0, atol=0)


@pytest.mark.slow  # 10 fits + chains (~15 s loaded); >= 7 of 10 cannot see a 5 % bias: the interval
# constants and each DRAM stage's acceptance are checked exactly in tests/test_calibrate_oracles.py
def test_posterior_coverage_small_study():
    """95% intervals cover the truth in most of 10 repeated synthetic experiments.

    P(<= 6 of 10 | p = 0.95) = 1e-3 per parameter; the full study is in benchmarks/ and the slow test.
    """
    u = loop(100)
    names = ["coercive_mean", "interaction_std"]
    prob0 = FitProblem(Record(u, np.zeros(u.size)), P180, names, **OPTS)
    truth = {n: TRUTH[n] for n in names}
    hits = np.zeros(len(names))
    for k in range(10):
        res = fit(prob0.with_records(prob0.synthetic_records(truth, 3e-3, seed=100 + k)))
        s = sample_posterior(res, 1000, seed=k).summary()
        hits += [s[n]["lower"] <= truth[n] <= s[n]["upper"] for n in names]
    assert np.all(hits >= 7), hits


def test_emcee_backend(small_fit):
    post = sample_posterior(small_fit, 3000, backend="emcee", seed=1)
    s = post.summary()
    for n in TRUTH:
        assert s[n]["mean"] == pytest.approx(small_fit.values[n], abs=1.0 * small_fit.std[n])
    assert post.backend == "emcee" and post.sigma2 is None


def test_sample_posterior_rejects_unknown_option(small_fit):
    with pytest.raises(ParameterError, match="unknown option"):
        sample_posterior(small_fit, 100, adapt_every=10)


# ---------------------------------------------------------------------------- predictions


def test_predict_bands_of_a_linear_function(rng):
    samples = rng.normal(1.0, 0.1, size=(5000, 1))
    x = np.linspace(0, 1, 5)
    bands = predict(lambda p: p[0] * x, samples, n_draws=2000, seed=1)
    assert_allclose(bands.mean, x, atol=0.02)
    assert_allclose(bands.upper - bands.lower, 2 * 1.96 * 0.1 * x, rtol=0.1, atol=1e-12)


def test_simulate_samples_band_contains_truth(small_fit):
    post = sample_posterior(small_fit, 2000, seed=5)
    u = 1.5e6 * np.sin(np.linspace(0, 2 * np.pi, 50))
    bands = simulate_samples(post, np.arange(50.0), u, n_draws=100, noise=True)
    assert bands.mean.shape == (1, 50)
    prob = small_fit.problem
    truth_model = prob.build_model(prob.preset_at(prob.z_of(TRUTH)))
    y = truth_model.simulate(np.arange(50.0), u).outputs
    inside = (bands.lower <= y) & (y <= bands.upper)
    assert inside.mean() > 0.9


# ---------------------------------------------------------------------------- plots


def test_plots_write_pngs(small_fit, tmp_path):
    from hemkit.plot import (
        plot_chains,
        plot_fit,
        plot_marginals,
        plot_pairs,
        plot_prediction_bands,
        plot_residuals,
    )

    post = sample_posterior(small_fit, 600, seed=1)
    bands = predict(lambda p: np.full(5, p[0]), post.flat, n_draws=50)
    figs = [
        plot_fit(small_fit),
        plot_residuals(small_fit),
        plot_chains(post),
        plot_marginals(post, truth=TRUTH),
        plot_pairs(post),
        plot_prediction_bands(bands, np.arange(5)),
    ]
    for k, fig in enumerate(figs):
        fig.savefig(tmp_path / f"f{k}.png")
        assert (tmp_path / f"f{k}.png").read_bytes()[:4] == b"\x89PNG"


# ---------------------------------------------------------------------------- CLI

ENV = {**os.environ, "PYTHONWARNINGS": "ignore"}


def cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "hemkit.cli", "calibrate", *args],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=300,
    )


@pytest.fixture(scope="module")
def qv_csv(tmp_path_factory, small_fit):
    """A charge-voltage record (0.2 mm sample, 1 cm^2 electrodes) without a time base."""
    path = tmp_path_factory.mktemp("cal") / "qv.csv"
    r = small_fit.problem.records[0]
    np.savetxt(
        path,
        np.c_[r.inputs[0] * 2e-4, (r.outputs[0] + 0.01) * 1e-4],
        delimiter=",",
        header="u,y",
        comments="",
    )
    return path


def test_cli_calibrate_writes_preset_report_and_samples(qv_csv, tmp_path):
    out = tmp_path / "out"
    r = cli(
        str(qv_csv),
        "--model",
        P180,
        "--fit",
        "remanence_polarization,coercive_mean,interaction_std",
        "--rates",
        "athermal",
        "--method",
        "slow_input",
        "--grid",
        "8",
        "--thickness",
        "2e-4",
        "--area",
        "1e-4",
        "--nuisance",
        "offset",
        "--bayes",
        "--samples",
        "600",
        "--chains",
        "1",
        "--out",
        str(out),
        "--quiet",
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout == ""
    import hemkit as hk

    fitted = hk.load_preset(out / "fitted.toml")
    assert fitted.densities.coercive_mean == pytest.approx(TRUTH["coercive_mean"], rel=0.02)
    report = (out / "report.md").read_text()
    assert "offset[qv:polarization]" in report and "## Posterior" in report
    for name in ("fit.png", "residuals.png", "chains.png", "marginals.png", "pairs.png", "prediction.png"):
        assert (out / name).read_bytes()[:4] == b"\x89PNG"
    data = np.load(out / "samples.npz")
    assert data["samples"].shape[-1] == 4 and list(data["names"])[-1] == "offset[qv:polarization]"


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--fit", "coercive_field"], "no parameter 'coercive_field'; valid names: "),
        (["--fit", "coercive_mean", "--bounds", "coercive_mean=1e6:2e6"], "exclude the start"),
        (["--fit", "coercive_mean", "--nuisance", "imprint"], "unknown nuisance term"),
        (
            ["--fit", "coercive_mean", "--thickness", "1e-6", "--area", "1e-4", "--strict-range"],
            "outside the model's input range",
        ),
    ],
)
def test_cli_user_errors_are_one_line(qv_csv, tmp_path, extra, message):
    if "--thickness" not in extra:  # volts: without the thickness the unit check warns first
        extra = [*extra, "--thickness", "2e-4", "--area", "1e-4"]
    r = cli(
        str(qv_csv),
        "--model",
        P180,
        "--rates",
        "athermal",
        "--method",
        "slow_input",
        "--grid",
        "8",
        "--out",
        str(tmp_path / "o"),
        *extra,
    )
    assert r.returncode == 2
    assert r.stderr.startswith("hemkit: error: ") and message in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


def test_cli_nan_and_short_data(tmp_path):
    bad = tmp_path / "nan.csv"
    bad.write_text("u,y\n" + "".join(f"{v * 1e5},0.0\n" for v in range(12)) + "1e5,nan\n")
    r = cli(
        str(bad), "--model", P180, "--fit", "coercive_mean", "--method", "slow_input", "--rates", "athermal"
    )
    assert r.returncode == 2 and "not finite" in r.stderr and "line 14" in r.stderr
    short = tmp_path / "short.csv"
    short.write_text("u,y\n1e5,0.1\n2e5,0.2\n3e5,0.3\n")
    r = cli(
        str(short), "--model", P180, "--fit", "coercive_mean", "--method", "slow_input", "--rates", "athermal"
    )
    assert r.returncode == 2 and "at least 8" in r.stderr and len(r.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_posterior_coverage_full_study():
    """60 synthetic experiments, 5 parameters: pooled coverage of the 95% intervals near 0.95."""
    names = [
        "remanence_polarization",
        "inverse_susceptibility",
        "coercive_mean",
        "coercive_log_std",
        "interaction_std",
    ]
    truth = dict(
        remanence_polarization=0.3,
        inverse_susceptibility=1.0308e7,
        coercive_mean=7.581e5,
        coercive_log_std=0.3387,
        interaction_std=1.2217e5,
    )
    u = loop(300)
    prob0 = FitProblem(
        Record(u, np.zeros(u.size)), P180, names, grid=16, rates="athermal", method="slow_input"
    )
    hits = np.zeros(len(names))
    n_rep = 60
    for k in range(n_rep):
        res = fit(prob0.with_records(prob0.synthetic_records(truth, 3e-3, seed=500 + k)))
        s = sample_posterior(res, 3000, seed=k).summary()
        hits += [s[n]["lower"] <= truth[n] <= s[n]["upper"] for n in names]
    pooled = hits.sum() / (n_rep * len(names))
    print(f"coverage per parameter {hits / n_rep}, pooled {pooled:.3f}")
    assert 0.88 <= pooled <= 0.995
    assert np.all(hits / n_rep >= 0.8)


def test_dram_loglik_kind_for_other_helpers(rng):
    """kind='loglik': any log-likelihood (here a Student-t location), no variance update."""
    y = 3.0 + rng.standard_t(5, size=400)

    def loglik(x):
        return float(-3.0 * np.sum(np.log1p((y - x[0]) ** 2 / 5.0)))

    ch = dram(loglik, [0.0], [[0.01]], n_samples=6000, kind="loglik", seed=4)
    assert ch.sigma2 is None
    assert ch.samples[2000:, 0].mean() == pytest.approx(np.median(y), abs=0.1)


@pytest.mark.parametrize("name", ["hemkit.calibrate.sampler", "hemkit.calibrate.diagnostics"])
def test_docstring_examples(name):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(name), extraglobs={"np": np})
    assert result.attempted > 0 and result.failed == 0
