"""Posterior sampling: convergence warnings, Ctrl-C, AR(1) likelihood, plots of every parameter."""

import _thread
import math
import threading
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hemkit.calibrate import Nuisance, Record, fit, sample_posterior
from hemkit.calibrate.dram import SamplingInterrupted, _problem_ss, dram
from hemkit.exceptions import HemkitWarning

P180 = "pzt_180deg_smith2005"
OPTS = dict(grid=8, rates="athermal", method="slow_input")


@pytest.fixture(scope="module")
def linear_fit():
    """An offset only: every target evaluation is a cached design (cheap, long chains)."""
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 1.0, 100)
    rec = Record(1.8e6 * np.sin(2 * np.pi * t), np.zeros(t.size), timepts=t,
                 nuisance=Nuisance(offset=True))  # fmt: skip
    from hemkit.calibrate import FitProblem

    base = FitProblem(rec, P180, [], **OPTS).predict(np.zeros(1))
    rec = rec.replace(outputs=(base + 0.01 + 1e-3 * rng.standard_normal(t.size))[None])
    return fit(rec, P180, [], noise="white", **OPTS)


def _caught(func):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        out = func()
    return out, [x for x in w if issubclass(x.category, HemkitWarning)]


def test_dram_warns_on_short_chains_and_not_on_long_ones(linear_fit):
    short, w = _caught(lambda: sample_posterior(linear_fit, 150, chains=2, seed=1))
    assert w and "ESS" in str(w[0].message) and short.diagnostics
    assert "WARNING" in short.report()
    long, w = _caught(lambda: sample_posterior(linear_fit, 1500, chains=2, seed=1))
    s = long.summary()
    assert all(v["ess"] >= 400 and v["rhat"] <= 1.01 for v in s.values()), s
    assert not w and long.diagnostics == ()


def test_emcee_warns_on_short_runs(linear_fit):
    _, w = _caught(lambda: sample_posterior(linear_fit, 320, backend="emcee", seed=1))
    assert w and "emcee" in str(w[0].message)


@pytest.mark.slow
def test_emcee_does_not_warn_on_long_runs(linear_fit):
    """R-hat over emcee's walkers needs ~100 IAT per walker to reach 1.01 (6,000 steps here)."""
    long, w = _caught(lambda: sample_posterior(linear_fit, 96000, backend="emcee", seed=1))
    s = long.summary()
    assert all(v["ess"] >= 400 and v["rhat"] <= 1.01 for v in s.values()), s
    assert not w


def test_rhat_alone_triggers_the_warning():
    from hemkit.calibrate.dram import _convergence_warnings

    ok = {"a": {"rhat": 1.005, "ess": 5000.0}}
    bad = {"a": {"rhat": 1.02, "ess": 5000.0}}
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        assert _convergence_warnings(ok, "DRAM") == ()
        assert "R-hat 1.020" in _convergence_warnings(bad, "DRAM")[0]
    assert len(w) == 1


def test_stop_flag_ends_a_chain():
    stop = threading.Event()
    calls = []

    def fun(x):
        calls.append(1)
        if len(calls) == 50:
            stop.set()
        return float(x @ x)

    with pytest.raises(SamplingInterrupted):
        dram(fun, [0.5], [[1.0]], n_samples=100000, n_obs=1, sigma2=1.0, update_sigma=False, stop=stop)
    assert len(calls) < 50 + 3 * 10  # stopped at the next check (<= 10 samples, 2 evaluations each)


def test_ctrl_c_stops_threaded_chains_long_before_they_end(linear_fit):
    """KeyboardInterrupt in the main thread while two chains run on the default thread pool."""
    done = []

    def progress(i, n):
        done.append(i)
        if len(done) == 1:  # 1% into chain 0: press Ctrl-C
            _thread.interrupt_main()

    with pytest.raises(KeyboardInterrupt):
        sample_posterior(linear_fit, 100000, chains=2, progress=progress, seed=2)
    assert max(done) < 100000 // 10  # chain 0 stopped soon after, not at the end
    assert threading.active_count() <= 2  # no worker left running (pytest may hold one more)


def test_ctrl_c_swallowed_by_a_finalizer_still_stops_the_chains(linear_fit, monkeypatch):
    """A KeyboardInterrupt raised inside a finalizer is discarded by Python ("Exception
    ignored"); the wait loop must still stop the chains from the recorded interrupt."""
    import concurrent.futures as cf

    real_wait = cf.wait

    def swallowing_wait(*a, **k):  # the interrupt lands in code that discards it
        try:
            return real_wait(*a, **k)
        except KeyboardInterrupt:
            return set(), set(a[0])

    monkeypatch.setattr(cf, "wait", swallowing_wait)
    done = []

    def progress(i, n):
        done.append(i)
        if len(done) == 1:
            _thread.interrupt_main()

    with pytest.raises(KeyboardInterrupt):
        sample_posterior(linear_fit, 100000, chains=2, progress=progress, seed=2)
    assert max(done) < 100000 // 10
    import signal

    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handler restored


