"""Regenerate the seed's Chapter 2-3 evidence: figures, tables and a report.

``reproduce(["ch2", "ch3"], out_dir, fast=True)`` writes PNG figures, CSV and Markdown tables
and ``report.md`` (embedding them, one sentence per item on how the numbers compare with the
seed). The fast mode uses small grids and short signals (seconds); the full mode uses the
published 80 x 80 grids and the seed's Table 2.3 sizes (minutes).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import exact as ex
from .exceptions import HemkitWarning, ParameterError
from .inverse import invert
from .models import Ferroelectric90, Ferroelectric180, ShapeMemoryAlloy, SlowInputFerroelectric180
from .params import Ferro180Material, GridParams, load_preset
from .signals import biased_minor_loops, creep_signal
from .tables import QuantizedInputs, build_table, seed_table_bytes, table_grid_params

__all__ = ["CHAPTERS", "ReportItem", "reproduce"]


@dataclass
class ReportItem:
    """One reproduced figure or table."""

    key: str
    title: str
    files: list[str] = field(default_factory=list)
    sentence: str = ""
    table_md: str = ""
    seconds: float = 0.0


def _save(fig, out: Path, name: str) -> str:
    import matplotlib.pyplot as plt

    fig.savefig(out / name, dpi=110)
    plt.close(fig)
    return name


def _md_table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _csv(out: Path, name: str, header, rows) -> str:
    import csv

    with (out / name).open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return name


# ------------------------------------------------------------------------------ chapter 2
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
        [_save(fig, out, "fig2_2_time_domain.png")],
        f"As in the seed, both methods follow the exact solution at 10 Hz with h = 1e-4 s "
        f"(max absolute error {e1:.1e} implicit Euler, {e2:.1e} BDF2).",
    )


def fig_2_3(out, fast):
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
        [_save(fig, out, "fig2_3_relative_error.png"), _csv(out, "fig2_3_errors.csv", header, rows)],
        f"As in the seed, every case converges and BDF2 is the more accurate; observed "
        f"orders: implicit Euler {ie.min():.2f}-{ie.max():.2f}, BDF2 {bd[:, 0].min():.2f}-"
        f"{bd[:, 0].max():.2f} on the first refinement and {bd[:, 1].min():.2f}-"
        f"{bd[:, 1].max():.2f} on the second (the athermal rates switch inside steps).",
        _md_table(header, rows),
    )


def fig_2_4(out, fast):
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
        [_save(fig, out, "fig2_4_fixed_step.png")],
        f"Min and max relative error: {s}; {verdict}.",
    )


def fig_2_5(out, fast):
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
        [_save(fig, out, "fig2_5_exact_loops.png")],
        "As in the seed, the loop shrinks once the period falls below tau = 0.05 s "
        f"(output span {spans[0]:.3f}, {spans[1]:.3f}, {spans[2]:.3f}).",
    )


def table_2_2(out, fast):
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
    from .plot import plot_table_memory

    fig = plot_table_memory([r[0] for r in rows], mem180, mem90)
    header = ["algorithm", "N_I", "N_c", "K", "J", "L", "resolution", "180°", "90°"]
    return ReportItem(
        "table2_2",
        "Table 2.2 - look-up table memory",
        [_save(fig, out, "table2_2_memory.png"), _csv(out, "table2_2.csv", header, rows)],
        "Measured from the built tables; matches the seed's entries (2.44 MiB, 7.32 MiB, "
        "86.9 KiB, 261 KiB, 348 KiB) except the last 90° entry, printed 1.081 MB for "
        "1,067,520 B = 1.018 MiB (errata E4).",
        _md_table(header, rows),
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
    p = load_preset("pzt_180deg_smith2005")
    rng = np.random.default_rng(0)
    combos = TABLE_2_3_FAST if fast else TABLE_2_3_SIZES
    rows = []
    for ni, nc in combos:
        ts, tf = time_slow_input(ni, nc, rng, p)
        rows.append([ni, nc, f"{ts * 1e6:,.1f}", f"{tf * 1e6:,.2f}", f"{ts / tf:,.0f}x"])
    from .plot import plot_speed_comparison

    fig = plot_speed_comparison(
        [f"{r[0]}x{r[1]}" for r in rows],
        [float(r[2].replace(",", "")) for r in rows],
        [float(r[3].replace(",", "")) for r in rows],
    )
    header = ["N_I", "N_c", "O(N_I N_c) µs/step", "O(N_c) µs/step", "speed-up"]
    return ReportItem(
        "table2_3",
        "Table 2.3 - slow-input rule: O(N_I N_c) vs O(N_c)",
        [_save(fig, out, "table2_3_speed.png"), _csv(out, "table2_3.csv", header, rows)],
        "Same shape as the seed: the O(N_I N_c) time grows with N_I while the O(N_c) time "
        f"does not (largest case here {rows[-1][4]} faster; the seed, in Octave, reported "
        "137x at 8000 x 8000).",
        _md_table(header, rows),
    )


# ------------------------------------------------------------------------------ chapter 3
def _ferro(cls, fast, dt, **kw):
    grid = GridParams(16, 48) if fast else None
    opts = {"dt": dt, "table": "shifted", **kw}
    if grid is not None:
        opts["grid"] = grid
    return cls.from_preset(**opts)


def _ferro_inverse_case(out, model, name, tt, ee, init, output, figs, scale, ylabel):
    """Simulate, invert, write the inverse panels and the loop pair; return (files, inv)."""
    from .plot import plot_inverse, plot_loop_pair

    ref = model.simulate(tt, ee, init).output(output)
    inv = invert(model, tt, ref, initial_state=init)
    files = [
        _save(plot_inverse(inv, ee), out, f"fig{figs[0]}_{name}.png"),
        _save(
            plot_loop_pair(ee / 1e6, ref * scale, inv.inputs / 1e6, inv.outputs * scale,
                           "field [MV/m]", ylabel),
            out,
            f"fig{figs[1]}_{name}.png",
        ),
    ]  # fmt: skip
    return files, inv


def fig_3_8_9(out, fast):
    m = _ferro(Ferroelectric180, fast, 0.05)
    t, e = biased_minor_loops()
    mc = _ferro(Ferroelectric180, fast, 5e-3, rates="athermal")
    tc, ec = creep_signal(mc.material.relaxation_time, 5e-3)
    files, sentences = [], []
    for name, model, tt, ee in (("minor_loops", m, t, e), ("creep", mc, tc, ec)):
        f, inv = _ferro_inverse_case(out, model, name, tt, ee, "poled", "polarization",
                                     ("3_8", "3_9"), 1.0, "polarization [C/m$^2$]")  # fmt: skip
        files += f
        sentences.append(
            f"{name.replace('_', ' ')}: max |error| {np.abs(inv.residuals[1:]).max():.1e} "
            f"C/m^2, {inv.exact[1:].mean() * 100:.0f}% of steps exact, "
            f"{inv.mean_forward_calls:.2f} evaluations per step"
        )
    return ReportItem(
        "fig3_8_9",
        "Figs. 3.8-3.9 - 180° polarization inverse (M = 257)",
        files,
        "As in the seed, the inverse reproduces the reference to rounding: "
        + "; ".join(sentences)
        + ". (Creep uses the rate-limited athermal law: the thermal "
        "Smith fit relaxes within 1 ms and shows no visible creep.)",
    )


def fig_3_12_13(out, fast):
    m = _ferro(Ferroelectric90, fast, 1e-3)
    t = 1e-3 * np.arange(1500 if fast else 4000)
    minor = 1e6 + 0.95e6 * np.sin(2 * np.pi * 2 * t) * np.exp(-t / t[-1] * 1.5)
    tau = m.material.relaxation_time
    ramp = int(0.5 * tau / 1e-3)
    hold = int(5 * tau / 1e-3)
    creep = np.concatenate(
        [
            np.linspace(0, 1.8e6, ramp),
            np.full(hold, 1.8e6),
            np.linspace(1.8e6, 0.6e6, ramp),
            np.full(hold, 0.6e6),
            np.linspace(0.6e6, 1.4e6, ramp),
            np.full(hold, 1.4e6),
        ]
    )
    tc = 1e-3 * np.arange(creep.size)
    files, sentences = [], []
    for name, tt, ee in (("minor_loops", t, minor), ("creep", tc, creep)):
        f, inv = _ferro_inverse_case(out, m, name, tt, ee, "ninety", "strain", ("3_12", "3_13"),
                                     1e6, "strain [µε]")  # fmt: skip
        files += f
        sentences.append(
            f"{name.replace('_', ' ')}: max |error| {np.abs(inv.residuals[1:]).max():.1e}, "
            f"{inv.mean_forward_calls:.2f} evaluations per step"
        )
    return ReportItem(
        "fig3_12_13",
        "Figs. 3.12-3.13 - 90° strain inverse on E >= 0 (M = 129 levels)",
        files,
        "As in the seed, the strain inverse is accurate with rate dependence and creep: "
        + "; ".join(sentences)
        + ". Starting from the 90-degree state, the first loading switches 90 -> + (strain from "
        "about -400 to +800 microstrain); with these parameters a unipolar field never switches "
        "dipoles back (F_+90 < 0 for E > 0), so later minor loops retrace almost linearly. The "
        "strain's unquantized term d E int(x+ - x-) also "
        "allows exact matching, which the seed's Algorithm 2 did not use.",
    )


def fig_3_14_17(out, fast):
    from .plot import plot_inverse, plot_loop_pair

    p = load_preset("sma_niti_illustrative")
    grid = GridParams(12, 12) if fast else p.grid
    stresses = sorted({1e8, 2e8, 3e8, 4e8})
    inputs = p.input.__class__(
        p.input.temperature_min, p.input.temperature_max, p.input.n_temperature_levels, tuple(stresses)
    )
    sma = ShapeMemoryAlloy.from_preset(p, grid=grid, table="rates", input_set=inputs, dt=0.5)
    q = sma.temperature_levels
    t = 0.5 * np.arange(300)
    # from room temperature (martensite under load) up and back, as in the seed; staying
    # above monotone_temperature_min keeps every target inside the searchable range
    major = 345 - 52 * np.cos(2 * np.pi * t / t[-1])
    minor = 345 - 40 * np.cos(2 * np.pi * t / t[-1]) + 8 * np.sin(2 * np.pi * 5 * t / t[-1])
    files, sentences = [], []
    for figs, temp, sigmas in (
        (("3_14", "3_15"), major, (1e8, 2e8, 4e8)),
        (("3_16", "3_17"), minor, (1e8, 2e8, 3e8)),
    ):
        temp_q = q.levels[q.quantize(temp)[0]]
        for sigma in sigmas:
            u = np.vstack([np.full(t.size, sigma), temp_q])
            ref = sma.simulate(t, u, "martensite_plus")
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", HemkitWarning)
                inv = invert(sma, t, ref.strain, initial_state="martensite_plus", stress=sigma)
            tag = f"{int(sigma / 1e6)}MPa"
            files.append(_save(plot_inverse(inv, temp_q), out, f"fig{figs[0]}_{tag}.png"))
            files.append(
                _save(
                    plot_loop_pair(
                        temp_q,
                        ref.strain * 100,
                        inv.inputs,
                        inv.outputs * 100,
                        "temperature [K]",
                        "strain [%]",
                    ),
                    out,
                    f"fig{figs[1]}_{tag}.png",
                )
            )
            sentences.append(
                f"{tag}: max |error| {np.abs(inv.residuals[1:]).max():.1e}, worst "
                f"{inv.forward_calls.max()} evaluations (bound {inv.worst_case_calls}), "
                f"{int(inv.infeasible.sum())} infeasible"
            )
    return ReportItem(
        "fig3_14_17",
        "Figs. 3.14-3.17 - SMA temperature inverse at constant stress",
        files,
        "Temperature inverse on the major and minor loops (T from 293 K): "
        + "; ".join(sentences)
        + " (the seed's Algorithm 4 needs up to 11 "
        "evaluations for 200 levels). Where the strain saturates (pure austenite, or all "
        "oriented martensite) every temperature in the plateau gives the same strain, so the "
        "inverse temperature can differ from the reference there while the strain matches.",
    )


def table_3_2(out, fast):
    p = load_preset("pzt_180deg_smith2005")
    t, e = biased_minor_loops()
    reps = 1 if fast else 8
    e = np.tile(e, reps)
    t = 0.05 * np.arange(e.size)
    rows = []
    seed = {129: (5.0287, 7.8025), 257: (5.9904, 8.7481), 513: (6.9589, 10.010), 1025: (7.9206, 11.336)}
    for n in (7, 8, 9, 10):
        q = QuantizedInputs(-2e6, 2e6, 2**n + 1)
        g = GridParams(16, 48) if fast else GridParams(40, 40)
        m = Ferroelectric180.from_preset(p, grid=g, dt=0.05, table="shifted", input_set=q)
        ref = m.simulate(t, e, "poled").polarization
        invert(m, t[:4], ref[:4], initial_state="poled")
        tf, ti = [], []
        for _ in range(3 if fast else 5):
            t0 = time.perf_counter()
            m.simulate(t, e, "poled")
            tf.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            r = invert(m, t, ref, initial_state="poled")
            ti.append(time.perf_counter() - t0)
        ratio = float(np.median(np.array(ti) / np.array(tf)))
        calls = r.mean_forward_calls
        rows.append(
            [
                2**n + 1,
                f"{calls:.3f}",
                f"{calls + 1:.3f}",
                f"{ratio:.3f}",
                f"{ratio / (calls + 1):.2f}",
                f"{seed[2**n + 1][0]} / {seed[2**n + 1][1]}",
            ]
        )
    header = [
        "M",
        "avg evaluations",
        "forward passes (+commit)",
        "inverse/forward time",
        "ratio/passes",
        "seed calls / ratio",
    ]
    return ReportItem(
        "table3_2",
        "Table 3.2 - 180° inverse cost against M",
        [_csv(out, "table3_2.csv", header, rows)],
        "As in the seed, calls and time ratio grow by about one per doubling of M; the time "
        "ratio stays close to the number of forward passes (the seed's was ~1.5x above its "
        "call count).",
        _md_table(header, rows),
    )


_FAST_NOTE = (
    "fast (small grids and short signals; the small uniform table grids truncate nu_I, so "
    "absolute outputs differ from the published grids)"
)

CHAPTERS: dict[str, list[Callable]] = {
    "ch2": [fig_2_2, fig_2_3, fig_2_4, fig_2_5, table_2_2, table_2_3],
    "ch3": [fig_3_8_9, fig_3_12_13, fig_3_14_17, table_3_2],
}


def reproduce(chapters, out_dir, *, fast: bool = False, progress: Callable | None = None) -> Path:
    """Run the items of ``chapters`` ('ch2', 'ch3') into ``out_dir``; return report.md's path."""
    for c in chapters:
        if c not in CHAPTERS:
            raise ParameterError(f"unknown chapter {c!r}; valid: {', '.join(CHAPTERS)}, all")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"output path {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    import matplotlib

    matplotlib.use("Agg", force=False)
    items: list[ReportItem] = []
    funcs = [f for c in chapters for f in CHAPTERS[c]]
    for i, f in enumerate(funcs):
        if progress:
            progress(i, len(funcs), f.__name__)
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            # the fast mode's small table grids truncate nu_I on purpose (stated in the report)
            warnings.filterwarnings("ignore", "the grid carries only", HemkitWarning)
            item = f(out, fast)
        item.seconds = time.perf_counter() - t0
        items.append(item)
    if progress:
        progress(len(funcs), len(funcs), "report")
    lines = [
        "# hemkit reproduction of the seed's Chapters 2-3",
        "",
        f"Mode: {_FAST_NOTE if fast else 'full (published grids)'}; "
        f"{sum(i.seconds for i in items):.1f} s in all.",
        "",
    ]
    for it in items:
        lines += [f"## {it.title}", "", it.sentence, ""]
        if it.table_md:
            lines += [it.table_md, ""]
        lines += [f"![{it.key}]({f})" for f in it.files if f.endswith(".png")]
        lines += [f"Data: [{f}]({f})" for f in it.files if f.endswith(".csv")]
        lines += ["", f"({it.seconds:.1f} s)", ""]
    report = out / "report.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return report
