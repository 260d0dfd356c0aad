"""hemkit command line: a thin layer over the public API.

Every user error (HemkitError, a file that cannot be read or written, not enough memory)
prints one line ``hemkit: error: ...`` to stderr and exits with status 2; Ctrl-C prints one
line and exits with status 130. Warnings print as one line ``hemkit: warning: ...`` each,
once per run. Outputs are all-or-nothing (see :mod:`hemkit.cli.runtime`).

Layout: one module per command group, each holding a ``_name(args)`` function and a
``_parser_name(sub)`` function that adds its parser:

- :mod:`.simulate` -- ``simulate``, ``invert`` (what they share with ``demo``: :mod:`.prepare`)
- :mod:`.demo` -- ``demo``; :mod:`.presets` -- ``presets``
- :mod:`.control` -- ``control``, ``optimize``
- :mod:`.calibrate` -- ``calibrate``
- :mod:`.compare` -- ``compare``
- :mod:`.reproduce` -- ``reproduce``

Shared options are defined once in :mod:`.options`, and every parser function registers its
command through :func:`.options.command` (the parser, the run flags, the handler); signals,
messages, staging/atomic outputs and progress live in :mod:`.runtime`. :func:`build_parser`
calls the parser functions of :data:`PARSERS` in order; a new subcommand appends its own
function. ``export-c`` keeps its options beside its handler in :mod:`hemkit.codegen.command`.
"""

from __future__ import annotations

import argparse
import re
import sys

from .. import __version__
from ..codegen import command as _export_c
from ..exceptions import HemkitError
from .calibrate import _parser_calibrate
from .compare import _parser_compare
from .control import _parser_control, _parser_optimize
from .demo import _parser_demo
from .options import command, memory_scope
from .presets import _parser_presets
from .reproduce import _parser_reproduce
from .runtime import (
    ACTIVE,
    PROGRESS_WORK,
    STATE,
    Terminated,
    checkpoint,
    clean,
    discard_all,
    install_signal_handlers,
    restore_signal_handlers,
    warnings_as_lines,
)
from .simulate import _parser_invert, _parser_simulate

__all__ = ["PARSERS", "PROGRESS_WORK", "build_parser", "checkpoint", "main"]

#: what argparse takes for a negative number (its default misses e-notation such as -1e6)
NEGATIVE_NUMBER = re.compile(
    r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$|^-(?:inf|infinity|nan)$", re.IGNORECASE
)

_clean = clean  # the name the tests and older callers use


def _parser_export_c(sub) -> None:
    """``export-c``: its options and handler live in hemkit.codegen.command, which imports no CLI."""
    with command(sub, "export-c", _export_c.run, help=_export_c.HELP, description=_export_c.DESCRIPTION) as p:
        _export_c.add_arguments(p)


PARSERS = [
    _parser_demo,
    _parser_simulate,
    _parser_invert,
    _parser_control,
    _parser_calibrate,
    _parser_optimize,
    _parser_compare,
    _parser_reproduce,
    _parser_presets,
    _parser_export_c,
]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for documentation and tests)."""
    ap = argparse.ArgumentParser(prog="hemkit", description="Homogenized Energy Model toolkit.")
    ap.add_argument("--version", action="version", version=f"hemkit {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    for add in PARSERS:
        add(sub)
    for p in (ap, *sub.choices.values()):  # '--offset -1e6': a number, not an option
        p._negative_number_matcher = NEGATIVE_NUMBER
    return ap


# ---------------------------------------------------------------------------- main
def main(argv=None) -> int:
    """Entry point of the ``hemkit`` command: 0 success, 2 user error, 130 interrupted (143 on SIGTERM)."""
    args = build_parser().parse_args(argv)
    old = install_signal_handlers()
    try:
        with warnings_as_lines(), memory_scope(args):
            code = args.func(args)
        checkpoint()
        return code
    except KeyboardInterrupt as exc:
        discard_all()
        term = isinstance(exc, Terminated) or STATE.get("signal") == "SIGTERM"
        what = "terminated (SIGTERM)" if term else "interrupted"
        if STATE.get("committed") and not ACTIVE:  # the signal was held during the final renames
            print(f"hemkit: {what} (the outputs had already been written)", file=sys.stderr)
        else:
            print(f"hemkit: {what}; partial outputs were removed", file=sys.stderr)
        return 143 if term else 130
    except (HemkitError, OSError, MemoryError, UnicodeDecodeError) as exc:
        discard_all()
        if isinstance(exc, MemoryError):
            msg = f"out of memory ({exc or 'allocation failed'}); use a smaller --grid or fewer samples"
        elif isinstance(exc, UnicodeDecodeError):
            msg = f"a file is not UTF-8 text ({exc.reason} at byte {exc.start})"
        elif isinstance(exc, OSError) and not isinstance(exc, HemkitError):
            where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            msg = f"{where}{exc.strerror or exc}"
        else:
            msg = str(exc)
        print(f"hemkit: error: {clean(msg)}", file=sys.stderr)
        return 2
    finally:
        restore_signal_handlers(old)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
