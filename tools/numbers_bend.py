# ruff: noqa: E501 -- SEC7 below is the document's text: its lines are the document's lines
"""The ch4 bender groups of tools/docs_numbers.py: docs/sma-bender.md sec. 7 (and sec. 7.1's inputs).

Loaded by ``tools/docs_numbers.py`` (its plug-in hook); values in ``docs/_numbers_bend.json``.
Sec. 7 prints the full-mode results of three items of ``hemkit reproduce ch4``
(:mod:`hemkit.reproduce.ch4_bender`); the groups call them with the same settings:

- ``bend_campaign`` (slow, ~3.5 min on the shared 2-core machine): ``_bender_campaign(False)``,
  the cached estimation + PI tuning + nine closed-loop runs behind ``fig_4_6_densities`` and
  ``figs_4_7_4_8_tracking``, read with the same metrics and formulas those items print;
- ``bend_coverage`` (slow, ~9 min): the item ``bender_bound_coverage(out, fast=False)`` itself
  (10 experiments, seeds 100-109), its CSV table read back;
- ``bend_study`` (slow, 331 s wall on the 2-core machine at load ~2): sec. 4's 50-experiment
  coverage study, ``examples/bender_coverage_study.py main(50, naive=True)``, its seeds in two
  halves run by two processes (each experiment depends only on its seed);
- ``bend_inputs`` (cheap): the items' settings (``BENDER``, ``REFERENCES``) and the constants of
  ``examples/bender_fair_comparison.py`` that sec. 7.1 states as its set-up.

    PYTHONPATH=src python tools/docs_numbers.py --groups bend_campaign,bend_coverage
    PYTHONPATH=src python tools/numbers_bend.py   # rewrite sec. 7 from docs/_numbers_bend.json
"""

from __future__ import annotations

import csv
import functools
import json
import math
import re
import sys
import tempfile
from pathlib import Path

import numpy as np
from docs_numbers import group, number, quote, repo_module

if __name__ == "__main__":  # as a script: docs_numbers has loaded this file as its plug-in already
    sys.exit(sys.modules["docs_numbers_numbers_bend"].main())

DOC = "docs/sma-bender.md"
ROOT = Path(__file__).resolve().parents[1]

#: the nine runs of sec. 7's table: reference tag, controller tag (order of _bender_campaign)
REFS = ("sine1", "sine2", "square")
CTLS = ("pi", "smc25", "smc100")
COLS = ("rms", "max", "down", "up", "bound", "chatter", "sign")
PARS = ("h", "H", "g")


# ----------------------------------------------------------------------- the campaign (fig 4.6-4.8)
@group(
    "bend_campaign",
    slow=True,
    how="hemkit.reproduce.ch4_bender._bender_campaign(fast=False) (the items fig_4_6_densities and "
    "figs_4_7_4_8_tracking, full mode: 16 x 16, 100 Hz, 30 s runs, seed 1), their metrics",
)
def bend_campaign() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.reproduce import ch4_bender as cb

    c = cb._bender_campaign(False)
    post, ex = c["posterior"], c["experiment"]
    truth, nom = ex.true_thermal.as_array(), ex.nominal.thermal.as_array()
    cov = post.covers(truth)
    o: dict[str, float] = {
        "bend_n_records": len(c["records"]),
        "bend_record_s": float(c["records"][0].timepts[-1]),
        "bend_noise_std": float(post.noise_std),
        "bend_sensor_noise": float(ex.settings.temperature_noise_std),
        "bend_rho": float(post.residual_autocorrelation),
        # the factor DRAM divides SS and n by: for the propagated two-pass fit the largest ratio of the
        # propagated covariance's variances of (h, H, gamma) to the white-noise ones (thermal._covariance)
        "bend_widen": float(post.likelihood_inflation),
        "bend_delta": float(post.temperature_offset[0]),
        "bend_delta_lo": float(post.temperature_offset[1]),
        "bend_delta_hi": float(post.temperature_offset[2]),
        # the offset of the temperature driving the nominal HEM that maps it onto the true wire
        "bend_delta_true": -float(ex.settings.reference_temperature_error),
        "bend_n_covered": int(cov.sum()),
    }
    for i, p in enumerate(PARS):
        o[f"bend_{p}_nom"], o[f"bend_{p}_true"] = float(nom[i]), float(truth[i])
        o[f"bend_{p}_mean"] = float(post.mean[i])
        o[f"bend_{p}_lo"], o[f"bend_{p}_hi"] = float(post.interval[i, 0]), float(post.interval[i, 1])
        o[f"bend_{p}_delta"] = float(post.half_widths[i])
        o[f"bend_{p}_covers"] = int(cov[i])
    tu0, tu = c["tuning0"], c["tuning"]
    o.update(
        bend_step_gain=float(tu0.gain),
        bend_step_tau=float(tu0.time_constant),
        bend_step_delay=float(tu0.delay),
        bend_kp0=float(tu0.kp),
        bend_kp=float(tu.kp),
        bend_ki=float(tu.ki),
        bend_pi_factor=float(tu.kp / tu0.kp),
        bend_trial_first=float(c["log"][0][1]),
        bend_trial_last=float(c["log"][-1][1]),
        bend_duration=float(c["duration"]),
        bend_rate=float(ex.settings.sample_rate),
        bend_rate_smc=float(ex.settings.sample_rate / cb.BENDER["smc_every"]),
        bend_L_smc25=float(c["gains"][cb.BENDER["smc_every"]]),
        bend_L_smc100=float(c["gains"][1]),
    )
    met = c["metrics"]
    for r, (name, runs) in zip(REFS, c["runs"].items(), strict=True):
        for k, (run, m) in zip(CTLS, zip(runs, met[name], strict=True), strict=True):
            t = f"bend_{r}_{k}_"
            o[t + "rms"], o[t + "max"] = float(m.rms_error), float(m.max_error)
            o[t + "chatter"] = float(m.current_chatter)
            if m.overshoot_down.size:
                o[t + "down"], o[t + "up"] = float(m.overshoot_down.mean()), float(m.overshoot_up.mean())
            if not math.isnan(m.bound_exceeded):
                o[t + "bound"] = float(m.bound_exceeded * 100)
            if k != "pi":
                o[t + "sign"] = int(cb._surface_sign_changes(run))
    for k in CTLS:  # figs_4_7_4_8_tracking's second conclusion
        o[f"bend_ratio_{k}"] = o[f"bend_sine2_{k}_rms"] / o[f"bend_sine1_{k}_rms"]
        o[f"bend_inc_{k}"] = o[f"bend_sine2_{k}_rms"] - o[f"bend_sine1_{k}_rms"]
    for k in ("smc25", "smc100"):
        o[f"bend_chatter_ratio_{k}_min"] = min(
            o[f"bend_{r}_{k}_chatter"] / o[f"bend_{r}_pi_chatter"] for r in REFS
        )
        o[f"bend_chatter_ratio_{k}_max"] = max(
            o[f"bend_{r}_{k}_chatter"] / o[f"bend_{r}_pi_chatter"] for r in REFS
        )
    ex_all = [o[f"bend_{r}_{k}_bound"] for r in REFS for k in ("smc25", "smc100")]
    o["bend_bound_max"] = max(ex_all)
    # ch4_bender_bound.png (the 0.1 Hz sine, SMC at 25 Hz): the bound against |true term|
    info = c["runs"]["0.1 Hz sine"][1].info
    b, d = info["bound"], np.abs(info["uncertain_true"])
    ok = np.isfinite(b) & np.isfinite(d)
    o["bend_bound_mean_ratio"] = float(b[ok].mean() / d[ok].mean())
    # the level of the intervals: the share of the chain (h, H, gamma) inside each interval
    s = post.samples
    inside = (s >= post.interval[:, 0]) & (s <= post.interval[:, 1])
    o["bend_level_min"] = float(100 * inside.mean(axis=0).min())
    o["bend_level_max"] = float(100 * inside.mean(axis=0).max())
    return o


for _k in (
    "n_records record_s noise_std sensor_noise rho widen delta delta_lo delta_hi delta_true n_covered "
    "step_gain step_tau step_delay kp0 kp ki pi_factor trial_first trial_last duration rate rate_smc "
    "L_smc25 L_smc100 bound_max bound_mean_ratio level_min level_max"
).split():
    number(f"bend_{_k}", "bend_campaign", f"sec. 7 campaign: {_k} (see the group's code for units)")
for _p in PARS:
    for _q in ("nom", "true", "mean", "lo", "hi", "delta", "covers"):
        number(f"bend_{_p}_{_q}", "bend_campaign", f"posterior table, {_p}: {_q} (units of the parameter)")
for _r in REFS:
    for _c in CTLS:
        for _q in COLS:
            if (_q in ("down", "up") and _r != "square") or (_q in ("bound", "sign") and _c == "pi"):
                continue
            number(f"bend_{_r}_{_c}_{_q}", "bend_campaign", f"{_r}, {_c}: {_q} [deg, %, A or count]")
