"""Figures of calibrations: data vs model, residuals, chains, marginal densities, pairs.

Every function takes a result object (:class:`~hemkit.calibrate.FitResult`,
:class:`~hemkit.calibrate.Posterior`, :class:`~hemkit.calibrate.PredictionBands`) and
recomputes nothing but kernel density estimates.
"""

from __future__ import annotations

import numpy as np

from .figures import subplots

__all__ = [
    "plot_chains",
    "plot_fit",
    "plot_marginals",
    "plot_pairs",
    "plot_prediction_bands",
    "plot_residuals",
]

_UNIT = {"polarization": (1.0, "P [C/m$^2$]"), "strain": (100.0, "strain [%]")}
_INPUT = {"field": (1e-6, "E [MV/m]"), "stress": (1e-6, "stress [MPa]"), "temperature": (1.0, "T [K]")}


def _loop_input(problem, r):
    """Index and label of the input to plot the loop against (the controlled input)."""
    names = problem.cls.input_names
    ci = names.index(problem.cls.control_input) if hasattr(problem.cls, "control_input") else 0
    if len(names) > 1 and np.ptp(r.inputs[ci]) == 0:  # e.g. an SMA stress sweep at constant T
        ci = 1 - ci
    return ci, _INPUT.get(names[ci], (1.0, names[ci]))


def plot_fit(fit_result, *, max_records: int = 6):
    """Measured data and the fitted model against the input, one panel per record and output."""
    problem = fit_result.problem
    panels = [(i, j) for i, r in enumerate(problem.records[:max_records]) for j in range(len(r.output_names))]
    ncol = min(len(panels), 3)
    nrow = int(np.ceil(len(panels) / ncol))
    fig, axes = subplots(nrow, ncol, figsize=(4.2 * ncol, 3.4 * nrow), layout="constrained", squeeze=False)
    for ax, (i, j) in zip(axes.flat, panels, strict=False):
        r = problem.records[i]
        ci, (fx, xlabel) = _loop_input(problem, r)
        fy, ylabel = _UNIT.get(r.output_names[j], (1.0, r.output_names[j]))
        x = r.inputs[ci] * fx
        ax.plot(x, r.outputs[j] * fy, ".", ms=2, color="0.55", label="data")
        ax.plot(x, fit_result.predictions[i][j] * fy, "-", lw=1.2, color="C3", label="fit")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(f"{r.name}", fontsize=9)
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(panels) :]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=8)
    return fig


def plot_residuals(fit_result):
    """Residual (data - model) against time (or sample index without a time base)."""
    problem = fit_result.problem
    n = sum(len(r.output_names) for r in problem.records)
    fig, axes = subplots(n, 1, figsize=(7, 1.9 * n + 0.6), layout="constrained", squeeze=False)
    a, k = 0, 0
    for r in problem.records:
        t = r.timepts if r.timepts is not None else np.arange(r.n_times)
        for name in r.output_names:
            res = fit_result.residuals[a : a + r.n_times]
            a += r.n_times
            fy, ylabel = _UNIT.get(name, (1.0, name))
            ax = axes[k, 0]
            ax.plot(t, res * fy, lw=0.7, color="C0")
            ax.axhline(0.0, color="k", lw=0.6)
            ax.set_ylabel(f"residual\n{ylabel}", fontsize=8)
            ax.set_title(f"{r.name}: rms {np.sqrt(np.mean(res**2)) * fy:.3g}", fontsize=8)
            ax.grid(True, alpha=0.3)
            k += 1
    axes[-1, 0].set_xlabel("time [s]" if problem.records[-1].timepts is not None else "sample")
    return fig


