"""Identifiability flags, bounds, sign constraints and the AR(1) noise model of fit()."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hemkit.calibrate import FitProblem, Nuisance, Record, fit

P180 = "pzt_180deg_smith2005"
OPTS = dict(grid=8, rates="athermal", method="slow_input")


def loop(n=150):
    s = np.linspace(0.0, 1.0, n)
    return 1.8e6 * np.sin(4 * np.pi * s) * np.minimum(1.0, 0.3 + s)


@pytest.fixture(scope="module")
def athermal_data():
    u = loop()
    prob = FitProblem(Record(u, np.zeros(u.size)), P180, ["remanence_polarization", "coercive_mean"], **OPTS)
    return prob.synthetic_records({"remanence_polarization": 0.3, "coercive_mean": 7.581e5}, 2e-3, seed=1)


def test_relaxation_time_with_athermal_rates_is_not_identifiable(athermal_data):
    names = ["remanence_polarization", "coercive_mean", "relaxation_time"]
    res = fit(athermal_data, P180, names, **OPTS)
    assert res.sensitivity["relaxation_time"] == 0.0  # athermal rates have no time scale
    assert res.flags["relaxation_time"] == ("not identifiable",)
    assert math.isinf(res.std["relaxation_time"])
    assert res.intervals["relaxation_time"] == pytest.approx((0.007, 0.7))  # the bounds
    assert res.rank_deficient and res.fisher_rank == 2
    # the identifiable ones keep finite errors and no flag
    for n in ("remanence_polarization", "coercive_mean"):
        assert res.flags[n] == () and 0 < res.std[n] < math.inf
    text = res.summary()
    assert "not identifiable" in text and "relaxation_time" in text.splitlines()[-1 - ("strong" in text)]
    assert any("Not identifiable" in line for line in res.report_lines())
    # the same fit without relaxation_time: full rank, nothing flagged
    ok = fit(athermal_data, P180, names[:2], **OPTS)
    assert not ok.rank_deficient and ok.fisher_rank == 2 and all(f == () for f in ok.flags.values())


def test_collinear_combination_is_not_identifiable():
    """A Jacobian column that is a combination of others: rank drops by one, one column dropped."""
    from hemkit.calibrate.lsq import _identifiability

    rng = np.random.default_rng(0)
    a = rng.standard_normal((50, 3))
    jac = np.column_stack([a, a[:, 0] - 2 * a[:, 1]])  # 4th column = c0 - 2 c1: rank 3
    out = _identifiability(None, None, jac)
    assert out["rank"] == 3 and len(out["keep"]) == 3
    assert out["condition"] > 1e12
    full = _identifiability(None, None, a)
    assert full["rank"] == 3 and 1.0 <= full["condition"] < 1e3


def test_estimate_at_a_bound_is_flagged_and_interval_stays_inside(athermal_data):
    names = ["remanence_polarization", "coercive_mean"]
    # truth 7.581e5 lies above the upper bound: the fit ends on it
    res = fit(athermal_data, P180, names, bounds={"coercive_mean": (5e5, 7.0e5)},
              start={"coercive_mean": 6.5e5}, **OPTS)  # fmt: skip
    assert res.values["coercive_mean"] == pytest.approx(7.0e5, rel=1e-5)
    assert "at upper bound" in res.flags["coercive_mean"]
    lo, hi = res.intervals["coercive_mean"]
    assert 5e5 <= lo < hi <= 7.0e5
    # with the truth inside the bounds: no flag
    free = fit(athermal_data, P180, names, bounds={"coercive_mean": (5e5, 9e5)},
               start={"coercive_mean": 6.5e5}, **OPTS)  # fmt: skip
    assert free.flags["coercive_mean"] == ()


def _leaky_records(g_true):
    t = np.linspace(0.0, 2.0, 200)
    u = 1.8e6 * np.sin(2 * np.pi * t)
    rec = Record(u, np.zeros(t.size), timepts=t, nuisance=Nuisance(offset=True, leakage=True))
    prob = FitProblem(rec, P180, ["remanence_polarization"], **OPTS)
    truth = {"remanence_polarization": 0.3, "offset[record:polarization]": 0.01}
    data = prob.synthetic_records(truth, 1e-3, seed=2)
    q = np.concatenate([[0.0], np.cumsum(0.5 * (u[1:] + u[:-1]) * np.diff(t))])  # int E dt
    return [data[0].replace(outputs=data[0].outputs + g_true * q)]


def test_leakage_conductivity_is_non_negative():
    neg = fit(_leaky_records(-2e-8), P180, ["remanence_polarization"], **OPTS)
    assert neg.values["leakage[record]"] == 0.0
    assert "at lower bound" in neg.flags["leakage[record]"]
    assert neg.intervals["leakage[record]"][0] == 0.0
    pos = fit(_leaky_records(2e-8), P180, ["remanence_polarization"], **OPTS)
    assert pos.values["leakage[record]"] == pytest.approx(2e-8, rel=0.05)
    assert pos.flags["leakage[record]"] == ()
    assert pos.problem.unit_of("leakage[record]") == "S/m"


def test_nuisance_units_follow_the_time_base():
    u = loop()
    nz = Nuisance(offset=True, drift=True, leakage=True)
    untimed = FitProblem(Record(u, np.zeros(u.size), nuisance=nz), P180, ["coercive_mean"], **OPTS)
    assert untimed.unit_of("drift[record:polarization]") == "C/m^2/sample"
    assert "sample" in untimed.unit_of("leakage[record]")
    timed = FitProblem(Record(u, np.zeros(u.size), timepts=np.linspace(0, 3, u.size), nuisance=nz),
                       P180, ["coercive_mean"], **OPTS)  # fmt: skip
    assert timed.unit_of("drift[record:polarization]") == "C/m^2/s"
    assert timed.unit_of("offset[record:polarization]") == "C/m^2"


def _ar1(rng, n, rho, sd):
    e = np.empty(n)
    e[0] = sd * rng.standard_normal()
    for i in range(1, n):
        e[i] = rho * e[i - 1] + sd * math.sqrt(1 - rho**2) * rng.standard_normal()
    return e


def test_ar1_sandwich_covariance_matches_dense_formula():
    """Offset + drift only (a linear regression): std against sigma^2 (X'X)^-1 X'RX (X'X)^-1."""
    rng = np.random.default_rng(5)
    n = 120
    t = np.linspace(0.0, 1.0, n)
    u = 1.8e6 * np.sin(2 * np.pi * t)
    rec = Record(u, np.zeros(n), timepts=t, nuisance=Nuisance(offset=True, drift=True))
    base = FitProblem(rec, P180, [], **OPTS).predict(np.zeros(2))
    y = base + 0.02 + 0.003 * t + _ar1(rng, n, 0.8, 1e-3)
    data = rec.replace(outputs=y[None])
    res = fit(data, P180, [], **OPTS)
    assert res.noise_model == "ar1"  # rho ~ 0.8 is far outside the white band 1.96/sqrt(120)
    r = res.residuals
    rho = float(r[1:] @ r[:-1] / (r @ r))
    assert res.autocorrelation["polarization"] == pytest.approx(rho, rel=1e-12)
    x = np.column_stack([np.ones(n), t - t[0]])
    sig2 = float(r @ r) / (n - 2)
    big_r = rho ** np.abs(np.subtract.outer(np.arange(n), np.arange(n)))
    a_inv = np.linalg.inv(x.T @ x)
    cov = sig2 * a_inv @ x.T @ big_r @ x @ a_inv
    assert_allclose([res.std["offset[record:polarization]"], res.std["drift[record:polarization]"]],
                    np.sqrt(np.diag(cov)), rtol=1e-9)  # fmt: skip
    white = fit(data, P180, [], noise="white", **OPTS)
    assert_allclose(white.std["offset[record:polarization]"], math.sqrt(sig2 * a_inv[0, 0]), rtol=1e-9)
    assert white.std["offset[record:polarization]"] < 0.5 * res.std["offset[record:polarization]"]
    assert res.effective_samples["polarization"] == pytest.approx(n * (1 - rho) / (1 + rho))


def test_auto_noise_model_stays_white_for_white_residuals(athermal_data):
    res = fit(athermal_data, P180, ["remanence_polarization", "coercive_mean"], **OPTS)
    assert abs(res.autocorrelation["polarization"]) < 1.96 / math.sqrt(150)
    assert res.noise_model == "white"
    assert res.rmse_percent["polarization"] == pytest.approx(
        100 * res.rmse["polarization"] / np.ptp(athermal_data[0].outputs[0])
    )