for _c in CTLS:
    number(f"bend_ratio_{_c}", "bend_campaign", f"{_c}: RMS error 0.2 Hz / 0.1 Hz sine [-]")
    number(f"bend_inc_{_c}", "bend_campaign", f"{_c}: RMS error 0.2 Hz - 0.1 Hz sine [deg]")
for _c in ("smc25", "smc100"):
    for _e in ("min", "max"):
        number(f"bend_chatter_ratio_{_c}_{_e}", "bend_campaign", f"{_c}/PI current chatter, {_e} [-]")


# ----------------------------------------------------------------------- the coverage item
def _coverage(fast: bool) -> dict[str, float]:
    """Run ``bender_bound_coverage`` and read its CSV table back."""
    from hemkit.reproduce import ch4_bender as cb

    with tempfile.TemporaryDirectory() as tmp:
        cb.bender_bound_coverage(Path(tmp), fast)
        with open(Path(tmp) / "ch4_bender_coverage.csv", newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))[1:]
    seeds = [int(r[0]) for r in rows]
    cov = np.array([[c == "yes" for c in r[1:7]] for r in rows])
    exc = np.array([float(r[7]) for r in rows])
    o: dict[str, float] = {"n": len(rows), "seed_first": seeds[0], "seed_last": seeds[-1]}
    for i, p in enumerate(PARS):
        o[f"model_{p}"] = 100 * cov[:, i].mean()
        o[f"oracle_{p}"] = 100 * cov[:, 3 + i].mean()
        o[f"same_{p}"] = int(np.array_equal(cov[:, i], cov[:, 3 + i]))
        for j, s in enumerate(np.array(seeds)[~cov[:, i]]):
            o[f"miss_{p}_{j}"] = int(s)
    o["never"] = int(np.count_nonzero(exc == 0))
    o["median"], o["max"] = float(np.median(exc)), float(exc.max())
    for j, i in enumerate(np.flatnonzero(exc > 0)):
        o[f"exc_seed_{j}"], o[f"exc_{j}"] = seeds[i], float(exc[i])
    return o


@group(
    "bend_coverage",
    slow=True,
    how="hemkit.reproduce.ch4_bender.bender_bound_coverage(out, fast=False): 10 experiments "
    "(seeds 100-109), its table (ch4_bender_coverage.csv); ~9 min",
)
def bend_coverage() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    return {f"bend_cov_{k}": v for k, v in _coverage(False).items()}


for _g, _t in (("bend_coverage", "bend_cov_"),):
    for _k in ("n", "seed_first", "seed_last", "never", "median", "max"):
        number(_t + _k, _g, f"coverage item: {_k} (count, seed or % of SMC samples)")
    for _p in PARS:
        for _q in ("model", "oracle", "same"):
            number(f"{_t}{_q}_{_p}", _g, f"coverage item, {_p}: {_q} (% of experiments; same: 1/0)")
for _p, _n in (("h", 2), ("H", 2), ("g", 2)):
    for _j in range(_n):
        number(f"bend_cov_miss_{_p}_{_j}", "bend_coverage", f"seed of the {_j + 1}th experiment missing {_p}")
for _j in range(2):
    number(f"bend_cov_exc_seed_{_j}", "bend_coverage", "seed of an experiment that exceeds the bound")
    number(f"bend_cov_exc_{_j}", "bend_coverage", "its bound exceeded [% SMC samples]")


# ----------------------------------------------------------------------- the items' settings
@functools.cache
def _tree(path: str):
    """The parsed module ``path`` (relative to the repository)."""
    import ast

    return ast.parse((ROOT / path).read_text(encoding="utf-8"))


def _literal(path: str, name: str):
    """The literal value assigned to ``name`` at module level of ``path`` (read, not imported)."""
    import ast

    tree = _tree(path)
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == name for t in node.targets):
            return ast.literal_eval(node.value)
    raise KeyError(f"{name} not assigned in {path}")


def _defaults(path: str, func: str) -> dict:
    """The literal keyword-only defaults of function ``func`` in ``path``."""
    import ast

    tree = _tree(path)
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name == func:
            a = node.args
            return {k.arg: ast.literal_eval(v) for k, v in zip(a.kwonlyargs, a.kw_defaults, strict=True) if v}
    raise KeyError(f"{func} not defined in {path}")


@group(
    "bend_inputs",
    slow=False,
    how="the settings of the ch4 bender items, read from src/hemkit/reproduce/ch4_bender.py (BENDER, "
    "REFERENCES) and the reference defaults of src/hemkit/loops/bender.py (Python's ast, no import)",
)
def bend_inputs() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    b = _literal("src/hemkit/reproduce/ch4_bender.py", "BENDER")
    refs = _literal("src/hemkit/reproduce/ch4_bender.py", "REFERENCES")
    sq = _defaults("src/hemkit/loops/bender.py", "square_reference")
    o = {f"bend_in_{k}": float(b[k]) for k in ("lam", "eta", "record_current", "t_start", "observability_slope")}
    o["bend_in_phi"] = float(b["sliding"]["boundary_layer"])
    o["bend_in_k_theta"] = float(b["sliding"]["angle_integral"])
    o.update({f"bend_in_f_{t}": float(r[2]) for t, r in zip(REFS, refs, strict=True)})
    o["bend_in_low"], o["bend_in_high"] = float(sq["low"]), float(sq["high"])
    o["bend_in_jump"] = o["bend_in_high"] - o["bend_in_low"]
    # sec. 7.1: the held-out references of examples/bender_fair_comparison.py (its ``tests`` keys)
    for t, name in zip(REFS, _fair_tests(), strict=True):
        o[f"bend_fair_f_{t}"] = float(name.split(" Hz")[0])
    return o


def _fair_tests() -> list[str]:
    """The keys of the dict ``tests`` in examples/bender_fair_comparison.py main() (in order)."""
    import ast

    for node in ast.walk(_tree("examples/bender_fair_comparison.py")):
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "tests" for t in node.targets):
            return [ast.literal_eval(k) for k in node.value.keys]
    raise KeyError("no dict 'tests' in examples/bender_fair_comparison.py")


for _k in (
    "lam eta record_current t_start observability_slope phi k_theta f_sine1 f_sine2 f_square low high jump "
    "fair_f_sine1 fair_f_sine2 fair_f_square"
).split():
    number(f"bend_{_k}" if _k.startswith("fair") else f"bend_in_{_k}", "bend_inputs", f"ch4 bender item setting {_k} (units of BENDER's comments)")


