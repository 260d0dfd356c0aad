"""Chapter 2 of the seed: the exact benchmark, the rate laws' outputs, Tables 2.2-2.3."""

from __future__ import annotations

import time

import numpy as np

from .. import exact as ex
from ..models import Ferroelectric90, Ferroelectric180, SlowInputFerroelectric180
from ..params import Ferro180Material, GridParams, load_preset
from ..tables import QuantizedInputs, build_table, seed_table_bytes, table_grid_params
from ._common import ReportItem, md_table, save_figure, write_csv

#: the exact benchmark's set-up (seed sec. 2.2.4): amplitude a, coercive field F_c, tau [s]
A, FC, TAU = 10.0, 5.0, 0.05


METHODS = ("implicit_euler", "bdf2", "bdf2_restart")
LABELS = {"implicit_euler": "implicit Euler", "bdf2": "BDF2", "bdf2_restart": "switching-aware BDF2"}


def _benchmark_run(period, n_per_period, method, n_cycles=3):
    grid = ex.benchmark_grid(201)
    m = Ferroelectric180(Ferro180Material(1.0, 1.0, TAU), None, grid, rates="athermal", method=method)
    t = np.linspace(0.0, n_cycles * period, n_cycles * n_per_period + 1)
    u = ex.triangle_wave(t, A, period)
    xe = ex.exact_periodic_fraction(t, grid.interaction_nodes, FC, A, period, TAU)
    exact = grid.interaction_weights @ xe
    num = m.simulate(t, u, initial_state=xe[:, 0][:, None]).integrals[0]
    return t, u, exact, num


def fig_2_2(out, fast):
    """Fig. 2.2: exact periodic solution vs implicit Euler and BDF2 (and the BDF2 variant)."""
    from ..plot import plot_benchmark_time

    runs = {m: _benchmark_run(0.1, 1000, m) for m in METHODS}
    t, _, exact, _ = runs["implicit_euler"]
    fig = plot_benchmark_time(t, exact, {LABELS[m]: r[3] for m, r in runs.items()},
                              "10 Hz triangle input, h = 1e-4 s")  # fmt: skip
    span = float(np.ptp(exact))
    errs = {m: float(np.abs(r[3] - exact).max()) for m, r in runs.items()}
    worst = max(errs.values()) / span
    verdict = (
        "as in the seed, every method follows the exact solution"
        if worst < 0.01
        else "unlike the seed, not every method follows the exact solution to 1 % of its range"
    )
    detail = ", ".join(f"{LABELS[m]} {e:.1e} ({100 * e / span:.2g} % of the range)" for m, e in errs.items())
    return ReportItem(
        "fig2_2",
        "Fig. 2.2 - exact periodic solution vs implicit Euler and BDF2",
        [save_figure(fig, out, "fig2_2_time_domain.png")],
        f"At 10 Hz with h = 1e-4 s {verdict}: max absolute error {detail}.",
    )


def _winners(study):
    """Method with the smallest mean error per (period, step), shape (n_periods, n_steps)."""
    stack = np.stack([study.mean_error[m] for m in study.methods])
    return np.array(study.methods)[stack.argmin(axis=0)]


#: observed orders closer than this count as "converges as fast"
ORDER_MARGIN = 0.1


