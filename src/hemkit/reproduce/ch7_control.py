"""Chapter 7 (future work): the adaptive law and the optimal-control problem on a distributed plant.

The seed's sec. 7.2 proposes running its controllers on distributed-parameter models "since the
additional structure ... may suggest changes to the algorithms". Here the plant is
:class:`hemkit.plants.DistributedRod` (a PZT rod as a finite-element continuum with a tip mass,
reduced to its first modes) and the controllers are unchanged:

* Chapter 5 (adaptive law): the seed's case (sec. 5.4.1) with the stage (5.2) kept as the
  controller's design model, on :func:`distributed_stage` -- the rod with a tip mass in the
  stage's units (first mode = the stage's natural frequency, damping ratio and static gain, so
  the only difference from the lumped run is the continuum's higher modes and where the
  displacement is measured);
* Chapter 6 (optimal control under uncertainty): the seed's tracking problem with the rod (6.11)
  replaced by the reduced rod of the preset's actuator (:func:`distributed_rod_strain`).

Every sentence is computed from the runs; docs/adaptive-control.md and docs/optimal-control.md
quote the full-resolution numbers.
"""

from __future__ import annotations

import warnings
from functools import lru_cache

import numpy as np

from ..controllers.optimal import ControlParameterization, TrackingProblem, solve_tracking
from ..exceptions import HemkitWarning, ParameterError
from ..loops.adaptive import SineReference, simulate_adaptive
from ..params import GridParams
from ..plants.distributed import DistributedRod
from ..plants.linear import LinearActuator
from ..plants.rod_strain import RodStrainPlant
from ..plants.stage import NanopositioningStage
from ..uq import Normal
from ._common import ReportItem, md_table, save_figure, write_csv

__all__ = ["ITEMS", "distributed_rod_strain", "distributed_stage"]

#: The adaptive cases: (label, active fraction L_p/L, measured output).
ADAPTIVE_CASES = (
    ("collocated", 1.0, "output"),
    ("non-collocated", 0.5, "output"),
    ("non-collocated, first-mode measurement", 0.5, "first_mode"),
)
LAWS = ("noncomposite", "composite")
#: rod mass / tip mass of the distributed stage (a platform four times the rod's mass)
MASS_RATIO = 0.25
N_MODES = 3
#: reference frequencies of the sweep [rad/s] (the seed's 0.1 up to near the first resonance 2.32)
SWEEP = (0.1, 0.5, 1.0, 2.0)


