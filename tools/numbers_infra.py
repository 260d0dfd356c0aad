"""numinfra's groups of tools/docs_numbers.py: numbers quoted in docs/guide.md and docs/testing.md.

Loaded by ``tools/docs_numbers.py`` (its plug-in hook); values in ``docs/_numbers_infra.json``.
Every value is read from the code the sentence describes (a constant, a default, a class
attribute, a function's result on the documented arguments) or from a recorded artifact
(``docs/_mutants/*.json``, written by ``tools/mutate.py --json``):

- ``guide_cli``: the command line's defaults, limits and exit statuses (``hemkit.cli``);
- ``guide_api``: the model classes' and helpers' constants the guide cites (quadrature rule,
  tolerances of tests/tolerances.py, the inverse's worst case, the layout check's limits);
- ``testing_mutants``: counts of ``tools/mutate.py``'s list and of the recorded runs.

    PYTHONPATH=src python tools/docs_numbers.py --groups guide_cli,guide_api,testing_mutants
"""

from __future__ import annotations

import ast
import inspect
import json
import re
import sys
from pathlib import Path

from docs_numbers import generator, group, number, quote, repo_module

ROOT = Path(__file__).resolve().parents[1]
G, T = "docs/guide.md", "docs/testing.md"




# ----------------------------------------------------------------------------- the command line
def _exit_status(argv: list[str]) -> int:
    """The status ``hemkit.cli.main(argv)`` returns (its output discarded)."""
    import contextlib
    import io

    from hemkit.cli import main

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        try:
            return int(main(argv))
        except SystemExit as exc:  # argparse's own errors
            return int(exc.code)


def _interrupted_status(exc: type[BaseException]) -> int:
    """The status of a run whose job raises ``exc`` (Ctrl-C, SIGTERM), through ``main``."""
    from unittest import mock

    import hemkit.cli as cli

    parser = cli.build_parser()

    def job(args):
        raise exc()

    real = parser.parse_args

    def parse(argv=None):
        args = real(argv)
        args.func = job
        return args

    with mock.patch.object(parser, "parse_args", parse), mock.patch.object(cli, "build_parser", lambda: parser):  # noqa: E501
        return _exit_status(["presets"])


_CLI_HOW = "hemkit.cli: parser defaults, hemkit.cli.prepare's limits, main's exit statuses"


@group("guide_cli", slow=False, how=_CLI_HOW)
def guide_cli() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    from hemkit import _validate
    from hemkit.cli import build_parser
    from hemkit.cli import prepare as prep
    from hemkit.cli.runtime import Terminated
    from hemkit.params import load_preset

    args = build_parser().parse_args(["simulate", "pzt_180deg_smith2005"])
    prep._resolve_signal_options(args)
    amp, off = prep._signal_defaults(args, load_preset("pzt_180deg_smith2005"), "simulate")
    inv = build_parser().parse_args(["invert", "pzt_90deg_smith2005"])
    prep._resolve_signal_options(inv)
    amp90, off90 = prep._signal_defaults(inv, load_preset("pzt_90deg_smith2005"), "invert")
    return {
        "cli_sine_amplitude_mv": amp / 1e6,
        "cli_sine_offset": off,
        "cli_sine_frequency": args.frequency_value,
        "cli_sine_duration": args.duration_value,
        "cli_dt": args.dt_value,
        "cli_invert90_low_mv": (off90 - amp90) / 1e6,
        "cli_invert90_high_mv": (off90 + amp90) / 1e6,
        "cli_unit_slip": prep.UNIT_SLIP,
        "cli_min_samples_per_period": prep.MIN_SAMPLES_PER_PERIOD,
        "cli_absurd_polarization": prep.ABSURD["polarization"],
        "cli_absurd_strain": prep.ABSURD["strain"],
        "min_magnitude": _validate.MIN_MAGNITUDE,
        "max_magnitude": _validate.MAX_MAGNITUDE,
        "exit_ok": _exit_status(["presets"]),
        "exit_user_error": _exit_status(["simulate", "pzt_180deg_smith2005", "--grid", "0"]),
        "exit_ctrl_c": _interrupted_status(KeyboardInterrupt),
        "exit_sigterm": _interrupted_status(Terminated),
        "float_digits_min": sys.float_info.dig,  # every 15-digit decimal survives a round trip
        "float_digits_max": len(repr(0.1 + 0.2).split(".")[1]),  # 0.30000000000000004: 17 digits
    }


for _k, _h in [
    ("cli_sine_amplitude_mv", "built-in sine amplitude, ferroelectric simulate [MV/m]"),
    ("cli_sine_offset", "its offset [V/m]"),
    ("cli_sine_frequency", "its frequency [Hz]"),
    ("cli_sine_duration", "its duration [s]"),
    ("cli_dt", "default --dt [s]"),
    ("cli_invert90_low_mv", "the 90-degree strain invert's sine: lowest field [MV/m]"),
    ("cli_invert90_high_mv", "its highest field [MV/m]"),
    ("cli_unit_slip", "unit-slip warning below this fraction of the model's scale [-]"),
    ("cli_min_samples_per_period", "fewer samples per period than this draw a warning"),
    ("cli_absurd_polarization", "|P| refused above [C/m^2]"),
    ("cli_absurd_strain", "|strain| refused above [-]"),
    ("min_magnitude", "nonzero parameters refused below this magnitude"),
    ("max_magnitude", "parameters refused beyond this magnitude"),
    ("exit_ok", "exit status of a successful run (hemkit presets)"),
    ("exit_user_error", "exit status of a user error (--grid 0)"),
    ("exit_ctrl_c", "exit status after KeyboardInterrupt (Ctrl-C)"),
    ("exit_sigterm", "exit status after SIGTERM"),
    ("float_digits_min", "decimal digits a double always keeps (sys.float_info.dig)"),
    ("float_digits_max", "most significant digits of a shortest round-trip repr (0.1 + 0.2)"),
]:
    number(_k, "guide_cli", _h)