# ----------------------------------------------------------------------- sec. 7's text
#: sec. 7 of docs/sma-bender.md up to its fast-mode paragraph, with ``{key:format}`` where a
#: group's value is printed (``{bend_<p>_covers:yes}``: yes / **no**, from the interval and the truth); ``@ROWS@`` is the tracking
#: table. ``python tools/numbers_bend.py`` writes it into the document from docs/_numbers_bend.json;
#: each of its lines with a placeholder is a quote (the format stripped).
SEC7 = r"""## 7. Results (`hemkit reproduce ch4`, full mode: 16×16 grid, 100 Hz, 30 s runs, seed 1)

Computed for this revision by the groups `bend_campaign` and `bend_coverage` of
`tools/numbers_bend.py`, which run the bender items of `hemkit reproduce ch4` (`fig_4_6_densities`,
`figs_4_7_4_8_tracking`, `bender_bound_coverage`) in full mode with their settings: the plant's
phase step sees the temperature after its latent heat (§1), the posterior comes from
`fit_heat_balance` with the offset δ, two passes and the propagated re-centring (§4). The previous
revision's tables (twinned martensite, explicit latent-heat step, one-pass fit without δ), which no
code in the repository produces any more, are in this page's git history.

Posterior (DRAM, `n_samples=10000`, `burn=0.2`;
{bend_n_records:d} records of {bend_record_s:.0f} s at {bend_in_record_current:g} A; residual noise {bend_noise_std:.3f} K vs {bend_sensor_noise:g} K sensor noise,
lag-1 autocorrelation {bend_rho:.2f} within the records (as measured; the AR(1) factor ignores a negative ρ) →
likelihood widened ×{bend_widen:.2f} all the same: the largest ratio of the propagated two-pass covariance's
variances of (h, H, γ) to the white-noise ones (§4, item 4), by which DRAM divides SS and n; δ = {bend_delta:.2f} K
[{bend_delta_lo:.2f}, {bend_delta_hi:.2f}] for the true {bend_delta_true:g} K; each interval holds
{bend_level_min:.0f} % of its chain, and {bend_n_covered:d} of the three cover the true value):

| | datasheet | true (simulated) | posterior mean | interval | Δ | covers |
|---|---|---|---|---|---|---|
| h [1/s] | {bend_h_nom:.5f} | {bend_h_true:.5f} | {bend_h_mean:.5f} | [{bend_h_lo:.5f}, {bend_h_hi:.5f}] | {bend_h_delta:.4f} | {bend_h_covers:yes} |
| H [K] | {bend_H_nom:.3f} | {bend_H_true:.3f} | {bend_H_mean:.3f} | [{bend_H_lo:.3f}, {bend_H_hi:.3f}] | {bend_H_delta:.3f} | {bend_H_covers:yes} |
| γ [K/(A² s)] | {bend_g_nom:.2f} | {bend_g_true:.2f} | {bend_g_mean:.2f} | [{bend_g_lo:.2f}, {bend_g_hi:.2f}] | {bend_g_delta:.2f} | {bend_g_covers:yes} |

PI: SIMC from the step fit (K = {bend_step_gain:.0f} °/A, τ = {bend_step_tau:.2f} s, D ≈ {bend_step_delay:.0f} s) gave
k_p = {bend_kp0:.5f} A/°; the bench refinement kept improving up to ×{bend_pi_factor:.0f} (trial RMS {bend_trial_first:.2f} → {bend_trial_last:.2f}°):
k_p = {bend_kp:.3f} A/°, k_i = {bend_ki:.4f} A/(° s).
SMC: λ = {bend_in_lam:g} 1/s, η = {bend_in_eta:g} K/s, L = {bend_L_smc25:.2f} ({bend_rate_smc:g} Hz) and {bend_L_smc100:.3g} ({bend_rate:g} Hz) K/(s °),
the sliding options of §5 (rate-limited T_d,
conditional integration, φ = {bend_in_phi:g} K, k_θ = {bend_in_k_theta:g} 1/s) and
the observer fallback g₀ = {bend_in_observability_slope:g} °/K of §3.

| reference | controller | RMS err [°] | max err [°] | overshoot {bend_in_high:g}→{bend_in_low:g} [°] | overshoot {bend_in_low:g}→{bend_in_high:g} [°] | bound exceeded [% samples] | current chatter [A] | sign changes of s |
|---|---|---|---|---|---|---|---|---|
@ROWS@

(metrics on the true angle for t ≥ {bend_in_t_start:g} s; the square wave's max error is its {bend_in_jump:g}° jump.)

The SMC rows are sensitive to the posterior they get: when `calibrate/thermal.py` began to
measure ρ within each record (the first pass's ρ is positive, and the pair across the two
records no longer counts), the posterior above changed only beyond its printed digits, yet
every SMC row moved at the printed precision (sign changes of s, RMS and max errors, chatter)
through the bound (4.27); the PI rows, which do not use the intervals, did not change. Read the
SMC digits as one realisation, not as stable to that precision.

The seed's conclusions, computed:

- *"The SMC has less overshoot at non-smooth points"*: **yes** for the seed's setting
  (SMC at {bend_rate_smc:g} Hz): after the {bend_in_high:g}→{bend_in_low:g} edges it goes {bend_square_smc25_down:.2f}° below {bend_in_low:g}°, the PI {bend_square_pi_down:.2f}°.
  At the PI's rate the SMC undershoots more ({bend_square_smc100_down:.2f}°). Passive cooling
  keeps all these small, so the difference is within what model details change.
- *"The SMC deteriorates less from {bend_in_f_sine1:g} to {bend_in_f_sine2:g} Hz"*: **yes** for the {bend_rate_smc:g} Hz SMC, relatively and
  absolutely (×{bend_ratio_smc25:.2f}, {bend_inc_smc25:+.2f}° vs the PI's ×{bend_ratio_pi:.2f}, {bend_inc_pi:+.2f}°; at {bend_rate:g} Hz the SMC grows ×{bend_ratio_smc100:.2f}, {bend_inc_smc100:+.2f}°).
  It does not rest on a poor {bend_in_f_sine1:g} Hz result ({bend_sine1_smc25_rms:.2f}°): the {bend_rate_smc:g} Hz SMC's s changes
  sign {bend_sine1_smc25_sign:d} and {bend_sine2_smc25_sign:d} times on the sines (in the previous revision once, with a larger error). The same change shows in
  `examples/bender_smc_sliding.py` (§5), whose posterior is the one-pass Laplace fit, so it came
  with the plant's latent-heat step (§1), not with the estimator; I did not isolate the mechanism.
- At the PI's rate ({bend_rate:g} Hz) the sliding SMC has the lower RMS error on all three references
  ({bend_sine1_smc100_rms:.2f} vs {bend_sine1_pi_rms:.2f}°, {bend_sine2_smc100_rms:.2f} vs {bend_sine2_pi_rms:.2f}°, {bend_square_smc100_rms:.2f} vs {bend_square_pi_rms:.2f}°), at {bend_chatter_ratio_smc100_min:.1f}–{bend_chatter_ratio_smc100_max:.1f}× the current chatter; at a quarter of
  the rate it is better only on the {bend_in_f_sine2:g} Hz sine ({bend_sine2_smc25_rms:.2f} vs {bend_sine2_pi_rms:.2f}°). This table is not a fair
  comparison (the PI was refined on the {bend_in_f_sine1:g} Hz sine it is tested on, the SMC not tuned, no
  sensor lag, a 16×16 plant): see §7.1.
- The true uncertain line of (4.27) stayed inside the bound in every SMC sample of these
  runs (exceeded in at most {bend_bound_max:.1f} % of them; `ch4_bender_bound.png`, the {bend_in_f_sine1:g} Hz sine at {bend_rate_smc:g} Hz: the bound is on average
  {bend_bound_mean_ratio:.1f}× the true term).
- Repeated experiments (`ch4_bender_coverage`, seeds {bend_cov_seed_first:d}–{bend_cov_seed_last:d}, one record each with
  `heat_time = cool_time = 12.0` s, DRAM with `n_samples=5000`): the intervals covered the true (h, H, γ) in
  {bend_cov_model_h:.0f} %, {bend_cov_model_H:.0f} %, {bend_cov_model_g:.0f} % of the {bend_cov_n:d} experiments with F from the nominal HEM and
  {bend_cov_oracle_h:.0f} %, {bend_cov_oracle_H:.0f} %, {bend_cov_oracle_g:.0f} % with the plant's own F — the propagated fit misses exactly where the
  oracle misses (h at seeds {bend_cov_miss_h_0:d} and {bend_cov_miss_h_1:d}, γ at {bend_cov_miss_g_0:d} and {bend_cov_miss_g_1:d}, H at {bend_cov_miss_H_0:d} and {bend_cov_miss_H_1:d}). In one {bend_in_f_sine1:g} Hz sine
  SMC run per experiment the bound was never exceeded in {bend_cov_never:d} of the {bend_cov_n:d} runs, median {bend_cov_median:.1f} %, max
  {bend_cov_max:.1f} % of the samples; the runs that exceed it are seeds {bend_cov_exc_seed_0:d} ({bend_cov_exc_0:.1f} %) and
  {bend_cov_exc_seed_1:d} ({bend_cov_exc_1:.1f} %), whose h and γ intervals miss the truth.
  The coverage over many more experiments (`examples/bender_coverage_study.py`) is in §4.
"""

_FIELD = re.compile(r"\{([A-Za-z0-9_]+)(?::([^}]*))?\}")


def _rows() -> str:
    """The tracking table's rows (template)."""
    out = []
    for r, ref in zip(REFS, ("sine", "sine", "square"), strict=True):
        for c in CTLS:
            lab = {"pi": "PI ({bend_rate:g} Hz)", "smc25": "SMC ({bend_rate_smc:g} Hz)"}.get(c, "SMC ({bend_rate:g} Hz)")
            t = f"bend_{r}_{c}_"
            sq, smc = r == "square", c != "pi"
            out.append(
                f"| {{bend_in_f_{r}:g}} Hz {ref} | {lab} | {{{t}rms:.3f}} | {{{t}max:.2f}} | "
                + (f"{{{t}down:.2f}} | {{{t}up:.2f}}" if sq else "- | -")
                + (f" | {{{t}bound:.1f}}" if smc else " | -")
                + f" | {{{t}chatter:.4f}} | "
                + (f"{{{t}sign:d}} |" if smc else "- |")
            )
    return "\n".join(out)


#: the coverage bullet's text while ``bend_coverage`` has not run (its numbers then stay pending)
COVERAGE_PENDING = """- Repeated experiments (`ch4_bender_coverage`, 10 seeds, one 24 s record each, DRAM with 5000
  samples): the intervals covered the true (h, H, γ) in 80 %, 80 %, 80 % of the experiments with F
  from the nominal HEM and 80 %, 80 %, 80 % with the plant's own F — the propagated fit misses
  exactly where the oracle misses (h and γ at seeds 104 and 108, H at 105 and 109). In one 0.1 Hz
  sine SMC run per experiment the bound was never exceeded in 8 of 10 runs, median 0.0 %, max
  33.2 % of the samples; the two runs that exceed it (31.9 %, 33.2 %) are seeds 104 and 108, whose
  h and γ intervals miss the truth. The 50-experiment coverage is in §4.
"""


def _template(coverage: bool = True) -> str:
    """Sec. 7's template with the table rows in (``coverage``: the coverage bullet's numbers)."""
    t = SEC7.replace("@ROWS@", _rows())
    if not coverage:
        t = t[: t.index("- Repeated experiments")] + COVERAGE_PENDING
    return t


def _have_coverage(values) -> bool:
    """Whether ``values`` holds the coverage group's numbers."""
    return any(k.startswith("bend_cov_") for k in values)