def distributed_stage(
    stage: NanopositioningStage,
    *,
    mass_ratio: float = MASS_RATIO,
    active_fraction: float = 1.0,
    n_modes: int = N_MODES,
    measure: str = "output",
    n_elements: int = 32,
) -> LinearActuator:
    """The distributed rod with a tip mass in the units of the stage (5.2): its "continuum version".

    The preset's PZT rod (no tip spring) carries a tip mass ``rod mass / mass_ratio`` and a tip
    dashpot sized so the first mode's damping ratio (projected, Phi_1' C Phi_1 / (2 omega_1))
    equals the stage's, -a2 / (2 sqrt(-a1)). Its modal truncation (``n_modes`` modes, no static
    correction: a measured displacement has no feedthrough) is then scaled in time by
    sqrt(-a1)/omega_1 and in input gain so that the first natural frequency and the static gain
    from the force w to the tip displacement are the stage's. What differs from the stage is the
    continuum's: the higher modes and, with ``active_fraction`` < 1 (a passive segment between
    the actuator and the tip), a non-collocated output.

    Parameters
    ----------
    stage : NanopositioningStage
        The lumped stage (the controller's design model).
    mass_ratio : float, default 0.25
        Rod mass / tip mass, > 0.
    active_fraction : float, default 1
        L_p / L in (0, 1].
    n_modes : int, default 3
    measure : {'output', 'first_mode'}
        'output': the tip displacement; 'first_mode': only the first mode's part of it (a
        modal filter, as with distributed sensing), the rest unmeasured.
    n_elements : int, default 32

    Returns
    -------
    LinearActuator
        States (eta, eta') in the stage's time; input the force w; output the displacement [m].

    Raises
    ------
    ParameterError
        For a non-positive mass ratio or an unknown ``measure`` (the rod validates the rest).
    """
    if not mass_ratio > 0:
        raise ParameterError(f"mass_ratio must be > 0, got {mass_ratio!r}")
    if measure not in ("output", "first_mode"):
        raise ParameterError(f"measure must be 'output' or 'first_mode', got {measure!r}")
    base = DistributedRod.from_preset(tip_stiffness=0.0, tip_damping=0.0, n_elements=n_elements)
    kw = {
        "tip_stiffness": 0.0,
        "tip_mass": base.length * base.area * base.density / mass_ratio,
        "active_length": active_fraction * base.length,
        "n_elements": n_elements,
    }
    undamped = DistributedRod.from_preset(tip_damping=0.0, **kw)
    w1 = float(undamped.natural_frequencies(1)[0])
    tip_shape = float(undamped._modes[1][-1, 0])  # M-normalised first mode at the tip node
    ws = float(np.sqrt(-stage.a1))
    zeta = -stage.a2 / (2.0 * ws)
    rod = DistributedRod.from_preset(tip_damping=2.0 * zeta * w1 / tip_shape**2, **kw)
    red = rod.reduce(n_modes, static_correction=False)
    scale = ws / w1
    gain = 1.0 / (-stage.a1 * red.static_gain)
    c = red.output_vector.copy()
    if measure == "first_mode":
        c[1:] = 0.0
    return LinearActuator(scale * red.state_matrix, scale * gain * red.input_vector, c)


def distributed_rod_strain(
    grid: GridParams | None = None,
    *,
    active_fraction: float = 1.0,
    n_modes: int = N_MODES,
    n_elements: int = 32,
) -> RodStrainPlant:
    """The Chapter 6 plant with the rod (6.11) replaced by the reduced distributed rod.

    The preset's actuator as :meth:`DistributedRod.from_preset` builds it (same L, A, E, tip
    spring and dashpot; PZT density), ``n_modes`` modes with the static correction, output
    the tip strain u(L)/L (for ``active_fraction`` = 1 its static gain is the lumped -b/a).
    """
    rod = DistributedRod.from_preset(n_elements=n_elements)
    if active_fraction != 1.0:
        rod = DistributedRod.from_preset(active_length=active_fraction * rod.length, n_elements=n_elements)
    return RodStrainPlant.from_preset(grid=grid, linear_part=rod.reduce(n_modes))


# ----------------------------------------------------------------------------- adaptive
def _ch5(fast: bool):
    from .ch5 import _setup

    return _setup(fast)


def _adaptive(fast, law, plant, frequency=0.1):
    s = _ch5(fast)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)  # a diverging run is reported as such
        return simulate_adaptive(
            s[law],
            s["stage"],
            s["model"],
            s["basis"],
            s["true_weights"],
            s["initial_weights"],
            s["timepts"],
            SineReference((0.05,), (frequency,)),
            plant=plant,
        )


@lru_cache(maxsize=2)
def _plants(fast):
    st = _ch5(fast)["stage"]
    out = {"lumped": (None, None)}
    for label, frac, measure in ADAPTIVE_CASES:
        true = distributed_stage(st, active_fraction=frac)
        out[label] = (distributed_stage(st, active_fraction=frac, measure=measure), true)
    return out


def _tip_error(resp, true):
    """Error of the true (tip) displacement, (n,); the measured one for the lumped plant."""
    y = resp.outputs[0] if true is None else true.output_vector @ resp.states
    return y - resp.reference[0]


def _period_rms(t, e, period):
    k = np.floor(t / period).astype(int)
    return np.array([np.sqrt(np.mean(e[k == i] ** 2)) for i in range(k.max() + 1) if (k == i).sum() > 10])