QUOTES = [
    quote(G, "The built-in sine is\n±{cli_sine_amplitude_mv} MV/m at {cli_sine_frequency} Hz for "
             "{cli_sine_duration} s with `--dt 1e-3`; for `invert` of the 90° strain it is a sine on\n"
             "[{cli_invert90_low_mv}, {cli_invert90_high_mv}] MV/m"),
    quote(G, "the shortest of {float_digits_min}–{float_digits_max} significant digits"),
    quote(G, "**Exit status.** {exit_ok} on success; {exit_user_error} with one line"),
    quote(G, "job\nthat would not fit in memory or on disk); {exit_ctrl_c} with one line after Ctrl-C and "
             "{exit_sigterm} after\nSIGTERM"),
    quote(G, "An input whose largest magnitude is below {cli_unit_slip} of the model's own"),
    quote(G, "one with fewer than {cli_min_samples_per_period} samples per period draws a warning. Nonzero\n"
             "parameters below {min_magnitude} in magnitude are refused like those beyond {max_magnitude}, "
             "and a run whose\npolarization exceeds {cli_absurd_polarization} C/m^2 or whose strain exceeds "
             "{cli_absurd_strain} is refused"),
    quote(G, "The CLI prints one line and exits with status {exit_user_error}."),
]


# ----------------------------------------------------------------------------- the API
def _points_per_panel() -> int:
    """The smallest point count rule 'gauss4' accepts (its points per panel)."""
    from hemkit.exceptions import ParameterError
    from hemkit.grid import quadrature

    for n in range(1, 9):
        try:
            quadrature("gauss4", n, 0.0, 1.0)
            return n
        except ParameterError:
            continue
    raise RuntimeError("gauss4 accepts no point count up to 8")


def _density_warning_level() -> float:
    """The density mass below which a shifted-grid model warns (the models' construction test)."""
    models = sorted((ROOT / "src" / "hemkit" / "models").glob("*.py"))
    src = "\n".join(p.read_text(encoding="utf-8") for p in models)
    (level,) = re.findall(r"\bgrid\.density_integral < ([0-9.]+)", src)
    return float(level)


_API_HOW = "hemkit's classes, tests/tolerances.py, tools/layout_check.py, the inverse"


@group("guide_api", slow=False, how=_API_HOW)
def guide_api() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    import hemkit as hk
    from hemkit.exact import run_benchmark_study
    from hemkit.inverse import worst_case_forward_calls
    from hemkit.params import load_preset

    tol = repo_module("tests/tolerances.py")
    layout = repo_module("tools/layout_check.py")
    study = inspect.signature(run_benchmark_study).parameters
    tree = ast.parse((ROOT / "tests" / "test_testing.py").read_text(encoding="utf-8"))
    (play,) = [c for c in tree.body if isinstance(c, ast.ClassDef) and c.name == "PlayModel"]
    n_levels = load_preset("pzt_180deg_smith2005").input.n_levels
    return {
        "gauss4_points": _points_per_panel(),
        "step_vs_simulate_atol": tol.STEP_VS_SIMULATE["atol"],
        "study_cycles": study["n_cycles"].default,
        "study_coercive": study["coercive_field"].default,
        "study_tau": study["relaxation_time"].default,
        "study_amplitude": study["amplitude"].default,
        "study_period_0": study["periods"].default[0],
        "study_period_1": study["periods"].default[1],
        "study_period_2": study["periods"].default[2],
        "worst_calls_257": worst_case_forward_calls(n_levels),
        "n_levels_180": n_levels,
        "n_components_180": hk.Ferroelectric180.n_components,
        "n_components_90": hk.Ferroelectric90.n_components,
        "n_components_sma": hk.ShapeMemoryAlloy.n_components,
        "layout_max_module": layout.MAX_MODULE_LINES,
        "layout_max_function": layout.MAX_FUNCTION_LINES,
        "play_class_lines": play.end_lineno - play.lineno + 1,
        "density_warning_level": _density_warning_level(),
    }


for _k, _h in [
    ("gauss4_points", "points per panel of rule gauss4"),
    ("step_vs_simulate_atol", "tests/tolerances.py STEP_VS_SIMULATE atol"),
    ("study_cycles", "run_benchmark_study default n_cycles"),
    ("study_coercive", "its coercive_field"),
    ("study_tau", "its relaxation_time [s]"),
    ("study_amplitude", "its amplitude"),
    ("study_period_0", "its first period 2T [s]"),
    ("study_period_1", "its second period [s]"),
    ("study_period_2", "its third period [s]"),
    ("worst_calls_257", "worst_case_forward_calls(M) for the 180-degree preset's M"),
    ("n_levels_180", "the 180-degree preset's M (input n_levels)"),
    ("n_components_180", "Ferroelectric180.n_components"),
    ("n_components_90", "Ferroelectric90.n_components"),
    ("n_components_sma", "ShapeMemoryAlloy.n_components"),
    ("layout_max_module", "tools/layout_check.py MAX_MODULE_LINES"),
    ("layout_max_function", "tools/layout_check.py MAX_FUNCTION_LINES"),
    ("play_class_lines", "lines of tests/test_testing.py's play-operator model class"),
    ("density_warning_level", "shifted-grid density mass below which a model warns"),
]:
    number(_k, "guide_api", _h)

