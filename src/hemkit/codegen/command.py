"""``hemkit export-c PRESET --out DIR``: write the C99 library of a table-driven model.

Follows the CLI's conventions: a user error raises HemkitError (the CLI prints one line and
exits 2), existing outputs are refused unless --overwrite (checked before anything is
built), every file is written atomically.
"""

from __future__ import annotations

import math

from ..exceptions import ParameterError

_STATES = ("poled", "poled_negative", "depoled", "ninety")


#: the ``export-c`` command's one-line help and description (hemkit.cli registers it)
HELP = "write a self-contained C99 library (forward step + compensator) for a preset"
DESCRIPTION = (
    "Generate <prefix>.h, <prefix>.c (the look-up table, weights and initial state "
    "as const arrays; libm only) and an example main.c for a table-driven 180- or 90-degree "
    "model: init/reset/step/invert_step on a state struct (docs/realtime.md). Existing files "
    "are never replaced unless --overwrite."
)


def add_arguments(p) -> None:
    """Add the ``export-c`` options to the parser ``p`` (the CLI adds the run flags and :func:`run`).

    The CLI registers the command (``hemkit.cli.options.command``), so that this module imports
    nothing of the CLI.
    """
    p.add_argument("preset", help="ferroelectric preset name (hemkit presets) or TOML parameter file")
    p.add_argument("--out", default="hemkit-c", help="output directory (default hemkit-c)")
    p.add_argument("--grid", type=int, help="N for an N x N grid (default: the preset's)")
    p.add_argument("--levels", type=int, help="quantized input levels (default: the preset's)")
    p.add_argument("--dt", type=float, default=1e-4, help="time step [s] (default 1e-4)")
    p.add_argument("--table", choices=("shifted", "naive"), default="shifted", help="table layout")
    p.add_argument("--rates", choices=("thermal", "activation", "athermal"), help="rate law")
    p.add_argument("--output", choices=("polarization", "strain"), help="output the compensator inverts")
    p.add_argument("--initial-state", dest="initial_state", choices=_STATES, default="depoled",
                   help="state loaded by init() (default depoled)")  # fmt: skip
    p.add_argument("--no-warm-start", dest="warm_start", action="store_false",
                   help="plain bisection (default: warm-started bracket)")  # fmt: skip
    p.add_argument("--band", choices=("auto", "on", "off"), default="auto",
                   help="180-degree active-band step (exact; default auto)")  # fmt: skip
    p.add_argument("--prefix", default="hem", help="C identifier prefix and file stem (default hem)")


def run(args) -> int:
    """Build the model and compensator, write the C files; 0 on success."""
    from pathlib import Path

    from . import export_c, generate_c, generated_files

    folder = Path(args.out)
    names = generated_files(args.prefix) if args.prefix.isidentifier() else ()
    if not args.overwrite:  # refuse before building anything
        for name in names:
            if (folder / name).exists():
                raise ParameterError(f"{folder / name} already exists; pass --overwrite to replace it")
    comp, description = _compensator(args)
    gen = generate_c(comp, prefix=args.prefix, description=description)
    paths = export_c(comp, folder, prefix=args.prefix, overwrite=args.overwrite, description=description)
    if not args.quiet:
        print(f"wrote {', '.join(str(p) for p in paths)} ({gen.table_bytes:,} B const data, "
              f"state struct ~{gen.state_bytes:,} B)")  # fmt: skip
    return 0


def _compensator(args):
    from .. import load_preset
    from ..inverse import InverseCompensator
    from ..models.registry import model_class
    from ..params import GridParams
    from ..tables import QuantizedInputs

    preset = load_preset(args.preset)
    cls = model_class(preset.kind)  # ask the model class, not its kind string
    if cls.control_input != "field" or args.table not in cls.table_layouts:
        raise ParameterError(
            f"export-c needs a ferroelectric preset (180 or 90 degree), got kind {preset.kind!r}"
        )
    if args.dt is None or not math.isfinite(args.dt) or args.dt <= 0:
        raise ParameterError(f"--dt must be a finite number > 0, got {args.dt}")
    if args.grid is not None and args.grid < 2:
        raise ParameterError(f"--grid must be an integer >= 2, got {args.grid}")
    q = preset.input
    levels = args.levels if args.levels is not None else q.n_levels
    if levels < 2:
        raise ParameterError(f"--levels must be an integer >= 2, got {levels}")
    opts = {"dt": args.dt, "table": args.table,
            "input_set": QuantizedInputs(q.field_min, q.field_max, levels)}  # fmt: skip
    if args.grid is not None:
        opts["grid"] = GridParams(args.grid, args.grid)
    if args.rates:
        opts["rates"] = args.rates
    model = cls.from_preset(preset, **opts)
    model.table = model.table.with_band(args.band)
    if args.initial_state not in cls.initial_state_names():  # 'ninety' on a 180-degree preset
        raise ParameterError("--initial-state ninety is 90-degree only")
    comp = InverseCompensator(model, initial_state=args.initial_state, output=args.output,
                              warm_start=args.warm_start)  # fmt: skip
    ni, nc = model.weights.shape
    description = (f"{type(model).__name__} preset {getattr(preset, 'name', args.preset)}, "
                   f"{ni}x{nc} grid, {args.table} table of {levels} levels on [{q.field_min:g}, "
                   f"{q.field_max:g}] V/m, dt = {args.dt:g} s, {model.rates} rates, band "
                   f"{'on' if model.table.uses_band else 'off'}")  # fmt: skip
    return comp, description