def bdf2_vs_euler_sentence(freqs, order_euler, order_bdf2, error_euler, error_bdf2) -> str:
    """The seed's claim "BDF2 converges faster than implicit Euler", checked per frequency.

    ``order_*``: observed order of the mean relative error on the finest refinement, one per
    frequency; ``error_*``: mean relative error, shape (n_freq, n_steps). BDF2 converges
    faster at a frequency when its order exceeds implicit Euler's by more than
    :data:`ORDER_MARGIN`; the error comparison is reported at every step.
    """
    faster, other = [], []
    for f, oe, ob, ee, eb in zip(freqs, order_euler, order_bdf2, error_euler, error_bdf2, strict=True):
        ratio = np.asarray(ee, float) / np.asarray(eb, float)
        if (ratio > 1).all():
            err = f"its error {ratio.min():.2g}-{ratio.max():.2g}x smaller at every step"
        elif (ratio < 1).all():
            err = f"its error {1 / ratio.max():.2g}-{1 / ratio.min():.2g}x larger at every step"
        else:
            err = f"its error smaller at {int((ratio > 1).sum())} of {ratio.size} steps"
        desc = f"{f:g} Hz (order {ob:.2f} vs {oe:.2f}, {err})"
        (faster if ob > oe + ORDER_MARGIN else other).append(desc)
    why = (
        " (once a cell stops switching, BDF2's two-step formula keeps moving it by a third of the "
        "previous increment, and the kink after each threshold crossing costs O(h))"
    )
    if not other:
        return ("As the seed states, plain BDF2 converges faster than implicit Euler on the finest "
                "refinement at every frequency: " + "; ".join(faster) + ".")  # fmt: skip
    if not faster:
        return ("Unlike the seed's statement, plain BDF2 converges no faster than implicit Euler on the "
                "finest refinement at any frequency: " + "; ".join(other) + why + ".")  # fmt: skip
    return ("The seed's statement that plain BDF2 converges faster than implicit Euler holds on the "
            "finest refinement at " + "; at ".join(faster) + "; it does not at " + "; nor at ".join(other)
            + why + ".")  # fmt: skip


def fig_2_3(out, fast):
    """Fig. 2.3: relative error under step refinement, three methods."""
    from ..plot import plot_error_grid

    study = ex.run_benchmark_study(methods=METHODS)
    periods = study.periods
    panels = []
    for p in periods:
        row = []
        for m in METHODS:
            lines = {}
            for n in study.steps_per_period:
                t, _, exact, num = _benchmark_run(p, n, m)
                lines[f"h = 2T/{n}"] = (t[1:], np.abs(num - exact)[1:] / np.abs(exact[1:]))
            row.append(lines)
        panels.append(row)
    fig = plot_error_grid(panels, [f"{1 / p:g} Hz" for p in periods], [LABELS[m] for m in METHODS])
    orders = {m: study.observed_order(m, "mean") for m in METHODS}
    rows = []
    for m in study.methods:
        for i, p in enumerate(study.periods):
            for j, n in enumerate(study.steps_per_period):
                order = f"{orders[m][i, j - 1]:.2f}" if j else ""
                rows.append([m, p, f"2T/{n}", f"{study.max_error[m][i, j]:.3e}",
                             f"{study.mean_error[m][i, j]:.3e}", order])  # fmt: skip
    header = ["method", "period 2T [s]", "h", "max rel. error", "mean rel. error", "observed order"]

    def rng(m, j):
        o = orders[m][:, j]
        return f"{o.min():.2f}-{o.max():.2f}"

    seed_claim = bdf2_vs_euler_sentence(
        [1 / p for p in periods], orders["implicit_euler"][:, -1], orders["bdf2"][:, -1],
        study.mean_error["implicit_euler"], study.mean_error["bdf2"])  # fmt: skip
    win = _winners(study)
    steps = study.steps_per_period
    where = "; ".join(
        f"h = 2T/{n}: " + ", ".join(f"{1 / p:g} Hz {LABELS[win[i, j]]}" for i, p in enumerate(periods))
        for j, n in enumerate(steps)
    )
    ratio = study.mean_error["bdf2"][:, -1] / study.mean_error["bdf2_restart"][:, -1]
    sentence = (
        f"Observed orders of the mean relative error per tenfold refinement (first, second): implicit "
        f"Euler {rng('implicit_euler', 0)}, {rng('implicit_euler', 1)}; BDF2 {rng('bdf2', 0)}, "
        f"{rng('bdf2', 1)}; switching-aware BDF2 {rng('bdf2_restart', 0)}, {rng('bdf2_restart', 1)}. "
        f"{seed_claim} The switching-aware variant (method='bdf2_restart': "
        "each threshold crossing located inside its step, implicit-Euler sub-steps, one implicit-Euler "
        f"restart) is {ratio.min():.0f}-{ratio.max():.0f}x more accurate than BDF2 at h = 2T/{steps[-1]}. "
        f"Smallest mean error: {where}."
    )
    return ReportItem(
        "fig2_3",
        "Fig. 2.3 - relative error under step refinement",
        [
            save_figure(fig, out, "fig2_3_relative_error.png",
                        "Fig. 2.3: relative error of the benchmark under step refinement, three methods"),
            write_csv(out, "fig2_3_errors.csv", header, rows),
        ],
        sentence,
        md_table(header, rows),
    )


