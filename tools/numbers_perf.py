"""The performance groups of tools/docs_numbers.py: what the benchmark documents print besides timings.

The documents: docs/performance-notes.md, docs/realtime.md and docs/tracking-inverse.md.

Loaded by ``tools/docs_numbers.py`` (its plug-in hook); values in ``docs/_numbers_perf.json``.
Timings are not recomputed here (they are machine-dependent; the documents name the machine and
the ``benchmarks/`` script of each table). What a benchmark prints *besides* its timings is
deterministic and is computed here the way the benchmark computes it (same preset, grid,
signal, levels), mostly by calling the benchmark's or the reproduction's own functions:

- ``perf_tracking`` (slow): ``hemkit.reproduce.ch7_tracking.comparison_rows`` and
  ``tradeoff_rows`` (what ``benchmarks/bench_tracking_inverse.py`` sections 1-2 print), full
  40 x 40 cases, one timing repeat (the times are not used): errors, evaluations per step,
  maximum evaluations, the noise case's rms errors and input steps; also Table 3.2's
  evaluation counts in docs/performance-notes.md (``benchmarks/bench_inverse.py`` section 1:
  the same biased minor loops x 8 and models at 40 x 40);
- ``perf_codegen`` (slow): ``hemkit export-c``'s compensator built as the command builds it
  (``hemkit.codegen.command._compensator``, default options), ``generate_c``'s
  ``table_bytes`` / ``state_bytes`` and the length of ``hem.c``, with
  ``hemkit.tables.seed_table_bytes`` for the seed-formula table bytes;
- ``perf_bands`` (slow): the band fractions of ``benchmarks/bench_tables.py`` sections 1b, 1c
  and 1d (mean table band of the levels visited, cells whose state changes in any bit, cells the
  settle loop updates), computed with the benchmark's own inputs and helpers;
- ``perf_evals`` (slow): evaluations per step of ``benchmarks/bench_inverse.py`` sections 2
  and 5 and ``bench_tracking_inverse.py`` section 3 (a compensator or batch inverse on the
  benchmark's sine references);
- ``perf_consts`` (cheap): constants of the code the documents quote (the worst-case bounds,
  ``BAND_MAX_ACTIVE``, the flush interval).

    PYTHONPATH=src python tools/docs_numbers.py --groups perf_tracking,perf_codegen
"""

from __future__ import annotations

import contextlib
import math
import sys
import warnings
from pathlib import Path

from docs_numbers import group, number, quote, repo_module

ROOT = Path(__file__).resolve().parents[1]
PERF, RT, TI = "docs/performance-notes.md", "docs/realtime.md", "docs/tracking-inverse.md"


def _bench(name: str):
    """Import ``benchmarks/<name>.py`` (once; its ``_common`` helpers on the path)."""
    return repo_module(f"benchmarks/{name}.py", folder_on_path=True)


# ----------------------------------------------------------------------------- the tracking inverse
#: (tag, printed case, M) of bench_tracking_inverse's section 1, in the order of comparison_rows
_CASES = (("p129", "180° P", 129), ("p257", "180° P", 257), ("p513", "180° P", 513),
          ("p1025", "180° P", 1025), ("s257", "90° strain", 257))  # fmt: skip
_METHODS = (("bis", "bisection"), ("warm", "warm bisection"), ("one", "one-step"))
#: (tag, printed variant, rho/s^2 tag) of section 2, in the order of tradeoff_rows
_TRADE = (("bis", "bisection", "0", 1), *((f"{v}_{f}_{h}", "one-step" if h == 1 else "predictive", f, h)
          for f in ("0p1", "1", "10") for h, v in ((1, "one"), (2, "pred"), (3, "pred"))))  # fmt: skip


