"""Delayed-rejection adaptive Metropolis (DRAM): a generic sampler of any target.

:func:`dram` (Haario, Laine, Mira and Saksman, *Stat. Comput.* 16, 2006; the method of the
seed's reference [9]) is written for NumPy 2: a Gaussian random-walk Metropolis step whose
covariance adapts to the chain (AM), and on rejection a second, smaller proposal accepted
with the delayed-rejection probability that keeps the chain reversible (DR). With
``kind='ss'`` the target is the Gaussian likelihood of residual sums of squares per noise
group, and each group's variance is drawn from its conjugate inverse-gamma conditional after
every step. The posterior of a fit (:func:`~hemkit.calibrate.sample_posterior`) is in
:mod:`hemkit.calibrate.dram`, which re-exports these names.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._validate import as_finite_array, check_choice, check_int, check_positive
from ..exceptions import ParameterError

__all__ = ["Chain", "SamplingInterrupted", "dram"]

#: samples between two checks of the stop flag (a few ms of model evaluations)
STOP_CHECK = 10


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

    Raises
    ------
    ParameterError
        If ``cov0`` does not have shape (d, d), ``x0`` is outside [lower, upper], the target is not
        finite at ``x0``, ``kind='ss'`` lacks ``n_obs`` (or its size differs from the sums of
        squares), or a setting is out of range.
    SamplingInterrupted
        If ``stop`` is set while sampling (a KeyboardInterrupt subclass).

    Notes
    -----
    Long by design: one iteration updates the chain point, its sums of squares and log prior,
    the noise variances, the proposal's Cholesky factors and the Welford moments of the
    adaptation together, in the order of Haario et al.'s algorithm (the random stream is drawn
    in that order, so a seed reproduces a chain). Split into helpers, each call would pass and
    return most of these quantities; as one loop the code reads as the algorithm.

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
