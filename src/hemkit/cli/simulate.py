"""``hemkit simulate`` and ``invert``: one model on one input (forward or inverse)."""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

from ..exceptions import ParameterError

if TYPE_CHECKING:
    pass
from .options import (
    METHODS,
    OUT_POLICY,
    add_model_args,
    command,
)
from .prepare import (
    _cells,
    _check_input_range,
    _check_outputs,
    _cls,
    _join,
    _prepare,
    _simulate_chunked,
    _stress_temperature,
)
from .runtime import checkpoint, chunks, savefig, say, warn

#: ``hemkit simulate`` and ``hemkit invert``: one-line helps (``hemkit --help``) and descriptions
SIMULATE_HELP = "run a model on an input signal; write CSV (and .mat, PNG)"
SIMULATE_DESCRIPTION = "Run a model on --input FILE or a built-in --signal. " + OUT_POLICY
INVERT_HELP = "inverse compensator on a target signal; write CSV with flags"
INVERT_DESCRIPTION = (
    "Find the inputs that make the model track a target. The target is --target "
    "(CSV t,y; or a simulate.csv, whose output column is read), or the forward output of --input / "
    "--signal (not both). Writes invert.csv with the inputs, achieved outputs, forward calls and "
    "the infeasible/nonmonotone/exact flags. The time step is --dt, or the file's step. "
    "The default 90-degree signal is a sine in [0, 2] MV/m (the strain inverse searches E >= 0). "
    + OUT_POLICY
)


# ---------------------------------------------------------------------------- simulate
def _stage_csv_mat(args, staged, resp, stem: str, /, **arrays) -> None:
    """Stage ``stem.csv`` (``resp.to_csv``) and, with --mat, ``stem.mat`` of ``t`` and ``arrays``."""
    checkpoint()
    resp.to_csv(staged.stage(f"{stem}.csv"))
    if args.mat:
        from ..io import write_mat

        write_mat(staged.stage(f"{stem}.mat"), t=resp.timepts, **arrays)


def _simulate(args) -> int:
    names = ["simulate.csv"] + (["simulate.mat"] if args.mat else [])
    names += ["simulate_loop.png", "simulate_timeseries.png"] if args.plot else []
    preset, model, t, u, _, outputs = _prepare(args, "simulate", names)
    resp = _simulate_chunked(model, t, u, args.initial_state, args.quiet)
    _check_input_range(preset, u)
    _check_outputs(t, resp.outputs, "outputs", resp.output_names)

    # the columns HysteresisResponse.to_csv writes
    _stage_csv_mat(args, outputs, resp, "simulate", inputs=resp.inputs, outputs=resp.outputs,
                   output_names=list(resp.output_names))  # fmt: skip
    if args.plot:
        from ..plot import plot_loops, plot_timeseries

        fig = plot_loops(resp)  # every output against every varying input, labels from the result
        savefig(fig, outputs.stage("simulate_loop.png"))
        savefig(plot_timeseries(resp), outputs.stage("simulate_timeseries.png"))
    written = outputs.commit()
    say(args, model.describe())
    say(args, f"simulated {t.size} samples; wrote " + ", ".join(str(w) for w in written))
    return 0


def _parser_simulate(sub) -> None:
    # run_flags=False: add_model_args adds them, before the command's own options
    with command(sub, "simulate", _simulate, help=SIMULATE_HELP, description=SIMULATE_DESCRIPTION,
                 run_flags=False) as sim:  # fmt: skip
        add_model_args(sim)
        sim.add_argument(
            "--table",
            choices=("naive", "shifted", "interleaved"),
            help="use a look-up table (the time step is --dt, or the input file's step)",
        )
        sim.add_argument(
            "--method",
            choices=METHODS,
            help="time integration (default implicit_euler; bdf2: variable-step BDF2; bdf2_restart: BDF2 "
            "with an implicit-Euler restart where a cell's slope jumps, 180-degree; slow_input: the "
            "athermal slow-input rule, 180-degree with --rates athermal)",
        )


