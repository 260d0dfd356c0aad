"""Chapter 5 of the seed: composite adaptive control of unknown hysteresis (Figs. 5.1-5.4).

Set-up of seed sec. 5.4.1 (:func:`seed_ch5_setup`, here since issue 21): the stage
(5.2) with the athermal slow-input 180-degree HEM (threshold form, exact E_I integrals),
3 x 3 basis weights starting 50% high, y_d = 0.05 sin(0.1 t), 12,000 points on [0, 192 pi].
The seed gives no numbers for these figures, only statements; each sentence below states
the measured quantity behind the corresponding statement.
"""

from __future__ import annotations

import dataclasses
import warnings
from functools import lru_cache

import numpy as np

from .._validate import check_int
from ..controllers.adaptive import AdaptiveController, MixtureBasis, build_adaptive_model
from ..exceptions import HemkitWarning
from ..loops.adaptive import SineReference, regressor_gram, simulate_adaptive
from ..params import GridParams
from ..plants.stage import NanopositioningStage
from ._common import NOT_AT_FAST, ReportItem, md_table, save_figure, write_csv
from .ch5_stall import STALL_HEADER, StallFindings, excitation_split, fig_5_3_sentence, fig_5_3_verdicts

LAWS = ("noncomposite", "composite")
#: the richer reference of the excitation test (three tones; same leading tone as the seed)
RICH_REFERENCE = SineReference((0.05, 0.03, 0.02), (0.1, 0.37, 1.3))


def seed_ch5_setup(
    grid: GridParams | None = None, n_points: int = 12000, method: str = "slow_input_threshold"
):
    """The simulation set of seed sec. 5.4.1 as a dict of hemkit objects.

    Keys: 'stage', 'basis', 'model', 'true_weights', 'initial_weights', 'timepts',
    'reference', 'noncomposite', 'composite'. a1 = -8.1/1.5 and a2 = -1.8/1.5 (the seed
    prints "a1 = -8, 1/1.5", read as -8.1/1.5; docs/seed-errata.md E-adaptive-8).
    """
    stage = NanopositioningStage(-8.1 / 1.5, -1.8 / 1.5, 1.0, 1.031e7, 1.0)
    basis = MixtureBasis(1.222e5, 0.4789, 7.581e5)
    alpha = np.array([0.1, 0.1, 1.0])
    beta = np.array([0.1, 0.1, 1.0])
    n = check_int("n_points", n_points, minimum=2)
    return {
        "stage": stage,
        "basis": basis,
        "model": build_adaptive_model(stage, basis, grid=grid, method=method),
        "true_weights": basis.weights(alpha, beta),
        "initial_weights": basis.weights(1.5 * alpha, 1.5 * beta),
        "timepts": np.linspace(0.0, 192.0 * np.pi, n),
        "reference": SineReference((0.05,), (0.1,)),
        "noncomposite": AdaptiveController.noncomposite(0.1),
        "composite": AdaptiveController.composite(0.05, 0.05, 0.1),
    }


#: What ``--fast`` changes in this chapter (the report's banner).
FAST_CHANGES = ("3000 instead of 12,000 points on the seed's [0, 192 pi] (a 4x step) with the full "
                "basis resolution (192 coercive nodes; 16 nodes reversed Fig. 5.1's verdicts); Fig. "
                "5.3 refines the step 2x instead of 4x; rankings closer than 25 % and the integration "
                "item's comparisons are not supported at fast resolution")
#: the fast mode's 4x step moves the last-period RMS of a variant by up to about 20 % (measured:
#: composite 1.89e-2 full vs 2.05e-2 fast, projection 4.51e-3 vs 5.23e-3), so closer rankings
#: are not decided in fast mode
FAST_RANK_MARGIN = 1.25


def _sizes(fast: bool):
    # both: the models' defaults (192 coercive nodes on the threshold plant, 48 x 48 on a grid);
    # fast: a 4x step, the same horizon (the stall and the last period need the whole run)
    return (None, 3000) if fast else (None, 12000)


