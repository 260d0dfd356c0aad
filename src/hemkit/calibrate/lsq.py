"""Deterministic least-squares calibration with multi-start and a separable linear solve.

The outer problem (the parameters that change the cell evolution) is solved by
``scipy.optimize.least_squares`` (trust-region reflective, bounds, ``x_scale='jac'``) on
order-one scaled variables; for each outer iterate the linear coefficients (nuisance terms,
mixture weights, output amplitudes) are the exact bounded linear least-squares solution
(variable projection). The covariance is sigma^2 (J^T J)^{-1} of the full Jacobian with
respect to all scaled parameters at the optimum, with sigma^2 estimated per output group.
"""

from __future__ import annotations

import dataclasses
import math
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validate import check_choice, check_int
from ..exceptions import ParameterError
from ..params import Preset
from .data import Record
from .params import preset_to_toml
from .problem import FitProblem

__all__ = ["FitResult", "fit"]

Z95 = 1.959963984540054  # standard normal 97.5% quantile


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


def _weights(problem: FitProblem, sigma_groups=None) -> np.ndarray:
    known = problem.known_sigma()
    if known is not None:
        return 1.0 / known
    g = problem.group_index()
    y = problem.data()
    if sigma_groups is None:
        sigma_groups = [float(np.std(y[g == k])) or 1.0 for k in range(len(problem.groups))]
    return 1.0 / np.asarray(sigma_groups)[g]


def _solve_one(problem: FitProblem, zn0, w, kw):
    from scipy.optimize import least_squares

    y = problem.data()
    lo, hi = problem.z_bounds()
    nn = problem.n_nonlinear
    if nn == 0:
        z = problem.solve_linear(zn0, w)
        r = w * (y - problem.predict(z))
        return z, 0.5 * float(r @ r), 1, True, "linear least squares"

    def fun(zn):
        z = problem.solve_linear(zn, w)
        return w * (y - problem.predict(z))

    sol = least_squares(fun, zn0, bounds=(lo[:nn], hi[:nn]), x_scale="jac", method="trf", **kw)
    z = problem.solve_linear(sol.x, w)
    return z, float(sol.cost), int(sol.nfev + (sol.njev or 0) * nn), bool(sol.success), sol.message


def jacobian(problem: FitProblem, z, w, step: float = 1e-6) -> np.ndarray:
    """Weighted-residual Jacobian d(w (y - f))/dz at ``z`` (central differences; exact for linear)."""
    z = np.asarray(z, dtype=float)
    n = z.size
    jac = np.empty((problem.data().size, n))
    lo, hi = problem.z_bounds()
    nn = problem.n_nonlinear
    base, d = problem._design(z)
    for k in range(n):
        if k >= nn:  # linear coefficient c(z): df/dz = D[:, j] dc/dz
            spec = problem.linear[k - nn]
            term = problem.terms[k - nn]
            x = float(spec.from_z(z[k]))
            dc_dx = -1.0 / x**2 if term.kind == "inverse_amplitude" else 1.0
            jac[:, k] = -w * d[:, k - nn] * dc_dx * spec.dx_dz(z[k])
            continue
        h = step * max(1.0, abs(z[k]))
        zp, zm = z.copy(), z.copy()
        zp[k] = min(z[k] + h, hi[k])
        zm[k] = max(z[k] - h, lo[k])
        jac[:, k] = -w * (problem.predict(zp) - problem.predict(zm)) / (zp[k] - zm[k])
    return jac


