"""``hemkit compare``: HEM, PI, GPI and Preisach fitted to the same records."""

from __future__ import annotations

import math
from pathlib import Path

from ..exceptions import ParameterError
from .options import add_run_flags
from .runtime import say, writes_folder


@writes_folder("report.md", "scores.csv", "compare_*.png")
def _compare(args, out: Path) -> int:
    """``hemkit compare``: HEM, PI, GPI and Preisach fitted to the same records."""
    from ..classical.compare import compare, write_report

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
    cmp_ = sub.add_parser("compare", help="fit HEM, PI, GPI and Preisach to the same records; write a report")
    cmp_.add_argument("--out", default="hemkit-compare", help="output directory (default hemkit-compare)")
    cmp_.add_argument("--fast", action="store_true", help="coarse grids, short records (seconds)")
    cmp_.add_argument("--seeds", type=int, default=None, help="noise seeds (default 2 fast, 3 full)")
    cmp_.add_argument("--relaxation-time", dest="relaxation_time", type=float, default=7.0,
                      help="relaxation time tau [s] of the true HEM (default 7)")  # fmt: skip
    add_run_flags(cmp_)
    cmp_.set_defaults(func=_compare)
