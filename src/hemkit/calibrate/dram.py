"""Delayed-rejection adaptive Metropolis (DRAM) and posterior sampling of a fit.

:func:`dram` is a generic sampler (Haario, Laine, Mira and Saksman, *Stat. Comput.* 16, 2006;
the method of the seed's reference [9]) written for NumPy 2: a Gaussian random-walk
Metropolis step whose covariance adapts to the chain (AM), and on rejection a second, smaller
proposal accepted with the delayed-rejection probability that keeps the chain reversible
(DR). With ``kind='ss'`` the target is the Gaussian likelihood of residual sums of squares
per noise group, and each group's variance is drawn from its conjugate inverse-gamma
conditional after every step.

:func:`sample_posterior` samples the posterior of a :class:`~hemkit.calibrate.FitResult`
(DRAM, or ``backend='emcee'`` with the noise variance integrated out).
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validate import as_finite_array, check_choice, check_int, check_positive
from ..exceptions import ParameterError
from .diagnostics import summarize

__all__ = ["Chain", "Posterior", "SamplingInterrupted", "dram", "sample_posterior"]

#: samples between two checks of the stop flag (a few ms of model evaluations)
STOP_CHECK = 10
#: convergence thresholds of the posterior warnings (Vehtari et al. 2021: R-hat < 1.01, ESS > 400)
RHAT_MAX = 1.01
ESS_MIN = 400.0


class SamplingInterrupted(KeyboardInterrupt):
    """A chain stopped by its stop flag (Ctrl-C in the thread that runs the sampler)."""


@dataclass(frozen=True)
class Chain:
    """One DRAM chain.

    Attributes
    ----------
    samples : ndarray, shape (n_samples, n_params)
        The chain (the start is not included).
    sigma2 : ndarray, shape (n_samples, n_groups) or None
        Sampled noise variances (``kind='ss'`` with variance updates).
    log_target : ndarray, shape (n_samples,)
        Log likelihood + log prior at each sample (at the sampled variances for 'ss').
    acceptance_rate : float
        Fraction of iterations that moved (either stage).
    stage_acceptance : tuple of float
        Fractions accepted at the first and at the delayed-rejection stage.
    n_evaluations : int
        Calls of the target function.
    covariance : ndarray
        The final adapted proposal covariance.
    """

    samples: np.ndarray
    sigma2: np.ndarray | None
    log_target: np.ndarray
    acceptance_rate: float
    stage_acceptance: tuple
    n_evaluations: int
    covariance: np.ndarray
    elapsed: float = 0.0


def _chol(c: np.ndarray) -> np.ndarray:
    c = 0.5 * (c + c.T)
    for eps in (0.0, 1e-12, 1e-9, 1e-6):
        try:
            return np.linalg.cholesky(c + eps * np.trace(c) / c.shape[0] * np.eye(c.shape[0]))
        except np.linalg.LinAlgError:
            continue
    raise ParameterError("proposal covariance is not positive definite")


def dram(
    fun: Callable,
    x0,
    cov0=None,
    *,
    n_samples: int = 10000,
    kind: str = "ss",
    n_obs=None,
    sigma2=None,
    update_sigma: bool = True,
    prior_n0: float = 0.0,
    lower=None,
    upper=None,
    log_prior: Callable | None = None,
    adapt_start: int = 200,
    adapt_interval: int = 100,
    dr_scale: float = 0.2,
    scale: float | None = None,
    seed=0,
    progress: Callable | None = None,
    stop=None,
) -> Chain:
    """Sample with delayed-rejection adaptive Metropolis.

    Parameters
    ----------
    fun : callable
        ``kind='ss'``: x -> residual sums of squares, one per noise group (array, or float
        for one group); ``kind='loglik'``: x -> log likelihood (float). A non-finite value
        rejects the proposal.
    x0 : array_like, shape (n_params,)
        Start (should be feasible; e.g. the least-squares optimum).
    cov0 : array_like, shape (n_params, n_params), optional
        Initial proposal covariance; default 1e-2 I. A good choice is the least-squares
        covariance times ``scale``.
    n_samples : int
        Chain length.
    n_obs : int or sequence of int
        Observations per group ('ss'); required for the variance update.
    sigma2 : float or sequence, optional
        Start (or fixed, with ``update_sigma=False``) noise variances; default SS(x0)/n_obs.
    update_sigma : bool, default True
        Draw each group's variance from its conditional
        ``IG((n0 + n)/2, (n0 s0^2 + SS)/2)`` (``prior_n0`` = n0 prior observations with
        s0^2 = the start variance; n0 = 0 is the Jeffreys prior 1/sigma^2).
    lower, upper : array_like, optional
        Box bounds (uniform prior); proposals outside are rejected without evaluating ``fun``.
    log_prior : callable, optional
        x -> log prior density (added; -inf rejects).
    adapt_start, adapt_interval : int
        The proposal covariance is set to ``scale * (Cov(chain) + eps I)`` every
        ``adapt_interval`` iterations from iteration ``adapt_start`` on (AM).
    dr_scale : float, default 0.2
        Standard-deviation factor of the second-stage proposal.
    scale : float, optional
        AM scaling, default 2.38^2 / n_params (Gelman, Roberts and Gilks).
    seed : int or numpy.random.Generator
    progress : callable, optional
        ``progress(i, n_samples)`` every 1% of the chain.
    stop : threading.Event, optional
        Checked every ``STOP_CHECK`` samples; when set, the chain raises
        :class:`SamplingInterrupted` (how Ctrl-C reaches chains running on worker threads).

    Returns
    -------
    Chain

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> y = 2.0 + 0.5 * rng.standard_normal(200)
    >>> ch = dram(lambda x: np.sum((y - x[0]) ** 2), [0.0], [[0.01]], n_samples=3000, n_obs=200)
    >>> bool(abs(ch.samples[1000:, 0].mean() - y.mean()) < 0.05)
    True
    """
    t_start = time.perf_counter()
    check_choice("kind", kind, ("ss", "loglik"))
    n = check_int("n_samples", n_samples)
    x = as_finite_array("x0", x0, ndim=1).copy()
    d = x.size
    cov = np.eye(d) * 1e-2 if cov0 is None else as_finite_array("cov0", cov0)
    if cov.shape != (d, d):
        raise ParameterError(f"cov0 must have shape ({d}, {d}), got {cov.shape}")
    lo = np.full(d, -np.inf) if lower is None else as_finite_array_inf("lower", lower, d)
    hi = np.full(d, np.inf) if upper is None else as_finite_array_inf("upper", upper, d)
    if np.any(x < lo) or np.any(x > hi):
        raise ParameterError("x0 is outside the bounds [lower, upper]")
    check_positive("dr_scale", dr_scale)
    sd = 2.38**2 / d if scale is None else check_positive("scale", scale)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    n_eval = 0

    def target_parts(z):
        nonlocal n_eval
        if np.any(z < lo) or np.any(z > hi):
            return None, -np.inf
        lp = 0.0 if log_prior is None else float(log_prior(z))
        if not np.isfinite(lp):
            return None, -np.inf
        n_eval += 1
        val = fun(z)
        v = np.atleast_1d(np.asarray(val, dtype=float))
        if not np.all(np.isfinite(v)):
            return None, -np.inf
        return v, lp

    ss, lp = target_parts(x)
    if ss is None:
        raise ParameterError("the target is not finite at x0 (infeasible start)")
    if kind == "ss":
        if n_obs is None:
            raise ParameterError("kind='ss' needs n_obs (observations per group)")
        nob = np.atleast_1d(np.asarray(n_obs, dtype=float))
        if nob.size != ss.size:
            raise ParameterError(f"n_obs has {nob.size} entries but fun returns {ss.size} sums of squares")
        s2 = ss / nob if sigma2 is None else np.atleast_1d(np.asarray(sigma2, dtype=float)).copy()
        s2_prior = s2.copy()

    def logpost(v, lpr):
        if kind == "ss":
            return -0.5 * float(np.sum(v / s2)) + lpr
        return float(v[0]) + lpr

    chol = _chol(cov)
    chol2 = dr_scale * chol
    chol_inv = np.linalg.inv(chol)
    # second-stage terms need the first-stage proposal density ratio q1(y2 -> y1) / q1(x -> y1);
    # with a Gaussian random walk of covariance C: exp(-0.5 (|L^-1 (y1-y2)|^2 - |L^-1 (y1-x)|^2))
    samples = np.empty((n, d))
    logt = np.empty(n)
    sig = np.empty((n, ss.size)) if kind == "ss" and update_sigma else None
    acc1 = acc2 = 0
    mean = x.copy()
    m2 = np.zeros((d, d))
    count = 1
    tick = max(n // 100, 1)
    for i in range(n):
        if stop is not None and i % STOP_CHECK == 0 and stop.is_set():
            raise SamplingInterrupted(f"sampling stopped at sample {i} of {n}")
        cur = logpost(ss, lp)
        y1 = x + chol @ rng.standard_normal(d)
        v1, lp1 = target_parts(y1)
        a1 = 0.0 if v1 is None else math.exp(min(0.0, logpost(v1, lp1) - cur))
        if rng.random() < a1:
            x, ss, lp = y1, v1, lp1
            acc1 += 1
        else:  # delayed rejection: a second, smaller proposal
            y2 = x + chol2 @ rng.standard_normal(d)
            v2, lp2 = target_parts(y2)
            if v2 is not None:
                p2 = logpost(v2, lp2)
                p1 = -np.inf if v1 is None else logpost(v1, lp1)
                a12 = 0.0 if v1 is None else math.exp(min(0.0, p1 - p2))  # alpha1(y2 -> y1)
                if a12 < 1.0:
                    r1 = chol_inv @ (y1 - y2)
                    r0 = chol_inv @ (y1 - x)
                    log_q = -0.5 * (r1 @ r1 - r0 @ r0)
                    num = p2 + log_q + math.log1p(-a12)
                    den = cur + math.log1p(-a1) if a1 < 1.0 else -np.inf
                    if np.isfinite(den) and math.log(rng.random() + 1e-300) < num - den:
                        x, ss, lp = y2, v2, lp2
                        acc2 += 1
        if kind == "ss" and update_sigma:
            shape = 0.5 * (prior_n0 + nob)
            rate = 0.5 * (prior_n0 * s2_prior + ss)
            s2 = rate / rng.gamma(shape)
            sig[i] = s2
        samples[i] = x
        logt[i] = logpost(ss, lp)
        # Welford update of the chain mean and covariance (AM)
        count += 1
        delta = x - mean
        mean = mean + delta / count
        m2 += np.outer(delta, x - mean)
        if i + 1 >= adapt_start and (i + 1 - adapt_start) % adapt_interval == 0 and count > d + 1:
            c = sd * (m2 / (count - 1) + 1e-10 * np.eye(d))
            try:
                chol = _chol(c)
                chol2 = dr_scale * chol
                chol_inv = np.linalg.inv(chol)
                cov = c
            except ParameterError:
                pass
        if progress is not None and (i + 1) % tick == 0:
            progress(i + 1, n)
    return Chain(
        samples=samples,
        sigma2=sig,
        log_target=logt,
        acceptance_rate=(acc1 + acc2) / n,
        stage_acceptance=(acc1 / n, acc2 / n),
        n_evaluations=n_eval,
        covariance=cov,
        elapsed=time.perf_counter() - t_start,
    )


def as_finite_array_inf(name, values, d) -> np.ndarray:
    """A (d,) float array that may hold +-inf but no NaN."""
    a = np.asarray(values, dtype=float).reshape(-1)
    if a.size != d or np.isnan(a).any():
        raise ParameterError(f"{name} must be {d} numbers (inf allowed, NaN not)")
    return a


@dataclass(frozen=True)
class Posterior:
    """Posterior samples of a calibration.

    Attributes
    ----------
    names : list of str
    samples_z : ndarray, shape (n_chains, n_kept, n_params)
        Scaled-variable samples after burn-in.
    samples : ndarray, shape (n_chains, n_kept, n_params)
        Physical values.
    sigma2 : ndarray, shape (n_chains, n_kept, n_groups) or None
    groups : list of str
    chains : list of Chain
    burn_in : int
    backend : str
    noise_model : str
        ``'white'`` or ``'ar1'`` (the likelihood of AR(1) errors at the fit's lag-1
        autocorrelation, see :func:`sample_posterior`).
    diagnostics : tuple of str
        Convergence problems found (R-hat > 1.01 or ESS < 400 for a parameter); each was
        also issued as a :class:`~hemkit.exceptions.HemkitWarning`.
    """

    names: list
    samples_z: np.ndarray
    samples: np.ndarray
    sigma2: np.ndarray | None
    groups: list
    chains: list = field(repr=False)
    burn_in: int = 0
    backend: str = "dram"
    problem: object = field(default=None, repr=False)
    elapsed: float = 0.0
    noise_model: str = "white"
    diagnostics: tuple = ()

    @property
    def flat(self) -> np.ndarray:
        """All kept samples of all chains, shape (n, n_params) [physical units]."""
        return self.samples.reshape(-1, self.samples.shape[-1])

    @property
    def flat_z(self) -> np.ndarray:
        """All kept scaled samples, shape (n, n_params)."""
        return self.samples_z.reshape(-1, self.samples_z.shape[-1])

    @property
    def acceptance_rate(self) -> float:
        """Mean acceptance rate over chains."""
        return float(np.mean([c.acceptance_rate for c in self.chains]))

    def summary(self, level: float = 0.95) -> dict:
        """Per parameter: mean, std, interval at ``level``, IAT, ESS, R-hat (dict of dicts)."""
        from .diagnostics import summarize

        return summarize(self.samples, self.names, level=level)

    def report(self, level: float = 0.95) -> str:
        """Plain-text table of :meth:`summary` with the acceptance rate."""
        s = self.summary(level)
        w = max(len(n) for n in self.names)
        rows = [
            f"{'parameter':<{w}}  {'mean':>12}  {'std':>10}  {int(level * 100)}% interval"
            f"{'':>14}  {'IAT':>6}  {'ESS':>7}  {'R-hat':>6}"
        ]
        for n in self.names:
            v = s[n]
            rows.append(
                f"{n:<{w}}  {v['mean']:>12.6g}  {v['std']:>10.3g}  [{v['lower']:.6g}, {v['upper']:.6g}]"
                f"  {v['iat']:>6.1f}  {v['ess']:>7.0f}  {v['rhat']:>6.3f}"
            )
        rows.append(
            f"acceptance rate {self.acceptance_rate:.3f} ({len(self.chains)} chain(s), backend "
            f"{self.backend}, burn-in {self.burn_in})"
        )
        if self.sigma2 is not None:
            for k, g in enumerate(self.groups):
                rows.append(f"noise sigma ({g}): posterior mean {np.sqrt(self.sigma2[..., k]).mean():.4g}")
        rows.append(f"noise model {self.noise_model}")
        rows += [f"WARNING: {d}" for d in self.diagnostics]
        return "\n".join(rows)

    def to_npz(self, path) -> Path:
        """Write samples (physical and scaled), names and variances to ``path`` (.npz)."""
        path = Path(path)
        extra = {} if self.sigma2 is None else {"sigma2": self.sigma2}
        with open(path, "wb") as fh:
            np.savez(
                fh,
                names=np.array(self.names),
                samples=self.samples,
                samples_z=self.samples_z,
                groups=np.array(self.groups),
                **extra,
            )
        return path


def _problem_ss(problem, known, rho=None):
    """Per-group sums of squares of z (AR(1)-whitened with ``rho`` per group), and n per group.

    With AR(1) errors of marginal variance sigma^2 and lag-1 correlation rho within a record
    row, r' R^-1 r = r_0^2 + sum_{t>=1} (r_t - rho r_{t-1})^2 / (1 - rho^2): the Gaussian
    likelihood is that of independent errors with this SS (det R is constant for fixed rho),
    so the conjugate variance update and emcee's integrated likelihood apply unchanged.
    """
    g = problem.group_index()
    data = problem.data()
    ng = len(problem.groups)
    blocks = []
    a = 0
    for r in problem.records:
        for _ in r.output_names:
            blocks.append(slice(a, a + r.n_times))
            a += r.n_times
    if rho is not None:
        rv = np.array([rho[n] for n in problem.groups])
        rr = rv[g]
        lag = np.ones(g.size, dtype=bool)
        for b in blocks:
            lag[b.start] = False  # the first sample of a row has no predecessor

    def ss(z):
        if not problem.feasible(z):
            return np.full(ng, np.inf)
        try:
            r = data - problem.predict(z)
        except ParameterError:
            return np.full(ng, np.inf)
        if known is not None:
            r = r / known
        if rho is not None:
            e = r.copy()
            e[1:] = np.where(lag[1:], (r[1:] - rr[1:] * r[:-1]) / np.sqrt(1.0 - rr[1:] ** 2), r[1:])
            r = e
        return np.bincount(g, weights=r * r, minlength=ng)

    return ss, np.bincount(g, minlength=ng)


def _convergence_warnings(summary: dict, backend: str) -> tuple:
    """Messages for parameters with R-hat > RHAT_MAX or ESS < ESS_MIN (also warned)."""
    import warnings

    from ..exceptions import HemkitWarning

    bad = []
    for name, v in summary.items():
        why = []
        if not v["rhat"] <= RHAT_MAX:
            why.append(f"R-hat {v['rhat']:.3f} > {RHAT_MAX}")
        if not v["ess"] >= ESS_MIN:
            why.append(f"ESS {v['ess']:.0f} < {ESS_MIN:.0f}")
        if why:
            bad.append(f"{name}: {', '.join(why)}")
    if not bad:
        return ()
    msg = (
        f"{backend} posterior not converged for {len(bad)} parameter(s) ({'; '.join(bad)}); "
        "run longer chains (n_samples), more chains, or fix poorly identified parameters"
    )
    warnings.warn(msg, HemkitWarning, stacklevel=3)
    return (msg,)


def sample_posterior(
    fit_result,
    n_samples: int = 10000,
    *,
    backend: str = "dram",
    chains: int = 1,
    burn_in: int | None = None,
    seed: int = 0,
    executor: Executor | None = None,
    progress: Callable | None = None,
    noise: str | None = None,
    **options,
) -> Posterior:
    """Sample the posterior of a least-squares fit (uniform priors on the scaled box).

    Parameters
    ----------
    fit_result : FitResult
        Start (the optimum) and proposal covariance (its Jacobian covariance).
    n_samples : int
        Samples per chain (DRAM) or in total (emcee: steps x walkers).
    backend : {'dram', 'emcee'}
        hemkit's DRAM with conjugate variance updates, or emcee's affine-invariant ensemble
        (optional dependency) with each group's variance integrated out under the Jeffreys
        prior (log-likelihood -n_g/2 log SS_g).
    chains : int
        Independent DRAM chains (for R-hat), started at the optimum plus over-dispersed
        draws from twice the LSQ covariance; run through ``executor``.
    burn_in : int, optional
        Samples dropped at the start of each chain; default 20%.
    seed : int
        Chain k uses ``numpy.random.default_rng([seed, k])``: reproducible, executor-independent.
    executor : concurrent.futures.Executor, optional
        Default a local thread pool when ``chains > 1``.
    progress : callable, optional
        ``progress(done, total)`` (chain 0 for DRAM).
    noise : {'white', 'ar1'}, optional
        Likelihood: independent errors, or AR(1) errors within each record row at the fit's
        lag-1 residual autocorrelation (default: the fit's ``noise_model``).
    options
        Passed to :func:`dram` (``adapt_start``, ``adapt_interval``, ``dr_scale``,
        ``prior_n0``); unknown names are rejected.
    """
    t0 = time.perf_counter()
    check_choice("backend", backend, ("dram", "emcee"))
    problem = fit_result.problem
    n = check_int("n_samples", n_samples)
    chains = check_int("chains", chains)
    valid = {"adapt_start", "adapt_interval", "dr_scale", "prior_n0", "scale"}
    bad = set(options) - valid
    if bad:
        raise ParameterError(f"unknown option(s) {sorted(bad)}; valid: {', '.join(sorted(valid))}")
    noise = getattr(fit_result, "noise_model", "white") if noise is None else noise
    check_choice("noise", noise, ("white", "ar1"))
    known = problem.known_sigma()
    rho = fit_result.autocorrelation if noise == "ar1" else None
    ss_fun, n_obs = _problem_ss(problem, known, rho)
    lo, hi = problem.z_bounds()
    z0 = np.asarray(fit_result.z, dtype=float)
    d = z0.size
    cov = np.array(fit_result.covariance_z, dtype=float)
    if not np.all(np.isfinite(cov)) or np.any(np.diag(cov) <= 0):
        cov = np.diag(np.maximum(np.nan_to_num(np.diag(cov), nan=1e-4), 1e-8))
    burn = int(0.2 * n) if burn_in is None else int(burn_in)
    if not 0 <= burn < n:
        raise ParameterError(f"burn_in must be in [0, n_samples), got {burn}")
    if backend == "emcee":
        post = _emcee(problem, fit_result, ss_fun, n_obs, lo, hi, n, burn, seed, progress, t0)
        diag = _convergence_warnings(post.summary(), "emcee")
        return dataclasses.replace(post, noise_model=noise, diagnostics=diag)
    sigma2 = [fit_result.sigma[g] ** 2 for g in problem.groups] if known is None else np.ones(len(n_obs))

    def one(k, stop=None):  # no Event in the closure: it must pickle for dask and processes
        rng = np.random.default_rng([seed, k])
        x0 = z0.copy()
        if k > 0:  # over-dispersed start: a draw from 2 x the LSQ covariance, kept feasible
            lc = _chol(cov)
            for _ in range(100):
                cand = z0 + math.sqrt(2.0) * lc @ rng.standard_normal(d)
                if problem.feasible(cand) and np.all(np.isfinite(ss_fun(cand))):
                    x0 = cand
                    break
        return dram(
            ss_fun,
            x0,
            cov * 2.38**2 / d,
            n_samples=n,
            kind="ss",
            n_obs=n_obs,
            sigma2=sigma2,
            update_sigma=known is None,
            lower=lo,
            upper=hi,
            seed=rng,
            progress=progress if k == 0 else None,
            stop=stop,
            **options,
        )

    if chains == 1:
        results = [one(0)]
    elif executor is None:
        results = _run_interruptible(one, chains, threading.Event())
    else:  # a caller's Executor or dask Client: interrupted as that executor handles it
        from ..uq.executors import map_tasks

        results = map_tasks(one, [(k,) for k in range(chains)], executor)
    sz = np.stack([c.samples[burn:] for c in results])
    sig = None if results[0].sigma2 is None else np.stack([c.sigma2[burn:] for c in results])
    return Posterior(
        problem.names,
        sz,
        _physical(problem, sz),
        sig,
        problem.groups,
        results,
        burn,
        "dram",
        problem,
        time.perf_counter() - t0,
        noise,
        _convergence_warnings(summarize(sz, problem.names), "DRAM"),
    )


def _run_interruptible(one, chains, stop):
    """Chains on a local thread pool; Ctrl-C sets ``stop`` so the workers end within a chunk.

    ``ThreadPoolExecutor.__exit__`` would wait for every chain to finish (33 s at 8,000
    samples in issue 29): wait in short slices instead, and on KeyboardInterrupt set the
    flag, wait for the workers (each checks it every STOP_CHECK samples) and re-raise.
    """
    from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor, wait

    from ..uq.executors import default_workers

    pool = ThreadPoolExecutor(max_workers=min(default_workers(), chains))
    futures = [pool.submit(one, k, stop) for k in range(chains)]
    try:
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=0.1, return_when=FIRST_EXCEPTION)
            for f in done:
                if f.exception() is not None:
                    stop.set()
                    raise f.exception()
        return [f.result() for f in futures]
    except KeyboardInterrupt:
        stop.set()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _physical(problem, sz):
    out = np.empty_like(sz)
    for k, s in enumerate(problem.specs):
        out[..., k] = s.from_z(sz[..., k])
    return out


def _emcee(problem, fit_result, ss_fun, n_obs, lo, hi, n, burn, seed, progress, t0):
    try:
        import emcee
    except ImportError:  # pragma: no cover - optional dependency
        raise ParameterError("backend='emcee' needs the optional package emcee (pip install emcee)") from None
    z0 = np.asarray(fit_result.z, dtype=float)
    d = z0.size
    walkers = max(2 * d + 2, 16)
    steps = max(math.ceil(n / walkers), 2)
    burn_steps = min(math.ceil(burn / walkers), steps - 1)

    def log_prob(z):
        s = ss_fun(z)
        if not np.all(np.isfinite(s)) or np.any(s <= 0):
            return -np.inf
        return float(-0.5 * np.sum(n_obs * np.log(s)))  # sigma^2 integrated out (Jeffreys prior)

    rng = np.random.default_rng(seed)
    sd = np.sqrt(np.clip(np.diag(fit_result.covariance_z), 1e-12, None))
    p0 = []
    while len(p0) < walkers:
        cand = z0 + 0.5 * sd * rng.standard_normal(d)
        if problem.feasible(cand):
            p0.append(cand)
    sampler = emcee.EnsembleSampler(walkers, d, log_prob)
    sampler.random_state = np.random.RandomState(int(rng.integers(2**31))).get_state()  # seeded
    state = np.array(p0)
    for i, _ in enumerate(sampler.sample(state, iterations=steps)):
        if progress is not None:
            progress((i + 1) * walkers, steps * walkers)
    chain = sampler.get_chain()  # (steps, walkers, d)
    sz = np.transpose(chain[burn_steps:], (1, 0, 2))
    acc = float(np.mean(sampler.acceptance_fraction))
    ch = Chain(
        chain.reshape(-1, d),
        None,
        sampler.get_log_prob().reshape(-1),
        acc,
        (acc, 0.0),
        steps * walkers,
        np.cov(chain.reshape(-1, d).T).reshape(d, d),
    )
    return Posterior(
        problem.names,
        sz,
        _physical(problem, sz),
        None,
        problem.groups,
        [ch],
        burn_steps * walkers,
        "emcee",
        problem,
        time.perf_counter() - t0,
    )
