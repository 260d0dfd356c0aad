"""Generalised polynomial chaos: coefficients by quadrature, moments, Sobol indices.

A function f(Z) of independent standard variables is expanded in the orthonormal product
polynomials Phi_alpha (E[Phi_alpha Phi_beta] = delta), f ~ sum_alpha c_alpha Phi_alpha, with
the coefficients by pseudo-spectral projection c_alpha = E[f Phi_alpha] ~ sum_q w_q f(z_q)
Phi_alpha(z_q) (seed eq. 6.28 with gamma_i = 1). Then mean = c_0 and
variance = sum_{alpha != 0} c_alpha^2; the Sobol index of a set of variables is the share of
the variance carried by the alpha that involve exactly (first order) or at least (total)
those variables.

Notes
-----
The seed's (6.32)-(6.33) give the variance as a_1 + a_2 = sum H1 Y w + sum H2 Y w. The
variance of sum a_i Phi_i with orthonormal Phi_i is sum_{i>=1} a_i^2; with the unnormalised
He_i of (6.27) it is sum_{i>=1} a_i^2 i! where a_i = E[Y He_i]/i!. For Y = mu + sigma Z the
printed form gives sigma, not sigma^2 (docs/seed-errata.md, E-optimal-1).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from .._validate import check_choice, check_int
from ..exceptions import ParameterError
from .quadrature import QuadratureRule

__all__ = [
    "POLYNOMIAL_FAMILIES",
    "PolynomialChaos",
    "fit_polynomial_chaos",
    "orthonormal_polynomials",
    "quadrature_moments",
    "total_degree_indices",
]

POLYNOMIAL_FAMILIES = ("hermite", "legendre")


def orthonormal_polynomials(family: str, degree: int, z) -> np.ndarray:
    """Orthonormal polynomials 0..degree at points ``z``: shape (degree + 1, len(z)).

    'hermite': He_n(z)/sqrt(n!) for Z ~ N(0, 1), from He_{n+1} = z He_n - n He_{n-1} for
    n >= 1 (eq. 6.27 holds from n = 1, not n = 2); 'legendre': sqrt(2n + 1) P_n(z) for
    Z ~ U(-1, 1), from (n + 1) P_{n+1} = (2n + 1) z P_n - n P_{n-1}.

    Examples
    --------
    >>> orthonormal_polynomials("hermite", 2, [0.0, 1.0])   # 1, z, (z^2 - 1)/sqrt(2)
    array([[ 1.        ,  1.        ],
           [ 0.        ,  1.        ],
           [-0.70710678,  0.        ]])
    """
    check_choice("polynomial family", family, POLYNOMIAL_FAMILIES)
    degree = check_int("polynomial degree", degree, minimum=0)
    z = np.atleast_1d(np.asarray(z, dtype=float))
    p = np.empty((degree + 1, z.size))
    p[0] = 1.0
    if degree >= 1:
        p[1] = z
    for n in range(1, degree):
        if family == "hermite":
            p[n + 1] = z * p[n] - n * p[n - 1]
        else:
            p[n + 1] = ((2 * n + 1) * z * p[n] - n * p[n - 1]) / (n + 1)
    for n in range(degree + 1):
        p[n] *= 1.0 / math.sqrt(math.factorial(n)) if family == "hermite" else math.sqrt(2 * n + 1)
    return p


def total_degree_indices(n_dims: int, degree: int) -> np.ndarray:
    """Multi-indices alpha with |alpha| <= degree, shape (n_terms, n_dims), graded order.

    Examples
    --------
    >>> total_degree_indices(2, 2)                   # 1, z1, z2, z1^2, z1 z2, z2^2
    array([[0, 0],
           [1, 0],
           [0, 1],
           [2, 0],
           [1, 1],
           [0, 2]])
    """
    n_dims = check_int("n_dims", n_dims)
    degree = check_int("degree", degree, minimum=0)
    idx = [a for a in itertools.product(range(degree + 1), repeat=n_dims) if sum(a) <= degree]
    idx.sort(key=lambda a: (sum(a), tuple(-v for v in a)))
    return np.array(idx, dtype=int).reshape(-1, n_dims)


def quadrature_moments(rule: QuadratureRule, values) -> tuple[np.ndarray, np.ndarray]:
    """Mean and variance of f straight from the rule: E f and E (f - E f)^2.

    ``values`` has shape (n_nodes, ...). Exact when f and (f - mean)^2 are polynomials
    the rule integrates exactly (degree <= 7 for 4-point Gauss-Hermite, i.e. f of degree <= 3).

    Examples
    --------
    >>> from hemkit.uq import rule_1d
    >>> r = rule_1d("gauss_hermite", 4)
    >>> mean, var = quadrature_moments(r, 2.0 + 3.0 * r.nodes[0])   # f = 2 + 3 Z
    >>> round(float(mean), 12), round(float(var), 12)
    (2.0, 9.0)
    """
    v = np.asarray(values, dtype=float)
    mean = rule.expect(v)
    return mean, rule.expect((v - mean) ** 2)


@dataclass(frozen=True)
class PolynomialChaos:
    """A polynomial chaos expansion sum_alpha c_alpha Phi_alpha(Z).

    Attributes
    ----------
    indices : ndarray, shape (n_terms, n_dims)
        Multi-indices alpha (row 0 is the constant).
    coefficients : ndarray, shape (n_terms, ...)
        c_alpha; trailing axes are the output's (e.g. time).
    families : tuple of str
        Polynomial family per variable.

    Examples
    --------
    Z^2 for Z ~ N(0, 1) has mean 1 and variance 2:

    >>> from hemkit.uq import rule_1d
    >>> r = rule_1d("gauss_hermite", 4)
    >>> pce = fit_polynomial_chaos(r, r.nodes[0] ** 2, ["hermite"], 2)
    >>> round(float(pce.mean), 12), round(float(pce.variance), 12)
    (1.0, 2.0)
    """

    indices: np.ndarray
    coefficients: np.ndarray
    families: tuple[str, ...]

    @property
    def mean(self) -> np.ndarray:
        """c_0."""
        return self.coefficients[0]

    @property
    def variance(self) -> np.ndarray:
        """sum_{alpha != 0} c_alpha^2."""
        return (self.coefficients[1:] ** 2).sum(axis=0)

    def _partial(self, select) -> np.ndarray:
        mask = np.array([select(a) for a in self.indices])
        return (self.coefficients[mask] ** 2).sum(axis=0)

    def sobol_first(self) -> np.ndarray:
        """First-order Sobol indices S_i, shape (n_dims, ...): variance of terms in Z_i only."""
        var = self.variance
        out = [
            self._partial(lambda a, i=i: a[i] > 0 and a.sum() == a[i]) for i in range(self.indices.shape[1])
        ]
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(var > 0, np.array(out) / var, 0.0)

    def sobol_total(self) -> np.ndarray:
        """Total Sobol indices T_i, shape (n_dims, ...): variance of terms involving Z_i."""
        var = self.variance
        out = [self._partial(lambda a, i=i: a[i] > 0) for i in range(self.indices.shape[1])]
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(var > 0, np.array(out) / var, 0.0)

    def evaluate(self, z) -> np.ndarray:
        """The expansion at standard points ``z`` of shape (n_dims, n_points)."""
        z = np.atleast_2d(np.asarray(z, dtype=float))
        basis = _basis(self.indices, self.families, z)
        return np.tensordot(basis.T, self.coefficients, axes=(1, 0))


def _basis(indices, families, z) -> np.ndarray:
    deg = int(indices.max()) if indices.size else 0
    polys = [orthonormal_polynomials(f, deg, z[k]) for k, f in enumerate(families)]
    out = np.ones((indices.shape[0], z.shape[1]))
    for t, a in enumerate(indices):
        for k, ak in enumerate(a):
            out[t] *= polys[k][ak]
    return out


def fit_polynomial_chaos(rule: QuadratureRule, values, families, degree: int) -> PolynomialChaos:
    """Pseudo-spectral projection of ``values`` (n_nodes, ...) on total-degree ``degree``.

    Parameters
    ----------
    rule : QuadratureRule
        The rule the values were computed on (standard variables).
    values : array_like, shape (n_nodes, ...)
        f at ``rule.nodes``.
    families : sequence of str
        'hermite' or 'legendre' per variable (:attr:`Normal.polynomial_family`).
    degree : int
        Total degree. Projection is exact if f Phi_alpha is integrated exactly, e.g. an
        n-point Gauss rule and f of degree <= n - 1 for every degree <= n - 1.

    Raises
    ------
    ParameterError
        If ``families`` does not give one family per variable or ``values`` does not have one row
        per node.

    Examples
    --------
    >>> from hemkit.uq import rule_1d
    >>> r = rule_1d("gauss_hermite", 4)
    >>> z = r.nodes[0]
    >>> pce = fit_polynomial_chaos(r, z**2, ["hermite"], 2)   # Z^2 = 1 + sqrt(2) Psi_2
    >>> np.round(pce.coefficients, 12)
    array([1.        , 0.        , 1.41421356])
    """
    families = tuple(families)
    if len(families) != rule.n_dims:
        raise ParameterError(f"need one polynomial family per variable ({rule.n_dims}), got {len(families)}")
    v = np.asarray(values, dtype=float)
    if v.shape[0] != rule.n_nodes:
        raise ParameterError(f"values must have {rule.n_nodes} rows (one per node), got {v.shape[0]}")
    idx = total_degree_indices(rule.n_dims, degree)
    basis = _basis(idx, families, rule.nodes)  # (n_terms, n_nodes)
    coef = np.tensordot(basis * rule.weights, v, axes=(1, 0))
    return PolynomialChaos(idx, coef, families)
