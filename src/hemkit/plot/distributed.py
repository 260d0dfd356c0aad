"""Figures of the distributed rod (docs/distributed-plant.md): reduction error, resonance sweep.

The functions take arrays computed elsewhere (``hemkit.reproduce.ch7``) and draw them.
"""

from __future__ import annotations

import numpy as np

from .figures import subplots

__all__ = ["plot_reduction", "plot_resonance_sweep"]


def plot_reduction(omega, full, reduced: dict, title: str = ""):
    """|G(j omega)| of the full mesh and of reduced models (``reduced``: label -> response)."""
    fig, axes = subplots(2, 1, figsize=(6.5, 6), layout="constrained", squeeze=False)
    f = np.asarray(omega) / (2 * np.pi)
    g0 = abs(full[0])
    ax = axes[0, 0]
    ax.loglog(f[1:], np.abs(full[1:]) / g0, "k", lw=2, label="full mesh")
    for label, g in reduced.items():
        ax.loglog(f[1:], np.abs(g[1:]) / g0, lw=1, label=label)
    ax.set_ylabel("|G| / G(0)")
    ax.set_title(title or "frequency response, strain per unit HEM strain")
    ax.legend(fontsize=8)
    ax = axes[1, 0]
    for label, g in reduced.items():
        ax.loglog(f[1:], np.abs(g[1:] - full[1:]) / g0 + 1e-18, lw=1, label=label)
    ax.set_ylabel("|G_r - G| / G(0)")
    ax.set_xlabel("frequency [Hz]")
    for a in axes.flat:
        a.grid(True, which="both", alpha=0.3)
    return fig


def plot_resonance_sweep(ratio, rms: dict, reference_frequency: float, control_rate: float):
    """RMS tracking error [%] against the first resonance f1 (``ratio`` = f1/f_ref), per series."""
    fig, axes = subplots(1, 1, figsize=(6.5, 4), layout="constrained", squeeze=False)
    ax = axes[0, 0]
    r = np.asarray(ratio)
    for label, e in rms.items():
        ax.loglog(r, np.asarray(e), "o-", lw=1, label=label)
    ax.axvline(control_rate / reference_frequency, color="k", ls=":", lw=1, label="f1 = control rate")
    ax.axvline(1.0, color="k", ls="--", lw=1, label="f1 = reference frequency")
    ax.set_xlabel("first resonance / reference frequency, f1 / f_ref")
    ax.set_ylabel("RMS tracking error [% of amplitude]")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    return fig
