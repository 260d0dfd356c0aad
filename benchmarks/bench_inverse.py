"""Inverse compensation: Table 3.2 and inverse speed next to the C reference.

1. Table 3.2: average forward calls per step and (inverse time)/(forward time) for
   M = 129, 257, 513, 1025 on the biased-minor-loop input (``hemkit.signals.biased_minor_loops``), 180-degree
   model, shifted table; the goal is time ratio / calls <= 1.2 and logarithmic growth in M.
2. Inverse steps per second for the 180-degree (polarization) and 90-degree (strain, E >= 0)
   inverses at 40x40 and 80x80 with M = 257, next to ``inv180_shift`` of the C reference
   measured in the same run (sine reference over the full range, 1000 steps per period, as
   the C kernel uses).

3. The streaming compensator (issue 27): ``InverseCompensator.step`` called from Python per
   sample, a numba loop calling ``stream_invert`` on the compensator's buffer, and the batch
   inverse (cold and warm-started bracket), 180-degree polarization and 90-degree strain.
4. The generated C library (``hemkit export-c``): ``step`` and ``invert_step`` timed by a C
   driver (gcc -O2 and -O3, -march=native -ffp-contract=off), next to hemkit's streaming paths and the
   C reference, all in this run.
5. Issue 27 item 3 (>= 1 MHz inverse at 40x40): the compensator with the one-step secant search
   (``search='tracking'``) against the warm bisection, from Python and from a numba loop, with
   the cost of one read-only evaluation pass and one state-writing pass measured in the same
   run (ns and cycles at the clock /proc/cpuinfo reports), the evaluations per step, and the
   bound they set: (evaluations x eval pass + commit pass) against the 1000 ns of 1 MHz.

Run: python benchmarks/bench_inverse.py [--rounds R] [--grids 80 40] [--sections 1 2 3 4 5]
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_of, c_reference, clock_mhz, machine  # noqa: E402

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


def _time_calls(make, targets, repeats=15, n=None) -> float:
    """Best wall time [s] of ``n`` (default ``short``) calls of ``make().step`` (fresh object, untimed)."""
    import time

    vals = targets[: n or short].tolist()
    make().step(vals[0])
    best = float("inf")
    for _ in range(repeats):
        step = make().step
        t0 = time.perf_counter()
        for v in vals:
            step(v)
        best = min(best, time.perf_counter() - t0)
    return best


#: samples per timed run of the per-call paths (short runs, many repeats: the minimum is the
#: run least disturbed by other load on a shared machine)
short = 2000


def _time_fresh(kernel, values, make_buffer, repeats=3) -> float:
    """Best wall time [s] of ``kernel(values, buf, out)`` with a fresh buffer (untimed) per run."""
    import time

    out = np.empty(values.size)
    kernel(values[:2], make_buffer(), out[:2])  # compile / load
    best = float("inf")
    for _ in range(repeats):
        buf = make_buffer()
        t0 = time.perf_counter()
        kernel(values, buf, out)
        best = min(best, time.perf_counter() - t0)
    return best


def _cases(grids, steps):
    k = np.arange(steps + 1)
    cases = []
    for n in grids:
        g = hk.GridParams(n, n)
        m180 = hk.Ferroelectric180.from_preset(grid=g, dt=1e-4, table="shifted")
        ref = m180.simulate(1e-4 * k, 2e6 * np.sin(2 * np.pi * k / 1000)).polarization
        cases.append(("180 polarization", n, m180, ref, "polarization"))
        m90 = hk.Ferroelectric90.from_preset(grid=g, dt=1e-4, table="shifted")
        ref90 = m90.simulate(1e-4 * k, 1e6 * (1 + np.sin(2 * np.pi * k / 1000))).strain
        cases.append(("90 strain (E >= 0)", n, m90, ref90, "strain"))
    return cases


def compensator(rounds: int, grids) -> None:
    from hemkit._kernels.realtime import stream_invert_run

    print("\n## 3. Streaming compensator, M = 257, warm-started bracket (median of alternating rounds; "
          f"per-call paths: best of 15 runs of {short} steps from a fresh compensator)")
    print("| inverse | grid | band | InverseCompensator.step µs | steps/s | numba loop µs | steps/s | "
          "batch cold µs | batch warm µs | C inv180 µs |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|")
    steps = 20_000
    cases = _cases(grids, steps)
    res = {(c[0], c[1]): {"py": [], "nb": [], "cold": [], "warm": []} for c in cases}
    theirs = {n: [] for n in grids}
    for _ in range(rounds):
        ref_c = c_reference([(n, n) for n in grids], ["inv180_shift"], seconds=0.3, repeats=3)
        for n in grids:
            if (n, n, "inv180_shift") in ref_c:
                theirs[n].append(ref_c[(n, n, "inv180_shift")] / 1e3)
        for name, n, m, ref, out in cases:
            t = m.dt * np.arange(ref.size)
            new = lambda m=m, out=out: hk.InverseCompensator(  # noqa: E731
                m, initial_state="poled", output=out, warm_start=True)
            r = res[(name, n)]
            r["py"].append(_time_calls(new, ref[1:]) / short * 1e6)
            fresh = lambda new=new: new().buffer  # noqa: E731
            r["nb"].append(_time_fresh(stream_invert_run, ref[1 : short + 1], fresh, 15) / short * 1e6)
            hk.invert(m, t[:5], ref[:5], output=out)
            cold = best_of(lambda m=m, t=t, ref=ref, out=out: hk.invert(m, t, ref, output=out), 3)
            warm = best_of(lambda m=m, t=t, ref=ref, out=out: hk.invert(m, t, ref, output=out,
                                                                        warm_start=True), 3)  # fmt: skip
            r["cold"].append(cold / steps * 1e6)
            r["warm"].append(warm / steps * 1e6)
    for name, n, m, *_ in cases:
        r = {k: float(np.median(v)) for k, v in res[(name, n)].items()}
        c = f"{np.median(theirs[n]):.2f}" if theirs[n] else "n/a"
        print(f"| {name} | {n}x{n} | {m.table.uses_band} | {r['py']:.2f} | {1e6 / r['py']:,.0f} | "
              f"{r['nb']:.2f} | {1e6 / r['nb']:,.0f} | {r['cold']:.2f} | {r['warm']:.2f} | {c} |")
    print("(C inv180: cold bisection, 8 read-only evaluations + 1 update per step)")


def _pass_kernels():
    """numba loops timing one read-only evaluation pass and one state-writing pass on a buffer."""
    from hemkit._kernels import jit
    from hemkit._kernels.realtime import _evaluate, stream_step

    # hemkit's kernel options (NaN-safe fast math): ``_evaluate`` is inlined into the caller and
    # takes its flags; without reassociation its reduction runs scalar (~2x slower)
    @jit(cache=False)
    def eval_passes(levels, buf):
        acc = 0.0
        for k in range(levels.shape[0]):
            s1, s2 = _evaluate(buf, levels[k])
            acc += s1 + s2
        return acc

    @jit(cache=False)
    def step_passes(inputs, buf):
        acc = 0.0
        for k in range(inputs.shape[0]):
            acc += stream_step(inputs[k], buf)
        return acc

    return eval_passes, step_passes


def megahertz(rounds: int, grids) -> None:
    """Section 5: tracking vs warm-bisection compensator, per-pass costs and the 1 MHz bound."""
    import time

    from hemkit._kernels.realtime import I_CALLS, stream_invert_run, stream_track_run

    eval_passes, step_passes = _pass_kernels()
    mhz = clock_mhz()
    n_run = 500  # short runs, many repeats: on a shared machine the best is the least disturbed
    print("\n## 5. >= 1 MHz inverse (issue 27 item 3): one-step secant (search='tracking') vs warm "
          f"bisection, M = 257 (median of {rounds} rounds; each value best of 40 runs of {n_run} steps)")
    print(f"(clock as /proc/cpuinfo reports it: {mhz} MHz; AVX2 machine: 4 doubles per vector)" if mhz else
          "(clock not available)")
    print("| inverse | grid | search | evals/step | step() µs | steps/s | numba µs | steps/s | "
          "eval pass ns | commit pass ns | bound ns | bound steps/s |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    cases = _cases(grids, 4 * short)
    res = {}
    for _ in range(rounds):
        for name, n, m, ref, out in cases:
            sine = 2e6 * np.sin(2 * np.pi * np.arange(n_run) / 1000)
            lev = m.table.inputs.quantize(sine)[0]
            u_fwd = m.table.inputs.levels[lev]
            for search in ("bisection", "tracking"):
                new = lambda m=m, out=out, search=search: hk.InverseCompensator(  # noqa: E731
                    m, initial_state="poled", output=out, warm_start=True, search=search)
                r = res.setdefault((name, n, search), {"py": [], "nb": [], "ev": [], "cm": [], "calls": []})
                r["py"].append(_time_calls(new, ref[1:], 40, n_run) / n_run * 1e6)
                fresh = lambda new=new: new().buffer  # noqa: E731
                run = stream_track_run if search == "tracking" else stream_invert_run
                r["nb"].append(_time_fresh(run, ref[1 : n_run + 1], fresh, 40) / n_run * 1e6)
                comp = new()
                calls = []
                for v in ref[1 : n_run + 1].tolist():
                    comp.step(v)
                    calls.append(comp.buffer[I_CALLS])
                r["calls"].append(float(np.mean(calls)))
                buf = new().buffer
                eval_passes(lev[:2], buf)
                step_passes(u_fwd[:2], buf)
                best_e = best_s = float("inf")
                for _ in range(40):
                    t0 = time.perf_counter()
                    eval_passes(lev, buf)
                    best_e = min(best_e, time.perf_counter() - t0)
                    t0 = time.perf_counter()
                    step_passes(u_fwd, buf)
                    best_s = min(best_s, time.perf_counter() - t0)
                r["ev"].append(best_e / n_run * 1e9)
                r["cm"].append(best_s / n_run * 1e9)
    for (name, n, search), r in res.items():
        v = {k: float(np.median(x)) for k, x in r.items()}
        bound = v["calls"] * v["ev"] + v["cm"]
        print(f"| {name} | {n}x{n} | {search} | {v['calls']:.2f} | {v['py']:.2f} | {1e6 / v['py']:,.0f} | "
              f"{v['nb']:.2f} | {1e6 / v['nb']:,.0f} | {v['ev']:.0f} | {v['cm']:.0f} | {bound:.0f} | "
              f"{1e9 / bound:,.0f} |")
    if mhz:
        for (name, n, search), r in res.items():
            if search != "tracking":
                continue
            v = {k: float(np.median(x)) for k, x in r.items()}
            cells = n * n
            cyc_e = v["ev"] * mhz / 1e3
            cyc_c = v["cm"] * mhz / 1e3
            need = mhz / (v["calls"] + 1) / cells
            print(f"- {name} {n}x{n}: eval pass {cyc_e:.0f} cycles ({cyc_e / cells:.2f}/cell), commit pass "
                  f"{cyc_c:.0f} cycles ({cyc_c / cells:.2f}/cell); 1 MHz needs {v['calls']:.2f} x eval + "
                  f"commit <= {mhz:.0f} cycles, i.e. <= {need:.2f} cycles/cell/pass")
    print("(bound = evals/step x eval pass + commit pass, the kernel work of one compensator step "
          "without the search logic and call; 'numba' = stream_invert / stream_track in a compiled loop)")


_DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "hem.h"
static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}
int main(int argc, char **argv) {
    static hem_state st;
    int n = atoi(argv[1]), reps = atoi(argv[2]), inverse = argv[3][0] == 'i';
    double *v = malloc(sizeof(double) * n), best = 1e30, sink = 0;
    for (int i = 0; i < n; i++) if (scanf("%lf", v + i) != 1) return 1;
    for (int r = 0; r < reps; r++) {
        hem_init(&st);
        double t0 = now();
        if (inverse) for (int i = 0; i < n; i++) sink += hem_invert_step(&st, v[i]);
        else for (int i = 0; i < n; i++) sink += hem_step(&st, v[i]);
        double dt = now() - t0;
        if (dt < best) best = dt;
    }
    printf("%.3f %g\n", best / n * 1e9, sink);
    return 0;
}
"""


