"""The HEM-vs-baselines comparison: computed verdicts, the small HEM fit, the CLI."""

import os
import subprocess
import sys

import numpy as np
import pytest

from hemkit.reproduce.baselines import MODELS, Comparison, fit_hem, make_records

ENV = {**os.environ, "PYTHONWARNINGS": "ignore", "MPLBACKEND": "Agg"}


def _fake(scores):
    c = Comparison(fast=True, seeds=[0, 1], relaxation_time=7.0)
    for (world, model, metric), vals in scores.items():
        for v in vals:
            c.add(world, model, metric, v)
    return c


def test_verdicts_are_computed_from_the_numbers():
    c = _fake(
        {
            ("HEM", "PI", "train"): [1.0, 1.2],
            ("HEM", "Preisach", "train"): [3.0, 3.2],
            ("HEM", "GPI", "minor"): [2.0, 2.0],
            ("HEM", "PI", "minor"): [2.01, 2.03],
        }
    )
    assert c.winner("HEM", "train")[:2] == ("PI", pytest.approx(1.1))
    assert c._compare_two("HEM", "train").startswith("PI wins (1.10 ± 0.10, 2.8x lower than Preisach")
    assert c._compare_two("HEM", "minor").startswith("GPI and PI tie")
    # swap the numbers: the verdict follows
    c2 = _fake({("HEM", "PI", "train"): [3.0, 3.2], ("HEM", "Preisach", "train"): [1.0, 1.2]})
    assert c2._compare_two("HEM", "train").startswith("Preisach wins")


def test_records_have_noise_offset_and_the_rate_record_is_faster():
    recs, truth, init = make_records("PI", True, np.random.default_rng(0))
    tr = recs["train"]
    assert np.std(tr.outputs - tr.clean) == pytest.approx(
        0.005 * np.ptp(tr.clean[tr.skip :] - tr.offset), rel=0.2
    )
    assert tr.offset == 0.02
    assert recs["rate"].timepts[-1] == pytest.approx(tr.timepts[-1] / 10)
    # a rate-independent world: the faster sweep gives the same outputs
    np.testing.assert_allclose(recs["rate"].clean, tr.clean, rtol=0, atol=1e-12)


@pytest.mark.slow
def test_fit_hem_recovers_athermal_parameters():
    import hemkit as hk

    p = hk.load_preset("pzt_180deg_smith2005")
    m = hk.Ferroelectric180(
        p.material, p.densities, hk.GridParams(16, 16), rates="athermal", method="slow_input"
    )
    t = np.linspace(0, 4, 801)
    u = 2e6 * np.sin(2 * np.pi * t) * (1 - 0.15 * t)
    y = m.simulate(t, u, initial_state="depoled").outputs[0] + 0.01
    fit = fit_hem(t, u, y, rates="athermal", skip=50)
    # the slow-input objective is a staircase in the density widths: a noise-free self-fit gets
    # close (< 1 % of the ~1 C/m^2 loop height), not exact
    r = fit.model.simulate(t, u, initial_state="depoled").outputs[0] + fit.offset - y
    assert np.sqrt(np.mean(r[50:] ** 2)) < 0.01
    assert fit.offset == pytest.approx(0.01, abs=5e-3)
    assert fit.parameters["remanence_polarization"] == pytest.approx(0.3, rel=0.03)
    assert fit.parameters["coercive_mean"] == pytest.approx(p.densities.coercive_mean, rel=0.03)


@pytest.mark.slow  # the whole comparison campaign through the CLI (~70 s loaded)
def test_cli_compare_fast(tmp_path):
    out = tmp_path / "cmp"
    r = subprocess.run(
        [sys.executable, "-m", "hemkit.cli", "compare", "--fast", "--seeds", "1", "--out", str(out)],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    text = (out / "report.md").read_text()
    assert "## Where each model wins (computed)" in text
    for world in ("HEM", "PI", "Preisach"):
        assert f"## {world} world" in text
        assert (out / f"compare_loops_{world}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for m in MODELS:
        assert f"| {m} |" in text
    assert "HEM world: training RMS" in r.stdout
    rows = (out / "scores.csv").read_text().splitlines()
    assert rows[0] == "world,model,metric,seed,value" and len(rows) > 40


def test_cli_compare_user_errors(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "hemkit.cli", "compare", "--fast", "--seeds", "0"],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=60,
        cwd=tmp_path,
    )
    assert r.returncode == 2 and "hemkit: error: --seeds must be >= 1" in r.stderr
    assert "Traceback" not in r.stderr


# ---------------------------------------------------------------------------- the user's own records


def test_compare_records_on_the_shipped_instrument_loops(tmp_path):
    """Train on loop 1, hold out loop 2 (the same device after cycling); CLI and library."""
    from pathlib import Path

    from hemkit.calibrate import read_record
    from hemkit.classical.own_data import DATA_MODELS, compare_records
    from hemkit.cli import main

    data = Path(__file__).resolve().parents[1] / "examples" / "data"
    kw = dict(inputs=("Vforce",), outputs=("Charge",), time="Time", input_scale=1 / 2e-4,
              output_scale=1 / 1e-4, skip="auto")  # fmt: skip
    recs = [read_record(data / f"pzt_disc_loop{k}.csv", **kw) for k in (1, 2)]
    res = compare_records(recs, grid=12)
    assert set(res.n_parameters) == set(DATA_MODELS)
    assert res.n_parameters["HEM"] == 6 and res.n_parameters["Bouc-Wen"] == 6
    assert res.n_parameters["Preisach"] == 16 * 17 // 2 + 2
    train, held = (r.name for r in recs)
    # the HEM describes a ferroelectric loop with 6 numbers better than PI's 22 and BW's 6
    assert res.rms_percent[("HEM", train)] < 0.5 * res.rms_percent[("PI", train)]
    assert res.rms_percent[("HEM", train)] < 0.5 * res.rms_percent[("Bouc-Wen", train)]
    # the device changed: every model does worse on the held-out loop
    for m in DATA_MODELS:
        assert res.rms_percent[(m, held)] > res.rms_percent[(m, train)]
    assert "held out" in res.table()
    out = tmp_path / "cmp"
    rc = main(["compare", str(data / "pzt_disc_loop1.csv"), "--held-out", str(data / "pzt_disc_loop2.csv"),
               "--inputs", "Vforce", "--outputs", "Charge", "--time", "Time", "--thickness", "2e-4",
               "--area", "1e-4", "--grid", "12", "--out", str(out), "--quiet"])  # fmt: skip
    assert rc == 0
    rows = (out / "scores.csv").read_text().splitlines()
    assert rows[0] == f"model,parameters,fit_seconds,{train},{held}" and len(rows) == 1 + len(DATA_MODELS)
    assert "Bouc-Wen" in (out / "report.md").read_text()


def test_held_out_residual_refits_the_offset():
    from hemkit.classical.own_data import _pct

    rng = np.random.default_rng(1)
    y = np.sin(np.linspace(0, 6, 50))
    pred = y + 0.3 + 0.01 * rng.standard_normal(50)
    best = min(np.sqrt(np.mean((y - pred - c) ** 2)) for c in np.linspace(-0.5, 0.0, 5001))
    assert _pct(y, pred, True) == pytest.approx(100 * best / np.ptp(y), rel=1e-4)
    assert _pct(y, pred, False) > 10 * _pct(y, pred, True)  # training: the offset is the model's own
