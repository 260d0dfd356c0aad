"""``hemkit demo``, ``simulate``, ``invert`` and ``presets``: one model on one input."""

from __future__ import annotations

import math
import time
import warnings
from typing import TYPE_CHECKING

from ..exceptions import ParameterError

if TYPE_CHECKING:
    import numpy as np
from .options import (
    DEFAULT_DT,
    FAR_OUTSIDE,
    GRID_HELP,
    METHODS,
    OUT_POLICY,
    add_model_args,
    add_run_flags,
    finite,
)
from .runtime import Outputs, checkpoint, chunks, savefig, say, warn


def _check_common(args) -> None:
    """Validate the numeric options before anything is computed."""
    for name in ("amplitude", "offset", "stress"):
        finite(f"--{name}", getattr(args, name, None))
    for name in ("dt", "duration", "frequency"):
        finite(f"--{name}", getattr(args, name, None), positive=True)
    if getattr(args, "grid", None) is not None and args.grid < 1:
        raise ParameterError(f"--grid must be a positive integer (N for an N x N grid), got {args.grid}")


def _load_preset(args):
    from ..params import load_preset

    return load_preset(_model_name(args))


def _model_name(args) -> str:
    """The model of simulate/invert: positional MODEL or --model (one of them)."""
    if args.preset and args.model and args.preset != args.model:
        raise ParameterError(f"give the model once: {args.preset!r} and --model {args.model!r} differ")
    name = args.preset or args.model
    if not name:
        raise ParameterError("name the model: MODEL or --model NAME (a preset, see hemkit presets, or TOML)")
    return name


def _cls(preset):
    """The model class of a preset (hemkit.models.registry; the CLI compares no kind strings)."""
    from ..models.registry import model_class

    return model_class(preset.kind)


def _stress_temperature(preset) -> bool:
    """True for a model driven by (stress, temperature) (the SMA), False for a field-driven one."""
    return _cls(preset).input_names == ("stress", "temperature")


def _table_layout(args, preset, need_table: bool):
    if _cls(preset).table_layouts == ("rates",):  # it tabulates its rates (any --table means that)
        return "rates" if (need_table or args.table) else None
    if need_table or args.table:
        return args.table or "shifted"
    return None


def _estimate(args, preset, n_times: int, layout, n_rows: int) -> dict:
    """Memory parts [bytes] of a run: grid, table, time series."""
    from .._memory import grid_bytes, signal_bytes, table_bytes

    n = args.grid or None
    ni, nc = (n, n) if n else (preset.grid.n_interaction, preset.grid.n_coercive)
    cls = _cls(preset)
    comps = cls.n_components + (cls.table_layouts == ("rates",))  # (+1: a tabulated rate per cell)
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
    from ..models.registry import model_class
    from ..params import GridParams

    cls = model_class(preset.kind)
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
    import numpy as np

    from ..io import read_signal

    sma = _stress_temperature(preset)
    ignored = [
        f"--{n}" for n in ("signal", "amplitude", "offset", "frequency", "duration") if n in args.given
    ]
    if ignored:
        warn(f"{', '.join(ignored)} ignored: the input comes from --input {args.input}")
    if sma:
        d = read_signal(args.input, ("t", "stress", "temperature"))
        u = np.vstack([d["stress"], d["temperature"]])
        if args.stress is not None:
            warn("--stress ignored: the stress comes from --input")
    else:
        d = read_signal(args.input, ("t", "u"))
        u = d["u"]
    return d["t"], u


def _file_step(t: np.ndarray, args) -> float:
    """The uniform step [s] of file times (table models need one)."""
    import numpy as np

    steps = np.diff(t)
    dt = float(np.median(steps))
    if dt <= 0 or np.abs(steps - dt).max() > 1e-6 * dt:
        raise ParameterError(
            f"a table-driven model needs uniform time steps; the input's steps range over "
            f"[{steps.min():.6g}, {steps.max():.6g}] s"
        )
    if args.dt is not None and abs(args.dt - dt) > 1e-6 * dt:
        warn(f"--dt {args.dt:g} ignored: the input's times have the step {dt:.6g} s")
    return dt


