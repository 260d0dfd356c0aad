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