def _covers(values: dict[str, float], key: str) -> str:
    """"yes" / "**no**" for ``bend_<p>_covers``: the true value inside the interval (data file)."""
    p = key[len("bend_") : -len("_covers")]
    return "yes" if values[f"bend_{p}_lo"] <= values[f"bend_{p}_true"] <= values[f"bend_{p}_hi"] else "**no**"


def render(values: dict[str, float]) -> str:
    """Sec. 7's text with the values filled in (negative numbers with U+2212)."""

    def fill(m):
        fmt = m.group(2) or "g"
        if fmt == "yes":
            return _covers(values, m.group(1))
        v = values[m.group(1)]
        s = format(int(round(v)) if fmt.endswith("d") else v, fmt)
        return s.replace("-", "\u2212")

    return _FIELD.sub(fill, _template(_have_coverage(values)))


def _quote_lines(values: dict[str, float] | None) -> list[str]:
    """The template's lines with a placeholder, formats stripped (``:yes`` fields filled).

    A table is one quote (its rows alike in shape would each match several rows).
    """
    lines, blocks = _template(_have_coverage(values or {"bend_cov_": 0})).split("\n"), []
    for line in lines:
        if blocks and line.startswith("|") and blocks[-1][-1].startswith("|"):
            blocks[-1].append(line)
        else:
            blocks.append([line])
    out = []
    for block in blocks:
        text = "\n".join(block)
        if not _FIELD.search(text):
            continue
        out.append(
            _FIELD.sub(
                lambda m: ((_covers(values, m.group(1)) if values else "yes") if m.group(2) == "yes"
                           else "{" + m.group(1) + "}"),
                text,
            )
        )
    return out


def _data() -> dict[str, float]:
    """The values of docs/_numbers_bend.json (empty before the groups first ran)."""
    path = ROOT / "docs" / "_numbers_bend.json"
    if not path.exists():
        return {}
    return {k: v["value"] for k, v in json.loads(path.read_text(encoding="utf-8"))["numbers"].items()}


for _line in _quote_lines(_data() or None):
    quote(DOC, _line)


def main() -> int:
    """Write sec. 7 (up to its fast-mode paragraph) into docs/sma-bender.md from the data file."""
    path = ROOT / DOC
    text = path.read_text(encoding="utf-8")
    start = text.index("## 7. Results")
    end = text.index("\nIn the fast mode", start) + 1
    path.write_text(text[:start] + render(_data()).rstrip("\n") + "\n\n" + text[end:], encoding="utf-8")
    return 0



# ----------------------------------------------------------------------- sec. 7.1's references
# the numbers of sec. 7.1 that tools/numbers_sma.py's quotes (group bender_fair) leave as text:
# the references' frequencies and levels, and the signed rises of the RMS error
quote(
    DOC,
    "| reference | controller | RMS err [°] | max err [°] | overshoot {bend_in_high}→{bend_in_low} [°] "
    "| current chatter [A] |\n|---|---|---|---|---|---|\n"
    + "\n".join(
        f"| {{bend_fair_f_{r}}} Hz {ref} | {c.upper()} ×{{bender_fair_best_{c}}} | {{bender_fair_{r}_{c}_rms}} | "
        f"{{bender_fair_{r}_{c}_max}} | " + (f"{{bender_fair_{r}_{c}_over}}" if r == "square" else "-")
        + f" | {{bender_fair_{r}_{c}_chatter}} |"
        for r, ref in zip(REFS, ("sine", "sine", "square"), strict=True)
        for c in ("pi", "smc")
    ),
)
quote(DOC, "° below {bend_in_low}°\n  after the {bend_in_high}→{bend_in_low} edges)")
quote(
    DOC,
    '*"SMC deteriorates less from {bend_fair_f_sine1} to {bend_fair_f_sine2} Hz"*: **no** '
    "(SMC ×{bender_fair_ratio_smc}, {bender_fair_rise_smc}°; PI ×{bender_fair_ratio_pi},\n"
    "  {bender_fair_rise_pi}°;",
)
quote(DOC, "The SMC is much better at {bend_fair_f_sine1} Hz (")
quote(DOC, "about equal at {bend_fair_f_sine2} Hz (")
quote(DOC, "and the {bend_fair_f_sine1} → {bend_fair_f_sine2} Hz verdict flipped with it")


# ----------------------------------------------------------------------- sec. 4's coverage study
#: the variants of examples/bender_coverage_study.py (main(..., naive=True)), the doc's parameter tags
STUDY_VARIANTS = ("two", "naive", "one", "oracle")


def _example(name: str):
    """Import ``examples/<name>.py`` (once)."""
    return repo_module(f"examples/{name}.py")


#: the study's experiments and first seed (``main(50, naive=True)``'s seeds 100-149), split into two
#: halves that run in two processes (each seed's run depends only on its seed)
STUDY_N, STUDY_FIRST = 50, 100
#: how many seeds the data keep of those the propagated fit misses, and of the oracle's extra misses
STUDY_SLOTS = (20, 10)

_HALF = """
import json, sys, warnings
import numpy as np
sys.path.insert(0, {examples!r})
import bender_coverage_study as st
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    ps = st.main({n}, first_seed={first}, naive=True)["per_seed"]
json.dump({{"seeds": ps["seeds"], "delta": ps["delta"],
           "cover": {{k: np.asarray(v).tolist() for k, v in ps["cover"].items()}},
           "z": {{k: np.asarray(v).tolist() for k, v in ps["z"].items()}}}}, open({out!r}, "w"))
"""


def _study(n: int = STUDY_N, first: int = STUDY_FIRST) -> dict:
    """The study's per-experiment results (``main(n, first_seed=first, naive=True)["per_seed"]``).

    The seeds run in two halves by two processes (examples/bender_coverage_study.py in each),
    joined in seed order.
    """
    import os
    import subprocess

    half = (n + 1) // 2
    parts = [(first, half), (first + half, n - half)]
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    with tempfile.TemporaryDirectory() as tmp:
        outs, procs = [], []
        for j, (f, m) in enumerate(parts):
            out = str(Path(tmp) / f"half{j}.json")
            code = _HALF.format(examples=str(ROOT / "examples"), n=m, first=f, out=out)
            outs.append(out)
            procs.append(subprocess.Popen([sys.executable, "-c", code], env=env))
        for p in procs:
            if p.wait() != 0:
                raise RuntimeError(f"a half of the coverage study failed (exit {p.returncode})")
        res = [json.loads(Path(o).read_text(encoding="utf-8")) for o in outs]
    return {
        "seeds": [s for r in res for s in r["seeds"]],
        "delta": [d for r in res for d in r["delta"]],
        "cover": {k: np.array([c for r in res for c in r["cover"][k]], dtype=bool) for k in res[0]["cover"]},
        "z": {k: np.array([z for r in res for z in r["z"][k]]) for k in res[0]["z"]},
    }


def _study_stats(ps: dict) -> dict[str, float]:
    """Sec. 4's numbers from the study's per-experiment results ``ps`` (``main(...)["per_seed"]``).

    Counts and Wilson 95 % intervals (the example's own ``wilson``) per variant and parameter,
    the propagated fit's z-score means and SDs, the seeds it and the oracle miss, the fitted
    offset's statistics and the counts over the slow test's first 30 seeds.
    """
    wilson = _example("bender_coverage_study").wilson
    seeds = np.asarray(ps["seeds"])
    n = seeds.size
    o: dict[str, float] = {"bend_st_n": n, "bend_st_seed_first": int(seeds[0]), "bend_st_seed_last": int(seeds[-1])}
    cover = {k: np.asarray(ps["cover"][k], dtype=bool) for k in STUDY_VARIANTS}
    # the slow coverage test repeats the study's first seeds: range(first, stop) in tests/test_bender.py
    first, stop = _call("tests/test_bender.py",
                        "test_heat_balance_intervals_cover_in_repeated_experiments_with_the_models_own_F", "range")[0]  # fmt: skip
    if first != seeds[0]:
        raise RuntimeError(f"the slow test starts at seed {first}, the study at {seeds[0]}")
    n30 = stop - first
    for k in STUDY_VARIANTS:
        for i, p in enumerate(PARS):
            kk = int(cover[k][:, i].sum())
            lo, hi = wilson(kk, n)
            o[f"bend_st_{k}_{p}_k"], o[f"bend_st_{k}_{p}_pct"] = kk, 100.0 * kk / n
            o[f"bend_st_{k}_{p}_lo"], o[f"bend_st_{k}_{p}_hi"] = 100.0 * lo, 100.0 * hi
            o[f"bend_st_{k}_{p}_zsd"] = float(np.std(np.asarray(ps["z"][k])[:, i]))
            o[f"bend_st_{k}_{p}_k30"] = int(cover[k][:n30, i].sum())
    z = np.asarray(ps["z"]["two"])
    for i, p in enumerate(PARS):
        o[f"bend_st_two_{p}_zmean"] = float(z[:, i].mean())
    o["bend_st_k30_n"] = n30
    o["bend_st_k30_last"] = int(seeds[n30 - 1])
    # the seeds where the propagated fit misses some parameter; whether each such miss is also the oracle's
    miss_two = ~cover["two"]
    o["bend_st_two_miss_only_with_oracle"] = int(not (miss_two & cover["oracle"]).any())
    missed = seeds[miss_two.any(axis=1)]
    if missed.size > STUDY_SLOTS[0]:
        raise RuntimeError(f"{missed.size} seeds missed, more than the {STUDY_SLOTS[0]} numbers declared")
    for j in range(STUDY_SLOTS[0]):  # 0 in the slots beyond the missed seeds (no seed is 0)
        o[f"bend_st_two_miss_{j}"] = int(missed[j]) if j < missed.size else 0
    o["bend_st_two_miss_n"] = int(miss_two.any(axis=1).sum())
    # the oracle's misses where the propagated fit covers, per parameter
    for i, p in enumerate(PARS):
        extra = seeds[~cover["oracle"][:, i] & cover["two"][:, i]]
        o[f"bend_st_oracle_only_{p}_n"] = int(extra.size)
        if extra.size > STUDY_SLOTS[1]:
            raise RuntimeError(f"{extra.size} oracle-only misses of {p}, more than {STUDY_SLOTS[1]} declared")
        for j in range(STUDY_SLOTS[1]):
            o[f"bend_st_oracle_only_{p}_{j}"] = int(extra[j]) if j < extra.size else 0
    d = np.asarray(ps["delta"])
    o.update(bend_st_delta_mean=float(d.mean()), bend_st_delta_sd=float(d.std()),
             bend_st_delta_min=float(d.min()), bend_st_delta_max=float(d.max()))  # fmt: skip
    return o