def fig_2_4(out, fast):
    """Fig. 2.4: implicit Euler at a fixed step, three frequencies."""
    from ..plot import plot_error_grid

    row, stats = [], []
    for p in (1.0, 0.1, 0.01):
        n = int(round(p / 1e-4))
        t, _, exact, num = _benchmark_run(p, n, "implicit_euler")
        rel = np.abs(num - exact)[1:] / np.abs(exact[1:])
        row.append({"implicit Euler": (t[1:], rel)})
        stats.append((1 / p, rel.min(), rel.max()))
    fig = plot_error_grid([row], ["h = 1e-4 s"], [f"{f:g} Hz" for f, *_ in stats], ylim=(1e-12, 1e0))
    s = ", ".join(f"{f:g} Hz [{lo:.1e}, {hi:.1e}]" for f, lo, hi in stats)
    maxima = [hi for *_, hi in stats]
    minima = [lo for _, lo, _ in stats]
    falls = all(b < a for a, b in zip(maxima, maxima[1:], strict=False))
    rises = all(b > a for a, b in zip(minima, minima[1:], strict=False))
    verdict = (
        "as in the seed, the maximum error falls as the frequency rises"
        if falls
        else "unlike the seed, the maximum error does not fall monotonically with frequency"
    )
    verdict += "; the minima rise" if rises else "; the minima do not rise monotonically"
    return ReportItem(
        "fig2_4",
        "Fig. 2.4 - implicit Euler error at a fixed step, three frequencies",
        [save_figure(fig, out, "fig2_4_fixed_step.png",
                     "Fig. 2.4: implicit Euler's relative error at the fixed step h = 1e-4 s")],  # fmt: skip
        f"Min and max relative error: {s}; {verdict}.",
    )


def fig_2_5(out, fast):
    """Fig. 2.5: the exact periodic loops at three frequencies."""
    from ..plot import plot_exact_loops

    grid = ex.benchmark_grid(201)
    panels, spans, switching = [], [], []
    for p in (1.0, 0.1, 0.01):
        t = np.linspace(0, p, 2001)
        s = grid.interaction_weights @ ex.exact_periodic_fraction(t, grid.interaction_nodes, FC, A, p, TAU)
        panels.append((f"{1 / p:g} Hz", ex.triangle_wave(t, A, p), s))
        spans.append(float(np.ptp(s)))
        # time per period that a cell at E_I = 0 spends beyond +F_c (switching up): (a - F_c) 2T / (2a)
        switching.append((A - FC) * p / (2 * A))
    fig = plot_exact_loops(panels)
    shrinks = all(b < a for a, b in zip(spans, spans[1:], strict=False))
    lag = ", ".join(f"{w / TAU:g} tau" for w in switching)
    verdict = "As in the seed, the loop shrinks as the frequency rises" if shrinks else (
        "Unlike the seed, the loop does not shrink monotonically with frequency")  # fmt: skip
    return ReportItem(
        "fig2_5",
        "Fig. 2.5 - exact periodic hysteresis at 1, 10, 100 Hz",
        [save_figure(fig, out, "fig2_5_exact_loops.png",
                     "Fig. 2.5: the benchmark's exact periodic loops (athermal 180° model)")],  # fmt: skip
        f"{verdict} (output span {spans[0]:.3f}, {spans[1]:.3f}, {spans[2]:.3f}). What sets it is "
        f"the time per period a cell spends beyond its threshold, (a - F_c) T / a for E_I = 0 (2T the "
        f"period): "
        f"{lag} at 1, 10, 100 Hz. Once it is small against tau = {TAU} s the cells cannot complete "
        "their switching; the period itself (1, 0.1, 0.01 s) is above tau at 10 Hz too.",
    )


