"""The SMA groups of tools/docs_numbers.py: numbers quoted in docs/sma-model.md and docs/sma-bender.md.

Loaded by ``tools/docs_numbers.py`` (its plug-in hook); values in ``docs/_numbers_sma.json``.
Every group runs a script of ``examples/`` as documented there, so a reader can rerun it:

- ``sma_material``: ``examples/sma_material_review.py`` (40 x 40 grid, quasi-static), the NiTi
  preset's transformation temperatures, Clausius-Clapeyron slopes, heating strain rise,
  detwinning, shape-memory residual/recovery and pseudoelastic plateaus (docs/sma-model.md sec. 7);
- ``sma_coverage``: ``examples/bender_coverage_study.py`` (50 generated experiments, seeds
  100-149, Laplace), the coverage of the bender's 95 % heat-balance intervals and the z-score
  standard deviations (docs/sma-bender.md sec. 4).

    PYTHONPATH=src python tools/docs_numbers.py --groups sma_material
"""

from __future__ import annotations

from pathlib import Path

from docs_numbers import group, number, repo_module
from docs_numbers import quote as _quote

#: the bender preset's inputs, as tools/numbers_params.py names them: "{@wire_diameter*1e3}" in a
#: template below stands for "{p_niti_bender_illustrative_wire_diameter*1e3}"
_BP = "p_niti_bender_illustrative_"


_SP = "p_sma_niti_illustrative_"  # and "{%field}" for the SMA preset's fields


def quote(file: str, template: str):
    """``docs_numbers.quote`` with the two short forms ``{@field}`` and ``{%field}`` expanded."""
    return _quote(file, template.replace("{@", "{" + _BP).replace("{%", "{" + _SP))

ROOT = Path(__file__).resolve().parents[1]
MODEL, BENDER = "docs/sma-model.md", "docs/sma-bender.md"


def _example(name: str):
    """Import ``examples/<name>.py`` (once)."""
    return repo_module(f"examples/{name}.py")


# ----------------------------------------------------------------------------- the material
@group("sma_material", slow=True, how="examples/sma_material_review.py main(40): 40 x 40 grid, quasi-static")
def sma_material() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    out = _example("sma_material_review").main(40)
    # the conditions the script ran, read back from its keys (sma_rise_<MPa>, sma_pe_<K>_...)
    for k in [k for k in out if k.startswith("sma_rise_")]:
        out[f"sma_stress_{k[9:]}"] = float(k[9:])
    for t in {k.split("_")[2] for k in out if k.startswith("sma_pe_")}:
        out[f"sma_pe_temp_{t}"] = float(t)
    for k in [k for k in out if k.startswith("sma_detwin_")]:
        _, _, t, e = k.split("_")
        out[f"sma_detwin_temp_{t}"], out[f"sma_detwin_strain_{e}"] = float(t), float(e) / 10
    for k in [k for k in out if k.startswith("sma_residual_")]:
        out[f"sma_residual_peak_{k[13:]}"] = float(k[13:])
    out["sma_ms_minus_mf"] = out["sma_ms"] - out["sma_mf"]
    out["sma_reverse_range"] = out["sma_af"] - out["sma_as"]
    return out


for _key, _what in (
    ("sma_ms", "stress-free M_s (1 % martensite on cooling) [K]"),
    ("sma_mf", "stress-free M_f (99 %) [K]"),
    ("sma_as", "stress-free A_s (99 % martensite left on heating) [K]"),
    ("sma_af", "stress-free A_f (1 %) [K]"),
    ("sma_hysteresis", "thermal hysteresis of the 50 % points [K]"),
    ("sma_cc_fwd_low", "Clausius-Clapeyron slope A -> M+, 150-200 MPa [MPa/K]"),
    ("sma_cc_fwd_high", "Clausius-Clapeyron slope A -> M+, 200-300 MPa [MPa/K]"),
    ("sma_cc_rev_low", "Clausius-Clapeyron slope M+ -> A, 150-200 MPa [MPa/K]"),
    ("sma_cc_rev_high", "Clausius-Clapeyron slope M+ -> A, 200-300 MPa [MPa/K]"),
    ("sma_cc_from_latent", "s = L/(T0 eps_T) [MPa/K]"),
    ("sma_latent_j_per_g", "latent heat per mass [J/g]"),
    ("sma_residual_200", "residual strain after loading to 200 MPa at 250 K [%]"),
    ("sma_recovery_start_200", "stress-free heating: 1 % of that strain recovered at [K]"),
    ("sma_recovery_end_200", "stress-free heating: 99 % recovered at [K]"),
):
    number(_key, "sma_material", _what)
for _s in (25, 50, 100, 150, 200):
    number(f"sma_rise_{_s}", "sma_material", f"largest strain rise on isobaric heating at {_s} MPa [%]")
    number(f"sma_gain_{_s}", "sma_material", f"strain gained on cooling at {_s} MPa [%]")
for _t in (350, 370):
    for _b in ("upper", "lower"):
        for _e in ("start", "end"):
            number(f"sma_pe_{_t}_{_b}_{_e}", "sma_material", f"pseudoelastic {_t} K {_b} plateau {_e} [MPa]")
for _t in (240, 260, 280):
    for _e in (10, 25, 40):
        number(f"sma_detwin_{_t}_{_e}", "sma_material", f"detwinning stress, {_e / 10:g} % at {_t} K [MPa]")
for _s in (25, 50, 100, 150, 200, 300):
    number(f"sma_stress_{_s}", "sma_material", "stress of an isobaric run [MPa] (input)")
number("sma_gain_300", "sma_material", "strain gained on cooling at 300 MPa [%]")
for _t in (350, 370):
    number(f"sma_pe_temp_{_t}", "sma_material", "temperature of a pseudoelastic run [K] (input)")
for _t in (240, 260, 280):
    number(f"sma_detwin_temp_{_t}", "sma_material", "temperature of a detwinning run [K] (input)")
for _e in (10, 25, 40):
    number(f"sma_detwin_strain_{_e}", "sma_material", "strain level of the detwinning stresses [%] (input)")
for _pk in (200, 600):
    number(f"sma_residual_peak_{_pk}", "sma_material", "peak stress of a shape-memory run [MPa] (input)")
number("sma_ms_minus_mf", "sma_material", "M_s - M_f [K]")
number("sma_reverse_range", "sma_material", "A_f - A_s [K]")
number("sma_residual_600", "sma_material", "residual strain after loading to 600 MPa at 250 K [%]")

# ----------------------------------------------------------------------------- the bender's intervals
@group(
    "sma_coverage",
    slow=True,
    how="examples/bender_coverage_study.py main(50): seeds 100-149, 16 x 16, 100 Hz, Laplace",
)
def sma_coverage() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    res = _example("bender_coverage_study").main(50)
    out = {}
    for key in ("two", "one", "oracle"):
        for i, p in enumerate(("h", "big_h", "gamma")):
            out[f"sma_cover_{key}_{p}"] = 100.0 * float(res[key][i])
            out[f"sma_zsd_{key}_{p}"] = float(res["z_sd"][key][i])
    return out


for _k, _what in (("two", "fit_heat_balance (propagated)"), ("one", "first pass"), ("oracle", "plant's F")):
    for _p in ("h", "big_h", "gamma"):
        number(f"sma_cover_{_k}_{_p}", "sma_coverage", f"coverage of {_p}'s 95 % interval, {_what} [%]")
        number(f"sma_zsd_{_k}_{_p}", "sma_coverage", f"z-score standard deviation of {_p}, {_what} [-]")

quote(
    BENDER,
    "**47/50 = {sma_cover_two_h} %** [84, 98] | **45/50 = {sma_cover_two_big_h} %** [79, 96] | "
    "**47/50 = {sma_cover_two_gamma} %** [84, 98] | {sma_zsd_two_h} / {sma_zsd_two_big_h} / "
    "{sma_zsd_two_gamma} |",
)
quote(
    BENDER,
    "| first pass only (offset δ, F from the smoothed record) | 47/50 = {sma_cover_one_h} % [84, 98] | "
    "43/50 = {sma_cover_one_big_h} % [74, 93] | 47/50 = {sma_cover_one_gamma} % [84, 98] |",
)
quote(
    BENDER,
    "| the plant's own F (oracle) | 47/50 = {sma_cover_oracle_h} % [84, 98] | "
    "45/50 = {sma_cover_oracle_big_h} % [79, 96] | 45/50 = {sma_cover_oracle_gamma} % [79, 96] |",
)


# ----------------------------------------------------------------------------- closed forms of the presets
@group("sma_closed", slow=False, how="closed forms of the sma_niti_illustrative and bender presets (API)")
def sma_closed() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import dataclasses
    import math

    import hemkit as hk
    from hemkit.params import load_preset
    from hemkit.plants.bender_params import load_bender_preset

    m = hk.ShapeMemoryAlloy.from_preset(table=None)  # closed forms need no rate table
    mat, dens = m.material, m.densities
    wire = load_bender_preset()["raw"]["wire"]
    rho, c = wire["density"], wire["specific_heat"]
    out = {
        "sma_entropy_jump": m.entropy_jump,
        "sma_latent_volume": m.latent_heat,
        "sma_latent_per_gram": m.latent_heat / rho / 1e3,
        "sma_latent_rise": m.latent_heat / (rho * c),
        "sma_tmono_0": m.monotone_temperature_min(0.0),
        "sma_tmono_100": m.monotone_temperature_min(1e8),
    }
    # the previous preset (eps_T = 0.045, s = 7 MPa/K, T0 = 293 K): its latent heat per gram
    old = dataclasses.replace(
        mat, transformation_strain=0.045, stress_temperature_slope=7e6, reference_temperature=293.0
    )
    out.update(sma_old_eps_t=old.transformation_strain, sma_old_slope=old.stress_temperature_slope / 1e6,
               sma_old_t0=old.reference_temperature)  # fmt: skip
    out["sma_old_latent_per_gram"] = (
        old.reference_temperature * old.transformation_strain * old.stress_temperature_slope / rho / 1e3
    )
    # barrier: F_c = eps_T sigma_R, two-well curvature k = 2 sigma_R / eps_T, gamma F_c at 300 K and
    # the stress width sqrt(2 F_c / gamma) / eps_T of one layer's thermally activated switching
    sig_r, eps_t = dens.relative_stress_mean, mat.transformation_strain
    fc = eps_t * sig_r
    gam = mat.layer_volume / (1.380649e-23 * 300.0)
    out.update(sma_barrier_curvature=2 * sig_r / eps_t / 1e9, sma_gamma_fc=gam * fc,
               sma_thermal_width=math.sqrt(2 * fc / gam) / eps_t / 1e6,
               sma_gamma_temperature=300.0)  # fmt: skip
    # fully oriented martensite: (eps_T + sigma/E_M) x the grid's density mass
    mass = m.grid.weights.sum()
    for s in (100, 200, 400):
        out[f"sma_oriented_{s}"] = 100 * (eps_t + s * 1e6 / mat.martensite_modulus) * mass
        out[f"sma_oriented_stress_{s}"] = float(s)
    # single layer (sigma_R = 100 MPa, sigma_I = 0) at 340 K: athermal switching stresses, the roots of
    # c sigma^2 + kappa |sigma| = rhs with c = (1/E_M - 1/E_A)/(2 eps_T), rhs = +-sigma_R + s (T - T0)
    cq = (1 / mat.martensite_modulus - 1 / mat.austenite_modulus) / (2 * eps_t)
    temp, kappa = 340.0, 0.7
    fwd = sig_r + mat.stress_temperature_slope * (temp - mat.reference_temperature)
    back = mat.stress_temperature_slope * (temp - mat.reference_temperature) - sig_r
    for name, k in (("tension", 1.0), ("compression", kappa)):
        for branch, rhs in (("fwd", fwd), ("back", back)):
            out[f"sma_switch_{name}_{branch}"] = (-k + math.sqrt(k * k + 4 * cq * rhs)) / (2 * cq) / 1e6
    out.update(sma_switch_temperature=temp, sma_switch_kappa=kappa, sma_tmono_stress=100.0)
    out["sma_band_width"] = 2 * sig_r / mat.stress_temperature_slope  # 2 sigma_R / s [K]
    inp = load_preset("sma_niti_illustrative").input  # the tabulated temperature levels' spacing
    out["sma_level_spacing"] = (inp.temperature_max - inp.temperature_min) / (inp.n_temperature_levels - 1)
    out["sma_detwin_closed"] = mat.reorientation_ratio * sig_r / 1e6  # rho sigma_R [MPa]
    return {k: float(v) for k, v in out.items()}


