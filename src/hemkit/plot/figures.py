"""Hysteresis loops, time series and the benchmark error study."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg", force=False)  # files only; no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

_SCALE = {"C/m^2": (1.0, "C/m$^2$"), "-": (1e6, "µε")}  # strain shown in microstrain


def _label(name: str, unit: str) -> tuple[float, str]:
    factor, text = _SCALE.get(unit, (1.0, unit))
    return factor, f"{name.replace('_', ' ')} [{text}]"


def plot_loop(resp, output: str | None = None, ax=None, **line_kw):
    """Plot an output against the field E [MV/m] (the hysteresis loop).

    Parameters
    ----------
    resp : HysteresisResponse
    output : str, optional
        Output name; default the first (polarization).
    ax : matplotlib Axes, optional
    """
    name = output or resp.output_names[0]
    unit = resp.output_units[resp.output_names.index(name)]
    factor, ylabel = _label(name, unit)
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 4), layout="constrained")
    ax.plot(resp.inputs[0] / 1e6, resp.output(name) * factor, **line_kw)
    ax.set_xlabel("electric field E [MV/m]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    return ax.figure


def plot_timeseries(resp, fig=None):
    """Plot the field and every output against time, one panel each."""
    n = 1 + len(resp.output_names)
    if fig is None:
        fig = plt.figure(figsize=(7, 1.9 * n + 0.5), layout="constrained")
    axes = fig.subplots(n, 1, sharex=True)
    axes[0].plot(resp.timepts, resp.inputs[0] / 1e6, color="k")
    axes[0].set_ylabel("E [MV/m]")
    for ax, name, unit, y in zip(axes[1:], resp.output_names, resp.output_units, resp.outputs,
                                 strict=True):  # fmt: skip
        factor, label = _label(name, unit)
        ax.plot(resp.timepts, y * factor)
        ax.set_ylabel(label)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    return fig


def plot_benchmark_study(study):
    """Mean relative error vs step size for each period and method (seed Fig. 2.3)."""
    fig, ax = plt.subplots(figsize=(5.5, 4), layout="constrained")
    markers = {"implicit_euler": "o-", "bdf2": "s--"}
    for m in study.methods:
        for i, p in enumerate(study.periods):
            h = p / np.asarray(study.steps_per_period)
            ax.loglog(h, study.mean_error[m][i], markers.get(m, "x-"),
                      label=f"{m}, 2T = {p:g} s")  # fmt: skip
    ax.set_xlabel("time step h [s]")
    ax.set_ylabel("mean relative error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return fig
