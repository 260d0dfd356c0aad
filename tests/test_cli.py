import csv
import os
import re
import subprocess
import sys

import numpy as np
import pytest

ENV = {**os.environ, "PYTHONWARNINGS": "ignore"}


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "hemkit.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=ENV,
        timeout=300,
    )


def test_demo_writes_csv_and_pngs(tmp_path):
    out = tmp_path / "demo"
    r = run("demo", "--out", str(out), "--grid", "8", "--duration", "0.2")
    assert r.returncode == 0, r.stderr
    assert "simulated 201 steps" in r.stdout
    for name in ("demo_loop.png", "demo_timeseries.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = list(csv.reader((out / "demo.csv").open()))
    assert rows[0] == ["time_s", "field_V_per_m", "polarization_C_per_m2"]
    assert len(rows) == 202
    assert float(rows[-1][0]) == pytest.approx(0.2)


def test_demo_quiet_prints_nothing(tmp_path):
    r = run("demo", "--out", str(tmp_path / "q"), "--grid", "8", "--duration", "0.05", "--quiet")
    assert r.returncode == 0 and r.stdout == ""


@pytest.mark.parametrize(
    "args,message",
    [
        (("demo", "--preset", "nope"), "no preset or file named 'nope'"),
        (("demo", "--preset", "pzt_90deg_smith2005"), "not ferro180"),
        (("demo", "--duration", "-1"), "--duration must be > 0"),
        (("demo", "--grid", "6"), "multiple of 4"),
        (("presets", "missing"), "no preset or file named"),
    ],
)
def test_user_errors_exit_2_with_one_line(args, message, tmp_path):
    r = run(*args, "--quiet", cwd=tmp_path) if args[0] == "demo" else run(*args, cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_out_that_is_a_file_is_refused(tmp_path):
    f = tmp_path / "file"
    f.write_text("keep me")
    r = run("demo", "--out", str(f), "--grid", "8", "--duration", "0.05")
    assert r.returncode == 2 and "not a directory" in r.stderr
    assert f.read_text() == "keep me"


def test_presets_list_and_show():
    r = run("presets")
    assert r.returncode == 0 and "pzt_180deg_smith2005" in r.stdout and "pzt_90deg_smith2005" in r.stdout
    r = run("presets", "pzt_90deg_smith2005")
    assert r.returncode == 0 and "ferro90" in r.stdout and "[actuator]" in r.stdout


def test_help_and_unknown_command():
    assert run("--help").returncode == 0
    assert "demo" in run("--help").stdout
    r = run("frobnicate")
    assert r.returncode == 2 and "invalid choice" in r.stderr


def _write(path, text):
    path.write_text(text)
    return str(path)


def test_simulate_from_csv_and_mat_with_plots(tmp_path):
    t = np.linspace(0, 0.2, 41)
    rows = "t,u\n" + "\n".join(f"{float(a)!r},{float(1e6 * np.sin(20 * a))!r}" for a in t)
    csv_in = _write(tmp_path / "in.csv", rows)
    r = run(
        "simulate",
        "pzt_180deg_smith2005",
        "--input",
        csv_in,
        "--grid",
        "8",
        "--mat",
        "--plot",
        "--out",
        str(tmp_path / "o1"),
    )
    assert r.returncode == 0, r.stderr
    out = tmp_path / "o1"
    assert (out / "simulate_loop.png").read_bytes()[:4] == b"\x89PNG"
    from scipy.io import loadmat, savemat

    assert loadmat(out / "simulate.mat")["outputs"].shape == (1, 41)
    savemat(tmp_path / "in.mat", {"t": t, "u": 1e6 * np.sin(20 * t)})
    r2 = run(
        "simulate",
        "pzt_180deg_smith2005",
        "--input",
        str(tmp_path / "in.mat"),
        "--grid",
        "8",
        "--out",
        str(tmp_path / "o2"),
        "--quiet",
    )
    assert r2.returncode == 0 and r2.stdout == ""
    a = np.loadtxt(out / "simulate.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(tmp_path / "o2" / "simulate.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(a, b, rtol=1e-15)


def test_simulate_sma_signal_and_invert_flags(tmp_path):
    r = run(
        "simulate",
        "sma_niti_illustrative",
        "--grid",
        "8",
        "--signal",
        "sine",
        "--amplitude",
        "40",
        "--offset",
        "345",
        "--frequency",
        "0.02",
        "--duration",
        "50",
        "--dt",
        "0.5",
        "--stress",
        "2e8",
        "--out",
        str(tmp_path / "s"),
    )
    assert r.returncode == 0, r.stderr
    header = (tmp_path / "s" / "simulate.csv").read_text().splitlines()[0]
    assert header == "time_s,stress_Pa,temperature_K,strain"
    target = tmp_path / "target.csv"
    target.write_text("t,y\n0,0.3\n0.05,0.31\n0.1,0.9\n0.15,0.2\n")
    r = run(
        "invert",
        "pzt_180deg_smith2005",
        "--grid",
        "48",
        "--dt",
        "0.05",
        "--target",
        str(target),
        "--out",
        str(tmp_path / "i"),
        "--mat",
    )
    assert r.returncode == 0, r.stderr
    assert "1 infeasible" in r.stdout and r.stderr.count("hemkit: warning: 1 of 3 target(s) were infeasible") == 1
    lines = (tmp_path / "i" / "invert.csv").read_text().splitlines()
    assert lines[0].endswith("forward_calls,infeasible,nonmonotone,exact")
    assert lines[3].split(",")[5] == "1"  # the 0.9 C/m^2 target is beyond saturation


def test_invert_from_signal(tmp_path):
    r = run(
        "invert",
        "pzt_90deg_smith2005",
        "--grid",
        "16",
        "--signal",
        "sine",
        "--amplitude",
        "9e5",
        "--offset",
        "1e6",
        "--frequency",
        "3",
        "--duration",
        "0.3",
        "--warm-start",
        "--plot",
        "--out",
        str(tmp_path / "w"),
    )
    assert r.returncode == 0, r.stderr
    assert "0 infeasible" in r.stdout and (tmp_path / "w" / "invert.png").exists()


def test_reproduce_fast_writes_report_with_every_item(tmp_path):
    r = run("reproduce", "all", "--fast", "--quiet", "--out", str(tmp_path / "rep"))
    assert r.returncode == 0, r.stderr
    report = (tmp_path / "rep" / "report.md").read_text()
    for title in (
        "Fig. 2.2",
        "Fig. 2.3",
        "Fig. 2.4",
        "Fig. 2.5",
        "Table 2.2",
        "Table 2.3",
        "Figs. 3.8-3.9",
        "Figs. 3.12-3.13",
        "Figs. 3.14-3.17",
        "Table 3.2",
    ):
        assert title in report
    pngs = list((tmp_path / "rep").glob("*.png"))
    assert len(pngs) >= 20 and all(p.read_bytes()[:4] == b"\x89PNG" for p in pngs)
    for name in re.findall(r"\]\(([^)]+)\)", report):
        assert (tmp_path / "rep" / name).exists(), name


@pytest.mark.parametrize(
    "content,args,message",
    [
        (None, ("simulate", "pzt_180deg_smith2005", "--input", "missing.csv"), "not found"),
        (
            "t,u\n0,1\n0.1,abc\n0.2,3\n",
            ("simulate", "pzt_180deg_smith2005"),
            "line 3: u = 'abc' is not a number",
        ),
        ("when,what\n0,1\n1,2\n2,3\n", ("simulate", "pzt_180deg_smith2005"), "missing column(s) t, u"),
        ("t,u\n0,1\n0.1\n0.2,3\n", ("simulate", "pzt_180deg_smith2005"), "line 3: expected 2 values"),
        ("t,u\n0,1\n0.1,nan\n0.2,3\n", ("simulate", "pzt_180deg_smith2005"), "is not finite"),
        (
            "t,stress,temperature\n0,1e8,300\n1,1e8,-4\n2,1e8,300\n",
            ("simulate", "sma_niti_illustrative"),
            "temperature must be > 0 K",
        ),
        (
            "t,y\n0,0\n0.1,0\n0.3,0\n",
            ("invert", "pzt_180deg_smith2005", "--dt", "0.1", "--grid", "8"),
            "uniform time steps",
        ),
        (None, ("simulate", "no_such_preset"), "no preset or file named"),
        (None, ("simulate", "pzt_180deg_smith2005", "--dt", "-1"), "--dt must be > 0"),
        (None, ("simulate", "sma_niti_illustrative", "--signal", "sine"), "needs --stress"),
        (
            None,
            ("invert", "sma_niti_illustrative", "--grid", "8", "--signal", "sine", "--stress", "1.5e8"),
            "not a tabulated stress",
        ),
    ],
)
def test_cli_error_paths(tmp_path, content, args, message):
    args = list(args)
    if content is not None:
        f = tmp_path / "input.csv"
        f.write_text(content)
        args += ["--target" if args[0] == "invert" else "--input", str(f)]
    r = run(*args, "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert message in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o" / "simulate.csv").exists()


def test_reproduce_unknown_chapter():
    r = run("reproduce", "ch9")
    assert r.returncode == 2 and "invalid choice" in r.stderr


def test_long_jobs_run_in_chunks_with_the_same_numbers(tmp_path):
    """Above PROGRESS_WORK the CLI runs in chunks (progress bar); results equal one run."""
    import hemkit as hk
    from hemkit.cli import PROGRESS_WORK
    from hemkit.signals import biased_minor_loops

    r = run(
        "simulate",
        "pzt_180deg_smith2005",
        "--grid",
        "80",
        "--duration",
        "4",
        "--dt",
        "1e-3",
        "--rates",
        "athermal",
        "--out",
        str(tmp_path / "s"),
    )
    assert r.returncode == 0, r.stderr
    m = hk.Ferroelectric180.from_preset(rates="athermal")
    assert 4001 * m._w.size > PROGRESS_WORK
    t = np.arange(0.0, 4.0 + 5e-4, 1e-3)
    ref = m.simulate(t, 2e6 * np.sin(2 * np.pi * t))
    got = np.loadtxt(tmp_path / "s" / "simulate.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(got[:, 2], ref.polarization, rtol=0, atol=1e-14)
    r = run(
        "invert",
        "pzt_180deg_smith2005",
        "--grid",
        "80",
        "--signal",
        "minor-loops",
        "--dt",
        "0.05",
        "--out",
        str(tmp_path / "i"),
    )
    assert r.returncode == 0, r.stderr
    mt = hk.Ferroelectric180.from_preset(dt=0.05, table="shifted")
    t, e = biased_minor_loops()
    inv = hk.invert(mt, t, mt.simulate(t, e).polarization)
    got = np.loadtxt(tmp_path / "i" / "invert.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(got[1:, 2], inv.inputs[1:], rtol=0, atol=1e-6)
    np.testing.assert_allclose(got[1:, 3], inv.outputs[1:], rtol=0, atol=1e-15)
