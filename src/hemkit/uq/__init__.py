"""Uncertainty quantification: quadrature rules, polynomial chaos, Monte Carlo, executors."""

from .distributions import LogNormal, Normal, TruncatedNormal, Uniform, as_distribution
from .executors import default_workers, map_tasks
from .montecarlo import MonteCarloResult, monte_carlo, sample_parameters, sample_statistics
from .pce import (
    PolynomialChaos,
    fit_polynomial_chaos,
    orthonormal_polynomials,
    quadrature_moments,
    total_degree_indices,
)
from .quadrature import (
    QuadratureRule,
    gauss_hermite,
    gauss_legendre,
    genz_keister,
    rule_1d,
    smolyak_grid,
    tensor_grid,
)

__all__ = [
    "MonteCarloResult",
    "LogNormal",
    "Normal",
    "PolynomialChaos",
    "QuadratureRule",
    "TruncatedNormal",
    "Uniform",
    "as_distribution",
    "default_workers",
    "fit_polynomial_chaos",
    "gauss_hermite",
    "gauss_legendre",
    "genz_keister",
    "map_tasks",
    "monte_carlo",
    "orthonormal_polynomials",
    "quadrature_moments",
    "rule_1d",
    "sample_parameters",
    "sample_statistics",
    "smolyak_grid",
    "tensor_grid",
    "total_degree_indices",
]
