"""Fuzz the command line with malformed CSV, TOML and .mat files (seeded generator).

simulate gets broken inputs and parameter files; control and optimize broken specs (each case
breaks one line of a valid spec), calibrate broken records, compare and reproduce bad option
values.

Each generated file must give exit code 2, exactly one stderr line ``hemkit: error: ...``,
no traceback, and leave no file in the output folder. To keep the cost low (~1-2 s of
start-up per process) all cases of one kind run in ONE subprocess that calls
``hemkit.cli.main`` per case and reports (exit code, stderr) as JSON; a few cases also run
as separate processes to cover the real entry point.
"""

import json
import os
import random
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hemkit as hk

SEED = 20261213
N_PER_KIND = 40
ENV = {**os.environ, "PYTHONWARNINGS": "ignore"}
BASE_TOML = (Path(hk.params._preset_dir()) / "pzt_180deg_smith2005.toml").read_text()

DRIVER = r"""
import contextlib, io, json, sys
from hemkit.cli import main
results = []
for args in json.loads(sys.stdin.read()):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(args)
        except SystemExit as exc:
            code = exc.code
        except BaseException as exc:  # a traceback would escape here
            import traceback
            err.write("Traceback (driver)\n" + traceback.format_exc())
            code = -1
    results.append([code, err.getvalue()])
print(json.dumps(results))
"""


def bad_csv(rng: random.Random, good=None) -> bytes:
    good = good or ["t,u", "0,0", "0.001,1e5", "0.002,2e5", "0.003,1e5"]
    kind = rng.choice(["garbage", "cell", "ragged", "header", "binary", "nonfinite", "short", "bom-bad",
                       "quote", "sep"])  # fmt: skip
    rows = list(good)
    i = rng.randrange(1, len(rows))
    if kind == "garbage":
        rows[i] = rows[i].split(",")[0] + "," + rng.choice(["abc", "1e", "--1", "0x10", "1,,", "", " "])
        if rows[i].endswith(", "):
            rows[i] = rows[i][:-1] + "x"
    elif kind == "cell":
        rows[i] = rng.choice(["nan", "inf", "-inf"]) + "," + rows[i].split(",")[1]
    elif kind == "ragged":
        rows[i] = rows[i] + "," + "1" * rng.randrange(1, 3) if rng.random() < 0.5 else rows[i].split(",")[0]
    elif kind == "header":
        rows[0] = rng.choice(["a,b", "time,volts", "x", ",", "t;u", "t u"]) + ",q" * (len(good[0]) > 3)
    elif kind == "binary":
        return bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200))) + b"\xff\xfe"
    elif kind == "nonfinite":
        rows[i] = rows[i].split(",")[0] + "," + rng.choice(["nan", "inf", "1e999", "-1e400"])
    elif kind == "short":
        rows = rows[: rng.randrange(0, 2)]
    elif kind == "bom-bad":
        return b"\xef\xbb\xbf" + "\n".join(rows).encode().replace(b"0.002", b"\xe9")
    elif kind == "quote":
        rows[i] = '"' + rows[i] + '"'
    else:
        rows = [r.replace(",", rng.choice([";", "\t", "|"])) for r in rows]
    return ("\n".join(rows) + rng.choice(["", "\n"])).encode()


def bad_toml(rng: random.Random) -> bytes:
    lines = BASE_TOML.splitlines()
    idx = [i for i, line in enumerate(lines) if "=" in line and not line.lstrip().startswith("#")]
    i = rng.choice(idx)
    key = lines[i].split("=")[0].strip()
    kind = rng.choice(["string", "array", "table", "bool", "negative", "huge", "nested", "syntax", "utf8",
                       "unknown", "empty", "section"])  # fmt: skip
    value = {
        "string": '"0.3"', "array": "[1, 2, 3]", "table": "{ a = 1 }", "bool": "true", "negative": "-1",
        "huge": "1e308", "nested": "[[1.0]]", "empty": "[]",
    }.get(kind)  # fmt: skip
    if value is not None:
        if key in ("kind", "rates", "source") and kind == "string":
            value = '"bogus"'
        lines[i] = f"{key} = {value}"
    elif kind == "syntax":
        lines[i] = lines[i].replace("=", rng.choice(["==", ":", ""]), 1)
    elif kind == "utf8":
        return ("\n".join(lines)).encode().replace(b"# ", b"# \xe9\xff", 1)
    elif kind == "unknown":
        lines.insert(i + 1, "frobnicate = 1")
    else:  # a section that is not a table
        name = rng.choice(["grid", "densities", "input", "model", "material"])
        text = "\n".join(lines)
        text = re.sub(rf"^\[{name}\]\n(?:(?!\[).*\n)*", "", text + "\n", flags=re.M)
        value = rng.choice(["5", '"x"', "[1]"])
        return (f"{name} = {value}\n" + text).encode()
    return "\n".join(lines).encode()


