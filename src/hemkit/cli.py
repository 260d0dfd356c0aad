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
    _say(args, f"polarization range [{P.min():.4f}, {P.max():.4f}] C/m^2; remanence P(E=0 after +2 MV/m) "
               f"= {P[np.argmin(np.abs(t - 0.5))]:.4f} C/m^2")  # fmt: skip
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
        return args.func(args)
    except (HemkitError, OSError) as exc:
        print(f"hemkit: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
