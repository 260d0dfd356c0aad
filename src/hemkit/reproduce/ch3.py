"""Chapter 3 of the seed: inverse compensation figures, Table 3.2 and the SMA model's loops.

Words used in every sentence: a step is *matched* when the forward model under the inverse
input reproduces the target to rounding (|error| <= 1e-12 of the output range); the
*affine correction* is the inverse's use of the output's linear term in the unquantized
input (Algorithm 1, line 15); a target is *unreachable* when no input in the searched range
reaches it from the current state (the inverse flags it infeasible and returns the closest).
"""

from __future__ import annotations

import dataclasses
import time
import warnings

import numpy as np

from ..exceptions import HemkitWarning
from ..inverse import invert
from ..inverse.rate_limited import count_reversals, invert_rate_limited
from ..models import Ferroelectric90, Ferroelectric180, ShapeMemoryAlloy
from ..params import GridParams, SmaInputParams, load_preset
from ..signals import biased_minor_loops
from ..tables import QuantizedInputs
from ._common import ReportItem, md_table, save_figure, write_csv

#: relative tolerance (of the output range) below which a step counts as matched
MATCH_RTOL = 1e-12


def _ferro(cls, fast, dt, preset=None, **kw):
    grid = GridParams(16, 48) if fast else None
    opts = {"dt": dt, "table": "shifted", **kw}
    if grid is not None:
        opts["grid"] = grid
    return cls.from_preset(preset, **opts)


def _with_first_input(inv, first):
    """The inverse inputs with inputs[0] set to the input that produced the initial state.

    ``invert`` does not invert targets[0] (the initial state sets it) and repeats inputs[1]
    there; for plots and loops the known first input is the honest value.
    """
    u = inv.inputs.copy()
    u[0] = first
    return u


def _matched(inv) -> tuple[int, int]:
    scale = max(float(np.ptp(inv.targets)), 1e-300)
    err = np.abs(inv.residuals[1:])
    return int(np.count_nonzero(err <= MATCH_RTOL * scale)), err.size


def _summary(inv, unit_scale: float, unit: str) -> str:
    matched, n = _matched(inv)
    return (
        f"max |error| {np.abs(inv.residuals[1:]).max() * unit_scale:.1e} {unit}, {matched} of {n} "
        f"steps matched, affine correction applied at {int(inv.exact[1:].sum())}, "
        f"{inv.mean_forward_calls:.2f} evaluations per step (worst {int(inv.forward_calls.max())})"
    )


def _inverse_figures(out, name, figs, t, ref_inputs, ref_outputs, inv, input_name, output_name, title,
                     forward_loop=None):  # fmt: skip
    """The time-series figure and the forward/inverse loop figure of one inverse run.

    ``ref_inputs`` is the input that produced the reference, or None for a prescribed
    reference; then ``forward_loop`` = (inputs, outputs) of a forward run that shows the
    model's hysteresis band, and the inverse pair is drawn as points.
    """
    from ..plot import plot_inverse_case, plot_loops_forward_inverse

    first = inv.inputs[1] if ref_inputs is None else ref_inputs[0]
    u = _with_first_input(inv, first)
    y = inv.outputs.copy()
    if ref_inputs is not None:
        y[0] = ref_outputs[0]  # the output of the initial state at the first input
    f1 = plot_inverse_case(t, ref_outputs, y, ref_inputs, u, input_name, output_name, inv.infeasible,
                           title)  # fmt: skip
    if ref_inputs is None:
        f2 = plot_loops_forward_inverse(forward_loop, (u, y), input_name, output_name, title,
                                        ("forward model, thermal cycle", "inverse, then forward"),
                                        points=True)  # fmt: skip
    else:
        f2 = plot_loops_forward_inverse((ref_inputs, ref_outputs), (u, y), input_name, output_name, title)
    return [
        save_figure(f1, out, f"fig{figs[0]}_{name}.png"),
        save_figure(f2, out, f"fig{figs[1]}_{name}.png"),
    ]