def table_2_2(out, fast):
    """Table 2.2: look-up table sizes."""
    p180 = load_preset("pzt_180deg_smith2005")
    p90 = load_preset("pzt_90deg_smith2005")
    g = GridParams(40, 40)
    cases = [
        ("O(N_I N_c K)", "naive", QuantizedInputs(-1.98e6, 1.98e6, 100), 1, "40 kV/m"),
        ("O((N_I + K - 1) N_c)", "shifted", QuantizedInputs(-2.475e6, 2.475e6, 100), 1, "50 kV/m"),
        (
            "O((N_I + J - 1) N_c L)",
            "interleaved",
            QuantizedInputs(-2.49375e6, 2.49375e6, 400),
            4,
            "12.5 kV/m",
        ),
    ]
    rows, mem180, mem90 = [], [], []
    for label, layout, q, lmul, res in cases:
        grid = g if layout == "naive" else table_grid_params(g, q, lmul)
        b180 = build_table(
            Ferroelectric180.from_preset(p180, grid=grid, dt=1e-3), q, layout, interleave=lmul
        ).nbytes
        b90 = build_table(
            Ferroelectric90.from_preset(p90, grid=grid, dt=1e-3), q, layout, interleave=lmul
        ).nbytes
        if b180 != seed_table_bytes(layout, 40, 40, q.n_levels, lmul, 2):  # internal check
            raise RuntimeError(f"{layout} table size differs from the seed's formula")
        mem180.append(b180)
        mem90.append(b90)
        rows.append(
            [
                label,
                40,
                40,
                q.n_levels if lmul == 1 else "-",
                100 if lmul > 1 else "-",
                lmul if lmul > 1 else "-",
                res,
                _bytes(b180),
                _bytes(b90),
            ]
        )
    from ..plot import plot_table_memory

    fig = plot_table_memory([r[0] for r in rows], mem180, mem90)
    # a labelled decade above the tallest bar (the 90-degree naive table sat above the last label)
    fig.axes[0].set_ylim(top=10.0 ** np.ceil(np.log10(max(mem90) / 1024)))
    header = ["algorithm", "N_I", "N_c", "K", "J", "L", "resolution", "180°", "90°"]
    return ReportItem(
        "table2_2",
        "Table 2.2 - look-up table memory",
        [save_figure(fig, out, "table2_2_memory.png", "Table 2.2: look-up table memory by layout"),
         write_csv(out, "table2_2.csv", header, rows)],  # fmt: skip
        _table_2_2_sentence(mem180, mem90),
        md_table(header, rows),
    )


#: the seed's printed Table 2.2 entries (180-degree, 90-degree) per layout, in bytes as printed
SEED_TABLE_2_2 = (
    ("2.44 MB", 2.44 * 2**20, "7.32 MB", 7.32 * 2**20),
    ("86.9 KB", 86.9 * 2**10, "261 KB", 261 * 2**10),
    ("348 KB", 348 * 2**10, "1.081 MB", 1.081 * 2**20),
)


def _table_2_2_sentence(mem180, mem90) -> str:
    """Compare the measured bytes with the seed's entries (3 significant digits)."""
    same, differ = [], []
    for (p180, v180, p90, v90), b180, b90 in zip(SEED_TABLE_2_2, mem180, mem90, strict=True):
        for printed, value, got in ((p180, v180, b180), (p90, v90, b90)):
            (same if abs(got - value) <= 0.005 * value else differ).append((printed, got))
    text = f"Measured from the built tables: {len(same)} of {len(same) + len(differ)} entries match the seed"
    if differ:
        text += "; differing: " + ", ".join(
            f"printed {p} where the table holds {g:,} B = {_bytes(g)}" for p, g in differ
        )
        text += " (errata E4: digits transposed)"
    return text + ". The seed's MB/KB are MiB/KiB."


