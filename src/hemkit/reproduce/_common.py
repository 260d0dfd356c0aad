"""Shared pieces of the reproduction: report items, figure/table writers."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["NOT_AT_FAST", "ReportItem", "md_table", "save_figure", "write_csv"]

#: the value of a conclusion that the fast mode cannot decide (and says so in its sentence)
NOT_AT_FAST = "not supported at fast resolution"


@dataclass
class ReportItem:
    """One reproduced figure or table.

    ``conclusions`` maps a short name to the verdict its sentence states (e.g. ``"above"``,
    ``"converges"``), or to :data:`NOT_AT_FAST` where the fast mode cannot decide it; the slow
    tests check that the fast and full runs reach the same verdicts.
    """

    key: str
    title: str
    files: list[str] = field(default_factory=list)
    sentence: str = ""
    table_md: str = ""
    seconds: float = 0.0
    conclusions: dict[str, str] = field(default_factory=dict)


def save_figure(fig, out: Path, name: str, title: str | None = None) -> str:
    """Save ``fig`` as ``out/name`` and close it (``hemkit.plot.reproduction``); return ``name``.

    ``title``: the figure's title (for figures whose plot function leaves it to the caller);
    a figure with fixed margins gets room for it above the axes' own titles.
    """
    from ..plot.reproduction import save_figure as _save

    if title:
        fig.suptitle(title, fontsize=10)
        if fig.get_layout_engine() is None:
            top = fig.subplotpars.top
            fig.subplots_adjust(top=min(top, 1.0 - 0.62 / fig.get_figheight()))
    _save(fig, out / name)
    return name


def md_table(header, rows) -> str:
    """A Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def write_csv(out: Path, name: str, header, rows) -> str:
    """Write a CSV table ``out/name``; return ``name``."""
    with (out / name).open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return name


# ------------------------------------------------------------------------------ chapter 2
