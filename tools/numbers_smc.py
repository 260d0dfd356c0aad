"""The groups of docs/control.md (the sliding-mode loop) not already in tools/numbers_err.py.

Loaded by ``tools/docs_numbers.py`` (its plug-in hook); values in ``docs/_numbers_smc.json``.
Each group runs what the document says produced the number, so a reader can rerun it:

- ``smc_setup`` (cheap): the set-up constants of :mod:`hemkit.reproduce.ch4` and of the loop
  (the reachable offset, the e_max procedure's start and safety, the parameter error, the
  probe cycle, the Fig. 4.2 cycle, the boundary layer's phi), read from the code;
- ``smc_bench`` (cheap): the two recorded runs of ``benchmarks/bench_control.py``
  (``benchmarks/results/bench_control_2026-12-18_{1,2}.txt``): the Speed table and the cost model;
- ``smc_seed_loop`` (slow): the seed's case on the preset's 80 x 80 grid, every warm start and
  coupling, the secant method, the grid and the inverse's state size;
- ``smc_chatter`` (slow): :func:`hemkit.reproduce.ch4.chatter_runs` (full), the super-twisting
  gains without anti-windup;
- ``smc_anti_windup`` (slow): :func:`hemkit.reproduce.ch4.anti_windup_4_4` (full), its ranges,
  and the same law on the earlier ``table='shifted'`` plant;
- ``smc_first_iterate`` (slow): ``tools/smc_first_iterate.py`` (the implicit iteration started
  at y_free + cb eps_k instead of y_k, Python engine);
- ``smc_warm_tests`` (slow): the cases of ``tests/test_loop_warm.py``.

    PYTHONPATH=src python tools/docs_numbers.py --groups smc_seed_loop
"""

from __future__ import annotations

import inspect
import re
import sys
import warnings
from pathlib import Path

from docs_numbers import group, item_csv, number, quote, repo_module

ROOT = Path(__file__).resolve().parents[1]
C = "docs/control.md"


def _literal(func, pattern: str) -> float:
    """The number ``pattern``'s first group matches in ``func``'s source (a literal of the code)."""
    m = re.search(pattern, inspect.getsource(func))
    if m is None:
        raise RuntimeError(f"{func.__qualname__}: {pattern!r} not found (did the code change?)")
    return float(m.group(1))


# ----------------------------------------------------------------------------- set-up constants
@group(
    "smc_setup",
    slow=False,
    how="hemkit.reproduce.ch4's constants and literals, an 8 x 8 build for the input set",
)
def smc_setup() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    import hemkit as hk
    from hemkit.loops.sliding_mode import build_sliding_mode_models
    from hemkit.reproduce import _ch4_fig42, ch4

    dt = inspect.signature(build_sliding_mode_models).parameters["dt"].default
    width = inspect.signature(_ch4_fig42._loop_width).parameters
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plant, _, rod = build_sliding_mode_models(
            grid=hk.GridParams(8, 8), dt=ch4.DT, control_every=ch4.N_EVERY
        )
    t = ch4._reference(False)[0]
    # ch4._parameter_error_effect's probe: amp * 0.5 (1 - cos(2 pi k / 100)), k = 0..200
    amp = _literal(ch4._parameter_error_effect, r"e = (\S+) \* 0\.5 \* \(1 - np\.cos")
    probe = amp * 0.5 * (1 - np.cos(2 * np.pi * np.arange(201) / 100))
    return {
        "smc_dt_ms": 1e3 * dt,
        "smc_duration": float(t[-1]),
        "smc_feasible_offset_pct": 100 * ch4.FEASIBLE_OFFSET,
        "smc_param_error_pct": 100 * _literal(ch4._models, r"inverse_error=([\d.]+)"),
        "smc_probe_lo_mv": float(probe.min()) / 1e6,
        "smc_probe_hi_mv": float(probe.max()) / 1e6,
        "smc_emax_initial": _literal(ch4.e_max_runs, r"initial=([\d.]+)"),
        "smc_emax_safety": _literal(ch4.e_max_runs, r"safety=([\d.]+)"),
        "smc_aw_target_pct": 100 * _literal(ch4.anti_windup_part, r"abs\(on\) <= ([\d.]+)"),
        "smc_fig42_periods": float(width["periods"].default),
        "smc_fig42_freq": 1.0 / (width["n"].default * ch4.DT),
        "smc_bipolar_mv": _literal(ch4._figs_4_1_to_4_5_plots, r"_loop_width\(plant, -2e6, ([\d.e]+)\)")
        / 1e6,
        # the boundary layer of ch4 (chatter and anti-windup): one field level's output
        "smc_phi": plant.material.piezoelectric_constant * plant.table.inputs.step * rod.static_gain,
    }


