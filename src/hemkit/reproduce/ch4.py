"""Chapter 4 of the seed: inverse-compensated sliding mode control of the PZT rod actuator.

Items: the feasibility bounds of sec. 4.3.2, Figs. 4.1-4.5 for the two cases of sec. 4.4, the
e_max procedure, and the chatter comparison (sign / boundary layer / super-twisting). The SMA
bender experiments of sec. 4.5 (Figs. 4.6-4.8) are a separate item list: append their functions
to ``ITEMS`` (each ``item(out, fast) -> ReportItem``).
"""

from __future__ import annotations

import math
import warnings
from functools import lru_cache

import numpy as np

from ..controllers import (
    BoundaryLayerController,
    SlidingModeController,
    SuperTwistingController,
    check_reference,
    estimate_e_max,
    reachable_strain_range,
    sinusoid_feasibility,
)
from ..exceptions import HemkitWarning
from ..loops.sliding_mode import build_sliding_mode_models, simulate_closed_loop
from ..params import GridParams
from ._ch4_fig42 import _loop_width, fig_4_2_sentence, fig_4_2_verdict
from ._common import NOT_AT_FAST, ReportItem, md_table, save_figure, write_csv

#: numbers printed in the seed's sec. 4.4
SEED = {
    "lam": 10.0,
    "eta": 1e-3,
    "e_max": (0.56184, 1.6855),
    "max_e": (5e-6, 1.5e-5),
    "eps_max": 1.0125e-3,
    "rate_rhs": 7.8834e-1,
    "lhs_max": -1.0120e-4,
    "lhs_rate": 1.2717e-2,
}
DT = 1e-4
N_EVERY = 10
FREQ = 10.0  # Hz
AMPLITUDE = 1e-4  # 0.02 % peak-to-peak
OFFSET = 3e-4  # 0.03 %
#: not in the seed: an offset at which the trough is reachable with E >= 0 (labelled as such)
FEASIBLE_OFFSET = 4e-4
#: runs of the e_max procedure (sec. 4.4.1) from the low guess 0.01
E_MAX_RUNS = 40
#: What ``--fast`` changes in this chapter (the report's banner).
FAST_CHANGES = ("16 x 16 plant and inverse grids instead of the preset's 80 x 80 (the same 5000 steps); "
                "case 2 is marked not supported where the 5 % parameter error cannot move the 16 x 16 "
                "inverse; the bender items (Figs. 4.6-4.8) use an 8 x 8 grid, 50 Hz and shorter records")


def _rel(ours, seed):
    d = (ours - seed) / abs(seed) * 100
    return f"{'+' if d >= 0 else ''}{d:.1f}%"


@lru_cache(maxsize=2)
def _models(fast: bool):
    grid = GridParams(16, 16) if fast else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)
        plant, inv1, rod = build_sliding_mode_models(grid=grid, dt=DT, control_every=N_EVERY)
        _, inv2, _ = build_sliding_mode_models(grid=grid, dt=DT, control_every=N_EVERY, inverse_error=0.05)
    return plant, inv1, inv2, rod


@lru_cache(maxsize=2)
def _inverse_log_mean(fast: bool):
    grid = GridParams(16, 16) if fast else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)
        return build_sliding_mode_models(grid=grid, dt=DT, control_every=N_EVERY, inverse_error=0.05,
                                         log_mean_error=True)[1]  # fmt: skip


def _reference(fast: bool, offset: float = OFFSET, n_steps: int | None = None):
    n = n_steps or 5000  # both modes: five periods (the troughs and the peaks after them)
    t = DT * np.arange(n)
    w = 2 * np.pi * FREQ
    return t, AMPLITUDE * np.sin(w * t) + offset, AMPLITUDE * w * np.cos(w * t)


def _saturation_sentence(r1, r2) -> str:
    """Where the largest |e| comes from, computed (saturated steps give e = eps_mat(E_sat) - u)."""
    parts = []
    for i, r in enumerate((r1, r2)):
        feas = r.max_abs_inversion_error_feasible
        if not np.isfinite(feas):
            parts.append(f"case {i + 1}: every step has the inverse saturated")
        elif r.max_abs_inversion_error > feas:
            parts.append(f"case {i + 1}: the largest |e| comes from the saturated steps "
                         f"(about K/b there); over the unsaturated steps max |e| is {feas:.3g}")  # fmt: skip
        else:
            parts.append(f"case {i + 1}: the largest |e| ({feas:.3g}) occurs on unsaturated steps")
    return "; ".join(parts) + "."