@group(
    "perf_tracking",
    slow=True,
    how="hemkit.reproduce.ch7_tracking comparison_rows(False) and tradeoff_rows(False) (40 x 40, "
    "biased minor loops x 8, M = 129-1025; 90° sine 20,000 steps; noise case seed 1), one repeat",
)
def perf_tracking() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.reproduce import ch7_tracking as ct

    out: dict[str, float] = {}
    built = []  # (reps, steps) of each 180° case comparison_rows builds
    case180 = ct.case180

    def recording(n_levels, fast, reps):
        m, t, ref, e = case180(n_levels, fast, reps)
        built.append((reps, t.size - 1))
        return m, t, ref, e

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ct.case180 = recording
        try:
            rows = ct.comparison_rows(False, repeats=1)
        finally:
            ct.case180 = case180
        trade, s = ct.tradeoff_rows(False, repeats=1)
    if len(set(built)) != 1:
        raise RuntimeError(f"comparison_rows' 180° cases differ in length: {built}")
    it = iter(rows)
    same = 0
    for tag, _, m in _CASES:
        for mt, _ in _METHODS:
            r = next(it)
            out[f"ti_m_{tag}"] = float(r[1])
            out[f"ti_err_{tag}_{mt}"] = r[3]
            out[f"ti_rms_{tag}_{mt}"] = r[4]
            out[f"ti_ev_{tag}_{mt}"] = r[5]
            out[f"ti_max_{tag}_{mt}"] = float(r[6])
            same += mt == "one" and bool(r[8])
            assert r[1] == m, (r[1], m)
    out["ti_same_levels_cases"] = float(same)
    p = [c[0] for c in _CASES if c[0].startswith("p")]
    one = [out[f"ti_ev_{c}_one"] for c in p + ["s257"]]
    bis = [out[f"ti_ev_{c}_bis"] for c in p + ["s257"]]
    warm = [out[f"ti_ev_{c}_warm"] for c in p + ["s257"]]
    out["ti_one_ev_min"], out["ti_one_ev_max"] = min(one), max(one)
    out["ti_bis_ev_min"], out["ti_bis_ev_max"] = min(bis), max(bis)
    out["ti_warm_ev_min"], out["ti_warm_ev_max"] = min(warm), max(warm)
    rb = [a / b for a, b in zip(one, bis, strict=True)]
    rw = [a / b for a, b in zip(one, warm, strict=True)]
    out["ti_one_vs_bis_min"], out["ti_one_vs_bis_max"] = min(rb), max(rb)
    out["ti_one_vs_warm_min"], out["ti_one_vs_warm_max"] = min(rw), max(rw)
    worst = [out[f"ti_max_{c}_one"] for c in p]
    out["ti_one_worst_min"], out["ti_one_worst_max"] = min(worst), max(worst)
    rms180 = [out[f"ti_rms_{c}_{mt}"] for c in p for mt, _ in _METHODS]
    out["ti_rms180_min"], out["ti_rms180_max"] = min(rms180), max(rms180)
    out["ti_rms90"] = max(out[f"ti_rms_s257_{mt}"] for mt, _ in _METHODS)
    out["ti_rms90_min"] = min(out[f"ti_rms_s257_{mt}"] for mt, _ in _METHODS)
    from hemkit.signals import biased_minor_loops

    out["ti_reps_180"], out["ti_steps_180"] = map(float, built[0])
    if out["ti_steps_180"] != out["ti_reps_180"] * biased_minor_loops()[1].size - 1:
        raise RuntimeError("the 180° case is not the biased minor loops repeated")
    out["tt_noise_pct"] = 100 * ct.NOISE
    # the trade-off case
    out["ti_s"] = s
    for (tag, _, ftag, _h), r in zip(_TRADE, trade, strict=True):
        assert (r[1], r[2]) == (float(ftag.replace("p", ".")), _h), (r[1], r[2], ftag)
        out[f"tt_clean_{tag}"] = r[3]
        out[f"tt_noisy_{tag}"] = r[4]
        out[f"tt_du_{tag}"] = r[5]
        out[f"tt_ev_{tag}"] = r[6]
    # the clean inverse's rms input step (the exact inverse of the clean reference)
    m, t, clean, _e = ct.case180(257, False, 1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rc = ct.invert(m, t, clean, initial_state="poled")
    du = np.diff(rc.inputs[1:])
    out["tt_du_clean"] = float(np.sqrt(np.mean(du * du)))
    out["tt_du_noise_ratio"] = out["tt_du_bis"] / out["tt_du_clean"]
    out["tt_du_ratio_10_3"] = out["tt_du_pred_10_3"] / out["tt_du_bis"]
    ev = [out[f"tt_ev_pred_{f}_{h}"] / out[f"tt_ev_one_{f}_1"] for f in ("0p1", "1", "10") for h in (2, 3)]
    out["tt_horizon_ev_ratio_min"], out["tt_horizon_ev_ratio_max"] = min(ev), max(ev)
    evs = [out[f"tt_ev_pred_{f}_{h}"] for f in ("0p1", "1", "10") for h in (2, 3)]
    out["tt_horizon_ev_min"], out["tt_horizon_ev_max"] = min(evs), max(evs)
    # Table 3.2 of performance-notes (bench_inverse section 1: the same model and input at 40 x 40)
    for tag, _, m_ in _CASES[:4]:
        out[f"t32_worst_{tag}"] = float(math.ceil(math.log2(m_ + 1)))
        out[f"t32_passes_{tag}"] = out[f"ti_ev_{tag}_bis"] + 1.0
    return out


for _tag, _case, _m in _CASES:
    number(f"ti_m_{_tag}", "perf_tracking", "number of input levels M of the case [-]")
    for _mt, _meth in _METHODS:
        number(f"ti_err_{_tag}_{_mt}", "perf_tracking", f"{_case} M={_m} {_meth}: max |error| [C/m^2 or -]")
        number(f"ti_rms_{_tag}_{_mt}", "perf_tracking", f"{_case} M={_m} {_meth}: rms error [C/m^2 or -]")
        number(f"ti_ev_{_tag}_{_mt}", "perf_tracking", f"{_case} M={_m} {_meth}: mean evaluations per step")
        number(f"ti_max_{_tag}_{_mt}", "perf_tracking", f"{_case} M={_m} {_meth}: max evaluations in a step")
for _k, _what in (
    ("ti_same_levels_cases", "cases where one-step chose the bisection's level at every step"),
    ("ti_one_ev_min", "one-step: smallest mean evaluations per step over the five cases"),
    ("ti_one_ev_max", "one-step: largest mean evaluations per step"),
    ("ti_bis_ev_min", "cold bisection: smallest mean evaluations per step"),
    ("ti_bis_ev_max", "cold bisection: largest mean evaluations per step"),
    ("ti_warm_ev_min", "warm bisection: smallest mean evaluations per step"),
    ("ti_warm_ev_max", "warm bisection: largest mean evaluations per step"),
    ("ti_one_vs_bis_min", "one-step / cold bisection mean evaluations, smallest over the cases"),
    ("ti_one_vs_bis_max", "one-step / cold bisection mean evaluations, largest"),
    ("ti_one_vs_warm_min", "one-step / warm bisection mean evaluations, smallest"),
    ("ti_one_vs_warm_max", "one-step / warm bisection mean evaluations, largest"),
    ("ti_one_worst_min", "one-step: smallest per-case maximum evaluations, 180° cases"),
    ("ti_one_worst_max", "one-step: largest per-case maximum evaluations, 180° cases"),
    ("ti_rms180_min", "180° cases: smallest rms error of the three methods [C/m^2]"),
    ("ti_rms180_max", "180° cases: largest rms error of the three methods [C/m^2]"),
    ("ti_rms90", "90° case: largest rms strain error of the three methods [-]"),
    ("ti_rms90_min", "90° case: smallest rms strain error of the three methods [-]"),
    ("ti_s", "trade-off case: s = median |dP/dE| of the clean reference [C/m^2 per V/m]"),
    ("tt_du_clean", "trade-off case: rms input step of the exact inverse of the clean reference [V/m]"),
    ("tt_du_noise_ratio", "rms input step of the bisection on the noisy reference / on the clean one"),
    ("tt_du_ratio_10_3", "rms input step, predictive rho = 10 s^2 N = 3 / bisection"),
    ("tt_horizon_ev_ratio_min", "predictive / one-step evaluations at the same rho, smallest"),
    ("tt_horizon_ev_ratio_max", "predictive / one-step evaluations at the same rho, largest"),
    ("tt_horizon_ev_min", "predictive variants: smallest evaluations per step"),
    ("tt_horizon_ev_max", "predictive variants: largest evaluations per step"),
):
    number(_k, "perf_tracking", _what)
for _tag, _var, _f, _h in _TRADE:
    for _c, _what in (("clean", "rms error vs clean [C/m^2]"),
                      ("noisy", "rms error vs noisy [C/m^2]"), ("du", "rms input step [V/m]"),
                      ("ev", "mean evaluations per step")):  # fmt: skip
        number(f"tt_{_c}_{_tag}", "perf_tracking", f"trade-off {_var} ({_tag}): {_what}")
for _tag, _, _m in _CASES[:4]:
    number(f"t32_worst_{_tag}", "perf_tracking", f"bisection worst case ceil(log2(M + 1)), M = {_m}")
    number(f"t32_passes_{_tag}", "perf_tracking", f"bisection mean passes (evaluations + commit), M = {_m}")
    quote(PERF, f"| {_m} | {{t32_worst_{_tag}}} | {{ti_ev_{_tag}_bis}} | {{t32_passes_{_tag}}} | "
                f"{{ti_ev_{_tag}_warm}} |")


# ----------------------------------------------------------------------------- generated C
#: (tag, preset, printed model, grid) of docs/realtime.md's memory table
_EXPORTS = tuple((f"{k}_{n}", p, lab, n) for n in (16, 40, 80)
                 for k, p, lab in (("p180", "pzt_180deg_smith2005", "180°"),
                                   ("p90", "pzt_90deg_smith2005", "90°")))  # fmt: skip


@group(
    "perf_codegen",
    slow=True,
    how="hemkit export-c's default compensator (codegen.command._compensator: K = 257, shifted, depoled, "
    "warm start, band auto) per preset and grid; generate_c's table_bytes / state_bytes, len(hem.c)",
)
def perf_codegen() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from argparse import Namespace

    from hemkit.codegen import generate_c
    from hemkit.codegen.command import _compensator
    from hemkit.tables import seed_table_bytes

    out = {}
    for tag, preset, _, n in _EXPORTS:
        args = Namespace(preset=preset, grid=n, levels=None, dt=1e-4, table="shifted", rates=None,
                         output=None, initial_state="depoled", warm_start=True, band="auto")  # fmt: skip
        comp, desc = _compensator(args)
        gen = generate_c(comp, prefix="hem", description=desc)
        lmul = 3 if tag.startswith("p90") else 1
        k = comp.model.table.inputs.n_levels
        out[f"cx_seed_{tag}"] = float(lmul * seed_table_bytes("shifted", n, n, k))
        out[f"cx_const_{tag}"] = float(gen.table_bytes)
        out[f"cx_state_{tag}"] = float(gen.state_bytes)
        out[f"cx_text_{tag}"] = len(gen.source.encode()) / 1e6
        out[f"cx_levels_{tag}"] = float(k)
    return out


for _tag, _p, _lab, _n in _EXPORTS:
    number(f"cx_seed_{_tag}", "perf_codegen", f"{_lab} {_n}x{_n}: table bytes by the seed formula [B]")
    number(f"cx_const_{_tag}", "perf_codegen", f"{_lab} {_n}x{_n}: generate_c table_bytes [B]")
    number(f"cx_state_{_tag}", "perf_codegen", f"{_lab} {_n}x{_n}: generate_c state_bytes [B]")
    number(f"cx_text_{_tag}", "perf_codegen", f"{_lab} {_n}x{_n}: size of the generated hem.c [MB]")
    quote(RT, f"| {_lab} | {_n}x{_n} | {{cx_seed_{_tag}}} | {{cx_const_{_tag}}} | {{cx_state_{_tag}}} | "
              f"{{cx_text_{_tag}}} MB |")  # fmt: skip
number("cx_levels_p180_40", "perf_codegen", "levels K of the exported default table [-]")
quote(RT, "(K = {cx_levels_p180_40} levels, shifted table; const data adds")


# ----------------------------------------------------------------------------- code constants
@group("perf_consts", slow=False, how="constants of hemkit's code (inverse.bisection, tables, _kernels)")
def perf_consts() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit._kernels.cells import FLUSH, FLUSH_EVERY
    from hemkit._kernels.ferro180 import SHRINK_EVERY
    from hemkit._kernels.inverse import N_SLOTS
    from hemkit._kernels.realtime import H_Y0, H_Y1
    from hemkit.inverse.bisection import tracking_worst_case
    from hemkit.models.realtime import _ALIGN
    from hemkit.tables import BAND_ALIGN, BAND_MAX_ACTIVE, BAND_ROW_COST

    return {
        "pc_worst_257": float(tracking_worst_case(257)),
        "pc_worst_129": float(tracking_worst_case(129)),
        "pc_bis_worst_129": float(math.ceil(math.log2(130))),
        "pc_band_max_active": BAND_MAX_ACTIVE,
        "pc_band_row_cost": float(BAND_ROW_COST),
        "pc_flush_every": float(FLUSH_EVERY),
        "pc_flush": FLUSH,
        "pc_align_bytes": float(8 * _ALIGN),
        "pc_band_align": float(BAND_ALIGN),
        "pc_shrink_every": float(SHRINK_EVERY),
        "pc_h_y0": float(H_Y0),
        "pc_h_y1": float(H_Y1),
        "pc_n_slots": float(N_SLOTS),
    }


number("pc_worst_257", "perf_consts", "tracking_worst_case(257) [evaluations]")
number("pc_worst_129", "perf_consts", "tracking_worst_case(129) [evaluations]")
number("pc_bis_worst_129", "perf_consts", "bisection bound ceil(log2(130)) [evaluations]")
number("pc_band_max_active", "perf_consts", "hemkit.tables.BAND_MAX_ACTIVE [-]")
number("pc_band_row_cost", "perf_consts", "hemkit.tables.BAND_ROW_COST [cells per row]")
number("pc_flush_every", "perf_consts", "_kernels.cells.FLUSH_EVERY [steps]")
number("pc_h_y0", "perf_consts", "_kernels.realtime.H_Y0 (buffer slot of output 0)")
number("pc_h_y1", "perf_consts", "_kernels.realtime.H_Y1 (buffer slot of output 1)")
number("pc_n_slots", "perf_consts", "_kernels.inverse.N_SLOTS: arrays the inverse loop passes as arguments")


# ----------------------------------------------------------------------------- tracking-inverse prose
quote(TI, "biased minor loops × {ti_reps_180} ({ti_steps_180} steps)")
quote(TI, "`E = 1 + sin(2π k / 1000)` MV/m for `ch7_tracking.case90(False, steps=20_000)` steps, "
          "M = {ti_m_s257}.")
quote(TI, "rms errors {ti_rms180_min}–{ti_rms180_max} C/m² and {ti_rms90} for all three methods")
quote(TI, "at every step on all {ti_same_levels_cases} cases.)")
quote(TI, "{ti_one_ev_min}–{ti_one_ev_max} per step against {ti_bis_ev_min}–{ti_bis_ev_max} for\n  the cold "
          "bisection ({ti_one_vs_bis_min}–{ti_one_vs_bis_max}x) and {ti_warm_ev_min}–{ti_warm_ev_max} "
          "for the "
          "warm-started bracket ({ti_one_vs_warm_min}–{ti_one_vs_warm_max}x)")  # fmt: skip
quote(TI, "worst steps took {ti_one_worst_min}–{ti_one_worst_max} evaluations here, more than the bound at\n"
          "  M = {ti_m_p129} ({ti_max_p129_one} vs {ti_max_p129_bis})")  # fmt: skip
quote(TI, "halves it): {pc_worst_257} at M = {ti_m_p257}, about")
quote(TI, "with {tt_noise_pct}% Gaussian\nnoise (seeded), M = {ti_m_p257}, s = {ti_s} C/m² per V/m")
quote(TI, "its input steps are {tt_du_noise_ratio}x those of the clean inverse\n  "
          "({tt_du_clean} V/m per step)")
quote(TI, "halves the rms input step ({tt_du_bis} → {tt_du_one_1_1} V/m)")
quote(TI, "reference ({tt_clean_bis} → {tt_clean_one_1_1} C/m²)")
quote(TI, "lags (error {tt_clean_one_10_1}); the horizon")
quote(TI, "gives {tt_clean_pred_10_3} (the bisection's error")
quote(TI, "with {tt_du_ratio_10_3}x its input steps")
quote(TI, "The horizon costs {tt_horizon_ev_ratio_min}–{tt_horizon_ev_ratio_max}x the one-step controller's "
          "evaluations ({tt_horizon_ev_min}–{tt_horizon_ev_max} per step")  # fmt: skip
number("ti_steps_180", "perf_tracking", "steps of the Table 3.2 case (biased minor loops repeated) [-]")
number("ti_reps_180", "perf_tracking", "repetitions of the biased minor loops in comparison_rows' cases [-]")
number("tt_noise_pct", "perf_tracking", "trade-off reference noise, % of its range (NOISE)")


# ----------------------------------------------------------------------------- realtime prose
quote(RT, "(`hemkit._kernels.realtime.H_Y0` = {pc_h_y0}, `H_Y1` = {pc_h_y1})")
quote(RT, "recomputed from the whole state\nat every flush (every {pc_flush_every} steps)")
quote(RT, "is at most `BAND_MAX_ACTIVE` = {pc_band_max_active}")


# ----------------------------------------------------------------------------- band fractions
def _band_models():
    """bench_tables' models: (n, 180-degree model, 90-degree model), K = 257 on [-2, 2] MV/m."""
    import hemkit as hk

    bt = _bench("bench_tables")
    out = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for n in (40, 80):
            kw = {"grid": hk.GridParams(n, n), "dt": 1e-4, "table": "shifted", "input_set": bt.Q}
            out.append((n, hk.Ferroelectric180.from_preset(**kw), hk.Ferroelectric90.from_preset(**kw)))
    return bt, out


@group(
    "perf_bands",
    slow=True,
    how="benchmarks/bench_tables.py sections 1b, 1c, 1d without the timings: its models (K = 257, shifted, "
    "40x40 and 80x80), inputs and definitions of the table band, state-active and updated fractions",
)
def perf_bands() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit._kernels import ferro180 as k
    from hemkit._kernels.band import level_fractions, table_band
    from hemkit.tables import _IDENTITY

    bt, models = _band_models()
    out: dict[str, float] = {}
    for n, m180, m90 in models:
        # section 1b: sine of 1000 steps a period (20,000 / 8,000 steps), held at 1.5 MV/m after one period
        steps = 20_000 if n == 40 else 8_000
        sine = 2e6 * np.sin(2 * np.pi * np.arange(steps + 1) / 1000)
        held = sine.copy()
        held[1000:] = 1.5e6
        for lab, m, u in (("p180_sine", m180, sine), ("p180_held", m180, held), ("p90_sine", m90, sine)):
            tab = m.table
            lev, _ = tab.inputs.quantize(u[1:])
            out[f"bf_table_{lab}_{n}"] = float(tab.level_active[lev].mean())
            out[f"bf_table_pct_{lab}_{n}"] = 100 * out[f"bf_table_{lab}_{n}"]
            if n == 40:
                out[f"bf_state_{lab}_{n}"] = bt._state_active(m, u, 1001, 2001)
        out[f"bf_mean_{n}"] = m180.table.active_fraction  # all levels, after rounding to vectors
        # the same band before the rounding to whole vectors (tables._table_band without it)
        tab = m180.table
        nc = m180.weights.shape[1]
        ni = m180.weights.shape[0]
        coef = tab.coefficients
        n_rows = tab.n_entries // nc
        lo, hi = np.empty(n_rows, dtype=np.int64), np.empty(n_rows, dtype=np.int64)
        table_band(coef, tab.n_entries, nc, np.array(_IDENTITY[coef.shape[0]]), lo, hi)
        lo, hi = np.where(hi > lo, lo, 0), np.where(hi > lo, hi, 0)
        frac = np.empty(tab.offsets.size)
        level_fractions(tab.offsets, nc, ni, lo, hi, frac)
        out[f"bf_mean_unrounded_{n}"] = float(frac.mean())
        # section 1c: the settle loop's updated cells
        i = np.arange(steps + 1)
        held_c = 2e6 * np.sin(2 * np.pi * i / 1000)
        held_c[1000:] = 1.5e6
        slow = 2e6 * np.sin(2 * np.pi * i / 20_000)
        for lab, u in (("held", held_c), ("slow", slow)):
            q = tab.inputs
            x = m180.initial_state().fractions.reshape(-1).copy()
            lev = np.empty(u.size, dtype=np.int64)
            sums, work = np.empty(u.size), np.zeros(1, dtype=np.int64)
            k.evolve180_settle(u, q.minimum, q.inverse_step, q.n_levels, q.rounding_code, tab.offsets,
                               coef[0], coef[1], x, m180._w, tab.band_lo, tab.band_hi, n, lev, sums,
                               work)  # fmt: skip
            out[f"bs_band_{lab}_{n}"] = float(tab.level_active[lev[1:]].mean())
            out[f"bs_upd_{lab}_{n}"] = work[0] / (steps * x.size)
        # section 1d: sines of 1000 steps (one period) at four amplitudes
        for amp in (5, 10, 15, 20):
            u = amp * 1e5 * np.sin(2 * np.pi * np.arange(1001) / 1000)
            lev, _ = tab.inputs.quantize(u[1:])
            out[f"bd_act_{amp}_{n}"] = float(tab.level_active[lev].mean())
    # the slow sine's levels: mean and shortest hold (runs of one level over the full period)
    lev = models[0][1].table.inputs.quantize(2e6 * np.sin(2 * np.pi * np.arange(1, 20_001) / 20_000))[0]
    runs = np.diff(np.concatenate([[0], np.flatnonzero(np.diff(lev)) + 1, [lev.size]]))
    out["bs_slow_hold_mean"], out["bs_slow_hold_min"] = float(runs.mean()), float(runs[1:-1].min())
    out["bf_row_cells_40"] = 40 * out["bf_table_p180_sine_40"]  # band cells per row, sine levels
    out["bf_row_cells_80"] = 80 * out["bf_table_p180_sine_80"]
    upd = [out[f"bs_upd_{lab}_{n}"] for lab in ("held", "slow") for n in (40, 80)]
    out["bs_upd_min_pct"], out["bs_upd_max_pct"] = 100 * min(upd), 100 * max(upd)
    out["bs_upd_min"], out["bs_upd_max"] = min(upd), max(upd)
    return out


for _n in (40, 80):
    for _lab in ("p180_sine", "p180_held", "p90_sine"):
        number(f"bf_table_{_lab}_{_n}", "perf_bands", f"bench_tables 1b {_lab} {_n}x{_n}: mean table band of "
               "the levels visited [fraction of cells]")  # fmt: skip
        if _n == 40:
            number(f"bf_state_{_lab}_{_n}", "perf_bands", f"1b {_lab} {_n}x{_n}: cells whose state "
                   "changes in any bit per step, steps 1001-2000 [fraction]")  # fmt: skip
    number(f"bf_mean_{_n}", "perf_bands", f"180° {_n}x{_n}: mean band over all levels, rounded")
    number(f"bf_mean_unrounded_{_n}", "perf_bands", f"180° {_n}x{_n}: the same before rounding to vectors")
    for _lab in ("held", "slow"):
        number(f"bs_band_{_lab}_{_n}", "perf_bands", f"1c {_lab} {_n}x{_n}: table band [fraction]")
        number(f"bs_upd_{_lab}_{_n}", "perf_bands", f"1c {_lab} {_n}x{_n}: cells updated [fraction]")
    for _a in (5, 10, 15, 20):
        number(f"bd_act_{_a}_{_n}", "perf_bands", f"bench_tables 1d {_a / 10:g} MV/m {_n}x{_n}: table band")
number("bf_row_cells_40", "perf_bands", "1b sine 40x40: band cells per row (table active x N_c) [cells]")
number("bf_row_cells_80", "perf_bands", "1b sine 80x80: band cells per row (table active x N_c) [cells]")
quote(PERF, "comparable to the ~{bf_row_cells_40} cells it updates on the sine. At 80x80 (rows of "
            "~{bf_row_cells_80} active cells)")  # fmt: skip
number("bs_slow_hold_mean", "perf_bands", "1c slow sine: mean steps a level is held (K = 257) [steps]")
number("bs_slow_hold_min", "perf_bands", "1c slow sine: shortest hold of a level, ends excluded [steps]")
quote(PERF, "(each level held {bs_slow_hold_mean} steps on\naverage, at least {bs_slow_hold_min}).")
number("bs_upd_min_pct", "perf_bands", "settle loop: smallest updated fraction of the four 1c cases [%]")
number("bs_upd_max_pct", "perf_bands", "settle loop: largest updated fraction of the four 1c cases [%]")


# ----------------------------------------------------------------------------- evaluation counts
@group(
    "perf_evals",
    slow=True,
    how="evaluations per step of benchmarks/bench_inverse.py section 2 (batch hk.invert, 20,000-step sines, "
    "40x40 and 80x80) and section 5 (warm-start / tracking InverseCompensator, 500 steps, 40x40), and "
    "bench_tracking_inverse.py section 3 (180° sine, 40x40: cold, warm, one-step)",
)
def perf_evals() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    import hemkit as hk
    from hemkit._kernels.realtime import I_CALLS
    from hemkit.inverse.tracking import invert_tracking

    bi = _bench("bench_inverse")
    out: dict[str, float] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # section 2: the batch inverse's mean evaluations (cold bracket)
        for name, n, m, ref, outp in bi._cases([40, 80], 20_000):
            tag = f"{'p180' if name.startswith('180') else 'p90'}_{n}"
            t = m.dt * np.arange(ref.size)
            out[f"ev_batch_{tag}"] = hk.invert(m, t, ref, output=outp).mean_forward_calls
            if n == 40 and tag.startswith("p180"):  # bench_tracking_inverse section 3 (the same case)
                out["ev_sine_warm_p180_40"] = hk.invert(m, t, ref, warm_start=True).mean_forward_calls
                out["ev_sine_one_p180_40"] = invert_tracking(m, t, ref).mean_forward_calls
            if n == 40:  # section 5: the compensator on the first 500 targets
                for search in ("bisection", "tracking"):
                    comp = hk.InverseCompensator(m, initial_state="poled", output=outp, warm_start=True,
                                                 search=search)  # fmt: skip
                    calls = []
                    for v in ref[1:501].tolist():
                        comp.step(v)
                        calls.append(comp.buffer[I_CALLS])
                    out[f"ev_comp_{search}_{tag}"] = float(np.mean(calls))
                    out["ev_levels"] = float(comp.model.inverse_levels().n_levels)
    out["ev_passes_tracking_p180_40"] = out["ev_comp_tracking_p180_40"] + 1.0
    return out


for _t in ("p180_40", "p90_40", "p180_80", "p90_80"):
    number(f"ev_batch_{_t}", "perf_evals", f"bench_inverse 2 {_t}: hk.invert mean evaluations/step")
for _t in ("p180_40", "p90_40"):
    for _s in ("bisection", "tracking"):
        number(f"ev_comp_{_s}_{_t}", "perf_evals", f"bench_inverse section 5 {_t} {_s}: evaluations per step")
number("ev_sine_warm_p180_40", "perf_evals", "bench_tracking_inverse 3: warm bisection evaluations/step")
number("ev_sine_one_p180_40", "perf_evals", "bench_tracking_inverse section 3: one-step evaluations/step")
number("ev_levels", "perf_evals", "levels M of bench_inverse section 5's compensators [-]")
quote(RT, "Evaluations per step on the benchmark sine (40x40, M = {ev_levels}): {ev_comp_tracking_p180_40} "
          "(180°) and "
          "{ev_comp_tracking_p90_40} (90°\n  strain) against {ev_comp_bisection_p180_40} and "
          "{ev_comp_bisection_p90_40} for the warm bisection")  # fmt: skip
quote(RT, "the mean band fraction is {bf_mean_40} (40x40) and {bf_mean_80}\n(80x80)")
quote(RT, "It updates {bs_upd_min_pct}–{bs_upd_max_pct}% of the cells")


# ----------------------------------------------------------------------------- performance-notes tables
for _lab, _t in (("180° polarization", "p180"), ("90° strain (`E ≥ 0`)", "p90")):
    for _n in (40, 80):
        quote(PERF, f"| {_lab} | {_n}×{_n} | {{ev_batch_{_t}_{_n}}} |")
for _row in ("| 180° | 40x40 | sine | no | {bf_table_p180_sine_40} | {bf_state_p180_sine_40} |",
             "| 180° | 40x40 | held | no | {bf_table_p180_held_40} | {bf_state_p180_held_40} |",
             "| 90° | 40x40 | sine | no | {bf_table_p90_sine_40} | {bf_state_p90_sine_40} |",
             "| 180° | 80x80 | sine | yes | {bf_table_p180_sine_80} | — |",
             "| 180° | 80x80 | held | yes | {bf_table_p180_held_80} | — |",
             "| 90° | 80x80 | sine | no | {bf_table_p90_sine_80} | — |"):
    quote(PERF, _row)
for _lab, _t in (("180° polarization", "p180"), ("90° strain", "p90")):
    for _n, _b in ((40, "no"), (80, "yes" if _t == "p180" else "no")):
        quote(PERF, f"| {_lab} | {_n}x{_n} | {_b} | {{cx_const_{_t}_{_n}}} B |")
for _n in (40, 80):
    for _lab, _k in (("held", "held"), ("slow sine", "slow")):
        quote(PERF, f"| {_n}x{_n} | {_lab} | {{bs_band_{_k}_{_n}}} | {{bs_upd_{_k}_{_n}}} |")
    for _a in (5, 10, 15, 20):
        quote(PERF, f"| {_n}x{_n} | {_a / 10:.1f} | {{bd_act_{_a}_{_n}}} |")
for _lab, _t in (("180° P", "p180"), ("90° strain", "p90")):
    for _s, _k in (("warm bisection", "bisection"), ("tracking", "tracking")):
        quote(PERF, f"| {_lab} | {_s} | {{ev_comp_{_k}_{_t}_40}} |")


# ----------------------------------------------------------------------------- performance-notes prose
quote(PERF, "Flushing every {pc_flush_every} steps (and on return)")
quote(PERF, "a fraction at {pc_flush} needs more than {pc_flush_every} steps to decay")
quote(PERF, "out to whole {pc_band_align}-cell vectors: {bf_mean_unrounded_40} → {bf_mean_40} of the cells "
            "averaged "
            "over all "
            "levels at 40x40)")  # fmt: skip
quote(PERF, "issue's measure; {bf_state_p180_sine_40} here on the sine, {bf_state_p180_held_40} "
            "on the "
            "held input)")  # fmt: skip
quote(PERF, "state-dependent fraction falls to {bf_state_p180_held_40} but a skip by state")
quote(PERF, "(every cell changes, {bf_state_p90_sine_40} change in any bit)")
quote(PERF, "still updates {bf_table_p180_held_40} of the cells of the row ranges while only "
            "{bf_state_p180_held_40} change")  # fmt: skip
quote(PERF, "and cuts the cells updated to {bs_upd_min_pct}–{bs_upd_max_pct}%")
quote(PERF, "proportional to the updated cells) is {bs_upd_min}–{bs_upd_max}×")
quote(PERF, "cold bisection 25.1 µs/step ({ev_batch_p180_40}\n  evaluations), warm bracket 13.4 µs "
            "({ev_sine_warm_p180_40}), one-step tracking 9.9 µs ({ev_sine_one_p180_40} "
            "evaluations")  # fmt: skip
quote(PERF, "benchmark's sine is {bf_table_p180_sine_40} (40x40) / {bf_table_p180_sine_80} (80x80) of "
            "the cells")  # fmt: skip
quote(PERF, "\"change in any bit\" ({bf_state_p180_sine_40} here, `state active`)")
quote(PERF, "held input, whose band is {bf_table_pct_p180_held_80}% wide.")
number("bf_table_pct_p180_held_80", "perf_bands", "bench_tables 1b held 80x80: mean table band [%]")
quote(PERF, "a step needs {ev_comp_tracking_p180_40} evaluations plus the commit")
quote(PERF, "the same {ev_passes_tracking_p180_40} passes would take")
number("pc_align_bytes", "perf_consts", "models.realtime._ALIGN x 8: alignment of the buffer's segments [B]")
number("pc_band_align", "perf_consts", "tables.BAND_ALIGN: band rounded to whole vectors of [cells]")
number("pc_shrink_every", "perf_consts", "_kernels.ferro180.SHRINK_EVERY: settle ranges shrink every [steps]")
quote(RT, "search scratch) into one {pc_align_bytes}-byte-aligned float64 array")
quote(RT, "rounded outwards to whole {pc_band_align}-cell vectors")
quote(RT, "and shrinks it every {pc_shrink_every} steps by scanning")
quote(PERF, "shrunk every {pc_shrink_every}\nsteps by an end scan")
number("pc_flush", "perf_consts", "_kernels.cells.FLUSH, the magnitude flushed to zero [-]")
number("bs_upd_min", "perf_bands", "settle loop: smallest updated fraction of the four 1c cases [-]")
number("bs_upd_max", "perf_bands", "settle loop: largest updated fraction of the four 1c cases [-]")
number("ev_passes_tracking_p180_40", "perf_evals", "bench_inverse 5, 180° tracking: evaluations + 1")


# ----------------------------------------------------------------------------- rounding of the band's sum
@group(
    "perf_band_rounding",
    slow=True,
    how="the cases of tests/test_tables.py::test_band_step_is_bit_identical_to_the_dense_step (every 180° "
    "rate "
    "law and layout, 24 x 12, band 'on' and 'settle' vs 'off') and tests/test_realtime.py::"
    "test_tracking_compensator_matches_the_bisection_with_fewer_evaluations (band 'on'), rerun",
)
def perf_band_rounding() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    import hemkit as hk
    from hemkit.tables import QuantizedInputs, table_grid_params

    mat = hk.Ferro180Material(0.3, 1.0308e7, 0.07, thermal_beta=3.75e-3, activation_gamma=5e-5)
    dens = hk.DensityParams(7.581e5, 0.3387, 1.2217e5)
    q = QuantizedInputs(-2e6, 2e6, 33)
    worst = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for rates in sorted(hk.rates.RATE_LAWS_180):
            for layout, lmul in (("naive", 1), ("shifted", 1), ("interleaved", 2)):
                g = hk.GridParams(24, 12)
                grid = table_grid_params(g, q, lmul) if layout != "naive" else g
                m = hk.Ferroelectric180(mat, dens, grid, rates=rates, dt=1e-4, table=layout, interleave=lmul,
                                        input_set=q)  # fmt: skip
                u = 2.3e6 * np.sin(2 * np.pi * np.arange(150) / 60)
                u[90:] = 7.3e5
                t = 1e-4 * np.arange(150)
                tab = m.table
                m.table = tab.with_band("off")
                ref = m.simulate(t, u, "depoled").outputs
                for mode in ("on", "settle"):
                    m.table = tab.with_band(mode)
                    worst = max(worst, float(np.abs(m.simulate(t, u, "depoled").outputs - ref).max()))
        m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(16, 8), dt=1e-4, table="shifted", input_set=q)
        m.table = m.table.with_band("on")
        target = 0.27 * np.sin(2 * np.pi * np.arange(90) / 40) + 0.02
        target[60:70] = 5.0
        comp = hk.InverseCompensator(m, initial_state="depoled", search="tracking")
        bis = hk.InverseCompensator(m, initial_state="depoled")
        us = np.array([comp.step(v) for v in target[1:]])
        ub = np.array([bis.step(v) for v in target[1:]])
    nz = ub != 0
    return {"br_band_out_abs": worst, "br_track_rel": float(np.max(np.abs(us - ub)[nz] / np.abs(ub[nz])))}