@group(
    "bend_study",
    slow=True,
    how="examples/bender_coverage_study.py main(50, naive=True): seeds 100-149 (run as two halves of 25 "
    "in two processes), 16 x 16, 100 Hz, one 12 s + 12 s record at 0.35 A, Laplace; counts, Wilson "
    "intervals, z-scores, missed seeds, delta",
)
def bend_study() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    return _study_stats(_study())


_DESC = {
    "k": "experiments covered", "pct": "coverage [%]", "lo": "Wilson 95 % lower end [%]",
    "hi": "Wilson 95 % upper end [%]", "zsd": "z-score standard deviation", "k30": "covered among the slow test's seeds (the first 30)",
}  # fmt: skip
for _k in ("n", "seed_first", "seed_last", "k30_n", "k30_last", "two_miss_only_with_oracle", "two_miss_n",
           "delta_mean", "delta_sd", "delta_min", "delta_max"):  # fmt: skip
    number(f"bend_st_{_k}", "bend_study", f"coverage study: {_k} (count, seed, 1/0 or K)")
for _v in STUDY_VARIANTS:
    for _p in PARS:
        for _s, _what in _DESC.items():
            number(f"bend_st_{_v}_{_p}_{_s}", "bend_study", f"coverage study, {_v}, {_p}: {_what}")
for _p in PARS:
    number(f"bend_st_two_{_p}_zmean", "bend_study", f"coverage study, propagated fit, {_p}: z-score mean")
    number(f"bend_st_oracle_only_{_p}_n", "bend_study", f"coverage study: seeds where only the oracle misses {_p}")
    for _j in range(STUDY_SLOTS[1]):
        number(f"bend_st_oracle_only_{_p}_{_j}", "bend_study", f"coverage study: the {_j}th seed (from 0) where only the oracle misses {_p}, 0 if fewer")
for _j in range(STUDY_SLOTS[0]):
    number(f"bend_st_two_miss_{_j}", "bend_study", f"coverage study: the {_j}th seed (from 0) where the propagated fit misses a parameter, 0 if fewer")


def _st(v: str, p: str) -> str:
    return f"{{bend_st_{v}_{p}_k}}/{{bend_st_n}} = {{bend_st_{v}_{p}_pct}} % [{{bend_st_{v}_{p}_lo}}, {{bend_st_{v}_{p}_hi}}]"


# sec. 4's statistics of the study (the percentages of the other rows: tools/numbers_sma.py, bend_wilson)
for _t in (
    "| `fit_heat_balance` (offset δ, two passes), `propagate=False`: the second pass's F taken as exact | "
    + " | ".join(_st("naive", p) for p in PARS)
    + " | {bend_st_naive_h_zsd} / {bend_st_naive_H_zsd} / {bend_st_naive_g_zsd} |",
    "have mean {bend_st_two_h_zmean}/{bend_st_two_H_zmean}/{bend_st_two_g_zmean} and standard deviation",
    "(before the propagation {bend_st_naive_h_zsd}/{bend_st_naive_H_zsd}/{bend_st_naive_g_zsd})",
    # the counts are printed too, so that a rerun with other missed seeds fails the check
    "({bend_st_two_miss_n} seeds: " + ", ".join(f"{{bend_st_two_miss_{j}}}" for j in range(7))
    + "; the\noracle also misses γ at "
    "{bend_st_oracle_only_g_0} and {bend_st_oracle_only_g_1})",
    "δ = {bend_st_delta_mean} ± {bend_st_delta_sd} K (range\n{bend_st_delta_min} to {bend_st_delta_max} K)",
    "those seeds give {bend_st_two_h_k30}/{bend_st_two_H_k30}/{bend_st_two_g_k30} with the propagation "
    "({bend_st_naive_h_k30}/{bend_st_naive_H_k30}/{bend_st_naive_g_k30} with `propagate=False`;",
):
    quote(DOC, _t)


# ----------------------------------------------------------------------- runs the tests describe
def _quiet(func):
    """``func`` with warnings silenced (a run's warnings are its report's business)."""

    @functools.wraps(func)
    def wrapped():
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return func()

    return wrapped


@group(
    "bend_t0_offset",
    slow=True,
    how="the run of tests/test_bender.py::test_fitted_temperature_offset_absorbs_the_wires_T0_error: "
    "8 x 8, seed 4, 50 Hz, noise-free 6 s + 6 s record, a 1 K T0 error, Laplace, with and without delta",
)
@_quiet
def bend_t0_offset() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.bender import estimate_heat_balance, make_experiment, prepare_thermal_data
    from hemkit.params import GridParams

    err = 1.0
    ex = make_experiment(grid=GridParams(8, 8), seed=4, sample_rate=50.0, temperature_noise_std=0.0,
                         reference_temperature_error=err)  # fmt: skip
    rec = ex.thermal_record(heat_time=6.0, cool_time=6.0)
    q0, truth = ex.nominal.thermal.as_array(), ex.true_thermal.as_array()
    fitted = estimate_heat_balance(prepare_thermal_data(rec, ex.nominal, smooth=1), q0, sampler="laplace")
    plain = estimate_heat_balance(
        prepare_thermal_data(rec, ex.nominal, smooth=1, sensitivity=False), q0, sampler="laplace"
    )
    return {
        "bend_t0_error": err,
        "bend_t0_delta": float(fitted.temperature_offset[0]),
        "bend_t0_rel_max": 100 * float(np.max(np.abs(fitted.mean / truth - 1))),
        "bend_t0_plain_H": 100 * float(abs(plain.mean[1] / truth[1] - 1)),
    }


number("bend_t0_error", "bend_t0_offset", "the generated T0 error of the run [K] (input)")
number("bend_t0_delta", "bend_t0_offset", "fitted offset delta [K]")
number("bend_t0_rel_max", "bend_t0_offset", "largest relative error of (h, H, gamma) with delta [%]")
number("bend_t0_plain_H", "bend_t0_offset", "relative error of H without delta [%]")


@group(
    "bend_between_nodes",
    slow=True,
    how="the run of tests/test_bender.py::test_two_pass_fit_recovers_an_offset_between_the_replay_nodes: "
    "seed 4, 16 x 16, 100 Hz, noise-free 12 s + 12 s record, a 0.6 K T0 error, smooth=1, Laplace",
)
@_quiet
def bend_between_nodes() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.bender import estimate_heat_balance, fit_heat_balance, make_experiment, prepare_thermal_data

    err = 0.6
    ex = make_experiment(seed=4, temperature_noise_std=0.0, reference_temperature_error=err)
    rec = ex.thermal_record(heat_time=12.0, cool_time=12.0)
    q0, truth = ex.nominal.thermal.as_array(), ex.true_thermal.as_array()
    post = fit_heat_balance(rec, ex.nominal, q0, smooth=1, sampler="laplace")
    one = estimate_heat_balance(prepare_thermal_data(rec, ex.nominal, smooth=1), q0, sampler="laplace")
    return {
        "bend_nodes_error": err,
        "bend_nodes_one_H": 100 * float(abs(one.mean[1] / truth[1] - 1)),
        "bend_nodes_two_H": 100 * float(abs(post.mean[1] / truth[1] - 1)),
        "bend_nodes_one_delta": float(one.temperature_offset[0]),
        "bend_nodes_two_delta": float(post.temperature_offset[0]),
    }


number("bend_nodes_error", "bend_between_nodes", "the generated T0 error of the run [K] (input)")
number("bend_nodes_one_H", "bend_between_nodes", "first pass: relative error of H [%]")
number("bend_nodes_two_H", "bend_between_nodes", "two passes: relative error of H [%]")
number("bend_nodes_one_delta", "bend_between_nodes", "first pass: fitted delta [K]")
number("bend_nodes_two_delta", "bend_between_nodes", "two passes: fitted delta [K]")