def _where(r):
    """Where the saturated steps' field sits (computed, e.g. 'all at E = 0 MV/m')."""
    e = np.unique(r.field[r.saturated])
    if e.size == 0:
        return "none"
    return "at E = " + ", ".join(f"{v / 1e6:g}" for v in e[:3]) + " MV/m" + (" ..." if e.size > 3 else "")


def _run(fast, inverse, controller, offset=OFFSET, n_steps=None, **kw):
    plant, _, _, rod = _models(fast)
    t, yd, dyd = _reference(fast, offset, n_steps)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)  # counted in the response and reported
        return simulate_closed_loop(plant, rod, controller, t, yd, reference_derivative=dyd,
                                    inverse_model=inverse, control_every=N_EVERY, **kw)  # fmt: skip


@lru_cache(maxsize=2)
def _cases(fast: bool):
    plant, inv1, inv2, rod = _models(fast)
    out = []
    for inv, e_max in zip((inv1, inv2), SEED["e_max"], strict=True):
        c = SlidingModeController(rod, lam=SEED["lam"], eta=SEED["eta"], e_max=e_max)
        out.append(_run(fast, inv, c))
    return tuple(out)


def feasibility_4_3_2(out, fast):
    """Sec. 4.3.2: both bounds for the seed's reference, the p. 72 numbers, the general check."""
    plant, _, _, rod = _models(fast)
    mat = plant.material
    w = 2 * math.pi * FREQ
    de_max = 2e6 / (N_EVERY * DT)  # E_max / control period: reproduces the seed's 7.8834e-1
    t, yd, dyd = _reference(fast)
    reach = reachable_strain_range(plant, duration=float(t[-1]), field_max=2e6, initial_state="poled")
    res = {A: sinusoid_feasibility(mat, rod, amplitude=A, frequency=w, offset=OFFSET, field_max=2e6,
                                   field_rate_max=de_max, reachable=reach)
           for A in (AMPLITUDE, 2 * AMPLITUDE)}  # fmt: skip
    high = sinusoid_feasibility(mat, rod, amplitude=AMPLITUDE, frequency=w, offset=FEASIBLE_OFFSET,
                                field_max=2e6, field_rate_max=de_max, reachable=reach)  # fmt: skip
    rows = []
    for A, r in res.items():
        for i in r.inequalities:
            rows.append(
                [f"{A:g}", i.name, f"{i.lhs:.5g}", i.sense, f"{i.rhs:.5g}", "yes" if i.holds else "NO"]
            )
    slipped = res[2 * AMPLITUDE].r + rod.a * OFFSET / rod.b
    files = [write_csv(out, "ch4_feasibility.csv", ["A", "inequality", "lhs", "sense", "rhs", "holds"], rows)]
    chk = check_reference(plant, rod, t, yd, reference_derivative=dyd)
    low_need = float(chk.required_strain.min())
    e0 = plant.simulate(t[:11], np.zeros(11), "poled").strain[-1]
    r1 = res[AMPLITUDE]
    sentence = (
        f"eps_max (4.16) = {r1['max_strain (4.17)'].rhs:.5g} (seed {SEED['eps_max']:.5g}, "
        f"{_rel(r1['max_strain (4.17)'].rhs, SEED['eps_max'])}); the seed's rate bound (4.23) right side "
        f"= {r1['rate (4.23, seed)'].rhs:.5g} (seed {SEED['rate_rhs']:.5g}, "
        f"{_rel(r1['rate (4.23, seed)'].rhs, SEED['rate_rhs'])}) with dE_max = E_max/(N h). The seed's "
        f"left sides {SEED['lhs_max']:.4g} and {SEED['lhs_rate']:.4g} are reproduced only with A = 2e-4 "
        f"(the peak-to-peak value) and the sign of -aK/b flipped: {slipped:.4g} and "
        f"{res[2 * AMPLITUDE]['rate (4.23, seed)'].lhs:.4g}; with the described A = 1e-4 and the correct "
        f"sign the left sides are {r1['max_strain (4.17)'].lhs:.4g} and {r1['rate (4.23, seed)'].lhs:.4g} "
        f"(the seed's bounds and the all-states min_strain "
        f"{'hold' if all(i.holds for i in r1.inequalities[:5]) else 'do NOT all hold'}). These necessary "
        f"conditions miss the real limit: the general check via (4.15) needs eps_mat down to "
        f"{low_need:.4g} while the poled material gives {e0:.4g} at E = 0 (and the inverse searches "
        f"E >= 0), so {chk.n_infeasible} of {t.size} steps are unreachable "
        f"({'feasible' if chk.feasible else 'NOT feasible'} as described). The bound from the strain "
        f"reachable from the poled state with 0 <= E <= 2 MV/m over the run (E = 0 held: "
        f"{reach[0]:.4g}; not in the seed) {'holds' if r1['min_strain (reachable)'].holds else 'FAILS'}: "
        f"{r1['min_strain (reachable)'].lhs:.4g} >= {reach[0]:.4g} is "
        f"{'true' if r1['min_strain (reachable)'].holds else 'false'}, so the seed's reference is "
        f"{'feasible' if r1.feasible else 'declared infeasible at its troughs'}; with the offset 0.04% it "
        f"{'holds' if high['min_strain (reachable)'].holds else 'fails'} "
        f"({high['min_strain (reachable)'].lhs:.4g} >= {reach[0]:.4g})."
    )
    conclusions = {
        "seed's bounds (A = 1e-4)": "hold" if all(i.holds for i in r1.inequalities[:5]) else "fail",
        "general check (4.15)": "feasible" if chk.feasible else "not feasible",
        "reachable bound": "holds" if r1["min_strain (reachable)"].holds else "fails",
        "reachable bound, offset 0.04%": "holds" if high["min_strain (reachable)"].holds else "fails",
    }
    return ReportItem("ch4_feasibility", "Sec. 4.3.2 - feasibility of the reference (4.14)-(4.23)", files,
                      sentence, md_table(["A", "inequality", "lhs", "", "rhs", "holds"], rows),
                      conclusions=conclusions)  # fmt: skip


