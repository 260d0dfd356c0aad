"""The control groups of tools/docs_numbers.py: numbers of the distributed, optimal, adaptive docs.

The documents are docs/distributed-plant.md, docs/optimal-control.md and docs/adaptive-control.md.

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

import csv
import re
import tempfile
import warnings
from pathlib import Path

from docs_numbers import group, number, quote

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

    tmp = Path(tempfile.mkdtemp(prefix="numbers_ctl_"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ch7.smc_on_distributed(tmp, False)
    with (tmp / "ch7_smc.csv").open(encoding="utf-8") as fh:
        rows = list(csv.reader(fh))[1:]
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

    tmp = Path(tempfile.mkdtemp(prefix="numbers_ctl_"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ch7.plant_checks(tmp, False)
    with (tmp / "ch7_frequencies.csv").open(encoding="utf-8") as fh:
        rows = list(csv.reader(fh))[1:]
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