@lru_cache(maxsize=4)
def _setup(fast: bool, method: str = "slow_input_threshold"):
    grid, n = _sizes(fast)
    return seed_ch5_setup(grid=grid, n_points=n, method=method)


def _run(fast, law, *, n_points=None, t_end=None, reference=None, method="slow_input_threshold",
         initial_state="depoled", **ctrl):  # fmt: skip
    s = _setup(fast, method)
    c = dataclasses.replace(s[law], **ctrl) if ctrl else s[law]
    t = s["timepts"]
    if n_points is not None or t_end is not None:
        t = np.linspace(0.0, t[-1] if t_end is None else t_end, n_points or t.size)
    return simulate_adaptive(
        c,
        s["stage"],
        s["model"],
        s["basis"],
        s["true_weights"],
        s["initial_weights"],
        t,
        reference or s["reference"],
        initial_state=initial_state,
    )


@lru_cache(maxsize=2)
def _base(fast):
    return {law: _run(fast, law) for law in LAWS}


def _period_rms(r, which=0):
    """RMS of the state error per reference period (2 pi / 0.1 s)."""
    period = 2 * np.pi / 0.1
    k = np.floor(r.timepts / period).astype(int)
    e = r.state_errors[which]
    return np.array([np.sqrt(np.mean(e[k == i] ** 2)) for i in range(k.max() + 1) if (k == i).sum() > 10])


def fig_5_1_verdicts(rms_noncomposite, rms_composite, bias, bias_wide) -> dict[str, str]:
    """The verdicts of :func:`fig_5_1_sentence` (same arguments), as short words."""
    nc, co = rms_noncomposite, rms_composite
    return {
        "composite faster at first": "yes" if co[0] < nc[0] else "no",
        "composite better in the long run": "yes" if co[-1] < nc[-1] else "no",
        "composite mean vs y_d": "above" if bias > 0 else "below",
        "'slightly'": "understates" if co[-1] > 1.5 * nc[-1] else "fits",
        "filter pole 1.0": "removes the bias" if abs(bias_wide) < 0.5 * abs(bias) and bias > 0
        else "does not remove the bias",
    }


def fig_5_1_sentence(rms_noncomposite, rms_composite, bias, bias_wide, rms_wide, t80_wide, t80):
    """The Fig. 5.1 sentence from its numbers (a function so that tests can feed both sides).

    ``rms_*``: per-period RMS of y1 - y_d (first and last entries used); ``bias``/``bias_wide``:
    mean of y1 - y_d over the last period with filter pole 0.1 / 1.0; ``rms_wide``: last-period
    RMS with pole 1.0; ``t80_wide``/``t80``: time to 80 % of the initial weight error.
    """
    rms = {"noncomposite": rms_noncomposite, "composite": rms_composite}
    v = fig_5_1_verdicts(rms_noncomposite, rms_composite, bias, bias_wide)
    later = v["composite better in the long run"] == "yes"
    bias = {"0.1": bias, "1": bias_wide}
    return (
        f"Seed: y1 converges to y_d for both laws, the composite much faster. Here the RMS of "
        f"y1 - y_d over the first reference period is {rms['noncomposite'][0]:.2e} m (non-composite) "
        f"and {rms['composite'][0]:.2e} m (composite): the composite is "
        f"{'faster' if v['composite faster at first'] == 'yes' else 'not faster'} at first; over the "
        f"last period {rms['noncomposite'][-1]:.2e} vs {rms['composite'][-1]:.2e} m, so the composite is "
        f"{'also' if later else 'not'} better in the long run"
        + ("" if later else " (it keeps spikes at the input reversals)")
        + f". The seed notes the composite y1 sits slightly above y_d: the mean of y1 - y_d over the last "
        f"period is {bias['0.1']:+.1e} m ({'above' if bias['0.1'] > 0 else 'below, not above,'} y_d), "
        f"and its last-period RMS is {rms['composite'][-1] / rms['noncomposite'][-1]:.1f}x the "
        "non-composite's, "
        + ("so 'slightly' understates it" if v["'slightly'"] == "understates" else "a small difference")
        + f". The seed's suggested higher filter cutoff (pole 1.0 instead of 0.1) gives a mean of "
        f"{bias['1']:+.1e} m and a last-period RMS of {rms_wide:.2e} m, "
        + ("removing the bias" if v["filter pole 1.0"] == "removes the bias"
           else "which does not remove the bias")
        + f"; the price is slower weight adaptation (80% of the initial weight error after "
        f"{t80_wide:.1f} s instead of {t80:.1f} s). "
        "All variants side by side: item fig5_variants."
    )


