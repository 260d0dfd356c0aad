"""hemkit command line: a thin layer over the public API.

Every user error (HemkitError, a file that cannot be read or written, not enough memory)
prints one line ``hemkit: error: ...`` to stderr and exits with status 2; Ctrl-C prints one
line and exits with status 130. Warnings print as one line ``hemkit: warning: ...`` each,
once per run. Outputs are all-or-nothing (see :mod:`hemkit.cli.runtime`).

Layout: one module per command group, each holding a ``_name(args)`` function and a
``_parser_name(sub)`` function that adds its parser:

- :mod:`.simulate` -- ``demo``, ``simulate``, ``invert``, ``presets``
- :mod:`.control` -- ``control``, ``optimize``
- :mod:`.calibrate` -- ``calibrate``
- :mod:`.compare` -- ``compare``
- :mod:`.reproduce` -- ``reproduce``

Shared options are defined once in :mod:`.options`; signals, messages, staging/atomic
outputs and progress live in :mod:`.runtime`. :func:`build_parser` calls the parser
functions of :data:`PARSERS` in order; a new subcommand appends its own function.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from .. import __version__
from ..exceptions import HemkitError
from .calibrate import _parser_calibrate
from .compare import _parser_compare
from .control import _parser_control, _parser_optimize
from .options import memory_scope
from .reproduce import _parser_reproduce
from .runtime import (
    ACTIVE,
    PROGRESS_WORK,
    STATE,
    _on_signal,
    checkpoint,
    clean,
    discard_all,
    warnings_as_lines,
)
from .simulate import _parser_demo, _parser_invert, _parser_presets, _parser_simulate

__all__ = ["PARSERS", "PROGRESS_WORK", "build_parser", "checkpoint", "main"]

_clean = clean  # the name the tests and older callers use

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
]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for documentation and tests)."""
    ap = argparse.ArgumentParser(prog="hemkit", description="Homogenized Energy Model toolkit.")
    ap.add_argument("--version", action="version", version=f"hemkit {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    for add in PARSERS:
        add(sub)
    return ap


# ---------------------------------------------------------------------------- main
def main(argv=None) -> int:
    """Entry point of the ``hemkit`` command: 0 success, 2 user error, 130 interrupted."""
    args = build_parser().parse_args(argv)
    main_thread = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, _on_signal) if main_thread else None
    STATE.update({"pending": False, "raise": True, "committed": False})
    try:
        with warnings_as_lines(), memory_scope(args):
            code = args.func(args)
        checkpoint()
        return code
    except KeyboardInterrupt:
        discard_all()
        if STATE.get("committed") and not ACTIVE:  # Ctrl-C held during the final renames
            print("hemkit: interrupted (the outputs had already been written)", file=sys.stderr)
        else:
            print("hemkit: interrupted; partial outputs were removed", file=sys.stderr)
        return 130
    except (HemkitError, OSError, MemoryError) as exc:
        discard_all()
        if isinstance(exc, MemoryError):
            msg = f"out of memory ({exc or 'allocation failed'}); use a smaller --grid or fewer samples"
        elif isinstance(exc, OSError) and not isinstance(exc, HemkitError):
            where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            msg = f"{where}{exc.strerror or exc}"
        else:
            msg = str(exc)
        print(f"hemkit: error: {clean(msg)}", file=sys.stderr)
        return 2
    finally:
        STATE["raise"] = False  # from here a Ctrl-C is only recorded: the outputs are complete
        if main_thread and old is not None:
            signal.signal(signal.SIGINT, old)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