@group(
    "bend_influence",
    slow=True,
    how="the run of tests/test_bender.py::test_two_pass_influence_predicts_how_the_whole_fit_moves_with_the_record: "
    "seed 3, 16 x 16, 25 Hz, 6 s + 6 s record, +0.3 K on samples 5-14, both passes rerun vs B_2 + D B_1",
)
@_quiet
def bend_influence() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import dataclasses

    from hemkit.bender import estimate_heat_balance, fit_heat_balance, make_experiment, prepare_thermal_data
    from hemkit.calibrate import thermal as th
    from hemkit.params import GridParams

    rate, heat, cool = 25.0, 6.0, 6.0
    ex = make_experiment(grid=GridParams(16, 16), seed=3, sample_rate=rate)
    rec = ex.thermal_record(current=0.35, heat_time=heat, cool_time=cool)
    q0 = ex.nominal.thermal.as_array()
    prep = [prepare_thermal_data(rec, ex.nominal)]
    one = estimate_heat_balance(prep, q0, sampler="laplace")
    theta1 = np.r_[one.mean, one.temperature_offset[0]]
    fit = th._least_squares_fit(th._recentred([rec], prep, ex.nominal, theta1), q0, 4)
    new = th._two_pass_influence([rec], prep, ex.nominal, q0, theta1, fit)
    old = th._influence(fit[2])
    lo, hi, bump = 5, 15, 0.3
    eps = np.zeros(rec.temperature.size)
    eps[lo:hi] = bump
    moved = dataclasses.replace(rec, temperature=rec.temperature + eps)
    dm_moved = prepare_thermal_data(moved, ex.nominal).martensite_change
    post = fit_heat_balance(moved, ex.nominal, q0, sampler="laplace", propagate=False)
    shift = np.r_[post.mean, post.temperature_offset[0]] - (fit[0] + np.r_[0, 0, 0, theta1[3]])
    sd = np.sqrt(np.diag(np.linalg.inv(fit[2].T @ fit[2]) * (fit[1] @ fit[1]) / (fit[1].size - 4)))
    return {
        "bend_infl_rate": rate, "bend_infl_heat": heat, "bend_infl_cool": cool,
        "bend_infl_bump": bump,
        "bend_infl_samples": hi - lo,
        "bend_infl_f_change": float(np.abs(dm_moved - prep[0].martensite_change).max()),
        "bend_infl_move": float(np.abs(shift / sd).max()),
        "bend_infl_err_new": float(np.abs((shift - new @ eps) / sd).max()),
        "bend_infl_err_old": float(np.abs((shift - old @ eps) / sd).max()),
    }


number("bend_infl_rate", "bend_influence", "the run's sample rate [Hz] (input)")
number("bend_infl_heat", "bend_influence", "its heating time [s] (input)")
number("bend_infl_cool", "bend_influence", "its cooling time [s] (input)")
number("bend_infl_bump", "bend_influence", "the record perturbation [K] (input)")
number("bend_infl_samples", "bend_influence", "samples perturbed (input)")
number("bend_infl_f_change", "bend_influence", "largest change of the first pass's F (dm) by the perturbation")
number("bend_infl_move", "bend_influence", "largest move of theta_2 by the rerun [standard deviations]")
number("bend_infl_err_new", "bend_influence", "error of the prediction B_2 + D B_1 [standard deviations]")
number("bend_infl_err_old", "bend_influence", "error of the prediction B_2 alone [standard deviations]")


@group(
    "bend_second_heating",
    slow=True,
    how="the run of tests/test_bender.py::test_second_heating_only_raises_the_angle on 8 x 8 and the preset's "
    "16 x 16: 0.3 A for 22.5 s, off 22.5 s, twice, dt 0.05 s; the angle's dip and rise on the second heating",
)
@_quiet
def bend_second_heating() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.bender import SmaBender
    from hemkit.params import GridParams

    current, half, dt = 0.3, 22.5, 0.05
    t = dt * np.arange(int(round(4 * half / dt)) + 1)
    o = {"bend_2h_current": current, "bend_2h_half": half, "bend_2h_dt": dt}
    for n in (8, 16):
        b = SmaBender.from_preset(grid=GridParams(n, n), dt=dt)
        r = b.simulate(np.where((t % (2 * half)) < half, current, 0.0)[1:])
        second = r.angle[(t >= 2 * half) & (t < 3 * half)]
        o[f"bend_2h_dip_{n}"] = float(second[0] - second.min())
        o[f"bend_2h_rise_{n}"] = float(second.max() - second[0])
    # the dips are round-off (1e-13 deg): rounded at 1e-9 deg so that the recompute test does not compare round-off
    o["bend_2h_dip_max"] = round(max(o["bend_2h_dip_8"], o["bend_2h_dip_16"]), 9)
    return o


for _k, _what in (("current", "current [A] (input)"), ("half", "heating and cooling time [s] (input)"),
                  ("dt", "time step [s] (input)"), ("dip_8", "dip on 8 x 8 [deg]"), ("dip_16", "dip on 16 x 16 [deg]"),
                  ("rise_8", "rise on 8 x 8 [deg]"), ("rise_16", "rise on 16 x 16 [deg]"),
                  ("dip_max", "larger dip [deg], rounded at 1e-9 deg (round-off)")):  # fmt: skip
    number(f"bend_2h_{_k}", "bend_second_heating", f"second heating: {_what}")


# ----------------------------------------------------------------------- the code's own constants
def _func(path: str, name: str):
    """The (first) function or method ``name`` defined in ``path`` (parsed, not imported)."""
    import ast

    for node in ast.walk(_tree(path)):
        if isinstance(node, ast.FunctionDef) and node.name == name:
            return node
    raise KeyError(f"{name} not defined in {path}")


def _arg_defaults(path: str, name: str) -> dict:
    """The literal defaults of all arguments of function ``name`` in ``path``."""
    import ast

    a = _func(path, name).args
    pos = a.posonlyargs + a.args
    out = {p.arg: ast.literal_eval(d) for p, d in zip(pos[len(pos) - len(a.defaults) :], a.defaults, strict=True)}
    out.update({k.arg: ast.literal_eval(v) for k, v in zip(a.kwonlyargs, a.kw_defaults, strict=True) if v})
    return out


def _local(path: str, func: str, name: str):
    """The literal assigned to the local ``name`` in function ``func`` of ``path``."""
    import ast

    for node in ast.walk(_func(path, func)):
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == name for t in node.targets):
            return ast.literal_eval(node.value)
    raise KeyError(f"{name} not assigned in {path}:{func}")


def _call(path: str, func: str, attr: str):
    """The first call ``<x>.attr(...)`` or ``attr(...)`` in ``func`` of ``path``: (positional, keyword) literals."""
    import ast

    def lit(v):
        try:
            return ast.literal_eval(v)
        except ValueError:
            return None

    for node in ast.walk(_func(path, func)):
        if isinstance(node, ast.Call) and attr in (getattr(node.func, "attr", None), getattr(node.func, "id", None)):
            return [lit(a) for a in node.args], {k.arg: lit(k.value) for k in node.keywords}
    raise KeyError(f"no call {attr} in {path}:{func}")


def _last_from(path: str) -> float:
    """The ``c`` of ``last = (r.timepts >= c) ...`` in ``path``'s main (the averaging window's start)."""
    import ast

    for node in ast.walk(_func(path, "main")):
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "last" for t in node.targets):
            for sub in ast.walk(node.value):
                if isinstance(sub, ast.Compare) and getattr(sub.left, "attr", None) == "timepts":
                    return sub.comparators[0].value
    raise KeyError(f"no averaging window 'last' in {path}")


def _offset(path: str, func: str, name: str) -> float:
    """The literal ``c`` of ``<x>[-1] - c`` in ``func`` of ``path`` where ``<x>`` is attribute ``name``."""
    import ast

    for node in ast.walk(_func(path, func)):
        if (isinstance(node, ast.BinOp) and isinstance(node.op, ast.Sub) and isinstance(node.right, ast.Constant)
                and isinstance(node.left, ast.Subscript) and getattr(node.left.value, "attr", None) == name):  # fmt: skip
            return node.right.value
    raise KeyError(f"no {name}[-1] - c in {path}:{func}")


