"""Monte Carlo estimates with confidence intervals: the independent check of the chaos.

For n independent samples f_1..f_n the sample mean m and unbiased variance s^2 have
standard errors s/sqrt(n) and sqrt((m4 - s^4 (n - 3)/(n - 1))/n) (m4 the fourth central
moment), so a level-0.95 interval is m +- 1.96 s/sqrt(n). Errors fall like n^(-1/2) whatever
the number of random parameters (seed ch. 6 introduction).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from .._validate import check_int
from ..exceptions import ParameterError
from .distributions import as_distribution
from .executors import map_tasks

__all__ = ["MonteCarloResult", "monte_carlo", "sample_parameters", "sample_statistics"]


@dataclass(frozen=True)
class MonteCarloResult:
    """Sample statistics of f over the random parameters.

    Attributes
    ----------
    mean, variance : ndarray
        Sample mean and unbiased sample variance (output shape).
    mean_halfwidth, variance_halfwidth : ndarray
        Half-widths of the normal-approximation confidence intervals at ``confidence``.
    n_samples : int
    confidence : float
    samples : ndarray, shape (n_samples, ...)
        Every sampled output (for convergence studies).
    parameters : dict of str -> ndarray
        The sampled parameter values.
    """

    mean: np.ndarray
    variance: np.ndarray
    mean_halfwidth: np.ndarray
    variance_halfwidth: np.ndarray
    n_samples: int
    confidence: float
    samples: np.ndarray
    parameters: dict

    def convergence(self, sizes=None) -> dict:
        """Running mean, variance and their half-widths at sample sizes ``sizes``."""
        n = self.n_samples
        if sizes is None:
            sizes = np.unique(np.round(np.logspace(1, np.log10(n), 12)).astype(int))
        rows = [sample_statistics(self.samples[:k], self.confidence) for k in sizes]
        return {
            "n": np.asarray(sizes),
            "mean": np.array([r[0] for r in rows]),
            "variance": np.array([r[1] for r in rows]),
            "mean_halfwidth": np.array([r[2] for r in rows]),
            "variance_halfwidth": np.array([r[3] for r in rows]),
        }


def sample_statistics(samples, confidence: float = 0.95):
    """(mean, variance, mean half-width, variance half-width) of ``samples`` (n, ...).

    Raises
    ------
    ParameterError
        If there are fewer than 4 samples or ``confidence`` is outside (0, 1).

    Examples
    --------
    >>> mean, var, mean_hw, var_hw = sample_statistics(np.array([1.0, 2.0, 3.0, 4.0]))
    >>> float(mean), float(var)                      # the unbiased variance 5/3
    (2.5, 1.6666666666666667)
    """
    from scipy.stats import norm

    x = np.asarray(samples, dtype=float)
    n = x.shape[0]
    if n < 4:
        raise ParameterError(f"need at least 4 samples for the variance interval, got {n}")
    if not 0 < confidence < 1:
        raise ParameterError(f"confidence must lie in (0, 1), got {confidence}")
    z = norm.ppf(0.5 + 0.5 * confidence)
    mean = x.mean(axis=0)
    var = x.var(axis=0, ddof=1)
    m4 = ((x - mean) ** 4).mean(axis=0)
    var_se = np.sqrt(np.maximum(m4 - var**2 * (n - 3) / (n - 1), 0.0) / n)
    return mean, var, z * np.sqrt(var / n), z * var_se


def sample_parameters(distributions: Mapping, n: int, rng: np.random.Generator) -> dict:
    """``n`` independent draws of each parameter: name -> ndarray (n,).

    Raises
    ------
    ParameterError
        If ``rng`` is not a numpy.random.Generator.

    Examples
    --------
    >>> from hemkit.uq import Normal, Uniform
    >>> draws = sample_parameters({"tau": Normal(0.07, 0.007), "k": Uniform(1.0, 2.0)}, 4,
    ...                           np.random.default_rng(0))
    >>> sorted(draws), draws["tau"].shape
    (['k', 'tau'], (4,))
    >>> bool(np.all((draws["k"] >= 1.0) & (draws["k"] <= 2.0)))
    True
    """
    n = check_int("n_samples", n)
    if not isinstance(rng, np.random.Generator):
        raise ParameterError("rng must be a numpy.random.Generator (numpy.random.default_rng(seed))")
    return {k: as_distribution(d, k).from_standard(as_distribution(d, k).sample_standard(rng, n))
            for k, d in distributions.items()}  # fmt: skip


def monte_carlo(
    func: Callable,
    distributions: Mapping,
    n_samples: int,
    rng: np.random.Generator,
    *,
    executor=None,
    confidence: float = 0.95,
) -> MonteCarloResult:
    """Estimate E f and var f with ``func(**params) -> array`` over random ``distributions``.

    Parameters
    ----------
    func : callable
        Module-level function of keyword parameters (so it can be shipped to workers).
    distributions : mapping of name -> Normal / Uniform
    n_samples : int
    rng : numpy.random.Generator
        Explicit generator; the draws are made here, so results do not depend on executor.
    executor : see :func:`hemkit.uq.executors.map_tasks`
    confidence : float, default 0.95

    Examples
    --------
    >>> from hemkit.uq import Normal
    >>> r = monte_carlo(_square, {"x": Normal(1.0, 0.1)}, 2000, np.random.default_rng(0),
    ...                 executor="serial")
    >>> bool(abs(r.mean - 1.01) < 3 * r.mean_halfwidth)
    True
    """
    params = sample_parameters(distributions, n_samples, rng)
    names = list(params)
    args = [({k: float(params[k][i]) for k in names},) for i in range(n_samples)]
    out = np.array(map_tasks(_call_kwargs(func), args, executor))
    mean, var, hm, hv = sample_statistics(out, confidence)
    return MonteCarloResult(mean, var, hm, hv, n_samples, confidence, out, params)


class _call_kwargs:  # noqa: N801 - a picklable adapter, used like a function
    def __init__(self, func):
        self.func = func

    def __call__(self, kwargs):
        return self.func(**kwargs)


def _square(x):
    return x * x