# ------------------------------------------------------------------------ Figs. 3.8-3.9
def creep_field(coercive_field: float, relaxation_time: float, dt: float, amplitude: float = 1.5e6,
                n_cycles: int = 2) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Minor loops with creep: fast ramps, holds at +-``coercive_field`` on the rising branch.

    The ramps take tau/2 (fast against tau, so the fractions lag); each hold lasts 10 tau at
    the median coercive field, where half the cells (by density mass) are past their
    threshold and still relaxing with time constant tau. A minor loop (back to 0 and up to
    the hold again) follows the first hold of each cycle.
    """
    ramp = max(int(round(0.5 * relaxation_time / dt)), 2)
    hold = max(int(round(10 * relaxation_time / dt)), 2)
    ec = coercive_field
    pieces = []
    for _ in range(n_cycles):
        pieces += [np.linspace(-amplitude, ec, ramp), np.full(hold, ec), np.linspace(ec, 0.0, ramp),
                   np.linspace(0.0, ec, ramp), np.full(hold, ec), np.linspace(ec, amplitude, ramp),
                   np.linspace(amplitude, -ec, ramp), np.full(hold, -ec),
                   np.linspace(-ec, -amplitude, ramp)]  # fmt: skip
    # drop each piece's first sample (it repeats the previous piece's last)
    e = np.concatenate([pieces[0]] + [p[1:] for p in pieces[1:]])
    return dt * np.arange(e.size), e


def _hold_creep(t, e, p) -> float:
    """Largest change of P during a constant-field run of the signal (the creep) [C/m^2]."""
    flat = np.concatenate([[False], np.diff(e) == 0])
    best, start = 0.0, None
    for k in range(1, e.size):
        if flat[k] and start is None:
            start = k - 1
        if start is not None and (not flat[k] or k == e.size - 1):
            end = k if flat[k] else k - 1
            best = max(best, abs(p[end] - p[start]))
            start = None
    return best


def fig_3_8_9(out, fast):
    """Figs. 3.8-3.9: 180-degree inverse on biased minor loops and on minor loops with creep."""
    m = _ferro(Ferroelectric180, fast, 0.05)
    t, e = biased_minor_loops()
    mc = _ferro(Ferroelectric180, fast, 5e-3, rates="athermal")
    ec = mc.densities.coercive_mean
    tau = mc.material.relaxation_time
    tc, ecr = creep_field(ec, tau, 5e-3)
    files, sentences = [], []
    creep, span = 0.0, 1.0
    for name, model, tt, ee in (("minor_loops", m, t, e), ("creep", mc, tc, ecr)):
        ref = model.simulate(tt, ee, "poled").polarization
        inv = invert(model, tt, ref, initial_state="poled")
        files += _inverse_figures(out, name, ("3_8", "3_9"), tt, ee, ref, inv, "field", "polarization",
                                  name.replace("_", " "))  # fmt: skip
        sentences.append(f"{name.replace('_', ' ')}: {_summary(inv, 1.0, 'C/m^2')}")
        if name == "creep":
            creep = _hold_creep(tt, ee, ref)
            span = float(np.ptp(ref))
    return ReportItem(
        "fig3_8_9",
        "Figs. 3.8-3.9 - 180° polarization inverse (M = 257)",
        files,
        "; ".join(sentences) + ". Creep set-up (athermal rates, the preset's tau = "
        f"{tau:g} s): ramps of tau/2, 10-tau holds at +-{ec / 1e6:.3f} MV/m (the median coercive field, "
        "where half the cells by density mass are past their threshold and relax with time constant "
        f"tau); P creeps by up to {creep:.3f} C/m^2 during a hold, {100 * creep / span:.0f} % of the "
        "plotted range (the seed: creep 'evident'). The thermal Smith fit relaxes within a few ms "
        "and shows no visible creep at these time scales. inputs[0] is the field that produced the "
        "initial state (the inverse does not invert targets[0]).",
    )


# ---------------------------------------------------------------------- Figs. 3.12-3.13
#: compressive prestress [Pa] of the minor-loop case: below ~-F_c/eps_Delta_R the low-F_c cells
#: switch + -> 90 at small positive fields, so unipolar loops are hysteretic
PRESTRESS_MINOR_LOOPS = -150e6


def _ninety_signals(dt, n, tau):
    t = dt * np.arange(n)
    minor = 1e6 + 0.95e6 * np.sin(2 * np.pi * 1.0 * t) * (0.4 + 0.6 * np.abs(np.cos(2 * np.pi * 0.25 * t)))
    ramp = int(0.5 * tau / dt)
    hold = int(5 * tau / dt)
    pieces, last = [], 0.0
    for lev in (1.8e6, 0.6e6, 1.4e6):
        pieces += [np.linspace(last, lev, ramp), np.full(hold, lev)]
        last = lev
    creep = np.concatenate(pieces)
    return t, minor, dt * np.arange(creep.size), creep


def fig_3_12_13(out, fast):
    """Figs. 3.12-3.13: 90-degree strain inverse, the seed's set-up and hemkit's."""
    p = load_preset("pzt_90deg_smith2005")
    pre = dataclasses.replace(p, material=dataclasses.replace(p.material, prestress=PRESTRESS_MINOR_LOOPS))
    seed_q = QuantizedInputs(0.0, 2e6, 257)  # the seed: 257 levels on E >= 0, errtol = 0
    tau = p.material.relaxation_time
    t, minor, tc, creep = _ninety_signals(1e-3, 1500 if fast else 4000, tau)
    files, rows, sentences = [], [], []
    for case, preset, init, tt, ee in (("minor_loops", pre, "poled", t, minor),
                                       ("creep", p, "ninety", tc, creep)):  # fmt: skip
        for setup in ("seed", "hemkit"):
            if setup == "seed":
                m = _ferro(Ferroelectric90, fast, 1e-3, preset, input_set=seed_q)
                kw = {"exact": False, "ytol": 0.0}
            else:
                m = _ferro(Ferroelectric90, fast, 1e-3, preset)
                kw = {}
            ref = m.simulate(tt, ee, init).strain
            inv = invert(m, tt, ref, initial_state=init, **kw)
            name = f"{case}_{setup}"
            label = "seed set-up: 257 levels on [0, 2] MV/m, errtol = 0" if setup == "seed" else (
                "hemkit: 257 levels on [-2, 2] MV/m, E >= 0 searched (129), affine correction")  # fmt: skip
            if not fast or setup == "hemkit":  # the fast mode draws hemkit's set-up only
                files += _inverse_figures(out, name, ("3_12", "3_13"), tt, ee, ref, inv, "field",
                                          "strain", f"{case.replace('_', ' ')}, {label}")  # fmt: skip
            n_lev = int(inv.worst_case_calls)
            rows.append([case, setup, f"{np.abs(inv.residuals[1:]).max():.2e}", _matched(inv)[0],
                         f"{inv.mean_forward_calls:.3f}", int(inv.forward_calls.max()), n_lev])  # fmt: skip
            sentences.append(f"{case.replace('_', ' ')}, {setup} set-up: {_summary(inv, 100.0, '% strain')}")
    header = ["case", "set-up", "max |error|", "steps matched", "mean evaluations", "max", "bound"]
    seed_rows = [r for r in rows if r[1] == "seed"]
    return ReportItem(
        "fig3_12_13",
        "Figs. 3.12-3.13 - 90° strain inverse on E >= 0",
        files,
        "; ".join(sentences)
        + ". With the seed's set-up (errtol = 0) the search runs "
        + f"{seed_rows[0][4]} and {seed_rows[1][4]} evaluations per step on average (minor loops, "
        "creep; the seed: always log2(M - 1) = 8); hemkit's search takes one more at the end "
        "levels (errata E17). The minor-loop case uses "
        f"a compressive prestress of {PRESTRESS_MINOR_LOOPS / 1e6:g} MPa: with the preset's "
        f"{p.material.prestress / 1e6:g} MPa a unipolar field never switches dipoles back (F_+90 < 0 "
        "for E > 0) and the minor loops retrace without hysteresis. The creep case starts from the "
        "90-degree state.",
        md_table(header, rows),
    )


# ---------------------------------------------------------------------- Figs. 3.14-3.17
SMA_STRESSES_MAJOR = (1e8, 2e8, 4e8)
#: the seed's text says 300 MPa for Figs. 3.16-3.17, its captions 400 MPa: hemkit follows the text
SMA_STRESSES_MINOR = (1e8, 2e8, 3e8)
#: breakpoints of the prescribed minor-loop reference strain [-] (inner loops inside the major one)
MINOR_LOOP_STRAINS = (0.048, 0.006, 0.035, 0.015, 0.042, 0.022, 0.032, 0.006, 0.048)


#: heating / cooling rate limits [K/s] of the rate-limited study (Joule heating of a thin wire is
#: fast, passive cooling slower); FIG_3_17_RATES is the pair Figs. 3.16-3.17 show
RATE_LIMITS = ((1.0, 0.5), (2.0, 1.0), (5.0, 2.5), (10.0, 5.0), (20.0, 10.0))
FIG_3_17_RATES = (5.0, 2.5)
#: deadbands ytol [-] of the study (strain differences below them count as ties) at DEADBAND_RATES
DEADBANDS = (2e-4, 1e-3)
DEADBAND_RATES = (10.0, 5.0)


def _inner_loop_path(cyc, band, n):
    """A temperature path with inner loops inside the band of the thermal cycle ``(cyc, band)``.

    Full heating, then partial cooling and heating between the 50 % points of the two branches
    (each reversal inside the band), then complete cooling and heating.
    """
    half = cyc.size // 2
    mid = 0.5 * (band.max() + band.min())
    t_heat = float(np.interp(mid, band[:half][::-1], cyc[:half][::-1]))  # strain falls on heating
    t_cool = float(np.interp(mid, band[half:], cyc[half:]))
    w = t_heat - t_cool
    knots = [cyc.min(), cyc.max(), t_cool - 0.1 * w, t_heat - 0.2 * w, t_cool + 0.15 * w, t_heat - 0.35 * w,
             cyc.min(), cyc.max()]  # fmt: skip
    return np.interp(np.linspace(0.0, 1.0, n), np.linspace(0.0, 1.0, len(knots)), knots)


def _sma_inverse_model(fast):
    p = load_preset("sma_niti_illustrative")
    grid = GridParams(12, 12) if fast else p.grid
    inputs = SmaInputParams(p.input.temperature_min, p.input.temperature_max, p.input.n_temperature_levels,
                            (1e8, 2e8, 3e8, 4e8))  # fmt: skip
    return ShapeMemoryAlloy.from_preset(p, grid=grid, table="rates", input_set=inputs, dt=0.5), p


def _reference_major(t, sigma, mat, mass, peak=0.06):
    low = sigma / mat.austenite_modulus * mass
    return low + (peak - low) * 0.5 * (1 + np.cos(2 * np.pi * t / t[-1]))


def _reference_minor(t):
    knots = np.linspace(t[0], t[-1], len(MINOR_LOOP_STRAINS))
    return np.interp(t, knots, MINOR_LOOP_STRAINS)


def _minor_loop_figures(out, name, figs, sma, t, ref, sigma, cyc, band):
    """Figs. 3.16-3.17 with the rate-limited inverse: a forward run through inner loops beside it."""
    from ..plot import plot_inverse_case, plot_loops_forward_inverse

    up, down = FIG_3_17_RATES
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)  # counted in sma_rate_limited's table
        r = invert_rate_limited(sma, t, ref, heating_rate=up, cooling_rate=down,
                                initial_state="martensite_plus", stress=sigma)  # fmt: skip
    path = _inner_loop_path(cyc, band, cyc.size)
    fwd = sma.simulate(0.5 * np.arange(path.size), np.vstack([np.full(path.size, sigma), path]),
                       "martensite_plus").strain  # fmt: skip
    title = (f"minor loop, {sigma / 1e6:g} MPa, rate-limited inverse ({up:g} K/s heating, "
             f"{down:g} K/s cooling)")
    f1 = plot_inverse_case(t, ref, r.outputs, None, r.inputs, "temperature", "strain", r.limited, title)
    f2 = plot_loops_forward_inverse((path, fwd), (r.inputs, r.outputs), "temperature", "strain", title,
                                    ("forward model, thermal cycle with inner loops",
                                     "rate-limited inverse, then forward"))  # fmt: skip
    return [save_figure(f1, out, f"fig{figs[0]}_{name}.png"),
            save_figure(f2, out, f"fig{figs[1]}_{name}.png")]  # fmt: skip


def fig_3_14_17(out, fast):
    """Figs. 3.14-3.17: SMA temperature inverse at constant stress on prescribed strains."""
    sma, p = _sma_inverse_model(fast)
    tq = sma.temperature_levels
    mat = p.material
    mass = sma.grid.density_integral
    t = 0.5 * np.arange(300)
    files, rows, parts = [], [], {}
    for figs, kind, sigmas in ((("3_14", "3_15"), "major", SMA_STRESSES_MAJOR),
                               (("3_16", "3_17"), "minor", SMA_STRESSES_MINOR)):  # fmt: skip
        for sigma in sigmas:
            ref = _reference_major(t, sigma, mat, mass) if kind == "major" else _reference_minor(t)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", HemkitWarning)  # counted below
                inv = invert(sma, t, ref, initial_state="martensite_plus", stress=sigma)
            tag = f"{int(sigma / 1e6)}MPa"
            # reachable strains at this stress: oriented M+ (cold) down to the strain after
            # holding the hottest tabulated temperature
            hot = sma.simulate(t[:21], np.vstack([np.full(21, sigma), np.full(21, tq.maximum)]),
                               "martensite_plus").strain[-1]  # fmt: skip
            top = (mat.transformation_strain + sigma / mat.martensite_modulus) * mass
            reach = (ref[1:] <= top + 1e-9) & (ref[1:] >= hot - 1e-9)
            if not fast or sigma == 2e8:  # the fast mode draws one stress per reference
                cyc = np.concatenate(
                    [np.linspace(tq.minimum, tq.maximum, 255), np.linspace(tq.maximum, tq.minimum, 255)]
                )
                band = sma.simulate(
                    0.5 * np.arange(cyc.size), np.vstack([np.full(cyc.size, sigma), cyc]), "martensite_plus"
                ).strain
                if kind == "minor":  # Figs. 3.16-3.17: the rate-limited inverse, inner loops on both sides
                    files += _minor_loop_figures(out, f"{kind}_{tag}", figs, sma, t, ref, sigma, cyc, band)
                else:
                    files += _inverse_figures(out, f"{kind}_{tag}", figs, t, None, ref, inv, "temperature",
                                              "strain", f"{kind} loop, {sigma / 1e6:g} MPa",
                                              (cyc, band))  # fmt: skip
            err = np.abs(inv.residuals[1:])
            n_out = int((~reach).sum())
            jumps = np.diff(inv.inputs)
            reversals = count_reversals(inv.inputs)
            err_in = float(err[reach].max()) if reach.any() else float("nan")
            rows.append([kind, f"{sigma / 1e6:g}", f"{100 * hot:.2f}-{100 * top:.2f}", n_out,
                         f"{100 * err.max():.3f}", f"{100 * err_in:.3f}", int(inv.infeasible[1:].sum()),
                         int(inv.nonmonotone[1:].sum()), reversals, f"{np.abs(jumps).max():.1f}",
                         int(inv.forward_calls.max())])  # fmt: skip
            parts[(kind, sigma)] = (err.max(), n_out, top, inv.outputs[1:].max(), err_in, hot)
    header = ["reference", "stress [MPa]", "reachable strain [%]", "unreachable targets", "max |error| [%]",
              "max |error| reachable [%]", "flagged infeasible", "non-monotone brackets",
              "temperature reversals", "max jump [K]", "max evaluations"]  # fmt: skip
    worst = max(SMA_STRESSES_MAJOR, key=lambda s: parts[("major", s)][0])
    short = [s for s in SMA_STRESSES_MAJOR if parts[("major", s)][2] < 0.06]
    reach400 = parts[("major", 4e8)]
    sentence = (
        "Prescribed reference strains as in the seed: a major loop from 6 % down to the austenite strain "
        "and back (Figs. 3.14-3.15), and one with inner loops between 0.6 % and 4.8 % (Figs. 3.16-3.17, "
        "at 100/200/300 MPa as the seed's text says; its captions say 400 MPa). Every run starts from "
        "fully oriented martensite M+ (the state after cooling under load); the first inverse step "
        f"picks the temperature. Greatest major-loop error at {worst / 1e6:g} MPa "
        f"({100 * parts[('major', worst)][0]:.2f} % strain; on reachable targets "
        + ", ".join(f"{s / 1e6:g} MPa {100 * parts[('major', s)][4]:.2f} %" for s in SMA_STRESSES_MAJOR)
        + "). "
    )
    if short:
        sentence += (
            "The 6 % peak is unreachable at "
            + ", ".join(
                f"{s / 1e6:g} MPa (fully oriented M+ gives {100 * parts[('major', s)][2]:.2f} %)"
                for s in short
            )  # fmt: skip
            + "; "
        )
    sentence += (
        f"at 400 MPa the preset reaches {100 * reach400[3]:.2f} % ("
        + (
            "so, unlike the seed, where 400 MPa could not produce 6 %, the 400 MPa peak is matched"
            if reach400[3] >= 0.06 - 1e-4
            else "short of 6 %, as in the seed"
        )  # fmt: skip
        + f"), but its low end is unreachable too: {tq.maximum:g} K leaves {100 * reach400[5]:.2f} % strain "
        "(complete austenite needs more). Unreachable steps get the closest tabulated temperature. The "
        f"{tq.n_levels} temperature levels are {tq.step:.2f} K apart; where the strain falls "
        "steeply with T one level moves it by more than a slowly moving target does per step, so "
        "the greedy one-step inverse overshoots and corrects on the other branch of the hysteresis: "
        "the temperature alternates between heating and cooling while the strain stays within "
        f"{100 * max(r[4] for r in parts.values()):.2f} % strain on reachable targets. "
        f"Figs. 3.16-3.17 show the rate-limited inverse ({FIG_3_17_RATES[0]:g} K/s heating, "
        f"{FIG_3_17_RATES[1]:g} K/s cooling; item sma_rate_limited), whose temperature path traces "
        "inner loops; the table's rows are the unlimited bisection inverse. "
        "Temperature reversals count the changes of direction of the commanded temperature "
        "(a heater and passive cooling cannot follow fast ones). The twinned martensite of "
        "docs/sma-model.md carries no strain, so heating under tension only contracts; the "
        "remaining non-monotone brackets come from thermally activated detwinning near rho sigma_R "
        "(order 1e-7 strain per level). The seed's Algorithm 4 needs up to 11 evaluations for 200 levels; "
        f"hemkit's search needed at most {max(r[-1] for r in rows)} (ceil(log2(201)) = 8 suffice)."
    )
    return ReportItem(
        "fig3_14_17",
        "Figs. 3.14-3.17 - SMA temperature inverse at constant stress",
        files,
        sentence,
        md_table(header, rows),
    )


# ------------------------------------------------------------- rate-limited inverse study
def sma_rate_limited(out, fast):
    """Tracking error and temperature reversals of the rate-limited SMA inverse against the limit."""
    sma, p = _sma_inverse_model(fast)
    mat = p.material
    mass = sma.grid.density_integral
    t = 0.5 * np.arange(300)
    cases = (("major", 2e8), ("minor", 1e8), ("minor", 2e8))
    header = ["reference", "stress [MPa]", "heating / cooling limit [K/s]", "RMS error [%]",
              "max |error| [%]", "temperature reversals", "max step [K]", "limited steps"]  # fmt: skip
    rows, rms = [], {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)  # counted in the table
        for kind, sigma in cases:
            ref = _reference_major(t, sigma, mat, mass) if kind == "major" else _reference_minor(t)
            inv = invert(sma, t, ref, initial_state="martensite_plus", stress=sigma)
            res = inv.residuals[1:]
            rows.append([kind, f"{sigma / 1e6:g}", "none (bisection)",
                         f"{100 * np.sqrt(np.mean(res**2)):.3f}", f"{100 * np.abs(res).max():.3f}",
                         count_reversals(inv.inputs), f"{np.abs(np.diff(inv.inputs)).max():.1f}",
                         int(inv.infeasible[1:].sum())])  # fmt: skip
            for up, down in RATE_LIMITS:
                r = invert_rate_limited(sma, t, ref, heating_rate=up, cooling_rate=down,
                                        initial_state="martensite_plus", stress=sigma)  # fmt: skip
                rms[(kind, sigma, up)] = r.rms_error
                rows.append([kind, f"{sigma / 1e6:g}", f"{up:g} / {down:g}", f"{100 * r.rms_error:.3f}",
                             f"{100 * r.max_abs_error:.3f}", r.reversals,
                             f"{np.abs(np.diff(r.inputs)).max():.2f}", int(r.limited[1:].sum())])  # fmt: skip
            up, down = DEADBAND_RATES
            for ytol in DEADBANDS:  # strain differences below ytol count as ties
                r = invert_rate_limited(sma, t, ref, heating_rate=up, cooling_rate=down, ytol=ytol,
                                        initial_state="martensite_plus", stress=sigma)  # fmt: skip
                rows.append([kind, f"{sigma / 1e6:g}", f"{up:g} / {down:g}, ytol {100 * ytol:g} %",
                             f"{100 * r.rms_error:.3f}", f"{100 * r.max_abs_error:.3f}", r.reversals,
                             f"{np.abs(np.diff(r.inputs)).max():.2f}", int(r.limited[1:].sum())])  # fmt: skip
    slow, fast_lim = RATE_LIMITS[0][0], RATE_LIMITS[-1][0]
    falls = all(rms[(k, s, RATE_LIMITS[i][0])] > rms[(k, s, RATE_LIMITS[i + 1][0])]
                for k, s in cases for i in range(len(RATE_LIMITS) - 1))  # fmt: skip
    return ReportItem(
        "sma_rate_limited",
        "SMA temperature inverse with heating/cooling rate limits",
        [write_csv(out, "sma_rate_limited.csv", header, rows)],
        "The rate-limited inverse (hemkit.inverse.invert_rate_limited) searches only the temperature "
        "levels reachable within the 0.5 s step from the previous commanded temperature and takes the "
        "closest strain; through the flat part of the hysteresis band it ramps at the full rate. "
        "RMS strain error on the minor loop at 100 MPa: "
        + ", ".join(f"{up:g} K/s {100 * rms[('minor', 1e8, up)]:.2f} %" for up, _ in RATE_LIMITS)
        + f". Between {slow:g} and {fast_lim:g} K/s heating the error "
        + ("falls" if falls else "does not always fall")
        + " as the limit rises (every case); the unlimited bisection inverse is more accurate but "
        "commands jumps of tens of kelvin. Reversals remain where the strain is steep in T: one "
        "level moves the strain more than the target moves per step, so the closest output "
        "alternates between neighbouring levels; a deadband (ytol, last rows per case) counts small "
        "strain differences as ties, which also lets the ramp through nearly flat stretches.",
        md_table(header, rows),
    )


# ---------------------------------------------------------------------------- SMA loops
SMA_TEMPERATURES = (250.0, 300.0, 350.0, 370.0)
SMA_ISOBARIC_STRESSES = (5e7, 1.5e8, 3e8)


def fig_sma_loops(out, fast):
    """The SMA model's isothermal stress-strain and isobaric temperature-strain loops."""
    from ..plot import plot_sma_isobaric, plot_sma_isothermal

    p = load_preset("sma_niti_illustrative")
    m = ShapeMemoryAlloy.from_preset(p, grid=GridParams(12, 12) if fast else GridParams(24, 24))
    n = 201 if fast else 601
    iso, residual = [], {}
    cool = np.linspace(400.0, min(SMA_TEMPERATURES), n)
    for temp in SMA_TEMPERATURES:
        # stress-free cooling from austenite to the test temperature, then load and unload
        path = cool[cool >= temp]
        st = m.simulate(0.5 * np.arange(path.size), np.vstack([np.zeros(path.size), path]), "austenite")
        load = np.concatenate([np.linspace(0.0, 6e8, n), np.linspace(6e8, 0.0, n)])
        r = m.simulate(0.5 * np.arange(load.size), np.vstack([load, np.full(load.size, temp)]),
                       st.final_state)  # fmt: skip
        iso.append((temp, load, r.strain))
        residual[temp] = float(r.strain[-1])
    bar = []
    temps = np.concatenate([np.linspace(400.0, 250.0, n), np.linspace(250.0, 400.0, n)])
    gained = {}
    for sigma in SMA_ISOBARIC_STRESSES:
        r = m.simulate(
            0.5 * np.arange(temps.size), np.vstack([np.full(temps.size, sigma), temps]), "austenite"
        )
        bar.append((sigma, temps, r.strain))
        gained[sigma] = float(r.strain[n - 1] - r.strain[0])
    files = [
        save_figure(plot_sma_isothermal(iso, "isothermal load-unload after stress-free cooling"), out,
                    "sma_isothermal.png"),
        save_figure(plot_sma_isobaric(bar), out, "sma_isobaric.png"),
    ]  # fmt: skip
    rows = [[f"{t:g} K", f"{100 * residual[t]:.2f}"] for t in SMA_TEMPERATURES]
    lat = m.latent_heat / 6450.0 / 1e3
    return ReportItem(
        "sma_loops",
        "SMA model - isothermal and isobaric loops (preset sma_niti_illustrative)",
        files,
        "Residual strain after loading to 600 MPa and unloading: "
        + ", ".join(f"{t:g} K {100 * residual[t]:.2f} %" for t in SMA_TEMPERATURES)
        + " (shape memory below M_f, pseudoelastic closure above A_f). Transformation strain gained "
        "on cooling under load: "
        + ", ".join(f"{s / 1e6:g} MPa {100 * g:.2f} %" for s, g in gained.items())
        + f" (partial orientation at low stress). Latent heat implied: {lat:.1f} J/g (NiTi: 15-25 J/g).",
        md_table(["temperature", "residual strain [%]"], rows),
    )