@group(
    "bend_code",
    slow=False,
    how="constants of the code and of the examples sec. 3-5 describe, read with Python's ast (no import): "
    "calibrate/thermal.py, plants/bender.py, examples/bender_{observer_band,smc_sliding,coverage_study}.py, "
    "and the bender preset's sample rate and noise (tomllib)",
)
def bend_code() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import tomllib

    th, pl = "src/hemkit/calibrate/thermal.py", "src/hemkit/plants/bender.py"
    with open(ROOT / "src/hemkit/presets/bender/niti_bender_illustrative.toml", "rb") as f:
        exp = tomllib.load(f)["experiment"]
    rate = float(exp["sample_rate"])
    o: dict[str, float] = {"bend_code_sens_step": float(_literal(th, "SENSITIVITY_STEP"))}
    o["bend_code_smooth"] = _arg_defaults(th, "prepare_thermal_data")["smooth"]
    o["bend_code_smoothed_noise"] = float(exp["temperature_noise_std"]) / math.sqrt(o["bend_code_smooth"])
    o["bend_code_q_lo"], o["bend_code_q_hi"] = (float(v) for v in _percentiles(th))
    o["bend_code_level"] = o["bend_code_q_hi"] - o["bend_code_q_lo"]
    # the coverage study's Wilson intervals: the level of its normal quantile z (wilson's default)
    o["bend_cs_wilson_level"] = 100 * math.erf(_arg_defaults("examples/bender_coverage_study.py", "wilson")["z"] / math.sqrt(2))
    o["bend_cs_n"] = _arg_defaults("examples/bender_coverage_study.py", "main")["n"]
    o["bend_cs_first_seed"] = _arg_defaults("examples/bender_coverage_study.py", "main")["first_seed"]
    o["bend_cs_last_seed"] = o["bend_cs_first_seed"] + o["bend_cs_n"] - 1
    # the slow coverage test's seeds: range(first, stop) in tests/test_bender.py
    seeds = _call("tests/test_bender.py",
                  "test_heat_balance_intervals_cover_in_repeated_experiments_with_the_models_own_F", "range")[0]  # fmt: skip
    o["bend_cs_test_first"], o["bend_cs_test_last"] = seeds[0], seeds[1] - 1
    # tests/test_observer.py's fallback test: its two tolerances `abs(...) < c` (plain, weighted), in line order
    tol = _tolerances("tests/test_observer.py", "test_fallback_removes_the_band_offset_on_the_generated_experiment")
    o["bend_obs_test_tol_plain"], o["bend_obs_test_tol_weighted"] = tol
    d = _arg_defaults(pl, "temperature_for_angle")
    o["bend_code_passes"], o["bend_code_candidates"] = d["passes"], d["n"]
    # examples/bender_observer_band.py main(): observer every `every` samples, the current switch, the run
    ob = "examples/bender_observer_band.py"
    every = _local(ob, "main", "every")
    o["bend_obs_rate"] = rate / every
    o["bend_obs_switch"] = float(_switch(ob))
    o["bend_obs_run"] = float(_call(ob, "main", "run")[0][2])
    o["bend_obs_window"] = o["bend_obs_run"] - float(_last_from(ob))
    # examples/bender_smc_sliding.py main()
    sm = "examples/bender_smc_sliding.py"
    o["bend_smc_rate"] = rate / _local(sm, "main", "every")
    o["bend_smc_period_ms"] = 1e3 * _local(sm, "main", "every") / rate
    o["bend_smc_run"] = float(_call(sm, "main", "run")[0][2])
    o["bend_smc_window"] = float(_offset(sm, "main", "timepts"))
    o["bend_smc_t_start"] = float(_call(sm, "main", "tracking_metrics")[1]["t_start"])
    # examples/bender_coverage_study.py main(): the record of each experiment
    cs = "examples/bender_coverage_study.py"
    rk = _call(cs, "main", "thermal_record")[1]
    o["bend_cs_current"], o["bend_cs_heat"], o["bend_cs_cool"] = rk["current"], rk["heat_time"], rk["cool_time"]
    o["bend_rate_plant"] = rate
    # examples/bender_fair_comparison.py: both controllers every EVERY samples
    o["bend_fair_rate"] = rate / _literal("examples/bender_fair_comparison.py", "EVERY")
    return o


def _tolerances(path: str, func: str) -> list[float]:
    """The constants ``c`` of the assertions ``assert abs(...) < c`` in ``func`` of ``path``, in line order."""
    import ast

    out = []
    for node in ast.walk(_func(path, func)):
        if isinstance(node, ast.Assert) and isinstance(node.test, ast.Compare):
            t = node.test
            if (getattr(t.left, "func", None) is not None and getattr(t.left.func, "id", None) == "abs"
                    and isinstance(t.ops[0], ast.Lt) and isinstance(t.comparators[0], ast.Constant)):  # fmt: skip
                out.append((node.lineno, t.comparators[0].value))
    return [c for _, c in sorted(out)]


def _percentiles(path: str) -> list[float]:
    """The literal levels of the ``np.percentile(chain, [lo, hi], ...)`` call in ``path``."""
    import ast

    for node in ast.walk(_tree(path)):
        if isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "percentile":
            return ast.literal_eval(node.args[1])
    raise KeyError(f"no np.percentile call in {path}")


def _switch(path: str) -> float:
    """The switching time ``c`` of the schedule ``lambda t: u_hi if t < c else u_lo`` in ``path``'s main."""
    import ast

    for node in ast.walk(_func(path, "main")):
        if isinstance(node, ast.Lambda) and isinstance(node.body, ast.IfExp):
            test = node.body.test
            if isinstance(test, ast.Compare) and getattr(test.left, "id", None) == "t":
                return test.comparators[0].value
    raise KeyError(f"no current schedule in {path}")


for _k, _what in (
    ("code_sens_step", "SENSITIVITY_STEP of calibrate/thermal.py [K]"),
    ("code_smooth", "prepare_thermal_data's default moving-average length [samples]"),
    ("code_smoothed_noise", "the preset's thermocouple noise / sqrt(smooth) [K]"),
    ("code_q_lo", "lower quantile of the DRAM intervals [%]"), ("code_q_hi", "upper quantile [%]"),
    ("code_level", "the intervals' level: upper - lower quantile [%]"),
    ("cs_wilson_level", "bender_coverage_study.py: the level of its Wilson intervals [%]"),
    ("cs_n", "bender_coverage_study.py main(): default number of experiments"),
    ("cs_first_seed", "its first seed"), ("cs_last_seed", "its last seed"),
    ("cs_test_first", "the slow coverage test's first seed"), ("cs_test_last", "its last seed"),
    ("obs_test_tol_plain", "test_observer.py fallback test: tolerance of the plain observer [K]"),
    ("obs_test_tol_weighted", "its tolerance of the weighted one [K]"),
    ("code_passes", "temperature_for_angle's default passes"), ("code_candidates", "its candidates per pass"),
    ("obs_rate", "bender_observer_band.py: observer rate [Hz]"), ("obs_switch", "its current switch time [s]"),
    ("obs_run", "its run [s]"), ("obs_window", "its averaging window at the end [s]"),
    ("smc_rate", "bender_smc_sliding.py: SMC rate [Hz]"), ("smc_period_ms", "its control period [ms]"),
    ("smc_run", "its runs [s]"), ("smc_window", "its constant-reference averaging window [s]"),
    ("smc_t_start", "its RMS metrics from [s]"),
    ("cs_current", "bender_coverage_study.py: record current [A]"), ("cs_heat", "its heating time [s]"),
    ("cs_cool", "its cooling time [s]"), ("rate_plant", "the bender preset's sample rate [Hz]"),
    ("fair_rate", "bender_fair_comparison.py: controllers' rate [Hz]"),
):
    number(f"bend_{_k}", "bend_code", _what)


@group(
    "bend_replays",
    slow=True,
    how="calls of calibrate.thermal._replay_martensite (one replay of the nominal HEM along a record) counted "
    "in fit_heat_balance(propagate=True / False) on one short record (8 x 8, 50 Hz, 2 s + 2 s, Laplace)",
)
@_quiet
def bend_replays() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from unittest import mock

    from hemkit.bender import fit_heat_balance, make_experiment
    from hemkit.calibrate import thermal as th
    from hemkit.params import GridParams

    ex = make_experiment(grid=GridParams(8, 8), seed=1, sample_rate=50.0)
    rec = ex.thermal_record(heat_time=2.0, cool_time=2.0)
    q0 = ex.nominal.thermal.as_array()
    calls = {}
    for prop in (True, False):
        with mock.patch.object(th, "_replay_martensite", wraps=th._replay_martensite) as spy:
            fit_heat_balance(rec, ex.nominal, q0, sampler="laplace", propagate=prop)
        calls[prop] = spy.call_count
    return {
        "bend_replays_propagated": calls[True],
        "bend_replays_plain": calls[False],
        "bend_replays_per_pass": calls[False] / 2,
        "bend_replays_for_d": calls[True] - calls[False],
    }


for _k, _what in (("propagated", "fit_heat_balance(propagate=True)"), ("plain", "propagate=False"),
                  ("per_pass", "per pass (propagate=False / 2)"), ("for_d", "for D (the difference)")):  # fmt: skip
    number(f"bend_replays_{_k}", "bend_replays", f"replays of the nominal HEM per record: {_what}")