QUOTES += [
    quote(G, "`gauss4` (composite Gauss–Legendre, {gauss4_points} points on each of\n"
             "$N/{gauss4_points}$ panels"),
    quote(G, "(tests assert agreement to {step_vs_simulate_atol});"),
    quote(G, "over {study_cycles} periods, F_c = {study_coercive}, τ = {study_tau}, a = {study_amplitude}):"),
    quote(G, "(At 2T = {study_period_0} s the solution decays nearly to zero"),
    quote(G, "forward evaluations per step ({worst_calls_257} for M = {n_levels_180})"),
    quote(G, "({n_components_180} for 180°, {n_components_90} for 90°, {n_components_sma} for the SMA)"),
    quote(G, "a {play_class_lines}-line class plus its three parameter dataclasses"),
    quote(G, "no module over {layout_max_module} lines and no\nfunction over {layout_max_function} lines"),
    quote(G, "a `HemkitWarning` is issued below\n{density_warning_level} —"),
]


_MESO_HOW = "tests/test_compat.py's set-up on the preset grid: 90-degree, depoled"


@group("guide_mesoscopic", slow=True, how=_MESO_HOW)
def guide_mesoscopic() -> dict[str, float]:
    """The mesoscopic strain's E_I term relative to the strain (docs/guide.md, strain variants)."""
    import warnings

    import numpy as np

    import hemkit as hk

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = hk.Ferroelectric90.from_preset(dt=1e-3, strain="mesoscopic")
    t, e_max, f = 1e-3 * np.arange(121), 2e6, 5.0
    r = m.simulate(t, 0.5 * e_max * (1.0 - np.cos(2 * np.pi * f * t)), "depoled")  # 0 .. e_max
    term = np.abs(m.material.piezoelectric_constant * r.integrals[2]).max()
    return {"meso_term_pct": 100 * term / np.abs(r.strain).max(), "meso_e_min": 0.0,
            "meso_e_max_mv": e_max / 1e6, "meso_freq": f}  # fmt: skip


number("meso_term_pct", "guide_mesoscopic", "max |d int E_I (x+ - x-) nu| / max |strain| [%]")
number("meso_e_min", "guide_mesoscopic", "its input's lowest field [V/m]")
number("meso_e_max_mv", "guide_mesoscopic", "its input's highest field [MV/m]")
number("meso_freq", "guide_mesoscopic", "its input's frequency [Hz]")
QUOTES.append(quote(G, "after a depoled start ({meso_e_min} to {meso_e_max_mv} MV/m at {meso_freq} Hz, the\n"
                       "  preset's grid) the extra term reaches {meso_term_pct} % of the largest strain."))


# ----------------------------------------------------------------------------- docs/testing.md
def _run(name: str) -> dict:
    """A recorded ``tools/mutate.py --json`` run of docs/_mutants/."""
    return json.loads((ROOT / "docs" / "_mutants" / f"{name}.json").read_text(encoding="utf-8"))


def _counts(run: dict) -> tuple[int, int, int, int, float]:
    """(mutants, killed, equivalent, baseline selections, baseline seconds) of a recorded run."""
    st = [r["status"] for r in run["rows"]]
    m = re.search(r"baseline \((\d+) selections, unmutated\): pass in (\d+) s", run["run"]["baseline"])
    sel, secs = (int(m.group(1)), float(m.group(2))) if m else (-1, float("nan"))
    return len(st), st.count("killed") + st.count("timeout"), st.count("equivalent"), sel, secs


@group("testing_mutants", slow=False, how="docs/_mutants/*.json (tools/mutate.py --json) and mutate.MUTANTS")
def testing_mutants() -> dict[str, float]:
    """The numbers of this group (see its ``how``)."""
    mutate = repo_module("tools/mutate.py")
    out: dict[str, float] = {}
    for key, name in (("c", "2026-12-18-complete"), ("r2", "2026-12-18-round2-oracles"),
                      ("rp", "2026-12-18-repointed")):  # fmt: skip
        n, killed, equiv, sel, secs = _counts(_run(name))
        out.update({f"{key}_n": n, f"{key}_killed": killed, f"{key}_equiv": equiv, f"{key}_noneq": n - equiv,
                    f"{key}_base_sel": sel, f"{key}_base_s": secs})  # fmt: skip
    from hemkit import io as hio

    out["write_block"] = hio.WRITE_BLOCK
    rod = ("dist.", "lin.", "adjoint.lti-", "stage.cg-")
    out["dist_n"] = sum(m.name.startswith(rod) for m in mutate.MUTANTS)
    out["mutants_listed"] = len(mutate.MUTANTS)
    return {k: float(v) for k, v in out.items()}


for _k, _h in [
    ("c_n", "mutants in the recorded complete run (2026-12-18)"),
    ("c_killed", "killed (or timed out) in it"),
    ("c_equiv", "equivalent in it"),
    ("c_base_sel", "its baseline's selections"),
    ("c_base_s", "its baseline's wall time [s] (printed by the run)"),
    ("r2_n", "mutants in the recorded round-2 oracle run"),
    ("r2_killed", "killed in it"),
    ("r2_equiv", "equivalent in it"),
    ("r2_noneq", "its non-equivalent mutants"),
    ("rp_n", "mutants in the recorded re-run of moved and re-pointed mutants"),
    ("rp_killed", "killed in it"),
    ("rp_base_sel", "its baseline's selections"),
    ("rp_base_s", "its baseline's wall time [s] (printed by the run)"),
    ("dist_n", "MUTANTS rows of the distributed rod (dist.*, lin.*, adjoint.lti-*, stage.cg-*)"),
    ("mutants_listed", "rows of tools/mutate.py's MUTANTS"),
    ("write_block", "hemkit.io.WRITE_BLOCK: rows per block of write_csv"),
]:
    number(_k, "testing_mutants", _h)