# ---------------------------------------------------------------------------- invert
def _invert(args) -> int:
    import numpy as np

    from ..exceptions import HemkitWarning
    from ..inverse import invert

    names = ["invert.csv"] + (["invert.mat"] if args.mat else []) + (["invert.png"] if args.plot else [])
    preset, model, t, u, y, outputs = _prepare(args, "invert", names)
    sma = _stress_temperature(preset)
    if y is None:  # the target is the forward output of --input / --signal
        ref = _simulate_chunked(model, t, u, args.initial_state, True)
        _check_input_range(preset, u)
        _check_outputs(t, ref.outputs, "forward outputs", ref.output_names)
        names = _cls(preset).output_names  # the inverse's default output is the last
        y = getattr(ref, names[-1] if (sma or not args.output) else args.output)
    kw = {"initial_state": args.initial_state, "warm_start": args.warm_start}
    if args.output:
        kw["output"] = args.output
    if sma:
        if args.stress is None:
            raise ParameterError("the SMA temperature inverse needs --stress PA")
        kw["stress"] = args.stress
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        resp = _invert_chunked(invert, model, t, y, kw, args.quiet)
    # The chunks each warn about their own infeasible steps: report the run's totals once.
    n_inf, n_non = int(resp.infeasible.sum()), int(resp.nonmonotone.sum())
    for w in caught:
        text = str(w.message)
        if issubclass(w.category, HemkitWarning) and ("infeasible" in text or "non-monotone" in text):
            continue
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    if n_inf:
        warn(
            f"{n_inf} of {t.size - 1} target(s) were infeasible at their step (outside what any input "
            "level can produce); the saturating input was used (column 'infeasible' of invert.csv)"
        )
    if n_non:
        warn(
            f"{n_non} of {t.size - 1} step(s) met a non-monotone bracket; the best input evaluated was "
            "used (column 'nonmonotone' of invert.csv)"
        )
    _check_outputs(t, np.vstack([resp.inputs, resp.outputs]), "inverse inputs/outputs")
    # InverseResponse.to_csv: time, target, input, output, flags
    _stage_csv_mat(args, outputs, resp, "invert", targets=resp.targets, inputs=resp.inputs,
                   outputs=resp.outputs, infeasible=resp.infeasible.astype(np.uint8))  # fmt: skip
    if args.plot:
        from ..plot import plot_inverse

        savefig(plot_inverse(resp), outputs.stage("invert.png"))
    written = outputs.commit()
    worst = float(np.abs(resp.residuals[1:]).max())
    say(
        args,
        f"inverted {t.size - 1} steps: max |residual| {worst:.3e}, "
        f"{resp.mean_forward_calls:.2f} evaluations per step (worst case "
        f"{resp.worst_case_calls}), {n_inf} infeasible, {n_non} non-monotone",
    )
    say(args, "wrote " + ", ".join(str(w) for w in written))
    return 0


def _invert_chunked(invert, model, t, y, kw, quiet):
    """``invert`` in chunks continuing from each final state.

    The target at a chunk joint is the previous chunk's last sample, so every target is
    inverted once.
    """
    work = t.size * _cells(model) * 8
    parts = []
    kw = dict(kw)
    state = kw.pop("initial_state")
    for a, b in chunks(t.size, quiet, work, "inverting"):
        r = invert(model, t[a : b + 1], y[a : b + 1], initial_state=state, **kw)
        parts.append(r)
        state = r.final_state
    if len(parts) == 1:
        return parts[0]
    names = (
        "timepts",
        "targets",
        "inputs",
        "outputs",
        "forward_calls",
        "infeasible",
        "nonmonotone",
        "exact",
        "levels",
    )
    return _join(parts, names)


def _parser_invert(sub) -> None:
    # run_flags=False: add_model_args adds them, before the command's own options
    with command(sub, "invert", _invert, help=INVERT_HELP, description=INVERT_DESCRIPTION,
                 run_flags=False) as inv:  # fmt: skip
        add_model_args(inv)
        inv.add_argument(
            "--target", help="target CSV with columns t,y (else: the forward output of --signal)"
        )
        inv.add_argument("--output", choices=("polarization", "strain"), help="output to track")
        inv.add_argument(
            "--warm-start", action="store_true", help="warm-started bisection"
        )
        inv.add_argument("--table", choices=("naive", "shifted"), help="table layout (default shifted)")
