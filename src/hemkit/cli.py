"""hemkit command line: a thin layer over the public API.

Every user error (HemkitError, a file that cannot be read or written, not enough memory)
prints one line ``hemkit: error: ...`` to stderr and exits with status 2; Ctrl-C prints one
line and exits with status 130. Warnings print as one line ``hemkit: warning: ...`` each,
once per run.

Outputs are all-or-nothing: each file is written to a unique temporary file in the output
folder and renamed into place only after the whole job succeeded, so an interrupted or
failed run leaves no partial file, and two concurrent runs never mix their rows. Existing
outputs are not replaced unless ``--overwrite`` is given (checked before computing).

Each subcommand is one block: a ``_name(args)`` function and a ``_parser_name(sub)`` function
that adds its parser; :func:`build_parser` calls the parser functions in order.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import shutil
import signal
import sys
import tempfile
import threading
import time
import warnings
from pathlib import Path

import numpy as np

from . import __version__
from .exceptions import HemkitError, ParameterError

# ---------------------------------------------------------------------------- Ctrl-C
# Python runs a SIGINT handler at the next bytecode boundary of the main thread. If that
# boundary lies inside a garbage-collection callback (weakref callbacks of matplotlib's
# WeakSets, __del__ methods), the KeyboardInterrupt raised there is reported as "Exception
# ignored in ..." and discarded, and the run went on to exit 0 (the "1 in 16" swallowed
# Ctrl-C). The handler below therefore also records the interrupt; the CLI checks the flag
# before committing outputs and before exiting, so a swallowed KeyboardInterrupt is re-raised.
_SIGINT = {"pending": False, "raise": True}


def _on_sigint(signum, frame):
    _SIGINT["pending"] = True
    if _SIGINT["raise"]:
        raise KeyboardInterrupt


def checkpoint() -> None:
    """Raise KeyboardInterrupt if a Ctrl-C arrived (even one swallowed by a GC callback)."""
    if _SIGINT["pending"]:
        raise KeyboardInterrupt


@contextlib.contextmanager
def _deferred_interrupts():
    """Hold Ctrl-C during a commit (a few renames); it is honoured right after."""
    old = _SIGINT["raise"]
    _SIGINT["raise"] = False
    try:
        yield
    finally:
        _SIGINT["raise"] = old


# ---------------------------------------------------------------------------- messages
_NP_REPR = re.compile(r"(?<!['\"])np\.(?:float|int|uint|bool_?)\d*\(([^()]*)\)")  # not in quoted user text


def _clean(text) -> str:
    """One line without NumPy scalar reprs (``np.float64(0.1)`` -> ``0.1``)."""
    return " ".join(_NP_REPR.sub(r"\1", str(text)).split())


@contextlib.contextmanager
def _warnings_as_lines():
    """Show each distinct warning once as ``hemkit: warning: message`` (no path, no source)."""
    seen: set[str] = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = _clean(message)
        if text not in seen:
            seen.add(text)
            print(f"hemkit: warning: {text}", file=sys.stderr)

    from .exceptions import HemkitWarning

    with warnings.catch_warnings():
        warnings.simplefilter("default")
        for category in (DeprecationWarning, PendingDeprecationWarning):  # library internals
            warnings.filterwarnings("ignore", category=category)
        warnings.simplefilter("always", HemkitWarning)  # de-duplicated by show()
        warnings.showwarning = show
        yield


def _warn(text: str) -> None:
    from .exceptions import HemkitWarning

    warnings.warn(text, HemkitWarning, stacklevel=2)


def _say(args, *text):
    if not getattr(args, "quiet", False):
        print(*text)


# ---------------------------------------------------------------------------- outputs
_ACTIVE: list[_Outputs] = []


class _Outputs:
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
        _ACTIVE.append(self)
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
            from ._memory import format_bytes

            raise ParameterError(
                f"the outputs need about {format_bytes(est_bytes)} but {self.folder} has "
                f"{format_bytes(free)} free"
            )

    def stage(self, name: str) -> Path:
        """A fresh temporary file in the folder that will become ``name``."""
        from .io import temp_file

        tmp = temp_file(self.folder, name)
        self.staged.append((tmp, self.folder / name))
        return tmp

    def commit(self) -> list[Path]:
        """Rename every staged file into place (refusing to replace one unless overwrite)."""
        from .io import commit

        checkpoint()
        done = []
        with _deferred_interrupts():
            for tmp, final in self.staged:
                if tmp.stat().st_size == 0:
                    raise ParameterError(f"{final}: nothing was written (0 bytes)")
            for tmp, final in self.staged:
                commit(tmp, final, overwrite=self.overwrite)
                done.append(final)
            self.staged = []
            _SIGINT["committed"] = True
        _ACTIVE.remove(self)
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


def _writes_folder(*names: str):
    """Decorate a command ``fn(args, out)`` that writes several files into a folder.

    The command writes into a private staging folder inside ``--out``; only when it returned
    are the files moved in together (``report.md`` last, so a report never lacks its figures),
    under the same policy as every other command: ``--out`` is checked before computing, the
    ``names`` it will hold are refused if they exist unless ``--overwrite``, and an error or
    Ctrl-C leaves nothing behind.
    """

    def decorate(fn):
        def run(args) -> int:
            outputs = _Outputs(args.out, names, overwrite=args.overwrite)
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


def _savefig(fig, path: Path) -> None:
    fig.savefig(path, dpi=110, format="png")  # hemkit.plot figures are not pyplot-managed


# ---------------------------------------------------------------------------- options
def _finite(name, value, *, positive=False):
    if value is None:
        return None
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be a finite number, got {value}")
    if positive and value <= 0:
        raise ParameterError(f"{name} must be > 0, got {value:g}")
    return value


def _memory_scope(args):
    """The memory check as the user asked (--no-memory-check disables it for this run)."""
    from . import _memory

    return (
        _memory.allow_large_allocations()
        if getattr(args, "no_memory_check", False)
        else contextlib.nullcontext()
    )


SIGNALS = ("sine", "triangle", "minor-loops", "creep")
RATES = ("thermal", "activation", "athermal")
INITIAL_STATES = (
    "poled",
    "poled_negative",
    "depoled",
    "ninety",
    "austenite",
    "martensite_plus",
    "martensite_minus",
    "martensite_twinned",
)
METHODS = ("implicit_euler", "bdf2", "slow_input")
#: default --dt [s] of built-in signals
DEFAULT_DT = 1e-3
#: an input beyond this multiple of the preset's calibrated range draws a warning
FAR_OUTSIDE = 2.0


def _check_common(args) -> None:
    """Validate the numeric options before anything is computed."""
    for name in ("amplitude", "offset", "stress"):
        _finite(f"--{name}", getattr(args, name, None))
    for name in ("dt", "duration", "frequency"):
        _finite(f"--{name}", getattr(args, name, None), positive=True)
    if getattr(args, "grid", None) is not None and args.grid < 1:
        raise ParameterError(f"--grid must be a positive integer (N for an N x N grid), got {args.grid}")


def _load_preset(args):
    from .params import load_preset

    return load_preset(args.preset)


def _table_layout(args, preset, need_table: bool):
    if preset.kind == "sma":  # the SMA tabulates its rates (any --table choice means that)
        return "rates" if (need_table or args.table) else None
    if need_table or args.table:
        return args.table or "shifted"
    return None


def _estimate(args, preset, n_times: int, layout, n_rows: int) -> dict:
    """Memory parts [bytes] of a run: grid, table, time series."""
    from ._memory import grid_bytes, signal_bytes, table_bytes

    n = args.grid or None
    ni, nc = (n, n) if n else (preset.grid.n_interaction, preset.grid.n_coercive)
    comps = {"ferro180": 1, "ferro90": 2, "sma": 3}[preset.kind]
    parts = {
        f"grid {ni} x {nc}": grid_bytes(ni, nc, comps),
        f"{n_times} samples": signal_bytes(n_times, n_rows),
    }
    if layout and preset.input is not None:
        levels = getattr(preset.input, "n_levels", None) or preset.input.n_temperature_levels * len(
            preset.input.stress_levels
        )
        lay = "naive" if layout == "naive" else "shifted"
        parts[f"{layout} table ({levels} levels)"] = table_bytes(lay, ni, nc, levels, min(comps, 2))
    return parts


def _build_model(args, preset, layout, dt):
    from .models import Ferroelectric90, Ferroelectric180, ShapeMemoryAlloy
    from .params import GridParams

    cls = {"ferro180": Ferroelectric180, "ferro90": Ferroelectric90, "sma": ShapeMemoryAlloy}[preset.kind]
    opts = {}
    if args.grid:
        opts["grid"] = GridParams(args.grid, args.grid)
    if args.rates:
        opts["rates"] = args.rates
    if getattr(args, "method", None):
        opts["method"] = args.method
    if layout:
        opts["table"] = layout
    if dt is not None:
        opts["dt"] = dt
    return cls.from_preset(preset, **opts)


def _read_input(args, preset):
    """(timepts, inputs) from --input FILE, with warnings for the signal options it overrides."""
    from .io import read_signal

    sma = preset.kind == "sma"
    ignored = [
        f"--{n}" for n in ("signal", "amplitude", "offset", "frequency", "duration") if n in args.given
    ]
    if ignored:
        _warn(f"{', '.join(ignored)} ignored: the input comes from --input {args.input}")
    if sma:
        d = read_signal(args.input, ("t", "stress", "temperature"))
        u = np.vstack([d["stress"], d["temperature"]])
        if args.stress is not None:
            _warn("--stress ignored: the stress comes from --input")
    else:
        d = read_signal(args.input, ("t", "u"))
        u = d["u"]
    return d["t"], u


def _file_step(t: np.ndarray, args) -> float:
    """The uniform step [s] of file times (table models need one)."""
    steps = np.diff(t)
    dt = float(np.median(steps))
    if dt <= 0 or np.abs(steps - dt).max() > 1e-6 * dt:
        raise ParameterError(
            f"a table-driven model needs uniform time steps; the input's steps range over "
            f"[{steps.min():.6g}, {steps.max():.6g}] s"
        )
    if args.dt is not None and abs(args.dt - dt) > 1e-6 * dt:
        _warn(f"--dt {args.dt:g} ignored: the input's times have the step {dt:.6g} s")
    return dt


def _signal_defaults(args, preset, command: str):
    """(amplitude, offset) of the built-in sine/triangle for this preset and command."""
    sma = preset.kind == "sma"
    if sma:
        amp, off = 50.0, 340.0
    elif preset.kind == "ferro90" and command == "invert" and args.output in (None, "strain"):
        amp, off = 1e6, 1e6  # the 90-degree strain inverse searches E >= 0 (Remark 6): track E in [0, 2] MV/m
    else:
        amp, off = 2e6, 0.0
    return (args.amplitude if args.amplitude is not None else amp), (
        args.offset if args.offset is not None else off
    )


def _signal_length(args) -> int:
    if args.signal in ("minor-loops", "creep"):
        return 0  # fixed sequences, sized by the generator
    n = math.floor(args.duration_value / args.dt_value + 0.5) + 1
    if n < 2:
        raise ParameterError(
            f"--duration {args.duration_value:g} s with --dt {args.dt_value:g} s gives {n} sample; "
            "need at least 2 (choose --dt smaller than --duration)"
        )
    if n > 2**40:
        raise ParameterError(
            f"--duration {args.duration_value:g} s with --dt {args.dt_value:g} s gives {n:.3g} samples; "
            "that is too many to store (choose a larger --dt)"
        )
    return n


def _builtin_signal(args, preset, model, command: str):
    """(timepts, inputs) of --signal NAME."""
    from .signals import biased_minor_loops, creep_signal, triangle_wave

    sma = preset.kind == "sma"
    dt = args.dt_value
    if args.signal in ("minor-loops", "creep"):
        ignored = [f"--{n}" for n in ("duration", "frequency", "offset") if getattr(args, n) is not None]
        if args.signal == "creep" and args.amplitude is not None:
            ignored.append("--amplitude")
        if ignored:
            _warn(f"{', '.join(ignored)} ignored by --signal {args.signal} (a fixed sequence; docs/guide.md)")
        if sma:
            raise ParameterError(
                f"--signal {args.signal} is a ferroelectric field sequence; use sine or triangle"
            )
        if args.signal == "minor-loops":
            t, u = biased_minor_loops(dt)
            u = u * (args.amplitude / 2e6) if args.amplitude else u
        else:
            t, u = creep_signal(getattr(model.material, "relaxation_time", 0.07), dt)
    else:
        n = _signal_length(args)
        t = dt * np.arange(n)
        amp, off = _signal_defaults(args, preset, command)
        f = args.frequency_value
        if args.signal == "sine":
            u = off + amp * np.sin(2 * np.pi * f * t)
        else:
            u = off + triangle_wave(t, abs(amp) if amp else 1.0, 1.0 / f) * (1.0 if amp else 0.0)
    if sma:
        if args.stress is None:
            raise ParameterError("the SMA model needs --stress PA (constant stress) with --signal")
        u = np.vstack([np.full(t.size, args.stress), u])
    return t, u


def _resolve_signal_options(args) -> None:
    args.given = {
        n
        for n in ("signal", "amplitude", "offset", "frequency", "duration", "dt")
        if getattr(args, n, None) is not None
    }
    args.dt_value = args.dt if args.dt is not None else DEFAULT_DT
    args.duration_value = args.duration if args.duration is not None else 2.0
    args.frequency_value = args.frequency if args.frequency is not None else 1.0
    args.signal = args.signal or "sine"


def _check_input_range(preset, u) -> None:
    """Warn when the input lies far outside the preset's calibrated input range."""
    if preset.input is None:
        return
    if preset.kind == "sma":
        lo, hi, x, unit = preset.input.temperature_min, preset.input.temperature_max, u[-1], "K"
    else:
        lo, hi, x, unit = preset.input.field_min, preset.input.field_max, u, "V/m"
    width = hi - lo
    far = (x < lo - FAR_OUTSIDE * width) | (x > hi + FAR_OUTSIDE * width)
    n_far = int(np.count_nonzero(far))
    if n_far:  # counted like the clamps of a quantized input set
        xmin, xmax = float(np.min(x)), float(np.max(x))
        _warn(
            f"{n_far} of {x.size} input samples lie far outside the preset's calibrated range "
            f"[{lo:.4g}, {hi:.4g}] {unit} (the input spans [{xmin:.4g}, {xmax:.4g}] {unit}); "
            "the outputs there are an extrapolation"
        )


