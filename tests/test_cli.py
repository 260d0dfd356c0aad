import contextlib
import csv
import io
import os
import re
import subprocess
import sys
import traceback
import warnings

import numpy as np
import pytest

ENV = {**os.environ, "PYTHONWARNINGS": "ignore"}


def run(*args, cwd=None):
    """``python -m hemkit.cli *args`` in this process: (returncode, stdout, stderr) as a subprocess.

    A process per call cost ~1.5 s CPU of interpreter, import and numba-cache start-up, most of
    this file's time (issue 22); tests that need a process of their own (signals, concurrent
    runs, the environment) start one with ``subprocess`` directly.
    """
    from hemkit.cli import main

    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the subprocess's PYTHONWARNINGS=ignore
            try:
                code = main([str(a) for a in args])
            except SystemExit as exc:  # argparse, --help, --version
                code = exc.code if isinstance(exc.code, int) else int(exc.code is not None)
                if isinstance(exc.code, str):
                    print(exc.code, file=sys.stderr)
            except Exception:  # an uncaught error: what the interpreter would print, exit 1
                traceback.print_exc()
                code = 1
    finally:
        os.chdir(here)
    return subprocess.CompletedProcess(args, code, out.getvalue(), err.getvalue())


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
    assert (
        "1 infeasible" in r.stdout
        and r.stderr.count("hemkit: warning: 1 of 3 target(s) were infeasible") == 1
    )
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


@pytest.mark.slow  # every reproduction item end to end (~2 min loaded); the items have their own tests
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


# ---------------------------------------------------------------------------- hardening: signals, disk
import signal  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import hemkit as hk  # noqa: E402
from hemkit import cli  # noqa: E402
from hemkit.cli import simulate as cli_simulate  # noqa: E402

BASE_TOML = (Path(hk.params._preset_dir()) / "pzt_180deg_smith2005.toml").read_text()


def one_error_line(r):
    lines = r.stderr.strip().splitlines()
    return (
        r.returncode == 2
        and "Traceback" not in r.stderr
        and len(lines) == 1
        and lines[0].startswith("hemkit: error: ")
    )


def leftovers(folder):
    return sorted(p.name for p in Path(folder).iterdir()) if Path(folder).exists() else []


def _mat(path, **arrays):
    from scipy.io import savemat

    savemat(path, arrays)
    return str(path)


def _toml(tmp_path, text, name="p.toml"):
    (tmp_path / name).write_bytes(text if isinstance(text, bytes) else text.encode())
    return str(tmp_path / name)


def _sub(pattern, repl):
    out, n = re.subn(pattern, repl, BASE_TOML, count=1, flags=re.M)
    assert n == 1
    return out


def _top(key, section):
    """A preset whose [section] is replaced by a top-level ``section = 5`` (not a table)."""
    body = re.sub(rf"^\[{section}\]\n(?:(?!\[).*\n)*", "", BASE_TOML, flags=re.M)
    return f"{key} = 5\n" + body


def _traceback_cases(tmp_path):
    one = _mat(tmp_path / "one.mat", t=np.array([0.0]), u=np.array([1.0]))
    text = _mat(tmp_path / "str.mat", t="abc", u="def")
    cell = _mat(tmp_path / "cell.mat", t=np.arange(5.0), u=np.array([[1.0], [2.0, 3.0]], dtype=object))
    struct = _mat(tmp_path / "struct.mat", t=np.arange(5.0), u={"a": 1.0})
    cplx = _mat(tmp_path / "cplx.mat", t=np.arange(5.0), u=np.arange(5.0) + 1j)
    two = _mat(tmp_path / "two.mat", t=np.arange(5.0), u=np.ones((2, 5)))
    sim = ["simulate", "pzt_180deg_smith2005", "--grid", "8"]
    levels = _toml(tmp_path, _sub(r"^n_levels = .*$", "n_levels = 100000000"), "levels.toml")
    return {
        "mat_one_sample": (sim + ["--input", one], "needs at least 2 samples, got 1"),
        "dt_10": (sim + ["--dt", "10"], "gives 1 sample; need at least 2"),
        "duration_1e-9": (sim + ["--duration", "1e-9"], "gives 1 sample"),
        "dt_1e-300": (sim + ["--dt", "1e-300"], "too many to store"),
        "duration_inf": (sim + ["--duration", "inf"], "--duration must be a finite number"),
        "duration_nan": (sim + ["--duration", "nan"], "--duration must be a finite number"),
        "dt_1e-9_memory": (sim + ["--dt", "1e-9"], "of memory"),
        "triangle_frequency_0": (
            sim + ["--signal", "triangle", "--frequency", "0"],
            "--frequency must be > 0",
        ),
        "mat_string": (sim + ["--input", text], "is a string; expected a real numeric vector"),
        "mat_cell": (sim + ["--input", cell], "is a cell array"),
        "mat_struct": (sim + ["--input", struct], "is a struct"),
        "mat_complex": (sim + ["--input", cplx], "is complex"),
        "mat_2xN": (sim + ["--input", two], "has shape (2, 5); expected a vector"),
        "toml_string_number": (
            [
                "simulate",
                _toml(tmp_path, _sub(r"^remanence_polarization = .*$", 'remanence_polarization = "0.3"')),
            ],
            "remanence_polarization must be a number, got string '0.3'",
        ),
        "toml_grid_5": (
            ["simulate", _toml(tmp_path, _top("grid", "grid"), "g.toml")],
            "grid must be a [grid]",
        ),
        "toml_densities_5": (
            ["simulate", _toml(tmp_path, _top("densities", "densities"), "d.toml")],
            "densities must be a [densities] section",
        ),
        "toml_input_5": (
            ["simulate", _toml(tmp_path, _top("input", "input"), "i.toml")],
            "input must be a [input]",
        ),
        "toml_model_x": (
            [
                "simulate",
                _toml(
                    tmp_path,
                    'model = "x"\n' + re.sub(r"^\[model\]\n(?:(?!\[).*\n)*", "", BASE_TOML, flags=re.M),
                    "m.toml",
                ),
            ],
            "model must be a [model] section",
        ),
        "toml_scales_abc": (
            [
                "simulate",
                _toml(tmp_path, _sub(r"^interaction_scales = .*$", 'interaction_scales = "abc"'), "s.toml"),
            ],
            "interaction_scales must be an array of numbers, got string 'abc'",
        ),
        "toml_range_3": (
            [
                "simulate",
                _toml(
                    tmp_path,
                    _sub(r"^n_interaction = 80", "n_interaction = 80\ncoercive_range = [0, 1, 2]"),
                    "r.toml",
                ),
            ],
            "coercive_range must be an array of 2 numbers",
        ),
        "toml_nested": (
            [
                "simulate",
                _toml(tmp_path, _sub(r"^coercive_scales = .*$", "coercive_scales = [[1.0]]"), "n.toml"),
            ],
            "coercive_scales[0] must be a number",
        ),
        "toml_not_utf8": (
            ["simulate", _toml(tmp_path, BASE_TOML.encode().replace(b"# PZT", b"# PZT \xe9"), "l.toml")],
            "not a UTF-8 TOML file",
        ),
        "grid_100000": (["simulate", "pzt_180deg_smith2005", "--grid", "100000"], "of memory"),
        "grid_30000": (["simulate", "pzt_180deg_smith2005", "--grid", "30000"], "of memory"),
        "invert_n_levels_1e8": (["invert", levels], "table (100000000 levels)"),
        "remanence_1e308": (
            [
                "simulate",
                _toml(
                    tmp_path,
                    _sub(r"^remanence_polarization = .*$", "remanence_polarization = 1e308"),
                    "b.toml",
                ),
                "--grid",
                "8",
            ],
            "outputs would overflow",
        ),
        "grid_0": (sim[:2] + ["--grid", "0"], "--grid must be a positive integer"),
    }