def fig_5_1(out, fast):
    """Fig. 5.1: y1 against y_d for both laws."""
    from ..plot import plot_adaptive_tracking

    base = _base(fast)
    fig = plot_adaptive_tracking({f"{law} control": base[law] for law in LAWS})
    rms = {law: _period_rms(base[law]) for law in LAWS}
    # the seed's remark: the composite sits above y_d, "possibly corrected by a higher filter cutoff"
    wide = _run(fast, "composite", filter_pole=1.0)
    period = int(round(2 * np.pi / 0.1 / (base["composite"].timepts[1] - base["composite"].timepts[0])))
    bias = {
        k: float(r.state_errors[0, -period:].mean()) for k, r in (("0.1", base["composite"]), ("1", wide))
    }
    rms_wide = _period_rms(wide)[-1]
    return ReportItem(
        "fig5_1",
        "Fig. 5.1 - displacement y1 against the desired trajectory",
        [save_figure(fig, out, "fig5_1_tracking.png", "Fig. 5.1: y1 against y_d, both laws")],
        fig_5_1_sentence(rms["noncomposite"], rms["composite"], bias["0.1"], bias["1"], rms_wide,
                         wide.time_to_fraction(0.8), base["composite"].time_to_fraction(0.8)),  # fmt: skip
        conclusions=fig_5_1_verdicts(rms["noncomposite"], rms["composite"], bias["0.1"], bias["1"]),
    )


