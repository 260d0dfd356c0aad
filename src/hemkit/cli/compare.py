"""``hemkit compare``: HEM, PI, GPI and Preisach fitted to the same records."""

from __future__ import annotations

import math
from pathlib import Path

from ..exceptions import ParameterError
from .options import add_charge_args, charge_scales, command, parse_skip
from .runtime import say, writes_folder

#: ``hemkit compare``: the one-line help (``hemkit --help``) and the description of its --help
HELP = "fit HEM, PI, GPI, Preisach (and on DATA Bouc-Wen) to the same records; write a report"
DESCRIPTION = (
    "Without DATA: the synthetic worlds study. With DATA: every model fitted to the "
    "first record and scored on all of them (the others and --held-out files are held out)."
)


def _compare_data(args, out: Path) -> int:
    """``hemkit compare DATA...``: the five models on the user's records (first trains)."""
    from ..calibrate import read_record
    from ..classical.own_data import compare_records

    in_scale, out_scale = charge_scales(args)
    skip = parse_skip(args.skip)
    paths = list(args.data) + list(args.held_out or [])
    records = [
        read_record(p, inputs=(args.inputs,), outputs=(args.outputs,), time=args.time, input_scale=in_scale,
                    output_scale=out_scale, skip=skip)  # fmt: skip
        for p in paths
    ]
    if len({r.name for r in records}) != len(records):
        records = [r.replace(name=f"{r.name}_{k}") for k, r in enumerate(records)]
    if len(args.data) > 1:
        say(args, f"training on {records[0].name}; the other records are held out")
    progress = None if args.quiet else (lambda i, n, label: print(f"[{i + 1}/{n}] fitting {label}"))
    result = compare_records(records, preset=args.model, grid=args.grid, progress=progress)
    table = result.table()
    start = result.models["HEM"].initial_states[records[0].name]
    (out / "report.md").write_text(
        "# hemkit compare on measured records\n\n"
        f"Training record: {records[0].name}; held out: {', '.join(r.name for r in records[1:]) or 'none'}. "
        "Residual: data - (model + one offset per record; refitted on held-out records), RMS in % of "
        "the record's loop height. HEM: athermal slow-input, "
        f"{args.grid}x{args.grid}, start state fitted ({start}); "
        "Preisach and Bouc-Wen start demagnetized, PI/GPI virgin.\n\n" + table + "\n",
        encoding="utf-8",
    )
    with open(out / "scores.csv", "w", encoding="utf-8") as fh:
        fh.write("model,parameters,fit_seconds," + ",".join(result.records) + "\n")
        for m in result.n_parameters:
            cells = ",".join(f"{result.rms_percent[(m, r)]:.6g}" for r in result.records)
            fh.write(f"{m},{result.n_parameters[m]},{result.seconds[m]:.3f},{cells}\n")
    say(args, table)
    say(args, f"wrote {Path(args.out) / 'report.md'} and scores.csv")
    return 0


@writes_folder("report.md", "scores.csv", "compare_*.png")
def _compare(args, out: Path) -> int:
    """``hemkit compare``: HEM, PI, GPI and Preisach fitted to the same records."""
    from ..reproduce.baselines import compare, write_report

    if args.data or args.held_out:
        if not args.data:
            raise ParameterError("--held-out needs a training record: hemkit compare TRAIN --held-out ...")
        return _compare_data(args, out)

    if args.seeds is not None and args.seeds < 1:
        raise ParameterError(f"--seeds must be >= 1, got {args.seeds}")
    if not math.isfinite(args.relaxation_time) or args.relaxation_time <= 0:
        raise ParameterError(f"--relaxation-time must be > 0, got {args.relaxation_time}")
    seeds = None if args.seeds is None else list(range(args.seeds))
    progress = None if args.quiet else (lambda i, n, label: print(f"[{i + 1}/{n}] fitting on {label}"))
    result = compare(fast=args.fast, seeds=seeds, relaxation_time=args.relaxation_time, progress=progress)
    report = write_report(result, out)
    for sentence in result.sentences():
        say(args, sentence)
    say(args, f"wrote {Path(args.out) / report.name}, scores.csv and figures ({result.seconds:.1f} s)")
    return 0


def _parser_compare(sub) -> None:
    with command(sub, "compare", _compare, help=HELP, description=DESCRIPTION) as cmp_:
        cmp_.add_argument("data", nargs="*", help="measured CSV/.mat records (the first one trains)")
        cmp_.add_argument("--held-out", action="append", help="record scored only (repeatable)")
        cmp_.add_argument("--model", default="pzt_180deg_smith2005", help="HEM start preset (DATA mode)")
        cmp_.add_argument("--grid", type=int, default=32, help="HEM grid N x N (DATA mode, default 32)")
        cmp_.add_argument("--inputs", default="u", help="input column (default u)")
        cmp_.add_argument("--outputs", default="y", help="measured polarization/charge column (default y)")
        cmp_.add_argument("--time", default="t", help="time column (default t; may be absent)")
        add_charge_args(cmp_)
        cmp_.add_argument("--skip", default="auto", help="leading settling rows to drop (default auto)")
        cmp_.add_argument("--out", default="hemkit-compare", help="output directory (default hemkit-compare)")
        cmp_.add_argument("--fast", action="store_true", help="coarse grids, short records (seconds)")
        cmp_.add_argument("--seeds", type=int, default=None, help="noise seeds (default 2 fast, 3 full)")
        cmp_.add_argument("--relaxation-time", type=float, default=7.0,
                          help="relaxation time tau [s] of the true HEM (default 7)")  # fmt: skip
