"""``hemkit control`` (closed loop from a spec) and ``hemkit optimize`` (optimal tracking)."""

from __future__ import annotations

import time
import warnings
from pathlib import Path

from ..exceptions import ParameterError
from .options import GRID_HELP, command
from .runtime import progress_bar, savefig, say, spinner, writes_folder

#: ``hemkit control`` and ``hemkit optimize``: one-line helps (``hemkit --help``) and description
CONTROL_HELP = "closed-loop sliding mode control of the PZT rod from a TOML spec; write CSV"
CONTROL_DESCRIPTION = (
    "Run the sampled-data closed loop (seed Ch. 4) described by a TOML spec with "
    "[plant], [inverse], [controller], [loop], [reference] sections (docs/control.md); without a "
    "spec, the seed's sec. 4.4 case 1. Writes control.csv (and .mat, PNG)."
)
OPTIMIZE_HELP = "solve an optimal tracking problem (seed ch. 6) from a TOML spec"


def _check_text(path) -> None:
    """Refuse a spec that is not UTF-8 text, naming the file (TOML is UTF-8)."""
    try:
        Path(path).read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{path}: not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
    except OSError:
        pass  # reported by the reader with its own message


def _resolve_spec_paths(spec: dict, folder: Path) -> None:
    """Make relative file paths in a spec relative to the spec's folder, not the current one."""
    ref = spec.get("reference")
    if isinstance(ref, dict) and isinstance(ref.get("path"), str) and not Path(ref["path"]).is_absolute():
        ref["path"] = str(folder / ref["path"])
    plant = spec.get("plant")
    for key in ("model", "preset"):  # `preset` is the old name of `model`
        name = plant.get(key) if isinstance(plant, dict) else None
        if isinstance(name, str) and name.endswith(".toml") and not Path(name).is_absolute():
            plant[key] = str(folder / name)


def _control_names(args) -> list[str]:
    """Every file control writes with these options (checked before the loop runs)."""
    names = ["control.csv"] + (["control.mat"] if args.mat else [])
    if args.plot:
        names += ["control_tracking.png", "control_inversion_error.png", "control_field.png"]
    return names


@writes_folder(_control_names)
def _control(args, out: Path) -> int:
    """Closed loop from a TOML spec (``hemkit control spec.toml``); see docs/control.md."""
    from ..exceptions import HemkitWarning
    from ..io import read_signal
    from ..loop import load_control_spec, simulate_from_spec

    if args.spec:
        _check_text(args.spec)
    spec = load_control_spec(args.spec) if args.spec else {}
    if args.spec:
        _resolve_spec_paths(spec, Path(args.spec).parent)
    if args.grid is not None:
        spec.setdefault("plant", {})["grid"] = args.grid
    if args.plant is not None:  # overrides [plant] kind (the choices are checked by argparse)
        spec.setdefault("plant", {})["kind"] = args.plant
    ref = None
    if args.reference:
        d = read_signal(args.reference, ("t", "y"))
        ref = (d["t"], d["y"])
    t0 = time.perf_counter()
    with spinner("closed loop ...", quiet=args.quiet), warnings.catch_warnings():
        warnings.filterwarnings("ignore", "closed loop: the inverse saturated", HemkitWarning)  # said below
        resp = simulate_from_spec(spec, ref)
    elapsed = time.perf_counter() - t0
    resp.to_csv(out / "control.csv")
    if args.mat:
        resp.to_mat(out / "control.mat")
    if args.plot:
        from ..plot import plot_closed_loop_field, plot_inversion_error, plot_tracking

        case = [("closed loop", resp)]
        savefig(plot_tracking(case), out / "control_tracking.png")
        savefig(plot_inversion_error(case), out / "control_inversion_error.png")
        savefig(plot_closed_loop_field(case), out / "control_field.png")
    ch = resp.chatter()
    it = resp.iteration_stats()
    say(args, f"{resp.controller}: {resp.timepts.size} steps, control every {resp.control_every}, "
               f"{resp.coupling} coupling ({resp.method}), {resp.engine} engine, "
               f"{elapsed:.2f} s")  # fmt: skip
    say(args, f"max |e| = {resp.max_abs_inversion_error:.4g} (b max|e| = {resp.max_abs_be:.4g} 1/s); "
               f"rms tracking error {ch['rms_tracking_error']:.4g}, "
               f"max {ch['max_tracking_error']:.4g}")  # fmt: skip
    say(args, f"field TV {ch['field_total_variation'] / 1e6:.4g} MV/m, {ch['field_reversals_per_s']:.1f} "
               f"reversals/s; iterations mean {it['mean']:.2f} max {it['max']}; {it['cycled']} updates "
               f"without a fixed point (cycled, expected for the sign law), "
               f"{it['max_iter']} hit max_iter")  # fmt: skip
    if resp.n_infeasible:
        say(args, f"reference NOT tracked where out of reach: {resp.saturation_summary()}")
    say(args, f"wrote {Path(args.out) / 'control.csv'}")
    return 0