def _check_outputs(t, outputs, what: str) -> None:
    """Refuse outputs that overflowed (inf) or are undefined (NaN)."""
    bad = ~np.isfinite(outputs)
    if bad.any():
        j = int(np.argmax(bad.any(axis=0)))
        raise ParameterError(
            f"the {what} overflow or are undefined (first non-finite value at t = {t[j]:.6g} s); "
            "check the parameter magnitudes and the input range"
        )


def _prepare(args, command: str, names):
    """Validate everything, check memory and the outputs, build the model and the input.

    Returns (preset, model, timepts, inputs, targets, outputs); with --target (invert) the
    inputs are None, otherwise the targets are.
    """
    from ._memory import check_memory

    _check_common(args)
    preset = _load_preset(args)
    need_table = command == "invert"
    if getattr(args, "method", None) and (need_table or args.table):
        if args.method != "implicit_euler":
            raise ParameterError(
                f"--method {args.method} cannot run with a look-up table (implicit_euler only)"
            )
    layout = _table_layout(args, preset, need_table)
    target = getattr(args, "target", None)
    if target and args.input:
        raise ParameterError(
            "give either --target (the outputs to track) or --input/--signal (whose forward output "
            "becomes the target), not both"
        )
    _resolve_signal_options(args)
    n_rows = 14 if command == "invert" else 10
    if args.input or target:
        t, u = _read_input(args, preset) if args.input else (None, None)
        if target:
            t, y = _read_target(args, preset)
        dt = _file_step(t, args) if (layout and preset.kind != "sma") else args.dt
        n_times = t.size
    else:
        dt = args.dt_value if (layout or args.dt is not None) else None
        n_times = _signal_length(args) or 3000
    parts = _estimate(args, preset, n_times, layout, n_rows)
    out_bytes = 25.0 * n_rows * n_times * (1 + bool(getattr(args, "mat", False)))
    check_memory(parts, hint="use a smaller --grid, a larger --dt or a shorter --duration")
    outputs = _Outputs(args.out, names, overwrite=args.overwrite, est_bytes=out_bytes)
    model = _build_model(args, preset, layout, dt)
    if not (args.input or target):
        t, u = _builtin_signal(args, preset, model, command)
    if target:
        return preset, model, t, None, y, outputs
    return preset, model, t, u, None, outputs


