"""hemkit command line: a thin layer over the public API.

User errors (HemkitError, missing files) print one line to stderr and exit with status 2;
nothing else is caught.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from . import __version__
from .exceptions import HemkitError, ParameterError


def _say(args, *text):
    if not args.quiet:
        print(*text)


def _demo(args) -> int:
    from .models import Ferroelectric180
    from .params import GridParams, load_preset

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"--out {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    preset = load_preset(args.preset)
    grid = GridParams(args.grid, args.grid) if args.grid else preset.grid
    model = Ferroelectric180.from_preset(preset, grid=grid)
    # A 1 Hz field whose amplitude decays from 2 to 0.4 MV/m: major loop plus minor loops.
    dt = 1e-3
    t = np.arange(0.0, args.duration + dt / 2, dt)
    amp = 2e6 * (1.0 - 0.8 * t / t[-1])
    u = amp * np.sin(2 * np.pi * t)
    t0 = time.perf_counter()
    resp = model.simulate(t, u, initial_state="depoled")
    elapsed = time.perf_counter() - t0

    from .plot import plot_loop, plot_timeseries

    csv_path = resp.to_csv(out / "demo.csv")
    fig = plot_loop(resp, lw=1.0)
    ni, nc = model.grid.shape
    fig.axes[0].set_title(f"{preset.name}: {model.rates} rates, {ni}x{nc} grid")
    fig.savefig(out / "demo_loop.png", dpi=120)
    fig2 = plot_timeseries(resp)
    fig2.savefig(out / "demo_timeseries.png", dpi=120)
    P = resp.polarization
    _say(args, model.describe())
    _say(args, f"simulated {t.size} steps of {dt * 1e3:g} ms in {elapsed:.2f} s (including compilation)")
    _say(
        args,
        f"polarization range [{P.min():.4f}, {P.max():.4f}] C/m^2; remanence P(E=0 after +2 MV/m) "
        f"= {P[np.argmin(np.abs(t - 0.5))]:.4f} C/m^2",
    )
    _say(args, f"wrote {csv_path}, {out / 'demo_loop.png'}, {out / 'demo_timeseries.png'}")
    return 0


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


SIGNALS = ("sine", "triangle", "minor-loops", "creep")


def _model_from_args(args, *, need_table: bool):
    from .models import Ferroelectric90, Ferroelectric180, ShapeMemoryAlloy
    from .params import GridParams, load_preset

    preset = load_preset(args.preset)
    cls = {"ferro180": Ferroelectric180, "ferro90": Ferroelectric90, "sma": ShapeMemoryAlloy}[preset.kind]
    opts = {}
    if args.grid:
        opts["grid"] = GridParams(args.grid, args.grid)
    if args.rates:
        opts["rates"] = args.rates
    if need_table or args.table:
        opts["table"] = "rates" if preset.kind == "sma" else (args.table or "shifted")
        opts["dt"] = args.dt
    elif args.dt:
        opts["dt"] = args.dt
    return preset, cls.from_preset(preset, **opts)


def _signal(args, preset, model):
    """(timepts, inputs) from --input FILE or --signal NAME."""
    from .io import read_signal
    from .signals import biased_minor_loops, creep_signal, triangle_wave

    sma = preset.kind == "sma"
    if args.input:
        cols = ("t", "stress", "temperature") if sma else ("t", "u")
        d = read_signal(args.input, cols)
        u = np.vstack([d["stress"], d["temperature"]]) if sma else d["u"]
        return d["t"], u
    dt = args.dt
    if args.duration <= 0 or dt <= 0:
        raise ParameterError("--duration and --dt must be > 0")
    if args.signal == "minor-loops":
        t, u = biased_minor_loops(dt)
        u = u * (args.amplitude / 2e6) if args.amplitude else u
    elif args.signal == "creep":
        t, u = creep_signal(getattr(model.material, "relaxation_time", 0.07), dt)
    else:
        t = np.arange(0.0, args.duration + dt / 2, dt)
        amp = args.amplitude if args.amplitude is not None else (50.0 if sma else 2e6)
        off = args.offset if args.offset is not None else (340.0 if sma else 0.0)
        if args.signal == "sine":
            u = off + amp * np.sin(2 * np.pi * args.frequency * t)
        else:
            u = off + triangle_wave(t, amp, 1.0 / args.frequency)
    if sma:
        if args.stress is None:
            raise ParameterError("the SMA model needs --stress PA (constant stress) with --signal")
        u = np.vstack([np.full(t.size, args.stress), u])
    return t, u


def _prepare_out(path) -> Path:
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"--out {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    return out


#: cells x steps above which simulate/invert run in chunks under a progress bar (~2 s)
PROGRESS_WORK = 2e7


def _chunks(n: int, quiet: bool, work: float, label: str):
    """Index ranges [a, b] covering 0..n-1 with shared end points; a rich bar if the job is long."""
    pieces = 1 if (quiet or work < PROGRESS_WORK) else 40
    edges = np.unique(np.linspace(0, n - 1, pieces + 1).astype(int))
    ranges = list(zip(edges[:-1], edges[1:], strict=True))
    if pieces == 1:
        yield from ranges
        return
    from rich.progress import Progress

    with Progress(transient=True) as bar:
        task = bar.add_task(label, total=len(ranges))
        for r in ranges:
            yield r
            bar.advance(task)


def _join(parts, names, **extra):
    """One result from chunk results whose first sample repeats the previous chunk's last."""
    from dataclasses import replace

    def cat(name):
        first = getattr(parts[0], name)
        return np.concatenate([first] + [getattr(p, name)[..., 1:] for p in parts[1:]], axis=-1)

    return replace(parts[-1], **{n: cat(n) for n in names}, **extra)