# ----------------------------------------------------------------------- secs. 1-6, 9, 10: quotes
_P = "p_niti_bender_illustrative_"  # the bender preset's inputs (tools/numbers_params.py)
for _t in (
    # preamble, sec. 3 (examples/bender_observer_band.py's set-up)
    "its uncertain terms taken from Bayesian {bend_code_level} % intervals",
    "seed 1, 16×16, {bend_rate_plant} Hz plant, {bend_obs_rate} Hz observer with the",
    "A for {bend_obs_switch} s, then",
    "last {bend_obs_window} s of\n{bend_obs_run} s): plain observer",
    # sec. 4
    "intervals are the chain's {bend_code_q_lo}/{bend_code_q_hi} % quantiles",
    "The nominal wire's T0 is off ({" + _P + "reference_temperature_error} K in the generated experiments)",
    "±{bend_code_sens_step} K (`SENSITIVITY_STEP`)",
    "noise-free record with a {bend_t0_error} K T0 error gives δ = {bend_t0_delta} K and (h, H, γ) within "
    "{bend_t0_rel_max} % (the run of",
    "without δ, H is off by {bend_t0_plain_H} % (the test asserts",
    "({" + _P + "temperature_noise_std} K/√{bend_code_smooth} = {bend_code_smoothed_noise} K)",
    "   {bend_infl_bump} K on {bend_infl_samples} samples before the transformation",
    "   16×16, {bend_infl_rate} Hz, {bend_infl_heat} s + {bend_infl_cool} s record; the rerun moves θ₂ by up to "
    "{bend_infl_move} standard deviations):\n   the prediction is off by {bend_infl_err_new} standard deviations "
    "with D and by {bend_infl_err_old} without it.",
    "`examples/bender_coverage_study.py`: {bend_cs_n} generated experiments, seeds {bend_cs_first_seed}–"
    "{bend_cs_last_seed},\npreset 16×16 grid at {bend_rate_plant} Hz, one {bend_cs_heat} s + {bend_cs_cool} s "
    "record at {bend_cs_current} A each",
    "DRAM and Laplace agree, tested — {bend_cs_wilson_level} % Wilson intervals in brackets",
    "for the true {" + _P + "reference_temperature_error*-1} K. A Newey–West",
    "generated T0 error ({" + _P + "reference_temperature_error} K) sits exactly on a node of its "
    "±{bend_code_sens_step} K replays",
    "({bend_nodes_error} K: first-pass H off by {bend_nodes_one_H} %, two passes {bend_nodes_two_H} %, noise-free;",
    "repeats seeds {bend_cs_test_first}–{bend_cs_test_last} and requires",
    "posterior mean to a {bend_code_level} % end",
    "LΔθ/h̄ within\n{bend_obs_test_tol_plain} K, weighted at the heat-balance offset ({bender_obs_test_hb} K) "
    "within {bend_obs_test_tol_weighted} K.",
    "for each parameter is reached over these {bend_cs_n}\nexperiments**",
    # sec. 5 (examples/bender_smc_sliding.py's set-up), sec. 6
    "three passes of {bend_code_candidates} candidates",
    "16×16, {bend_rate_plant} Hz plant, SMC at\n{bend_smc_rate} Hz, Laplace posterior as nominal",
    "(heat balance, the {" + _P + "reference_temperature_error} K T0 error) leaves",
    "err = mean θ − θ_d over the last {bend_smc_window} s of {bend_smc_run} s for the constant references, "
    "RMS error from t = {bend_smc_t_start} s",
    "times per {bend_smc_run} s with the sliding options",
    "per {bend_smc_period_ms} ms step instead of",
    "the rate\nlimit slowing the {bend_in_jump}° edges",
    "on a {bend_in_f_sine1} Hz\ntrial sine",
    # sec. 9
    "nominal and true HEM (the {" + _P + "reference_temperature_error} K T0 error) leaves",
    "square wave's max error is the\n  {bend_in_jump}° jump itself",
    "the nominal HEM {bend_replays_propagated} times per record ({bend_replays_per_pass} per pass, "
    "{bend_replays_for_d} for D) instead of {bend_replays_plain} (group",
    # sec. 10
    "| {bend_2h_dip_max}° on 8×8 and 16×16 (round-off; the angle then rises {bend_2h_rise_8}° / {bend_2h_rise_16}°) "
    "| `test_second_heating_only_raises_the_angle`'s run ({bend_2h_current} A, {bend_2h_half} s on/off, "
    "dt {bend_2h_dt} s;",
    "| bisection inverse at {sma_f314_stress_major_0} MPa: reversals",
    "{sma_rl_stress_major_200} MPa major loop |",
    "| same, {sma_rl_stress_minor_100} MPa minor loop |",
    "| flagged infeasible vs unreachable, {sma_f314_stress_major_0} / {sma_f314_stress_major_1} / "
    "{sma_f314_stress_major_2} MPa |",
    "in {bender_smc_samples} ({bend_smc_rate} Hz); ch4 runs {bend_square_smc25_sign}–{bend_sine2_smc100_sign} |",
    "| PI vs SMC, held-out references ({bend_fair_rate} Hz, 48×48 plant, lag + noise) |",
    "on {bend_fair_f_sine1} Hz sine / {bend_fair_f_sine2} Hz sine / square;",
    "| {bend_code_level} % interval coverage of h / H / γ, ≥ {bend_cs_n} experiments |",
    "| {bend_bound_max} % in all six; {bend_cov_n} repeated experiments: never in {bend_cov_never}, "
    "max {bend_cov_max} % (the previous",
):
    quote(DOC, _t)


# ----------------------------------------------------------------------- sec. 4's Wilson intervals
def _wilson(k: int, n: int, z: float) -> tuple[float, float]:
    """Wilson score interval of k/n (Wilson 1927), written out here independently of the example."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


@group(
    "bend_wilson",
    slow=False,
    how="Wilson 95 % intervals [%] of the coverage study's percentages (group sma_coverage, read from "
    "docs/_numbers_sma.json) over its 50 experiments, z = the example's wilson default (ast)",
)
def bend_wilson() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    cs = "examples/bender_coverage_study.py"
    n, z = _arg_defaults(cs, "main")["n"], _arg_defaults(cs, "wilson")["z"]
    data = json.loads((ROOT / "docs" / "_numbers_sma.json").read_text(encoding="utf-8"))["numbers"]
    o: dict[str, float] = {}
    for var in ("two", "one", "oracle"):
        for p in ("h", "big_h", "gamma"):
            k = round(data[f"sma_cover_{var}_{p}"]["value"] * n / 100)
            lo, hi = _wilson(k, n, z)
            o[f"bend_wil_{var}_{p}_k"] = k
            o[f"bend_wil_{var}_{p}_lo"], o[f"bend_wil_{var}_{p}_hi"] = 100 * lo, 100 * hi
    lows = [o[f"bend_wil_two_{p}_lo"] for p in ("h", "big_h", "gamma")]
    o["bend_wil_two_low_min"], o["bend_wil_two_low_max"] = min(lows), max(lows)
    o["bend_wil_n"] = n
    return o


for _v in ("two", "one", "oracle"):
    for _p in ("h", "big_h", "gamma"):
        number(f"bend_wil_{_v}_{_p}_k", "bend_wilson", f"coverage study, {_v}, {_p}: experiments covered")
        number(f"bend_wil_{_v}_{_p}_lo", "bend_wilson", f"coverage study, {_v}, {_p}: Wilson lower end [%]")
        number(f"bend_wil_{_v}_{_p}_hi", "bend_wilson", f"coverage study, {_v}, {_p}: Wilson upper end [%]")
number("bend_wil_two_low_min", "bend_wilson", "propagated fit: lowest Wilson lower end [%]")
number("bend_wil_two_low_max", "bend_wilson", "propagated fit: highest Wilson lower end [%]")
number("bend_wil_n", "bend_wilson", "experiments of the study (the example's default)")


def _wil(v: str, p: str) -> str:
    return f"{{bend_wil_{v}_{p}_k}}/{{bend_wil_n}} = {{sma_cover_{v}_{p}}} % [{{bend_wil_{v}_{p}_lo}}, {{bend_wil_{v}_{p}_hi}}]"


for _t in (
    "| **" + _wil("two", "h").replace(" % [", " %** [") + " | **" + _wil("two", "big_h").replace(" % [", " %** [")
    + " | **" + _wil("two", "gamma").replace(" % [", " %** [") + " |",
    "| first pass only (offset δ, F from the smoothed record) | " + " | ".join(_wil("one", p) for p in ("h", "big_h", "gamma")) + " |",
    "| the plant's own F (oracle) | " + " | ".join(_wil("oracle", p) for p in ("h", "big_h", "gamma")) + " |",
    "reach down to {bend_wil_two_low_min}–{bend_wil_two_low_max} %, so {bend_wil_n} experiments cannot show",
    "standard deviation\n{sma_zsd_two_h}/{sma_zsd_two_big_h}/{sma_zsd_two_gamma} (before the propagation",
    "The first pass alone covers H in only {sma_cover_one_big_h} % ({bend_wil_one_big_h_k}/{bend_wil_n});",
    "{sma_cover_two_h} / {sma_cover_two_big_h} / {sma_cover_two_gamma} % (Wilson [{bend_wil_two_h_lo}, {bend_wil_two_h_hi}], "
    "[{bend_wil_two_big_h_lo}, {bend_wil_two_big_h_hi}], [{bend_wil_two_gamma_lo}, {bend_wil_two_gamma_hi}]); "
    "z-score SD {sma_zsd_two_h} / {sma_zsd_two_big_h} / {sma_zsd_two_gamma} |",
):
    quote(DOC, _t)
