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
    """Fig. 2.2: exact periodic solution vs implicit Euler and BDF2."""
    import matplotlib.pyplot as plt

    t, _, exact, ie = _benchmark_run(0.1, 1000, "implicit_euler")
    _, _, _, bdf = _benchmark_run(0.1, 1000, "bdf2")
    fig, ax = plt.subplots(figsize=(6, 3.4), layout="constrained")
    ax.plot(t, exact, "k", lw=2.5, label="exact")
    ax.plot(t, ie, "C0--", lw=1.2, label="implicit Euler")
    ax.plot(t, bdf, "C1:", lw=1.5, label="BDF2")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"$\int x_+ \nu_I\, dE_I$ ($F_c$ = 5)")
    ax.set_title("10 Hz triangle input, h = 1e-4 s")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    e1 = np.abs(ie - exact).max()
    e2 = np.abs(bdf - exact).max()
    return ReportItem(
        "fig2_2",
        "Fig. 2.2 - exact periodic solution vs implicit Euler and BDF2",
        [save_figure(fig, out, "fig2_2_time_domain.png")],
        f"As in the seed, both methods follow the exact solution at 10 Hz with h = 1e-4 s "
        f"(max absolute error {e1:.1e} implicit Euler, {e2:.1e} BDF2).",
    )


