"""The groups of docs/seed-errata.md, docs/baselines.md, docs/calibration.md and docs/control.md.

Loaded by ``tools/docs_numbers.py`` (its plug-in hook); values in ``docs/_numbers_err.json``.
Each group runs what the document says produced the number, so a reader can rerun it:

- ``bl_compare`` (slow): ``hemkit compare`` in full mode (3 noise seeds),
  :func:`hemkit.reproduce.baselines.compare`, the table and sentences of docs/baselines.md;
- ``bl_setup`` (cheap): the constants of the synthetic worlds of ``hemkit.reproduce.baselines``;
- ``err_inputs`` (cheap): the set-ups the errata and calibration.md describe, read from hemkit's
  constants, signature defaults and signals (no simulation);
- ``err_remark6``, ``err_fd``, ``err_ch6_units`` (slow, seconds): the one-step-ahead sweeps of
  E10/E-contract-1, the moving-node finite differences, the two terms of (6.23) in ch6 --fast;
- ``cal_thermal80`` (slow, ~5 min) and ``cal_coverage`` (slow, ~9 min on 2 loaded cores): the
  CLI's defaults on each example loop, and the 60-experiment interval-coverage study;
- ``cal_grid_error``, ``cal_reload`` (slow, seconds): grid (model) error and the reload note.

    PYTHONPATH=src python tools/docs_numbers.py --groups bl_compare
"""

from __future__ import annotations

import math
import warnings

from docs_numbers import group, number, quote, repo_module

E, BL, CAL, C = "docs/seed-errata.md", "docs/baselines.md", "docs/calibration.md", "docs/control.md"

# ----------------------------------------------------------------------------- hemkit compare
_MODELS = {"HEM thermal": "hemth", "HEM athermal": "hemath", "PI": "pi", "GPI": "gpi", "Preisach": "pre"}
_WORLDS = {"HEM": "hem", "PI": "pi", "Preisach": "pre"}
_METRICS = ("train", "minor", "rate", "inverse", "hold", "creep")


@group("bl_compare", slow=True, how="hemkit.reproduce.baselines.compare(fast=False): hemkit compare, 3 seeds")
def bl_compare() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.reproduce.baselines import compare

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = compare(fast=False)
    out = {}
    for w, ws in _WORLDS.items():
        for m, ms in _MODELS.items():
            for metric in _METRICS:
                mu, sd = res.mean_std(w, m, metric)
                out[f"blc_{ws}_{ms}_{metric}"] = mu
                out[f"blc_{ws}_{ms}_{metric}_sd"] = sd
    for m, ms in _MODELS.items():
        out[f"blc_params_{ms}"] = float(res.n_parameters[m])
    out["blc_creep_fraction_pct"] = 100.0 * res.creep_fraction
    out["blc_hold_s"] = res.hold_seconds
    return _bl_derived(out)


def _bl_derived(out: dict) -> dict:
    """The ranges and ratios docs/baselines.md's summary prints, from the table's means."""
    ri = ("hemath", "pi", "gpi", "pre")  # the rate-independent models
    rate = [out[f"blc_hem_{m}_rate"] for m in ri]
    out["blc_rate_ri_min"], out["blc_rate_ri_max"] = min(rate), max(rate)
    inv = sorted(out[f"blc_hem_{m}_inverse"] for m in _MODELS.values())
    out["blc_inverse_ratio"] = inv[1] / inv[0]
    for metric in ("train", "minor"):
        own = [out[f"blc_{w}_hemth_{metric}"] for w in ("pi", "pre")]
        out[f"blc_own_{metric}_min"], out[f"blc_own_{metric}_max"] = min(own), max(own)
    native = [out["blc_pi_pi_minor"], out["blc_pre_pre_minor"]]
    out["blc_native_minor_min"], out["blc_native_minor_max"] = min(native), max(native)
    worst = [out[f"blc_{w}_pi_{m}"] for w in ("hem", "pre") for m in ("train", "minor")]
    out["blc_pi_worst_min"], out["blc_pi_worst_max"] = min(worst), max(worst)
    out["blc_gpi_extra"] = out["blc_params_gpi"] - out["blc_params_pi"]
    return out


_BL_ROWS = [(w, m) for w in _WORLDS for m in _MODELS]


def _bl_row_template(w: str, m: str) -> str:
    """A row of the results table: mean ± std of four metrics ('—' where the world has no rate)."""
    ws, ms = _WORLDS[w], _MODELS[m]
    cells = [
        "—" if (metric == "rate" and w != "HEM")
        else f"{{blc_{ws}_{ms}_{metric}}} ± {{blc_{ws}_{ms}_{metric}_sd}}"
        for metric in ("train", "minor", "rate", "inverse")
    ]
    return f"| {w} | {m} | " + " | ".join(cells) + " |"


for _w, _m in _BL_ROWS:
    for _metric in ("train", "minor", "rate", "inverse"):
        if _metric == "rate" and _w != "HEM":
            continue
        _k = f"blc_{_WORLDS[_w]}_{_MODELS[_m]}_{_metric}"
        number(_k, "bl_compare", f"{_w} world, {_m}: {_metric} RMS, mean over 3 seeds [% of loop height]")
        number(_k + "_sd", "bl_compare", "its standard deviation over the seeds [%]")
    quote(BL, _bl_row_template(_w, _m))
for _k, _h in (
    ("blc_hem_hemth_hold", "HEM world, thermal HEM: held-field RMS [%]"),
    ("blc_hem_pre_hold", "HEM world, Preisach: held-field RMS [%]"),
    ("blc_params_hemth", "fitted numbers of the thermal HEM (with the offset)"),
    ("blc_params_hemath", "fitted numbers of the athermal HEM (with the offset)"),
    ("blc_params_pre", "fitted numbers of the Preisach model (136 relays, p0, offset)"),
    ("blc_creep_fraction_pct", "share of the true creep the thermal HEM fit reproduces (first seed) [%]"),
    ("blc_hold_s", "length of the held field [s]"),
    ("blc_rate_ri_min", "HEM world: smallest 10x-rate RMS of the rate-independent models [%]"),
    ("blc_rate_ri_max", "their largest [%]"),
    ("blc_inverse_ratio", "HEM world: runner-up's inverse-compensation RMS / the thermal HEM's"),
    ("blc_own_train_min", "thermal HEM's training RMS in the PI and Preisach worlds: smaller [%]"),
    ("blc_own_train_max", "larger [%]"),
    ("blc_own_minor_min", "thermal HEM's minor-loop RMS in the PI and Preisach worlds: smaller [%]"),
    ("blc_own_minor_max", "larger [%]"),
    ("blc_native_minor_min", "native model's minor-loop RMS in its own world (PI, Preisach): smaller [%]"),
    ("blc_native_minor_max", "larger [%]"),
    ("blc_pi_worst_min", "PI on HEM and Preisach data, training and minor loops: smallest RMS [%]"),
    ("blc_pi_worst_max", "largest [%]"),
    ("blc_gpi_extra", "GPI's fitted numbers minus PI's"),
):
    number(_k, "bl_compare", _h)


# ----------------------------------------------------------------------------- errata closed forms
@group("err_closed_form", slow=False, how="closed forms, presets and set-ups the errata entries cite")
def err_closed_form() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import inspect

    from scipy.integrate import quad

    from hemkit.calibrate.problem import FitProblem
    from hemkit.params import GridParams, load_preset
    from hemkit.plants import RodActuator
    from hemkit.reproduce import ch4
    from hemkit.reproduce.ch5 import seed_ch5_setup

    setup = seed_ch5_setup(GridParams(8, 8), n_points=2)
    stage, basis = setup["stage"], setup["basis"]
    mu, sd = basis.coercive_mean, basis.coercive_log_std

    # the printed psi_j with ln(F_c/mu_c) in place of ln(F_c - mu_c): [x/(2 sigma)]^2 in the exponent
    def printed(f):
        return math.exp(-((math.log(f / mu) / (2 * sd)) ** 2)) / (sd * f * math.sqrt(2 * math.pi))

    lo, hi = mu * math.exp(-40 * sd), mu * math.exp(40 * sd)
    # integrate in ln F (the integrand is smooth there); dF = F d(ln F)
    integral = quad(lambda x: printed(math.exp(x)) * math.exp(x), math.log(lo), math.log(hi), limit=200)[0]
    # E5: J = 2, L = 3, i = 6 (1-based): the printed and the corrected index maps
    i_, big_l, big_j = 6, 3, 2
    l_pr = i_ % big_l
    l_ok = (i_ - 1) % big_l + 1
    rod = RodActuator.from_preset("pzt_90deg_smith2005")
    margin = inspect.signature(FitProblem.__init__).parameters["range_margin"].default
    return {
        "ch4_freq": ch4.FREQ,
        "ch4_ptp_pct": 100 * 2 * ch4.AMPLITUDE,
        "ch4_offset_pct": 100 * ch4.OFFSET,
        "ch5_b": stage.b,
        "smc1_b_max_e": rod.b * ch4.SEED["max_e"][0],
        "p180_beta": load_preset("pzt_180deg_smith2005").material.thermal_beta,
        "p90_prestress_mpa": load_preset("pzt_90deg_smith2005").material.prestress / 1e6,
        "ch4_amplitude": ch4.AMPLITUDE,
        "ch4_emax_runs": float(ch4.E_MAX_RUNS),
        # the sign law's switching amplitude K/b = (eta + e_max)/b in % of the amplitude A
        "kb_case1_pct": 100 * (ch4.SEED["eta"] + ch4.SEED["e_max"][0]) / rod.b / ch4.AMPLITUDE,
        "kb_case2_pct": 100 * (ch4.SEED["eta"] + ch4.SEED["e_max"][1]) / rod.b / ch4.AMPLITUDE,
        # (4.15): the smallest eps_mat the 0.04 % offset needs, -a K/b - A sqrt(w^2 + a^2)/b
        "feasible_required_min": (-rod.a * ch4.FEASIBLE_OFFSET
                                  - ch4.AMPLITUDE * math.hypot(2 * math.pi * ch4.FREQ, rod.a)) / rod.b,
        "ch5_mu_c": mu,
        "e17_worst": math.ceil(math.log2(257 + 1)),
        "psi_printed_integral": integral,
        "range_margin": float(margin),
        "e5_j_ok": (i_ - l_ok) / big_l + 1,
        "e5_l_ok": l_ok,
        "e5_l_printed": l_pr,
        "e5_j_printed": (i_ - l_pr) / big_j + 1,
    }


