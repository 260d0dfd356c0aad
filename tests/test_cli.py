import csv
import os
import subprocess
import sys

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