def _bytes(b: int) -> str:
    return f"{b / 2**20:.3g} MiB" if b >= 2**20 else f"{b / 2**10:.3g} KiB"


#: (N_I, N_c) of the seed's Table 2.3, and a quick subset
TABLE_2_3_SIZES = ((80, 80), (160, 80), (240, 80), (320, 80), (8000, 80), (80, 160), (80, 240),
                   (80, 320), (80, 8000), (8000, 8000))  # fmt: skip
TABLE_2_3_FAST = ((80, 80), (320, 80), (80, 320), (1000, 1000))

#: What ``--fast`` changes in this chapter (the report's banner).
FAST_CHANGES = ("Table 2.3 times 4 of its sizes (largest 1000 x 1000, not 8000 x 8000) for 0.02 s per "
                "rerun instead of 0.3 s; Figs. 2.2-2.5 and Table 2.2 are unchanged")


#: reruns of one timing must agree within this ratio (max / min) before a time is reported
TIMING_SPREAD = 1.2


def time_slow_input_spread(ni: int, nc: int, rng, preset=None, min_seconds: float = 0.2,
                           repeats: int = 5, max_doublings: int = 3):  # fmt: skip
    """Seconds per step over ``repeats`` reruns of the O(N_I N_c) rule and of the O(N_c) algorithm.

    Stationary random input with many nested minor loops (a mean-reverting AR(1) walk through
    tanh: a plain random walk drifts into saturation on long runs, where steps get cheaper, so
    the time per step would depend on the run length). Each algorithm runs enough steps to take
    about ``min_seconds`` (at least 5), measured after a short calibration run; the run is
    repeated ``repeats`` times, each rerun the best of three back-to-back runs (the machine is
    shared: a run that lost the CPU measures the load, not the code). While the reruns
    disagree by more than :data:`TIMING_SPREAD` (max / min), the number of steps doubles (at
    most ``max_doublings`` times). Returns two arrays of ``repeats`` seconds per step (slow
    rule, O(N_c) algorithm).

    Each algorithm draws its input from its own child of ``rng`` (``rng.spawn(2)``): the O(N_c)
    time depends on the input realisation (four realisations at N_c = 8000, timed interleaved
    in one process on the shared two-vCPU machine, read 174-226 µs/step in the same order in
    every round), and with one shared generator the O(N_c) input depended
    on how many steps the O(N_I N_c) run before it had drawn, so rows of equal N_c timed
    different inputs.
    """
    p = preset or load_preset("pzt_180deg_smith2005")
    grid = GridParams(nc, ni, rule="gauss4", interaction_rule="trapezoid")
    slow = Ferroelectric180(p.material, p.densities, grid, rates="athermal", method="slow_input")
    fast_m = SlowInputFerroelectric180(p.material, p.densities, n_coercive=nc)

    def field(n, gen):
        from scipy.signal import lfilter

        # AR(1), phi = 0.995: stationary std 1e5 / sqrt(1 - phi^2) = 1 MV/m, correlation ~200 steps
        x = lfilter([1.0], [1.0, -0.995], gen.normal(0.0, 1e5, n))
        return 2e6 * np.tanh(x / 2e6)

    def per_step(model, n_min, gen):
        probe = max(5, n_min)
        u = field(probe + 1, gen)
        model.simulate(np.arange(3.0), u[:3])  # compile / warm the caches
        t0 = time.perf_counter()
        model.simulate(np.arange(probe + 1.0), u, "depoled")
        est = max((time.perf_counter() - t0) / probe, 1e-9)
        steps = int(min(max(5, min_seconds / est), 2_000_000))
        for _ in range(max_doublings + 1):
            u = field(steps + 1, gen)
            t = np.arange(steps + 1, dtype=float)
            model.simulate(t[:2], u[:2], "depoled")  # touch the state's memory once
            runs = []
            for _ in range(repeats):
                best = np.inf  # a rerun is the best of three: a preempted run says nothing of the code
                for _ in range(3):
                    t0 = time.perf_counter()
                    model.simulate(t, u, "depoled")
                    best = min(best, time.perf_counter() - t0)
                runs.append(best / steps)
            runs = np.array(runs)
            if runs.max() <= TIMING_SPREAD * runs.min() or steps >= 2_000_000:
                break
            steps = min(2 * steps, 2_000_000)
        return runs

    gen_slow, gen_fast = rng.spawn(2)
    return per_step(slow, 5, gen_slow), per_step(fast_m, 1000, gen_fast)