def bad_mat(rng: random.Random, path: Path) -> None:
    from scipy.io import savemat

    n = rng.randrange(2, 6)
    t = np.arange(float(n))
    kind = rng.choice(["string", "complex", "matrix", "cell", "struct", "one", "length", "missing", "nan",
                       "corrupt"])  # fmt: skip
    u = np.linspace(0.0, 1e5, n)
    if kind == "corrupt":
        path.write_bytes(
            b"MATLAB 5.0 MAT-file" + bytes(rng.randrange(256) for _ in range(rng.randrange(0, 300)))
        )
        return
    if kind == "string":
        u = "abc"
    elif kind == "complex":
        u = u + 1j
    elif kind == "matrix":
        u = np.ones((2, n))
    elif kind == "cell":
        u = np.array([[1.0], [2.0, 3.0]], dtype=object)
    elif kind == "struct":
        u = {"a": 1.0}
    elif kind == "one":
        t, u = t[:1], u[:1]
    elif kind == "length":
        u = np.append(u, 1.0)
    elif kind == "nan":
        u[rng.randrange(n)] = rng.choice([np.nan, np.inf])
    variables = {"t": t} if kind == "missing" else {"t": t, "u": u}
    savemat(path, variables)


CONTROL_SPEC = """[plant]
grid = 8
[controller]
law = "saturation"
phi = 5e-6
[loop]
coupling = "explicit"
max_iter = 20
[reference]
duration = 0.002
offset = 1e-5
amplitude = 1e-6
frequency = 10.0
"""

OPTIMIZE_SPEC = """[grid]
n_coercive = 8
n_interaction = 8
[control]
horizon = 0.2
n_pieces = 4
dt = 0.01
[cost]
objective = "var"
[collocation]
order = 2
[solver]
maxiter = 2
"""


def bad_spec(rng: random.Random, base: str) -> bytes:
    """A closed-loop or optimal-control spec with one line broken so that it is never valid."""
    lines = base.splitlines()
    idx = [i for i, line in enumerate(lines) if "=" in line]
    i = rng.choice(idx)
    key, value = (x.strip() for x in lines[i].split("=", 1))
    numeric = not value.startswith('"')
    kind = rng.choice(["type", "table", "array", "nonfinite", "syntax", "unknown", "section", "utf8",
                       "choice" if not numeric else "huge"])  # fmt: skip
    if kind == "type":
        lines[i] = f'{key} = "{value}"' if numeric else f"{key} = 3"
    elif kind == "table":
        lines[i] = f"{key} = {{ a = 1 }}"
    elif kind == "array":
        lines[i] = f"{key} = [[1.0], 2]"
    elif kind == "nonfinite":
        lines[i] = f"{key} = {rng.choice(['nan', 'inf', '-inf'])}" if numeric else f'{key} = "nan"'
    elif kind == "huge":
        lines[i] = f"{key} = 1e308"
    elif kind == "choice":
        lines[i] = f'{key} = "bogus"'
    elif kind == "syntax":
        lines[i] = lines[i].replace("=", rng.choice(["==", ":", ""]), 1)
    elif kind == "unknown":
        lines.insert(i + 1, "frobnicate = 1")
    elif kind == "section":
        lines.insert(0, rng.choice(["[bogus]", "[[plant]]", "plant = 5"]))
    else:
        return "\n".join(lines).encode().replace(b"=", b"= \xe9\xff", 1)
    return "\n".join(lines).encode()


RECORD = ["t,u,y", "0,0,0", "0.001,1e5,0.01", "0.002,2e5,0.02", "0.003,1e5,0.01"]