QUOTES += [
    quote(T, "baseline of the {c_base_sel} selections unmutated: pass in {c_base_s} s)"),
    quote(T, "{r2_n} more mutants (the third block of `MUTANTS`"),
    quote(T, "--only <the {r2_n}> --ignore"),
    quote(T, "**{r2_killed} killed, {r2_equiv} equivalent**"),
    quote(T, "the same {r2_n} mutants against each module's *own* test file"),
    quote(T, "of the {r2_noneq} non-equivalent mutants killed"),
    quote(T, "{rp_n} run through the relocation"),
    quote(T, "baseline of the {rp_base_sel}\nselections unmutated: pass in {rp_base_s} s)"),
    quote(T, "(a row lost at the edge of every block of {write_block} rows)"),
    quote(T, "The round-3 review applied {dist_n} mutants to the distributed rod"),
    quote(T, "pass): **{dio_killed} of {dio_n} killed**"),
    quote(T, "The whole list after these changes ({c_n} mutants, the kill table above): {c_killed} killed, "
             "{c_equiv}\nequivalent"),
]

# README.md (the coordinator's): the exit statuses, from the same group as docs/guide.md's
QUOTES.append(quote("README.md", "`hemkit: error: ...` and exits {exit_user_error} ({exit_ctrl_c} after "
                                 "Ctrl-C, {exit_sigterm} after SIGTERM"))


_FIT_HOW = "examples/gallery/plot_calibration.py's fit of examples/data/pzt_disc_loop1.csv (16 x 16)"


@group("readme_instrument_fit", slow=True, how=_FIT_HOW)
def readme_instrument_fit() -> dict[str, float]:
    """The rms residual of the instrument-file fit (README.md, docs/calibration.md's walk-through)."""
    import warnings

    from hemkit.calibrate import Nuisance, fit, read_record

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rec = read_record(
            ROOT / "examples" / "data" / "pzt_disc_loop1.csv", inputs=("Vforce",), outputs=("Charge",),
            time="Time", input_scale=1 / 2e-4, output_scale=1 / 1e-4, skip="auto", initial_state="auto",
            nuisance=Nuisance(offset=True, drift=True, leakage=True),
        )  # fmt: skip
        names = ["remanence_polarization", "inverse_susceptibility", "coercive_mean", "coercive_log_std",
                 "interaction_std"]  # fmt: skip
        res = fit(rec, "pzt_180deg_smith2005", names, grid=16, rates="athermal", method="slow_input")
    return {"instrument_fit_rms_pct": float(res.rmse_percent["polarization"])}


number("instrument_fit_rms_pct", "readme_instrument_fit", "rms residual of that fit [% of loop height]")


# ----------------------------------------------------------------------------- the oracle tests' set-ups
def _in_test(path: str, func: str, pattern: str) -> float:
    """The number ``pattern``'s group matches in test function ``func`` of ``path`` (exactly once)."""
    tree = ast.parse((ROOT / path).read_text(encoding="utf-8"))
    (fn,) = [f for f in tree.body if isinstance(f, ast.FunctionDef) and f.name == func]
    src = ast.get_source_segment((ROOT / path).read_text(encoding="utf-8"), fn)
    (hit,) = re.findall(pattern, src)
    return float(hit)


_ORACLES = {  # key: (test file, test function, the pattern of the literal in its source)
    "or_dram_replays": ("tests/test_calibrate_oracles.py",
                        "test_dram_each_stage_decision_matches_the_closed_form_acceptance",
                        r"range\((\d+)\)"),
    "or_dram_chain": ("tests/test_calibrate_oracles.py", "test_dram_chain_moments_on_a_skewed_target",
                      r"n_samples=(\d+)"),
    "or_dram_chain_se": ("tests/test_calibrate_oracles.py", "test_dram_chain_moments_on_a_skewed_target",
                         r"< (\d+) \* se_mean\n"),
    "or_mc_level": ("tests/test_uq_oracles.py", "test_mean_half_width_covers_at_the_stated_rate",
                    r"60\), (0\.\d+)\)"),
    "or_mc_reps": ("tests/test_uq_oracles.py", "test_mean_half_width_covers_at_the_stated_rate",
                   r"reps = (\d+)"),
    "or_mc_sd": ("tests/test_uq_oracles.py", "test_mean_half_width_covers_at_the_stated_rate",
                 r"< (\d+) \* sd"),
    "or_bender_t_sd": ("tests/test_bender_oracles.py", "test_generated_records_carry_each_sensors_own_noise",
                       r"temperature_noise_std=([\d.]+)"),
    "or_bender_a_sd": ("tests/test_bender_oracles.py", "test_generated_records_carry_each_sensors_own_noise",
                       r"angle_noise_std=([\d.]+)"),
    "or_bender_tol": ("tests/test_bender_oracles.py", "test_generated_records_carry_each_sensors_own_noise",
                      r"/ 0\.3 - 1\.0\) < ([\d.]+)"),
    "or_bender_n": ("tests/test_bender_oracles.py", "test_generated_records_carry_each_sensors_own_noise",
                    r"size == (\d+)"),
}


@group("testing_oracles", slow=False, how="the literals of the oracle tests docs/testing.md describes (ast)")
def testing_oracles() -> dict[str, float]:
    """The set-up values of the tests in docs/testing.md's oracle table, read from their source."""
    return {k: _in_test(*v) for k, v in _ORACLES.items()}


for _k, (_f, _fn, _) in _ORACLES.items():
    number(_k, "testing_oracles", f"a literal of {_f}::{_fn}")

QUOTES += [
    quote(T, "| calibrate/dram | `dram` | {or_dram_replays} single steps replayed"),
    quote(T, "moments of an {or_dram_chain}-step chain within {or_dram_chain_se} ESS-standard errors"),
    quote(T, "coverage of the {or_mc_level*100} % half-width over {or_mc_reps} replications within "
             "{or_mc_sd} binomial sd"),
    quote(T, "each sensor's noise sd ({or_bender_t_sd} K vs {or_bender_a_sd} deg) within "
             "{or_bender_tol*100} % on {or_bender_n} samples"),
]


