"""Hysteresis loops, time series and the benchmark error study."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

# Figures are built as matplotlib.figure.Figure objects, not through pyplot: importing or
# using hemkit.plot never selects or switches the user's backend, and savefig works headless.

#: display scale and label text per unit
_UNITS = {"V/m": (1e-6, "MV/m"), "Pa": (1e-6, "MPa"), "K": (1.0, "K"), "C/m^2": (1.0, "C/m$^2$")}
_SYMBOLS = {"field": "E", "polarization": "P", "strain": "ε", "stress": "σ", "temperature": "T"}


def _figure(**kw):
    return Figure(layout="constrained", **kw)


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, layout=None, **kw):
    """``pyplot.subplots`` without pyplot: (Figure, axes) not registered with any backend.

    ``figsize`` and ``layout`` go to the Figure, everything else to ``Figure.subplots``
    (``sharex``, ``sharey``, ``squeeze``, ``gridspec_kw``, ...).
    """
    fig = Figure(figsize=figsize, layout=layout)
    return fig, fig.subplots(nrows, ncols, **kw)


def _nonempty(items, what: str) -> list:
    """``list(items)``; a ParameterError ``plot needs at least one <what>`` if it is empty."""
    items = list(items)
    if not items:
        from ..exceptions import ParameterError

        raise ParameterError(f"plot needs at least one {what}")
    return items


def _label_axes(ax, title: str, xlabel: str, ylabel: str, **title_kw) -> None:
    """Title (``title_kw``: e.g. ``fontsize``), axis labels and the light grid of a panel."""
    ax.set_title(title, **title_kw)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)


def _axes(ax, figsize):
    if ax is not None:
        return ax
    return _figure(figsize=figsize).subplots()


def _scale(name: str, unit: str, values) -> tuple[float, str]:
    """(factor, axis label) for a signal: SI values times factor in the label's unit."""
    if unit == "-":  # dimensionless strain: in % in every figure (issue 24: one unit throughout)
        factor, text = 100.0, "%"
    else:
        factor, text = _UNITS.get(unit, (1.0, unit))
    sym = _SYMBOLS.get(name)
    label = name.replace("_", " ") + (f" {sym}" if sym else "")
    return factor, f"{label} [{text}]"


def _driving_input(resp) -> int:
    """Index of the input that varies most (relative to its size): the loop's x-axis."""
    rel = [np.ptp(u) / max(np.abs(u).max(), 1e-300) for u in resp.inputs]
    return int(np.argmax(rel))


def plot_loop(resp, output: str | None = None, ax=None, input: str | None = None, **line_kw):
    """Plot an output against an input (the hysteresis loop), labelled from the result.

    Parameters
    ----------
    resp : HysteresisResponse
    output : str, optional
        Output name; default the first (polarization; strain for the SMA).
    ax : matplotlib Axes, optional
    input : str, optional
        Input name on the x-axis; default the input that varies most (the field for the
        ferroelectric models; temperature or stress for the SMA).
    """
    name = output or resp.output_names[0]
    j = _driving_input(resp) if input is None else resp.input_names.index(input)
    x_name, x_unit = resp.input_names[j], resp.input_units[j]
    y = resp.output(name)
    yf, ylabel = _scale(name, resp.output_units[resp.output_names.index(name)], y)
    xf, xlabel = _scale(x_name, x_unit, resp.inputs[j])
    ax = _axes(ax, (5, 4))
    ax.plot(resp.inputs[j] * xf, y * yf, **line_kw)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(f"{name.replace('_', ' ')} vs {x_name}", fontsize=9)
    ax.grid(True, alpha=0.3)
    return ax.figure


def plot_loops(resp, **line_kw):
    """One loop panel per output and varying input (90-degree: P-E and strain-E; SMA: both inputs).

    Inputs that stay constant over the run (e.g. the SMA stress at a fixed load) get no panel.
    """
    varying = [j for j, u in enumerate(resp.inputs) if np.ptp(u) > 1e-12 * max(np.abs(u).max(), 1e-300)]
    varying = varying or [0]
    pairs = [(out, resp.input_names[j]) for out in resp.output_names for j in varying]
    fig = _figure(figsize=(4.6 * len(pairs), 3.8))
    axes = np.atleast_1d(fig.subplots(1, len(pairs)))
    for ax, (out, inp) in zip(axes, pairs, strict=True):
        plot_loop(resp, out, ax=ax, input=inp, **line_kw)
    return fig


def plot_timeseries(resp, fig=None):
    """Plot every input and every output against time, one panel each, labelled from the result."""
    n = len(resp.input_names) + len(resp.output_names)
    if fig is None:
        fig = _figure(figsize=(7, 1.7 * n + 0.5))
    axes = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    rows = [
        (nm, un, u, "k") for nm, un, u in zip(resp.input_names, resp.input_units, resp.inputs, strict=True)
    ]
    rows += [(nm, un, y, None) for nm, un, y in zip(resp.output_names, resp.output_units, resp.outputs,
                                                    strict=True)]  # fmt: skip
    for ax, (name, unit, values, color) in zip(axes, rows, strict=True):
        factor, label = _scale(name, unit, values)
        ax.plot(resp.timepts, values * factor, color=color)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    return fig


def plot_benchmark_study(study):
    """Mean relative error vs step size for each period and method (seed Fig. 2.3)."""
    fig = _figure(figsize=(5.5, 4))
    ax = fig.subplots()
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
        fig = _figure(figsize=(11, 3.2))
    axes = fig.subplots(1, 3)
    unit = "C/m^2" if inv.output_name == "polarization" else "-"
    factor, ylab = _scale(inv.output_name, unit, inv.targets)
    err_unit = ylab[ylab.rindex("[") :]
    t = inv.timepts
    axes[0].plot(t, inv.targets * factor, "k", lw=2, label="reference")
    axes[0].plot(t, inv.outputs * factor, "C1--", lw=1, label="inverse + forward")
    axes[0].set_ylabel(ylab)
    axes[0].legend(fontsize=7)
    in_factor, in_label = _scale(inv.input_name, "V/m" if inv.input_name == "field" else "K", inv.inputs)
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
    axes[2].set_ylabel("|error| " + err_unit)
    if inv.infeasible.any():
        axes[2].plot(t[inv.infeasible], err[inv.infeasible] * factor, "kx", ms=4, label="infeasible")
        axes[2].legend(fontsize=7)
    for ax in axes:
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
    return fig


def plot_loop_pair(x_left, y_left, x_right, y_right, xlabel, ylabel, titles=("forward", "inverse")):
    """Two loops side by side (seed Figs. 3.9, 3.13, 3.15, 3.17).

    ``xlabel`` is one label for both panels or a pair (left, right).
    """
    fig = _figure(figsize=(9, 3.6))
    axes = fig.subplots(1, 2)
    xlabels = (xlabel, xlabel) if isinstance(xlabel, str) else tuple(xlabel)
    for ax, x, y, title, xl in zip(axes, (x_left, x_right), (y_left, y_right), titles, xlabels, strict=True):
        ax.plot(x, y, lw=1)
        ax.set_xlabel(xl)
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
    return fig


def plot_error_series(timepts, series: dict, title: str = "", ax=None):
    """Relative errors against time on a log axis, one line per label (seed Figs. 2.3-2.4)."""
    ax = _axes(ax, (5, 3.2))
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
    fig = _figure(figsize=(6, 3.4))
    ax = fig.subplots()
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
    fig = _figure(figsize=(7, 3.4))
    ax = fig.subplots()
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