def time_slow_input(ni: int, nc: int, rng, preset=None, min_seconds: float = 0.2) -> tuple[float, float]:
    """Best-of-reruns seconds per step of the O(N_I N_c) rule and the O(N_c) algorithm."""
    ts, tf = time_slow_input_spread(ni, nc, rng, preset, min_seconds)
    return float(ts.min()), float(tf.min())


def _differ(a, b, resolution: float = TIMING_SPREAD) -> bool:
    """Whether two timings ``(min, median, max)`` differ beyond the timing resolution.

    The resolution is the larger of ``resolution`` (default :data:`TIMING_SPREAD`; the table
    passes the drift it observed between rows that time the same computation) and either
    row's own rerun spread.
    """
    resolution = max(resolution, a[2] / a[0], b[2] / b[0])
    return max(a[1], b[1]) > resolution * min(a[1], b[1])


def same_size_drift(times) -> tuple[float, str, list[tuple[float | None, float | None]]]:
    """The drift between Table 2.3 rows that time the same computation.

    ``times``: ``(N_I, N_c, slow, fast)`` per row, ``slow``/``fast`` the ``(min, median, max)``
    seconds per step of the O(N_I N_c) rule and the O(N_c) algorithm. Rows with equal
    ``(N_I, N_c)`` time the same O(N_I N_c) computation; rows with equal ``N_c`` time the same
    O(N_c) computation (that model is built from N_c alone). Each row's reruns run back to
    back within seconds, so they agree even while the shared machine's speed changes between
    rows minutes apart; only such equal-size rows show that drift.

    Returns the largest ratio of medians (max / min) in any group (1.0 if no group has two
    rows), a sentence saying whether it stays within :data:`TIMING_SPREAD`, and per row the
    ratio of its O(N_I N_c) group and of its O(N_c) group (None for a group of one row).
    """
    def groups(key, col):
        out: dict = {}
        for i, row in enumerate(times):
            out.setdefault(key(row), []).append(i)
        return {k: (v, max(times[i][col][1] for i in v) / min(times[i][col][1] for i in v))
                for k, v in out.items() if len(v) > 1}  # fmt: skip

    slow_g = groups(lambda r: (r[0], r[1]), 2)
    fast_g = groups(lambda r: r[1], 3)
    per_row: list[tuple[float | None, float | None]] = []
    for row in times:
        s = slow_g.get((row[0], row[1]))
        f = fast_g.get(row[1])
        per_row.append((None if s is None else s[1], None if f is None else f[1]))
    found = [(ratio, "O(N_I N_c)", f"{k[0]} x {k[1]}", rows, 2) for k, (rows, ratio) in slow_g.items()]
    found += [(ratio, "O(N_c)", f"N_c = {k}", rows, 3) for k, (rows, ratio) in fast_g.items()]
    if not found:
        return 1.0, "No two rows time the same computation, so drift between rows is not measured", per_row
    worst = max(found, key=lambda g: g[0])
    ratio, column, where, rows, col = worst
    meds = sorted({1e6 * times[i][col][1] for i in rows})
    read = f"{meds[-1]:,.3g} vs {meds[0]:,.3g} µs/step"
    pct = f"{100 * (TIMING_SPREAD - 1):.0f} %"
    own_ok = all(times[i][col][2] <= TIMING_SPREAD * times[i][col][0] for i in rows)
    if ratio <= TIMING_SPREAD:
        return ratio, (f"Rows that time the same computation agree within {pct} (largest drift {ratio:.2f}x, "
                       f"{column} at {where}: {read})"), per_row  # fmt: skip
    return ratio, (
        f"The machine's speed drifted between rows by more than {pct}: rows that time the same computation "
        f"differ by up to {ratio:.2f}x ({column} at {where}: {read})"
        + (", although each of these rows' own reruns agree" if own_ok else "") + "; "
        f"differences between rows below {ratio:.2f}x may be timing noise rather than the algorithm, and the "
        "O(N_I N_c) growth is claimed only beyond it"
    ), per_row