def _read_target(args, preset):
    from .io import read_signal

    name = args.output or ("strain" if preset.kind in ("ferro90", "sma") else "polarization")
    d = read_signal(args.target, ("t", "y"), aliases={"y": (name, f"{name}_C_per_m2", f"target_{name}")})
    ignored = [
        f"--{n}" for n in ("signal", "amplitude", "offset", "frequency", "duration") if n in args.given
    ]
    if ignored:
        _warn(f"{', '.join(ignored)} ignored: the target comes from --target {args.target}")
    return d["t"], d["y"]


# ---------------------------------------------------------------------------- progress
#: cells x steps above which simulate/invert run in chunks under a progress bar (~2 s)
PROGRESS_WORK = 2e7


def _chunks(n: int, quiet: bool, work: float, label: str):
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


def _join(parts, names, **extra):
    """One result from chunk results whose first sample repeats the previous chunk's last."""
    from dataclasses import replace

    def cat(name):
        first = getattr(parts[0], name)
        return np.concatenate([first] + [getattr(p, name)[..., 1:] for p in parts[1:]], axis=-1)

    return replace(parts[-1], **{n: cat(n) for n in names}, **extra)


def _cells(model) -> int:
    return int(np.prod(model.state_shape))


def _simulate_chunked(model, t, u, initial_state, quiet):
    """``model.simulate`` in chunks continuing from each final state (same numbers)."""
    work = t.size * _cells(model)
    state, parts = initial_state, []
    for a, b in _chunks(t.size, quiet, work, "simulating"):
        r = model.simulate(t[a : b + 1], u[..., a : b + 1], initial_state=state)
        parts.append(r)
        state = r.final_state
    if len(parts) == 1:
        return parts[0]
    names = ["timepts", "inputs", "outputs", "integrals"]
    if parts[0].quantized_inputs is not None:
        names.append("quantized_inputs")
    return _join(parts, names, n_clamped=sum(p.n_clamped for p in parts))


def _response_columns(resp):
    """CSV column names of a HysteresisResponse (name_unit, as ``to_csv`` writes) and its data."""

    def col(n, u):
        return f"{n}_{u.replace('/', '_per_').replace('^', '')}" if u != "-" else n

    names = ["time_s"] + [
        col(n, u)
        for n, u in zip(
            resp.input_names + resp.output_names, resp.input_units + resp.output_units, strict=True
        )
    ]
    return names, np.vstack([resp.timepts, resp.inputs, resp.outputs])


# ---------------------------------------------------------------------------- demo
def _demo(args) -> int:
    from .models import Ferroelectric180
    from .params import GridParams, load_preset

    _check_common(args)
    preset = load_preset(args.preset)
    names = ("demo.csv", "demo_loop.png", "demo_timeseries.png")
    outputs = _Outputs(args.out, names, overwrite=args.overwrite)
    from ._memory import check_memory, grid_bytes, signal_bytes

    dt = 1e-3
    n = math.floor(args.duration / dt + 0.5) + 1
    if n < 3:
        raise ParameterError(f"--duration {args.duration:g} s is shorter than two steps of {dt:g} s")
    g = (args.grid, args.grid) if args.grid else (preset.grid.n_interaction, preset.grid.n_coercive)
    check_memory(
        {f"grid {g[0]} x {g[1]}": grid_bytes(*g), f"{n} samples": signal_bytes(n, 8)},
        hint="use a smaller --grid or a shorter --duration",
    )
    grid = GridParams(args.grid, args.grid) if args.grid else preset.grid
    model = Ferroelectric180.from_preset(preset, grid=grid)
    # A 1 Hz field whose amplitude decays from 2 to 0.4 MV/m: major loop plus minor loops,
    # from the same default initial state as simulate/invert (the model's first, 'poled').
    t = dt * np.arange(n)
    amp = 2e6 * (1.0 - 0.8 * t / t[-1])
    u = amp * np.sin(2 * np.pi * t)
    t0 = time.perf_counter()
    model.simulate(t[:2], u[:2])  # loads the compiled kernel (from the cache) or compiles it
    load = time.perf_counter() - t0
    t0 = time.perf_counter()
    resp = model.simulate(t, u)
    elapsed = time.perf_counter() - t0
    _check_outputs(t, resp.outputs, "polarization values")
    from .io import write_csv
    from .plot import plot_loop, plot_timeseries

    checkpoint()
    write_csv(outputs.stage("demo.csv"), *_response_columns(resp))
    fig = plot_loop(resp, lw=1.0)
    ni, nc = model.grid.shape
    fig.axes[0].set_title(f"{preset.name}: {model.rates} rates, {ni}x{nc} grid")
    _savefig(fig, outputs.stage("demo_loop.png"))
    _savefig(plot_timeseries(resp), outputs.stage("demo_timeseries.png"))
    written = outputs.commit()
    P = resp.polarization
    _say(args, model.describe())
    _say(
        args,
        f"simulated {t.size} steps of {dt * 1e3:g} ms in {elapsed:.2f} s (kernel load/compile {load:.2f} s)",
    )
    line = f"polarization range [{P.min():.4f}, {P.max():.4f}] C/m^2"
    k = int(np.argmax(u))  # the first positive peak, then the next zero crossing of E
    down = np.nonzero((u[k:-1] > 0) & (u[k + 1 :] <= 0))[0]
    if down.size:
        j = k + int(down[0]) + 1
        line += (
            f"; remanence P(E=0 at t = {t[j]:.3f} s, after a {u[k] / 1e6:.2f} MV/m peak) = {P[j]:.4f} C/m^2"
        )
    _say(args, line)
    _say(args, "wrote " + ", ".join(str(w) for w in written))
    return 0


