"""Figures of the uncertain optimal control (seed Figs. 6.1-6.3), Monte Carlo and Sobol."""

from __future__ import annotations

import numpy as np

from .figures import _label_axes, subplots

__all__ = ["plot_mc_convergence", "plot_optimal_inputs", "plot_relative_error", "plot_sobol",
           "plot_uncertain_tracking"]  # fmt: skip

_PCT = 100.0  # strain shown in %, as the seed


def plot_uncertain_tracking(grid):
    """Fig. 6.1: mean strain with +-2 sigma bands against the reference.

    Parameters
    ----------
    grid : list of rows, each a list of (title, OptimalControlResult)
        One panel per result; rows are the random parameters, columns the objectives.
    """
    nr, nc = len(grid), max(len(r) for r in grid)
    fig, axes = subplots(nr, nc, figsize=(5.2 * nc, 2.6 * nr), squeeze=False, layout="constrained")
    for i, row in enumerate(grid):
        for j, (title, res) in enumerate(row):
            ax = axes[i, j]
            t = res.timepts[1:]
            obj = res.objective
            mean = (res.reference + obj.mean_error)[1:] * _PCT
            sd = np.sqrt(np.maximum(obj.variance_error, 0.0))[1:] * _PCT
            ax.plot(t, res.reference[1:] * _PCT, "k--", lw=1, label="reference")
            ax.plot(t, mean, "C0", lw=1.2, label="mean")
            ax.plot(t, mean + 2 * sd, "C3:", lw=1, label="±2σ")
            ax.plot(t, mean - 2 * sd, "C3:", lw=1)
            _label_axes(ax, title, "time [s]", "strain [%]", fontsize=9)
    axes[0, 0].legend(fontsize=7)
    return fig


def plot_relative_error(cases):
    """Fig. 6.2: |mean strain - reference| / |reference| [%] per random parameter.

    ``cases``: list of (label, OptimalControlResult).
    """
    fig, axes = subplots(1, len(cases), figsize=(4.2 * len(cases), 3), squeeze=False, layout="constrained")
    for ax, (label, res) in zip(axes[0], cases, strict=True):
        rel = np.abs(res.objective.mean_error[1:]) / np.abs(res.reference[1:]) * 100
        ax.plot(res.timepts[1:], rel, lw=1)
        _label_axes(ax, f"relative error, {label} random", "time [s]", "relative error of the mean [%]",
                    fontsize=9)  # fmt: skip
    return fig


def plot_optimal_inputs(cases, ax=None):
    """Fig. 6.3: the optimal fields [MV/m]; ``cases``: list of (label, OptimalControlResult)."""
    if ax is None:
        _, ax = subplots(figsize=(8.5, 3.2), layout="constrained")
    for k, (label, res) in enumerate(cases):
        ax.step(res.timepts, res.inputs / 1e6, where="pre", lw=1.2 - 0.2 * k, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("optimal field E [MV/m]")
    # outside the axes: the curves fill the whole time range (a legend inside covered them)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(True, alpha=0.3)
    return ax.figure


def plot_mc_convergence(conv, gpc_mean, gpc_variance, label=""):
    """Monte Carlo running mean and variance (with intervals) against the GPC values.

    ``conv``: :meth:`MonteCarloResult.convergence` of a scalar output.
    """
    fig, axes = subplots(1, 2, figsize=(9, 3.2), layout="constrained")
    for ax, key, ref, name in (
        (axes[0], "mean", gpc_mean, "mean"),
        (axes[1], "variance", gpc_variance, "variance"),
    ):
        n = conv["n"]
        ax.errorbar(
            n, conv[key], yerr=conv[f"{key}_halfwidth"], fmt="o-", ms=3, capsize=2, label="Monte Carlo (95%)"
        )
        ax.axhline(ref, color="k", ls="--", lw=1, label="polynomial chaos")
        ax.set_xscale("log")
        ax.set_xlabel("number of samples")
        ax.set_ylabel(f"{name} {label}")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    return fig


def plot_sobol(names, first, total, qoi_labels):
    """Bar chart of first-order and total Sobol indices: arrays (n_params, n_qoi)."""
    first, total = np.atleast_2d(first), np.atleast_2d(total)
    nq = first.shape[1]
    fig, axes = subplots(1, nq, figsize=(3.6 * nq, 3), squeeze=False, layout="constrained")
    x = np.arange(len(names))
    for q, ax in enumerate(axes[0]):
        ax.bar(x - 0.18, first[:, q], 0.36, label="first order")
        ax.bar(x + 0.18, total[:, q], 0.36, label="total")
        ax.set_xticks(x, names, fontsize=8)
        ax.set_ylim(0, 1.05)
        ax.set_title(qoi_labels[q], fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    return fig
