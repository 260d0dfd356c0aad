"""Chapter 6 of the seed: optimal control of the rod actuator with parameter uncertainty.

Set-up (docs/optimal-control.md): rod + 90-degree strain model (pzt_90deg_smith2005, direct
activation rates, x+ = 1 at t = 0), horizon 5 s, 100 constant pieces, dt = 0.01 s; reference =
the nominal rod strain for the field 0.5 + 0.25 sin(2 pi t) MV/m (the seed's "peak-to-peak
0.5 MV/m, offset 0.5 MV/m", the seed's input set); tau, eps_Delta_R and d Gaussian with the preset value
as mean and a 10 % standard deviation; 4-point Gauss-Hermite collocation; c1 = 1, c2 = 10.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import numpy as np

from ..controllers.optimal import ControlParameterization, TrackingProblem, solve_tracking
from ..params import GridParams
from ..plants.rod_strain import RodStrainPlant
from ..uq import Normal, fit_polynomial_chaos, monte_carlo, smolyak_grid, tensor_grid
from ..uq.quadrature import gauss_hermite
from ._common import ReportItem, md_table, save_figure, write_csv

#: Random parameters of the reproduction (preset mean, 10 % standard deviation).
RANDOM = ("relaxation_time", "remanence_strain_delta", "piezoelectric_constant")
#: the parameters' symbols in report text (Markdown: HTML sub/superscripts) and in figures (mathtext)
LABELS = {"relaxation_time": "τ", "remanence_strain_delta": "ε<sub>R</sub><sup>Δ</sup>",
          "piezoelectric_constant": "d"}  # fmt: skip
TEX = {"relaxation_time": r"$\tau$", "remanence_strain_delta": r"$\varepsilon_R^\Delta$",
       "piezoelectric_constant": r"$d$"}  # fmt: skip
CV = 0.10
#: degree + 1 of the Sobol PCE (Gauss-Hermite points per parameter) in both modes: with 2 points
#: (degree 1) the fast run gave tau a first-order index of 0.30 on the tracking error, which
#: degree 2 (and the full run) put at 0.000; a norm is not linear in the parameters
SOBOL_POINTS = 3
#: What ``--fast`` changes in this chapter (the report's banner).
FAST_CHANGES = ("an 8 x 8 grid instead of the preset's, a 1 s horizon with 20 pieces instead of 5 s "
                "with 100, at most 15 optimiser iterations instead of 200, 32 instead of 400 Monte "
                "Carlo samples; the Sobol indices use the same 27-point rule")


def _setup(fast: bool):
    grid = GridParams(8, 8) if fast else None
    plant = RodStrainPlant.from_preset(grid=grid)
    horizon, pieces = (1.0, 20) if fast else (5.0, 100)
    ctrl = ControlParameterization(horizon, pieces, dt=0.01)
    field = 0.5e6 + 0.25e6 * np.sin(2 * np.pi * ctrl.timepts)
    ref = plant.simulate(ctrl.dt, field)["strain"]
    return plant, ctrl, ref, field


def _dist(plant, name):
    mu = plant.nominal(name)
    return Normal(mu, CV * abs(mu))


@lru_cache(maxsize=2)
def _solutions(fast: bool):
    """All Fig. 6.1-6.3 optima, warm-started from the deterministic optimum."""
    plant, ctrl, ref, field = _setup(fast)
    maxiter = 15 if fast else 200
    det = solve_tracking(TrackingProblem(plant, ctrl, ref), maxiter=maxiter)
    sols = {}
    for name in RANDOM:
        for obj in ("avg", "var"):
            prob = TrackingProblem(plant, ctrl, ref, uncertain={name: _dist(plant, name)}, objective=obj)
            sols[name, obj] = solve_tracking(prob, start=det.params, maxiter=maxiter)
    return plant, ctrl, ref, field, det, sols


def variance_term_clause(var_terms, mean_error: float, ratio: float) -> str:
    """Why c2 does (not) matter in (6.23): the sizes of its two terms at the J_var optima.

    ``var_terms`` are ||y_var|| [strain^2] of the random parameters, ``mean_error`` the largest
    ||y_avg|| [strain], ``ratio`` the largest c2 ||y_var|| / (c1 ||y_avg||); below 0.05 the
    variance term cannot change the optimum.
    """
    return (f"the variance term c2 ||y_var|| is at most {ratio:.1e} of c1 ||y_avg||, because (6.23) adds a "
            f"variance (strain^2, {min(var_terms):.2g}-{max(var_terms):.2g} at the J_var optima) to a "
            f"strain error (at most {mean_error:.2g}), so c2 = 10 "
            f"{'cannot matter' if ratio < 0.05 else 'matters'}.")  # fmt: skip


def fig_6_1_2_3(out, fast):
    """Figs. 6.1-6.3: mean +-2 sigma, relative error of the mean, optimal inputs."""
    from ..plot import plot_optimal_inputs, plot_relative_error, plot_uncertain_tracking

    plant, ctrl, ref, field, det, sols = _solutions(fast)
    grid = [[(f"{TEX[n]} random, minimise $J_{{{o}}}$", sols[n, o]) for o in ("avg", "var")] for n in RANDOM]
    files = [save_figure(plot_uncertain_tracking(grid), out, "fig6_1_uncertain_tracking.png",
                         "Fig. 6.1: strain at the optima under one random parameter each")]
    avg = [(TEX[n], sols[n, "avg"]) for n in RANDOM]
    files.append(save_figure(plot_relative_error(avg), out, "fig6_2_relative_error.png",
                              "Fig. 6.2: relative error of the mean strain ($J_{avg}$ optima)"))
    files.append(
        save_figure(plot_optimal_inputs([("deterministic", det), *avg]), out, "fig6_3_optimal_inputs.png",
                    "Fig. 6.3: optimal fields, deterministic and $J_{avg}$")
    )
    rows, csv_rows = [], []
    ref_norm = float(np.sqrt(ctrl.dt * np.sum(ref[1:] ** 2)))
    for n in RANDOM:
        a, v = sols[n, "avg"], sols[n, "var"]
        sd = np.sqrt(a.objective.variance_error)
        early = sd[1 : 1 + max(1, int(0.1 / ctrl.dt))].mean()
        late = sd[-int(0.5 / ctrl.dt) :].mean()
        diff_av = np.abs(a.inputs - v.inputs).max() / 1e6
        rows.append([LABELS[n], f"{a.value:.3e}", f"{a.value / ref_norm * 100:.2f}", f"{v.value:.3e}",
                     f"{10 * v.objective.norm_variance:.2e}",
                     f"{diff_av:.3g}", f"{early * 100:.2e}", f"{late * 100:.2e}",
                     f"{a.seconds:.1f}"])  # fmt: skip
        csv_rows.append(
            [n, a.value, v.value, v.objective.norm_mean, v.objective.norm_variance, diff_av, early, late]
        )
    files.append(write_csv(out, "fig6_summary.csv",
                           ["parameter", "J_avg", "J_var", "norm_mean_var", "norm_variance_var",
                            "max_input_diff_MV_per_m", "std_first_0.1s", "std_last_0.5s"],
                           csv_rows))  # fmt: skip
    table = md_table(["random", "J_avg at opt.", "J_avg / ||y_D|| [%]", "J_var at opt.", "c2 ||var||",
                      "max |E_avg - E_var| [MV/m]", "mean σ first 0.1 s [%]", "mean σ last 0.5 s [%]",
                      "solve [s]"], rows)  # fmt: skip
    P = np.array([sols[n, "avg"].inputs for n in RANDOM])
    spread = float(np.abs(P - P.mean(axis=0)).max() / 1e6)
    max_av = max(float(np.abs(sols[n, "avg"].inputs - sols[n, "var"].inputs).max() / 1e6) for n in RANDOM)
    ratio = max(
        10 * sols[n, "var"].objective.norm_variance / sols[n, "var"].objective.norm_mean for n in RANDOM
    )
    var_terms = [sols[n, "var"].objective.norm_variance for n in RANDOM]  # the two terms of (6.23)
    mean_err = max(sols[n, "var"].objective.norm_mean for n in RANDOM)
    tau_sd = np.sqrt(sols["relaxation_time", "avg"].objective.variance_error)
    growth = tau_sd[-1] / max(tau_sd[1], 1e-300)
    rel = max(
        float(np.max(np.abs(sols[n, "avg"].objective.mean_error[1:]) / np.abs(ref[1:]))) for n in RANDOM
    )
    rel_piece = max(
        float(np.max(np.abs(sols[n, "avg"].objective.mean_error[1:].reshape(ctrl.n_pieces, -1).mean(axis=1))
                     / np.abs(ref[1:]).reshape(ctrl.n_pieces, -1).mean(axis=1)))
        for n in RANDOM
    )  # fmt: skip
    sentence = (
        f"Fig. 6.2: the relative error of the mean peaks at {rel * 100:.2g} % (piece averages: "
        f"{rel_piece * 100:.2g} %), {'above' if rel * 100 > 0.16 else 'within'} the range 0-0.16 of the "
        f"seed's Fig. 6.2 axis (labelled 'Strain (%)', E-optimal-8; the seed prints no number). Ours is the "
        f"within-piece mismatch between a constant field and the sinusoidal field behind y_D. "
        f"Deterministic optimum: J = {det.value:.3e} ({det.value / ref_norm * 100:.2f} % of ||y_D||; "
        f"the floor "
        f"is the {ctrl.n_pieces}-piece approximation of the sinusoidal field that made y_D). "
        f"{'As the seed reports, minimising' if max_av < 1e-3 else 'Unlike the seed, minimising'} "
        f"J_avg and J_var gives {'the same' if max_av < 1e-3 else 'different'} "
        f"inputs (largest difference {max_av:.2g} MV/m): "
        + variance_term_clause(var_terms, mean_err, ratio) + " "
        f"The optimal inputs for the three random parameters differ by "
        f"at most {spread:.2g} MV/m ("
        f"{'insensitive, as the seed found' if spread < 0.05 else 'a visible difference, unlike the seed'}). "
        f"With τ random the output standard deviation grows {growth:.3g}-fold from the first step to T "
        f"(the seed: little variance at first, growing as dipoles switch); with d and "
        f"{LABELS['remanence_strain_delta']} it is "
        f"large from the first step (they scale the output directly)."
    )
    conclusions = {
        "Fig. 6.2 peak vs the seed's axis": "above" if rel * 100 > 0.16 else "within",
        "J_avg and J_var optima": "the same" if max_av < 1e-3 else "different",
        "c2 = 10": "cannot matter" if ratio < 0.05 else "matters",
        "optima across the random parameter": "insensitive" if spread < 0.05 else "different",
        "std with tau random": "grows" if growth > 1 else "does not grow",
    }
    return ReportItem("fig6_1_3", "Figs. 6.1-6.3 - uncertain optimal tracking", files, sentence, table,
                      conclusions=conclusions)


class _SampleStrain:
    """Rod strain trajectory for one parameter sample (plain data: picklable to workers)."""

    def __init__(self, plant, dt, inputs):
        self.plant, self.dt, self.inputs = plant, dt, inputs

    def __call__(self, **params):
        return self.plant.replace(**params).simulate(self.dt, self.inputs)["strain"]


def mc_sentence(n_times, z_mean, z_variance, n_mc, slope, rel_variance):
    """The Monte Carlo check's sentence from its numbers (tests feed both sides of the criterion).

    ``z_mean``/``z_variance``: the largest |GPC - MC| over the times in MC standard errors;
    agreement means both < 4. ``slope``: fitted exponent of the MC half-width against N;
    ``rel_variance``: |GPC/MC - 1| of the final variance.
    """
    return (
        f"With d random, at the J_avg optimum: over all {n_times} times the 4-point GPC mean lies within "
        f"{z_mean:.2f} and the GPC variance within {z_variance:.2f} Monte Carlo standard errors of "
        f"{n_mc} samples ("
        f"{'agreement' if max(z_mean, z_variance) < 4 else 'disagreement'} by the criterion "
        "'within 4 MC standard errors at every time'); "
        f"the MC interval half-width falls like N^{slope:.2f} (theory N^-0.5). Relative GPC-MC difference "
        f"of the final variance: {rel_variance * 100:.2g} %."
    )


def monte_carlo_check(out, fast):
    """GPC (4-point collocation) vs Monte Carlo at the J_avg optimum with d random."""
    from ..plot import plot_mc_convergence

    plant, ctrl, ref, field, det, sols = _solutions(fast)
    name = "piezoelectric_constant"
    res = sols[name, "avg"]
    dist = {name: _dist(plant, name)}
    rule = tensor_grid([gauss_hermite(4)])
    sample = _SampleStrain(plant, ctrl.dt, res.inputs)
    vals = np.array([sample(**{name: float(dist[name].from_standard(z))}) for z in rule.nodes[0]])
    pce = fit_polynomial_chaos(rule, vals, ["hermite"], 3)
    n_mc = 32 if fast else 400
    mc = monte_carlo(sample, dist, n_mc, np.random.default_rng(20261213))
    se_m = mc.mean_halfwidth / 1.96
    se_v = mc.variance_halfwidth / 1.96
    sl = slice(1, None)
    zm = np.abs(pce.mean[sl] - mc.mean[sl]) / np.maximum(se_m[sl], 1e-300)
    zv = np.abs(pce.variance[sl] - mc.variance[sl]) / np.maximum(se_v[sl], 1e-300)
    conv = mc.convergence()
    conv_T = {k: (v[:, -1] if v.ndim == 2 else v) for k, v in conv.items()}
    files = [save_figure(plot_mc_convergence(conv_T, pce.mean[-1], pce.variance[-1], "of y(T)"), out,
                         "fig6_mc_convergence.png",
                         "Monte Carlo against polynomial chaos: final strain")]  # fmt: skip
    files.append(write_csv(out, "fig6_mc_convergence.csv", ["n", "mean", "mean_halfwidth", "variance",
                           "variance_halfwidth"], zip(conv_T["n"], conv_T["mean"], conv_T["mean_halfwidth"],
                           conv_T["variance"], conv_T["variance_halfwidth"], strict=True)))  # fmt: skip
    hw = conv_T["mean_halfwidth"]
    slope = float(np.polyfit(np.log(conv_T["n"]), np.log(hw), 1)[0])
    rel_var = abs(pce.variance[-1] / mc.variance[-1] - 1)
    sentence = mc_sentence(zm.size, float(zm.max()), float(zv.max()), n_mc, slope, rel_var)
    verdict = "agreement" if max(float(zm.max()), float(zv.max())) < 4 else "disagreement"
    return ReportItem("fig6_mc", "Monte Carlo check of the collocation statistics", files, sentence,
                      conclusions={"GPC vs Monte Carlo": verdict})


def _node_params(dists, nodes, q) -> dict[str, float]:
    """The parameters of :data:`RANDOM` at node ``q`` of a rule on the standard variables."""
    return {n: float(dists[n].from_standard(nodes[i, q])) for i, n in enumerate(RANDOM)}


def _sobol(plant, ctrl, ref, dists, u):
    """(tensor rule, PCE, first-order, total indices) of three outputs at the input ``u``.

    The outputs: the tracking error ||y - y_D||, the final strain y(T) and the strain at T/10,
    on the :data:`SOBOL_POINTS`-point Gauss-Hermite tensor grid of the three random
    parameters; indices of shape (3 parameters, 3 outputs).
    """
    order = SOBOL_POINTS
    rule = tensor_grid([gauss_hermite(order)] * 3)
    sample = _SampleStrain(plant, ctrl.dt, u)
    qoi = []
    for q in range(rule.n_nodes):
        y = sample(**_node_params(dists, rule.nodes, q))
        qoi.append([np.sqrt(ctrl.dt * np.sum((y - ref)[1:] ** 2)), y[-1], y[len(y) // 10]])
    pce = fit_polynomial_chaos(rule, np.array(qoi), ["hermite"] * 3, order - 1)
    return rule, pce, pce.sobol_first(), pce.sobol_total()


def _sparse_final_moments(plant, ctrl, dists, u):
    """(rule, mean, variance) of y(T) at ``u`` on the level-2 nested Genz-Keister Smolyak grid."""
    sp = smolyak_grid(["genz_keister"] * 3, 2, warn=False)
    sample = _SampleStrain(plant, ctrl.dt, u)
    vals = np.array([sample(**_node_params(dists, sp.nodes, q))[-1] for q in range(sp.n_nodes)])
    mean = sp.expect(vals)
    return sp, mean, sp.expect((vals - mean) ** 2)


@dataclasses.dataclass(frozen=True)
class _Regime:
    """The short-horizon regime where the optimum depends on the random parameter, and its ablations.

    Each ``spread*`` is the largest difference [MV/m] between the optima with one parameter of
    :data:`RANDOM` random at a time: ``spread`` for J_var with ``c2`` and the final-position term,
    ``spread_c2_small`` with c2 = 10, ``spread_no_final`` without the final-position term,
    ``spread_std`` for J_std with c2 = 10; ``solutions`` the first case's optima per parameter.
    """

    c2: float
    solutions: dict
    spread: float
    spread_c2_small: float
    spread_no_final: float
    spread_std: float
    n_stopped: int
    n_extra: int

    @property
    def ingredient(self) -> str:
        """Which ingredient makes the optima parameter-dependent (a five-fold larger spread)."""
        if self.spread_no_final > 5 * self.spread_c2_small:
            return "c2"
        return "final-position error" if self.spread_c2_small > 5 * self.spread_no_final else "both"


def _sensitive_regime(plant, dists, fast) -> _Regime:
    """J_var on tracking plus final-position error, T = 0.5 s, 10 pieces (see :class:`_Regime`)."""
    # A regime where the optimum depends on the random parameter: short horizon, tracking plus
    # final-position error, c2 large enough for the variance (strain^2) to count.
    short = ControlParameterization(0.5, 10, dt=0.01)
    sref = plant.simulate(short.dt, 0.5e6 + 0.25e6 * np.sin(2 * np.pi * short.timepts))["strain"]
    c2 = 1e6

    def solve_regime(objective, c2_, final):
        sols_ = {}
        for n in RANDOM:
            prob = TrackingProblem(plant, short, sref, uncertain={n: dists[n]}, objective=objective, c2=c2_,
                                   tracking_weight=1.0, final_weight=final)  # fmt: skip
            sols_[n] = solve_tracking(prob, maxiter=15 if fast else 200)  # default start: 0 V/m
        params = np.array([sols_[n].params for n in RANDOM]) / 1e6
        return sols_, float(np.abs(params - params.mean(axis=0)).max())

    regime, spread = solve_regime("var", c2, 1.0)
    # which ingredient makes the optima parameter-dependent: the large c2 or the final-position term?
    abl_c2, spread_c2_small = solve_regime("var", 10.0, 1.0)
    abl_final, spread_no_final = solve_regime("var", c2, 0.0)
    std_sols, spread_std = solve_regime("std", 10.0, 1.0)
    extra = [r for d_ in (abl_c2, abl_final, std_sols) for r in d_.values()]
    return _Regime(c2, regime, spread, spread_c2_small, spread_no_final, spread_std,
                   sum(not r.success for r in extra), len(extra))  # fmt: skip


def _regime_clause(reg: _Regime, spread_t: float, fast: bool) -> str:
    """The sentence's second half: the regime, why the fields differ, and the ablations."""
    regime, c2, spread = reg.solutions, reg.c2, reg.spread
    dep = spread > 5 * spread_t
    mean_field = {n: regime[n].params.mean() / 1e6 for n in RANDOM}
    lower = {n: mean_field[n] < mean_field["relaxation_time"] - 0.1 for n in RANDOM}
    why = "; ".join([
        "d enters the variance as (d u sd)^2, so a small field cuts it" if lower["piezoelectric_constant"]
        else "with d random the field is not lowered",
        f"{LABELS['remanence_strain_delta']} scales int (x+ + x-), which a negative field lowers by 90° "
        "switching" if lower["remanence_strain_delta"]
        else f"with {LABELS['remanence_strain_delta']} random no lower-field optimum was found",
        "τ acts only through switching, so with τ random the input tracks",
    ])  # fmt: skip
    verdict = "the optimal input does depend on which parameter is uncertain" if dep else "still insensitive"
    return (
        f"with J_var on tracking plus final-position error (T = 0.5 s, 10 pieces, c2 = {c2:g}) they differ "
        f"by "
        f"{spread:.2g} MV/m: "
        f"{verdict} (||y_var|| with d random: "
        f"{regime['piezoelectric_constant'].objective.norm_variance:.2e} "
        f"vs {regime['relaxation_time'].objective.norm_variance:.2e} with τ random). Mean optimal field: "
        + ", ".join(f"{LABELS[n]} random {regime[n].params.mean() / 1e6:.2f} MV/m" for n in RANDOM)
        + f" ({why}). Which ingredient does it: with c2 = 10 and the final-position term the optima "
        f"differ by {reg.spread_c2_small:.3g} MV/m, with c2 = {c2:g} and no final-position term by "
        f"{reg.spread_no_final:.3g} MV/m, so "
        + {"c2": "the large variance weight c2, not the final-position error, makes the optimum depend on "
                 "the parameter",
           "final-position error": "the final-position error, not the variance weight, makes the optimum "
                                   "depend on the parameter",
           "both": "both ingredients contribute"}[reg.ingredient]
        + f". With the standard deviation in place of the variance (J_std, units of the tracking error, "
        f"c2 = 10, final-position term on; not in the seed) the optima differ by {reg.spread_std:.3g} MV/m: "
        + ("the conclusion holds without an extreme weight" if reg.spread_std > 5 * spread_t else
           "at the seed's c2 = 10 the optimum is again insensitive")
        + (f" ({reg.n_stopped} of these {reg.n_extra} solves stopped before converging"
           + (", maxiter 15 in --fast" if fast else "") + ")" if reg.n_stopped else "") + "."
    )  # fmt: skip