for _k, _h in (
    ("smc_dt_ms", "build_sliding_mode_models' default plant step [ms]"),
    ("smc_duration", "the ch4 reference's last time, the reachable range's duration [s]"),
    ("smc_feasible_offset_pct", "ch4.FEASIBLE_OFFSET, the reachable offset (not in the seed) [%]"),
    ("smc_param_error_pct", "case 2's inverse_error in ch4._models [%]"),
    ("smc_probe_lo_mv", "the 5 %-error probe cycle's lowest field [MV/m]"),
    ("smc_probe_hi_mv", "its highest field [MV/m]"),
    ("smc_emax_initial", "the e_max procedure's initial guess in ch4.e_max_runs"),
    ("smc_emax_safety", "its safety factor over the unsaturated steps"),
    ("smc_aw_target_pct", "the anti-windup target |peak error| <= 0.02 A of ch4.anti_windup_part [%]"),
    ("smc_fig42_periods", "_loop_width's periods (Fig. 4.2's open-loop cycle)"),
    ("smc_fig42_freq", "its frequency, 1/(n h) [Hz]"),
    ("smc_bipolar_mv", "the Fig. 4.2 variant's field amplitude [MV/m]"),
    ("smc_phi", "boundary layer phi = d dE b/|a|, one field level's output [-]"),
):
    number(_k, "smc_setup", _h)

# ----------------------------------------------------------------------------- bench_control's record
#: the recorded runs of benchmarks/bench_control.py that docs/control.md's Speed section prints
BENCH_RUNS = (
    "benchmarks/results/bench_control_2026-12-18_1.txt",
    "benchmarks/results/bench_control_2026-12-18_2.txt",
)
#: the table's rows: the benchmark's row name -> short key
_BENCH_ROWS = {
    "closed loop, implicit, warm start 'off'": "imp_off",
    "closed loop, implicit, warm start 'centre'": "imp_centre",
    "closed loop, implicit, warm start 'secant'": "imp_secant",
    "closed loop, explicit, warm start 'secant'": "exp_secant",
    "open-loop inverse, same steps, warm start 'secant'": "ol_inverse",
    "plant forward only (open-loop simulate, 5000 steps)": "forward",
}
_COST_RE = re.compile(
    r"cost model \(CPU\), (\w+): forward pass ([\d.]+) us; marginal evaluation ([\d.]+) us "
    r"\(([\d.]+) forward passes\); fixed cost per update ([\d.]+) us \(([\d.]+) forward passes\); "
    r"1\.5x allows ([\d.]+) evaluations"
)


def _bench_run(path: Path) -> dict[str, float]:
    """One recorded run: the table's cells and the cost model, by key."""
    text = path.read_text(encoding="utf-8")
    out = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] in _BENCH_ROWS:
            key = _BENCH_ROWS[cells[0]]
            out[f"{key}_wall"], out[f"{key}_cpu"] = float(cells[1]), float(cells[2])
            out[f"{key}_xwall"], out[f"{key}_xcpu"] = float(cells[8]), float(cells[9])
        elif cells[0].startswith("Python loop"):
            out["python_x"] = float(re.match(r"(\d+)x", cells[8]).group(1))
    for m in _COST_RE.finditer(text):
        c = m.group(1)[:3]
        names = ("fwd_us", "eval_us", "eval_fp", "fixed_us", "fixed_fp", "allowed")
        for name, v in zip(names, m.groups()[1:], strict=True):
            out[f"{c}_{name}"] = float(v)
    load = re.findall(r"load average: ([\d.]+)", text)
    out["load_start"], out["load_end"] = float(load[0]), float(load[-1])
    return out