def _signal_defaults(args, preset, command: str):
    """(amplitude, offset) of the built-in sine/triangle for this preset and command."""
    sma = _stress_temperature(preset)
    if sma:
        amp, off = 50.0, 340.0
    elif command == "invert" and (args.output or _cls(preset).output_names[-1]) == "strain":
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
    import numpy as np

    from ..signals import biased_minor_loops, creep_signal, triangle_wave

    sma = _stress_temperature(preset)
    dt = args.dt_value
    if args.signal in ("minor-loops", "creep"):
        ignored = [f"--{n}" for n in ("duration", "frequency", "offset") if getattr(args, n) is not None]
        if args.signal == "creep" and args.amplitude is not None:
            ignored.append("--amplitude")
        if ignored:
            warn(f"{', '.join(ignored)} ignored by --signal {args.signal} (a fixed sequence; docs/guide.md)")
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
        _check_sampling(f, dt)
        if args.signal == "sine":
            u = off + amp * np.sin(2 * np.pi * f * t)
        else:
            u = off + triangle_wave(t, abs(amp) if amp else 1.0, 1.0 / f) * (1.0 if amp else 0.0)
    if sma:
        if args.stress is None:
            raise ParameterError("the SMA model needs --stress PA (constant stress) with --signal")
        u = np.vstack([np.full(t.size, args.stress), u])
    return t, u


#: fewer samples per period than this draw a warning (the signal is a coarse polygon)
MIN_SAMPLES_PER_PERIOD = 8


def _check_sampling(f: float, dt: float) -> None:
    """Refuse a built-in signal above the Nyquist frequency of --dt; warn close to it."""
    nyquist = 0.5 / dt
    if f >= nyquist:
        raise ParameterError(
            f"--frequency {f:g} Hz is at or above the Nyquist frequency 1/(2 dt) = {nyquist:g} Hz of "
            f"--dt {dt:g} s: the sampled signal would alias; choose --dt < {0.5 / f:g} s"
        )
    if f * dt * MIN_SAMPLES_PER_PERIOD > 1.0:
        warn(
            f"--frequency {f:g} Hz with --dt {dt:g} s gives only {1.0 / (f * dt):.3g} samples per "
            f"period (Nyquist {nyquist:g} Hz); choose --dt <= {1.0 / (MIN_SAMPLES_PER_PERIOD * f):g} s "
            "for a resolved signal"
        )


#: an input whose largest magnitude is below this fraction of the model's own scale draws a warning
UNIT_SLIP = 1e-3


def _check_units(preset, u) -> None:
    """Warn when the input is far below the model's own scale (a unit slip such as MV/m as V/m).

    The scales: the median coercive field of the density (ferroelectric, V/m) and the median
    relative (transformation) stress sigma_R (SMA, Pa).
    """
    import numpy as np

    if _stress_temperature(preset):
        scale = getattr(preset.densities, "relative_stress_mean", None)
        x, what, unit, hint = u[0], "stress", "Pa", "a stress in MPa given as Pa? (1 MPa = 1e6 Pa)"
        ref = "the median transformation stress sigma_R"
    else:
        scale = getattr(preset.densities, "coercive_mean", None)
        x, what, unit, hint = u, "field", "V/m", "a field in MV/m given as V/m? (1 MV/m = 1e6 V/m)"
        ref = "the median coercive field"
    if not scale:
        return
    top = float(np.max(np.abs(x)))
    if 0.0 < top < UNIT_SLIP * abs(scale):
        warn(
            f"the input {what} is at most {top:.4g} {unit}, far below {ref} {abs(scale):.4g} {unit} "
            f"of {preset.name}: {hint} The outputs barely move"
        )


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
    import numpy as np

    if preset.input is None:
        return
    if _stress_temperature(preset):
        lo, hi, x, unit = preset.input.temperature_min, preset.input.temperature_max, u[-1], "K"
    else:
        lo, hi, x, unit = preset.input.field_min, preset.input.field_max, u, "V/m"
    width = hi - lo
    far = (x < lo - FAR_OUTSIDE * width) | (x > hi + FAR_OUTSIDE * width)
    n_far = int(np.count_nonzero(far))
    if n_far:  # counted like the clamps of a quantized input set
        xmin, xmax = float(np.min(x)), float(np.max(x))
        warn(
            f"{n_far} of {x.size} input samples lie far outside the preset's calibrated range "
            f"[{lo:.4g}, {hi:.4g}] {unit} (the input spans [{xmin:.4g}, {xmax:.4g}] {unit}); "
            "the outputs there are an extrapolation"
        )


