"""The control groups of tools/docs_numbers.py: numbers of the distributed, optimal, adaptive docs.

The documents are docs/distributed-plant.md, docs/optimal-control.md, docs/adaptive-control.md and
the numbers of docs/baselines.md that tools/numbers_err.py (its owner's groups) does not compute.
Settings written inside functions (inputs the text quotes) are read from the source by
:func:`_literal`, so a quote fails when the code changes them.

Loaded by ``tools/docs_numbers.py`` (its plug-in hook); values in ``docs/_numbers_ctl.json``.
Groups of ``tools/docs_numbers.py`` itself (``ch7_reduction``, ``ch7_optimal``, ``optimal_setup``,
``ch7_adaptive``, ``ch5_*``) are reused by quoting their keys; the groups here add what they do
not compute:

- ``dp_smc`` (slow): ``hemkit.reproduce.ch7.smc_on_distributed`` in full mode (the preset's
  80 x 80 grid, 5000 steps, 42 closed-loop runs), its CSV ``ch7_smc.csv``: every cell of
  docs/distributed-plant.md sec. 8's table and the sentences that cite it;

    PYTHONPATH=src python tools/docs_numbers.py --groups dp_smc
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

from docs_numbers import group, item_csv, number, quote

ROOT = Path(__file__).resolve().parents[1]
#: a printed number as tools/docs_numbers.py's coverage check finds it (its TOKEN_RE, defined
#: after the plug-ins are loaded)
TOKEN_RE = re.compile(r"(?<![\w.\-/#\u2212])[-+\u2212]?\d[\d,]*(?:\.\d+)?(?:e[-+\u2212]?\d+)?(?![\w/])")
DP, OC, AD = "docs/distributed-plant.md", "docs/optimal-control.md", "docs/adaptive-control.md"


def _shape(line: str) -> tuple[str, list[str]]:
    """A table row with its numbers replaced by ``{}`` (equation numbers such as (4.3) kept), and them."""
    out, nums, last = [], [], 0
    for m in TOKEN_RE.finditer(line):
        if line[m.start() - 1 : m.start()] == "(" and line[m.end() : m.end() + 1] == ")":
            continue
        out += [line[last : m.start()], "{}"]
        nums.append(m.group(0))
        last = m.end()
    out.append(line[last:])
    return "".join(out), nums


# ----------------------------------------------------------------------------- sec. 8: the SMC table
def _smc_shapes() -> list[str]:
    """The row shapes of ``ch7_smc.csv`` in the order ``smc_on_distributed`` writes them."""
    lumped = "| lumped (4.3) | lumped | {} | {} | inf | {} | {} | {} |"
    dist = "| distributed, M_L = {} | lumped | {} | {} | {} | {} | {} | {} |"
    rows = [lumped, dist] * 4
    for _ in range(9):  # the resonance sweep: SWEEP_MASSES x (e_max, e_max/2, 4 e_max)
        for design in ("lumped", "lumped, e_max/2", "lumped, {} e_max"):
            label = "| distributed, M_L = {} kg (zeta1 = {}) | "
            rows.append(label + design + " | {} | {} | {} | {} | {} | {} |")
    rows += [
        "| distributed, M_L = {} kg, Kelvin-Voigt zeta1 ~ {} | lumped | {} | {} | {} | {} | {} | {} |",
        "| distributed, M_L = {} kg | first-mode a = -omega1 | {} | {} | {} | {} | {} | {} |",
        "| passive half, tip output | lumped | {} | {} | {} | {} | {} | {} |",
        "| passive half, tip output | DC-matched b | {} | {} | {} | {} | {} | {} |",
        "| passive half, active-segment output | lumped | {} | {} | {} | {} | {} | {} |",
        "| passive half, active-segment output | DC-matched b | {} | {} | {} | {} | {} | {} |",
        "| lumped (4.3) | lumped, e_max/2 | {} | {} | inf | {} | {} | {} |",
    ]
    return rows


SMC_SHAPES = _smc_shapes()


def _keyed(shape: str, i: int) -> tuple[str, list[str]]:
    """Row ``i``'s shape with keys ``smc_<i>_<j>`` for its numbers, and the keys."""
    keys = [f"smc_{i}_{j}" for j in range(shape.count("{}"))]
    parts = shape.split("{}")
    return "".join(p + (f"{{{k}}}" if j < len(keys) else "") for j, (p, k) in
                   enumerate(zip(parts, [*keys, ""], strict=True))), keys  # fmt: skip


@group(
    "dp_smc",
    slow=True,
    how="hemkit.reproduce.ch7.smc_on_distributed(out, fast=False): 80 x 80, 5000 steps, its ch7_smc.csv",
)
def dp_smc() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.reproduce import ch7

    rows = item_csv(lambda tmp: ch7.smc_on_distributed(tmp, False), "ch7_smc.csv", as_dicts=False)
    if len(rows) != len(SMC_SHAPES):
        raise RuntimeError(f"ch7_smc.csv has {len(rows)} rows, the document's table {len(SMC_SHAPES)}")
    out = {}
    for i, (row, expected) in enumerate(zip(rows, SMC_SHAPES, strict=True)):
        shape, nums = _shape("| " + " | ".join(row) + " |")
        if shape != expected:
            raise RuntimeError(f"ch7_smc.csv row {i} is {shape!r}, the document's {expected!r}")
        out.update({f"smc_{i}_{j}": float(v) for j, v in enumerate(nums)})
    out.update(_smc_derived(out))
    # the lumped rod with e_max/2 (the table's last row): how much of the reference's range its output spans
    import numpy as np

    from hemkit.reproduce.ch4 import AMPLITUDE, FEASIBLE_OFFSET, FREQ, SEED, _models

    _, inv1, _, rod = _models(False)
    r = ch7._run(False, rod, rod, inv1, 0.5 * SEED["e_max"][0], FEASIBLE_OFFSET)
    keep = r.timepts >= 1.0 / FREQ  # after the first period, as smc_on_distributed's sentence
    out["smc_half_stall_pct"] = float(np.ptp(r.outputs[keep])) / (2 * AMPLITUDE) * 100
    return out


#: rows of the resonance sweep: (row of the seed's e_max, of e_max/2, of 4 e_max) per tip mass
_SWEEP = [(8 + 3 * k, 9 + 3 * k, 10 + 3 * k) for k in range(9)]


def _smc_derived(v: dict[str, float]) -> dict[str, float]:
    """What the sentences of sec. 8 derive from the table's cells (``v``: smc_<row>_<number>)."""
    import math

    from hemkit.reproduce.ch4 import FREQ
    from hemkit.reproduce.ch7 import LOST

    ratio = [v[f"smc_{i}_4"] / FREQ for i, _, _ in _SWEEP]  # f1/f_ref (f1 is number 4 of the row)
    rms_l = [v[f"smc_{i}_5"] for i, _, _ in _SWEEP]
    rms_4 = [v[f"smc_{i}_6"] for _, _, i in _SWEEP]  # 4 e_max rows: number 2 is the factor 4
    l4 = v["smc_2_2"]  # the lumped rod, case 1, reachable offset
    ok = [k for k, e in enumerate(rms_l) if e <= 2 * l4]
    fail = next(k for k, e in enumerate(rms_l) if e > 2 * l4)
    thr4 = _rod_design()["dp_thr4"]
    bad4 = sorted((k for k, r in enumerate(ratio) if r >= thr4 and rms_4[k] > LOST), key=lambda k: -ratio[k])
    return {
        "smc_f10_khz": v["smc_1_3"] / 1e3,
        "smc_feas_pct": 100 * v["smc_2_1"],
        "smc_seed_off_pct": 100 * v["smc_0_1"],
        # "184 saturated updates each": the lumped and the distributed run
        "smc_sat_seed_each": v["smc_1_6"] if v["smc_1_6"] == v["smc_0_4"] else math.nan,
        "smc_lowest_ok_ratio": min(ratio[k] for k in ok),
        "smc_lowest_ok_f1": min(ratio[k] for k in ok) * FREQ,
        "smc_fail_ratio": ratio[fail],
        "smc_fail_rms": rms_l[fail],
        "smc_fail_rms4": rms_4[fail],
        "smc_bad4_ratio": ratio[bad4[0]] if bad4 else math.nan,
        "smc_bad4_rms": rms_4[bad4[0]] if bad4 else math.nan,
        "smc_zeta_first": v["smc_11_1"],
        "smc_mass_first": v["smc_11_0"],
        "smc_zeta_last": v["smc_32_1"],
        "smc_mass_last_t": v["smc_32_0"] / 1e3,
        "smc_kv_ratio": v["smc_35_4"] / FREQ,
        "smc_fm_ratio": v["smc_36_3"] / FREQ,
    }


_SMC_COLS_WHAT = (
    "row {i} of ch7_smc.csv, number {j} (tip mass, damping ratio, case, offset, f1 [Hz], RMS and max"
)
_SMC_COLS_WHAT += " error [% of A], saturated updates, in the row's order)"
_rows = []
for _i, _s in enumerate(SMC_SHAPES):
    _t, _keys = _keyed(_s, _i)
    _rows.append(_t)
    for _j, _k in enumerate(_keys):
        number(_k, "dp_smc", _SMC_COLS_WHAT.format(i=_i, j=_j))
quote(DP, "\n".join(_rows))

for _k, _what in (
    ("smc_f10_khz", "first resonance of the 16-element rod, M_L = 0 [kHz]"),
    ("smc_feas_pct", "the reachable offset [% strain]"),
    ("smc_seed_off_pct", "the seed's offset [% strain]"),
    (
        "smc_sat_seed_each",
        "saturated updates on the seed's offset, case 1, lumped = distributed (nan if not)",
    ),
    ("smc_lowest_ok_ratio", "lowest f1/f_ref of the sweep with RMS within 2x the lumped value"),
    ("smc_lowest_ok_f1", "its f1 [Hz]"),
    ("smc_fail_ratio", "highest f1/f_ref of the sweep beyond 2x the lumped value"),
    ("smc_fail_rms", "its RMS error [% of A]"),
    ("smc_fail_rms4", "its RMS error with 4 e_max [% of A]"),
    ("smc_bad4_ratio", "highest f1/f_ref >= sqrt(A b/(4K)) where 4 e_max loses the reference (RMS > LOST)"),
    ("smc_bad4_rms", "its RMS error with 4 e_max [% of A]"),
    ("smc_zeta_first", "damping ratio of the lowest pole pair at the sweep's first nonzero tip mass"),
    ("smc_mass_first", "that tip mass [kg]"),
    ("smc_zeta_last", "damping ratio of the lowest pole pair at the sweep's last tip mass"),
    ("smc_mass_last_t", "that tip mass [t]"),
    ("smc_kv_ratio", "f1/f_ref of the Kelvin-Voigt row"),
    ("smc_fm_ratio", "f1/f_ref of the first-mode design row"),
    ("smc_half_stall_pct", "lumped rod, e_max/2: output range after the first period [% of the reference's]"),
):
    number(_k, "dp_smc", _what)


