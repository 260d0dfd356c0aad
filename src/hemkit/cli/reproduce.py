"""``hemkit reproduce``: the seed's figures and tables with report.md."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from .options import add_run_flags
from .runtime import Outputs, checkpoint, commit_report_last, say


# ---------------------------------------------------------------------------- reproduce
def _reproduce(args) -> int:
    from ..reproduce import CHAPTERS, reproduce

    chapters = list(CHAPTERS) if args.chapter == "all" else [args.chapter]
    outputs = Outputs(args.out, ["report.md"], overwrite=args.overwrite)
    stage = Path(tempfile.mkdtemp(dir=outputs.folder, prefix=".hemkit-reproduce-"))
    try:
        if args.quiet:
            report = reproduce(chapters, stage, fast=args.fast, progress=lambda *a: checkpoint())
        else:
            from rich.progress import Progress

            with Progress(transient=True) as bar:
                task = bar.add_task("reproducing", total=None)

                def progress(i, n, name):
                    checkpoint()
                    bar.update(task, total=n, completed=i, description=f"reproducing {name}")

                report = reproduce(chapters, stage, fast=args.fast, progress=progress)
        checkpoint()
        files = sorted(p for p in stage.rglob("*") if p.is_file() and p != report)
        for p in files:  # figures and tables first, report.md last: no report without its figures
            rel = p.relative_to(stage)
            (outputs.folder / rel).parent.mkdir(parents=True, exist_ok=True)
            outputs.staged.append((p, outputs.folder / rel))
        outputs.staged.append((report, outputs.folder / "report.md"))
        overwrite = outputs.overwrite
        outputs.overwrite = True  # figures of the run being replaced (report.md is checked above)
        written = outputs.commit() if overwrite else commit_report_last(outputs)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    say(args, f"wrote {written[-1]} and its {len(written) - 1} figures and tables")
    return 0


def _parser_reproduce(sub) -> None:
    rep = sub.add_parser(
        "reproduce",
        help="regenerate the seed's figures and tables (Chapters 2-6) with report.md",
        description="Regenerate the seed's figures and tables with report.md. The files "
        "appear only when every item finished; a folder holding a report.md is refused "
        "unless --overwrite.",
    )
    from ..reproduce import CHAPTERS

    rep.add_argument("chapter", choices=(*CHAPTERS, "all"))
    rep.add_argument("--out", default="hemkit-reproduce", help="output directory")
    rep.add_argument("--fast", action="store_true", help="small grids and short signals (seconds)")
    add_run_flags(rep, memory=False)
    rep.set_defaults(func=_reproduce)