def _parameter_error_effect(fast):
    """Max strain difference of the exact and the 5%-off inverse models on a probe field cycle."""
    def diff(inv1, inv2):
        k = np.arange(201)
        e = 1e6 * 0.5 * (1 - np.cos(2 * np.pi * k / 100))  # 0-1 MV/m at the inverse's step
        t = inv1.dt * k
        return float(np.abs(inv1.simulate(t, e, "poled").strain - inv2.simulate(t, e, "poled").strain).max())

    plant, inv1, inv2, _ = _models(fast)
    here = diff(inv1, inv2)
    full = here if not fast else diff(*_models(False)[1:3])
    level = plant.material.piezoelectric_constant * plant.table.inputs.step
    return here, full, level


def _figs_4_1_to_4_5_plots(out, plant, cases) -> tuple[list, tuple]:
    """The five figures and the Fig. 4.2 variant; the loop widths (closed-loop range, bipolar)."""
    from ..plot import (
        plot_closed_loop_field,
        plot_closed_loop_hysteresis,
        plot_inversion_error,
        plot_sliding_surface,
        plot_tracking,
    )
    from ..plot.control import plot_field_strain_loops

    files = [
        save_figure(plot_tracking(cases), out, "fig4_1_tracking.png"),  # no title: its legend is on top
        save_figure(plot_closed_loop_hysteresis(cases), out, "fig4_2_hysteresis.png",
                    "Fig. 4.2: output strain against the field in the closed loop"),
        save_figure(plot_inversion_error(cases, SEED["e_max"]), out, "fig4_3_inversion_error.png",
                    "Fig. 4.3: inversion error e"),
        save_figure(plot_closed_loop_field(cases), out, "fig4_4_field.png", "Fig. 4.4: the applied field"),
        save_figure(plot_sliding_surface(cases, SEED["lam"]), out, "fig4_5_surface.png",
                    "Fig. 4.5: the sliding surface"),
    ]
    # Fig. 4.2: how wide the plant's loop is over the field range the loop used, and a variant
    e_hi = float(cases[0][1].field.max())
    w_cl, span_cl, e_a, eps_a = _loop_width(plant, 0.0, e_hi)
    w_bi, span_bi, e_b, eps_b = _loop_width(plant, -2e6, 2e6)
    files.append(save_figure(plot_field_strain_loops([
        (f"0-{e_hi / 1e6:.3g} MV/m (the closed loop's range): width {w_cl * 1e2:.2g} %", e_a, eps_a),
        (f"±2 MV/m open loop [variant, not in the seed]: width {w_bi * 1e2:.3g} %", e_b, eps_b)]),
        out, "fig4_2_variant_loops.png",
        "Fig. 4.2 variant: the plant's open-loop strain-field loops"))  # fmt: skip
    return files, (e_hi, w_cl, span_cl, w_bi, span_bi)


_CASES_HEADER = ["run", "e_max used", "seed max abs e", "max abs e", "max abs e unsaturated", "b max abs e",
                 "rms err", "max err", "rms rel err %", "saturated steps", "iter mean/max",
                 "no fixed point (cycled)", "hit max_iter"]  # fmt: skip