# ----------------------------------------------------------------------------- the rod and the design model
def _rod_design() -> dict[str, float]:
    """Closed-form quantities of the preset rod, the reduced distributed rods and the SMC design."""
    import math

    import numpy as np

    from hemkit.plants import DistributedRod, RodActuator
    from hemkit.reproduce import ch4, ch7

    rod = RodActuator.from_preset()  # the lumped design model (4.3)
    d = DistributedRod.from_preset()
    half = DistributedRod.from_preset(active_length=0.5 * d.length)
    col = DistributedRod.from_preset(active_length=0.5 * d.length, output="active")
    k = ch4.SEED["eta"] + ch4.SEED["e_max"][0]  # the switching gain K = eta + e_max
    w1x = DistributedRod.from_preset(tip_mass=3e3).natural_frequencies(1)[0]
    d32 = DistributedRod.from_preset(n_elements=32)
    hsv = d32.hankel_singular_values()
    impedance = d.area * math.sqrt(d.elastic_modulus * d.density)
    return {
        "dp_length_mm": d.length * 1e3,
        "dp_area_mm2": d.area * 1e6,
        "dp_modulus_gpa": d.elastic_modulus / 1e9,
        "dp_tip_stiffness_mn": d.tip_stiffness / 1e6,
        "dp_tip_damping": d.tip_damping,
        "dp_density": d.density,
        "dp_tip_mass": d.tip_mass,
        "dp_kelvin_voigt": d.kelvin_voigt,
        "dp_k_over_b": k / rod.b,
        "dp_k_over_b_pct": k / rod.b / ch4.AMPLITUDE * 100,
        "dp_thr": math.sqrt(ch4.AMPLITUDE * rod.b / k),
        "dp_thr4": math.sqrt(ch4.AMPLITUDE * rod.b / (ch4.SEED["eta"] + 4 * ch4.SEED["e_max"][0])),
        "dp_gain_half": half.static_gain,
        "dp_gain_lumped": rod.static_gain,
        "dp_gain_col": col.static_gain,
        "dp_budget": abs(rod.b * (1.0 / rod.static_gain - 1.0 / col.static_gain))
        * (ch4.FEASIBLE_OFFSET + ch4.AMPLITUDE),
        "dp_e_max1": ch4.SEED["e_max"][0],
        "dp_e_max2": ch4.SEED["e_max"][1],
        "dp_lam": ch4.SEED["lam"],
        "dp_eta": ch4.SEED["eta"],
        "dp_fref": ch4.FREQ,
        "dp_amplitude": ch4.AMPLITUDE,
        "dp_every": float(ch4.N_EVERY),
        "dp_dt_ms": ch4.DT * 1e3,
        "dp_steps": float(ch4._reference(False)[0].size),
        "dp_rate_khz": 1.0 / (ch4.N_EVERY * ch4.DT) / 1e3,
        "dp_nyquist_khz": 1.0 / (2 * ch4.DT) / 1e3,
        "dp_smc_elements": float(ch7.N_ELEMENTS),
        "dp_smc_modes": float(ch7.N_MODES),
        "dp_fm_k_growth": abs(rod.a) / w1x,
        "dp_trunc1_pct": 100 * abs(d32.reduce(1, static_correction=False).static_gain / d32.static_gain - 1),
        "dp_impedance": impedance,
        "dp_damper_over_impedance": d.tip_damping / impedance,
        **{f"dp_hsv_{i}": float(v) for i, v in enumerate(np.asarray(hsv[1:5]) / hsv[0], start=2)},
        **{
            f"dp_red_dc_{tag}_{n}": abs(r.reduce(n).static_gain / r.static_gain - 1)
            for tag, r in (("rod", d32), ("tip", DistributedRod.from_preset(tip_mass=200.0, n_elements=32)))
            for n in (1, 2, 4, 8)
        },  # fmt: skip
    }


@group("dp_rod", slow=False, how="DistributedRod.from_preset (16 and 32 elements), RodActuator.from_preset, "
       "hemkit.reproduce.ch4's constants (the seed's case)")  # fmt: skip
def dp_rod() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    return _rod_design()


for _k, _what in (
    ("dp_length_mm", "rod length L [mm]"),
    ("dp_area_mm2", "cross-section A [mm^2]"),
    ("dp_modulus_gpa", "E = 1/s_E [GPa]"),
    ("dp_tip_stiffness_mn", "load spring k_L [MN/m]"),
    ("dp_tip_damping", "tip dashpot c_L [N s/m]"),
    ("dp_density", "default density rho [kg/m^3]"),
    ("dp_tip_mass", "default tip mass M_L [kg]"),
    ("dp_kelvin_voigt", "default Kelvin-Voigt damping c_KV [Pa s]"),
    ("dp_k_over_b", "K/b = (eta + e_max)/b of the lumped design [-]"),
    ("dp_k_over_b_pct", "K/b in % of the amplitude"),
    ("dp_thr", "sqrt(A b/K)"),
    ("dp_thr4", "sqrt(A b/(eta + 4 e_max))"),
    ("dp_gain_half", "DC gain, HEM strain on the first half, tip strain"),
    ("dp_gain_lumped", "lumped DC gain -b/a"),
    ("dp_gain_col", "DC gain of the active segment's strain, half active"),
    ("dp_budget", "b |1/G_design - 1/G| (offset + A) of the active-segment output [1/s]"),
    ("dp_e_max1", "e_max, case 1"),
    ("dp_e_max2", "e_max, case 2"),
    ("dp_lam", "lambda of the SMC"),
    ("dp_eta", "eta of the SMC"),
    ("dp_fref", "reference frequency [Hz]"),
    ("dp_amplitude", "reference amplitude [-]"),
    ("dp_every", "plant steps per control update"),
    ("dp_dt_ms", "plant step [ms]"),
    ("dp_steps", "plant steps of a run"),
    ("dp_rate_khz", "control rate [kHz]"),
    ("dp_nyquist_khz", "Nyquist frequency of the plant step [kHz]"),
    ("dp_smc_elements", "elements of the closed-loop distributed rod"),
    ("dp_smc_modes", "its modes"),
    ("dp_fm_k_growth", "|a|/omega_1 at M_L = 3000 kg"),
    ("dp_trunc1_pct", "DC gain error of one mode without the static correction, 32 elements [%]"),
    ("dp_impedance", "wave impedance A sqrt(E rho) [N s/m]"),
    ("dp_damper_over_impedance", "tip dashpot / wave impedance"),
    *((f"dp_hsv_{i}", f"Hankel singular value sigma_{i}/sigma_1, 32 elements") for i in range(2, 6)),
):
    number(_k, "dp_rod", _what)


# ----------------------------------------------------------------------------- sec. 8's sentences
quote(DP, "**On the preset geometry nothing degrades.** f1 = {smc_f10_khz} kHz")
quote(
    DP,
    "RMS {smc_3_4}% vs {smc_2_2}% of\n  the amplitude (case 1, reachable offset {smc_feas_pct}%), "
    "{smc_7_4}% vs {smc_6_2}% (case 2), and {smc_1_4}% vs {smc_0_2}%\n  with {smc_sat_seed_each} saturated "
    "updates each on the seed's offset {smc_seed_off_pct}%",
)
quote(DP, "it degrades once f1 < about {dp_thr} f_ref")
quote(
    DP,
    "the first pole pair, {smc_zeta_first} at {smc_mass_first} kg to {smc_zeta_last} at {smc_mass_last_t} t",
)
quote(
    DP,
    "f1/f_ref = {smc_lowest_ok_ratio} (f1 = {smc_lowest_ok_f1} Hz, below the {dp_rate_khz} kHz control "
    "rate) and jumps to {smc_fail_rms}% at f1/f_ref = {smc_fail_ratio}.",
)
quote(DP, "moves u at most K/b = {dp_k_over_b} ({dp_k_over_b_pct}% of the amplitude)")
quote(
    DP,
    "fails once f1/f_ref < sqrt(A b/K) = {dp_thr}, which the sweep brackets (between {smc_fail_ratio} "
    "and {smc_lowest_ok_ratio})",
)
quote(DP, "(ζ1 ≈ {smc_35_1} at f1/f_ref = {smc_kv_ratio}: {smc_35_5}%)")
quote(DP, "({smc_41_2}% RMS: the output spans {smc_half_stall_pct}% of the reference's")
quote(
    DP,
    "Four times e_max recovers f1/f_ref = {smc_fail_ratio} ({smc_fail_rms}% -> {smc_fail_rms4}%), at the "
    "price of chatter ({smc_10_6}%\n  instead of {smc_8_5}% at M_L = {smc_8_0})",
)
quote(DP, "sqrt(A b/(4K)) = {dp_thr4}")
quote(DP, "at f1/f_ref = {smc_bad4_ratio} four times e_max still fails ({smc_bad4_rms}%)")
quote(DP, "the plant's DC gain is {dp_gain_half}, half the\n  lumped {dp_gain_lumped};")
quote(DP, "saturates ({smc_37_5} saturated updates, {smc_37_3}%)")
quote(DP, "tracks at {smc_38_3}%.")
quote(DP, "DC gain {dp_gain_col} vs {dp_gain_lumped})")
quote(DP, "with the lumped model ({smc_39_3}%) and works DC-matched ({smc_40_3}%)")
quote(DP, "here up to {dp_budget} 1/s of the\n  e_max = {dp_e_max1} budget")
quote(
    DP,
    "far worse at f1/f_ref = {smc_fm_ratio} ({smc_36_4}%, {smc_36_6} saturated updates: its K/b grows by\n"
    "  |a|/ω1 = {dp_fm_k_growth})",
)


# ----------------------------------------------------------------------------- secs. 1-6: the rod
@group(
    "dp_plant",
    slow=True,
    how="hemkit.reproduce.ch7.plant_checks(out, fast=False): ch7_frequencies.csv and its statics (the "
    "8-element rod, RodActuator.from_preset, EA/(EA + k L))",
)
def dp_plant() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import math

    from hemkit.plants import DistributedRod, RodActuator
    from hemkit.reproduce import ch7

    rows = item_csv(lambda tmp: ch7.plant_checks(tmp, False), "ch7_frequencies.csv", as_dicts=False)
    orders = {f"{float(x):.3f}" for x in rows[-1][4:7]}
    # the item's sentence prints the three static gains with 12 digits: one number if they agree
    dist = DistributedRod.from_preset(n_elements=8)
    ea, k, ln = dist.elastic_modulus * dist.area, dist.tip_stiffness, dist.length
    gains = {
        f"{g:.12g}" for g in (dist.static_gain, RodActuator.from_preset().static_gain, ea / (ea + k * ln))
    }
    return {
        "dp_mesh_first": float(rows[0][0]),
        "dp_mesh_last": float(rows[-1][0]),
        "dp_order_all": float(orders.pop()) if len(orders) == 1 else math.nan,
        "dp_static_all": float(gains.pop()) if len(gains) == 1 else math.nan,
    }


for _k, _what in (
    ("dp_mesh_first", "coarsest mesh of ch7_frequencies.csv [elements]"),
    ("dp_mesh_last", "finest mesh [elements]"),
    (
        "dp_order_all",
        "observed order of f1, f2, f3 between the last two meshes (nan unless all equal, 3 decimals)",
    ),
    ("dp_static_all", "static gain: distributed, lumped -b/a, closed form (nan unless equal to 12 digits)"),
):
    number(_k, "dp_plant", _what)

quote(DP, "`rtol=1e-11`; the reproduce item `ch7_plant` prints {dp_static_all} for all three)")
quote(
    DP,
    "tabulates the errors for {dp_mesh_first} to {dp_mesh_last} elements (observed\n"
    "order {dp_order_all} for all",
)
quote(
    DP,
    "(L = {dp_length_mm} mm, A = {dp_area_mm2} mm², E = {dp_modulus_gpa} GPa, "
    "k_L = {dp_tip_stiffness_mn} MN/m,\n"
    "c_L = {dp_tip_damping} N s/m)",
)
quote(
    DP,
    "(default\n{dp_density} kg/m³, an assumed PZT value, not in the seed), and defaults to "
    "M_L = {dp_tip_mass}, "
    "c_KV = {dp_kelvin_voigt}.",
)
quote(DP, "The preset rod itself (M_L = {dp_tip_mass}, with the load spring)")
quote(DP, "times the seed's\n{dp_fref} Hz reference and 67 times the {dp_rate_khz} kHz control rate")
quote(DP, "truncated flexibility, {dp_trunc1_pct}% for one mode of the preset rod)")
quote(
    DP,
    "The tip dashpot c = {dp_tip_damping} N s/m is {dp_damper_over_impedance}\n"
    "times the rod's wave impedance "
    "A sqrt(Eρ) = {dp_impedance} N s/m",
)
quote(DP, "($σ_i/σ_1$ = {dp_hsv_2}, {dp_hsv_3}, {dp_hsv_4}, {dp_hsv_5} for")
quote(DP, "(up to {dp_nyquist_khz} kHz, the Nyquist frequency of the {dp_dt_ms} ms plant step)")
quote(DP, "mode is exact to {red_tip_1_hinf_3f1} of the DC gain")
quote(
    DP,
    "(λ = {dp_lam}, η = {dp_eta},\ne_max = {dp_e_max1} / {dp_e_max2}, exact / 5%-off inverse, "
    "{dp_fref} Hz sine "
    "of amplitude {dp_amplitude}, control every\n{dp_every} steps of {dp_dt_ms} ms, {dp_steps} steps)",
)
quote(DP, "distributed rod ({dp_smc_elements} elements, {dp_smc_modes} modes)")
for _m, _tag in ((0.0, "rod"), (200.0, "tip")):
    for _n in (1, 2, 4, 8):
        number(f"dp_red_dc_{_tag}_{_n}", "dp_rod", f"DC gain error of {_n} modes with the static correction, "
               f"32 elements, M_L = {_m:g} kg")  # fmt: skip