@group(
    "smc_bench", slow=False, how="benchmarks/bench_control.py --repeats 9, its two recorded runs (BENCH_RUNS)"
)
def smc_bench() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    runs = [_bench_run(ROOT / p) for p in BENCH_RUNS]
    out = {f"smc_b{i}_{k}": v for i, r in enumerate(runs, 1) for k, v in r.items()}
    for name in ("fwd_us", "eval_us", "eval_fp", "fixed_us", "fixed_fp"):
        vals = [r[f"{c}_{name}"] for r in runs for c in ("imp", "exp")]
        out[f"smc_cost_{name}_lo"], out[f"smc_cost_{name}_hi"] = min(vals), max(vals)
    allowed = [r["imp_allowed"] for r in runs]
    out["smc_cost_allowed_lo"], out["smc_cost_allowed_hi"] = min(allowed), max(allowed)
    for row in ("imp_secant", "exp_secant"):
        vals = [r[f"{row}_xcpu"] for r in runs]
        out[f"smc_{row}_xcpu_lo"], out[f"smc_{row}_xcpu_hi"] = min(vals), max(vals)
    for col in ("wall", "cpu"):  # the larger of a row's two runs over the smaller, the largest row
        out[f"smc_bench_spread_{col}_pct"] = max(
            100 * (max(a, b) / min(a, b) - 1)
            for a, b in ((runs[0][f"{row}_{col}"], runs[1][f"{row}_{col}"]) for row in _BENCH_ROWS.values())
        )
    loads = [r[k] for r in runs for k in ("load_start", "load_end")]
    out["smc_bench_load_lo"], out["smc_bench_load_hi"] = min(loads), max(loads)
    return out


for _i in (1, 2):
    for _row in _BENCH_ROWS.values():
        for _col, _what in (("wall", "wall time [ms]"), ("cpu", "thread CPU time [ms]"),
                            ("xwall", "x open-loop simulate, wall"),
                            ("xcpu", "x open-loop simulate, CPU")):  # fmt: skip
            number(f"smc_b{_i}_{_row}_{_col}", "smc_bench", f"bench_control run {_i}, {_row}: {_what}")
    number(
        f"smc_b{_i}_python_x", "smc_bench", f"bench_control run {_i}: Python loop per step / compiled loop"
    )
for _name, _what in (("fwd_us", "forward pass [us]"), ("eval_us", "marginal read-only evaluation [us]"),
                     ("eval_fp", "the same in forward passes"), ("fixed_us", "fixed cost per update [us]"),
                     ("fixed_fp", "the same in forward passes")):  # fmt: skip
    number(f"smc_cost_{_name}_lo", "smc_bench", f"cost model, both runs and couplings: least {_what}")
    number(f"smc_cost_{_name}_hi", "smc_bench", f"cost model, both runs and couplings: largest {_what}")
number("smc_cost_allowed_lo", "smc_bench", "evaluations per implicit update that 1.5x allows, the lower run")
number("smc_cost_allowed_hi", "smc_bench", "the same, the higher run")
for _row in ("imp_secant", "exp_secant"):
    number(f"smc_{_row}_xcpu_lo", "smc_bench", f"{_row}: x open-loop simulate in CPU time, the lower run")
    number(f"smc_{_row}_xcpu_hi", "smc_bench", f"{_row}: the same, the higher run")
number("smc_bench_spread_wall_pct", "smc_bench", "largest run-to-run difference of a row's wall time [%]")
number("smc_bench_spread_cpu_pct", "smc_bench", "largest run-to-run difference of a row's CPU time [%]")
number("smc_bench_load_lo", "smc_bench", "load average (1 min) before/after the runs: least")
number("smc_bench_load_hi", "smc_bench", "load average (1 min) before/after the runs: largest")