def fit(
    data,
    preset=None,
    fit=(),
    *,
    starts: int = 1,
    seed: int = 0,
    executor: Executor | None = None,
    xtol: float = 1e-8,
    ftol: float = 1e-8,
    max_nfev: int | None = None,
    diff_step: float = 1e-5,
    noise: str = "auto",
    **problem_options,
) -> FitResult:
    """Least-squares fit of model parameters (and nuisance terms) to measured records.

    Parameters
    ----------
    data : FitProblem, Record or sequence of Record
        The problem, or records to build one from with ``preset``, ``fit`` and
        ``problem_options`` (see :class:`~hemkit.calibrate.FitProblem`: ``bounds``, ``start``,
        ``grid``, ``rates``, ``method``, ``nominal_rate``, ``check_range``).
    preset : str or Preset
        Start values and fixed parameters.
    fit : sequence of str or comma-separated str
        Names of the fitted model parameters.
    starts : int, default 1
        Number of starts: the preset's values plus ``starts - 1`` random points in the
        scaled box (each coordinate uniform in [-1, 1] within its bounds, seeded by ``seed``).
    executor : concurrent.futures.Executor, optional
        Runs the starts (default a local thread pool over the nogil kernels when
        ``starts > 1``). Results do not depend on the executor.
    xtol, ftol, max_nfev, diff_step
        Passed to ``scipy.optimize.least_squares``.
    noise : {'auto', 'white', 'ar1'}, default 'auto'
        Noise model of the covariance. ``'white'``: independent errors, sigma^2 (J^T J)^-1.
        ``'ar1'``: errors AR(1) within each record row with the lag-1 autocorrelation rho of
        the residuals, the sandwich (J^T J)^-1 J^T R J (J^T J)^-1 with R_ij = rho^|i-j|.
        ``'auto'``: AR(1) when rho exceeds the white-noise 95% band 1.96 / sqrt(n) in some
        group (residuals of a misfitted hysteresis loop are smooth: rho ~ 0.95).

    Returns
    -------
    FitResult

    Raises
    ------
    ParameterError
        If both a :class:`FitProblem` and records with preset/fit options are given, or records
        without a preset; and for invalid records, parameter names or bounds.
    """
    import time

    t0 = time.perf_counter()
    check_choice("noise", noise, ("auto", "white", "ar1"))
    if isinstance(data, FitProblem):
        if preset is not None or fit or problem_options:
            raise ParameterError("give either a FitProblem or records with preset/fit options, not both")
        problem = data
    else:
        if isinstance(data, Record):
            data = [data]
        if preset is None:
            raise ParameterError("fit(records, preset, fit=...) needs a preset")
        problem = FitProblem(data, preset, fit, **problem_options)
    starts = check_int("starts", starts)
    auto = [r.initial_state == "auto" for r in problem.records]
    if any(auto):  # the start state as a discrete parameter: fit each named state, keep the best
        runs = {}
        for state in problem.cls.initial_state_names():
            recs = [r.replace(initial_state=state) if a else r
                    for r, a in zip(problem.records, auto, strict=True)]  # fmt: skip
            runs[state] = _fit(problem.with_options(records=tuple(recs)), starts, seed, executor,
                               xtol, ftol, max_nfev, diff_step, noise, t0)  # fmt: skip
        # compare by the profile deviance sum_g n_g ln(SS_g / n_g) (the cost's weights differ
        # between candidates when several output groups are re-weighted by their sigma)
        dev = {k: _deviance(v) for k, v in runs.items()}
        best = min(dev, key=dev.get)
        return dataclasses.replace(runs[best], initial_state_costs=dev, elapsed=time.perf_counter() - t0)
    return _fit(problem, starts, seed, executor, xtol, ftol, max_nfev, diff_step, noise, t0)