for _label, _tag, _mass in (("preset rod, M_L = {dp_tip_mass}", "rod", ""), ("tip mass 200 kg", "tip", "")):
    for _n in (1, 2, 4, 8):
        _cols = ("hinf_3f1", "hinf_3f1_nostatic", "hinf_5k", "hinf_5k_nostatic", "chirp")
        _cells = " | ".join(f"{{red_{_tag}_{_n}_{_c}}}" for _c in _cols)
        quote(DP, f"| {_label} | {{red_{_tag}_f1}} | {_n} | {_cells} | {{dp_red_dc_{_tag}_{_n}}} |")


# ----------------------------------------------------------------------- adaptive: the distributed stage
@group(
    "ad_tracking",
    slow=True,
    how="hemkit.reproduce.ch7_control.adaptive_tracking(out, fast=False): its CSV's final weight errors and "
    "weight drifts (the RMS columns are group ch7_adaptive's)",
)
def ad_tracking() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import math

    from hemkit.reproduce import ch7_control

    rows = item_csv(lambda tmp: ch7_control.adaptive_tracking(tmp, False), "ch7_adaptive_tracking.csv")
    rows = [r for r in rows if r["diverged"] == "False"]
    col = [r for r in rows if r["plant"] == "collocated"]
    lumped = [r for r in rows if r["plant"] == "lumped"]
    first = [r for r in rows if r["plant"] == "non-collocated, first-mode measurement"]
    norms = [float(r["weight_error_norm_end"]) for r in col + lumped]
    drift = [float(r["weight_drift_vs_lumped"]) for r in col]
    drift_fm = [float(r["weight_drift_vs_lumped"]) for r in first]
    return {
        "ad_norm_min": min(norms) if norms else math.nan,
        "ad_norm_max": max(norms) if norms else math.nan,
        "ad_drift_col_max_pct": 100 * max(drift) if drift else math.nan,
        "ad_drift_fm_min_pct": 100 * min(drift_fm) if drift_fm else math.nan,
        "ad_drift_fm_max_pct": 100 * max(drift_fm) if drift_fm else math.nan,
        "ad_fm_runs": float(len(first)),
    }


for _k, _what in (
    ("ad_norm_min", "smallest final weight-error norm, lumped and collocated runs"),
    ("ad_norm_max", "largest"),
    (
        "ad_drift_col_max_pct",
        "largest final-weight drift collocated vs lumped [% of the lumped weight error]",
    ),
    ("ad_drift_fm_min_pct", "smallest drift, first-mode measurement [%]"),
    ("ad_drift_fm_max_pct", "largest drift, first-mode measurement [%]"),
    ("ad_fm_runs", "bounded first-mode-measurement runs"),
):
    number(_k, "ad_tracking", _what)


@group(
    "ad_stall",
    slow=True,
    how="hemkit.reproduce.ch5 fig_5_3's stall tests (full: 4x finer step, 3-tone reference, 4x longer run) "
    "and the seed run's implicit solve (evaluations, residuals)",
)
def ad_stall() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.reproduce import ch5

    base = ch5._base(False)
    projected = {law: ch5._run(False, law, projection=True, weight_bounds=(0.0, 10.0)) for law in ch5.LAWS}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = ch5._stall_findings(False, base, projected)
    final = {row[0]: [float(x) for x in row[1:6]] for row in m.rows}  # seed, finer, 3-tone, longer, projected
    fine = max(abs(f[1] / f[0] - 1) for f in final.values())
    rich = max(abs(f[2] / f[0] - 1) for f in final.values())
    return {
        "ad_refine": float(m.refine),
        "ad_fine_change_pct": 100 * fine,
        "ad_rich_change_pct": 100 * rich,
        "ad_gram_min_seed": float(m.gram_min["noncomposite"][0]),
        "ad_gram_min_rich": float(m.gram_min["noncomposite"][1]),
        "ad_big_index": float(m.big + 1),
        "ad_big_error": float(m.err_big),
        "ad_evals_mean": float(np.mean([base[law].evaluations.mean() for law in ch5.LAWS])),
        "ad_residual_max": float(max(np.abs(base[law].residuals).max() for law in ch5.LAWS)),
    }


for _k, _what in (
    ("ad_refine", "step refinement factor of the stall test"),
    ("ad_fine_change_pct", "largest change of the final weight error with the finer step [%], both laws"),
    ("ad_rich_change_pct", "largest change with the 3-tone reference [%], both laws"),
    ("ad_gram_min_seed", "smallest Gram eigenvalue (second half), non-composite, seed reference"),
    ("ad_gram_min_rich", "the same, 3-tone reference"),
    ("ad_big_index", "index (1-based) of the largest final weight error, non-composite"),
    ("ad_big_error", "that error"),
    ("ad_evals_mean", "model evaluations per step of the exact implicit solve, mean of both laws"),
    ("ad_residual_max", "largest control-law residual of the exact solve, both laws [force units]"),
):
    number(_k, "ad_stall", _what)


def _ad_setup() -> dict[str, float]:
    """The Ch. 5 set-up, the fast mode and the distributed stage (closed forms, no run)."""
    import inspect

    import numpy as np
    from docs_numbers import CH5_VARIANTS

    from hemkit.controllers.adaptive import N_TABULATION
    from hemkit.reproduce import ch5, ch7_control

    s = ch5.seed_ch5_setup(n_points=2)
    st = s["stage"]
    n_fast = ch5._sizes(True)[1]
    t_end = float(ch5.seed_ch5_setup(n_points=2)["timepts"][-1])
    h_fast = t_end / (n_fast - 1)
    out = {
        "ad_nodes": float(np.size(s["model"].coercive_nodes)),
        "ad_full_points": float(ch5._sizes(False)[1]),
        "ad_fast_points": float(n_fast),
        "ad_fast_margin_pct": 100 * (ch5.FAST_RANK_MARGIN - 1),
        "ad_tab": float(N_TABULATION),
        "ad_horizon_pi": t_end / np.pi,
        "ad_period": 2 * np.pi / s["reference"].angular_frequencies[0],
        "ad_newton_tol": s["noncomposite"].newton_tol,
        "ad_pole_seed": s["composite"].filter_pole,
        "ad_pole_fix": CH5_VARIANTS["composite, filter pole 1.0 (seed's suggested fix)"][2]["filter_pole"],
        "ad_proj_lower": s["composite"].weight_bounds[0],
        "ad_n_weights": float(s["true_weights"].size),
        "ad_h_fast": h_fast,
        "ad_nyquist_fast": np.pi / h_fast,
        "ad_stage_elements": float(
            inspect.signature(ch7_control.distributed_stage).parameters["n_elements"].default
        ),
        "ad_stage_modes": float(ch7_control.N_MODES),
        "ad_sweep_max": float(max(ch7_control.SWEEP)),
        "ad_rich_tones": float(len(ch5.RICH_REFERENCE.amplitudes)),
        "ad_t0": float(ch5.seed_ch5_setup(n_points=2)["timepts"][0]),
        **{f"ad_sweep_{i}": float(w) for i, w in enumerate(ch7_control.SWEEP)},
    }
    n = ch7_control.N_MODES
    for tag, frac in (("col", 1.0), ("half", 0.5)):
        p = ch7_control.distributed_stage(st, active_fraction=frac)  # as adaptive_plant's table
        ev = np.linalg.eigvals(p.state_matrix)
        ev = ev[np.imag(ev) > 0]
        ev = ev[np.argsort(np.abs(ev))]
        omega2 = -np.diag(p.state_matrix[n:, :n])
        share = p.output_vector[:n] * p.input_vector[n:] / omega2 * (-st.a1)
        for i in range(n):
            out[f"ad_{tag}_w{i + 1}"] = float(abs(ev[i]))
            out[f"ad_{tag}_zeta{i + 1}"] = float(-ev[i].real / abs(ev[i]))
            out[f"ad_{tag}_share{i + 1}"] = float(share[i])
    # linear interpolation of G_i = int phi_i: error <= h^2/8 max|phi_i'| for the narrowest component
    lo, hi = s["model"].interaction_range
    h = (hi - lo) / (N_TABULATION - 1)
    sd = min(s["basis"].interaction_scales) * s["basis"].interaction_std
    out["ad_tab_err"] = h**2 / 8 * np.exp(-0.5) / (sd**2 * np.sqrt(2 * np.pi))
    out["ad_col_w2_ratio"] = out["ad_col_w2"] / out["ad_col_w1"]
    out["ad_col_w3_ratio"] = out["ad_col_w3"] / out["ad_col_w1"]
    return out


@group("ad_setup", slow=False, how="hemkit.reproduce.ch5.seed_ch5_setup (2 points), its fast sizes, "
       "ch7_control.distributed_stage as adaptive_plant tabulates it")  # fmt: skip
def ad_setup() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    return _ad_setup()


for _k, _what in (
    ("ad_nodes", "coercive nodes of the threshold plant (seed_ch5_setup's default)"),
    ("ad_full_points", "points of the full run"),
    ("ad_fast_points", "points of the fast run"),
    ("ad_fast_margin_pct", "rankings closer than this are not decided in fast mode [%]"),
    ("ad_tab", "points of the E_I integral tables"),
    ("ad_horizon_pi", "horizon / pi"),
    ("ad_period", "reference period [s]"),
    ("ad_newton_tol", "the Newton solver's tolerance"),
    ("ad_pole_seed", "the composite law's filter pole (seed)"),
    ("ad_pole_fix", "the suggested fix's filter pole"),
    ("ad_proj_lower", "lower weight bound of the projection"),
    ("ad_n_weights", "basis weights"),
    ("ad_h_fast", "fast-mode step [s]"),
    ("ad_nyquist_fast", "its Nyquist frequency pi/h [rad/s]"),
    ("ad_stage_elements", "elements of the distributed stage's rod"),
    ("ad_stage_modes", "its modes"),
    ("ad_sweep_max", "highest reference frequency of the sweep [rad/s]"),
    ("ad_rich_tones", "tones of the richer reference"),
    ("ad_tab_err", "interpolation error bound h^2/8 max|phi_i'| of the E_I tables, narrowest component"),
    ("ad_t0", "start time [s]"),
    ("ad_col_w2_ratio", "second mode / first mode frequency, distributed stage"),
    ("ad_col_w3_ratio", "third mode / first mode frequency"),
    *((f"ad_sweep_{i}", f"reference frequency {i} of the sweep [rad/s]") for i in range(4)),
    *((f"ad_{t}_{q}{i}", f"distributed stage ({t}), mode {i}: {q}") for t in ("col", "half")
      for q in ("w", "zeta", "share") for i in (1, 2, 3)),
):  # fmt: skip
    number(_k, "ad_setup", _what)


@group(
    "ad_derived",
    slow=False,
    how="arithmetic on the values of groups ch5_variants, ch5_stall and ch7_adaptive as kept in "
    "docs/_numbers.json (themselves recomputed by the slow tests)",
)
def ad_derived() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import json

    v = {
        k: x["value"] for k, x in json.loads((ROOT / "docs" / "_numbers.json").read_text())["numbers"].items()
    }
    pairs = [(law, f) for law in ("noncomposite", "composite") for f in ("01", "05", "10", "20")]
    col = [v[f"ad7_col_{law}_{f}"] / v[f"ad7_lumped_{law}_{f}"] for law, f in pairs]
    fm = [v[f"ad7_firstmode_{law}_{f}"] / v[f"ad7_lumped_{law}_{f}"] for law, f in pairs]
    return {
        "ad_proj_above_pct": 100 * (v["v_co_proj_rms"] / v["v_nc_rms"] - 1),
        "ad_col_within_pct": 100 * max(abs(r - 1) for r in col),
        "ad_fm_ratio_min": min(fm),
        "ad_fm_ratio_max": max(fm),
        "ad_other_dirs": _ad_setup()["ad_n_weights"] - v["stall_excited"],
    }


for _k, _what in (
    ("ad_proj_above_pct", "composite with projection: last-period RMS above the non-composite's [%]"),
    ("ad_col_within_pct", "largest |collocated / lumped - 1| of the tip error, 8 runs [%]"),
    ("ad_fm_ratio_min", "smallest first-mode-measurement / lumped tip error"),
    ("ad_fm_ratio_max", "largest"),
    ("ad_other_dirs", "weights minus the excited Gram directions"),
):
    number(_k, "ad_derived", _what)