def _simulate_chunked(model, t, u, initial_state, quiet):
    """``model.simulate`` in chunks continuing from each final state (same numbers)."""
    work = t.size * model._w.size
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


def _simulate(args) -> int:
    preset, model = _model_from_args(args, need_table=False)
    t, u = _signal(args, preset, model)
    resp = _simulate_chunked(model, t, u, args.initial_state, args.quiet)
    out = _prepare_out(args.out)
    written = [resp.to_csv(out / "simulate.csv")]
    if args.mat:
        from .io import write_mat

        written.append(
            write_mat(
                out / "simulate.mat",
                t=resp.timepts,
                inputs=resp.inputs,
                outputs=resp.outputs,
                output_names=list(resp.output_names),
            )
        )
    if args.plot:
        from .plot import plot_loops, plot_timeseries

        fig = plot_loops(resp)  # every output against every varying input, labels from the result
        fig.savefig(out / "simulate_loop.png", dpi=110)
        plot_timeseries(resp).savefig(out / "simulate_timeseries.png", dpi=110)
        written += [out / "simulate_loop.png", out / "simulate_timeseries.png"]
    _say(args, model.describe())
    _say(args, f"simulated {t.size} samples; wrote " + ", ".join(str(w) for w in written))
    return 0


def _invert(args) -> int:
    import warnings

    from .exceptions import HemkitWarning
    from .inverse import invert
    from .io import read_signal

    preset, model = _model_from_args(args, need_table=True)
    sma = preset.kind == "sma"
    if args.target:
        d = read_signal(args.target, ("t", "y"))
        t, y = d["t"], d["y"]
    else:
        t, u = _signal(args, preset, model)
        ref = model.simulate(t, u, initial_state=args.initial_state)
        y = (
            ref.strain
            if (sma or args.output == "strain" or preset.kind == "ferro90" and not args.output)
            else ref.polarization
        )
    kw = {"initial_state": args.initial_state, "warm_start": args.warm_start}
    if args.output:
        kw["output"] = args.output
    if sma:
        if args.stress is None:
            raise ParameterError("the SMA temperature inverse needs --stress PA")
        kw["stress"] = args.stress
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", HemkitWarning)
        resp = _invert_chunked(invert, model, t, y, kw, args.quiet)
    out = _prepare_out(args.out)
    written = [resp.to_csv(out / "invert.csv")]
    if args.mat:
        from .io import write_mat

        written.append(
            write_mat(
                out / "invert.mat",
                t=resp.timepts,
                targets=resp.targets,
                inputs=resp.inputs,
                outputs=resp.outputs,
                infeasible=resp.infeasible.astype(np.uint8),
            )
        )
    if args.plot:
        from .plot import plot_inverse

        plot_inverse(resp).savefig(out / "invert.png", dpi=110)
        written.append(out / "invert.png")
    worst = np.abs(resp.residuals[1:]).max()
    _say(
        args,
        f"inverted {t.size - 1} steps: max |residual| {worst:.3e}, "
        f"{resp.mean_forward_calls:.2f} evaluations per step (worst case "
        f"{resp.worst_case_calls}), {int(resp.infeasible.sum())} infeasible, "
        f"{int(resp.nonmonotone.sum())} non-monotone",
    )
    for w in caught:
        _say(args, f"warning: {w.message}")
    _say(args, "wrote " + ", ".join(str(w) for w in written))
    return 0


def _invert_chunked(invert, model, t, y, kw, quiet):
    """``invert`` in chunks continuing from each final state.

    The target at a chunk joint is the previous chunk's last sample, so every target is
    inverted once.
    """
    work = t.size * model._w.size * 8
    parts = []
    state = kw.pop("initial_state")
    for a, b in _chunks(t.size, quiet, work, "inverting"):
        r = invert(model, t[a : b + 1], y[a : b + 1], initial_state=state, **kw)
        parts.append(r)
        state = r.final_state
    if len(parts) == 1:
        return parts[0]
    names = ("timepts", "targets", "inputs", "outputs", "forward_calls", "infeasible", "nonmonotone",
             "exact", "levels")  # fmt: skip
    return _join(parts, names)


