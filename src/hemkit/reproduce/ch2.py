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

    ie, bd = orders["implicit_euler"], orders["bdf2"]
    faster = bool((bd[:, -1] > ie[:, -1]).all())
    seed_claim = (
        "as the seed states, plain BDF2 converges faster than implicit Euler on every period"
        if faster
        else "unlike the seed's statement, plain BDF2 does not converge faster than implicit Euler on "
        "the finest refinement (once a cell stops switching, its two-step formula keeps moving it by a "
        "third of the previous increment, and the kink after each threshold crossing costs O(h))"
    )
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
        f"{seed_claim[0].upper()}{seed_claim[1:]}. The switching-aware variant (method='bdf2_restart': "
        "each threshold crossing located inside its step, implicit-Euler sub-steps, one implicit-Euler "
        f"restart) is {ratio.min():.0f}-{ratio.max():.0f}x more accurate than BDF2 at h = 2T/{steps[-1]}. "
        f"Smallest mean error: {where}."
    )
    return ReportItem(
        "fig2_3",
        "Fig. 2.3 - relative error under step refinement",
        [
            save_figure(fig, out, "fig2_3_relative_error.png"),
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
        [save_figure(fig, out, "fig2_4_fixed_step.png")],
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
        [save_figure(fig, out, "fig2_5_exact_loops.png")],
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
    header = ["algorithm", "N_I", "N_c", "K", "J", "L", "resolution", "180°", "90°"]
    return ReportItem(
        "table2_2",
        "Table 2.2 - look-up table memory",
        [save_figure(fig, out, "table2_2_memory.png"), write_csv(out, "table2_2.csv", header, rows)],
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


def time_slow_input(ni: int, nc: int, rng, preset=None, min_seconds: float = 0.2) -> tuple[float, float]:
    """Seconds per step of the O(N_I N_c) slow-input rule and of the O(N_c) algorithm.

    Random-walk input with many nested minor loops. Each algorithm runs enough steps to take
    about ``min_seconds`` (at least 5), measured after a short calibration run, and the best
    of five repeats is kept: the O(N_c) algorithm needs far more steps than the O(N_I N_c)
    rule for a stable figure (five steps of it take tens of microseconds).
    """
    p = preset or load_preset("pzt_180deg_smith2005")
    grid = GridParams(nc, ni, rule="gauss4", interaction_rule="trapezoid")
    slow = Ferroelectric180(p.material, p.densities, grid, rates="athermal", method="slow_input")
    fast_m = SlowInputFerroelectric180(p.material, p.densities, n_coercive=nc)

    def per_step(model, n_min):
        probe = max(5, n_min)
        u = 2e6 * np.tanh(np.cumsum(rng.normal(0, 3e5, probe + 1)) / 2e6)
        model.simulate(np.arange(3.0), u[:3])  # compile / warm the caches
        t0 = time.perf_counter()
        model.simulate(np.arange(probe + 1.0), u, "depoled")
        est = max((time.perf_counter() - t0) / probe, 1e-9)
        steps = int(min(max(5, min_seconds / est), 2_000_000))
        u = 2e6 * np.tanh(np.cumsum(rng.normal(0, 3e5, steps + 1)) / 2e6)
        t = np.arange(steps + 1, dtype=float)
        model.simulate(t[:2], u[:2], "depoled")  # touch the state's memory once
        best = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            model.simulate(t, u, "depoled")
            best = min(best, time.perf_counter() - t0)
        return best / steps

    return per_step(slow, 5), per_step(fast_m, 1000)


def table_2_3(out, fast):
    """Table 2.3: O(N_I N_c) vs O(N_c) slow-input timing."""
    p = load_preset("pzt_180deg_smith2005")
    rng = np.random.default_rng(0)
    combos = TABLE_2_3_FAST if fast else TABLE_2_3_SIZES
    rows, times = [], []
    for ni, nc in combos:
        ts, tf = time_slow_input(ni, nc, rng, p, min_seconds=0.02 if fast else 0.3)
        times.append((ni, nc, ts, tf))
        rows.append([ni, nc, f"{ts * 1e6:,.1f}", f"{tf * 1e6:,.2f}", f"{ts / tf:,.0f}x"])
    from ..plot import plot_speed_comparison

    fig = plot_speed_comparison([f"{r[0]}x{r[1]}" for r in rows], [r[2] * 1e6 for r in times],
                                [r[3] * 1e6 for r in times])  # fmt: skip
    header = ["N_I", "N_c", "O(N_I N_c) µs/step", "O(N_c) µs/step", "speed-up"]
    # the seed's claim: the O(N_I N_c) time grows with N_I, the O(N_c) time does not
    same_nc = sorted((ni, ts, tf) for ni, nc, ts, tf in times if nc == 80)
    grows = all(b[1] > a[1] for a, b in zip(same_nc, same_nc[1:], strict=False))
    flat = max(r[2] for r in same_nc) / min(r[2] for r in same_nc)
    ni_span = same_nc[-1][0] / same_nc[0][0]
    shape = (
        "As in the seed, the O(N_I N_c) time grows with N_I"
        if grows
        else "Unlike the seed, the O(N_I N_c) time does not grow monotonically with N_I"
    )
    shape += f" while the O(N_c) time changes by {flat:.2f}x over a {ni_span:g}x range of N_I (N_c = 80)"
    big = times[-1]
    return ReportItem(
        "table2_3",
        "Table 2.3 - slow-input rule: O(N_I N_c) vs O(N_c)",
        [save_figure(fig, out, "table2_3_speed.png"), write_csv(out, "table2_3.csv", header, rows)],
        f"{shape}. Largest case {big[0]} x {big[1]}: {big[2] / big[3]:,.0f}x faster (the seed, in "
        "Octave, reported 137x at 8000 x 8000). Each time is the best of five runs of enough steps "
        f"to last {'0.02' if fast else '0.3'} s.",
        md_table(header, rows),
    )


ITEMS = [fig_2_2, fig_2_3, fig_2_4, fig_2_5, table_2_2, table_2_3]
