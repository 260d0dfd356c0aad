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
        from .plot import plot_loop, plot_timeseries

        name = resp.output_names[-1]
        if preset.kind == "sma":
            from .plot import plot_loop_pair

            titles = ("strain vs temperature", "strain vs stress [MPa]")
            fig = plot_loop_pair(
                resp.inputs[1],
                resp.strain * 100,
                resp.inputs[0] / 1e6,
                resp.strain * 100,
                "temperature [K]",
                "strain [%]",
                titles,
            )
        else:
            fig = plot_loop(resp, name)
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


def _control(args) -> int:
    """Closed loop from a TOML spec (``hemkit control spec.toml``); see docs/control.md."""
    from .io import read_signal
    from .loop import load_control_spec, simulate_from_spec

    spec = load_control_spec(args.spec) if args.spec else {}
    if args.grid is not None:
        spec.setdefault("plant", {})["grid"] = args.grid
    ref = None
    if args.reference:
        d = read_signal(args.reference, ("t", "y"))
        ref = (d["t"], d["y"])
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"--out {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    resp = simulate_from_spec(spec, ref)
    elapsed = time.perf_counter() - t0
    resp.to_csv(out / "control.csv")
    if args.mat:
        resp.to_mat(out / "control.mat")
    if args.plot:
        from .plot import plot_closed_loop_field, plot_inversion_error, plot_tracking

        case = [("closed loop", resp)]
        plot_tracking(case).savefig(out / "control_tracking.png", dpi=110)
        plot_inversion_error(case).savefig(out / "control_inversion_error.png", dpi=110)
        plot_closed_loop_field(case).savefig(out / "control_field.png", dpi=110)
    ch = resp.chatter()
    it = resp.iteration_stats()
    _say(args, f"{resp.controller}: {resp.timepts.size} steps, control every {resp.control_every}, "
               f"{resp.coupling} coupling ({resp.method}), {resp.engine} engine, "
               f"{elapsed:.2f} s")  # fmt: skip
    _say(args, f"max |e| = {resp.max_abs_inversion_error:.4g} (b max|e| = {resp.max_abs_be:.4g} 1/s); "
               f"rms tracking error {ch['rms_tracking_error']:.4g}, "
               f"max {ch['max_tracking_error']:.4g}")  # fmt: skip
    _say(args, f"field TV {ch['field_total_variation'] / 1e6:.4g} MV/m, {ch['field_reversals_per_s']:.1f} "
               f"reversals/s; iterations mean {it['mean']:.2f} max {it['max']}, not converged "
               f"{it['not_converged']}, saturated steps {int(resp.saturated.sum())}")  # fmt: skip
    _say(args, f"wrote {out / 'control.csv'}")
    return 0


def _compare(args) -> int:
    from .classical.compare import compare, write_report

    if args.seeds is not None and args.seeds < 1:
        raise ParameterError(f"--seeds must be >= 1, got {args.seeds}")
    if args.relaxation_time <= 0:
        raise ParameterError(f"--relaxation-time must be > 0, got {args.relaxation_time}")
    out = _prepare_out(args.out)
    seeds = None if args.seeds is None else list(range(args.seeds))
    progress = None if args.quiet else (lambda i, n, label: print(f"[{i + 1}/{n}] fitting on {label}"))
    result = compare(fast=args.fast, seeds=seeds, relaxation_time=args.relaxation_time, progress=progress)
    report = write_report(result, out)
    for sentence in result.sentences():
        _say(args, sentence)
    _say(args, f"wrote {report}, scores.csv and figures ({result.seconds:.1f} s)")
    return 0


def _optimize(args) -> int:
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
    out = _prepare_out(args.out)
    res = solve_tracking(problem, **options)
    res.to_csv(out / "optimal_control.csv")
    (out / "summary.json").write_text(json.dumps(res.summary(), indent=2), encoding="utf-8")
    fig = plot_uncertain_tracking([[(f"{path.stem}: J = {res.value:.3e}", res)]])
    fig.savefig(out / "optimal_control.png", dpi=110)
    _say(args, f"J = {res.value:.4e} (start {res.initial_value:.4e}), {res.n_iterations} iterations, "
               f"{res.seconds:.1f} s, {res.message}; wrote {out}/optimal_control.csv, summary.json, "
               "optimal_control.png")  # fmt: skip
    return 0


def _calibrate(args) -> int:
    """``hemkit calibrate``: least-squares (and optionally Bayesian) fit to measured records."""
    from .calibrate import Nuisance, fit, read_record, sample_posterior
    from .params import load_preset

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
    out = _prepare_out(args.out)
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
    _say(args, f"wrote {out / 'fitted.toml'}, {out / 'report.md'} and {len(figs)} figure(s)")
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
    rep.add_argument("chapter", choices=("ch2", "ch3", "ch4", "ch5", "ch6", "all"))
    rep.add_argument("--out", default="hemkit-reproduce", help="output directory")
    rep.add_argument("--fast", action="store_true", help="small grids and short signals (seconds)")
    rep.add_argument("--quiet", action="store_true")
    rep.set_defaults(func=_reproduce)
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
    ctl.add_argument("--quiet", action="store_true", help="print nothing on success")
    ctl.set_defaults(func=_control)
    cmp_ = sub.add_parser("compare", help="fit HEM, PI, GPI and Preisach to the same records; write a report")
    cmp_.add_argument("--out", default="hemkit-compare", help="output directory (default hemkit-compare)")
    cmp_.add_argument("--fast", action="store_true", help="coarse grids, short records (seconds)")
    cmp_.add_argument("--seeds", type=int, default=None, help="noise seeds (default 2 fast, 3 full)")
    cmp_.add_argument("--relaxation-time", dest="relaxation_time", type=float, default=7.0,
                      help="relaxation time tau [s] of the true HEM (default 7)")  # fmt: skip
    cmp_.add_argument("--quiet", action="store_true", help="print nothing on success")
    cmp_.set_defaults(func=_compare)
    opt = sub.add_parser("optimize", help="solve an optimal tracking problem (seed ch. 6) from a TOML spec")
    opt.add_argument("spec", help="TOML problem spec (docs/optimal-control.md)")
    opt.add_argument("--out", default="hemkit-optimize", help="output directory")
    opt.add_argument("--serial", action="store_true", help="no thread pool for the collocation runs")
    opt.add_argument("--quiet", action="store_true")
    opt.set_defaults(func=_optimize)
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
    cal.add_argument("--starts", type=int, default=1, help="least-squares starts (default 1)")
    cal.add_argument("--samples", type=int, default=10000, help="samples per chain (default 10000)")
    cal.add_argument("--chains", type=int, default=2, help="chains (default 2)")
    cal.add_argument("--backend", choices=("dram", "emcee"), default="dram", help="sampler (default dram)")
    cal.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    cal.add_argument("--quiet", action="store_true", help="print nothing on success")
    cal.set_defaults(func=_calibrate)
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
