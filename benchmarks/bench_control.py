"""Closed-loop speed: the seed's sec. 4.4 case in the compiled loop, next to the open-loop inverse.

The seed's case: 90-degree PZT model on the published 80 x 80 grid, 5000 plant steps of 0.1 ms,
control (and the inverse, on its own model with step 1 ms) every 10 steps, sliding mode law
(4.13), implicit coupling solved by fixed-point iteration. Target: < 0.1 s after compilation.

Rows: compiled implicit (fixed point) and explicit, each with the inverse's warm start off (cold
bisection), 'window' (c - 1, c + 1 first), 'centre' (c, then its neighbour, then bisection) and
'secant' (the default: c, then secant steps with the remembered slope), the open-loop inverse on
the same steps (invert every 10 steps, hold, step the plant: no controller, no iteration), the
plant forward alone (the open-loop simulate the 1.5x target refers to), and the Python loop (any
controller) on a shorter run. Grid passes = plant steps + read-only table evaluations (memoised
levels not counted) + one inverse commit per update; the work model is grid passes x the C
reference's ``fwd90_shift`` ns/step measured in the same run (wall time). The runs are timed interleaved
(one of each per round, min over the rounds), so a load change hits all rows alike.

Each row reports the min wall time and the min CPU time of the thread (``time.thread_time``: on a
loaded machine the wall time includes waits for the core, the CPU time does not). Cost model
(printed last): a least-squares fit per coupling over the four closed-loop rows of
CPU time = T0 + c_eval x (read-only evaluations) gives the marginal cost of an update's evaluation
and, with T0 - (forward time), the fixed cost of an update (commit, controller, the cache misses
of switching between the plant's and the inverse's tables); from them, the evaluations per update
that the 1.5x target allows.

Run: python benchmarks/bench_control.py [--grid 80] [--repeats 5]
"""

from __future__ import annotations

import os
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_of, c_reference, closed_loop_run_setup  # noqa: E402

import hemkit as hk  # noqa: E402
from hemkit._kernels import closedloop as _k  # noqa: E402
from hemkit.loops.sliding_mode import KernelPlan, build_sliding_mode_models, simulate_closed_loop  # noqa: E402