def _parametrized(path: str, func: str) -> list[float]:
    """The values of test ``func``'s ``@pytest.mark.parametrize`` (one parameter, a literal list)."""
    tree = ast.parse((ROOT / path).read_text(encoding="utf-8"))
    (fn,) = [f for f in tree.body if isinstance(f, ast.FunctionDef) and f.name == func]
    (dec,) = [d for d in fn.decorator_list if isinstance(d, ast.Call) and d.func.attr == "parametrize"]
    return [float(v) for v in ast.literal_eval(dec.args[1])]


def _module_literal(path: str, pattern: str) -> float:
    """The number ``pattern``'s group matches in test module ``path`` (exactly once)."""
    (hit,) = re.findall(pattern, (ROOT / path).read_text(encoding="utf-8"))
    return float(hit)


@group(
    "testing_oracles_more", slow=False, how="more set-ups of docs/testing.md's oracle table (tests' source)"
)
def testing_oracles_more() -> dict[str, float]:
    """The AR(1) chains' tau from the parametrized phi, (1 + phi)/(1 - phi); tolerances, sizes."""
    ar1 = "tests/test_calibrate_oracles.py", "test_autocorr_time_of_ar1_chains"
    phi = _parametrized(*ar1)
    return {
        "or_ar1_tau_a": (1 + phi[0]) / (1 - phi[0]),
        "or_ar1_tau_b": (1 + phi[1]) / (1 - phi[1]),
        "or_ar1_tol": _in_test(*ar1, r"- 1\.0\) < ([\d.]+)"),
        "or_metrics_n": _module_literal(
            "tests/test_tracking_metrics_oracles.py", r"\nT = np\.arange\((\d+)\)"
        ),
    }


number("or_ar1_tau_a", "testing_oracles_more", "autocorrelation time of AR(1) case 1, (1+phi)/(1-phi)")
number("or_ar1_tau_b", "testing_oracles_more", "the same for the second AR(1) case")
number("or_ar1_tol", "testing_oracles_more", "relative tolerance of the AR(1) tau test")
number("or_metrics_n", "testing_oracles_more", "samples of the tracking-metrics oracle record")
QUOTES += [
    quote(T, "tau of AR(1) chains ({or_ar1_tau_a} and {or_ar1_tau_b}) within {or_ar1_tol*100} %"),
    quote(T, "every figure by hand on a {or_metrics_n}-sample record"),
]


# ----------------------------------------------------------------------------- docs/testing.md: run history
# The hand-kept run tables of docs/testing.md (issue 22's two runs, round 2's run 1, issue 21's
# distributed-rod run, the 2026-12-13 complete run) are recorded in docs/_mutants/ like the
# harness's own --json output; each record's ``provenance`` says how it was reconstructed. The
# tables are generated from the records, the prose counts quoted from them.
def _rows(root: Path, path: str) -> list[dict]:
    return json.loads((root / path).read_text(encoding="utf-8"))["rows"]


def _killed(st: str) -> bool:
    return st in ("killed", "timeout")


@generator("mutants_before_after")
def _before_after(root: Path, before: str, after: str) -> str:
    """Issue 22's table: each mutant's status in run ``before`` and, re-run in ``after``, its final one.

    A mutant absent from ``after`` (killed in ``before``) keeps its ``before`` status and killer.
    """
    first, again = _rows(root, before), {r["mutant"]: r for r in _rows(root, after)}
    lines = ["| mutant | file | pre-existing tests | with the oracle files | killed by |", "|" + "---|" * 5]
    final = []
    for r in first:
        f = again.get(r["mutant"], r)
        final.append(f["status"])
        lines.append(f"| `{r['mutant']}` | `{r['file']}` | {r['status']} | {f['status']} | `{f['note']}` |")
    n_before = sum(_killed(r["status"]) for r in first)
    lines += ["", f"{len(first)} mutants: {n_before} killed by the tests that existed before (run 1), "
                  f"{sum(map(_killed, final))} killed with the oracle files (run 2); "
                  f"{final.count('survived')} survived, {final.count('equivalent')} equivalent."]  # fmt: skip
    return "\n".join(lines)


@generator("mutant_groups")
def _mutant_groups(root: Path, path: str) -> str:
    """A run's kills per mutant group (the name's prefix): the test file it ran against, killed, survivors."""
    groups: dict[str, list[dict]] = {}
    for r in _rows(root, path):
        groups.setdefault(r["mutant"].split(".")[0], []).append(r)
    lines = ["| group | module test file | killed | survived |", "|---|---|---|---|"]
    for g, rs in groups.items():
        (tests,) = {r["tests"] for r in rs}
        surv = ", ".join(f"`{r['mutant']}`" for r in rs if r["status"] == "survived") or "-"
        lines.append(f"| `{g}.*` | {tests} | {sum(_killed(r['status']) for r in rs)} | {surv} |")
    return "\n".join(lines)


@generator("mutant_kills")
def _mutant_kills(root: Path, path: str) -> str:
    """A run whose every mutant one test file killed: mutant, file, the killing test of that file."""
    rows = _rows(root, path)
    (tf,) = {r["note"].split("::")[0] for r in rows}
    if not all(_killed(r["status"]) for r in rows):
        raise ValueError(f"{path}: not every mutant was killed")
    lines = [f"| mutant | file | killed by ({tf} alone) |", "|---|---|---|"]
    lines += [f"| `{r['mutant']}` | `{r['file']}` | {r['note'].split('::', 1)[1]} |" for r in rows]
    return "\n".join(lines)


def _earlier_mutants(mutate) -> int:
    """Rows of MUTANTS written before issue 22's round 2 (the block comment that opens it)."""
    src = (ROOT / "tools" / "mutate.py").read_text(encoding="utf-8")
    lines = src.split("\n")
    (mark,) = [i + 1 for i, ln in enumerate(lines) if ln.strip().endswith("issue 22, round 2: written")]
    tree = ast.parse(src)
    (lst,) = [n.value for n in tree.body if isinstance(n, ast.Assign | ast.AnnAssign)
              and getattr(n.targets[0] if isinstance(n, ast.Assign) else n.target, "id", "") == "MUTANTS"]
    return sum(e.lineno < mark for e in lst.elts)