def _parser_demo(sub) -> None:
    d = sub.add_parser("demo", help="simulate the default PZT 180-degree model; write CSV and PNG")
    d.add_argument("--out", default="hemkit-demo", help="output directory (default: hemkit-demo)")
    d.add_argument("--preset", default="pzt_180deg_smith2005", help="180-degree preset name or TOML path")
    d.add_argument("--grid", type=int, default=None, help="N for an N x N grid (default: preset's)")
    d.add_argument("--duration", type=float, default=3.0, help="simulated time [s] (default 3)")
    _add_run_flags(d)
    d.set_defaults(func=_demo)


# ---------------------------------------------------------------------------- presets
def _presets(args) -> int:
    from .params import list_presets, load_preset

    if args.name:
        p = load_preset(args.name)
        print(f"{p.name}: {p.kind}, rates={p.rates}, source: {p.source}")
        for section in ("material", "densities", "grid", "input", "actuator"):
            value = getattr(p, section)
            if value is not None:
                print(f"  [{section}] {value}")
    else:
        for n in list_presets():
            p = load_preset(n)
            print(f"{n}\t{p.kind}\t{p.source}")
    return 0


def _parser_presets(sub) -> None:
    p = sub.add_parser("presets", help="list shipped presets, or show one")
    p.add_argument("name", nargs="?", help="preset to show")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_presets)


# ---------------------------------------------------------------------------- simulate
def _simulate(args) -> int:
    names = ["simulate.csv"] + (["simulate.mat"] if args.mat else [])
    names += ["simulate_loop.png", "simulate_timeseries.png"] if args.plot else []
    preset, model, t, u, _, outputs = _prepare(args, "simulate", names)
    resp = _simulate_chunked(model, t, u, args.initial_state, args.quiet)
    _check_outputs(t, resp.outputs, "outputs")
    _check_input_range(preset, u)
    from .io import write_csv

    checkpoint()
    write_csv(outputs.stage("simulate.csv"), *_response_columns(resp))
    if args.mat:
        from .io import write_mat

        write_mat(
            outputs.stage("simulate.mat"),
            t=resp.timepts,
            inputs=resp.inputs,
            outputs=resp.outputs,
            output_names=list(resp.output_names),
        )
    if args.plot:
        from .plot import plot_loops, plot_timeseries

        fig = plot_loops(resp)  # every output against every varying input, labels from the result
        _savefig(fig, outputs.stage("simulate_loop.png"))
        _savefig(plot_timeseries(resp), outputs.stage("simulate_timeseries.png"))
    written = outputs.commit()
    _say(args, model.describe())
    _say(args, f"simulated {t.size} samples; wrote " + ", ".join(str(w) for w in written))
    return 0


def _parser_simulate(sub) -> None:
    sim = sub.add_parser(
        "simulate",
        help="run a model on an input signal; write CSV (and .mat, PNG)",
        description="Run a model on --input FILE or a built-in --signal. " + _OUT_POLICY,
    )
    _add_model_args(sim)
    sim.add_argument(
        "--table",
        choices=("naive", "shifted", "interleaved"),
        help="use a look-up table (the time step is --dt, or the input file's step)",
    )
    sim.add_argument(
        "--method",
        choices=METHODS,
        help="time integration (default implicit_euler; bdf2: variable-step BDF2; slow_input: "
        "the athermal slow-input rule, 180-degree with --rates athermal)",
    )
    sim.set_defaults(func=_simulate)


# ---------------------------------------------------------------------------- invert
def _invert(args) -> int:
    from .exceptions import HemkitWarning
    from .inverse import invert

    names = ["invert.csv"] + (["invert.mat"] if args.mat else []) + (["invert.png"] if args.plot else [])
    preset, model, t, u, y, outputs = _prepare(args, "invert", names)
    sma = preset.kind == "sma"
    if y is None:  # the target is the forward output of --input / --signal
        ref = _simulate_chunked(model, t, u, args.initial_state, True)
        _check_outputs(t, ref.outputs, "forward outputs")
        _check_input_range(preset, u)
        kind90 = preset.kind == "ferro90"
        y = ref.strain if (sma or args.output == "strain" or kind90 and not args.output) else ref.polarization
    kw = {"initial_state": args.initial_state, "warm_start": args.warm_start}
    if args.output:
        kw["output"] = args.output
    if sma:
        if args.stress is None:
            raise ParameterError("the SMA temperature inverse needs --stress PA")
        kw["stress"] = args.stress
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        resp = _invert_chunked(invert, model, t, y, kw, args.quiet)
    # The chunks each warn about their own infeasible steps: report the run's totals once.
    n_inf, n_non = int(resp.infeasible.sum()), int(resp.nonmonotone.sum())
    for w in caught:
        text = str(w.message)
        if issubclass(w.category, HemkitWarning) and ("infeasible" in text or "non-monotone" in text):
            continue
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    if n_inf:
        _warn(
            f"{n_inf} of {t.size - 1} target(s) were infeasible at their step (outside what any input "
            "level can produce); the saturating input was used (column 'infeasible' of invert.csv)"
        )
    if n_non:
        _warn(
            f"{n_non} of {t.size - 1} step(s) met a non-monotone bracket; the best input evaluated was "
            "used (column 'nonmonotone' of invert.csv)"
        )
    _check_outputs(t, np.vstack([resp.inputs, resp.outputs]), "inverse inputs/outputs")
    from .io import write_csv

    checkpoint()
    cols = [
        "time_s",
        f"target_{resp.output_name}",
        f"input_{resp.input_name}",
        f"output_{resp.output_name}",
        "forward_calls",
        "infeasible",
        "nonmonotone",
        "exact",
    ]
    data = np.vstack(
        [
            resp.timepts,
            resp.targets,
            resp.inputs,
            resp.outputs,
            resp.forward_calls,
            resp.infeasible,
            resp.nonmonotone,
            resp.exact,
        ]
    )
    write_csv(outputs.stage("invert.csv"), cols, data, int_columns=(4, 5, 6, 7))
    if args.mat:
        from .io import write_mat

        write_mat(
            outputs.stage("invert.mat"),
            t=resp.timepts,
            targets=resp.targets,
            inputs=resp.inputs,
            outputs=resp.outputs,
            infeasible=resp.infeasible.astype(np.uint8),
        )
    if args.plot:
        from .plot import plot_inverse

        _savefig(plot_inverse(resp), outputs.stage("invert.png"))
    written = outputs.commit()
    worst = float(np.abs(resp.residuals[1:]).max())
    _say(
        args,
        f"inverted {t.size - 1} steps: max |residual| {worst:.3e}, "
        f"{resp.mean_forward_calls:.2f} evaluations per step (worst case "
        f"{resp.worst_case_calls}), {n_inf} infeasible, {n_non} non-monotone",
    )
    _say(args, "wrote " + ", ".join(str(w) for w in written))
    return 0