def _fit(problem, starts, seed, executor, xtol, ftol, max_nfev, diff_step, noise, t0) -> FitResult:
    import time

    nn = problem.n_nonlinear
    lo, hi = problem.z_bounds()
    rng = np.random.default_rng(seed)
    z_starts = [problem.z0()[:nn]]
    for _ in range(starts - 1):
        u = rng.uniform(-1.0, 1.0, nn)
        z_starts.append(np.clip(u, np.maximum(lo[:nn], -1.0) + 1e-9, np.minimum(hi[:nn], 1.0) - 1e-9))
    kw = {"xtol": xtol, "ftol": ftol, "max_nfev": max_nfev, "diff_step": diff_step}
    w = _weights(problem)

    def run_all(weights):
        if len(z_starts) == 1:
            return [_solve_one(problem, z_starts[0], weights, kw)]
        from ..uq.executors import map_tasks  # threads by default, any Executor, or a dask Client

        return map_tasks(_solve_one, [(problem, zs, weights, kw) for zs in z_starts], executor)

    results = run_all(w)
    best = min(results, key=lambda r: r[1])
    nfev = sum(r[2] for r in results)
    # re-weight by the estimated noise of each output group and polish (joint multi-output fits)
    sig = _group_sigma(problem, best[0])
    if problem.known_sigma() is None and len(problem.groups) > 1:
        w = _weights(problem, sig)
        polished = _solve_one(problem, best[0][:nn], w, kw)
        nfev += polished[2]
        best = polished
        sig = _group_sigma(problem, best[0])
    z = best[0]
    if problem.known_sigma() is None:
        w = _weights(problem, sig)  # residuals / sigma_hat: J^T J is then the Fisher information
    jac = jacobian(problem, z, w)
    res = problem.residuals(z)
    g = problem.group_index()
    blocks = _row_blocks(problem)
    rho = {n: _lag1(res, [b for b in blocks if g[b.start] == k]) for k, n in enumerate(problem.groups)}
    n_g = {n: int(np.sum(g == k)) for k, n in enumerate(problem.groups)}
    if noise == "auto":
        noise = "ar1" if any(rho[n] > Z95 / math.sqrt(n_g[n]) for n in rho) else "white"
    ident = _identifiability(problem, z, jac)
    keep = ident["keep"]
    cov = np.zeros((problem.n_params, problem.n_params))
    if keep.size:
        js = jac[:, keep]
        a_inv = np.linalg.inv(js.T @ js)
        if noise == "ar1":
            rg = np.array([rho[problem.groups[gk]] for gk in g])
            meat = js.T @ _ar1_apply(js, rg, blocks)
            cov_s = a_inv @ meat @ a_inv
        else:
            cov_s = a_inv
        cov[np.ix_(keep, keep)] = 0.5 * (cov_s + cov_s.T)
    lo_z, hi_z = problem.z_bounds()
    values = problem.values(z)
    std, intervals, flags = {}, {}, {}
    for k, s in enumerate(problem.specs):
        f = []
        if k not in keep:
            f.append("not identifiable")
            # no information: a uniform prior on the (finite) box, for the samplers' proposals
            width = hi_z[k] - lo_z[k] if np.isfinite(hi_z[k] - lo_z[k]) else 1.0
            cov[k, k] = width**2 / 12.0
            std[s.name] = math.inf
            intervals[s.name] = (float(s.lower), float(s.upper))
        else:
            sd = math.sqrt(max(cov[k, k], 0.0))
            std[s.name] = abs(s.dx_dz(z[k])) * sd
            a = max(z[k] - Z95 * sd, lo_z[k])  # intervals never cross the bounds
            b = min(z[k] + Z95 * sd, hi_z[k])
            xa, xb = float(s.from_z(a)), float(s.from_z(b))
            intervals[s.name] = (min(xa, xb), max(xa, xb))
            if z[k] - Z95 * sd <= lo_z[k] and z[k] + Z95 * sd >= hi_z[k]:
                f.append("poorly identified")
        tol = 1e-6 * max(1.0, abs(z[k]))
        if z[k] <= lo_z[k] + tol:
            f.append("at lower bound")
        elif z[k] >= hi_z[k] - tol:
            f.append("at upper bound")
        flags[s.name] = tuple(f)
    rank_def = bool(ident["rank"] < problem.n_params)
    rmse = {n: float(np.sqrt(np.mean(res[g == k] ** 2))) for k, n in enumerate(problem.groups)}
    y = problem.data()
    pct = {}
    for k, n in enumerate(problem.groups):
        height = float(np.ptp(y[g == k]))
        pct[n] = 100.0 * rmse[n] / height if height > 0 else math.nan
    ess = {n: n_g[n] * (1 - rho[n]) / (1 + rho[n]) if rho[n] > 0 else float(n_g[n]) for n in rho}
    return FitResult(
        names=problem.names,
        values=values,
        z=z,
        covariance_z=cov,
        std=std,
        intervals=intervals,
        sigma=dict(zip(problem.groups, map(float, sig), strict=True)),
        rmse=rmse,
        preset=problem.fitted_preset(z),
        success=bool(best[3]),
        message=str(best[4]),
        cost=float(best[1]),
        nfev=int(nfev),
        starts=[float(r[1]) for r in results],
        rank_deficient=rank_def,
        problem=problem,
        residuals=res,
        predictions=problem.predictions_by_record(z),
        elapsed=time.perf_counter() - t0,
        flags=flags,
        fisher_rank=int(ident["rank"]),
        fisher_condition=float(ident["condition"]),
        sensitivity=dict(zip(problem.names, map(float, ident["sensitivity"]), strict=True)),
        noise_model=noise,
        autocorrelation=rho,
        effective_samples=ess,
        rmse_percent=pct,
        initial_states={
            r.name: r.initial_state or problem.cls.initial_state_names()[0] for r in problem.records
        },
    )