def _cases_table(fast, inv1, inv2, rod, r1, r2) -> tuple[list, tuple]:
    """ch4_cases.csv's rows: the two cases, the ln(F_c_bar) reading, the reachable offset."""
    # extra rows, labelled: the 5% applied to mu_c = ln(F_c_bar) (eq. 2.33 notation); the
    # reachable-offset variant of both cases
    c2 = SlidingModeController(rod, lam=SEED["lam"], eta=SEED["eta"], e_max=SEED["e_max"][1])
    r2_log = _run(fast, _inverse_log_mean(fast), c2)
    c1 = SlidingModeController(rod, lam=SEED["lam"], eta=SEED["eta"], e_max=SEED["e_max"][0])
    v1 = _run(fast, inv1, c1, FEASIBLE_OFFSET)
    v2 = _run(fast, inv2, c2, FEASIBLE_OFFSET)
    rows = []
    runs = [("case 1 (seed set-up)", r1, 0), ("case 2 (seed set-up)", r2, 1),
            ("case 2, 5% on ln(F_c_bar) [not the seed's reading]", r2_log, 1),
            ("case 1, offset 0.04% [not in the seed]", v1, 0),
            ("case 2, offset 0.04% [not in the seed]", v2, 1)]  # fmt: skip
    for name, r, i in runs:
        it = r.iteration_stats()
        ch = r.chatter()
        rows.append([name, f"{SEED['e_max'][i]:g}", f"{SEED['max_e'][i]:.2g}",
                     f"{r.max_abs_inversion_error:.3g}", f"{r.max_abs_inversion_error_feasible:.3g}",
                     f"{r.max_abs_be:.4g}",
                     f"{ch['rms_tracking_error']:.3g}", f"{ch['max_tracking_error']:.3g}",
                     f"{ch['rms_relative_error'] * 100:.2f}", int(r.saturated.sum()),
                     f"{it['mean']:.2f}/{it['max']}", r.n_cycled, r.n_max_iter])  # fmt: skip
    return rows, (v1, v2)


def _case_sentences(r1, r2) -> list[str]:
    """One sentence per case: max |e| and b max|e| against the seed, rms error, saturation."""
    n = r1.timepts.size
    s = []
    for i, r in enumerate((r1, r2)):
        s.append(
            f"case {i + 1}: max |e| = {r.max_abs_inversion_error:.3g} (seed {SEED['max_e'][i]:.2g}, "
            f"{_rel(r.max_abs_inversion_error, SEED['max_e'][i])}), b max|e| = {r.max_abs_be:.4g} vs the "
            f"seed's e_max {SEED['e_max'][i]:g} ({'within' if r.max_abs_be <= SEED['e_max'][i] else 'above'} "
            f"it, {_rel(r.max_abs_be, SEED['e_max'][i])}); rms tracking error "
            f"{r.chatter()['rms_tracking_error']:.3g} ({r.chatter()['rms_relative_error'] * 100:.1f}% "
            f"relative), {int(r.saturated.sum())} of {n} steps with the inverse saturated ({_where(r)})"
        )  # fmt: skip
    return s


def _case2_sentence(fast, plant, inv1, rod, r2) -> tuple[str, bool, bool]:
    """Case 2's sentence: is its 5% parameter error visible here, what sets its larger max|e|.

    Returns the sentence, whether case 2 is supported at this resolution and whether the exact
    inverse with case 2's e_max gives the same max |e| (within 10 %).
    """
    d_here, d_full, level = _parameter_error_effect(fast)
    c1_big = _run(fast, inv1, SlidingModeController(rod, lam=SEED["lam"], eta=SEED["eta"],
                                                    e_max=SEED["e_max"][1]))  # fmt: skip
    case2_supported = not (fast and d_here < 0.1 * d_full)
    same_gain = (abs(c1_big.max_abs_inversion_error - r2.max_abs_inversion_error)
                 <= 0.1 * r2.max_abs_inversion_error)
    if not case2_supported:
        case2 = (f"Case 2 is not supported at fast resolution: on the {plant.grid.shape[0]}x"
                 f"{plant.grid.shape[1]} grid the 5% error changes the inverse's strain by only "
                 f"{d_here:.2g} on a 0-1 MV/m probe cycle ({d_full:.2g} on 80 x 80), so its rows differ "
                 "from case 1 through e_max alone")  # fmt: skip
    else:
        case2 = (f"The 5% error changes the inverse's strain by at most {d_here:.2g} on a 0-1 MV/m probe "
                 f"cycle ({d_here / level:.2g} of one field level's d dE = {level:.3g})")  # fmt: skip
    case2 += (f"; the exact inverse with case 2's e_max = {SEED['e_max'][1]:g} gives max |e| = "
              f"{c1_big.max_abs_inversion_error:.3g} (case 2: {r2.max_abs_inversion_error:.3g}): "
              + ("the larger max |e| of case 2 comes from its larger switching gain, not from the "
                 "parameter error" if same_gain else "the parameter error itself changes max |e|")
              + ".")  # fmt: skip
    return case2, case2_supported, same_gain