for _k, _w in (
    ("ch4_freq", "reference frequency of hemkit.reproduce.ch4 [Hz]"),
    ("ch4_ptp_pct", "its peak-to-peak strain, 2 x AMPLITUDE [%]"),
    ("ch4_offset_pct", "its offset [%]"),
    ("ch5_b", "b of the stage"),
    ("smc1_b_max_e", "the preset rod's b times the seed's max|e| bound 5e-6 [-]"),
    ("p180_beta", "thermal_beta of the pzt_180deg_smith2005 preset [C/m^2]"),
    ("p90_prestress_mpa", "prestress of the pzt_90deg_smith2005 preset [MPa]"),
    ("ch4_amplitude", "hemkit.reproduce.ch4's reference amplitude A [-]"),
    ("ch4_emax_runs", "runs of ch4's e_max procedure"),
    ("kb_case1_pct", "case 1: K/b = (eta + e_max)/b in % of the amplitude A"),
    ("kb_case2_pct", "case 2: the same [%]"),
    ("feasible_required_min", "smallest eps_mat (4.15) needs for the 0.04 % offset reference [-]"),
    ("ch5_mu_c", "median coercive field of the Ch. 5 basis [V/m]"),
    ("e17_worst", "ceil(log2(257 + 1)): worst-case evaluations over 257 levels"),
    ("psi_printed_integral", "integral of the printed psi_j exponent with ln(F_c/mu_c), scipy quad"),
    ("range_margin", "FitProblem's default range_margin"),
    ("e5_j_ok", "E5 example, corrected j for i = 6, L = 3"),
    ("e5_l_ok", "E5 example, corrected l"),
    ("e5_l_printed", "E5 example, the printed formula's l"),
    ("e5_j_printed", "E5 example, the printed formula's j (divides by J = 2)"),
):
    number(_k, "err_closed_form", _w)


# errata quotes
quote(E, "must give j = {e5_j_ok}, l = {e5_l_ok} (")
quote(E, "the printed formula gives l = {e5_l_printed}, j = {e5_j_printed}. |")
quote(E, "rating targets take exactly {e17_worst} evaluations")
quote(E, "for the rod's b = {opt_rod_b} 1/s (b times the seed's bound: {smc1_b_max_e})")
quote(E, "a sinusoid of {ch4_freq} Hz, {ch4_ptp_pct} % peak-to-peak at {ch4_offset_pct} % offset")
quote(E, "nodes (ranges {range_margin}x the start ")
quote(E, "c √(2π))`, the median µ_c = {ch5_mu_c} V/m (`seed_ch5_setup`)")
quote(E, "integrates to {psi_printed_integral} numerically")
quote(E, "−1.2, b = {ch5_b} (the readin")
quote(E, "in Ch. 5 µc = {ch5_mu_c} V/m is F̄c itself")


@group("err_inputs", slow=False, how="the set-ups the errata and calibration.md describe, read from the code")
def err_inputs() -> dict[str, float]:
    """Inputs of the runs the errata cite, read from hemkit's constants, defaults and signals."""
    import inspect

    import numpy as np

    from hemkit import exact as ex
    from hemkit.calibrate import lsq, predict
    from hemkit.classical import identify
    from hemkit.params import load_preset
    from hemkit.reproduce import ch2, ch3, ch3_sma, ch4
    from hemkit.tables import seed_table_bytes

    study = inspect.signature(ex.run_benchmark_study).parameters
    periods, steps = study["periods"].default, study["steps_per_period"].default
    # E-fidelity-7: the 10 Hz benchmark at h = 2T/1000 (ch2._benchmark_run's signal and grid)
    p10, n = periods[1], steps[-1]
    t = np.linspace(0.0, 3 * p10, 3 * n + 1)
    du = float(np.abs(np.diff(ex.triangle_wave(t, ch2.A, p10))).max())
    de = float(np.diff(ex.benchmark_grid(study["n_interaction"].default).interaction_nodes).max())
    # E-fidelity-6: the creep signal's holds, in relaxation times
    mc = load_preset("pzt_180deg_smith2005")
    tau, dt = mc.material.relaxation_time, 5e-3
    _, ecr = ch3.creep_field(mc.densities.coercive_mean, tau, dt)
    hold = max(b - a for a, b in ch3._holds(ecr)) * dt / tau
    t4, _, _ = ch4._reference(False)
    # E4: Table 2.2's interleaved 90-degree row (ch2.table_2_2: N_I = N_c = 40, K = 400 levels,
    # L = 4, six coefficients per entry), checked against the seed's formula
    n_i, n_c, k, big_l, coef = 40, 40, 400, 4, 6
    nij, entry = n_i + k // big_l - 1, coef * 8
    if entry * nij * n_c * big_l != seed_table_bytes("interleaved", n_i, n_c, k, big_l, coef):
        raise RuntimeError("E4's factors do not give seed_table_bytes")
    return {
        "e4_entry_bytes": float(entry),
        "e4_nij": float(nij),
        "e4_nc": float(n_c),
        "e4_l": float(big_l),
        "fid2_f0": 1 / periods[0],
        "fid2_f1": 1 / periods[1],
        "fid2_f2": 1 / periods[2],
        "fid7_du": du,
        "fid7_de": de,
        "fid1_minor_1": ch3_sma.SMA_STRESSES_MINOR[1] / 1e6,
        "fid1_minor_2": ch3_sma.SMA_STRESSES_MINOR[2] / 1e6,
        "fid6_hold_tau": hold,
        "ch4_run_s": t4.size * ch4.DT,
        "ch4_ptp": 2 * ch4.AMPLITUDE,
        "ch4_n_every": float(ch4.N_EVERY),
        "seed_max_e_case2": ch4.SEED["max_e"][1],
        "pi_default_plays": float(identify.DEFAULT_N_THRESHOLDS),
        # the white-noise band Z95/sqrt(n) of noise='auto' as a two-sided level [%]
        "cal_band_pct": 100 * math.erf(lsq.Z95 / math.sqrt(2)),
        "cv_n_rep": float(CV_N_REP),
        "cv_fit_pct": 100 * CV_FIT_FRACTION,
        "cv_noise": _bench("bench_calibrate").VALIDATION_NOISE,
        "cal_predict_level_pct": 100 * inspect.signature(predict).parameters["level"].default,
    }


for _k, _w in (
    ("e4_entry_bytes", "E4: bytes per table entry (six float64 coefficients)"),
    ("e4_nij", "E4: N_I + J - 1 of Table 2.2's interleaved row"),
    ("e4_nc", "E4: N_c of that row"),
    ("e4_l", "E4: L of that row"),
    ("fid2_f0", "1 / the first period of exact.run_benchmark_study's defaults (Fig. 2.3) [Hz]"),
    ("fid2_f1", "the second frequency [Hz]"),
    ("fid2_f2", "the third frequency [Hz]"),
    ("fid7_du", "largest input increment of the 10 Hz benchmark at h = 2T/1000 [input units]"),
    ("fid7_de", "E_I node spacing of the benchmark grid [input units]"),
    ("fid1_minor_1", "ch3_sma.SMA_STRESSES_MINOR, second [MPa]"),
    ("fid1_minor_2", "ch3_sma.SMA_STRESSES_MINOR, third [MPa]"),
    ("fid6_hold_tau", "longest hold of ch3.creep_field's signal, in relaxation times"),
    ("ch4_run_s", "duration of hemkit.reproduce.ch4's runs (its reference's steps x DT) [s]"),
    ("ch4_ptp", "2 x ch4.AMPLITUDE: the peak-to-peak strain [-]"),
    ("ch4_n_every", "ch4.N_EVERY: plant steps per control period"),
    ("seed_max_e_case2", "ch4.SEED['max_e'][1]: the seed's case-2 max|e| [-]"),
    ("pi_default_plays", "hemkit.classical.identify.DEFAULT_N_THRESHOLDS"),
    ("cal_band_pct", "level of noise='auto''s white-noise band lsq.Z95 / sqrt(n) [%]"),
    ("cv_n_rep", "experiments of the validation study (cal_validation)"),
    ("cv_fit_pct", "fitted part of each validation record [%]"),
    ("cv_noise", "bench_calibrate.VALIDATION_NOISE [C/m^2]"),
    ("cal_predict_level_pct", "hemkit.calibrate.predict's default level [%]"),
):
    number(_k, "err_inputs", _w)

quote(E, "the claim holds only at the lowest frequency. On the second tenfold refinement plain BDF2's "
         "observed order of the mean relative error is {bs_bdf2_order2_0} at {fid2_f0} Hz")
quote(E, "but {bs_bdf2_order2_1} and {bs_bdf2_order2_2} at {fid2_f1} and {fid2_f2} Hz")
quote(E, "({bs_ie_over_bdf2_min_0}–{bs_ie_over_bdf2_max_0}× at {fid2_f0} Hz, "
         "{bs_ie_over_bdf2_min_1}–{bs_ie_over_bdf2_max_1}× at {fid2_f1} Hz, "
         "{bs_ie_over_bdf2_min_2}–{bs_ie_over_bdf2_max_2}× at {fid2_f2} Hz)")
