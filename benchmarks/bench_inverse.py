"""Inverse compensation: Table 3.2 and inverse speed next to the C reference.

1. Table 3.2: average forward calls per step and (inverse time)/(forward time) for
   M = 129, 257, 513, 1025 on the biased-minor-loop input (shared/params/inputs.md), 180-degree
   model, shifted table; the goal is time ratio / calls <= 1.2 and logarithmic growth in M.
2. Inverse steps per second for the 180-degree (polarization) and 90-degree (strain, E >= 0)
   inverses at 40x40 and 80x80 with M = 257, next to ``inv180_shift`` of the C reference
   measured in the same run (sine reference over the full range, 1000 steps per period, as
   the C kernel uses).

Run: python benchmarks/bench_inverse.py [--rounds R]
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_of, c_reference, machine  # noqa: E402

import hemkit as hk  # noqa: E402
from hemkit.signals import biased_minor_loops  # noqa: E402
from hemkit.tables import QuantizedInputs  # noqa: E402


def table_3_2(grid: int, rounds: int) -> None:
    print(
        f"\n## 1. Table 3.2 (180-degree, {grid}x{grid}, biased minor loops, 1461 steps x 8; "
        f"time ratio: median of {rounds} alternating rounds)"
    )
    print(
        "| M | worst-case evaluations | avg evaluations | avg forward passes (evals + commit) | "
        "inverse/forward time | ratio / passes | avg evaluations, warm start |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|")
    t, e = biased_minor_loops()
    # repeat the signal so each timing is long enough to be stable
    reps = 8
    e = np.tile(e, reps)
    t = 0.05 * np.arange(e.size)
    for n in (7, 8, 9, 10):
        q = QuantizedInputs(-2e6, 2e6, 2**n + 1)
        m = hk.Ferroelectric180.from_preset(
            grid=hk.GridParams(grid, grid), dt=0.05, table="shifted", input_set=q
        )
        ref = m.simulate(t, e, "poled").polarization
        hk.invert(m, t[:5], ref[:5], initial_state="poled")
        ratios = []
        for _ in range(rounds):  # alternate forward and inverse timings; median of the ratios
            t_fwd = best_of(lambda m=m: m.simulate(t, e, "poled"), 3)
            t_inv = best_of(lambda m=m, ref=ref: hk.invert(m, t, ref, initial_state="poled"), 3)
            ratios.append(t_inv / t_fwd)
        r = hk.invert(m, t, ref, initial_state="poled")
        w = hk.invert(m, t, ref, initial_state="poled", warm_start=True)
        calls = r.mean_forward_calls
        ratio = float(np.median(ratios))
        print(
            f"| {2**n + 1} | {r.worst_case_calls} | {calls:.3f} | {calls + 1:.3f} | {ratio:.3f} | "
            f"{ratio / (calls + 1):.3f} | {w.mean_forward_calls:.3f} |"
        )
    print(
        "(seed, forward calls / time ratio: 5.03 / 7.80, 5.99 / 8.75, 6.96 / 10.01, 7.92 / 11.34;"
        " the seed counts every update_dipole_180 call, the accepted one included)"
    )


def speed(rounds: int) -> None:
    print("\n## 2. Inverse steps per second, M = 257 (median of alternating rounds)")
    print("| inverse | grid | hemkit µs/step | steps/s | avg calls | C inv180 µs/step | ratio |")
    print("|---|---|---:|---:|---:|---:|---:|")
    grids = [(40, 40), (80, 80)]
    steps = 20_000
    k = np.arange(steps + 1)
    cases = []
    for n, _ in grids:
        g = hk.GridParams(n, n)
        m180 = hk.Ferroelectric180.from_preset(grid=g, dt=1e-4, table="shifted")
        ref = m180.simulate(1e-4 * k, 2e6 * np.sin(2 * np.pi * k / 1000)).polarization
        cases.append(("180 polarization", n, m180, ref))
        m90 = hk.Ferroelectric90.from_preset(grid=g, dt=1e-4, table="shifted")
        ref90 = m90.simulate(1e-4 * k, 1e6 * (1 + np.sin(2 * np.pi * k / 1000))).strain
        cases.append(("90 strain (E >= 0)", n, m90, ref90))
    ours = {(c[0], c[1]): [] for c in cases}
    theirs = {n: [] for n, _ in grids}
    calls = {}
    for _ in range(rounds):
        ref_c = c_reference(grids, ["inv180_shift"], seconds=0.3, repeats=3)
        for n, _ in grids:
            if (n, n, "inv180_shift") in ref_c:
                theirs[n].append(ref_c[(n, n, "inv180_shift")] / 1e3)
        for name, n, m, ref in cases:
            t = m.dt * k
            hk.invert(m, t[:5], ref[:5])
            ours[(name, n)].append(best_of(lambda m=m, t=t, ref=ref: hk.invert(m, t, ref), 3) / steps * 1e6)
            calls[(name, n)] = hk.invert(m, t, ref).mean_forward_calls
    for name, n, *_ in cases:
        us = float(np.median(ours[(name, n)]))
        c = float(np.median(theirs[n])) if theirs[n] else None
        cs = f"{c:.2f}" if c else "n/a"
        ratio = f"{us / c:.2f}x" if c else "n/a"
        print(f"| {name} | {n}x{n} | {us:.2f} | {1e6 / us:,.0f} | {calls[(name, n)]:.2f} | {cs} | {ratio} |")
    print("(C inv180: 8 read-only evaluations + 1 state-writing update per step)")


def main() -> None:
    import warnings

    # small uniform table grids truncate nu_I (a HemkitWarning); that changes outputs, not speed
    warnings.filterwarnings("ignore", "the grid carries only")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--grids", type=int, nargs="+", default=[80, 40], help="grids for Table 3.2")
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    print(f"# machine: {machine()}; pinned to core 0 like the C reference")
    print(f"# warmup: {hk.warmup():.2f} s")
    for g in args.grids:
        table_3_2(g, max(args.rounds, 5))
    speed(args.rounds)


if __name__ == "__main__":
    main()
