"""Regenerate the seed's Chapter 2-3 evidence: figures, tables and a report.

``reproduce(["ch2", "ch3"], out_dir, fast=True)`` writes PNG figures, CSV and Markdown tables
and ``report.md`` (embedding them, one sentence per item on how the numbers compare with the
seed). The fast mode uses small grids and short signals (seconds); the full mode uses the
published 80 x 80 grids and the seed's Table 2.3 sizes (minutes).
"""

from __future__ import annotations

import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path

from ..exceptions import HemkitWarning, ParameterError
from . import ch2, ch3, ch4, ch5, ch6, ch7, ch7_control, ch7_tracking
from ._common import ReportItem
from .ch2 import TABLE_2_3_SIZES, time_slow_input

__all__ = ["CHAPTERS", "OUTPUT_PATTERNS", "TABLE_2_3_SIZES", "ReportItem", "reproduce", "time_slow_input"]

#: What --fast changes, for a chapter module without its own ``FAST_CHANGES`` string.
_FAST_GENERIC = "small grids and short signals"

#: Chapter key -> the items it reproduces. A chapter is one module in this package with an
#: ``ITEMS`` list of functions ``item(out: Path, fast: bool) -> ReportItem``.
CHAPTERS: dict[str, list[Callable]] = {
    "ch2": ch2.ITEMS,
    "ch3": ch3.ITEMS,
    "ch4": ch4.ITEMS,
    "ch5": ch5.ITEMS,
    "ch6": ch6.ITEMS,
    "ch7": ch7.ITEMS + ch7_control.ITEMS + ch7_tracking.ITEMS,
}


#: Chapter key -> glob patterns covering every file its items write (besides report.md). The
#: command line refuses a folder holding a matching file before computing (unless
#: --overwrite), so a chapter's new item must name its files to match (test_reproduce checks).
OUTPUT_PATTERNS: dict[str, tuple[str, ...]] = {
    "ch2": ("fig2_*", "table2_*"),
    "ch3": ("fig3_*", "table3_*", "sma_*"),
    "ch4": ("fig4_*", "ch4_*"),
    "ch5": ("fig5_*", "ch5_*"),
    "ch6": ("fig6_*",),
    "ch7": ("fig7_*", "ch7_*"),
}


def _chapter_list(chapters) -> str:
    nums = [c.removeprefix("ch") for c in chapters]
    return f"Chapter {nums[0]}" if len(nums) == 1 else "Chapters " + ", ".join(nums[:-1]) + f" and {nums[-1]}"


def fast_note(chapters) -> str:
    """The report's fast-mode banner: what --fast changes in each chapter (its ``FAST_CHANGES``)."""
    parts = []
    for c in chapters:
        mod = sys.modules.get(f"{__name__}.{c}")
        parts.append(f"{c}: {getattr(mod, 'FAST_CHANGES', _FAST_GENERIC)}")
    return (
        "fast; what it changes: " + "; ".join(parts) + ". Conclusions the fast set-up cannot decide "
        "say 'not supported at fast resolution'"
    )


def reproduce(chapters, out_dir, *, fast: bool = False, progress: Callable | None = None) -> Path:
    """Run the items of ``chapters`` (keys of :data:`CHAPTERS`) into ``out_dir``; return report.md's path.

    Raises
    ------
    ParameterError
        If a chapter is not a key of :data:`CHAPTERS`, or ``out_dir`` exists and is not a folder.
    """
    for c in chapters:
        if c not in CHAPTERS:
            raise ParameterError(f"unknown chapter {c!r}; valid: {', '.join(CHAPTERS)}, all")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"output path {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    items: list[ReportItem] = []
    funcs = [f for c in chapters for f in CHAPTERS[c]]
    for i, f in enumerate(funcs):
        if progress:
            progress(i, len(funcs), f.__name__)
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            # the fast mode's small table grids truncate nu_I on purpose (stated in the report)
            warnings.filterwarnings("ignore", "the grid carries only", HemkitWarning)
            item = f(out, fast)
        item.seconds = time.perf_counter() - t0
        items.append(item)
    if progress:
        progress(len(funcs), len(funcs), "report")
    lines = [
        f"# hemkit reproduction of the seed's {_chapter_list(chapters)}",
        "",
        f"Mode: {fast_note(chapters) if fast else 'full (published grids)'}; "
        f"{sum(i.seconds for i in items):.1f} s in all.",
        "",
    ]
    for it in items:
        lines += [f"## {it.title}", "", it.sentence, ""]
        if it.table_md:
            lines += [it.table_md, ""]
        lines += [f"![{it.key}]({f})" for f in it.files if f.endswith(".png")]
        lines += [f"Data: [{f}]({f})" for f in it.files if f.endswith(".csv")]
        lines += ["", f"({it.seconds:.1f} s)", ""]
    report = out / "report.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return report