@lru_cache(maxsize=2)
def _adaptive_runs(fast):
    runs = {}
    for label, (plant, true) in _plants(fast).items():
        for law in LAWS:
            for w in SWEEP:
                runs[label, law, w] = (_adaptive(fast, law, plant, w), true)
    return runs


def _diverged(e, amplitude=0.05):
    return not np.all(np.isfinite(e)) or float(np.abs(e).max()) > 100 * amplitude


def adaptive_plant(out, fast):
    """The distributed stage: modes, damping, static gains against the lumped stage."""
    st = _ch5(fast)["stage"]
    rows = []
    for label, frac, _ in ADAPTIVE_CASES[:2]:
        p = distributed_stage(st, active_fraction=frac)
        ev = np.linalg.eigvals(p.state_matrix)
        ev = ev[np.imag(ev) > 0]
        ev = ev[np.argsort(np.abs(ev))]
        n = N_MODES
        omega2 = -np.diag(p.state_matrix[n:, :n])  # the modal stiffness Omega^2 (stage time)
        share = p.output_vector[:n] * p.input_vector[n:] / omega2 * (-st.a1)  # c_i g_i / omega_i^2, sums to 1
        for i, lam in enumerate(ev):
            rows.append([label, i + 1, f"{abs(lam):.3f}", f"{-lam.real / abs(lam):.4f}", f"{share[i]:+.4f}"])
    lumped_w = np.sqrt(-st.a1)
    table = md_table(["plant", "mode", "ω_i [rad/s]", "ζ_i", "share of the static gain"], rows)
    csv = write_csv(
        out, "ch7_adaptive_plant.csv", ["plant", "mode", "omega_rad_s", "zeta", "static_share"], rows
    )
    p0 = distributed_stage(st)
    sentence = (
        f"The distributed stage (rod mass / tip mass = {MASS_RATIO}, {N_MODES} modes of a 32-element mesh) "
        f"has its first mode at {float(rows[0][2]):.3f} rad/s with damping ratio {float(rows[0][3]):.4f} "
        f"(stage: {lumped_w:.3f} rad/s, {-st.a2 / (2 * lumped_w):.4f}) and the stage's static gain "
        f"{p0.static_gain:.6f} m per unit force (stage {-1 / st.a1:.6f}); its higher modes lie at "
        f"{float(rows[1][2]) / lumped_w:.1f}x and {float(rows[2][2]) / lumped_w:.1f}x the first, lightly "
        f"damped (ζ = {float(rows[1][3]):.2g}, {float(rows[2][3]):.2g}). With the actuator on half the rod "
        f"(non-collocated tip output) the second mode's share of the static gain is {float(rows[4][4]):+.3f} "
        f"(collocated: {float(rows[1][4]):+.3f}): "
        + ("opposite in sign to the first mode's, " if float(rows[4][4]) < 0 else "")
        + "the classic source of spillover."
    )
    return ReportItem(
        "ch7_adaptive_plant", "Ch. 7 - the distributed stage of the adaptive loop", [csv], sentence, table
    )


def _tracking_table(runs):
    """Per run: (diverged, per-period RMS, last-period RMS, weight drift vs the lumped run), rows."""
    rows, csv_rows, stats = [], [], {}
    for label in ("lumped", *(c[0] for c in ADAPTIVE_CASES)):
        for law in LAWS:
            for w in SWEEP:
                r, true = runs[label, law, w]
                e = _tip_error(r, true)
                div = _diverged(e)
                rms = _period_rms(r.timepts, e, 2 * np.pi / 0.1) if not div else np.array([np.inf])
                last = (
                    float(np.sqrt(np.mean(e[r.timepts >= r.timepts[-1] - 2 * np.pi / w] ** 2)))
                    if not div
                    else np.inf
                )
                ref = runs["lumped", law, w][0]
                drift = (
                    float(
                        np.linalg.norm(r.weights[:, -1] - ref.weights[:, -1])
                        / np.linalg.norm(ref.weights[:, -1] - ref.true_weights)
                    )
                    if not div
                    else np.inf
                )
                stats[label, law, w] = (div, rms, last, drift)
                rows.append(
                    [
                        label,
                        law,
                        w,
                        "diverged" if div else f"{rms[0]:.3e}",
                        "diverged" if div else f"{last:.3e}",
                        "-" if div else f"{float(r.weight_error_norm[-1]):.3f}",
                        "-" if div else f"{drift:.3f}",
                    ]
                )
                csv_rows.append(
                    [
                        label,
                        law,
                        w,
                        div,
                        rms[0],
                        last,
                        float(r.weight_error_norm[-1]) if not div else np.inf,
                        drift,
                    ]
                )
    return stats, rows, csv_rows


