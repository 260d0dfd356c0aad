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
:func:`simulate_adaptive` for why K carries lambda y2).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import expm

from .._kernels import adaptive as _k
from .._validate import as_finite_array, check_choice, check_finite, check_int, check_positive, check_timepts
from ..exceptions import ParameterError
from ..params import DensityParams, Ferro180Material, GridParams
from ..rates import rate_law_180

__all__ = [
    "ADAPTATION_LAWS",
    "IMPLICIT_SOLVERS",
    "AdaptiveController",
    "AdaptiveResponse",
    "AdaptiveStage",
    "MixtureBasis",
    "SineReference",
    "basis_weights",
    "build_adaptive_model",
    "regressor_gram",
    "seed_ch5_setup",
    "simulate_adaptive",
    "solve_control_input",
    "stage_zoh_matrices",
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


# ----------------------------------------------------------------------------- the plant
@dataclass(frozen=True)
class AdaptiveStage:
    """Lumped stage (5.2) driven by the HEM polarization integral.

    Parameters
    ----------
    position_coefficient : float
        a1 [1/s^2] (stiffness term, negative for a stable spring).
    velocity_coefficient : float
        a2 [1/s] (damping term, negative).
    input_gain : float
        b [m/s^2 per unit polarization] (> 0).
    inverse_susceptibility : float
        eta [V m/C] (> 0): the field enters as (b/eta) u.
    remanence_polarization : float
        P_R [C/m^2] (> 0).
    """

    position_coefficient: float
    velocity_coefficient: float
    input_gain: float = 1.0
    inverse_susceptibility: float = 1.031e7
    remanence_polarization: float = 1.0

    def __post_init__(self):
        check_finite("position_coefficient", self.position_coefficient)
        check_finite("velocity_coefficient", self.velocity_coefficient)
        check_positive("input_gain", self.input_gain)
        check_positive("inverse_susceptibility", self.inverse_susceptibility)
        check_positive("remanence_polarization", self.remanence_polarization)


def _zoh(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation of x' = a x + b w (w held): (e^{a dt}, int e^{a s} b)."""
    n, m = b.shape
    blk = np.zeros((n + m, n + m))
    blk[:n, :n] = a
    blk[:n, n:] = b
    e = expm(blk * dt)
    return e[:n, :n].copy(), e[:n, n:].copy()


def stage_zoh_matrices(stage: AdaptiveStage, dt: float, filter_pole: float | None = None):
    """Exact ZOH matrices of the stage (5.2), optionally with the prediction filter state K.

    Parameters
    ----------
    stage : AdaptiveStage
    dt : float
        Step [s]; the force is held constant over each step.
    filter_pole : float, optional
        lambda [1/s] of H = 1/(s + lambda). If given, the state is (y1, y2, K) with
        K' = -lambda K + a1 y1 + (a2 + lambda) y2 + f0 and the inputs are (F, f0):
        F = (b/eta) u - b P_R + P_B (the stage force) and f0 = F - P_B (its known part).

    Returns
    -------
    ad : ndarray, shape (2, 2) or (3, 3)
    bd : ndarray, shape (2, 1) or (3, 2)

    Examples
    --------
    >>> ad, bd = stage_zoh_matrices(AdaptiveStage(-5.4, -1.2), 0.05)
    >>> ad.shape, bd.shape
    ((2, 2), (2, 1))
    """
    dt = check_positive("dt", dt)
    a1, a2 = stage.position_coefficient, stage.velocity_coefficient
    if filter_pole is None:
        return _zoh(np.array([[0.0, 1.0], [a1, a2]]), np.array([[0.0], [1.0]]), dt)
    lam = check_positive("filter_pole", filter_pole)
    a = np.array([[0.0, 1.0, 0.0], [a1, a2, 0.0], [a1, a2 + lam, -lam]])
    b = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    return _zoh(a, b, dt)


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
        cd = (dens if hasattr(dens, "coercive_density") else basis.density_params()).coercive_density()
        clo, chi = cd.default_range()
        qc = _quadrature_weights(fc, np.asarray(model.weights, dtype=float)[0], cd.pdf, "coercive", chi - clo)
        return None, np.ascontiguousarray(basis.coercive_factors(fc) * qc[None, :])
    if not hasattr(dens, "interaction_density"):
        raise ParameterError("the model needs DensityParams densities (its grid weights are divided by them)")
    if grid.renormalized:
        raise ParameterError("use a grid without renormalize=True (the basis weights are absolute)")
    ei, fc = grid.interaction_nodes, grid.coercive_nodes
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
    """
    bi, bc = _factors(model, basis)
    if bi is None:
        raise ParameterError("basis_weights needs a model with an E_I grid (a threshold model has none)")
    return np.einsum("ij,ml->mijl", bi, bc).reshape(basis.n_basis, bi.shape[1], bc.shape[1])


def build_adaptive_model(
    stage: AdaptiveStage,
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
    stage : AdaptiveStage
        Supplies P_R and eta.
    basis : MixtureBasis
    grid : GridParams, optional
        Default ``GridParams(48, 48)`` on a grid; for ``method='slow_input_threshold'`` 192
        coercive nodes (only ``n_coercive`` is used), which keeps the nine regressors within 0.01
        of a fine reference (0.11 at 48 nodes: the narrow sigma_I/4 component puts steep steps in them).
    rates, method : str
        As for :class:`~hemkit.models.Ferroelectric180`: the seed uses the athermal rates
        with the slow-input rule; ``method='implicit_euler'`` with any rate law also works.
        ``method='slow_input_threshold'`` (athermal only) builds the O(N_c)
        :class:`~hemkit.models.SlowInputFerroelectric180` with ``grid.n_coercive`` nodes,
        whose E_I integrals are exact: P_B[u] is then continuous in u (on an E_I grid it is a
        staircase and (5.4) has no exact root at most steps).
    relaxation_time : float
        tau [s] of the rate laws (unused by the slow-input rule).
    """
    from ..models import Ferroelectric180, SlowInputFerroelectric180

    mat = Ferro180Material(stage.remanence_polarization, stage.inverse_susceptibility, relaxation_time)
    if method == "slow_input_threshold":
        if rates != "athermal":
            raise ParameterError("method='slow_input_threshold' is the athermal rule; use rates='athermal'")
        # 192 coercive nodes: the regressors are within 0.01 of an exact-E_I, 2000-node reference
        # along the seed's run (48 nodes: 0.11; tests/test_adaptive.py, docs/adaptive-control.md)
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


@dataclass(frozen=True)
class SineReference:
    """y_d(t) = sum_i A_i sin(omega_i t + phase_i) [m], with its first two derivatives.

    Examples
    --------
    >>> SineReference((0.05,), (0.1,)).evaluate([0.0])[:, 0]
    array([0.   , 0.005, 0.   ])
    """

    amplitudes: tuple[float, ...] = (0.05,)
    angular_frequencies: tuple[float, ...] = (0.1,)
    phases: tuple[float, ...] | None = None

    def __post_init__(self):
        a = as_finite_array("amplitudes", self.amplitudes, ndim=1)
        w = as_finite_array("angular_frequencies", self.angular_frequencies, ndim=1)
        p = np.zeros(a.size) if self.phases is None else as_finite_array("phases", self.phases, ndim=1)
        if not a.size == w.size == p.size or a.size == 0:
            raise ParameterError("amplitudes, angular_frequencies and phases need the same non-zero length")
        object.__setattr__(self, "amplitudes", tuple(a))
        object.__setattr__(self, "angular_frequencies", tuple(w))
        object.__setattr__(self, "phases", tuple(p))

    def evaluate(self, timepts) -> np.ndarray:
        """(y_d, y_d', y_d'') at ``timepts``, shape (3, n)."""
        t = np.asarray(timepts, dtype=float)
        out = np.zeros((3, t.size))
        for a, w, p in zip(self.amplitudes, self.angular_frequencies, self.phases, strict=True):
            ph = w * t + p
            out[0] += a * np.sin(ph)
            out[1] += a * w * np.cos(ph)
            out[2] -= a * w * w * np.sin(ph)
        return out


# ----------------------------------------------------------------------------- the result
@dataclass(frozen=True)
class AdaptiveResponse:
    """Result of :func:`simulate_adaptive`; signals are (n_signals, n_times), time last.

    Attributes
    ----------
    timepts : ndarray (n,)
        Times [s].
    inputs : ndarray (1, n)
        The field u [V/m] applied over [t_n, t_{n+1}).
    outputs : ndarray (2, n)
        y1 [m] and y2 [m/s].
    reference : ndarray (3, n)
        y_d, y_d', y_d''.
    weights : ndarray (n_basis, n)
        Estimated xi at t_n (before the update of step n).
    true_weights : ndarray (n_basis,)
    regressors : ndarray (n_basis, n)
        W_k after applying u_n.
    prediction_errors : ndarray (n,)
        e (5.11) (composite: drives the adaptation; computed for both laws).
    filtered_known : ndarray (n,)
        K of y2 = K + V xi.
    hysteresis_force, estimated_force : ndarray (n,)
        P_B and P_B_hat after applying u_n.
    residuals : ndarray (n,)
        k1 - P_B_hat[u] - (b/eta) u reversed in sign: the control-law mismatch (force units).
    evaluations : ndarray (n,)
        Forward evaluations of the implicit solve per step.
    success, message : bool, str
        False (with a :class:`~hemkit.exceptions.HemkitWarning`) if the loop diverged to
        non-finite values, e.g. the explicit composite step beyond h G |V|^2 = 2.
    """

    timepts: np.ndarray
    inputs: np.ndarray
    outputs: np.ndarray
    reference: np.ndarray
    weights: np.ndarray
    true_weights: np.ndarray
    regressors: np.ndarray
    prediction_errors: np.ndarray
    filtered_known: np.ndarray
    hysteresis_force: np.ndarray
    estimated_force: np.ndarray
    residuals: np.ndarray
    evaluations: np.ndarray
    controller: AdaptiveController = field(repr=False)
    stage: AdaptiveStage = field(repr=False)
    final_state: np.ndarray = field(repr=False)
    output_names: tuple[str, ...] = ("displacement", "velocity")
    output_units: tuple[str, ...] = ("m", "m/s")
    success: bool = True
    message: str = ""

    @property
    def tracking_errors(self) -> np.ndarray:
        """(z1, z2) of (5.6), shape (2, n)."""
        c1 = self.controller.tracking_gains[0]
        z1 = self.outputs[0] - self.reference[0]
        return np.vstack([z1, self.outputs[1] - self.reference[1] + c1 * z1])

    @property
    def state_errors(self) -> np.ndarray:
        """(y1 - y_d, y2 - y_d') (Fig. 5.2), shape (2, n)."""
        return self.outputs - self.reference[:2]

    @property
    def weight_errors(self) -> np.ndarray:
        """xi_hat - xi, shape (n_basis, n)."""
        return self.weights - self.true_weights[:, None]

    @property
    def weight_error_norm(self) -> np.ndarray:
        """l2 norm of xi_hat - xi over time (Fig. 5.3), shape (n,)."""
        return np.linalg.norm(self.weight_errors, axis=0)

    @property
    def unbiased_polarization(self) -> np.ndarray:
        """(b/eta) u - b P_R + P_B: the stage force, i.e. b times the polarization (Fig. 5.4)."""
        s = self.stage
        return (
            self.inputs[0] * s.input_gain / s.inverse_susceptibility
            - (s.input_gain * s.remanence_polarization)
            + self.hysteresis_force
        )

    def lyapunov(self) -> np.ndarray:
        """L = (z1^2 + z2^2)/2 + |xi - xi_hat|^2 / (2 gamma) (5.8, finite-dimensional form)."""
        z = self.tracking_errors
        return 0.5 * (z**2).sum(axis=0) + 0.5 / self.controller.adaptation_gain * (self.weight_errors**2).sum(
            axis=0
        )

    def lyapunov_rate_bound(self) -> np.ndarray:
        """The analytic L' of (5.9)/(5.14): -c1 z1^2 - c2 z2^2 [- (G/gamma) e^2], shape (n,)."""
        c = self.controller
        z = self.tracking_errors
        rate = -c.tracking_gains[0] * z[0] ** 2 - c.tracking_gains[1] * z[1] ** 2
        if c.adaptation == "composite":
            rate = rate - c.prediction_gain / c.adaptation_gain * self.prediction_errors**2
        return rate

    def time_to_fraction(self, fraction: float = 0.5) -> float:
        """First time [s] the weight-error norm falls to ``fraction`` of its initial value (nan if never)."""
        e = self.weight_error_norm
        hit = np.nonzero(e <= fraction * e[0])[0]
        return float(self.timepts[hit[0]]) if hit.size else float("nan")


def regressor_gram(resp: AdaptiveResponse, signal: str = "regressors", start: float = 0.0) -> np.ndarray:
    """Excitation Gram matrix int_{start}^{T} s s^T dt of the regressors W (or the filtered V).

    Its small eigenvalues are the weight directions the run carries no information about:
    the non-composite update moves xi only along W, the composite one also along V.
    """
    check_choice("signal", signal, ("regressors", "filtered"))
    t = resp.timepts
    s = resp.regressors
    if signal == "filtered":
        lam = resp.controller.filter_pole
        h = t[1] - t[0]
        decay = np.exp(-lam * h)
        v = np.zeros_like(s)
        for n in range(1, s.shape[1]):
            v[:, n] = decay * v[:, n - 1] + (1 - decay) / lam * s[:, n - 1]
        s = v
    sel = t >= start
    dt = np.gradient(t)[sel]
    ss = s[:, sel]
    return (ss * dt) @ ss.T


# ------------------------------------------------------------------------- running a loop
def _check_weights(name, xi, n):
    v = as_finite_array(name, xi, ndim=1)
    if v.size != n:
        raise ParameterError(f"{name} must have {n} entries (n_alpha * n_beta), got {v.size}")
    return np.ascontiguousarray(v)


def simulate_adaptive(
    controller: AdaptiveController,
    stage: AdaptiveStage,
    model,
    basis: MixtureBasis,
    true_weights,
    initial_weights,
    timepts,
    reference=None,
    *,
    initial_state="depoled",
    integrator: str = "zoh",
) -> AdaptiveResponse:
    """Run the adaptive closed loop (5.2), (5.4)-(5.7) or (5.13) on uniform ``timepts``.

    Parameters
    ----------
    controller : AdaptiveController
    stage : AdaptiveStage
    model : Ferroelectric180
        The HEM (method 'slow_input' with athermal rates, or 'implicit_euler'); its grid and
        densities define the quadrature of the basis (see :func:`basis_weights`).
    basis : MixtureBasis
    true_weights, initial_weights : array_like (n_basis,)
        xi of the plant and the estimate at t = 0.
    timepts : array_like (n,)
        Uniform times [s] from 0 (the seed: 12,000 points on [0, 192 pi]).
    reference : SineReference or array (3, n), optional
        y_d and two derivatives; default the seed's 0.05 sin(0.1 t).
    initial_state : str or array
        HEM state at t = 0 (``model.initial_state``); the stage starts at rest.
    integrator : {'zoh', 'euler'}
        'zoh' (default): exact zero-order hold of the stage and the filters (exact for the
        slow-input rule, where P_B is constant while u is held) and a linearly implicit step
        of the composite term; 'euler': the seed's explicit Euler for the same sampled loop
        (its composite step is stable only while h G |V|^2 < 2; |V|^2 reaches ~700 here, so
        h G |V|^2 ~ 1.8 at the seed's step).

    Returns
    -------
    AdaptiveResponse

    Notes
    -----
    The seed's (5.10)-(5.11) filter y2' = k + w xi with H = 1/(s + lambda) and write
    y = K + V xi with "K, V the filtered k, w". Since H[y2'] = y2 - lambda H[y2] (zero
    initial conditions), the identity holds with K = H[k + lambda y2], which is what is
    integrated here; with K = H[k] the prediction error would not vanish at xi_hat = xi.
    The control u_n is computed from the sampled state at t_n and held; the HEM state
    is updated at u_n, then the stage (and K, V) advance over the step, then xi (explicit
    Euler).
    """
    if not isinstance(controller, AdaptiveController):
        raise ParameterError(f"controller must be an AdaptiveController, got {type(controller).__name__}")
    if not isinstance(stage, AdaptiveStage):
        raise ParameterError(f"stage must be an AdaptiveStage, got {type(stage).__name__}")
    check_choice("integrator", integrator, _INTEGRATORS)
    t = check_timepts(timepts)
    h = float(t[1] - t[0])
    if np.abs(np.diff(t) - h).max() > 1e-9 * max(h, abs(t[-1])):
        raise ParameterError("timepts must be uniformly spaced (the loop uses one exact ZOH step)")
    nb = basis.n_basis
    xi_true = _check_weights("true_weights", true_weights, nb)
    xi0 = _check_weights("initial_weights", initial_weights, nb)
    if reference is None:
        reference = SineReference()
    ref = (
        reference.evaluate(t)
        if isinstance(reference, SineReference)
        else as_finite_array("reference", reference)
    )
    if ref.shape != (3, t.size):
        raise ParameterError(f"reference must have shape (3, {t.size}) (y_d, y_d', y_d''), got {ref.shape}")
    pl = _plant_arrays(model, basis, initial_state)
    lam = controller.filter_pole
    if integrator == "zoh":
        ad, bd = stage_zoh_matrices(stage, h, lam)
        f_decay = float(np.exp(-lam * h))
        f_gain = float(-np.expm1(-lam * h) / lam)
    else:
        a1, a2 = stage.position_coefficient, stage.velocity_coefficient
        a = np.array([[0.0, 1.0, 0.0], [a1, a2, 0.0], [a1, a2 + lam, -lam]])
        ad = np.eye(3) + h * a
        bd = h * np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
        f_decay, f_gain = 1.0 - h * lam, h
    c = controller
    lo, hi = (float(v) for v in c.weight_bounds)
    n = t.size
    out_s = np.empty((3, n))
    out_u = np.empty(n)
    out_xi = np.empty((nb, n))
    out_w = np.empty((nb, n))
    out_e = np.empty(n)
    out_pb = np.empty(n)
    out_pbhat = np.empty(n)
    out_res = np.empty(n)
    out_eval = np.empty(n)
    composite = c.adaptation == "composite"
    _k.run_adaptive(
        np.ascontiguousarray(ref[0]),
        np.ascontiguousarray(ref[1]),
        np.ascontiguousarray(ref[2]),
        h,
        stage.position_coefficient,
        stage.velocity_coefficient,
        stage.input_gain,
        stage.inverse_susceptibility,
        stage.remanence_polarization,
        c.tracking_gains[0],
        c.tracking_gains[1],
        c.adaptation_gain,
        c.prediction_gain if composite else 0.0,
        composite,
        integrator == "zoh",
        c.projection,
        np.full(nb, lo),
        np.full(nb, hi),
        np.ascontiguousarray(ad),
        np.ascontiguousarray(bd),
        f_decay,
        f_gain,
        pl.x,
        pl.ei,
        pl.fc,
        pl.bi,
        pl.bc,
        pl.rule,
        pl.law.code,
        pl.law.params,
        pl.g_lo,
        pl.inv_h,
        pl.tables,
        _SOLVER_CODES[c.solver],
        c.xtol,
        c.max_eval,
        c.newton_tol,
        c.newton_fd,
        c.newton_iter,
        xi_true,
        xi0.copy(),
        np.zeros(3),
        np.zeros(nb),
        np.empty(max(pl.ei.size, basis.n_alpha) * pl.fc.size),
        np.empty((basis.n_alpha, pl.fc.size)),
        np.empty(max(basis.n_alpha, basis.n_beta)),
        np.empty(nb),
        np.empty(2),
        out_s,
        out_u,
        out_xi,
        out_w,
        out_e,
        out_pb,
        out_pbhat,
        out_res,
        out_eval,
    )
    finite = np.isfinite(out_s).all(axis=0) & np.isfinite(out_xi).all(axis=0)
    message = ""
    if not finite.all():
        import warnings

        from ..exceptions import HemkitWarning

        message = f"the closed loop diverged (non-finite state from t = {t[np.argmin(finite)]:.6g} s)"
        warnings.warn(message + "; reduce the step or use integrator='zoh'", HemkitWarning, stacklevel=2)
    return AdaptiveResponse(
        success=not message,
        message=message,
        timepts=t,
        inputs=out_u[None, :],
        outputs=out_s[:2].copy(),
        reference=ref,
        weights=out_xi,
        true_weights=xi_true,
        regressors=out_w,
        prediction_errors=out_e,
        filtered_known=out_s[2].copy(),
        hysteresis_force=out_pb,
        estimated_force=out_pbhat,
        residuals=out_res,
        evaluations=out_eval.astype(np.int64),
        controller=c,
        stage=stage,
        final_state=pl.x.reshape(pl.shape),
    )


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
    args = (
        pl.x,
        pl.ei,
        pl.fc,
        w,
        pl.rule,
        pl.law.code,
        pl.law.params,
        dt,
        pl.g_lo,
        pl.inv_h,
        pl.tables,
    )
    r = gain * check_finite("target", target)
    u0 = check_finite("previous_input", previous_input)
    if solver == "exact":
        u = _k.solve_exact(
            r, gain, u0, *args, check_positive("xtol", xtol), check_int("max_eval", max_eval, minimum=3), out
        )
    else:
        halvings = 30 if solver == "newton" else 0
        u = _k.solve_newton(r, gain, u0, *args, 1e-6, 1.4901161193847656e-08, 20, halvings, out)
    return float(u), float(out[0]), int(out[1])


def seed_ch5_setup(
    grid: GridParams | None = None, n_points: int = 12000, method: str = "slow_input_threshold"
):
    """The simulation set of seed sec. 5.4.1 as a dict of hemkit objects.

    Keys: 'stage', 'basis', 'model', 'true_weights', 'initial_weights', 'timepts',
    'reference', 'noncomposite', 'composite'. a1 = -8.1/1.5 and a2 = -1.8/1.5 (the seed
    prints "a1 = -8, 1/1.5", read as -8.1/1.5; /work/shared/params/adaptive_ch5.toml).
    """
    stage = AdaptiveStage(-8.1 / 1.5, -1.8 / 1.5, 1.0, 1.031e7, 1.0)
    basis = MixtureBasis(1.222e5, 0.4789, 7.581e5)
    alpha = np.array([0.1, 0.1, 1.0])
    beta = np.array([0.1, 0.1, 1.0])
    n = check_int("n_points", n_points, minimum=2)
    return {
        "stage": stage,
        "basis": basis,
        "model": build_adaptive_model(stage, basis, grid=grid, method=method),
        "true_weights": basis.weights(alpha, beta),
        "initial_weights": basis.weights(1.5 * alpha, 1.5 * beta),
        "timepts": np.linspace(0.0, 192.0 * np.pi, n),
        "reference": SineReference((0.05,), (0.1,)),
        "noncomposite": AdaptiveController.noncomposite(0.1),
        "composite": AdaptiveController.composite(0.05, 0.05, 0.1),
    }


def warmup_adaptive() -> None:
    """Compile the adaptive-loop kernels (every plant rule, both solvers) on a tiny problem."""
    import dataclasses

    for method in ("slow_input_threshold", "slow_input", "implicit_euler"):
        s = seed_ch5_setup(
            grid=GridParams(4, 4), n_points=5, method=method if method != "implicit_euler" else "slow_input"
        )
        model = s["model"]
        if method == "implicit_euler":
            model = build_adaptive_model(s["stage"], s["basis"], grid=GridParams(4, 4), method=method)
        for law in ("noncomposite", "composite"):
            for solver in IMPLICIT_SOLVERS:
                c = dataclasses.replace(s[law], solver=solver)
                simulate_adaptive(
                    c,
                    s["stage"],
                    model,
                    s["basis"],
                    s["true_weights"],
                    s["initial_weights"],
                    s["timepts"],
                    s["reference"],
                )
