"""Figures of the HEM-vs-classical comparison (:func:`hemkit.reproduce.baselines.compare`).

Every function takes a :class:`~hemkit.reproduce.baselines.Comparison`, recomputes nothing and
returns the figure.
"""

from __future__ import annotations

import numpy as np

from .figures import subplots

__all__ = ["plot_compare_creep", "plot_compare_errors", "plot_compare_inverse", "plot_compare_loops"]

_COLORS = {"HEM thermal": "C3", "HEM athermal": "C1", "PI": "C0", "GPI": "C9", "Preisach": "C2"}


def _models(curves):
    return [k for k in _COLORS if k in curves]


def plot_compare_loops(comparison, world: str = "HEM", cases=("train", "minor", "rate")):
    """Loops overlaid: data (grey) and every model's output against the input, one panel per record."""
    cases = [c for c in cases if (world, c) in comparison.curves]
    fig, axes = subplots(1, len(cases), figsize=(4.6 * len(cases), 4.2), squeeze=False)
    titles = {"train": "training record", "minor": "held-out minor loops", "rate": "10x sweep rate"}
    for ax, case in zip(axes[0], cases, strict=True):
        c = comparison.curves[(world, case)]
        e = c["inputs"] / 1e6
        ax.plot(e, c["data"], ".", color="0.6", ms=2, label="data (noisy)")
        for m in _models(c):
            ax.plot(e, c[m], "-", color=_COLORS[m], lw=1.0, label=m)
        ax.set_xlabel("field [MV/m]")
        ax.set_title(f"{world} world: {titles.get(case, case)}", fontsize=10)
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("polarization [C/m$^2$]")
    axes[0, 0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig


def plot_compare_errors(comparison, metrics=("train", "minor", "rate", "inverse")):
    """Bar chart of every error metric per world and model, error bars = std over noise seeds."""
    MODELS, WORLDS = comparison.models, comparison.worlds  # noqa: N806 - the comparison's order

    fig, axes = subplots(1, len(WORLDS), figsize=(5.0 * len(WORLDS), 4.0), squeeze=False)
    width = 0.8 / len(MODELS)
    for ax, world in zip(axes[0], WORLDS, strict=True):
        ms = [m for m in metrics if any(np.isfinite(comparison.mean_std(world, k, m)[0]) for k in MODELS)]
        x = np.arange(len(ms))
        for i, model in enumerate(MODELS):
            vals = np.array([comparison.mean_std(world, model, m) for m in ms])
            ax.bar(
                x + (i - (len(MODELS) - 1) / 2) * width,
                vals[:, 0],
                width,
                yerr=vals[:, 1],
                capsize=2,
                color=_COLORS[model],
                label=model,
            )
        ax.set_xticks(
            x, [comparison.METRICS[m].split(" [")[0].replace(" RMS", "") for m in ms], fontsize=8, rotation=15
        )
        ax.set_yscale("log")
        ax.set_title(f"{world} world", fontsize=10)
        ax.grid(alpha=0.3, axis="y", which="both")
    axes[0, 0].set_ylabel("RMS error [% of loop height]")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"mean ± std over {len(comparison.seeds)} noise seed(s)", fontsize=9)
    fig.tight_layout()
    return fig


def plot_compare_inverse(comparison, world: str = "HEM"):
    """Inverse compensation: plant output minus target for every model's inverse."""
    c = comparison.curves[(world, "inverse")]
    fig, (a1, a2) = subplots(2, 1, figsize=(7.5, 5.5), sharex=True)
    a1.plot(c["timepts"], c["target"], "k-", lw=1.5, label="target")
    for m in _models(c):
        a1.plot(c["timepts"], c[m], "-", color=_COLORS[m], lw=0.8, label=m)
        a2.plot(c["timepts"], c[m] - c["target"], "-", color=_COLORS[m], lw=0.8, label=m)
    a1.set_ylabel("plant output [C/m$^2$]")
    a1.set_title(f"{world} world: each model's inverse drives the true plant", fontsize=10)
    a1.legend(fontsize=7, ncol=3)
    a2.set_ylabel("error [C/m$^2$]")
    a2.set_xlabel("time [s]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_compare_creep(comparison, world: str = "HEM"):
    """Polarization during the held field: truth (clean), data and every model."""
    c = comparison.curves[(world, "creep")]
    t, u = c["timepts"], c["inputs"]
    hold = int(c["hold"])
    fig, ax = subplots(figsize=(7.0, 4.0))
    th = t[hold:] - t[hold]
    ax.plot(th, c["data"][hold:], ".", color="0.6", ms=2, label="data (noisy)")
    ax.plot(th, c["clean"][hold:], "k-", lw=1.5, label="truth")
    for m in _models(c):
        ax.plot(th, c[m][hold:], "-", color=_COLORS[m], lw=1.0, label=m)
    ax.set_xlabel(f"time since the field was held at {u[-1] / 1e6:.2f} MV/m [s]")
    ax.set_ylabel("polarization [C/m$^2$]")
    ax.set_title(f"{world} world: creep under a held field", fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