def test_ctrl_c_while_the_chains_are_submitted_stops_the_first_and_restores_the_handler(monkeypatch):
    """A fast chain reports (and Ctrl-C arrives) before the last chain is submitted: the first
    chain must still be told to stop and the SIGINT handler put back (a CI run left both)."""
    import concurrent.futures as cf
    import signal
    import time

    from hemkit.calibrate.dram import _run_interruptible

    real_submit = cf.ThreadPoolExecutor.submit
    calls = []

    def submit(self, fn, *a, **k):
        calls.append(a)
        if len(calls) == 2:  # Ctrl-C lands in the main thread between two submits
            raise KeyboardInterrupt
        return real_submit(self, fn, *a, **k)

    monkeypatch.setattr(cf.ThreadPoolExecutor, "submit", submit)
    stopped = []

    def one(k, stop):
        t0 = time.perf_counter()
        while not stop.is_set() and time.perf_counter() - t0 < 5.0:
            time.sleep(0.001)
        stopped.append(stop.is_set())

    stop = threading.Event()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        _run_interruptible(one, 2, stop)
    assert stopped == [True] and time.perf_counter() - t0 < 4.0  # told to stop, not run out
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def _ar1(rng, n, rho, sd):
    e = np.empty(n)
    e[0] = sd * rng.standard_normal()
    for i in range(1, n):
        e[i] = rho * e[i - 1] + sd * math.sqrt(1 - rho**2) * rng.standard_normal()
    return e


def test_ar1_sums_of_squares_equal_the_dense_quadratic_form():
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 60)
    rec = Record(1.8e6 * np.sin(2 * np.pi * t), np.zeros(t.size), timepts=t, nuisance=Nuisance(offset=True))
    from hemkit.calibrate import FitProblem

    prob = FitProblem(rec, P180, [], **OPTS)
    y = prob.predict(np.zeros(1)) + _ar1(rng, t.size, 0.7, 1e-3)
    prob = prob.with_records([rec.replace(outputs=y[None])])
    ss, n_obs = _problem_ss(prob, None, {"polarization": 0.7})
    z = np.array([0.3])
    r = prob.residuals(z)
    big_r = 0.7 ** np.abs(np.subtract.outer(np.arange(t.size), np.arange(t.size)))
    assert_allclose(ss(z), [r @ np.linalg.solve(big_r, r)], rtol=1e-10)
    assert list(n_obs) == [t.size]


def test_posterior_follows_the_fit_noise_model():
    rng = np.random.default_rng(4)
    t = np.linspace(0.0, 1.0, 120)
    rec = Record(1.8e6 * np.sin(2 * np.pi * t), np.zeros(t.size), timepts=t, nuisance=Nuisance(offset=True))
    from hemkit.calibrate import FitProblem

    base = FitProblem(rec, P180, [], **OPTS).predict(np.zeros(1))
    rec = rec.replace(outputs=(base + 0.01 + _ar1(rng, t.size, 0.85, 1e-3))[None])
    res = fit(rec, P180, [], **OPTS)
    assert res.noise_model == "ar1"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)
        post = sample_posterior(res, 2500, chains=2, seed=5)
        white = sample_posterior(res, 2500, chains=2, seed=5, noise="white")
    assert post.noise_model == "ar1" and white.noise_model == "white"
    name = "offset[record:polarization]"
    sd_ar1 = post.summary()[name]["std"]
    sd_white = white.summary()[name]["std"]
    # AR(1) posterior sd agrees with the sandwich (both ~ sqrt((1+rho)/(1-rho)) x white)
    assert sd_ar1 == pytest.approx(res.std[name], rel=0.25)
    assert sd_ar1 > 2.0 * sd_white


def test_chain_and_marginal_plots_show_every_parameter(linear_fit, tmp_path):
    from hemkit.plot import plot_chains, plot_marginals

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)
        post = sample_posterior(linear_fit, 200, seed=1)
    # 12 fake parameters: more than the old limits of 8 (chains) and 9 (marginals)
    many = type(post)(
        [f"p{k}" for k in range(12)],
        np.repeat(post.samples_z[..., :1], 12, axis=2),
        np.repeat(post.samples[..., :1], 12, axis=2) + np.arange(12),
        None,
        post.groups,
        post.chains,
    )
    fig = plot_chains(many)
    assert sum(ax.get_visible() for ax in fig.axes) == 12
    assert {ax.get_ylabel() for ax in fig.axes if ax.get_visible()} == {f"p{k}" for k in range(12)}
    fig = plot_marginals(many)
    assert sum(ax.get_visible() for ax in fig.axes) == 12