def _figs_conclusions(r1, r2, case2_supported, same_gain, w_cl, span_cl) -> dict[str, str]:
    """The item's conclusions (compared between fast and full runs)."""
    conclusions = {}
    for i, r in enumerate((r1, r2)):
        conclusions[f"case {i + 1}: b max|e| vs the seed's e_max"] = (
            "within" if r.max_abs_be <= SEED["e_max"][i] else "above")
        conclusions[f"case {i + 1}: largest |e| on"] = (
            "saturated steps" if r.max_abs_inversion_error > r.max_abs_inversion_error_feasible
            else "unsaturated steps")  # fmt: skip
    conclusions["case 2's larger max|e| from"] = (
        NOT_AT_FAST if not case2_supported else "switching gain" if same_gain else "parameter error")
    conclusions["Fig. 4.2"] = fig_4_2_verdict(w_cl, span_cl)
    return conclusions


def figs_4_1_to_4_5(out, fast):
    """Figs. 4.1-4.5: the two cases of sec. 4.4 (exact and 5%-off inverse parameters)."""
    plant, inv1, inv2, rod = _models(fast)
    r1, r2 = _cases(fast)
    labels = ("case 1 (exact inverse)", r"case 2 (5 % error in $\mu_c$, $\sigma_c$, $\sigma_I$)")
    files, (e_hi, w_cl, span_cl, w_bi, span_bi) = _figs_4_1_to_4_5_plots(
        out, plant, list(zip(labels, (r1, r2), strict=True))
    )
    r1.to_csv(out / "ch4_case1.csv")
    r2.to_csv(out / "ch4_case2.csv")
    files += ["ch4_case1.csv", "ch4_case2.csv"]
    rows, (v1, v2) = _cases_table(fast, inv1, inv2, rod, r1, r2)
    files.append(write_csv(out, "ch4_cases.csv", _CASES_HEADER, rows))
    it = r1.iteration_stats()
    case2, case2_supported, same_gain = _case2_sentence(fast, plant, inv1, rod, r2)
    fig42 = fig_4_2_sentence(e_hi, w_cl, span_cl, w_bi, span_bi, plant.material.prestress)
    sentence = (
        "; ".join(_case_sentences(r1, r2))
        + f". {_saturation_sentence(r1, r2)} The seed's implicit coupling: fixed-point iteration "
        "from "
        f"y_k needed {it['mean']:.2f} evaluations per update on average (max {it['max']}); "
        f"{r1.n_cycled} of {int(r1.update.sum())} updates have no fixed point (the iteration cycles: "
        f"quantized field and sign law; a count, not a failure) and keep the last iterate, "
        f"{r1.n_max_iter} hit max_iter. With the offset raised to 0.04% "
        "(reachable; not in the seed) the rms relative errors are "
        f"{v1.chatter()['rms_relative_error'] * 100:.2f}% and "
        f"{v2.chatter()['rms_relative_error'] * 100:.2f}%. " + case2 + " " + fig42
    )  # fmt: skip
    conclusions = _figs_conclusions(r1, r2, case2_supported, same_gain, w_cl, span_cl)
    return ReportItem("ch4_figs", "Figs. 4.1-4.5 - inverse-compensated sliding mode control (90° PZT rod)",
                      files, sentence, md_table(_CASES_HEADER, rows), conclusions=conclusions)  # fmt: skip