def _gap_table_mutants() -> list[str]:
    """The mutants named in docs/testing.md's issue-17 gap table (``-lower-clamp`` after a full name)."""
    lines = (ROOT / T).read_text(encoding="utf-8").split("\n")
    i = lines.index("| mutant | the gap | closing test |")
    names = []
    for ln in lines[i + 2 :]:
        if not ln.startswith("|"):
            break
        for tok in re.findall(r"`([^`]+)`", ln.split("|")[1]):
            if tok.startswith("-"):  # the previous name with its last dash-separated words replaced
                prefix, _, rest = names[-1].partition(".")
                keep = rest.split("-")[: -(tok.count("-"))]
                tok = prefix + "." + "-".join([*keep, tok[1:]]) if keep else prefix + "." + tok[1:]
            names.append(tok)
    return names


_HIST = "docs/_mutants/*.json (the run records), tools/mutate.py's MUTANTS, docs/testing.md's gap table"


@group("testing_history", slow=False, how=_HIST)
def testing_history() -> dict[str, float]:
    """Counts of the recorded past runs of docs/testing.md (see the section comment above)."""
    import numpy as np

    mutate = repo_module("tools/mutate.py")
    listed = {m.name: m for m in mutate.MUTANTS}
    st = lambda path: [r["status"] for r in _rows(ROOT, f"docs/_mutants/{path}.json")]  # noqa: E731
    c13, i1, i2 = st("2026-12-13-complete"), st("2026-12-18-issue22-run1"), st("2026-12-18-issue22-run2")
    r21 = st("2026-12-18-round2-run1")
    dio = st("2026-12-18-distributed-oracles")
    run1 = _rows(ROOT, "docs/_mutants/2026-12-18-issue22-run1.json")
    stat = [r for r in run1 if r["file"].startswith("calibrate/") or r["file"] == "uq/montecarlo.py"]
    rp = _rows(ROOT, "docs/_mutants/2026-12-18-repointed.json")
    complete = _rows(ROOT, "docs/_mutants/2026-12-18-complete.json")
    secs = np.array([r["seconds"] for r in complete], dtype=float)
    rod = [r for r in complete if r["mutant"].startswith(("dist.", "lin.", "adjoint.lti-", "stage.cg-"))]
    gaps = _gap_table_mutants()
    missing = [g for g in gaps if g not in listed]
    if missing:
        raise RuntimeError(f"docs/testing.md's gap table names mutants MUTANTS lacks: {missing}")
    r21_noneq = len(r21) - r21.count("equivalent")
    earlier = _earlier_mutants(mutate)
    return {k: float(v) for k, v in {
        "c13_n": len(c13), "c13_killed": sum(map(_killed, c13)), "c13_equiv": c13.count("equivalent"),
        "c_stale": sum(r["status"] == "stale" for r in complete),
        "c_s_med": np.median(secs), "c_s_min": secs.min(), "c_s_max": secs.max(),
        "i22_n": len(i1), "i22_run1_killed": sum(map(_killed, i1)),
        "i22_run1_pct": 100 * sum(map(_killed, i1)) / len(i1), "i22_run2_n": len(i2),
        "i22_run2_killed": sum(map(_killed, i2)),
        "i22_final_killed": sum(map(_killed, i1)) + sum(map(_killed, i2)),
        "i22_stat_n": len(stat), "i22_stat_surv": sum(r["status"] == "survived" for r in stat),
        "r21_killed": sum(map(_killed, r21)), "r21_noneq": r21_noneq, "r21_surv": r21.count("survived"),
        "r21_pct": 100 * sum(map(_killed, r21)) / r21_noneq,
        "dio_n": len(dio), "dio_killed": sum(map(_killed, dio)),
        "c_rod_n": len(rod), "c_rod_killed": sum(_killed(r["status"]) for r in rod),
        "earlier_n": earlier, "earlier_unrun": earlier - len(rp),
        "rp_moved": sum(r["file"] != listed[r["mutant"]].file for r in rp),
        "gaps17_n": len(gaps),
    }.items()}  # fmt: skip


for _k, _h in [
    ("c13_n", "mutants of the complete run of 2026-12-13 (its record)"),
    ("c13_killed", "killed in it"),
    ("c13_equiv", "equivalent in it"),
    ("c_stale", "stale rows of the complete run of 2026-12-18"),
    ("c_s_med", "median wall time per mutant of that run [s]"),
    ("c_s_min", "its shortest mutant [s]"),
    ("c_s_max", "its longest mutant [s]"),
    ("i22_n", "issue 22's mutants (run 1's record)"),
    ("i22_run1_killed", "killed by the pre-existing tests (run 1)"),
    ("i22_run1_pct", "the same in % of the mutants"),
    ("i22_run2_n", "run 1's survivors re-run with the oracle files (run 2)"),
    ("i22_run2_killed", "killed in run 2"),
    ("i22_final_killed", "killed in run 1 or run 2"),
    ("i22_stat_n", "issue 22's mutants in calibrate/ and uq/montecarlo.py"),
    ("i22_stat_surv", "those that survived run 1"),
    ("r21_killed", "round 2's mutants killed by the module test files (run 1)"),
    ("r21_noneq", "round 2's non-equivalent mutants"),
    ("r21_surv", "survivors of that run"),
    ("r21_pct", "killed in % of the non-equivalent"),
    ("dio_n", "distributed-rod mutants run against test_distributed_oracles.py alone"),
    ("dio_killed", "killed by it"),
    ("c_rod_n", "distributed-rod rows of the complete run of 2026-12-18"),
    ("c_rod_killed", "killed in it"),
    ("earlier_n", "MUTANTS rows before issue 22's round-2 block"),
    ("earlier_unrun", "of those, not in the re-run of moved and re-pointed mutants"),
    ("rp_moved", "re-run mutants whose snippet was found in another file than MUTANTS records"),
    ("gaps17_n", "mutants named in docs/testing.md's issue-17 gap table (each checked to be in MUTANTS)"),
]:
    number(_k, "testing_history", _h)