def _invert_chunked(invert, model, t, y, kw, quiet):
    """``invert`` in chunks continuing from each final state.

    The target at a chunk joint is the previous chunk's last sample, so every target is
    inverted once.
    """
    work = t.size * _cells(model) * 8
    parts = []
    kw = dict(kw)
    state = kw.pop("initial_state")
    for a, b in _chunks(t.size, quiet, work, "inverting"):
        r = invert(model, t[a : b + 1], y[a : b + 1], initial_state=state, **kw)
        parts.append(r)
        state = r.final_state
    if len(parts) == 1:
        return parts[0]
    names = (
        "timepts",
        "targets",
        "inputs",
        "outputs",
        "forward_calls",
        "infeasible",
        "nonmonotone",
        "exact",
        "levels",
    )
    return _join(parts, names)


def _parser_invert(sub) -> None:
    inv = sub.add_parser(
        "invert",
        help="inverse compensator on a target signal; write CSV with flags",
        description="Find the inputs that make the model track a target. The target is --target "
        "(CSV t,y; or a simulate.csv, whose output column is read), or the forward output of --input / "
        "--signal (not both). Writes invert.csv with the inputs, achieved outputs, forward calls and "
        "the infeasible/nonmonotone/exact flags. The time step is --dt, or the file's step. "
        "The default 90-degree signal is a sine in [0, 2] MV/m (the strain inverse searches E >= 0). "
        + _OUT_POLICY,
    )
    _add_model_args(inv)
    inv.add_argument("--target", help="target CSV with columns t,y (else: the forward output of --signal)")
    inv.add_argument("--output", choices=("polarization", "strain"), help="output to track")
    inv.add_argument("--warm-start", dest="warm_start", action="store_true", help="warm-started bisection")
    inv.add_argument("--table", choices=("naive", "shifted"), help="table layout (default shifted)")
    inv.set_defaults(func=_invert)


# ---------------------------------------------------------------------------- reproduce
def _reproduce(args) -> int:
    from .reproduce import CHAPTERS, reproduce

    chapters = list(CHAPTERS) if args.chapter == "all" else [args.chapter]
    outputs = _Outputs(args.out, ["report.md"], overwrite=args.overwrite)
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
        written = outputs.commit() if overwrite else _commit_report_last(outputs)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    _say(args, f"wrote {written[-1]} and its {len(written) - 1} figures and tables")
    return 0


@_writes_folder("control.csv")
def _control(args, out: Path) -> int:
    """Closed loop from a TOML spec (``hemkit control spec.toml``); see docs/control.md."""
    from .exceptions import HemkitWarning
    from .io import read_signal
    from .loop import load_control_spec, simulate_from_spec

    spec = load_control_spec(args.spec) if args.spec else {}
    if args.grid is not None:
        spec.setdefault("plant", {})["grid"] = args.grid
    ref = None
    if args.reference:
        d = read_signal(args.reference, ("t", "y"))
        ref = (d["t"], d["y"])
    t0 = time.perf_counter()
    with warnings.catch_warnings():  # said below in a plain sentence
        warnings.filterwarnings("ignore", "closed loop: the inverse saturated", HemkitWarning)
        resp = simulate_from_spec(spec, ref)
    elapsed = time.perf_counter() - t0
    resp.to_csv(out / "control.csv")
    if args.mat:
        resp.to_mat(out / "control.mat")
    if args.plot:
        from .plot import plot_closed_loop_field, plot_inversion_error, plot_tracking

        case = [("closed loop", resp)]
        _savefig(plot_tracking(case), out / "control_tracking.png")
        _savefig(plot_inversion_error(case), out / "control_inversion_error.png")
        _savefig(plot_closed_loop_field(case), out / "control_field.png")
    ch = resp.chatter()
    it = resp.iteration_stats()
    _say(args, f"{resp.controller}: {resp.timepts.size} steps, control every {resp.control_every}, "
               f"{resp.coupling} coupling ({resp.method}), {resp.engine} engine, "
               f"{elapsed:.2f} s")  # fmt: skip
    _say(args, f"max |e| = {resp.max_abs_inversion_error:.4g} (b max|e| = {resp.max_abs_be:.4g} 1/s); "
               f"rms tracking error {ch['rms_tracking_error']:.4g}, "
               f"max {ch['max_tracking_error']:.4g}")  # fmt: skip
    _say(args, f"field TV {ch['field_total_variation'] / 1e6:.4g} MV/m, {ch['field_reversals_per_s']:.1f} "
               f"reversals/s; iterations mean {it['mean']:.2f} max {it['max']}; {it['cycled']} updates "
               f"without a fixed point (cycled, expected for the sign law), "
               f"{it['max_iter']} hit max_iter")  # fmt: skip
    if resp.n_infeasible:
        _say(args, f"reference NOT tracked where out of reach: {resp.saturation_summary()}")
    _say(args, f"wrote {Path(args.out) / 'control.csv'}")
    return 0


@_writes_folder("report.md", "scores.csv")
def _compare(args, out: Path) -> int:
    """``hemkit compare``: HEM, PI, GPI and Preisach fitted to the same records."""
    from .classical.compare import compare, write_report

    if args.seeds is not None and args.seeds < 1:
        raise ParameterError(f"--seeds must be >= 1, got {args.seeds}")
    if args.relaxation_time <= 0:
        raise ParameterError(f"--relaxation-time must be > 0, got {args.relaxation_time}")
    seeds = None if args.seeds is None else list(range(args.seeds))
    progress = None if args.quiet else (lambda i, n, label: print(f"[{i + 1}/{n}] fitting on {label}"))
    result = compare(fast=args.fast, seeds=seeds, relaxation_time=args.relaxation_time, progress=progress)
    report = write_report(result, out)
    for sentence in result.sentences():
        _say(args, sentence)
    _say(args, f"wrote {Path(args.out) / report.name}, scores.csv and figures ({result.seconds:.1f} s)")
    return 0


