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

Quote templates: ``{key}`` stands for the value as computed, ``{key*scale}`` for the value
times ``scale`` (units: ``{p_pzt_90deg_smith2005_prestress*1e-6} MPa`` quotes "-10.6 MPa").
Preset parameters (inputs) are quoted from ``tools/numbers_params.py`` (keys
``p_<preset>_<field>``; ``python tools/numbers_params.py [word]`` lists them).

Coverage: ``--uncovered`` finds every number printed in README.md and docs/*.md outside code
and math (fenced and indented code blocks, code spans, ``$...$`` and ``$$...$$`` as myst's
dollarmath parses them, link targets, HTML comments; :func:`mask_markup`) and sorts it:
*quoted* (a template above covers it), *reference* (equation, figure, section,
chapter, issue numbers, versions, the 180°/90° model names, citations "Brinson 1993" and their
volume:page), *input* (grid sizes such as ``80 x 80``, a run's discretisation counts stated as
its set-up, "(16 elements, 4 modes)", dates, clock times), *seed* (a value the dissertation
prints, cited right after "seed"), *literature* (a value another source prints, cited right
after "Author YEAR:", "handbook", "data sheet", "measured for X:", "the issue measured", or in a
column headed "(issue)"), *heading*, *list* (item numbers) and *timing* (below, including
same-run time ratios "0.59× the dense step" in a sentence about time or to a named
implementation, rates in kHz, clock cycles, the measurement protocol "best of 30 runs", the
run-to-run spread and the machine's hardware; the leading symbol columns of a timing table,
``M``, ``N_I``, are the timed rows' inputs); the
rest are results that no group computes. There are none since issue 24: every number printed
in README.md and docs/*.md is quoted, generated or of a non-result kind, and
``docs/_numbers_pending.json`` (per document and number, how often a document may print an
unquoted result) is empty. The test fails when a document prints a number more often than
listed there, so a new result needs a quote (a group here or in a plug-in) and a new
non-result needs markup (math, code) or a rule of this module with a counter-example test. The
list stays as the one reviewed place for an exception: a result that cannot be computed, added
with ``--uncovered --update`` and its reason in that commit (the file's diff is the review).

Timings (benchmarks) are machine-dependent, so they are not recomputed here. The policy: a
timing (a number with a time unit -- ns, µs, ms, min, GB/s, per step -- or in a table column
headed by one) may be printed only in a section (or a document preamble) that names the
machine (the CPU or "Machine:") and the ``benchmarks/`` script that measured it (for the test
suite's own run time: ``pytest ... --durations``, ``/usr/bin/time`` or ``tools/mutate.py``); it
is then of kind *timing*. Anywhere else it is an unquoted result, which the check refuses. The
values themselves are regenerated by rerunning the named script on the named machine, and
their tolerance is the run-to-run spread the document states (e.g. ranges "0.06–0.21 s").
"""

from __future__ import annotations

import argparse
import bisect
import functools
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


#: a placeholder of a quote template: ``{key}``, or ``{key*scale}`` for a value printed in
#: other units than computed (``{p_pzt_90deg_smith2005_prestress*1e-6} MPa`` prints -10.6)
PLACEHOLDER_RE = re.compile(r"\{([A-Za-z0-9_]+)(?:\*([-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?))?\}")


@dataclass(frozen=True)
class Quote:
    """Where a document prints numbers: ``template`` is its text with ``{key}`` placeholders.

    A placeholder ``{key*scale}`` prints the value times ``scale`` (units: ``*1e-6`` for Pa
    printed in MPa, ``*100`` for a fraction printed in %, ``*-1e-6`` for a signed value printed
    as a magnitude).
    """

    file: str
    template: str

    def placeholders(self) -> list[tuple[str, float]]:
        """``(key, scale)`` of each placeholder, in order."""
        return [(m.group(1), float(m.group(2) or 1.0)) for m in PLACEHOLDER_RE.finditer(self.template)]

    @functools.cache  # noqa: B019 (a few hundred frozen quotes; re's own cache holds only 512)
    def regex(self) -> tuple[re.Pattern, list[str]]:
        """The template as a regex (one group per placeholder) and its keys."""
        pieces, pos = [], 0
        for m in PLACEHOLDER_RE.finditer(self.template):
            pieces += [re.escape(self.template[pos : m.start()]), NUMBER_RE]
            pos = m.end()
        pieces.append(re.escape(self.template[pos:]))
        return re.compile("".join(pieces)), [k for k, _ in self.placeholders()]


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
    keep_all: bool = False  # keep (and write) its numbers that no document quotes yet


GROUPS: dict[str, Group] = {}
_DATA_OF_NEW_GROUPS = [DATA]  # a plug-in's groups go to its own data file


def item_csv(run: Callable[[Path], object], csv_name: str, *, as_dicts: bool = True) -> list:
    """Run a reproduction item ``run(folder)`` quietly in a temporary folder and read ``csv_name`` back.

    The item's warnings are its report's business, not the number's, so they are silenced; the
    folder is removed afterwards. Returns the CSV's rows as dicts (``as_dicts``) or as lists
    without the header row.
    """
    import csv

    with tempfile.TemporaryDirectory(prefix="docs_numbers_") as tmp:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            run(Path(tmp))
        with (Path(tmp) / csv_name).open(encoding="utf-8") as fh:
            return list(csv.DictReader(fh)) if as_dicts else list(csv.reader(fh))[1:]


def group(name: str, *, slow: bool, how: str, keep_all: bool = False):
    """Register a group function under ``name``.

    ``keep_all``: the data file keeps all its numbers, quoted or not (a catalogue such as
    every preset parameter, tools/numbers_params.py), so that quoting one needs no rerun.
    """

    def deco(func):
        """Register ``func``."""
        if name in GROUPS:
            raise RuntimeError(f"group {name!r} is declared twice")
        GROUPS[name] = Group(name, func, slow, how, data=_DATA_OF_NEW_GROUPS[-1], keep_all=keep_all)
        return func

    return deco


def number(key: str, grp: str, how: str, rtol: float = 0.0) -> None:
    """Declare a number of group ``grp``."""
    GROUPS[grp].numbers.append(Number(key, grp, how, rtol))


# ---------------------------------------------------------------------------- the groups
@group("readme_calibration", slow=True, how="README's calibration example, run as printed")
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
    r2_log = ch4._run(False, ch4._inverse_log_mean(False), c[1])  # E-smc-9: 5 % on ln F_c_bar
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
        "max_e_case2_log": r2_log.max_abs_inversion_error,
        "rms_rel_case2_log_pct": 100 * r2_log.chatter()["rms_relative_error"],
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
    ("max_e_case2_log", "max |e|, case 2 with the 5 % on ln F_c_bar (E-smc-9) [-]"),
    ("rms_rel_case2_log_pct", "its rms relative tracking error [%]"),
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

@group("errata_closed_form", slow=False, how="closed forms and hemkit functions the errata entries cite")
def errata_closed_form() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.controllers import sinusoid_feasibility
    from hemkit.loops.sliding_mode import build_sliding_mode_models
    from hemkit.params import GridParams, load_preset
    from hemkit.reproduce import ch4, ch5
    from hemkit.tables import seed_table_bytes
    from hemkit.uq import gauss_hermite

    out = {}
    # E4 and Table 2.2: the seed's formula at N_I = N_c = 40 (the built tables match it, ch2)
    for layout, k, lmul in (("naive", 100, 1), ("shifted", 100, 1), ("interleaved", 400, 4)):
        for deg, coef in (("180", 2), ("90", 6)):
            out[f"t22_{layout}_{deg}"] = float(seed_table_bytes(layout, 40, 40, k, lmul, coef))
    out["t22_interleaved_90_mib"] = out["t22_interleaved_90"] / 2**20
    for key in [k for k in out if not k.endswith("_mib")]:
        out[key + "_ki_or_mib"] = out[key] / (2**20 if out[key] >= 2**20 else 2**10)
    # E-smc-7: the bounds (4.17), (4.23) for the described A = 1e-4 and the slipped A = 2e-4
    plant, _, rod = build_sliding_mode_models(grid=GridParams(8, 8), dt=ch4.DT, control_every=ch4.N_EVERY)
    w = 2 * np.pi * ch4.FREQ
    res = {
        a: sinusoid_feasibility(plant.material, rod, amplitude=a, frequency=w, offset=ch4.OFFSET,
                                field_max=2e6, field_rate_max=2e6 / (ch4.N_EVERY * ch4.DT))
        for a in (ch4.AMPLITUDE, 2 * ch4.AMPLITUDE)
    }  # fmt: skip
    r1, r2 = res[ch4.AMPLITUDE], res[2 * ch4.AMPLITUDE]
    out["smc7_r"] = r1.r
    out["smc7_minus_ak_b"] = -rod.a * ch4.OFFSET / rod.b
    out["smc7_lhs_max"] = r1["max_strain (4.17)"].lhs
    out["smc7_lhs_rate"] = r1["rate (4.23, seed)"].lhs
    out["smc7_r_2a"] = r2.r
    out["smc7_slipped"] = r2.r + rod.a * ch4.OFFSET / rod.b
    out["smc7_lhs_rate_2a"] = r2["rate (4.23, seed)"].lhs
    out["smc7_eps_max"] = r1["max_strain (4.17)"].rhs
    out["smc7_rate_rhs"] = r1["rate (4.23, seed)"].rhs
    out["smc7_de_max"] = 2e6 / (ch4.N_EVERY * ch4.DT)
    # E-smc-9: 5 % of ln F_c_bar as a factor on F_c_bar
    fc = load_preset("pzt_90deg_smith2005").densities.coercive_mean
    out["smc9_ln_fc"] = float(np.log(fc))
    out["smc9_factor"] = float(np.exp(0.05 * np.log(fc)))
    # E-optimal-6: the probabilists' 4-point Gauss-Hermite nodes
    nodes = np.sort(np.abs(gauss_hermite(4).nodes.ravel()))
    out["gh4_inner"], out["gh4_outer"] = float(nodes[0]), float(nodes[-1])
    # E-fidelity-4: an order-preserving search over M levels needs ceil(log2(M + 1)) evaluations
    out["search_200_levels"] = float(np.ceil(np.log2(201)))
    # E-adaptive-8 and -3: the Ch. 5 stage and the true weights
    setup = ch5.seed_ch5_setup(GridParams(8, 8), n_points=2)
    out["ch5_a1"], out["ch5_a2"] = setup["stage"].a1, setup["stage"].a2
    out["ch5_true_weight_sum"] = float(np.sum(setup["true_weights"]))
    return {k: float(v) for k, v in out.items()}


for _k, _h in [
    ("t22_interleaved_90", "Table 2.2 interleaved 90-degree table (N_I = N_c = 40, J = 100, L = 4) [B]"),
    ("t22_interleaved_90_mib", "the same [MiB]"),
    ("t22_naive_180_ki_or_mib", "Table 2.2 naive 180-degree [MiB]"),
    ("t22_naive_90_ki_or_mib", "Table 2.2 naive 90-degree [MiB]"),
    ("t22_shifted_180_ki_or_mib", "Table 2.2 shifted 180-degree [KiB]"),
    ("t22_shifted_90_ki_or_mib", "Table 2.2 shifted 90-degree [KiB]"),
    ("t22_interleaved_180_ki_or_mib", "Table 2.2 interleaved 180-degree [KiB]"),
    ("smc7_r", "r = A sqrt(w^2 + a^2)/b for A = 1e-4 [-]"),
    ("smc7_minus_ak_b", "-aK/b [-]"),
    ("smc7_lhs_max", "left side of (4.17), A = 1e-4 [-]"),
    ("smc7_lhs_rate", "left side of (4.23), r w, A = 1e-4 [1/s]"),
    ("smc7_r_2a", "r for A = 2e-4 [-]"),
    ("smc7_slipped", "r - (-aK/b) for A = 2e-4 (the seed's sign slip) [-]"),
    ("smc7_lhs_rate_2a", "r w for A = 2e-4 [1/s]"),
    ("smc7_eps_max", "eps_max (4.16) [-]"),
    ("smc7_rate_rhs", "right side of the seed's (4.23) [1/s]"),
    ("smc7_de_max", "dE_max = E_max / (10 h) [V/(m s)]"),
    ("smc9_ln_fc", "ln F_c_bar of the 90-degree preset (F_c_bar in V/m)"),
    ("smc9_factor", "exp(0.05 ln F_c_bar): 5 % on ln F_c_bar as a factor on F_c_bar"),
    ("gh4_inner", "inner 4-point Gauss-Hermite node (standard normal)"),
    ("gh4_outer", "outer 4-point Gauss-Hermite node"),
    ("search_200_levels", "ceil(log2(201)): worst-case evaluations over 200 levels"),
    ("ch5_a1", "Ch. 5 stage a1"),
    ("ch5_a2", "Ch. 5 stage a2"),
    ("ch5_true_weight_sum", "sum of the Ch. 5 true weights xi"),
]:
    number(_k, "errata_closed_form", _h)

_BENCH_METHODS = ("implicit_euler", "bdf2", "bdf2_restart")


def _mean_rel_error(t, method) -> float:
    """Mean relative error of the Fig. 2.3 benchmark (seed settings, 10 Hz) on the times ``t``."""
    import numpy as np

    from hemkit import exact as ex
    from hemkit.models import Ferroelectric180
    from hemkit.params import Ferro180Material

    grid = ex.benchmark_grid(201, 5.0)
    xe = ex.exact_periodic_fraction(t, grid.interaction_nodes, 5.0, 10.0, 0.1, 0.05)
    exact = grid.interaction_weights @ xe
    m = Ferroelectric180(Ferro180Material(1.0, 1.0, 0.05), None, grid, rates="athermal", method=method)
    num = m.simulate(t, ex.triangle_wave(t, 10.0, 0.1), initial_state=xe[:, 0][:, None]).integrals[0]
    return float((np.abs(num - exact) / np.abs(exact))[1:].mean())


@group("benchmark_study", slow=True, how="hemkit.exact.run_benchmark_study (Fig. 2.3, the seed's settings)")
def benchmark_study() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.exact import run_benchmark_study

    st = run_benchmark_study(methods=_BENCH_METHODS)
    out = {}
    short = {"implicit_euler": "ie", "bdf2": "bdf2", "bdf2_restart": "rs"}
    order = {m: st.observed_order(m, "mean") for m in _BENCH_METHODS}
    for m in ("implicit_euler", "bdf2"):
        for i in range(3):
            for j in range(3):
                out[f"bs_{short[m]}_{i}_{j}"] = st.mean_error[m][i, j]
            out[f"bs_{short[m]}_order2_{i}"] = order[m][i, 1]
    ie = order["implicit_euler"]
    out["bs_ie_order_min"], out["bs_ie_order_max"] = ie.min(), ie.max()
    for j in (0, 1):
        col = order["bdf2"][:, j]
        out[f"bs_bdf2_order{j + 1}_min"], out[f"bs_bdf2_order{j + 1}_max"] = col.min(), col.max()
    ratio = st.mean_error["implicit_euler"] / st.mean_error["bdf2"]
    for i in range(3):
        out[f"bs_ie_over_bdf2_min_{i}"], out[f"bs_ie_over_bdf2_max_{i}"] = ratio[i].min(), ratio[i].max()
    rs = order["bdf2_restart"]
    out["bs_rs_order_min"], out["bs_rs_order_max"] = rs.min(), rs.max()
    gain = st.mean_error["bdf2"][:, -1] / st.mean_error["bdf2_restart"][:, -1]
    out["bs_rs_gain_min"], out["bs_rs_gain_max"] = gain.min(), gain.max()
    # E-fidelity-7: one ulp in the end time (0.3 vs 3 x 0.1) at 10 Hz, h = 2T/1000
    for m in _BENCH_METHODS:
        a = _mean_rel_error(np.linspace(0.0, 0.3, 3001), m)
        b = _mean_rel_error(np.linspace(0.0, 3 * 0.1, 3001), m)
        out[f"ulp_{short[m]}_03"], out[f"ulp_{short[m]}_3x01"] = a, b
        out[f"ulp_{short[m]}_change_pct"] = 100 * abs(b - a) / a  # relative to t_end = 0.3
    return {k: float(v) for k, v in out.items()}


_PERIODS = ("1 s", "0.1 s", "0.01 s")
for _k in ("ie", "bdf2"):
    for _i, _p in enumerate(_PERIODS):
        for _j, _h in enumerate(("2T/10", "2T/100", "2T/1000")):
            number(f"bs_{_k}_{_i}_{_j}", "benchmark_study", f"{_k}: mean relative error, 2T = {_p}, h = {_h}")
        number(f"bs_{_k}_order2_{_i}", "benchmark_study", f"{_k}: observed order, 2T = {_p}, 2nd refinement")
for _k, _h in [
    ("bs_ie_order_min", "implicit Euler: smallest observed mean-error order"),
    ("bs_ie_order_max", "its largest"),
    ("bs_bdf2_order1_min", "BDF2: smallest order on the first tenfold refinement"),
    ("bs_bdf2_order1_max", "its largest"),
    ("bs_bdf2_order2_min", "BDF2: smallest order on the second refinement"),
    ("bs_bdf2_order2_max", "its largest"),
    *[
        (f"bs_ie_over_bdf2_{b}_{i}", f"{b} over the steps of IE / BDF2 mean error, 2T = {p}")
        for i, p in enumerate(_PERIODS)
        for b in ("min", "max")
    ],
    ("bs_rs_order_min", "switching-aware BDF2: smallest observed order"),
    ("bs_rs_order_max", "its largest"),
    ("bs_rs_gain_min", "BDF2 / switching-aware BDF2 mean error at h = 2T/1000: smallest"),
    ("bs_rs_gain_max", "largest"),
    *[
        (f"ulp_{k}_{e}", f"{k}: mean relative error at 10 Hz, h = 2T/1000, t_end = {e}")
        for k in ("ie", "bdf2", "rs")
        for e in ("03", "3x01")
    ],
    *[
        (f"ulp_{k}_change_pct", f"{k}: its change from t_end = 0.3 to 3 x 0.1, relative to the first [%]")
        for k in ("ie", "bdf2", "rs")
    ],
]:
    number(_k, "benchmark_study", _h)

_OPT_ROWS = {
    ("lumped", "deterministic"): "lumped_det",
    ("lumped", "d random, J_avg"): "lumped_rand",
    ("distributed", "deterministic"): "dist_det",
    ("distributed", "d random, J_avg"): "dist_rand",
    ("distributed, non-collocated", "deterministic"): "noncol_det",
}


@group("ch7_optimal", slow=True, how="hemkit.reproduce.ch7_control.optimal_compare (full), its CSV")
def ch7_optimal() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.reproduce import ch7_control

    out = {}
    for row in item_csv(lambda tmp: ch7_control.optimal_compare(tmp, False), "ch7_optimal_compare.csv"):
        key = _OPT_ROWS[row["plant"], row["problem"]]
        out[f"opt_{key}_j"] = float(row["J"])
        out[f"opt_{key}_j_pct"] = float(row["J_over_ref_norm_percent"])
        out[f"opt_{key}_diff"] = float(row["max_field_diff_vs_lumped_MV_m"])
        out[f"opt_{key}_iter"] = float(row["iterations"])
    return out


for _key in _OPT_ROWS.values():
    for _q, _h in (
        ("j", "J at the optimum"),
        ("j_pct", "J / ||y_D|| [%] (CSV, 3 decimals)"),
        ("diff", "max |E - E_lumped| [MV/m] (CSV, 3 digits)"),
        ("iter", "iterations"),
    ):
        number(f"opt_{_key}_{_q}", "ch7_optimal", f"{_key}: {_h}")


@group("optimal_setup", slow=False, how="the Ch. 6 rod (preset [actuator]), the 4-point Gauss-Hermite rule")
def optimal_setup() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.params import load_preset
    from hemkit.plants import rod_actuator_coefficients
    from hemkit.uq import gauss_hermite

    p = load_preset("pzt_90deg_smith2005")
    a, b = rod_actuator_coefficients(p.actuator, p.material)
    z = float(np.abs(gauss_hermite(4).nodes).max())
    return {
        "opt_rod_a": a,
        "opt_rod_b": b,
        "opt_rod_tau_us": 1e6 / abs(a),
        "opt_tau_node_005": 0.07 - z * 0.05,
        "opt_tau_node_z": -z,
        "opt_tau_node_007": 0.07 - z * 0.07,
        "rod_gain": -b / a,
        # the implicit coupling's map y <- g(y) at h = 1e-4 s, lambda = 10: its contraction factor
        "rod_contraction": 1e-4 * (-a - 10.0) / (1 - 1e-4 * a),
    }


for _k, _h in [
    ("opt_rod_a", "rod a [1/s]"),
    ("opt_rod_b", "rod b [1/s]"),
    ("opt_rod_tau_us", "rod time constant 1/|a| [us]"),
    ("opt_tau_node_005", "lowest 4-point node of Normal(0.07, 0.05) [s]"),
    ("opt_tau_node_z", "its z"),
    ("opt_tau_node_007", "lowest 4-point node of Normal(0.07, 0.07) [s]"),
    ("rod_gain", "the rod's static gain -b/a"),
    ("rod_contraction", "contraction factor h(-a - lambda)/(1 - h a) of the fixed point, h = 0.1 ms"),
]:
    number(_k, "optimal_setup", _h)

@group("realtime_tables", slow=False, how="hemkit.tables.seed_table_bytes: shifted tables, K = 257")
def realtime_tables() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.tables import seed_table_bytes

    return {
        f"rt_table_{deg}_{n}": float(seed_table_bytes("shifted", n, n, 257, 1, coef))
        for deg, coef in (("180", 2), ("90", 6))
        for n in (16, 40, 80)
    }


for _d in ("180", "90"):
    for _n in (16, 40, 80):
        number(f"rt_table_{_d}_{_n}", "realtime_tables", f"{_d}-degree shifted table, {_n}x{_n}, K = 257 [B]")

@group("baseline_sizes", slow=False, how="n_parameters of hemkit.classical models on the default grids")
def baseline_sizes() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.classical import PrandtlIshlinskii, PreisachModel, default_pi_thresholds

    span = np.array([-2e6, 2e6])
    out = {}
    for n in (12, 50):
        pi = PrandtlIshlinskii(default_pi_thresholds(span, n), np.ones(n))
        out[f"bl_pi_{n}_params"] = float(pi.n_parameters)
    for n in (16, 64):
        pm = PreisachModel(np.ones(n * (n + 1) // 2), tuple(span))
        out[f"bl_preisach_{n}_params"] = float(pm.n_parameters)
        out[f"bl_preisach_{n}_relays"] = float(pm.n_parameters - 2)
    return out


for _k, _h in [
    ("bl_pi_12_params", "PI, 12 plays: fitted numbers"),
    ("bl_pi_50_params", "PI, 50 plays: fitted numbers"),
    ("bl_preisach_16_params", "Preisach, 16 cells: fitted numbers"),
    ("bl_preisach_16_relays", "Preisach, 16 cells: relays"),
    ("bl_preisach_64_params", "Preisach, 64 cells: fitted numbers"),
    ("bl_preisach_64_relays", "Preisach, 64 cells: relays"),
]:
    number(_k, "baseline_sizes", _h)

@group("ch3_creep", slow=True, how="hemkit.reproduce.ch3 fig_3_8_9's creep set-up, full grid")
def ch3_creep() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.models import Ferroelectric180
    from hemkit.reproduce import ch3

    mc = ch3._ferro(Ferroelectric180, False, 5e-3, rates="athermal")
    ec, tau = mc.densities.coercive_mean, mc.material.relaxation_time
    tc, ecr = ch3.creep_field(ec, tau, 5e-3)
    ref = mc.simulate(tc, ecr, "poled").polarization
    th = ch3._ferro(Ferroelectric180, False, 5e-3).simulate(tc, ecr, "poled").polarization
    creep, span = ch3._hold_creep(tc, ecr, ref), float(np.ptp(ref))
    skip = 1e-3 * ch3_setups()["creep_skip_ms"]  # the reproduction's own skip
    total, late, span_th = ch3._hold_creep(tc, ecr, th), ch3._hold_creep(tc, ecr, th, skip), float(np.ptp(th))
    return {
        "creep_thermal_total": total,
        "creep_thermal_total_pct": 100 * total / span_th,
        "creep_thermal_late": late,
        "creep_thermal_late_pct": 100 * late / span_th,
        "creep_median_fc_mv": ec / 1e6,
        "creep_athermal": creep,
        "creep_athermal_pct": 100 * creep / span,
    }


for _k, _h in [
    ("creep_thermal_total", "thermal Smith fit: largest P change during a 10-tau hold [C/m^2]"),
    ("creep_thermal_total_pct", "the same, % of the thermal run's P range"),
    ("creep_thermal_late", "the part after the first 50 ms [C/m^2]"),
    ("creep_thermal_late_pct", "the same, % of the range"),
    ("creep_median_fc_mv", "median coercive field of the 180-degree preset [MV/m]"),
    ("creep_athermal", "athermal (rate-limited) law: largest P change during a hold [C/m^2]"),
    ("creep_athermal_pct", "the same, % of that run's P range"),
]:
    number(_k, "ch3_creep", _h)


@group("ch3_seed_search", slow=True, how="hemkit.reproduce.ch3 fig_3_12_13's seed set-up, full grid")
def ch3_seed_search() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import dataclasses

    from hemkit.inverse import invert
    from hemkit.models import Ferroelectric90
    from hemkit.params import load_preset
    from hemkit.reproduce import ch3
    from hemkit.tables import QuantizedInputs

    p = load_preset("pzt_90deg_smith2005")
    mat = dataclasses.replace(p.material, prestress=ch3.PRESTRESS_MINOR_LOOPS)
    pre = dataclasses.replace(p, material=mat)
    t, minor, tc, creep = ch3._ninety_signals(1e-3, 4000, p.material.relaxation_time)
    su = ch3_setups()  # the reproduction's own input set
    seed_q = QuantizedInputs(1e6 * su["seed_search_lo_mv"], 1e6 * su["seed_search_hi_mv"],
                             int(su["seed_search_levels"]))
    means, peaks = [], []
    for preset, init, tt, ee in ((pre, "poled", t, minor), (p, "ninety", tc, creep)):
        m = ch3._ferro(Ferroelectric90, False, 1e-3, preset, input_set=seed_q)
        inv = invert(m, tt, m.simulate(tt, ee, init).strain, initial_state=init, exact=False, ytol=0.0)
        means.append(float(inv.mean_forward_calls))
        peaks.append(float(inv.forward_calls.max()))
    return {
        "seed_search_mean_lo": min(means),
        "seed_search_mean_hi": max(means),
        "seed_search_max": max(peaks),
    }


number("seed_search_mean_lo", "ch3_seed_search", "mean evaluations per step, seed set-up (the lower case)")
number("seed_search_mean_hi", "ch3_seed_search", "the higher of the two")
number("seed_search_max", "ch3_seed_search", "largest evaluations in a step, both cases")

_CH3 = ROOT / "src" / "hemkit" / "reproduce" / "ch3.py"


@group("ch3_setups", slow=False, keep_all=True, how="hemkit/reproduce/ch3.py's set-up literals")
def ch3_setups() -> dict[str, float]:
    """The creep hold's skipped start and the seed search's input set, as the reproduction passes them.

    fig_3_8_9's late-creep sentence and fig_3_12_13's QuantizedInputs; ch3_creep and
    ch3_seed_search run with these values.
    """
    src = _CH3.read_text(encoding="utf-8")
    (skip,) = re.findall(r"_hold_creep\(tc, ecr, thermal, ([\d.]+)\)", src)
    ((lo, hi, n),) = re.findall(r"seed_q = QuantizedInputs\(([\d.e+-]+), ([\d.e+-]+), (\d+)\)", src)
    return {"creep_skip_ms": 1e3 * float(skip), "seed_search_lo_mv": float(lo) / 1e6,
            "seed_search_hi_mv": float(hi) / 1e6, "seed_search_levels": float(n)}  # fmt: skip


number("creep_skip_ms", "ch3_setups", "start of a hold that fig_3_8_9's late creep skips [ms]")
number("seed_search_lo_mv", "ch3_setups", "lowest level of fig_3_12_13's seed input set [MV/m]")
number("seed_search_hi_mv", "ch3_setups", "its highest level [MV/m]")
number("seed_search_levels", "ch3_setups", "its number of levels")


@group("guide_grids", slow=False, how="the presets' grids: 90-degree shifted-table grid, 180-degree raw mass")
def guide_grids() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import hemkit as hk

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        g90 = hk.Ferroelectric90.from_preset(table="shifted", dt=1e-4).grid
        m180 = hk.Ferroelectric180.from_preset(renormalize=False)
    mass = m180.grid.density_integral
    return {
        "g90_shifted_span_kv": float(g90.interaction_nodes[-1]) / 1e3,
        "g90_shifted_mass": float(g90.density_integral),
        "p180_depoled_raw": -m180.material.remanence_polarization * (1 - mass),
    }


number("g90_shifted_span_kv", "guide_grids", "E_I half-span, 90-degree preset's shifted-table grid [kV/m]")
number("g90_shifted_mass", "guide_grids", "its density mass")
number("p180_depoled_raw", "guide_grids", "depoled P of the 180-degree preset without renormalizing [C/m^2]")

_RED_PLANTS = {"preset rod, M_L = 0": "red_rod", "tip mass 200 kg": "red_tip"}
_RED_COLS = ("hinf_3f1", "hinf_3f1_nostatic", "hinf_5k", "hinf_5k_nostatic", "chirp")


@group("ch7_reduction", slow=True, how="hemkit.reproduce.ch7.reduction (full, 32 elements), its CSV")
def ch7_reduction() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.reproduce import ch7

    out = {}
    for row in item_csv(lambda tmp: ch7.reduction(tmp, False), "ch7_reduction.csv", as_dicts=False):
        if row[0] not in _RED_PLANTS:
            continue
        key = f"{_RED_PLANTS[row[0]]}_{row[2]}"
        out[f"{_RED_PLANTS[row[0]]}_f1"] = float(row[1])
        for col, text in zip(_RED_COLS, row[3:8], strict=True):
            out[f"{key}_{col}"] = float(text)
    out["red_rod_f1_khz"] = out["red_rod_f1"] / 1e3
    out["red_rod_f1_over_ref"] = out["red_rod_f1"] / 10.0  # the seed's 10 Hz reference
    out["red_rod_f1_over_rate"] = out["red_rod_f1"] / 1e3  # the 1 kHz control rate
    return out


number("red_rod_f1_khz", "ch7_reduction", "preset rod's first resonance [kHz]")
number("red_rod_f1_over_ref", "ch7_reduction", "its ratio to the seed's 10 Hz reference")
number("red_rod_f1_over_rate", "ch7_reduction", "its ratio to the 1 kHz control rate")
for _p in _RED_PLANTS.values():
    number(f"{_p}_f1", "ch7_reduction", f"{_p}: first resonance [Hz] (CSV, 4 digits)")
    for _m in (1, 2, 4, 8):
        for _c in _RED_COLS:
            number(f"{_p}_{_m}_{_c}", "ch7_reduction", f"{_p}, {_m} modes: {_c} (relative to the DC gain)")

@group("control_tables", slow=False, how="the Ch. 4 models' input set; seed_table_bytes at 80 x 80")
def control_tables() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.loops.sliding_mode import build_sliding_mode_models
    from hemkit.params import GridParams
    from hemkit.tables import seed_table_bytes

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plant, _, _ = build_sliding_mode_models(grid=GridParams(8, 8), dt=1e-4, control_every=10)
    q = plant.table.inputs
    return {
        "ctl_naive_mb": seed_table_bytes("naive", 80, 80, q.n_levels, 1, 6) / 1e6,
        "ctl_shifted_mb": seed_table_bytes("shifted", 80, 80, q.n_levels, 1, 6) / 1e6,
        "ctl_field_level": plant.material.piezoelectric_constant * q.step,
    }


number("ctl_naive_mb", "control_tables", "naive 90-degree table at 80 x 80 over the Ch. 4 input set [MB]")
number("ctl_shifted_mb", "control_tables", "the shifted one [MB]")
number("ctl_field_level", "control_tables", "one field level's strain d dE [-]")

#: ch7_adaptive_tracking.csv's plants -> (short key, docs/adaptive-control.md's row name)
_ADAPT_PLANTS = {
    "lumped": ("lumped", "lumped stage"),
    "collocated": ("col", "distributed, collocated"),
    "non-collocated, first-mode measurement": ("firstmode", "non-collocated, first-mode measurement"),
}
_ADAPT_LAWS = {"noncomposite": "non-composite", "composite": "composite"}
_ADAPT_FREQS = ("0.1", "0.5", "1.0", "2.0")


@group("ch7_adaptive", slow=True, how="hemkit.reproduce.ch7_control.adaptive_tracking (full), its CSV")
def ch7_adaptive() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit.reproduce import ch7_control

    out = {}
    for row in item_csv(lambda tmp: ch7_control.adaptive_tracking(tmp, False), "ch7_adaptive_tracking.csv"):
        if row["plant"] in _ADAPT_PLANTS and row["diverged"] == "False":
            freq = row["reference_rad_s"].replace(".", "")
            key = f"ad7_{_ADAPT_PLANTS[row['plant']][0]}_{row['law']}_{freq}"
            out[key] = float(row["rms_last_period_m"])
    return out


for _p, (_k, _name) in _ADAPT_PLANTS.items():
    for _law in _ADAPT_LAWS:
        for _f in _ADAPT_FREQS:
            number(f"ad7_{_k}_{_law}_{_f.replace('.', '')}", "ch7_adaptive", f"{_name}, {_law}, {_f} rad/s: "
                   "RMS tip error over the last reference period [m]")  # fmt: skip


@group("ch5_stage", slow=False, how="hemkit.reproduce.ch5.seed_ch5_setup's stage (5.2)")
def ch5_stage() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import numpy as np

    from hemkit.params import GridParams
    from hemkit.reproduce import ch5

    st = ch5.seed_ch5_setup(GridParams(8, 8), n_points=2)["stage"]
    wn = float(np.sqrt(-st.a1))
    return {"stage_wn": wn, "stage_zeta": -st.a2 / (2 * wn), "stage_gain": -st.b / st.a1}


number("stage_wn", "ch5_stage", "natural frequency sqrt(-a1) of the Ch. 5 stage [rad/s]")
number("stage_zeta", "ch5_stage", "its damping ratio -a2/(2 wn)")
number("stage_gain", "ch5_stage", "its static gain -b/a1 [m per unit force]")

NUMBERS: dict[str, Number] = {n.key: n for g in GROUPS.values() for n in g.numbers}

# ---------------------------------------------------------------------------- the quotes
C = "docs/control.md"
E = "docs/seed-errata.md"
A = "docs/adaptive-control.md"
G = "docs/guide.md"
OC = "docs/optimal-control.md"
RT = "docs/realtime.md"
BL = "docs/baselines.md"
DP = "docs/distributed-plant.md"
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
        "(4.15) needs ε_mat down to {required_min}, the poled\n  material gives {eps_mat_e0_1ms} at `E = 0` "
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
        "`ε_mat(E = 0) = s_Eσ0 + ε90_R + ε∆R` = {eps_mat_poled_e0} when fully poled and relaxes to "
        "{reachable_min} over the 0.5 s run, while (4.15) needs ε_mat down to {required_min}.",
    ),
    Quote(
        E,
        "{saturated_updates_case1} of {updates} updates ({saturated_steps_case1} of {steps} steps, five "
        "windows, case 1)",
    ),
    Quote(
        E,
        "`48 (N_I + J − 1) N_c L` = 48 · 139 · 40 · 4 = {t22_interleaved_90} B = "
        "{t22_interleaved_90_mib} MiB "
        "(digits transposed; the other entries are MiB/KiB: {t22_naive_180_ki_or_mib} MiB, "
        "{t22_naive_90_ki_or_mib} MiB, {t22_shifted_180_ki_or_mib} KiB, {t22_shifted_90_ki_or_mib} KiB, "
        "{t22_interleaved_180_ki_or_mib} KiB)",
    ),
    Quote(
        E,
        "r − aK/b = {smc7_r} + {smc7_minus_ak_b} = {smc7_lhs_max} and rω = {smc7_lhs_rate}. The printed "
        "numbers follow from A = 2e-4 (the peak-to-peak value used as the amplitude) and the sign of −aK/b "
        "flipped: {smc7_r_2a} − {smc7_minus_ak_b} = {smc7_slipped}, {smc7_r_2a}·20π = {smc7_lhs_rate_2a}. "
        "The right sides reproduce: ε_max = {smc7_eps_max} (4.16), and {smc7_rate_rhs} with ∆E_max = "
        "E_max/(10 h) = {smc7_de_max} V/(m s)",
    ),
    # the whole table in one template (its rows repeat the periods, so a row alone is not unique)
    Quote(G, "\n".join(
        f"| {{study_period_{i}}} s | {{bs_{k}_{i}_0}} | {{bs_{k}_{i}_1}} | {{bs_{k}_{i}_2}} | {name} |"
        for k, name in (("ie", "implicit Euler"), ("bdf2", "BDF2")) for i in range(3)
    )),
    Quote(
        E,
        "Observed mean-error orders (Fig. 2.3 settings): implicit Euler {bs_ie_order_min}–{bs_ie_order_max}; "
        "BDF2 {bs_bdf2_order1_min}–{bs_bdf2_order1_max} on\n  the first tenfold refinement, "
        "{bs_bdf2_order2_min}–{bs_bdf2_order2_max} on the second.",
    ),
    Quote(
        E,
        "plain BDF2's observed order of the mean relative error is {bs_bdf2_order2_0} at 1 Hz against "
        "implicit Euler's {bs_ie_order2_0}, but {bs_bdf2_order2_1} and {bs_bdf2_order2_2} at 10 and 100 Hz "
        "(implicit Euler {bs_ie_order2_1}, {bs_ie_order2_2}). Its mean error is still below implicit Euler's "
        "at every step and frequency ({bs_ie_over_bdf2_min_0}–{bs_ie_over_bdf2_max_0}× at 1 Hz, "
        "{bs_ie_over_bdf2_min_1}–{bs_ie_over_bdf2_max_1}× at 10 Hz, {bs_ie_over_bdf2_min_2}–"
        "{bs_ie_over_bdf2_max_2}× at 100 Hz)",
    ),
    Quote(
        E,
        "restores order {bs_rs_order_min}–{bs_rs_order_max} (errors {bs_rs_gain_min}–{bs_rs_gain_max}× below "
        "BDF2 at h = 2T/1000)",
    ),
    Quote(
        E,
        "changes the mean relative error of implicit Euler by {ulp_ie_change_pct} % and of BDF2 by "
        "{ulp_bdf2_change_pct} % ({ulp_ie_03} / {ulp_ie_3x01}, {ulp_bdf2_03} / {ulp_bdf2_3x01}); the "
        "switching-aware BDF2, which locates the crossing, changes by {ulp_rs_change_pct} % ({ulp_rs_03} / "
        "{ulp_rs_3x01})",
    ),
    Quote(
        OC,
        "| lumped rod (6.11) | deterministic | "
        "{opt_lumped_det_j} | {opt_lumped_det_j_pct} % | {opt_lumped_det_diff} | {opt_lumped_det_iter} |",
    ),
    Quote(
        OC,
        "| lumped rod | d random (10 %), J_avg | "
        "{opt_lumped_rand_j} | {opt_lumped_rand_j_pct} % | {opt_lumped_rand_diff} | {opt_lumped_rand_iter} |",
    ),
    Quote(
        OC,
        "| distributed, collocated | deterministic | "
        "{opt_dist_det_j} | {opt_dist_det_j_pct} % | {opt_dist_det_diff} | {opt_dist_det_iter} |",
    ),
    Quote(
        OC,
        "| distributed, collocated | d random (10 %), J_avg | "
        "{opt_dist_rand_j} | {opt_dist_rand_j_pct} % | {opt_dist_rand_diff} | {opt_dist_rand_iter} |",
    ),
    Quote(
        OC,
        "| distributed, actuator on half the rod | deterministic | "
        "{opt_noncol_det_j} | {opt_noncol_det_j_pct} % | {opt_noncol_det_diff} | {opt_noncol_det_iter} |",
    ),
    Quote(OC, "a = {opt_rod_a} 1/s,\nb = {opt_rod_b} 1/s with c = 2.0e3 N s/m"),
    Quote(OC, "the rod's time constant ({opt_rod_tau_us} µs)"),
    Quote(
        OC,
        "relaxation_time = {opt_tau_node_005} (z = {opt_tau_node_z} of Normal(mean=0.07, std=0.05))",
    ),
    Quote(OC, "the 4-point rule's lowest\nnode is {opt_tau_node_007} s."),
    Quote(
        E,
        "its case-2 max\\|e\\| of 1.5e-5 is matched, {max_e_case2}) and reports the ln F̄c reading beside it "
        "(`log_mean_error=True`: max\\|e\\| {max_e_case2_log}, rms relative tracking error "
        "{rms_rel_case2_log_pct} % vs {rms_rel_case2_pct} %)",
    ),
    Quote(RT, "| 180° | 16x16 | {rt_table_180_16} |"),
    Quote(RT, "| 180° | 40x40 | {rt_table_180_40} |"),
    Quote(RT, "| 180° | 80x80 | {rt_table_180_80} |"),
    Quote(RT, "| 90° | 16x16 | {rt_table_90_16} |"),
    Quote(RT, "| 90° | 40x40 | {rt_table_90_40} |"),
    Quote(RT, "| 90° | 80x80 | {rt_table_90_80} |"),
    Quote(BL, "| PI, 12 plays | {bl_pi_12_params} |"),
    Quote(BL, "| PI, 50 plays | {bl_pi_50_params} |"),
    Quote(BL, "| Preisach, 16 cells ({bl_preisach_16_relays} relays) | {bl_preisach_16_params} |"),
    Quote(BL, "| Preisach, 64 cells ({bl_preisach_64_relays} relays) | {bl_preisach_64_params} |"),
    Quote(E, "non-physical parameters\": {bl_pi_12_params} (PI, 12 plays) and {bl_preisach_16_params}"),
    Quote(
        E,
        "P changes by up to {creep_thermal_total} C/m² ({creep_thermal_total_pct} % of the plotted range), "
        "{creep_thermal_late} C/m² ({creep_thermal_late_pct} %) of that after the first 50 ms. The clearly "
        "evident creep of the figure needs the rate-limited athermal law and holds where cells are still "
        "switching (at the median coercive field, {creep_median_fc_mv} MV/m): P then creeps by "
        "{creep_athermal} C/m² ({creep_athermal_pct} % of the plotted range) per hold.",
    ),
    Quote(
        E,
        "errtol = 0`): mean {seed_search_mean_lo} evaluations per step with a maximum of {seed_search_max}",
    ),
    Quote(
        C,
        "The 90° preset gives a = {opt_rod_a} 1/s, b = {opt_rod_b} 1/s (c = 2.0e3 N s/m, the\n  preset's "
        "`[actuator]` section). The rod is stiff: its time constant 1/|a| = {opt_rod_tau_us} µs is far below "
        "the\n  0.1 ms step, so y ≈ (−b/a) ε_mat = {rod_gain} ε_mat within one step.",
    ),
    Quote(C, "The contraction factor of g is `h(−a − λ)/(1 − h a)` ≈ {rod_contraction} for the PZT rod"),
    Quote(OC, "makes y ≈ {rod_gain} ε_mat after one"),
    Quote(
        G,
        "the 90° preset on its {p_pzt_90deg_smith2005_n_interaction}-point shifted grid, "
        "±{g90_shifted_span_kv} kV/m, carries {g90_shifted_mass})",
    ),
    Quote(G, "the depoled polarization is $-P_R(1 - m)$ ({p180_depoled_raw} C/m² on the 180° preset grid)"),
    Quote(
        DP,
        "| preset rod, M_L = 0 | "
        "{red_rod_f1} | 1 | {red_rod_1_hinf_3f1} | {red_rod_1_hinf_3f1_nostatic} | "
        "{red_rod_1_hinf_5k} | {red_rod_1_hinf_5k_nostatic} | {red_rod_1_chirp} |",
    ),
    Quote(
        DP,
        "| preset rod, M_L = 0 | "
        "{red_rod_f1} | 2 | {red_rod_2_hinf_3f1} | {red_rod_2_hinf_3f1_nostatic} | "
        "{red_rod_2_hinf_5k} | {red_rod_2_hinf_5k_nostatic} | {red_rod_2_chirp} |",
    ),
    Quote(
        DP,
        "| preset rod, M_L = 0 | "
        "{red_rod_f1} | 4 | {red_rod_4_hinf_3f1} | {red_rod_4_hinf_3f1_nostatic} | "
        "{red_rod_4_hinf_5k} | {red_rod_4_hinf_5k_nostatic} | {red_rod_4_chirp} |",
    ),
    Quote(
        DP,
        "| preset rod, M_L = 0 | "
        "{red_rod_f1} | 8 | {red_rod_8_hinf_3f1} | {red_rod_8_hinf_3f1_nostatic} | "
        "{red_rod_8_hinf_5k} | {red_rod_8_hinf_5k_nostatic} | {red_rod_8_chirp} |",
    ),
    Quote(
        DP,
        "| tip mass 200 kg | "
        "{red_tip_f1} | 1 | {red_tip_1_hinf_3f1} | {red_tip_1_hinf_3f1_nostatic} | "
        "{red_tip_1_hinf_5k} | {red_tip_1_hinf_5k_nostatic} | {red_tip_1_chirp} |",
    ),
    Quote(
        DP,
        "| tip mass 200 kg | "
        "{red_tip_f1} | 2 | {red_tip_2_hinf_3f1} | {red_tip_2_hinf_3f1_nostatic} | "
        "{red_tip_2_hinf_5k} | {red_tip_2_hinf_5k_nostatic} | {red_tip_2_chirp} |",
    ),
    Quote(
        DP,
        "| tip mass 200 kg | "
        "{red_tip_f1} | 4 | {red_tip_4_hinf_3f1} | {red_tip_4_hinf_3f1_nostatic} | "
        "{red_tip_4_hinf_5k} | {red_tip_4_hinf_5k_nostatic} | {red_tip_4_chirp} |",
    ),
    Quote(
        DP,
        "| tip mass 200 kg | "
        "{red_tip_f1} | 8 | {red_tip_8_hinf_3f1} | {red_tip_8_hinf_3f1_nostatic} | "
        "{red_tip_8_hinf_5k} | {red_tip_8_hinf_5k_nostatic} | {red_tip_8_chirp} |",
    ),
    Quote(
        DP,
        "has f1 = {red_rod_f1_khz} kHz: {red_rod_f1_over_ref} times the seed's\n10 Hz reference and "
        "{red_rod_f1_over_rate} times the 1 kHz control rate",
    ),
    Quote(C, "on the seed's run ({ctl_naive_mb} MB of table at 80 x 80"),
    Quote(C, "default was `table='shifted'` ({ctl_shifted_mb} MB)"),
    Quote(C, "a third of a field level ({ctl_field_level})"),
    Quote(
        A,
        "| lumped stage | non-composite | "
        "{ad7_lumped_noncomposite_01} | {ad7_lumped_noncomposite_05} | "
        "{ad7_lumped_noncomposite_10} | {ad7_lumped_noncomposite_20} |",
    ),
    Quote(
        A,
        "| lumped stage | composite | "
        "{ad7_lumped_composite_01} | {ad7_lumped_composite_05} | "
        "{ad7_lumped_composite_10} | {ad7_lumped_composite_20} |",
    ),
    Quote(
        A,
        "| distributed, collocated | non-composite | "
        "{ad7_col_noncomposite_01} | {ad7_col_noncomposite_05} | "
        "{ad7_col_noncomposite_10} | {ad7_col_noncomposite_20} |",
    ),
    Quote(
        A,
        "| distributed, collocated | composite | "
        "{ad7_col_composite_01} | {ad7_col_composite_05} | "
        "{ad7_col_composite_10} | {ad7_col_composite_20} |",
    ),
    Quote(
        A,
        "| non-collocated, first-mode measurement | non-composite | "
        "{ad7_firstmode_noncomposite_01} | {ad7_firstmode_noncomposite_05} | "
        "{ad7_firstmode_noncomposite_10} | {ad7_firstmode_noncomposite_20} |",
    ),
    Quote(
        A,
        "| non-collocated, first-mode measurement | composite | "
        "{ad7_firstmode_composite_01} | {ad7_firstmode_composite_05} | "
        "{ad7_firstmode_composite_10} | {ad7_firstmode_composite_20} |",
    ),
    Quote(
        A,
        "first natural frequency ({stage_wn} rad/s),\ndamping ratio ({stage_zeta}) and the static gain "
        "({stage_gain} m per unit force)",
    ),
    Quote(E, "(the seed's 5 % of {smc9_ln_fc} ≈ ×{smc9_factor} on F̄c)"),
    Quote(E, "they are μ ± {gh4_inner}σ and μ ± {gh4_outer}σ"),
    Quote(E, "needs `⌈log2(201)⌉` = {search_200_levels} evaluations in the worst case"),
    Quote(E, "a1 = `−8.1/1.5` = {ch5_a1}, a2 = `−1.8/1.5` = {ch5_a2}"),
    Quote(E, "(α_i β_j, Σξ = {ch5_true_weight_sum})"),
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


# ---------------------------------------------------------------------------- generated blocks
#: generators of Markdown blocks: name -> ``func(root, *args) -> str``. A document marks a block
#: a script's recorded output printed::
#:
#:     <!-- generated: NAME ARG ... -->
#:     (the Markdown, exactly as ``func(root, *ARGS)`` returns it)
#:     <!-- end generated -->
#:
#: ARGs are usually the repository path of a recorded artifact (a JSON file the measuring
#: script wrote, kept in the repository). The check regenerates each block and compares it
#: exactly (trailing whitespace of lines aside); the numbers inside a matching block are
#: *quoted*. A plug-in registers its own generators with ``@generator("name")``.
GENERATORS: dict[str, Callable[..., str]] = {}
GENERATED_RE = re.compile(r"<!-- generated: (\S+)((?: [^\s>]+)*) -->\n(.*?)<!-- end generated -->", re.S)


def generator(name: str):
    """Register a block generator ``func(root: Path, *args) -> str`` under ``name``."""

    def deco(func):
        """Register ``func``."""
        if name in GENERATORS:
            raise RuntimeError(f"generator {name!r} is declared twice")
        GENERATORS[name] = func
        return func

    return deco


def _norm_block(text: str) -> str:
    return "\n".join(ln.rstrip() for ln in text.strip("\n").split("\n"))


def generated_blocks(file: str, root: Path = ROOT) -> list[tuple[int, int, str, list[str], bool, str]]:
    """The generated blocks of ``file``: ``(start, end, name, args, matches, problem)``.

    ``start``/``end`` delimit the block's body in the raw text; ``matches`` says whether it
    equals its generator's output; ``problem`` says why not (the first differing line).
    """
    raw = (root / file).read_text(encoding="utf-8")
    out = []
    for m in GENERATED_RE.finditer(raw):
        name, args, body = m.group(1), m.group(2).split(), m.group(3)
        where = f"{file}:{raw.count(chr(10), 0, m.start()) + 1}"
        if name not in GENERATORS:
            out.append((m.start(3), m.end(3), name, args, False, f"{where}: no generator {name!r}"))
            continue
        try:
            want = _norm_block(GENERATORS[name](root, *args))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            out.append((m.start(3), m.end(3), name, args, False, f"{where}: {name} {args}: {exc!r}"))
            continue
        got = _norm_block(body)
        problem = ""
        if got != want:
            a, b = got.split("\n"), want.split("\n")
            i = next((k for k, (x, y) in enumerate(zip(a, b, strict=False)) if x != y), min(len(a), len(b)))
            line = raw.count("\n", 0, m.start(3)) + 1 + i
            printed, wanted = (x[i] if i < len(x) else "<end>" for x in (a, b))
            problem = (f"{file}:{line}: generated block {name} {' '.join(args)} differs: printed "
                       f"{printed[:90]!r}, generated {wanted[:90]!r}")  # fmt: skip
        out.append((m.start(3), m.end(3), name, args, not problem, problem))
    return out


def check_generated(root: Path = ROOT) -> list[str]:
    """Problems with the generated blocks of every document (empty when all match)."""
    return [b[5] for f in documents(root) for b in generated_blocks(f, root) if not b[4]]


def repo_module(rel: str, *, folder_on_path: bool = False):
    """Import the repository file ``rel`` (e.g. ``"examples/sma_material_review.py"``) once.

    The groups run examples, benchmarks and tools as their documents say; this is the one
    loader they share. ``folder_on_path`` puts the file's folder on ``sys.path`` first, for a
    benchmark's ``from _common import ...``.
    """
    import importlib.util

    path = ROOT / rel
    key = "_docs_numbers_" + re.sub(r"\W", "_", rel.removesuffix(".py"))
    if folder_on_path and str(path.parent) not in sys.path:
        sys.path.insert(0, str(path.parent))
    if key not in sys.modules:
        spec = importlib.util.spec_from_file_location(key, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[key] = mod
        try:
            spec.loader.exec_module(mod)
        except BaseException:
            del sys.modules[key]  # a failed import is not cached
            raise
    return sys.modules[key]


def _tool(name: str):
    """Import ``tools/<name>.py`` (once)."""
    return repo_module(f"tools/{name}.py")


@generator("mutants")
def _mutants_table(root: Path, path: str) -> str:
    """The kill table of a recorded ``tools/mutate.py --json`` run (``markdown_of_record``)."""
    data = json.loads((root / path).read_text(encoding="utf-8"))
    return _tool("mutate").markdown_of_record(data)


@generator("json_table")
def _json_table(root: Path, path: str, *selector: str) -> str:
    """A Markdown table from a JSON artifact: ``{"columns": [...], "rows": [[...], ...]}``.

    Cells are printed as stored (a script writes them formatted, as its own table printed
    them: strings). ``selector`` keys pick a nested object first (``json_table f.json sec1``
    reads ``data["sec1"]``). Optional ``"align"``: one of ``l``/``r`` per column.
    """
    data = json.loads((root / path).read_text(encoding="utf-8"))
    for key in selector:
        data = data[key]
    cols, rows = data["columns"], data["rows"]
    align = data.get("align", ["l"] * len(cols))
    rule = "|" + "".join("---:|" if a == "r" else "---|" for a in align)
    lines = ["| " + " | ".join(map(str, cols)) + " |", rule]
    lines += ["| " + " | ".join(map(str, r)) + " |" for r in rows]
    return "\n".join(lines)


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
    _g.numbers = [n for n in _g.numbers if n.key in _QUOTED or _g.keep_all]
NUMBERS = {k: n for k, n in NUMBERS.items() if k in _QUOTED or GROUPS[n.group].keep_all}


# ---------------------------------------------------------------------------- checking

# ---------------------------------------------------------------------------- coverage
#: the documents whose every number must be quoted or be a non-result (README.md is the
#: coordinator's; it is checked like the rest)
def documents(root: Path = ROOT) -> list[str]:
    """README.md and docs/*.md (relative paths)."""
    readme = ["README.md"] if (root / "README.md").exists() else []
    return [*readme, *sorted(str(p.relative_to(root)) for p in (root / "docs").glob("*.md"))]


#: a number as the coverage check finds it: not part of a word or name (ch4, E-smc-8, L2, x86)
#: nor a unit's exponent (C/m^2)
#: (a comma after it is punctuation: "4, 5" prints 4 and 5, "1,840" one number). A ratio is
#: written with the multiplication sign, "0.45×" (a letter x after digits makes a name: "0.45x"
#: is read as 0, "2x" not at all; changing that would re-key the pending list)
TOKEN_RE = re.compile(
    r"(?<![\w.\-/#\u2212^])[-+\u2212]?\d(?:[\d,]*\d)?(?:\.\d+)?(?:e[-+\u2212]?\d+)?(?![\w/])"
)
#: what is masked before numbers are looked for: code (fenced, inline), link targets, comments
#: (then :func:`mask_markup` masks indented code blocks and math)
_MASK_RE = re.compile(r"```.*?```|`[^`\n]*`|\]\([^)\n]*\)|<!--.*?-->|https?://\S+", re.S)
_BLOCKS_RE = re.compile(r"```.*?```|<!--.*?-->", re.S)
#: a list item's marker: its content starts at the end of the match (CommonMark: 1-4 spaces)
_LIST_MARKER_RE = re.compile(r"^ *(?:[-*+]|\d{1,9}[.)]) {1,4}(?=\S)")
#: a block-math line of myst's dollarmath: ``$$`` at the start (at most 3 spaces in)
_BLOCK_MATH_RE = re.compile(r"^ {0,3}\$\$")
#: the end of a block-math line, optionally with a label: ``... $$`` or ``... $$ (eq1)``
_BLOCK_MATH_END_RE = re.compile(r"\$\$\s*(?:\([^)$\n]+\))?\s*$")


def _indent(line: str) -> int:
    """The line's indentation in columns (a tab counts 4)."""
    stripped = line.lstrip(" \t")
    return len(line[: len(line) - len(stripped)].expandtabs(4))


def _indented_code_lines(lines: list[str]) -> list[int]:
    """The lines of Markdown indented code blocks (CommonMark 4.4), with list items respected.

    A code block starts at a line indented 4 or more columns beyond the innermost open list
    item's content (0 outside lists) that follows a blank line, a heading or the document's
    start (it cannot interrupt a paragraph), and goes on while lines are blank or at least that
    indented. A list item's continuation paragraph (indented to its content) is not code.
    """
    out: list[int] = []
    items: list[int] = []  # content columns of the open list items
    prev_blank, prev_heading, code_at = True, False, None
    for i, ln in enumerate(lines):
        if not ln.strip():
            prev_blank, prev_heading = True, False
            continue
        ind = _indent(ln)
        if code_at is not None:
            if ind >= code_at:
                out.append(i)
                prev_blank = False
                continue
            code_at = None
        if prev_blank:  # a line after a blank line closes the items it is not indented into
            while items and ind < items[-1]:
                items.pop()
        base = items[-1] if items else 0
        if (prev_blank or prev_heading) and ind >= base + 4:
            code_at = base + 4
            out.append(i)
            prev_blank = prev_heading = False
            continue
        m = _LIST_MARKER_RE.match(ln.expandtabs(4))
        if m:
            while items and ind < items[-1]:
                items.pop()
            items.append(m.end())
        prev_heading = ln.lstrip().startswith("#")
        prev_blank = False
    return out


def _escaped(s: str, pos: int) -> bool:
    """Whether the character at ``pos`` is escaped by an odd number of backslashes."""
    n = 0
    while pos - n - 1 >= 0 and s[pos - n - 1] == "\\":
        n += 1
    return n % 2 == 1


def _inline_math_spans(s: str, offset: int) -> list[tuple[int, int]]:
    """Inline math ``$...$`` in one inline block, as myst's dollarmath parses it.

    hemkit's docs/conf.py uses myst's defaults: spaces and digits beside the dollars are
    allowed and ``$$`` is not inline math. A ``$`` opens math when it is not escaped and an
    unescaped ``$`` follows in the same inline block (paragraph, heading, list item, table
    cell) with something between them; a lone ``$`` ("costs $5") is text.
    """
    out, pos = [], 0
    while (j := s.find("$", pos)) >= 0:
        if _escaped(s, j):
            pos = j + 1
            continue
        k = j + 1
        while (k := s.find("$", k)) >= 0 and _escaped(s, k):
            k += 1
        if k < 0:
            break  # no closing dollar: this and every later one is text
        if k == j + 1:  # "$$": empty, the second dollar may open math
            pos = j + 1
            continue
        out.append((offset + j, offset + k + 1))
        pos = k + 1
    return out


def _math_spans(lines: list[str], starts: list[int]) -> list[tuple[int, int]]:
    """Block math (``$$ ... $$`` lines) and inline math of the (already code-masked) lines."""
    spans: list[tuple[int, int]] = []
    block: list[int] = []  # the lines of the current inline block (a paragraph)

    def flush():
        if block:
            spans.extend(_inline_math_spans("\n".join(lines[j] for j in block), starts[block[0]]))
            block.clear()

    i = 0
    while i < len(lines):
        ln = lines[i]
        if _BLOCK_MATH_RE.match(ln):
            flush()
            end = i
            rest = ln.lstrip()[2:]
            if not (rest.strip() and _BLOCK_MATH_END_RE.search(rest)):
                closing = (j for j in range(i + 1, len(lines)) if _BLOCK_MATH_END_RE.search(lines[j]))
                end = next(closing, len(lines) - 1)
            spans.append((starts[i], starts[end] + len(lines[end])))
            i = end + 1
            continue
        if not ln.strip():
            flush()
        elif ln.lstrip().startswith("|"):  # a table row: each cell is its own inline block
            flush()
            cells = re.finditer(r"(?:\\.|[^|\\])+", ln)
            for c in cells:
                spans.extend(_inline_math_spans(c.group(0), starts[i] + c.start()))
        elif ln.lstrip().startswith("#"):
            flush()
            spans.extend(_inline_math_spans(ln, starts[i]))
        else:
            if _LIST_MARKER_RE.match(ln):
                flush()
            block.append(i)
        i += 1
    flush()
    return spans


def _blank(s: str) -> str:
    """``s`` with every character but newlines replaced by a space."""
    return re.sub(r"[^\n]", " ", s)


def mask_markup(raw: str) -> str:
    """``raw`` with everything that is not prose blanked out (same length, same lines).

    Masked: fenced code and code spans, link targets, HTML comments, URLs, Markdown indented
    code blocks (:func:`_indented_code_lines`) and math as myst's dollarmath parses it
    (``$$ ... $$`` blocks, ``$...$`` inline; :func:`_inline_math_spans`). A formula is not a
    result: its numbers are constants of the formula, so they are not looked for.
    """
    text = _MASK_RE.sub(lambda m: _blank(m.group(0)), raw)
    lines = text.split("\n")
    # the block structure from the text with only fences and comments blanked (a code span at
    # the start of a line does not indent it)
    blocks = _BLOCKS_RE.sub(lambda m: _blank(m.group(0)), raw).split("\n")
    for i in _indented_code_lines(blocks):
        lines[i] = _blank(lines[i])
    starts = [0]
    for ln in lines:
        starts.append(starts[-1] + len(ln) + 1)
    text = "\n".join(lines)
    for a, b in sorted(_math_spans(lines, starts), reverse=True):
        text = text[:a] + _blank(text[a:b]) + text[b:]
    return text
#: numbers that are not results, by the text just before them (references to the seed and to
#: the code's own names, ranges of them: "Figs. 3.8–3.9", "(4.13)-(4.15)", "issue 24")
_REF_BEFORE = re.compile(
    r"(?:\b(?:[Ff]igs?|[Ff]igures?|[Tt]ables?|[Ee]qs?|[Ee]quations?|[Ss]ecs?|[Ss]ections?|[Cc]hapters?|"
    r"[Cc]h|[Aa]lgorithms?|[Rr]emarks?|[Ll]ines?|[Rr]ows?|PEPs?|[Ii]ssues?|[Ii]tems?|[Pp]p?|[Aa]ppendix|[Rr]ounds?|"
    r"[Pp]ython|[Nn]um[Pp]y|[Ss]ci[Pp]y|numba|[Ss]phinx|docutils|gcc|clang|[Vv]ersion|pp?\.)\.?\s*|§\s*)"
    r"(?:\(?[\d.]+[a-z]?\)?\s*(?:[–,&\-]|and|to|or)\s*)*\(?$"
)
#: an equation number in parentheses: "(4.15)", "(2.44)-(2.45)", "(5.1a)"
_EQ_BEFORE = re.compile(r"\((?:\d+\.\d+[a-z]?\)\s*(?:[–,\-]|and|to)\s*\()*$")
_EQ_AFTER = re.compile(r"^[a-z]?\)")
#: equation numbers and ranges inside parentheses: "(2.8–2.9)", "(2.27; ...", "(2.35–2.36)"
_EQ_RUN_RE = re.compile(r"(?<=\()[1-7]\.\d\d?[a-z]?(?:\s*[–\-]\s*[1-7]\.\d\d?[a-z]?)?(?=[);,])")
#: the 180° and 90° models' names (a number directly followed by the degree sign) and the
#: autoregressive model AR(1)
_NAME_RE = re.compile(r"\b(?:180|90)°|\bAR\(\d\)")
#: a processor's identification, a name like "Xeon" or "gcc 12.2": its CPUID "family 25 model 1
#: (stepping 1)" and AMD's microarchitecture "Zen 3"; not "a family of 3 models", "model 2 fits"
_CPU_ID_RE = re.compile(r"\bfamily \d+,? model \d+(?:,? stepping \d+)?|\bZen \d\b")
#: a value the seed prints, cited for comparison: "(seed 1.5e-5)", "the seed's e_max 0.56184"
#: the seed's case labels: "case 1", "cases 1 and 2" (an identifier, like a figure number);
#: not "in 3 cases" (a count), nor a number after a closing bracket ("(case 1) and 8.5")
_CASE_BEFORE = re.compile(r"\b[Cc]ases?\s+(?:\d\s*(?:,|and|or|&|to|–)\s*)*$")
#: a run's label: "Run 1 (09:15-09:52 UTC ...)", "(run 2)", "runs 1 and 2" name the runs a
#: section reports, like case labels; not a count of runs ("in 3 runs", "the 2 runs") nor a
#: quantity after the word ("run 5 s longer", "a run 2× slower")
_RUN_BEFORE = re.compile(r"\b[Rr]uns?\s+(?:\d\s*(?:,|and|or|&|to|–)\s*)*$")
_RUN_NOT_AFTER = re.compile(r"^\s*(?:(?:s|ms|µs|ns|min|h|x)(?!\w)|[%×])")
_SEED_BEFORE = re.compile(r"\bseed(?:'s)?\b[^.,;:()\d|]{0,24}$")
#: a citation of a publication: the year after an author ("Brinson 1993", "Liu et al. 1998",
#: "Otsuka & Wayman 1998)"), ended by punctuation or a bracket; then a journal's volume:page
#: after it on the same line ("JMPS 43:1243", "Acta Mater. 46:4325"). It identifies a source,
#: like a figure number, so it is a *reference*. Not a year: "From 2000 samples" (a word follows).
_CITE_YEAR_RE = re.compile(r"\b[A-Z][\w'’\-]+(?: et al\.)? ((?:19|20)\d\d)(?=[):;,]| \(|$)", re.M)
_CITE_PAGES_RE = re.compile(r"(?<=[A-Za-z.] )(\d{1,3}):(\d{3,5})\b")
#: a value another source prints, cited for comparison (kind *literature*, as *seed* for the
#: dissertation): right after "Author YEAR:", or after "handbook", "data sheet", "literature",
#: "DSC values" or "measured for <material>:" (within a few words, no punctuation between);
#: the second number of a range ("15–25") goes with the first
_CITED_BEFORE = re.compile(
    r"(?:\b(?:19|20)\d\d:\s*|\b(?:handbook|data ?sheet|literature|DSC values?)\b[^.,;:()\d|]{0,24}"
    r"|\bmeasured for [\w\- ]{1,20}:\s*"
    r"|\b[Tt]he issue(?:'s| (?:measured|counted|reported|quoted|printed))[^.,;:()\d|]{0,24})$"
)
#: a table column of the values an issue printed, cited for comparison ("before (issue)"):
#: literature, like a handbook's column
_ISSUE_HEADER_RE = re.compile(r"\(issue\)|^\s*issue\s*$")
_RANGE_BETWEEN = re.compile(r"^\s*(?:\([A-Za-z]{1,3}\)\s*)?(?:[–\-]|to)\s*$")
#: a discretisation count of a run (an input, like "80 x 80"): a count of elements, modes,
#: nodes, pieces, points, steps or samples stated as the run's set-up -- inside parentheses or
#: after "every", "of", "on", "with", "into", "over" ("(16 elements, 4 modes)", "every 10
#: steps", "a run of 5000 steps"). Results stay results: "converged in 7 steps", "; 499 steps
#: were saturated", "7 evaluations per step".
_COUNT_AFTER = re.compile(
    r"^\s+(?:(?:coercive|interaction|Gauss|Monte Carlo|finite|time|quadrature|sample)\s+)?"
    r"(?:elements|modes|nodes|pieces|points|steps|samples)\b"
)
_COUNT_BEFORE = re.compile(r"(?:\(|\b(?:every|of|on|with|into|over))\s*$")
#: a same-run time ratio in prose ("0.59× the dense step", "2.1× faster"): a number followed by
#: × on a line about time; a timing where timings are allowed. Not: "its error is 2–6× smaller".
_RATIO_AFTER = re.compile(r"^×")
#: a time ratio to a named reference implementation measured in the same run ("0.39× C",
#: "1.0–1.3× numba's", "0.59× the dense step") is a timing without a time word on its line;
#: not "2.2× the bytes" (a byte count names no implementation)
_RATIO_REF_AFTER = re.compile(
    r"^×\s+(?:of\s+)?(?:C\b|numba(?:'s)?\b|its numba\b|the (?:dense|C|batch|cold|warm)\b)"
)
#: a sentence about time: a time word, or a ratio to a reference implementation, anywhere in
#: it. Every ``N×`` of such a sentence is a time ratio ("dense 0.99×, band 1.08× C", "1.41×
#: (Python) / 1.50× (numba) faster"); a sentence ends at ". ", "! ", "? " or a blank line.
_RATIO_REF_IN = re.compile(_RATIO_REF_AFTER.pattern.replace("^×", r"\d×"))
#: ...unless the ratio itself says what it compares, and that is not time: "its error is 4×
#: smaller", "moves 2.2× the bytes of a 180° one" stay results
_RATIO_NOT_TIME = re.compile(
    r"^×\s+(?:smaller|larger|bigger|closer|fewer|more|less|higher|lower|wider|narrower|"
    r"the (?:bytes|error|cells|memory|size)|as (?:many|much|large|small))\b"
)
_SENTENCE_END = re.compile(r"[.!?](?=\s)|\n\s*\n|\n\s*[-*|#]")
#: a timing's measurement protocol ("best of 30 runs of 2000 calls", "medians of 3 alternating
#: rounds", "(5 rounds"): how the timing was taken, like the machine; a timing where timings are
#: allowed. Not a result counted over runs ("one of 8 runs diverges", "in 3 runs").
_PROTOCOL_AFTER = re.compile(r"^\s+(?:alternating\s+|interleaved\s+|one-period\s+)?(?:rounds|runs|calls)\b")
_PROTOCOL_BEFORE = re.compile(r"(?:\b(?i:best|medians?|means?)\s+of|\bruns\s+of|\()\s*$")
#: the run-to-run spread a timing carries ("±30% run to run", "noise is ±10%"): a timing
_SPREAD_SENTENCE = re.compile(r"\brun[- ]to[- ]run\b|\bnoise\b|\bspread\b")
#: the leading key columns of a timing table whose header names an input variable (a symbol
#: such as ``M``, ``N_I``, or "amplitude MV/m") list the set-up of each timed row: inputs
_KEY_HEADER_RE = re.compile(r"^\s*(?:[A-Za-z](?:_[A-Za-z0-9]+)?|amplitude\b[^|]*)\s*$")
#: the first number of a range takes the range's unit: "0.04-0.05 s", "0.06–0.21 s", "2 to 3 ms"
#: ... and so does every number of a list sharing one unit: "2.33 / 1.86 µs", "605 vs 637 ns",
#: "236, 300, 804 and 1400 ns", "−45…−80 ns" (a number's thousands comma is followed by a digit, as
#: in TOKEN_RE, so a list's separating comma is not eaten)
_RANGE_TAIL = re.compile(
    r"^(?:\s*(?:[-–/…]|,|to|vs\.?|and|or)\s*~?[-+\u2212]?\d(?:[\d,]*\d)?(?:\.\d+)?(?:e[-+\u2212]?\d+)?(?![\w/]))+"
)
#: the machine a timing was measured on (its provenance, not a result): "2-core", "2 shared
#: cores", "4 vCPUs", "load average 9", "load ~3–6"; a timing where timings are allowed
_MACHINE_AFTER = re.compile(
    r"^(?:-|\s+)(?:shared\s+|physical\s+|logical\s+)?(?:cores?|vCPUs?|CPUs?|threads?)\b"
    r"|^-(?:byte|bit|wide|double)\b|^\s+bits\b|^\s*(?:kB|MB)\s+(?:L1D?|L2|L3)\b"
)
#: seconds measured ("takes 0.04-0.05 s after compilation", "(1.3 s under that load)") -- in a
#: section where timings are allowed, and not a stated duration ("T = 5 s", "a 5 s run", "h = 0.2 s")
_SECONDS_AFTER = re.compile(
    r"^\s+s(?:\s+(?:after|against|under|on|with|for|in|per|each|total)\b|\s*[),;]|\.\s|$)"
)
_DURATION_BEFORE = re.compile(
    r"(?:[=≈<>≤≥]|\b(?:a|an|of|every|period|horizon|over|for|to|until|first|last|T|h|dt))\s*$"
)
_MACHINE_BEFORE = re.compile(r"\bload(?: average)?\s*(?:of\s*)?~?\s*$|\bcore\s*$")
_TIME_WORDS_RE = re.compile(
    r"\b(?:faster|slower|speed-?ups?|time[sd]?|timings?|ran|per (?:step|call|update)|costs?|wall|CPU)\b"
)
#: grid sizes, node counts given as inputs ("80 x 80", "16×16"), dates, clock times
_INPUT_RE = re.compile(
    r"\d+\s*[x×]\s*\d+(?:\s*[x×]\s*\d+)?|\b20\d\d-\d\d-\d\d\b|\b\d\d?:\d\d\b(?:\s*UTC)?"
)
#: the test suite's own timers, the other measuring commands a timing may name: pytest with
#: ``--durations`` or under ``/usr/bin/time`` (the suite's run time is measured by running it),
#: and the mutation harness ``tools/mutate.py`` (it times each mutant's test run)
_SUITE_TIMER_RE = re.compile(r"pytest[^\n`]*--durations|/usr/bin/time|tools/mutate\.py")
#: a timing: a number with a time unit (ns, µs, ms, min, s per ...) or in a table whose header
#: names one; allowed only in a section that names the machine and a ``benchmarks/`` script
#: (a rate of steps, kHz/MHz, is 1/time; a time in clock cycles, "cycles" or "B/cycle", is time
#: times the clock: both are timings)
_TIME_UNIT_RE = re.compile(
    r"^\s*(?:ns|µs|us|ms|min|GB/s|s/step|s per|s wall|s CPU|kHz|MHz|GHz|cycles?|B/cycle)\b"
)
_TIME_HEADER_RE = re.compile(
    r"[nµm]s/step|µs|\bns\b|\bms\b|\btime|wall|CPU|(?<![/\w])step\b|ratio|speed-up|C/numba|\bC ref|\bload\b"
)


@dataclass(frozen=True)
class Found:
    """A number in a document: where, as printed, and why it needs no quote (``kind``)."""

    file: str
    line: int
    text: str
    kind: str  # quoted | reference | input | seed | literature | heading | list | timing | (empty: uncovered)
    context: str


def _sections(lines: list[str]) -> list[int]:
    """The index of the heading each line is under (-1 before the first)."""
    out, cur = [], -1
    for i, ln in enumerate(lines):
        if ln.startswith("#"):
            cur = i
        out.append(cur)
    return out


def find_numbers(file: str, root: Path = ROOT, quotes=None) -> list[Found]:
    """Every number printed in ``file`` with its kind (see :class:`Found`)."""
    raw = (root / file).read_text(encoding="utf-8")
    covered = []
    for q in QUOTES if quotes is None else quotes:
        if q.file == file:
            rx, _ = q.regex()
            covered += [(m.start(i), m.end(i)) for m in rx.finditer(raw) for i in range(1, rx.groups + 1)]
    covered += [(a, b) for a, b, _, _, ok, _ in generated_blocks(file, root) if ok]
    text = mask_markup(raw)
    inputs = [m.span() for m in _INPUT_RE.finditer(text)]
    refs = [m.span() for m in _EQ_RUN_RE.finditer(text)] + [m.span() for m in _NAME_RE.finditer(text)]
    refs += [m.span() for m in _CPU_ID_RE.finditer(text)]
    years = [m.span(1) for m in _CITE_YEAR_RE.finditer(text)]
    refs += years
    for m in _CITE_PAGES_RE.finditer(text):  # volume:page after a cited year on its line
        if any(a < m.start() and "\n" not in text[a : m.start()] for a, _ in years):
            refs += [m.span(1), m.span(2)]
    lines = text.split("\n")
    starts = [0]
    for ln in lines:
        starts.append(starts[-1] + len(ln) + 1)
    section = _sections(lines)
    # a section may quote timings if it (or the document's preamble) names a machine and a script
    @functools.cache
    def timed_ok_section(sec: int) -> bool:
        return timed_ok(sec + 1 if sec >= 0 else 0)

    def timed_ok(i: int) -> bool:
        lo = section[i] + 1 if section[i] >= 0 else 0
        hi = next((j for j in range(i + 1, len(lines)) if lines[j].startswith("#")), len(lines))
        body = raw.split("\n")
        here = "\n".join(body[lo:hi])
        head = "\n".join(body[: next((j for j, ln in enumerate(lines) if ln.startswith("## ")), 0) or 0])
        both = here + head
        script = "benchmarks/" in both or bool(_SUITE_TIMER_RE.search(both))
        return script and bool(re.search(r"[Mm]achine|Xeon|EPYC|vCPU|cores?\b", both))
    ends = [0] + [m.end() for m in _SENTENCE_END.finditer(text)] + [len(text)]

    def sentence(pos: int) -> str:
        """The sentence around ``pos``."""
        k = bisect.bisect_right(ends, pos)
        return text[ends[k - 1] : ends[k] if k < len(ends) else len(text)]

    def about_time(pos: int) -> bool:
        """Whether the sentence around ``pos`` is about time (see ``_RATIO_REF_IN``)."""
        sent = sentence(pos)
        if _RATIO_NOT_TIME.match(text[text.find("×", pos) : text.find("×", pos) + 40]):
            return False
        return bool(_TIME_WORDS_RE.search(sent) or _RATIO_REF_IN.search(sent))

    header_of_table: dict[int, str] = {}
    out = []
    prev_end, prev_kind = -1, ""
    for m in TOKEN_RE.finditer(text):
        pos = m.start()
        i = bisect.bisect_right(starts, pos) - 1
        line = lines[i]
        col = pos - starts[i]
        before = line[:col]
        after = line[m.end() - starts[i] :]
        if any(a <= pos < b for a, b in covered):
            kind = "quoted"
        elif line.startswith("#"):
            kind = "heading"
        elif re.match(r"^\s*\d+\.\s", line) and col == len(line) - len(line.lstrip()):
            kind = "list"
        elif any(a <= pos < b for a, b in refs):
            kind = "reference"
        elif (_REF_BEFORE.search(before) and not _TIME_UNIT_RE.match(after)) or (
            _EQ_BEFORE.search(before) and _EQ_AFTER.match(after) and re.fullmatch(r"[1-7]\.\d\d?", m.group(0))
        ):
            kind = "reference"
        elif _CASE_BEFORE.search(before) and re.fullmatch(r"\d", m.group(0)):
            kind = "reference"
        elif (_RUN_BEFORE.search(before) and re.fullmatch(r"\d", m.group(0))
              and not _RUN_NOT_AFTER.match(after)):  # fmt: skip
            kind = "reference"
        elif any(a <= pos < b for a, b in inputs):
            kind = "input"
        elif _SEED_BEFORE.search(before):
            kind = "seed"
        elif _CITED_BEFORE.search(text[max(0, pos - 60) : pos].replace("\n", " ")) or (
            prev_kind == "literature" and _RANGE_BETWEEN.match(text[prev_end:pos])
        ):
            kind = "literature"
        elif _COUNT_AFTER.match(after) and (
            _COUNT_BEFORE.search(before) or before.count("(") > before.count(")")
        ):
            kind = "input"
        else:
            kind = ""
            if line.lstrip().startswith("|"):
                if i not in header_of_table:
                    h = i
                    while h > 0 and lines[h - 1].lstrip().startswith("|"):
                        h -= 1
                    header_of_table[i] = lines[h]
                cells = line.split("|")
                cell = line[:col].count("|")
                hdr = header_of_table[i].split("|")
                head = hdr[cell] if cell < len(hdr) else ""
                timed = bool(_TIME_HEADER_RE.search(head)) or bool(_TIME_UNIT_RE.match(after))
                if _ISSUE_HEADER_RE.search(head):
                    kind = "literature"
                keys = [
                    c.strip().lower() == "grid" or bool(_KEY_HEADER_RE.match(c)) for c in hdr[1 : cell + 1]
                ]
                if keys and all(keys) and _KEY_HEADER_RE.match(head) and timed_ok_section(section[i]):
                    if any(_TIME_HEADER_RE.search(c) for c in hdr[cell + 1 :]):
                        kind = "input"
                del cells
            else:
                timed = bool(_TIME_UNIT_RE.match(after)) or bool(
                    _RATIO_AFTER.match(after) and about_time(pos)
                )
            after_txt = text[m.end() : m.end() + 160].replace("\n", " ")
            tail = _RANGE_TAIL.match(after_txt)
            unit_after = after_txt[tail.end() :] if tail else after
            timed = timed or bool(tail and _TIME_UNIT_RE.match(unit_after))
            timed = timed or bool(_RATIO_REF_AFTER.match(unit_after))
            timed = timed or bool(tail and _RATIO_AFTER.match(unit_after) and about_time(pos))
            timed = timed or bool(_PROTOCOL_AFTER.match(after_txt) and _PROTOCOL_BEFORE.search(before))
            timed = timed or bool(before.endswith("±") and _SPREAD_SENTENCE.search(sentence(pos)))
            timed = timed or bool(_SECONDS_AFTER.match(unit_after) and not _DURATION_BEFORE.search(before))
            timed = timed or bool(_MACHINE_AFTER.match(after) or _MACHINE_BEFORE.search(before))
            if not timed and prev_kind == "timing" and _RANGE_BETWEEN.match(text[prev_end:pos]):
                timed = True  # the second number of a timed range ("load ~3–6")
            if timed and not kind and timed_ok_section(section[i]):
                kind = "timing"
        prev_end, prev_kind = m.end(), kind
        out.append(Found(file, i + 1, m.group(0), kind, raw.split("\n")[i].strip()[:160]))
    return out


def uncovered_counts(root: Path = ROOT) -> dict[str, dict[str, int]]:
    """File -> printed number -> how often it is printed without a quote or a non-result kind."""
    out: dict[str, dict[str, int]] = {}
    for f in documents(root):
        for n in find_numbers(f, root):
            if not n.kind:
                out.setdefault(f, {}).setdefault(n.text, 0)
                out[f][n.text] += 1
    return out


#: printed results that no group computes, allowed as reviewed exceptions: file -> printed
#: number -> count, with why. Empty since issue 24. The check fails when a document prints a
#: number more often than listed here (a new result without a quote); ``--uncovered --update``
#: rewrites it, and an entry needs its reason in the commit that adds it.
PENDING = ROOT / "docs" / "_numbers_pending.json"
PENDING_WHY = (
    "Printed results that no group computes, allowed as reviewed exceptions: empty since issue 24 "
    "(every number in README.md and docs/*.md is quoted, generated or a non-result). A document "
    "may print each at most this often. A new result needs a quote (tools/docs_numbers.py or a "
    "tools/numbers_*.py plug-in), a new non-result markup (math, code) or a rule with a "
    "counter-example test; an exception is added with `python tools/docs_numbers.py --uncovered "
    "--update`, its reason in that commit."
)


def load_pending(path: Path = PENDING) -> dict[str, dict[str, int]]:
    """The pending list: file -> printed number -> allowed count."""
    raw = json.loads(path.read_text(encoding="utf-8"))["pending"] if path.exists() else {}
    out: dict[str, dict[str, int]] = {}
    for f, counts in raw.items():
        for text, n in counts.items():  # lists written before a trailing comma was punctuation
            key = text.rstrip(",")
            out.setdefault(f, {})[key] = out.get(f, {}).get(key, 0) + n
    return out


def write_pending(counts: dict[str, dict[str, int]], path: Path = PENDING) -> None:
    """Write the pending list (sorted, so that a diff shows what changed)."""
    data = {
        "why": PENDING_WHY,
        "total": sum(sum(c.values()) for c in counts.values()),
        "pending": {f: dict(sorted(c.items())) for f, c in sorted(counts.items())},
    }
    path.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")


def new_uncovered(root: Path = ROOT, pending=None, quotes=None) -> list[str]:
    """Numbers printed more often than the pending list allows (with their lines)."""
    pending = load_pending() if pending is None else pending
    problems = []
    for f in documents(root):
        seen: dict[str, int] = {}
        for n in find_numbers(f, root, quotes):
            if n.kind:
                continue
            seen[n.text] = seen.get(n.text, 0) + 1
            if seen[n.text] > pending.get(f, {}).get(n.text, 0):
                problems.append(f"{f}:{n.line}: {n.text} is not quoted: {n.context[:100]}")
    return problems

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
    for (key, scale), printed in zip(q.placeholders(), hits[0].groups(), strict=True):
        if key not in values:
            problems.append(f"{q.file}: {key} is not in the data file")
            continue
        v = values[key] * scale
        got, half = parse(printed)
        rtol = NUMBERS[key].rtol if key in NUMBERS else 0.0
        tol = half * (1 + 1e-9) + rtol * abs(v)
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
            }
            if not g.keep_all:  # a catalogue's file stays the same whoever quotes it (no merge conflicts)
                numbers[key]["quoted_in"] = sorted({q.file for q in QUOTES if key in q.regex()[1]})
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
    ap.add_argument(
        "--uncovered", action="store_true", help="list the printed numbers that no quote covers"
    )
    ap.add_argument("--update", action="store_true", help="with --uncovered: rewrite the pending list")
    args = ap.parse_args(argv)
    if args.uncovered:
        counts = uncovered_counts()
        if args.update:
            write_pending(counts)
        for f in documents():
            kinds: dict[str, int] = {}
            for n in find_numbers(f):
                kinds[n.kind or "uncovered"] = kinds.get(n.kind or "uncovered", 0) + 1
            print(f"{f}: " + ", ".join(f"{k} {v}" for k, v in sorted(kinds.items())))
        problems = new_uncovered()
        print("\n".join(problems) if problems else "no number beyond the pending list")
        return 1 if problems else 0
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
    problems = [p for q in QUOTES for p in check_quote(q, values)] + check_generated()
    print("\n".join(problems) if problems else f"{len(QUOTES)} quotes match {len(values)} numbers")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