def scaling_sentence(n_interaction, slow_times, fast_times, resolution: float = TIMING_SPREAD) -> str:
    """Table 2.3's claim (the O(N_I N_c) time grows with N_I, the O(N_c) time does not), at one N_c.

    ``n_interaction``: N_I per row; ``*_times``: (min, median, max) seconds per step over the
    reruns of each row. A change is claimed only where two rows differ beyond the timing
    resolution (:func:`_differ`; for the growth of the O(N_I N_c) time at least ``resolution``,
    the drift the table observed between rows that time the same computation), flatness only
    where no two rows differ beyond their own reruns' spread.
    """
    order = np.argsort(n_interaction)
    ni = np.asarray(n_interaction)[order]
    slow = np.asarray(slow_times, float)[order]
    fast_ = np.asarray(fast_times, float)[order]
    grows = all(slow[k + 1, 1] > slow[k, 1] and _differ(slow[k], slow[k + 1], resolution)
                for k in range(len(ni) - 1))  # fmt: skip
    beyond = "the timing spread" + ("" if resolution <= TIMING_SPREAD
                                    else f" and the {resolution:.2f}x drift between rows")  # fmt: skip
    text = (
        f"As in the seed, the O(N_I N_c) time grows with N_I beyond {beyond}"
        if grows
        else f"Unlike the seed, the O(N_I N_c) time does not grow with N_I beyond {beyond} at every step"
    )
    span = f"N_I = {ni[0]:g}-{ni[-1]:g}"
    pairs = [(a, b) for a in range(len(ni)) for b in range(a + 1, len(ni)) if _differ(fast_[a], fast_[b])]
    lo, hi = int(fast_[:, 1].argmin()), int(fast_[:, 1].argmax())
    medians = (f"medians {1e6 * fast_[lo, 1]:.3g} µs/step at N_I = {ni[lo]:g} to {1e6 * fast_[hi, 1]:.3g} "
               f"at {ni[hi]:g}")  # fmt: skip
    if not pairs:
        text += f"; as in the seed, the O(N_c) time is flat in {span} within the timing spread ({medians})"
    else:
        # the O(N_c) model is built from N_c alone: equal-N_c rows time the same computation
        drift = fast_[:, 1].max() / fast_[:, 1].min()
        text += (f"; the O(N_c) rows differ beyond their reruns' spread in {len(pairs)} pair(s) ({medians}), "
                 "but that algorithm does not take N_I (its model is built from N_c alone), so these rows "
                 f"time the same computation: the {drift:.2f}x is drift of the shared machine between rows, "
                 "not a change with N_I, and differences below it are not resolved")  # fmt: skip
    return text


def _us(spread) -> str:
    lo, hi = 1e6 * spread[0], 1e6 * spread[-1]
    return f"{lo:,.3g}-{hi:,.3g}"