def fig_5_2(out, fast):
    """Fig. 5.2: tracking-error histories."""
    from ..plot import plot_tracking_errors

    base = _base(fast)
    fig = plot_tracking_errors({law: base[law] for law in LAWS}, "Fig. 5.2: tracking errors of the two laws")
    rows = []
    for law in LAWS:
        r1, r2 = _period_rms(base[law], 0), _period_rms(base[law], 1)
        rows += [(law, i + 1, f"{a:.3e}", f"{b:.3e}") for i, (a, b) in enumerate(zip(r1, r2, strict=True))]
    csv = write_csv(
        out, "fig5_2_period_rms.csv", ["law", "period", "rms_y1_error_m", "rms_y2_error_m_s"], rows
    )
    r1n, r1c = _period_rms(base["noncomposite"]), _period_rms(base["composite"])
    ratio = r1n / r1c
    return ReportItem(
        "fig5_2",
        "Fig. 5.2 - tracking errors of y1 and y2",
        [save_figure(fig, out, "fig5_2_tracking_errors.png"), csv],
        f"Per-period RMS of y1 - y_d, non-composite / composite ratio: "
        f"{', '.join(f'{v:.2f}' for v in ratio)} (periods 1..{ratio.size}; > 1 means the composite "
        f"tracks better). The composite wins in {int((ratio > 1).sum())} of {ratio.size} periods.",
        md_table(["law", "period", "RMS y1 err [m]", "RMS y2 err [m/s]"], rows[:: max(1, len(rows) // 12)]),
        conclusions={"periods the composite wins": str(int((ratio > 1).sum()))},
    )


def _stall_tests(fast, base, projected):
    """Fig. 5.3's stall tests: (table rows, smallest Gram eigenvalue seed/3-tone per law, refine).

    Each law's final weight error on the seed run, with a ``refine``-times finer step, on the
    3-tone reference, on a 4x longer run and with projection (``projected[law]``), and the
    eigenvalue range of the regressor Gram matrix over the second half (seed and 3-tone).
    """
    s = _setup(fast)
    n, t_end = s["timepts"].size, s["timepts"][-1]
    refine = 2 if fast else 4
    rows, gram_min = [], {}
    for law in LAWS:
        fine = _run(fast, law, n_points=refine * n)
        rich = _run(fast, law, reference=RICH_REFERENCE)
        long = _run(fast, law, n_points=4 * n, t_end=4 * t_end)
        ev = np.linalg.eigvalsh(regressor_gram(base[law], start=t_end / 2))
        evr = np.linalg.eigvalsh(regressor_gram(rich, start=t_end / 2))
        gram_min[law] = (ev[0], evr[0])
        finals = (base[law], fine, rich, long, projected[law])
        rows.append(
            (law, *(f"{r.weight_error_norm[-1]:.4f}" for r in finals),
             f"{ev[0]:.1e} / {ev[-1]:.1e}", f"{evr[0]:.1e} / {evr[-1]:.1e}")
        )  # fmt: skip
    return rows, gram_min, refine


def _stall_findings(fast, base, projected) -> StallFindings:
    """Measure everything Fig. 5.3 states (see :class:`StallFindings`)."""
    s = _setup(fast)
    t_end = s["timepts"][-1]
    rows, gram_min, refine = _stall_tests(fast, base, projected)
    err = base["noncomposite"].weight_errors[:, -1]
    big = int(np.argmax(np.abs(err)))
    ev, vec = np.linalg.eigh(regressor_gram(base["noncomposite"], start=t_end / 2))
    share = float(np.sum((vec[:, ev < 1e-2 * ev[-1]].T @ err) ** 2) / np.sum(err**2))
    return StallFindings(
        e0=base["noncomposite"].weight_error_norm[0],
        t80={law: base[law].time_to_fraction(0.8) for law in LAWS},
        t50={law: base[law].time_to_fraction(0.5) for law in LAWS},
        final={law: base[law].weight_error_norm[-1] for law in LAWS},
        refine=refine, rows=rows, gram_min=gram_min, ev=ev, share=share,
        big=big, err_big=float(err[big]), true_weights=s["true_weights"],
        excited=excitation_split(base["noncomposite"]),
    )  # fmt: skip


def fig_5_3(out, fast):
    """Fig. 5.3: weight-error norm; the three explanations of the stall tested."""
    from ..plot import plot_weight_error

    base = _base(fast)
    runs = {f"{law} (seed)": base[law] for law in LAWS}
    projected = {  # the legend's order: the composite first
        law: _run(fast, law, projection=True, weight_bounds=(0.0, 10.0)) for law in LAWS[::-1]
    }
    runs.update({f"{law}, projection": r for law, r in projected.items()})
    fig = plot_weight_error(runs)
    m = _stall_findings(fast, base, projected)
    header = ["law", *(h.format(refine=m.refine) for h in STALL_HEADER)]
    csv = write_csv(out, "fig5_3_stall_tests.csv", header, m.rows)
    return ReportItem(
        "fig5_3",
        "Fig. 5.3 - l2 norm of the weight error; why it stalls",
        [save_figure(fig, out, "fig5_3_weight_error.png", "Fig. 5.3: weight error"), csv],
        fig_5_3_sentence(m),
        md_table(header, m.rows),
        conclusions=fig_5_3_verdicts(m),
    )


def fig_5_4(out, fast):
    """Fig. 5.4: input-output loops; exact solve vs Newton, exact E_I integrals vs an E_I grid."""
    from ..plot import plot_adaptive_loops

    base = _base(fast)
    newton = _run(fast, "noncomposite", solver="newton")
    plain = {law: _run(fast, law, solver="newton_plain") for law in LAWS}
    grid_exact = _run(fast, "noncomposite", method="slow_input")
    grid_newton = _run(fast, "noncomposite", method="slow_input", solver="newton")
    panels = {f"{law}, exact solve": base[law] for law in LAWS}
    panels[r"noncomposite, $E_I$ grid, Newton"] = grid_newton
    panels[r"noncomposite, $E_I$ grid, exact solve"] = grid_exact
    fig = plot_adaptive_loops(panels)

    def bad(r):
        return int((np.abs(r.residuals) > 1e-4).sum())

    def worst(r):
        return float(np.abs(r.residuals).max())

    n = base["noncomposite"].timepts.size
    ex = max(worst(base[law]) for law in LAWS)
    sentence = (
        f"Seed: irregular loops, attributed to the inexact Newton solve of (5.4). With exact E_I "
        f"integrals (threshold plant) the exact solve leaves a control-law residual of at most "
        f"{ex:.1e} (force units; mean {np.mean([base[law].evaluations.mean() for law in LAWS]):.1f} "
        f"model evaluations per step) and the loops are smooth; a library-style Newton from the "
        f"guess (5.19) with step halving does as well here (max residual {worst(newton):.1e}, its "
        f"tolerance; {bad(newton)} steps > 1e-4), while plain Newton without step control fails "
        f"at {bad(plain['noncomposite'])} (non-composite) / {bad(plain['composite'])} (composite) of "
        f"{n} steps (max residual {max(worst(r) for r in plain.values()):.2f}, fields up to "
        f"{max(np.abs(r.inputs).max() for r in plain.values()) / 1e6:.0f} MV/m). On an E_I "
        f"quadrature grid (the seed evaluates (5.18) by quadrature rules) P_hat[u] is a staircase in "
        f"u and (5.4) has no exact root at most steps: the exact solve leaves residuals up to "
        f"{worst(grid_exact):.1e} ({bad(grid_exact)} steps > 1e-4), Newton {worst(grid_newton):.1e} "
        f"({bad(grid_newton)} steps), and both loops show jagged steps (right panels). "
    )
    staircase = bad(grid_newton) > 0 and bad(grid_exact) > 0 and bad(newton) == 0 and ex < 1e-6
    if staircase:
        sentence += (
            "So in this reproduction the irregularities come from the staircase, which no solver "
            "removes, and vanish with exact E_I integrals, with either the exact solve or a damped Newton."
        )
    else:
        sentence += "The solver and the E_I discretisation both contribute (see the counts)."
    return ReportItem(
        "fig5_4",
        "Fig. 5.4 - stage force b P against the field: solves and plant discretisations",
        [save_figure(fig, out, "fig5_4_loops.png", "Fig. 5.4: the stage force against the field")],
        sentence,
        conclusions={
            "irregular loops come from": "the E_I staircase" if staircase else "solver and staircase",
            "plain Newton fails on some steps": "yes" if bad(plain["noncomposite"]) > 0 else "no",
        },
    )


def integration_convergence(out, fast):
    """Step refinement: exact-ZOH loop vs the seed's explicit Euler, against a fine reference."""
    s = _setup(fast)
    n, t_end = s["timepts"].size, s["timepts"][-1]
    factors = (1, 2, 4)
    fine = 8
    rows = []
    orders = {}
    for law in LAWS:
        ref = _run(fast, law, n_points=(n - 1) * fine + 1)
        y_ref, e_ref = ref.outputs[0][::fine], ref.weight_error_norm[::fine]
        for integ in ("zoh", "euler"):
            errs = []
            for f in factors:
                c = s[law]
                t = np.linspace(0.0, t_end, (n - 1) * f + 1)
                with warnings.catch_warnings():
                    # a diverging Euler run is reported in the sentence; its huge weights overflow
                    # in the norm (numpy's RuntimeWarning), which says nothing more
                    warnings.simplefilter("ignore", HemkitWarning)
                    warnings.filterwarnings("ignore", "overflow encountered", RuntimeWarning)
                    r = simulate_adaptive(c, s["stage"], s["model"], s["basis"],
                                          s["true_weights"], s["initial_weights"], t, s["reference"],
                                          integrator=integ)  # fmt: skip
                    ey = np.abs(r.outputs[0][::f] - y_ref).max()
                    ew = np.abs(r.weight_error_norm[::f] - e_ref).max()
                errs.append(ey)
                rows.append((law, integ, f"h/{f}", f"{ey:.2e}", f"{ew:.2e}"))
            orders[(law, integ)] = errs
    header = ["law", "integrator", "step", "max |y1 - y1_ref| [m]", "max |weight err - ref|"]
    csv = write_csv(out, "ch5_integration_convergence.csv", header, rows)
    gain = {law: orders[(law, "euler")][0] / orders[(law, "zoh")][0] for law in LAWS}
    rate = {law: orders[(law, "zoh")][0] / orders[(law, "zoh")][1] for law in LAWS}
    diverged = [law for law in LAWS if not orders[(law, "euler")][0] < 1.0]

    def verdict(law):
        if law in diverged:
            return "diverges"
        return "larger error" if gain[law] > 1.2 else "comparable error"

    conclusions = {f"explicit Euler, {law}": verdict(law) for law in LAWS}
    conclusions["ZOH loop converges under refinement"] = "yes" if min(rate.values()) > 1.2 else "no"
    lead = ""
    if fast:
        # the fast step is 4x the seed's: the explicit composite step's stability (h G |V|^2 < 2)
        # and the observed orders depend on it (measured: the composite Euler run diverges at the
        # fast step and not at the seed's; orders 0.12/0.71 vs 1.33/1.22)
        conclusions = dict.fromkeys(conclusions, NOT_AT_FAST)
        lead = ("The comparisons below are not supported at fast resolution (4x the seed's step, where "
                "the stability of the explicit composite step and the observed orders differ from the "
                "seed's step). ")

    def compare(law):
        if law in diverged:
            return (
                f"{law}: the explicit Euler run diverges (its explicit composite step is unstable "
                "once h G |V|^2 > 2)"
            )
        return f"{law}: the explicit Euler y1 error is {gain[law]:.1f}x that of the exact-ZOH loop"

    return ReportItem(
        "ch5_integration",
        "Ch. 5 integration - convergence under step refinement",
        [csv],
        lead + f"Against a reference at h/{fine} (exact ZOH), at the base step ({n} points on [0, 192 pi]; "
        f"the seed used 12,000): {compare('noncomposite')}; {compare('composite')}. Halving the step "
        f"reduces the ZOH loop's y1 error by {rate['noncomposite']:.1f}x / {rate['composite']:.1f}x "
        f"(observed order {np.log2(rate['noncomposite']):.2f} / {np.log2(rate['composite']):.2f}; "
        f"first order would be 1: the control is a sampled-data ZOH signal, exact for the plant but "
        f"O(h) against the continuous-time law).",
        md_table(header, rows),
        conclusions=conclusions,
    )


def smallest_rms_clause(rms: dict[str, float], fast: bool) -> tuple[str, str]:
    """The variant with the smallest last-period RMS [m]: (clause, verdict).

    In fast mode a winner closer than :data:`FAST_RANK_MARGIN` to the runner-up is not decided
    (the verdict is :data:`NOT_AT_FAST`): the fast 4x step moves these RMS values by up to ~20 %.
    """
    first, second = sorted(rms, key=rms.get)[:2]
    if fast and rms[second] < FAST_RANK_MARGIN * rms[first]:
        return (f"Smallest last-period RMS: not supported at fast resolution ({first}, {rms[first]:.2e} m, "
                f"and {second}, {rms[second]:.2e} m, are within {100 * (FAST_RANK_MARGIN - 1):.0f} %, "
                "which the 4x step can reverse)", NOT_AT_FAST)  # fmt: skip
    return f"Smallest last-period RMS: {first} ({rms[first]:.2e} m)", first


def adaptive_variants(out, fast):
    """Every adaptation variant side by side (the seed's two laws and the fixes), and the start state."""
    base = _base(fast)
    period = 2 * np.pi / 0.1
    variants = {
        "non-composite (seed)": base["noncomposite"],
        "composite (seed, filter pole 0.1)": base["composite"],
        "composite, filter pole 1.0 [seed's suggested fix]": _run(fast, "composite", filter_pole=1.0),
        "composite, projection >= 0, filter pole 0.1": _run(fast, "composite", projection=True),
        "composite, projection >= 0, filter pole 1.0": _run(fast, "composite", projection=True,
                                                            filter_pole=1.0),
        "non-composite, projection >= 0": _run(fast, "noncomposite", projection=True),
    }  # fmt: skip
    rows, stats = [], {}
    for name, r in variants.items():
        n_per = int(round(period / (r.timepts[1] - r.timepts[0])))
        e = r.state_errors[0, -n_per:]  # the last 2 pi/0.1 s, as Fig. 5.1's mean
        stats[name] = (float(_period_rms(r)[-1]), r.time_to_fraction(0.8), float(r.weight_error_norm[-1]))
        rows.append([name, f"{stats[name][0]:.3e}", f"{float(e.mean()):+.2e}", f"{stats[name][1]:.1f}",
                     f"{stats[name][2]:.3f}"])  # fmt: skip
    # the start state, which the seed leaves open
    start = {}
    for law in LAWS:
        for st in ("depoled", "poled"):
            r = base[law] if st == "depoled" else _run(fast, law, initial_state=st)
            start[law, st] = float(r.weight_error_norm[-1])
        rows.append([f"{law}, start poled (default depoled)", "", "", "", f"{start[law, 'poled']:.3f}"])
    header = ["variant", "last-period RMS y1 - y_d [m] (as Fig. 5.2)", "mean over the last 2 pi/0.1 s [m]",
              "80% time [s]", "final weight error"]  # fmt: skip
    csv = write_csv(out, "fig5_variants.csv", header, rows)
    nc = stats["non-composite (seed)"]
    pc = stats["composite, projection >= 0, filter pole 0.1"]
    fix = "composite, filter pole 1.0 [seed's suggested fix]"
    dep = {law: abs(start[law, "poled"] - start[law, "depoled"]) / start[law, "depoled"] for law in LAWS}
    best_text, best_verdict = smallest_rms_clause({k: v[0] for k, v in stats.items()}, fast)
    if fast and max(pc[0], nc[0]) < FAST_RANK_MARGIN * min(pc[0], nc[0]):
        pc_verdict = NOT_AT_FAST
        pc_text = f"within {100 * (FAST_RANK_MARGIN - 1):.0f} % of"
    else:
        pc_verdict = "better" if pc[0] < nc[0] else "worse"
        pc_text = f"{pc_verdict} than"
    sentence = (
        f"{best_text}. The composite law with projection "
        f"onto non-negative weights at the seed's filter pole: RMS {pc[0]:.2e} m "
        f"({pc_text} the non-composite {nc[0]:.2e} m"
        + ("; which is smaller is not supported at fast resolution" if pc_verdict == NOT_AT_FAST else "")
        + "), 80% time "
        f"{pc[1]:.1f} s, final weight error {pc[2]:.3f}; the seed's suggested fix (pole 1.0, no "
        f"projection) needs {stats[fix][1]:.1f} s to reach 80%. The stall level depends on the "
        f"starting dipole state, which the seed leaves open: "
        f"final weight error {start['noncomposite', 'depoled']:.3f} (depoled) vs "
        f"{start['noncomposite', 'poled']:.3f} (poled) for the non-composite law "
        f"({100 * dep['noncomposite']:.1f}%), {start['composite', 'depoled']:.3f} vs "
        f"{start['composite', 'poled']:.3f} for the composite ({100 * dep['composite']:.1f}%)."
    )
    conclusions = {"smallest last-period RMS": best_verdict,
                   "composite with projection vs non-composite": pc_verdict}
    return ReportItem("fig5_variants", "Adaptation variants side by side; the start state", [csv], sentence,
                      md_table(header, rows), conclusions=conclusions)  # fmt: skip


ITEMS = [fig_5_1, fig_5_2, fig_5_3, adaptive_variants, fig_5_4, integration_convergence]
