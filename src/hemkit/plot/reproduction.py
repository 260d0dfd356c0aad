"""Figures of the seed reproduction (``hemkit reproduce``): Chapters 2-3.

Each function takes arrays the reproduction computed and returns a matplotlib figure; none
recomputes anything. One unit per quantity in every figure: field in MV/m, polarization in
C/m^2, strain in %, stress in MPa, temperature in K, time in s. Forward and inverse panels of
a figure share their axes limits.
"""

from __future__ import annotations

import numpy as np

from .figures import subplots

__all__ = [
    "QUANTITIES",
    "plot_benchmark_time",
    "plot_error_grid",
    "plot_exact_loops",
    "plot_inverse_case",
    "plot_loops_forward_inverse",
    "plot_monotonicity",
    "plot_prestress_loops",
    "plot_sma_isobaric",
    "plot_sma_isothermal",
    "save_figure",
]

#: quantity -> (factor from SI, axis label): the one unit each quantity is shown in
QUANTITIES = {
    "field": (1e-6, "field E [MV/m]"),
    "polarization": (1.0, "polarization P [C/m$^2$]"),
    "strain": (100.0, "strain [%]"),
    "stress": (1e-6, "stress [MPa]"),
    "temperature": (1.0, "temperature T [K]"),
}


def save_figure(fig, path, dpi: int = 110) -> None:
    """Write ``fig`` as a PNG at ``path`` (the figure is not pyplot-managed: nothing to close)."""
    fig.savefig(path, dpi=dpi)


def _q(name: str) -> tuple[float, str]:
    return QUANTITIES[name]


def _margins(fig, title: bool = False, **kw) -> None:
    """Fixed margins: constrained layout costs more than the drawing itself for these figures."""
    opts = {"left": 0.08, "right": 0.98, "bottom": 0.14, "top": 0.86 if title else 0.9, "wspace": 0.3,
            "hspace": 0.45}  # fmt: skip
    opts.update(kw)
    fig.subplots_adjust(**opts)


def plot_benchmark_time(timepts, exact, numerical: dict, title: str = ""):
    """The exact periodic solution and numerical solutions against time (seed Fig. 2.2).

    Parameters
    ----------
    timepts : array, shape (n,)
        Times [s].
    exact : array, shape (n,)
        Exact int x+ nu_I dE_I.
    numerical : dict
        Label -> array of shape (n,).
    """
    fig, ax = subplots(figsize=(8.0, 3.4))
    ax.plot(timepts, exact, "k", lw=2.5, label="exact")
    styles = ["C0--", "C1:", "C2-."]
    for (label, y), st in zip(numerical.items(), styles, strict=False):
        ax.plot(timepts, y, st, lw=1.3, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"$\int x_+ \nu_I\, dE_I$")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # outside: the lines fill the axes
    ax.grid(alpha=0.3)
    _margins(fig, left=0.1, right=0.74, bottom=0.15)
    return fig