@writes_folder("optimal_control.csv", "summary.json", "optimal_control.png")
def _optimize(args, out: Path) -> int:
    """``hemkit optimize``: an optimal tracking problem from a TOML spec."""
    import json
    import tomllib

    from ..controllers.optimal import problem_from_spec, solve_tracking
    from ..plot import plot_uncertain_tracking

    path = Path(args.spec)
    if not path.is_file():
        raise ParameterError(f"no spec file {path}")
    _check_text(path)
    try:
        spec = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: malformed TOML: {exc}") from None
    problem, options = problem_from_spec(spec, executor="serial" if args.serial else None)
    label = "solving the optimal tracking problem"
    with progress_bar(label, quiet=args.quiet, total=options.get("maxiter", 200)) as update:
        res = solve_tracking(problem, **options, progress=lambda k, cost: update(
            k, description=f"{label}: iteration {k}, J = {cost:.4e}"))
    res.to_csv(out / "optimal_control.csv")
    (out / "summary.json").write_text(json.dumps(res.summary(), indent=2), encoding="utf-8")
    fig = plot_uncertain_tracking([[(f"{path.stem}: J = {res.value:.3e}", res)]])
    savefig(fig, out / "optimal_control.png")
    say(args, f"J = {res.value:.4e} (start {res.initial_value:.4e}), {res.n_iterations} iterations, "
               f"{res.seconds:.1f} s, {res.message}; wrote {args.out}/optimal_control.csv, summary.json, "
               "optimal_control.png")  # fmt: skip
    return 0


def _parser_control(sub) -> None:
    with command(sub, "control", _control, help=CONTROL_HELP, description=CONTROL_DESCRIPTION) as ctl:
        ctl.add_argument("spec", nargs="?", help="TOML controller/loop specification")
        ctl.add_argument("--reference", help="reference CSV with columns t,y (overrides [reference])")
        ctl.add_argument("--grid", type=int, default=None, help=GRID_HELP)
        ctl.add_argument("--plant", choices=("lumped", "distributed"), default=None,
                         help="the rod (4.3) or the reduced distributed rod (overrides [plant] kind; "
                         "docs/distributed-plant.md)")  # fmt: skip
        ctl.add_argument("--out", default="hemkit-control", help="output directory (default: hemkit-control)")
        ctl.add_argument("--mat", action="store_true", help="also write control.mat")
        ctl.add_argument("--plot", action="store_true", help="also write tracking/error/field PNGs")


def _parser_optimize(sub) -> None:
    with command(sub, "optimize", _optimize, help=OPTIMIZE_HELP) as opt:
        opt.add_argument("spec", help="TOML problem spec (docs/optimal-control.md)")
        opt.add_argument("--out", default="hemkit-optimize", help="output directory")
        opt.add_argument("--serial", action="store_true", help="no thread pool for the collocation runs")