@_writes_folder("optimal_control.csv", "summary.json", "optimal_control.png")
def _optimize(args, out: Path) -> int:
    """``hemkit optimize``: an optimal tracking problem from a TOML spec."""
    import json
    import tomllib

    from .controllers.optimal import problem_from_spec, solve_tracking
    from .plot import plot_uncertain_tracking

    path = Path(args.spec)
    if not path.is_file():
        raise ParameterError(f"no spec file {path}")
    try:
        spec = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: malformed TOML: {exc}") from None
    problem, options = problem_from_spec(spec, executor="serial" if args.serial else None)
    res = solve_tracking(problem, **options)
    res.to_csv(out / "optimal_control.csv")
    (out / "summary.json").write_text(json.dumps(res.summary(), indent=2), encoding="utf-8")
    fig = plot_uncertain_tracking([[(f"{path.stem}: J = {res.value:.3e}", res)]])
    _savefig(fig, out / "optimal_control.png")
    _say(args, f"J = {res.value:.4e} (start {res.initial_value:.4e}), {res.n_iterations} iterations, "
               f"{res.seconds:.1f} s, {res.message}; wrote {args.out}/optimal_control.csv, summary.json, "
               "optimal_control.png")  # fmt: skip
    return 0


@_writes_folder("fitted.toml", "report.md")
def _calibrate(args, out: Path) -> int:
    """``hemkit calibrate``: least-squares (and optionally Bayesian) fit to measured records."""
    from .calibrate import Nuisance, fit, read_record, sample_posterior
    from .params import load_preset

    for name in ("samples", "chains", "starts"):  # checked before the (long) least-squares fit
        if getattr(args, name) < 1:
            raise ParameterError(f"--{name} must be >= 1, got {getattr(args, name)}")
    preset = load_preset(args.model)
    sma = preset.kind == "sma"

    def pairs(items, what):
        out = {}
        for item in items or []:
            name, sep, value = item.partition("=")
            if not sep:
                form = "NAME=LO:HI" if what == "bounds" else "NAME=VALUE"
                raise ParameterError(f"--{what} expects {form}, got {item!r}")
            try:
                if what == "bounds":
                    lo, _, hi = value.partition(":")
                    out[name.strip()] = (float(lo), float(hi))
                else:
                    out[name.strip()] = float(value)
            except ValueError:
                raise ParameterError(f"--{what} {item!r}: not a number") from None
        return out

    default_in, default_meas = (
        (("stress", "temperature"), ("strain",)) if sma else (("u",), ("polarization",))
    )
    inputs = tuple(args.inputs.split(",")) if args.inputs else default_in
    outputs = tuple(args.outputs.split(","))
    measures = tuple(args.measures.split(",")) if args.measures else default_meas
    if len(measures) != len(outputs):
        raise ParameterError(
            f"--measures names {len(measures)} output(s), --outputs {len(outputs)} column(s)"
        )
    in_scale = out_scale = 1.0
    if args.thickness is not None or args.area is not None:
        if args.thickness is None or args.area is None or sma:
            raise ParameterError("charge-voltage data need --thickness [m] and --area [m^2] (ferroelectric)")
        if args.thickness <= 0 or args.area <= 0:
            raise ParameterError("--thickness and --area must be > 0")
        in_scale, out_scale = 1.0 / args.thickness, 1.0 / args.area
    nuisance = Nuisance.parse(args.nuisance)
    records = [
        read_record(
            path,
            inputs=inputs,
            outputs=outputs,
            output_names=measures,
            time=args.time,
            input_scale=in_scale,
            output_scale=out_scale,
            nuisance=nuisance,
            initial_state=args.initial_state,
        )
        for path in args.data
    ]
    if len({r.name for r in records}) != len(records):
        records = [r.replace(name=f"{r.name}_{k}") for k, r in enumerate(records)]
    options = {"bounds": pairs(args.bounds, "bounds"), "start": pairs(args.start, "start")}
    if args.grid:
        options["grid"] = args.grid
    for key in ("rates", "method", "nominal_rate"):
        if getattr(args, key) is not None:
            options[key] = getattr(args, key)
    if args.range_margin is not None:
        margin = args.range_margin.strip().lower()
        try:
            options["range_margin"] = (
                None if margin == "none" else margin if margin == "auto" else float(margin)
            )
        except ValueError:
            raise ParameterError(
                f"--range-margin takes a number >= 1 or 'none', got {args.range_margin!r}"
            ) from None
    t0 = time.perf_counter()
    if args.quiet:
        res = fit(records, preset, args.fit, starts=args.starts, seed=args.seed, **options)
    else:
        from rich.console import Console

        with Console(stderr=True).status("least-squares fit ..."):
            res = fit(records, preset, args.fit, starts=args.starts, seed=args.seed, **options)
    _say(args, f"least squares: {res.nfev} simulations in {time.perf_counter() - t0:.2f} s ({res.message})")
    _say(args, res.summary())
    res.to_toml(out / "fitted.toml")
    from .plot import plot_chains, plot_fit, plot_marginals, plot_pairs, plot_residuals

    figs = {"fit.png": plot_fit(res), "residuals.png": plot_residuals(res)}
    post = None
    if args.bayes:
        t1 = time.perf_counter()
        kw = {"n_samples": args.samples, "chains": args.chains, "backend": args.backend, "seed": args.seed}
        if args.quiet:
            post = sample_posterior(res, **kw)
        else:
            from rich.progress import Progress

            with Progress(transient=True) as bar:
                task = bar.add_task(f"{args.backend} chain", total=1.0)
                post = sample_posterior(res, progress=lambda i, n: bar.update(task, completed=i / n), **kw)
        _say(args, f"posterior: {post.flat.shape[0]} kept samples in {time.perf_counter() - t1:.1f} s")
        _say(args, post.report())
        post.to_npz(out / "samples.npz")
        figs.update(
            {
                "chains.png": plot_chains(post),
                "marginals.png": plot_marginals(post),
                "pairs.png": plot_pairs(post),
            }
        )
        # 95% prediction band of the first record's first output (nuisance terms included)
        from .calibrate import predict
        from .plot import plot_prediction_bands

        rec0 = records[0]
        group = rec0.output_names[0]
        gi = post.groups.index(group)
        sd = float(np.sqrt(post.sigma2[..., gi].mean())) if post.sigma2 is not None else res.sigma[group]
        bands = predict(
            lambda z: res.problem.predictions_by_record(z)[0][0],
            post.flat_z,
            n_draws=100,
            noise_std=sd,
            seed=args.seed,
        )
        x = rec0.timepts if rec0.timepts is not None else np.arange(rec0.n_times)
        cls = res.problem.cls
        unit = cls.output_units[cls.output_names.index(rec0.output_names[0])]
        xlabel = "time [s]" if rec0.timepts is not None else "sample"
        figs["prediction.png"] = plot_prediction_bands(
            bands, x, data=rec0.outputs[0], xlabel=xlabel, ylabel=f"{rec0.output_names[0]} [{unit}]"
        )
        inside = float(np.mean((bands.lower <= rec0.outputs[0]) & (rec0.outputs[0] <= bands.upper)))
    for name, fig in figs.items():
        fig.savefig(out / name, dpi=110)
    lines = [
        f"# hemkit calibrate: {preset.name}",
        "",
        f"Data: {', '.join(str(p) for p in args.data)} ({sum(r.n_times for r in records)} samples); "
        f"model {preset.kind}, rates {res.problem.rates}, method {res.problem.method}, grid "
        f"{res.problem.grid.n_interaction}x{res.problem.grid.n_coercive}; nuisance: "
        f"{', '.join(nuisance.names) or 'none'}.",
        "",
        f"Grid ranges held fixed during the fit (--range-margin): F_c in "
        f"[{res.problem.grid.coercive_range[0]:.4g}, {res.problem.grid.coercive_range[1]:.4g}], "
        f"E_I in [{res.problem.grid.interaction_range[0]:.4g}, {res.problem.grid.interaction_range[1]:.4g}]. "
        "The fitted model is the preset on these nodes (fitted.toml keeps them); data simulated on "
        "other nodes of a coarse grid differ by the quadrature error, which the fit absorbs into the "
        "parameters: use a finer --grid to make that bias small."
        if res.problem.grid.coercive_range is not None and res.problem.grid.interaction_range is not None
        else "Grid ranges: those of the preset (they move with the density parameters).",
        "",
        "## Least squares",
        "",
        f"{res.nfev} simulations, {res.elapsed:.2f} s, {res.message}"
        + (" **Warning: J^T J is singular; some parameters are not identifiable.**" * res.rank_deficient),
        "",
        "| parameter | estimate | std | 95% interval |",
        "|---|---|---|---|",
    ]
    lines += [
        f"| {n} | {res.values[n]:.6g} | {res.std[n]:.3g} | [{res.intervals[n][0]:.6g}, "
        f"{res.intervals[n][1]:.6g}] |"
        for n in res.names
    ]
    lines += [
        "",
        *[f"Noise sigma ({g}): {res.sigma[g]:.4g}; rmse {res.rmse[g]:.4g}." for g in res.sigma],
        "",
        "![fit](fit.png)",
        "",
        "![residuals](residuals.png)",
        "",
    ]
    if post is not None:
        s = post.summary()
        lines += [
            "## Posterior",
            "",
            f"Backend {post.backend}, {len(post.chains)} chain(s), acceptance rate "
            f"{post.acceptance_rate:.3f}, burn-in {post.burn_in}; samples in samples.npz.",
            "",
            "| parameter | mean | std | 95% interval | IAT | ESS | R-hat |",
            "|---|---|---|---|---|---|---|",
        ]
        lines += [
            f"| {n} | {v['mean']:.6g} | {v['std']:.3g} | [{v['lower']:.6g}, {v['upper']:.6g}] | "
            f"{v['iat']:.1f} | {v['ess']:.0f} | {v['rhat']:.3f} |"
            for n, v in s.items()
        ]
        lines += [
            "",
            "![marginals](marginals.png)",
            "",
            "![chains](chains.png)",
            "",
            "![pairs](pairs.png)",
            "",
            f"95% prediction band (parameters and noise) of {records[0].name}: it contains "
            f"{100 * inside:.1f}% of the measured samples.",
            "",
            "![prediction](prediction.png)",
            "",
        ]
    (out / "report.md").write_text("\n".join(lines), encoding="utf-8")
    final = Path(args.out)
    _say(args, f"wrote {final / 'fitted.toml'}, {final / 'report.md'} and {len(figs)} figure(s)")
    return 0