def table_2_3(out, fast):
    """Table 2.3: O(N_I N_c) vs O(N_c) slow-input timing, with the spread over reruns."""
    p = load_preset("pzt_180deg_smith2005")
    combos = TABLE_2_3_FAST if fast else TABLE_2_3_SIZES
    # the first size is timed again at the end: equal-size rows minutes apart show the machine's drift
    runs = [*combos, combos[0]]
    rows, times, medians = [], [], []
    for k, (ni, nc) in enumerate(runs):
        # the same input statistics in every row: a fresh generator with one seed
        ts, tf = time_slow_input_spread(ni, nc, np.random.default_rng(0), p,
                                        min_seconds=0.02 if fast else 0.3)  # fmt: skip
        s_sp, f_sp = (ts.min(), np.median(ts), ts.max()), (tf.min(), np.median(tf), tf.max())
        times.append((ni, nc, s_sp, f_sp))
        medians.append((float(np.median(ts)), float(np.median(tf))))
        ms, mf = medians[-1]
        rows.append([ni if k < len(combos) else f"{ni} (rerun)", nc, f"{ms * 1e6:,.2f}", _us(s_sp),
                     f"{mf * 1e6:,.3f}", _us(f_sp), f"{ms / mf:,.0f}x"])  # fmt: skip
    drift, drift_text, per_row = same_size_drift(times)
    for row, (ds, df) in zip(rows, per_row, strict=True):
        row.append(" / ".join("—" if d is None else f"{d:.2f}x" for d in (ds, df)))
    from ..plot import plot_speed_comparison

    labels = [f"{ni}x{nc}" + ("" if k < len(combos) else " rerun") for k, (ni, nc) in enumerate(runs)]
    fig = plot_speed_comparison(labels, [1e6 * m[0] for m in medians],
                                [1e6 * m[1] for m in medians])  # fmt: skip
    header = ["N_I", "N_c", "O(N_I N_c) µs/step (median)", "min-max", "O(N_c) µs/step (median)", "min-max",
              "speed-up", "same-size drift O(N_I N_c) / O(N_c)"]  # fmt: skip
    first = times[: len(combos)]
    same_nc = [(ni, s, f) for ni, nc, s, f in first if nc == 80]
    shape = scaling_sentence([r[0] for r in same_nc], [r[1] for r in same_nc], [r[2] for r in same_nc],
                             resolution=max(TIMING_SPREAD, drift))  # fmt: skip
    wide = list(dict.fromkeys(f"{ni} x {nc}" for ni, nc, s, f in times
                              if s[2] > TIMING_SPREAD * s[0] or f[2] > TIMING_SPREAD * f[0]))  # fmt: skip
    spread_note = (
        f"all reruns agree within {100 * (TIMING_SPREAD - 1):.0f} %"
        if not wide
        else f"reruns disagree by more than {100 * (TIMING_SPREAD - 1):.0f} % at " + ", ".join(wide)
        + " even after doubling the run (machine load)"
    )
    big = max(first, key=lambda r: r[0] * r[1])
    speedup = big[2][1] / big[3][1]
    return ReportItem(
        "table2_3",
        "Table 2.3 - slow-input rule: O(N_I N_c) vs O(N_c)",
        [save_figure(fig, out, "table2_3_speed.png", "Table 2.3: slow-input rule, time per step"),
         write_csv(out, "table2_3.csv", header, rows)],  # fmt: skip
        f"At N_c = 80, {shape[0].lower()}{shape[1:]}. Largest case {big[0]} x {big[1]}: {speedup:,.0f}x "
        "faster (ratio of medians; "
        "the seed, in Octave, reported 137x at 8000 x 8000"
        + ("" if big[0] == 8000 else "; 8000 x 8000 is not run at fast resolution")
        + f"). Each time is the median of five reruns (each the best of three runs) of enough steps "
        f"to last {'0.02' if fast else '0.3'} s, "
        f"the min-max column their spread; {spread_note}. {drift_text} (the last column: max / min median "
        f"of the rows of equal size, the last row reruns the first). A change is claimed only where two "
        f"medians differ by more than {TIMING_SPREAD:g}x (or the rows' own spread, or for the O(N_I N_c) "
        "growth the drift between equal-size rows, if larger).",
        md_table(header, rows),
    )


ITEMS = [fig_2_2, fig_2_3, fig_2_4, fig_2_5, table_2_2, table_2_3]
