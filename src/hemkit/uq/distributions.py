"""Distributions of random parameters with their orthogonal polynomial families.

A distribution maps a standard variable Z to the physical value: Normal uses
Y = mean + std Z with Z ~ N(0, 1) (Hermite chaos, seed sec. 6.5.1), Uniform uses
Y = (lower + upper)/2 + (upper - lower)/2 Z with Z ~ U(-1, 1) (Legendre chaos).

For parameters that must stay positive (a Normal's Gauss-Hermite nodes reach mean - 2.33 std
at 4 points) two mapped rules keep every node in the support:

- LogNormal: Y = exp(mu + sigma Z), Z ~ N(0, 1): Gauss-Hermite nodes and Hermite chaos in Z
  (the polynomials are orthogonal in Z, not in Y);
- TruncatedNormal(mean, std, lower, upper): Y = F^-1((1 + Z)/2), Z ~ U(-1, 1), F the truncated
  normal's CDF: Gauss-Legendre nodes and Legendre chaos in Z (E f(Y) = E f(F^-1(U)) exactly;
  the quadrature converges as fast as f o F^-1 is smooth).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import check_finite, check_positive
from ..exceptions import ParameterError

__all__ = ["LogNormal", "Normal", "TruncatedNormal", "Uniform", "as_distribution"]


class _NormalStandard:
    """Z ~ N(0, 1) as the standard variable: Gauss-Hermite rules, Hermite chaos."""

    #: 1-D quadrature family and polynomial chaos family of the standard variable.
    quadrature_family = "gauss_hermite"
    polynomial_family = "hermite"

    def sample_standard(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` independent standard normal variables."""
        return rng.standard_normal(n)


