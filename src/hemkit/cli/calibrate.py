"""``hemkit calibrate``: least-squares (and optionally Bayesian) fits to measured records."""

from __future__ import annotations

import time
from pathlib import Path

from ..exceptions import ParameterError
from .options import GRID_HELP, METHODS, RATES, add_charge_args, charge_scales, command, parse_skip
from .runtime import progress_bar, say, spinner, writes_folder

#: ``hemkit calibrate``: the one-line help (``hemkit --help``) and the description of its --help
HELP = "fit model parameters to measured records (least squares, optional DRAM posterior)"
DESCRIPTION = (
    "Fit material/density parameters (and nuisance terms) of PRESET to one or more "
    "measured records (CSV with a header, or .mat). Writes fitted.toml, report.md, figures and "
    "(--bayes) samples.npz."
)


def _default_outputs(path, measures) -> tuple[str, ...]:
    """The measured columns when --outputs is not given.

    ``y``; or, in a file without a ``y`` column (e.g. hemkit's own simulate.csv), the columns named
    after the measured outputs (io's one column convention: polarization_C_per_m2, strain).
    """
    from ..io import COLUMN_ALIASES

    p = Path(path)
    if p.suffix.lower() == ".mat" or not p.is_file():
        return ("y",)
    try:
        with p.open(encoding="utf-8-sig") as fh:
            header = next((line for line in fh if line.strip()), "")
    except (OSError, UnicodeDecodeError):
        return ("y",)  # read_record reports the file's problem
    names = {h.strip().lower() for h in header.split(",")}
    if names & {a.lower() for a in COLUMN_ALIASES["y"]}:
        return ("y",)
    return tuple(measures)


def _output_names(args) -> list[str]:
    """Every file calibrate writes with these options (checked before fitting)."""
    names = ["fitted.toml", "report.md", "fit.png", "residuals.png"]
    if args.bayes:
        names += ["samples.npz", "chains.png", "marginals.png", "pairs.png", "prediction.png"]
    return names


def _pairs(items, what: str) -> dict:
    """``--bounds NAME=LO:HI`` or ``--start NAME=VALUE`` items as a dict."""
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


def _check_counts(args) -> None:
    """--samples/--chains/--starts >= 1, and (--bayes) the chains fit in memory: before the fit."""
    for name in ("samples", "chains", "starts"):
        if getattr(args, name) < 1:
            raise ParameterError(f"--{name} must be >= 1, got {getattr(args, name)}")
    if args.bayes:  # the chains are stored whole: refuse before the fit what cannot be held
        from .._memory import check_memory

        n_par = len(args.fit.split(",")) + 8  # fitted parameters, nuisance terms, noise, log-posterior
        check_memory(
            {f"{args.chains} chain(s) x {args.samples} samples": 8.0 * args.samples * args.chains * n_par},
            hint="use fewer --samples or --chains",
        )


def _read_records(args, sma: bool):
    """The records of ``args.data`` (columns, units, nuisance terms, settling) and their Nuisance."""
    from ..calibrate import Nuisance, read_record

    default_in, default_meas = (
        (("stress", "temperature"), ("strain",)) if sma else (("u",), ("polarization",))
    )
    inputs = tuple(args.inputs.split(",")) if args.inputs else default_in
    measures = tuple(args.measures.split(",")) if args.measures else default_meas
    outputs = tuple(args.outputs.split(",")) if args.outputs else _default_outputs(args.data[0], measures)
    if len(measures) != len(outputs):
        raise ParameterError(
            f"--measures names {len(measures)} output(s), --outputs {len(outputs)} column(s)"
        )
    in_scale, out_scale = charge_scales(args, ferroelectric=not sma)
    if args.nuisance is None or args.nuisance.strip() == "auto":
        # measured loops do not close: charge offset, drift and leakage (g >= 0) by default
        loop = "polarization" in measures
        nuisance = Nuisance(offset=True, drift=True, leakage=True) if loop else Nuisance()
    else:
        nuisance = Nuisance.parse(args.nuisance)
    skip = parse_skip(args.skip)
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
            skip=skip,
        )
        for path in args.data
    ]
    if len({r.name for r in records}) != len(records):
        records = [r.replace(name=f"{r.name}_{k}") for k, r in enumerate(records)]
    return records, nuisance


def _fit_options(args) -> dict:
    """Keyword arguments of :func:`hemkit.calibrate.fit` from the command line."""
    options = {"bounds": _pairs(args.bounds, "bounds"), "start": _pairs(args.start, "start"),
               "noise": args.noise, "check_range": True if args.strict_range else "auto"}  # fmt: skip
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
    return options