def _deviance(res: FitResult) -> float:
    """sum_g n_g ln(mean squared residual_g): -2 log profile likelihood up to a constant."""
    g = res.problem.group_index()
    return float(sum(np.sum(g == k) * math.log(max(res.rmse[n] ** 2, 1e-300))
                     for k, n in enumerate(res.problem.groups)))  # fmt: skip


def _group_sigma(problem: FitProblem, z) -> np.ndarray:
    """sigma_hat_g = sqrt(SS_g / (n_g - p n_g / n)) per output group (known sigma: 1)."""
    res = problem.residuals(z)
    g = problem.group_index()
    n = res.size
    p = problem.n_params
    out = []
    for k in range(len(problem.groups)):
        rk = res[g == k]
        dof = max(rk.size - p * rk.size / n, 1.0)
        # floor for exact fits: weights 1/sigma must stay finite (J^T J would overflow)
        floor = 1e-12 * (float(np.std(problem.data()[g == k])) or 1.0)
        out.append(max(math.sqrt(float(rk @ rk) / dof), floor))
    return np.array(out)


#: eigenvalues of the column-normalized Fisher information below this fraction of the largest
#: are a non-identifiable direction (relative double-precision noise of J^T J is ~1e-16 cond)
FISHER_RTOL = 1e-10


def _identifiability(problem: FitProblem, z, jac) -> dict:
    """Sensitivities, rank and condition of the Fisher information; the identifiable subset.

    Columns with zero norm (the output does not depend on the parameter) are dropped first;
    then, while the column-normalized information D^-1 J^T J D^-1 has an eigenvalue below
    ``FISHER_RTOL`` times the largest, the parameter with the largest component in that
    eigenvector is dropped (it is the one the data cannot separate from the others).
    """
    sens = np.linalg.norm(jac, axis=0)
    n = sens.size
    top = float(sens.max()) if n else 0.0
    keep = [k for k in range(n) if top > 0 and sens[k] > 1e-12 * top]

    def normalized_eigh(cols):
        js = jac[:, cols] / sens[cols]
        return np.linalg.eigh(js.T @ js)

    if len(keep) < n:
        cond = math.inf
    else:
        ev = normalized_eigh(keep)[0]
        cond = float(ev[-1] / ev[0]) if ev[0] > 0 else math.inf
    while keep:
        ev, vec = normalized_eigh(keep)
        if ev[0] > FISHER_RTOL * ev[-1]:
            break
        keep.pop(int(np.argmax(np.abs(vec[:, 0]))))
    return {"keep": np.array(keep, dtype=int), "rank": len(keep), "condition": cond, "sensitivity": sens}


def _row_blocks(problem: FitProblem) -> list[slice]:
    """Slices of the stacked data, one per record row (errors are correlated within a row)."""
    out, a = [], 0
    for r in problem.records:
        for _ in r.output_names:
            out.append(slice(a, a + r.n_times))
            a += r.n_times
    return out


def _lag1(res, blocks) -> float:
    """Pooled lag-1 autocorrelation sum r_t r_{t-1} / sum r_t^2 of the residual blocks."""
    num = sum(float(res[b][1:] @ res[b][:-1]) for b in blocks)
    den = sum(float(res[b] @ res[b]) for b in blocks)
    return float(np.clip(num / den, -0.999, 0.999)) if den > 0 else 0.0


def _ar1_apply(x, rho, blocks) -> np.ndarray:
    """R x for the block-diagonal AR(1) correlation R_ij = rho^|i-j| (x of shape (n, p)).

    Within a block (R x)_i = sum_j rho^|i-j| x_j = f_i + b_i - x_i with the forward and
    backward recursions f_i = x_i + rho f_{i-1}, b_i = x_i + rho b_{i+1}: O(n p), no n x n matrix.
    """
    from scipy.signal import lfilter

    out = np.empty_like(x)
    for blk in blocks:
        xb = x[blk]
        r = float(rho[blk.start])
        f = lfilter([1.0], [1.0, -r], xb, axis=0)
        b = lfilter([1.0], [1.0, -r], xb[::-1], axis=0)[::-1]
        out[blk] = f + b - xb
    return out
