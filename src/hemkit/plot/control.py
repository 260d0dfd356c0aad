"""Closed-loop figures (seed Figs. 4.1-4.5) and the chatter comparison.

Each function takes a sequence of ``(label, ClosedLoopResponse)`` pairs (one panel column per
case) and returns the figure; nothing is simulated here.
"""

from __future__ import annotations

import numpy as np

from .figures import _label_axes, _nonempty, subplots

__all__ = [
    "plot_chatter_comparison",
    "plot_closed_loop_field",
    "plot_closed_loop_hysteresis",
    "plot_field_strain_loops",
    "plot_inversion_error",
    "plot_sliding_surface",
    "plot_tracking",
]

_MU = 100.0  # strain in % (the unit of Chapters 3, 4 and 6)


def _cases(cases):
    return _nonempty(cases, "(label, response) pair")


def _panel_label(i):
    return f"({chr(ord('a') + i)})"


def _panel_row(items, height):
    """A figure with one row of 5-inch panels, ``height`` inches tall; (fig, [(j, ax, item)])."""
    fig, axes = subplots(1, len(items), figsize=(5 * len(items), height), layout="constrained", squeeze=False)
    return fig, [(j, axes[0, j], item) for j, item in enumerate(items)]


def plot_tracking(cases):
    """Fig. 4.1: output vs reference (top) and relative error (bottom), one column per case."""
    cases = _cases(cases)
    fig, axes = subplots(2, len(cases), figsize=(5 * len(cases), 6), layout="constrained", squeeze=False,
                         sharey="row")
    for j, (label, r) in enumerate(cases):
        ax = axes[0, j]
        ax.plot(r.timepts, r.reference * _MU, "k--", lw=1.0, label="reference $y_d$")
        ax.plot(r.timepts, r.outputs * _MU, lw=1.0, label="output $y$")
        ax.set_title(f"{_panel_label(j)} {label}")
        ax.set_ylabel("strain [%]")
        ax = axes[1, j]
        ax.plot(r.timepts, r.relative_error * 100, lw=0.8)
        ax.set_title(f"{_panel_label(j + len(cases))} relative error, {label.split(' (')[0]}")
        ax.set_ylabel("$(y - y_d)/y_d$ [%]")
        ax.set_xlabel("time [s]")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    # one legend above the panels: inside, it covered the tracking curves
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside upper center", ncol=2, fontsize=8)
    return fig


def plot_closed_loop_hysteresis(cases):
    """Fig. 4.2: output strain against the applied field."""
    fig, panels = _panel_row(_cases(cases), 4)
    for j, ax, (label, r) in panels:
        ax.plot(r.field[1:] / 1e6, r.outputs[1:] * _MU, lw=0.6)
        _label_axes(ax, f"{_panel_label(j)} {label}", "field E [MV/m]", "output strain [%]")
    return fig


def plot_field_strain_loops(curves):
    """Material strain against field for open-loop field cycles: ``[(label, field, strain), ...]``.

    The Fig. 4.2 variant: one panel per curve, each on its own axes (a loop a fraction of a
    percent wide is invisible next to one of full width).

    Raises
    ------
    ParameterError
        If no curve is given.
    """
    fig, panels = _panel_row(_nonempty(curves, "(label, field, strain) curve"), 4)
    for j, ax, (label, e, eps) in panels:
        ax.plot(np.asarray(e) / 1e6, np.asarray(eps) * _MU, lw=0.8)
        _label_axes(ax, f"{_panel_label(j)} {label}", "field E [MV/m]", "material strain [%]", fontsize=9)
    return fig


def plot_inversion_error(cases, e_max=None):
    """Fig. 4.3: inversion error e = eps_mat - u with the bound +-e_max/b (dashed).

    ``e_max`` : sequence of the bounds on |b e| [1/s] per case (optional).
    """
    fig, panels = _panel_row(_cases(cases), 4)
    for j, ax, (label, r) in panels:
        e = r.inversion_error * _MU
        sat = r.saturated
        ax.plot(r.timepts, np.where(sat, np.nan, e), lw=0.7, label="e (inverse reached u)")
        if sat.any():
            ax.plot(
                r.timepts,
                np.where(sat, e, np.nan),
                lw=0.7,
                color="tab:red",
                label="e (inverse saturated)",
            )
        if e_max is not None:
            bound = e_max[j] / r.actuator_gain * _MU
            ax.axhline(bound, color="k", ls="--", lw=0.8, label=r"$\pm e_{max}/b$")
            ax.axhline(-bound, color="k", ls="--", lw=0.8)
        _label_axes(ax, f"{_panel_label(j)} {label}", "time [s]", "inversion error e [%]")
        ax.legend(fontsize=7)
    return fig


def plot_closed_loop_field(cases):
    """Fig. 4.4: the applied (quantized) field."""
    fig, panels = _panel_row(_cases(cases), 3.6)
    for j, ax, (label, r) in panels:
        ax.step(r.timepts, r.field / 1e6, where="pre", lw=0.7)
        _label_axes(ax, f"{_panel_label(j)} {label}", "time [s]", "field E [MV/m]")
    return fig


def plot_sliding_surface(cases, lam: float):
    """Fig. 4.5: s = lam y1 + y2 along the output trajectory (``lam`` [1/s])."""
    fig, panels = _panel_row(_cases(cases), 3.6)
    for j, ax, (label, r) in panels:
        ax.plot(r.timepts, r.trajectory_surface(lam) * _MU, lw=0.7)
        _label_axes(ax, f"{_panel_label(j)} {label}", "time [s]", "s [%]")
    return fig


def plot_chatter_comparison(cases, max_columns: int = 4):
    """Fields (top) and tracking errors (bottom) of several laws on one reference.

    The laws are laid out in blocks of at most ``max_columns`` columns (the Chapter 4 study
    compares seven), each block a row of field panels above a row of error panels; all field
    panels share one scale, all error panels another.
    """
    cases = _cases(cases)
    ncol = max(1, min(len(cases), int(max_columns)))
    nblock = -(-len(cases) // ncol)
    fig, axes = subplots(2 * nblock, ncol, figsize=(4.2 * ncol, 5.5 * nblock), layout="constrained",
                             squeeze=False)  # fmt: skip
    for j, (label, r) in enumerate(cases):
        ch = r.chatter()
        row, col = 2 * (j // ncol), j % ncol
        ax = axes[row, col]
        ax.step(r.timepts, r.field / 1e6, where="pre", lw=0.6)
        ax.set_title(f"{label}\nTV(E) = {ch['field_total_variation'] / 1e6:.1f} MV/m, "
                     f"{ch['field_reversals_per_s']:.0f} reversals/s", fontsize=9)  # fmt: skip
        ax.set_ylabel("field E [MV/m]")
        if j:
            ax.sharey(axes[0, 0])
        ax = axes[row + 1, col]
        ax.plot(r.timepts, r.tracking_error * _MU, lw=0.6)
        ax.set_title(f"rms error {ch['rms_tracking_error'] * _MU:.2g} %", fontsize=9)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("$y - y_d$ [%]")
        if j:
            ax.sharey(axes[1, 0])
    for k in range(len(cases), nblock * ncol):  # the last block's empty places
        for ax in axes[2 * (k // ncol):2 * (k // ncol) + 2, k % ncol]:
            ax.set_visible(False)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    return fig