def main() -> None:
    args = closed_loop_run_setup(__doc__)
    n = args.grid
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        t0 = time.perf_counter()
        plant, inv, rod = build_sliding_mode_models(grid=hk.GridParams(n, n), dt=1e-4, control_every=10)
        dt_build = time.perf_counter() - t0
        print(f"# model + table build (plant h = 0.1 ms, inverse 1 ms), {n}x{n}: {dt_build:.2f} s")
    t = 1e-4 * np.arange(5000)
    w = 20 * np.pi
    yd = 1e-4 * np.sin(w * t) + 3e-4
    dyd = 1e-4 * w * np.cos(w * t)

    def ctrl():
        return hk.SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.56184)

    def closed(coupling="implicit", engine="auto", steps=t.size, warm="secant"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", hk.HemkitWarning)
            return simulate_closed_loop(plant, rod, ctrl(), t[:steps], yd[:steps],
                                        reference_derivative=dyd[:steps], inverse_model=inv,
                                        coupling=coupling, engine=engine, warm_start=warm)  # fmt: skip

    warms = ("off", "window", "centre", "secant")
    runs = {(c, w): closed(c, warm=w) for c in ("implicit", "explicit") for w in warms}
    r_imp = runs["implicit", "secant"]
    for (c, w), r in runs.items():  # every warm start finds the cold search's levels
        same = all(np.array_equal(getattr(r, a), getattr(runs[c, "off"], a), equal_nan=True)
                   for a in ("outputs", "field", "control", "iterations", "flags"))  # fmt: skip
        if not same:
            print(f"# WARNING: {c}, warm start {w!r} differs from the cold search")
    targets = np.ascontiguousarray(np.nan_to_num(r_imp.control, nan=r_imp.control[1]))
    pp, ip = KernelPlan(plant), KernelPlan(inv)
    out = np.empty(t.size)
    n_upd = int(r_imp.update.sum())
    ol_passes = {}

    def open_loop(warm=_k.WARM_SECANT):
        xp = plant.initial_state("poled").fractions
        xi = inv.initial_state("poled").fractions
        plant_t = (pp.offsets, pp.coefficients, xp[0].reshape(-1), xp[1].reshape(-1), pp.weights, pp.kc,
                   pp.mc, pp.u_min, pp.step, pp.n_full, pp.rounding)  # fmt: skip
        inverse_t = (ip.offsets, ip.coefficients, xi[0].reshape(-1), xi[1].reshape(-1), ip.weights, ip.kc,
                     ip.mc, ip.u_min, ip.step, ip.n_full, ip.rounding, ip.lev0, ip.m)  # fmt: skip
        ol_passes[warm] = _k.open_loop_inverse90(targets, 10, plant_t, inverse_t, True, warm, out)

    open_loop()
    field = np.ascontiguousarray(r_imp.field)
    ol_name = "open-loop inverse, same steps, warm start 'secant'"
    fwd_name = "plant forward only (open-loop simulate, 5000 steps)"
    jobs = {f"closed loop, {c}, warm start {w!r}": (lambda c=c, w=w: closed(c, warm=w))
            for c in ("implicit", "explicit") for w in warms}  # fmt: skip
    jobs[ol_name] = open_loop
    jobs[fwd_name] = lambda: plant.simulate(t, field, "poled")
    wall = dict.fromkeys(jobs, float("inf"))
    cpu = dict.fromkeys(jobs, float("inf"))
    for _ in range(args.repeats):  # interleaved rounds: min per row, of the wall and the thread's CPU time
        for name, fn in jobs.items():
            w0, c0 = time.perf_counter(), time.thread_time()
            fn()
            cpu[name] = min(cpu[name], time.thread_time() - c0)
            wall[name] = min(wall[name], time.perf_counter() - w0)
    timings = {}
    for c, w in runs:
        name = f"closed loop, {c}, warm start {w!r}"
        timings[name] = (wall[name], runs[c, w])
    timings[ol_name] = (wall[ol_name], None)
    t_fwd = wall[fwd_name]
    timings[fwd_name] = (t_fwd, None)
    n_py = 500
    # best of 2: the first call compiles the Python engine's per-step numba helpers (190x the compiled
    # loop on an empty cache against 41x warm, this round's two runs)
    t_py = best_of(lambda: closed(engine="python", steps=n_py), 2)
    ref = c_reference([(n, n)], ["fwd90_shift"], seconds=0.3, repeats=3)
    c_ns = ref.get((n, n, "fwd90_shift"))
    print(f"# C reference fwd90_shift {n}x{n}: " + (f"{c_ns:.0f} ns/step" if c_ns else "not available"))
    print(f"# {n_upd} control updates; grid passes = plant steps + read-only evaluations (plant and inverse, "
          "memoised levels not counted) + one inverse commit per update")  # fmt: skip
    print()
    print("| run | time [ms] | CPU [ms] | grid passes | evaluations/update | iterations/update | "
          "C work model [ms] | ratio to C model | x open-loop simulate | x open-loop simulate, CPU |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, (sec, r) in timings.items():
        if r is not None:
            ev = int(r.evaluations.sum())
            its = f"{r.iteration_stats()['mean']:.2f}"
            passes, per = t.size - 1 + ev + n_upd, f"{ev / n_upd:.2f}"
        elif name.startswith("open"):
            ev = int(ol_passes[_k.WARM_SECANT])
            passes, per, its = t.size - 1 + ev + n_upd, f"{ev / n_upd:.2f}", "-"
        else:
            passes, per, its = t.size - 1, "-", "-"
        model = passes * c_ns * 1e-6 if c_ns else float("nan")
        print(f"| {name} | {sec * 1e3:.1f} | {cpu[name] * 1e3:.1f} | {passes} | {per} | {its} | "
              f"{model:.1f} | {sec * 1e3 / model:.2f} | {sec / t_fwd:.2f} | "
              f"{cpu[name] / cpu[fwd_name]:.2f} |")  # fmt: skip
    target = timings["closed loop, implicit, warm start 'secant'"][0]
    per_step = t_py / target * t.size / n_py
    print(f"| Python loop (any controller), {n_py} steps | {t_py * 1e3:.0f} | | | | | | | "
          f"{per_step:.0f}x the compiled loop per step | |")  # fmt: skip
    ev = int(r_imp.evaluations.sum())
    bound = (t.size - 1 + ev + n_upd) / (t.size - 1)
    print()
    ratio = target / t_fwd
    print(f"seed case (5000 steps, {n}x{n}, inverse every 10 steps): {target * 1e3:.1f} ms "
          f"({'meets' if target < 0.1 else 'MISSES'} the < 0.1 s target); {ratio:.2f}x an open-loop "
          f"simulate of the same length ({'meets' if ratio <= 1.5 else 'MISSES'} the <= 1.5x target); "
          f"{target / timings[ol_name][0]:.2f}x the open-loop inverse on the same steps")  # fmt: skip
    for c in ("implicit", "explicit"):
        r_cpu = cpu[f"closed loop, {c}, warm start 'secant'"] / cpu[fwd_name]
        print(f"in CPU time (the thread's, immune to preemption on a loaded machine), {c}: {r_cpu:.2f}x an "
              f"open-loop simulate ({'meets' if r_cpu <= 1.5 else 'MISSES'} the <= 1.5x target)")  # fmt: skip
    print(f"bound at equal cost per grid pass: (plant steps + evaluations + commits) / plant steps = "
          f"{bound:.3f}x ({ev / n_upd:.2f} evaluations + 1 commit per {t.size // n_upd} plant steps)")
    cpu_rows = {name: (cpu[name], r) for name, (sec, r) in timings.items()}
    _cost_model(cpu_rows, cpu[fwd_name], t.size - 1, n_upd)


def _cost_model(timings, t_fwd, n_steps, n_upd):
    """Fit CPU time = T0 + c_eval x evaluations over the closed-loop rows; print what 1.5x allows."""
    rows = [(sec, int(r.evaluations.sum()), name) for name, (sec, r) in timings.items() if r is not None]
    for coupling in ("implicit", "explicit"):
        sel = [(sec, ev) for sec, ev, name in rows if f", {coupling}," in name]
        sec, ev = np.array(sel).T
        c_eval, t0 = np.polyfit(ev, sec, 1)
        fixed = (t0 - t_fwd) / n_upd
        allowed = (0.5 * t_fwd - (t0 - t_fwd)) / (c_eval * n_upd)
        print(f"cost model (CPU), {coupling}: forward pass {t_fwd / n_steps * 1e6:.1f} us; marginal "
              f"evaluation {c_eval * 1e6:.1f} us ({c_eval * n_steps / t_fwd:.2f} forward passes); fixed cost "
              f"per update {fixed * 1e6:.1f} us ({fixed * n_steps / t_fwd:.2f} forward passes); 1.5x allows "
              f"{allowed:.2f} evaluations per update (secant: {ev[-1] / n_upd:.2f})")  # fmt: skip

if __name__ == "__main__":
    main()
