"""Densities and quadrature rules -> a :class:`Grid` of nodes and combined weights.

The macroscopic outputs are integrals of the cell state against the product density
nu_I(E_I) nu_c(F_c) (seed eqs. 2.7, 2.26-2.27). A :class:`Grid` holds the nodes of a
product quadrature rule and the combined weights U = (quadrature weight x density) of
eq. (2.41), so each output is one dot product ``sum(U * X)``.

Array convention: every grid array is ``(n_interaction, n_coercive)``, E_I-major like the
seed's X (eq. 2.38), so that the memory-efficient look-up table of a quantized input level
is one contiguous block (see ``hemkit.tables``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import special

from . import _EXPORTS
from ._validate import as_finite_array, check_choice, check_int, check_positive
from .exceptions import ParameterError

#: the package's lazy-export table lists the public names, re-exported as ``hemkit.<name>``
__all__ = ["QUADRATURE_RULES", *_EXPORTS["grid"]]


# ---------------------------------------------------------------------------- densities


def _set_mixture(density, name: str) -> None:
    """Validate a frozen mixture's ``scales``/``weights`` and store them (weights normalized, eq. 2.34)."""
    scales = as_finite_array(f"{name}_scales", density.scales, ndim=1)
    weights = as_finite_array(f"{name}_weights", density.weights, ndim=1)
    if scales.size == 0:
        raise ParameterError(f"{name}_scales must not be empty")
    if scales.size != weights.size:
        raise ParameterError(
            f"{name}_scales and {name}_weights must have the same length, "
            f"got {scales.size} and {weights.size}"
        )
    if (scales <= 0).any():
        i = int(np.argmax(scales <= 0))
        raise ParameterError(f"{name}_scales must be > 0; {name}_scales[{i}] = {scales[i]}")
    if (weights < 0).any() or weights.sum() <= 0:
        raise ParameterError(f"{name}_weights must be >= 0 with a positive sum, got {weights}")
    object.__setattr__(density, "scales", tuple(scales))
    object.__setattr__(density, "weights", tuple(weights / weights.sum()))  # c1, c2 of eq. (2.34)


@dataclass(frozen=True)
class NormalMixture:
    """Weighted mixture of zero-mean normal densities (interaction field, eq. 2.33).

    Parameters
    ----------
    std : float
        Base standard deviation sigma_I, in the units of the variable (V/m for E_I).
    scales : sequence of float
        Component k has standard deviation ``scales[k] * std``.
    weights : sequence of float
        Mixture weights alpha_k (normalized to sum 1, eq. 2.34).

    Examples
    --------
    >>> nu = NormalMixture(std=2.0)
    >>> nu.pdf(np.array([0.0])), 1.0 / (2.0 * np.sqrt(2.0 * np.pi))   # N(0, 4) at 0
    (array([0.19947114]), np.float64(0.19947114020071635))
    >>> nu.sf(np.array([0.0]))                         # half the mass lies above 0
    array([0.5])
    """

    std: float
    scales: Sequence[float] = (1.0,)
    weights: Sequence[float] = (1.0,)

    def __post_init__(self):
        check_positive("interaction_std", self.std)
        _set_mixture(self, "interaction")

    def pdf(self, x) -> np.ndarray:
        """Density at ``x``."""
        x = np.asarray(x, dtype=float)
        out = np.zeros_like(x)
        for s, w in zip(self.scales, self.weights, strict=True):
            sd = s * self.std
            out += w * np.exp(-0.5 * (x / sd) ** 2) / (sd * np.sqrt(2 * np.pi))
        return out

    def sf(self, x) -> np.ndarray:
        """Survival function int_x^inf nu (the G of eq. 2.43, a weighted sum of erfc)."""
        x = np.asarray(x, dtype=float)
        out = np.zeros_like(x)
        for s, w in zip(self.scales, self.weights, strict=True):
            out += w * 0.5 * special.erfc(x / (np.sqrt(2.0) * s * self.std))
        return out

    def default_range(self) -> tuple[float, float]:
        """Truncation [-4 sigma, 4 sigma] of the widest component (seed sec. 2.2.2)."""
        r = 4.0 * max(self.scales) * self.std
        return -r, r


