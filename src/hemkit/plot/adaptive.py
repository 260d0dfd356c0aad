"""Figures of the adaptive closed loop (seed Figs. 5.1-5.4); they recompute nothing."""

from __future__ import annotations

import numpy as np

from .figures import subplots

__all__ = ["plot_adaptive_loops", "plot_adaptive_tracking", "plot_tracking_errors", "plot_weight_error"]


def plot_adaptive_tracking(responses: dict):
    """Fig. 5.1: y1 against the desired trajectory (dashed), one panel per response.

    Parameters
    ----------
    responses : dict of str -> AdaptiveResponse
        Panel title -> result.
    """
    # shared axes: the panels compare the laws' tracking at one scale
    fig, axes = subplots(len(responses), 1, figsize=(7, 2.4 * len(responses)), layout="constrained",
                             sharex=True, sharey=True, squeeze=False)  # fmt: skip
    for ax, (name, r) in zip(axes[:, 0], responses.items(), strict=True):
        ax.plot(r.timepts, r.outputs[0], lw=1.0, label="$y_1$")
        ax.plot(r.timepts, r.reference[0], "k--", lw=0.8, label="$y_d$")
        ax.set_ylabel("displacement [m]")
        ax.set_title(name, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1, 0].set_xlabel("time [s]")
    return fig


def plot_tracking_errors(responses: dict, title: str | None = None):
    """Fig. 5.2: |y1 - y_d| (top) and |y2 - y_d'| (bottom), log scale, one line per response.

    Parameters
    ----------
    responses : dict of str -> AdaptiveResponse
        Legend label -> result.
    title : str, optional
        The figure's title.

    The legend sits below the panels (it covered the error curves inside them), and the
    y axes start a decade below the smallest error after the first sample: the run starts on
    the reference, and the exact zero there (drawn at 1e-12) stretched the axis by decades.
    """
    fig, axes = subplots(2, 1, figsize=(7, 5.6), layout="constrained", sharex=True)
    styles = ["-", "--", ":", "-."]
    low = [np.inf, np.inf]
    for i, (name, r) in enumerate(responses.items()):
        err = np.abs(r.state_errors)
        for row in range(2):
            axes[row].semilogy(r.timepts, np.maximum(err[row], 1e-12), styles[i % 4], lw=0.9, label=name)
            later = err[row, 1:]
            if np.any(later > 0):
                low[row] = min(low[row], float(later[later > 0].min()))
    for row in range(2):
        if np.isfinite(low[row]):
            axes[row].set_ylim(bottom=max(low[row] / 10, 1e-12))
    axes[0].set_ylabel(r"$|y_1 - y_d|$ [m]")
    axes[1].set_ylabel(r"$|y_2 - \dot y_d|$ [m/s]")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 2), fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def plot_weight_error(responses: dict):
    """Fig. 5.3: l2 norm of the weight error xi_hat - xi over time."""
    fig, ax = subplots(figsize=(7, 3.4), layout="constrained")
    styles = ["-", "--", ":", "-."]
    for i, (name, r) in enumerate(responses.items()):
        ax.plot(r.timepts, r.weight_error_norm, styles[i % 4], lw=1.1, label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"$\|\hat\xi - \xi\|_2$")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def plot_adaptive_loops(responses: dict):
    """Fig. 5.4: the stage force b P (unbiased polarization) against the field, one panel each."""
    n = len(responses)
    # shared axes: the solves and discretisations compared at one scale
    fig, axes = subplots(1, n, figsize=(3.6 * n, 3.4), layout="constrained", squeeze=False, sharex=True,
                         sharey=True)  # fmt: skip
    for ax, (name, r) in zip(axes[0], responses.items(), strict=True):
        ax.plot(r.inputs[0] / 1e6, r.unbiased_polarization, lw=0.6)
        ax.set_xlabel("field u [MV/m]")
        ax.set_title(name, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel(r"$b\,P$ = $(b/\eta)u - bP_R + P_B$")
    return fig