def _tracking_sentence(fast, runs, stats):
    """The computed sentence of :func:`adaptive_tracking`."""
    col = [stats["collocated", law, w] for law in LAWS for w in SWEEP]
    lum = [stats["lumped", law, w] for law in LAWS for w in SWEEP]
    worst = max(abs(c[2] / lm[2] - 1) for c, lm in zip(col, lum, strict=True))
    worst_w = max(
        SWEEP,
        key=lambda w: max(
            abs(stats["collocated", law, w][2] / stats["lumped", law, w][2] - 1) for law in LAWS
        ),
    )
    drift = max(c[3] for c in col)
    nc = [stats["non-collocated", law, w][0] for law in LAWS for w in SWEEP]
    mf = [stats["non-collocated, first-mode measurement", law, w] for law in LAWS for w in SWEEP]
    mf_ok = sum(not m[0] for m in mf)
    mf_ratio = [m[2] / lm[2] for m, lm in zip(mf, lum, strict=True) if not m[0]]
    bad = [f"{law} at {w} rad/s" for law in LAWS for w in SWEEP if stats[ADAPTIVE_CASES[2][0], law, w][0]]
    h = float(runs["lumped", LAWS[0], 0.1][0].timepts[1])
    p_non = _plants(fast)["non-collocated"][1]
    w2 = float(np.sort(np.abs(np.linalg.eigvals(p_non.state_matrix)))[2])  # |lambda| of the second mode
    sentence = (
        "Collocated (actuator along the whole rod, tip measured): the last-period RMS of the tip error is "
        f"within {worst * 100:.2g} % of the lumped stage's for both laws at every reference frequency "
        f"{', '.join(str(w) for w in SWEEP)} rad/s (largest difference at {worst_w} rad/s), and the final "
        f"weights differ from the lumped run's by at most {drift * 100:.1f} % of the lumped run's weight "
        "error: with the first mode matched, the higher modes are not excited. Non-collocated (actuator on "
        f"half the rod, tip measured): {sum(nc)} of {len(nc)} runs diverge"
        + (" (every one, at every frequency, both laws)" if all(nc) else "")
        + ": the velocity y2 = c F x the law feeds back contains the second mode with the opposite sign, "
        "which the backstepping gains destabilise (spillover). Measuring only the first mode's displacement "
        f"(a modal filter, the design model's mode) keeps {mf_ok} of {len(mf)} runs bounded"
        + (
            ""
            if not bad
            else f" (diverging: {', '.join(bad)}; the sampling's Nyquist frequency pi/h = {np.pi / h:.1f} "
            f"rad/s is at the second mode's {w2:.1f} rad/s)"
        )
        + (
            f"; the true tip error is then {min(mf_ratio):.2f}-{max(mf_ratio):.2f}x the lumped one"
            + (
                " (the unmeasured higher modes add to it)"
                if max(mf_ratio) > 1.05
                else " (the unmeasured higher modes add little)"
            )
            if mf_ratio
            else ""
        )
        + ". So the law needs a change the seed anticipates only for a non-collocated output: the design "
        "model taken from the first mode, with the measurement filtered to that mode."
    )
    return sentence