def command_cases(tmp_path: Path, n: int):
    """Malformed inputs of control, optimize, calibrate, compare and reproduce."""
    rng = random.Random(SEED + 1)
    out = []
    for k in range(n):
        f = tmp_path / f"ctl{k}.toml"
        f.write_bytes(bad_spec(rng, CONTROL_SPEC))
        out.append(["control", str(f)])
        g = tmp_path / f"opt{k}.toml"
        g.write_bytes(bad_spec(rng, OPTIMIZE_SPEC))
        out.append(["optimize", str(g)])
        r = tmp_path / f"rec{k}.csv"
        r.write_bytes(bad_csv(rng, RECORD))
        out.append(["calibrate", str(r), "--model", "pzt_180deg_smith2005", "--fit", "coercive_log_std",
                    "--grid", "8"])  # fmt: skip
    a_file = tmp_path / "a_file.txt"
    a_file.write_text("not a folder")
    out += [["compare", "--fast", "--seeds", v] for v in ("0", "-3")]
    out += [["compare", "--fast", "--relaxation-time", v] for v in ("nan", "inf", "-1e3", "0")]
    out += [["reproduce", "ch2", "--fast", "--out", v] for v in ("", str(a_file))]
    out += [["control", str(tmp_path / "missing.toml")], ["optimize", str(tmp_path)]]
    return out


def cases(tmp_path: Path):
    rng = random.Random(SEED)
    out = []
    for k in range(N_PER_KIND):
        f = tmp_path / f"c{k}.csv"
        f.write_bytes(bad_csv(rng))
        out.append(["simulate", "pzt_180deg_smith2005", "--grid", "8", "--input", str(f)])
        g = tmp_path / f"p{k}.toml"
        g.write_bytes(bad_toml(rng))
        out.append(["simulate", str(g), "--grid", "8", "--duration", "0.01"])
        m = tmp_path / f"m{k}.mat"
        bad_mat(rng, m)
        out.append(["simulate", "pzt_180deg_smith2005", "--grid", "8", "--input", str(m)])
    return out


def _run_cases(tmp_path, all_cases):
    """Run the cases in one driver process; return the failures (not exactly one error line, or a
    left-over output folder)."""
    outs = []
    for i, args in enumerate(all_cases):
        o = tmp_path / f"out{i}"
        outs.append(o)
        if "--out" not in args:
            args += ["--out", str(o)]
    r = subprocess.run([sys.executable, "-c", DRIVER], input=json.dumps(all_cases), capture_output=True,
                       text=True, env=ENV, timeout=600)  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    results = json.loads(r.stdout.strip().splitlines()[-1])
    bad = []
    for args, (code, err), o in zip(all_cases, results, outs, strict=True):
        lines = err.strip().splitlines()
        ok = (
            code == 2
            and len(lines) == 1
            and lines[0].startswith("hemkit: error: ")
            and "Traceback" not in err
        )
        if not ok or o.exists():
            bad.append((args[:2], code, err[-400:]))
    return bad


def test_fuzzed_files_give_one_line_errors_and_leave_nothing(tmp_path):
    bad = _run_cases(tmp_path, cases(tmp_path))
    assert not bad, "\n".join(map(str, bad[:5]))


#: malformed specs/records per command (control, optimize, calibrate); small to keep the run short
N_PER_COMMAND = 12


def test_fuzzed_specs_and_records_of_every_command(tmp_path):
    """control, optimize, calibrate specs/records and compare, reproduce options: one line, exit 2."""
    import tomllib

    from hemkit.controllers.optimal import problem_from_spec
    from hemkit.loop import load_control_spec

    (tmp_path / "base.toml").write_text(CONTROL_SPEC)  # the bases are valid: each case breaks one thing
    assert load_control_spec(tmp_path / "base.toml")["plant"]["grid"] == 8
    problem_from_spec(tomllib.loads(OPTIMIZE_SPEC))
    bad = _run_cases(tmp_path, command_cases(tmp_path, N_PER_COMMAND))
    assert not bad, "\n".join(map(str, bad[:5]))


@pytest.mark.parametrize("k", [0, 1, 2])
def test_fuzzed_files_through_the_real_entry_point(tmp_path, k):
    args = cases(tmp_path)[k]
    r = subprocess.run([sys.executable, "-m", "hemkit", *args, "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, env=ENV, timeout=300)  # fmt: skip
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert not (tmp_path / "o").exists()
