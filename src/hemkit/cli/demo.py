"""``hemkit demo``: a first loop in a folder of its own (CSV and two figures)."""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

from ..exceptions import ParameterError

if TYPE_CHECKING:
    pass
from .options import (
    GRID_HELP,
    command,
)
from .prepare import _check_common, _check_outputs
from .runtime import Outputs, checkpoint, savefig, say

# ---------------------------------------------------------------------------- demo
#: demo's default folder, its outputs, and the marker listing the files (with their SHA-256) it wrote
DEMO_OUT = "hemkit-demo"
DEMO_NAMES = ("demo.csv", "demo_loop.png", "demo_timeseries.png")
DEMO_MARKER = ".hemkit-demo.json"
#: ``hemkit demo``: the one-line help (``hemkit --help``)
DEMO_HELP = "simulate the default PZT 180-degree model; write CSV and PNG"


def _sha256(path) -> str:
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _own_demo_files(folder) -> set[str]:
    """The files in ``folder`` an earlier ``hemkit demo`` wrote and nobody changed since.

    Read from the marker that demo writes beside its outputs; a file whose content differs
    from the recorded SHA-256 (edited, or someone else's) is not demo's to replace.
    """
    import json
    from pathlib import Path

    folder = Path(folder)
    try:
        data = json.loads((folder / DEMO_MARKER).read_text(encoding="utf-8"))
        files = dict(data["files"]) if data.get("written_by") == "hemkit demo" else {}
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return set()
    own = {DEMO_MARKER}
    for name, digest in files.items():
        p = folder / name
        if name in DEMO_NAMES and p.is_file() and not p.is_symlink() and _sha256(p) == digest:
            own.add(name)
    return own


def _demo(args) -> int:
    import numpy as np

    from ..models import Ferroelectric180
    from ..params import GridParams, load_preset

    _check_common(args)
    preset = load_preset(args.preset)
    # Re-runnable: in its default folder demo replaces the outputs it wrote itself (marker).
    own = _own_demo_files(args.out) if args.out == DEMO_OUT else set()
    outputs = Outputs(args.out, (*DEMO_NAMES, DEMO_MARKER), overwrite=args.overwrite, replaceable=own)
    from .._memory import check_memory, grid_bytes, signal_bytes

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
    _check_outputs(t, resp.outputs, "polarization values", resp.output_names)
    from ..plot import plot_loop, plot_timeseries

    checkpoint()
    resp.to_csv(outputs.stage("demo.csv"))
    fig = plot_loop(resp, lw=1.0)
    ni, nc = model.grid.shape
    fig.axes[0].set_title(f"{preset.name}: {model.rates} rates, {ni}x{nc} grid")
    savefig(fig, outputs.stage("demo_loop.png"))
    savefig(plot_timeseries(resp), outputs.stage("demo_timeseries.png"))
    import json

    digests = {final.name: _sha256(tmp) for tmp, final in outputs.staged}
    outputs.stage(DEMO_MARKER).write_text(
        json.dumps({"written_by": "hemkit demo", "files": digests}, indent=1), encoding="utf-8"
    )
    written = outputs.commit()[:-1]  # (the marker is not news)
    P = resp.polarization
    say(args, model.describe())
    say(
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
    say(args, line)
    say(args, "wrote " + ", ".join(str(w) for w in written))
    return 0


def _parser_demo(sub) -> None:
    with command(sub, "demo", _demo, help=DEMO_HELP) as d:
        d.add_argument(
            "--out",
            default=DEMO_OUT,
            help=f"output directory (default: {DEMO_OUT}; there a rerun replaces demo's own earlier outputs)",
        )
        d.add_argument(
            "--model",
            "--preset",
            dest="preset",
            default="pzt_180deg_smith2005",
            help="180-degree model: a preset name or TOML file (default pzt_180deg_smith2005)",
        )
        d.add_argument("--grid", type=int, default=None, help=GRID_HELP)
        d.add_argument("--duration", type=float, default=3.0, help="simulated time [s] (default 3)")
