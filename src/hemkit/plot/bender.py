"""Figures of the SMA bender experiment (seed Figs. 4.6-4.8) and its uncertainty bound.

Each function takes results (posteriors, :class:`~hemkit.bender.BenderResponse`) and
recomputes nothing but the densities' curves.
"""

from __future__ import annotations

import numpy as np

from .figures import subplots

__all__ = ["plot_bender_errors", "plot_bender_tracking", "plot_parameter_densities", "plot_uncertainty_bound"]

_LABELS = {"h": ("$h$", "1/s"), "H": ("$H$", "K"), "gamma": (r"$\gamma$", "K/(A$^2$ s)")}


def plot_parameter_densities(posterior, truth=None):
    """Fig. 4.6: marginal densities of gamma, h and H with their 95 % intervals.

    ``posterior`` is a :class:`~hemkit.bender.ThermalPosterior`; ``truth`` optional (h, H, gamma)
    of the simulated plant (marked as a vertical line).
    """
    from scipy.stats import gaussian_kde, norm

    order = [posterior.names.index(n) for n in ("gamma", "h", "H")]
    fig, axes = subplots(1, 3, figsize=(13, 3.6), layout="constrained")
    for ax, i, tag in zip(axes, order, "abc", strict=True):
        name = posterior.names[i]
        lo, hi = posterior.interval[i]
        mu, sd = posterior.mean[i], float(np.sqrt(posterior.cov[i, i]))
        span = [mu - 5 * sd, mu + 5 * sd]
        if truth is not None:
            span = [min(span[0], truth[i] - sd), max(span[1], truth[i] + sd)]
        x = np.linspace(*span, 400)
        if posterior.samples is not None:
            dens = gaussian_kde(posterior.samples[:, i])(x)
        else:
            dens = norm.pdf(x, mu, sd)
        ax.plot(x, dens, lw=1.5, label=f"posterior ({posterior.method})")
        band = (x >= lo) & (x <= hi)
        ax.fill_between(x[band], dens[band], alpha=0.3, label="95 % interval")
        if truth is not None:
            ax.axvline(truth[i], color="k", ls="--", lw=1, label="true (simulated plant)")
        sym, unit = _LABELS[name]
        ax.set_xlabel(f"{sym} [{unit}]")
        ax.set_title(f"({tag}) {sym}: mean {mu:.4g}, $\\Delta$ = {max(mu - lo, hi - mu):.3g}")
        ax.set_yticks([])
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    return fig


def _columns(runs):
    runs = list(runs)
    if not runs:
        from ..exceptions import ParameterError

        raise ParameterError("plot needs at least one (title, [responses]) pair")
    return runs


def plot_bender_tracking(runs):
    """Fig. 4.7: bending angle vs reference; ``runs`` = [(title, [BenderResponse, ...]), ...]."""
    runs = _columns(runs)
    fig, axes = subplots(1, len(runs), figsize=(5 * len(runs), 3.8), layout="constrained", squeeze=False)
    for ax, (title, resps), tag in zip(axes[0], runs, "abcdef", strict=False):
        ax.plot(resps[0].timepts, resps[0].reference, "k--", lw=1.0, label="reference")
        for r in resps:
            ax.plot(r.timepts, r.angle, lw=1.0, label=r.label)
        ax.set_title(f"({tag}) {title}")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("bending angle [deg]")
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    return fig


def plot_bender_errors(runs):
    """Fig. 4.8: absolute tracking error |theta - theta_d| [deg] per reference."""
    runs = _columns(runs)
    fig, axes = subplots(1, len(runs), figsize=(5 * len(runs), 3.8), layout="constrained", squeeze=False)
    for ax, (title, resps), tag in zip(axes[0], runs, "abcdef", strict=False):
        for r in resps:
            ax.plot(r.timepts, np.abs(r.angle - r.reference), lw=0.8, label=r.label)
        ax.set_title(f"({tag}) {title}")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("|angle error| [deg]")
        ax.set_yscale("log")
        ax.set_ylim(1e-2, None)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    return fig


def plot_uncertainty_bound(resp):
    """The bound on the uncertain line of (4.27) against its true value, and the current."""
    b = resp.info["bound"]
    d = resp.info["uncertain_true"]
    ok = np.isfinite(b)
    t = resp.timepts[ok]
    fig, axes = subplots(2, 1, figsize=(9, 5.5), layout="constrained", sharex=True)
    ax = axes[0]
    ax.plot(
        t,
        b[ok],
        lw=1.0,
        label="95 % bound $|\\Delta h||\\tilde T_o| + |\\Delta H||F| + |\\Delta\\gamma| u^2$",
    )
    ax.plot(t, np.abs(d[ok]), lw=0.8, label="|true uncertain term|")
    out = np.abs(d[ok]) > b[ok]
    ax.plot(t[out], np.abs(d[ok])[out], "r.", ms=2, label=f"exceeded ({out.mean() * 100:.1f} % of samples)")
    ax.set_ylabel("[K/s]")
    ax.set_title(resp.label)
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    axes[1].plot(resp.timepts, resp.current, lw=0.6)
    axes[1].set_ylabel("current [A]")
    axes[1].set_xlabel("time [s]")
    axes[1].grid(True, alpha=0.3)
    return fig