@lru_cache(maxsize=2)
def e_max_runs(fast: bool) -> list:
    """The e_max procedure from 0.01 for both cases and offsets: [(case, seed index, all, unsat)].

    ``all``/``unsat``: :func:`estimate_e_max` results measured over all steps / over the
    unsaturated steps (safety 1.1), at most :data:`E_MAX_RUNS` runs each.
    """
    plant, inv1, inv2, rod = _models(fast)
    out = []
    for i, (inv, offset) in enumerate(((inv1, OFFSET), (inv2, OFFSET), (inv1, FEASIBLE_OFFSET),
                                       (inv2, FEASIBLE_OFFSET))):  # fmt: skip
        case = f"case {i % 2 + 1}" + ("" if offset == OFFSET else ", offset 0.04% [not in the seed]")

        def run(e, inv=inv, offset=offset):
            return _run(
                fast, inv, SlidingModeController(rod, lam=SEED["lam"], eta=SEED["eta"], e_max=e), offset
            )

        # 40 runs in both modes (the fast runs take about 0.05 s each): with 4, nothing converged
        full = estimate_e_max(run, initial=0.01, max_runs=E_MAX_RUNS)
        unsat = estimate_e_max(run, initial=0.01, safety=1.1, max_runs=E_MAX_RUNS,
                               measure=lambda r: r.actuator_gain
                               * r.max_abs_inversion_error_feasible)  # fmt: skip
        out.append((case, i % 2, full, unsat))
    return out


def e_max_procedure(out, fast):
    """Sec. 4.4.1: the e_max procedure run from a low guess, for both cases."""
    rows = []
    s = []
    conclusions = {}
    for case, i, full, unsat in e_max_runs(fast):
        for name, res in (("all steps", full), ("unsaturated steps, safety 1.1", unsat)):
            hist = ", ".join(f"{a:.3g}->{b:.3g}" for a, b in res.history)
            rows.append([case, name, f"{res.e_max:.4g}", "yes" if res.converged else "no", hist])
        growth = float(np.mean(np.diff([b for _, b in full.history]))) if len(full.history) > 1 else 0.0
        n_sat = int(full.response.saturated.sum())
        if full.converged:
            all_steps = f"converges after {len(full.history)} runs to e_max = {full.e_max:.4g}"
        else:
            all_steps = (f"does not converge in {len(full.history)} runs (the measured max|b e| follows "
                         f"the bound used, +{growth:.3g} per run on average, "
                         f"last {full.history[-1][1]:.4g})")  # fmt: skip
        if n_sat:
            lr = full.response
            be_sat = lr.actuator_gain * float(np.nanmax(np.abs(lr.inversion_error[lr.saturated])))
            k_last = SEED["eta"] + full.history[-1][0]
            why = (f"; {n_sat} steps saturated, where b max|e| = {be_sat:.4g} vs that run's K = eta + e_max "
                   f"= {k_last:.4g}: with the inverse saturated e = eps_mat(E = 0) - u is about K/b, so the "
                   "measured bound follows the bound used and the procedure is not expected to converge "
                   "on a reference the inverse cannot reach")  # fmt: skip
        else:
            why = ""
        conclusions[f"{case}, all steps"] = "converges" if full.converged else "does not converge"
        conclusions[f"{case}, unsaturated steps"] = "converges" if unsat.converged else "does not converge"
        s.append(
            f"{case} (seed e_max {SEED['e_max'][i]:g}): over all steps the procedure {all_steps}{why}; "
            f"over the unsaturated steps (safety 1.1) it "
            f"{'converges to' if unsat.converged else 'does not converge, last'} e_max = {unsat.e_max:.4g}"
        )
    header = ["case", "measure", "e_max", "converged", "history (used -> measured max abs b e)"]
    files = [write_csv(out, "ch4_e_max.csv", header, rows)]
    return ReportItem("ch4_e_max", "Sec. 4.4.1 - the e_max procedure", files, "; ".join(s) + ".",
                      md_table(header, rows), conclusions=conclusions)  # fmt: skip


#: the chatter comparison's references: (offset, tag)
CHATTER_REFERENCES = ((OFFSET, "seed offset 0.03%"), (FEASIBLE_OFFSET, "offset 0.04% [not in the seed]"))