# ----------------------------------------------------------------------------- the seed's case
def _levels(r, plan):
    """The applied field's level index at each update."""
    import numpy as np

    return np.round((r.field[r.update] - plan.u_min) / plan.step).astype(int)


@group(
    "smc_seed_loop",
    slow=True,
    how="the seed's case (80 x 80 preset grid, 5000 steps, sign law, case 1) as bench_control.py runs it",
)
def smc_seed_loop() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    import hemkit as hk
    from hemkit.controllers import SlidingModeController
    from hemkit.loops.sliding_mode import KernelPlan, build_sliding_mode_models, simulate_closed_loop
    from hemkit.reproduce import ch4

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plant, inv, rod = build_sliding_mode_models(dt=ch4.DT, control_every=ch4.N_EVERY)
    t, yd, dyd = ch4._reference(False)

    def run(**kw):
        ctrl = hk.SlidingModeController(
            rod, lam=ch4.SEED["lam"], eta=ch4.SEED["eta"], e_max=ch4.SEED["e_max"][0]
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return simulate_closed_loop(plant, rod, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv,
                                        control_every=ch4.N_EVERY, **kw)  # fmt: skip

    ip = KernelPlan(inv)
    out = {}
    for coupling in ("implicit", "explicit"):
        runs = {w: run(coupling=coupling, warm_start=w) for w in ("centre", "secant")}
        r = runs["secant"]
        lev = _levels(r, ip)
        # the extrapolated level c = 2 l_{k-1} - l_{k-2} missed by two: the level turning back
        back = np.abs(lev[2:] - (2 * lev[1:-1] - lev[:-2])) == 2
        out[f"smc_{coupling}_turning_back"] = float(back.sum())
        for w, x in runs.items():
            ev = x.evaluations[x.update][2:][back]
            out[f"smc_{coupling}_{w}_back_lo"], out[f"smc_{coupling}_{w}_back_hi"] = (
                float(ev.min()),
                float(ev.max()),
            )
        if coupling == "implicit":
            n = int(r.update.sum())
            out["smc_updates"] = float(n)
            # one inverse and one plant level per iterate that moves: 2 x the plant's evaluations
            out["smc_least_evals"] = 2 * (2 * r.n_cycled + (n - r.n_cycled)) / n
            out["smc_case1_max_iter"] = float(r.n_max_iter)
            out["smc_field_min_mv"] = float(r.field.min()) / 1e6
    sec = run(method="secant")
    out["smc_secant_iterations"] = sec.iteration_stats()["mean"]
    out["smc_secant_max_iter"] = float(sec.n_max_iter)
    out["smc_ei_span_mv"] = float(plant.grid.interaction_nodes[-1]) / 1e6
    # what an inverse pass reads besides its table: the x+/x- fractions and the weights
    out["smc_inverse_state_kb"] = (inv.initial_state("poled").fractions.nbytes + ip.weights.nbytes) / 1e3
    # the exact inverse with case 2's e_max (ch4._case2_sentence's check)
    big = ch4._run(
        False,
        ch4._models(False)[1],
        SlidingModeController(rod, lam=ch4.SEED["lam"], eta=ch4.SEED["eta"], e_max=ch4.SEED["e_max"][1]),
    )
    out["smc_c1_big_max_e"] = big.max_abs_inversion_error
    return out


for _k, _h in (
    (
        "smc_implicit_turning_back",
        "implicit 'secant': updates whose level misses the extrapolated one by two",
    ),
    ("smc_explicit_turning_back", "the same, explicit coupling (its own run)"),
    ("smc_updates", "controller updates of the seed's run"),
    (
        "smc_least_evals",
        "2 x plant evaluations per update (one inverse and one plant level per moving iterate)",
    ),
    ("smc_case1_max_iter", "updates that hit max_iter, implicit, case 1"),
    ("smc_field_min_mv", "smallest field applied, case 1 [MV/m]"),
    ("smc_secant_iterations", "method='secant': iterations per update"),
    ("smc_secant_max_iter", "method='secant': updates that hit max_iter"),
    ("smc_ei_span_mv", "E_I half-span of the preset's 80 x 80 grid [MV/m]"),
    ("smc_inverse_state_kb", "the inverse's fractions and weights at 80 x 80 [kB]"),
    ("smc_c1_big_max_e", "max |e| of the exact inverse with case 2's e_max [-]"),
):
    number(_k, "smc_seed_loop", _h)
for _c in ("implicit", "explicit"):
    for _w in ("centre", "secant"):
        number(f"smc_{_c}_{_w}_back_lo", "smc_seed_loop", f"{_c}, {_w!r}: least evaluations at those updates")
        number(f"smc_{_c}_{_w}_back_hi", "smc_seed_loop", f"{_c}, {_w!r}: most evaluations at those updates")


# ----------------------------------------------------------------------------- chatter, anti-windup
@group("smc_chatter", slow=True, how="hemkit.reproduce.ch4.chatter_runs(False): case 1, both offsets")
def smc_chatter() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.reproduce import ch4

    runs = ch4.chatter_runs(False)
    seed = {name: r.chatter()["rms_tracking_error"] for name, r in runs[ch4.CHATTER_REFERENCES[0][1]]}
    sign = seed["sign (4.13)"]
    # the super-twisting gains as the law names give them, L = f e_max/T
    factor = {n: float(m.group(1) or 1) for n in seed if (m := re.search(r"L = ([\d.]+)? ?e_max/T", n))}
    aw = [f for n, f in factor.items() if n.endswith("anti-windup")]
    no_aw = {n: f for n, f in factor.items() if not n.endswith("anti-windup")}
    weak = min(no_aw.values())
    ratios = [seed[n] / sign for n, f in no_aw.items() if f > weak]
    return {
        "smc_st_l_lo": min(aw),
        "smc_st_l_hi": max(aw),
        "smc_st_l_weak": weak,
        "smc_st_noaw_l_lo": min(f for f in no_aw.values() if f > weak),
        "smc_st_noaw_min": min(ratios),
        "smc_st_noaw_max": max(ratios),
    }


for _k, _h in (
    ("smc_st_l_lo", "smallest L/(e_max/T) of the anti-windup super-twisting runs"),
    ("smc_st_l_hi", "largest L/(e_max/T) of the anti-windup super-twisting runs"),
    ("smc_st_l_weak", "smallest L/(e_max/T) tried (without anti-windup)"),
    ("smc_st_noaw_l_lo", "smallest L/(e_max/T) of the other runs without anti-windup"),
    ("smc_st_noaw_min", "those runs' rms error / the sign law's, seed offset: least"),
    ("smc_st_noaw_max", "the same: largest"),
):
    number(_k, "smc_chatter", _h)


@group(
    "smc_anti_windup",
    slow=True,
    how="hemkit.reproduce.ch4.anti_windup_4_4 (full) CSV; the same runs on table='shifted'",
)
def smc_anti_windup() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    import hemkit as hk
    from hemkit.controllers import BoundaryLayerController
    from hemkit.loops.sliding_mode import build_sliding_mode_models, simulate_closed_loop
    from hemkit.reproduce import ch4

    rows = item_csv(lambda tmp: ch4.anti_windup_4_4(tmp, False), "ch4_anti_windup.csv")
    off = [float(r["worst [%]"]) for r in rows if r["anti-windup"] == "off"]
    floor = [abs(float(r["worst [%]"])) for r in rows if r["anti-windup"] == "-"]
    # case 1's boundary layer with anti-windup on the plant of the previous release (table='shifted'),
    # as anti_windup_4_4 runs it
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plant, inv, rod = build_sliding_mode_models(dt=ch4.DT, control_every=ch4.N_EVERY, table="shifted")
        phi = plant.material.piezoelectric_constant * plant.table.inputs.step * rod.static_gain
        ctrl = BoundaryLayerController(rod, lam=ch4.SEED["lam"], eta=ch4.SEED["eta"],
                                       e_max=ch4.SEED["e_max"][0],
                                       phi=phi, anti_windup=True)  # fmt: skip
        t, yd, dyd = ch4._reference(False)
        r = simulate_closed_loop(plant, rod, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv,
                                 control_every=ch4.N_EVERY)  # fmt: skip
    win = r.saturation_windows()
    pk = ch4._peak_shortfalls(r, win[0][1] if win else 1.0 / ch4.FREQ)
    # the --fast check of the previous release: the 5 % error on the 16 x 16 shifted-table inverse
    grid = hk.GridParams(16, 16)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        i1 = build_sliding_mode_models(grid=grid, dt=ch4.DT, control_every=ch4.N_EVERY, table="shifted")[1]
        i2 = build_sliding_mode_models(grid=grid, dt=ch4.DT, control_every=ch4.N_EVERY, table="shifted",
                                       inverse_error=0.05)[1]  # fmt: skip
    k = np.arange(201)
    e = 1e6 * 0.5 * (1 - np.cos(2 * np.pi * k / 100))  # ch4._parameter_error_effect's probe
    tk = i1.dt * k
    d = float(np.abs(i1.simulate(tk, e, "poled").strain - i2.simulate(tk, e, "poled").strain).max())
    return {
        "smc_aw_off_min": min(off),
        "smc_aw_off_max": max(off),
        "smc_aw_floor_min": min(floor),
        "smc_aw_floor_max": max(floor),
        "smc_shifted_bl_aw_pct": 100 * max(pk, key=abs),
        "smc_shifted_fast_change": d,
    }


for _k, _h in (
    ("smc_aw_off_min", "worst peak shortfall without anti-windup, least of the four runs [% of A]"),
    ("smc_aw_off_max", "the same, largest [% of A]"),
    ("smc_aw_floor_min", "|worst peak error| without saturation (offset 0.04 %), least [% of A]"),
    ("smc_aw_floor_max", "the same, largest [% of A]"),
    (
        "smc_shifted_bl_aw_pct",
        "case 1, boundary layer, anti-windup on the table='shifted' plant: worst [% of A]",
    ),
    (
        "smc_shifted_fast_change",
        "5 % error's strain change, 16 x 16 table='shifted' inverse, 0-1 MV/m probe [-]",
    ),
):
    number(_k, "smc_anti_windup", _h)


# ----------------------------------------------------------------------------- side by side, tests
@group(
    "smc_first_iterate",
    slow=True,
    how="tools/smc_first_iterate.py main(5000): the seed's case, Python engine",
)
def smc_first_iterate() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    res = repo_module("tools/smc_first_iterate.py").main(5000)
    return {f"smc_fi_{k}": v for k, v in res.items()}


number(
    "smc_fi_iterations_python",
    "smc_first_iterate",
    "iterations per update, first iterate y_k (Python engine)",
)
number("smc_fi_iterations_extrapolated", "smc_first_iterate", "the same, first iterate y_free + cb eps_k")
number("smc_fi_max_abs_dy_extrapolated", "smc_first_iterate", "max |output difference| of the two runs [-]")


@group(
    "smc_warm_tests",
    slow=True,
    how="tests/test_loop_warm.py: its laws, settings and the jump reference's cold runs",
)
def smc_warm_tests() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import importlib

    import numpy as np

    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    tw = importlib.import_module("tests.test_loop_warm")
    marks = tw.test_warm_starts_are_bit_identical_to_the_cold_search.pytestmark
    opts = next(m.args[1] for m in marks if m.args[0] == "opts")
    jumps = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for law in sorted(tw.LAWS):
            jumps.append(float(np.abs(np.diff(tw._levels(tw._run(law, "off", ref=tw._jumps)))).max()))
    return {
        "smc_warm_laws": float(len(tw.LAWS)),
        "smc_warm_settings": float(len(opts)),
        "smc_warm_jump_lo": min(jumps),
        "smc_warm_jump_hi": max(jumps),
    }


for _k, _h in (
    ("smc_warm_laws", "laws of tests/test_loop_warm.py"),
    ("smc_warm_settings", "its option settings of the bit-identity test"),
    ("smc_warm_jump_lo", "the jump reference: largest level change between updates, the least over the laws"),
    ("smc_warm_jump_hi", "the same, the largest over the laws"),
):
    number(_k, "smc_warm_tests", _h)


# ----------------------------------------------------------------------------- docs/control.md's quotes
# (several overlap a quote of tools/docs_numbers.py or tools/numbers_err.py that prints the same
# sentence's results: these cover the set-up numbers those templates spell out)
quote(C, "(80 x 80, Gauss rule, E_I over ±{smc_ei_span_mv} MV/m)")
quote(C, "(c = {p_pzt_90deg_smith2005_damping} N s/m, the\n  preset's")
quote(C, "is far below the\n  {smc_dt_ms} ms step")
quote(C, "over {smc_duration} s) and the {smc_feasible_offset_pct} %\n  offset feasible")
quote(
    C,
    "(the level turning back: {smc_explicit_turning_back} of {smc_updates} seed\n  updates with the explicit "
    "coupling)",
)
quote(
    C,
    "'secant'\n  takes {smc_explicit_secant_back_lo} passes there, `'centre'` (c, its neighbour, then a "
    "bisection of the half-range beyond)\n  {smc_explicit_centre_back_lo}-{smc_explicit_centre_back_hi} "
    "(the implicit coupling, "
    "{smc_implicit_turning_back} such updates, all iterations and the plant's levels counted: "
    "{smc_implicit_secant_back_hi}\n  against {smc_implicit_centre_back_lo}-{smc_implicit_centre_back_hi}).",
)
quote(C, "on {smc_warm_laws} laws x {smc_warm_settings} settings on 16 x 16")
quote(C, "on a reference with jumps of {smc_warm_jump_lo}–{smc_warm_jump_hi} levels between updates")
quote(C, "level per iterate that moves, {smc_least_evals}.")
quote(C, "{smc_b2_python_x}x the compiled loop's time per step on the seed's case in the\nsecond run")
quote(C, "at load average {smc_bench_load_lo}–{smc_bench_load_hi} (other")
for _row, _name in (
    ("imp_off", "implicit, 'off' (cold)"),
    ("imp_centre", "implicit, 'centre'"),
    ("imp_secant", "implicit, 'secant' (default)"),
    ("exp_secant", "explicit, 'secant'"),
    ("ol_inverse", "open-loop inverse, same steps"),
):
    _b = "**" if _row in ("imp_secant", "exp_secant") else ""
    quote(
        C,
        f"| {_name} | {{smc_b1_{_row}_wall}} / {{smc_b2_{_row}_wall}} | "
        f"{{smc_b1_{_row}_cpu}} / {{smc_b2_{_row}_cpu}} | "
        f"{{smc_b1_{_row}_xwall}} / {{smc_b2_{_row}_xwall}} | "
        f"{_b}{{smc_b1_{_row}_xcpu}} / {{smc_b2_{_row}_xcpu}}{_b} |",
    )
quote(
    C,
    "| plant forward only (open-loop simulate) | {smc_b1_forward_wall} / {smc_b2_forward_wall} | "
    "{smc_b1_forward_cpu} / {smc_b2_forward_cpu} | {smc_b1_forward_xwall} | {smc_b1_forward_xcpu} |",
)
quote(C, "took {smc_b1_python_x}x / {smc_b2_python_x}x the compiled\nloop's time per step")
quote(C, "the second run's {smc_b2_python_x}x is the one to go by")
quote(
    C,
    "met by the explicit coupling ({smc_exp_secant_xcpu_lo}–{smc_exp_secant_xcpu_hi}× in CPU time) "
    "and NOT by "
    "the seed's\nimplicit one ({smc_imp_secant_xcpu_lo}–{smc_imp_secant_xcpu_hi}×).",
)
quote(
    C,
    "a forward pass costs {smc_cost_fwd_us_lo}–{smc_cost_fwd_us_hi} µs, a read-only evaluation\n"
    "{smc_cost_eval_us_lo}–{smc_cost_eval_us_hi} µs ({smc_cost_eval_fp_lo}–{smc_cost_eval_fp_hi} "
    "forward passes;",
)
quote(
    C,
    "fixed cost of\n{smc_cost_fixed_us_lo}–{smc_cost_fixed_us_hi} µs "
    "({smc_cost_fixed_fp_lo}–{smc_cost_fixed_fp_hi} "
    "forward passes:",
)
quote(C, "allows {smc_cost_allowed_lo}–{smc_cost_allowed_hi} evaluations per implicit update")
quote(C, "(they are {ctl_naive_mb} MB and {smc_inverse_state_kb} kB, its fractions and weights")
quote(
    C,
    "{smc_fi_iterations_python} -> {smc_fi_iterations_extrapolated} iterations per update, and the results "
    "differed\n  (max |dy| {smc_fi_max_abs_dy_extrapolated}).",
)
quote(
    C,
    "needs {smc_secant_iterations} iterations per update on the quantized field (the residual "
    "is\n  piecewise "
    "constant; {smc_secant_max_iter} of {smc_updates} updates stop at `max_iter`)",
)
quote(
    C,
    "same {smc_c1_big_max_e}: case 2's larger error comes from its larger switching gain, not from the "
    "{smc_param_error_pct} %\n  parameter error",
)
quote(C, "on a {smc_probe_lo_mv}–{smc_probe_hi_mv} MV/m probe cycle")
quote(C, "offset raised to {smc_feasible_offset_pct} % (reachable; not in the seed)")
quote(C, "(the iteration cycles), {smc_case1_max_iter} hit max_iter;")
quote(C, "| same law, offset {smc_feasible_offset_pct} %, no saturation |")
quote(C, "| case 1, boundary layer φ = {smc_phi} |")
quote(
    C,
    "removes the windup (the {smc_aw_off_min}–{smc_aw_off_max} % shortfall is gone) but the "
    "{smc_aw_target_pct} % "
    "target is\n  not met: the peak error of the law itself, measured where nothing saturates, is already "
    "{smc_aw_floor_min}–{smc_aw_floor_max} %",
)
quote(C, "the same law reached {smc_shifted_bl_aw_pct} % (an overshoot within\n  the target)")
quote(C, "from a low guess ({smc_emax_initial}) does not converge")
quote(C, "unsaturated steps (safety {smc_emax_safety}) it converges")
quote(C, "but not in {ch4_emax_runs} runs for case 1 ({emax_reach_case1_growth} per run)")
quote(
    C,
    "(offset {smc_feasible_offset_pct} %) times per\n  second; a boundary layer of one field level's output "
    "(φ = {smc_phi})",
)
quote(C, "with L between\n  {smc_st_l_lo} and {smc_st_l_hi} e_max/T (T = control period)")
quote(C, "seed's reference L = {smc_st_l_hi} e_max/T reverses")
quote(C, "rms error,\n  L = {smc_st_l_lo} e_max/T")
quote(C, "(rms {smc_st_noaw_min}–{smc_st_noaw_max}x the sign law's at\n  L ≥ {smc_st_noaw_l_lo} e_max/T)")
quote(C, "(L = {smc_st_l_weak} e_max/T: rms")
quote(C, "the loop applies {smc_field_min_mv}–{fig42_field_max_mv} MV/m")
quote(C, "(open loop, {smc_fig42_freq} Hz, {smc_fig42_periods} periods from poled")
quote(C, "over ±{smc_bipolar_mv} MV/m open loop")
quote(C, "40 e_max runs; fewer of both before): the\n  {smc_param_error_pct} % error changes")
quote(C, "(on the earlier shifted-table plant it moved by only {smc_shifted_fast_change})")
quote(
    C,
    "(a row's two CPU times differ by at most {smc_bench_spread_cpu_pct} %, its wall times by\nup to "
    "{smc_bench_spread_wall_pct} %)",
)
