"""``hemkit reproduce``: the seed's figures and tables with report.md."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from .options import command
from .runtime import Outputs, checkpoint, progress_bar, say, stage_folder

#: ``hemkit reproduce``: the one-line help (``hemkit --help``) and the description of its --help
HELP = "regenerate the seed's figures and tables (Chapters 2-6) with report.md"
DESCRIPTION = (
    "Regenerate the seed's figures and tables with report.md. The files "
    "appear only when every item finished; a folder already holding report.md or a "
    "file the chapter writes (e.g. fig5_*) is refused before computing unless --overwrite."
)

#: the chapter keys of hemkit.reproduce.CHAPTERS (a constant, so that building the parser does
#: not import every chapter; tests/test_cli.py checks they agree)
CHAPTER_NAMES = ("ch2", "ch3", "ch4", "ch5", "ch6", "ch7")


def _reproduce(args) -> int:
    from ..reproduce import CHAPTERS, OUTPUT_PATTERNS, reproduce

    chapters = list(CHAPTERS) if args.chapter == "all" else [args.chapter]
    names = ["report.md", *(p for c in chapters for p in OUTPUT_PATTERNS[c])]
    outputs = Outputs(args.out, names, overwrite=args.overwrite)  # every output name, before computing
    stage = Path(tempfile.mkdtemp(dir=outputs.folder, prefix=".hemkit-reproduce-"))
    try:
        if args.quiet:
            reproduce(chapters, stage, fast=args.fast, progress=lambda *a: checkpoint())
        else:
            with progress_bar("reproducing") as bar:

                def progress(i, n, name):
                    checkpoint()
                    bar(i, n, f"reproducing {name}")

                reproduce(chapters, stage, fast=args.fast, progress=progress)
        checkpoint()
        stage_folder(outputs, stage)  # figures and tables first, report.md last
        written = outputs.commit()
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    say(args, f"wrote {written[-1]} and its {len(written) - 1} figures and tables")
    return 0


def _parser_reproduce(sub) -> None:
    with command(sub, "reproduce", _reproduce, help=HELP, description=DESCRIPTION) as rep:
        rep.add_argument("chapter", choices=(*CHAPTER_NAMES, "all"))
        rep.add_argument("--out", default="hemkit-reproduce", help="output directory")
        rep.add_argument("--fast", action="store_true", help="small grids and short signals (seconds)")
