"""The HEM against the classical baselines on the same records (``hemkit compare``): a study.

A study, not library code, so it lives in ``reproduce/`` (it was ``hemkit.classical.compare``,
which still re-exports its names).

Five models are fitted to the same training record: the thermal HEM (rate-dependent,
implicit Euler), the athermal HEM (the rate-independent slow-input rule, eq. 2.18), a
classical PI operator, a generalised PI operator (GPI, common tanh envelope) and a discrete
Preisach model. Three synthetic "worlds" generate the
records, each with Gaussian noise and an output offset: the thermal HEM (the
``pzt_180deg_smith2005`` preset on a finer grid than the fits, with a longer relaxation
time so that rate effects show at the tested sweep rates), a PI operator on the default PI
threshold grid and a Preisach model on the default relay grid (so each baseline gets data
from a world it describes exactly).

Scored per world and noise seed: RMS error in % of the loop height on the training record,
prediction error on held-out biased minor loops inside the training range, on the training
waveform at a 10x sweep rate, inverse-compensation error (each model's inverse computes the
input, the world's true model is the plant), creep under a held field, the number of fitted
parameters and the time per step / per inverse step.

HEM fits: :func:`fit_hem` calls :func:`hemkit.calibrate.fit` on the training record (the
output offset as the record's ``Nuisance(offset=True)`` term, data-driven starts).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..exceptions import HemkitWarning
from ._baseline_models import (  # noqa: F401 - re-exported: the study's public names
    E_MAX,
    MODELS,
    N_LEVELS,
    SMOOTHNESS,
    WORLDS,
    ComparisonRecord,
    Fitted,
    HemFit,
    _fit_all,
    _rms_pct,
    _time_per_step,
    fit_hem,
    make_records,
)

__all__ = ["MODELS", "WORLDS", "Comparison", "HemFit", "compare", "fit_hem", "make_records", "write_report"]

# ------------------------------------------------------------------------------ the comparison
@dataclass
class Comparison:
    """Scores per world, model and metric (lists over noise seeds) and the curves to plot."""

    fast: bool
    seeds: list[int]
    relaxation_time: float
    scores: dict = field(default_factory=dict)  # (world, model, metric) -> list of floats
    curves: dict = field(default_factory=dict)  # (world, case) -> dict of arrays (first seed)
    n_parameters: dict = field(default_factory=dict)  # model -> int
    timing: dict = field(default_factory=dict)  # model -> (µs forward, µs inverse)
    seconds: float = 0.0
    true_creep: float = float("nan")  # C/m^2, clean truth over the hold (first seed)
    creep_fraction: float = float("nan")  # thermal HEM creep / true creep (first seed)
    hold_seconds: float = float("nan")
    loop_height: float = float("nan")  # C/m^2, HEM world training record
    models: tuple = MODELS  # the plots read the order from here (plot/ never imports classical/)
    worlds: tuple = WORLDS

    METRICS = {
        "train": "training RMS [% of loop height]",
        "minor": "held-out minor loops RMS [%]",
        "rate": "10x sweep rate RMS [%]",
        "inverse": "inverse compensation RMS [%]",
        "hold": "held-field RMS [%]",
        "creep": "creep error at the end of the hold [% of the true creep]",
    }

    def add(self, world, model, metric, value):
        """Append one score."""
        self.scores.setdefault((world, model, metric), []).append(float(value))

    def mean_std(self, world, model, metric):
        """(mean, std) over seeds, NaN if absent."""
        v = self.scores.get((world, model, metric))
        if not v:
            return float("nan"), float("nan")
        return float(np.mean(v)), float(np.std(v))

    def winner(self, world, metric):
        """(best model, its mean, runner-up, its mean) by the lowest mean error."""
        ranked = sorted(
            (self.mean_std(world, m, metric)[0], m)
            for m in MODELS
            if np.isfinite(self.mean_std(world, m, metric)[0])
        )
        if not ranked:
            return None
        (v1, m1), (v2, m2) = ranked[0], ranked[1] if len(ranked) > 1 else (float("nan"), "")
        return m1, v1, m2, v2

    def _compare_two(self, world, metric):
        """A phrase naming the best model of ``metric`` and its margin over the runner-up."""
        m1, v1, m2, v2 = self.winner(world, metric)
        s1 = self.mean_std(world, m1, metric)[1]
        s2 = self.mean_std(world, m2, metric)[1]
        if v2 - v1 <= max(s1, s2, 0.02 * v1):  # within the seed spread (or 2 %): a tie
            return f"{m1} and {m2} tie ({v1:.2f} ± {s1:.2f} vs {v2:.2f} ± {s2:.2f})"
        return f"{m1} wins ({v1:.2f} ± {s1:.2f}, {v2 / v1:.1f}x lower than {m2} at {v2:.2f})"

    def sentences(self) -> list[str]:
        """Computed statements of where each model wins (errors in % of the loop height)."""
        out = []
        for world in WORLDS:
            parts = [
                f"{self.METRICS[m].split(' [')[0]}: {self._compare_two(world, m)}"
                for m in ("train", "minor", "rate", "inverse", "hold")
                if self.winner(world, m)
            ]
            out.append(f"{world} world: " + "; ".join(parts) + ".")
        wins = {m: 0 for m in MODELS}
        total = 0
        for world in WORLDS:
            for metric in ("train", "minor", "rate", "inverse", "hold", "creep"):
                w = self.winner(world, metric)
                if w:
                    wins[w[0]] += 1
                    total += 1
        ranked = sorted(wins.items(), key=lambda kv: -kv[1])
        out.append(
            "Lowest mean error over all worlds and metrics (ties go to the lower mean): "
            + ", ".join(f"{m} {k} of {total}" for m, k in ranked)
            + "."
        )
        for world in ("PI", "Preisach"):
            non_native = [m for m in MODELS if m != world and not (world == "PI" and m == "GPI")]
            best = min(non_native, key=lambda m: self.mean_std(world, m, "minor")[0])
            out.append(
                f"On {world} data the best model other than {world} on held-out minor loops is {best} "
                f"({self.mean_std(world, best, 'minor')[0]:.2f} % vs "
                f"{self.mean_std(world, world, 'minor')[0]:.2f} %)."
            )
        if ("HEM", "HEM thermal", "creep") in self.scores:
            c = self.creep_fraction
            out.append(
                f"Creep: over the {self.hold_seconds:.0f}-s hold the true HEM creeps by "
                f"{self.true_creep:.4f} C/m^2 "
                f"({100 * self.true_creep / self.loop_height:.1f} % of the loop height); the thermal HEM fit "
                f"reproduces {100 * c:.0f} % of it, the rate-independent models (athermal HEM, PI, GPI, "
                "Preisach) none by construction."
            )
        rate = {m: self.mean_std("HEM", m, "rate")[0] for m in MODELS}
        minor = {m: self.mean_std("HEM", m, "minor")[0] for m in MODELS}
        ri = [m for m in MODELS if m != "HEM thermal"]
        out.append(
            "Rate: at a 10x sweep rate the rate-independent models' errors grow to "
            + ", ".join(f"{m} {rate[m]:.2f} %" for m in ri)
            + f" (their minor-loop errors: {min(minor[m] for m in ri):.2f}-"
            f"{max(minor[m] for m in ri):.2f} %); "
            f"the thermal HEM's is {rate['HEM thermal']:.2f} %."
        )
        fewest = min(self.n_parameters, key=self.n_parameters.get)
        most = max(self.n_parameters, key=self.n_parameters.get)
        out.append(
            f"Parameters: {fewest} needs {self.n_parameters[fewest]}, {most} {self.n_parameters[most]}."
        )
        fast = min(self.timing, key=lambda k: self.timing[k][0])
        slow = max(self.timing, key=lambda k: self.timing[k][0])
        ratio = self.timing[slow][0] / self.timing[fast][0]
        out.append(
            f"Forward step as fitted (the HEM on its direct-rate kernel): {fast} is fastest "
            f"({self.timing[fast][0]:.3f} µs/step), {slow} slowest ({self.timing[slow][0]:.3f} µs/step, "
            f"{ratio:.0f}x)."
        )
        return out

    def table_rows(self, world):
        """Markdown rows: model, metrics (mean ± std), parameters, µs/step, µs/inverse step."""
        rows = []
        for m in MODELS:
            cells = [m]
            for metric in self.METRICS:
                mu, sd = self.mean_std(world, m, metric)
                cells.append("—" if not np.isfinite(mu) else f"{mu:.2f} ± {sd:.2f}")
            fwd, inv = self.timing.get(m, (np.nan, np.nan))
            cells += [
                str(self.n_parameters.get(m, "")),
                f"{fwd:.3f}",
                "n/a" if not np.isfinite(inv) else f"{inv:.2f}",
            ]
            rows.append(cells)
        return rows


def compare(*, fast: bool = False, seeds=None, relaxation_time: float = 7.0, progress=None) -> Comparison:
    """Run the whole comparison (see the module docstring); returns a :class:`Comparison`.

    ``fast`` uses coarse grids, short records, 30 evaluations per HEM fit and 2 seeds
    (seconds); otherwise 16x16 fits on 400 samples per cycle, 150 evaluations, 3 seeds.
    ``progress(i, n, label)`` is called before each world/seed.
    """
    seeds = list(seeds if seeds is not None else ([0, 1] if fast else [0, 1, 2]))
    res = Comparison(fast, seeds, relaxation_time)
    t0 = time.perf_counter()
    jobs = [(w, s) for w in WORLDS for s in seeds]
    for i, (world, seed) in enumerate(jobs):
        if progress is not None:
            progress(i, len(jobs), f"{world} world, seed {seed}")
        rng = np.random.default_rng(1000 + seed)
        recs, truth, init = make_records(world, fast, rng, relaxation_time=relaxation_time)
        dt = float(recs["train"].timepts[1] - recs["train"].timepts[0])
        fits = _fit_all(recs["train"], fast, dt)
        tr = recs["train"]
        height = float(np.ptp(tr.clean[tr.skip :]))
        first = seed == seeds[0]
        for f in fits:
            res.n_parameters[f.name] = f.n_parameters
            for case in ("train", "minor") + (("rate", "creep") if world == "HEM" else ()):
                rec = recs[case]
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", HemkitWarning)
                    y = f.simulate(rec.timepts, rec.inputs)
                if case == "creep":
                    hold = rec.hold
                    true_creep = rec.clean[-1] - rec.clean[hold]
                    if first and f.name == "HEM thermal":
                        res.true_creep, res.loop_height = float(true_creep), height
                        res.creep_fraction = float((y[-1] - y[hold]) / true_creep)
                        res.hold_seconds = float(rec.timepts[-1] - rec.timepts[hold])
                    res.add(world, f.name, "hold", _rms_pct(y[hold:], rec.clean[hold:], 0, height))
                    res.add(
                        world, f.name, "creep", 100.0 * abs((y[-1] - y[hold]) - true_creep) / abs(true_creep)
                    )
                else:
                    ref = rec.outputs if case == "train" else rec.clean
                    res.add(world, f.name, case, _rms_pct(y, ref, rec.skip, height))
                if first:
                    res.curves.setdefault(
                        (world, case),
                        {
                            "inputs": rec.inputs,
                            "timepts": rec.timepts,
                            "data": rec.outputs,
                            "clean": rec.clean,
                            "hold": rec.hold,
                        },
                    )[f.name] = y
            # inverse compensation: target = the clean held-out minor-loop output (offset included)
            rec = recs["minor"]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", HemkitWarning)
                u = f.inverse_inputs(rec.timepts, rec.clean)
                plant = truth.simulate(rec.timepts, u, initial_state=init).outputs[0] + rec.offset
            res.add(world, f.name, "inverse", _rms_pct(plant, rec.clean, rec.skip, height))
            if first:
                res.curves.setdefault((world, "inverse"), {"timepts": rec.timepts, "target": rec.clean})[
                    f.name
                ] = plant
            if world == "HEM" and first and f.name not in res.timing:
                res.timing[f.name] = _time_per_step(f, tr)
    res.seconds = time.perf_counter() - t0
    return res


def write_report(comparison: Comparison, out) -> Path:
    """Write report.md, scores.csv and the figures of ``comparison`` into ``out``; return the report."""
    import csv

    from ..plot.baselines import (
        plot_compare_creep,
        plot_compare_errors,
        plot_compare_inverse,
        plot_compare_loops,
    )

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figs = {"compare_errors.png": plot_compare_errors(comparison)}
    for world in WORLDS:
        figs[f"compare_loops_{world}.png"] = plot_compare_loops(comparison, world)
    figs["compare_inverse_HEM.png"] = plot_compare_inverse(comparison, "HEM")
    figs["compare_creep_HEM.png"] = plot_compare_creep(comparison, "HEM")
    for name, fig in figs.items():
        fig.savefig(out / name, dpi=110)
    with (out / "scores.csv").open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["world", "model", "metric", "seed", "value"])
        for (world, model, metric), vals in sorted(comparison.scores.items()):
            for seed, v in zip(comparison.seeds, vals, strict=True):
                w.writerow([world, model, metric, seed, repr(v)])
    head = ["model", *[v for v in Comparison.METRICS.values()], "parameters", "µs/step", "µs/inverse step"]
    lines = [
        "# HEM vs Prandtl-Ishlinskii vs Preisach",
        "",
        f"Mode: {'fast' if comparison.fast else 'full'}; noise seeds {comparison.seeds}; truth HEM "
        f"relaxation time {comparison.relaxation_time:g} s; run time {comparison.seconds:.1f} s. Errors are "
        "RMS in % of the "
        "training loop height (mean ± std over seeds); training errors are against the noisy data (noise "
        "0.5 % of the loop height), held-out and inverse errors against the clean truth.",
        "",
        "## Where each model wins (computed)",
        "",
        *[f"- {s}" for s in comparison.sentences()],
        "",
    ]
    for world in WORLDS:
        lines += [
            f"## {world} world",
            "",
            _md_table(head, comparison.table_rows(world)),
            "",
            f"![loops](compare_loops_{world}.png)",
            "",
        ]
    lines += [
        "## Figures",
        "",
        "![errors](compare_errors.png)",
        "",
        "![inverse](compare_inverse_HEM.png)",
        "",
        "![creep](compare_creep_HEM.png)",
        "",
        "Notes: PI uses its exact inverse operator when the fit gives p0 > 0 (otherwise, like GPI and "
        "Preisach, the bounded bisection; with p0 = 0 the PI output is flat within the first play's dead "
        "band, so its inverse jumps across it); the bisection runs over "
        f"{N_LEVELS} levels (hemkit's shared search kernel); the HEM fits the same bisection through "
        "`step_outputs` for the compensation error, while their µs/inverse step is hemkit's compiled table "
        "inverse (`hemkit.invert`, 257 levels, shifted table) at the fitted grid size (n/a for the athermal "
        "slow-input rule, which has no table inverse). HEM fits: `hemkit.calibrate.fit` (offset as a "
        "nuisance term). The HEM's µs/step is the direct-rate kernel the fits ran (rates "
        "evaluated per cell and step); the table-driven step is much faster (benchmarks/bench_baselines.py).",
    ]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _md_table(header, rows) -> str:
    text = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(text + ["| " + " | ".join(map(str, r)) + " |" for r in rows])