def plot_error_grid(panels, row_labels, col_labels, ylim=(1e-10, 1e2)):
    """Relative errors against time in a grid of panels sharing both axes (seed Figs. 2.3-2.4).

    Parameters
    ----------
    panels : list of list of dict
        ``panels[i][j]`` maps a line label to ``(timepts, relative_error)``.
    row_labels, col_labels : sequence of str
        Titles: panel (i, j) is titled ``f"{col_labels[j]}, {row_labels[i]}"``.
    """
    n_r, n_c = len(row_labels), len(col_labels)
    fig, axes = subplots(n_r, n_c, figsize=(3.3 * n_c, 2.5 * n_r + 0.4),
                             sharey=True, squeeze=False)  # fmt: skip
    for i in range(n_r):
        for j in range(n_c):
            ax = axes[i, j]
            for label, (t, err) in panels[i][j].items():
                ax.semilogy(t, np.maximum(err, ylim[0]), lw=0.8, label=label)
            ax.set_title(f"{col_labels[j]}, {row_labels[i]}", fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            ax.set_ylim(*ylim)
            if i == n_r - 1:
                ax.set_xlabel("time [s]")
            if j == 0:
                ax.set_ylabel("relative error")
    axes[0, 0].legend(fontsize=7)
    tall = n_r > 2
    _margins(
        fig, left=0.09, bottom=0.07 if tall else 0.17, top=0.95 if tall else 0.88, wspace=0.08, hspace=0.35
    )
    return fig


def plot_exact_loops(panels):
    """Exact periodic loops, one panel per frequency, shared axes (seed Fig. 2.5).

    ``panels``: list of ``(title, input, output)``.
    """
    fig, axes = subplots(1, len(panels), figsize=(3.6 * len(panels), 3.2),
                             sharex=True, sharey=True, squeeze=False)  # fmt: skip
    for ax, (title, u, y) in zip(axes[0], panels, strict=True):
        ax.plot(u, y, lw=1.2)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("input u")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel(r"$\int x_+ \nu_I\, dE_I$")
    _margins(fig, left=0.07, bottom=0.16, wspace=0.08)
    return fig


def plot_inverse_case(timepts, targets, outputs, reference_inputs, inverse_inputs, input_name: str,
                      output_name: str, infeasible=None, title: str = ""):  # fmt: skip
    """Seed Figs. 3.8/3.12/3.14/3.16 layout: target vs achieved, inputs, absolute error.

    Parameters
    ----------
    timepts : array, shape (n,)
    targets, outputs : array, shape (n,)
        Reference output and the forward model's output under the inverse input (SI).
    reference_inputs : array, shape (n,) or None
        Input that produced the reference (None for prescribed references).
    inverse_inputs : array, shape (n,)
        Inputs the inverse found (SI).
    input_name, output_name : str
        Keys of :data:`QUANTITIES`.
    infeasible : array of bool, optional
        Steps whose target was outside the reachable range (marked).
    """
    fin, lin = _q(input_name)
    fout, lout = _q(output_name)
    fig, axes = subplots(1, 3, figsize=(11.5, 3.8), sharex=True)
    below = {"fontsize": 7, "loc": "upper center", "bbox_to_anchor": (0.5, -0.2), "ncol": 2}  # off the data
    axes[0].plot(timepts, targets * fout, "k", lw=2, label="reference")
    axes[0].plot(timepts, outputs * fout, "C1--", lw=1, label="inverse, then forward")
    axes[0].set_ylabel(lout)
    axes[0].legend(**below)
    if reference_inputs is not None:
        axes[1].plot(timepts, reference_inputs * fin, "k", lw=2, label="reference input")
    axes[1].plot(timepts, inverse_inputs * fin, "C0--", lw=1, label="inverse")
    axes[1].set_ylabel(lin)
    axes[1].legend(**below)
    err = np.abs(outputs - targets) * fout
    err[0] = np.nan
    zero = err == 0
    axes[2].semilogy(timepts, np.where(zero, np.nan, err), "C3.", ms=2, label="|error| > 0")
    n_zero = int(np.count_nonzero(zero[1:]))
    unit = lout.split("[")[-1].rstrip("]")
    axes[2].set_ylabel(f"|error| [{unit}]")
    n_steps = err.size - 1
    note = f"error exactly 0 at {n_zero} of {n_steps} steps (not drawn)" if n_zero else ""
    if n_zero == n_steps:  # nothing to draw on a log axis: say so instead of an empty decade
        note = f"error exactly 0 at all {n_steps} steps"
        axes[2].text(0.5, 0.5, "error exactly 0\nat every step", ha="center", va="center",
                     transform=axes[2].transAxes, fontsize=9)  # fmt: skip
        axes[2].set_yticks([])
        axes[2].minorticks_off()
    if infeasible is not None and np.any(infeasible):
        bad = np.asarray(infeasible, bool)
        axes[2].semilogy(timepts[bad], np.where(err[bad] > 0, err[bad], np.nan), "kx", ms=4,
                         label=f"unreachable target ({int(bad.sum())})")  # fmt: skip
    axes[2].set_title(note, fontsize=8)
    if n_zero < n_steps or (infeasible is not None and np.any(infeasible)):
        axes[2].legend(**below)
    for ax in axes:
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    _margins(fig, bool(title), left=0.085, bottom=0.3, top=0.84 if title else 0.92, wspace=0.3)
    return fig


def plot_loops_forward_inverse(
    forward,
    inverse,
    input_name: str,
    output_name: str,
    title: str = "",
    names=("forward model", "inverse, then forward"),
    points: bool = False,
):
    """Forward and inverse hysteresis loops side by side with shared axes (Figs. 3.9, 3.13, ...).

    ``forward`` and ``inverse`` are ``(inputs, outputs)`` pairs in SI units. ``points`` draws
    the inverse pair as markers (for inverse inputs that jump between hysteresis branches).
    """
    fin, lin = _q(input_name)
    fout, lout = _q(output_name)
    fig, axes = subplots(1, 2, figsize=(9.5, 3.7), sharex=True, sharey=True)
    for ax, (x, y), name in zip(axes, (forward, inverse), names, strict=True):
        style = {"ls": "none", "marker": ".", "ms": 2} if points and ax is axes[1] else {"lw": 1}
        ax.plot(np.asarray(x) * fin, np.asarray(y) * fout, **style)
        ax.set_xlabel(lin)
        ax.set_title(name, fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel(lout)
    if title:
        fig.suptitle(title, fontsize=10)
    _margins(fig, bool(title), left=0.1, bottom=0.14, top=0.82 if title else 0.9, wspace=0.06)
    return fig


def plot_sma_isothermal(curves, title: str = "isothermal loading"):
    """Stress-strain curves at constant temperatures.

    ``curves``: list of ``(temperature [K], stress [Pa] array, strain array)``.
    """
    lines = [
        (np.asarray(eps) * 100, np.asarray(sigma) * 1e-6, f"T = {temp:g} K") for temp, sigma, eps in curves
    ]
    return _sma_curves(lines, "strain", "stress", title)


def plot_sma_isobaric(curves, title: str = "thermal cycling at constant stress"):
    """Temperature-strain loops at constant stresses.

    ``curves``: list of ``(stress [Pa], temperature [K] array, strain array)``.
    """
    lines = [
        (np.asarray(temp), np.asarray(eps) * 100, f"{sigma * 1e-6:g} MPa") for sigma, temp, eps in curves
    ]
    return _sma_curves(lines, "temperature", "strain", title)


def _sma_curves(lines, x: str, y: str, title: str):
    """One axes of labelled curves ``[(x values, y values, label)]``; axis labels of QUANTITIES."""
    fig, ax = subplots(figsize=(6, 4))
    for xs, ys, label in lines:
        ax.plot(xs, ys, lw=1.2, label=label)
    ax.set_xlabel(QUANTITIES[x][1])
    ax.set_ylabel(QUANTITIES[y][1])
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    _margins(fig, left=0.12, bottom=0.12, top=0.93)
    return fig


def plot_monotonicity(series, levels, maps):
    """Seed Fig. 3.2: P against a time-varying E, and the one-step maps E -> P(E, T).

    Parameters
    ----------
    series : tuple
        ``(field, polarization, timepts)`` of the time series [SI].
    levels : array
        Candidate fields of the one-step maps [V/m].
    maps : list of tuple
        ``(T, E(T), P(T), P(levels, T))`` per fixed time.
    """
    fin, lin = _q("field")
    fout, lout = _q("polarization")
    fig, axes = subplots(1, 2, figsize=(10, 3.8), sharey=True)
    e, p, _ = series
    axes[0].plot(np.asarray(e) * fin, np.asarray(p) * fout, "k", lw=1)
    axes[0].set_title("(a) P against the time-varying input E(t)", fontsize=9)
    for k, (tk, ek, pk, pe) in enumerate(maps):
        axes[0].plot(ek * fin, pk * fout, "o", color=f"C{k}", ms=5)
        axes[1].plot(np.asarray(levels) * fin, np.asarray(pe) * fout, color=f"C{k}", lw=1.3,
                     label=f"T = {tk:g} s")  # fmt: skip
        axes[1].plot(ek * fin, pk * fout, "o", color=f"C{k}", ms=5)
    axes[1].set_title("(c) one step from the state at T: P(E, T)", fontsize=9)
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    for ax in axes:
        ax.set_xlabel(lin)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel(lout)
    _margins(fig, left=0.08, right=0.86, bottom=0.14, top=0.9, wspace=0.08)
    return fig


def plot_prestress_loops(curves):
    """90° strain loops at several prestresses, one panel each (own strain axis, shared field).

    ``curves``: list of ``(prestress [Pa], (field, strain) of a unipolar cycle, (field, strain)
    of the minor-loop signal)``.
    """
    fin, lin = _q("field")
    fout, lout = _q("strain")
    fig, axes = subplots(1, len(curves), figsize=(4.6 * len(curves), 3.6), sharex=True, squeeze=False)
    for ax, (ps, (e1, s1), (e2, s2)) in zip(axes[0], curves, strict=True):
        ax.plot(np.asarray(e2) * fin, np.asarray(s2) * fout, "C0", lw=0.8, label="minor-loop signal")
        ax.plot(np.asarray(e1) * fin, np.asarray(s1) * fout, "k--", lw=1, label="0-2 MV/m cycle")
        ax.set_title(f"prestress {ps * 1e-6:g} MPa", fontsize=9)
        ax.set_xlabel(lin)
        ax.grid(True, alpha=0.3)
    axes[0, 0].set_ylabel(lout)
    axes[0, -1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    _margins(fig, left=0.08, right=0.8, bottom=0.14, top=0.9, wspace=0.3)
    return fig
