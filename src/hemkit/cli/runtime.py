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
import signal
import sys
import tempfile
import warnings
from pathlib import Path

from ..exceptions import ParameterError

# ---------------------------------------------------------------------------- Ctrl-C, SIGTERM
# Python runs a SIGINT handler at the next bytecode boundary of the main thread. If that
# boundary lies inside a garbage-collection callback (weakref callbacks of matplotlib's
# WeakSets, __del__ methods), the KeyboardInterrupt raised there is reported as "Exception
# ignored in ..." and discarded, and the run went on to exit 0 (the "1 in 16" swallowed
# Ctrl-C). The handler below therefore also records the interrupt; the CLI checks the flag
# before committing outputs and before exiting, so a swallowed KeyboardInterrupt is re-raised.
# SIGTERM (``kill``, a batch scheduler's time limit) takes the same path as Ctrl-C, so staging
# files and an --out the run created are removed; the run then exits with 143 (128 + 15).
STATE = {"pending": False, "raise": True, "signal": None}


class Terminated(KeyboardInterrupt):
    """Raised by the SIGTERM handler; handled like Ctrl-C (exit status 143)."""


def _on_signal(signum, frame):
    STATE["pending"] = True
    if signum == signal.SIGTERM:
        STATE["signal"] = "SIGTERM"
    if STATE["raise"]:
        raise Terminated if STATE["signal"] == "SIGTERM" else KeyboardInterrupt


def install_signal_handlers() -> dict:
    """Install the SIGINT/SIGTERM handlers (main thread only); return the previous ones."""
    import threading

    STATE.update({"pending": False, "raise": True, "committed": False, "signal": None})
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {s: signal.signal(s, _on_signal) for s in (signal.SIGINT, signal.SIGTERM)}


def restore_signal_handlers(old: dict) -> None:
    """Put back the handlers :func:`install_signal_handlers` replaced."""
    STATE["raise"] = False  # from here a signal is only recorded: the outputs are complete
    for s, h in old.items():
        if h is not None:
            signal.signal(s, h)


def checkpoint() -> None:
    """Raise KeyboardInterrupt if a Ctrl-C or SIGTERM arrived (even one swallowed by a GC callback).

    Raises
    ------
    KeyboardInterrupt
        If a Ctrl-C arrived since the handlers were installed (and was not yet honoured).
    Terminated
        If a SIGTERM arrived (a KeyboardInterrupt subclass; the CLI exits 143).
    """
    if STATE["pending"]:
        raise Terminated if STATE["signal"] == "SIGTERM" else KeyboardInterrupt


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

    ``names`` are the files the run will write (glob patterns allowed, e.g. ``fig5_*``): any
    of them present in the folder is refused before computing unless ``overwrite``, except
    the ``replaceable`` ones (files a command recognised as its own earlier outputs).
    ``stage(name)`` gives a unique temporary path (``tempfile.mkstemp``) in the output folder
    to write to; ``commit()`` renames every staged file onto its final name, all or nothing;
    ``discard()`` (on error, Ctrl-C or SIGTERM) removes them, and the folder too if this run
    created it and it is empty.
    """

    def __init__(self, folder, names, *, overwrite: bool, est_bytes: float = 0.0, replaceable=()):
        if str(folder).strip() == "":
            raise ParameterError("--out must name a directory (got an empty string)")
        self.folder = Path(folder)
        self.overwrite = overwrite
        self.replaceable = set(replaceable)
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
                hits = sorted(self.folder.glob(n)) if any(c in n for c in "*?[") else [self.folder / n]
                for p in hits:
                    if (p.exists() or p.is_symlink()) and p.name not in self.replaceable:
                        raise ParameterError(
                            f"{p} already exists; pass --overwrite to replace it or choose another --out"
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

    def _may_replace(self, final: Path) -> bool:
        return self.overwrite or (final.parent == self.folder and final.name in self.replaceable)

    def commit(self) -> list[Path]:
        """Rename every staged file into place, all or nothing.

        Under an exclusive lock on the folder (so concurrent hemkit runs commit one after the
        other), every final name is checked first; if one exists (and may not be replaced)
        nothing is renamed. Should a rename still fail, the files this commit created are
        removed again. ``report.md`` files go last, so a report never lacks its figures.
        """
        from ..io import commit

        checkpoint()
        done: list[Path] = []
        created: list[Path] = []
        with deferred_interrupts(), _folder_lock(self.folder):
            for tmp, final in self.staged:
                if tmp.stat().st_size == 0:
                    raise ParameterError(f"{final}: nothing was written (0 bytes)")
            for _, final in self.staged:
                if not self._may_replace(final) and (final.exists() or final.is_symlink()):
                    raise ParameterError(
                        f"{final} already exists; pass --overwrite to replace it or choose another "
                        "--out (it appeared during the run; none of this run's files were written)"
                    )
            try:
                for tmp, final in self.staged:
                    existed = final.exists()
                    commit(tmp, final, overwrite=self._may_replace(final))
                    if not existed:
                        created.append(final)
                    done.append(final)
            except BaseException:
                for p in created:
                    with contextlib.suppress(OSError):
                        p.unlink()
                raise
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


@contextlib.contextmanager
def _folder_lock(folder: Path):
    """An exclusive advisory lock on ``folder`` itself (no lock file is left behind)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock
        yield
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