for _key, _what in (
    ("sma_entropy_jump", "entropy jump eps_T s [J/(m^3 K)]"),
    ("sma_latent_volume", "latent heat T0 eps_T s [J/m^3]"),
    ("sma_latent_per_gram", "latent heat per mass with the bender preset's wire density [J/g]"),
    ("sma_latent_rise", "adiabatic rise of a complete transformation L/(rho c) [K]"),
    ("sma_tmono_0", "ShapeMemoryAlloy.monotone_temperature_min(0) [K]"),
    ("sma_tmono_100", "ShapeMemoryAlloy.monotone_temperature_min(100 MPa) [K]"),
    ("sma_tmono_stress", "its stress [MPa] (input)"),
    ("sma_old_eps_t", "the previous preset's eps_T [-] (input of the old-preset latent heat)"),
    ("sma_old_slope", "the previous preset's s [MPa/K] (input)"),
    ("sma_old_t0", "the previous preset's T0 [K] (input)"),
    ("sma_old_latent_per_gram", "the previous preset's latent heat per mass [J/g]"),
    ("sma_band_width", "thermal width of a layer's hysteresis 2 sigma_R/s [K]"),
    ("sma_level_spacing", "spacing of the preset's temperature levels [K]"),
    ("sma_detwin_closed", "detwinning stress of a median layer rho sigma_R [MPa]"),
    ("sma_barrier_curvature", "two-well curvature k = 2 sigma_R/eps_T [GPa]"),
    ("sma_gamma_fc", "gamma F_c = V eps_T sigma_R/(k_B 300 K) [-]"),
    ("sma_thermal_width", "thermal smoothing width sqrt(2 F_c/gamma)/eps_T at 300 K [MPa]"),
    ("sma_gamma_temperature", "temperature of the gamma F_c estimate [K] (input)"),
    ("sma_switch_temperature", "single-layer switching example: temperature [K] (input)"),
    ("sma_switch_kappa", "single-layer switching example: compression_strain_ratio [-] (input)"),
):
    number(_key, "sma_closed", _what)
for _s in (100, 200, 400):
    number(f"sma_oriented_{_s}", "sma_closed", f"fully oriented martensite strain at {_s} MPa [%]")
    number(f"sma_oriented_stress_{_s}", "sma_closed", "its stress [MPa] (input)")
for _n in ("tension", "compression"):
    for _b in ("fwd", "back"):
        number(f"sma_switch_{_n}_{_b}", "sma_closed", f"one layer at 340 K, {_n}, {_b} switch [MPa]")


