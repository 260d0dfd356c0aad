"""Shared pieces of the reproduction: report items, figure/table writers."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["ReportItem", "md_table", "save_figure", "write_csv"]


@dataclass
class ReportItem:
    """One reproduced figure or table."""

    key: str
    title: str
    files: list[str] = field(default_factory=list)
    sentence: str = ""
    table_md: str = ""
    seconds: float = 0.0


def save_figure(fig, out: Path, name: str) -> str:
    """Save ``fig`` as ``out/name`` and close it (``hemkit.plot.reproduction``); return ``name``."""
    from ..plot.reproduction import save_figure as _save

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
