"""Chapter 3 of the seed: inverse compensation figures and Table 3.2."""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..exceptions import HemkitWarning
from ..inverse import invert
from ..models import Ferroelectric90, Ferroelectric180, ShapeMemoryAlloy
from ..params import GridParams, load_preset
from ..signals import biased_minor_loops, creep_signal
from ..tables import QuantizedInputs
from ._common import ReportItem, md_table, save_figure, write_csv


def _ferro(cls, fast, dt, **kw):
    grid = GridParams(16, 48) if fast else None
    opts = {"dt": dt, "table": "shifted", **kw}
    if grid is not None:
        opts["grid"] = grid
    return cls.from_preset(**opts)


def _ferro_inverse_case(out, model, name, tt, ee, init, output, figs, scale, ylabel):
    """Simulate, invert, write the inverse panels and the loop pair; return (files, inv)."""
    from ..plot import plot_inverse, plot_loop_pair

    ref = model.simulate(tt, ee, init).output(output)
    inv = invert(model, tt, ref, initial_state=init)
    files = [
        save_figure(plot_inverse(inv, ee), out, f"fig{figs[0]}_{name}.png"),
        save_figure(
            plot_loop_pair(ee / 1e6, ref * scale, inv.inputs / 1e6, inv.outputs * scale,
                           "field [MV/m]", ylabel),
            out,
            f"fig{figs[1]}_{name}.png",
        ),
    ]  # fmt: skip
    return files, inv


def fig_3_8_9(out, fast):
    """Figs. 3.8-3.9: 180-degree inverse on biased minor loops and creep."""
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
    """Figs. 3.12-3.13: 90-degree strain inverse."""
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
    """Figs. 3.14-3.17: SMA inverse."""
    from ..plot import plot_inverse, plot_loop_pair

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
            files.append(save_figure(plot_inverse(inv, temp_q), out, f"fig{figs[0]}_{tag}.png"))
            files.append(
                save_figure(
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
    """Table 3.2: forward evaluations per inverse step."""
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
        [write_csv(out, "table3_2.csv", header, rows)],
        "As in the seed, calls and time ratio grow by about one per doubling of M; the time "
        "ratio stays close to the number of forward passes (the seed's was ~1.5x above its "
        "call count).",
        md_table(header, rows),
    )


ITEMS = [fig_3_8_9, fig_3_12_13, fig_3_14_17, table_3_2]
