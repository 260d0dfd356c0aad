"""The CLI's run-time: signals, one-line messages, all-or-nothing outputs, progress.

Every command runs under :func:`hemkit.cli.main`, which installs the signal handlers below,
shows warnings as single lines and turns user errors into one line and exit status 2.

Outputs are all-or-nothing: each file is written to a unique temporary file (or a private
staging folder) in the output folder and renamed into place only after the whole job
succeeded, so an interrupted or failed run leaves no partial file, and two concurrent runs
never mix their rows. Existing outputs are not replaced unless ``--overwrite`` is given
(checked before computing).
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

from ..exceptions import ParameterError

# ---------------------------------------------------------------------------- Ctrl-C
# Python runs a SIGINT handler at the next bytecode boundary of the main thread. If that
# boundary lies inside a garbage-collection callback (weakref callbacks of matplotlib's
# WeakSets, __del__ methods), the KeyboardInterrupt raised there is reported as "Exception
# ignored in ..." and discarded, and the run went on to exit 0 (the "1 in 16" swallowed
# Ctrl-C). The handler below therefore also records the interrupt; the CLI checks the flag
# before committing outputs and before exiting, so a swallowed KeyboardInterrupt is re-raised.
STATE = {"pending": False, "raise": True}


def _on_signal(signum, frame):
    STATE["pending"] = True
    if STATE["raise"]:
        raise KeyboardInterrupt


def checkpoint() -> None:
    """Raise KeyboardInterrupt if a Ctrl-C arrived (even one swallowed by a GC callback)."""
    if STATE["pending"]:
        raise KeyboardInterrupt


@contextlib.contextmanager
def deferred_interrupts():
    """Hold Ctrl-C during a commit (a few renames); it is honoured right after."""
    old = STATE["raise"]
    STATE["raise"] = False
    try:
        yield
    finally:
        STATE["raise"] = old


# ---------------------------------------------------------------------------- messages
_NP_REPR = re.compile(r"(?<!['\"])np\.(?:float|int|uint|bool_?)\d*\(([^()]*)\)")  # not in quoted user text


def clean(text) -> str:
    """One line without NumPy scalar reprs (``np.float64(0.1)`` -> ``0.1``)."""
    return " ".join(_NP_REPR.sub(r"\1", str(text)).split())


@contextlib.contextmanager
def warnings_as_lines():
    """Show each distinct warning once as ``hemkit: warning: message`` (no path, no source)."""
    seen: set[str] = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = clean(message)
        if text not in seen:
            seen.add(text)
            print(f"hemkit: warning: {text}", file=sys.stderr)

    from ..exceptions import HemkitWarning

    with warnings.catch_warnings():
        warnings.simplefilter("default")
        for category in (DeprecationWarning, PendingDeprecationWarning):  # library internals
            warnings.filterwarnings("ignore", category=category)
        warnings.simplefilter("always", HemkitWarning)  # de-duplicated by show()
        warnings.showwarning = show
        yield


def warn(text: str) -> None:
    """Issue a HemkitWarning (shown as one ``hemkit: warning:`` line)."""
    from ..exceptions import HemkitWarning

    warnings.warn(text, HemkitWarning, stacklevel=2)


def say(args, *text):
    """Print unless --quiet."""
    if not getattr(args, "quiet", False):
        print(*text)


# ---------------------------------------------------------------------------- outputs
ACTIVE: list[Outputs] = []


class Outputs:
    """The output files of one run: checked before computing, committed together at the end.

    ``stage(name)`` gives a unique temporary path (``tempfile.mkstemp``) in the output folder
    to write to; ``commit()`` renames every staged file onto its final name; ``discard()``
    (on error or Ctrl-C) removes them, and the folder too if this run created it empty.
    """

    def __init__(self, folder, names, *, overwrite: bool, est_bytes: float = 0.0):
        self.folder = Path(folder)
        self.overwrite = overwrite
        self.staged: list[tuple[Path, Path]] = []
        self.created = False
        if self.folder.exists() and not self.folder.is_dir():
            raise ParameterError(f"--out {self.folder} exists and is not a directory")
        if not self.folder.exists():
            try:
                self.folder.mkdir(parents=True)
                self.created = True
            except FileExistsError:  # a concurrent run created it meanwhile: not ours to remove
                if not self.folder.is_dir():
                    raise ParameterError(f"--out {self.folder} exists and is not a directory") from None
        ACTIVE.append(self)
        try:  # writable? (before any computation)
            fd, probe = tempfile.mkstemp(dir=self.folder, prefix=".hemkit-probe-")
            os.close(fd)
            os.unlink(probe)
        except OSError as exc:
            raise ParameterError(f"cannot write to --out {self.folder}: {exc.strerror or exc}") from None
        if not overwrite:
            for n in names:
                if (self.folder / n).exists():
                    raise ParameterError(
                        f"{self.folder / n} already exists; pass --overwrite to replace it or choose "
                        "another --out"
                    )
        free = shutil.disk_usage(self.folder).free
        if est_bytes > free:
            from .._memory import format_bytes

            raise ParameterError(
                f"the outputs need about {format_bytes(est_bytes)} but {self.folder} has "
                f"{format_bytes(free)} free"
            )

    def stage(self, name: str) -> Path:
        """A fresh temporary file in the folder that will become ``name``."""
        from ..io import temp_file

        tmp = temp_file(self.folder, name)
        self.staged.append((tmp, self.folder / name))
        return tmp

    def commit(self) -> list[Path]:
        """Rename every staged file into place (refusing to replace one unless overwrite)."""
        from ..io import commit

        checkpoint()
        done = []
        with deferred_interrupts():
            for tmp, final in self.staged:
                if tmp.stat().st_size == 0:
                    raise ParameterError(f"{final}: nothing was written (0 bytes)")
            for tmp, final in self.staged:
                commit(tmp, final, overwrite=self.overwrite)
                done.append(final)
            self.staged = []
            STATE["committed"] = True
        ACTIVE.remove(self)
        return done

    def discard(self) -> None:
        """Remove the staged files (and the folder if this run created it and it is empty)."""
        for tmp, _ in self.staged:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        self.staged = []
        if self.created:
            with contextlib.suppress(OSError):
                self.folder.rmdir()


def writes_folder(*names: str):
    """Decorate a command ``fn(args, out)`` that writes several files into a folder.

    The command writes into a private staging folder inside ``--out``; only when it returned
    are the files moved in together (``report.md`` last, so a report never lacks its figures),
    under the same policy as every other command: ``--out`` is checked before computing, the
    ``names`` it will hold are refused if they exist unless ``--overwrite``, and an error or
    Ctrl-C leaves nothing behind.
    """

    def decorate(fn):
        def run(args) -> int:
            outputs = Outputs(args.out, names, overwrite=args.overwrite)
            stage = Path(tempfile.mkdtemp(dir=outputs.folder, prefix=f".hemkit-{args.command}-"))
            try:
                code = fn(args, stage)
                checkpoint()
                files = sorted(p for p in stage.rglob("*") if p.is_file())
                files = [p for p in files if p.name != "report.md"] + [
                    p for p in files if p.name == "report.md"
                ]
                for p in files:
                    final = outputs.folder / p.relative_to(stage)
                    final.parent.mkdir(parents=True, exist_ok=True)
                    outputs.staged.append((p, final))
                outputs.commit()
            finally:
                shutil.rmtree(stage, ignore_errors=True)
            return code

        run.__doc__ = fn.__doc__
        run.__name__ = fn.__name__
        return run

    return decorate


def savefig(fig, path: Path) -> None:
    """Write a hemkit.plot figure as PNG."""
    fig.savefig(path, dpi=110, format="png")  # hemkit.plot figures are not pyplot-managed


def commit_report_last(outputs: Outputs) -> list[Path]:
    """Commit with figures replaced and report.md refused if it appeared meanwhile."""
    from ..io import commit

    *figures, (rtmp, rfinal) = outputs.staged
    outputs.staged = figures
    done = outputs.commit()
    ACTIVE.append(outputs)
    outputs.staged = [(rtmp, rfinal)]
    with deferred_interrupts():
        commit(rtmp, rfinal, overwrite=False)
    outputs.staged = []
    ACTIVE.remove(outputs)
    return done + [rfinal]


# ---------------------------------------------------------------------------- progress
#: cells x steps above which simulate/invert run in chunks under a progress bar (~2 s)
PROGRESS_WORK = 2e7


def chunks(n: int, quiet: bool, work: float, label: str):
    """Index ranges [a, b] covering 0..n-1 with shared end points; a rich bar if the job is long."""
    pieces = 1 if work < PROGRESS_WORK else 40
    edges = np.unique(np.linspace(0, n - 1, pieces + 1).astype(int))
    ranges = list(zip(edges[:-1], edges[1:], strict=True))
    if pieces == 1 or quiet:
        for r in ranges:
            checkpoint()
            yield r
        return
    from rich.progress import Progress

    with Progress(transient=True) as bar:
        task = bar.add_task(label, total=len(ranges))
        for r in ranges:
            checkpoint()
            yield r
            bar.advance(task)


def discard_all() -> None:
    """Remove the staged files of every open output set (on error or interrupt)."""
    with deferred_interrupts():
        while ACTIVE:
            ACTIVE.pop().discard()
