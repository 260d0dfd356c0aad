"""CSV read/write speed and memory: hemkit.io today vs the row-by-row code it replaced.

Usage: python benchmarks/bench_io.py [--rows 10000000]

Each measurement runs in a fresh subprocess so its peak memory (ru_maxrss minus the
process's resident size after the imports) belongs to that one operation. The file has the
three columns of a 180-degree simulate.csv (time_s, field_V_per_m, polarization_C_per_m2).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine  # noqa: E402

CHILD = r"""
import csv, json, resource, sys, time
import numpy as np
from hemkit.io import read_signal, write_csv
import hemkit._kernels.textio  # noqa: F401 (imports, like the CLI, before the baseline)

def rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

def old_read(path, columns):  # hemkit.io.read_signal before the rewrite (csv.reader + float per cell)
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    header = [h.strip() for h in rows[0]]
    idx = [header.index(c) for c in columns]
    data = np.empty((len(rows) - 1, len(columns)))
    for n, row in enumerate(rows[1:], start=2):
        for j, i in enumerate(idx):
            v = float(row[i])
            if not np.isfinite(v):
                raise ValueError
            data[n - 2, j] = v
    return {c: data[:, j].copy() for j, c in enumerate(columns)}

def old_write(path, names, data):  # HysteresisResponse.to_csv before the rewrite
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in data.T:
            w.writerow([repr(float(v)) for v in row])

what, path, rows = sys.argv[1], sys.argv[2], int(sys.argv[3])
names = ["time_s", "field_V_per_m", "polarization_C_per_m2"]
if what.endswith("write"):
    data = np.empty((3, rows))  # filled in blocks: no temporaries raise the memory high-water mark
    for a in range(0, rows, 1 << 20):
        t = 1e-3 * np.arange(a, min(a + (1 << 20), rows))
        data[:, a : a + t.size] = [t, 2e6 * np.sin(2 * np.pi * t), 0.3 * np.tanh(np.sin(2 * np.pi * t))]
    del t
    if what == "new_write":
        write_csv(path + ".warm", names, data[:, :10])  # load the compiled kernel from the cache
base = rss_mb()
t0 = time.perf_counter()
if what == "old_read":
    d = old_read(path, ("time_s", "field_V_per_m"))
elif what == "new_read":
    d = read_signal(path, ("t", "u"))
elif what == "old_write":
    old_write(path, names, data)
else:
    write_csv(path, names, data)
sec = time.perf_counter() - t0
print(json.dumps({"seconds": sec, "peak_mb": rss_mb() - base}))
"""


def run(what: str, path: Path, rows: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    r = subprocess.run([sys.executable, "-c", CHILD, what, str(path), str(rows)], capture_output=True,
                       text=True, env=env, check=True)  # fmt: skip
    return json.loads(r.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=10_000_000)
    args = ap.parse_args()
    print(f"machine: {machine()}")
    print(f"rows: {args.rows:,} (3 float columns)")
    with tempfile.TemporaryDirectory() as d:
        old_f, new_f = Path(d) / "old.csv", Path(d) / "new.csv"
        res = {}
        res["old_write"] = run("old_write", old_f, args.rows)
        res["new_write"] = run("new_write", new_f, args.rows)
        res["old_read"] = run("old_read", old_f, args.rows)
        res["new_read"] = run("new_read", old_f, args.rows)
        size = old_f.stat().st_size / 2**20
        old_lines = old_f.read_bytes().replace(b"\r\n", b"\n").split(b"\n")  # csv.writer ends lines with \r\n
        new_lines = new_f.read_bytes().split(b"\n")
        differ = sum(a != b for a, b in zip(old_lines, new_lines, strict=True))
    print(f"file: {size:.0f} MB; lines differing from the old writer (last-digit ties, both exact): {differ}")
    head = ("operation", "old [s]", "new [s]", "speed-up", "old peak MB", "new peak MB")
    print(f"{head[0]:<10} {head[1]:>9} {head[2]:>9} {head[3]:>9} {head[4]:>12} {head[5]:>12}")
    for op in ("write", "read"):
        o, n = res[f"old_{op}"], res[f"new_{op}"]
        print(f"{op:<10} {o['seconds']:9.2f} {n['seconds']:9.2f} {o['seconds'] / n['seconds']:8.1f}x "
              f"{o['peak_mb']:12.0f} {n['peak_mb']:12.0f}")  # fmt: skip
    print(
        "peak MB: resident-set growth during the operation (numeric data alone: "
        f"{args.rows * 3 * 8 / 2**20:.0f} MB for 3 columns, {args.rows * 2 * 8 / 2**20:.0f} MB for 2)"
    )


if __name__ == "__main__":
    main()