def adaptive_tracking(out, fast):
    """The seed's Ch. 5 case on the lumped and the distributed stage (both laws, a frequency sweep)."""
    from ..plot import plot_tracking_errors

    runs = _adaptive_runs(fast)
    lumped = {law: runs["lumped", law, 0.1][0] for law in LAWS}
    stats, rows, csv_rows = _tracking_table(runs)
    csv = write_csv(
        out,
        "ch7_adaptive_tracking.csv",
        [
            "plant",
            "law",
            "reference_rad_s",
            "diverged",
            "rms_first_period_m",
            "rms_last_period_m",
            "weight_error_norm_end",
            "weight_drift_vs_lumped",
        ],
        csv_rows,
    )
    shown = {f"{law}, lumped": lumped[law] for law in LAWS}
    shown.update({f"{law}, distributed collocated": runs["collocated", law, 0.1][0] for law in LAWS})
    title = "Ch. 7: the seed's adaptive laws on the lumped and the distributed (collocated) stage"
    fig = save_figure(plot_tracking_errors(shown, title), out, "ch7_adaptive_tracking.png")
    sentence = _tracking_sentence(fast, runs, stats)
    return ReportItem(
        "ch7_adaptive_tracking",
        "Ch. 7 - the adaptive law on the distributed stage",
        [fig, csv],
        sentence,
        md_table(
            [
                "plant",
                "law",
                "ω_ref [rad/s]",
                "RMS first period [m]",
                "RMS last period [m]",
                "|ξ̂ - ξ| at T",
                "drift vs lumped",
            ],
            rows,
        ),
    )


# ------------------------------------------------------------------------------ optimal
def _ch6(fast):
    grid = GridParams(8, 8) if fast else None
    horizon, pieces = (1.0, 20) if fast else (5.0, 100)
    ctrl = ControlParameterization(horizon, pieces, dt=0.01)
    lumped = RodStrainPlant.from_preset(grid=grid)
    field = 0.5e6 + 0.25e6 * np.sin(2 * np.pi * ctrl.timepts)
    ref = lumped.simulate(ctrl.dt, field)["strain"]
    plants = {
        "lumped": lumped,
        "distributed": distributed_rod_strain(grid),
        "distributed, non-collocated": distributed_rod_strain(grid, active_fraction=0.5),
    }
    return plants, ctrl, ref


@lru_cache(maxsize=2)
def _optimal_runs(fast):
    plants, ctrl, ref = _ch6(fast)
    maxiter = 15 if fast else 200
    runs = {}
    for label, p in plants.items():
        det = solve_tracking(TrackingProblem(p, ctrl, ref), maxiter=maxiter)
        runs[label, "deterministic"] = det
        if label != "distributed, non-collocated":
            d = p.nominal("piezoelectric_constant")
            prob = TrackingProblem(
                p, ctrl, ref, uncertain={"piezoelectric_constant": Normal(d, 0.1 * abs(d))}
            )
            runs[label, "d random, J_avg"] = solve_tracking(prob, start=det.params, maxiter=maxiter)
    return runs


def _gradient_check(fast):
    """Largest relative difference of the adjoint gradient from central differences (distributed plant)."""
    plants, ctrl, ref = _ch6(fast)
    prob = TrackingProblem(plants["distributed"], ControlParameterization(0.1, 5, dt=0.01), ref[:11])
    x = np.array([0.3e6, 0.6e6, 0.45e6, 0.8e6, 0.2e6])
    g = prob.evaluate(x).gradient
    step = 1e2
    fd = np.array(
        [
            (
                prob.evaluate(x + step * e, gradient=False).value
                - prob.evaluate(x - step * e, gradient=False).value
            )
            / (2 * step)
            for e in np.eye(x.size)
        ]
    )
    return float(np.abs(g - fd).max() / np.abs(fd).max())