quote(E, "(steps {fid7_du} and {fid7_de} at {fid2_f1} Hz, `h = 2T/1000`)")
quote(E, "the seed's text uses 100, {fid1_minor_1} and **{fid1_minor_2}** MPa")
quote(E, "on the same {fid6_hold_tau}-τ holds")
quote(E, "relaxes to {reachable_min} over the {ch4_run_s} s run")
quote(E, "follow from A = {ch4_ptp} (the peak-to-peak value")
quote(E, "∆E_max = E_max/({ch4_n_every} h)")
quote(E, "case-2 max\\|e\\| of {seed_max_e_case2} is matched")
quote(E, "\": {bl_pi_12_params} (PI, {pi_default_plays} plays) and {bl_preisach_16_params}\n"
         "  (Preisach, {bl_preisach_cells} cells)")
quote(E, "N_c L` = {e4_entry_bytes} · {e4_nij} · {e4_nc} · {e4_l} = ")
# keys of other plug-ins' groups (nctl's docs/_numbers_ctl.json): the ch5 E_I-grid residual, c2
quote(E, "(residuals up\nto {ad_grid_residual} in force units")
quote(E, "and c2 = {oc_c2} makes the variance term")
quote(CAL, "white-noise band `1.96/√n` ({cal_band_pct} %)")
quote(CAL, "returns pointwise mean and\n{cal_predict_level_pct}% bands")


# ----------------------------------------------------------------------------- the synthetic worlds
@group("bl_setup", slow=False, how="hemkit.reproduce.baselines: the worlds' defaults, waveforms (full mode)")
def bl_setup() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import inspect

    import numpy as np

    from hemkit.classical.identify import default_pi_thresholds, fit_preisach
    from hemkit.classical.own_data import compare_records
    from hemkit.params import load_preset
    from hemkit.reproduce import _baseline_models as bm
    from hemkit.reproduce.baselines import compare

    rec = inspect.signature(bm.make_records).parameters
    own = inspect.signature(compare_records).parameters
    dt, t, train, _skip, minor, creep, hold = bm._signals(False)
    # the training envelope decays linearly after the first cycle: fit it where |sin| > 0.5
    s = np.sin(2 * np.pi * t)
    sel = (t > 1.0) & (np.abs(s) > 0.5)
    env = np.polyfit(t[sel], train[sel] / s[sel], 1)
    part = t > 0.25
    first, second = part & (t < 2.0), t >= 2.0
    return {
        "bl_noise_pct": 100 * rec["noise"].default,
        "bl_offset": rec["offset"].default,
        "bl_tau_world": inspect.signature(compare).parameters["relaxation_time"].default,
        "bl_tau_preset": load_preset("pzt_180deg_smith2005").material.relaxation_time,
        "bl_train_amp_mv": float(np.abs(train).max()) / 1e6,
        "bl_train_end_mv": float(np.polyval(env, t[-1])) / 1e6,
        "bl_minor_bias1_mv": float(minor[first].max() + minor[first].min()) / 2e6,
        "bl_minor_bias2_mv": float(minor[second].max() + minor[second].min()) / 2e6,
        "bl_creep_max_mv": float(creep.max()) / 1e6,
        "bl_creep_min_mv": float(creep.min()) / 1e6,
        "bl_hold_mv": float(creep[-1]) / 1e6,
        "bl_hold_len_s": (creep.size - hold) * dt,
        "bl_pi_thresholds": float(default_pi_thresholds(np.array([-bm.E_MAX, bm.E_MAX])).size),
        "bl_pi_range_mv": bm.E_MAX / 1e6,
        "bl_preisach_cells": float(inspect.signature(fit_preisach).parameters["n_cells"].default),
        "own_n_thresholds": float(own["n_thresholds"].default),
        "own_n_cells": float(own["n_cells"].default),
        "own_smoothness": own["smoothness"].default,
    }


for _k, _h in (
    ("bl_noise_pct", "make_records' noise [% of the loop height]"),
    ("bl_offset", "make_records' output offset [C/m^2]"),
    ("bl_tau_world", "compare's relaxation time of the true HEM [s]"),
    ("bl_tau_preset", "the 180-degree preset's relaxation time [s]"),
    ("bl_train_amp_mv", "training record: largest field [MV/m]"),
    ("bl_train_end_mv", "training record: the decaying envelope at its end [MV/m]"),
    ("bl_minor_bias1_mv", "held-out record: centre of the first minor loops [MV/m]"),
    ("bl_minor_bias2_mv", "centre of the second minor loops [MV/m]"),
    ("bl_creep_max_mv", "creep record: largest field [MV/m]"),
    ("bl_creep_min_mv", "creep record: smallest field [MV/m]"),
    ("bl_hold_mv", "creep record: the held field [MV/m]"),
    ("bl_hold_len_s", "creep record: length of the hold [s]"),
    ("bl_pi_thresholds", "PI world: default thresholds on the input range"),
    ("bl_pi_range_mv", "its input range half-width [MV/m]"),
    ("bl_preisach_cells", "fit_preisach's default n_cells (the Preisach world's grid)"),
    ("own_n_thresholds", "compare_records' default PI thresholds"),
    ("own_n_cells", "compare_records' default Preisach cells"),
    ("own_smoothness", "compare_records' default Preisach smoothness"),
):
    number(_k, "bl_setup", _h)

# baselines quotes
quote(BL, "` (of the true HEM, default {bl_tau_world} s),")
quote(
    BL,
    "Gaussian noise of {bl_noise_pct} % of the loop height and an output offset of "
    "{bl_offset} C/m^2:"
)
quote(BL, "elaxation time changed from {bl_tau_preset} s to {bl_tau_world} s. With the")
quote(
    BL,
    " PI operator on the default {bl_pi_thresholds}-threshold grid over "
    "±{bl_pi_range_mv} MV/m (which"
)
quote(BL, "eisach model on the default {bl_preisach_cells}-cell grid.")
quote(
    BL,
    " sine of period one second, {bl_train_amp_mv} MV/m for one cycle, then decaying "
    "to {bl_train_end_mv} MV/m; held-"
)
quote(BL, "biased minor loops about {bl_minor_bias1_mv} and {bl_minor_bias2_mv} MV/m; the t")
quote(
    BL,
    "creep = {bl_creep_max_mv}, {bl_creep_min_mv} MV/m, then {bl_hold_mv} MV/m held "
    "for {bl_hold_len_s} s. The firs"
)
quote(
    BL,
    " loops, the 10x sweep rate ({blc_hem_hemth_rate} % against "
    "{blc_rate_ri_min}-{blc_rate_ri_max} % for every"
)
quote(BL, "del), inverse compensation ({blc_inverse_ratio}x lower than")
quote(
    BL,
    "held field ({blc_hem_hemth_hold} % vs Preisach {blc_hem_pre_hold} %), with "
    "{blc_params_hemth} parameters against {blc_params_pre}; it reproduces "
    "{blc_creep_fraction_pct} % of"
)
quote(BL, "the true creep over a {blc_hold_s}-s hold. Eac")
quote(
    BL,
    "training error is {blc_own_train_min}-{blc_own_train_max} % against the native "
    "model's noise floor (the noise is {bl_noise_pct} % of the lo"
)
quote(
    BL,
    "minor-loop error {blc_own_minor_min}-{blc_own_minor_max} % against "
    "{blc_native_minor_min}-{blc_native_minor_max} %. The clas"
)
quote(
    BL,
    "EM and Preisach data worst ({blc_pi_worst_min}-{blc_pi_worst_max} %); its "
    "generalised form with one tanh envelope ({blc_gpi_extra} more parame"
)
quote(
    BL,
    "t gap. The Preisach model's {bl_preisach_16_relays} relay weights "
    "({blc_params_pre} fitted numb"
)
quote(BL, "on minor loops ({blc_hem_pre_minor} %), at the ")
quote(E, "fitted numbers against {blc_params_hemath}-{blc_params_hemth} for the HEM")


