"""Instrument files: settling rows, unit slips, the fitted start state, fitted.toml, the CLI route."""

import warnings
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit.calibrate import FitProblem, Record, detect_settling, fit, read_record
from hemkit.exceptions import HemkitWarning, ParameterError

P180 = "pzt_180deg_smith2005"
OPTS = dict(grid=8, rates="athermal", method="slow_input")
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def loop(n=150):
    s = np.linspace(0.0, 1.0, n)
    return 1.8e6 * np.sin(4 * np.pi * s) * np.minimum(1.0, 0.3 + s)


def test_detect_settling_rows():
    rng = np.random.default_rng(0)
    u = np.concatenate([1e-3 * rng.standard_normal(30), 100 * np.sin(np.linspace(0, 12.6, 200))])
    k = detect_settling(u)
    assert k == 30  # the 30 held rows go; index 30 (the sweep's own start at 0 V) is kept
    assert abs(u[k]) < 1e-9 and abs(u[k + 1]) > 4  # kept: the start point, then it moves
    assert detect_settling(100 * np.sin(np.linspace(0, 12.6, 200))) == 0  # a sweep that starts at once
    assert detect_settling(np.zeros(20)) == 0


def test_read_record_skips_settling_rows(tmp_path):
    t = np.arange(60) * 0.01
    v = np.r_[np.zeros(20), 300 * np.sin(np.linspace(0, 6.3, 40))]
    path = tmp_path / "pv.csv"
    np.savetxt(path, np.c_[t, v, 1e-6 * v], delimiter=",", header="Time,Vforce,Charge", comments="")
    kw = dict(inputs=("Vforce",), outputs=("Charge",), time="Time")
    rec = read_record(path, skip="auto", **kw)
    assert rec.n_times == 40 and rec.timepts[0] == pytest.approx(0.20)  # the sweep starts at row 20
    assert read_record(path, skip=5, **kw).n_times == 55
    assert read_record(path, **kw).n_times == 60  # default: nothing dropped
    with pytest.raises(ParameterError, match="skip must be"):
        read_record(path, skip="some", **kw)
    with pytest.raises(ParameterError, match="cannot skip"):
        read_record(path, skip=58, **kw)


def _warnings(func):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        out = func()
    return out, [str(x.message) for x in w if issubclass(x.category, HemkitWarning)]


def test_unit_slip_warnings_both_sides():
    u = loop()
    p = 0.3 * np.tanh(u / 7.6e5)
    ok, w = _warnings(lambda: FitProblem(Record(u, p), P180, ["coercive_mean"], **OPTS))
    assert not w and ok.unit_warnings == []
    # MV/m given as V/m: the field is 1e-6 of the coercive field
    _, w = _warnings(lambda: FitProblem(Record(u * 1e-6, p), P180, ["coercive_mean"], **OPTS))
    assert len(w) == 1 and "MV/m given as V/m" in w[0]
    # uC/cm^2 given as C/m^2: polarization 100 x too large
    _, w = _warnings(lambda: FitProblem(Record(u, 100 * p), P180, ["coercive_mean"], **OPTS))
    assert len(w) == 1 and "uC/cm^2 given as C/m^2" in w[0]
    # a start coercive field set near the data removes the field warning of a high-field film
    high = Record(400 * u, p)
    _, w = _warnings(lambda: FitProblem(high, P180, ["coercive_mean"], **OPTS))
    assert len(w) == 1 and "start coercive_mean" in w[0]
    _, w = _warnings(lambda: FitProblem(high, P180, ["coercive_mean"], start={"coercive_mean": 3e8}, **OPTS))
    assert not w


@pytest.mark.parametrize("truth", ["depoled", "poled_negative"])
def test_initial_state_auto_finds_the_start_state(truth):
    u = loop()
    names = ["remanence_polarization", "coercive_mean"]
    prob = FitProblem(Record(u, np.zeros(u.size), initial_state=truth), P180, names, **OPTS)
    data = prob.synthetic_records({"remanence_polarization": 0.3, "coercive_mean": 7.581e5}, 2e-3, seed=3)
    res = fit([data[0].replace(initial_state="auto")], P180, names, **OPTS)
    assert res.initial_states == {"record": truth}
    assert set(res.initial_state_costs) == {"poled", "poled_negative", "depoled"}
    assert min(res.initial_state_costs, key=res.initial_state_costs.get) == truth
    assert f"record: {truth}" in res.summary()
    fixed = fit([data[0].replace(initial_state="poled")], P180, names, **OPTS)
    assert fixed.initial_states == {"record": "poled"} and not fixed.initial_state_costs
    assert fixed.rmse["polarization"] > 2 * res.rmse["polarization"]


def test_fitted_toml_records_method_rates_and_state_and_reproduces_the_fit(tmp_path):
    u = loop()
    names = ["remanence_polarization", "coercive_mean"]
    rec = Record(u, np.zeros(u.size), initial_state="depoled")
    prob = FitProblem(rec, P180, names, **OPTS)
    data = prob.synthetic_records({"remanence_polarization": 0.3, "coercive_mean": 7.581e5}, 2e-3, seed=3)
    res = fit(data, P180, names, **OPTS)
    path = tmp_path / "fitted.toml"
    text = res.to_toml(path)
    assert 'method = "slow_input"' in text and 'rates = "athermal"' in text
    assert 'initial_state = "depoled"' in text
    p = hk.load_preset(path)
    assert (p.method, p.rates, p.initial_state) == ("slow_input", "athermal", "depoled")
    model = hk.Ferroelectric180.from_preset(p)  # method and rates from the file
    y = model.simulate(np.arange(u.size, dtype=float), u, initial_state=p.initial_state).outputs[0]
    assert_allclose(y, res.predictions[0][0], rtol=0, atol=1e-12)


def test_cli_walkthrough_defaults_reach_two_percent(tmp_path):
    """The walk-through's command on the shipped instrument file: <= 2 % RMS of the loop height."""
    from hemkit.cli import main

    data = EXAMPLES / "data" / "pzt_disc_loop1.csv"
    out = tmp_path / "cal"
    rc = main(["calibrate", str(data), "--model", P180, "--inputs", "Vforce", "--outputs", "Charge",
               "--time", "Time", "--thickness", "2e-4", "--area", "1e-4",
               "--fit", "remanence_polarization,inverse_susceptibility,coercive_mean,coercive_log_std,"
               "interaction_std", "--rates", "athermal", "--method", "slow_input", "--grid", "24",
               "--out", str(out), "--quiet"])  # fmt: skip
    assert rc == 0
    report = (out / "report.md").read_text()
    pct = float(report.split("% of the loop")[0].rsplit("(", 1)[1])
    assert pct <= 2.0
    assert "initial state pzt_disc_loop1: depoled (fitted among named states" in report
    assert "lag-1 autocorrelation" in report and "effective sample size" in report
    fitted = hk.load_preset(out / "fitted.toml")
    assert fitted.method == "slow_input" and fitted.initial_state == "depoled"
    assert detect_settling(np.loadtxt(data, delimiter=",", skiprows=1)[:, 1]) == 100  # the settling rows


def test_example_generator_is_deterministic(tmp_path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("gen", EXAMPLES / "make_instrument_csv.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    gen.N_LOOP = 80  # a short run of the same code (the shipped files use 800)
    gen.N_SETTLE = 10
    a = [p.read_text() for p in gen.write(tmp_path / "a")]
    b = [p.read_text() for p in gen.write(tmp_path / "b")]
    assert a == b and a[0] != a[1]
    head = a[0].splitlines()
    assert head[0] == "Time,Vforce,Charge" and len(head) == 91
