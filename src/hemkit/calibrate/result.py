"""The result of a least-squares calibration (:func:`hemkit.calibrate.fit`).

:class:`FitResult` holds the fitted values, their covariance, intervals and flags, the noise
statistics and the fitted preset, with text and file reports. Defined here, apart from the
solver in :mod:`hemkit.calibrate.lsq` (which re-exports it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..params import Preset
from .params import preset_to_toml

if TYPE_CHECKING:
    from .problem import FitProblem

__all__ = ["FitResult"]


@dataclass(frozen=True)
class FitResult:
    """Result of :func:`fit`.

    Attributes
    ----------
    names : list of str
        Fitted scalars (model parameters, then nuisance terms).
    values : dict
        Fitted physical values by name.
    z : ndarray
        The optimum in scaled variables.
    covariance_z : ndarray, shape (n_params, n_params)
        sigma^2 (J^T J)^{-1} in scaled variables.
    std : dict
        Delta-method standard deviations [physical units].
    intervals : dict
        Approximate 95% intervals (z +- 1.96 sd mapped back: asymmetric for log parameters).
    sigma : dict
        Estimated noise standard deviation per output group [output units].
    rmse : dict
        Root-mean-square residual per output group.
    preset : Preset
        The start preset with the fitted model parameters.
    success : bool
    message : str
    cost : float
        0.5 * sum of weighted squared residuals at the optimum.
    nfev : int
        Total simulations over all starts.
    starts : list of float
        Final cost of each start.
    rank_deficient : bool
        Whether the Fisher information J^T J was numerically singular (some parameters are
        not identifiable from these data; see ``flags``).
    flags : dict
        Per parameter a tuple of flags: ``'not identifiable'`` (the data do not determine it:
        zero sensitivity, or a direction of the Fisher information with a negligible
        eigenvalue that it dominates; its std is inf and its interval the bounds),
        ``'poorly identified'`` (the 95% interval covers more than the bound box),
        ``'at lower bound'`` / ``'at upper bound'``.
    fisher_rank, fisher_condition : int, float
        Rank and condition number of the column-normalized Fisher information.
    sensitivity : dict
        Per parameter the norm of its Jacobian column in noise units (|d r / d z|): 0 means
        the output does not depend on it.
    noise_model : str
        ``'white'`` or ``'ar1'`` (residuals modelled as AR(1) within each record row).
    autocorrelation : dict
        Lag-1 autocorrelation of the residuals per output group.
    effective_samples : dict
        Effective sample size per output group, n (1 - rho) / (1 + rho).
    rmse_percent : dict
        RMS residual in % of the loop height (the peak-to-peak range of the data) per group.
    initial_states : dict
        The named initial state of each record (chosen by the fit where it was ``'auto'``).
    initial_state_costs : dict
        For ``'auto'``: the profile deviance sum_g n_g ln(RMS_g^2) of each candidate state
        (lower is better; empty otherwise).
    """

    names: list
    values: dict
    z: np.ndarray
    covariance_z: np.ndarray
    std: dict
    intervals: dict
    sigma: dict
    rmse: dict
    preset: Preset
    success: bool
    message: str
    cost: float
    nfev: int
    starts: list
    rank_deficient: bool
    problem: FitProblem = field(repr=False)
    residuals: np.ndarray = field(repr=False)
    predictions: list = field(repr=False)
    elapsed: float = 0.0
    flags: dict = field(default_factory=dict)
    fisher_rank: int = 0
    fisher_condition: float = 1.0
    sensitivity: dict = field(default_factory=dict)
    noise_model: str = "white"
    autocorrelation: dict = field(default_factory=dict)
    effective_samples: dict = field(default_factory=dict)
    rmse_percent: dict = field(default_factory=dict)
    initial_states: dict = field(default_factory=dict)
    initial_state_costs: dict = field(default_factory=dict)

    @property
    def correlation(self) -> np.ndarray:
        """Correlation matrix of the scaled parameters."""
        d = np.sqrt(np.clip(np.diag(self.covariance_z), 1e-300, None))
        return self.covariance_z / np.outer(d, d)

    def to_toml(self, path=None) -> str:
        """The fitted preset as TOML (written to ``path`` if given); returns the text."""
        lines = [f"hemkit calibrate: fitted {', '.join(self.names)}"]
        for n in self.names:
            lines.append(f"  {n} = {self.values[n]:.8g} +- {self.std[n]:.3g}")
        text = preset_to_toml(self.preset, header="\n".join(lines))
        if path is not None:
            from ..io import atomic_target  # unique temporary file + atomic rename

            with atomic_target(Path(path)) as tmp:
                tmp.write_text(text, encoding="utf-8")
        return text

    def summary(self) -> str:
        """A plain-text table of the estimates, flags and fit statistics."""
        w = max(len(n) for n in self.names)
        rows = [f"{'parameter':<{w}}  {'estimate':>13}  {'std':>10}  95% interval{'':<26}  flags"]
        for n in self.names:
            lo, hi = self.intervals[n]
            iv = f"[{lo:.6g}, {hi:.6g}]"
            unit = self.problem.unit_of(n)
            rows.append(
                f"{n:<{w}}  {self.values[n]:>13.6g}  {self.std[n]:>10.3g}  {iv:<38}  "
                f"{', '.join(self.flags.get(n, ())) or '-'}{f'  [{unit}]' if unit else ''}"
            )
        for g in self.sigma:
            pct = self.rmse_percent.get(g)
            rows.append(f"noise sigma ({g}) = {self.sigma[g]:.4g}, rmse = {self.rmse[g]:.4g}")
            if pct is not None:
                rows.append(f"rmse ({g}) = {pct:.2f}% of the loop height")
            if g in self.autocorrelation:
                rows.append(
                    f"residual lag-1 autocorrelation ({g}) = {self.autocorrelation[g]:.3f}, effective "
                    f"sample size {self.effective_samples[g]:.0f}; noise model {self.noise_model}"
                )
        rows.append(
            f"Fisher information: rank {self.fisher_rank} of {len(self.names)}, condition "
            f"{self.fisher_condition:.3g}"
        )
        rows.append(self._initial_state_text())
        bad = [n for n in self.names if "not identifiable" in self.flags.get(n, ())]
        if bad:
            rows.append(f"not identifiable from these data: {', '.join(bad)} (fix them or change the data)")
        strong = self.strong_correlations()
        if strong:
            rows.append("strong correlations: " + "; ".join(f"{a}~{b} {c:+.3f}" for a, b, c in strong))
        return "\n".join(rows)

    def _initial_state_text(self) -> str:
        states = ", ".join(f"{k}: {v}" for k, v in self.initial_states.items())
        text = f"initial state {states}"
        if self.initial_state_costs:
            costs = ", ".join(f"{k} {v:.4g}" for k, v in self.initial_state_costs.items())
            text += f" (fitted among named states; deviance {costs})"
        return text

    def strong_correlations(self, threshold: float = 0.95) -> list:
        """Pairs of identifiable parameters with |correlation| > ``threshold``."""
        c = self.correlation
        ok = [k for k, n in enumerate(self.names) if "not identifiable" not in self.flags.get(n, ())]
        out = []
        for i in ok:
            for j in ok:
                if j > i and abs(c[i, j]) > threshold:
                    out.append((self.names[i], self.names[j], float(c[i, j])))
        return out

    def report_lines(self) -> list[str]:
        """Markdown of the least-squares results (table with flags, correlations, residual stats)."""
        lines = [
            "| parameter | estimate | std | 95% interval | unit | flags |",
            "|---|---|---|---|---|---|",
        ]
        for n in self.names:
            lo, hi = self.intervals[n]
            flags = ", ".join(self.flags.get(n, ())) or "-"
            lines.append(
                f"| {n} | {self.values[n]:.6g} | {self.std[n]:.3g} | [{lo:.6g}, {hi:.6g}] | "
                f"{self.problem.unit_of(n) or '-'} | {flags} |"
            )
        lines += ["", f"Model: rates {self.problem.rates}, method {self.problem.method}; "
                  f"{self._initial_state_text()}."]  # fmt: skip
        if self.problem.range_widened is not None:
            lo, hi = self.problem.range_widened
            lines.append(f"The data exceed the preset's input range: widened to [{lo:.6g}, {hi:.6g}].")
        lines += [f"**Unit check:** {w}" for w in self.problem.unit_warnings]
        lines += ["", f"Fisher information (column-normalized): rank {self.fisher_rank} of "
                  f"{len(self.names)}, condition number {self.fisher_condition:.3g}."]  # fmt: skip
        bad = [n for n in self.names if "not identifiable" in self.flags.get(n, ())]
        if bad:
            lines.append(
                f"**Not identifiable from these data: {', '.join(bad)}.** The output does not "
                "(or only through a combination with other parameters) depend on them; their "
                "intervals are the bounds. Fix them at known values or use data that excite them."
            )
        at = [n for n in self.names if any(f.startswith("at ") for f in self.flags.get(n, ()))]
        if at:
            lines.append(f"**At a bound: {', '.join(at)}** (the interval is one-sided; widen the bounds "
                         "or check the model).")  # fmt: skip
        lines += ["", "Noise and residuals:", ""]
        for g in self.sigma:
            pct = self.rmse_percent.get(g, float("nan"))
            lines.append(
                f"- {g}: sigma {self.sigma[g]:.4g}, RMS {self.rmse[g]:.4g} ({pct:.2f}% of the loop "
                f"height), lag-1 autocorrelation {self.autocorrelation.get(g, float('nan')):.3f}, "
                f"effective sample size {self.effective_samples.get(g, float('nan')):.0f}"
            )
        why = " (residuals autocorrelated: AR(1) sandwich covariance)" if self.noise_model == "ar1" else ""
        lines.append(f"- noise model for the intervals: {self.noise_model}{why}")
        c = self.correlation
        ok = {k for k, n in enumerate(self.names) if "not identifiable" not in self.flags.get(n, ())}
        if len(self.names) > 1:
            head = " | ".join(f"{k}" for k in range(len(self.names)))
            lines += ["", "Correlations:", "", f"| | {head} |", "|---|" + "---|" * len(self.names)]
            for i, n in enumerate(self.names):
                cells = [f"{c[i, j]:+.2f}" if i in ok and j in ok else "-" for j in range(len(self.names))]
                lines.append(f"| {i} {n} | " + " | ".join(cells) + " |")
        return lines