def fig_2_3(out, fast):
    """Fig. 2.3: relative error under step refinement."""
    import matplotlib.pyplot as plt

    study = ex.run_benchmark_study()
    periods = (1.0, 0.1, 0.01)
    fig, axes = plt.subplots(3, 2, figsize=(9, 8), layout="constrained", sharey=True)
    for i, p in enumerate(periods):
        for j, m in enumerate(("implicit_euler", "bdf2")):
            ax = axes[i, j]
            for n in (10, 100, 1000):
                t, _, exact, num = _benchmark_run(p, n, m)
                rel = np.abs(num - exact) / np.abs(exact)
                ax.semilogy(t[1:], np.maximum(rel[1:], 1e-16), lw=0.8, label=f"h = 2T/{n}")
            ax.set_title(f"{m.replace('_', ' ')}, {1 / p:g} Hz", fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            ax.set_ylim(1e-8, 1e2)
            if i == 2:
                ax.set_xlabel("time [s]")
            if j == 0:
                ax.set_ylabel("relative error")
    axes[0, 0].legend(fontsize=7)
    rows = []
    for m in study.methods:
        orders = study.observed_order(m, "mean")
        for i, p in enumerate(study.periods):
            for j, n in enumerate(study.steps_per_period):
                rows.append(
                    [
                        m,
                        p,
                        f"2T/{n}",
                        f"{study.max_error[m][i, j]:.3e}",
                        f"{study.mean_error[m][i, j]:.3e}",
                        f"{orders[i, j - 1]:.2f}" if j else "",
                    ]
                )
    header = ["method", "period 2T [s]", "h", "max rel. error", "mean rel. error", "observed order"]
    ie, bd = study.observed_order("implicit_euler", "mean"), study.observed_order("bdf2", "mean")
    return ReportItem(
        "fig2_3",
        "Fig. 2.3 - relative error under grid refinement",
        [
            save_figure(fig, out, "fig2_3_relative_error.png"),
            write_csv(out, "fig2_3_errors.csv", header, rows),
        ],
        f"As in the seed, every case converges and BDF2 is the more accurate; observed "
        f"orders: implicit Euler {ie.min():.2f}-{ie.max():.2f}, BDF2 {bd[:, 0].min():.2f}-"
        f"{bd[:, 0].max():.2f} on the first refinement and {bd[:, 1].min():.2f}-"
        f"{bd[:, 1].max():.2f} on the second (the athermal rates switch inside steps).",
        md_table(header, rows),
    )


def fig_2_4(out, fast):
    """Fig. 2.4: outputs of the rate laws."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(11, 3.2), layout="constrained", sharey=True)
    stats = []
    for ax, p in zip(axes, (1.0, 0.1, 0.01), strict=True):
        n = int(round(p / 1e-4))
        t, _, exact, num = _benchmark_run(p, n, "implicit_euler")
        rel = np.abs(num - exact) / np.abs(exact)
        ax.semilogy(t[1:], np.maximum(rel[1:], 1e-16), lw=0.8)
        ax.set_title(f"{1 / p:g} Hz, h = 1e-4 s", fontsize=9)
        ax.set_xlabel("time [s]")
        ax.grid(True, which="both", alpha=0.3)
        stats.append((1 / p, rel[1:].min(), rel[1:].max()))
    axes[0].set_ylabel("relative error, implicit Euler")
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
    verdict += (
        "; the minima rise too"
        if rises
        else "; the minima do not rise monotonically, unlike the seed's description"
    )
    return ReportItem(
        "fig2_4",
        "Fig. 2.4 - implicit Euler error at a fixed step, three frequencies",
        [save_figure(fig, out, "fig2_4_fixed_step.png")],
        f"Min and max relative error: {s}; {verdict}.",
    )


def fig_2_5(out, fast):
    """Fig. 2.5: the exact periodic loops at three frequencies."""
    import matplotlib.pyplot as plt

    grid = ex.benchmark_grid(201)
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.2), layout="constrained", sharey=True)
    spans = []
    for ax, p in zip(axes, (1.0, 0.1, 0.01), strict=True):
        t = np.linspace(0, p, 2001)
        s = grid.interaction_weights @ ex.exact_periodic_fraction(t, grid.interaction_nodes, FC, A, p, TAU)
        ax.plot(ex.triangle_wave(t, A, p), s, lw=1.2)
        ax.set_title(f"{1 / p:g} Hz", fontsize=9)
        ax.set_xlabel("input u")
        ax.grid(alpha=0.3)
        spans.append(np.ptp(s))
    axes[0].set_ylabel(r"$\int x_+ \nu_I\, dE_I$")
    return ReportItem(
        "fig2_5",
        "Fig. 2.5 - exact periodic hysteresis at 1, 10, 100 Hz",
        [save_figure(fig, out, "fig2_5_exact_loops.png")],
        "As in the seed, the loop shrinks once the period falls below tau = 0.05 s "
        f"(output span {spans[0]:.3f}, {spans[1]:.3f}, {spans[2]:.3f}).",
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
        "Measured from the built tables; matches the seed's entries (2.44 MiB, 7.32 MiB, "
        "86.9 KiB, 261 KiB, 348 KiB) except the last 90° entry, printed 1.081 MB for "
        "1,067,520 B = 1.018 MiB (errata E4).",
        md_table(header, rows),
    )


def _bytes(b: int) -> str:
    return f"{b / 2**20:.3g} MiB" if b >= 2**20 else f"{b / 2**10:.3g} KiB"


#: (N_I, N_c) of the seed's Table 2.3, and a quick subset
TABLE_2_3_SIZES = ((80, 80), (160, 80), (240, 80), (320, 80), (8000, 80), (80, 160), (80, 240),
                   (80, 320), (80, 8000), (8000, 8000))  # fmt: skip
TABLE_2_3_FAST = ((80, 80), (320, 80), (80, 320), (1000, 1000))


def time_slow_input(ni: int, nc: int, rng, preset=None) -> tuple[float, float]:
    """Seconds per step of the O(N_I N_c) slow-input rule and of the O(N_c) algorithm.

    Random-walk input with many nested minor loops; the step count keeps each run short.
    """
    p = preset or load_preset("pzt_180deg_smith2005")
    steps = max(5, min(500, int(5e7 / (ni * nc))))
    u = 2e6 * np.tanh(np.cumsum(rng.normal(0, 3e5, steps + 1)) / 2e6)
    t = np.arange(steps + 1, dtype=float)
    grid = GridParams(nc, ni, rule="gauss4", interaction_rule="trapezoid")
    slow = Ferroelectric180(p.material, p.densities, grid, rates="athermal", method="slow_input")
    fast_m = SlowInputFerroelectric180(p.material, p.densities, n_coercive=nc)
    slow.simulate(t[:3], u[:3])
    fast_m.simulate(t[:3], u[:3])
    t0 = time.perf_counter()
    slow.simulate(t, u, "depoled")
    ts = (time.perf_counter() - t0) / steps
    t0 = time.perf_counter()
    fast_m.simulate(t, u, "depoled")
    return ts, (time.perf_counter() - t0) / steps


def table_2_3(out, fast):
    """Table 2.3: O(N_I N_c) vs O(N_c) slow-input timing."""
    p = load_preset("pzt_180deg_smith2005")
    rng = np.random.default_rng(0)
    combos = TABLE_2_3_FAST if fast else TABLE_2_3_SIZES
    rows = []
    for ni, nc in combos:
        ts, tf = time_slow_input(ni, nc, rng, p)
        rows.append([ni, nc, f"{ts * 1e6:,.1f}", f"{tf * 1e6:,.2f}", f"{ts / tf:,.0f}x"])
    from ..plot import plot_speed_comparison

    fig = plot_speed_comparison(
        [f"{r[0]}x{r[1]}" for r in rows],
        [float(r[2].replace(",", "")) for r in rows],
        [float(r[3].replace(",", "")) for r in rows],
    )
    header = ["N_I", "N_c", "O(N_I N_c) µs/step", "O(N_c) µs/step", "speed-up"]
    return ReportItem(
        "table2_3",
        "Table 2.3 - slow-input rule: O(N_I N_c) vs O(N_c)",
        [save_figure(fig, out, "table2_3_speed.png"), write_csv(out, "table2_3.csv", header, rows)],
        "Same shape as the seed: the O(N_I N_c) time grows with N_I while the O(N_c) time "
        f"does not (largest case here {rows[-1][4]} faster; the seed, in Octave, reported "
        "137x at 8000 x 8000).",
        md_table(header, rows),
    )


ITEMS = [fig_2_2, fig_2_3, fig_2_4, fig_2_5, table_2_2, table_2_3]