QUOTES += [
    quote(T, "(in the complete run below, {c_s_med} s per\nmutant at the median, {c_s_min}-{c_s_max} s)"),
    quote(T, "after merging main b510b13 ({c_stale} stale rows). The previous complete table (2026-12-13, "
             "{c13_n} mutants: {c13_killed} killed, {c13_equiv} equivalent)"),
    quote(T, "the pre-existing suite let these {gaps17_n} mutants"),
    quote(T, "{i22_n} mutants (the second block of `MUTANTS`"),
    quote(T, "it was: **{i22_run1_killed} of {i22_n} killed** ({i22_run1_pct} %). Run 2 (09:41-10:03, "
             "`--named-only -j 1` on the {i22_run2_n}\nsurvivors"),
    quote(T, "files: **all {i22_run2_killed}\nkilled**, so {i22_final_killed} of {i22_n}, none argued "
             "equivalent."),
    quote(T, "({i22_stat_surv} of {i22_stat_n} mutants survived run 1:"),
    quote(T, "This measures what the suite caught before: **{r21_killed} of the {r21_noneq} non-equivalent "
             "mutants killed ({r21_pct} %)**, {r21_surv} survived."),
    quote(T, "all {earlier_n} earlier mutants found;\n{rp_moved} in modules they moved to"),
    quote(T, "The other {earlier_unrun} earlier mutants were located"),
    quote(T, "the\ncomplete run above (each mutant's named tests) kills {c_rod_killed} of {c_rod_n}."),
]


# ----------------------------------------------------------------------------- more test set-ups
def _class_default(path: str, cls: str, attr: str):
    """The literal default of dataclass field ``attr`` of class ``cls`` in source file ``path``."""
    tree = ast.parse((ROOT / path).read_text(encoding="utf-8"))
    (c,) = [n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls]
    (a,) = [n for n in c.body if isinstance(n, ast.AnnAssign) and getattr(n.target, "id", "") == attr]
    return ast.literal_eval(a.value)