# ----------------------------------------------------------------------------- adaptive-control.md's quotes
quote(AD, "`--fast` keeps the {ad_nodes}\ncoercive nodes and takes a 4x step ({ad_fast_points} points)")
quote(AD, "for rankings closer than {ad_fast_margin_pct} % and")
quote(AD, "linear interpolation\n  in {ad_tab}-point tables, error <= {ad_tab_err} per regressor)")
quote(AD, "{ad_evals_mean} evaluations per step on average;\n  residual at most {ad_residual_max}.")
quote(AD, "step halving until |F| decreases, tolerance {ad_newton_tol})")
quote(AD, "| variant | last-period RMS y1 − y_d [m] | mean, last {ad_period} s [m] |")
quote(AD, "| composite (seed, filter pole {ad_pole_seed}) |")
quote(AD, "| composite, filter pole {ad_pole_fix} (seed's suggested fix) |")
quote(
    AD,
    "| composite, projection ≥ {ad_proj_lower}, pole {ad_pole_seed} | {v_co_proj_rms} | {v_co_proj_mean} | "
    "{v_co_proj_t80} | {v_co_proj_final} |\n  | composite, projection ≥ "
    "{ad_proj_lower}, pole {ad_pole_fix} |",
)
quote(AD, "| non-composite, projection ≥ {ad_proj_lower} |")
quote(
    AD,
    "adaptation ({v_co_proj_t80} s) and its best final weight error ({v_co_proj_final}) and brings its "
    "last-period RMS to\n  {v_co_proj_rms} m, near the non-composite's "
    "{v_nc_rms} (at {ad_nodes} coercive nodes "
    "it is {ad_proj_above_pct} % above;",
)
quote(AD, "The filter-pole fix alone costs {v_co_pole1_t80} s to 80 %.")
quote(AD, "of the {ad_n_weights} eigenvalues of the regressor Gram matrix")
quote(AD, "in the other {ad_other_dirs} it goes from")
quote(AD, "in those {stall_excited} excited directions")
quote(AD, "the continuum: the second and third modes at {ad_col_w2_ratio}× and {ad_col_w3_ratio}× the first")
quote(
    AD,
    "a {ad_refine}x finer step changes the final error by {ad_fine_change_pct} %; a {ad_rich_tones}-tone "
    "reference raises "
    "the smallest\n  Gram eigenvalue ({ad_gram_min_seed} → "
    "{ad_gram_min_rich}) but changes the final error by "
    "at most {ad_rich_change_pct} %",
)
quote(AD, "in the *largest* weight (ξ{ad_big_index},\n  {ad_big_error})")
quote(AD, "Projection lowers the final error to {v_nc_proj_final} / {v_co_proj_final}.")
quote(AD, "(the preset's PZT rod,\n{ad_stage_elements} linear elements, no tip spring)")
quote(AD, "its first {ad_stage_modes} modes (no static\ncorrection)")
quote(AD, "(zeta = {ad_col_zeta2}, {ad_col_zeta3})")
quote(AD, "the second mode carries {ad_col_share2} of the static gain")
quote(AD, "non-collocated) it carries {ad_half_share2},")
quote(
    AD,
    "{ad_full_points} points on [{ad_t0}, {ad_horizon_pi} pi], "
    "{ad_nodes}\ncoercive nodes; item ch7_adaptive_tracking",
)
quote(AD, "| plant | law | {ad_sweep_0} rad/s (seed) | {ad_sweep_1} | {ad_sweep_2} | {ad_sweep_3} |")
quote(AD, "The tip error is within {ad_col_within_pct} % of the lumped stage's")
quote(
    AD,
    "at every reference frequency up to {ad_sweep_max} rad/s (just below "
    "the first resonance, {stage_wn} rad/s)",
)
quote(
    AD,
    "by at most {ad_drift_col_max_pct} % of the lumped weight error\n  "
    "(the weight-error norms at T are the same "
    "to three digits, {ad_norm_min} to {ad_norm_max})",
)
quote(AD, "even at {ad_sweep_max} rad/s, just below the first resonance.")
quote(
    AD,
    "keeps all {ad_fm_runs} runs bounded, and the true tip error is {ad_fm_ratio_min} to {ad_fm_ratio_max} "
    "times the\n  lumped one; the final weights drift from the lumped run's by {ad_drift_fm_min_pct} to "
    "{ad_drift_fm_max_pct} % of the lumped weight",
)
quote(AD, "(the first mode holds {ad_half_share1} of the static gain")
quote(
    AD, "Nyquist frequency pi/h = {ad_nyquist_fast} rad/s coincides with the second mode ({ad_col_w2} rad/s)"
)


# ----------------------------------------------------------------------------- optimal-control.md
def _gk_exactness(rule) -> int:
    """Highest degree d with every monomial z^k, k <= d, integrated exactly (standard normal)."""
    import math

    import numpy as np

    z, w = np.asarray(rule.nodes).ravel(), np.asarray(rule.weights)
    d = -1
    for k in range(0, 60):
        exact = 0.0 if k % 2 else float(math.prod(range(k - 1, 0, -2)))  # (k-1)!! for even k
        if abs(w @ z**k - exact) > 1e-10 * (np.abs(w) @ np.abs(z) ** k):  # relative to the sum's terms
            break
        d = k
    return d


