"""Closed loop on the reduced distributed rod vs the lumped rod (4.3), same run length.

The seed's sec. 4.4 case 1 (90-degree PZT model, 5000 plant steps of 0.1 ms, control and
inverse every 10 steps, sign law, implicit coupling by fixed-point iteration) with the plant's
linear part the lumped rod (n = 1 state) or the modally reduced DistributedRod (2 n_modes
states, 16 elements) or its full mesh (32 states). The reference offset is 0.04% (reachable;
the seed's 0.03% saturates its troughs on either plant). Target (issue 25): the reduced
distributed run within 3x the lumped run. The C work model is bench_control.py's: (plant steps
+ table evaluations) x the C reference's fwd90_shift ns/step, measured in the same run.

Run: python benchmarks/bench_distributed.py [--grid 80] [--repeats 5]
"""

from __future__ import annotations

import os
import sys
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_of, c_reference, closed_loop_run_setup  # noqa: E402

import hemkit as hk  # noqa: E402
from hemkit.loops.sliding_mode import build_sliding_mode_models, simulate_closed_loop  # noqa: E402
from hemkit.plants import DistributedRod  # noqa: E402


def main() -> None:
    args = closed_loop_run_setup(__doc__)
    n = args.grid
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        plant, inv, rod = build_sliding_mode_models(grid=hk.GridParams(n, n), dt=1e-4, control_every=10)
    t = 1e-4 * np.arange(5000)
    w = 20 * np.pi
    yd = 1e-4 * np.sin(w * t) + 4e-4
    dyd = 1e-4 * w * np.cos(w * t)
    dist = DistributedRod.from_preset(n_elements=16)
    plants = {"lumped rod (4.3), 1 state": rod}
    for m in (1, 4, 8):
        plants[f"distributed, {m} mode{'s' if m > 1 else ''} ({2 * m} states)"] = dist.reduce(m)
    plants["distributed, full 16-element mesh (32 states)"] = dist.state_space()

    def run(act):
        ctrl = hk.SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.56184)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", hk.HemkitWarning)
            return simulate_closed_loop(plant, act, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv)

    ref = c_reference([(n, n)], ["fwd90_shift"], seconds=0.3, repeats=3)
    c_ns = ref.get((n, n, "fwd90_shift"))
    print(f"# C reference fwd90_shift {n}x{n}: " + (f"{c_ns:.0f} ns/step" if c_ns else "not available"))
    print()
    print("| plant | time [ms] | x lumped | evaluations | iterations/update | C work model [ms] | "
          "ratio to C |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    base = None
    worst_reduced = 0.0
    for name, act in plants.items():
        r = run(act)
        sec = best_of(lambda act=act: run(act), args.repeats)
        base = sec if base is None else base
        evals = int(r.evaluations.sum()) + t.size
        model = evals * c_ns * 1e-6 if c_ns else float("nan")
        if "mode" in name:
            worst_reduced = max(worst_reduced, sec / base)
        its = r.iteration_stats()["mean"]
        print(f"| {name} | {sec * 1e3:.1f} | {sec / base:.2f} | {evals} | {its:.2f} | {model:.1f} | "
              f"{sec * 1e3 / model:.2f} |")  # fmt: skip
    print()
    print(f"reduced distributed plant (up to 8 modes): at most {worst_reduced:.2f}x the lumped run "
          f"({'meets' if worst_reduced <= 3 else 'MISSES'} the <= 3x target)")  # fmt: skip


if __name__ == "__main__":
    main()
