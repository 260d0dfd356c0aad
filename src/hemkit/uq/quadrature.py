"""Quadrature rules for expectations over random parameters (seed sec. 6.5).

Rules integrate against a probability density, so their weights sum to 1: ``E[f(Z)] ~
sum_q weights[q] f(nodes[:, q])``. Nodes are in *standard* variables (Z ~ N(0, 1) for a
normal parameter, Z ~ U(-1, 1) for a uniform one); a distribution maps them to physical
values (:mod:`hemkit.uq.distributions`).

* ``gauss_hermite(n)``: probabilists' Gauss-Hermite, weight exp(-z^2/2)/sqrt(2 pi)
  (eq. 6.30), exact for polynomials of degree <= 2n - 1;
* ``gauss_legendre(n)``: Gauss-Legendre for the uniform density 1/2 on [-1, 1];
* ``genz_keister(level)``: nested Gauss-Hermite-Kronrod-Patterson rules with 1, 3, 9, 19
  points (Genz and Keister 1996), exact to degree 1, 5, 15, 29;
* ``tensor_grid(rules)``: the product rule;
* ``smolyak_grid(families, level)``: the Smolyak combination of 1-D rules, which may carry
  negative weights (reported, and warned about, by :class:`QuadratureRule`).
"""

from __future__ import annotations

import itertools
import math
import warnings
from dataclasses import dataclass

import numpy as np

from .._validate import check_choice, check_int
from ..exceptions import HemkitWarning, ParameterError

__all__ = [
    "RULES_1D",
    "QuadratureRule",
    "gauss_hermite",
    "gauss_legendre",
    "genz_keister",
    "rule_1d",
    "smolyak_grid",
    "tensor_grid",
]


@dataclass(frozen=True)
class QuadratureRule:
    """Nodes and probability weights of a (multi-dimensional) rule.

    Attributes
    ----------
    nodes : ndarray, shape (n_dims, n_nodes)
        Standard-variable nodes.
    weights : ndarray, shape (n_nodes,)
        Weights summing to 1 (up to rounding).
    name : str
        Description, e.g. ``'gauss_hermite(4)'``.

    Examples
    --------
    >>> r = QuadratureRule(np.array([[-1.0, 1.0]]), np.array([0.5, 0.5]), name="two-point")
    >>> float(r.weights @ r.nodes[0] ** 2)           # E Z^2 of Z = +-1
    1.0
    """

    nodes: np.ndarray
    weights: np.ndarray
    name: str = ""

    @property
    def n_dims(self) -> int:
        """Number of random variables."""
        return self.nodes.shape[0]

    @property
    def n_nodes(self) -> int:
        """Number of nodes (model evaluations)."""
        return self.weights.size

    @property
    def has_negative_weights(self) -> bool:
        """Whether any weight is < 0 (Smolyak grids of Gauss rules have them)."""
        return bool((self.weights < 0).any())

    @property
    def negative_weight_sum(self) -> float:
        """Sum of the negative weights (0 for a positive rule); a stability indicator."""
        return float(self.weights[self.weights < 0].sum())

    def expect(self, values) -> np.ndarray:
        """E[f] from ``values`` of shape (n_nodes, ...): sum over the first axis."""
        v = np.asarray(values, dtype=float)
        if v.shape[0] != self.n_nodes:
            raise ParameterError(f"values must have {self.n_nodes} rows (one per node), got {v.shape[0]}")
        return np.tensordot(self.weights, v, axes=(0, 0))


def gauss_hermite(n: int) -> QuadratureRule:
    """Probabilists' Gauss-Hermite rule with ``n`` points for Z ~ N(0, 1) (eq. 6.30).

    Examples
    --------
    >>> r = gauss_hermite(4)
    >>> round(float(r.expect(r.nodes[0] ** 6)), 12)  # E Z^6 = 15
    15.0
    """
    n = check_int("number of Gauss-Hermite points", n)
    z, w = np.polynomial.hermite_e.hermegauss(n)
    return QuadratureRule(z[None, :], w / w.sum(), f"gauss_hermite({n})")