@dataclass(frozen=True)
class LognormalMixture:
    """Weighted mixture of lognormal densities over the critical value F_c (eq. 2.33).

    Parameters
    ----------
    median : float
        F̄_c = exp(mu_c), in the units of the critical value (V/m for the 180-degree
        coercive field, J/m^3 for the 90-degree critical driving force).
    log_std : float
        Base standard deviation sigma_c of ln(F_c) (dimensionless).
    scales, weights : sequence of float
        Component k has log-standard deviation ``scales[k] * log_std`` and weight beta_k.

    Examples
    --------
    At the median the lognormal density is 1 / (median sigma_c sqrt(2 pi)):

    >>> nu_c = LognormalMixture(median=1e6, log_std=0.3)
    >>> bool(np.isclose(nu_c.pdf(np.array([1e6]))[0], 1.0 / (1e6 * 0.3 * np.sqrt(2.0 * np.pi))))
    True
    """

    median: float
    log_std: float
    scales: Sequence[float] = (1.0,)
    weights: Sequence[float] = (1.0,)

    def __post_init__(self):
        check_positive("coercive_mean", self.median)
        check_positive("coercive_log_std", self.log_std)
        _set_mixture(self, "coercive")

    def pdf(self, x) -> np.ndarray:
        """Density at ``x`` (0 for x <= 0)."""
        x = np.asarray(x, dtype=float)
        out = np.zeros_like(x)
        pos = x > 0
        lx = np.log(x[pos] / self.median)
        for s, w in zip(self.scales, self.weights, strict=True):
            sd = s * self.log_std
            out[pos] += w * np.exp(-0.5 * (lx / sd) ** 2) / (sd * x[pos] * np.sqrt(2 * np.pi))
        return out

    def default_range(self) -> tuple[float, float]:
        """Truncation [0, F̄_c exp(4 sigma_c)] of the widest component (seed sec. 2.2.2)."""
        return 0.0, self.median * float(np.exp(4.0 * max(self.scales) * self.log_std))


@dataclass(frozen=True)
class TabulatedDensity:
    """A general density given by samples, linearly interpolated, zero outside.

    Parameters
    ----------
    nodes : array_like, shape (n,)
        Strictly increasing sample locations.
    values : array_like, shape (n,)
        Non-negative density values at ``nodes``. Not renormalized: the grid reports
        the discrete integral and :func:`build_grid` can renormalize.

    Raises
    ------
    ParameterError
        If there are fewer than 2 nodes or as many values, the nodes do not increase strictly, or a
        value is negative.

    Examples
    --------
    A triangular density on [0, 2], interpolated between its samples:

    >>> tri = TabulatedDensity(np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0, 0.0]))
    >>> tri.pdf(np.array([0.5, 1.0, 3.0]))             # zero outside the nodes
    array([0.5, 1. , 0. ])
    """

    nodes: np.ndarray
    values: np.ndarray

    def __post_init__(self):
        nodes = as_finite_array("density nodes", self.nodes, ndim=1)
        values = as_finite_array("density values", self.values, ndim=1)
        if nodes.size < 2 or nodes.size != values.size:
            raise ParameterError(
                "a tabulated density needs >= 2 nodes and as many values, "
                f"got {nodes.size} nodes and {values.size} values"
            )
        if (np.diff(nodes) <= 0).any():
            raise ParameterError("tabulated density nodes must be strictly increasing")
        if (values < 0).any():
            i = int(np.argmax(values < 0))
            raise ParameterError(f"density values must be >= 0; values[{i}] = {values[i]}")
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "values", values)

    def pdf(self, x) -> np.ndarray:
        """Linear interpolation of the samples, 0 outside ``[nodes[0], nodes[-1]]``."""
        return np.interp(np.asarray(x, dtype=float), self.nodes, self.values, left=0, right=0)

    def default_range(self) -> tuple[float, float]:
        """The sampled interval."""
        return float(self.nodes[0]), float(self.nodes[-1])


Density = NormalMixture | LognormalMixture | TabulatedDensity

