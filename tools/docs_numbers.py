#!/usr/bin/env python
"""Numbers quoted in README.md and docs/*.md, computed by hemkit and checked against the text.

Each :class:`Number` says how hemkit computes it (a *group* function that returns several
values from one set of runs) and each :class:`Quote` where a document prints it: a template of
the document's own text in which ``{key}`` stands for the printed number. The computed values
are kept in ``docs/_numbers.json`` with how each was computed, so that a check costs nothing:

- ``tests/test_docs_numbers.py`` (default run) finds every template in its file and checks that
  the printed number equals the data file's value to the printed precision (half a unit in the
  last printed digit, plus the number's ``rtol`` where the value is a measurement such as a
  time), and recomputes the cheap groups;
- its ``slow`` tests recompute the expensive groups (full-resolution reproductions) and compare
  them with the data file.

Usage (from the repository root; PYTHONPATH=src)::

    python tools/docs_numbers.py                 # recompute every group, rewrite the data file
    python tools/docs_numbers.py --groups ch4_closed_loop,readme_calibration
    python tools/docs_numbers.py --check         # only compare the documents with the data file
    python tools/docs_numbers.py --list          # the numbers, their groups and where quoted

Other engineers add their own groups without editing this file: every ``tools/numbers_*.py`` is
imported after the groups here (in name order) and declares its groups, numbers and quotes with
the same decorators::

    from docs_numbers import group, number, quote

    @group("sma_creep", slow=False, how="hemkit.reproduce.ch3_sma ... (what is run)")
    def sma_creep() -> dict[str, float]:
        return {"sma_creep_per_hold": ...}

    number("sma_creep_per_hold", "sma_creep", "creep per hold [C/m^2]")
    quote("docs/sma-model.md", "creeps {sma_creep_per_hold} C/m² per hold")

After changing code that moves a number: rerun its group, then edit the documents until
``--check`` passes. README.md is edited by the coordinator: ``--check`` lists its stale quotes.
Timing numbers (benchmarks) are not listed: they are machine-dependent and come from
``benchmarks/`` with the machine named next to them.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import tempfile
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "docs" / "_numbers.json"

#: a printed number: optional sign (ASCII or Unicode minus), digits with thousands commas,
#: decimals, an exponent
NUMBER_RE = r"([-+\u2212]?\d[\d,]*(?:\.\d+)?(?:e[-+\u2212]?\d+)?)"


@dataclass(frozen=True)
class Quote:
    """Where a document prints numbers: ``template`` is its text with ``{key}`` placeholders."""

    file: str
    template: str

    def regex(self) -> tuple[re.Pattern, list[str]]:
        """The template as a regex (one group per placeholder) and its keys."""
        parts = re.split(r"\{([a-z0-9_]+)\}", self.template)
        keys = parts[1::2]
        pattern = "".join(re.escape(p) if i % 2 == 0 else NUMBER_RE for i, p in enumerate(parts))
        return re.compile(pattern), keys


@dataclass(frozen=True)
class Number:
    """One computed number: its group, what it is (with unit), an extra relative tolerance."""

    key: str
    group: str
    how: str
    rtol: float = 0.0


@dataclass
class Group:
    """A function computing several numbers from one set of runs; ``slow`` ones run under slow."""

    name: str
    func: Callable[[], dict[str, float]]
    slow: bool
    how: str
    numbers: list[Number] = field(default_factory=list)
    data: Path = DATA  # the data file its values are kept in


GROUPS: dict[str, Group] = {}
_DATA_OF_NEW_GROUPS = [DATA]  # a plug-in's groups go to its own data file


def group(name: str, *, slow: bool, how: str):
    """Register a group function under ``name``."""

    def deco(func):
        """Register ``func``."""
        if name in GROUPS:
            raise RuntimeError(f"group {name!r} is declared twice")
        GROUPS[name] = Group(name, func, slow, how, data=_DATA_OF_NEW_GROUPS[-1])
        return func

    return deco


def number(key: str, grp: str, how: str, rtol: float = 0.0) -> None:
    """Declare a number of group ``grp``."""
    GROUPS[grp].numbers.append(Number(key, grp, how, rtol))


# ---------------------------------------------------------------------------- the groups
@group("readme_calibration", slow=False, how="README's calibration example, run as printed")
def readme_calibration() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    import hemkit as hk
    from hemkit.calibrate import Record, fit

    true = hk.Ferroelectric180.from_preset(grid=hk.GridParams(16, 16))
    t = np.linspace(0.0, 1.0, 401)
    e = 2e6 * np.sin(2 * np.pi * t)
    p = true.simulate(t, e).polarization + np.random.default_rng(0).normal(0.0, 2e-3, t.size)
    res = fit(
        Record(e, p, ("polarization",), timepts=t),
        "pzt_180deg_smith2005",
        ["remanence_polarization", "coercive_log_std"],
        grid=16,
    )
    return {
        "readme_sigma_c_fit": float(res.values["coercive_log_std"]),
        "readme_sigma_c_preset": float(true.densities.coercive_log_std),
    }


number("readme_sigma_c_fit", "readme_calibration", "fitted coercive_log_std (sigma_c) [-]")
number("readme_sigma_c_preset", "readme_calibration", "the preset's coercive_log_std [-]")


@group("ch4_material", slow=False, how="closed form from the pzt_90deg_smith2005 preset")
def ch4_material() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.params import load_preset

    m = load_preset("pzt_90deg_smith2005").material
    # fully poled (x+ = 1), E = 0: s_E sigma_0 + eps_R^+ (= eps_R^90 + eps_Delta_R)
    return {"eps_mat_poled_e0": m.elastic_compliance * m.prestress + m.remanence_strain_180}


number("eps_mat_poled_e0", "ch4_material", "eps_mat(E = 0) fully poled, s_E sigma_0 + eps_R^+ [-]")


def _ch4_item(name: str):
    """Run a Chapter 4 item in full mode into a temporary folder (its CSVs are read back)."""
    from hemkit.reproduce import ch4

    tmp = Path(tempfile.mkdtemp(prefix="docs_numbers_"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        item = getattr(ch4, name)(tmp, False)
    return item, tmp


@group("ch4_feasibility", slow=True, how="hemkit.reproduce.ch4 (80 x 80 plant): feasibility_4_3_2's checks")
def ch4_feasibility() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.controllers import check_reference, reachable_strain_range
    from hemkit.reproduce import ch4

    plant, _, _, rod = ch4._models(False)
    t, yd, dyd = ch4._reference(False)
    reach = reachable_strain_range(plant, duration=float(t[-1]), field_max=2e6, initial_state="poled")
    chk = check_reference(plant, rod, t, yd, reference_derivative=dyd)
    e0 = plant.simulate(t[:11], np.zeros(11), "poled").strain[-1]
    return {
        "reachable_min": float(reach[0]),
        "required_min": float(chk.required_strain.min()),
        "eps_mat_e0_1ms": float(e0),
    }


number("reachable_min", "ch4_feasibility", "strain reachable from poled with 0 <= E <= 2 MV/m over 0.5 s [-]")
number("required_min", "ch4_feasibility", "smallest eps_mat (4.15) needs for the seed's reference [-]")
number("eps_mat_e0_1ms", "ch4_feasibility", "eps_mat at E = 0, 1 ms after the poled state [-]")


@group("ch4_closed_loop", slow=True, how="hemkit.reproduce.ch4 (80 x 80, 5000 steps): the two cases")
def ch4_closed_loop() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.controllers import SlidingModeController
    from hemkit.reproduce import ch4

    plant, inv1, inv2, rod = ch4._models(False)
    r1, r2 = ch4._cases(False)
    c = {
        i: SlidingModeController(rod, lam=ch4.SEED["lam"], eta=ch4.SEED["eta"], e_max=ch4.SEED["e_max"][i])
        for i in (0, 1)
    }
    v1 = ch4._run(False, inv1, c[0], ch4.FEASIBLE_OFFSET)
    v2 = ch4._run(False, inv2, c[1], ch4.FEASIBLE_OFFSET)
    d_here, _, level = ch4._parameter_error_effect(False)
    d_fast, _, _ = ch4._parameter_error_effect(True)
    e_hi = float(r1.field.max())
    w, span, _, _ = ch4._loop_width(plant, 0.0, e_hi)
    w_bi, _, _, _ = ch4._loop_width(plant, -2e6, 2e6)
    out = {
        "max_e_case1": r1.max_abs_inversion_error,
        "max_e_case2": r2.max_abs_inversion_error,
        "be_case1": r1.max_abs_be,
        "be_case2": r2.max_abs_be,
        "rms_rel_case1_pct": 100 * r1.chatter()["rms_relative_error"],
        "rms_rel_case2_pct": 100 * r2.chatter()["rms_relative_error"],
        "rms_rel_case1_offset004_pct": 100 * v1.chatter()["rms_relative_error"],
        "rms_rel_case2_offset004_pct": 100 * v2.chatter()["rms_relative_error"],
        "saturated_steps_case1": int(r1.saturated.sum()),
        "saturated_updates_case1": int(r1.saturated[r1.update].sum()),
        "updates": int(r1.update.sum()),
        "steps": int(r1.timepts.size),
        "cycled_case1": r1.n_cycled,
        "evaluations_mean_case1": r1.iteration_stats()["mean"],
        "probe_strain_change": d_here,
        "probe_strain_change_levels": d_here / level,
        "probe_strain_change_fast": d_fast,
        "fig42_field_max_mv": e_hi / 1e6,
        "fig42_width_pct": 100 * w,
        "fig42_span_pct": 100 * span,
        "fig42_width_of_span_pct": 100 * w / span,
        "fig42_bipolar_width_pct": 100 * w_bi,
    }
    return {k: float(v) for k, v in out.items()}


for _k, _h in [
    ("max_e_case1", "max |e|, case 1 [-]"),
    ("max_e_case2", "max |e|, case 2 [-]"),
    ("be_case1", "b max|e|, case 1 [force units]"),
    ("be_case2", "b max|e|, case 2"),
    ("rms_rel_case1_pct", "rms relative tracking error, case 1 [%]"),
    ("rms_rel_case2_pct", "rms relative tracking error, case 2 [%]"),
    ("rms_rel_case1_offset004_pct", "the same, offset 0.04 %, case 1 [%]"),
    ("rms_rel_case2_offset004_pct", "the same, offset 0.04 %, case 2 [%]"),
    ("saturated_steps_case1", "steps with the inverse saturated, case 1"),
    ("saturated_updates_case1", "controller updates with the inverse saturated, case 1"),
    ("updates", "controller updates in the run"),
    ("steps", "plant steps in the run"),
    ("cycled_case1", "updates without a fixed point (cycling), case 1"),
    ("evaluations_mean_case1", "mean fixed-point evaluations per update, case 1"),
    ("probe_strain_change", "max strain change of the 5%-off inverse on a 0-1 MV/m probe cycle [-]"),
    ("probe_strain_change_levels", "the same in units of one field level's d dE"),
    ("probe_strain_change_fast", "the same on the --fast 16 x 16 inverse [-]"),
    ("fig42_field_max_mv", "largest field of case 1 [MV/m]"),
    ("fig42_width_pct", "open-loop loop width over 0..that field [% strain]"),
    ("fig42_span_pct", "its strain span [% strain]"),
    ("fig42_width_of_span_pct", "width / span [%]"),
    ("fig42_bipolar_width_pct", "loop width over +-2 MV/m [% strain]"),
]:
    number(_k, "ch4_closed_loop", _h)


@group("ch4_chatter", slow=True, how="hemkit.reproduce.ch4.chatter_runs(False): case 1, both offsets")
def ch4_chatter() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.reproduce import ch4

    runs = ch4.chatter_runs(False)
    out = {}
    for (_, tag), short in zip(ch4.CHATTER_REFERENCES, ("seed", "reach"), strict=True):
        ch = {
            name.split(",")[0] if name.startswith("boundary") else name: r.chatter() for name, r in runs[tag]
        }
        sign = ch["sign (4.13)"]
        out[f"chatter_{short}_sign_reversals"] = sign["field_reversals_per_s"]
        out[f"chatter_{short}_sign_rms"] = sign["rms_tracking_error"]
        out[f"chatter_{short}_bl_rms"] = ch["boundary layer"]["rms_tracking_error"]
        for law, key in (
            ("super-twisting, L = 0.3 e_max/T, anti-windup", "st03aw"),
            ("super-twisting, L = 0.1 e_max/T, anti-windup", "st01aw"),
            ("super-twisting, L = e_max/T", "st1"),
            ("super-twisting, L = 0.01 e_max/T", "st001"),
        ):
            out[f"chatter_{short}_{key}_reversals"] = ch[law]["field_reversals_per_s"]
            out[f"chatter_{short}_{key}_rms_ratio"] = (
                ch[law]["rms_tracking_error"] / sign["rms_tracking_error"]
            )
    return {k: float(v) for k, v in out.items()}


for _s, _t in (("seed", "seed offset 0.03 %"), ("reach", "offset 0.04 %")):
    number(f"chatter_{_s}_sign_reversals", "ch4_chatter", f"sign law field reversals per s, {_t}")
    number(f"chatter_{_s}_sign_rms", "ch4_chatter", f"sign law rms tracking error, {_t} [-]")
    number(f"chatter_{_s}_bl_rms", "ch4_chatter", f"boundary layer rms tracking error, {_t} [-]")
    for _key, _law in (
        ("st03aw", "L = 0.3 e_max/T, anti-windup"),
        ("st01aw", "L = 0.1 e_max/T, anti-windup"),
        ("st1", "L = e_max/T"),
        ("st001", "L = 0.01 e_max/T"),
    ):
        number(
            f"chatter_{_s}_{_key}_reversals", "ch4_chatter", f"super-twisting {_law}: reversals per s, {_t}"
        )
        number(
            f"chatter_{_s}_{_key}_rms_ratio",
            "ch4_chatter",
            f"super-twisting {_law}: rms error / the sign law's, {_t}",
        )


@group("ch4_anti_windup", slow=True, how="hemkit.reproduce.ch4.anti_windup_4_4 (full), its CSV")
def ch4_anti_windup() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import csv

    _, tmp = _ch4_item("anti_windup_4_4")
    out = {}
    with (tmp / "ch4_anti_windup.csv").open(encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            case = row["run"][:6].replace(" ", "")
            law = "sign" if row["law"] == "sign" else "bl"
            aw = {"off": "off", "on": "on", "-": "floor"}[row["anti-windup"]]
            out[f"aw_{case}_{law}_{aw}_pct"] = float(row["worst [%]"])
    return out


for _c in ("case1", "case2"):
    for _l in ("sign", "bl"):
        for _a, _d in (
            ("off", "without anti-windup"),
            ("on", "with anti-windup"),
            ("floor", "offset 0.04 %, no saturation"),
        ):
            number(
                f"aw_{_c}_{_l}_{_a}_pct",
                "ch4_anti_windup",
                f"worst peak shortfall, {_c}, {_l} law, {_d} [% of A] (CSV, 2 decimals)",
                rtol=0.0,
            )


@group("ch4_e_max", slow=True, how="hemkit.reproduce.ch4.e_max_runs(False): 40 runs from 0.01")
def ch4_e_max() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.reproduce import ch4

    runs = ch4.e_max_runs(False)
    (_, _, a1, u1), (_, _, _, u2), (_, _, b1, _), (_, _, b2, _) = runs
    lr = a1.response
    be_sat = lr.actuator_gain * float(np.nanmax(np.abs(lr.inversion_error[lr.saturated])))
    return {
        "emax_case1_be_saturated": be_sat,
        "emax_case1_k_last": ch4.SEED["eta"] + a1.history[-1][0],
        "emax_case1_unsat": u1.e_max,
        "emax_case2_unsat": u2.e_max,
        "emax_reach_case2_runs": float(len(b2.history)) if b2.converged else float("nan"),
        "emax_reach_case2": b2.e_max,
        "emax_reach_case1_growth": float(np.mean(np.diff([b for _, b in b1.history]))),
    }


for _k, _h in [
    ("emax_case1_be_saturated", "b max|e| over the saturated steps of the last run, case 1"),
    ("emax_case1_k_last", "that run's K = eta + e_max"),
    ("emax_case1_unsat", "converged e_max over the unsaturated steps, case 1"),
    ("emax_case2_unsat", "the same, case 2"),
    ("emax_reach_case2_runs", "runs to converge over all steps, offset 0.04 %, case 2"),
    ("emax_reach_case2", "its e_max"),
    ("emax_reach_case1_growth", "mean growth of max|b e| per run, offset 0.04 %, case 1"),
]:
    number(_k, "ch4_e_max", _h)


@group("ch5_seed_run", slow=True, how="hemkit.reproduce.ch5._base(False): the seed's run, 192 nodes")
def ch5_seed_run() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.reproduce import ch5

    base = ch5._base(False)
    rms = {law: ch5._period_rms(base[law]) for law in ch5.LAWS}
    period = int(
        round(2 * 3.141592653589793 / 0.1 / (base["composite"].timepts[1] - base["composite"].timepts[0]))
    )
    return {
        "ch5_t80_composite": base["composite"].time_to_fraction(0.8),
        "ch5_t80_noncomposite": base["noncomposite"].time_to_fraction(0.8),
        "ch5_t80_ratio": base["noncomposite"].time_to_fraction(0.8) / base["composite"].time_to_fraction(0.8),
        "ch5_initial_weight_error": float(base["noncomposite"].weight_error_norm[0]),
        "ch5_rms_first_composite": float(rms["composite"][0]),
        "ch5_rms_first_noncomposite": float(rms["noncomposite"][0]),
        "ch5_rms_last_composite": float(rms["composite"][-1]),
        "ch5_rms_last_noncomposite": float(rms["noncomposite"][-1]),
        "ch5_rms_last_ratio": float(rms["composite"][-1] / rms["noncomposite"][-1]),
        "ch5_bias_composite": float(base["composite"].state_errors[0, -period:].mean()),
    }


for _k, _h in [
    ("ch5_t80_composite", "time to 80 % of the initial weight error, composite [s]"),
    ("ch5_t80_noncomposite", "the same, non-composite [s]"),
    ("ch5_t80_ratio", "their ratio"),
    ("ch5_initial_weight_error", "initial weight error norm"),
    ("ch5_rms_first_composite", "first-period RMS of y1 - y_d, composite [m]"),
    ("ch5_rms_first_noncomposite", "the same, non-composite [m]"),
    ("ch5_rms_last_composite", "last-period RMS, composite [m]"),
    ("ch5_rms_last_noncomposite", "last-period RMS, non-composite [m]"),
    ("ch5_rms_last_ratio", "composite / non-composite last-period RMS"),
    ("ch5_bias_composite", "mean of y1 - y_d over the last period, composite [m]"),
]:
    number(_k, "ch5_seed_run", _h)


#: fig5_variants' rows as docs/adaptive-control.md names them -> (short key, ch5 run options)
CH5_VARIANTS = {
    "non-composite (seed)": ("nc", "noncomposite", {}),
    "composite (seed, filter pole 0.1)": ("co", "composite", {}),
    "composite, filter pole 1.0 (seed's suggested fix)": ("co_pole1", "composite", {"filter_pole": 1.0}),
    "composite, projection ≥ 0, pole 0.1": ("co_proj", "composite", {"projection": True}),
    "composite, projection ≥ 0, pole 1.0": (
        "co_proj_pole1",
        "composite",
        {"projection": True, "filter_pole": 1.0},
    ),
    "non-composite, projection ≥ 0": ("nc_proj", "noncomposite", {"projection": True}),
}


@group("ch5_variants", slow=True, how="hemkit.reproduce.ch5 adaptive_variants' runs (full, 192 nodes)")
def ch5_variants() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.reproduce import ch5

    base = ch5._base(False)
    out = {}
    for short, law, opts in CH5_VARIANTS.values():
        r = ch5._run(False, law, **opts) if opts else base[law]
        n_per = int(round(2 * np.pi / 0.1 / (r.timepts[1] - r.timepts[0])))
        out[f"v_{short}_rms"] = float(ch5._period_rms(r)[-1])
        out[f"v_{short}_mean"] = float(r.state_errors[0, -n_per:].mean())
        out[f"v_{short}_t80"] = float(r.time_to_fraction(0.8))
        out[f"v_{short}_final"] = float(r.weight_error_norm[-1])
    return out


for _name, (_short, _, _) in CH5_VARIANTS.items():
    for _q, _h in (
        ("rms", "last-period RMS of y1 - y_d [m]"),
        ("mean", "mean over the last period [m]"),
        ("t80", "time to 80 % of the initial weight error [s]"),
        ("final", "final weight error"),
    ):
        number(f"v_{_short}_{_q}", "ch5_variants", f"{_name}: {_h}")


@group("ch5_stall", slow=True, how="hemkit.reproduce.ch5 fig_5_3's excitation split and the start state")
def ch5_stall() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.loops.adaptive import regressor_gram
    from hemkit.reproduce import ch5

    r = ch5._base(False)["noncomposite"]
    ev, vec = np.linalg.eigh(regressor_gram(r))  # as fig_5_3: the whole run's Gram matrix
    exc = ev >= 1e-3 * ev[-1]
    e0, e1 = r.weight_errors[:, 0], r.weight_errors[:, -1]
    out = {
        "stall_excited": float(exc.sum()),
        "stall_excited_from": float(np.linalg.norm(vec[:, exc].T @ e0)),
        "stall_excited_to": float(np.linalg.norm(vec[:, exc].T @ e1)),
        "stall_other_from": float(np.linalg.norm(vec[:, ~exc].T @ e0)),
        "stall_other_to": float(np.linalg.norm(vec[:, ~exc].T @ e1)),
    }
    out["stall_other_change_pct"] = (
        100 * abs(out["stall_other_to"] - out["stall_other_from"]) / out["stall_other_from"]
    )
    base = ch5._base(False)
    for law, short in (("noncomposite", "nc"), ("composite", "co")):
        dep = float(base[law].weight_error_norm[-1])
        pol = float(ch5._run(False, law, initial_state="poled").weight_error_norm[-1])
        out[f"start_{short}_depoled"], out[f"start_{short}_poled"] = dep, pol
        out[f"start_{short}_change_pct"] = 100 * abs(pol - dep) / dep
    return out


for _k, _h in [
    ("stall_excited", "Gram eigenvalues >= 1e-3 of the largest"),
    ("stall_excited_from", "non-composite weight error in the excited directions, start"),
    ("stall_excited_to", "the same at the end"),
    ("stall_other_from", "the error in the other directions, start"),
    ("stall_other_to", "the same at the end"),
    ("stall_other_change_pct", "its change [%]"),
    ("start_nc_depoled", "final weight error, non-composite, depoled start"),
    ("start_nc_poled", "the same, poled start"),
    ("start_nc_change_pct", "their difference [%]"),
    ("start_co_depoled", "final weight error, composite, depoled start"),
    ("start_co_poled", "the same, poled start"),
    ("start_co_change_pct", "their difference [%]"),
]:
    number(_k, "ch5_stall", _h)

NUMBERS: dict[str, Number] = {n.key: n for g in GROUPS.values() for n in g.numbers}

# ---------------------------------------------------------------------------- the quotes
C = "docs/control.md"
E = "docs/seed-errata.md"
A = "docs/adaptive-control.md"
QUOTES: list[Quote] = [
    Quote("README.md", "(here σ_c {readme_sigma_c_fit} vs {readme_sigma_c_preset})"),
    Quote(C, "infeasible at its troughs (required {required_min} < reachable {reachable_min} over 0.5 s)"),
    Quote(
        C,
        "- Max |e|: case 1 {max_e_case1} (seed bound 5e-6), case 2 {max_e_case2} (seed 1.5e-5); "
        "b·max|e| = {be_case1} and {be_case2}",
    ),
    Quote(
        C,
        "changes the inverse's strain by at most {probe_strain_change} on a 0–1 MV/m probe cycle\n"
        "  ({probe_strain_change_levels} of a field level)",
    ),
    Quote(
        C,
        "(4.15) needs ε_mat down to {required_min}, the poled\n  material gives {eps_mat_e0_1ms} at E = 0 "
        "and relaxes to {reachable_min} over the run.",
    ),
    Quote(
        C,
        "{saturated_updates_case1} of {updates} updates ({saturated_steps_case1} of {steps}\n  steps, five "
        "trough windows)",
    ),
    Quote(
        C,
        "The rms relative tracking error is {rms_rel_case1_pct} % (case 1) and {rms_rel_case2_pct} % "
        "(case 2); with the\n  offset raised to 0.04 % (reachable; not in the seed) "
        "{rms_rel_case1_offset004_pct} % and {rms_rel_case2_offset004_pct} %.",
    ),
    Quote(
        C,
        "- Fixed point: {cycled_case1} of {updates} updates have none (the iteration cycles), 0 hit "
        "max_iter; {evaluations_mean_case1}\n  evaluations per update on average.",
    ),
    Quote(
        C,
        "| case 1, sign law | worst {aw_case1_sign_off_pct} % | worst {aw_case1_sign_on_pct} % | "
        "{aw_case1_sign_floor_pct} % |",
    ),
    Quote(
        C,
        "| case 1, boundary layer φ = 5.8e-6 | {aw_case1_bl_off_pct} % | {aw_case1_bl_on_pct} % | "
        "{aw_case1_bl_floor_pct} % |",
    ),
    Quote(
        C,
        "| case 2, sign law | {aw_case2_sign_off_pct} % | {aw_case2_sign_on_pct} % | "
        "{aw_case2_sign_floor_pct} % |",
    ),
    Quote(
        C,
        "| case 2, boundary layer | {aw_case2_bl_off_pct} % | {aw_case2_bl_on_pct} % | "
        "{aw_case2_bl_floor_pct} % |",
    ),
    Quote(
        C,
        "at the saturated steps b max|e| = {emax_case1_be_saturated} against that run's K = "
        "{emax_case1_k_last}",
    ),
    Quote(
        C,
        "Measured over the unsaturated steps (safety 1.1) it converges ({emax_case1_unsat} and "
        "{emax_case2_unsat}).",
    ),
    Quote(
        C,
        "variant it converges for case 2 ({emax_reach_case2_runs} runs, {emax_reach_case2}) but not in 40 "
        "runs for case 1 (+{emax_reach_case1_growth} per run)",
    ),
    Quote(
        C,
        "- Chatter: the sign law reverses the field {chatter_seed_sign_reversals} (seed offset) and "
        "{chatter_reach_sign_reversals} (offset 0.04 %) times per\n  second",
    ),
    Quote(
        C,
        "gives the smallest rms error on\n  the reachable reference ({chatter_reach_bl_rms} vs "
        "{chatter_reach_sign_rms}).",
    ),
    Quote(
        C,
        "L = 0.3 e_max/T reverses the field {chatter_seed_st03aw_reversals} times/s with "
        "{chatter_seed_st03aw_rms_ratio}x the sign law's rms error,\n  L = 0.1 e_max/T "
        "{chatter_seed_st01aw_reversals}/s with {chatter_seed_st01aw_rms_ratio}x; on the reachable "
        "reference {chatter_reach_st03aw_reversals}/s at {chatter_reach_st03aw_rms_ratio}x and "
        "{chatter_reach_st01aw_reversals}/s at {chatter_reach_st01aw_rms_ratio}x.",
    ),
    Quote(
        C,
        "with L = e_max/T (the bound-based gains) it chatters {chatter_seed_st1_reversals}–"
        "{chatter_reach_st1_reversals}/s",
    ),
    Quote(C, "(L = 0.01 e_max/T: rms {chatter_seed_st001_rms_ratio}x and {chatter_reach_st001_rms_ratio}x)."),
    Quote(C, "the loop applies 0–{fig42_field_max_mv} MV/m, and cycling the plant over that\n  range"),
    Quote(
        C,
        "loop by only {fig42_width_pct} % strain over a {fig42_span_pct} % span "
        "({fig42_width_of_span_pct} %)",
    ),
    Quote(C, "where the butterfly loop\n  is {fig42_bipolar_width_pct} % strain wide"),
    Quote(C, "inverse's strain by {probe_strain_change_fast} ({probe_strain_change} at\n  80 x 80)"),
    Quote(
        E,
        "ε_mat(E = 0) = s_Eσ0 + ε90_R + ε∆R = {eps_mat_poled_e0} when fully poled and relaxes to "
        "{reachable_min} over the 0.5 s run, while (4.15) needs ε_mat down to {required_min}.",
    ),
    Quote(
        E,
        "{saturated_updates_case1} of {updates} updates ({saturated_steps_case1} of {steps} steps, five "
        "windows, case 1)",
    ),
    Quote(
        A,
        "the weight error falls to 80% of its initial {ch5_initial_weight_error} in "
        "{ch5_t80_composite} s vs\n"
        "  {ch5_t80_noncomposite} s ({ch5_t80_ratio}x faster)",
    ),
    Quote(A, "(RMS of y1 − y_d {ch5_rms_first_composite} vs {ch5_rms_first_noncomposite} m)"),
    Quote(
        A,
        "last-period RMS {ch5_rms_last_composite} m vs {ch5_rms_last_noncomposite} m for the non-composite "
        "law ({ch5_rms_last_ratio}x), with a mean\n  offset of {ch5_bias_composite} m over the last period.",
    ),
    *[
        Quote(
            A,
            f"| {name} | {{v_{short}_rms}} | {{v_{short}_mean}} | {{v_{short}_t80}} | {{v_{short}_final}} |",
        )
        for name, (short, _, _) in CH5_VARIANTS.items()
    ],
    Quote(A, "Only {stall_excited} of the 9 eigenvalues of the regressor Gram matrix"),
    Quote(
        A,
        "falls from {stall_excited_from} to {stall_excited_to}; in the other 7 it goes from "
        "{stall_other_from} to {stall_other_to} ({stall_other_change_pct} %)",
    ),
    Quote(
        A,
        "a poled start gives final weight errors {start_nc_poled} (non-composite) and {start_co_poled}\n"
        "  (composite) instead of {start_nc_depoled} and {start_co_depoled}: {start_nc_change_pct} % and "
        "{start_co_change_pct} %",
    ),
]



def quote(file: str, template: str) -> Quote:
    """Declare a quote (for plug-ins; same as appending ``Quote(file, template)`` to QUOTES)."""
    q = Quote(file, template)
    QUOTES.append(q)
    return q


# ---------------------------------------------------------------------------- plug-ins
#: plug-in modules: every ``tools/numbers_*.py``, imported in name order. Each declares its own
#: groups, numbers and quotes with this module's ``group``/``number``/``quote`` (import them with
#: ``from docs_numbers import group, number, quote``) and may also list quotes in a module-level
#: ``QUOTES``. Its values are kept in its own data file, ``docs/_numbers_<name>.json`` for
#: ``tools/numbers_<name>.py`` (no merge conflicts between owners). Two plug-ins must not define
#: the same group or key.
PLUGINS: list[str] = []


def _load_plugins(folder: Path = ROOT / "tools") -> None:
    """Import every ``numbers_*.py`` in ``folder`` (a duplicate group or number raises)."""
    import importlib.util

    sys.modules.setdefault("docs_numbers", sys.modules[__name__])  # also when run as a script
    for path in sorted(folder.glob("numbers_*.py")):
        spec = importlib.util.spec_from_file_location(f"docs_numbers_{path.stem}", path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = mod
        _DATA_OF_NEW_GROUPS.append(folder.parent / "docs" / f"_{path.stem}.json")
        try:
            spec.loader.exec_module(mod)
        finally:
            _DATA_OF_NEW_GROUPS.pop()
        QUOTES.extend(q for q in getattr(mod, "QUOTES", []) if q not in QUOTES)
        keys = [n.key for g in GROUPS.values() for n in g.numbers]
        if len(set(keys)) != len(keys):
            dup = sorted({k for k in keys if keys.count(k) > 1})
            raise RuntimeError(f"{path.name} declares numbers that already exist: {dup}")
        PLUGINS.append(path.name)


_load_plugins()
NUMBERS = {n.key: n for g in GROUPS.values() for n in g.numbers}

# a group may compute more than the documents quote (e.g. every super-twisting ratio); only
# the quoted numbers are kept and checked
_QUOTED = {k for q in QUOTES for k in q.regex()[1]}
for _g in GROUPS.values():
    _g.numbers = [n for n in _g.numbers if n.key in _QUOTED]
NUMBERS = {k: n for k, n in NUMBERS.items() if k in _QUOTED}


# ---------------------------------------------------------------------------- checking
def parse(text: str) -> tuple[float, float]:
    """A printed number and half a unit in its last printed digit."""
    s = text.replace(",", "").replace("\u2212", "-")
    mant, _, exp = s.partition("e")
    decimals = len(mant.partition(".")[2])
    scale = 10.0 ** (int(exp) if exp else 0)
    return float(s), 0.5 * 10.0**-decimals * scale


def check_quote(q: Quote, values: dict[str, float], root: Path = ROOT) -> list[str]:
    """Problems with one quote (empty when its printed numbers match ``values``)."""
    text = (root / q.file).read_text(encoding="utf-8")
    rx, keys = q.regex()
    hits = list(rx.finditer(text))
    if len(hits) != 1:
        return [f"{q.file}: template found {len(hits)} times (expected once): {q.template[:70]!r}..."]
    problems = []
    for key, printed in zip(keys, hits[0].groups(), strict=True):
        if key not in values:
            problems.append(f"{q.file}: {key} is not in the data file")
            continue
        v = values[key]
        got, half = parse(printed)
        tol = half * (1 + 1e-9) + NUMBERS[key].rtol * abs(v)
        if not (math.isfinite(v) and abs(got - v) <= tol):
            problems.append(f"{q.file}: {key} printed {printed}, computed {v:.6g} (tolerance {tol:.2g})")
    return problems


def data_files() -> list[Path]:
    """The data files: ``docs/_numbers.json`` and one per plug-in with groups."""
    return sorted({DATA} | {g.data for g in GROUPS.values()})


def load_data(paths=None) -> dict:
    """The data files (default: all of them) merged into one dict."""
    numbers = {}
    for path in [paths] if isinstance(paths, Path) else (paths or data_files()):
        if path.exists():
            numbers.update(json.loads(path.read_text(encoding="utf-8"))["numbers"])
    return {"numbers": numbers}


def values_of(data: dict) -> dict[str, float]:
    """Key -> value of the data file."""
    return {k: v["value"] for k, v in data["numbers"].items()}


def compute(names) -> dict[str, float]:
    """Run the groups ``names``; their values by key."""
    out = {}
    for name in names:
        got = GROUPS[name].func()
        expected = {n.key for n in GROUPS[name].numbers}
        if not expected <= set(got):
            raise RuntimeError(f"group {name} did not return {sorted(expected - set(got))}")
        out.update({k: got[k] for k in expected})
    return out


def write_data(values: dict[str, float]) -> None:
    """Write ``values`` (and the old values of groups not rerun) to the data files."""
    for path in data_files():
        old = load_data(path)["numbers"]
        numbers = {}
        for key, n in NUMBERS.items():
            g = GROUPS[n.group]
            if g.data != path:
                continue
            if key in values:
                v = values[key]
            elif key in old:
                v = old[key]["value"]
            else:
                continue
            numbers[key] = {
                "value": v,
                "what": n.how,
                "group": n.group,
                "computed_by": g.how,
                "cost": "slow" if g.slow else "cheap",
                "rtol": n.rtol,
                "quoted_in": sorted({q.file for q in QUOTES if "{" + key + "}" in q.template}),
            }
        data = {
            "generated_by": "python tools/docs_numbers.py (PYTHONPATH=src)",
            "check": "tests/test_docs_numbers.py: printed == value to the printed precision (+ rtol)",
            "numbers": numbers,
        }
        if numbers or path.exists():
            path.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")


def main(argv=None) -> int:
    """The command line (see the module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--groups", help="comma-separated groups to recompute (default: all)")
    ap.add_argument("--check", action="store_true", help="only compare the documents with the data file")
    ap.add_argument("--list", action="store_true", help="list the numbers and where they are quoted")
    args = ap.parse_args(argv)
    if args.list:
        for g in GROUPS.values():
            print(f"{g.name} ({'slow' if g.slow else 'cheap'}): {g.how}")
            for n in g.numbers:
                print(f"  {n.key}: {n.how}")
        return 0
    if not args.check:
        names = args.groups.split(",") if args.groups else list(GROUPS)
        unknown = [n for n in names if n not in GROUPS]
        if unknown:
            ap.error(f"unknown group(s) {', '.join(unknown)}; valid: {', '.join(GROUPS)}")
        write_data(compute(names))
    values = values_of(load_data())
    problems = [p for q in QUOTES for p in check_quote(q, values)]
    print("\n".join(problems) if problems else f"{len(QUOTES)} quotes match {len(values)} numbers")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