@writes_folder(_output_names)
def _calibrate(args, out: Path) -> int:
    """``hemkit calibrate``: least-squares (and optionally Bayesian) fit to measured records."""
    from ..calibrate import fit
    from ..models.registry import model_class
    from ..params import load_preset

    _check_counts(args)
    preset = load_preset(args.model)
    sma = model_class(preset.kind).control_input != "field"  # not E from volts: SMA columns
    records, nuisance = _read_records(args, sma)
    options = _fit_options(args)
    t0 = time.perf_counter()
    with spinner("least-squares fit ...", quiet=args.quiet):
        res = fit(records, preset, args.fit, starts=args.starts, seed=args.seed, **options)
    say(args, f"least squares: {res.nfev} simulations in {time.perf_counter() - t0:.2f} s ({res.message})")
    say(args, res.summary())
    res.to_toml(out / "fitted.toml")
    from ..plot import plot_fit, plot_residuals

    figs = {"fit.png": plot_fit(res), "residuals.png": plot_residuals(res)}
    post = inside = None
    if args.bayes:
        post, inside = _posterior(args, res, records, out, figs)
    for name, fig in figs.items():
        fig.savefig(out / name, dpi=110)
    lines = _report(args, preset, records, nuisance, res)
    if post is not None:
        lines += _posterior_report(post, records, inside)
    (out / "report.md").write_text("\n".join(lines), encoding="utf-8")
    final = Path(args.out)
    say(args, f"wrote {final / 'fitted.toml'}, {final / 'report.md'} and {len(figs)} figure(s)")
    return 0


def _posterior(args, res, records, out: Path, figs: dict):
    """Sample the posterior of ``res``, write samples.npz, add its figures to ``figs``.

    Returns the Posterior and the fraction of the first record's samples inside its 95 %
    prediction band.
    """
    import numpy as np

    from ..calibrate import predict, sample_posterior
    from ..plot import plot_chains, plot_marginals, plot_pairs, plot_prediction_bands

    t1 = time.perf_counter()
    kw = {"n_samples": args.samples, "chains": args.chains, "backend": args.backend, "seed": args.seed}
    per_sim = _time_one_simulation(res)
    say(args, f"posterior: {args.chains} chain(s) x {args.samples} samples, about "
              f"{per_sim * args.samples * args.chains:.3g} s or more ({per_sim * 1e3:.3g} ms per "
              "simulation near the optimum; delayed rejection adds up to one more per step)")  # fmt: skip
    with progress_bar(f"{args.backend} chain", quiet=args.quiet, total=1.0) as bar:
        post = sample_posterior(res, progress=lambda i, n: bar(i / n), **kw)
    say(args, f"posterior: {post.flat.shape[0]} kept samples in {time.perf_counter() - t1:.1f} s")
    say(args, post.report())
    post.to_npz(out / "samples.npz")
    figs.update(
        {
            "chains.png": plot_chains(post),
            "marginals.png": plot_marginals(post),
            "pairs.png": plot_pairs(post),
        }
    )
    # 95% prediction band of the first record's first output (nuisance terms included)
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
    return post, inside


def _report(args, preset, records, nuisance, res) -> list[str]:
    """The report.md lines of the least-squares fit."""
    grid = res.problem.grid
    return [
        f"# hemkit calibrate: {preset.name}",
        "",
        f"Data: {', '.join(str(p) for p in args.data)} ({sum(r.n_times for r in records)} samples); "
        f"model {preset.kind}, rates {res.problem.rates}, method {res.problem.method}, grid "
        f"{grid.n_interaction}x{grid.n_coercive}; nuisance: "
        f"{', '.join(nuisance.names) or 'none'}.",
        "",
        f"Grid ranges held fixed during the fit (--range-margin): F_c in "
        f"[{grid.coercive_range[0]:.4g}, {grid.coercive_range[1]:.4g}], "
        f"E_I in [{grid.interaction_range[0]:.4g}, {grid.interaction_range[1]:.4g}]. "
        "The fitted model is the preset on these nodes (fitted.toml keeps them); data simulated on "
        "other nodes of a coarse grid differ by the quadrature error, which the fit absorbs into the "
        "parameters: use a finer --grid to make that bias small."
        if grid.coercive_range is not None and grid.interaction_range is not None
        else "Grid ranges: those of the preset (they move with the density parameters).",
        "",
        "## Least squares",
        "",
        f"{res.nfev} simulations, {res.elapsed:.2f} s, {res.message.rstrip('.')}.",
        "",
        *res.report_lines(),
        "",
        "![fit](fit.png)",
        "",
        "![residuals](residuals.png)",
        "",
    ]