def gauss_legendre(n: int) -> QuadratureRule:
    """Gauss-Legendre rule with ``n`` points for Z ~ U(-1, 1) (weights summing to 1).

    Examples
    --------
    >>> r = gauss_legendre(3)                        # nodes 0, +-sqrt(3/5); weights 5/18, 8/18, 5/18
    >>> r.nodes
    array([[-0.77459667,  0.        ,  0.77459667]])
    >>> r.weights * 18
    array([5., 8., 5.])
    """
    n = check_int("number of Gauss-Legendre points", n)
    z, w = np.polynomial.legendre.leggauss(n)
    return QuadratureRule(z[None, :], w / 2.0, f"gauss_legendre({n})")


# Genz-Keister nested rules for the weight exp(-x^2) (physicists' convention): positive half
# of the symmetric nodes and their weights, from A. Genz and B. D. Keister, J. Comput. Appl.
# Math. 71 (1996) 299-309, as tabulated by J. Burkardt. Converted below to N(0, 1).
_GK = {
    1: ((0.0,), (1.7724538509055159,)),
    3: ((0.0, 1.2247448713915889), (1.1816359006036772, 0.29540897515091930)),
    9: (
        (0.0, 0.52403354748695763, 1.2247448713915889, 2.0232301911005157, 2.9592107790638380),
        (
            0.45014700975378197,
            0.47869428549114124,
            0.16811892894767771,
            0.014173117873979098,
            1.6708826306882348e-4,
        ),
    ),  # fmt: skip
    19: (
        (
            0.0,
            0.52403354748695763,
            0.87004089535290285,
            1.2247448713915889,
            1.8357079751751868,
            2.0232301911005157,
            2.2665132620567876,
            2.9592107790638380,
            3.6677742159463378,
            4.4995993983103881,
        ),
        (
            0.53788160700510168,
            0.36924643368920851,
            0.10838861955003017,
            0.11360729895748269,
            0.032055243099445879,
            -0.011232438489069229,
            5.1133174390883855e-03,
            1.0656589772852267e-04,
            1.0802767206624762e-06,
            1.5295717705322357e-09,
        ),
    ),  # fmt: skip
}
_GK_SIZES = (1, 3, 9, 19)
#: Polynomial degree integrated exactly by the Genz-Keister rule of each level.
GENZ_KEISTER_DEGREE = {1: 1, 2: 5, 3: 15, 4: 29}


def genz_keister(level: int) -> QuadratureRule:
    """Nested Genz-Keister rule of ``level`` 1-4 (1, 3, 9, 19 points) for Z ~ N(0, 1).

    Each level's nodes contain the previous level's, so a Smolyak grid built on it reuses
    model runs. The 19-point rule has one negative weight (-0.011 at |x| = 2.02 before
    scaling) - a property of the published rule.

    Raises
    ------
    ParameterError
        If ``level`` is not 1-4.

    Examples
    --------
    >>> genz_keister(2).nodes                        # the 3-point Gauss-Hermite nodes 0, +-sqrt(3)
    array([[-1.73205081,  0.        ,  1.73205081]])
    >>> bool(np.isin(genz_keister(2).nodes, genz_keister(3).nodes).all())   # nested
    True
    """
    level = check_int("Genz-Keister level", level)
    if level > len(_GK_SIZES):
        raise ParameterError(f"Genz-Keister level must be 1..{len(_GK_SIZES)}, got {level}")
    x, w = (np.asarray(a) for a in _GK[_GK_SIZES[level - 1]])
    nodes = np.concatenate([-x[:0:-1], x]) * math.sqrt(2.0)
    weights = np.concatenate([w[:0:-1], w]) / math.sqrt(math.pi)
    return QuadratureRule(nodes[None, :], weights, f"genz_keister({level})")


def _gh_level(level: int) -> QuadratureRule:
    return gauss_hermite(level)


def _gl_level(level: int) -> QuadratureRule:
    return gauss_legendre(level)


#: 1-D families by name: level -> rule (Gauss rules use ``level`` points; Genz-Keister is nested).
RULES_1D = {"gauss_hermite": _gh_level, "gauss_legendre": _gl_level, "genz_keister": genz_keister}


