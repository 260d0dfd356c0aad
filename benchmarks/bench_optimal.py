"""Optimal control under uncertainty (issue 14): cost of J_var with its gradient, solves, speed-ups.

Seed set-up: rod + 90-degree HEM at the published 80 x 80 grid, T = 5 s, 100 constant pieces,
dt = 0.01 s (501 times), 4-point Gauss-Hermite collocation in tau. Prints

* one J_var evaluation with its adjoint gradient, serial and on the default thread pool
  (the 2-core speed-up of the collocation runs);
* the adjoint gradient against one-sided finite differences for the 100 parameters;
* full optimisations: deterministic J and the single-parameter stochastic J_var
  (target < 60 s), both from the constant start 0 V/m;
* Monte Carlo: 16 forward samples, serial vs thread pool.

Run: python benchmarks/bench_optimal.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_of, machine  # noqa: E402

from hemkit import GridParams  # noqa: E402
from hemkit.controllers.optimal import (  # noqa: E402
    ControlParameterization,
    RodStrainPlant,
    TrackingProblem,
    solve_tracking,
)
from hemkit.uq import Normal, default_workers, map_tasks  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="40 x 40 grid")
    args = ap.parse_args()
    grid = GridParams(40, 40) if args.quick else GridParams(80, 80)
    plant = RodStrainPlant.from_preset(grid=grid)
    ctrl = ControlParameterization(5.0, 100, dt=0.01)
    ref = plant.simulate(ctrl.dt, 0.5e6 + 0.25e6 * np.sin(2 * np.pi * ctrl.timepts))["strain"]
    tau = Normal(0.07, 0.007)
    x = np.full(100, 0.5e6)
    print(f"# bench_optimal: {machine()}")
    print(f"# grid {grid.n_interaction}x{grid.n_coercive}, T = 5 s, 100 pieces, dt = 0.01 s, "
          f"{default_workers()} worker threads by default")  # fmt: skip
    rows = []
    det = TrackingProblem(plant, ctrl, ref, executor="serial")
    det.evaluate(x)  # compile
    t_val = best_of(lambda: det.evaluate(x, gradient=False), 3)
    t_grad = best_of(lambda: det.evaluate(x), 3)
    rows.append(("deterministic J (forward only)", t_val, ""))
    rows.append(("deterministic J + adjoint gradient", t_grad, f"{t_grad / t_val:.2f} x forward"))
    serial = TrackingProblem(plant, ctrl, ref, uncertain={"relaxation_time": tau}, objective="var",
                             executor="serial")  # fmt: skip
    pooled = TrackingProblem(plant, ctrl, ref, uncertain={"relaxation_time": tau}, objective="var")
    t_s = best_of(lambda: serial.evaluate(x), 3)
    t_p = best_of(lambda: pooled.evaluate(x), 3)
    c0, w0 = time.process_time(), time.perf_counter()
    pooled.evaluate(x)
    par = (time.process_time() - c0) / (time.perf_counter() - w0)  # > 1: both cores busy with this job
    same = serial.evaluate(x).value == pooled.evaluate(x).value
    rows.append(("J_var + gradient, 4 points, serial", t_s, ""))
    rows.append(
        (
            "J_var + gradient, 4 points, thread pool",
            t_p,
            f"speed-up {t_s / t_p:.2f}, cpu/wall {par:.2f}, identical={same}",
        )
    )
    # finite differences for the 100 parameters (one-sided: 101 cost evaluations)
    t0 = time.perf_counter()
    base = det.evaluate(x, gradient=False).value
    fd = np.empty(100)
    for i in range(100):
        e = np.zeros(100)
        e[i] = 10.0
        fd[i] = (det.evaluate(x + e, gradient=False).value - base) / 10.0
    t_fd = time.perf_counter() - t0
    g = det.evaluate(x).gradient
    err = np.abs(fd - g).max() / np.abs(g).max()
    rows.append(("finite-difference gradient, 100 params", t_fd,
                 f"adjoint {t_fd / t_grad:.0f} x faster; max|FD - adjoint|/max|g| = {err:.1e}"))  # fmt: skip
    # full optimisations
    r = solve_tracking(TrackingProblem(plant, ctrl, ref), start=np.zeros(100))
    rows.append(
        (
            "optimisation, deterministic",
            r.seconds,
            f"{r.n_iterations} it, {r.n_evaluations} evals, J {r.initial_value:.2e} -> {r.value:.2e}",
        )
    )
    r = solve_tracking(pooled, start=np.zeros(100))
    rows.append(
        (
            "optimisation, J_var, tau random (target < 60 s)",
            r.seconds,
            f"{r.n_iterations} it, {r.n_evaluations} evals, J {r.initial_value:.2e} -> {r.value:.2e}",
        )
    )
    # Monte Carlo forward samples
    from hemkit.plants.rod_strain import _forward_task

    samples = [
        plant.replace(relaxation_time=v)
        for v in 0.07 * (1 + 0.1 * np.random.default_rng(0).standard_normal(16))
    ]
    u = ctrl.field(x)
    t_ms = best_of(lambda: map_tasks(_forward_task, [(p, ctrl.dt, u) for p in samples], "serial"), 2)
    t_mp = best_of(lambda: map_tasks(_forward_task, [(p, ctrl.dt, u) for p in samples]), 2)
    rows.append(("Monte Carlo, 16 forward runs, serial", t_ms, ""))
    rows.append(("Monte Carlo, 16 forward runs, thread pool", t_mp, f"speed-up {t_ms / t_mp:.2f}"))
    # GIL check that does not depend on idle cores: a Python loop keeps running beside a kernel call
    import threading

    done = threading.Event()

    def _work():
        map_tasks(_forward_task, [(samples[0], ctrl.dt, u)], "serial")
        done.set()

    th = threading.Thread(target=_work)
    th.start()
    spins = 0
    while not done.is_set():
        spins += 1
    th.join()
    rows.append(("GIL released by the kernels (Python loop spins meanwhile)", float("nan"), f"{spins} spins"))
    print(f"# load average during the run: {os.getloadavg()[0]:.1f} (the machine is shared; thread speed-ups "
          "need idle cores)")  # fmt: skip
    print(f"{'case':52s} {'seconds':>9s}  note")
    for name, sec, note in rows:
        print(f"{name:52s} {sec:9.3f}  {note}" if sec == sec else f"{name:52s} {'-':>9s}  {note}")


if __name__ == "__main__":
    main()