# ----------------------------------------------------------------------------- Ch. 4 on the shifted table
@group("err_ch4_shifted", slow=True, how="hemkit.reproduce.ch4 case 1, table='shifted' plant")
def err_ch4_shifted() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.controllers import SlidingModeController
    from hemkit.loops.sliding_mode import build_sliding_mode_models, simulate_closed_loop
    from hemkit.reproduce import ch4

    plant, inv, rod = build_sliding_mode_models(dt=ch4.DT, control_every=ch4.N_EVERY, table="shifted")
    t, yd, dyd = ch4._reference(False, ch4.OFFSET, None)
    c = SlidingModeController(rod, lam=ch4.SEED["lam"], eta=ch4.SEED["eta"], e_max=ch4.SEED["e_max"][0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = simulate_closed_loop(plant, rod, c, t, yd, reference_derivative=dyd, inverse_model=inv,
                                 control_every=ch4.N_EVERY)  # fmt: skip
    return {"shifted_saturated_steps": float(r.saturated.sum())}


number("shifted_saturated_steps", "err_ch4_shifted", "case 1 steps with the inverse saturated, shifted table")
quote(E, "({shifted_saturated_steps} on the shifted-table plant")


# ----------------------------------------------------------------------------- hemkit compare DATA...
_OWN = {"HEM": "hem", "PI": "pi", "GPI": "gpi", "Preisach": "pre", "Bouc-Wen": "bw"}


@group("bl_own_data", slow=True, how="hemkit compare pzt_disc_loop1.csv --held-out pzt_disc_loop2.csv")
def bl_own_data() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from pathlib import Path

    import numpy as np

    from hemkit.calibrate import read_record
    from hemkit.classical.own_data import compare_records

    root = Path(__file__).resolve().parents[1] / "examples" / "data"
    # the command's --thickness 2e-4 --area 1e-4 and default --skip auto, --grid 32 (hemkit.cli.compare)
    recs = [
        read_record(root / f, inputs=("Vforce",), outputs=("Charge",), time="Time", input_scale=1 / 2e-4,
                    output_scale=1 / 1e-4, skip="auto")  # fmt: skip
        for f in ("pzt_disc_loop1.csv", "pzt_disc_loop2.csv")
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = compare_records(recs, grid=32)
    out = {}
    for m, s in _OWN.items():
        out[f"own_{s}_params"] = float(res.n_parameters[m])
        for k, r in enumerate(res.records):
            out[f"own_{s}_loop{k + 1}"] = res.rms_percent[(m, r)]
    bw, pi = res.models["Bouc-Wen"], res.models["PI"]
    out["own_bw_sigma"], out["own_bw_n"], out["own_bw_inv_rho"] = bw.sigma, bw.n, 1.0 / bw.rho
    w = np.asarray(pi.weights).ravel()
    kept = np.asarray(pi.thresholds)[w > 1e-12 * w.max()]
    out["own_pi_kept"] = float(kept.size)
    out["own_pi_r"] = float(kept[0])
    return out


for _m, _s in _OWN.items():
    number(f"own_{_s}_params", "bl_own_data", f"{_m}: fitted numbers (offset included)")
    number(f"own_{_s}_loop1", "bl_own_data", f"{_m}: RMS on loop 1 (train) [% of the loop height]")
    number(f"own_{_s}_loop2", "bl_own_data", f"{_m}: RMS on loop 2 (held out) [%]")
    quote(BL, f"| {_m} | {{own_{_s}_params}} | {{own_{_s}_loop1}} % | {{own_{_s}_loop2}} % |")
for _k, _h in (
    ("own_bw_sigma", "the Bouc-Wen fit's sigma"),
    ("own_bw_n", "its n"),
    ("own_bw_inv_rho", "its 1/rho [V/m]"),
    ("own_pi_kept", "PI plays with non-zero weight"),
    ("own_pi_r", "the threshold of the first kept play [V/m]"),
):
    number(_k, "bl_own_data", _h)


# ----------------------------------------------------------------------------- Preisach memory
@group("bl_preisach_memory", slow=True, how="benchmarks/bench_baselines.py's models and decaying sine")
def bl_preisach_memory() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    bench = _bench("bench_baselines")
    t, u = bench.signal(100_000)  # the benchmark's full run (not --quick)
    out = {}
    for n in (16, 64):
        m = bench.preisach_model(n)
        out[f"bl_memory_{n}"] = float(m.simulate(t, u).final_state.length)
    out["bl_gpi_12_params"] = float(bench.pi_model(12, True).n_parameters)
    return out


number("bl_memory_16", "bl_preisach_memory", "Preisach, 16 cells: memory length at the end of the sine")
number("bl_memory_64", "bl_preisach_memory", "Preisach, 64 cells: the same")
number("bl_gpi_12_params", "bl_preisach_memory", "fitted numbers of the benchmark's 12-play GPI")
quote(BL, "(measured: {bl_memory_16} values at 16 cells, {bl_memory_64} at 64 cells on a decaying sine)")
quote(BL, "memory length ({bl_memory_16} -> {bl_memory_64} values)")
quote(BL, "| GPI, 12 plays | {bl_gpi_12_params} |")


# ----------------------------------------------------------------------------- hemkit calibrate walk-through
_CAL_FIT = "remanence_polarization,inverse_susceptibility,coercive_mean,coercive_log_std,interaction_std"


def _cli_fit(files, *extra):
    """The least-squares part of ``hemkit calibrate FILES ...`` (hemkit.cli.calibrate), as the CLI runs it."""
    from hemkit.calibrate import fit
    from hemkit.cli import build_parser
    from hemkit.cli import calibrate as cli
    from hemkit.params import load_preset

    argv = ["calibrate", *files, "--model", "pzt_180deg_smith2005", "--inputs", "Vforce",
            "--outputs", "Charge", "--time", "Time", "--thickness", "2e-4", "--area", "1e-4",
            "--fit", _CAL_FIT, *extra]  # fmt: skip
    args = build_parser().parse_args(argv)
    cli._check_counts(args)
    preset = load_preset(args.model)
    records, _ = cli._read_records(args, False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fit(records, preset, args.fit, starts=args.starts, seed=args.seed, **cli._fit_options(args))


@group("cal_walkthrough", slow=True, how="hemkit calibrate on examples/data/pzt_disc_loop*.csv, docs' flags")
def cal_walkthrough() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from pathlib import Path

    data = Path(__file__).resolve().parents[1] / "examples" / "data"
    l1, l2 = str(data / "pzt_disc_loop1.csv"), str(data / "pzt_disc_loop2.csv")
    fast = ("--rates", "athermal", "--method", "slow_input", "--grid", "32")
    out = {}
    for key, files in (("l1", [l1]), ("l2", [l2]), ("joint", [l1, l2])):
        res = _cli_fit(files, *fast)
        g = "polarization"
        out[f"cal_{key}_rms"] = res.rmse[g]
        out[f"cal_{key}_pct"] = res.rmse_percent[g]
        out[f"cal_{key}_lag1"] = res.autocorrelation[g]
        out[f"cal_{key}_ess"] = res.effective_samples[g]
        out[f"cal_{key}_ar1"] = float(res.noise_model == "ar1")
        out[f"cal_{key}_depoled"] = float(all(s == "depoled" for s in res.initial_states.values()))
    poled = _cli_fit([l1], *fast, "--nuisance", "offset", "--initial-state", "poled")
    out["cal_l1_poled_offset_pct"] = poled.rmse_percent["polarization"]
    thermal = _cli_fit([l2], "--grid", "32")
    out["cal_l2_thermal32_pct"] = thermal.rmse_percent["polarization"]
    return out


for _key, _name in (("l1", "loop 1"), ("l2", "loop 2"), ("joint", "both jointly (one material)")):
    number(f"cal_{_key}_rms", "cal_walkthrough", f"{_name}: RMS residual [C/m^2]")
    number(f"cal_{_key}_pct", "cal_walkthrough", f"{_name}: RMS [% of the loop height]")
    number(f"cal_{_key}_lag1", "cal_walkthrough", f"{_name}: residual lag-1 autocorrelation")
    number(f"cal_{_key}_ess", "cal_walkthrough", f"{_name}: effective sample size n(1 - rho)/(1 + rho)")
number("cal_l1_poled_offset_pct", "cal_walkthrough", "loop 1, --nuisance offset --initial-state poled [%]")
number("cal_l2_thermal32_pct", "cal_walkthrough", "loop 2, thermal rates (the preset's), --grid 32 [%]")
quote(BL, "PI ({own_n_thresholds} plays), GPI, Preisach ({own_n_cells} cells, smoothness {own_smoothness}, ")
quote(BL, "The Bouc-Wen fit ends at sigma = {own_bw_sigma} and n = {own_bw_n}, its")
quote(BL, "keeps one play, r = {own_pi_r} V/m, against 1/rho = {own_bw_inv_rho} V/m")
quote(BL, "for Bouc-Wen; both {own_pi_loop1} %)")
quote(CAL, "equally well ({cal_l2_thermal32_pct} % on the second loop at 32 × 32,\nagainst {cal_l2_pct} %")
quote(CAL, "| first loop | {cal_l1_rms} | {cal_l1_pct} % | {cal_l1_lag1} | {cal_l1_ess} | white |")
quote(CAL, "| second loop | {cal_l2_rms} | {cal_l2_pct} % | {cal_l2_lag1} | {cal_l2_ess} | `AR(1)` |")
quote(
    CAL,
    "| both jointly (one material) | {cal_joint_rms} | {cal_joint_pct} % | {cal_joint_lag1} | "
    "{cal_joint_ess} | `AR(1)` | depoled |",
)
quote(CAL, "with an offset only gives {cal_l1_poled_offset_pct} % on the first loop")


@group("cal_thermal80", slow=True, how="hemkit calibrate, each loop, given only columns, thickness, area")
def cal_thermal80() -> dict[str, float]:
    """The preset's defaults (thermal rates, the preset's 80 x 80 grid) on each loop (5 min, 2 cores)."""
    from pathlib import Path

    data = Path(__file__).resolve().parents[1] / "examples" / "data"
    out = {}
    for key in ("l1", "l2"):
        loop = "1" if key == "l1" else "2"
        res = _cli_fit([str(data / f"pzt_disc_loop{loop}.csv")])
        out[f"cal_{key}_thermal80_pct"] = res.rmse_percent["polarization"]
    return out


number("cal_l1_thermal80_pct", "cal_thermal80", "loop 1, the CLI's defaults (thermal, 80 x 80) [%]")
number("cal_l2_thermal80_pct", "cal_thermal80", "loop 2, the same [%]")
quote(CAL, "the command reaches\n{cal_l1_thermal80_pct} % on the first loop and "
           "{cal_l2_thermal80_pct} % on the second")


# ----------------------------------------------------------------------------- bench_control's evaluations
@group("ctl_evaluations", slow=True, how="benchmarks/bench_control.py's 8 closed-loop runs, 80 x 80")
def ctl_evaluations() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import re

    import numpy as np

    import hemkit as hk
    from hemkit.loops.sliding_mode import build_sliding_mode_models, simulate_closed_loop

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plant, inv, rod = build_sliding_mode_models(dt=1e-4, control_every=10)  # the preset's 80 x 80
    t = 1e-4 * np.arange(5000)
    w = 20 * np.pi
    yd, dyd = 1e-4 * np.sin(w * t) + 3e-4, 1e-4 * w * np.cos(w * t)
    out = {}
    for coupling in ("implicit", "explicit"):
        for warm in ("off", "window", "centre", "secant"):
            ctrl = hk.SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.56184)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = simulate_closed_loop(plant, rod, ctrl, t, yd, reference_derivative=dyd,
                                         inverse_model=inv, coupling=coupling, warm_start=warm)  # fmt: skip
            n_upd = int(r.update.sum())
            out[f"ctl_ev_{coupling}_{warm}"] = float(r.evaluations.sum()) / n_upd
            if (coupling, warm) == ("implicit", "secant"):
                ev = float(r.evaluations.sum())
                out["ctl_bound"] = (t.size - 1 + ev + n_upd) / (t.size - 1)
                out["ctl_cycled"] = float(r.n_cycled)
                out["ctl_updates"] = float(n_upd)
                # a cycling update evaluates the plant at two levels, the others at one
                out["ctl_noncycled"] = float(n_upd - r.n_cycled)
                out["ctl_plant_evals"] = (2 * r.n_cycled + (n_upd - r.n_cycled)) / n_upd
                out["ctl_inverse_evals"] = ev / n_upd - out["ctl_plant_evals"]
                s = r.saturation_summary()
                pat = r"saturated on (\d+) of (\d+) updates in (\d+) windows \(([\d.e-]+)-([\d.e-]+) s"
                m = re.search(pat, s)
                out["ctl_sat_updates"], out["ctl_sat_windows"] = float(m.group(1)), float(m.group(3))
                out["ctl_sat_first_start"], out["ctl_sat_first_end"] = float(m.group(4)), float(m.group(5))
                out["ctl_sat_below"] = float(re.search(r"(\d+) below the reachable minimum", s).group(1))
                out["ctl_sat_strain"] = float(re.search(r"strain there >= ([\d.e-]+)", s).group(1))
                out["ctl_sat_target"] = float(re.search(r"target down to ([\d.e-]+)", s).group(1))
                field = r.field
    # the seed run's field history through the untabled preset model and the shifted-table plant
    from hemkit.models import Ferroelectric90

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        untabled = Ferroelectric90.from_preset("pzt_90deg_smith2005", dt=1e-4)
        shifted = build_sliding_mode_models(dt=1e-4, control_every=10, table="shifted")[0]
        ref = untabled.simulate(t, field, "poled").strain
        out["ctl_naive_vs_untabled"] = float(np.abs(plant.simulate(t, field, "poled").strain - ref).max())
        out["ctl_shifted_vs_untabled"] = float(np.abs(shifted.simulate(t, field, "poled").strain - ref).max())
    return out


for _c in ("implicit", "explicit"):
    for _w in ("off", "window", "centre", "secant"):
        number(f"ctl_ev_{_c}_{_w}", "ctl_evaluations", f"{_c}, warm start {_w!r}: evaluations per update")
for _k, _h in (
    ("ctl_bound", "(plant steps + evaluations + commits) / plant steps, implicit 'secant'"),
    ("ctl_cycled", "updates ending in a fixed-point cycle, implicit 'secant'"),
    ("ctl_updates", "controller updates"),
    ("ctl_noncycled", "updates that do not cycle"),
    ("ctl_plant_evals", "plant evaluations per update: (2 cycled + 1 other) / updates"),
    ("ctl_inverse_evals", "the remaining (inverse) evaluations per update"),
    ("ctl_sat_updates", "saturation_summary: updates with the inverse saturated"),
    ("ctl_sat_windows", "saturation_summary: windows"),
    ("ctl_sat_first_start", "saturation_summary: start of the first window [s]"),
    ("ctl_sat_first_end", "saturation_summary: its end [s]"),
    ("ctl_sat_below", "saturation_summary: updates below the reachable minimum"),
    ("ctl_sat_strain", "saturation_summary: strain at E = 0 (held) [-]"),
    ("ctl_sat_target", "saturation_summary: lowest target [-]"),
    ("ctl_naive_vs_untabled", "seed run's field: max |strain difference|, naive table vs untabled model"),
    ("ctl_shifted_vs_untabled", "the same for the shifted-table plant [-]"),
):
    number(_k, "ctl_evaluations", _h)
quote(C, "saturated on {ctl_sat_updates}\nof {ctl_updates} updates in {ctl_sat_windows} windows ")
quote(C, "({ctl_sat_first_start}-{ctl_sat_first_end} s, ...): the target strain was out of reach, ")
quote(C, "out of reach, {ctl_sat_below} below")
quote(C, "strain there >= {ctl_sat_strain}; target down to {ctl_sat_target})")
quote(C, "on the seed's case {ctl_cycled} of {ctl_updates} updates end in a fixed-point cycle")
quote(C, "| 'off' (cold) | {ctl_ev_implicit_off} | {ctl_ev_explicit_off} |")
quote(C, "| 'window' | {ctl_ev_implicit_window} | {ctl_ev_explicit_window} |")
quote(C, "| 'centre' (the previous default) | {ctl_ev_implicit_centre} | {ctl_ev_explicit_centre} |")
quote(C, "| 'secant' (default) | **{ctl_ev_implicit_secant}** | **{ctl_ev_explicit_secant}** |")
quote(
    C,
    "takes ({ctl_cycled} x 2 + {ctl_noncycled} x 1) / {ctl_updates} = {ctl_plant_evals} evaluations per "
    "update, the inverse {ctl_inverse_evals};",
)
quote(C, "commits) / plant steps is {ctl_bound}x.")


# ----------------------------------------------------------------------------- bench_calibrate's results
def _bench(name: str):
    """Import ``benchmarks/<name>.py`` (once; its ``from _common import ...`` on the path)."""
    return repo_module(f"benchmarks/{name}.py", folder_on_path=True)


@group("cal_bench", slow=True, how="benchmarks/bench_calibrate.py: the 4-start 48 x 48 fit, the DRAM chain")
def cal_bench() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.calibrate import fit, sample_posterior

    b = _bench("bench_calibrate")
    prob = b.athermal_problem()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r48 = fit(prob.records, b.P180, list(b.TRUTH), start=b.START, grid=48, rates="athermal",
                  method="slow_input", starts=4, seed=0)  # fmt: skip
        res = fit(prob.records, b.P180, list(b.TRUTH), start=b.START, grid=32, rates="athermal",
                  method="slow_input")  # fmt: skip
        post = sample_posterior(res, 20000, chains=1, seed=0)
    s = post.summary()
    iat = [v["iat"] for v in s.values()]
    ess = [v["ess"] for v in s.values()]
    return {
        "cb48_nfev": float(r48.nfev),
        "cb48_cost_min": float(min(r48.starts)),
        "cb48_cost_max": float(max(r48.starts)),
        "cb_dram_evals": float(post.chains[0].n_evaluations),
        "cb_iat_min": min(iat),
        "cb_iat_max": max(iat),
        "cb_ess_min": min(ess),
        "cb_ess_max": max(ess),
        "cb_rhat_max": max(v["rhat"] for v in s.values()),
    }


for _k, _h in (
    ("cb48_nfev", "4-start 48 x 48 fit: simulations"),
    ("cb48_cost_min", "its lowest final cost"),
    ("cb48_cost_max", "its highest final cost"),
    ("cb_dram_evals", "20,000-sample DRAM chain on the 32 x 32 problem: model evaluations"),
    ("cb_iat_min", "its smallest integrated autocorrelation time"),
    ("cb_iat_max", "its largest"),
    ("cb_ess_min", "its smallest ESS"),
    ("cb_ess_max", "its largest ESS"),
    ("cb_rhat_max", "its largest split R-hat"),
):
    number(_k, "cal_bench", _h)


#: bench_calibrate.py --only-validation --validation 20: experiments, fitted fraction of each record
CV_N_REP, CV_FIT_FRACTION = 20, 0.6


@group("cal_validation", slow=True, how="benchmarks/bench_calibrate.py --only-validation --validation 20")
def cal_validation() -> dict[str, float]:
    """The numbers of this group (see its ``how``): bench_calibrate.validation(20), returned."""
    import numpy as np

    from hemkit.calibrate import FitProblem, fit
    from hemkit.calibrate.lsq import jacobian

    b = _bench("bench_calibrate")
    n_rep = CV_N_REP
    names = ["remanence_polarization", "inverse_susceptibility", "coercive_mean", "coercive_log_std",
             "interaction_std"]  # fmt: skip
    opts = dict(grid=24, rates="athermal", method="slow_input")
    cover = {"white": [], "ar1": []}
    rho = []
    rng = np.random.default_rng(29)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for _ in range(n_rep):  # the loop of bench_calibrate.validation, unchanged
            full_rec = b._validation_world(rng)
            m = int(CV_FIT_FRACTION * full_rec.n_times)
            cal = full_rec.replace(inputs=full_rec.inputs[:, :m], outputs=full_rec.outputs[:, :m],
                                   timepts=full_rec.timepts[:m])  # fmt: skip
            for noise in ("white", "ar1"):
                res = fit(cal, b.P180, names, noise=noise, **opts)
                full = FitProblem(full_rec, b.P180, names, **opts)
                full = full.with_options(grid=res.problem.grid)
                z = full.z_of(res.values)
                d = np.array([s_fit.dx_dz(zf) / s_full.dx_dz(zz) for s_fit, s_full, zf, zz
                              in zip(res.problem.specs, full.specs, res.z, z, strict=True)])  # fmt: skip
                cov = res.covariance_z * np.outer(d, d)
                jac = -jacobian(full, z, np.ones(full_rec.n_times))
                var = np.einsum("ij,jk,ik->i", jac, cov, jac)
                pred = full.predict(z)
                half = 1.959964 * np.sqrt(var + res.sigma["polarization"] ** 2)
                y = full_rec.outputs[0]
                cover[noise].append(float((np.abs(y[m:] - pred[m:]) <= half[m:]).mean()))
                if noise == "ar1":
                    rho.append(res.autocorrelation["polarization"])
    return {
        "cv_white_mean": 100 * float(np.mean(cover["white"])),
        "cv_white_min": 100 * float(np.min(cover["white"])),
        "cv_ar1_mean": 100 * float(np.mean(cover["ar1"])),
        "cv_ar1_min": 100 * float(np.min(cover["ar1"])),
        "cv_rho_mean": float(np.mean(rho)),
    }


for _k, _h in (
    ("cv_white_mean", "held-out coverage of the 95 % prediction intervals, white noise, mean [%]"),
    ("cv_white_min", "the same, minimum over the 20 experiments [%]"),
    ("cv_ar1_mean", "held-out coverage, AR(1) intervals, mean [%]"),
    ("cv_ar1_min", "the same, minimum [%]"),
    ("cv_rho_mean", "mean residual lag-1 autocorrelation of the AR(1) fits"),
):
    number(_k, "cal_validation", _h)


# ----------------------------------------------------------------------------- hemkit.calibrate's constants
@group("cal_constants", slow=False, how="hemkit.calibrate's thresholds and defaults (constants, signatures)")
def cal_constants() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import importlib
    import inspect

    dram_mod = importlib.import_module("hemkit.calibrate.dram")  # the module (the package re-exports dram())
    lsq = importlib.import_module("hemkit.calibrate.lsq")
    result = importlib.import_module("hemkit.calibrate.result")
    sampler = importlib.import_module("hemkit.calibrate.sampler")

    def default(func, name):
        return float(inspect.signature(func).parameters[name].default)

    return {
        "cal_rhat_max": dram_mod.RHAT_MAX,
        "cal_ess_min": dram_mod.ESS_MIN,
        "cal_fisher_rtol": lsq.FISHER_RTOL,
        "cal_strong_corr": default(result.FitResult.strong_correlations, "threshold"),
        "cal_dr_scale": default(sampler.dram, "dr_scale"),
        "cal_level_pct": 100 * default(dram_mod.Posterior.summary, "level"),
    }


for _k, _h in (
    ("cal_rhat_max", "split R-hat above which a posterior warns"),
    ("cal_ess_min", "ESS below which a posterior warns"),
    ("cal_fisher_rtol", "eigenvalue ratio below which a direction is not identifiable"),
    ("cal_strong_corr", "strong_correlations' default |rho| threshold"),
    ("cal_dr_scale", "DRAM's default delayed-rejection scale"),
    ("cal_level_pct", "Posterior.summary's default interval level [%]"),
):
    number(_k, "cal_constants", _h)
quote(CAL, "r whose eigenvalue is below {cal_fisher_rtol} of the larg")
quote(CAL, "oorly identified** when the {cal_level_pct} % interval ")
quote(CAL, "rong_correlations()` (|ρ| > {cal_strong_corr}), shown in ")
quote(CAL, "({range_margin}× the start ")
quote(CAL, " proposal with `dr_scale` = {cal_dr_scale} times the s")
quote(CAL, "led interval (default level {cal_level_pct} %),")
quote(CAL, "a parameter with split R̂ > {cal_rhat_max} or ESS < {cal_ess_min} (Vehtari et")


# ----------------------------------------------------------------------------- the instrument files
@group("cal_data", slow=False, how="examples/make_instrument_csv.py's constants; detect_settling on loop 1")
def cal_data() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from pathlib import Path

    import numpy as np

    from hemkit.calibrate.data import detect_settling

    root = Path(__file__).resolve().parents[1] / "examples"
    mk = repo_module("examples/make_instrument_csv.py")
    volts = np.loadtxt(root / "data" / "pzt_disc_loop1.csv", delimiter=",", skiprows=1, usecols=1)
    return {
        "cal_thick_mm": 1e3 * mk.THICKNESS,
        "cal_area_cm2": 1e4 * mk.AREA,
        "cal_freq": mk.FREQ,
        "cal_vpeak": mk.V_PEAK,
        "cal_settle": float(mk.N_SETTLE),
        "cal_detected": float(detect_settling(volts[None, :])),
    }


for _k, _h in (
    ("cal_thick_mm", "the disc's thickness in make_instrument_csv.py [mm]"),
    ("cal_area_cm2", "its electrode area [cm^2]"),
    ("cal_freq", "the sweep frequency [Hz]"),
    ("cal_vpeak", "the peak voltage [V]"),
    ("cal_settle", "settling rows written before the sweep"),
    ("cal_detected", "rows detect_settling drops from pzt_disc_loop1.csv"),
):
    number(_k, "cal_data", _h)
quote(CAL, "({cal_thick_mm} mm thick, {cal_area_cm2} cm² electrodes, {cal_freq} Hz, ±{cal_vpeak} V)")
quote(CAL, "; {cal_settle} settling rows near zero volts before the sweep")
quote(CAL, "(`detect_settling`: the {cal_detected} held rows here)")
quote(CAL, "rr.py` reruns the study): **{cv_white_mean} %** (min {cv_white_min} %) with")
quote(CAL, "white-noise intervals and **{cv_ar1_mean} %** (min {cv_ar1_min} %) with `AR")
quote(CAL, "' lag-1 autocorrelation was {cv_rho_mean} on average.")


@group("cal_pv", slow=True, how="benchmarks/bench_calibrate.py's realistic P-V loop (64 x 64 truth, 16 x 16)")
def cal_pv() -> dict[str, float]:
    """The numbers of this group (see its ``how``): realistic_pv_loop's fits, returned."""
    b = _bench("bench_calibrate")  # the same data and fits as bench_calibrate.realistic_pv_loop
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rows, truth = b.realistic_pv_fits()
    out = {"pv_rms_none": rows[0][1].rmse["polarization"], "pv_rms_all": rows[-1][1].rmse["polarization"]}
    res = rows[-1][1]
    out["pv_shift"], out["pv_shift_sd"] = res.values["field_shift[pv]"], res.std["field_shift[pv]"]
    for key, name in (("offset", "offset[pv:polarization]"), ("drift", "drift[pv:polarization]"),
                      ("leak", "leakage[pv]"), ("sigma_i", "interaction_std")):  # fmt: skip
        out[f"pv_{key}"] = res.values[name]
        out[f"pv_{key}_z"] = abs(res.values[name] - truth[name]) / res.std[name]  # bias in std units
    out["pv_sigma_i_true"] = truth["interaction_std"]
    for key, name in (("offset", "offset[pv:polarization]"), ("drift", "drift[pv:polarization]"),
                      ("leak", "leakage[pv]"), ("shift", "field_shift[pv]"),
                      ("noise", "noise_std")):  # fmt: skip
        out[f"pv_true_{key}"] = truth[name]
    return out


for _k, _h in (
    ("pv_rms_none", "rms residual without nuisance terms [C/m^2]"),
    ("pv_rms_all", "rms residual with offset, drift, leakage and field shift [C/m^2]"),
    ("pv_shift", "fitted imprint [V/m]"),
    ("pv_shift_sd", "its standard deviation [V/m]"),
    ("pv_offset", "fitted offset [C/m^2]"),
    ("pv_drift", "fitted drift [C/m^2/s]"),
    ("pv_leak", "fitted leakage [S/m]"),
    ("pv_sigma_i", "fitted interaction_std [V/m]"),
    ("pv_sigma_i_true", "the preset's interaction_std (the truth) [V/m]"),
    ("pv_true_offset", "the data's charge offset [C/m^2]"),
    ("pv_true_drift", "the data's drift [C/m^2/s]"),
    ("pv_true_leak", "the data's leakage conductivity [S/m]"),
    ("pv_true_shift", "the data's imprint (field shift) [V/m]"),
    ("pv_true_noise", "the data's noise standard deviation [C/m^2]"),
    ("pv_offset_z", "|fitted - true| offset in standard deviations"),
    ("pv_drift_z", "the same for the drift"),
    ("pv_leak_z", "the same for the leakage"),
    ("pv_sigma_i_z", "the same for interaction_std"),
):
    number(_k, "cal_pv", _h)
quote(C, "offset feasible (required {feasible_required_min});")
quote(C, "so truncates E_I to ±{g90_shifted_span_kv} kV/m:")
quote(CAL, "**four starts** ({cb48_nfev} simulations; all four starts end at cost {cb48_cost_min})")
quote(
    CAL,
    "problem ({cb_dram_evals} evaluations, IAT {cb_iat_min}–{cb_iat_max}, ESS {cb_ess_min}–{cb_ess_max}, "
    "R̂ ≤ {cb_rhat_max})",
)
quote(CAL, "e terms the rms residual is {pv_rms_none} C/m²; with ")
quote(CAL, "eld shift switched on it is {pv_rms_all} C/m² (noise")
quote(
    CAL,
    "The imprint is recovered ({pv_shift} ± {pv_shift_sd} V/m) and so is the offset "
    "({pv_offset}, {pv_offset_z} standard"
)
quote(
    CAL,
    "ons from the truth); drift ({pv_drift}, {pv_drift_z} standard deviations) and "
    "leakage ({pv_leak}, {pv_leak_z})"
)
quote(
    CAL,
    "cretization error, and σ_I ({pv_sigma_i} vs {pv_sigma_i_true} V/m, "
    "{pv_sigma_i_z} standard"
)
quote(C, "switching amplitude K/b is {kb_case1_pct} % of A in case 1 and {kb_case2_pct} % in case 2")
quote(C, "Only the boundary layer in case 1 comes\n  close ({aw_case1_bl_on_pct} %).")
quote(E, "preset `pzt_180deg_smith2005`, β = {p180_beta} C/m²)")
quote(BL, "not with the relay count\n({bl_preisach_16_relays} -> {bl_preisach_64_relays}).")
quote(C, "amplitude A = {ch4_amplitude}; the max of y")
quote(C, "reference in {ch4_emax_runs} runs: at the saturated steps")
quote(C, "is not supported at {p90_prestress_mpa} MPa.")
quote(C, "the same 5000 steps and {ch4_emax_runs} e_max runs;")
quote(CAL, "sandwich is several times wider at ρ ≈ {cal_l2_lag1} (the walk-through")
quote(C, "untabled `Ferroelectric90.from_preset` model to\n{ctl_naive_vs_untabled} on the seed's run")
quote(C, "preset's model by up to {ctl_shifted_vs_untabled}, a third of a field level")
quote(E, "| {cal_level_pct} % credible intervals (posterior quantiles)")


# ----------------------------------------------------------------------------- Remark 6 (E10, E-contract-1)
@group("err_remark6", slow=True, how="one-step-ahead strain of the 90-degree PZT preset over a field sweep")
def err_remark6() -> dict[str, float]:
    """E10 (tests/test_ferro90.py's set-up) and E-contract-1 (a 32 x 32 run along 1 - cos)."""
    import numpy as np

    import hemkit as hk

    p = hk.load_preset("pzt_90deg_smith2005")
    dt = 1e-3
    # E10: 40 x 40, 257 levels on [0, 2] MV/m, from the depoled state and after a negative half cycle
    m = hk.Ferroelectric90(p.material, p.densities, hk.GridParams(40, 40), rates="activation")
    lev = np.linspace(0.0, 2e6, 257)
    dep = np.diff(m.step_outputs(lev, m.initial_state("depoled"), dt)[1])
    bad = lev[1:][dep < 0]
    t = dt * np.arange(501)
    neg = m.simulate(t, -2e6 * np.sin(np.pi * t / t[-1]), "poled").final_state
    neg_bad = np.diff(m.step_outputs(lev, neg, dt)[1]) < 0
    if not neg_bad.all():
        raise RuntimeError("E10: after the negative half cycle the strain no longer decreases everywhere")
    out = {"r6_dt_ms": 1e3 * dt, "r6_dep_lo_mv": bad.min() / 1e6, "r6_dep_hi_mv": bad.max() / 1e6,
           "r6_neg_lo_mv": lev[1:][neg_bad].min() / 1e6, "r6_neg_hi_mv": lev[1:][neg_bad].max() / 1e6}
    # E-contract-1: 201 fields on [0, 2] MV/m from each state along E = 1 MV/m (1 - cos 10 pi t),
    # depoled start, its first period (200 steps), both strain outputs
    fields = np.linspace(0.0, 2e6, 201)
    tt = dt * np.arange(201)
    u = 1e6 * (1 - np.cos(10 * np.pi * tt))
    lo, hi = np.inf, 0.0
    for strain in ("macroscopic", "mesoscopic"):
        m = hk.Ferroelectric90(p.material, p.densities, hk.GridParams(32, 32), strain=strain)
        state, worst = m.initial_state("depoled"), 0.0
        for k in range(tt.size - 1):
            d = np.diff(m.step_outputs(fields, state, dt)[1])
            if (d < 0).any():
                lo, hi = min(lo, fields[1:][d < 0].min()), max(hi, fields[1:][d < 0].max())
                worst = min(worst, float(d.min()))
            state = m.simulate(tt[k : k + 2], u[k : k + 2], initial_state=state).final_state
        out[f"c1_drop_{strain}"] = worst
    out.update({
        "c1_n_fields": float(fields.size), "c1_f_lo_mv": fields[0] / 1e6, "c1_f_hi_mv": fields[-1] / 1e6,
        "c1_steps": float(tt.size - 1), "c1_fail_lo_mv": lo / 1e6, "c1_fail_hi_mv": hi / 1e6,
    })
    return out


for _k, _w in (
    ("r6_dt_ms", "E10: the step of the one-step-ahead sweep [ms]"),
    ("r6_dep_lo_mv", "E10: smallest field where the strain decreases, depoled state [MV/m]"),
    ("r6_dep_hi_mv", "E10: largest such field [MV/m]"),
    ("r6_neg_lo_mv", "E10: smallest such field after the negative half cycle [MV/m]"),
    ("r6_neg_hi_mv", "E10: largest such field after the negative half cycle [MV/m]"),
    ("c1_drop_macroscopic", "E-contract-1: largest drop between neighbouring fields, macroscopic strain"),
    ("c1_drop_mesoscopic", "E-contract-1: the same, mesoscopic strain"),
    ("c1_n_fields", "E-contract-1: fields of the sweep"),
    ("c1_f_lo_mv", "E-contract-1: lowest field [MV/m]"),
    ("c1_f_hi_mv", "E-contract-1: highest field [MV/m]"),
    ("c1_steps", "E-contract-1: steps of the trajectory (one period)"),
    ("c1_fail_lo_mv", "E-contract-1: smallest field where the strain decreases, either strain [MV/m]"),
    ("c1_fail_hi_mv", "E-contract-1: largest such field, either strain [MV/m]"),
):
    number(_k, "err_remark6", _w)
quote(E, "(shipped PZT parameters, 40×40, ∆t = {r6_dt_ms} ms); from the depoled state it fails on "
         "E ∈ [{r6_dep_lo_mv}, ~{r6_dep_hi_mv} MV/m]; after a negative half cycle it fails on all of "
         "[{r6_neg_lo_mv}, {r6_neg_hi_mv} MV/m]")
quote(E, "(`step_outputs` over {c1_n_fields} fields in [{c1_f_lo_mv}, {c1_f_hi_mv}] MV/m, `dt = 1e-3` s)")
quote(E, "after a depoled start, its first period ({c1_steps} steps), PZT preset on a 32×32 grid: "
         "the strain\n  decreases with E on part of [{c1_fail_lo_mv}, {c1_fail_hi_mv} MV/m]")
quote(E, "(largest drop between neighbouring samples {c1_drop_macroscopic} and {c1_drop_mesoscopic})")


# ----------------------------------------------------------------------------- moving nodes: zero gradients
@group("err_fd", slow=True, how="central differences in ln F_c of the athermal slow-input model, preset grid")
def err_fd() -> dict[str, float]:
    """The errata's note on moving nodes: the output is piecewise constant in F_c (~1 s)."""
    import dataclasses

    import numpy as np

    import hemkit as hk

    p = hk.load_preset("pzt_180deg_smith2005")
    s = np.linspace(0.0, 1.0, 400)  # benchmarks/bench_calibrate.py's loop shape
    u = 1.8e6 * np.sin(4 * np.pi * s) * np.minimum(1.0, 0.3 + s)

    def output(fc):
        dens = dataclasses.replace(p.densities, coercive_mean=fc)
        m = hk.Ferroelectric180.from_preset(dataclasses.replace(p, densities=dens), rates="athermal",
                                            method="slow_input")  # fmt: skip
        return m.simulate(s, u, initial_state="depoled").polarization

    out = {"fd_samples": float(s.size)}
    fc = p.densities.coercive_mean
    for key, h in (("small", 1e-7), ("large", 1e-3)):
        d = (output(fc * math.exp(h)) - output(fc * math.exp(-h))) / (2 * h)
        out[f"fd_step_{key}"] = h
        out[f"fd_grad_{key}"] = float(np.abs(d).max())
    return out


for _k, _w in (
    ("fd_samples", "samples of the loop"),
    ("fd_step_small", "the small step in ln F_c"),
    ("fd_step_large", "the large step in ln F_c"),
    ("fd_grad_small", "largest |central difference| of P over the samples, small step [C/m^2]"),
    ("fd_grad_large", "the same, large step [C/m^2]"),
):
    number(_k, "err_fd", _w)
quote(E, "(measured on the preset's grid, athermal slow-input rule, a loop of {fd_samples} samples: the\n"
         "largest central difference d P / d ln F̄_c is {fd_grad_small} C/m² at step {fd_step_small}, "
         "rounding,\n"
         "and {fd_grad_large} C/m² at step {fd_step_large}, where nodes cross samples)")


# ----------------------------------------------------------------------------- interval coverage
_COV_NAMES = ("remanence_polarization", "inverse_susceptibility", "coercive_mean", "coercive_log_std",
              "interaction_std")  # fmt: skip
_COV_KEYS = ("pr", "eta", "fc", "sc", "si")


@group("cal_coverage", slow=True,
       how="tests/test_calibrate_bayes.py::test_posterior_coverage_full_study's study")
def cal_coverage() -> dict[str, float]:
    """60 synthetic experiments: DRAM credible and least-squares intervals on the same fits (~5 CPU-min)."""
    import numpy as np

    from hemkit.calibrate import FitProblem, Record, fit, sample_posterior

    # the test's set-up: its truth, its loop(300), 16 x 16 athermal slow-input, noise 3e-3, 3000 samples
    truth = dict(zip(_COV_NAMES, (0.3, 1.0308e7, 7.581e5, 0.3387, 1.2217e5), strict=True))
    n_samples, noise, n_rep, chain = 300, 3e-3, 60, 3000
    s = np.linspace(0.0, 1.0, n_samples)
    u = 1.8e6 * np.sin(4 * np.pi * s) * np.minimum(1.0, 0.3 + s)
    prob0 = FitProblem(Record(u, np.zeros(u.size)), "pzt_180deg_smith2005", list(_COV_NAMES), grid=16,
                       rates="athermal", method="slow_input")  # fmt: skip
    hits_b, hits_l = np.zeros(len(truth)), np.zeros(len(truth))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for k in range(n_rep):
            res = fit(prob0.with_records(prob0.synthetic_records(truth, noise, seed=500 + k)))
            summ = sample_posterior(res, chain, seed=k).summary()
            hits_b += [summ[n]["lower"] <= truth[n] <= summ[n]["upper"] for n in _COV_NAMES]
            hits_l += [res.intervals[n][0] <= truth[n] <= res.intervals[n][1] for n in _COV_NAMES]
    out = {"cov_n_rep": float(n_rep), "cov_samples": float(n_samples), "cov_noise": noise,
           "cov_chain": float(chain),
           "cov_se_pct": 100 * math.sqrt(0.95 * 0.05 / n_rep),
           "cov_dram_pooled": 100 * hits_b.sum() / hits_b.size / n_rep,
           "cov_lsq_pooled": 100 * hits_l.sum() / hits_l.size / n_rep}  # fmt: skip
    for key, b, ell in zip(_COV_KEYS, hits_b, hits_l, strict=True):
        out[f"cov_dram_{key}"] = 100 * b / n_rep
        out[f"cov_lsq_{key}"] = 100 * ell / n_rep
    return out
quote(CAL, "autocorrelation is {cal_l2_lag1} on the walk-through's second loop and {cal_joint_lag1} on "
           "both loops fitted jointly\n(the closely fitted first loop: {cal_l1_lag1})")
quote(CAL, "parameters from d = {p_pzt_90deg_smith2005_piezoelectric_constant} m/V (90° preset) to "
           "η = {p_pzt_180deg_smith2005_inverse_susceptibility} m/F (180° preset)")
quote(CAL, "plus charge offset {pv_true_offset} C/m², drift\n{pv_true_drift} C/m²/s, leakage "
           "{pv_true_leak} S/m, imprint {pv_true_shift} V/m and noise {pv_true_noise} C/m²")
quote(CAL, "drift, leakage and noise {cv_noise} C/m² (model error\ndominates); the athermal "
           "slow-input model on 24 × 24 is fitted to the first {cv_fit_pct} % of the")
quote(CAL, "Held-out coverage over the {cv_n_rep} experiments")


# ----------------------------------------------------------------------------- grid (model) error
@group("cal_grid_error", slow=True, how="bench_calibrate's athermal problem: 16 x 16 fits of finer data")
def cal_grid_error() -> dict[str, float]:
    """The Caveats' grid error and the fixed-node self-fit of sigma_c (~15 s)."""
    import numpy as np

    import hemkit as hk
    from hemkit.calibrate import Record, fit

    b = _bench("bench_calibrate")
    opts = dict(rates="athermal", method="slow_input")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # data from the 48 x 48 fitting model (noise 2e-3) fitted on 16 x 16
        prob = b.athermal_problem(1000, grid=48, noise=2e-3, seed=1)
        coarse = fit(prob.records, b.P180, list(b.TRUTH), start=b.START, grid=16, **opts)
        # sigma_c alone, started at the truth, against data simulated on the preset's moving nodes
        p = hk.load_preset(b.P180)
        u = b.loop(1000)
        m = hk.Ferroelectric180.from_preset(p, grid=hk.GridParams(16, 16), **opts)
        y = m.simulate(np.linspace(0.0, 1.0, u.size), u, initial_state="depoled").polarization
        own = fit(Record(u, y, initial_state="depoled"), b.P180, ["coercive_log_std"], grid=16, **opts)
    true_sc = p.densities.coercive_log_std
    return {
        "ge_rms": coarse.rmse["polarization"],
        "ge_noise": 2e-3,
        "ge_samples": 1000.0,
        "ge_selffit_pct": 100 * abs(own.values["coercive_log_std"] - true_sc) / true_sc,
    }


for _k, _w in (
    ("ge_rms", "rms residual of the 16 x 16 fit of 48 x 48 data [C/m^2]"),
    ("ge_noise", "the data's noise [C/m^2]"),
    ("ge_samples", "samples of bench_calibrate's loop"),
    ("ge_selffit_pct", "|fitted - true| sigma_c of the fixed-node self-fit, in % of the truth"),
):
    number(_k, "cal_grid_error", _w)
quote(CAL, "from a 48×48 model leaves an rms residual of {ge_rms} C/m² against {ge_noise} noise; the "
           "{ge_samples}-sample loop")
quote(CAL, "self-fit of σ_c, started at the truth, against data simulated on the preset's moving nodes ended "
           "{ge_selffit_pct} % off")


@group("cal_reload", slow=True, how="the walk-through's loop-1 fit (fast flags) reloaded with another method")
def cal_reload() -> dict[str, float]:
    """How far the fitted preset moves when simulated with implicit Euler instead of its slow-input rule."""
    from pathlib import Path

    import numpy as np

    import hemkit as hk

    data = Path(__file__).resolve().parents[1] / "examples" / "data"
    res = _cli_fit([str(data / "pzt_disc_loop1.csv")], "--rates", "athermal", "--method", "slow_input",
                   "--grid", "32")  # fmt: skip
    p, rec = res.preset, res.problem.records[0]
    t, u = rec.timepts, rec.inputs[0]
    y = hk.Ferroelectric180.from_preset(p).simulate(t, u, initial_state=p.initial_state).outputs[0]
    ie = hk.Ferroelectric180.from_preset(p, method="implicit_euler")
    y_ie = ie.simulate(t, u, initial_state=p.initial_state).outputs[0]
    return {"reload_ie_pct": 100 * float(np.abs(y_ie - y).max() / np.ptp(y))}


number("reload_ie_pct", "cal_reload", "max |implicit Euler - slow-input| fitted output [% of loop height]")
quote(CAL, "before, a slow-input fit was reloaded as implicit Euler, which on the walk-through's first loop\n"
           "moves the output by up to {reload_ie_pct} % of the loop height")
for _k, _w in (
    ("cov_n_rep", "synthetic experiments of the coverage study"),
    ("cov_samples", "samples of each experiment's loop"),
    ("cov_noise", "noise of the synthetic data [C/m^2]"),
    ("cov_chain", "DRAM samples per chain"),
    ("cov_se_pct", "binomial standard error of one parameter's coverage at 95 % [%]"),
    ("cov_dram_pooled", "DRAM credible intervals: pooled coverage [%]"),
    ("cov_lsq_pooled", "least-squares intervals of the same fits: pooled coverage [%]"),
):
    number(_k, "cal_coverage", _w)
for _key, _p in zip(_COV_KEYS, _COV_NAMES, strict=True):
    number(f"cov_dram_{_key}", "cal_coverage", f"DRAM credible intervals containing the true {_p} [%]")
    number(f"cov_lsq_{_key}", "cal_coverage", f"least-squares intervals containing the true {_p} [%]")
quote(
    CAL,
    "{cov_n_rep} synthetic experiments (16×16 slow-input model, {cov_samples} samples, noise {cov_noise} "
    "C/m², {cov_chain}-sample DRAM\nchains); the {cal_level_pct}% credible intervals contained the "
    "truth in {cov_dram_pr}%, {cov_dram_eta}%, {cov_dram_fc}%, {cov_dram_sc}% and {cov_dram_si}% of "
    "the\nexperiments for P_R, η, F̄_c, σ_c and σ_I (pooled {cov_dram_pooled}%; one parameter's "
    "binomial standard\nerror is {cov_se_pct}%). The least-squares (Jacobian) intervals of the same "
    "fits\ncovered the truth in {cov_lsq_pr}%, {cov_lsq_eta}%, {cov_lsq_fc}%, {cov_lsq_sc}% and "
    "{cov_lsq_si}% (pooled {cov_lsq_pooled}%).",
)


# ----------------------------------------------------------------------------- units of (6.23)
@group("err_ch6_units", slow=True, how="hemkit reproduce ch6 --fast, item fig6_1_3: fig6_summary.csv")
def err_ch6_units() -> dict[str, float]:
    """The two terms of J_var at each J_var optimum of the fast ch6 run (~30 s)."""
    import inspect

    from docs_numbers import item_csv

    from hemkit.reproduce import ch6

    rows = item_csv(lambda out: ch6.fig_6_1_2_3(out, True), "fig6_summary.csv")
    var = [float(r["norm_variance_var"]) for r in rows]
    mean = [float(r["norm_mean_var"]) for r in rows]
    weights = inspect.signature(ch6.TrackingProblem).parameters  # ch6 solves with the default c1, c2
    c1, c2 = weights["c1"].default, weights["c2"].default
    ratio = [c2 * v / (c1 * m) for v, m in zip(var, mean, strict=True)]
    return {"u623_var_min": min(var), "u623_var_max": max(var), "u623_mean_max": max(mean),
            "u623_ratio_min": min(ratio), "u623_ratio_max": max(ratio)}  # fmt: skip


for _k, _w in (
    ("u623_var_min", "||y_var|| at the J_var optimum, smallest over the three random parameters [strain^2]"),
    ("u623_var_max", "the largest [strain^2]"),
    ("u623_mean_max", "||y_avg|| at the J_var optimum, largest over the three [strain]"),
    ("u623_ratio_min", "c2 ||y_var|| / (c1 ||y_avg||), smallest"),
    ("u623_ratio_max", "the largest"),
):
    number(_k, "err_ch6_units", _w)
quote(E, "(strain², {u623_var_min} to {u623_var_max} at the optima of `hemkit reproduce ch6 --fast`) to that "
         "of a strain\n  error (up to {u623_mean_max})")
quote(E, "makes the variance term {u623_ratio_min} to {u623_ratio_max} of the mean term")
# keys of ninfra's ch3_setups (docs/_numbers.json): the set-ups of the ch3 groups those errata quote
quote(E, "relaxation happens in the first {creep_skip_ms} ms of a hold")
quote(E, "({creep_thermal_late_pct} %) of that after the first {creep_skip_ms} ms.")
quote(E, "(the seed's 257 levels, on [{seed_search_lo_mv}, {seed_search_hi_mv}] MV/m, `errtol = 0`)")
