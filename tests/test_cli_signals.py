"""SIGTERM and unit slips as a user meets them: real subprocesses of ``python -m hemkit``.

A batch scheduler's time limit or a ``kill`` sends SIGTERM: every command that writes a folder
must then remove its staging files and the ``--out`` folder it created, exactly as on Ctrl-C,
and exit 143 with one line. (simulate and control are covered in test_cli.py; these are the
commands that run longest: reproduce, calibrate, compare.)
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ENV = {**os.environ, "PYTHONWARNINGS": "ignore"}
TERMINATED = "hemkit: terminated (SIGTERM); partial outputs were removed"


def _start(args, out: Path):
    """Start ``hemkit ARGS --out OUT``; return once its staging folder exists and it computes."""
    p = subprocess.Popen([sys.executable, "-m", "hemkit", *args, "--out", str(out)], env=ENV,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    deadline = time.time() + 180
    while time.time() < deadline and not any(out.glob(".hemkit-*")):
        assert p.poll() is None, p.communicate()
        time.sleep(0.05)
    time.sleep(1.5)  # well into the computation
    assert p.poll() is None, p.communicate()
    return p


def _record(path: Path) -> Path:
    t = np.linspace(0.0, 2.0, 400)
    e = 1.5e6 * np.sin(2 * np.pi * t)
    np.savetxt(path, np.c_[t, e, 0.25 * np.tanh(e / 6e5)], delimiter=",", header="t,u,y", comments="")
    return path


def _commands(tmp_path):
    data = _record(tmp_path / "loop.csv")
    return {
        # the full Table 2.3 timings run for minutes
        "reproduce": ["reproduce", "ch2", "--quiet"],
        # a fine grid and a long chain: minutes
        "calibrate": ["calibrate", str(data), "--model", "pzt_180deg_smith2005", "--fit", "coercive_log_std",
                      "--grid", "48", "--bayes", "--samples", "200000", "--quiet"],
        # the full synthetic-worlds study
        "compare": ["compare", "--seeds", "3", "--quiet"],
    }  # fmt: skip


@pytest.mark.parametrize("which", ["reproduce", "calibrate", "compare"])
def test_sigterm_removes_staging_and_the_folder_the_run_created(tmp_path, which):
    out = tmp_path / "o"
    p = _start(_commands(tmp_path)[which], out)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 143, err
    assert err.strip().splitlines()[-1] == TERMINATED
    assert not out.exists()


def test_sigterm_keeps_what_was_in_the_folder_before(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "mine.txt").write_text("mine")
    p = _start(_commands(tmp_path)["reproduce"], out)
    p.send_signal(signal.SIGTERM)
    p.communicate(timeout=120)
    assert p.returncode == 143
    assert sorted(q.name for q in out.iterdir()) == ["mine.txt"]
    assert (out / "mine.txt").read_text() == "mine"


def _control(tmp_path, offset: float):
    spec = tmp_path / "spec.toml"
    text = f"[plant]\ngrid = 8\n[reference]\namplitude = 1e-5\noffset = {offset!r}\nduration = 0.01\n"
    spec.write_text(text, encoding="utf-8")
    args = [sys.executable, "-m", "hemkit", "control", str(spec), "--out", str(tmp_path / "c")]
    return subprocess.run(args, env=ENV, capture_output=True, text=True, timeout=300)


def test_control_reference_in_percent_is_refused_with_a_unit_hint(tmp_path):
    # 0.03 (%, meant as 3e-4) is ~30x the plant's reachable output (~1e-3)
    r = _control(tmp_path, 0.03)
    assert r.returncode == 2
    (line,) = r.stderr.strip().splitlines()
    assert "is outside the output range" in line and "a strain in % or microstrain" in line
    assert "np.float64" not in line
    assert not (tmp_path / "c").exists()


def test_control_reference_just_out_of_reach_gets_no_unit_hint(tmp_path):
    # 1.05e-3: just above the reachable 1.0e-3, an honest unreachable reference, not a unit slip
    r = _control(tmp_path, 1.05e-3)
    assert r.returncode == 2
    (line,) = r.stderr.strip().splitlines()
    assert "is outside the output range" in line and "microstrain" not in line


# ------------------------------------------------------------------ the user's view of issue 26's fixes
# Each check below also has a faster in-process twin in test_cli.py; these run the installed
# entry point exactly as a user types it, one process per command.
PRESETS = Path(__file__).resolve().parents[1] / "src" / "hemkit" / "presets"


def hemkit(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "hemkit", *args], env=ENV, capture_output=True, text=True,
                          timeout=300, cwd=cwd)  # fmt: skip


def _one_error(r, fragment):
    lines = r.stderr.strip().splitlines()
    one = len(lines) == 1 and lines[0].startswith("hemkit: error: ")
    return r.returncode == 2 and one and fragment in lines[0]


def test_reproduce_refuses_to_replace_a_users_figure(tmp_path):
    out = tmp_path / "X"
    out.mkdir()
    (out / "fig5_1_tracking.png").write_text("mine")
    r = hemkit("reproduce", "ch5", "--fast", "--out", str(out))
    assert _one_error(r, "fig5_1_tracking.png already exists"), r.stderr
    assert sorted(q.name for q in out.iterdir()) == ["fig5_1_tracking.png"]
    assert (out / "fig5_1_tracking.png").read_text() == "mine"


def test_calibrate_refuses_an_old_figure_before_fitting(tmp_path):
    data = _record(tmp_path / "loop.csv")
    out = tmp_path / "cal"
    out.mkdir()
    (out / "residuals.png").write_text("old")
    r = hemkit("calibrate", str(data), "--model", "pzt_180deg_smith2005", "--fit", "coercive_log_std",
               "--grid", "8", "--out", str(out))  # fmt: skip
    assert _one_error(r, "residuals.png already exists"), r.stderr
    assert "wrote" not in r.stdout and sorted(q.name for q in out.iterdir()) == ["residuals.png"]


def test_simulate_field_in_mv_per_m_warns_and_nyquist_is_refused(tmp_path):
    base = ("simulate", "pzt_180deg_smith2005", "--grid", "8", "--duration", "0.1", "--quiet")
    r = hemkit(*base, "--amplitude", "2", "--out", str(tmp_path / "a"))
    assert r.returncode == 0 and "MV/m given as V/m" in r.stderr, r.stderr
    r = hemkit(*base, "--frequency", "1e9", "--out", str(tmp_path / "b"))
    assert _one_error(r, "Nyquist frequency 1/(2 dt) = 500 Hz"), r.stderr
    assert not (tmp_path / "b").exists()


def test_tiny_parameter_in_a_toml_is_one_line_not_a_traceback(tmp_path):
    text = (PRESETS / "pzt_180deg_smith2005.toml").read_text(encoding="utf-8")
    path = tmp_path / "tiny.toml"
    path.write_text(text.replace("inverse_susceptibility = 1.0308396819793936e7",
                                 "inverse_susceptibility = 1e-300"), encoding="utf-8")  # fmt: skip
    assert path.read_text(encoding="utf-8") != text
    r = hemkit("simulate", str(path), "--grid", "8", "--duration", "0.1", "--out", str(tmp_path / "o"))
    assert _one_error(r, "below 1e-100"), r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "o").exists()


def test_negative_e_notation_offset_and_bad_out_and_directory_input(tmp_path):
    r = hemkit("simulate", "pzt_180deg_smith2005", "--grid", "8", "--duration", "1", "--dt", "0.01",
               "--offset", "-1e6", "--amplitude", "2e5", "--quiet", "--out", str(tmp_path / "o"))  # fmt: skip
    assert r.returncode == 0, r.stderr
    e = np.loadtxt(tmp_path / "o" / "simulate.csv", delimiter=",", skiprows=1)[:, 1]
    assert e.min() == pytest.approx(-1.2e6, rel=1e-6) and e.max() == pytest.approx(-0.8e6, rel=1e-6)
    r = hemkit("simulate", "pzt_180deg_smith2005", "--grid", "8", "--out", "")
    assert _one_error(r, "--out must name a directory"), r.stderr
    r = hemkit("simulate", "pzt_180deg_smith2005", "--input", str(tmp_path), "--out", str(tmp_path / "d"))
    assert _one_error(r, "is a directory, not a CSV or .mat file"), r.stderr


def test_the_main_job_can_be_run_twice_but_keeps_a_users_file(tmp_path):
    args = ("demo", "--grid", "8", "--duration", "0.2", "--quiet")
    assert hemkit(*args, cwd=tmp_path).returncode == 0
    first = (tmp_path / "hemkit-demo" / "demo.csv").read_text()
    r = hemkit(*args, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "hemkit-demo" / "demo.csv").read_text() == first
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "demo.csv").write_text("mine")
    r = hemkit(*args, "--out", str(mine))
    assert _one_error(r, "demo.csv already exists"), r.stderr
    assert (mine / "demo.csv").read_text() == "mine"


def test_chain_time_estimate_times_uncached_simulations_inside_the_bounds():
    """The estimate must time real simulations: the problem caches by the nonlinear parameters,
    so timing the optimum itself measured a cache hit (0.06 ms against 2 ms per chain step)."""
    from types import SimpleNamespace

    from hemkit.cli.calibrate import _time_one_simulation

    seen = []

    class Problem:
        n_nonlinear = 2

        def feasible(self, z):
            return bool(z[0] <= 1.0)  # the first parameter sits at its upper bound

        def predict(self, z):
            seen.append(z.copy())

    z = np.array([1.0, 0.5, 7.0])  # two nonlinear entries, then a linear one
    assert _time_one_simulation(SimpleNamespace(problem=Problem(), z=z)) >= 0.0
    assert len(seen) == 2
    assert all(s[0] < 1.0 and s[1] != 0.5 and s[2] == 7.0 for s in seen)  # moved, feasible, linear kept
    assert not np.array_equal(seen[0], seen[1])  # two distinct cache keys


def test_control_plot_and_compare_refuse_an_old_figure_before_computing(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "control_field.png").write_text("old")
    r = hemkit("control", "--plot", "--out", str(out))
    assert _one_error(r, "control_field.png already exists"), r.stderr
    (out / "control_field.png").rename(out / "compare_loops_x.png")
    r = hemkit("compare", "--fast", "--out", str(out))
    assert _one_error(r, "compare_loops_x.png already exists"), r.stderr
    assert sorted(q.name for q in out.iterdir()) == ["compare_loops_x.png"]


def test_sma_stress_in_mpa_warns_and_stress_for_a_ferroelectric_is_said_ignored(tmp_path):
    r = hemkit("simulate", "sma_niti_illustrative", "--grid", "8", "--duration", "0.2", "--stress", "100",
               "--quiet", "--out", str(tmp_path / "s"))  # fmt: skip
    assert r.returncode == 0 and "MPa given as Pa" in r.stderr, r.stderr
    r = hemkit("simulate", "pzt_180deg_smith2005", "--grid", "8", "--duration", "0.1", "--stress", "1e6",
               "--quiet", "--out", str(tmp_path / "f"))  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert r.stderr.strip().splitlines() == [
        "hemkit: warning: --stress ignored: pzt_180deg_smith2005 is a ferroelectric model "
        "(its input is the field)"
    ]


def test_the_model_is_named_with_model_and_presets_show_the_bender(tmp_path):
    out = str(tmp_path / "d")
    r = hemkit("invert", "pzt_180deg_smith2005", "--model", "pzt_90deg_smith2005", "--out", out)
    assert _one_error(r, "give the model once"), r.stderr
    r = hemkit("presets", "bender/niti_bender_illustrative")
    assert r.returncode == 0 and "beam_modulus = 200.0e9 [Pa]" in r.stdout and "np.float64" not in r.stdout


def test_a_spec_reference_path_is_relative_to_the_spec_and_its_error_quotes_no_line(tmp_path):
    d = tmp_path / "specs"
    d.mkdir()
    (d / "secret.txt").write_text("password=hunter2\nmore\n")
    (d / "spec.toml").write_text('[plant]\ngrid = 8\n[reference]\nkind = "csv"\npath = "secret.txt"\n')
    r = hemkit("control", str(d / "spec.toml"), "--out", str(tmp_path / "p"), cwd=tmp_path)
    assert _one_error(r, "missing column"), r.stderr  # found beside the spec, not in cwd
    assert "hunter2" not in r.stderr and not (tmp_path / "p").exists()
