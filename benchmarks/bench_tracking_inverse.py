"""Inversion as tracking control (issue 25 part 2) against the bisection inverse.

1. The Table 3.2 cases (180-degree thermal preset, shifted table, biased minor loops x 8,
   M = 129 ... 1025) and one 90-degree strain case (sine on [0, 2] MV/m, 1000 steps a period,
   20,000 steps, M = 257): bisection (cold), bisection with the warm-started bracket, and the
   one-step-ahead tracking controller (``invert_tracking``, rho = 0, horizon 1): max/rms error,
   evaluations per step, µs per step (best of 3 per round, median of the rounds), with the C
   reference's ``inv180_shift`` (8 read-only evaluations + 1 update per step) in the same run.
2. Rate penalty and horizon on the biased minor loops' reference with 0.5% noise (M = 257):
   rms error against the clean and the noisy reference, rms input step, evaluations, µs/step.

3. Batch steps/s on bench_inverse.py's 180-degree sine case (40x40, M = 257) for the three
   inverses, next to the C forward step of the same run (the bound on an inverse step).

Run: python benchmarks/bench_tracking_inverse.py [--grid 40] [--rounds 3] [--sections 1 2 3] [--json PATH]

``--json PATH`` also writes the tables of sections 1 and 2 as printed (cells as strings, with the
machine, the command and the C reference's time of the run) for docs/tracking-inverse.md's
generated blocks (``json_table PATH sec1``; tools/docs_numbers.py).
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import c_reference, machine  # noqa: E402

from hemkit.reproduce import ch7_tracking as ct  # noqa: E402


def _median_rows(make_rows, rounds, time_col, key_cols):
    """Rows of the first round with column ``time_col`` replaced by the median over ``rounds``."""
    runs = [make_rows() for _ in range(rounds)]
    rows = runs[0]
    for i, r in enumerate(rows):
        r[time_col] = float(np.median([run[i][time_col] for run in runs]))
        assert all(run[i][:key_cols] == r[:key_cols] for run in runs)
    return rows


#: what --json records: section -> {"columns", "align", "rows"} (+ the run's notes)
RECORD: dict = {}


def comparison(grid: int, rounds: int) -> None:
    fast = grid != 40
    size = "16x48" if fast else "40x40"
    print(f"\n## 1. Tracking (one-step) vs bisection, {size}, median of {rounds} rounds")
    ref_c = [c_reference([(40, 40)], ["inv180_shift"], seconds=0.3, repeats=3) for _ in range(rounds)]
    c_us = [r[(40, 40, "inv180_shift")] / 1e3 for r in ref_c if (40, 40, "inv180_shift") in r]
    rows = _median_rows(lambda: ct.comparison_rows(fast), rounds, 7, 3)
    print("| case | M | method | max |error| | rms error | evaluations/step | max evaluations | µs/step | "
          "levels = bisection's |")
    print("|---|---:|---|---:|---:|---:|---:|---:|---|")
    cells = [[f"{r[0]}", f"{r[1]}", f"{r[2]}", f"{r[3]:.2e}", f"{r[4]:.2e}", f"{r[5]:.3f}", f"{r[6]}",
              f"{r[7]:.2f}", "yes" if r[8] else "no"] for r in rows]  # fmt: skip
    for c in cells:
        print("| " + " | ".join(c) + " |")
    RECORD["sec1"] = {"columns": ["case", "M", "method", "max \\|error\\|", "rms error", "evaluations/step",
                                  "max evaluations", "µs/step", "levels = bisection's"],
                      "align": ["l", "r", "l", "r", "r", "r", "r", "r", "l"], "rows": cells,
                      "c_inv180_us": float(np.median(c_us)) if c_us else None}  # fmt: skip
    if c_us:
        print(f"(C reference inv180_shift, 40x40, M = 257, sine reference: {np.median(c_us):.2f} µs/step "
              "in this run)")
    else:
        print("(C reference not available on this machine)")


def tradeoff(grid: int, rounds: int) -> None:
    fast = grid != 40
    print(f"\n## 2. Rate penalty and horizon on a noisy reference ({100 * ct.NOISE:g}% of the range), "
          "M = 257")
    runs = [ct.tradeoff_rows(fast) for _ in range(rounds)]
    rows, s = runs[0]
    for i, r in enumerate(rows):
        r[7] = float(np.median([run[0][i][7] for run in runs]))
    print(f"(s = median |dP/dE| of the clean reference = {s:.4g} C/m^2 per V/m; window 2 for horizon >= 2)")
    print("| variant | rho / s^2 | horizon | rms error vs clean | rms error vs noisy | "
          "rms input step [V/m] | evaluations/step | µs/step |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    cells = [[f"{r[0]}", f"{r[1]:g}", f"{r[2]}", f"{r[3]:.3e}", f"{r[4]:.3e}", f"{r[5]:.4g}", f"{r[6]:.2f}",
              f"{r[7]:.2f}"] for r in rows]  # fmt: skip
    for c in cells:
        print("| " + " | ".join(c) + " |")
    RECORD["sec2"] = {"columns": ["variant", "ρ / s²", "horizon", "rms error vs clean", "rms error vs noisy",
                                  "rms input step [V/m]", "evaluations/step", "µs/step"],
                      "align": ["l", "r", "r", "r", "r", "r", "r", "r"], "rows": cells, "s": s}  # fmt: skip


def sine_rate(rounds: int) -> None:
    """Steps/s on bench_inverse's 180-degree sine case (40x40, M = 257), next to the C step."""
    from _common import best_of

    import hemkit as hk

    print("\n## 3. Batch inverse steps/s, 180-degree polarization, 40x40, M = 257, sine reference "
          "(1000 steps a period, 20,000 steps; bench_inverse's case); C fwd180_shift / inv180_shift "
          "in the same run")
    k = np.arange(20_001)
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(40, 40), dt=1e-4, table="shifted")
    t = 1e-4 * k
    ref = m.simulate(t, 2e6 * np.sin(2 * np.pi * k / 1000)).polarization
    runs = {"bisection": lambda: hk.invert(m, t, ref),
            "warm bisection": lambda: hk.invert(m, t, ref, warm_start=True),
            "one-step": lambda: ct.invert_tracking(m, t, ref)}  # fmt: skip
    res = {name: [] for name in runs}
    fwd, inv = [], []
    calls = {name: fn().mean_forward_calls for name, fn in runs.items()}
    for _ in range(rounds):
        c = c_reference([(40, 40)], ["fwd180_shift", "inv180_shift"], seconds=0.3, repeats=3)
        if (40, 40, "fwd180_shift") in c:
            fwd.append(c[(40, 40, "fwd180_shift")])
            inv.append(c[(40, 40, "inv180_shift")])
        for name, fn in runs.items():
            res[name].append(best_of(fn, 3) / 20_000 * 1e9)
    print("| inverse | evaluations/step | ns/step | steps/s | x C forward step |")
    print("|---|---:|---:|---:|---:|")
    cf = float(np.median(fwd)) if fwd else None
    for name in runs:
        ns = float(np.median(res[name]))
        print(f"| {name} | {calls[name]:.2f} | {ns:.0f} | {1e9 / ns:,.0f} | "
              f"{(f'{ns / cf:.2f}' if cf else 'n/a')} |")
    if cf:
        print(f"(C fwd180_shift {cf:.0f} ns/step, inv180_shift {np.median(inv):.0f} ns/step in this run; "
              f"1 MHz needs <= 1000 ns/step)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=40, choices=(16, 40),
                    help="40: 40x40 (the Table 3.2 grid); 16: the fast 16x48 grid")  # fmt: skip
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--sections", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--json", help="also write the tables of sections 1-2 to this JSON file")
    a = ap.parse_args()
    print("#", machine())
    if 1 in a.sections:
        comparison(a.grid, a.rounds)
    if 2 in a.sections:
        tradeoff(a.grid, a.rounds)
    if 3 in a.sections:
        sine_rate(a.rounds)
    if a.json:
        cmd = "python benchmarks/bench_tracking_inverse.py " + " ".join(sys.argv[1:])
        RECORD.update(machine=machine(), command=cmd)
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(RECORD, f, indent=1, ensure_ascii=False)
            f.write("\n")


if __name__ == "__main__":
    main()