CASES = [
    "mat_one_sample", "dt_10", "duration_1e-9", "dt_1e-300", "duration_inf", "duration_nan", "dt_1e-9_memory",
    "triangle_frequency_0", "mat_string", "mat_cell", "mat_struct", "mat_complex", "mat_2xN",
    "toml_string_number", "toml_grid_5", "toml_densities_5", "toml_input_5", "toml_model_x",
    "toml_scales_abc",
    "toml_range_3", "toml_nested", "toml_not_utf8", "grid_100000", "grid_30000", "invert_n_levels_1e8",
    "remanence_1e308", "grid_0",
]  # fmt: skip


@pytest.mark.parametrize("case", CASES)
def test_former_tracebacks_are_one_line_errors(tmp_path, case):
    args, message = _traceback_cases(tmp_path)[case]
    r = run(*args, "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert one_error_line(r), (r.returncode, r.stderr)
    assert message in r.stderr
    assert leftovers(tmp_path / "o") == []


def test_memory_refusal_says_needed_and_available_and_can_be_overridden(tmp_path):
    r = run("simulate", "pzt_180deg_smith2005", "--grid", "100000", "--out", str(tmp_path / "o"))
    assert one_error_line(r)
    assert re.search(r"needs about [\d.]+ GiB of memory .* but [\d.]+ \w+ is available", r.stderr)
    assert "--no-memory-check" in r.stderr
    # the expert override skips the check (a feasible job then runs normally)
    r = run(
        "simulate", "pzt_180deg_smith2005", "--grid", "8", "--no-memory-check", "--out", str(tmp_path / "p")
    )
    assert r.returncode == 0, r.stderr


def test_huge_field_warns_once_and_inf_output_is_refused(tmp_path):
    f = tmp_path / "big.csv"
    f.write_text("t,u\n0,0\n0.001,1e8\n0.002,0\n")  # 50 x the range; P ~ E/eta = 9.7 C/m^2: extrapolated
    r = run(
        "simulate", "pzt_180deg_smith2005", "--grid", "8", "--input", str(f), "--out", str(tmp_path / "o")
    )
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("1 of 3 input samples lie far outside the preset's calibrated range") == 1
    for big in ("1e300", "1.7e308"):  # P ~ 1e293 C/m^2 (absurd) or inf: refused, after the range warning
        f.write_text(f"t,u\n0,0\n0.001,{big}\n0.002,0\n")
        r = run(
            "simulate", "pzt_180deg_smith2005", "--grid", "8", "--input", str(f), "--out", str(tmp_path / "p")
        )
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 2 and "Traceback" not in r.stderr, r.stderr
        assert "far outside the preset's calibrated range" in lines[0]
        assert lines[1].startswith("hemkit: error: the polarization reaches") or "overflow" in lines[1]
        assert leftovers(tmp_path / "p") == []


def test_concurrent_runs_never_mix_a_file(tmp_path):
    out = tmp_path / "o"
    args = [sys.executable, "-m", "hemkit", "simulate", "pzt_180deg_smith2005", "--grid", "16", "--duration",
            "20", "--out", str(out), "--quiet"]  # fmt: skip
    ps = [
        subprocess.Popen(args + ["--overwrite"], env=ENV, stderr=subprocess.PIPE, text=True) for _ in range(2)
    ]
    errs = [p.communicate(timeout=300)[1] for p in ps]
    assert [p.returncode for p in ps] == [0, 0], errs
    data = np.loadtxt(out / "simulate.csv", delimiter=",", skiprows=1)
    assert data.shape == (20001, 3)
    assert (np.diff(data[:, 0]) > 0).all()
    assert leftovers(out) == ["simulate.csv"]
    # without --overwrite exactly one of two racing runs may create the file
    out2 = tmp_path / "o2"
    args[args.index(str(out))] = str(out2)
    ps = [subprocess.Popen(args, env=ENV, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    errs = [p.communicate(timeout=300)[1] for p in ps]
    assert sorted(p.returncode for p in ps) == [0, 2], errs
    assert "already exists; pass --overwrite" in "".join(errs)
    assert np.loadtxt(out2 / "simulate.csv", delimiter=",", skiprows=1).shape == (20001, 3)
    assert leftovers(out2) == ["simulate.csv"]


def test_existing_outputs_are_refused_before_computing(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "simulate.csv").write_text("keep")
    t0 = time.perf_counter()
    r = run("simulate", "pzt_180deg_smith2005", "--grid", "80", "--duration", "3000", "--out", str(out))
    assert one_error_line(r) and "simulate.csv already exists; pass --overwrite" in r.stderr
    assert time.perf_counter() - t0 < 60  # 3e6 steps on 80x80 would take minutes
    assert (out / "simulate.csv").read_text() == "keep" and leftovers(out) == ["simulate.csv"]
    r = run("simulate", "pzt_180deg_smith2005", "--grid", "8", "--out", str(out), "--overwrite", "--quiet")
    assert r.returncode == 0 and (out / "simulate.csv").read_text().startswith("time_s,")


def test_unwritable_out_is_refused_before_computing(tmp_path):
    t0 = time.perf_counter()
    r = run(
        "simulate", "pzt_180deg_smith2005", "--grid", "80", "--duration", "3000", "--out", "/proc/hemkit-x"
    )
    assert one_error_line(r), r.stderr
    assert time.perf_counter() - t0 < 60


def _start(tmp_path, *extra):
    out = tmp_path / "o"
    p = subprocess.Popen(
        [sys.executable, "-m", "hemkit", "simulate", "pzt_180deg_smith2005", "--grid", "40", "--duration",
         "600", "--out", str(out), *extra],
        env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    if out.exists():  # wait well past the start-up (imports) the way a slow machine needs
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "hemkit", "presets"], env=ENV, capture_output=True)
        time.sleep(3 * (time.perf_counter() - t0) + 1.0)
    deadline = time.time() + 120
    while time.time() < deadline and not out.exists():  # the folder appears once the run is set up
        time.sleep(0.05)
    time.sleep(1.0)
    return p, out


def test_ctrl_c_exits_130_with_one_line_and_no_partial_file(tmp_path):
    p, out = _start(tmp_path, "--plot", "--mat")
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert err.strip().splitlines() == ["hemkit: interrupted; partial outputs were removed"]
    assert leftovers(out) == []  # the folder this run created is gone, no *.part files


def test_ctrl_c_keeps_a_previous_complete_output(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "simulate.csv").write_text("previous run")
    p, _ = _start(tmp_path, "--overwrite")
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130 and len(err.strip().splitlines()) == 1
    assert leftovers(out) == ["simulate.csv"] and (out / "simulate.csv").read_text() == "previous run"


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_interrupt_swallowed_by_a_gc_callback_still_exits_130(tmp_path, monkeypatch, capsys):
    """The '1 in 16' case: a KeyboardInterrupt raised inside a weakref callback is discarded by
    Python ('Exception ignored in ...'); the recorded flag makes the run exit 130 anyway."""
    import gc
    import weakref

    real = cli_simulate._simulate_chunked

    class Obj:
        pass

    def chunked(*a, **k):
        resp = real(*a, **k)
        o = Obj()
        weakref.finalize(o, lambda: (os.kill(os.getpid(), signal.SIGINT), time.sleep(0.05), sum(range(1000))))
        del o
        gc.collect()
        return resp

    monkeypatch.setattr(cli_simulate, "_simulate_chunked", chunked)
    code = cli.main(["simulate", "pzt_180deg_smith2005", "--grid", "8", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 130, err
    assert "hemkit: interrupted" in err
    assert leftovers(tmp_path / "o") == []


def test_full_disk_exit_2_and_no_empty_png(tmp_path, monkeypatch, capsys):
    import errno

    def savefig(fig, path):
        Path(path).write_bytes(b"")  # the 0-byte file a full disk leaves
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(cli_simulate, "savefig", savefig)
    code = cli.main(
        ["simulate", "pzt_180deg_smith2005", "--grid", "8", "--plot", "--out", str(tmp_path / "o")]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "No space left on device" in err[0]
    assert leftovers(tmp_path / "o") == []


def test_reproduce_interrupted_leaves_no_stale_report(tmp_path, monkeypatch, capsys):
    import hemkit.reproduce as rep

    out = tmp_path / "rep"
    out.mkdir()
    (out / "old.txt").write_text("unrelated")

    def fake(chapters, stage, fast, progress):
        (Path(stage) / "fig.png").write_bytes(b"\x89PNG")
        (Path(stage) / "report.md").write_text("# half")
        raise KeyboardInterrupt

    monkeypatch.setattr(rep, "reproduce", fake)
    assert cli.main(["reproduce", "ch2", "--fast", "--quiet", "--out", str(out)]) == 130
    assert leftovers(out) == ["old.txt"]


def test_reads_its_own_output_back_and_bom(tmp_path):
    r = run(
        "simulate", "pzt_180deg_smith2005", "--grid", "8", "--duration", "0.2", "--out", str(tmp_path / "a")
    )
    assert r.returncode == 0, r.stderr
    a = tmp_path / "a" / "simulate.csv"
    r = run(
        "simulate", "pzt_180deg_smith2005", "--grid", "8", "--input", str(a), "--out", str(tmp_path / "b")
    )
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "b" / "simulate.csv").read_text() == a.read_text()
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + a.read_bytes())
    r = run(
        "simulate", "pzt_180deg_smith2005", "--grid", "8", "--input", str(bom), "--out", str(tmp_path / "c")
    )
    assert r.returncode == 0, r.stderr
    # the simulate output is a valid inverse target (its polarization column), dt from the file
    r = run("invert", "pzt_180deg_smith2005", "--grid", "8", "--target", str(a), "--out", str(tmp_path / "i"))
    assert r.returncode == 0, r.stderr


def test_table_models_take_dt_from_the_file(tmp_path):
    t = np.arange(0.0, 1.0 + 1e-9, 0.05)
    f = tmp_path / "in.csv"
    f.write_text("t,u\n" + "\n".join(f"{float(a)!r},{float(1e6 * np.sin(2 * np.pi * a))!r}" for a in t))
    r = run("simulate", "pzt_180deg_smith2005", "--grid", "8", "--table", "shifted", "--input", str(f),
            "--out", str(tmp_path / "s"))  # fmt: skip
    assert r.returncode == 0, r.stderr
    r = run("invert", "pzt_180deg_smith2005", "--grid", "8", "--input", str(f), "--out", str(tmp_path / "i"))
    assert r.returncode == 0, r.stderr
    r = run("invert", "pzt_180deg_smith2005", "--grid", "8", "--input", str(f), "--dt", "0.01",
            "--out", str(tmp_path / "j"))  # fmt: skip
    assert r.returncode == 0 and "--dt 0.01 ignored: the input's times have the step 0.05 s" in r.stderr


def test_invert_refuses_input_and_target_together(tmp_path):
    f = tmp_path / "x.csv"
    f.write_text("t,u\n0,0\n0.05,1\n0.1,2\n")
    r = run("invert", "pzt_180deg_smith2005", "--grid", "8", "--input", str(f), "--target", str(f),
            "--out", str(tmp_path / "o"))  # fmt: skip
    assert one_error_line(r) and "either --target" in r.stderr


def test_ignored_options_warn_in_one_line(tmp_path):
    r = run("simulate", "pzt_180deg_smith2005", "--grid", "8", "--signal", "minor-loops", "--dt", "0.05",
            "--duration", "9", "--frequency", "3", "--out", str(tmp_path / "o"))  # fmt: skip
    assert r.returncode == 0, r.stderr
    lines = r.stderr.strip().splitlines()
    assert lines == ["hemkit: warning: --duration, --frequency ignored by --signal minor-loops "
                     "(a fixed sequence; docs/guide.md)"]  # fmt: skip


def test_method_rates_and_initial_state_choices_are_listed_and_reachable(tmp_path):
    h = run("simulate", "--help").stdout
    for word in ("thermal, activation, activation_quadratic, athermal", "poled, poled_negative, depoled",
                 "bdf2", "slow_input"):  # fmt: skip
        assert word in " ".join(h.split()), word
    r = run(
        "simulate", "pzt_180deg_smith2005", "--grid", "8", "--method", "bdf2", "--out", str(tmp_path / "b")
    )
    assert r.returncode == 0 and "method='bdf2'" in r.stdout
    r = run("simulate", "pzt_180deg_smith2005", "--grid", "8", "--method", "slow_input", "--rates",
            "athermal", "--out", str(tmp_path / "s"))  # fmt: skip
    assert r.returncode == 0 and "method='slow_input'" in r.stdout, r.stderr
    r = run("simulate", "pzt_180deg_smith2005", "--initial-state", "bogus")
    assert r.returncode == 2 and "invalid choice" in r.stderr


def test_demo_and_simulate_share_the_default_initial_state(tmp_path):
    r = run("demo", "--grid", "8", "--duration", "0.2", "--out", str(tmp_path / "d"))
    assert r.returncode == 0, r.stderr
    demo = np.loadtxt(tmp_path / "d" / "demo.csv", delimiter=",", skiprows=1)
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8))
    ref = m.simulate(demo[:, 0], demo[:, 1], initial_state="poled")
    np.testing.assert_allclose(demo[:, 2], ref.polarization, rtol=0, atol=1e-15)


def test_demo_summary_reads_the_remanence_after_the_actual_peak(tmp_path):
    r = run("demo", "--grid", "8", "--duration", "3", "--out", str(tmp_path / "d"))
    assert r.returncode == 0, r.stderr
    assert "after a 1.87 MV/m peak" in r.stdout and "including compilation" not in r.stdout
    assert "kernel load/compile" in r.stdout
    r = run("demo", "--grid", "8", "--duration", "0.3", "--out", str(tmp_path / "e"))
    assert r.returncode == 0 and "remanence" not in r.stdout  # no zero crossing after the peak


def test_invert_90deg_default_target_is_trackable(tmp_path):
    r = run("invert", "pzt_90deg_smith2005", "--grid", "16", "--out", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    assert "0 infeasible" in r.stdout


def test_warnings_are_single_lines_without_source_and_reprs(tmp_path):
    target = tmp_path / "target.csv"
    target.write_text("t,y\n0,0.3\n0.05,0.31\n0.1,0.9\n0.15,0.95\n0.2,0.96\n")
    r = run(
        "invert", "pzt_180deg_smith2005", "--grid", "8", "--target", str(target), "--out", str(tmp_path / "i")
    )
    assert r.returncode == 0, r.stderr
    lines = r.stderr.strip().splitlines()
    assert lines and all(line.startswith("hemkit: warning: ") for line in lines)
    assert sum("infeasible" in line for line in lines) == 1
    assert ".py:" not in r.stderr and "np.float64" not in r.stderr and "warnings.warn" not in r.stderr


def test_clean_drops_numpy_scalar_reprs():
    assert (
        cli._clean("steps in [np.float64(0.1), np.float64(0.2)] and\n np.int64(3)")
        == "steps in [0.1, 0.2] and 3"
    )


def test_python_dash_m_hemkit_works():
    r = subprocess.run([sys.executable, "-m", "hemkit", "--version"], capture_output=True, text=True, env=ENV)
    assert r.returncode == 0 and r.stdout.startswith("hemkit ")


def test_parser_is_built_from_one_function_per_subcommand():
    names = [f.__name__ for f in cli.PARSERS]
    assert names == [
        "_parser_demo",
        "_parser_simulate",
        "_parser_invert",
        "_parser_control",
        "_parser_calibrate",
        "_parser_optimize",
        "_parser_compare",
        "_parser_reproduce",
        "_parser_presets",
        "_parser_export_c",
    ]


def test_every_command_is_registered_with_its_handler_and_the_run_flags():
    """options.command: the handler as func and --overwrite/--no-memory-check/--quiet last."""
    from hemkit.codegen import command as export_c

    sub = cli.build_parser()._subparsers._group_actions[0]
    run_flags = ["--overwrite", "--no-memory-check", "--quiet"]
    for name, p in sub.choices.items():
        assert callable(p.get_default("func")), name
        opts = [a.option_strings[0] for a in p._actions if a.option_strings and a.dest != "help"]
        if name == "presets":  # writes nothing: a bare --quiet, no run flags
            assert opts == ["--quiet"]
        elif name in ("simulate", "invert"):  # add_model_args puts them before the command's own
            i = opts.index("--overwrite")
            assert opts[i : i + 3] == run_flags and i + 3 < len(opts), name
        else:
            assert opts[-3:] == run_flags, name
    assert sub.choices["export-c"].get_default("func") is export_c.run
    assert sub.choices["simulate"].get_default("func") is cli_simulate._simulate


@pytest.mark.parametrize(
    "extra,message",
    [
        (["--range-margin", "wide"], "--range-margin takes a number >= 1 or 'none'"),
        (["--samples", "0", "--bayes"], "--samples must be >= 1"),
    ],
)
def test_calibrate_option_errors_before_fitting(tmp_path, extra, message):
    data = tmp_path / "loop.csv"
    t = np.linspace(0.0, 1.0, 50)
    np.savetxt(data, np.c_[t, 1e6 * np.sin(2 * np.pi * t), 0.1 * np.sin(2 * np.pi * t)], delimiter=",",
               header="t,u,y", comments="")  # fmt: skip
    r = run("calibrate", str(data), "--model", "pzt_180deg_smith2005", "--fit", "coercive_log_std",
            "--grid", "8", "--out", str(tmp_path / "cal"), *extra)  # fmt: skip
    assert r.returncode == 2 and r.stderr.startswith(f"hemkit: error: {message}"), r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "cal").exists()


# ---------------------------------------------------------------------------- refusals before work, commits
def _main(capsys, *args):
    """(exit code, stdout, stderr lines) of one in-process run of the real entry point."""
    code = cli.main(list(args))
    out, err = capsys.readouterr()
    return code, out, err.strip().splitlines()


def _one_error(code, err, fragment):
    return code == 2 and len(err) == 1 and err[0].startswith("hemkit: error: ") and fragment in err[0]


def test_reproduce_refuses_a_users_file_it_would_write_before_computing(tmp_path, capsys, monkeypatch):
    import hemkit.reproduce as rep

    def never(*a, **k):  # the check comes first: nothing is computed
        raise AssertionError("reproduce ran")

    monkeypatch.setattr(rep, "reproduce", never)
    out = tmp_path / "X"
    out.mkdir()
    (out / "fig5_1_tracking.png").write_text("mine")
    code, _, err = _main(capsys, "reproduce", "ch5", "--fast", "--out", str(out))
    assert _one_error(code, err, "fig5_1_tracking.png already exists"), err
    assert leftovers(out) == ["fig5_1_tracking.png"] and (out / "fig5_1_tracking.png").read_text() == "mine"
    (out / "fig5_1_tracking.png").rename(out / "fig2_2_time_domain.png")  # another chapter's name
    monkeypatch.setattr(rep, "reproduce", lambda chapters, stage, fast, progress: (Path(stage) / "report.md")
                        .write_text("# r") or Path(stage) / "report.md")  # fmt: skip
    code, _, err = _main(capsys, "reproduce", "ch5", "--fast", "--quiet", "--out", str(out))
    assert code == 0, err
    assert leftovers(out) == ["fig2_2_time_domain.png", "report.md"]


def test_reproduce_patterns_cover_every_file_name_the_chapters_write():
    """Every literal output name in reproduce/chN.py matches chapter N's OUTPUT_PATTERNS."""
    from fnmatch import fnmatch

    import hemkit.reproduce as rep
    from hemkit.cli.reproduce import CHAPTER_NAMES

    assert CHAPTER_NAMES == tuple(rep.CHAPTERS)
    src = Path(rep.__file__).parent
    for ch, patterns in rep.OUTPUT_PATTERNS.items():
        names = set(re.findall(r"\"([A-Za-z0-9_.-]+\.(?:png|csv))\"", (src / f"{ch}.py").read_text()))
        assert names, ch
        assert [n for n in names if not any(fnmatch(n, p) for p in patterns)] == [], ch
        others = [p for c, ps in rep.OUTPUT_PATTERNS.items() if c != ch for p in ps]
        assert not [n for n in names if any(fnmatch(n, p) for p in others)], ch  # chapters disjoint


def _loop_csv(path, n=40):
    t = np.linspace(0.0, 1.0, n)
    np.savetxt(path, np.c_[t, 1e6 * np.sin(2 * np.pi * t), 0.1 * np.sin(2 * np.pi * t)], delimiter=",",
               header="t,u,y", comments="")  # fmt: skip
    return str(path)


@pytest.mark.parametrize(
    "present,extra",
    [("residuals.png", []), ("fit.png", []), ("prediction.png", ["--bayes", "--samples", "50"])],
)
def test_calibrate_checks_every_output_name_before_fitting(tmp_path, capsys, present, extra):
    data = _loop_csv(tmp_path / "loop.csv")
    out = tmp_path / "cal"
    out.mkdir()
    (out / present).write_text("old")
    code, stdout, err = _main(capsys, "calibrate", data, "--model", "pzt_180deg_smith2005", "--fit",
                              "coercive_log_std", "--grid", "8", "--out", str(out), *extra)  # fmt: skip
    assert _one_error(code, err, f"{present} already exists"), err
    assert "least squares" not in stdout and leftovers(out) == [present]


def test_control_plot_and_compare_check_their_figure_names_first(tmp_path, capsys, monkeypatch):
    import hemkit.loop as loop
    import hemkit.reproduce.baselines as cmpmod

    monkeypatch.setattr(loop, "simulate_from_spec", lambda *a: (_ for _ in ()).throw(AssertionError("ran")))
    monkeypatch.setattr(cmpmod, "compare", lambda **k: (_ for _ in ()).throw(AssertionError("ran")))
    out = tmp_path / "o"
    out.mkdir()
    (out / "control_field.png").write_text("old")
    code, _, err = _main(capsys, "control", "--plot", "--out", str(out))
    assert _one_error(code, err, "control_field.png already exists"), err
    (out / "control_field.png").rename(out / "compare_loops_x.png")
    code, _, err = _main(capsys, "compare", "--fast", "--out", str(out))
    assert _one_error(code, err, "compare_loops_x.png already exists"), err
    assert leftovers(out) == ["compare_loops_x.png"]


def test_commit_is_all_or_nothing_when_a_name_appears_meanwhile(tmp_path):
    """A concurrent run that wrote one of our names first: none of our files appear."""
    from hemkit.cli.runtime import ACTIVE, Outputs

    first = Outputs(tmp_path, ["fig.png", "report.md"], overwrite=False)
    second = Outputs(tmp_path, ["extra.png", "fig.png", "report.md"], overwrite=False)
    for o, names in ((first, ["fig.png", "report.md"]), (second, ["extra.png", "fig.png", "report.md"])):
        for n in names:
            o.stage(n).write_text(f"{n} of {'first' if o is first else 'second'}")
    first.commit()
    with pytest.raises(hk.ParameterError, match="fig.png already exists"):
        second.commit()
    second.discard()
    assert second in ACTIVE
    ACTIVE.remove(second)
    assert leftovers(tmp_path) == ["fig.png", "report.md"]
    assert (tmp_path / "fig.png").read_text() == "fig.png of first"


def test_commit_rolls_back_the_files_it_created_when_a_rename_fails(tmp_path, monkeypatch):
    import errno

    import hemkit.io as hio
    from hemkit.cli.runtime import ACTIVE, Outputs

    real = hio.commit
    calls = []

    def failing(tmp, final, *, overwrite):
        calls.append(final.name)
        if len(calls) == 2:
            raise OSError(errno.EIO, "I/O error", str(final))
        real(tmp, final, overwrite=overwrite)

    monkeypatch.setattr(hio, "commit", failing)
    (tmp_path / "b.csv").write_text("kept")
    o = Outputs(tmp_path, ["a.csv", "c.csv"], overwrite=False)
    for n in ("a.csv", "c.csv"):
        o.stage(n).write_text(n)
    with pytest.raises(OSError):
        o.commit()
    o.discard()
    ACTIVE.remove(o)
    assert calls == ["a.csv", "c.csv"] and leftovers(tmp_path) == ["b.csv"]


def test_concurrent_runs_of_different_commands_into_one_folder(tmp_path):
    out = tmp_path / "shared"
    cmds = [
        ["simulate", "pzt_180deg_smith2005", "--grid", "8", "--duration", "0.5", "--plot"],
        ["invert", "pzt_180deg_smith2005", "--grid", "8", "--duration", "0.5", "--dt", "0.01"],
        ["demo", "--grid", "8", "--duration", "0.5"],
    ]
    procs = [
        subprocess.Popen([sys.executable, "-m", "hemkit", *c, "--out", str(out), "--quiet"], env=ENV,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for c in cmds
    ]  # fmt: skip
    results = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0], results
    assert leftovers(out) == [
        ".hemkit-demo.json", "demo.csv", "demo_loop.png", "demo_timeseries.png", "invert.csv",
        "simulate.csv", "simulate_loop.png", "simulate_timeseries.png",
    ]  # fmt: skip


def _start_cmd(tmp_path, args, out):
    p = subprocess.Popen([sys.executable, "-m", "hemkit", *args, "--out", str(out)], env=ENV,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    deadline = time.time() + 180
    def ready():  # control: its staging folder appears once the run is set up
        return out.exists() and (args[0] != "control" or any(out.glob(".hemkit-*")))

    while time.time() < deadline and not ready():
        time.sleep(0.05)
    time.sleep(2.0)  # well into the computation
    assert p.poll() is None, p.communicate()
    return p


@pytest.mark.parametrize("which", ["simulate", "control"])
def test_sigterm_cleans_up_like_ctrl_c(tmp_path, which):
    out = tmp_path / "o"
    if which == "simulate":
        args = ["simulate", "pzt_180deg_smith2005", "--grid", "40", "--duration", "600", "--plot"]
    else:
        spec = tmp_path / "spec.toml"
        spec.write_text("[plant]\ngrid = 8\n[reference]\nduration = 500\n", encoding="utf-8")
        args = ["control", str(spec), "--plot"]
    p = _start_cmd(tmp_path, args, out)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 143, err
    assert err.strip().splitlines() == ["hemkit: terminated (SIGTERM); partial outputs were removed"]
    assert not out.exists()  # staging files and the --out this run created are gone


def test_sigterm_keeps_a_folder_the_run_did_not_create(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "mine.txt").write_text("x")
    spec = tmp_path / "spec.toml"
    spec.write_text("[plant]\ngrid = 8\n[reference]\nduration = 500\n", encoding="utf-8")
    p = _start_cmd(tmp_path, ["control", str(spec)], out)
    p.send_signal(signal.SIGTERM)
    p.communicate(timeout=120)
    assert p.returncode == 143 and leftovers(out) == ["mine.txt"]


def test_demo_reruns_in_its_default_folder_but_keeps_files_it_did_not_write(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    args = ("demo", "--grid", "8", "--duration", "0.2", "--quiet")
    assert _main(capsys, *args)[0] == 0
    first = (tmp_path / "hemkit-demo" / "demo.csv").read_text()
    code, _, err = _main(capsys, *args)
    assert code == 0 and err == []  # its own earlier outputs are replaced
    assert (tmp_path / "hemkit-demo" / "demo.csv").read_text() == first
    (tmp_path / "hemkit-demo" / "demo_loop.png").write_bytes(b"edited by the user")
    code, _, err = _main(capsys, *args)
    assert _one_error(code, err, "demo_loop.png already exists"), err
    assert (tmp_path / "hemkit-demo" / "demo_loop.png").read_bytes() == b"edited by the user"
    other = tmp_path / "elsewhere"  # outside the default folder the usual rule holds
    assert _main(capsys, *args, "--out", str(other))[0] == 0
    code, _, err = _main(capsys, *args, "--out", str(other))
    assert _one_error(code, err, "already exists"), err


def _warnings(err):
    return [e for e in err if e.startswith("hemkit: warning: ")]


def test_unit_slips_warn_naming_the_likely_unit(tmp_path, capsys):
    base = ("simulate", "pzt_180deg_smith2005", "--grid", "8", "--duration", "0.2", "--quiet")
    code, _, err = _main(capsys, *base, "--amplitude", "2", "--out", str(tmp_path / "a"))
    assert code == 0 and any("MV/m given as V/m" in e for e in _warnings(err)), err
    code, _, err = _main(capsys, *base, "--amplitude", "1e3", "--out", str(tmp_path / "b"))  # 1.3e-3 F_c
    assert code == 0 and not any("MV/m" in e for e in err), err
    sma = ("simulate", "sma_niti_illustrative", "--grid", "8", "--duration", "0.2", "--quiet")
    code, _, err = _main(capsys, *sma, "--stress", "100", "--out", str(tmp_path / "c"))
    assert code == 0 and any("MPa given as Pa" in e for e in _warnings(err)), err
    code, _, err = _main(capsys, *sma, "--stress", "100e6", "--out", str(tmp_path / "d"))
    assert code == 0 and not any("MPa" in e for e in err), err


def test_frequencies_above_nyquist_are_refused_and_near_it_warned(tmp_path, capsys):
    base = ("simulate", "pzt_180deg_smith2005", "--grid", "8", "--duration", "0.1", "--quiet")
    for f in ("1e9", "600", "500"):
        code, _, err = _main(capsys, *base, "--frequency", f, "--out", str(tmp_path / "o"))
        assert _one_error(code, err, "Nyquist frequency 1/(2 dt) = 500 Hz"), (f, err)
    assert leftovers(tmp_path / "o") == []
    code, _, err = _main(capsys, *base, "--frequency", "200", "--out", str(tmp_path / "w"))
    assert code == 0 and any("gives only 5 samples per period" in e for e in err), err
    code, _, err = _main(capsys, *base, "--frequency", "100", "--out", str(tmp_path / "n"))
    assert code == 0 and err == [], err  # 10 samples per period: no warning


@pytest.mark.parametrize("value,fragment", [("1e-300", "below 1e-100"), ("1e-200", "below 1e-100"),
                                            ("1e-90", "the polarization reaches")])  # fmt: skip
def test_tiny_parameters_and_absurd_outputs_are_refused(tmp_path, capsys, value, fragment):
    text = re.sub(r"inverse_susceptibility = \S+", f"inverse_susceptibility = {value}", BASE_TOML)
    code, _, err = _main(capsys, "simulate", _toml(tmp_path, text), "--grid", "8", "--duration", "0.1",
                         "--out", str(tmp_path / "o"))  # fmt: skip
    assert _one_error(code, err, fragment), err
    assert leftovers(tmp_path / "o") == []


def test_compare_refuses_a_nan_relaxation_time_in_one_line():
    r = run("compare", "--fast", "--relaxation-time", "nan", "--out", "unused-compare-out")
    assert one_error_line(r) and "--relaxation-time must be > 0" in r.stderr and r.stdout == ""


def test_negative_numbers_in_e_notation_are_option_values(tmp_path, capsys):
    code, _, err = _main(capsys, "simulate", "pzt_180deg_smith2005", "--grid", "8", "--duration", "1",
                         "--dt", "0.01", "--offset", "-1e6", "--amplitude", "2e5", "--quiet",
                         "--out", str(tmp_path / "o"))  # fmt: skip
    assert code == 0, err
    e = np.loadtxt(tmp_path / "o" / "simulate.csv", delimiter=",", skiprows=1)[:, 1]
    assert e.min() == pytest.approx(-1.2e6, rel=1e-6) and e.max() == pytest.approx(-0.8e6, rel=1e-6)
    data = _loop_csv(tmp_path / "loop.csv")
    code, _, err = _main(capsys, "calibrate", data, "--model", "pzt_180deg_smith2005", "--fit",
                         "coercive_log_std", "--thickness", "-2e-4", "--area", "1e-4", "--out",
                         str(tmp_path / "c"))  # fmt: skip
    assert _one_error(code, err, "--thickness and --area must be > 0"), err


def test_every_command_offers_no_memory_check():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, __import__("argparse")._SubParsersAction))
    for name, p in sub.choices.items():
        if name == "presets":
            continue
        assert "--no-memory-check" in p._option_string_actions, name


def test_calibrate_reads_hemkits_own_simulate_csv(tmp_path, capsys):
    code, _, err = _main(capsys, "simulate", "pzt_180deg_smith2005", "--grid", "8", "--duration", "1",
                         "--dt", "0.02", "--quiet", "--out", str(tmp_path / "s"))  # fmt: skip
    assert code == 0, err
    code, out, err = _main(capsys, "calibrate", str(tmp_path / "s" / "simulate.csv"), "--model",
                           "pzt_180deg_smith2005", "--fit", "coercive_log_std", "--grid", "8",
                           "--range-margin", "none", "--initial-state", "poled",
                           "--out", str(tmp_path / "c"))  # fmt: skip
    assert code == 0, err
    # the data are the start model's own polarization column: the residuals vanish (had the field
    # column or the time been read instead, they would not)
    assert "rmse = 0\n" in out and "(polarization)" in out, out


def test_presets_lists_and_shows_the_bender_with_units(capsys):
    code, out, _ = _main(capsys, "presets")
    assert code == 0 and "bender/niti_bender_illustrative" in out
    code, out, _ = _main(capsys, "presets", "bender/niti_bender_illustrative")
    assert code == 0 and "beam_modulus = 200.0e9 [Pa]" in out and "[geometry]" in out
    code, out, _ = _main(capsys, "presets", "pzt_180deg_smith2005")
    assert "inverse_susceptibility = 10308396.819793936 [m/F]" in out
    assert "coercive_mean = 758100.230290141 [V/m]" in out and "renormalize = true" in out
    assert "Ferro180Material(" not in out and "np.float64" not in out


def test_help_lists_every_method_and_rate_law_of_the_library():
    from hemkit.cli.options import METHODS, RATES
    from hemkit.models.base import METHODS as LIB_METHODS
    from hemkit.rates import RATE_LAWS

    assert set(METHODS) == set(LIB_METHODS) and set(RATES) == set(RATE_LAWS)
    h = " ".join(run("simulate", "--help").stdout.split())
    assert "bdf2_restart" in h and "activation_quadratic" in h and "multiple of 4" in h
    assert "N >= 1" not in h


def test_control_spec_paths_are_relative_to_the_spec_and_errors_quote_no_foreign_line(tmp_path, capsys):
    d = tmp_path / "specs"
    d.mkdir()
    t = 1e-4 * np.arange(51)  # the plant's step
    rows = (f"{float(a)!r},{float(1e-5 + 1e-6 * np.sin(600 * a))!r}" for a in t)
    (d / "ref.csv").write_text("t,y\n" + "\n".join(rows))
    (d / "spec.toml").write_text('[plant]\ngrid = 8\n[reference]\nkind = "csv"\npath = "ref.csv"\n')
    (d / "secret.txt").write_text("password=hunter2 token=abc\nmore\n")
    (d / "far.csv").write_text("t,y\n0,0.5\n0.0001,0.5\n0.0002,0.5\n")
    code, _, err = _main(capsys, "control", str(d / "spec.toml"), "--quiet", "--out", str(tmp_path / "o"))
    assert code == 0, err  # run from another folder: ref.csv found beside the spec
    (d / "spec.toml").write_text('[plant]\ngrid = 8\n[reference]\nkind = "csv"\npath = "secret.txt"\n')
    code, _, err = _main(capsys, "control", str(d / "spec.toml"), "--out", str(tmp_path / "p"))
    assert _one_error(code, err, "missing column"), err
    assert "hunter2" not in err[0] and "not shown" in err[0]
    (d / "spec.toml").write_text('[plant]\ngrid = 8\n[reference]\nkind = "csv"\npath = "far.csv"\n')
    code, _, err = _main(capsys, "control", str(d / "spec.toml"), "--out", str(tmp_path / "q"))
    assert _one_error(code, err, "reference[0] = 0.5 is outside"), err  # plain numbers


def test_control_spec_names_the_model_with_model_relative_to_the_spec(tmp_path):
    d = tmp_path / "specs"
    d.mkdir()
    src = Path(hk.__file__).parent / "presets" / "pzt_90deg_smith2005.toml"
    (d / "mine.toml").write_text(src.read_text(encoding="utf-8"), encoding="utf-8")
    spec = '[plant]\nmodel = "mine.toml"\ngrid = 8\n[loop]\ncoupling = "explicit"\n'
    (d / "spec.toml").write_text(spec + "[reference]\nduration = 0.005\noffset = 4e-4\n", encoding="utf-8")
    r = run("control", str(d / "spec.toml"), "--out", str(tmp_path / "o"), "--quiet", cwd=tmp_path)
    assert r.returncode == 0 and (tmp_path / "o" / "control.csv").is_file(), r.stderr
    (d / "spec.toml").write_text('[plant]\nmodel = "mine.toml"\npreset = "pzt_90deg_smith2005"\n',
                                 encoding="utf-8")  # fmt: skip
    r = run("control", str(d / "spec.toml"), "--out", str(tmp_path / "p"), cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "give the model once" in r.stderr, r.stderr
    assert not (tmp_path / "p").exists()


def test_small_option_and_input_messages(tmp_path, capsys):
    base = ("simulate", "pzt_180deg_smith2005", "--grid", "8", "--duration", "0.1")
    code, _, err = _main(capsys, *base, "--out", "")
    assert _one_error(code, err, "--out must name a directory"), err
    code, _, err = _main(capsys, *base[:4], "--input", str(tmp_path), "--out", str(tmp_path / "o"))
    assert _one_error(code, err, "is a directory, not a CSV or .mat file"), err
    code, _, err = _main(capsys, *base, "--stress", "1e6", "--quiet", "--out", str(tmp_path / "s"))
    assert code == 0 and err == ["hemkit: warning: --stress ignored: pzt_180deg_smith2005 is a ferroelectric "
                                 "model (its input is the field)"], err  # fmt: skip


def test_progress_shows_only_on_a_terminal(monkeypatch, capsys):
    from hemkit.cli import runtime

    class Tty:
        def __init__(self):
            self.text = []

        def isatty(self):
            return True

        def write(self, s):
            self.text.append(s)
            return len(s)

        def flush(self):
            pass

    assert not runtime.interactive()  # pytest's captured stderr is not a terminal
    with runtime.progress_bar("job", total=3) as update:
        update(1)
    assert capsys.readouterr() == ("", "")
    fake = Tty()
    monkeypatch.setattr(sys, "stderr", fake)
    assert runtime.interactive() and not runtime.interactive(quiet=True)
    with runtime.progress_bar("jobX", total=3) as update:
        update(1)
        update(2)
    with runtime.spinner("spinY"):
        pass
    with runtime.progress_bar("jobZ", total=3, quiet=True) as update:
        update(1)
    text = "".join(fake.text)
    assert "jobX" in text and "67%" in text and "spinY" in text and "jobZ" not in text


def test_calibrate_refuses_a_posterior_too_large_to_hold_before_fitting(tmp_path, capsys):
    data = _loop_csv(tmp_path / "loop.csv")
    args = ("calibrate", data, "--model", "pzt_180deg_smith2005", "--fit", "coercive_log_std", "--grid", "8",
            "--bayes", "--chains", "2", "--out", str(tmp_path / "c"))  # fmt: skip
    code, out, err = _main(capsys, *args, "--samples", str(10**16))  # 2 x 1e16 x 9 x 8 bytes = 1.4 EB
    assert _one_error(code, err, "2 chain(s) x 10000000000000000 samples"), err
    assert "--no-memory-check" in err[0] and "least squares" not in out and not (tmp_path / "c").exists()


def test_every_command_names_its_model_with_model(tmp_path, capsys):
    """--model NAME everywhere (positional MODEL and --preset stay as aliases)."""
    code, _, err = _main(capsys, "simulate", "--model", "pzt_180deg_smith2005", "--grid", "8", "--duration",
                         "0.1", "--quiet", "--out", str(tmp_path / "a"))  # fmt: skip
    assert code == 0, err
    a = (tmp_path / "a" / "simulate.csv").read_text()
    code, _, err = _main(capsys, "simulate", "pzt_180deg_smith2005", "--grid", "8", "--duration", "0.1",
                         "--quiet", "--out", str(tmp_path / "b"))  # fmt: skip
    assert code == 0 and (tmp_path / "b" / "simulate.csv").read_text() == a
    code, _, err = _main(capsys, "invert", "--grid", "8", "--out", str(tmp_path / "c"))
    assert _one_error(code, err, "name the model: MODEL or --model NAME"), err
    code, _, err = _main(capsys, "invert", "pzt_180deg_smith2005", "--model", "pzt_90deg_smith2005",
                         "--out", str(tmp_path / "d"))  # fmt: skip
    assert _one_error(code, err, "give the model once"), err
    code, _, err = _main(capsys, "demo", "--model", "pzt_180deg_smith2005", "--grid", "8", "--duration",
                         "0.2", "--quiet", "--out", str(tmp_path / "e"))  # fmt: skip
    assert code == 0, err
    for cmd in ("demo", "simulate", "invert", "calibrate"):
        assert "--model" in run(cmd, "--help").stdout, cmd