def optimal_compare(out, fast):
    """The seed's Ch. 6 problem on the lumped rod and on the reduced distributed rod."""
    from ..plot import plot_optimal_inputs

    runs = _optimal_runs(fast)
    plants, ctrl, ref = _ch6(fast)
    ref_norm = float(np.sqrt(ctrl.dt * np.sum(ref[1:] ** 2)))
    rows = []
    for (label, case), r in runs.items():
        base = runs["lumped", case]
        rows.append(
            [
                label,
                case,
                f"{r.value:.4e}",
                f"{r.value / ref_norm * 100:.3f}",
                f"{np.abs(r.inputs - base.inputs).max() / 1e6:.3g}",
                r.n_iterations,
                f"{r.seconds:.1f}",
            ]
        )
    csv = write_csv(
        out,
        "ch7_optimal_compare.csv",
        [
            "plant",
            "problem",
            "J",
            "J_over_ref_norm_percent",
            "max_field_diff_vs_lumped_MV_m",
            "iterations",
            "seconds",
        ],
        rows,
    )
    fig = plot_optimal_inputs([(f"{lab}, {case}", r) for (lab, case), r in runs.items()])
    fig.suptitle("Ch. 7: sec. 6.6's optimal fields on the lumped and the distributed rod", fontsize=10)
    fig = save_figure(fig, out, "ch7_optimal_inputs.png")
    gerr = _gradient_check(fast)
    dd = runs["distributed", "deterministic"]
    ld = runs["lumped", "deterministic"]
    du = runs["distributed", "d random, J_avg"]
    lu = runs["lumped", "d random, J_avg"]
    nc = runs["distributed, non-collocated", "deterministic"]
    w = plants["distributed"].linear_part
    lumped = plants["lumped"]
    a, b = lumped.actuator.coefficients(lumped.material.elastic_compliance)
    rates = np.abs(np.linalg.eigvals(w.state_matrix))
    gain_ratio = plants["distributed, non-collocated"].linear_part.static_gain / (-b / a)
    hi = TrackingProblem.__dataclass_fields__["field_bounds"].default[1]
    at_bound = float(np.mean(np.isclose(nc.params, hi, rtol=1e-9)))
    d_det = np.abs(dd.inputs - ld.inputs).max() / 1e6
    d_unc = np.abs(du.inputs - lu.inputs).max() / 1e6
    sentence = (
        f"The adjoint gradient on the {w.n_states}-state distributed plant equals central differences to "
        f"{gerr:.1e} (relative). The reduced rod's eigenvalues ({rates.min():.3g}-{rates.max():.3g} 1/s in "
        f"magnitude) and the lumped rod's pole ({abs(a):.3g} 1/s) are all far above the 1 Hz reference and "
        f"1/dt = {1 / ctrl.dt:.0f} 1/s, so at this step the implicit-Euler rod is quasi-static and only the "
        "static gain matters (the distributed one, with its static correction, is "
        f"{w.static_gain / (-b / a):.6f} of the lumped -b/a): the "
        f"deterministic optimum costs J = {dd.value:.4e} on the distributed plant against {ld.value:.4e} on "
        f"the lumped one (fields differ by at most {d_det:.2g} MV/m), and with d random (10 %, J_avg) "
        f"{du.value:.4e} against {lu.value:.4e} (fields within {d_unc:.2g} MV/m). The non-collocated rod "
        f"(actuator on half the length, tip strain) has {gain_ratio:.3f} of the lumped static gain, so the "
        f"lumped reference is {'out of reach' if at_bound > 0 else 'still reachable'} within the field "
        f"bounds: J = {nc.value:.4e} ({nc.value / ref_norm * 100:.1f} % of ||y_D||, field at the upper bound "
        f"on {at_bound * 100:.0f} % of the pieces). The algorithm needs no change on this problem; the "
        f"continuum's dynamics could matter only on time scales near 1/{rates.min():.3g} s, far below dt."
    )
    return ReportItem(
        "ch7_optimal_compare",
        "Ch. 7 - optimal control on the distributed rod",
        [fig, csv],
        sentence,
        md_table(
            [
                "plant",
                "problem",
                "J",
                "J / ||y_D|| [%]",
                "max |E - E_lumped| [MV/m]",
                "iterations",
                "solve [s]",
            ],
            rows,
        ),
    )


ITEMS = [adaptive_plant, adaptive_tracking, optimal_compare]