def _posterior_report(post, records, inside: float) -> list[str]:
    """The report.md lines of the posterior."""
    s = post.summary()
    lines = [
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
    lines += ["", f"Likelihood noise model: {post.noise_model}."]
    lines += [f"**Warning: {d}.**" for d in post.diagnostics]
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
    return lines


def _time_one_simulation(res) -> float:
    """Seconds per simulation near the fit's optimum, warm (best of two uncached calls).

    The fit's own ``elapsed / nfev`` also counts compilation and the initial-state selection,
    which overestimated the chain's time about 60x on an 8 x 8 grid; the problem caches its
    last simulations by the nonlinear parameters, so each timed call moves them a little.
    """
    import numpy as np

    problem = res.problem
    best = float("inf")
    for k in (1, 2):
        for sign in (1.0, -1.0):
            z = np.array(res.z, dtype=float)
            z[: problem.n_nonlinear] += sign * 1e-7 * k
            if problem.feasible(z):
                break
        t0 = time.perf_counter()
        problem.predict(z)
        best = min(best, time.perf_counter() - t0)
    return best


def _parser_calibrate(sub) -> None:
    with command(sub, "calibrate", _calibrate, help=HELP, description=DESCRIPTION) as cal:
        cal.add_argument("data", nargs="+", help="CSV or .mat record(s), fitted jointly")
        cal.add_argument("--model", "--preset", dest="model", required=True,
                         help="start model: a preset name or TOML file (--preset is an alias)")  # fmt: skip
        cal.add_argument("--fit", required=True, help="comma-separated parameter names to fit")
        cal.add_argument("--bayes", action="store_true", help="also sample the posterior (DRAM)")
        cal.add_argument("--out", default="hemkit-calibrate", help="output directory")
        cal.add_argument("--inputs", help="input column(s) (default u; SMA stress,temperature)")
        cal.add_argument(
            "--outputs",
            default=None,
            help="measured column(s) (default y; in a file without y, e.g. hemkit's own simulate.csv, "
            "the column named after each --measures output, such as polarization_C_per_m2)",
        )
        cal.add_argument("--measures", help="model output(s) measured (default polarization; SMA strain)")
        cal.add_argument("--time", default="t", help="time column (default t; absent: quasi-static sweep)")
        add_charge_args(cal)
        cal.add_argument(
            "--nuisance",
            help="comma list of offset, drift, leakage, field_shift, or 'none' (default auto: offset,drift,"
            "leakage for polarization records, none otherwise)",
        )
        cal.add_argument(
            "--skip", default="auto", help="leading settling rows to drop (default auto: detected)"
        )
        cal.add_argument(
            "--noise",
            choices=("auto", "white", "ar1"),
            default="auto",
            help="noise model of the intervals (default auto: AR(1) when the residuals are autocorrelated)",
        )
        cal.add_argument(
            "--strict-range",
            action="store_true",
            help="reject data outside the preset's [input] range (default: widen it to the data)",
        )
        cal.add_argument("--bounds", action="append", help="NAME=LO:HI (repeatable)")
        cal.add_argument("--start", action="append", help="NAME=VALUE start value (repeatable)")
        cal.add_argument("--grid", type=int, help=GRID_HELP)
        cal.add_argument("--rates", choices=RATES, help="rate law: %(choices)s (default: the preset's)")
        cal.add_argument("--method", choices=METHODS, help="time integration: %(choices)s")
        cal.add_argument(
            "--nominal-rate", type=float, help="sweep rate [1/s units] if no time"
        )
        cal.add_argument(
            "--initial-state",
            default="auto",
            help="named initial state, or auto (default: fitted among the model's named states)",
        )
        cal.add_argument(
            "--range-margin",
            help="fix the grid's truncation ranges at this multiple of the start densities' default ranges "
            "(default 1.5; 'none': the nodes move with the parameters, the same model as simulate; "
            "'auto': 1.5 for athermal rates and the slow-input rule, whose fits are piecewise constant "
            "with moving nodes, 'none' otherwise)",
        )
        cal.add_argument("--starts", type=int, default=1, help="least-squares starts (default 1)")
        cal.add_argument("--samples", type=int, default=10000, help="samples per chain (default 10000)")
        cal.add_argument("--chains", type=int, default=2, help="chains (default 2)")
        cal.add_argument(
            "--backend", choices=("dram", "emcee"), default="dram", help="sampler (default dram)"
        )
        cal.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