def generated_c(rounds: int, grids) -> None:
    import shutil
    import subprocess
    import tempfile
    from pathlib import Path

    from hemkit._kernels.realtime import stream_invert_run, stream_run
    from hemkit.codegen import export_c, generate_c

    cc = shutil.which("gcc") or shutil.which("cc")
    print("\n## 4. Generated C (hemkit export-c) vs hemkit, same run (ns/step, median of rounds)")
    if cc is None:
        print("(no C compiler)")
        return
    print("(C: gcc -std=c99 -O2 or -O3 -march=native -ffp-contract=off; numba: stream loops, fresh buffer)")
    print("| model | grid | band | opt | C step | numba stream_step loop | C step / numba | C invert_step | "
          "numba stream_invert loop | C invert / numba | const data B |")
    print("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|")
    steps = 20_000
    opts = ("-O2", "-O3")
    for name, n, m, ref, out in _cases(grids, steps):
        k = np.arange(steps + 1)
        wave = np.sin(2 * np.pi * k / 1000)
        u = 2e6 * wave if out == "polarization" else 1e6 * (1 + wave)
        with tempfile.TemporaryDirectory() as d:
            comp = hk.InverseCompensator(m, initial_state="poled", output=out, warm_start=True)
            export_c(comp, d)
            nbytes = generate_c(comp).table_bytes
            Path(d, "bench.c").write_text(_DRIVER)
            for o in opts:
                cmd = [cc, "-std=c99", o, "-march=native", "-ffp-contract=off", "bench.c", "hem.c", "-lm"]
                subprocess.run([*cmd, "-o", f"bench{o}"], cwd=d, check=True)
            fwd_in = "\n".join(repr(float(v)) for v in u[1:])
            inv_in = "\n".join(repr(float(v)) for v in ref[1:])
            res = {"ns": [], "ni": [], **{f"{key}{o}": [] for key in ("cs", "ci") for o in opts}}
            for _ in range(rounds):
                for o in opts:
                    for key, text, mode in (("cs", fwd_in, "s"), ("ci", inv_in, "i")):
                        cmd = ["taskset", "-c", "0", f"./bench{o}", str(steps), "5", mode]
                        r = subprocess.run(cmd, cwd=d, input=text, capture_output=True, text=True, check=True)
                        res[f"{key}{o}"].append(float(r.stdout.split()[0]))
                fresh = lambda m=m: hk.TableStepper(m, "poled").buffer  # noqa: E731
                res["ns"].append(_time_fresh(stream_run, u[1:], fresh, 5) / steps * 1e9)
                fresh_inv = lambda m=m, out=out: hk.InverseCompensator(  # noqa: E731
                    m, initial_state="poled", output=out, warm_start=True).buffer
                res["ni"].append(_time_fresh(stream_invert_run, ref[1:], fresh_inv, 5) / steps * 1e9)
        r = {k2: float(np.median(v)) for k2, v in res.items()}
        for o in opts:
            cs, ci = r[f"cs{o}"], r[f"ci{o}"]
            print(f"| {name} | {n}x{n} | {m.table.uses_band} | {o} | {cs:.0f} | {r['ns']:.0f} | "
                  f"{cs / r['ns']:.2f} | {ci:.0f} | {r['ni']:.0f} | {ci / r['ni']:.2f} | {nbytes:,} |")


def main() -> None:
    import warnings

    # small uniform table grids truncate nu_I (a HemkitWarning); that changes outputs, not speed
    warnings.filterwarnings("ignore", "the grid carries only")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--grids", type=int, nargs="+", default=[80, 40], help="grids for Table 3.2")
    ap.add_argument("--sections", type=int, nargs="+", default=[1, 2, 3, 4], help="sections to run")
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    print(f"# machine: {machine()}; pinned to core 0 like the C reference")
    print(f"# warmup: {hk.warmup():.2f} s")
    if 1 in args.sections:
        for g in args.grids:
            table_3_2(g, max(args.rounds, 5))
    if 2 in args.sections:
        speed(args.rounds)
    if 3 in args.sections:
        compensator(args.rounds, [40, 80])
    if 4 in args.sections:
        generated_c(args.rounds, [40, 80])
    if 5 in args.sections:
        megahertz(args.rounds, [40])


if __name__ == "__main__":
    main()
