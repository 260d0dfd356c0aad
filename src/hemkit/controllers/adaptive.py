"""Composite adaptive control of a stage with unknown hysteresis (seed Chapter 5).

Plant (eq. 5.2): y1' = y2, y2' = a2 y2 + a1 y1 + (b/eta) u - b P_R + P_B[u], where
P_B[u] = int p_b x+[u] (5.3) and x+ is the 180-degree HEM's dipole fraction. The unknown
density is parameterised linearly, p_b = sum_k xi_k Phi_k (5.15)-(5.16), so that
P_B = sum_k xi_k W_k[u] with the regressors W_k = int Phi_k x+ (5.18).

Control law (5.4)-(5.6): u = (eta/b) (k1 - P_B_hat[u]) with
k1 = yd'' - a1 y1 - a2 y2 - c2 z2 - z1 + alpha1' + b P_R, z1 = y1 - yd, alpha1 = -c1 z1,
z2 = y2 - yd' - alpha1. The law is implicit: P_B_hat[u] depends on u through the state
update, but u + (eta/b) P_B_hat[u] is nondecreasing in u whenever the estimated weights are
non-negative, so it is solved by a bracketing solve with exact affine corrections
(:func:`hemkit._kernels.adaptive.solve_exact`) instead of the seed's Newton iteration.

Adaptation: non-composite (5.7) xi' = gamma W z2; composite (5.13)
xi' = gamma W z2 - G V e with V = H[W], H = 1/(s + lambda) (5.10) and the prediction error
e = V xi_hat - (y2 - K) (5.11), K = H[k + lambda y2] (see the Notes of
:func:`hemkit.loops.adaptive.simulate_adaptive` for why K carries lambda y2).

This module holds the control law and its parameterisation only (issue 21 rooms): the stage
is :class:`hemkit.plants.NanopositioningStage`, the loop :mod:`hemkit.loops.adaptive` and the
seed's set-up :func:`hemkit.reproduce.ch5.seed_ch5_setup`. Their old names here
(``AdaptiveStage``, ``simulate_adaptive``, ``seed_ch5_setup``, ...) still resolve, on first use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._kernels import adaptive as _k
from .._lazy import moved
from .._validate import as_finite_array, check_choice, check_finite, check_int, check_positive
from ..exceptions import ParameterError
from ..params import DensityParams, Ferro180Material, GridParams
from ..rates import rate_law_180

__all__ = [
    "ADAPTATION_LAWS",
    "IMPLICIT_SOLVERS",
    "AdaptiveController",
    "MixtureBasis",
    "basis_weights",
    "build_adaptive_model",
    "solve_control_input",
]

#: Adaptation laws by name.
ADAPTATION_LAWS = {
    "noncomposite": "tracking-error driven, eq. (5.7)",
    "composite": "tracking + output-prediction error, eq. (5.13)",
}
#: Solvers of the implicit control law (5.4).
IMPLICIT_SOLVERS = {
    "exact": "bracketing solve with exact affine corrections (monotone in u)",
    "newton": "the seed's Newton iteration from the guess (5.19), forward-difference slope, step halving",
    "newton_plain": "Newton without step control (every full step taken)",
}
_SOLVER_CODES = {"exact": _k.SOLVE_EXACT, "newton": _k.SOLVE_NEWTON, "newton_plain": _k.SOLVE_NEWTON_PLAIN}
_INTEGRATORS = ("zoh", "euler")
_RULES = {"slow_input": _k.SLOW_INPUT, "implicit_euler": _k.IMPLICIT_EULER}


# ------------------------------------------------------------------ density parameterisation
@dataclass(frozen=True)
class MixtureBasis:
    """Product basis Phi_k = phi_i(E_I) psi_m(F_c) of eqs. (5.15)-(5.16).

    phi_i is the zero-mean normal density with standard deviation
    ``interaction_scales[i] * interaction_std``; psi_m the lognormal density of F_c with
    median ``coercive_mean`` and log-standard deviation ``coercive_scales[m] * coercive_log_std``,
    psi_m(F_c) = exp(-(ln F_c - ln mu_c)^2 / (2 s_m^2)) / (s_m F_c sqrt(2 pi)) (the seed
    prints ln(F_c - mu_c) and [. / 2 s]^2; see docs/seed-errata.md, E-adaptive-1).

    The flat basis index is k = i + n_alpha m; with p_b = nu_I nu_c and
    nu_I = sum alpha_i phi_i, nu_c = sum beta_m psi_m the weights are xi_k = alpha_i beta_m.

    Parameters
    ----------
    interaction_std : float
        sigma_I [V/m].
    coercive_log_std : float
        sigma_c [-].
    coercive_mean : float
        mu_c [V/m], the median of F_c.
    interaction_scales, coercive_scales : sequence of float
        Multipliers of sigma_I and sigma_c (the seed: 1/4, 1/2, 1).

    Raises
    ------
    ParameterError
        If a parameter is not a non-empty sequence of values > 0.

    Examples
    --------
    >>> b = MixtureBasis(1.222e5, 0.4789, 7.581e5)  # the basis of seed sec. 5.4.1
    >>> b.n_alpha, b.n_beta, b.n_basis
    (3, 3, 9)
    """

    interaction_std: float
    coercive_log_std: float
    coercive_mean: float
    interaction_scales: tuple[float, ...] = (0.25, 0.5, 1.0)
    coercive_scales: tuple[float, ...] = (0.25, 0.5, 1.0)

    def __post_init__(self):
        check_positive("interaction_std", self.interaction_std)
        check_positive("coercive_log_std", self.coercive_log_std)
        check_positive("coercive_mean", self.coercive_mean)
        for name in ("interaction_scales", "coercive_scales"):
            v = as_finite_array(name, getattr(self, name), ndim=1)
            if v.size == 0 or (v <= 0).any():
                raise ParameterError(f"{name} must be a non-empty sequence of values > 0, got {v.tolist()}")
            object.__setattr__(self, name, tuple(float(s) for s in v))

    @property
    def n_alpha(self) -> int:
        """K_alpha, the number of interaction components."""
        return len(self.interaction_scales)

    @property
    def n_beta(self) -> int:
        """K_beta, the number of coercive components."""
        return len(self.coercive_scales)

    @property
    def n_basis(self) -> int:
        """K_alpha K_beta."""
        return self.n_alpha * self.n_beta

    def interaction_factors(self, nodes) -> np.ndarray:
        """phi_i at E_I ``nodes`` [1/(V/m)], shape (n_alpha, n)."""
        x = np.asarray(nodes, dtype=float)
        sd = np.array(self.interaction_scales)[:, None] * self.interaction_std
        return np.exp(-0.5 * (x[None, :] / sd) ** 2) / (sd * np.sqrt(2.0 * np.pi))

    def coercive_factors(self, nodes) -> np.ndarray:
        """psi_m at F_c ``nodes`` [1/(V/m)] (0 for F_c <= 0), shape (n_beta, n)."""
        x = np.asarray(nodes, dtype=float)
        s = np.array(self.coercive_scales)[:, None] * self.coercive_log_std
        out = np.zeros((self.n_beta, x.size))
        pos = x > 0
        lx = np.log(x[pos] / self.coercive_mean)[None, :]
        out[:, pos] = np.exp(-0.5 * (lx / s) ** 2) / (s * x[pos] * np.sqrt(2.0 * np.pi))
        return out

    def weights(self, interaction_weights, coercive_weights) -> np.ndarray:
        """xi_k = alpha_i beta_m, shape (n_basis,), k = i + n_alpha m (eq. 5.16)."""
        a = as_finite_array("interaction_weights", interaction_weights, ndim=1)
        c = as_finite_array("coercive_weights", coercive_weights, ndim=1)
        if a.size != self.n_alpha or c.size != self.n_beta:
            raise ParameterError(
                f"need {self.n_alpha} interaction and {self.n_beta} coercive weights, "
                f"got {a.size} and {c.size}"
            )
        return np.outer(c, a).ravel()  # row m, column i -> k = i + n_alpha m

    def density_params(self, interaction_weights=None, coercive_weights=None) -> DensityParams:
        """The normalised mixture as :class:`DensityParams` (builds the model's grid)."""
        ia = np.ones(self.n_alpha) if interaction_weights is None else interaction_weights
        cb = np.ones(self.n_beta) if coercive_weights is None else coercive_weights
        return DensityParams(
            self.coercive_mean,
            self.coercive_log_std,
            self.interaction_std,
            self.interaction_scales,
            tuple(ia),
            self.coercive_scales,
            tuple(cb),
        )


def _quadrature_weights(nodes, combined, pdf, what, length):
    dens = pdf(nodes)
    if (dens <= 0).any():
        raise ParameterError(
            f"the model's {what} density vanishes at a node; cannot recover quadrature weights"
        )
    q = combined / dens
    # any quadrature rule on [lo, hi] integrates 1 exactly: a wrong density shows up here
    if abs(q.sum() - length) > 1e-8 * length:
        raise ParameterError(
            f"the model's {what} weights are not quadrature x the basis mixture density; build the "
            "model with build_adaptive_model (or from basis.density_params())"
        )
    return q


def _factors(model, basis: MixtureBasis):
    """(basis_i, basis_c): quadrature weight x basis density on the model's nodes.

    basis_i is None for a threshold model (E_I integrated exactly by tables).
    """
    dens = getattr(model, "densities", None)
    grid = getattr(model, "grid", None)
    if grid is None:  # threshold model: coercive nodes only (the contract's weights, (1, n_c))
        fc = np.asarray(model.coercive_nodes, dtype=float)
        cq = getattr(model, "coercive_quadrature", None)
        if cq is not None:
            return None, np.ascontiguousarray(basis.coercive_factors(fc) * cq[None, :])
        cd = (dens if hasattr(dens, "coercive_density") else basis.density_params()).coercive_density()
        clo, chi = cd.default_range()
        qc = _quadrature_weights(fc, np.asarray(model.weights, dtype=float)[0], cd.pdf, "coercive", chi - clo)
        return None, np.ascontiguousarray(basis.coercive_factors(fc) * qc[None, :])
    if grid.renormalized:
        raise ParameterError("use a grid without renormalize=True (the basis weights are absolute)")
    ei, fc = grid.interaction_nodes, grid.coercive_nodes
    if grid.can_reweight:  # the grid keeps its quadrature weights: no division by the density
        bi = np.ascontiguousarray(basis.interaction_factors(ei) * grid.interaction_quadrature[None, :])
        bc = np.ascontiguousarray(basis.coercive_factors(fc) * grid.coercive_quadrature[None, :])
        return bi, bc
    # an explicit grid (Grid.from_nodes) has no quadrature weights: recover them from the density
    if not hasattr(dens, "interaction_density"):
        raise ParameterError("the model needs DensityParams densities (its grid weights are divided by them)")
    ilo, ihi = dens.interaction_density().default_range()
    clo, chi = dens.coercive_density().default_range()
    qi = _quadrature_weights(
        ei, grid.interaction_weights, dens.interaction_density().pdf, "interaction", ihi - ilo
    )
    qc = _quadrature_weights(fc, grid.coercive_weights, dens.coercive_density().pdf, "coercive", chi - clo)
    bi = np.ascontiguousarray(basis.interaction_factors(ei) * qi[None, :])
    bc = np.ascontiguousarray(basis.coercive_factors(fc) * qc[None, :])
    return bi, bc


#: Points of the G_i(f) tables of the threshold plant (linear interpolation, as in
#: SlowInputFerroelectric180's 'tabulated' mode).
N_TABULATION = 16385


@dataclass
class _Plant:
    rule: int
    law: object
    x: np.ndarray
    ei: np.ndarray
    fc: np.ndarray
    bi: np.ndarray
    bc: np.ndarray
    g_lo: float
    inv_h: float
    tables: np.ndarray
    shape: tuple


def _plant_arrays(model, basis: MixtureBasis, initial_state) -> _Plant:
    """Kernel operands of the HEM ``model`` with ``basis`` (duck-typed on the model's API)."""
    bi, bc = _factors(model, basis)
    if bi is None:
        from ..rates import RateLaw

        lo, hi = model.interaction_range
        f = np.linspace(lo, hi, N_TABULATION)
        sd = np.array(basis.interaction_scales)[:, None] * basis.interaction_std
        from scipy import special

        tables = 0.5 * (special.erfc(f[None, :] / (np.sqrt(2) * sd)) - special.erfc(hi / (np.sqrt(2) * sd)))
        x = np.array(model.initial_state(initial_state).thresholds, dtype=float)
        nc = x.size
        return _Plant(
            _k.THRESHOLD,
            RateLaw("athermal", 2, 1.0, 0.0, 0.0),
            x,
            np.zeros(1),
            np.ascontiguousarray(model.coercive_nodes, dtype=float),
            np.zeros((basis.n_alpha, 1)),
            bc,
            float(lo),
            (N_TABULATION - 1) / (hi - lo),
            np.ascontiguousarray(tables),
            (nc,),
        )
    method = getattr(model, "method", None)
    if method not in _RULES:
        raise ParameterError(f"the model's method must be one of {sorted(_RULES)}, got {method!r}")
    law = rate_law_180(model.rates, model.material)
    x = np.ascontiguousarray(model.initial_state(initial_state).fractions, dtype=float).reshape(-1).copy()
    return _Plant(
        _RULES[method],
        law,
        x,
        np.ascontiguousarray(model.grid.interaction_nodes, dtype=float),
        np.ascontiguousarray(model.grid.coercive_nodes, dtype=float),
        bi,
        bc,
        0.0,
        1.0,
        np.zeros((1, 2)),
        model.grid.shape,
    )


def basis_weights(model, basis: MixtureBasis) -> np.ndarray:
    """Per-basis quadrature weights on the model's grid, shape (n_basis, n_interaction, n_coercive).

    ``sum(weights[k] * x)`` is W_k = int Phi_k x+ (5.18) for a state ``x`` of the model;
    this is the ``weights`` argument of the model contract's ``integrals(state, weights)``.

    Raises
    ------
    ParameterError
        If the model has no E_I grid (a threshold model).
    """
    bi, bc = _factors(model, basis)
    if bi is None:
        raise ParameterError("basis_weights needs a model with an E_I grid (a threshold model has none)")
    return np.einsum("ij,ml->mijl", bi, bc).reshape(basis.n_basis, bi.shape[1], bc.shape[1])


def build_adaptive_model(
    stage,
    basis: MixtureBasis,
    *,
    grid: GridParams | None = None,
    rates: str = "athermal",
    method: str = "slow_input",
    relaxation_time: float = 1e-3,
):
    """The 180-degree HEM whose grid carries the basis (nodes from the widest components).

    Parameters
    ----------
    stage : hemkit.plants.NanopositioningStage
        Supplies P_R and eta.
    basis : MixtureBasis
    grid : GridParams, optional
        Default ``GridParams(48, 48)`` on a grid; for ``method='slow_input_threshold'`` 192
        coercive nodes (only ``n_coercive`` is used): the nine regressors stay within about 0.01 of
        a fine reference over the seed's run (0.0065 non-composite, 0.011 composite; 0.11 at 48
        nodes: the narrow sigma_I/4 component puts steep steps in them; docs/adaptive-control.md).
    rates, method : str
        As for :class:`~hemkit.models.Ferroelectric180`: the seed uses the athermal rates
        with the slow-input rule; ``method='implicit_euler'`` with any rate law also works.
        ``method='slow_input_threshold'`` (athermal only) builds the O(N_c)
        :class:`~hemkit.models.SlowInputFerroelectric180` with ``grid.n_coercive`` nodes,
        whose E_I integrals are exact: P_B[u] is then continuous in u (on an E_I grid it is a
        staircase and (5.4) has no exact root at most steps).
    relaxation_time : float
        tau [s] of the rate laws (unused by the slow-input rule).

    Raises
    ------
    ParameterError
        If ``method='slow_input_threshold'`` is combined with rates other than ``'athermal'``.
    """
    from ..models import Ferroelectric180, SlowInputFerroelectric180

    mat = Ferro180Material(stage.remanence_polarization, stage.inverse_susceptibility, relaxation_time)
    if method == "slow_input_threshold":
        if rates != "athermal":
            raise ParameterError("method='slow_input_threshold' is the athermal rule; use rates='athermal'")
        # 192 coercive nodes: the regressors are within 0.0065 (non-composite) and 0.011 (composite)
        # of an exact-E_I, 2000-node reference along the seed's run, within 0.005 over its first
        # period (48 nodes: 0.11; tests/test_adaptive.py, docs/adaptive-control.md)
        gp = GridParams(192, 192) if grid is None else grid
        return SlowInputFerroelectric180(
            mat, basis.density_params(), n_coercive=gp.n_coercive, coercive_rule=gp.coercive_rule or gp.rule
        )
    return Ferroelectric180(
        mat, basis.density_params(), GridParams(48, 48) if grid is None else grid, rates=rates, method=method
    )


# ------------------------------------------------------------------------- the controller
@dataclass(frozen=True)
class AdaptiveController:
    """Backstepping control law (5.4)-(5.6) with non-composite or composite adaptation.

    Parameters
    ----------
    tracking_gains : (float, float)
        (c1, c2) > 0 [1/s].
    adaptation_gain : float
        gamma > 0 of (5.7)/(5.13).
    adaptation : {'noncomposite', 'composite'}
    prediction_gain : float
        G > 0 of (5.13) (composite only).
    filter_pole : float
        lambda > 0 [1/s] of the prediction filter 1/(s + lambda) (composite only; the seed: 0.1).
    projection : bool, default False
        Clip the weights to ``weight_bounds`` after each update (a density weight cannot be
        negative). Off by default, as in the seed.
    weight_bounds : (float, float)
        Box of the projection, default (0, inf).
    solver : {'exact', 'newton', 'newton_plain'}
        Solve of the implicit law (5.4); 'newton' is the seed's method (a library-style
        Newton with step halving), 'newton_plain' the same without step control.
    xtol : float
        Bracket tolerance of the exact solve [V/m].
    max_eval : int
        Evaluation budget per step of the exact solve.
    newton_tol, newton_fd, newton_iter : float, float, int
        Newton stop tolerance on |k1 - P_hat - (b/eta) u| (force units), relative difference
        step and iteration cap.

    Raises
    ------
    ParameterError
        If ``tracking_gains`` is not two values > 0 or ``weight_bounds`` has lo >= hi.
    """

    tracking_gains: tuple[float, float] = (1.0, 1.0)
    adaptation_gain: float = 0.1
    adaptation: str = "noncomposite"
    prediction_gain: float = 0.0
    filter_pole: float = 0.1
    projection: bool = False
    weight_bounds: tuple[float, float] = (0.0, np.inf)
    solver: str = "exact"
    xtol: float = 1e-6
    max_eval: int = 200
    newton_tol: float = 1e-6
    newton_fd: float = 1.4901161193847656e-08
    newton_iter: int = 20

    def __post_init__(self):
        g = as_finite_array("tracking_gains", self.tracking_gains, ndim=1)
        if g.shape != (2,) or (g <= 0).any():
            raise ParameterError(f"tracking_gains must be two values (c1, c2) > 0, got {g.tolist()}")
        object.__setattr__(self, "tracking_gains", (float(g[0]), float(g[1])))
        check_positive("adaptation_gain (gamma)", self.adaptation_gain)
        check_choice("adaptation law", self.adaptation, ADAPTATION_LAWS)
        if self.adaptation == "composite":
            check_positive("prediction_gain (G)", self.prediction_gain)
        else:
            check_positive("prediction_gain (G)", self.prediction_gain, allow_zero=True)
        check_positive("filter_pole", self.filter_pole)
        lo, hi = (float(v) for v in self.weight_bounds)
        if np.isnan(lo) or np.isnan(hi) or not lo < hi:
            raise ParameterError(f"weight_bounds must satisfy lo < hi, got {self.weight_bounds}")
        check_choice("implicit solver", self.solver, IMPLICIT_SOLVERS)
        check_positive("xtol", self.xtol)
        check_int("max_eval", self.max_eval, minimum=3)
        check_positive("newton_tol", self.newton_tol)
        check_positive("newton_fd", self.newton_fd)
        check_int("newton_iter", self.newton_iter, minimum=1)

    @classmethod
    def _check_options(cls, options, fixed):
        from dataclasses import fields as _fields

        from .._validate import reject_unknown

        reject_unknown(
            "AdaptiveController options", options, [f.name for f in _fields(cls) if f.name not in fixed]
        )

    @classmethod
    def noncomposite(cls, adaptation_gain: float = 0.1, **options) -> AdaptiveController:
        """The seed's non-composite law (gamma = 0.1)."""
        cls._check_options(options, ("adaptation_gain", "adaptation"))
        return cls(adaptation_gain=adaptation_gain, adaptation="noncomposite", **options)

    @classmethod
    def composite(
        cls, adaptation_gain: float = 0.05, prediction_gain: float = 0.05, filter_pole: float = 0.1, **options
    ) -> AdaptiveController:
        """The seed's composite law (gamma = G = 0.05, filter 1/(s + 0.1))."""
        cls._check_options(options, ("adaptation_gain", "adaptation", "prediction_gain", "filter_pole"))
        return cls(
            adaptation_gain=adaptation_gain,
            adaptation="composite",
            prediction_gain=prediction_gain,
            filter_pole=filter_pole,
            **options,
        )


def _check_weights(name, xi, n):
    v = as_finite_array(name, xi, ndim=1)
    if v.size != n:
        raise ParameterError(f"{name} must have {n} entries (n_alpha * n_beta), got {v.size}")
    return np.ascontiguousarray(v)


def solve_control_input(
    model,
    basis: MixtureBasis,
    weights,
    state,
    target: float,
    *,
    previous_input: float = 0.0,
    gain: float = 1.031e7,
    dt: float = 1.0,
    solver: str = "exact",
    xtol: float = 1e-6,
    max_eval: int = 200,
):
    """Solve u + gain * P_hat[u] = gain * target for one step from ``state`` (no update).

    P_hat[u] = sum_k xi_k W_k of the state after applying u (the implicit law (5.4) with
    ``gain`` = eta/b and ``target`` = k1). Returns ``(u, residual, evaluations)`` with the
    residual (u/gain + P_hat[u] - target) in force units.
    """
    check_choice("implicit solver", solver, IMPLICIT_SOLVERS)
    gain = check_positive("gain", gain)
    xi = _check_weights("weights", weights, basis.n_basis)
    pl = _plant_arrays(model, basis, state)
    w = np.empty(max(pl.ei.size, basis.n_alpha) * pl.fc.size)
    _k.combined_weights(xi, pl.bi, pl.bc, np.empty((basis.n_alpha, pl.fc.size)), w, pl.rule)
    out = np.empty(2)
    cells = (pl.ei, pl.fc, pl.rule, pl.law.code, pl.law.params, dt, pl.g_lo, pl.inv_h, pl.tables)
    r = gain * check_finite("target", target)
    u0 = check_finite("previous_input", previous_input)
    if solver == "exact":
        xtol = check_positive("xtol", xtol)
        u = _k.solve_exact(r, gain, u0, pl.x, w, cells, xtol, check_int("max_eval", max_eval, minimum=3), out)
    else:
        newton = (1e-6, 1.4901161193847656e-08, 20, 30 if solver == "newton" else 0)
        u = _k.solve_newton(r, gain, u0, pl.x, w, cells, newton, out)
    return float(u), float(out[0]), int(out[1])


# ------------------------------------------------------------------- old import paths (lazy)
#: Names that moved out of this module in issue 21, resolved on first use so that importing
#: the control law never imports a loop (the loop imports this module).
_MOVED = {
    "AdaptiveStage": "hemkit.plants.stage",
    "stage_zoh_matrices": "hemkit.plants.stage",
    "SineReference": "hemkit.loops.adaptive",
    "AdaptiveResponse": "hemkit.loops.adaptive",
    "regressor_gram": "hemkit.loops.adaptive",
    "simulate_adaptive": "hemkit.loops.adaptive",
    "warmup_adaptive": "hemkit.loops.adaptive",
    "seed_ch5_setup": "hemkit.reproduce.ch5",
}

__getattr__ = moved(__name__, _MOVED)