def sensitivity(out, fast):
    """Sobol indices (joint 3-parameter PCE) and a regime where the optimum depends on them."""
    from ..plot import plot_optimal_inputs, plot_sobol

    plant, ctrl, ref, field, det, sols = _solutions(fast)
    dists = {n: _dist(plant, n) for n in RANDOM}
    u = det.inputs
    rule, pce, s1, st = _sobol(plant, ctrl, ref, dists, u)
    names = [LABELS[n] for n in RANDOM]
    qlabels = ["tracking error ||y - y_D||", "final strain y(T)", "strain y(T/10)"]
    tex_q = [r"tracking error $\|y - y_D\|$", "final strain $y(T)$", "strain $y(T/10)$"]
    files = [save_figure(plot_sobol([TEX[n] for n in RANDOM], s1, st, tex_q), out, "fig6_sobol.png",
                         "Sobol indices of three outputs (first order and total)")]
    sp, sp_mean, sp_var = _sparse_final_moments(plant, ctrl, dists, u)
    # All three random at once, on the nested sparse grid (positive weights at level 2)
    joint = TrackingProblem(plant, ctrl, ref, uncertain=dists, objective="var", sparse_level=2, nested=True)
    jres = solve_tracking(joint, start=det.params, maxiter=15 if fast else 200)
    jdiff = float(np.abs(jres.params - det.params).max() / 1e6)
    reg = _sensitive_regime(plant, dists, fast)
    Pt = np.array([sols[n, "avg"].params for n in RANDOM]) / 1e6
    spread_t = float(np.abs(Pt - Pt.mean(axis=0)).max())
    files.append(save_figure(plot_optimal_inputs([(f"{TEX[n]} random", reg.solutions[n]) for n in RANDOM]),
                             out, "fig6_sensitive_regime_inputs.png",
                             "Optimal fields where the optimum depends on the random parameter"))  # fmt: skip
    rows = [[qlabels[q]] + [f"{s1[i, q]:.3f} / {st[i, q]:.3f}" for i in range(3)] for q in range(3)]
    table = md_table(["quantity (at the deterministic optimum)"] + [f"S / T of {x}" for x in names], rows)
    top = [names[int(np.argmax(st[:, q]))] for q in range(3)]
    sentence = (
        f"Sobol indices from a degree-{SOBOL_POINTS - 1} PCE on the {rule.n_nodes}-point Gauss-Hermite "
        f"tensor grid (10 % standard deviations): the tracking error is dominated by {top[0]}, the final "
        f"strain by {top[1]}. "
        f"A nested Genz-Keister Smolyak grid with {sp.n_nodes} nodes gives the mean and variance of y(T) "
        f"within {abs(sp_mean / pce.mean[1] - 1):.1e} and {abs(sp_var / pce.variance[1] - 1):.1e} "
        f"(relative) of the tensor grid. Jointly random (J_var on the {joint.rule.n_nodes}-node nested "
        f"grid, {jres.n_iterations} iterations, {jres.seconds:.1f} s): J_var = {jres.value:.3e}, optimum "
        f"within {jdiff:.2g} MV/m of the deterministic one. Tracking optima (Fig. 6.3) differ across the "
        f"random parameter "
        f"by at most {spread_t:.2g} MV/m; "
        + _regime_clause(reg, spread_t, fast)
    )
    title = "Sensitivity: Sobol indices and a parameter-dependent optimum"
    conclusions = {
        "tracking error dominated by": top[0],
        "final strain dominated by": top[1],
        "tau's total index on the tracking error": "below 0.01" if st[0, 0] < 0.01 else "0.01 or more",
        "optimum with J_var, c2 = 1e6, final term": "depends" if reg.spread > 5 * spread_t else "insensitive",
        "what makes it depend": reg.ingredient,
        "J_std at c2 = 10": "depends" if reg.spread_std > 5 * spread_t else "insensitive",
    }
    return ReportItem("fig6_sensitivity", title, files, sentence, table, conclusions=conclusions)