#: output magnitudes no material reaches (|P| [C/m^2], |strain| [-]); beyond them a parameter's
#: units are wrong (PZT: P_R ~ 0.3 C/m^2, strains ~1e-3; SMA strains ~0.05)
ABSURD = {"polarization": 100.0, "strain": 1.0}


def _check_outputs(t, outputs, what: str, names=()) -> None:
    """Refuse outputs that overflowed (inf), are undefined (NaN) or are physically absurd."""
    import numpy as np

    bad = ~np.isfinite(outputs)
    if bad.any():
        j = int(np.argmax(bad.any(axis=0)))
        raise ParameterError(
            f"the {what} overflow or are undefined (first non-finite value at t = {t[j]:.6g} s); "
            "check the parameter magnitudes and the input range"
        )
    for row, name in zip(np.atleast_2d(outputs), names, strict=False):
        limit = ABSURD.get(name)
        top = float(np.max(np.abs(row)))
        if limit is not None and top > limit:
            raise ParameterError(
                f"the {name} reaches {top:.4g} (beyond {limit:g}, which no material reaches); check the "
                "units of the input and the parameters (fields in V/m, stresses in Pa, "
                "inverse_susceptibility in m/F)"
            )


def _prepare(args, command: str, names):
    """Validate everything, check memory and the outputs, build the model and the input.

    Returns (preset, model, timepts, inputs, targets, outputs); with --target (invert) the
    inputs are None, otherwise the targets are.
    """
    from .._memory import check_memory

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
        dt = _file_step(t, args) if (layout and not _stress_temperature(preset)) else args.dt
        n_times = t.size
    else:
        dt = args.dt_value if (layout or args.dt is not None) else None
        n_times = _signal_length(args) or 3000
    parts = _estimate(args, preset, n_times, layout, n_rows)
    out_bytes = 25.0 * n_rows * n_times * (1 + bool(getattr(args, "mat", False)))
    check_memory(parts, hint="use a smaller --grid, a larger --dt or a shorter --duration")
    outputs = Outputs(args.out, names, overwrite=args.overwrite, est_bytes=out_bytes)
    model = _build_model(args, preset, layout, dt)
    if not (args.input or target):
        t, u = _builtin_signal(args, preset, model, command)
    if not _stress_temperature(preset) and getattr(args, "stress", None) is not None:
        warn(f"--stress ignored: {preset.name} is a ferroelectric model (its input is the field)")
    if target:
        return preset, model, t, None, y, outputs
    _check_units(preset, u)
    return preset, model, t, u, None, outputs


def _read_target(args, preset):
    from ..io import read_signal

    name = args.output or _cls(preset).output_names[-1]  # the inverse's default output
    d = read_signal(args.target, ("t", "y"), aliases={"y": (name, f"{name}_C_per_m2", f"target_{name}")})
    ignored = [
        f"--{n}" for n in ("signal", "amplitude", "offset", "frequency", "duration") if n in args.given
    ]
    if ignored:
        warn(f"{', '.join(ignored)} ignored: the target comes from --target {args.target}")
    return d["t"], d["y"]


def _join(parts, names, **extra):
    """One result from chunk results whose first sample repeats the previous chunk's last."""
    from dataclasses import replace

    import numpy as np

    def cat(name):
        first = getattr(parts[0], name)
        return np.concatenate([first] + [getattr(p, name)[..., 1:] for p in parts[1:]], axis=-1)

    return replace(parts[-1], **{n: cat(n) for n in names}, **extra)


def _cells(model) -> int:
    import numpy as np

    return int(np.prod(model.state_shape))


def _simulate_chunked(model, t, u, initial_state, quiet):
    """``model.simulate`` in chunks continuing from each final state (same numbers)."""
    work = t.size * _cells(model)
    state, parts = initial_state, []
    for a, b in chunks(t.size, quiet, work, "simulating"):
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
    import numpy as np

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
#: demo's default folder, its outputs, and the marker listing the files (with their SHA-256) it wrote
DEMO_OUT = "hemkit-demo"
DEMO_NAMES = ("demo.csv", "demo_loop.png", "demo_timeseries.png")
DEMO_MARKER = ".hemkit-demo.json"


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
    from ..io import write_csv
    from ..plot import plot_loop, plot_timeseries

    checkpoint()
    write_csv(outputs.stage("demo.csv"), *_response_columns(resp))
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
    d = sub.add_parser("demo", help="simulate the default PZT 180-degree model; write CSV and PNG")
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
    add_run_flags(d)
    d.set_defaults(func=_demo)