number("br_band_out_abs", "perf_band_rounding", "max |band - dense output| over the cases [C/m^2]")
number("br_track_rel", "perf_band_rounding", "max rel. difference tracking vs bisection inputs, band")
quote(RT, "within rounding (<= {br_track_rel} relative observed")
quote(RT, "observed\n  <= {br_band_out_abs} C/m² in P")


# ----------------------------------------------------------------------------- fixed points of the state
@group(
    "perf_fixed_points",
    slow=True,
    how="bench_tables 1b's 180° sine (2 MV/m, 1000 steps a period, K = 257) through a TableStepper from "
    "'poled', steps 1001-2000: cells unchanged bit for bit split by their entry and value; the band rows "
    "trimmed of end runs of unchanged cells at exactly 0 or 1, rounded out to BAND_ALIGN",
)
def perf_fixed_points() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    import hemkit as hk
    from hemkit.tables import BAND_ALIGN

    _, models = _band_models()
    out: dict[str, float] = {}
    for n, m, _ in models:
        tab = m.table
        cells, nc = n * n, n
        g_tab, d_tab = tab.coefficients[0], tab.coefficients[1]
        u = 2e6 * np.sin(2 * np.pi * np.arange(2001) / 1000)
        s = hk.TableStepper(m, "poled")
        for v in u[1:1001]:
            s.step(v)
        prev = s.snapshot().fractions.reshape(-1).copy()
        acc, trim = np.zeros(4), []
        levels = tab.inputs.quantize(u)[0]
        for k in range(1001, 2001):
            s.step(u[k])
            cur = s.snapshot().fractions.reshape(-1).copy()
            off = int(tab.offsets[levels[k]])
            ident = (g_tab[off : off + cells] == 1.0) & (d_tab[off : off + cells] == 0.0)
            same = cur == prev
            other = same & ~ident
            acc += [ident.mean(), (other & (prev == 1.0)).mean(), (other & (prev == 0.0)).mean(),
                    (other & (prev != 0.0) & (prev != 1.0)).mean()]  # fmt: skip
            sat = same & ((prev == 0.0) | (prev == 1.0))
            kept = 0
            for i in range(n):
                row = off // nc + i
                a, b = int(tab.band_lo[row]), int(tab.band_hi[row])
                ss = sat[i * nc : (i + 1) * nc]
                while a < b and ss[a]:
                    a += 1
                while b > a and ss[b - 1]:
                    b -= 1
                if b > a:
                    kept += min(nc, -(-b // BAND_ALIGN) * BAND_ALIGN) - a // BAND_ALIGN * BAND_ALIGN
            trim.append(kept / cells)
            prev = cur
        acc /= 1000
        if n == 40:
            out.update(fp_identity_40=acc[0], fp_at_one_40=acc[1], fp_at_zero_40=acc[2], fp_other_40=acc[3])
        out[f"fp_trimmed_{n}"] = float(np.mean(trim))
    return out


for _k, _what in (("fp_identity_40", "identity entries"),
                  ("fp_at_one_40", "unchanged at exactly 1, not identity"),
                  ("fp_at_zero_40", "unchanged at exactly 0, not identity"),
                  ("fp_other_40", "other unchanged cells, not identity"),
                  ("fp_trimmed_40", "band trimmed of saturated end runs, 40x40"),
                  ("fp_trimmed_80", "band trimmed of saturated end runs, 80x80")):  # fmt: skip
    number(_k, "perf_fixed_points", f"{_what} [fraction of cells per step]")
quote(PERF, "is a property of the state: {fp_at_one_40} of the cells\nsit at exactly `1.0` and "
            "{fp_at_zero_40} at exactly `0.0` with an entry that keeps them there, and "
            "{fp_other_40} are")  # fmt: skip
quote(PERF, "; {fp_identity_40} are identity entries)")
quote(PERF, "would lower the updated fraction only from {bf_table_p180_sine_40} to {fp_trimmed_40} (40x40) "
            "and "
            "{bf_table_p180_sine_80} to {fp_trimmed_80}\n(80x80)")  # fmt: skip


# ----------------------------------------------------------------------------- generated C against hemkit
def _c_case(tmp, preset, *extra):
    """Export ``preset`` at 16 x 16, K = 33 (tests/test_codegen.py's case), build with cc -O2; the folder."""
    import os
    import shutil
    import subprocess

    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise RuntimeError("perf_codegen_c needs the system C compiler (cc or gcc)")
    out = tmp / preset
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    subprocess.run([sys.executable, "-m", "hemkit", "export-c", preset, "--out", str(out), "--grid", "16",
                    "--levels", "33", *extra], check=True, capture_output=True, env=env)  # fmt: skip
    subprocess.run([cc, "-std=c99", "-O2", "-ffp-contract=off", "main.c", "hem.c", "-lm", "-o", "demo"],
                   cwd=out, check=True, capture_output=True)  # fmt: skip
    return out


@contextlib.contextmanager
def _removed(folder: Path):
    """Remove ``folder`` (a temporary build directory) when the block ends."""
    import shutil

    try:
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def _c_run(folder, values, *flags):
    """Rows printed by the generated demo for ``values`` (one per line)."""
    import subprocess

    import numpy as np

    text = "\n".join(repr(float(v)) for v in values)
    r = subprocess.run(["./demo", *flags], cwd=folder, input=text, capture_output=True, text=True, check=True)
    lines = [ln for ln in r.stdout.splitlines() if not ln.startswith("state")]
    return np.array([[float(v) for v in ln.split()] for ln in lines])


@group(
    "perf_codegen_c",
    slow=True,
    how="the cases of tests/test_codegen.py (16 x 16, K = 33; 180° band on/off: 300-sample sine + hold, "
    "compensator on the forward output; 90° strain: 200-sample sine, compensator on a 120-sample E >= 0 "
    "reference): hemkit export-c built with cc -O2 -ffp-contract=off, against TableStepper / "
    "InverseCompensator",
)
def perf_codegen_c() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import tempfile

    import numpy as np

    import hemkit as hk
    from hemkit.tables import QuantizedInputs

    def model(preset, band="auto"):
        p = hk.load_preset(preset)
        q = QuantizedInputs(p.input.field_min, p.input.field_max, 33)
        cls = hk.Ferroelectric180 if p.kind == "ferro180" else hk.Ferroelectric90
        m = cls.from_preset(p, grid=hk.GridParams(16, 16), dt=1e-4, table="shifted", input_set=q)
        m.table = m.table.with_band(band)
        return m, q.maximum - q.minimum

    tmp = Path(tempfile.mkdtemp(prefix="numbers_perf_c_"))
    fwd = inv180 = 0.0
    with warnings.catch_warnings(), _removed(tmp):
        warnings.simplefilter("ignore")
        for band in ("on", "off"):
            out = _c_case(tmp / band, "pzt_180deg_smith2005", "--band", band)
            m, span = model("pzt_180deg_smith2005", band)
            u = 2.3e6 * np.sin(2 * np.pi * np.arange(300) / 70)
            u[200:] = 4.1e5
            s = hk.TableStepper(m, "depoled")
            ref = np.array([s.step(v) for v in u])
            fwd = max(fwd, float(np.abs(_c_run(out, u)[:, 1] - ref).max() / np.abs(ref).max()))
            comp = hk.InverseCompensator(m, initial_state="depoled", warm_start=True)
            us = np.array([comp.step(v) for v in ref])
            inv180 = max(inv180, float(np.abs(_c_run(out, ref, "-i")[:, 0] - us).max() / span))
        out = _c_case(tmp / "s90", "pzt_90deg_smith2005", "--output", "strain")
        m, span = model("pzt_90deg_smith2005")
        e = 0.9e6 * (1 - np.cos(2 * np.pi * np.arange(120) / 40))
        s2 = hk.TableStepper(m, "depoled")
        target = np.array([s2.step(v)[1] for v in e])
        comp = hk.InverseCompensator(m, initial_state="depoled", output="strain", warm_start=True)
        us = np.array([comp.step(v) for v in target])
        inv90 = float(np.abs(_c_run(out, target, "-i")[:, 0] - us).max() / span)
    return {"cc_fwd_rel": fwd, "cc_inv180_span": inv180, "cc_inv90_span": inv90}


number("cc_fwd_rel", "perf_codegen_c", "max |P_C - P_hemkit| / max |P|, 180° band on and off [-]")
number("cc_inv180_span", "perf_codegen_c", "max |u_C - u_hemkit| / field range, 180° compensator [-]")
number("cc_inv90_span", "perf_codegen_c", "max |u_C - u_hemkit| / field range, 90° strain compensator [-]")
quote(RT, "(<= {cc_fwd_rel} relative to max |P|\nobserved)")
quote(RT, "(<= {cc_inv180_span} of the field\nrange for 180°, <= {cc_inv90_span} for the 90° strain")


# ----------------------------------------------------------------------------- the recorded tracking run
#: the artifact benchmarks/bench_tracking_inverse.py --json wrote (docs/tracking-inverse.md's tables)
TRACKING_RUN = "benchmarks/results/tracking_inverse.json"


@group(
    "perf_tracking_run",
    slow=False,
    how=f"ratios of the µs/step cells of {TRACKING_RUN} (written by benchmarks/bench_tracking_inverse.py "
    "--json: the run the page's generated tables show), computed from the cells as printed",
)
def perf_tracking_run() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import json

    rec = json.loads((ROOT / TRACKING_RUN).read_text(encoding="utf-8"))
    us = {(r[0], r[1], r[2]): float(r[7]) for r in rec["sec1"]["rows"]}
    cases = sorted({k[:2] for k in us})
    p180 = [c for c in cases if c[0].startswith("180")]
    s90 = [c for c in cases if c[0].startswith("90")][0]
    bis = [us[c + ("one-step",)] / us[c + ("bisection",)] for c in p180]
    warm = [us[c + ("one-step",)] / us[c + ("warm bisection",)] for c in p180]
    t2 = {(r[0], r[1], r[2]): float(r[7]) for r in rec["sec2"]["rows"]}
    one = {r[1]: float(r[7]) for r in rec["sec2"]["rows"] if r[0] == "one-step"}
    pred = [v / one[k[1]] for k, v in t2.items() if k[0] == "predictive"]
    return {
        "tr_c_inv180_us": rec["sec1"]["c_inv180_us"],
        "tr_one_vs_bis_min": min(bis), "tr_one_vs_bis_max": max(bis),
        "tr_one_vs_warm_min": min(warm), "tr_one_vs_warm_max": max(warm),
        "tr_one_vs_bis_90": us[s90 + ("one-step",)] / us[s90 + ("bisection",)],
        "tr_one_vs_warm_90": us[s90 + ("one-step",)] / us[s90 + ("warm bisection",)],
        "tr_rho1_vs_bis": one["1"] / t2[("bisection", "0", "1")],
        "tr_pred_vs_one_min": min(pred), "tr_pred_vs_one_max": max(pred),
    }  # fmt: skip


for _k, _what in (
    ("tr_c_inv180_us", "C reference inv180_shift in the recorded run [µs/step]"),
    ("tr_one_vs_bis_min", "one-step / cold bisection time per step, 180° cases, smallest"),
    ("tr_one_vs_bis_max", "one-step / cold bisection time per step, 180° cases, largest"),
    ("tr_one_vs_warm_min", "one-step / warm bisection time per step, 180° cases, smallest"),
    ("tr_one_vs_warm_max", "one-step / warm bisection time per step, 180° cases, largest"),
    ("tr_one_vs_bis_90", "one-step / cold bisection time per step, 90° case"),
    ("tr_one_vs_warm_90", "one-step / warm bisection time per step, 90° case"),
    ("tr_rho1_vs_bis", "one-step rho = s^2 / bisection time per step, noise case"),
    ("tr_pred_vs_one_min", "predictive / one-step time at the same rho, smallest"),
    ("tr_pred_vs_one_max", "predictive / one-step time at the same rho, largest"),
):
    number(_k, "perf_tracking_run", _what)
quote(TI, "`inv180_shift` took {tr_c_inv180_us} µs/step in the same\nrun")
quote(TI, "{tr_one_vs_bis_min}–{tr_one_vs_bis_max}x the cold bisection and\n  {tr_one_vs_warm_min}–"
          "{tr_one_vs_warm_max}x the warm bracket for the 180° cases, {tr_one_vs_bis_90}x / "
          "{tr_one_vs_warm_90}x for the 90° case")  # fmt: skip
quote(TI, "at {tr_rho1_vs_bis}x the bisection's time")
quote(TI, "searches) and {tr_pred_vs_one_min}–{tr_pred_vs_one_max}x its time")


# ----------------------------------------------------- break-even of the band (timings' arithmetic)
def _band_table_rows() -> dict[int, list[tuple[float, float]]]:
    """(dense ns, row cost ns) per grid from the band-vs-active-fraction table as printed."""
    import re

    rows: dict[int, list[tuple[float, float]]] = {}
    text = (ROOT / PERF).read_text(encoding="utf-8")
    row = r"^\| (\d+)x\1 \| [\d.]+ \| [\d.]+ \| (\d+) \| \d+ \| [\d.]+× \| ([\d.]+) \| [\d.]+ \|$"
    for m in re.finditer(row, text, re.M):
        rows.setdefault(int(m.group(1)), []).append((float(m.group(2)), float(m.group(3))))
    return rows


@group("perf_break_even", slow=False, how="performance-notes' band table (bench_tables 1d, as printed): "
       "active fraction where band = dense, 1 - N_I * mean row cost / mean dense time")
def perf_break_even() -> dict[str, float]:
    """The band's break-even active fraction per grid, from the printed timings."""
    out = {}
    for n, rows in _band_table_rows().items():
        dense = sum(d for d, _ in rows) / len(rows)
        cost = sum(c for _, c in rows) / len(rows)
        out[f"be_frac_{n}"] = 1.0 - n * cost / dense
    return out


for _n in (40, 80):
    number(f"be_frac_{_n}", "perf_break_even", f"{_n}x{_n}: active fraction at which band time = dense time")
quote(PERF, "break-even at an active\nfraction of about {be_frac_40} (40x40) and {be_frac_80} "
            "(80x80) (`1 − N_I")


# ----------------------------------------------------------------------------- anatomy of the table kernels
class _CountedFloat:
    """A float that counts the arithmetic done on it (multiplications; additions and subtractions)."""

    ops = {"mul": 0, "add": 0}
    __slots__ = ("v",)

    def __init__(self, v):
        self.v = float(v)

    @staticmethod
    def _val(o):
        return o.v if isinstance(o, _CountedFloat) else float(o)

    def __mul__(self, o):
        _CountedFloat.ops["mul"] += 1
        return _CountedFloat(self.v * self._val(o))

    __rmul__ = __mul__

    def __add__(self, o):
        _CountedFloat.ops["add"] += 1
        return _CountedFloat(self.v + self._val(o))

    __radd__ = __add__

    def __sub__(self, o):
        _CountedFloat.ops["add"] += 1
        return _CountedFloat(self.v - self._val(o))

    def __rsub__(self, o):
        _CountedFloat.ops["add"] += 1
        return _CountedFloat(self._val(o) - self.v)


class _CountedArray:
    """A 1-D float64 array that records the distinct elements read and written (slices are views)."""

    read: set = set()
    written: set = set()

    def __init__(self, n, off=0, vals=None, length=None):
        self.vals = [0.1 + 0.8 * i / max(n - 1, 1) for i in range(n)] if vals is None else vals
        self.off = off
        self.shape = (n - off if length is None else length,)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return _CountedArray(len(self.vals), self.off + i.start, self.vals, i.stop - i.start)
        _CountedArray.read.add((id(self.vals), self.off + i))
        return _CountedFloat(self.vals[self.off + i])

    def __setitem__(self, i, v):
        _CountedArray.written.add((id(self.vals), self.off + i))
        self.vals[self.off + i] = _CountedFloat._val(v)


def _per_cell(block, n_planes: int, n_state: int, store: bool) -> dict[str, float]:
    """Flops and distinct float64 elements read/written per cell by a table block kernel.

    Runs the kernel's Python source (``block.py_func``) on counting arrays at n and 2n cells and
    takes the difference, so the per-call reductions drop out. Arguments in the kernels' order:
    offset, the table planes, the state arrays, the weights, then the flags.
    """

    def run(n):
        _CountedFloat.ops.update(mul=0, add=0)
        _CountedArray.read, _CountedArray.written = set(), set()
        planes = [_CountedArray(2 * n) for _ in range(n_planes)]
        state = [_CountedArray(n) for _ in range(n_state)]
        w = _CountedArray(n)
        flags = (store,) if n_state == 1 else (w, store, False)  # 90°: w_ei (unused), store, with_ei
        block(n, *planes, *state, w, *flags)
        return (_CountedFloat.ops["mul"], _CountedFloat.ops["add"], len(_CountedArray.read),
                len(_CountedArray.written))  # fmt: skip

    a, b = run(16), run(32)
    mul, add, rd, wr = ((y - x) / 16 for x, y in zip(a, b, strict=True))
    return {"mul": mul, "add": add, "read": rd, "written": wr}


@group(
    "perf_anatomy",
    slow=False,
    how="hemkit._kernels ferro180.table180_block / ferro90.table90_block run as Python (py_func) on "
    "arrays that count distinct float64 elements read and written and floats that count arithmetic, "
    "per cell; codegen/templates/source.c.in's accumulator array length (the lanes of the generated C)",
)
def perf_anatomy() -> dict[str, float]:
    """Bytes and flops per cell of the table steps (as the kernels' source runs), the C lanes."""
    import re

    import numpy as np

    from hemkit._kernels import ferro90, ferro180

    item = np.dtype(np.float64).itemsize  # the table planes, state and weights are float64
    s180 = _per_cell(ferro180.table180_block.py_func, 2, 1, True)
    e180 = _per_cell(ferro180.table180_block.py_func, 2, 1, False)
    s90 = _per_cell(ferro90.table90_block.py_func, 6, 2, True)
    e90 = _per_cell(ferro90.table90_block.py_func, 6, 2, False)
    out = {
        "pa_bytes_180": item * (s180["read"] + s180["written"]),
        "pa_flops_180": s180["mul"] + s180["add"],
        "pa_bytes_90": item * (s90["read"] + s90["written"]),
        "pa_flops_90": s90["mul"] + s90["add"],
        "pa_eval_bytes_180": item * (e180["read"] + e180["written"]),
        "pa_fma_180": e180["mul"],  # each multiplication feeds an addition: one FMA per pair
        "pa_eval_bytes_90": item * (e90["read"] + e90["written"]),
    }
    out["pa_eval_bytes_90_vs_180"] = out["pa_eval_bytes_90"] / out["pa_eval_bytes_180"]
    out["pa_intensity_180"] = out["pa_flops_180"] / out["pa_bytes_180"]
    out["pa_bytes_90_vs_180"] = out["pa_bytes_90"] / out["pa_bytes_180"]
    out["pa_eval_block_kb_40"] = out["pa_eval_bytes_180"] * 40 * 40 / 1000  # a level's block + x + w
    src = (ROOT / "src" / "hemkit" / "codegen" / "templates" / "source.c.in").read_text(encoding="utf-8")
    lanes = {int(k) for k in re.findall(r"double acc\[(\d+)\]", src)}
    if len(lanes) != 1:
        raise RuntimeError(f"the generated C's accumulators differ in length: {sorted(lanes)}")
    out["pa_c_lanes"] = float(lanes.pop())
    return out


for _k, _what in (
    ("pa_bytes_180", "180° table step: float64 elements read + written per cell x 8 [B]"),
    ("pa_flops_180", "180° table step: multiplications + additions per cell [flop]"),
    ("pa_bytes_90", "90° table step: float64 elements read + written per cell x 8 [B]"),
    ("pa_flops_90", "90° table step: multiplications + additions/subtractions per cell [flop]"),
    ("pa_eval_bytes_180", "180° read-only evaluation: float64 elements read per cell x 8 [B]"),
    ("pa_fma_180", "180° evaluation: multiplications per cell, each fused with an addition [FMA]"),
    ("pa_intensity_180", "180° table step: flops per byte [flop/B]"),
    ("pa_bytes_90_vs_180", "bytes per cell, 90° / 180° table step [-]"),
    ("pa_eval_block_kb_40", "180° evaluation at 40x40: a level's (g, d) block plus x and w [kB]"),
    ("pa_c_lanes", "generated C: length of the acc[] partial-sum array (lanes q = k mod 8) [-]"),
    ("pa_eval_bytes_90", "90° read-only evaluation: float64 elements read per cell x 8 [B]"),
    ("pa_eval_bytes_90_vs_180", "bytes read per cell, 90° / 180° evaluation [-]"),
):
    number(_k, "perf_anatomy", _what)
quote(PERF, "the 180° step moves {pa_bytes_180} B per cell for {pa_flops_180} flops "
            "({pa_intensity_180} flop/B)")
quote(PERF, "(the 90° step: {pa_bytes_90} B and {pa_flops_90} flops per cell)")
quote(PERF, "a 90° evaluation reads {pa_eval_bytes_90_vs_180}× the bytes of a 180° one "
            "({pa_eval_bytes_90} vs {pa_eval_bytes_180} B\nper cell)")  # fmt: skip
quote(PERF, "180° pass reads {pa_eval_bytes_180} B per cell (g, d, x, w) and a level's block plus x and w is "
            "{pa_eval_block_kb_40} kB")  # fmt: skip
quote(PERF, "arithmetic ({pa_fma_180} FMA per 4-double AVX2 vector)")
quote(PERF, "at `-O2` it kept the {pa_c_lanes}\npartial sums in memory")
quote(PERF, "reduction (already {pa_c_lanes} independent partial sums)")
quote(PERF, "a row loop (band) with the {pa_c_lanes} lanes written out")
quote(PERF, "(gcc moves the {pa_c_lanes} partial\nsums between")
quote(PERF, "Writing the {pa_c_lanes} lanes out by hand")
quote(RT, "at `-O2` it kept the {pa_c_lanes} partial sums in memory")
quote(RT, "whose body is the {pa_c_lanes} lanes written out")
quote(RT, "gcc moves the {pa_c_lanes} partial sums between")
quote(PERF, "| flush magnitudes < {pc_flush} to zero")
quote(PERF, "travel as {pc_n_slots} separate arguments (`N_SLOTS`")
quote(PERF, "best of 20 runs\nof 4000 steps each, M = {ev_levels};")
quote(PERF, "for M = {ti_m_p129} … {ti_m_p1025}")
quote(PERF, "(≈ {ev_comp_bisection_p180_40} evaluations plus the commit)")
quote(PERF, "(bench_inverse's 180° sine case, M = {ev_levels}, batch)")
quote(PERF, "--sections 5`, 40x40, M = {ev_levels}, benchmark sine")
quote(RT, "about half the cells at 40x40 and {be_frac_80} at 80x80")


# ----------------------------------------------------------------------------- the generated C's inner loop
def _asm_loop_counts(asm: str, func: str) -> dict[str, float]:
    """Instruction counts of the innermost loop with an FMA in ``func`` of a gcc ``-S`` listing.

    A loop is a local label ``.Lnn:`` up to the last backward jump to it. Counts: ymm FMAs
    (``vfmadd*``), ``vmulpd``, ``vaddpd`` and shuffles (``vunpck*``, ``vperm*``, ``vshuf*``),
    and the cells per iteration (each ymm FMA computes 4 doubles).
    """
    import re

    start = asm.index(f"\n{func}:\n")
    body = asm[start : asm.index(".cfi_endproc", start)].split("\n")
    loops = []
    for i, ln in enumerate(body):
        m = re.match(r"^(\.L\w+):", ln)
        if m:
            back = re.compile(rf"^\s+j\w+\s+{re.escape(m.group(1))}$")
            ends = [j for j in range(i + 1, len(body)) if back.match(body[j])]
            if ends:
                loops.append(body[i : ends[-1] + 1])
    loops = [lp for lp in loops if any("vfmadd" in ln for ln in lp)]
    if not loops:
        raise RuntimeError(f"no FMA loop in {func}")
    loop = min(loops, key=len)
    ops = [ln.split()[0] for ln in loop if ln.startswith("\t") and not ln.strip().startswith(".")]
    fma_ymm = sum(1 for ln in loop if "vfmadd" in ln and "%ymm" in ln)
    return {"fma": float(sum(o.startswith("vfmadd") for o in ops)), "mul": float(ops.count("vmulpd")),
            "add": float(ops.count("vaddpd")), "cells": 4.0 * fma_ymm,
            "shuffles": float(sum(o.startswith(("vunpck", "vperm", "vshuf")) for o in ops))}  # fmt: skip


@group(
    "perf_c_asm",
    slow=True,
    how="hemkit export-c pzt_180deg_smith2005 --grid 40 (the 180° dense step), hem.c compiled by "
    "gcc -std=c99 -O2 / -O3 -march=native -ffp-contract=off -S on this machine; the innermost FMA loop "
    "of step180 and eval180: fma / vmulpd / vaddpd per iteration, cells per iteration (raises if the "
    "loop differs between -O2 and -O3 or has shuffles, which the documents say it does not)",
)
def perf_c_asm() -> dict[str, float]:
    """The generated C's 180° inner loop as gcc compiles it here (the flags of bench_inverse section 4)."""
    import os
    import shutil
    import subprocess
    import tempfile

    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        raise RuntimeError("perf_c_asm needs the system C compiler (gcc or cc)")
    tmp = Path(tempfile.mkdtemp(prefix="numbers_perf_asm_"))
    counts = {}
    with _removed(tmp):
        env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
        subprocess.run([sys.executable, "-m", "hemkit", "export-c", "pzt_180deg_smith2005", "--out",
                        str(tmp / "e"), "--grid", "40"], check=True, capture_output=True,
                       env=env)  # fmt: skip
        for opt in ("-O2", "-O3"):
            subprocess.run([cc, "-std=c99", opt, "-march=native", "-ffp-contract=off", "-S", "hem.c", "-o",
                            "hem.s"], cwd=tmp / "e", check=True, capture_output=True)  # fmt: skip
            asm = (tmp / "e" / "hem.s").read_text(encoding="utf-8")
            for func in ("step180", "eval180"):
                counts[(opt, func)] = _asm_loop_counts(asm, func)
    ref = counts[("-O2", "step180")]
    same = all(c == ref for (o, f), c in counts.items() if f == "step180")
    shuffles = max(c["shuffles"] for c in counts.values())
    if not same or shuffles:  # the documents say both levels emit the same loop, without shuffles
        raise RuntimeError(f"the generated C's 180° loop differs from the documented plain loop: {counts}")
    return {"ca_fma": ref["fma"], "ca_mul": ref["mul"], "ca_add": ref["add"],
            "ca_cells_per_iter": ref["cells"], "ca_shuffles": shuffles,
            "ca_same_at_o2_o3": float(same)}  # fmt: skip


for _k, _what in (
    ("ca_fma", "generated C step180 at -O2: FMA instructions per iteration of its inner loop"),
    ("ca_mul", "generated C step180 at -O2: vmulpd per iteration"),
    ("ca_add", "generated C step180 at -O2: vaddpd per iteration"),
    ("ca_cells_per_iter", "generated C step180 at -O2: cells per iteration (4 per ymm FMA)"),
    ("ca_shuffles", "shuffles in the inner loops of step180/eval180 at -O2 and -O3 (expected 0)"),
    ("ca_same_at_o2_o3", "1 if step180's inner loop has the same counts at -O2 and -O3"),
):
    number(_k, "perf_c_asm", _what)
quote(PERF, "emit the same plain loop ({ca_fma} fma + {ca_mul} mul + {ca_add} add per "
            "{ca_cells_per_iter} cells;")  # fmt: skip
quote(RT, "both levels emit the plain loop ({ca_fma} `vfmadd` + {ca_mul} `vmulpd` +\n"
          "{ca_add} `vaddpd` per {ca_cells_per_iter} cells, two 4-wide accumulators holding lanes "
          "q = k mod {pa_c_lanes}, no shuffles;")  # fmt: skip


# ----------------------------------------------------- drift in the Table 2.3 layout (timings' arithmetic)
@group("perf_t23_drift", slow=False, how="performance-notes' Table 2.3-layout table (as printed): ratio of "
       "the O(N_c) µs/step of the rows with equal N_c (the same computation), larger / smaller")
def perf_t23_drift() -> dict[str, float]:
    """The drift between the equal-N_c rows of the printed Table 2.3 layout."""
    import re

    text = (ROOT / PERF).read_text(encoding="utf-8")
    rows = re.findall(r"^\| (\d+) \| (\d+) \| [\d.,]+ \| ([\d.,]+) \| [\d,]+× \|$", text, re.M)
    by_nc: dict[int, list[float]] = {}
    for _ni, nc, fast in rows:
        by_nc.setdefault(int(nc), []).append(float(fast.replace(",", "")))
    if sorted(by_nc) != [80, 8000] or any(len(v) != 2 for v in by_nc.values()):
        raise RuntimeError(f"the Table 2.3-layout table changed: {by_nc}")
    out = {f"t23_drift_{nc}": max(v) / min(v) for nc, v in by_nc.items()}
    for nc, (first, second) in by_nc.items():
        out[f"t23_first_{nc}"], out[f"t23_second_{nc}"], out[f"t23_nc_{nc}"] = first, second, float(nc)
    return out


for _nc in (80, 8000):
    number(f"t23_drift_{_nc}", "perf_t23_drift", f"O(N_c) µs/step at N_c = {_nc}: larger / smaller row [-]")
    number(f"t23_first_{_nc}", "perf_t23_drift", f"O(N_c) µs/step at N_c = {_nc}, smaller N_I (as printed)")
    number(f"t23_second_{_nc}", "perf_t23_drift", f"O(N_c) µs/step at N_c = {_nc}, larger N_I (as printed)")
    number(f"t23_nc_{_nc}", "perf_t23_drift", "N_c of the pair of rows (the table's key column)")
quote(PERF, "Yet they read {t23_first_80} vs {t23_second_80} µs/step\n(N_c = {t23_nc_80}) and "
            "{t23_first_8000} vs {t23_second_8000} µs/step (N_c = {t23_nc_8000}), {t23_drift_80}× and "
            "{t23_drift_8000}× apart")
quote(PERF, "does not resolve a change with N_I\nbelow about {t23_drift_80}×")
