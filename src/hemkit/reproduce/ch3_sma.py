"""Chapter 3 of the seed, the SMA part: Figs. 3.14-3.17, the rate-limited inverse and the SMA loops.

Re-exported by :mod:`hemkit.reproduce.ch3`, whose ``ITEMS`` keeps the chapter order.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..exceptions import HemkitWarning
from ..inverse import invert
from ..inverse.rate_limited import count_reversals, invert_rate_limited
from ..models import ShapeMemoryAlloy
from ..params import GridParams, SmaInputParams, load_preset
from ._common import ReportItem, md_table, save_figure, write_csv
from ._inverse_case import _inverse_figures

#: relative tolerance (of the output range) below which a step counts as matched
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

    Every reversal lies on a major branch, where the strain moves (a reversal inside the flat
    band would only draw a line): heat to where the major heating branch has recovered 60 %
    of the strain, cool to where the cooling branch is 40 % recovered, heat to 80 %, cool to
    20 %, then complete heating and cooling.
    """
    half = cyc.size // 2
    hi, lo = band.max(), band.min()

    def heating(f):  # T on the heating branch with a fraction f of the strain recovered
        return float(np.interp(hi - f * (hi - lo), band[:half][::-1], cyc[:half][::-1]))

    def cooling(f):  # T on the cooling branch with a fraction f still recovered
        return float(np.interp(hi - f * (hi - lo), band[half:], cyc[half:]))

    knots = [cyc.min(), heating(0.6), cooling(0.4), heating(0.8), cooling(0.2), cyc.max(), cyc.min()]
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


def _fig_3_14_17_sentence(parts, rows, tq) -> str:
    """The report sentence of Figs. 3.14-3.17 from the per-run summaries ``parts`` and table ``rows``."""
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
    return sentence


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
    sentence = _fig_3_14_17_sentence(parts, rows, tq)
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