def _reproduce(args) -> int:
    from .reproduce import CHAPTERS, reproduce

    chapters = list(CHAPTERS) if args.chapter == "all" else [args.chapter]
    if args.quiet:
        report = reproduce(chapters, args.out, fast=args.fast)
    else:
        from rich.progress import Progress

        with Progress(transient=True) as bar:
            task = bar.add_task("reproducing", total=None)

            def progress(i, n, name):
                bar.update(task, total=n, completed=i, description=f"reproducing {name}")

            report = reproduce(chapters, args.out, fast=args.fast, progress=progress)
    _say(args, f"wrote {report} and its figures and tables")
    return 0


def _add_model_args(p, need_input: bool = True) -> None:
    p.add_argument("preset", help="preset name (hemkit presets) or TOML parameter file")
    src = p.add_mutually_exclusive_group()
    if need_input:
        src.add_argument("--input", help="input CSV (t,u or t,stress,temperature) or .mat file")
    src.add_argument("--signal", choices=SIGNALS, default="sine", help="built-in input signal (default sine)")
    p.add_argument("--amplitude", type=float, help="signal amplitude [V/m or K]")
    p.add_argument("--offset", type=float, help="signal offset [V/m or K]")
    p.add_argument("--frequency", type=float, default=1.0, help="signal frequency [Hz] (default 1)")
    p.add_argument("--duration", type=float, default=2.0, help="signal duration [s] (default 2)")
    p.add_argument("--dt", type=float, default=1e-3, help="time step [s] (default 1e-3)")
    p.add_argument("--stress", type=float, help="constant stress [Pa] (SMA)")
    p.add_argument("--grid", type=int, help="N for an N x N grid (default: the preset's)")
    p.add_argument("--rates", help="rate law (default: the preset's)")
    p.add_argument("--initial-state", dest="initial_state", default=None, help="named initial state")
    p.add_argument("--out", default="hemkit-out", help="output directory (default hemkit-out)")
    p.add_argument("--mat", action="store_true", help="also write a MATLAB .mat file")
    p.add_argument("--plot", action="store_true", help="also write PNG figures")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for documentation and tests)."""
    ap = argparse.ArgumentParser(prog="hemkit", description="Homogenized Energy Model toolkit.")
    ap.add_argument("--version", action="version", version=f"hemkit {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="simulate the default PZT 180-degree model; write CSV and PNG")
    d.add_argument("--out", default="hemkit-demo", help="output directory (default: hemkit-demo)")
    d.add_argument("--preset", default="pzt_180deg_smith2005", help="180-degree preset name or TOML path")
    d.add_argument("--grid", type=int, default=None, help="N for an N x N grid (default: preset's)")
    d.add_argument("--duration", type=float, default=3.0, help="simulated time [s] (default 3)")
    d.add_argument("--quiet", action="store_true", help="print nothing on success")
    d.set_defaults(func=_demo)
    sim = sub.add_parser("simulate", help="run a model on an input signal; write CSV (and .mat, PNG)")
    _add_model_args(sim)
    sim.add_argument("--table", choices=("naive", "shifted", "interleaved"), help="use a look-up table")
    sim.set_defaults(func=_simulate)
    inv = sub.add_parser(
        "invert",
        help="inverse compensator on a target signal; write CSV with flags",
        description="Find the inputs that make the model track a target. The target is --target "
        "(CSV t,y), or the forward output of --input / --signal. Writes invert.csv with the "
        "inputs, achieved outputs, forward calls and the infeasible/nonmonotone/exact flags.",
    )
    _add_model_args(inv)
    inv.add_argument("--target", help="target CSV with columns t,y (else: the forward output of --signal)")
    inv.add_argument("--output", help="output to track (polarization or strain)")
    inv.add_argument("--warm-start", dest="warm_start", action="store_true", help="warm-started bisection")
    inv.add_argument("--table", choices=("naive", "shifted"), help="table layout (default shifted)")
    inv.set_defaults(func=_invert)
    rep = sub.add_parser("reproduce", help="regenerate the seed's Chapter 2-3 figures, tables, report.md")
    rep.add_argument("chapter", choices=("ch2", "ch3", "all"))
    rep.add_argument("--out", default="hemkit-reproduce", help="output directory")
    rep.add_argument("--fast", action="store_true", help="small grids and short signals (seconds)")
    rep.add_argument("--quiet", action="store_true")
    rep.set_defaults(func=_reproduce)
    p = sub.add_parser("presets", help="list shipped presets, or show one")
    p.add_argument("name", nargs="?", help="preset to show")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_presets)
    return ap


def main(argv=None) -> int:
    """Entry point of the ``hemkit`` command."""
    args = build_parser().parse_args(argv)
    try:
        if getattr(args, "duration", 1.0) is not None and getattr(args, "duration", 1.0) <= 0:
            raise ParameterError(f"--duration must be > 0, got {args.duration}")
        if getattr(args, "dt", 1.0) is not None and getattr(args, "dt", 1.0) <= 0:
            raise ParameterError(f"--dt must be > 0, got {args.dt}")
        return args.func(args)
    except (HemkitError, OSError) as exc:
        print(f"hemkit: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
