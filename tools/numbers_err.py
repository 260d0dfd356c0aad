"""The groups of docs/seed-errata.md, docs/baselines.md, docs/calibration.md and docs/control.md.

Loaded by ``tools/docs_numbers.py`` (its plug-in hook); values in ``docs/_numbers_err.json``.
Each group runs what the document says produced the number, so a reader can rerun it:

- ``bl_compare`` (slow): ``hemkit compare`` in full mode (3 noise seeds),
  :func:`hemkit.reproduce.baselines.compare`, the table and sentences of docs/baselines.md;
- ``bl_setup`` (cheap): the constants of the synthetic worlds of ``hemkit.reproduce.baselines``;

    PYTHONPATH=src python tools/docs_numbers.py --groups bl_compare
"""

from __future__ import annotations

import math
import warnings

from docs_numbers import group, number, quote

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
    out["blc_seconds"] = res.seconds
    return out


# ----------------------------------------------------------------------------- errata closed forms
@group("err_closed_form", slow=False, how="closed forms, presets and set-ups the errata entries cite")
def err_closed_form() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import inspect

    from scipy.integrate import quad

    from hemkit.calibrate.problem import FitProblem
    from hemkit.params import GridParams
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