def _commit_report_last(outputs: _Outputs) -> list[Path]:
    """Commit with figures replaced and report.md refused if it appeared meanwhile."""
    from .io import commit

    *figures, (rtmp, rfinal) = outputs.staged
    outputs.staged = figures
    done = outputs.commit()
    _ACTIVE.append(outputs)
    outputs.staged = [(rtmp, rfinal)]
    with _deferred_interrupts():
        commit(rtmp, rfinal, overwrite=False)
    outputs.staged = []
    _ACTIVE.remove(outputs)
    return done + [rfinal]


def _parser_reproduce(sub) -> None:
    rep = sub.add_parser(
        "reproduce",
        help="regenerate the seed's figures and tables (Chapters 2-6) with report.md",
        description="Regenerate the seed's figures and tables with report.md. The files "
        "appear only when every item finished; a folder holding a report.md is refused "
        "unless --overwrite.",
    )
    from .reproduce import CHAPTERS

    rep.add_argument("chapter", choices=(*CHAPTERS, "all"))
    rep.add_argument("--out", default="hemkit-reproduce", help="output directory")
    rep.add_argument("--fast", action="store_true", help="small grids and short signals (seconds)")
    _add_run_flags(rep, memory=False)
    rep.set_defaults(func=_reproduce)


# ---------------------------------------------------------------------------- parser
_OUT_POLICY = (
    "Outputs appear only when the run succeeded (written to temporary files in --out, then renamed); "
    "existing files are never replaced unless --overwrite."
)


def _add_run_flags(p, *, memory: bool = True) -> None:
    p.add_argument("--overwrite", action="store_true", help="replace existing output files")
    if memory:
        p.add_argument(
            "--no-memory-check",
            dest="no_memory_check",
            action="store_true",
            help="run even if the memory estimate exceeds the available memory (experts)",
        )
    p.add_argument("--quiet", action="store_true", help="print nothing on success")


def _add_model_args(p, need_input: bool = True) -> None:
    p.add_argument("preset", help="preset name (hemkit presets) or TOML parameter file")
    src = p.add_mutually_exclusive_group()
    if need_input:
        src.add_argument(
            "--input",
            help="input CSV (columns t,u or t,stress,temperature; the names "
            "hemkit writes, time_s,field_V_per_m,..., are accepted too) or .mat file",
        )
    src.add_argument(
        "--signal",
        choices=SIGNALS,
        default=None,
        help="built-in input signal: %(choices)s (default sine; minor-loops and creep are "
        "fixed sequences that ignore --duration/--frequency)",
    )
    p.add_argument("--amplitude", type=float, help="signal amplitude [V/m or K] (default 2e6; SMA 50)")
    p.add_argument("--offset", type=float, help="signal offset [V/m or K] (default 0; SMA 340)")
    p.add_argument("--frequency", type=float, default=None, help="signal frequency [Hz] (default 1)")
    p.add_argument("--duration", type=float, default=None, help="signal duration [s] (default 2)")
    p.add_argument("--dt", type=float, default=None, help=f"time step [s] (default {DEFAULT_DT:g})")
    p.add_argument("--stress", type=float, help="constant stress [Pa] (SMA)")
    p.add_argument("--grid", type=int, help="N for an N x N grid, N >= 1 (default: the preset's)")
    p.add_argument(
        "--rates",
        choices=RATES,
        help="rate law: %(choices)s (default: the preset's; "
        "90-degree: activation/athermal; SMA: thermal/athermal)",
    )
    p.add_argument(
        "--initial-state",
        dest="initial_state",
        default=None,
        choices=INITIAL_STATES,
        help="initial state: %(choices)s (default: the model's first, 'poled' for ferroelectric "
        "models and 'austenite' for SMA; 'ninety' is 90-degree only)",
    )
    p.add_argument("--out", default="hemkit-out", help="output directory (default hemkit-out)")
    p.add_argument("--mat", action="store_true", help="also write a MATLAB .mat file")
    p.add_argument("--plot", action="store_true", help="also write PNG figures")
    _add_run_flags(p)


