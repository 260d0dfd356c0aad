"""What ``demo``, ``simulate`` and ``invert`` share: preset, model, input signal, checks, columns."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ..exceptions import ParameterError

if TYPE_CHECKING:
    import numpy as np
from .options import (
    DEFAULT_DT,
    FAR_OUTSIDE,
    finite,
)
from .runtime import Outputs, chunks, warn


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
