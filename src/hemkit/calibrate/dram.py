"""Posterior sampling of a fit with delayed-rejection adaptive Metropolis (DRAM) or emcee.

:func:`sample_posterior` samples the posterior of a :class:`~hemkit.calibrate.FitResult`
(DRAM, or ``backend='emcee'`` with the noise variance integrated out) and returns a
:class:`Posterior`. The generic sampler :func:`dram` and its :class:`Chain` live in
:mod:`hemkit.calibrate.sampler` and are re-exported here, their earlier home.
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

from .._validate import check_choice, check_int
from ..exceptions import ParameterError
from .diagnostics import summarize
from .sampler import STOP_CHECK, Chain, SamplingInterrupted, _chol, as_finite_array_inf, dram  # noqa: F401

#: the sampler's names above are re-exported: this module was their home before sampler.py
__all__ = ["Chain", "Posterior", "SamplingInterrupted", "dram", "sample_posterior"]

#: convergence thresholds of the posterior warnings (Vehtari et al. 2021: R-hat < 1.01, ESS > 400)
RHAT_MAX = 1.01
ESS_MIN = 400.0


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

    Returns
    -------
    Posterior

    Raises
    ------
    ParameterError
        An unknown backend, noise model or option, or ``burn_in`` outside [0, n_samples).

    Notes
    -----
    Long by design: the body is the validation of the arguments (about a third), the emcee
    branch (one call) and the DRAM branch, whose per-chain closure must see the shared start,
    covariance and target to be shipped to an executor as one picklable task.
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

    The SIGINT handler is wrapped for the wait so that the interrupt is also *recorded*: the
    KeyboardInterrupt a handler raises lands wherever the main thread is, and inside a
    finalizer or GC callback Python reports it as "Exception ignored" and discards it (seen
    in a long test session: the chains then ran to their end). The wait loop re-raises a
    recorded interrupt. A handler that is not callable (SIG_IGN, SIG_DFL) is left alone.
    """
    import signal
    import threading
    from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor, wait

    from ..uq.executors import default_workers

    interrupted = []
    handler = record = None
    if threading.current_thread() is threading.main_thread():
        handler = signal.getsignal(signal.SIGINT)
        if callable(handler):

            def record(signum, frame):
                interrupted.append(signum)
                handler(signum, frame)  # Python's default raises KeyboardInterrupt

    pool = ThreadPoolExecutor(max_workers=min(default_workers(), chains))
    try:  # a chain may report (and a Ctrl-C arrive) before the last one is submitted
        if record is not None:
            signal.signal(signal.SIGINT, record)
        futures = [pool.submit(one, k, stop) for k in range(chains)]
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=0.1, return_when=FIRST_EXCEPTION)
            if interrupted:  # raised and swallowed somewhere: raise it here
                raise KeyboardInterrupt
            for f in done:
                if f.exception() is not None:
                    stop.set()
                    raise f.exception()
        return [f.result() for f in futures]
    except KeyboardInterrupt:
        stop.set()
        raise
    finally:
        if record is not None and signal.getsignal(signal.SIGINT) is record:
            signal.signal(signal.SIGINT, handler)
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