def _assigned_list(path: str, func: str, name: str) -> list:
    """The literal list assigned to ``name`` in function ``func`` of ``path``."""
    tree = ast.parse((ROOT / path).read_text(encoding="utf-8"))
    (fn,) = [f for f in tree.body if isinstance(f, ast.FunctionDef) and f.name == func]
    (a,) = [n for n in ast.walk(fn) if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") == name]
    return ast.literal_eval(a.value)


_QE, _POST = "tests/test_quantizer_edges.py", "tests/test_posterior_oracles.py"
_TD, _SOLVE = "tests/test_thermal_data_oracles.py", "tests/test_solve_tracking_oracles.py"
_EXACT = "test_known_sigma_posterior_is_the_exact_gaussian"
_FIVE = "test_known_sigma_posterior_moments_within_five_percent"
_STEP = "test_phase_changes_use_the_records_step_not_the_nominal_one"
_LIT = {  # key: (file, function, the pattern of the literal in its source)
    "or_edge_a": (_QE, "_edge_inputs", r"q\.maximum \+ ([\d.]+) \* s, q\.maximum"),
    "or_edge_b": (_QE, "_edge_inputs", r"q\.maximum \+ ([\d.]+) \* s, q\.minimum"),
    "or_prestress": ("tests/test_ferro90_prestress.py",
                     "test_90_kernel_matches_naive_with_tensile_prestress", r"prestress=([\d.e+]+)\)"),
    "or_lsq_n": ("tests/test_calibrate_oracles.py", "lsq", r"4 \* np\.pi, (\d+)\)"),
    "or_env_rate": ("tests/test_classical_oracles.py", "test_envelope_inverse_with_a_rate_and_a_centre",
                    r"rate=([\d.]+),"),
    "or_gh_order": (_SOLVE, "test_collocation_statistics_and_gradient_by_hand", r"order=(\d+),"),
    "or_rate_loose": (_SOLVE, "test_rate_bound_on_two_pieces_puts_the_optimum_on_the_bound_line",
                      r"rate_bound=([\d.]+) \* abs"),
    "or_post_se": (_POST, "check_gaussian", r"abs\(w\[:, k\]\.mean\(\)\) < (\d+) \* se_m"),
    "or_post_res_m": (_POST, _EXACT, r"resolution=\(([\d.]+),"),
    "or_post_res_v": (_POST, _EXACT, r"resolution=\([\d.]+, ([\d.]+)\)"),
    "or_post_slow_res": (_POST, _FIVE, r"resolution=\(([\d.]+),"),
    "or_post_slow_n": (_POST, _FIVE, r"known_sigma_run\((\d+),"),
    "or_preisach_tol": ("tests/test_preisach_oracles.py",
                        "test_known_weights_are_recovered_exactly_from_noise_free_data",
                        r"P0, abs=([\de.-]+)\)"),
    "or_thermal_dt": (_TD, _STEP, r"dt = ([\d.]+)\n"),
    "or_nominal_dt": (_TD, "nominal", r"dt=([\d.]+)\)"),
    "or_dt_matters": (_TD, _STEP, r"other - want\)\) > ([\de.-]+)"),
}


@group("testing_literals", slow=False, how="literals of the tests and code docs/testing.md describes")
def testing_literals() -> dict[str, float]:
    """Set-ups of the tests docs/testing.md's tables describe, and the code constants it cites."""
    out = {k: _in_test(*v) for k, v in _LIT.items()}
    # the hand-built posterior's noise variances: E sigma against sqrt(E sigma^2), by hand
    tree = ast.parse((ROOT / _POST).read_text(encoding="utf-8"))
    noise = "test_simulate_samples_noise_is_the_posterior_mean_standard_deviation"
    (fn,) = [f for f in tree.body if isinstance(f, ast.FunctionDef) and f.name == noise]
    (m,) = re.findall(r"s2 = np\.array\((\[[^\]]+\])\) \* ([\de.-]+)\s", ast.get_source_segment(
        (ROOT / _POST).read_text(encoding="utf-8"), fn))  # fmt: skip
    s2 = [v * float(m[1]) for v in ast.literal_eval(m[0])]
    out["or_sd_mean"] = sum(v**0.5 for v in s2) / len(s2)
    out["or_sd_rms"] = (sum(s2) / len(s2)) ** 0.5
    c1, c2 = _class_default("src/hemkit/controllers/adaptive.py", "AdaptiveController", "tracking_gains")
    sma = (ROOT / "src" / "hemkit" / "models" / "sma.py").read_text(encoding="utf-8")
    (ncomp,) = re.findall(r"\n    n_components = (\d+)\n", sma)
    cells = (ROOT / "src" / "hemkit" / "_kernels" / "cells.py").read_text(encoding="utf-8")
    (flush,) = re.findall(r"\nFLUSH = ([\de.+-]+)\n", cells)
    opt = (ROOT / "tests" / "test_optimal.py").read_text(encoding="utf-8")
    (order,) = re.findall(r'"order": (\d+)\}', opt)
    out.update({
        "or_lsq_p": len(_assigned_list("tests/test_calibrate_oracles.py", "lsq", "names")),
        "or_rate_above_pct": 100 * (out.pop("or_rate_loose") - 1.0),
        "ad_c1": c1, "ad_c2": c2, "sma_phases": int(ncomp) + 1, "flush": float(flush),
        "opt_old_order": int(order),
    })  # fmt: skip
    return {k: float(v) for k, v in out.items()}


for _k, _h in [
    *((k, f"a literal of {f}::{fn}") for k, (f, fn, _) in _LIT.items() if k != "or_rate_loose"),
    ("or_rate_above_pct", "the loose rate bound's margin above the free optimum's rate [%]"),
    ("or_sd_mean", "E sigma of the hand-built posterior's noise variances (the test's s2)"),
    ("or_sd_rms", "sqrt(E sigma^2) of the same"),
    ("or_lsq_p", "parameters of the least-squares oracle fit (its names list)"),
    ("ad_c1", "AdaptiveController.tracking_gains default c1"),
    ("ad_c2", "its default c2"),
    ("sma_phases", "phases of the SMA model: ShapeMemoryAlloy.n_components + 1 (austenite)"),
    ("flush", "hemkit._kernels.cells.FLUSH: magnitudes below it are flushed to 0"),
    ("opt_old_order", "the collocation order of tests/test_optimal.py's uncertain problem"),
]:
    number(_k, "testing_literals", _h)

QUOTES += [
    quote(T, "`test_quantizer_clamps_just_beyond_each_end` ({or_edge_a} and {or_edge_b} steps beyond each "
             "end;"),
    quote(T, "(athermal, sigma_0 = {or_prestress*1e-6} MPa,"),
    quote(T, "results are unchanged above {flush})"),
    quote(T, "swapped adaptive gains (c1 = {ad_c1}, c2 = {ad_c2} by default)"),
    quote(T, "symmetric {opt_old_order}-point rules"),
    quote(T, "`norm.ppf(0.975)`, {or_lsq_p} parameters on {or_lsq_n} samples (calibrate)"),
    quote(T, "envelope inverse with rate {or_env_rate};"),
    quote(T, "on the {or_gh_order}-point Gauss-Hermite rule"),
    quote(T, "two pieces with a rate bound {or_rate_above_pct} % above the free optimum's falling rate"),
    quote(T, "whitened moments within {or_post_se} batch-means standard errors, each check asserting the "
             "bias it can see ({or_post_res_m*100} % / {or_post_res_v*100} % of a mean / variance in the "
             "default run, "
             "{or_post_slow_res*100} % in the slow {or_post_slow_n}-sample test)"),
    quote(T, "(not sqrt(E sigma^2): {or_sd_mean} vs {or_sd_rms})"),
    quote(T, "a negative offset recovered to {or_preisach_tol} on the data's range"),
    quote(T, "({or_thermal_dt} s vs the nominal {or_nominal_dt} s, which differs by > {or_dt_matters})"),
    quote(T, "one step against the {sma_phases}-phase generator"),
]


@group("testing_posterior_draws", slow=True,
       how="tests/test_posterior_oracles.py's noise test's set-up, run: its noise values")  # fmt: skip
def testing_posterior_draws() -> dict[str, float]:
    """The number of noise values the chi^2 bound of the posterior noise oracle covers (its ``r.size``)."""
    import importlib
    import warnings

    import numpy as np

    sys.path.insert(0, str(ROOT))
    try:
        tp = importlib.import_module("tests.test_posterior_oracles")
    finally:
        sys.path.remove(str(ROOT))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        prob = tp.FitProblem(tp.Record(tp.FIELD, np.zeros(tp.N_OBS), timepts=tp.TIMES), tp.P180,
                             ["remanence_polarization"], **tp.OPTS)  # fmt: skip
        post = tp.hand_posterior(prob, tp.PR, np.full(len(tp.PR), 1e-6))
        clean = tp.simulate_samples(post, tp.T_NEW, tp.U_NEW, n_draws=10).draws
        noisy = tp.simulate_samples(post, tp.T_NEW, tp.U_NEW, n_draws=10, noise=True).draws
    return {"or_noise_values": float((noisy - clean).size)}


number("or_noise_values", "testing_posterior_draws", "noise values its chi^2 bound covers (draws x samples)")
QUOTES.append(quote(T, "within a two-sided chi^2 bound on {or_noise_values} values (posterior)"))
