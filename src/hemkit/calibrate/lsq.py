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

import numpy as np

from .._validate import check_choice, check_int
from ..exceptions import ParameterError
from .data import Record
from .problem import FitProblem
from .result import FitResult  # noqa: F401 - re-exported: FitResult was defined here

__all__ = ["FitResult", "fit"]

Z95 = 1.959963984540054  # standard normal 97.5% quantile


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
    values = problem.values(z)
    std, intervals, flags = _uncertainty(problem, z, cov, keep)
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



def _uncertainty(problem, z, cov, keep):
    """Per fitted scalar: standard error, 95 % interval and flags (dicts by name).

    The diagonal entries of ``cov`` of unidentifiable scalars are set to the variance of a
    uniform prior on the box, in place (for the samplers' proposals).
    """
    lo_z, hi_z = problem.z_bounds()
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
    return std, intervals, flags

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