# ---------------------------------------------------------------------------- presets
#: units of the preset fields `hemkit presets NAME` shows ("-": dimensionless)
UNITS = {
    "remanence_polarization": "C/m^2", "inverse_susceptibility": "m/F", "relaxation_time": "s",
    "thermal_beta": "C/m^2", "activation_gamma": "m^3/J", "coercive_mean": "V/m", "coercive_log_std": "-",
    "interaction_std": "V/m", "field_min": "V/m", "field_max": "V/m", "remanence_strain_180": "-",
    "remanence_strain_90": "-", "susceptibility": "F/m", "piezoelectric_constant": "m/V",
    "elastic_compliance": "1/Pa", "prestress": "Pa", "austenite_modulus": "Pa", "martensite_modulus": "Pa",
    "transformation_strain": "-", "reference_temperature": "K", "stress_temperature_slope": "Pa/K",
    "layer_volume": "m^3", "reorientation_ratio": "-", "orientation_stress": "Pa",
    "relative_stress_mean": "Pa", "relative_stress_log_std": "-", "interaction_stress_std": "Pa",
    "temperature_min": "K", "temperature_max": "K", "stress_levels": "Pa", "coercive_range": "V/m",
    "interaction_range": "V/m", "area": "m^2", "length": "m", "stiffness": "N/m", "damping": "N s/m",
}  # fmt: skip
#: the prefix under which `hemkit presets` lists the bender presets (hemkit.bender)
BENDER_PREFIX = "bender/"