def _parser_control(sub) -> None:
    ctl = sub.add_parser(
        "control",
        help="closed-loop sliding mode control of the PZT rod from a TOML spec; write CSV",
        description="Run the sampled-data closed loop (seed Ch. 4) described by a TOML spec with "
        "[plant], [inverse], [controller], [loop], [reference] sections (docs/control.md); without a "
        "spec, the seed's sec. 4.4 case 1. Writes control.csv (and .mat, PNG).",
    )
    ctl.add_argument("spec", nargs="?", help="TOML controller/loop specification")
    ctl.add_argument("--reference", help="reference CSV with columns t,y (overrides [reference])")
    ctl.add_argument("--grid", type=int, default=None, help="N for an N x N grid (default: preset's)")
    ctl.add_argument("--out", default="hemkit-control", help="output directory (default: hemkit-control)")
    ctl.add_argument("--mat", action="store_true", help="also write control.mat")
    ctl.add_argument("--plot", action="store_true", help="also write tracking/error/field PNGs")
    _add_run_flags(ctl, memory=False)
    ctl.set_defaults(func=_control)


def _parser_compare(sub) -> None:
    cmp_ = sub.add_parser("compare", help="fit HEM, PI, GPI and Preisach to the same records; write a report")
    cmp_.add_argument("--out", default="hemkit-compare", help="output directory (default hemkit-compare)")
    cmp_.add_argument("--fast", action="store_true", help="coarse grids, short records (seconds)")
    cmp_.add_argument("--seeds", type=int, default=None, help="noise seeds (default 2 fast, 3 full)")
    cmp_.add_argument("--relaxation-time", dest="relaxation_time", type=float, default=7.0,
                      help="relaxation time tau [s] of the true HEM (default 7)")  # fmt: skip
    _add_run_flags(cmp_, memory=False)
    cmp_.set_defaults(func=_compare)


def _parser_optimize(sub) -> None:
    opt = sub.add_parser("optimize", help="solve an optimal tracking problem (seed ch. 6) from a TOML spec")
    opt.add_argument("spec", help="TOML problem spec (docs/optimal-control.md)")
    opt.add_argument("--out", default="hemkit-optimize", help="output directory")
    opt.add_argument("--serial", action="store_true", help="no thread pool for the collocation runs")
    _add_run_flags(opt, memory=False)
    opt.set_defaults(func=_optimize)


def _parser_calibrate(sub) -> None:
    cal = sub.add_parser(
        "calibrate",
        help="fit model parameters to measured records (least squares, optional DRAM posterior)",
        description="Fit material/density parameters (and nuisance terms) of PRESET to one or more "
        "measured records (CSV with a header, or .mat). Writes fitted.toml, report.md, figures and "
        "(--bayes) samples.npz.",
    )
    cal.add_argument("data", nargs="+", help="CSV or .mat record(s), fitted jointly")
    cal.add_argument("--model", required=True, help="start preset (name or TOML path)")
    cal.add_argument("--fit", required=True, help="comma-separated parameter names to fit")
    cal.add_argument("--bayes", action="store_true", help="also sample the posterior (DRAM)")
    cal.add_argument("--out", default="hemkit-calibrate", help="output directory")
    cal.add_argument("--inputs", help="input column(s) (default u; SMA stress,temperature)")
    cal.add_argument("--outputs", default="y", help="measured column(s) (default y)")
    cal.add_argument("--measures", help="model output(s) measured (default polarization; SMA strain)")
    cal.add_argument("--time", default="t", help="time column (default t; absent: quasi-static sweep)")
    cal.add_argument("--thickness", type=float, help="sample thickness [m]: inputs are volts")
    cal.add_argument("--area", type=float, help="electrode area [m^2]: outputs are coulombs")
    cal.add_argument("--nuisance", help="comma list of offset, drift, leakage, field_shift")
    cal.add_argument("--bounds", action="append", help="NAME=LO:HI (repeatable)")
    cal.add_argument("--start", action="append", help="NAME=VALUE start value (repeatable)")
    cal.add_argument("--grid", type=int, help="N for an N x N grid (default: the preset's)")
    cal.add_argument("--rates", help="rate law (default: the preset's)")
    cal.add_argument("--method", help="implicit_euler, bdf2 or slow_input")
    cal.add_argument(
        "--nominal-rate", dest="nominal_rate", type=float, help="sweep rate [1/s units] if no time"
    )
    cal.add_argument("--initial-state", dest="initial_state", default=None, help="named initial state")
    cal.add_argument(
        "--range-margin",
        dest="range_margin",
        help="fix the grid's truncation ranges at this multiple of the start densities' default ranges "
        "(default 1.5; 'none': the nodes move with the parameters, the same model as simulate; "
        "'auto': 1.5 for athermal rates and the slow-input rule, whose fits are piecewise constant "
        "with moving nodes, 'none' otherwise)",
    )
    cal.add_argument("--starts", type=int, default=1, help="least-squares starts (default 1)")
    cal.add_argument("--samples", type=int, default=10000, help="samples per chain (default 10000)")
    cal.add_argument("--chains", type=int, default=2, help="chains (default 2)")
    cal.add_argument("--backend", choices=("dram", "emcee"), default="dram", help="sampler (default dram)")
    cal.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    _add_run_flags(cal, memory=False)
    cal.set_defaults(func=_calibrate)


#: subcommand parser builders, in --help order; a new subcommand appends its own function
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
    old = signal.signal(signal.SIGINT, _on_sigint) if main_thread else None
    _SIGINT.update({"pending": False, "raise": True, "committed": False})
    try:
        with _warnings_as_lines(), _memory_scope(args):
            code = args.func(args)
        checkpoint()
        return code
    except KeyboardInterrupt:
        _discard_all()
        if _SIGINT.get("committed") and not _ACTIVE:  # Ctrl-C held during the final renames
            print("hemkit: interrupted (the outputs had already been written)", file=sys.stderr)
        else:
            print("hemkit: interrupted; partial outputs were removed", file=sys.stderr)
        return 130
    except (HemkitError, OSError, MemoryError) as exc:
        _discard_all()
        if isinstance(exc, MemoryError):
            msg = f"out of memory ({exc or 'allocation failed'}); use a smaller --grid or fewer samples"
        elif isinstance(exc, OSError) and not isinstance(exc, HemkitError):
            where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            msg = f"{where}{exc.strerror or exc}"
        else:
            msg = str(exc)
        print(f"hemkit: error: {_clean(msg)}", file=sys.stderr)
        return 2
    finally:
        _SIGINT["raise"] = False  # from here a Ctrl-C is only recorded: the outputs are complete
        if main_thread and old is not None:
            signal.signal(signal.SIGINT, old)


def _discard_all() -> None:
    with _deferred_interrupts():
        while _ACTIVE:
            _ACTIVE.pop().discard()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