def rule_1d(family: str, level: int) -> QuadratureRule:
    """The 1-D rule of ``family`` (see :data:`RULES_1D`) at ``level``.

    Examples
    --------
    >>> r = rule_1d("gauss_hermite", 2)
    >>> float(r.weights @ r.nodes[0] ** 2)           # E Z^2 = 1 for Z ~ N(0, 1)
    1.0
    """
    check_choice("quadrature family", family, RULES_1D)
    return RULES_1D[family](level)


def tensor_grid(rules) -> QuadratureRule:
    """The product of 1-D rules (one per random variable); n_nodes = prod of sizes.

    The first rule varies slowest (``itertools.product`` order).

    Raises
    ------
    ParameterError
        If no rule is given or a rule is not 1-D.

    Examples
    --------
    >>> g = tensor_grid([gauss_legendre(2), rule_1d("gauss_hermite", 3)])
    >>> g.nodes.shape                                # 2 x 3 nodes in 2 dimensions
    (2, 6)
    >>> round(float(g.weights.sum()), 12)
    1.0
    """
    rules = list(rules)
    if not rules:
        raise ParameterError("tensor_grid needs at least one 1-D rule")
    for r in rules:
        if r.n_dims != 1:
            raise ParameterError(f"tensor_grid takes 1-D rules, got {r.name} with {r.n_dims} dims")
    nodes = np.array(list(itertools.product(*[r.nodes[0] for r in rules]))).T
    weights = np.array([math.prod(c) for c in itertools.product(*[r.weights for r in rules])])
    return QuadratureRule(nodes, weights, " x ".join(r.name for r in rules))


def smolyak_grid(families, level: int, *, warn: bool = True) -> QuadratureRule:
    """Smolyak sparse grid of total ``level`` over 1-D ``families`` (one name per variable).

    Combination technique: with d variables and q = level + d - 1,
    A(q, d) = sum_{q-d+1 <= |i| <= q} (-1)^{q-|i|} C(d-1, q-|i|) (U^{i_1} x ... x U^{i_d}),
    levels i_k >= 1. Equal nodes (to 1e-12) are merged and weights that cancel to |w| <= 1e-14
    are dropped. Gauss rules (non-nested) and even
    Genz-Keister grids produce negative weights; a :class:`HemkitWarning` says so when
    ``warn`` (the moments are still exact on the polynomial space the grid integrates).

    Raises
    ------
    ParameterError
        If no variable is given.

    Examples
    --------
    >>> g = smolyak_grid(["gauss_hermite", "gauss_hermite"], 2, warn=False)
    >>> g.n_nodes, round(float(g.weights.sum()), 12)
    (5, 1.0)
    """
    families = list(families)
    d = len(families)
    if d == 0:
        raise ParameterError("smolyak_grid needs at least one variable")
    level = check_int("Smolyak level", level)
    q = level + d - 1
    acc: dict[tuple, float] = {}
    for idx in itertools.product(range(1, level + 1), repeat=d):
        s = sum(idx)
        if not (q - d + 1 <= s <= q):
            continue
        coef = (-1) ** (q - s) * math.comb(d - 1, q - s)
        g = tensor_grid([rule_1d(f, i) for f, i in zip(families, idx, strict=True)])
        for k in range(g.n_nodes):
            key = tuple(np.round(g.nodes[:, k], 12) + 0.0)
            acc[key] = acc.get(key, 0.0) + coef * g.weights[k]
    # combination coefficients cancel some weights exactly in theory; drop the rounding residue
    keys = [k for k, v in acc.items() if abs(v) > 1e-14]
    nodes = np.array(keys, dtype=float).T
    weights = np.array([acc[k] for k in keys])
    rule = QuadratureRule(nodes, weights, f"smolyak({','.join(families)}; level {level})")
    if warn and rule.has_negative_weights:
        warnings.warn(
            f"{rule.name} has negative weights (sum {rule.negative_weight_sum:.3g}); variances "
            "computed from it can come out negative for non-polynomial outputs",
            HemkitWarning,
            stacklevel=2,
        )
    return rule