def _plain(v) -> str:
    """A value as a user writes it in TOML (no Python reprs)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(float(v))
    if isinstance(v, tuple | list):
        return "[" + ", ".join(_plain(x) for x in v) + "]"
    if v is None:
        return "(none)"
    return str(v)


def _show_fields(section: str, value) -> None:
    import dataclasses

    print(f"  [{section}]")
    for f in dataclasses.fields(value):
        v = getattr(value, f.name)
        note = ""
        if section == "grid" and f.name == "renormalize":
            v, note = True, "  (models renormalize by default; from_preset(renormalize=False) turns it off)"
        unit = UNITS.get(f.name, "")
        print(f"    {f.name} = {_plain(v)}{f' [{unit}]' if unit else ''}{note}")


def _show_bender(name: str) -> None:
    import re

    from ..bender import _bender_dir

    text = (_bender_dir() / f"{name}.toml").read_text(encoding="utf-8")
    print(f"{BENDER_PREFIX}{name}: SMA bender (hemkit.bender; docs/sma-bender.md)")
    for line in text.splitlines():  # the file's own values and the units its comments give
        head = line.split("#", 1)[0].strip()
        if head.startswith("["):
            print(f"  {head}")
        elif "=" in head:
            unit = re.search(r"\[([^\]]+)\]", line.split("#", 1)[1]) if "#" in line else None
            key, _, value = (x.strip() for x in head.partition("="))
            print(f"    {key} = {value}{f' [{unit.group(1)}]' if unit else ''}")


def _presets(args) -> int:
    from ..bender import list_bender_presets
    from ..params import list_presets, load_preset

    benders = list_bender_presets()
    if args.name:
        name = args.name.removeprefix(BENDER_PREFIX)
        if name in benders and (args.name.startswith(BENDER_PREFIX) or name not in list_presets()):
            _show_bender(name)
            return 0
        p = load_preset(args.name)
        print(f"{p.name}: {p.kind}, rates {p.rates}; source: {p.source}")
        for section in ("material", "densities", "grid", "input", "actuator"):
            value = getattr(p, section)
            if value is not None:
                _show_fields(section, value)
    else:
        for n in list_presets():
            p = load_preset(n)
            print(f"{n}\t{p.kind}\t{p.source}")
        for n in benders:
            print(f"{BENDER_PREFIX}{n}\tbender\tSMA bender (hemkit.bender, docs/sma-bender.md)")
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
    _check_input_range(preset, u)
    _check_outputs(t, resp.outputs, "outputs", resp.output_names)
    from ..io import write_csv

    checkpoint()
    write_csv(outputs.stage("simulate.csv"), *_response_columns(resp))
    if args.mat:
        from ..io import write_mat

        write_mat(
            outputs.stage("simulate.mat"),
            t=resp.timepts,
            inputs=resp.inputs,
            outputs=resp.outputs,
            output_names=list(resp.output_names),
        )
    if args.plot:
        from ..plot import plot_loops, plot_timeseries

        fig = plot_loops(resp)  # every output against every varying input, labels from the result
        savefig(fig, outputs.stage("simulate_loop.png"))
        savefig(plot_timeseries(resp), outputs.stage("simulate_timeseries.png"))
    written = outputs.commit()
    say(args, model.describe())
    say(args, f"simulated {t.size} samples; wrote " + ", ".join(str(w) for w in written))
    return 0


def _parser_simulate(sub) -> None:
    sim = sub.add_parser(
        "simulate",
        help="run a model on an input signal; write CSV (and .mat, PNG)",
        description="Run a model on --input FILE or a built-in --signal. " + OUT_POLICY,
    )
    add_model_args(sim)
    sim.add_argument(
        "--table",
        choices=("naive", "shifted", "interleaved"),
        help="use a look-up table (the time step is --dt, or the input file's step)",
    )
    sim.add_argument(
        "--method",
        choices=METHODS,
        help="time integration (default implicit_euler; bdf2: variable-step BDF2; bdf2_restart: BDF2 "
        "with an implicit-Euler restart where a cell's slope jumps, 180-degree; slow_input: the "
        "athermal slow-input rule, 180-degree with --rates athermal)",
    )
    sim.set_defaults(func=_simulate)


# ---------------------------------------------------------------------------- invert
def _invert(args) -> int:
    import numpy as np

    from ..exceptions import HemkitWarning
    from ..inverse import invert

    names = ["invert.csv"] + (["invert.mat"] if args.mat else []) + (["invert.png"] if args.plot else [])
    preset, model, t, u, y, outputs = _prepare(args, "invert", names)
    sma = _stress_temperature(preset)
    if y is None:  # the target is the forward output of --input / --signal
        ref = _simulate_chunked(model, t, u, args.initial_state, True)
        _check_input_range(preset, u)
        _check_outputs(t, ref.outputs, "forward outputs", ref.output_names)
        names = _cls(preset).output_names  # the inverse's default output is the last
        y = getattr(ref, names[-1] if (sma or not args.output) else args.output)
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
        warn(
            f"{n_inf} of {t.size - 1} target(s) were infeasible at their step (outside what any input "
            "level can produce); the saturating input was used (column 'infeasible' of invert.csv)"
        )
    if n_non:
        warn(
            f"{n_non} of {t.size - 1} step(s) met a non-monotone bracket; the best input evaluated was "
            "used (column 'nonmonotone' of invert.csv)"
        )
    _check_outputs(t, np.vstack([resp.inputs, resp.outputs]), "inverse inputs/outputs")
    from ..io import write_csv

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
        from ..io import write_mat

        write_mat(
            outputs.stage("invert.mat"),
            t=resp.timepts,
            targets=resp.targets,
            inputs=resp.inputs,
            outputs=resp.outputs,
            infeasible=resp.infeasible.astype(np.uint8),
        )
    if args.plot:
        from ..plot import plot_inverse

        savefig(plot_inverse(resp), outputs.stage("invert.png"))
    written = outputs.commit()
    worst = float(np.abs(resp.residuals[1:]).max())
    say(
        args,
        f"inverted {t.size - 1} steps: max |residual| {worst:.3e}, "
        f"{resp.mean_forward_calls:.2f} evaluations per step (worst case "
        f"{resp.worst_case_calls}), {n_inf} infeasible, {n_non} non-monotone",
    )
    say(args, "wrote " + ", ".join(str(w) for w in written))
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
    for a, b in chunks(t.size, quiet, work, "inverting"):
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
        + OUT_POLICY,
    )
    add_model_args(inv)
    inv.add_argument("--target", help="target CSV with columns t,y (else: the forward output of --signal)")
    inv.add_argument("--output", choices=("polarization", "strain"), help="output to track")
    inv.add_argument("--warm-start", dest="warm_start", action="store_true", help="warm-started bisection")
    inv.add_argument("--table", choices=("naive", "shifted"), help="table layout (default shifted)")
    inv.set_defaults(func=_invert)