def plot_chains(posterior, *, max_params: int | None = None):
    """Trace plots of every parameter (every chain) after burn-in, in columns of <= 10 panels.

    ``max_params`` limits the number of panels (default: all parameters).
    """
    names = posterior.names if max_params is None else posterior.names[:max_params]
    ncol = int(np.ceil(len(names) / 10))
    nrow = int(np.ceil(len(names) / ncol))
    fig, axes = subplots(nrow, ncol, figsize=(6 * ncol, 1.5 * nrow + 0.5), layout="constrained",
                         sharex=True, squeeze=False)  # fmt: skip
    for k, name in enumerate(names):
        ax = axes[k % nrow, k // nrow]
        for c in range(posterior.samples.shape[0]):
            ax.plot(posterior.samples[c, :, k], lw=0.4, alpha=0.8)
        ax.set_ylabel(name, fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
    for k in range(len(names), nrow * ncol):
        axes[k % nrow, k // nrow].set_visible(False)
    for c in range(ncol):
        axes[-1, c].set_xlabel("iteration after burn-in")
    return fig


def _kde(x, grid):
    """Gaussian kernel density estimate with Silverman's bandwidth."""
    x = np.asarray(x, float)
    sd = x.std(ddof=1)
    iqr = np.subtract(*np.quantile(x, [0.75, 0.25]))
    h = 0.9 * min(sd, iqr / 1.34 if iqr > 0 else sd) * x.size ** (-0.2)
    if not h > 0:
        return np.zeros_like(grid)
    sub = x if x.size <= 4000 else x[:: int(np.ceil(x.size / 4000))]
    z = (grid[:, None] - sub[None, :]) / h
    return np.exp(-0.5 * z * z).sum(axis=1) / (sub.size * h * np.sqrt(2 * np.pi))


def plot_marginals(
    posterior, *, truth: dict | None = None, level: float = 0.95, max_params: int | None = None
):
    """Marginal posterior densities with mean and equal-tailed interval (seed Fig. 4.6 style).

    One panel per parameter (all of them unless ``max_params`` is given), up to 4 per row.
    """
    names = posterior.names if max_params is None else posterior.names[:max_params]
    ncol = min(len(names), 3 if len(names) <= 9 else 4)
    nrow = int(np.ceil(len(names) / ncol))
    fig, axes = subplots(nrow, ncol, figsize=(3.6 * ncol, 2.8 * nrow), layout="constrained", squeeze=False)
    flat = posterior.flat
    q = (0.5 * (1 - level), 0.5 * (1 + level))
    for ax, (k, name) in zip(axes.flat, enumerate(names), strict=False):
        x = flat[:, k]
        lo, hi = np.quantile(x, q)
        pad = 0.15 * (x.max() - x.min() or abs(x.mean()) or 1.0)
        g = np.linspace(x.min() - pad, x.max() + pad, 300)
        ax.plot(g, _kde(x, g), color="C0", lw=1.4)
        ax.axvline(x.mean(), color="C0", ls="-", lw=0.8)
        for v in (lo, hi):
            ax.axvline(v, color="C1", ls="--", lw=0.9)
        if truth and name in truth:
            ax.axvline(truth[name], color="k", lw=1.0, ls=":", label="truth")
            ax.legend(fontsize=7)
        ax.set_title(f"{name}\n{int(level * 100)}%: [{lo:.4g}, {hi:.4g}]", fontsize=8)
        ax.set_yticks([])
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(names) :]:
        ax.set_visible(False)
    return fig


def plot_pairs(posterior, *, max_params: int = 6, max_points: int = 3000):
    """Pairwise scatter of the posterior samples (lower triangle) with histograms on the diagonal."""
    names = posterior.names[:max_params]
    d = len(names)
    flat = posterior.flat[:, :d]
    if flat.shape[0] > max_points:
        flat = flat[:: int(np.ceil(flat.shape[0] / max_points))]
    fig, axes = subplots(d, d, figsize=(1.9 * d + 0.6, 1.9 * d + 0.6), layout="constrained", squeeze=False)
    for i in range(d):
        for j in range(d):
            ax = axes[i, j]
            if j > i:
                ax.set_visible(False)
                continue
            if i == j:
                ax.hist(flat[:, i], bins=30, color="C0", alpha=0.7)
                ax.set_yticks([])
            else:
                ax.plot(flat[:, j], flat[:, i], ".", ms=1, alpha=0.4, color="C0")
            ax.tick_params(labelsize=5)
            if i == d - 1:
                ax.set_xlabel(names[j], fontsize=6)
            if j == 0 and i > 0:
                ax.set_ylabel(names[i], fontsize=6)
    return fig


def plot_prediction_bands(
    bands, x, *, output: int = 0, data=None, ax=None, xlabel: str = "time [s]", ylabel: str = "output"
):
    """Mean and band of :class:`~hemkit.calibrate.PredictionBands` against ``x`` (optional data)."""
    if ax is None:
        _, ax = subplots(figsize=(6, 3.5), layout="constrained")
    mean = np.atleast_2d(bands.mean)[output]
    lo = np.atleast_2d(bands.lower)[output]
    hi = np.atleast_2d(bands.upper)[output]
    ax.fill_between(x, lo, hi, color="C0", alpha=0.3, lw=0, label=f"{int(bands.level * 100)}% band")
    ax.plot(x, mean, color="C0", lw=1.0, label="posterior mean")
    if data is not None:
        ax.plot(x, data, ".", ms=2, color="0.4", label="data")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax.figure
