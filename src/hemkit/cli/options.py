"""Options shared by several commands, defined once (choices, defaults, common flags)."""

from __future__ import annotations

import contextlib
import math

from ..exceptions import ParameterError


# ---------------------------------------------------------------------------- options
def finite(name, value, *, positive=False):
    """``value`` if it is None or finite (and > 0 with ``positive``); else a ParameterError."""
    if value is None:
        return None
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be a finite number, got {value}")
    if positive and value <= 0:
        raise ParameterError(f"{name} must be > 0, got {value:g}")
    return value


def parse_skip(text: str):
    """``--skip``: 'auto' or a number of leading settling rows (ParameterError otherwise)."""
    skip = text.strip()
    if skip == "auto":
        return skip
    try:
        return int(skip)
    except ValueError:
        raise ParameterError(f"--skip takes a number of rows or 'auto', got {text!r}") from None


def charge_scales(args, *, ferroelectric: bool = True) -> tuple[float, float]:
    """(input scale, output scale) of ``--thickness``/``--area``: volts -> V/m, coulombs -> C/m^2.

    Both or neither must be given, both > 0, and only for a ferroelectric model; (1, 1) without.
    """
    if args.thickness is None and args.area is None:
        return 1.0, 1.0
    if args.thickness is None or args.area is None or not ferroelectric:
        raise ParameterError("charge-voltage data need both --thickness [m] and --area [m^2] (ferroelectric)")
    if args.thickness <= 0 or args.area <= 0:
        raise ParameterError("--thickness and --area must be > 0")
    return 1.0 / args.thickness, 1.0 / args.area


def memory_scope(args):
    """The memory check as the user asked (--no-memory-check disables it for this run)."""
    from .. import _memory

    return (
        _memory.allow_large_allocations()
        if getattr(args, "no_memory_check", False)
        else contextlib.nullcontext()
    )


SIGNALS = ("sine", "triangle", "minor-loops", "creep")
#: rate laws (hemkit.rates.RATE_LAWS) and methods (hemkit.models.base.METHODS) as constants, so
#: that building the parser imports no numerical code; tests/test_cli.py checks they agree
RATES = ("thermal", "activation", "activation_quadratic", "athermal")
INITIAL_STATES = (
    "poled",
    "poled_negative",
    "depoled",
    "ninety",
    "austenite",
    "martensite_plus",
    "martensite_minus",
    "martensite_twinned",
)
METHODS = ("implicit_euler", "bdf2", "bdf2_restart", "slow_input")
#: the --grid help of every command (the default quadrature rule, gauss4, needs a multiple of 4)
GRID_HELP = (
    "N for an N x N grid; a multiple of 4 (4, 8, ...) for the default gauss4 rule (default: the preset's)"
)
#: the one way every command names its model: --model NAME (a preset name or a TOML file);
#: simulate/invert also take it as the first positional argument, --preset is an alias
MODEL_HELP = "model: a preset name (hemkit presets) or a TOML parameter file"
#: default --dt [s] of built-in signals
DEFAULT_DT = 1e-3
#: an input beyond this multiple of the preset's calibrated range draws a warning
FAR_OUTSIDE = 2.0

# ---------------------------------------------------------------------------- parser
OUT_POLICY = (
    "Outputs appear only when the run succeeded (written to temporary files in --out, then renamed); "
    "existing files are never replaced unless --overwrite."
)


@contextlib.contextmanager
def command(sub, name: str, func, *, help: str, description: str | None = None, run_flags: bool = True):
    """Register the subcommand ``name``, run by ``func(args)``; the ``with`` block adds its options.

    The one registration every command module uses: ``sub.add_parser(name, help=...,
    description=...)``, then the block's own options, then (with ``run_flags``) the run flags
    every writing command ends with (:func:`add_run_flags`), and ``func`` as the handler.
    ``run_flags=False`` where the block adds them itself (:func:`add_model_args`) or the command
    writes nothing.

    Examples
    --------
    >>> import argparse
    >>> sub = argparse.ArgumentParser(prog="hemkit").add_subparsers()
    >>> with command(sub, "hello", len, help="say hello") as p:
    ...     _ = p.add_argument("--out", default="hemkit-hello")
    >>> args = p.parse_args(["--quiet"])
    >>> args.out, args.quiet, args.overwrite, args.func is len
    ('hemkit-hello', True, False, True)
    """
    p = sub.add_parser(name, help=help, description=description)
    yield p
    if run_flags:
        add_run_flags(p)
    p.set_defaults(func=func)


def add_run_flags(p, *, memory: bool = True) -> None:
    """--overwrite, --quiet and (with ``memory``) --no-memory-check."""
    p.add_argument("--overwrite", action="store_true", help="replace existing output files")
    if memory:
        p.add_argument(
            "--no-memory-check",
            action="store_true",
            help="run even if the memory estimate exceeds the available memory (experts)",
        )
    p.add_argument("--quiet", action="store_true", help="print nothing on success")


def add_charge_args(p) -> None:
    """--thickness and --area of charge-voltage records (see :func:`charge_scales`)."""
    p.add_argument("--thickness", type=float, help="sample thickness [m]: inputs are volts")
    p.add_argument("--area", type=float, help="electrode area [m^2]: outputs are coulombs")


def add_model_args(p, need_input: bool = True) -> None:
    """The model, input-signal and output options of simulate/invert."""
    p.add_argument("preset", nargs="?", default=None, help=f"{MODEL_HELP} (or --model NAME)")
    p.add_argument("--model", "--preset", dest="model", default=None, help="the same as MODEL")
    src = p.add_mutually_exclusive_group()
    if need_input:
        src.add_argument(
            "--input",
            help="input CSV (columns t,u or t,stress,temperature; the names "
            "hemkit writes, time_s,field_V_per_m,..., are accepted too) or .mat file",
        )
    src.add_argument(
        "--signal",
        choices=SIGNALS,
        default=None,
        help="built-in input signal: %(choices)s (default sine; minor-loops and creep are "
        "fixed sequences that ignore --duration/--frequency)",
    )
    p.add_argument("--amplitude", type=float, help="signal amplitude [V/m or K] (default 2e6; SMA 50)")
    p.add_argument("--offset", type=float, help="signal offset [V/m or K] (default 0; SMA 340)")
    p.add_argument("--frequency", type=float, default=None, help="signal frequency [Hz] (default 1)")
    p.add_argument("--duration", type=float, default=None, help="signal duration [s] (default 2)")
    p.add_argument("--dt", type=float, default=None, help=f"time step [s] (default {DEFAULT_DT:g})")
    p.add_argument("--stress", type=float, help="constant stress [Pa] (SMA)")
    p.add_argument("--grid", type=int, help=GRID_HELP)
    p.add_argument(
        "--rates",
        choices=RATES,
        help="rate law: %(choices)s (default: the preset's; "
        "90-degree: activation/athermal; SMA: thermal/athermal)",
    )
    p.add_argument(
        "--initial-state",
        default=None,
        choices=INITIAL_STATES,
        help="initial state: %(choices)s (default: the model's first, 'poled' for ferroelectric "
        "models and 'austenite' for SMA; 'ninety' is 90-degree only)",
    )
    p.add_argument("--out", default="hemkit-out", help="output directory (default hemkit-out)")
    p.add_argument("--mat", action="store_true", help="also write a MATLAB .mat file")
    p.add_argument("--plot", action="store_true", help="also write PNG figures")
    add_run_flags(p)
