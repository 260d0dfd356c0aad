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

import importlib.util
from pathlib import Path

from docs_numbers import group, number, quote

ROOT = Path(__file__).resolve().parents[1]
MODEL, BENDER = "docs/sma-model.md", "docs/sma-bender.md"


def _example(name: str):
    """Import ``examples/<name>.py`` as a module."""
    spec = importlib.util.spec_from_file_location(f"_numbers_sma_{name}", ROOT / "examples" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# ----------------------------------------------------------------------------- the material
@group("sma_material", slow=True, how="examples/sma_material_review.py main(40): 40 x 40 grid, quasi-static")
def sma_material() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    return _example("sma_material_review").main(40)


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

quote(MODEL, "- stress-free M_s {sma_ms} K, M_f {sma_mf} K, A_s {sma_as} K (324.6 K before), A_f {sma_af} K")
quote(MODEL, "thermal hysteresis of the 50 % points {sma_hysteresis} K (29.4 K)")
quote(
    MODEL,
    "the largest strain *rise* is {sma_rise_25} / {sma_rise_50} /\n  {sma_rise_100} / {sma_rise_150} / "
    "{sma_rise_200} % at 25 / 50 / 100 / 150 / 200 MPa",
)
quote(
    MODEL,
    "the strain gained on cooling is {sma_gain_25} / {sma_gain_50} / {sma_gain_100} / {sma_gain_150} / "
    "{sma_gain_200} %",
)
quote(
    MODEL,
    "50 %-point slopes {sma_cc_fwd_low} / {sma_cc_fwd_high} MPa/K forward (A → M+) and {sma_cc_rev_low} / "
    "{sma_cc_rev_high}\n  MPa/K reverse",
)
quote(MODEL, "s = L/(T0 ε_T) = {sma_cc_from_latent} MPa/K from the latent heat {sma_latent_j_per_g} J/g")
quote(
    MODEL,
    "- pseudoelastic at 350 K: upper plateau {sma_pe_350_upper_start}–{sma_pe_350_upper_end} MPa (10–90 % "
    "transformed), lower {sma_pe_350_lower_start}–{sma_pe_350_lower_end} MPa,\n  closes with zero residual; "
    "at 370 K: {sma_pe_370_upper_start}–{sma_pe_370_upper_end} / {sma_pe_370_lower_start}–"
    "{sma_pe_370_lower_end} MPa",
)
quote(
    MODEL,
    "{sma_residual_200} % residual\n  strain after loading to 200 or 600 MPa at 250 K, recovered on "
    "stress-free heating between\n  {sma_recovery_start_200} K (1 %) and {sma_recovery_end_200} K (99 %)",
)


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