@lru_cache(maxsize=2)
def chatter_runs(fast: bool) -> dict[str, list]:
    """The chatter comparison's closed loops: reference tag -> [(law name, response), ...] (case 1)."""
    plant, inv1, _, rod = _models(fast)
    e_max = SEED["e_max"][0]
    period = N_EVERY * DT
    q = plant.table.inputs
    phi = plant.material.piezoelectric_constant * q.step * rod.static_gain  # output of one field level
    laws = {
        "sign (4.13)": lambda: SlidingModeController(rod, lam=SEED["lam"], eta=SEED["eta"], e_max=e_max),
        f"boundary layer, phi = {phi:.2g}": lambda: BoundaryLayerController(
            rod, lam=SEED["lam"], eta=SEED["eta"], e_max=e_max, phi=phi),
        "super-twisting, L = e_max/T": lambda: SuperTwistingController.from_bound(
            rod, lam=SEED["lam"], rate_bound=e_max / period),
        "super-twisting, L = 0.1 e_max/T": lambda: SuperTwistingController.from_bound(
            rod, lam=SEED["lam"], rate_bound=0.1 * e_max / period),
        "super-twisting, L = 0.3 e_max/T, anti-windup": lambda: SuperTwistingController.from_bound(
            rod, lam=SEED["lam"], rate_bound=0.3 * e_max / period, anti_windup=True),
        "super-twisting, L = 0.1 e_max/T, anti-windup": lambda: SuperTwistingController.from_bound(
            rod, lam=SEED["lam"], rate_bound=0.1 * e_max / period, anti_windup=True),
        "super-twisting, L = 0.01 e_max/T": lambda: SuperTwistingController.from_bound(
            rod, lam=SEED["lam"], rate_bound=0.01 * e_max / period),
    }  # fmt: skip
    return {tag: [(name, _run(fast, inv1, make(), offset)) for name, make in laws.items()]
            for offset, tag in CHATTER_REFERENCES}  # fmt: skip


def chatter_comparison(out, fast):
    """Sign law vs boundary layer vs super-twisting (seed sec. 4.6 future work), both offsets."""
    from ..plot import plot_chatter_comparison

    rows, files, best = [], [], chatter_runs(fast)
    for offset, tag in CHATTER_REFERENCES:
        cases = best[tag]
        for name, r in cases:
            ch = r.chatter()
            rows.append([tag, name, f"{ch['field_total_variation'] / 1e6:.3g}",
                         f"{ch['field_reversals_per_s']:.0f}",
                         f"{ch['surface_sign_changes_per_s']:.0f}", f"{ch['rms_tracking_error']:.3g}",
                         f"{ch['max_tracking_error']:.3g}", int(r.saturated.sum())])  # fmt: skip
        fname = "ch4_chatter.png" if offset == OFFSET else "ch4_chatter_offset004.png"
        files.append(save_figure(plot_chatter_comparison(cases), out, fname,
                                 f"Chatter: the field and the tracking error of each law ({tag})"))
    header = ["reference", "law", "TV(E) [MV/m]", "field reversals/s", "sign changes of s /s", "rms err",
              "max err", "saturated steps"]  # fmt: skip
    files.append(write_csv(out, "ch4_chatter.csv", header, rows))
    cmp = []
    conclusions = {}
    for tag, cases in best.items():
        chs = {n: r.chatter() for n, r in cases}
        sign = chs["sign (4.13)"]
        quiet = min(chs, key=lambda n: chs[n]["field_reversals_per_s"])
        acc = min(chs, key=lambda n: chs[n]["rms_tracking_error"])
        conclusions[f"{tag}: fewest reversals"] = quiet
        conclusions[f"{tag}: smallest rms error"] = acc
        cmp.append(
            f"{tag}: the sign law reverses the field {sign['field_reversals_per_s']:.0f} times/s "
            f"(rms error {sign['rms_tracking_error']:.3g}); fewest reversals: {quiet} "
            f"({chs[quiet]['field_reversals_per_s']:.0f}/s, "
            f"rms error {chs[quiet]['rms_tracking_error']:.3g}); "
            f"smallest rms error: {acc} ({chs[acc]['rms_tracking_error']:.3g})"
        )
        tw = [n for n in chs if n.startswith("super-twisting") and n.endswith("anti-windup")]
        guide = ", ".join(f"{n.split(', ')[1]}: {chs[n]['field_reversals_per_s']:.0f} reversals/s, rms "
                          f"{chs[n]['rms_tracking_error'] / sign['rms_tracking_error']:.2f}x the sign law's"
                          for n in tw)  # fmt: skip
        weak = chs["super-twisting, L = 0.01 e_max/T"]["rms_tracking_error"] / sign["rms_tracking_error"]
        cmp.append(f"{tag}, super-twisting with anti-windup: {guide}; with L = 0.01 e_max/T the gains "
                   f"are too weak to follow (rms {weak:.2f}x)")
    return ReportItem("ch4_chatter", "Chatter: sign law, boundary layer, super-twisting (case 1)", files,
                      "; ".join(cmp) + ".", md_table(header, rows), conclusions=conclusions)  # fmt: skip