@group(
    "oc_setup",
    slow=True,
    how="hemkit.reproduce.ch6._setup and ch7_control._ch6 (full: the preset's grid), the defaults of "
    "ControlParameterization/TrackingProblem, hemkit.uq.genz_keister, ch7_control._gradient_check",
)
def oc_setup() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import dataclasses
    import inspect

    import numpy as np

    from hemkit.controllers.optimal import ControlParameterization, TrackingProblem
    from hemkit.params import load_preset
    from hemkit.reproduce import ch6, ch7_control
    from hemkit.uq import genz_keister

    defaults = {f.name: f.default for f in dataclasses.fields(TrackingProblem)}
    _, ctrl, _, field = ch6._setup(False)
    spec = np.abs(np.fft.rfft(field - field.mean()))
    plants, ctrl7, _ = ch7_control._ch6(False)
    lp = plants["distributed"].linear_part
    ev = np.abs(np.linalg.eigvals(lp.state_matrix))
    act = load_preset("pzt_90deg_smith2005").actuator
    from hemkit.plants import rod_actuator_coefficients

    a, b = rod_actuator_coefficients(act, load_preset("pzt_90deg_smith2005").material)
    half = plants["distributed, non-collocated"].linear_part
    out = {
        "oc_c": act.damping,
        "oc_pieces_default": float(inspect.signature(ControlParameterization).parameters["n_pieces"].default),
        "oc_dt_seed": ControlParameterization(5.0, 100).dt,
        "oc_c1": defaults["c1"],
        "oc_c2": defaults["c2"],
        "oc_field_bound_mv": defaults["field_bounds"][1] / 1e6,
        "oc_order": float(defaults["order"]),
        "oc_horizon": ctrl.horizon,
        "oc_pieces": float(ctrl.n_pieces),
        "oc_field_offset_mv": (field.max() + field.min()) / 2e6,
        "oc_field_amp_mv": (field.max() - field.min()) / 2e6,
        "oc_ref_hz": float(np.argmax(spec)) / (ctrl.timepts[-1] - ctrl.timepts[0]),
        "oc_cv_pct": 100 * ch6.CV,
        "oc_sobol_points": float(ch6.SOBOL_POINTS),
        "oc_sobol_rule": float(ch6.SOBOL_POINTS ** len(ch6.RANDOM)),
        "oc_n_random": float(len(ch6.RANDOM)),
        "oc_dist_states": float(lp.state_matrix.shape[0]),
        "oc_dist_modes": float(lp.state_matrix.shape[0] // 2),
        "oc_dist_elements": float(
            inspect.signature(ch7_control.distributed_rod_strain).parameters["n_elements"].default
        ),
        "oc_eig_min": float(ev.min()),
        "oc_eig_max": float(ev.max()),
        "oc_lumped_pole": abs(a),
        "oc_inv_dt": 1.0 / ctrl7.dt,
        "oc_static_ratio": float(lp.static_gain / (-b / a)),
        "oc_half_ratio": float(half.static_gain / lp.static_gain),
        "oc_rod_time": 1.0 / abs(a),
        "oc_grad_err": ch7_control._gradient_check(False),
        "oc_fast_horizon": ch6._setup(True)[1].horizon,
        "oc_fast_pieces": float(ch6._setup(True)[1].n_pieces),
        "oc7_horizon": ctrl7.horizon,
        "oc7_pieces": float(ctrl7.n_pieces),
        "oc7_dt": ctrl7.dt,
    }
    for level in (1, 2, 3, 4):
        r = genz_keister(level)
        out[f"oc_gk_{level}_n"] = float(np.size(r.weights))
        out[f"oc_gk_{level}_deg"] = float(_gk_exactness(r))
    return out


for _k, _what in (
    ("oc_c", "the preset's actuator damping c [N s/m]"),
    ("oc_pieces_default", "ControlParameterization's default n_pieces"),
    ("oc_dt_seed", "its default dt for T = 5 s, 100 pieces [s]"),
    ("oc_c1", "TrackingProblem's default c1"),
    ("oc_c2", "its default c2"),
    ("oc_field_bound_mv", "its default field bound [MV/m]"),
    ("oc_order", "its default collocation order"),
    ("oc_horizon", "ch6 full horizon [s]"),
    ("oc_pieces", "ch6 full pieces"),
    ("oc_field_offset_mv", "ch6 reference field offset [MV/m]"),
    ("oc_field_amp_mv", "ch6 reference field amplitude [MV/m]"),
    ("oc_ref_hz", "its frequency [Hz] (FFT peak)"),
    ("oc_cv_pct", "standard deviation of the random parameters [% of the preset value]"),
    ("oc_sobol_points", "Gauss-Hermite points per parameter of the Sobol PCE"),
    ("oc_sobol_rule", "points of its tensor rule"),
    ("oc_n_random", "random parameters of ch6"),
    ("oc_dist_states", "states of the reduced distributed rod (ch7_control)"),
    ("oc_dist_modes", "its modes"),
    ("oc_dist_elements", "its elements"),
    ("oc_eig_min", "smallest |eigenvalue| of the reduced rod [1/s]"),
    ("oc_eig_max", "largest [1/s]"),
    ("oc_lumped_pole", "lumped rod pole |a| [1/s]"),
    ("oc_inv_dt", "1/dt [1/s]"),
    ("oc_static_ratio", "reduced rod's static gain / lumped -b/a"),
    ("oc_half_ratio", "non-collocated static gain / collocated"),
    ("oc_rod_time", "rod time constant 1/|a| [s]"),
    ("oc_fast_horizon", "ch6 fast horizon [s]"),
    ("oc_fast_pieces", "ch6 fast pieces"),
    ("oc7_horizon", "ch7_control optimal horizon [s]"),
    ("oc7_pieces", "its pieces"),
    ("oc7_dt", "its step [s]"),
    ("oc_grad_err", "adjoint vs central differences on the distributed plant, 5 pieces (relative)"),
    *((f"oc_gk_{lv}_{q}", f"Genz-Keister level {lv}: {q}") for lv in (1, 2, 3, 4) for q in ("n", "deg")),
):
    number(_k, "oc_setup", _what)


@group(
    "oc_derived",
    slow=False,
    how="arithmetic on the values of group ch7_optimal as kept in docs/_numbers.json (recomputed by the "
    "slow tests)",
)
def oc_derived() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import json

    v = {
        k: x["value"] for k, x in json.loads((ROOT / "docs" / "_numbers.json").read_text())["numbers"].items()
    }
    rel = [abs(v[f"opt_dist_{c}_j"] / v[f"opt_lumped_{c}_j"] - 1) for c in ("det", "rand")]
    return {
        "oc_cost_within_pct": 100 * max(rel),
        "oc_noncol_j_ratio": v["opt_noncol_det_j"] / v["opt_lumped_det_j"],
    }


number("oc_cost_within_pct", "oc_derived", "largest |J_distributed / J_lumped - 1|, both problems [%]")
number("oc_noncol_j_ratio", "oc_derived", "J non-collocated / J lumped, deterministic")
quote(OC, "and J is {oc_noncol_j_ratio} times larger.")
quote(OC, "the {oc_order}-point rule's lowest")

quote(OC, "with c = {oc_c} N s/m, the preset's")
quote(OC, "$,\n{oc_dt_seed} s for the seed's 5 s and {oc_pieces_default} pieces)")
quote(OC, "(6.23), default c1 = {oc_c1}, c2 = {oc_c2};")
quote(OC, "(default ±{oc_field_bound_mv} MV/m, the preset's input range)")
quote(OC, "default {oc_order} as the seed")
quote(OC, "`--fast` (8 x 8, {oc_fast_horizon} s and {oc_fast_pieces} pieces,")
quote(
    OC,
    "({oc_gk_1_n}, {oc_gk_2_n}, {oc_gk_3_n}, {oc_gk_4_n}\npoints, exact to "
    "degree {oc_gk_1_deg}, {oc_gk_2_deg}, "
    "{oc_gk_3_deg}, {oc_gk_4_deg})",
)
quote(OC, "its Sobol indices use the same {oc_sobol_rule}-point\nrule")
quote(OC, "(0.000 at {oc_sobol_points} points)")
quote(
    OC,
    "E(t) = {oc_field_offset_mv} + {oc_field_amp_mv} sin(2πt) MV/m\n  ({oc_ref_hz} Hz, five periods in "
    "the {oc_horizon} s of Fig. 6.2)",
)
quote(OC, "the remaining\n  error is the {oc_pieces}-piece approximation")
quote(OC, "and a {oc_cv_pct} % standard\n  deviation")
quote(OC, "from a joint {oc_n_random}-parameter PCE")
quote(OC, "T = {oc7_horizon} s, {oc7_pieces} constant pieces, dt = {oc7_dt} s, reference from the lumped")
quote(
    OC,
    "distributed = the preset's rod on {oc_dist_elements}\nelements, {oc_dist_modes} modes with the static",
)
quote(OC, "on the {oc_dist_states}-state distributed plant equals central differences to {oc_grad_err}")
quote(OC, "(fields within {opt_dist_det_diff} MV/m, costs within {oc_cost_within_pct} %)")
quote(
    OC,
    "eigenvalues ({oc_eig_min} to {oc_eig_max} 1/s in magnitude) and the "
    "lumped rod's pole ({oc_lumped_pole} 1/s)",
)
quote(OC, "above the {oc_ref_hz} Hz reference and 1/dt = {oc_inv_dt} 1/s")
quote(OC, "(ratio\n  {oc_static_ratio})")
quote(OC, "the rod's own time scale (~{oc_rod_time} s).")
quote(OC, "is {oc_half_ratio} of the lumped one")
quote(OC, "(the field sits at its {oc_field_bound_mv} MV/m bound")
quote(OC, "warm-started at the deterministic optimum, {opt_lumped_rand_iter} iterations)")


def _literal(path: str, func: str, pattern: str) -> float:
    """A number written in function ``func`` of the file ``path`` (``pattern``'s first group).

    An input the text quotes (a setting written inside a function, not a module constant),
    read from the source without importing it (the cheap groups stay cheap).
    """
    text = (ROOT / path).read_text(encoding="utf-8")
    start = re.search(rf"^def {func}\(", text, re.M)
    if start is None:
        raise RuntimeError(f"{path}: no top-level function {func}")
    end = re.compile(r"^\S", re.M).search(text, start.end())  # the next top-level statement
    m = re.search(pattern, text[start.start() : end.start() if end else len(text)])
    if m is None:
        raise RuntimeError(f"{path}:{func}: {pattern!r} not found in its source")
    return float(m.group(1))


def _regime_inputs() -> dict[str, float]:
    """The settings of ch6._sensitive_regime and friends, read from their source (inputs, not results)."""
    f = ("src/hemkit/reproduce/ch6.py", "_sensitive_regime")
    b = ("benchmarks/bench_optimal.py", "main")
    top = _literal("src/hemkit/reproduce/ch6.py", "infeasible_reference", r"\(([\d.]+) \* top - mid\)")
    return {
        "oc_reg_horizon": _literal(*f, r"ControlParameterization\(([\d.]+), \d+, dt="),
        "oc_reg_pieces": _literal(*f, r"ControlParameterization\([\d.]+, (\d+), dt="),
        "oc_reg_c2": _literal(*f, r"\n\s*c2 = ([\d.e+]+)\n"),
        "oc_reg_c2_small": _literal(*f, r'solve_regime\("var", ([\d.]+), 1\.0\)'),
        "oc_reg_c2_std": _literal(*f, r'solve_regime\("std", ([\d.]+), 1\.0\)'),
        "oc_reg_maxiter": _literal(*f, r"maxiter=\d+ if fast else (\d+)"),
        "oc_fast_maxiter": _literal(*f, r"maxiter=(\d+) if fast else \d+"),
        # the infeasible reference: its peak (1.3 * top) above the strain reached with E_max held
        "oc_infeasible_pct": 100 * (top - 1),
        "oc_bench_horizon": _literal(*b, r"ctrl = ControlParameterization\(([\d.]+), \d+, dt="),
        "oc_bench_pieces": _literal(*b, r"ctrl = ControlParameterization\([\d.]+, (\d+), dt="),
        "oc_bench_dt": _literal(*b, r"ctrl = ControlParameterization\([\d.]+, \d+, dt=([\d.]+)\)"),
        "oc_bench_fd_params": _literal(*b, r"fd = np.empty\((\d+)\)"),
        "oc_bench_target": _literal(*b, r"target < (\d+) s"),
        "oc7_cv_pct": 100
        * _literal(
            "src/hemkit/reproduce/ch7_control.py", "_optimal_runs", r"Normal\(d, ([\d.]+) \* abs\(d\)\)"
        ),
        "oc_grad_pieces": _literal(
            "src/hemkit/reproduce/ch7_control.py",
            "_gradient_check",
            r"ControlParameterization\([\d.]+, (\d+),",
        ),
    }


@group(
    "oc_regime",
    slow=True,
    how="hemkit.reproduce.ch6._sensitive_regime(full: the preset's 80 x 80 grid, 200 iterations per solve), "
    "as ch6.sensitivity calls it: 4 cases x 3 random parameters",
)
def oc_regime() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.reproduce import ch6

    plant = ch6._setup(False)[0]
    dists = {n: ch6._dist(plant, n) for n in ch6.RANDOM}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg = ch6._sensitive_regime(plant, dists, False)
    sols = list(reg.solutions.values())
    return {
        "oc_reg_spread": reg.spread,
        "oc_reg_spread_c2_small": reg.spread_c2_small,
        "oc_reg_spread_no_final": reg.spread_no_final,
        "oc_reg_spread_std": reg.spread_std,
        "oc_reg_c2_used": reg.c2,
        "oc_reg_stopped": float(reg.n_stopped + sum(not r.success for r in sols)),
        "oc_reg_iter_max": float(max(r.n_iterations for r in sols)),
    }


for _k, _what in (
    ("oc_reg_spread", "J_var, c2 = 1e6, final-position term: largest difference of the optima [MV/m]"),
    ("oc_reg_spread_c2_small", "the same with c2 = 10 [MV/m]"),
    ("oc_reg_spread_no_final", "c2 = 1e6 without the final-position term [MV/m]"),
    ("oc_reg_spread_std", "J_std, c2 = 10, final-position term [MV/m]"),
    ("oc_reg_c2_used", "c2 of the regime (ch6._Regime.c2)"),
    ("oc_reg_stopped", "solves of the regime that stopped before converging"),
    ("oc_reg_iter_max", "most iterations of the first case's solves"),
):
    number(_k, "oc_regime", _what)


@group(
    "oc_inputs",
    slow=False,
    how="the settings of hemkit.reproduce.ch6._sensitive_regime, read from its source",
)
def oc_inputs() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    return _regime_inputs()


for _k, _what in (
    ("oc_reg_horizon", "the regime's horizon T [s]"),
    ("oc_reg_pieces", "its constant pieces"),
    ("oc_reg_c2", "its variance weight c2"),
    ("oc_reg_c2_small", "the ablation's small c2 (the seed's)"),
    ("oc_reg_c2_std", "c2 of the J_std case"),
    ("oc_reg_maxiter", "maxiter per solve, full mode"),
    ("oc_fast_maxiter", "maxiter per solve, --fast"),
    ("oc_infeasible_pct", "ch6.infeasible_reference: its peak above the strain reached with E_max held [%]"),
    ("oc_bench_horizon", "benchmarks/bench_optimal.py: horizon [s]"),
    ("oc_bench_pieces", "its pieces"),
    ("oc_bench_dt", "its step [s]"),
    ("oc_bench_fd_params", "parameters of its finite-difference gradient"),
    ("oc_bench_target", "its target for the J_var optimisation [s]"),
    ("oc_grad_pieces", "pieces of ch7_control._gradient_check's control"),
    ("oc7_cv_pct", "ch7_control._optimal_runs: d's standard deviation [% of the preset value]"),
):
    number(_k, "oc_inputs", _what)


@group("ad_newton", slow=True, how="hemkit.reproduce.ch5 fig_5_4's plain-Newton runs (full, both laws)")
def ad_newton() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.reproduce import ch5

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain = [ch5._run(False, law, solver="newton_plain") for law in ch5.LAWS]
        grid_exact = ch5._run(False, "noncomposite", method="slow_input")  # fig_5_4's E_I grid, exact solve
    return {
        "ad_plain_field_mv": max(float(np.abs(r.inputs).max()) for r in plain) / 1e6,
        "ad_grid_residual": float(np.abs(grid_exact.residuals).max()),
    }


number(
    "ad_plain_field_mv",
    "ad_newton",
    "largest field of the plain-Newton runs [MV/m] (fig_5_4 prints it as %.0f)",
)
number("ad_grid_residual", "ad_newton", "largest control-law residual, exact solve on the 48 x 48 E_I grid")
quote(AD, "(residual up to one cell's\n  weight, {ad_grid_residual} in force units at 48 x 48)")
quote(AD, "Plain Newton without step control diverges to fields of ~{ad_plain_field_mv} MV/m.")


@group(
    "ad_fast",
    slow=True,
    how="hemkit.reproduce.ch7_control.adaptive_tracking(out, fast=True): the first-mode-measurement runs",
)
def ad_fast() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import math

    from hemkit.reproduce import ch7_control

    rows = item_csv(lambda tmp: ch7_control.adaptive_tracking(tmp, True), "ch7_adaptive_tracking.csv")
    first = {
        (r["law"], r["reference_rad_s"]): r
        for r in rows
        if r["plant"] == "non-collocated, first-mode measurement"
    }
    lumped = {(r["law"], r["reference_rad_s"]): r for r in rows if r["plant"] == "lumped"}
    bounded = [k for k, r in first.items() if r["diverged"] == "False"]
    ratio = [float(first[k]["rms_last_period_m"]) / float(lumped[k]["rms_last_period_m"]) for k in bounded]
    return {
        "ad_fast_bounded": float(len(bounded)),
        "ad_fast_ratio_min": min(ratio) if ratio else math.nan,
        "ad_fast_ratio_max": max(ratio) if ratio else math.nan,
    }


number("ad_fast_bounded", "ad_fast", "bounded first-mode-measurement runs in fast mode")
number("ad_fast_ratio_min", "ad_fast", "smallest last-period tip error first-mode / lumped, fast mode")
number("ad_fast_ratio_max", "ad_fast", "largest")
quote(
    AD,
    "({ad_fast_points} points, h = {ad_h_fast} s) all {ad_fast_bounded} runs stay bounded too, but the "
    "tip error is {ad_fast_ratio_min}\n  to {ad_fast_ratio_max} times the lumped one; at this step the",
)


# ------------------------------------------------------------------------- sec. 10: the benchmark's counts
@group(
    "dp_bench",
    slow=True,
    how="benchmarks/bench_distributed.py's runs without the timing (80 x 80, 5000 steps, implicit coupling): "
    "table evaluations (+ one per plant step) and fixed-point iterations per update",
)
def dp_bench() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    import hemkit as hk
    from hemkit.loops.sliding_mode import build_sliding_mode_models, simulate_closed_loop
    from hemkit.plants import DistributedRod

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        plant, inv, rod = build_sliding_mode_models(grid=hk.GridParams(80, 80), dt=1e-4, control_every=10)
    t = 1e-4 * np.arange(5000)
    w = 20 * np.pi
    yd, dyd = 1e-4 * np.sin(w * t) + 4e-4, 1e-4 * w * np.cos(w * t)
    dist = DistributedRod.from_preset(n_elements=16)
    plants = {"rod": (rod, 1), **{f"m{m}": (dist.reduce(m), m) for m in (1, 4, 8)}}
    plants["full"] = (dist.state_space(), 0)
    out = {}
    for key, (act, m) in plants.items():
        ctrl = hk.SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.56184)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", hk.HemkitWarning)
            r = simulate_closed_loop(plant, act, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv)
        out[f"dpb_{key}_evals"] = float(int(r.evaluations.sum()) + t.size)
        out[f"dpb_{key}_its"] = float(r.iteration_stats()["mean"])
        out[f"dpb_{key}_states"] = float(act.n_states)
        out[f"dpb_{key}_modes"] = float(m)
    out["dpb_full_elements"] = float(dist.n_elements)
    return out


