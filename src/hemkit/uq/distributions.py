"""Distributions of random parameters with their orthogonal polynomial families.

A distribution maps a standard variable Z to the physical value: Normal uses
Y = mean + std Z with Z ~ N(0, 1) (Hermite chaos, seed sec. 6.5.1), Uniform uses
Y = (lower + upper)/2 + (upper - lower)/2 Z with Z ~ U(-1, 1) (Legendre chaos).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import check_finite
from ..exceptions import ParameterError

__all__ = ["Normal", "Uniform", "as_distribution"]


@dataclass(frozen=True)
class Normal:
    """Gaussian parameter N(mean, std^2); ``std`` > 0 in the parameter's units."""

    mean: float
    std: float
    #: 1-D quadrature family and polynomial chaos family of the standard variable.
    quadrature_family = "gauss_hermite"
    polynomial_family = "hermite"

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

    def sample_standard(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` independent standard variables."""
        return rng.standard_normal(n)


@dataclass(frozen=True)
class Uniform:
    """Uniform parameter on [lower, upper]."""

    lower: float
    upper: float
    quadrature_family = "gauss_legendre"
    polynomial_family = "legendre"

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

    def sample_standard(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` independent U(-1, 1) variables."""
        return rng.uniform(-1.0, 1.0, n)


def as_distribution(value, name: str = "parameter"):
    """A :class:`Normal` or :class:`Uniform` from itself or a dict/TOML table.

    Accepted tables: ``{"normal": [mean, std]}``, ``{"mean": m, "std": s}``,
    ``{"uniform": [lower, upper]}``, ``{"lower": a, "upper": b}``.
    """
    if isinstance(value, Normal | Uniform):
        return value
    if isinstance(value, dict):
        keys = set(value)
        if keys == {"normal"}:
            return Normal(*value["normal"])
        if keys == {"uniform"}:
            return Uniform(*value["uniform"])
        if keys == {"mean", "std"}:
            return Normal(value["mean"], value["std"])
        if keys == {"lower", "upper"}:
            return Uniform(value["lower"], value["upper"])
    raise ParameterError(
        f"distribution of {name!r} must be Normal(mean, std), Uniform(lower, upper) or a table "
        f"{{mean, std}} / {{lower, upper}} / {{normal = [m, s]}} / {{uniform = [a, b]}}; got {value!r}"
    )
