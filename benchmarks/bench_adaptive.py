"""Adaptive closed loop (seed Ch. 5): the 12,000-step experiment after compilation.

Times ``simulate_adaptive`` for the seed's set-up (12,000 points on [0, 192 pi]) with the
non-composite and composite laws, the exact implicit solve and the seed's Newton solve, on
the threshold plant (exact E_I integrals, N_c coercive nodes) and on an N_I x N_c grid.
Goal (issue 13): < 1 s per run after compilation. There is no C reference for this loop;
per step the cost is ~(evaluations + 1) passes over the plant state. The last table runs the
same loop on the reduced distributed stage (``hemkit.reproduce.ch7_control.distributed_stage``,
issue 25's goal: within 3x the lumped run of the same length).

Run: python benchmarks/bench_adaptive.py [--repeats R]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_of, machine  # noqa: E402

from hemkit.loops.adaptive import simulate_adaptive  # noqa: E402
from hemkit.params import GridParams  # noqa: E402
from hemkit.reproduce.ch5 import seed_ch5_setup  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    print(f"# machine: {machine()}; pinned to core 0")
    t0 = time.perf_counter()
    small = seed_ch5_setup(grid=GridParams(8, 8), n_points=50)
    for method in ("slow_input_threshold", "slow_input"):
        s = seed_ch5_setup(grid=GridParams(8, 8), n_points=50, method=method)
        for law in ("noncomposite", "composite"):
            for solver in ("exact", "newton"):
                c = dataclasses.replace(small[law], solver=solver)
                simulate_adaptive(c, s["stage"], s["model"], s["basis"], s["true_weights"],
                                  s["initial_weights"], s["timepts"], s["reference"])  # fmt: skip
    print(f"# compile/load of the adaptive kernels: {time.perf_counter() - t0:.2f} s")
    print("\n| plant | law | solver | s per 12,000 steps | µs/step | evaluations/step | goal < 1 s |")
    print("|---|---|---|---:|---:|---:|---|")
    for method, grid, label in (
        ("slow_input_threshold", GridParams(48, 48), "threshold, N_c = 48"),
        ("slow_input_threshold", GridParams(96, 96), "threshold, N_c = 96"),
        ("slow_input", GridParams(48, 48), "grid 48 x 48"),
    ):
        s = seed_ch5_setup(grid=grid, method=method)
        for law in ("noncomposite", "composite"):
            for solver in ("exact", "newton"):
                c = dataclasses.replace(s[law], solver=solver)

                def run(c=c, s=s):
                    return simulate_adaptive(c, s["stage"], s["model"], s["basis"], s["true_weights"],
                                             s["initial_weights"], s["timepts"], s["reference"])  # fmt: skip

                r = run()
                sec = best_of(run, args.repeats)
                n = r.timepts.size
                print(
                    f"| {label} | {law} | {solver} | {sec:.3f} | {1e6 * sec / n:.1f} | "
                    f"{r.evaluations.mean():.1f} | {'yes' if sec < 1 else 'NO'} |"
                )
    # issue 25: the same loop on the reduced distributed stage (3 modes, 6 + 1 states instead of 2 + 1)
    from hemkit.reproduce.ch7_control import distributed_stage

    s = seed_ch5_setup(grid=GridParams(48, 48))
    plant = distributed_stage(s["stage"])
    print("\n| plant (threshold, N_c = 48) | law | s per 12,000 steps | distributed / lumped (goal <= 3) |")
    print("|---|---|---:|---:|")
    for law in ("noncomposite", "composite"):
        secs = {}
        for name, p in (("lumped stage", None), ("distributed stage, 3 modes", plant)):

            def run(p=p, law=law):
                args_ = (s["model"], s["basis"], s["true_weights"], s["initial_weights"], s["timepts"])
                return simulate_adaptive(s[law], s["stage"], *args_, s["reference"], plant=p)

            run()
            secs[name] = best_of(run, args.repeats)
        ratio = secs["distributed stage, 3 modes"] / secs["lumped stage"]
        for name, sec in secs.items():
            print(f"| {name} | {law} | {sec:.3f} | {ratio:.2f} |")


if __name__ == "__main__":
    main()