# ---------------------------------------------------------------------------- quadrature


def _gauss(n: int, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    z, w = np.polynomial.legendre.leggauss(n)
    half = 0.5 * (hi - lo)
    return lo + half * (z + 1.0), half * w


def _composite_gauss4(n: int, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    if n % 4:
        raise ParameterError(f"rule 'gauss4' needs a multiple of 4 points, got {n}")
    z, w = np.polynomial.legendre.leggauss(4)
    edges = np.linspace(lo, hi, n // 4 + 1)
    half = 0.5 * np.diff(edges)
    nodes = (edges[:-1, None] + half[:, None] * (z[None, :] + 1.0)).ravel()
    return nodes, (half[:, None] * w[None, :]).ravel()


def _trapezoid(n: int, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    if n < 2:
        raise ParameterError(f"rule 'trapezoid' needs at least 2 points, got {n}")
    nodes = np.linspace(lo, hi, n)
    w = np.full(n, (hi - lo) / (n - 1))
    w[[0, -1]] *= 0.5
    return nodes, w


#: Quadrature rules by name: (n, lo, hi) -> (nodes, weights) on [lo, hi].
QUADRATURE_RULES: dict[str, Callable[[int, float, float], tuple[np.ndarray, np.ndarray]]] = {
    "gauss4": _composite_gauss4,
    "gauss": _gauss,
    "trapezoid": _trapezoid,
}


def quadrature(rule: str, n: int, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of an ``n``-point rule on ``[lo, hi]``.

    Parameters
    ----------
    rule : {'gauss4', 'gauss', 'trapezoid'}
        ``'gauss4'``: composite 4-point Gauss-Legendre on n/4 equal panels (the rule used
        with the published PZT fits); ``'gauss'``: plain n-point Gauss-Legendre;
        ``'trapezoid'``: composite trapezoid on n uniform points including both ends
        (needed by the shifted look-up tables, which require a uniform E_I grid).
    n : int
        Number of points.
    lo, hi : float
        Integration limits, ``lo < hi``.

    Raises
    ------
    ParameterError
        If the range is not finite with lo < hi (and for an unknown rule name).

    Examples
    --------
    >>> x, w = quadrature("gauss4", 8, 0.0, 1.0)
    >>> round(float(w @ x**7), 12)  # exact for degree <= 7 on each panel
    0.125
    """
    check_choice("quadrature rule", rule, QUADRATURE_RULES)
    n = check_int("number of quadrature points", n, minimum=1)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ParameterError(f"quadrature range must satisfy lo < hi (finite), got [{lo}, {hi}]")
    return QUADRATURE_RULES[rule](n, float(lo), float(hi))


# ---------------------------------------------------------------------------- the grid


@dataclass(frozen=True)
class Grid:
    """Quadrature nodes and combined weights for the (F_c, E_I) integration.

    Attributes
    ----------
    coercive_nodes : ndarray, shape (n_coercive,)
        Critical values F_c^k (V/m for the 180-degree model, J/m^3 for 90-degree).
    interaction_nodes : ndarray, shape (n_interaction,)
        Interaction fields E_I^j [V/m].
    coercive_weights, interaction_weights : ndarray
        Quadrature weight times density at each node (v_k nu_c^k and w_j nu_I^j, eq. 2.39).
    weights : ndarray, shape (n_interaction, n_coercive)
        Combined weights U (eq. 2.41): ``output integral = sum(weights * X)``.
    density_integral : float
        The discrete integral of the density before any renormalization (1 up to
        truncation and quadrature error).
    renormalized : bool
        Whether ``weights`` were divided by ``density_integral``.
    coercive_quadrature, interaction_quadrature : ndarray or None
        The quadrature-rule weights alone (without the density), when the grid was built by
        :func:`build_grid`; :meth:`reweighted` uses them to put new densities on the same
        nodes.

    Raises
    ------
    ParameterError
        If a direction has no nodes, a weight array does not match its nodes, a coercive node is
        negative, or a quadrature array has the wrong length.
    """

    coercive_nodes: np.ndarray
    interaction_nodes: np.ndarray
    coercive_weights: np.ndarray
    interaction_weights: np.ndarray
    density_integral: float
    renormalized: bool = False
    description: str = ""
    coercive_quadrature: np.ndarray | None = field(default=None, repr=False)
    interaction_quadrature: np.ndarray | None = field(default=None, repr=False)
    weights: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        cn = as_finite_array("coercive_nodes", self.coercive_nodes, ndim=1)
        inn = as_finite_array("interaction_nodes", self.interaction_nodes, ndim=1)
        cw = as_finite_array("coercive_weights", self.coercive_weights, ndim=1)
        iw = as_finite_array("interaction_weights", self.interaction_weights, ndim=1)
        if cn.size == 0 or inn.size == 0:
            raise ParameterError("a grid needs at least one node in each direction")
        if cw.size != cn.size or iw.size != inn.size:
            raise ParameterError("each node array needs a weight array of the same length")
        if (cn < 0).any():
            i = int(np.argmax(cn < 0))
            raise ParameterError(f"coercive_nodes must be >= 0; coercive_nodes[{i}] = {cn[i]}")
        cn, inn, cw, iw = (np.array(a, copy=True) for a in (cn, inn, cw, iw))
        for arr in (cn, inn, cw, iw):
            arr.setflags(write=False)
        for name, n in (("coercive_quadrature", cn.size), ("interaction_quadrature", inn.size)):
            q = getattr(self, name)
            if q is not None:
                q = np.array(as_finite_array(name, q, ndim=1), copy=True)
                if q.size != n:
                    raise ParameterError(f"{name} must have {n} entries, got {q.size}")
                q.setflags(write=False)
                object.__setattr__(self, name, q)
        object.__setattr__(self, "coercive_nodes", cn)
        object.__setattr__(self, "interaction_nodes", inn)
        object.__setattr__(self, "coercive_weights", cw)
        object.__setattr__(self, "interaction_weights", iw)
        u = np.outer(iw, cw)
        u.setflags(write=False)
        object.__setattr__(self, "weights", u)

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_interaction, n_coercive)``."""
        return self.interaction_nodes.size, self.coercive_nodes.size

    @classmethod
    def from_nodes(
        cls,
        coercive_nodes,
        coercive_weights,
        interaction_nodes,
        interaction_weights,
        *,
        renormalize: bool = False,
    ) -> Grid:
        """Build a grid from explicit nodes and combined (quadrature x density) weights.

        Useful for single-point densities (e.g. the exact benchmark's fixed F_c).

        Examples
        --------
        >>> g = Grid.from_nodes([5.0], [1.0], [-1.0, 1.0], [0.5, 0.5])
        >>> g.shape, g.density_integral
        ((2, 1), 1.0)
        """
        cw = np.asarray(coercive_weights, dtype=float)
        iw = np.asarray(interaction_weights, dtype=float)
        total = float(cw.sum() * iw.sum())
        if renormalize:
            if not total > 0:
                raise ParameterError("cannot renormalize a grid whose weights sum to 0")
            cw, iw = cw / cw.sum(), iw / iw.sum()
        return cls(coercive_nodes, interaction_nodes, cw, iw, total, renormalize, "explicit")

    @property
    def can_reweight(self) -> bool:
        """Whether :meth:`reweighted` can put new densities on these nodes."""
        return self.coercive_quadrature is not None and self.interaction_quadrature is not None

    def reweighted(self, coercive_density: Density, interaction_density: Density, *,
                   renormalize: bool | None = None) -> Grid:  # fmt: skip
        """The same nodes and quadrature rule with new densities (weights v_k nu_c, w_j nu_I).

        Calibration changes densities many times: the nodes (and every look-up table built on
        them) stay, only the combined weights U of eq. (2.41) change. ``renormalize`` defaults
        to this grid's setting.

        Examples
        --------
        >>> g = build_grid(LognormalMixture(1.2e5, 0.25), NormalMixture(2.5e5), 8, 8,
        ...                coercive_range=(0.0, 4e5), interaction_range=(-1e6, 1e6))
        >>> h = g.reweighted(LognormalMixture(1.3e5, 0.25), NormalMixture(2.5e5))
        >>> bool((h.coercive_nodes == g.coercive_nodes).all()), bool((h.weights != g.weights).any())
        (True, True)
        """
        if not self.can_reweight:
            raise ParameterError(
                "this grid was built from explicit nodes and weights (no quadrature rule is known); "
                "rebuild it with hemkit.build_grid or Grid.from_nodes for new densities"
            )
        renorm = self.renormalized if renormalize is None else bool(renormalize)
        cw = self.coercive_quadrature * coercive_density.pdf(self.coercive_nodes)
        iw = self.interaction_quadrature * interaction_density.pdf(self.interaction_nodes)
        total = float(cw.sum() * iw.sum())
        if renorm:
            if not total > 0:
                raise ParameterError("the new density has zero mass on the grid nodes")
            cw, iw = cw / cw.sum(), iw / iw.sum()
        return Grid(self.coercive_nodes, self.interaction_nodes, cw, iw, total, renorm,
                    self.description, self.coercive_quadrature, self.interaction_quadrature)  # fmt: skip


def build_grid(
    coercive_density: Density,
    interaction_density: Density,
    n_coercive: int,
    n_interaction: int,
    *,
    rule: str = "gauss4",
    coercive_rule: str | None = None,
    interaction_rule: str | None = None,
    coercive_range: tuple[float, float] | None = None,
    interaction_range: tuple[float, float] | None = None,
    renormalize: bool = False,
) -> Grid:
    """Discretize the product density nu_c(F_c) nu_I(E_I) with a product quadrature rule.

    Parameters
    ----------
    coercive_density, interaction_density : density
        :class:`LognormalMixture` / :class:`NormalMixture` / :class:`TabulatedDensity`.
    n_coercive, n_interaction : int
        Number of nodes N_c and N_I.
    rule : str, default 'gauss4'
        Rule for both directions (see :func:`quadrature`); ``coercive_rule`` and
        ``interaction_rule`` override it per direction.
    coercive_range, interaction_range : (float, float), optional
        Truncation limits (eq. 2.37). Defaults: [0, F̄_c e^{4 sigma_c}] and
        [-4 sigma_I, 4 sigma_I] (widest mixture component), or the sampled interval of a
        tabulated density.
    renormalize : bool, default False
        Divide the weights by their sum so the discrete density integrates to exactly 1.
        The raw integral is always reported as ``Grid.density_integral``.

    Raises
    ------
    ParameterError
        If the coercive range starts below 0 or the density has zero mass on the grid.

    Examples
    --------
    >>> g = build_grid(LognormalMixture(1.2e5, 0.2554), NormalMixture(2.5e5), 16, 16)
    >>> g.shape, round(g.density_integral, 3)
    ((16, 16), 1.0)
    """
    crule = coercive_rule or rule
    irule = interaction_rule or rule
    clo, chi = coercive_range if coercive_range is not None else coercive_density.default_range()
    ilo, ihi = interaction_range if interaction_range is not None else interaction_density.default_range()
    if clo < 0:
        raise ParameterError(f"coercive_range must start at >= 0, got [{clo}, {chi}]")
    cn, cq = quadrature(crule, n_coercive, clo, chi)
    inn, iq = quadrature(irule, n_interaction, ilo, ihi)
    from ._memory import check_memory, grid_bytes  # refuse before the N_I x N_c arrays exist

    check_memory({f"grid {inn.size} x {cn.size}": grid_bytes(inn.size, cn.size)}, hint="use a smaller grid")
    cw = cq * coercive_density.pdf(cn)
    iw = iq * interaction_density.pdf(inn)
    total = float(cw.sum() * iw.sum())
    if renormalize:
        if not total > 0:
            raise ParameterError("the density has zero mass on the grid; check the ranges")
        cw, iw = cw / cw.sum(), iw / iw.sum()
    desc = f"{crule} x {irule}, F_c in [{clo:.6g}, {chi:.6g}], E_I in [{ilo:.6g}, {ihi:.6g}]"
    return Grid(cn, inn, cw, iw, total, renormalize, desc, cq, iq)