def stage_folder(outputs: Outputs, stage: Path) -> None:
    """Stage every file under ``stage`` onto the same path under the output folder, reports last."""
    files = sorted(p for p in stage.rglob("*") if p.is_file())
    files = [p for p in files if p.name != "report.md"] + [p for p in files if p.name == "report.md"]
    for p in files:
        final = outputs.folder / p.relative_to(stage)
        final.parent.mkdir(parents=True, exist_ok=True)
        outputs.staged.append((p, final))


def writes_folder(*names):
    """Decorate a command ``fn(args, out)`` that writes several files into a folder.

    The command writes into a private staging folder inside ``--out``; only when it returned
    are the files moved in together (``report.md`` last, so a report never lacks its figures),
    under the same policy as every other command: ``--out`` is checked before computing, the
    ``names`` it will hold are refused if they exist unless ``--overwrite``, and an error,
    Ctrl-C or SIGTERM leaves nothing behind. ``names`` are file names or glob patterns, or one
    callable ``names(args)`` returning them (for outputs that depend on the options).
    """

    def decorate(fn):
        def run(args) -> int:
            wanted = names[0](args) if len(names) == 1 and callable(names[0]) else names
            outputs = Outputs(args.out, wanted, overwrite=args.overwrite)
            stage = Path(tempfile.mkdtemp(dir=outputs.folder, prefix=f".hemkit-{args.command}-"))
            try:
                code = fn(args, stage)
                checkpoint()
                stage_folder(outputs, stage)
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


# ---------------------------------------------------------------------------- progress
#: cells x steps above which simulate/invert run in chunks under a progress bar (~2 s)
PROGRESS_WORK = 2e7


def chunks(n: int, quiet: bool, work: float, label: str):
    """Index ranges [a, b] covering 0..n-1 with shared end points; a rich bar if the job is long."""
    import numpy as np

    pieces = 1 if work < PROGRESS_WORK else 40
    edges = np.unique(np.linspace(0, n - 1, pieces + 1).astype(int))
    ranges = list(zip(edges[:-1], edges[1:], strict=True))
    with progress_bar(label, quiet=quiet or pieces == 1, total=len(ranges)) as update:
        for k, r in enumerate(ranges):
            update(k)
            yield r


def interactive(quiet: bool = False) -> bool:
    """True if progress should show: not --quiet and stderr is a terminal."""
    try:
        return not quiet and sys.stderr.isatty()
    except (AttributeError, ValueError):  # closed or replaced stderr
        return False


@contextlib.contextmanager
def progress_bar(label: str, *, quiet: bool = False, total: float | None = None):
    """A progress display on stderr for a long job; yields ``update(completed, total, description)``.

    Shown only on a terminal and without --quiet (otherwise ``update`` does nothing but honour
    a pending Ctrl-C/SIGTERM). Every command that can run longer than a few seconds uses it.
    """
    if not interactive(quiet):

        def update(completed=None, total=None, description=None):
            checkpoint()

        yield update
        return
    from rich.console import Console
    from rich.progress import Progress

    with Progress(console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task(label, total=total)

        def update(completed=None, total=None, description=None):
            checkpoint()
            kw = {k: v for k, v in (("completed", completed), ("total", total)) if v is not None}
            bar.update(task, description=description or label, **kw)

        yield update


@contextlib.contextmanager
def spinner(label: str, *, quiet: bool = False):
    """A spinner with ``label`` on stderr while a job of unknown length runs (terminal only)."""
    if not interactive(quiet):
        yield
        return
    from rich.console import Console

    with Console(stderr=True).status(label):
        yield


def discard_all() -> None:
    """Remove the staged files of every open output set (on error or interrupt)."""
    with deferred_interrupts():
        while ACTIVE:
            ACTIVE.pop().discard()