# ----------------------------------------------------------------------------- Chapter 3 SMA items
def _ch3_item(name: str, fast: bool = False):
    """Run a Chapter 3 item (full mode unless ``fast``) into a temporary folder."""
    import tempfile
    import warnings

    from hemkit.reproduce import ch3

    tmp = Path(tempfile.mkdtemp(prefix="numbers_sma_"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return getattr(ch3, name)(tmp, fast), tmp


def _md_rows(table_md: str) -> list[list[str]]:
    """The body rows of a Markdown table as lists of cell strings."""
    lines = [ln for ln in table_md.strip().splitlines() if ln.startswith("|")][2:]
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in lines]


@group(
    "sma_rate_limited",
    slow=True,
    how="hemkit.reproduce.ch3 item sma_rate_limited, full mode (40 x 40, 200 levels, dt 0.5 s): its CSV",
)
def sma_rate_limited() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import csv

    from hemkit.reproduce import ch3_sma

    _, tmp = _ch3_item("sma_rate_limited")
    out = {}
    with open(tmp / "sma_rate_limited.csv", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            lim = row["heating / cooling limit [K/s]"]
            tag = "bis" if lim.startswith("none") else lim.split(" /")[0]
            if "ytol" in lim:  # "10 / 5, ytol 0.1 %"
                tag += "_ytol" + lim.split("ytol ")[1].split(" ")[0].replace(".", "p")
            case = f"{row['reference']}_{row['stress [MPa]']}"
            out[f"sma_rl_stress_{case}"] = float(row["stress [MPa]"])
            out[f"sma_rl_{case}_{tag}_rms"] = float(row["RMS error [%]"])
            out[f"sma_rl_{case}_{tag}_rev"] = float(row["temperature reversals"])
            out[f"sma_rl_{case}_{tag}_step"] = float(row["max step [K]"])
    for i, (up, down) in enumerate(ch3_sma.RATE_LIMITS):
        out[f"sma_rl_limit_{i}"], out[f"sma_rl_cool_{i}"] = up, down
    out["sma_rl_ytol"] = 100 * ch3_sma.DEADBANDS[1]
    out["sma_rl_dt"] = 0.5  # the item's step (t = 0.5 arange(300)), checked below
    return out


_RL_TAGS = ("bis", "1", "2", "5", "10", "20", "10_ytol0p02", "10_ytol0p1")
for _case in ("major_200", "minor_100", "minor_200"):
    for _t in _RL_TAGS:
        for _q, _u in (("rms", "RMS strain error [%]"), ("rev", "reversals"), ("step", "max step [K]")):
            number(f"sma_rl_{_case}_{_t}_{_q}", "sma_rate_limited", f"{_case}, limit {_t}: {_u}")
for _i in range(5):
    number(f"sma_rl_limit_{_i}", "sma_rate_limited", "heating limit of the study [K/s] (input, RATE_LIMITS)")
    number(f"sma_rl_cool_{_i}", "sma_rate_limited", "cooling limit of the study [K/s] (input, RATE_LIMITS)")
for _case in ("major_200", "minor_100", "minor_200"):
    number(f"sma_rl_stress_{_case}", "sma_rate_limited", "the case's stress [MPa] (input)")
number("sma_rl_ytol", "sma_rate_limited", "the larger deadband ytol [%] (input, DEADBANDS)")
number("sma_rl_dt", "sma_rate_limited", "step of the study [s] (input)")


def _fig314(fast: bool) -> dict[str, float]:
    item, _ = _ch3_item("fig_3_14_17", fast)
    out = {}
    mode = "fast" if fast else "full"
    for row in _md_rows(item.table_md):
        kind, stress = row[0], row[1]
        case = f"sma_f314_{mode}_{kind}_{stress}"
        out[f"{case}_unreach"] = float(row[3])
        out[f"{case}_flag"] = float(row[6])
        out[f"{case}_nonmono"] = float(row[7])
        out[f"{case}_rev"] = float(row[8])
        out[f"{case}_jump"] = float(row[9])
        out[f"{case}_evals"] = float(row[10])  # max evaluations per step
    for kind in ("major", "minor"):
        stresses = [float(r[1]) for r in _md_rows(item.table_md) if r[0] == kind]
        for i, st in enumerate(stresses):
            out[f"sma_f314_stress_{kind}_{i}"] = st
    rev = [v for k, v in out.items() if k.endswith("_rev")]
    jump = [v for k, v in out.items() if k.endswith("_jump")]
    out[f"sma_f314_{mode}_rev_min"], out[f"sma_f314_{mode}_rev_max"] = min(rev), max(rev)
    out[f"sma_f314_{mode}_jump_max"] = max(jump)
    out[f"sma_f314_{mode}_evals_max"] = max(v for k, v in out.items() if k.endswith("_evals"))
    return out


@group("sma_fig314", slow=True, how="hemkit.reproduce.ch3 item fig3_14_17, full mode (40 x 40): its table")
def sma_fig314() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    return _fig314(False)


@group("sma_fig314_fast", slow=True, how="hemkit.reproduce.ch3 item fig3_14_17, fast mode (12 x 12): table")
def sma_fig314_fast() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    return _fig314(True)


for _mode, _grp in (("full", "sma_fig314"), ("fast", "sma_fig314_fast")):
    for _case in ("major_100", "major_200", "major_400", "minor_100", "minor_200", "minor_300"):
        for _q, _u in (("unreach", "unreachable targets"), ("flag", "flagged infeasible"),
                       ("nonmono", "non-monotone brackets"), ("rev", "temperature reversals"),
                       ("jump", "max jump [K]")):  # fmt: skip
            number(f"sma_f314_{_mode}_{_case}_{_q}", _grp, f"fig3_14_17 {_mode}, {_case} MPa: {_u}")
    number(f"sma_f314_{_mode}_rev_min", _grp, "fewest temperature reversals of the six references")
    number(f"sma_f314_{_mode}_rev_max", _grp, "most temperature reversals of the six references")
    number(f"sma_f314_{_mode}_jump_max", _grp, "largest temperature jump of the six references [K]")
    number(f"sma_f314_{_mode}_evals_max", _grp, "most forward evaluations of one step, six references")
for _kind in ("major", "minor"):
    for _i in range(3):
        number(f"sma_f314_stress_{_kind}_{_i}", "sma_fig314", f"stress of {_kind} loop {_i} [MPa] (input)")



# ----------------------------------------------------------------------------- settings of the review script
@group("sma_review_settings", slow=False, how="examples/sma_material_review.py's module constants (inputs)")
def sma_review_settings() -> dict[str, float]:
    """The thresholds, steps and temperatures the review script measures with (inputs, read from it)."""
    rev = _example("sma_material_review")
    return {
        "sma_rev_level_start": 100 * rev.LEVEL_START,
        "sma_rev_level_end": 100 * rev.LEVEL_END,
        "sma_rev_level_mid": 100 * rev.LEVEL_MID,
        "sma_rev_recovered_start": 100 * (1 - rev.LEVEL_END),  # recovered share where 99 % remain
        "sma_rev_recovered_end": 100 * (1 - rev.LEVEL_START),
        "sma_rev_plateau_lo": 100 * rev.PLATEAU_LEVELS[0],
        "sma_rev_plateau_hi": 100 * rev.PLATEAU_LEVELS[1],
        "sma_rev_dt_min": min(rev.DT, rev.DT_ISOBARIC, rev.DT_THERMAL),
        "sma_rev_dt_max": max(rev.DT, rev.DT_ISOBARIC, rev.DT_THERMAL),
        "sma_rev_sme_temperature": rev.SME_TEMPERATURE,
    }


for _key, _what in (
    ("sma_rev_level_start", "martensite fraction defining M_s, A_f, the recovery's end [%] (input)"),
    ("sma_rev_level_end", "martensite fraction defining M_f, A_s, the recovery's start [%] (input)"),
    ("sma_rev_level_mid", "martensite fraction of the hysteresis and Clausius-Clapeyron points [%] (input)"),
    ("sma_rev_recovered_start", "recovered share of the residual strain at the recovery's start [%] (input)"),
    ("sma_rev_recovered_end", "recovered share at the recovery's end [%] (input)"),
    ("sma_rev_plateau_lo", "transformed fraction at a pseudoelastic plateau's lower end [%] (input)"),
    ("sma_rev_plateau_hi", "transformed fraction at a pseudoelastic plateau's upper end [%] (input)"),
    ("sma_rev_dt_min", "shortest step of the review's runs [s] (input)"),
    ("sma_rev_dt_max", "longest step of the review's runs [s] (input)"),
    ("sma_rev_sme_temperature", "temperature of the shape-memory load [K] (input)"),
):
    number(_key, "sma_review_settings", _what)


@group("sma_orient_closed", slow=False, how="the preset's 40 x 40 grid: smallest sigma + sigma_I at 50 MPa")
def sma_orient_closed() -> dict[str, float]:
    """Without sigma_O every layer with sigma_e = sigma + sigma_I > 0 nucleates M+: the smallest sigma_e."""
    import hemkit as hk

    m = hk.ShapeMemoryAlloy.from_preset(table=None)
    stress = 50.0  # [MPa], the review's isobaric run that the literature value is compared with
    return {"sma_orient_stress": stress,
            "sma_orient_min_se": stress + float(m.grid.interaction_nodes.min()) / 1e6}  # fmt: skip


number("sma_orient_stress", "sma_orient_closed", "stress of the orientation estimate [MPa] (input)")
number("sma_orient_min_se", "sma_orient_closed", "smallest sigma_e = sigma + sigma_I on the grid there [MPa]")


def _f314_replay(fast: bool) -> dict[str, float]:
    """Replay the bisection inverse of item fig3_14_17 step by step and look at every level.

    The model, references, times and initial state are the item's (``ch3_sma``'s own helpers);
    each accepted temperature is applied with ``model.step`` (checked against the inverse's
    outputs) and, from the state before each step, ``model.step_outputs`` evaluates the strain
    one step ahead at every level of the searched range (a different kernel from the search).
    Returns, for the 100 / 200 MPa major and the 100 MPa minor loop: at the steps flagged
    non-monotone, the largest strain *rise* between neighbouring (hotter) levels (the strain
    should not rise with T there) -- its maximum and median over those steps; at the steps
    where the infeasible flag and the static range disagree, the targets and outputs.
    """
    import warnings

    import numpy as np

    from hemkit.exceptions import HemkitWarning
    from hemkit.inverse import invert
    from hemkit.reproduce import ch3_sma

    sma, p = ch3_sma._sma_inverse_model(fast)
    tq, mat, mass = sma.temperature_levels, p.material, sma.grid.density_integral
    t = 0.5 * np.arange(300)  # the item's times
    mode = "fast" if fast else "full"
    out = {f"sma_rp_{mode}_steps": float(t.size - 1)}
    for kind, sigma in (("major", 1e8), ("major", 2e8), ("minor", 1e8)):
        if kind == "major":
            ref = ch3_sma._reference_major(t, sigma, mat, mass)
        else:
            ref = ch3_sma._reference_minor(t)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", HemkitWarning)
            inv = invert(sma, t, ref, initial_state="martensite_plus", stress=sigma)
        u_hot = np.vstack([np.full(21, sigma), np.full(21, tq.maximum)])
        hot = sma.simulate(t[:21], u_hot, "martensite_plus").strain[-1]
        top = (mat.transformation_strain + sigma / mat.martensite_modulus) * mass
        reach = (ref <= top + 1e-9) & (ref >= hot - 1e-9)  # the item's static range
        levels = tq.levels[tq.levels >= sma.monotone_range("strain", sigma)[0] - 1e-9]
        cand = np.vstack([np.full(levels.size, sigma), levels])
        state = sma.initial_state("martensite_plus")
        rises, flag_in, miss_out = [], [], []
        for k in range(1, t.size):
            y = sma.step_outputs(cand, state)[0]  # strain one step ahead at every level
            yk, state = sma.step(np.array([sigma, inv.inputs[k]]), state)
            if abs(float(np.ravel(yk)[0]) - inv.outputs[k]) > 1e-12:
                raise RuntimeError(f"replay of step {k} differs from the inverse's output")
            if inv.nonmonotone[k]:
                rises.append(max(float(np.diff(y).max()), 0.0))
            if inv.infeasible[k] and reach[k]:
                flag_in.append((k, ref[k], y[0]))  # y[0]: the coldest level, the largest strain
            if not inv.infeasible[k] and not reach[k]:
                miss_out.append((k, ref[k], inv.outputs[k]))
        case = f"sma_rp_{mode}_{kind}_{sigma / 1e6:.0f}"
        if rises:
            out[f"{case}_rise_max"], out[f"{case}_rise_median"] = max(rises), float(np.median(rises))
        out[f"{case}_flag_reachable"] = float(len(flag_in))
        out[f"{case}_unflagged_unreachable"] = float(len(miss_out))
        if flag_in:
            out[f"{case}_flag_first_step"], out[f"{case}_flag_last_step"] = flag_in[0][0], flag_in[-1][0]
            out[f"{case}_flag_target_min"] = 100 * min(r[1] for r in flag_in)
            out[f"{case}_flag_target_max"] = 100 * max(r[1] for r in flag_in)
            out[f"{case}_flag_coldest_max"] = 100 * max(r[2] for r in flag_in)
        if miss_out:
            out[f"{case}_miss_target"] = 100 * miss_out[0][1]
            out[f"{case}_miss_output"] = 100 * miss_out[0][2]
    meds = [v for k, v in out.items() if k.endswith("_rise_median")]
    out[f"sma_rp_{mode}_rise_max"] = max(v for k, v in out.items() if k.endswith("_rise_max"))
    out[f"sma_rp_{mode}_rise_median_min"], out[f"sma_rp_{mode}_rise_median_max"] = min(meds), max(meds)
    return {k: float(v) for k, v in out.items()}


@group("sma_f314_replay", slow=True,
       how="fig3_14_17's bisection inverse replayed step by step, full mode (40 x 40), every level evaluated")
def sma_f314_replay() -> dict[str, float]:
    """The numbers of this group (see its ``how`` and :func:`_f314_replay`)."""
    return _f314_replay(False)


@group("sma_f314_replay_fast", slow=True,
       how="fig3_14_17's bisection inverse replayed step by step, fast mode (12 x 12), every level evaluated")
def sma_f314_replay_fast() -> dict[str, float]:
    """The numbers of this group (see its ``how`` and :func:`_f314_replay`)."""
    return _f314_replay(True)


number("sma_rp_full_steps", "sma_f314_replay", "inverted steps of each reference (input: the item's times)")
number("sma_rp_full_rise_max", "sma_f314_replay",
       "largest strain rise between neighbouring levels at a non-monotone-flagged step, 100/200 MPa runs [-]")
number("sma_rp_full_rise_median_min", "sma_f314_replay",
       "smallest of the three runs' median rises at their non-monotone-flagged steps [-]")
number("sma_rp_full_rise_median_max", "sma_f314_replay",
       "largest of the three runs' median rises at their non-monotone-flagged steps [-]")
_FAST = "sma_rp_fast_major_"
for _key, _what in (
    ("100_flag_reachable", "100 MPa: flagged infeasible but inside the static range (steps)"),
    ("100_flag_first_step", "100 MPa: first such step (index into the item's times)"),
    ("100_flag_last_step", "100 MPa: last such step"),
    ("100_flag_target_min", "100 MPa: smallest target of those steps [%]"),
    ("100_flag_target_max", "100 MPa: largest target of those steps [%]"),
    ("100_flag_coldest_max", "100 MPa: largest strain the coldest level gives at those steps [%]"),
    ("100_unflagged_unreachable", "100 MPa: outside the static range but not flagged (steps)"),
    ("200_unflagged_unreachable", "200 MPa: outside the static range but not flagged (steps)"),
    ("200_miss_target", "200 MPa: target of the first unflagged step outside the static range [%]"),
    ("200_miss_output", "200 MPa: the inverse's output at that step [%]"),
):
    number(_FAST + _key, "sma_f314_replay_fast", "fig3_14_17 fast mode, " + _what)


# ----------------------------------------------------------------------------- the bender: preset (table 1)
@group("bender_preset", slow=False, how="presets/bender/niti_bender_illustrative.toml via hemkit.bender")
def bender_preset() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import math

    from hemkit.params import load_preset
    from hemkit.plants.bender_params import load_bender_preset

    p = load_bender_preset()
    hb, ex = p["thermal"], p["experiment"]
    m = load_preset(p["sma_preset"]).material
    out = {
        "bender_t_umax": hb.T_inf + hb.gamma * ex.current_max**2 / hb.h,
        # the wire data sheet's latent heat (Dynalloy: 5.78 cal/g) and what it would imply
        "bender_dynalloy_latent": 5.78 * 4.184,
        "bender_dynalloy_rise": 5.78 * 4.184e3 / p["raw"]["wire"]["specific_heat"],
        "bender_dynalloy_slope": 5.78 * 4.184e3 * p["raw"]["wire"]["density"] / (
            m.reference_temperature * m.transformation_strain) / 1e6,
        # tests/test_bender.py's slow coverage test: >= 27 of 30 covered; a 75 % method passes with
        # probability P(X >= 27), X ~ Binomial(30, 0.75)
        "bender_cov_test_need": 27.0,
        "bender_cov_test_n": 30.0,
        "bender_cov_test_p": 75.0,
        "bender_cov_test_pass": sum(math.comb(30, k) * 0.75**k * 0.25 ** (30 - k) for k in range(27, 31)),
        # tests/test_observer.py's plain-observer case: T_ss + L dtheta / h_bar, datasheet h_bar
        "bender_obs_test_gain": 0.5,
        "bender_obs_test_dtheta": 2.0,
        "bender_obs_test_tss": 315.0,
        "bender_obs_test_settle": 315.0 + 0.5 * 2.0 / hb.h,
    }
    return {k: float(v) for k, v in out.items()}

for _key, _what in (
    ("bender_t_umax", "steady state at u_max, T_inf + gamma u_max^2/h [K]"),
    ("bender_dynalloy_latent", "the data sheet's 5.78 cal/g in J/g"),
    ("bender_dynalloy_rise", "its adiabatic rise latent/c [K]"),
    ("bender_dynalloy_slope", "the Clausius-Clapeyron slope it implies, L rho/(T0 eps_T) [MPa/K]"),
    ("bender_cov_test_need", "the slow coverage test's required covered count (input)"),
    ("bender_cov_test_n", "its number of experiments (input)"),
    ("bender_cov_test_p", "the coverage [%] of the method it should reject (input)"),
    ("bender_cov_test_pass", "P(X >= 27), X ~ Binomial(30, 0.75) [-]"),
    ("bender_obs_test_gain", "test_observer's L [K/(s deg)] (input)"),
    ("bender_obs_test_dtheta", "test_observer's angle mismatch [deg] (input)"),
    ("bender_obs_test_tss", "test_observer's steady state [K] (input)"),
    ("bender_obs_test_settle", "T_ss + L dtheta/h_bar with the datasheet h_bar [K]"),
):
    number(_key, "bender_preset", _what)


@group("bender_range", slow=True, how="SmaBender.from_preset().angle_range() (16 x 16), wire stress there")
def bender_range() -> dict[str, float]:
    """The numbers of this group (see its ``how``); slow only for importing the plant (~2 s)."""
    from hemkit.bender import SmaBender

    b = SmaBender.from_preset()
    lo, hi = b.angle_range()  # all oriented martensite -> all austenite
    top = b.geometry.stress_at_angle(hi) / 1e6
    return {"bender_angle_min": lo, "bender_angle_max": hi, "bender_stress_top": top}


number("bender_angle_min", "bender_range", "SmaBender.angle_range() lower end [deg]")
number("bender_angle_max", "bender_range", "SmaBender.angle_range() upper end [deg]")
number("bender_stress_top", "bender_range", "wire stress at the largest angle [MPa]")


@group("bender_campaign", slow=True, how="hemkit.reproduce.ch4_bender.BENDER and refine_pi defaults")
def bender_campaign() -> dict[str, float]:
    """The numbers of this group (see its ``how``); slow only for importing the reproduction."""
    import inspect

    from hemkit.controllers import refine_pi
    from hemkit.reproduce.ch4_bender import BENDER

    pi = inspect.signature(refine_pi).parameters
    factors = pi["factors"].default
    return {
        "bender_ch4_lam": BENDER["lam"],
        "bender_ch4_eta": BENDER["eta"],
        "bender_ch4_g0": BENDER["observability_slope"],
        "bender_ch4_phi": BENDER["sliding"]["boundary_layer"],
        "bender_ch4_k_theta": BENDER["sliding"]["angle_integral"],
        "bender_ch4_step_before": BENDER["step_currents"][0],
        "bender_ch4_step_after": BENDER["step_currents"][1],
        "bender_ch4_record_current": BENDER["record_current"],
        "bender_pi_factor_step": factors[1] / factors[0],
        "bender_pi_improvement": 100 * pi["improvement"].default,
    }


for _key, _what in (
    ("lam", "campaign SMC lambda [1/s]"),
    ("eta", "campaign SMC eta [K/s]"),
    ("g0", "campaign observer fallback g_0 [deg/K]"),
    ("phi", "campaign boundary layer phi [K]"),
    ("k_theta", "campaign angle integral k_theta [1/s]"),
    ("step_before", "PI step test: current before [A]"),
    ("step_after", "PI step test: current after [A]"),
    ("record_current", "heating/cooling records' current [A]"),
):
    number(f"bender_ch4_{_key}", "bender_campaign", _what + " (input)")
number("bender_pi_factor_step", "bender_campaign", "refine_pi's default factor step [-] (input)")
number("bender_pi_improvement", "bender_campaign", "refine_pi's default required improvement [%] (input)")


# ----------------------------------------------------------------------------- the bender: examples
_SMC_REFS = {"15 deg": "c15", "30 deg": "c30", "45 deg": "c45",
             "0.1 Hz sine": "sine1", "0.2 Hz sine": "sine2", "0.1 Hz square": "square"}  # fmt: skip
_SMC_VARIANTS = {"seed SMC": "seed", "sliding": "sliding", "sliding+g0": "g0"}


@group("bender_smc", slow=True, how="examples/bender_smc_sliding.py main(): seed 1, 16 x 16, SMC at 25 Hz")
def bender_smc() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    res = _example("bender_smc_sliding").main()
    out = {}
    for (ref, var), (changes, samples, err, jump) in res.items():
        out[f"bender_smc_ref_{_SMC_REFS[ref]}"] = float(ref.split(" ")[0])  # the angle or frequency run
        tag = f"bender_smc_{_SMC_REFS[ref]}_{_SMC_VARIANTS[var]}"
        out[f"{tag}_changes"], out[f"{tag}_err"], out[f"{tag}_jump"] = changes, err, jump
        out["bender_smc_samples"] = samples
    sliding = [out[f"bender_smc_{r}_{v}_changes"] for r in ("c15", "c30", "c45", "sine1", "sine2")
               for v in ("sliding", "g0")]  # fmt: skip
    square = [out[f"bender_smc_square_{v}_changes"] for v in ("sliding", "g0")]
    seed = [out[f"bender_smc_{r}_seed_changes"] for r in _SMC_REFS.values()]
    const = [abs(out[f"bender_smc_{r}_{v}_err"]) for r in ("c15", "c30", "c45") for v in ("sliding", "g0")]
    g0 = [out[f"bender_smc_{r}_g0_changes"] for r in ("c15", "c30", "c45")]
    seed_err = [out[f"bender_smc_{r}_seed_err"] for r in ("c15", "c30", "c45")]
    jumps = [out[f"bender_smc_{r}_{v}_jump"] for r in _SMC_REFS.values() for v in ("sliding", "g0")]
    seed_jumps = [out[f"bender_smc_{r}_seed_jump"] for r in _SMC_REFS.values()]
    drops = [100 * (1 - out[f"bender_smc_{r}_{v}_err"] / out[f"bender_smc_{r}_seed_err"])
             for r in ("sine1", "sine2") for v in ("sliding", "g0")]  # fmt: skip
    out.update(
        bender_smc_sliding_changes_min=min(sliding), bender_smc_sliding_changes_max=max(sliding),
        bender_smc_square_changes_min=min(square), bender_smc_square_changes_max=max(square),
        bender_smc_seed_changes_min=min(seed), bender_smc_seed_changes_max=max(seed),
        bender_smc_const_err_max=max(const),
        bender_smc_g0_changes_min=min(g0), bender_smc_g0_changes_max=max(g0),
        bender_smc_seed_err_least=max(seed_err), bender_smc_seed_err_most=min(seed_err),
        bender_smc_jump_max=max(jumps), bender_smc_seed_jump_min=min(seed_jumps),
        bender_smc_seed_jump_max=max(seed_jumps),
        bender_smc_drop_min=min(drops), bender_smc_drop_max=max(drops),
    )  # fmt: skip
    return {k: float(v) for k, v in out.items()}


for _r in _SMC_REFS.values():
    number(f"bender_smc_ref_{_r}", "bender_smc", "the reference's angle [deg] or frequency [Hz] (input)")
    for _v in _SMC_VARIANTS.values():
        for _q, _u in (("changes", "sign changes of s"), ("err", "steady-state or RMS error [deg]"),
                       ("jump", "largest |T_d step| [K]")):  # fmt: skip
            number(f"bender_smc_{_r}_{_v}_{_q}", "bender_smc", f"{_r}, {_v}: {_u}")
for _key, _what in (
    ("samples", "controller samples per 30 s run"),
    ("sliding_changes_min", "fewest sign changes with the sliding options (not the square wave)"),
    ("sliding_changes_max", "most sign changes with the sliding options"),
    ("square_changes_min", "fewest sign changes with the sliding options, square wave"),
    ("square_changes_max", "most sign changes with the sliding options, square wave"),
    ("seed_changes_min", "fewest sign changes, seed law"),
    ("seed_changes_max", "most sign changes, seed law"),
    ("const_err_max", "largest |steady-state error| with the sliding options [deg]"),
    ("g0_changes_min", "fewest sign changes, sliding + g0, constant references"),
    ("g0_changes_max", "most sign changes, sliding + g0, constant references"),
    ("seed_err_least", "seed law's steady-state error closest to 0 [deg]"),
    ("seed_err_most", "seed law's most negative steady-state error [deg]"),
    ("jump_max", "largest T_d step with the sliding options [K]"),
    ("seed_jump_min", "smallest of the seed law's largest T_d steps [K]"),
    ("seed_jump_max", "largest T_d step of the seed law [K]"),
    ("drop_min", "smallest drop of the sine RMS error against the seed law [%]"),
    ("drop_max", "largest drop of the sine RMS error against the seed law [%]"),
):
    number(f"bender_smc_{_key}", "bender_smc", _what)


@group("bender_observer", slow=True, how="examples/bender_observer_band.py main(): seed 1, 0.32 -> 0.30 A")
def bender_observer() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import inspect

    mod = _example("bender_observer_band")
    res = mod.main()
    args = inspect.signature(mod.main).parameters  # the run's currents: main's defaults
    return {
        "bender_obs_u_hi": args["u_hi"].default,
        "bender_obs_u_lo": args["u_lo"].default,
        "bender_obs_gain": res["gain"],
        "bender_obs_plain_t": res["plain"]["temperature"],
        "bender_obs_plain_angle": res["plain"]["angle"],
        "bender_obs_plain_ldh": res["plain"]["l_dtheta_over_h"],
        "bender_obs_weighted_t": res["weighted"]["temperature"],
        "bender_obs_weighted_angle": res["weighted"]["angle"],
        "bender_obs_hb_offset": res["hb_offset"],
    }


@group("bender_observer_alt", slow=True, how="examples/bender_observer_band.py main(0.1, 0.34, 0.29)")
def bender_observer_alt() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    u_hi, u_lo = 0.34, 0.29
    res = _example("bender_observer_band").main(0.1, u_hi, u_lo)
    return {
        "bender_obs_alt_u_hi": u_hi,
        "bender_obs_alt_u_lo": u_lo,
        "bender_obs_alt_plain_t": res["plain"]["temperature"],
        "bender_obs_alt_plain_angle": res["plain"]["angle"],
        "bender_obs_alt_weighted_t": res["weighted"]["temperature"],
        "bender_obs_alt_weighted_angle": res["weighted"]["angle"],
    }


number("bender_obs_alt_u_hi", "bender_observer_alt", "the run's first current [A] (input)")
number("bender_obs_alt_u_lo", "bender_observer_alt", "the run's second current [A] (input)")
number("bender_obs_u_hi", "bender_observer", "the run's first current [A] (input)")
number("bender_obs_u_lo", "bender_observer", "the run's second current [A] (input)")
number("bender_obs_alt_plain_t", "bender_observer_alt", "0.34 -> 0.29 A: plain observer, settled T_o - T [K]")
number("bender_obs_alt_plain_angle", "bender_observer_alt", "0.34 -> 0.29 A: plain, theta_o - theta [deg]")
number("bender_obs_alt_weighted_t", "bender_observer_alt", "0.34 -> 0.29 A: weighted, settled T_o - T [K]")
number("bender_obs_alt_weighted_angle", "bender_observer_alt", "0.34 -> 0.29 A: weighted, angle offset [deg]")
for _key, _what in (
    ("gain", "observer gain L at 25 Hz [K/(s deg)]"),
    ("plain_t", "plain observer, settled T_o - T [K]"),
    ("plain_angle", "plain observer, settled theta_o - theta [deg]"),
    ("plain_ldh", "plain observer, L (theta - theta_o)/h_bar [K]"),
    ("weighted_t", "weighted observer, settled T_o - T [K]"),
    ("weighted_angle", "weighted observer, settled theta_o - theta [deg]"),
    ("hb_offset", "heat-balance offset gamma_bar u^2/h_bar - gamma u^2/h [K]"),
):
    number(f"bender_obs_{_key}", "bender_observer", _what)


# ----------------------------------------------------------------------------- quotes in docs/sma-model.md
quote(
    MODEL,
    "- stress-free M_s {sma_ms} K, M_f {sma_mf} K, A_s {sma_as} K, A_f {sma_af} K\n  "
    "({sma_rev_level_start} % / "
    "{sma_rev_level_end} %); thermal hysteresis of the {sma_rev_level_mid} % points {sma_hysteresis} K",
)
quote(MODEL, "without the $±σ_I/s$ spread the M± layers\n  had: A_f − A_s = {sma_reverse_range} K;")
quote(
    MODEL,
    "the largest strain *rise* is {sma_rise_25} / {sma_rise_50} /\n  {sma_rise_100} / {sma_rise_150} / "
    "{sma_rise_200} % at {sma_stress_25} / {sma_stress_50} / {sma_stress_100} / {sma_stress_150} / "
    "{sma_stress_200} MPa;",
)
quote(
    MODEL,
    "the strain gained on cooling is {sma_gain_25} / {sma_gain_50} / {sma_gain_100} / {sma_gain_150} / "
    "{sma_gain_200}\n  / {sma_gain_300} % (also at {sma_stress_300} MPa)",
)
quote(
    MODEL,
    "{sma_rev_level_mid} %-point slopes {sma_cc_fwd_low} / {sma_cc_fwd_high} MPa/K forward (A → M+) and "
    "{sma_cc_rev_low} / "
    "{sma_cc_rev_high}\n  MPa/K reverse over {sma_stress_150}–{sma_stress_200} / {sma_stress_200}–"
    "{sma_stress_300} MPa",
)
quote(MODEL, "$s = L/(T_0 ε_T)$ = {sma_cc_from_latent} MPa/K from the latent heat {sma_latent_j_per_g} J/g")
quote(
    MODEL,
    "- pseudoelastic at {sma_pe_temp_350} K: upper plateau "
    "{sma_pe_350_upper_start}–{sma_pe_350_upper_end} MPa "
    "({sma_rev_plateau_lo}–{sma_rev_plateau_hi} % transformed), "
    "lower {sma_pe_350_lower_start}–{sma_pe_350_lower_end} MPa,\n  closes with zero "
    "residual; at {sma_pe_temp_370} K: {sma_pe_370_upper_start}–{sma_pe_370_upper_end} / "
    "{sma_pe_370_lower_start}–{sma_pe_370_lower_end} MPa",
)
quote(
    MODEL,
    "- below M_f, detwinning: strain {sma_detwin_strain_10} / {sma_detwin_strain_25} / "
    "{sma_detwin_strain_40} % "
    "at {sma_detwin_240_10} / {sma_detwin_240_25} / "
    "{sma_detwin_240_40} MPa at {sma_detwin_temp_240} K,\n  {sma_detwin_260_10} / {sma_detwin_260_25} / "
    "{sma_detwin_260_40} MPa "
    "at {sma_detwin_temp_260} K and {sma_detwin_280_10} / {sma_detwin_280_25} / "
    "{sma_detwin_280_40} MPa at {sma_detwin_temp_280} K;\n  "
    "{sma_residual_200} % residual strain after loading to {sma_residual_peak_200} MPa at "
    "{sma_rev_sme_temperature} K ({sma_residual_600} % after "
    "{sma_residual_peak_600} MPa),\n  recovered on stress-free heating between "
    "{sma_recovery_start_200} K ({sma_rev_recovered_start} %) and "
    "{sma_recovery_end_200} K ({sma_rev_recovered_end} %).",
)
quote(
    MODEL,
    "(so σ_O = {%orientation_stress*1e-6} MPa still gives {sma_gain_50} % at {sma_stress_50} MPa and "
    "{sma_gain_150} % at",
)
quote(MODEL, "{sma_stress_150} MPa, a\nstress-dependent")
quote(MODEL, "narrow transformation ranges (M_s − M_f ≈ {sma_ms_minus_mf} K)")
quote(MODEL, "puts the stress-free A_f near {sma_af} K")

# the closed forms (sma_closed)
quote(
    MODEL,
    "The preset gives\nΔs = {sma_entropy_jump} J/(m³ K) and L = {sma_latent_volume} J/m³ = "
    "{sma_latent_per_gram} "
    "J/g with NiTi's {@density} kg/m³",
)
quote(
    MODEL,
    "The previous preset ($ε_T$ = {sma_old_eps_t}, s = {sma_old_slope} MPa/K, $T_0$ = {sma_old_t0} K) gave "
    "{sma_old_latent_per_gram} J/g.",
)
quote(MODEL, "(≈ {sma_barrier_curvature} GPa for σ_R = {%relative_stress_mean*1e-6} MPa)")
quote(MODEL, "(γF_c ≈ {sma_gamma_fc}) the")
quote(
    MODEL,
    "γF_c ≈ {sma_gamma_fc} at {sma_gamma_temperature} K: thermal\nactivation only smooths each layer's "
    "switching over ~{sma_thermal_width} MPa",
)
quote(
    MODEL,
    "gives $(ε_T + σ/E_M)$ × mass: {sma_oriented_100} % at\n{sma_oriented_stress_100} MPa, "
    "{sma_oriented_200} % "
    "at {sma_oriented_stress_200} MPa, {sma_oriented_400} % at {sma_oriented_stress_400} MPa "
    "with the preset.",
)
quote(MODEL, "{sma_tmono_0} K at zero stress, {sma_tmono_100} K from {sma_tmono_stress} MPa up with the")
quote(
    MODEL,
    "heat over ρc: {sma_latent_volume} / ({@density} × {@specific_heat}) = "
    "{sma_latent_rise} K "
    "for the preset.",
)
quote(
    MODEL,
    "at {sma_switch_temperature} K with κ = {sma_switch_kappa} switches at the hand-computed "
    "{sma_switch_compression_fwd} / {sma_switch_compression_back} MPa in compression (tension\nunchanged at "
    "{sma_switch_tension_fwd} / {sma_switch_tension_back} MPa)",
)
quote(MODEL, "the four-phase reference with κ = {sma_switch_kappa} in compression.")
quote(MODEL, "the {sma_oriented_100} % ceiling")

# the Chapter 3 items (sma_rate_limited, sma_fig314, sma_fig314_fast)
quote(
    MODEL,
    "Fig. 3.14–3.17 references it commands {sma_f314_full_rev_min}–{sma_f314_full_rev_max} temperature "
    "reversals in {sma_rp_full_steps} steps and single\nsteps of up to {sma_f314_full_jump_max} K (`hemkit "
    "reproduce ch3` full "
    "mode, table of item fig3_14_17: {sma_f314_full_major_100_rev} reversals and\n"
    "{sma_f314_full_major_100_jump} K at {sma_f314_stress_major_0} MPa on the major loop).",
)
quote(
    MODEL,
    "grid, {%n_temperature_levels} levels, dt = {sma_rl_dt} s, cooling limit half the heating limit):\n\n"
    "| reference | bisection (no limit) | {sma_rl_limit_0} K/s | {sma_rl_limit_1} K/s | "
    "{sma_rl_limit_2} K/s | "
    "{sma_rl_limit_3} K/s | {sma_rl_limit_4} K/s |",
)
for _c, _label in (("minor_100", "minor loop {sma_rl_stress_minor_100} MPa"),
                   ("major_200", "major loop {sma_rl_stress_major_200} MPa")):
    quote(
        MODEL,
        f"| {_label}: RMS error [%] | "
        + " | ".join(f"{{sma_rl_{_c}_{t}_rms}}" for t in _RL_TAGS[:6])
        + " |\n| reversals | "
        + " | ".join(f"{{sma_rl_{_c}_{t}_rev}}" for t in _RL_TAGS[:6])
        + " |",
    )
quote(
    MODEL,
    "The largest temperature step is then r_heat dt ({sma_rl_major_200_1_step}–{sma_rl_major_200_20_step} K) "
    "instead of {sma_rl_minor_100_bis_step}–{sma_rl_major_200_bis_step} K.",
)
quote(
    MODEL,
    "halves them at {sma_rl_limit_3} / {sma_rl_cool_3} K/s: {sma_rl_minor_100_10_rev} → "
    "{sma_rl_minor_100_10_ytol0p1_rev} reversals on the\n{sma_rl_stress_minor_100} MPa minor loop "
    "with RMS error "
    "{sma_rl_minor_100_10_rms} → {sma_rl_minor_100_10_ytol0p1_rms} % (ytol = {sma_rl_ytol} %;",
)
quote(
    MODEL,
    "band), {sma_rl_major_200_10_rev} → {sma_rl_major_200_10_ytol0p1_rev} with {sma_rl_major_200_10_rms} → "
    "{sma_rl_major_200_10_ytol0p1_rms} % on the {sma_rl_stress_major_200} MPa major loop (same item). Figs. "
    "3.16–3.17 now show this "
    "inverse at {sma_rl_limit_2} / {sma_rl_cool_2} K/s",
)
quote(
    MODEL,
    "so the counts ({sma_f314_full_major_100_nonmono} / {sma_f314_full_major_200_nonmono} / "
    "{sma_f314_full_minor_100_nonmono} on the {sma_f314_stress_major_0} MPa major, "
    "{sma_f314_stress_major_1} MPa\nmajor and "
    "{sma_f314_stress_minor_0} MPa minor loops) did not "
    "fall;",
)
quote(
    MODEL,
    "the flagged counts are\n{sma_f314_full_major_100_flag} / {sma_f314_full_major_200_flag} / "
    "{sma_f314_full_major_400_flag} against {sma_f314_full_major_100_unreach} / "
    "{sma_f314_full_major_200_unreach} / {sma_f314_full_major_400_unreach} targets outside",
)
quote(
    MODEL,
    "({sma_f314_stress_major_0} / {sma_f314_stress_major_1} / {sma_f314_stress_major_2} MPa "
    "major loops; minor loops "
    "{sma_f314_full_minor_100_flag} / {sma_f314_full_minor_200_flag} / "
    "{sma_f314_full_minor_300_flag} flagged",
)
quote(
    MODEL,
    "In the fast mode (12×12 grid) they are {sma_f314_fast_major_100_flag} / "
    "{sma_f314_fast_major_200_flag} / "
    "{sma_f314_fast_major_400_flag} against {sma_f314_fast_major_100_unreach} / "
    "{sma_f314_fast_major_200_unreach} / {sma_f314_fast_major_400_unreach}.",
)


# ----------------------------------------------------------------------------- quotes in docs/sma-bender.md
quote(BENDER, "`SmaBender.angle_range()` (all oriented martensite → all austenite), {bender_angle_min}°–"
              "{bender_angle_max}° on the")  # fmt: skip
quote(
    BENDER,
    "| strip | spring steel $E_b$ = {@beam_modulus*1e-9} GPa, {@beam_width*1e3} mm × "
    "{@beam_thickness*1e3} mm"
    " × {@beam_length*1e3} mm |",
)
quote(BENDER, "| wire | D = {@wire_diameter*1e3} mm at d = {@wire_offset*1e3} mm |")
quote(BENDER, "| bias stress σ_b | {@bias_stress*1e-6} MPa at $θ = 0$ |")
quote(BENDER, "| ε₀ | {@zero_angle_strain} $= σ_b/E_M + ε_T$ |")
quote(
    BENDER,
    "| → k, L/d | {@stress_stiffness*1e-9} GPa, {@lever} | $E_b I/(A_w d^2)$; stress {@bias_stress*1e-6} → "
    "{bender_stress_top} MPa over $θ = 0$ → {bender_angle_max}° |",
)
quote(BENDER, "| ρ, c | {@density} kg/m³, {@specific_heat} J/(kg K) |")
quote(BENDER, "| latent heat | {sma_latent_per_gram} J/g |")
quote(BENDER, "| resistivity | {@resistivity*1e8} µΩ cm |")
quote(BENDER, "| film coefficient h_c | {@film_coefficient} W/(m² K) |")
quote(BENDER, "for a {@wire_diameter*1e3} mm cylinder")
quote(BENDER, "| → h, H, γ | {@thermal_h} 1/s, {@thermal_H} K, {@thermal_gamma} K/(A² s) |")
quote(BENDER, "| T∞ | {@ambient_temperature} K | lab |")
quote(
    BENDER,
    "| sample rate, u_max | {@sample_rate} Hz, {@current_max} A | steady state at u_max: $T_∞ + "
    "γu_\\max^2/h$ ≈ "
    "{bender_t_umax} K |",
)
quote(BENDER, "| sensor noise | {@angle_noise_std}° on θ, {@temperature_noise_std} K on the thermocouple |")
quote(
    BENDER,
    "| true-plant spread | h ±{@relative_std_h*100} %, H ±{@relative_std_H*100} %, γ "
    "±{@relative_std_gamma*100} % "
    "(1σ, clipped at "
    "3σ), T0 + {@reference_temperature_error} K |",
)
quote(
    BENDER,
    "(`tests/test_observer.py`): with L = {bender_obs_test_gain} K/(s °) and Δθ = {bender_obs_test_dtheta}° "
    "at T_ss = {bender_obs_test_tss} K the plain observer",
)
quote(BENDER, "+ LΔθ/\\bar h$ = {bender_obs_test_settle} K (the datasheet h̄)",
)
quote(
    BENDER,
    "campaign's L = {bender_obs_gain} K/(s °), Laplace posterior means as nominal; open loop "
    "{bender_obs_u_hi} A "
    "for 20 s, then\n{bender_obs_u_lo} A,",
)
quote(
    BENDER,
    "$T_o − T$ = {bender_obs_plain_t} K ($LΔθ/\\bar h$ = {bender_obs_plain_ldh} K with $θ_o − θ$ = "
    "{bender_obs_plain_angle}°), weighted {bender_obs_weighted_t} K (= the\nheat-balance offset "
    "$\\bar γ u^2/\\bar h − γu^2/h$ = {bender_obs_hb_offset} K of the posterior means). With "
    "{bender_obs_alt_u_hi} → {bender_obs_alt_u_lo} A\n"
    "(`main(0.1, 0.34, 0.29)`): {bender_obs_alt_plain_t} K → {bender_obs_alt_weighted_t} K\n"
    "($θ_o − θ$ = {bender_obs_alt_plain_angle}°). The angle mismatch itself is unchanged by the fallback "
    "({bender_obs_plain_angle}° → {bender_obs_weighted_angle}°;\n{bender_obs_alt_plain_angle}° → "
    "{bender_obs_alt_weighted_angle}° at {bender_obs_alt_u_hi} → {bender_obs_alt_u_lo} A)",
)
_SMC_ROWS = []
for _r, _label in (("c15", "{bender_smc_ref_c15}°"), ("c30", "{bender_smc_ref_c30}°"),
                  ("c45", "{bender_smc_ref_c45}°"), ("sine1", "{bender_smc_ref_sine1} Hz sine (RMS)"),
                  ("sine2", "{bender_smc_ref_sine2} Hz sine (RMS)"),
                  ("square", "{bender_smc_ref_square} Hz square (RMS)")):  # fmt: skip
    _SMC_ROWS.append(f"| {_label} | " + " | ".join(
        f"{{bender_smc_{_r}_{v}_changes}} / {{bender_smc_{_r}_{v}_err}} / {{bender_smc_{_r}_{v}_jump}}"
        for v in ("seed", "sliding", "g0")) + " |")  # fmt: skip
# one template for the table: its rows alike, a row alone would match three times
quote(BENDER, "| sliding | sliding + g₀ |\n|---|---|---|---|\n" + "\n".join(_SMC_ROWS))
quote(
    BENDER,
    "s never changes sign in\n{bender_smc_samples} controller samples and the angle settles "
    "{bender_smc_c15_seed_err*-1}°, {bender_smc_c30_seed_err*-1}°, {bender_smc_c45_seed_err*-1}° *below* "
    "{bender_smc_ref_c15}°, {bender_smc_ref_c30}°, {bender_smc_ref_c45}°.",
)
quote(BENDER, "jumps by up to {bender_smc_seed_jump_min}–{bender_smc_seed_jump_max} K in one step when the")
quote(
    BENDER,
    "So s crosses zero ({bender_smc_sliding_changes_min}–{bender_smc_sliding_changes_max} "
    "times per 30 s with "
    "the sliding options, {bender_smc_square_changes_min}–{bender_smc_square_changes_max} on the square wave,"
    "\nagainst {bender_smc_seed_changes_min}–{bender_smc_seed_changes_max} for the seed's law), the "
    "steady-state error is ≤ {bender_smc_const_err_max}° on every constant reference",
)
quote(
    BENDER,
    "seed law {bender_smc_seed_err_least}° to {bender_smc_seed_err_most}°), the T_d steps are "
    "bounded by the\n"
    "rates (≤ {bender_smc_jump_max} K per 40 ms step instead of {bender_smc_seed_jump_min}–"
    "{bender_smc_seed_jump_max} K), and the sine RMS errors drop by "
    "{bender_smc_drop_min}–{bender_smc_drop_max} %",
)
quote(
    BENDER,
    "The observer fallback (g₀) costs the sines little:\n{bender_smc_sine1_g0_changes} and "
    "{bender_smc_sine2_g0_changes} sign changes and {bender_smc_sine1_g0_err}° "
    "({bender_smc_sine1_sliding_err}° "
    "without it). On the square wave the sliding law without\ng₀ is better than the seed's in this run "
    "({bender_smc_square_sliding_err} vs {bender_smc_square_seed_err}°)",
)


@group("bender_fair", slow=True, how="examples/bender_fair_comparison.py main(): seed 1, 48 x 48 plant")
def bender_fair() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    mod = _example("bender_fair_comparison")
    res = mod.main()
    out = {f"bender_fair_factor_{i}": f for i, f in enumerate(mod.FACTORS)}
    for name in ("PI", "SMC"):
        for i, e in enumerate(res["train"][name]):
            out[f"bender_fair_train_{name.lower()}_{i}"] = e
        out[f"bender_fair_best_{name.lower()}"] = res["best"][name]
    tags = {"0.1 Hz sine": "sine1", "0.2 Hz sine": "sine2", "0.1 Hz square": "square"}
    for (ref, name), m in res["test"].items():
        tag = f"bender_fair_{tags[ref]}_{name.lower()}"
        out[f"{tag}_rms"], out[f"{tag}_max"] = m.rms_error, m.max_error
        out[f"{tag}_chatter"] = m.current_chatter
        if m.overshoot_down.size:
            out[f"{tag}_over"] = float(m.overshoot_down.mean())
    o = out  # the comparisons the text draws
    o["bender_fair_over_gain"] = o["bender_fair_square_pi_over"] - o["bender_fair_square_smc_over"]
    for c in ("pi", "smc"):
        o[f"bender_fair_ratio_{c}"] = o[f"bender_fair_sine2_{c}_rms"] / o[f"bender_fair_sine1_{c}_rms"]
        o[f"bender_fair_rise_{c}"] = o[f"bender_fair_sine2_{c}_rms"] - o[f"bender_fair_sine1_{c}_rms"]
        ch = [o[f"bender_fair_{r}_{c}_chatter"] for r in tags.values()]
        o[f"bender_fair_chatter_{c}_min"], o[f"bender_fair_chatter_{c}_max"] = min(ch), max(ch)
    return {k: float(v) for k, v in out.items()}


for _i in range(6):
    number(f"bender_fair_factor_{_i}", "bender_fair", "gain multiplier (input, FACTORS)")
    for _c in ("pi", "smc"):
        number(f"bender_fair_train_{_c}_{_i}", "bender_fair", f"{_c}: training RMS error [deg]")
for _c in ("pi", "smc"):
    number(f"bender_fair_best_{_c}", "bender_fair", f"{_c}: chosen factor [-]")
    for _r in ("sine1", "sine2", "square"):
        for _q, _u in (("rms", "RMS error [deg]"), ("max", "max error [deg]"), ("chatter", "chatter [A]")):
            number(f"bender_fair_{_r}_{_c}_{_q}", "bender_fair", f"{_r}, {_c}: {_u}")
    number(f"bender_fair_square_{_c}_over", "bender_fair", f"square, {_c}: mean overshoot below 10 deg [deg]")
    number(f"bender_fair_ratio_{_c}", "bender_fair", f"{_c}: RMS error 0.2 Hz / 0.1 Hz sine [-]")
    number(f"bender_fair_rise_{_c}", "bender_fair", f"{_c}: RMS error 0.2 Hz - 0.1 Hz sine [deg]")
    number(f"bender_fair_chatter_{_c}_min", "bender_fair", f"{_c}: least chatter of the three references [A]")
    number(f"bender_fair_chatter_{_c}_max", "bender_fair", f"{_c}: most chatter of the three references [A]")
number("bender_fair_over_gain", "bender_fair", "PI minus SMC overshoot on the square wave [deg]")

quote(
    BENDER,
    "multiplier from the same grid ×{bender_fair_factor_0}, {bender_fair_factor_1}, {bender_fair_factor_2}, "
    "{bender_fair_factor_3}, {bender_fair_factor_4}, {bender_fair_factor_5} (PI: k_p and k_i;",
)
quote(
    BENDER,
    "Training RMS error [°] per factor: PI {bender_fair_train_pi_0}, {bender_fair_train_pi_1}, "
    "{bender_fair_train_pi_2}, {bender_fair_train_pi_3}, **{bender_fair_train_pi_4}**,\n"
    "{bender_fair_train_pi_5} (×{bender_fair_best_pi} chosen, an interior optimum); SMC "
    "{bender_fair_train_smc_0},"
    "\n{bender_fair_train_smc_1}, **{bender_fair_train_smc_2}**, {bender_fair_train_smc_3}, "
    "{bender_fair_train_smc_4}, {bender_fair_train_smc_5} (×{bender_fair_best_smc} chosen).",
)
quote(
    BENDER,
    "|---|---|---|---|---|---|\n"
    + "\n".join(
        f"| {ref} | {c.upper()} ×{{bender_fair_best_{c}}} | {{bender_fair_{r}_{c}_rms}} | "
        f"{{bender_fair_{r}_{c}_max}} | " + (f"{{bender_fair_{r}_{c}_over}}" if r == "square" else "-")
        + f" | {{bender_fair_{r}_{c}_chatter}} |"
        for r, ref in (("sine1", "0.1 Hz sine"), ("sine2", "0.2 Hz sine"), ("square", "0.1 Hz square"))
        for c in ("pi", "smc")
    ),
)
quote(
    BENDER,
    "**yes, by {bender_fair_over_gain}°** ({bender_fair_square_smc_over}° vs "
    "{bender_fair_square_pi_over}° below"
    " 10°\n  after the 50→10 edges), and the SMC has the lower RMS error on the square\n  wave "
    "({bender_fair_square_smc_rms} vs {bender_fair_square_pi_rms}°).",
)
quote(
    BENDER,
    "**no** (SMC ×{bender_fair_ratio_smc}, {bender_fair_rise_smc}°; PI ×{bender_fair_ratio_pi},\n"
    "  {bender_fair_rise_pi}°;",
)
quote(
    BENDER,
    "The SMC is much better at 0.1 Hz ({bender_fair_sine1_smc_rms} vs\n  "
    "{bender_fair_sine1_pi_rms}°) and about "
    "equal at 0.2 Hz ({bender_fair_sine2_smc_rms} vs {bender_fair_sine2_pi_rms}°).",
)
quote(
    BENDER,
    "({bender_fair_chatter_smc_min}–{bender_fair_chatter_smc_max} A vs {bender_fair_chatter_pi_min}–"
    "{bender_fair_chatter_pi_max} A RMS current change per\n  sample)",
)

# the preset table of sec. 7 (tools/numbers_params.py keys)
quote(
    MODEL,
    "| E_A, E_M | {%austenite_modulus*1e-9} GPa, {%martensite_modulus*1e-9} GPa |",
)
quote(MODEL, "| ε_T | {%transformation_strain} |")
quote(MODEL, "| s | {%stress_temperature_slope*1e-6} MPa/K |")
quote(MODEL, "| T0 | {%reference_temperature} K |")
quote(
    MODEL,
    "| σ_R median, log std | {%relative_stress_mean*1e-6} MPa, {%relative_stress_log_std} | "
    "thermal hysteresis "
    "$2σ_R/s$ ≈ {sma_band_width} K |",
)
quote(MODEL, "| σ_I std | {%interaction_stress_std*1e-6} MPa |")
quote(MODEL, "| ρ | {%reorientation_ratio} | detwinning at ~{sma_detwin_closed} MPa")
quote(
    MODEL,
    "| σ_O | {%orientation_stress*1e-6} MPa | {sma_gain_50} % strain on cooling under {sma_stress_50} MPa "
    "(literature value",
)
quote(MODEL, "| V, τ | {%layer_volume} m³, {%relaxation_time*1e3} ms |")
quote(
    MODEL,
    "With the shipped set (V = {%layer_volume} m³, F_c = {%transformation_strain} × "
    "{%relative_stress_mean} Pa)",
)
quote(MODEL, "ρ = {%reorientation_ratio} (`reorientation_ratio`), the measured")
quote(MODEL, "with σ_R ≈ {%relative_stress_mean*1e-6} MPa, because")
quote(MODEL, "the shipped preset keeps {%compression_strain_ratio} (a wire")

# sec. 10, the numbers: the "after" column (the "before (issue)" column cites the issue)
quote(
    BENDER,
    "| strain rise on isobaric heating, {sma_stress_25} / {sma_stress_50} / {sma_stress_100} MPa | "
    "+1.42 / +1.16 / +0.21 % | {sma_rise_25} / {sma_rise_50} / {sma_rise_100} % |",
)
quote(
    BENDER,
    "| Clausius–Clapeyron slopes fwd / rev, {sma_stress_150}–{sma_stress_200} / "
    "{sma_stress_200}–{sma_stress_300}"
    " MPa | 5.5–6.0 MPa/K | {sma_cc_fwd_low} / {sma_cc_fwd_high}, {sma_cc_rev_low} / "
    "{sma_cc_rev_high} MPa/K |",
)
quote(
    BENDER,
    "| {sma_latent_j_per_g} J/g from the material ({sma_cc_from_latent} MPa/K); {@thermal_H} K |",
)
quote(
    BENDER,
    "| {sma_f314_full_major_100_rev} / {sma_f314_full_major_100_jump} K (all six references: "
    "{sma_f314_full_rev_min}–{sma_f314_full_rev_max}, up to {sma_f314_full_jump_max} K) |",
)
quote(
    BENDER,
    "| rate-limited inverse ({sma_rl_limit_2} / {sma_rl_cool_2} K/s), 200 MPa major loop | – | "
    "{sma_rl_major_200_5_rev} reversals, steps ≤ {sma_rl_major_200_5_step} K, RMS {sma_rl_major_200_5_rms} % "
    "(bisection {sma_rl_major_200_bis_rev}, {sma_rl_major_200_bis_step} K, {sma_rl_major_200_bis_rms} %) |",
)
quote(
    BENDER,
    "| same, 100 MPa minor loop | – | {sma_rl_minor_100_5_rev} reversals, RMS {sma_rl_minor_100_5_rms} % "
    "(bisection {sma_rl_minor_100_bis_rev}, {sma_rl_minor_100_bis_rms} %) |",
)
quote(
    BENDER,
    "| {sma_f314_full_major_100_flag} / {sma_f314_full_major_200_flag} / {sma_f314_full_major_400_flag} vs "
    "{sma_f314_full_major_100_unreach} / {sma_f314_full_major_200_unreach} / "
    "{sma_f314_full_major_400_unreach} |",
)
quote(BENDER, "| {bender_smc_g0_changes_min}–{bender_smc_g0_changes_max} in {bender_smc_samples} (25 Hz);")
quote(
    BENDER,
    "| SMC steady-state error, {bender_smc_ref_c15} / {bender_smc_ref_c30} / {bender_smc_ref_c45}° |",
)
quote(
    BENDER,
    "| {bender_smc_c15_g0_err} / {bender_smc_c30_g0_err} / {bender_smc_c45_g0_err}° (+g₀), "
    "{bender_smc_c15_sliding_err} / {bender_smc_c30_sliding_err} / {bender_smc_c45_sliding_err}° |",
)
quote(
    BENDER,
    "| plain {bender_obs_plain_t} K (= LΔθ/h̄ {bender_obs_plain_ldh} K), with the fallback "
    "{bender_obs_weighted_t} K |",
)
quote(
    BENDER,
    "| RMS {bender_fair_sine1_pi_rms} / {bender_fair_sine2_pi_rms} / {bender_fair_square_pi_rms}° (PI "
    "×{bender_fair_best_pi}) vs {bender_fair_sine1_smc_rms} / {bender_fair_sine2_smc_rms} / "
    "{bender_fair_square_smc_rms}° (SMC ×{bender_fair_best_smc}) on 0.1 Hz sine / 0.2 Hz sine / square; "
    "overshoot {bender_fair_square_pi_over} vs {bender_fair_square_smc_over}° |",
)
quote(
    BENDER,
    "| {sma_cover_two_h} / {sma_cover_two_big_h} / {sma_cover_two_gamma} % (Wilson [84, 98], "
    "[79, 96], [84, 98]); "
    "z-score SD {sma_zsd_two_h} / {sma_zsd_two_big_h} / {sma_zsd_two_gamma} |",
)
quote(
    BENDER,
    "| same, the plant's own F | 90 / 92 / 98 % | {sma_cover_oracle_h} / {sma_cover_oracle_big_h} / "
    "{sma_cover_oracle_gamma} % |",
)
quote(
    BENDER,
    "value 5.78 cal/g = {bender_dynalloy_latent} J/g would imply s = {bender_dynalloy_slope} MPa/K;",
)
quote(BENDER, "latent heat $T_0 ε_T s/(ρc)$ = {@thermal_H} K, and")
quote(BENDER, "(Before: H = {bender_dynalloy_latent} J/g / c = {bender_dynalloy_rise} K from the wire's data")
quote(
    BENDER,
    "| latent heat; bender's H | {bender_dynalloy_latent} J/g (implied {bender_dynalloy_slope} MPa/K); "
    "{bender_dynalloy_rise} K |",
)
quote(
    BENDER,
    "requires ≥ {bender_cov_test_need}/{bender_cov_test_n} per parameter (a "
    "{bender_cov_test_p} % method passes "
    "with\nprobability {bender_cov_test_pass});",
)
quote(BENDER, "The reproduction (`hemkit reproduce ch4`) uses g₀ = {bender_ch4_g0} °/K.")
quote(BENDER, "(φ = {bender_ch4_phi} K in the campaign)")
quote(BENDER, "k_θ = {bender_ch4_k_theta} 1/s in the campaign.")
quote(
    BENDER,
    "(i) an open-loop current step {bender_ch4_step_before} → {bender_ch4_step_after} A;",
)
quote(
    BENDER,
    "raise k_p, k_i together by ×{bender_pi_factor_step} on a 0.1 Hz\ntrial sine (its own "
    "noise) while the RMS "
    "error improves ≥ {bender_pi_improvement} % (`refine_pi`).",
)
quote(
    BENDER,
    "SMC: λ = {bender_ch4_lam} 1/s, η = {bender_ch4_eta} K/s, L = 2.69 (25 Hz)",
)
quote(
    BENDER,
    "conditional integration, φ = {bender_ch4_phi} K, k_θ = {bender_ch4_k_theta} 1/s) and\nthe observer "
    "fallback g₀ = {bender_ch4_g0} °/K of §3.",
)
quote(BENDER, "2 records of 30 s at {bender_ch4_record_current} A;")
quote(MODEL, "one {sma_level_spacing} K level moves the strain")
quote(MODEL, "strain after holding\n{%temperature_max} K, fully oriented M+]")


@group(
    "sma_as_af_100",
    slow=True,
    how="sma_material_review.py's isobaric run at 100 MPa (40 x 40, 470 -> 250 -> 470 K, dt 0.2 s): A_s, A_f",
)
def sma_as_af_100() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    import hemkit as hk

    review = _example("sma_material_review")
    m = hk.ShapeMemoryAlloy.from_preset(grid=hk.GridParams(40, 40))
    mass = m.grid.weights.sum()
    temps = np.linspace(470.0, 250.0, 881)  # the review's isobaric path
    out = {}
    for sigma in (0.0, 1e8):
        u = np.vstack([np.full(temps.size, sigma), temps])
        c = m.simulate(0.2 * np.arange(temps.size), u, "austenite")
        h = m.simulate(0.2 * np.arange(temps.size), u[:, ::-1], c.final_state)
        x = h.integrals.sum(axis=0) / mass
        out[f"sma_as_{sigma / 1e6:.0f}"] = review.crossing(temps[::-1], x, 0.99)
        out[f"sma_af_{sigma / 1e6:.0f}"] = review.crossing(temps[::-1], x, 0.01)
    out["sma_af_shift_per_10"] = (out["sma_af_100"] - out["sma_af_0"]) / 10.0
    out["sma_as_af_stress"], out["sma_af_shift_unit"] = 100.0, 10.0  # the run's stress, the per-unit [MPa]
    return out


number("sma_as_100", "sma_as_af_100", "A_s (99 % martensite left on heating) under 100 MPa [K]")
number("sma_af_100", "sma_as_af_100", "A_f (1 % left) under 100 MPa [K]")
number("sma_af_shift_per_10", "sma_as_af_100", "A_f shift per 10 MPa between 0 and 100 MPa [K]")
number("sma_as_af_stress", "sma_as_af_100", "the loaded run's stress [MPa] (input)")
number("sma_af_shift_unit", "sma_as_af_100", "the stress unit of the shift [MPa] (input)")
quote(
    BENDER,
    "| T0 | {%reference_temperature} K (the SMA preset's) | A_s ≈ {sma_as_100} K (the twinned martensite "
    "reverts first), A_f ≈ {sma_af_100} K under {sma_as_af_stress} MPa (A_f {sma_af_shift_per_10} K per "
    "{sma_af_shift_unit} MPa;",
)


@group(
    "bender_angle_steps",
    slow=True,
    how="SmaBender.step_temperature, dt 1 s, 330 -> 360 K in 0.1 K steps from M+: largest angle step",
)
def bender_angle_steps() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit import GridParams
    from hemkit.plants.bender import SmaBender

    t0, t1, dT, dt = 330.0, 360.0, 0.1, 1.0
    out = {"bender_step_t0": t0, "bender_step_t1": t1, "bender_step_dT": dT, "bender_step_dt": dt}
    temps = t0 + dT * np.arange(round((t1 - t0) / dT) + 1)
    for n in (16, 32, 48):
        b = SmaBender.from_preset(grid=GridParams(n, n)).with_dt(dt)
        state, angles = b.initial_state(t0), []
        for temp in temps:
            angle, state = b.step_temperature(float(temp), state)
            angles.append(angle)
        out[f"bender_step_{n}"] = float(np.abs(np.diff(angles)).max())
    return out


for _n in (16, 32, 48):
    number(f"bender_step_{_n}", "bender_angle_steps", f"largest angle step, {_n} x {_n} grid [deg]")
for _key, _what in (("t0", "start [K]"), ("t1", "end [K]"), ("dT", "temperature step [K]"),
                    ("dt", "time step [s]")):  # fmt: skip
    number(f"bender_step_{_key}", "bender_angle_steps", f"the heating's {_what} (input)")
quote(
    BENDER,
    "(one {bender_step_dT} K step moves the angle ≤ {bender_step_48}° in quasi-static heating "
    "({bender_step_dt} s "
    "steps) through the transformation,\n{bender_step_16}° on 16×16, {bender_step_32}° on 32×32; measured in "
    "{bender_step_dT} K steps {bender_step_t0}–{bender_step_t1} K)",
)


@group(
    "bender_observer_test",
    slow=True,
    how="the scenario of test_fallback_removes_the_band_offset_on_the_generated_experiment (8 x 8, 50 Hz)",
)
def bender_observer_test() -> dict[str, float]:
    """The numbers of this group (see its ``how``): the test's own run (``band_hold_run``)."""
    plain, _, hb, _ = repo_module("tests/test_observer.py").band_hold_run()
    return {"bender_obs_test_plain": float(plain[0]), "bender_obs_test_hb": float(hb)}


number("bender_obs_test_plain", "bender_observer_test", "the test's plain observer, settled T_o - T [K]")
number("bender_obs_test_hb", "bender_observer_test", "the test's heat-balance offset [K]")
quote(
    BENDER,
    "datasheet nominal): plain {bender_obs_test_plain} K = hb offset + LΔθ/h̄ within\n0.1 K, weighted at the "
    "heat-balance offset ({bender_obs_test_hb} K)",
)


# the review's settings, the orientation estimate and the replayed fig3_14_17 inverse
quote(MODEL, "quasi-static (dt = {sma_rev_dt_min}–{sma_rev_dt_max} s ≫ τ)")
quote(
    MODEL,
    "fully oriented at {sma_orient_stress} MPa, where every layer's\n$σ_e$ is at least "
    "{sma_orient_min_se} MPa "
    "on the preset's grid",
)
quote(MODEL, "The one exception is tiny (at most {sma_rp_full_rise_max} strain per temperature level at the")
quote(MODEL, "(measured on the {sma_f314_stress_major_0} MPa major loop while the")
quote(
    MODEL,
    "at most {sma_rp_full_rise_max} strain per level, median {sma_rp_full_rise_median_min} to "
    "{sma_rp_full_rise_median_max} (the",
)
quote(MODEL, "flagged non-monotone only, {sma_f314_full_major_100_unreach} unreachable in the table)")
quote(MODEL, "flagged for {sma_f314_full_major_100_unreach}).")
quote(
    MODEL,
    "in the fast mode the {sma_rp_fast_major_100_flag_reachable} flagged targets at "
    "{sma_f314_stress_major_0} MPa\nthat the static range counts reachable (steps "
    "{sma_rp_fast_major_100_flag_first_step}–{sma_rp_fast_major_100_flag_last_step}) are below "
    "the M+ ceiling",
)
quote(
    MODEL,
    "(the coldest level gives at most {sma_rp_fast_major_100_flag_coldest_max} % for "
    "{sma_rp_fast_major_100_flag_target_min}–{sma_rp_fast_major_100_flag_target_max} %),\nand the "
    "{sma_rp_fast_major_200_unflagged_unreachable} unflagged targets at {sma_f314_stress_major_1} MPa (and "
    "{sma_rp_fast_major_100_unflagged_unreachable} at {sma_f314_stress_major_0} MPa)",
)
quote(MODEL, "(e.g. {sma_rp_fast_major_200_miss_output} % for {sma_rp_fast_major_200_miss_target} %)")

# docs/seed-errata.md (nerr's document) quotes the search's measured worst case from this item's table
quote("docs/seed-errata.md",
      "hemkit's measured maximum is {sma_f314_full_evals_max} on the Figs. 3.14–3.17 runs")
