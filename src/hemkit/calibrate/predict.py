"""Prediction bands: push posterior samples through any simulation.

:func:`predict` evaluates a user function at a random subset of posterior samples (through an
executor) and returns pointwise mean and equal-tailed bands. The credible band covers the
parameter uncertainty; with ``noise_std`` it becomes a prediction band for a new measurement
(each draw plus Gaussian noise). :func:`simulate_samples` is the common case: the fitted
model on new inputs.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np

from .._validate import check_int
from ..exceptions import ParameterError

__all__ = ["PredictionBands", "predict", "simulate_samples"]


@dataclass(frozen=True)
class PredictionBands:
    """Pointwise summaries of predictions over posterior draws.

    Attributes
    ----------
    mean, lower, upper : ndarray
        Shape of one prediction (e.g. (n_outputs, n_times)).
    draws : ndarray, shape (n_draws, ...)
        The individual predictions (with noise if ``noise_std`` was given).
    level : float
    """

    mean: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    draws: np.ndarray
    level: float


def predict(
    fun: Callable,
    samples,
    *,
    n_draws: int = 200,
    level: float = 0.95,
    noise_std=None,
    seed: int = 0,
    executor: Executor | None = None,
) -> PredictionBands:
    """Bands of ``fun(sample)`` over ``n_draws`` posterior samples.

    Parameters
    ----------
    fun : callable
        sample (1-D array of parameter values) -> ndarray of a fixed shape. Must be safe to
        call from several threads (hemkit models are immutable; build one per call).
    samples : array_like, shape (n_samples, n_params)
        Posterior samples (e.g. ``Posterior.flat``).
    n_draws : int
        Samples used (drawn without replacement, seeded; all if fewer).
    level : float
        Band probability.
    noise_std : float or array, optional
        Adds N(0, noise_std^2) to each draw (broadcast to a prediction's shape).
    executor : concurrent.futures.Executor, optional
        Default a local thread pool of 2 workers. The result does not depend on it.

    Raises
    ------
    ParameterError
        If ``samples`` is not of shape (n_samples >= 2, n_params) or ``level`` is outside (0, 1).
    """
    s = np.asarray(samples, dtype=float)
    if s.ndim != 2 or s.shape[0] < 2:
        raise ParameterError(f"samples must have shape (n_samples >= 2, n_params), got {s.shape}")
    if not 0 < level < 1:
        raise ParameterError(f"level must be in (0, 1), got {level}")
    n = min(check_int("n_draws", n_draws, minimum=2), s.shape[0])
    rng = np.random.default_rng(seed)
    idx = np.sort(rng.choice(s.shape[0], size=n, replace=False))
    from ..uq.executors import map_tasks  # threads by default, any Executor, or a dask Client

    draws = np.stack(map_tasks(fun, [(s[i],) for i in idx], executor))
    if noise_std is not None:
        draws = draws + np.asarray(noise_std, dtype=float) * rng.standard_normal(draws.shape)
    q = (0.5 * (1 - level), 0.5 * (1 + level))
    lo, hi = np.quantile(draws, q, axis=0)
    return PredictionBands(draws.mean(axis=0), lo, hi, draws, level)


def simulate_samples(
    posterior,
    timepts,
    inputs,
    *,
    initial_state=None,
    n_draws: int = 200,
    level: float = 0.95,
    noise: bool = False,
    seed: int = 0,
    executor: Executor | None = None,
) -> PredictionBands:
    """Bands of the fitted model's outputs (n_outputs, n_times) on new ``inputs``.

    Each draw builds the model from the sample's preset (nuisance terms are not applied: the
    band is of the material response). With ``noise=True`` the posterior-mean noise standard
    deviation of each output group is added (outputs not fitted get none).

    Raises
    ------
    ParameterError
        If ``noise=True`` but the samples carry no noise variances (only the DRAM backend samples
        them).
    """
    problem = posterior.problem
    zs = posterior.flat_z

    def fun(z):
        model = problem.build_model(problem.preset_at(z))
        return model.simulate(timepts, inputs, initial_state=initial_state).outputs

    noise_std = None
    if noise:
        if posterior.sigma2 is None:
            raise ParameterError("noise=True needs sampled noise variances (the DRAM backend)")
        sd = np.sqrt(posterior.sigma2.reshape(-1, len(posterior.groups))).mean(axis=0)
        names = problem.cls.output_names
        noise_std = np.array(
            [sd[posterior.groups.index(o)] if o in posterior.groups else 0.0 for o in names]
        )[:, None]
    return predict(fun, zs, n_draws=n_draws, level=level, noise_std=noise_std, seed=seed, executor=executor)