# ---------------------------------------------------------------------------- Table 3.2
#: the seed's Table 3.2: M -> (forward calls per step, inverse/forward time ratio)
SEED_TABLE_3_2 = {129: (5.0287, 7.8025), 257: (5.9904, 8.7481), 513: (6.9589, 10.010), 1025: (7.9206, 11.336)}


def table_3_2(out, fast):
    """Table 3.2: forward evaluations per inverse step."""
    p = load_preset("pzt_180deg_smith2005")
    t, e = biased_minor_loops()
    reps = 1 if fast else 8
    e = np.tile(e, reps)
    t = 0.05 * np.arange(e.size)
    rows, calls_by_m = [], {}
    for n in (7, 8, 9, 10):
        size = 2**n + 1
        q = QuantizedInputs(-2e6, 2e6, size)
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
        calls_by_m[size] = (calls, ratio)
        seed_calls, seed_ratio = SEED_TABLE_3_2[size]
        rows.append([size, f"{calls:.3f}", f"{seed_calls}", f"{calls - seed_calls:+.3f}", f"{ratio:.3f}",
                     f"{seed_ratio}", f"{ratio / (calls + 1):.2f}"])  # fmt: skip
    header = ["M", "avg evaluations", "seed calls", "difference", "inverse/forward time", "seed ratio",
              "time ratio / (evaluations + 1)"]  # fmt: skip
    sizes = sorted(calls_by_m)
    diffs = np.array([calls_by_m[s][0] - SEED_TABLE_3_2[s][0] for s in sizes])
    growth = np.diff([calls_by_m[s][0] for s in sizes])
    seed_growth = np.diff([SEED_TABLE_3_2[s][0] for s in sizes])
    per_pass = np.array([calls_by_m[s][1] / (calls_by_m[s][0] + 1) for s in sizes])
    seed_per_call = np.array([SEED_TABLE_3_2[s][1] / SEED_TABLE_3_2[s][0] for s in sizes])
    return ReportItem(
        "table3_2",
        "Table 3.2 - 180° inverse cost against M",
        [write_csv(out, "table3_2.csv", header, rows)],
        f"Evaluations per step grow by {growth.min():.2f}-{growth.max():.2f} per doubling of M (seed "
        f"{seed_growth.min():.2f}-{seed_growth.max():.2f}). hemkit's count runs {diffs.min():+.2f} to "
        f"{diffs.max():+.2f} against the seed's"
        + (
            ": about one above, because the seed stops a step's search once the error is below its "
            "tolerance (Algorithm 1's while condition) while hemkit bisects to the exact level and then "
            "applies the affine correction"
            if 0.5 <= diffs.mean() <= 1.5
            else f" (mean {diffs.mean():+.2f}; the seed's early stop on a tolerance against hemkit's "
            "bisection to the exact level would predict about +1)"
        )
        + ". The inverse/forward time "
        f"ratio is {per_pass.min():.2f}-{per_pass.max():.2f}x the number of forward passes (evaluations "
        f"+ the state update), the seed's {seed_per_call.min():.2f}-{seed_per_call.max():.2f}x its call "
        "count.",
        md_table(header, rows),
    )


ITEMS = [fig_3_8_9, fig_3_12_13, fig_3_14_17, sma_rate_limited, fig_sma_loops, table_3_2]
