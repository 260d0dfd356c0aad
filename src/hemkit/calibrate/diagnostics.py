"""MCMC convergence diagnostics and posterior summaries.

- integrated autocorrelation time tau = 1 + 2 sum_k rho_k with Sokal's automatic window
  (the smallest M with M >= c tau(M), c = 5), autocorrelations by FFT;
- effective sample size ESS = n_total / tau;
- split R-hat (Gelman et al., *Bayesian Data Analysis*, 3rd ed., sec. 11.4) over chains;
- acceptance rate: the fraction of iterations whose sample differs from the previous one.
"""

from __future__ import annotations

import numpy as np

from ..exceptions import ParameterError

__all__ = [
    "acceptance_rate",
    "autocorrelation",
    "effective_sample_size",
    "integrated_autocorr_time",
    "rhat",
    "summarize",
]


def _chains(x) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] < 4:
        raise ParameterError(f"need chains of shape (n_chains, n_samples >= 4), got {np.shape(x)}")
    if not np.isfinite(a).all():
        raise ParameterError("chains contain non-finite values")
    return a


def autocorrelation(x) -> np.ndarray:
    """Normalized autocorrelation rho_k, k = 0..n-1, of a 1-D series (by FFT).

    Examples
    --------
    >>> autocorrelation(np.array([1.0, -1.0, 1.0, -1.0]))    # (n - k)/n with alternating sign
    array([ 1.  , -0.75,  0.5 , -0.25])
    """
    x = np.asarray(x, dtype=float) - np.mean(x)
    n = x.size
    f = np.fft.rfft(x, n=2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    return acf / acf[0] if acf[0] > 0 else np.zeros(n)


def integrated_autocorr_time(x, c: float = 5.0) -> float:
    """Integrated autocorrelation time of one chain, or the mean over chains (shape (m, n)).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> round(integrated_autocorr_time(rng.standard_normal(20000)), 1)  # white noise: 1
    1.0
    """
    a = _chains(x)
    rho = np.mean([autocorrelation(ch) for ch in a], axis=0)
    taus = 2.0 * np.cumsum(rho) - 1.0
    m = np.arange(taus.size)
    ok = m >= c * taus
    window = int(np.argmax(ok)) if ok.any() else taus.size - 1
    return float(max(taus[window], 1.0 / a.shape[1]))


def effective_sample_size(x) -> float:
    """ESS = (n_chains n_samples) / tau.

    Examples
    --------
    Uncorrelated draws: the ESS is of the order of the number of draws (4000 here):

    >>> chains = np.random.default_rng(0).normal(size=(4, 1000))
    >>> bool(3000 < effective_sample_size(chains) < 5000)
    True
    """
    a = _chains(x)
    return float(a.size / integrated_autocorr_time(a))


def rhat(x) -> float:
    """Split R-hat of chains of shape (n_chains, n_samples) (1 chain: split in halves).

    Examples
    --------
    Independent draws of one distribution in every chain give R-hat close to 1:

    >>> chains = np.random.default_rng(0).normal(size=(4, 1000))
    >>> bool(abs(rhat(chains) - 1.0) < 0.01)
    True
    """
    a = _chains(x)
    half = a.shape[1] // 2
    s = np.concatenate([a[:, :half], a[:, half : 2 * half]])
    n = s.shape[1]
    w = s.var(axis=1, ddof=1).mean()
    b = n * s.mean(axis=1).var(ddof=1)
    if w <= 0:
        return float("nan")
    var = (n - 1) / n * w + b / n
    return float(np.sqrt(var / w))


def acceptance_rate(chain) -> float:
    """Fraction of iterations that moved, from a chain of shape (n_samples, n_params).

    Examples
    --------
    >>> acceptance_rate(np.array([[0.0], [0.0], [1.0], [1.0]]))   # one move in three steps
    0.3333333333333333
    """
    c = np.asarray(chain, dtype=float)
    c = c[:, None] if c.ndim == 1 else c
    return float(np.mean(np.any(np.diff(c, axis=0) != 0, axis=1)))


def summarize(samples, names, level: float = 0.95) -> dict:
    """Mean, std, equal-tailed interval at ``level``, IAT, ESS and R-hat per parameter.

    Parameters
    ----------
    samples : array_like, shape (n_chains, n_samples, n_params) or (n_samples, n_params)
    names : sequence of str

    Raises
    ------
    ParameterError
        If the number of ``names`` differs from the number of parameters, or ``level`` is outside
        (0, 1).
    """
    s = np.asarray(samples, dtype=float)
    s = s[None] if s.ndim == 2 else s
    if s.shape[-1] != len(names):
        raise ParameterError(f"{len(names)} names for {s.shape[-1]} parameters")
    if not 0 < level < 1:
        raise ParameterError(f"level must be in (0, 1), got {level}")
    q = (0.5 * (1 - level), 0.5 * (1 + level))
    out = {}
    for k, name in enumerate(names):
        x = s[..., k]
        flat = x.reshape(-1)
        lo, hi = np.quantile(flat, q)
        out[name] = {
            "mean": float(flat.mean()),
            "std": float(flat.std(ddof=1)),
            "lower": float(lo),
            "upper": float(hi),
            "iat": integrated_autocorr_time(x),
            "ess": effective_sample_size(x),
            "rhat": rhat(x),
        }
    return out