class _UniformStandard:
    """Z ~ U(-1, 1) as the standard variable: Gauss-Legendre rules, Legendre chaos."""

    quadrature_family = "gauss_legendre"
    polynomial_family = "legendre"

    def sample_standard(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` independent U(-1, 1) variables."""
        return rng.uniform(-1.0, 1.0, n)


@dataclass(frozen=True)
class Normal(_NormalStandard):
    """Gaussian parameter N(mean, std^2); ``std`` > 0 in the parameter's units.

    Raises
    ------
    ParameterError
        If ``mean`` or ``std`` is not a finite real number, or ``std <= 0``.

    Examples
    --------
    >>> tau = Normal(0.07, 0.007)                    # s
    >>> round(tau.variance, 12)
    4.9e-05
    >>> tau.from_standard([-1.0, 0.0, 1.0])          # mean + std z
    array([0.063, 0.07 , 0.077])
    """

    mean: float
    std: float
    def __post_init__(self):
        object.__setattr__(self, "mean", check_finite("Normal mean", self.mean))
        std = check_finite("Normal std", self.std)
        if std <= 0:
            raise ParameterError(
                f"Normal std must be > 0 (a variance std^2 > 0), got {std!r}; use a fixed "
                "parameter instead of a zero-variance random one"
            )
        object.__setattr__(self, "std", std)

    @property
    def variance(self) -> float:
        """std^2."""
        return self.std**2

    def from_standard(self, z) -> np.ndarray:
        """Physical value(s) at standard node(s) ``z``."""
        return self.mean + self.std * np.asarray(z, dtype=float)


@dataclass(frozen=True)
class Uniform(_UniformStandard):
    """Uniform parameter on [lower, upper].

    Raises
    ------
    ParameterError
        If ``lower`` or ``upper`` is not a finite real number, or ``lower >= upper``.

    Examples
    --------
    >>> u = Uniform(1.0, 3.0)
    >>> u.mean, round(u.std ** 2, 12)                 # (a + b)/2, (b - a)^2/12
    (2.0, 0.333333333333)
    >>> u.from_standard([-1.0, 1.0])                  # the ends of [-1, 1] map to the bounds
    array([1., 3.])
    """

    lower: float
    upper: float
    def __post_init__(self):
        lo = check_finite("Uniform lower", self.lower)
        hi = check_finite("Uniform upper", self.upper)
        if not lo < hi:
            raise ParameterError(f"Uniform needs lower < upper, got [{lo}, {hi}]")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    @property
    def mean(self) -> float:
        """(lower + upper)/2."""
        return 0.5 * (self.lower + self.upper)

    @property
    def std(self) -> float:
        """(upper - lower)/sqrt(12)."""
        return (self.upper - self.lower) / math.sqrt(12.0)

    @property
    def variance(self) -> float:
        """std^2."""
        return self.std**2

    def from_standard(self, z) -> np.ndarray:
        """Physical value(s) at standard node(s) ``z`` in [-1, 1]."""
        return self.mean + 0.5 * (self.upper - self.lower) * np.asarray(z, dtype=float)


@dataclass(frozen=True)
class LogNormal(_NormalStandard):
    """Lognormal parameter Y = exp(mu + sigma Z), Z ~ N(0, 1); Y > 0 at every node.

    ``mu`` is ln of the median [ln of the parameter's units], ``sigma`` > 0 [-].
    :meth:`from_mean_std` builds it from the mean and standard deviation of Y.

    Raises
    ------
    ParameterError
        If ``mu`` or ``sigma`` is not a finite real number, or ``sigma <= 0``.

    Examples
    --------
    >>> y = LogNormal.from_mean_std(2.0, 0.5)
    >>> round(y.mean, 12), round(y.std, 12)
    (2.0, 0.5)
    >>> bool(y.from_standard([-8.0]) > 0)             # positive even far in the tail
    True
    """

    mu: float
    sigma: float
    def __post_init__(self):
        object.__setattr__(self, "mu", check_finite("LogNormal mu", self.mu))
        object.__setattr__(self, "sigma", check_positive("LogNormal sigma", self.sigma))

    @classmethod
    def from_mean_std(cls, mean: float, std: float) -> LogNormal:
        """The lognormal with E Y = ``mean`` > 0 and sd Y = ``std`` > 0."""
        m = check_finite("LogNormal mean", mean)
        sd = check_finite("LogNormal std", std)
        if m <= 0 or sd <= 0:
            raise ParameterError(f"LogNormal needs mean > 0 and std > 0, got {m!r}, {sd!r}")
        s2 = math.log1p((sd / m) ** 2)
        return cls(math.log(m) - 0.5 * s2, math.sqrt(s2))

    @property
    def mean(self) -> float:
        """exp(mu + sigma^2/2)."""
        return math.exp(self.mu + 0.5 * self.sigma**2)

    @property
    def variance(self) -> float:
        """(exp(sigma^2) - 1) exp(2 mu + sigma^2)."""
        return math.expm1(self.sigma**2) * math.exp(2 * self.mu + self.sigma**2)

    @property
    def std(self) -> float:
        """sqrt(variance)."""
        return math.sqrt(self.variance)

    def from_standard(self, z) -> np.ndarray:
        """Physical value(s) at standard node(s) ``z``."""
        return np.exp(self.mu + self.sigma * np.asarray(z, dtype=float))


@dataclass(frozen=True)
class TruncatedNormal(_UniformStandard):
    """N(mean, std^2) restricted to [lower, upper] (either may be infinite, not both).

    Mapped rule: Y = F^-1((1 + Z)/2) with Z ~ U(-1, 1) (Gauss-Legendre, Legendre chaos), so
    every node lies strictly inside (lower, upper). ``mean``/``std`` are the parent normal's.

    Raises
    ------
    ParameterError
        If ``mean_parent`` or ``std_parent`` is not a finite real number, ``std_parent <= 0``,
        a bound is NaN, ``lower >= upper`` or both bounds are infinite.

    Examples
    --------
    >>> half = TruncatedNormal(0.0, 1.0, lower=0.0)   # the half-normal
    >>> round(half.mean, 10)                          # sqrt(2/pi)
    0.7978845608
    >>> bool(np.all(half.from_standard(np.linspace(-0.99, 0.99, 5)) > 0.0))
    True
    """

    mean_parent: float
    std_parent: float
    lower: float = 0.0
    upper: float = math.inf
    def __post_init__(self):
        from scipy.stats import truncnorm

        m = check_finite("TruncatedNormal mean", self.mean_parent)
        sd = check_positive("TruncatedNormal std", self.std_parent)
        lo, hi = float(self.lower), float(self.upper)
        if math.isnan(lo) or math.isnan(hi) or not lo < hi or (math.isinf(lo) and math.isinf(hi)):
            raise ParameterError(f"TruncatedNormal needs lower < upper, not both infinite; got [{lo}, {hi}]")
        object.__setattr__(self, "mean_parent", m)
        object.__setattr__(self, "std_parent", sd)
        object.__setattr__(self, "_dist", truncnorm((lo - m) / sd, (hi - m) / sd, loc=m, scale=sd))

    @property
    def mean(self) -> float:
        """E Y of the truncated distribution."""
        return float(self._dist.mean())

    @property
    def variance(self) -> float:
        """Var Y of the truncated distribution."""
        return float(self._dist.var())

    @property
    def std(self) -> float:
        """sqrt(variance)."""
        return math.sqrt(self.variance)

    def from_standard(self, z) -> np.ndarray:
        """Physical value(s) at standard node(s) ``z`` in [-1, 1]."""
        return np.asarray(self._dist.ppf(0.5 * (1.0 + np.asarray(z, dtype=float))), dtype=float)


_DISTRIBUTIONS = (Normal, Uniform, LogNormal, TruncatedNormal)


def as_distribution(value, name: str = "parameter"):
    """A distribution from itself or a dict/TOML table.

    Accepted tables: ``{"normal": [mean, std]}``, ``{"mean": m, "std": s}``,
    ``{"uniform": [lower, upper]}``, ``{"lower": a, "upper": b}``,
    ``{"lognormal": [mu, sigma]}``, ``{"truncated_normal": [mean, std, lower, upper]}``.

    Raises
    ------
    ParameterError
        If ``value`` is neither a distribution nor one of the accepted tables.

    Examples
    --------
    >>> as_distribution({"normal": [0.07, 0.007]})
    Normal(mean=0.07, std=0.007)
    >>> as_distribution({"lower": 1.0, "upper": 2.0})
    Uniform(lower=1.0, upper=2.0)
    """
    if isinstance(value, _DISTRIBUTIONS):
        return value
    if isinstance(value, dict):
        keys = set(value)
        if keys == {"normal"}:
            return Normal(*value["normal"])
        if keys == {"uniform"}:
            return Uniform(*value["uniform"])
        if keys == {"lognormal"}:
            return LogNormal(*value["lognormal"])
        if keys == {"truncated_normal"}:
            return TruncatedNormal(*value["truncated_normal"])
        if keys == {"mean", "std"}:
            return Normal(value["mean"], value["std"])
        if keys == {"lower", "upper"}:
            return Uniform(value["lower"], value["upper"])
    raise ParameterError(
        f"distribution of {name!r} must be Normal(mean, std), Uniform(lower, upper), LogNormal(mu, "
        f"sigma), TruncatedNormal(mean, std, lower, upper) or a table {{mean, std}} / {{lower, upper}} / "
        f"{{normal = [m, s]}} / {{uniform = [a, b]}} / {{lognormal = [mu, sigma]}} / "
        f"{{truncated_normal = [m, s, lower, upper]}}; got {value!r}"
    )