for _key in ("rod", "m1", "m4", "m8", "full"):
    for _q, _what in (("evals", "table evaluations + plant steps"), ("its", "fixed-point iterations/update"),
                      ("states", "plant states"), ("modes", "modes")):  # fmt: skip
        number(f"dpb_{_key}_{_q}", "dp_bench", f"bench_distributed, {_key}: {_what}")
number("dpb_full_elements", "dp_bench", "elements of the full mesh")
quote(DP, "| lumped rod (4.3), {dpb_rod_states} state | 204.9 | 1.00 | {dpb_rod_evals} | {dpb_rod_its} |")
quote(
    DP,
    "| distributed, {dpb_m1_modes} mode ({dpb_m1_states} states) | 208.9 | 1.02 | "
    "{dpb_m1_evals} | {dpb_m1_its} |",
)
quote(
    DP,
    "| distributed, {dpb_m4_modes} modes ({dpb_m4_states} states) | 207.2 | 1.01 | "
    "{dpb_m4_evals} | {dpb_m4_its} |",
)
quote(
    DP,
    "| distributed, {dpb_m8_modes} modes ({dpb_m8_states} states) | 217.9 | 1.06 | "
    "{dpb_m8_evals} | {dpb_m8_its} |",
)
quote(
    DP,
    "| distributed, full {dpb_full_elements}-element mesh ({dpb_full_states} states) | 224.5 | 1.10 | "
    "{dpb_full_evals} | {dpb_full_its} |",
)
quote(AD, "now default to {ad_nodes}\ncoercive nodes on the threshold plant")
quote(AD, "the numbers below are at {ad_nodes}.")
quote(DP, "The evaluation counts, {dpb_m1_evals} to {dpb_rod_evals} per run")


@group(
    "ad_integration",
    slow=True,
    how="hemkit.reproduce.ch5.integration_convergence(out, fast=False): ch5_integration_convergence.csv, "
    "max |y1 - y1_ref| against the h/8 reference, explicit Euler and exact ZOH at h, h/2, h/4",
)
def ad_integration() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import math

    from hemkit.reproduce import ch5

    rows = item_csv(lambda tmp: ch5.integration_convergence(tmp, False), "ch5_integration_convergence.csv")
    err = {(r["law"], r["integrator"], r["step"]): float(r["max |y1 - y1_ref| [m]"]) for r in rows}
    out = {}
    for law in ch5.LAWS:
        out[f"ad_int_gain_{law}"] = err[law, "euler", "h/1"] / err[law, "zoh", "h/1"]
        for integ in ("zoh", "euler"):
            e = [err[law, integ, f"h/{f}"] for f in (1, 2, 4)]
            orders = (math.log2(e[0] / e[1]), math.log2(e[1] / e[2]))
            out[f"ad_int_order_{law}_{integ}_lo"] = min(orders)
            out[f"ad_int_order_{law}_{integ}_hi"] = max(orders)
    return out


for _law in ("noncomposite", "composite"):
    number(
        f"ad_int_gain_{_law}",
        "ad_integration",
        f"{_law}: explicit Euler / exact-ZOH error at the seed's step",
    )
    for _i in ("zoh", "euler"):
        for _e in ("lo", "hi"):
            number(f"ad_int_order_{_law}_{_i}_{_e}", "ad_integration", f"{_law}, {_i}: observed order, {_e}")
quote(
    AD,
    "At the seed's step the exact-ZOH loop's output is\n  {ad_int_gain_noncomposite}× closer to a fine "
    "reference (h/8) than explicit Euler's for the non-composite law\n  and about as close "
    "({ad_int_gain_composite}×) for the composite law",
)
quote(
    AD,
    "(observed orders between successive halvings\n  {ad_int_order_noncomposite_zoh_lo}–"
    "{ad_int_order_noncomposite_zoh_hi} (ZOH) and {ad_int_order_noncomposite_euler_lo}–"
    "{ad_int_order_noncomposite_euler_hi} (Euler), non-composite;\n  {ad_int_order_composite_zoh_lo}–"
    "{ad_int_order_composite_zoh_hi} and {ad_int_order_composite_euler_lo}–"
    "{ad_int_order_composite_euler_hi}, composite;",
)
quote(OC, "final-position J_var, T = {oc_reg_horizon} s, {oc_reg_pieces} pieces, c2 = {oc_reg_c2}\n")
quote(
    OC,
    "full resolution, {oc_reg_maxiter} iterations per solve): with c2 = {oc_reg_c2_used} and the "
    "final-position "
    "term the optima\n  for τ, ε_R^Δ, d random differ by {oc_reg_spread} MV/m; with c2 = {oc_reg_c2_small} "
    "and the "
    "final-position term by only\n  {oc_reg_spread_c2_small} MV/m; with c2 = {oc_reg_c2_used} and *no* "
    "final-position term by {oc_reg_spread_no_final} MV/m. It is the large variance\n  weight c2, not the "
    "final-position error (T = {oc_reg_horizon} s), that does it;",
)
quote(
    OC,
    "at the seed's\n  c2 = {oc_reg_c2_std} (final-position term on) the optima differ by "
    "{oc_reg_spread_std} MV/m",
)
quote(OC, "pieces, {oc_fast_maxiter} iterations, ")


@group(
    "oc_rate_jump",
    slow=False,
    how="the slope jump c2 exp(-c2 fc)/tau of the activation rate (2.30) at f = -fc "
    "(hemkit._kernels.adjoint._rate_slope) over the coercive nodes of RodStrainPlant.from_preset()'s grid",
)
def oc_rate_jump() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.plants import RodStrainPlant

    cell = RodStrainPlant.from_preset()._args()
    fc, (_, c1, c2) = cell[3], cell[5]
    jump = c2 * np.exp(-c2 * fc) * c1
    return {"oc_jump_min": float(jump.min()), "oc_jump_max": float(jump.max())}


number(
    "oc_jump_min", "oc_rate_jump", "smallest slope jump over the preset grid's coercive nodes [1/(s J/m^3)]"
)
number("oc_jump_max", "oc_rate_jump", "largest (at the smallest coercive node) [1/(s J/m^3)]")
quote(OC, "by γ e^{−γF_c}/τ\n(from {oc_jump_min} to {oc_jump_max} 1/(s J/m³) over the coercive nodes")


@group(
    "oc_adjoint",
    slow=True,
    how="tests/test_optimal.py's adjoint-vs-central-differences cases (8 x 8 grid, "
    "T = 0.5 s, 10 pieces, its random start and its 3 checked components) and its forward-kernel case",
)
def oc_adjoint() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import sys

    import numpy as np

    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from tests import test_optimal as t  # its parametrised cases, helpers and plant, not copies

    from hemkit.models import Ferroelectric90

    plant = t.RodStrainPlant.from_preset(grid=t.GRID)
    mark = next(
        m for m in t.test_adjoint_gradient_matches_finite_differences.pytestmark if m.name == "parametrize"
    )
    errs = []
    for basis, kw in mark.args[1]:
        prob = t.small_problem(plant, basis, **kw)
        x = np.random.default_rng(3).uniform(-1.8e6, 1.8e6, prob.control.n_params)
        g = prob.evaluate(x).gradient
        idx = [0, 3, prob.control.n_params - 1]
        fd = t.fd_gradient(prob, x, idx)
        errs.append(float(np.max(np.abs(g[idx] - fd) / np.abs(fd))))
    # the forward kernel against the model (test_forward_kernel_matches_the_model's input)
    tt = 0.01 * np.arange(80)
    u = 0.5e6 + 0.25e6 * np.sin(2 * np.pi * tt) - 1.6e6 * (tt > 0.4)
    sim = plant.simulate(0.01, u)
    m = Ferroelectric90.from_preset(grid=t.GRID, rates="activation")
    r = m.simulate(tt, u, m.initial_state("poled"))
    fwd = float(np.max(np.abs(sim["material_strain"] - r.strain)) / np.max(np.abs(r.strain)))
    return {"oc_adj_cases": float(len(errs)), "oc_adj_err_min": min(errs), "oc_adj_err_max": max(errs),
            "oc_fwd_err": fwd}  # fmt: skip


number("oc_adj_cases", "oc_adjoint", "cost variants of test_adjoint_gradient_matches_finite_differences")
number("oc_adj_err_min", "oc_adjoint", "smallest max relative |adjoint - central FD| over the variants")
number("oc_adj_err_max", "oc_adjoint", "largest")
number("oc_fwd_err", "oc_adjoint", "forward kernel vs Ferroelectric90.simulate: max |diff| / max |strain|")