def infeasible_reference(out, fast):
    """What the optimiser does with a reference beyond the actuator's reach (4x the amplitude)."""
    from ..plot import plot_optimal_inputs

    plant, ctrl, ref, field, det, sols = _solutions(fast)
    top = plant.simulate(ctrl.dt, np.full(ctrl.n_times, 2.0e6))["strain"][-1]
    mid = ref[1:].mean()
    factor = (1.3 * top - mid) / (ref.max() - mid)  # peaks 30 % above the reachable strain
    big = mid + factor * (ref - mid)
    res = solve_tracking(TrackingProblem(plant, ctrl, big), start=det.params, maxiter=15 if fast else 200)
    y = res.reference + res.objective.mean_error
    at_bound = float(np.mean(np.isclose(res.params, 2.0e6)))
    cases = [(f"{factor:.2g} x amplitude", res), ("feasible reference", det)]
    files = [save_figure(plot_optimal_inputs(cases), out, "fig6_infeasible_inputs.png",
                         "Optimal fields for an infeasible and the feasible reference")]
    sentence = (
        f"Reference with {factor:.3g}x the amplitude of y_D about its mean peaks at {big.max() * 100:.3f} % "
        f"strain, {'above' if big.max() > top else 'below'} the {top * 100:.3f} % the rod reaches with "
        f"E_max = 2 MV/m held: the optimiser puts "
        f"{at_bound * 100:.0f} % of the pieces on the upper field bound and stops at J = {res.value:.3e} "
        f"({res.value / np.sqrt(ctrl.dt * np.sum(big[1:] ** 2)) * 100:.1f} % of ||y_ref||), max strain "
        f"reached {y.max() * 100:.3f} % (solver: {res.message})."
    )
    return ReportItem("fig6_infeasible", "An infeasible reference", files, sentence,
                      conclusions={"reference vs reachable strain": "above" if big.max() > top else "below",
                                   "pieces on the upper bound": "some" if at_bound > 0 else "none"})


ITEMS = [fig_6_1_2_3, monte_carlo_check, sensitivity, infeasible_reference]
