"""Fuzz the command line with malformed CSV, TOML and .mat files (seeded generator).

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


def bad_csv(rng: random.Random) -> bytes:
    good = ["t,u", "0,0", "0.001,1e5", "0.002,2e5", "0.003,1e5"]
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
        rows[0] = rng.choice(["a,b", "time,volts", "x", ",", "t;u", "t u"])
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


def test_fuzzed_files_give_one_line_errors_and_leave_nothing(tmp_path):
    all_cases = cases(tmp_path)
    outs = []
    for i, args in enumerate(all_cases):
        o = tmp_path / f"out{i}"
        outs.append(o)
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
            bad.append((args[1] if args[1].endswith(".toml") else args[-3], code, err[-400:]))
    assert not bad, "\n".join(map(str, bad[:5]))


@pytest.mark.parametrize("k", [0, 1, 2])
def test_fuzzed_files_through_the_real_entry_point(tmp_path, k):
    args = cases(tmp_path)[k]
    r = subprocess.run([sys.executable, "-m", "hemkit", *args, "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, env=ENV, timeout=300)  # fmt: skip
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert not (tmp_path / "o").exists()
