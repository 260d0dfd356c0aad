"""Forward-model speed with directly evaluated rates (issue: foundation).

Prints ns per step of ``simulate`` (implicit Euler, rates evaluated per cell and step)
for both ferroelectric models at 40x40 and 80x80, the first-call compile time measured in
a fresh process with an empty numba cache, and the C reference kernel's table-driven step
from the same run for scale (a table lookup replaces the rate evaluation there, so the
ratio shows what the tables of the next stage must recover).

Run: python benchmarks/bench_forward.py [--steps N]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import c_reference, machine  # noqa: E402

import hemkit as hk  # noqa: E402


def compile_times() -> tuple[float, float]:
    code = "import hemkit, sys; sys.stdout.write(repr(hemkit.warmup()))"
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        first = float(
            subprocess.run(
                [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
            ).stdout
        )
        cached = float(
            subprocess.run(
                [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
            ).stdout
        )
    return first, cached


def time_simulate(model, n_steps: int, repeats: int = 3) -> float:
    dt = 1e-4
    t = dt * np.arange(n_steps + 1)
    u = 2e6 * np.sin(2 * np.pi * 10 * t)
    model.simulate(t[:3], u[:3])  # compiled already; touch the code path
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        model.simulate(t, u)
        best = min(best, time.perf_counter() - t0)
    return best / n_steps * 1e9


def main() -> None:
    import warnings

    # small uniform table grids truncate nu_I (a HemkitWarning); that changes outputs, not speed
    warnings.filterwarnings("ignore", "the grid carries only")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000)
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})  # the C reference pins itself to core 0 (run.sh)
    print(f"# machine: {machine()}; pinned to core 0 like the C reference")
    first, cached = compile_times()
    print(f"# warmup (compile every kernel, empty cache): {first:.2f} s; from cache: {cached:.2f} s")
    hk.warmup()
    grids = [(40, 40), (80, 80)]
    ref = c_reference(grids, ["fwd180_shift", "fwd90_shift"])
    p180 = hk.load_preset("pzt_180deg_smith2005")
    p90 = hk.load_preset("pzt_90deg_smith2005")
    print("| model | rates | grid | ns/step (hemkit, direct rates) | C ref table step ns | ratio |")
    print("|---|---|---|---:|---:|---:|")
    for n, _ in grids:
        g = hk.GridParams(n, n)
        rows = [
            (
                "ferro180",
                "thermal",
                hk.Ferroelectric180.from_preset(p180, grid=g, rates="thermal"),
                "fwd180_shift",
            ),
            (
                "ferro180",
                "athermal",
                hk.Ferroelectric180.from_preset(p180, grid=g, rates="athermal"),
                "fwd180_shift",
            ),
            ("ferro90", "activation", hk.Ferroelectric90.from_preset(p90, grid=g), "fwd90_shift"),
        ]
        for name, rates, model, kern in rows:
            ns = time_simulate(model, args.steps)
            c = ref.get((n, n, kern))
            ratio = f"{ns / c:.1f}x" if c else "n/a"
            print(f"| {name} | {rates} | {n}x{n} | {ns:,.0f} | {c if c else 'n/a'} | {ratio} |")


if __name__ == "__main__":
    main()
