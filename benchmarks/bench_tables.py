"""Table-driven kernels against the C reference, streaming overhead, tables, O(N_c).

Prints, for the machine it runs on:
1. ns/step of ``simulate`` for the shifted-table 180/90 forward step at 40x40 and 80x80
   (K = 257 levels on [-2, 2] MV/m, sine input of 1000 steps per period, as the C kernel)
   next to ``fwd180_shift`` / ``fwd90_shift`` of benchmarks/refkernel measured in this run;
1b. the exact active-band step against the dense step and C, per active fraction (table band
   and cells that change in any bit), with a sine and a held input (creep); the auto choice;
2. per-call cost of the streaming paths (TableStepper.step, a numba loop calling stream_step,
   model.step) and their overhead over the batch kernel;
3. build time and bytes of every table layout;
4. the Table 2.3 study: O(N_I N_c) slow-input rule vs the O(N_c) threshold algorithm;
1c. (not in the default set) held and slowly varying inputs: the state-based skip
    (band='settle') against the band, the dense step and C (same run), with the fraction of
    cells it updates.
1d. (not in the default set) proportionality of the band step: band and dense ns/step on sines
    of several amplitudes (different active fractions), with the per-row cost that the
    difference implies, (band - active x dense) / N_I, in ns and cycles.
2b. (not in the default set) the per-call path taken apart on a 4x8 grid, where the step itself
    costs ~0.1 µs: numba loop of stream_step, bare compiled entry point (float / tuple return),
    TableStepper.step and InverseCompensator.step (tracking search), best of 30 runs.

Run: python benchmarks/bench_tables.py [--quick] [--rounds R] [--sections 1 1b 1c 1d 2 2b 3 4]
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_of, c_reference, clock_mhz, machine  # noqa: E402

import hemkit as hk  # noqa: E402
from hemkit.reproduce.ch2 import TABLE_2_3_SIZES, time_slow_input  # noqa: E402
from hemkit.tables import QuantizedInputs, build_table, table_grid_params  # noqa: E402

Q = QuantizedInputs(-2e6, 2e6, 257)


def forward_table(quick: bool, rounds: int) -> None:
    """Alternate C-reference and hemkit measurements ``rounds`` times; report medians."""
    grids = [(40, 40), (80, 80)]
    print("\n## 1. Shifted-table forward step (simulate), K = 257")
    print(f"(median of {rounds} alternating rounds; each hemkit value is the best of 5 runs)")
    print("| model | grid | table bytes | hemkit ns/step | C ref ns/step | ratio |")
    print("|---|---|---:|---:|---:|---:|")
    cases = []
    for n, _ in grids:
        for cls, kern in ((hk.Ferroelectric180, "fwd180_shift"), (hk.Ferroelectric90, "fwd90_shift")):
            m = cls.from_preset(grid=hk.GridParams(n, n), dt=1e-4, table="shifted", input_set=Q)
            steps = (50_000 if n == 40 else 20_000) // (5 if quick else 1)
            t = 1e-4 * np.arange(steps + 1)
            u = 2e6 * np.sin(2 * np.pi * np.arange(steps + 1) / 1000)
            m.simulate(t[:3], u[:3])
            cases.append((cls.__name__, n, kern, m, t, u, steps))
    ours = {c[:2]: [] for c in cases}
    theirs = {c[:2]: [] for c in cases}
    for _ in range(rounds):
        ref = c_reference(grids, ["fwd180_shift", "fwd90_shift"], seconds=0.3, repeats=3)
        for name, n, kern, m, t, u, steps in cases:
            ours[(name, n)].append(best_of(lambda m=m, t=t, u=u: m.simulate(t, u)) / steps * 1e9)
            if (n, n, kern) in ref:
                theirs[(name, n)].append(ref[(n, n, kern)])
    for name, n, _, m, *_ in cases:
        ns = float(np.median(ours[(name, n)]))
        c = float(np.median(theirs[(name, n)])) if theirs[(name, n)] else None
        ratio = f"{ns / c:.2f}x" if c else "n/a"
        cs = f"{c:.0f}" if c else "n/a"
        print(f"| {name} | {n}x{n} | {m.table.nbytes:,} | {ns:.0f} | {cs} | {ratio} |")


def _state_active(m, u, n_from, n_to) -> float:
    """Mean fraction of cells whose state changes in any bit per step over u[n_from:n_to]."""
    s = hk.TableStepper(m, "poled")
    for v in u[1:n_from]:
        s.step(v)
    prev = s.snapshot().fractions.copy()
    frac = []
    for v in u[n_from:n_to]:
        s.step(v)
        cur = s.snapshot().fractions
        frac.append(float(np.mean(cur != prev)))
        prev = cur
    return float(np.mean(frac))


def band_table(quick: bool, rounds: int) -> None:
    """Dense vs active-band 180-degree step, 90-degree auto choice, creep; C in the same run."""
    print("\n## 1b. Active band (exact) vs dense step, K = 257; C fwd180/fwd90_shift in the same run")
    print(f"(median of {rounds} alternating rounds; hemkit values best of 5 runs; 'table active' = mean "
          "band fraction of the levels visited, 'state active' = cells whose state changes in any bit)")
    print("| model | grid | input | auto uses band | table active | state active | dense ns | band ns | "
          "C ns | dense/C | band/C | band/dense |")
    print("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    grids = [(40, 40), (80, 80)]
    cases = []
    for n, _ in grids:
        for cls, kern in ((hk.Ferroelectric180, "fwd180_shift"), (hk.Ferroelectric90, "fwd90_shift")):
            m = cls.from_preset(grid=hk.GridParams(n, n), dt=1e-4, table="shifted", input_set=Q)
            steps = (20_000 if n == 40 else 8_000) // (4 if quick else 1)
            t = 1e-4 * np.arange(steps + 1)
            sine = 2e6 * np.sin(2 * np.pi * np.arange(steps + 1) / 1000)
            held = sine.copy()
            held[1000:] = 1.5e6  # one period, then held: creep towards the level's fixed point
            for label, u in (("sine", sine), ("held", held)):
                if cls is hk.Ferroelectric90 and label == "held":
                    continue
                cases.append((cls.__name__, n, kern, m, t, u, steps, label))
    res = {c[:2] + (c[-1],): {"dense": [], "band": [], "c": []} for c in cases}
    auto = {c[:2] + (c[-1],): c[3].table.uses_band for c in cases}
    tabs = {id(c[3]): c[3].table for c in cases}
    for _ in range(rounds):
        ref = c_reference(grids, ["fwd180_shift", "fwd90_shift"], seconds=0.3, repeats=3)
        for name, n, kern, m, t, u, steps, label in cases:
            key = (name, n, label)
            for mode in ("dense", "band"):
                if mode == "band" and not tabs[id(m)].with_band("on").uses_band:
                    continue
                m.table = tabs[id(m)].with_band("off" if mode == "dense" else "on")
                m.simulate(t[:3], u[:3])
                res[key][mode].append(best_of(lambda m=m, t=t, u=u: m.simulate(t, u)) / steps * 1e9)
            m.table = tabs[id(m)]
            if (n, n, kern) in ref:
                res[key]["c"].append(ref[(n, n, kern)])
    for name, n, _kern, m, _t, u, _steps, label in cases:
        key = (name, n, label)
        r = {k: (float(np.median(v)) if v else None) for k, v in res[key].items()}
        tab = tabs[id(m)]
        lev, _ = tab.inputs.quantize(u[1:])
        t_act = float(tab.level_active[lev].mean())
        s_act = _state_active(m, u, 1001, 2001) if n == 40 or not quick else float("nan")

        def f(v, fmt="{:.0f}"):
            return fmt.format(v) if v is not None else "n/a"

        ratio = lambda a, b: f"{a / b:.2f}x" if a and b else "n/a"  # noqa: E731
        print(f"| {name} | {n}x{n} | {label} | {auto[key]} | {t_act:.2f} | {s_act:.2f} | {f(r['dense'])} | "
              f"{f(r['band'])} | {f(r['c'])} | {ratio(r['dense'], r['c'])} | {ratio(r['band'], r['c'])} | "
              f"{ratio(r['band'], r['dense'])} |")


def settle_table(quick: bool, rounds: int) -> None:
    """Held and slow inputs: dense vs band vs state-based skip (band='settle'); C in the same run."""
    print("\n## 1c. Held / slow input: state-based skip (band='settle', exact) vs band and dense, K = 257; "
          "C fwd180_shift in the same run")
    print(f"(median of {rounds} alternating rounds, hemkit values best of 5 runs; 'updated' = cells the "
          "settle loop updates per step / N_I N_c, 'band' = mean table band of the levels visited)")
    print("| grid | input | band | updated | dense ns | band ns | settle ns | C ns | settle/dense | "
          "settle/C | settle/band |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    from hemkit._kernels import ferro180 as k

    grids = [(40, 40), (80, 80)]
    cases = []
    for n, _ in grids:
        m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(n, n), dt=1e-4, table="shifted", input_set=Q)
        steps = (20_000 if n == 40 else 8_000) // (4 if quick else 1)
        i = np.arange(steps + 1)
        held = 2e6 * np.sin(2 * np.pi * i / 1000)
        held[1000:] = 1.5e6  # one period, then held (creep)
        slow = 2e6 * np.sin(2 * np.pi * i / 20_000)  # a slow sine: each level held ~12 steps
        for label, u in (("held", held), ("slow sine", slow)):
            cases.append((n, m, 1e-4 * i, u, steps, label))
    res = {(c[0], c[-1]): {"dense": [], "band": [], "settle": [], "c": []} for c in cases}
    tabs = {id(c[1]): c[1].table for c in cases}
    for _ in range(rounds):
        ref = c_reference(grids, ["fwd180_shift"], seconds=0.3, repeats=3)
        for n, m, t, u, steps, label in cases:
            for mode in ("dense", "band", "settle"):
                m.table = tabs[id(m)].with_band({"dense": "off", "band": "on", "settle": "settle"}[mode])
                m.simulate(t[:3], u[:3])
                res[(n, label)][mode].append(best_of(lambda m=m, t=t, u=u: m.simulate(t, u)) / steps * 1e9)
            m.table = tabs[id(m)]
            if (n, n, "fwd180_shift") in ref:
                res[(n, label)]["c"].append(ref[(n, n, "fwd180_shift")])
    for n, m, _t, u, steps, label in cases:
        tab = tabs[id(m)]
        q = tab.inputs
        x = m.initial_state().fractions.reshape(-1).copy()
        lev, sums, work = np.empty(u.size, dtype=np.int64), np.empty(u.size), np.zeros(1, dtype=np.int64)
        k.evolve180_settle(u, q.minimum, q.inverse_step, q.n_levels, q.rounding_code, tab.offsets,
                           tab.coefficients[0], tab.coefficients[1], x, m._w, tab.band_lo, tab.band_hi, n,
                           lev, sums, work)  # fmt: skip
        upd = work[0] / (steps * x.size)
        band = float(tab.level_active[lev[1:]].mean())
        r = {kk: (float(np.median(v)) if v else None) for kk, v in res[(n, label)].items()}
        c = r["c"]
        cs = f"{c:.0f}" if c else "n/a"
        vs_c = f"{r['settle'] / c:.2f}x" if c else "n/a"
        print(f"| {n}x{n} | {label} | {band:.2f} | {upd:.3f} | {r['dense']:.0f} | {r['band']:.0f} | "
              f"{r['settle']:.0f} | {cs} | {r['settle'] / r['dense']:.2f}x | {vs_c} | "
              f"{r['settle'] / r['band']:.2f}x |")


def band_proportionality(quick: bool, rounds: int) -> None:
    """Band vs dense step on sines of several amplitudes: time per step against the active fraction."""
    mhz = clock_mhz()
    print("\n## 1d. Band step vs active fraction (180-degree, K = 257, sine of 1000 steps per period)")
    print(f"(best of {10 * rounds} alternating runs of one period; 'active' = mean table band of the "
          f"levels visited; row cost = (band - active x dense) / N_I; clock {mhz} MHz from /proc/cpuinfo)")
    print("| grid | amplitude MV/m | active | dense ns | band ns | band/dense | row cost ns | "
          "row cost cycles |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for n in (40, 80):
        m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(n, n), dt=1e-4, table="shifted", input_set=Q)
        steps = 1000  # one period; short runs, many repeats: the best is the least disturbed
        for amp in (0.5e6, 1.0e6, 1.5e6, 2.0e6):
            _band_row(m, n, amp, steps, rounds, mhz)


def _band_row(m, n, amp, steps, rounds, mhz) -> None:
    from hemkit._kernels import ferro180 as k

    tab = m.table
    q = tab.inputs
    c = tab.coefficients
    u = amp * np.sin(2 * np.pi * np.arange(steps + 1) / 1000)
    lev, sums = np.empty(u.size, dtype=np.int64), np.empty(u.size)
    x0 = m.initial_state().fractions.reshape(-1).copy()
    a = (u, q.minimum, q.inverse_step, q.n_levels, q.rounding_code, tab.offsets, c[0], c[1])
    runs = {"dense": lambda x: k.evolve180_table(*a, x, m._w, lev, sums),
            "band": lambda x: k.evolve180_band(*a, x, m._w, tab.band_lo, tab.band_hi, n, lev, sums)}
    best = {}
    for _ in range(10 * rounds):
        for name, f in runs.items():
            x = x0.copy()
            best[name] = min(best.get(name, np.inf), best_of(lambda f=f, x=x: f(x), 1) / steps * 1e9)
    act = float(tab.level_active[lev[1:]].mean())
    row = (best["band"] - act * best["dense"]) / n
    cyc = f"{row * mhz / 1e3:.1f}" if mhz else "n/a"
    print(f"| {n}x{n} | {amp / 1e6:.1f} | {act:.2f} | {best['dense']:.0f} | {best['band']:.0f} | "
          f"{best['band'] / best['dense']:.2f}x | {row:.1f} | {cyc} |")


def call_path() -> None:
    """The per-call cost taken apart on a tiny grid (the step itself ~0.1 µs)."""
    print("\n## 2b. Per-call path on a 4x8 grid, ns per call (best of 30 runs of 2000 calls)")
    print("| model | numba loop (step) | entry point, float | entry point, tuple | TableStepper.step | "
          "overhead over numba loop | InverseCompensator.step (tracking) | its numba loop | overhead |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for cls in (hk.Ferroelectric180, hk.Ferroelectric90):
        _call_path_row(cls)
    print("(the Python loop itself costs ~30 ns per call; the entry point unboxes the buffer "
          "array and boxes the result)")


def _best_per_call(fn, reps=30) -> float:
    import time

    b = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        b = min(b, time.perf_counter() - t0)
    return b / 2000 * 1e9


def _call_path_row(cls) -> None:
    from hemkit._kernels import realtime as kr
    from hemkit.models.realtime import compiled_entry

    m = cls.from_preset(grid=hk.GridParams(4, 8), dt=1e-4, table="shifted")
    s = hk.TableStepper(m, "poled")
    buf = s.buffer
    vals = (1e5 * np.sin(np.arange(2000) / 50)).tolist()
    arr = np.array(vals)
    out = np.empty(2000)
    e1 = compiled_entry(kr.stream_step)
    e2 = compiled_entry(kr.stream_step2)
    kr.stream_run(arr, buf, out)
    loop = _best_per_call(lambda: kr.stream_run(arr, buf, out))
    ent1 = _best_per_call(lambda: [e1(v, buf) for v in vals])
    ent2 = _best_per_call(lambda: [e2(v, buf) for v in vals])
    step = s.step
    st = _best_per_call(lambda: [step(v) for v in vals])
    if cls is hk.Ferroelectric180:
        output, y = "polarization", out.copy()
    else:
        output, y = "strain", np.array([s.step(abs(v))[1] for v in vals])
    comp = hk.InverseCompensator(m, initial_state="poled", output=output, search="tracking")
    cbuf = comp.buffer
    ys = y.tolist()
    cstep = comp.step
    inv = _best_per_call(lambda: [cstep(v) for v in ys])
    inv_loop = _best_per_call(lambda: kr.stream_track_run(y, cbuf, out))
    print(f"| {cls.__name__} | {loop:.0f} | {ent1:.0f} | {ent2:.0f} | {st:.0f} | {st - loop:.0f} | "
          f"{inv:.0f} | {inv_loop:.0f} | {inv - inv_loop:.0f} |")


def streaming(quick: bool) -> None:
    from hemkit._kernels.realtime import stream_run  # a compiled loop calling stream_step

    print("\n## 2. Streaming step per call (shifted table, table's auto band choice)")
    print("| model | grid | batch ns/step | TableStepper.step ns/call | overhead ns | numba loop of "
          "stream_step ns/step | model.step µs/call |")
    print("|---|---|---:|---:|---:|---:|---:|")
    ab90 = {}
    for n in (40, 80):
        for cls in (hk.Ferroelectric180, hk.Ferroelectric90):
            m = cls.from_preset(grid=hk.GridParams(n, n), dt=1e-4, table="shifted", input_set=Q)
            # short runs, many repeats: the minimum is the run least disturbed by other load
            steps = 2_000
            reps = 10 if quick else 30
            u = 2e6 * np.sin(2 * np.pi * np.arange(steps + 1) / 1000)
            t = 1e-4 * np.arange(steps + 1)
            m.simulate(t[:3], u[:3])
            batch = best_of(lambda m=m, t=t, u=u: m.simulate(t, u), reps) / steps * 1e9
            s = hk.TableStepper(m)
            s.step(0.0)
            ul = u[1:].tolist()

            def run_stepper(s=s, ul=ul):
                step = s.step
                for v in ul:
                    step(v)

            per = best_of(run_stepper, reps) / steps * 1e9
            if s.buffer is not None and cls is hk.Ferroelectric90:
                # A/B, same run: the earlier per-call path (stream_step, then output 1 read back
                # from the buffer) against TableStepper's stream_step2 (one (P, strain) tuple)
                from hemkit._kernels.realtime import H_Y1, stream_step
                from hemkit.models.realtime import compiled_entry

                fn, buf = compiled_entry(stream_step), hk.TableStepper(m).buffer

                def run_old(fn=fn, buf=buf, ul=ul):
                    for v in ul:
                        y = fn(v, buf)
                        (y, buf[H_Y1])

                ab90[n] = (best_of(run_old, reps) / steps * 1e9, per)
            s2 = hk.TableStepper(m)
            out = np.empty(steps)
            stream_run(u[1:3], s2.buffer, out[:2])
            run_nb = lambda s2=s2, u=u, out=out: stream_run(u[1:], s2.buffer, out)  # noqa: E731
            in_numba = best_of(run_nb, reps) / steps * 1e9
            st = m.initial_state()
            m.step(0.0, st)
            k = 300

            def run_step(m=m, u=u, st=st, k=k):
                s_ = st
                for v in u[1 : k + 1]:
                    _, s_ = m.step(v, s_)

            slow = best_of(run_step, 3) / k * 1e6
            print(f"| {cls.__name__} | {n}x{n} | {batch:.0f} | {per:.0f} | {per - batch:.0f} | "
                  f"{in_numba:.0f} | {slow:.1f} |")
    for n, (old_ns, new_ns) in ab90.items():
        print(f"(90-degree {n}x{n}, same run: stream_step + buffer read {old_ns:.0f} ns/call, "
              f"TableStepper.step via stream_step2 {new_ns:.0f} ns/call)")


def layouts() -> None:
    print("\n## 3. Table build time and memory (K = 257 on [-2, 2] MV/m; interleaved L = 4 uses K = 1025)")
    print("| model | grid | layout | bytes | seed formula | build ms |")
    print("|---|---|---|---:|---:|---:|")
    from hemkit.tables import seed_table_bytes

    q4 = QuantizedInputs(-2e6, 2e6, 1025)
    for n in (40, 80):
        for cls, coefs in ((hk.Ferroelectric180, 2), (hk.Ferroelectric90, 6)):
            for layout, q, lmul in (("naive", Q, 1), ("shifted", Q, 1), ("interleaved", q4, 4)):
                grid = table_grid_params(hk.GridParams(n, n), q, lmul)
                m = cls.from_preset(grid=grid, dt=1e-4)
                build_table(m, q, layout, interleave=lmul)  # compile / warm
                tab = build_table(m, q, layout, interleave=lmul)
                formula = seed_table_bytes(layout, n, n, q.n_levels, lmul, coefs)
                print(
                    f"| {cls.__name__} | {n}x{n} | {layout} | {tab.nbytes:,} | {formula:,} | "
                    f"{tab.build_seconds * 1e3:.1f} |"
                )


def table_2_3(quick: bool) -> None:
    print("\n## 4. Slow-input rule: O(N_I N_c) grid vs O(N_c) thresholds (Table 2.3 layout)")
    print("| N_I | N_c | O(N_I N_c) µs/step | O(N_c) µs/step | speed-up |")
    print("|---:|---:|---:|---:|---:|")
    combos = TABLE_2_3_SIZES
    if quick:
        combos = ((80, 80), (320, 80), (80, 320), (2000, 2000))
    for ni, nc in combos:
        # a fresh generator per row (as reproduce ch2): every row times the same input realisation
        ts, tf = time_slow_input(ni, nc, np.random.default_rng(0))
        print(f"| {ni} | {nc} | {ts * 1e6:,.1f} | {tf * 1e6:,.2f} | {ts / tf:,.0f}x |")


def main() -> None:
    import warnings

    # small uniform table grids truncate nu_I (a HemkitWarning); that changes outputs, not speed
    warnings.filterwarnings("ignore", "the grid carries only")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs, smaller Table 2.3")
    ap.add_argument("--rounds", type=int, default=3, help="alternating C/hemkit rounds")
    ap.add_argument("--sections", nargs="+", default=["1", "1b", "2", "3", "4"], help="sections to run")
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})  # the C reference pins itself to core 0 (run.sh)
    print(f"# machine: {machine()}; pinned to core 0 like the C reference")
    print(f"# warmup (compile or load every kernel): {hk.warmup():.2f} s")
    sections = {"1": lambda: forward_table(args.quick, args.rounds),
                "1b": lambda: band_table(args.quick, args.rounds),
                "1c": lambda: settle_table(args.quick, args.rounds), "2": lambda: streaming(args.quick),
                "1d": lambda: band_proportionality(args.quick, args.rounds), "2b": call_path,
                "3": layouts, "4": lambda: table_2_3(args.quick)}  # fmt: skip
    for name in args.sections:
        sections[name]()


if __name__ == "__main__":
    main()