def _peak_shortfalls(r, after: float) -> list[float]:
    """Signed (y_d peak - max y near it)/A [-] for the reference peaks later than ``after`` [s].

    Reference peaks sit at t = (j + 1/4)/f; the output's max over a quarter period either side
    is compared with the reference peak (positive: the output falls short).
    """
    period = 1.0 / FREQ
    out = []
    j = 0
    while (j + 0.5) * period <= r.timepts[-1]:
        tp = (j + 0.25) * period
        j += 1
        if tp <= after:
            continue
        near = np.abs(r.timepts - tp) <= 0.25 * period
        k = int(np.argmin(np.abs(r.timepts - tp)))
        out.append(float((r.reference[k] - r.outputs[near].max()) / AMPLITUDE))
    return out


def anti_windup_part(law: str, off: float, on: float, floor: float) -> str:
    """One law's clause of the anti-windup sentence: worst peak shortfalls as fractions of A.

    ``off``/``on``: without / with anti-windup; ``floor``: the unsaturated run (offset 0.04 %).
    The 2 % target is met when |on| <= 0.02.
    """
    return (f"{law} law: worst peak shortfall {100 * off:.2f}% of A without anti-windup, "
            f"{100 * on:.2f}% with it ({'within' if abs(on) <= 0.02 else 'NOT within'} the 2% "
            f"target; without saturation, offset 0.04%: {100 * floor:.2f}%)")  # fmt: skip


def anti_windup_4_4(out, fast):
    """Integrator windup after the saturated troughs, with and without conditional integration."""
    plant, inv1, inv2, rod = _models(fast)
    phi = plant.material.piezoelectric_constant * plant.table.inputs.step * rod.static_gain
    rows, res = [], {}

    def make(law, **kw):
        if law == "sign":
            return SlidingModeController(rod, lam=SEED["lam"], eta=SEED["eta"], **kw)
        return BoundaryLayerController(rod, lam=SEED["lam"], eta=SEED["eta"], phi=phi, **kw)

    for i, inv in enumerate((inv1, inv2)):
        e_max = SEED["e_max"][i]
        runs = [(law, aw, OFFSET) for law in ("sign", "boundary layer") for aw in (False, True)]
        # the law's own peak error without saturation (reachable offset): the floor
        runs += [(law, "floor", FEASIBLE_OFFSET) for law in ("sign", "boundary layer")]
        for law, aw, offset in runs:
            r = _run(fast, inv, make(law, e_max=e_max, anti_windup=aw is True), offset)
            win = r.saturation_windows()
            # after a saturated trough; for the floor runs, every peak after the first period
            pk = _peak_shortfalls(r, win[0][1] if win else 1.0 / FREQ)
            worst = max(pk, key=abs) if pk else float("nan")
            res[(i, law, aw)] = (worst, pk)
            name = f"case {i + 1}" + (", offset 0.04% [no saturation]" if aw == "floor" else "")
            rows.append([name, law, {True: "on", False: "off"}.get(aw, "-"),
                         ", ".join(f"{100 * v:.2f}" for v in pk), f"{100 * worst:.2f}",
                         f"{r.chatter()['rms_tracking_error']:.3g}", r.n_infeasible])  # fmt: skip
    header = ["run", "law", "anti-windup", "peak shortfalls after saturated troughs [% of A]", "worst [%]",
              "rms err", "saturated updates"]  # fmt: skip
    files = [write_csv(out, "ch4_anti_windup.csv", header, rows)]
    s = []
    conclusions = {}
    for i in range(2):
        parts = []
        for law in ("sign", "boundary layer"):
            off, on, floor = (res[(i, law, k)][0] for k in (False, True, "floor"))
            parts.append(anti_windup_part(law, off, on, floor))
            conclusions[f"case {i + 1}, {law}: 2% target with anti-windup"] = (
                "met" if abs(on) <= 0.02 else "not met")
        s.append(f"case {i + 1}: " + "; ".join(parts))
    n_pk = len(res[(0, "sign", False)][1])
    note = " (--fast: on 16 x 16)" if fast else ""
    sentence = (f"Conditional integration (the surface integral frozen on updates whose inverse saturated; "
                f"not in the seed), over the {n_pk} peaks that follow a saturated trough{note}: "
                + "; ".join(s) + ". Positive: the output peak falls short of the reference.")  # fmt: skip
    return ReportItem("ch4_anti_windup", "Anti-windup: peaks after the saturated troughs (not in the seed)",
                      files, sentence, md_table(header, rows), conclusions=conclusions)  # fmt: skip


ITEMS = [feasibility_4_3_2, figs_4_1_to_4_5, e_max_procedure, chatter_comparison, anti_windup_4_4]

# sec. 4.5, the SMA bender (Figs. 4.6-4.8): reproduce/ch4_bender.py
from .ch4_bender import ITEMS as _BENDER_ITEMS  # noqa: E402

ITEMS += _BENDER_ITEMS