@group(
    "oc_det",
    slow=True,
    how="the deterministic Ch. 6 problem (ch6._setup(False): preset 80 x 80 grid, T = 5 s, "
    "100 pieces) solved from 0 V/m as ch6._solutions and benchmarks/bench_optimal.py do; at its optimum "
    "J_var's two norms with each ch6.RANDOM parameter random (4-point rule)",
)
def oc_det() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.controllers.optimal import TrackingProblem, solve_tracking
    from hemkit.reproduce import ch6

    plant, ctrl, ref, _ = ch6._setup(False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        det = solve_tracking(TrackingProblem(plant, ctrl, ref), start=np.zeros(ctrl.n_params), maxiter=200)
        out = {"oc_det_iter": float(det.n_iterations), "oc_det_evals": float(det.n_evaluations)}
        for n in ch6.RANDOM:
            prob = TrackingProblem(plant, ctrl, ref, uncertain={n: ch6._dist(plant, n)}, objective="var")
            o = prob.evaluate(det.params, gradient=False)
            out[f"oc_det_c2_{_SHORT[n]}"] = o.norm_mean / o.norm_variance
            out[f"oc_det_var_{_SHORT[n]}"] = o.norm_variance
    return out


_SHORT = {"relaxation_time": "tau", "remanence_strain_delta": "eps", "piezoelectric_constant": "d"}
number("oc_det_iter", "oc_det", "L-BFGS-B iterations of the deterministic optimisation from 0 V/m")
number("oc_det_evals", "oc_det", "its cost evaluations")
for _n, _s in _SHORT.items():
    number(f"oc_det_c2_{_s}", "oc_det", f"{_n} random: c2 at which c2 ||y_var|| = ||y_avg|| at that optimum")
    number(f"oc_det_var_{_s}", "oc_det", f"{_n} random: ||y_var|| (a strain^2) at that optimum")


@group(
    "oc_sobol_fast",
    slow=True,
    how="ch6 --fast: the deterministic optimum (ch6._solutions(True)'s solve) and "
    "ch6._sobol at it with a 2-point and the 3-point Gauss-Hermite rule per parameter",
)
def oc_sobol_fast() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.controllers.optimal import TrackingProblem, solve_tracking
    from hemkit.reproduce import ch6

    plant, ctrl, ref, _ = ch6._setup(True)
    dists = {n: ch6._dist(plant, n) for n in ch6.RANDOM}
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        det = solve_tracking(TrackingProblem(plant, ctrl, ref), maxiter=_regime_inputs()["oc_fast_maxiter"])
        saved = ch6.SOBOL_POINTS
        try:
            for pts in (2, saved):
                ch6.SOBOL_POINTS = pts  # _sobol reads the module constant
                s1 = ch6._sobol(plant, ctrl, ref, dists, det.inputs)[2]
                out[f"oc_sobol_tau_{pts}"] = float(s1[ch6.RANDOM.index("relaxation_time"), 0])
        finally:
            ch6.SOBOL_POINTS = saved
    out["oc_sobol_points_small"] = 2.0
    return out


number(
    "oc_sobol_tau_2", "oc_sobol_fast", "--fast: tau's first-order index on the tracking error, 2-point rule"
)
number("oc_sobol_tau_3", "oc_sobol_fast", "the same with ch6.SOBOL_POINTS (3) points")
number("oc_sobol_points_small", "oc_sobol_fast", "the smaller rule compared (points per parameter)")


@group(
    "oc_noncol",
    slow=True,
    how="ch7_control._optimal_runs(False)'s non-collocated deterministic solve "
    "(80 x 80, T = 5 s, 100 pieces, maxiter 200): pieces at the upper field bound",
)
def oc_noncol() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.controllers.optimal import TrackingProblem, solve_tracking
    from hemkit.reproduce import ch7_control

    plants, ctrl, ref = ch7_control._ch6(False)
    prob = TrackingProblem(plants["distributed, non-collocated"], ctrl, ref)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = solve_tracking(prob, maxiter=200)
    top = prob.field_bounds[1]
    return {"oc_noncol_at_bound_pct": 100 * float(np.mean(r.params >= top * (1 - 1e-9))),
            "oc_noncol_iter": float(r.n_iterations)}  # fmt: skip


number("oc_noncol_at_bound_pct", "oc_noncol", "non-collocated optimum: pieces at the upper field bound [%]")
number("oc_noncol_iter", "oc_noncol", "its iterations (the table's 11)")


# ----------------------------------------------------------------------------- distributed-plant.md, more
@group(
    "dp_inputs",
    slow=False,
    how="settings written in hemkit.reproduce.ch7.reduction and ch4._models, read from their source",
)
def dp_inputs() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    red = ("src/hemkit/reproduce/ch7.py", "reduction")
    modes = [_literal(*red, rf"modes = \((?:\d+, ){{{i}}}(\d+)") for i in range(4)]
    out = {f"dp_red_m{i}": m for i, m in enumerate(modes)}
    out["dp_red_tip_mass"] = _literal(*red, r'\("tip mass \d+ kg", ([\d.]+)\)')
    out["dp_inv_err_pct"] = 100 * _literal(
        "src/hemkit/reproduce/ch4.py", "_models", r"inverse_error=([\d.]+)"
    )
    return out


for _i in range(4):
    number(f"dp_red_m{_i}", "dp_inputs", f"ch7.reduction: the table's modes, entry {_i}")
number("dp_red_tip_mass", "dp_inputs", "ch7.reduction: the heavy tip mass [kg]")
number("dp_inv_err_pct", "dp_inputs", "ch4._models: case 2's inverse parameter error [%]")
# the modes column: one template per plant spanning its four full rows (a row alone differs from its
# neighbours only in numbers, so it would match four times)
for _p, _lab, _dc in (
    ("red_rod", "preset rod, M_L = 0", "rod"),
    ("red_tip", "tip mass {dp_red_tip_mass} kg", "tip"),
):
    _cols = ("hinf_3f1", "hinf_3f1_nostatic", "hinf_5k", "hinf_5k_nostatic", "chirp")
    _rows = [
        f"| {_lab} | {{{_p}_f1}} | {{dp_red_m{_i}}} | "
        + " | ".join(f"{{{_p}_{_m}_{_c}}}" for _c in _cols)
        + f" | {{dp_red_dc_{_dc}_{_m}}} |"
        for _i, _m in enumerate((1, 2, 4, 8))
    ]
    quote(DP, "\n".join(_rows))
quote(DP, "exact / {dp_inv_err_pct}%-off inverse")


@group(
    "dp_energy",
    slow=True,
    how="tests/test_distributed_plant.py's two energy cases (12 elements, 400 "
    "trapezoidal steps of T_1/25), their helpers; the measured deviations",
)
def dp_energy() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import math
    import sys

    import numpy as np

    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from tests import test_distributed_plant as t

    rod = t._rod(tip_stiffness=0.5 * t.E * t.A / t.L, n_elements=12)
    h = 2 * math.pi / rod.natural_frequencies(1)[0] / 25
    q, v = t._free_response(rod, h, 400)
    en = np.array([t._field_energy(rod, qi, vi) for qi, vi in zip(q, v, strict=True)])
    kin = np.array([t._field_energy(rod, 0 * qi, vi) for qi, vi in zip(q, v, strict=True)])
    rod = t._rod(tip_stiffness=0.5 * t.E * t.A / t.L, tip_damping=0.3 * math.sqrt(t.E * t.A / t.L * t.M_TIP),
                 kelvin_voigt=2e-7 * t.E, n_elements=12)  # fmt: skip
    h = 2 * math.pi / rod.natural_frequencies(1)[0] / 25
    q, v = t._free_response(rod, h, 400)
    ed = np.array([t._field_energy(rod, qi, vi) for qi, vi in zip(q, v, strict=True)])
    lost = h * np.cumsum([t._dissipation(rod, vi) for vi in 0.5 * (v[1:] + v[:-1])])
    return {
        "dp_energy_drift": float(np.max(np.abs(en / en[0] - 1))),
        "dp_energy_kinetic_pct": float(100 * kin.max() / en[0]),
        "dp_energy_damped": float(np.max(np.abs(ed[1:] - ed[0] + lost)) / ed[0]),
        "dp_energy_bound": t.ENERGY_IDENTITY,
    }


number("dp_energy_drift", "dp_energy", "undamped: max |E_k / E_0 - 1| over the 400 steps")
number("dp_energy_kinetic_pct", "dp_energy", "undamped: largest kinetic energy [% of E_0]")
number("dp_energy_damped", "dp_energy", "damped: max |E_k - E_0 + h sum P(v_mid)| / E_0")
number("dp_energy_bound", "dp_energy", "the tests' bound ENERGY_IDENTITY")
quote(
    DP,
    "undamped, E\nis constant to {dp_energy_drift} over 400 steps of T_1/25 while up to "
    "{dp_energy_kinetic_pct}% of it "
    "moves into kinetic\nenergy; damped, E_k − E_0 equals −h Σ P(v̄) with P the field's dissipated power to "
    "{dp_energy_damped} E_0 (the tests' bound is {dp_energy_bound} for both).",
)


# ----------------------------------------------------------------------------- adaptive-control.md, more
@group(
    "ad_inputs",
    slow=False,
    how="settings written in hemkit.reproduce.ch5 / ch5_stall, read from their source",
)
def ad_inputs() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    ch5 = "src/hemkit/reproduce/ch5.py"
    return {
        "ad_frac_findings_pct": 100 * _literal(ch5, "_stall_findings", r"time_to_fraction\(([\d.]+)\)"),
        "ad_frac_variants_pct": 100 * _literal(ch5, "adaptive_variants", r"time_to_fraction\(([\d.]+)\)"),
        "ad_excite_threshold": _literal(
            "src/hemkit/reproduce/ch5_stall.py", "excitation_split", r"threshold=([\d.e-]+)\)"
        ),  # fmt: skip
    }


number("ad_frac_findings_pct", "ad_inputs", "ch5._stall_findings: the weight-error fraction timed [%]")
number("ad_frac_variants_pct", "ad_inputs", "ch5.adaptive_variants: the same [%] (the table's column)")
number(
    "ad_excite_threshold",
    "ad_inputs",
    "ch5_stall.excitation_split: excited eigenvalues, fraction of the largest",
)
quote(AD, "the weight error falls to {ad_frac_findings_pct}% of its initial")
quote(AD, "| mean, last {ad_period} s [m] | {ad_frac_variants_pct} % time [s] |")
quote(AD, "The filter-pole fix alone costs {v_co_pole1_t80} s to {ad_frac_variants_pct} %.")
quote(AD, "$\\int_0^T W W^T dt$ are ≥ {ad_excite_threshold} of the largest")


@group(
    "ad_loop",
    slow=False,
    how="NanopositioningStage.loop_system of ch5.seed_ch5_setup's stage (filter "
    "pole 0.1): the states of the stage's own loop system",
)
def ad_loop() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.reproduce import ch5

    st = ch5.seed_ch5_setup(n_points=2)["stage"]
    return {"ad_loop_states": float(st.loop_system(0.1)[0].shape[0])}


number("ad_loop_states", "ad_loop", "states of the seed stage's loop system (stage + filter state K)")
quote(AD, "to the previous {ad_loop_states}-state kernel written for it (")


# optimal-control.md: the quotes of the groups above
quote(
    OC,
    "The gradient matches central finite differences to\n{oc_adj_err_min}–{oc_adj_err_max} relative "
    "(largest over "
    "the three checked components of each of the {oc_adj_cases} cost variants of",
)
quote(OC, "with direct rates to {oc_fwd_err} (relative to the largest strain).")
quote(
    OC,
    "since a {oc_sobol_points_small}-point rule gives τ a first-order index of {oc_sobol_tau_2} on the "
    "tracking "
    "error ({oc_sobol_tau_3} at",
)
quote(OC, "amplitude scaled until its peak is {oc_infeasible_pct} % above the strain")
quote(
    OC,
    "strain to a strain² (at the Ch. 6 deterministic optimum ‖ỹ_var‖ = {oc_det_var_d} with d random,\n  "
    "{oc_det_var_eps} with ε_R^Δ random, {oc_det_var_tau} with τ random).",
)
quote(
    OC,
    "that takes c2 = {oc_det_c2_eps} with ε_R^Δ random, {oc_det_c2_d} with d random and {oc_det_c2_tau} "
    "with τ\n"
    "  random (units).",
)
quote(
    OC, "80 × 80 grid, T = {oc_bench_horizon} s, {oc_bench_pieces} pieces, dt = {oc_bench_dt} s; ranges over"
)
quote(OC, "| J_var + gradient, {oc_order} Gauss–Hermite points (serial / thread pool) |")
quote(OC, "| one-sided finite-difference gradient, {oc_bench_fd_params} parameters |")
quote(OC, "| full optimisation, deterministic ({oc_det_iter} iterations, {oc_det_evals} evaluations) |")
quote(OC, "| full optimisation, J_var with τ random (target < {oc_bench_target} s) |")
quote(OC, "| lumped rod | d random ({oc7_cv_pct} %), J_avg |")
quote(OC, "| distributed, collocated | d random ({oc7_cv_pct} %), J_avg |")
quote(OC, "(relative, at a non-trivial {oc_grad_pieces}-piece control).")
quote(OC, "bound on {oc_noncol_at_bound_pct} % of the pieces)")


# ----------------------------------------------------------------------------- baselines.md
BL = "docs/baselines.md"


@group(
    "bl_bench_rows",
    slow=False,
    how="the rows of benchmarks/bench_baselines.py's table (label and model "
    "size, read from its source) and the thermal HEM's fitted parameters (_baseline_models._HEM_NAMES)",
)
def bl_bench_rows() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    b = ("benchmarks/bench_baselines.py", "main")
    out = {}
    for i in range(2):  # (label, model(n)) with the label's n equal to the model's
        pi_row, pre_row = (
            r'\("PI, (\d+) plays", pi_model\(\1\)\)',
            r'\("Preisach, (\d+) cells[^"]*", preisach_model\(\1\)\)',
        )
        skip_pi = rf'(?:\("PI, \d+ plays", pi_model\(\d+\)\),\s*){{{i}}}'
        skip_pre = rf'(?:\("Preisach, \d+ cells[^"]*", preisach_model\(\d+\)\),\s*){{{i}}}'
        out[f"blb_pi_{i}"] = _literal(*b, skip_pi + pi_row)
        out[f"blb_pre_{i}"] = _literal(*b, skip_pre + pre_row)
    out["blb_gpi"] = _literal(*b, r'\("GPI \(tanh envelope\), (\d+) plays", pi_model\(\1, True\)\)')
    text = (ROOT / "src" / "hemkit" / "reproduce" / "_baseline_models.py").read_text(encoding="utf-8")
    thermal = re.search(r'"thermal": \(([^)]*)\)', text).group(1)
    out["bl_hem_thermal_names"] = float(len(re.findall(r'"\w+"', thermal)))
    return out


for _k, _what in (
    ("blb_pi_0", "bench_baselines: plays of its first PI row"),
    ("blb_pi_1", "plays of its second PI row"),
    ("blb_pre_0", "cells of its first Preisach row"),
    ("blb_pre_1", "cells of its second Preisach row"),
    ("blb_gpi", "plays of its GPI row"),
    (
        "bl_hem_thermal_names",
        "parameters hemkit compare fits for the thermal HEM (without the output offset)",
    ),
):
    number(_k, "bl_bench_rows", _what)
# the table's rows differ in numbers only: the first of a pair is found after the header, the second
# after the first row's (timing) cells, which are therefore written into these templates
quote(BL, "|---:|\n| PI, {blb_pi_0} plays | {bl_pi_12_params} |")
quote(BL, "| 8 | 133 | 8 |\n| PI, {blb_pi_1} plays | {bl_pi_50_params} |")
quote(BL, "| GPI, {blb_gpi} plays | {bl_gpi_12_params} |")
quote(BL, "| 131 | — |\n| Preisach, {blb_pre_0} cells ({bl_preisach_16_relays} relays) |")
quote(BL, "| 94 | 783 | — |\n| Preisach, {blb_pre_1} cells ({bl_preisach_64_relays} relays) |")
quote(BL, "values at {blb_pre_0} cells, {bl_memory_64} at {blb_pre_1} cells on a decaying sine)")
quote(BL, "| HEM 180°, 40x40 shifted table (hemkit) | {bl_hem_thermal_names} + offset |")


@group(
    "bl_rate",
    slow=True,
    how="the HEM world's true model (_baseline_models._truth_models('HEM', fast=True): "
    "16x16, thermal) with the preset's relaxation time: peak-to-peak output of two cycles of a 2 MV/m sine "
    "from the depoled state at 0.1 and 10 Hz, 100 samples per cycle as the fast world's records",
)
def bl_rate() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.params import load_preset
    from hemkit.reproduce._baseline_models import E_MAX, _signals, _truth_models

    tau = load_preset("pzt_180deg_smith2005").material.relaxation_time
    per = round(1 / _signals(True)[0])  # samples per cycle
    out = {"bl_rate_f_lo": 0.1, "bl_rate_f_hi": 10.0}
    for key, f in (("lo", 0.1), ("hi", 10.0)):
        dt = 1 / (f * per)
        m, init = _truth_models("HEM", True, tau, dt)
        t = dt * np.arange(2 * per + 1)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            y = m.simulate(t, E_MAX * np.sin(2 * np.pi * f * t), initial_state=init).outputs[0]
        out[f"bl_rate_ptp_{key}"] = float(np.ptp(y))
    return out


for _k, _what in (
    ("bl_rate_f_lo", "the slow sine's frequency [Hz]"),
    ("bl_rate_f_hi", "the fast sine's frequency [Hz]"),
    ("bl_rate_ptp_lo", "peak-to-peak output at the slow frequency [C/m^2]"),
    ("bl_rate_ptp_hi", "the same at the fast frequency [C/m^2]"),
):
    number(_k, "bl_rate", _what)
quote(
    BL,
    "With the\n  preset's {p_pzt_180deg_smith2005_relaxation_time} s the loop barely changes between "
    "{bl_rate_f_lo} and "
    "{bl_rate_f_hi} Hz (peak-to-peak {bl_rate_ptp_lo} vs\n  {bl_rate_ptp_hi} C/m^2 at 16x16); at "
    "{bl_tau_world} s the rate",
)


@group(
    "bl_selffit",
    slow=True,
    how="tests/test_compare.py::test_fit_hem_recovers_athermal_parameters' "
    "noise-free self-fit (athermal slow-input HEM, 16x16, 801 samples, offset 0.01): RMS of its residual "
    "after the skipped samples, in % of the record's loop height",
)
def bl_selffit() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    import hemkit as hk
    from hemkit.reproduce.baselines import fit_hem

    p = hk.load_preset("pzt_180deg_smith2005")  # the test's set-up, as written there
    m = hk.Ferroelectric180(
        p.material, p.densities, hk.GridParams(16, 16), rates="athermal", method="slow_input"
    )
    t = np.linspace(0, 4, 801)
    u = 2e6 * np.sin(2 * np.pi * t) * (1 - 0.15 * t)
    y = m.simulate(t, u, initial_state="depoled").outputs[0] + 0.01
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = fit_hem(t, u, y, rates="athermal", skip=50)
    r = fit.model.simulate(t, u, initial_state="depoled").outputs[0] + fit.offset - y
    return {"bl_selffit_pct": float(100 * np.sqrt(np.mean(r[50:] ** 2)) / np.ptp(y[50:]))}


number("bl_selffit_pct", "bl_selffit", "noise-free athermal self-fit: RMS residual [% of the loop height]")
quote(BL, "a noise-free self-fit still\nleaves {bl_selffit_pct} % RMS of the loop height.")


@group(
    "ad_regressors",
    slow=True,
    how="tests/test_adaptive.py::test_default_regressors_within_0p01_of_a_fine_reference extended to the "
    "whole seed run (ch5.seed_ch5_setup, 12,000 steps), both laws, 192 (default) and 48 coercive nodes on "
    "the "
    "threshold plant: each run's nine regressors against the test's independent reference (_fine_regressors, "
    "2000 nodes) along that run's own input; the reference against 4000 nodes and the test's window (the "
    "first 1250 steps) on the default non-composite run",
)
def ad_regressors() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import sys

    import numpy as np

    from hemkit.loops.adaptive import simulate_adaptive
    from hemkit.params import GridParams
    from hemkit.reproduce.ch5 import seed_ch5_setup

    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from tests.test_adaptive import _fine_regressors

    test = ("tests/test_adaptive.py", "test_default_regressors_within_0p01_of_a_fine_reference")
    window = int(_literal(*test, r'\["timepts"\]\[:(\d+)\]'))
    out = {"ad_reg_bound": _literal(*test, r"errs\[None\] <= ([\d.]+) <"), "ad_reg_ref_nodes": 2000.0,
           "ad_reg_check_nodes": 4000.0}  # fmt: skip
    for name, kw in (("192", {}), ("48", {"grid": GridParams(48, 48)})):
        s = seed_ch5_setup(**kw)
        out[f"ad_reg_nodes_{name}"] = float(np.size(s["model"].coercive_nodes))
        for law in ("noncomposite", "composite"):
            args = (s["basis"], s["true_weights"], s["initial_weights"], s["timepts"], s["reference"])
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = simulate_adaptive(s[law], s["stage"], s["model"], *args)
            err = np.abs(r.regressors - _fine_regressors(s["basis"], r.inputs[0], 2000)).max(axis=0)
            out[f"ad_reg_err_{name}_{law}"] = float(err.max())
            out[f"ad_reg_err_{name}_{law}_first"] = float(err[:window].max())
            if name == "192" and law == "noncomposite":
                u = r.inputs[0][:window]
                conv = _fine_regressors(s["basis"], u, 2000) - _fine_regressors(s["basis"], u, 4000)
                out["ad_reg_ref_conv"] = float(np.abs(conv).max())
    return out


for _k, _what in (
    ("ad_reg_bound", "the test's bound on the default regressors' error"),
    ("ad_reg_ref_nodes", "Gauss-Legendre nodes in ln F_c of the independent reference"),
    ("ad_reg_check_nodes", "nodes of the finer reference it is checked against"),
    ("ad_reg_ref_conv", "max |reference - finer reference|, default non-composite run, first period"),
    *(
        (f"ad_reg_err_{_n}_{_l}{_w}", f"{_n} coercive nodes, {_l} run: max |W - reference|{_h}")
        for _n in ("192", "48")
        for _l in ("noncomposite", "composite")
        for _w, _h in (("", ", whole run"), ("_first", ", first reference period"))
    ),
    ("ad_reg_nodes_192", "coercive nodes of the default threshold plant"),
    ("ad_reg_nodes_48", "the previous default"),
):
    number(_k, "ad_regressors", _what)
quote(
    AD,
    "a {ad_reg_ref_nodes}-node\nGauss–Legendre rule in ln F_c; converged to {ad_reg_ref_conv} against "
    "{ad_reg_check_nodes} nodes over the first reference period) along the seed's\nwhole run, the nine "
    "regressors "
    "($W_k \\le 1$) were off by up to {ad_reg_err_48_noncomposite} (non-composite run) and "
    "{ad_reg_err_48_composite} (composite)\nat the previous default of {ad_reg_nodes_48} coercive nodes. At "
    "{ad_reg_nodes_192} nodes they are within {ad_reg_err_192_noncomposite} and {ad_reg_err_192_composite}\n"
    "({ad_reg_err_192_noncomposite_first} and {ad_reg_err_192_composite_first} over the first reference "
    "period, "
    "which the test bounds by {ad_reg_bound};",
)


@group(
    "ad_filtered",
    slow=True,
    how="the seed's composite run (ch5.seed_ch5_setup(), 12,000 points, default "
    "integration): V = H[W] rebuilt from the recorded regressors with the kernel's filter recursion "
    "(loops.adaptive.regressor_gram's 'filtered'), checked by y2 = K + V xi_true; its largest |V|^2 and "
    "h G |V|^2",
)
def ad_filtered() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.loops.adaptive import simulate_adaptive
    from hemkit.reproduce.ch5 import seed_ch5_setup

    s = seed_ch5_setup()
    c = s["composite"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = simulate_adaptive(c, s["stage"], s["model"], s["basis"], s["true_weights"], s["initial_weights"],
                              s["timepts"], s["reference"])  # fmt: skip
    h = float(r.timepts[1] - r.timepts[0])
    decay = np.exp(-c.filter_pole * h)
    v = np.zeros_like(r.regressors)
    for n in range(1, v.shape[1]):  # V_n = decay V_{n-1} + (1 - decay)/lambda W_{n-1}, as the kernel
        v[:, n] = decay * v[:, n - 1] + (1 - decay) / c.filter_pole * r.regressors[:, n - 1]
    miss = np.abs(r.outputs[1] - r.filtered_known - r.true_weights @ v).max() / np.abs(r.outputs[1]).max()
    if not miss < 1e-9:
        raise RuntimeError(f"V does not satisfy y2 = K + V xi (relative {miss:.1e}): the rebuild is wrong")
    vv = float((v**2).sum(axis=0).max())
    return {"ad_v2_max": vv, "ad_hgv2": h * c.prediction_gain * vv}


number("ad_v2_max", "ad_filtered", "largest |V|^2 along the seed's composite run")
number("ad_hgv2", "ad_filtered", "h G |V|^2 there (explicit Euler is stable below 2)")
quote(
    AD,
    "`-G V e`: $|V|^2$ reaches {ad_v2_max}, so the explicit\n  composite step has $h G |V|^2$ = {ad_hgv2} "
    "at the "
    "seed's step",
)


#: the by-hand variations of the non-collocated adaptive run (adaptive-control.md, "Non-collocated"):
#: (active fraction L_p/L, modes, step refinement)
_NONCOL_VARIANTS = ((0.5, 2, 1), (0.75, 3, 1), (0.9, 3, 1), (0.5, 3, 4))


@group(
    "ad_noncol_hand",
    slow=True,
    how="simulate_adaptive on 16 coercive nodes (ch5.seed_ch5_setup, 12,000 "
    "points over the seed's horizon, 4x as many for the finer step), both laws, the seed's reference, on "
    "ch7_control.distributed_stage(active_fraction, n_modes) measured at the tip: each variant of "
    "_NONCOL_VARIANTS must diverge (ch7_control._diverged on the tip error), else the group raises",
)
def ad_noncol_hand() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.loops.adaptive import simulate_adaptive
    from hemkit.params import GridParams
    from hemkit.reproduce import ch7_control as c7
    from hemkit.reproduce.ch5 import seed_ch5_setup

    base = seed_ch5_setup(grid=GridParams(16, 16))
    kept = set()
    for frac, modes, finer in _NONCOL_VARIANTS:
        s = seed_ch5_setup(grid=GridParams(16, 16), n_points=(base["timepts"].size - 1) * finer + 1)
        plant = c7.distributed_stage(s["stage"], active_fraction=frac, n_modes=modes)
        for law in c7.LAWS:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                args = (s["basis"], s["true_weights"], s["initial_weights"], s["timepts"], s["reference"])
                r = simulate_adaptive(s[law], s["stage"], s["model"], *args, plant=plant)
            if not c7._diverged(c7._tip_error(r, plant)):
                raise RuntimeError(f"{law} on L_p/L = {frac}, {modes} modes, step/{finer} does not diverge")
        kept.add(frac)
    fr = sorted(f for f in kept if f != 0.5)
    return {"ad_hand_nodes": float(base["model"].coercive_nodes.size), "ad_hand_modes": 2.0,
            "ad_hand_frac_0": fr[0], "ad_hand_frac_1": fr[1], "ad_hand_finer": 4.0}  # fmt: skip


for _k, _what in (
    ("ad_hand_nodes", "coercive nodes of the by-hand runs"),
    ("ad_hand_modes", "the reduced variant's modes (diverges)"),
    ("ad_hand_frac_0", "an active fraction that diverges too"),
    ("ad_hand_frac_1", "another"),
    ("ad_hand_finer", "the step refinement that diverges too"),
):
    number(_k, "ad_noncol_hand", _what)
quote(
    AD,
    "by hand (simulate_adaptive\n  on {ad_hand_nodes} coercive nodes, not part of reproduce) it also "
    "diverges with "
    "{ad_hand_modes} modes, with active fractions\n  {ad_hand_frac_0} and {ad_hand_frac_1} (later: the "
    "second mode's "
    "share shrinks) and with a {ad_hand_finer}x finer step.",
)
