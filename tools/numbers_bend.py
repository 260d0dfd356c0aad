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
from docs_numbers import group, number, quote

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
        "bend_widen": float((1 + post.residual_autocorrelation) / (1 - post.residual_autocorrelation)),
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
lag-1 autocorrelation {bend_rho:.2f} → likelihood widened ×{bend_widen:.2f}; δ = {bend_delta:.2f} K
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
