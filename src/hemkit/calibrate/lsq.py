"""Deterministic least-squares calibration with multi-start and a separable linear solve.

The outer problem (the parameters that change the cell evolution) is solved by
``scipy.optimize.least_squares`` (trust-region reflective, bounds, ``x_scale='jac'``) on
order-one scaled variables; for each outer iterate the linear coefficients (nuisance terms,
mixture weights, output amplitudes) are the exact bounded linear least-squares solution
(variable projection). The covariance is sigma^2 (J^T J)^{-1} of the full Jacobian with
respect to all scaled parameters at the optimum, with sigma^2 estimated per output group.
"""

from __future__ import annotations

import math
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validate import check_int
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
        Whether J^T J was numerically singular (a pseudo-inverse was used; some parameters
        are not identifiable from these data).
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
        """A plain-text table of the estimates."""
        w = max(len(n) for n in self.names)
        rows = [f"{'parameter':<{w}}  {'estimate':>13}  {'std':>10}  95% interval"]
        for n in self.names:
            lo, hi = self.intervals[n]
            rows.append(f"{n:<{w}}  {self.values[n]:>13.6g}  {self.std[n]:>10.3g}  [{lo:.6g}, {hi:.6g}]")
        for g in self.sigma:
            rows.append(f"noise sigma ({g}) = {self.sigma[g]:.4g}, rmse = {self.rmse[g]:.4g}")
        return "\n".join(rows)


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

    Returns
    -------
    FitResult
    """
    import time

    t0 = time.perf_counter()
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
    jtj = jac.T @ jac
    cond = np.linalg.cond(jtj) if jtj.size else 1.0
    rank_def = not np.isfinite(cond) or cond > 1e14
    cov = np.linalg.pinv(jtj) if rank_def else np.linalg.inv(jtj)
    res = problem.residuals(z)
    sd_z = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    values = problem.values(z)
    std, intervals = {}, {}
    for k, s in enumerate(problem.specs):
        std[s.name] = abs(s.dx_dz(z[k])) * sd_z[k]
        a, b = float(s.from_z(z[k] - Z95 * sd_z[k])), float(s.from_z(z[k] + Z95 * sd_z[k]))
        intervals[s.name] = (min(a, b), max(a, b))
    g = problem.group_index()
    rmse = {n: float(np.sqrt(np.mean(res[g == k] ** 2))) for k, n in enumerate(problem.groups)}
    return FitResult(
        names=problem.names,
        values=values,
        z=z,
        covariance_z=cov,
        std=std,
        intervals=intervals,
        sigma=dict(zip(problem.groups, map(float, sig), strict=True)),
        rmse=rmse,
        preset=problem.preset_at(z),
        success=bool(best[3]),
        message=str(best[4]),
        cost=float(best[1]),
        nfev=int(nfev),
        starts=[float(r[1]) for r in results],
        rank_deficient=bool(rank_def),
        problem=problem,
        residuals=res,
        predictions=problem.predictions_by_record(z),
        elapsed=time.perf_counter() - t0,
    )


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
        out.append(math.sqrt(float(rk @ rk) / dof) or 1e-300)
    return np.array(out)
