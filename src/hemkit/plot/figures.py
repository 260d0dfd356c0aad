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


def plot_inverse(inv, reference_inputs=None, fig=None):
    """Seed Figs. 3.8/3.12/3.14 layout: target vs achieved, inverse input, absolute error."""
    if fig is None:
        fig = plt.figure(figsize=(11, 3.2), layout="constrained")
    axes = fig.subplots(1, 3)
    out_unit = "C/m$^2$" if inv.output_name == "polarization" else "-"
    factor = 1.0 if inv.output_name == "polarization" else 1e6
    ylab = inv.output_name + (f" [{out_unit}]" if factor == 1.0 else " [µε]")
    t = inv.timepts
    axes[0].plot(t, inv.targets * factor, "k", lw=2, label="reference")
    axes[0].plot(t, inv.outputs * factor, "C1--", lw=1, label="inverse + forward")
    axes[0].set_ylabel(ylab)
    axes[0].legend(fontsize=7)
    in_factor, in_label = (1e-6, "field [MV/m]") if inv.input_name == "field" else (1.0, "temperature [K]")
    if reference_inputs is not None:
        axes[1].plot(t, np.asarray(reference_inputs) * in_factor, "k", lw=2, label="reference input")
    axes[1].plot(t, inv.inputs * in_factor, "C0--", lw=1, label="inverse")
    axes[1].set_ylabel(in_label)
    axes[1].legend(fontsize=7)
    err = np.abs(inv.residuals)
    err[0] = np.nan
    axes[2].semilogy(t, np.where(err > 0, err * factor, np.nan), "C3.", ms=2)
    zeros = int(np.count_nonzero(err[1:] == 0))
    if zeros:
        axes[2].set_title(f"error exactly 0 at {zeros} of {err.size - 1} steps (not shown)", fontsize=8)
    axes[2].set_ylabel("|error| " + ("[C/m$^2$]" if factor == 1.0 else "[µε]"))
    if inv.infeasible.any():
        axes[2].plot(t[inv.infeasible], err[inv.infeasible] * factor, "kx", ms=4, label="infeasible")
        axes[2].legend(fontsize=7)
    for ax in axes:
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
    return fig


def plot_loop_pair(x_left, y_left, x_right, y_right, xlabel, ylabel, titles=("forward", "inverse")):
    """Two loops side by side (seed Figs. 3.9, 3.13, 3.15, 3.17)."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
    for ax, x, y, title in zip(axes, (x_left, x_right), (y_left, y_right), titles, strict=True):
        ax.plot(x, y, lw=1)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
    return fig


def plot_error_series(timepts, series: dict, title: str = "", ax=None):
    """Relative errors against time on a log axis, one line per label (seed Figs. 2.3-2.4)."""
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.2), layout="constrained")
    for label, err in series.items():
        ax.semilogy(timepts[label] if isinstance(timepts, dict) else timepts, err, lw=1, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("relative error")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return ax.figure


def plot_table_memory(labels, bytes_180, bytes_90):
    """Bar chart of look-up-table memory per layout (seed Table 2.2), log scale."""
    fig, ax = plt.subplots(figsize=(6, 3.4), layout="constrained")
    x = np.arange(len(labels))
    ax.bar(x - 0.2, np.asarray(bytes_180) / 1024, 0.4, label="180°")
    ax.bar(x + 0.2, np.asarray(bytes_90) / 1024, 0.4, label="90°")
    ax.set_xticks(x, labels, fontsize=8)
    ax.set_yscale("log")
    ax.set_ylabel("table memory [KiB]")
    ax.set_xlabel("table layout (N_I = N_c = 40)")
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", which="both", alpha=0.3)
    return fig


def plot_speed_comparison(labels, slow_us, fast_us, names=("O(N_I N_c)", "O(N_c)"), xlabel="grid N_I x N_c"):
    """Per-step times of two algorithms on a log axis (seed Table 2.3)."""
    fig, ax = plt.subplots(figsize=(7, 3.4), layout="constrained")
    x = np.arange(len(labels))
    ax.bar(x - 0.2, slow_us, 0.4, label=names[0])
    ax.bar(x + 0.2, fast_us, 0.4, label=names[1])
    ax.set_xticks(x, labels, fontsize=7, rotation=30)
    ax.set_yscale("log")
    ax.set_ylabel("time per step [µs]")
    ax.set_xlabel(xlabel)
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", which="both", alpha=0.3)
    return fig
