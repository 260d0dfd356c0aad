"""The O(N_c) threshold algorithm for the athermal slow-input 180-degree model (sec. 2.2.3)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from .._kernels import candidates as _kc
from .._kernels import threshold as _k
from .._validate import (
    as_finite_array,
    check_choice,
    check_instance,
    check_int,
    check_positive,
    check_timepts,
)
from ..exceptions import ParameterError
from ..grid import NormalMixture, TabulatedDensity, quadrature
from ..params import DensityParams, Ferro180Material, InputParams
from .contract import HysteresisResponse, LinearParameter, ModelContract
from .ferro180 import polarization_180

__all__ = ["SlowInputFerroelectric180", "ThresholdState"]

G_METHODS = ("erfc", "tabulated")


@dataclass
class ThresholdState:
    """Thresholds f_k [V/m] at the coercive nodes: x+ = 1 for E_I > f_k, 0 below (eq. 2.42).

    The point E_I = f_k carries no interaction mass; on a grid it keeps its previous state
    (the strict tie convention of (2.18), docs/testing.md).
    """

    thresholds: np.ndarray

    def copy(self) -> ThresholdState:
        """An independent copy."""
        return ThresholdState(self.thresholds.copy())


class SlowInputFerroelectric180(ModelContract):
    """Athermal slow-input 180-degree model evaluated in O(N_c) per step.

    Equivalent to ``Ferroelectric180(rates='athermal', method='slow_input')`` with the E_I
    integration done offline and exactly (no E_I grid): the state at each coercive node is a
    threshold, updated by f <- clip(f, -F_c - u, F_c - u), and
    P = u/eta - P_R + 2 P_R sum_k v_k G(f_k) with G(f) = int_f^{hi} nu_I (eq. 2.43).

    Parameters
    ----------
    material : Ferro180Material
        P_R and eta (tau does not enter the slow-input rule).
    densities : DensityParams
        Coercive-field (lognormal) and interaction-field (normal) densities.
    n_coercive : int, default 80
        Coercive nodes N_c.
    coercive_rule : str, default 'gauss4'
        Quadrature rule in F_c (see :func:`hemkit.grid.quadrature`).
    coercive_range, interaction_range : (float, float), optional
        Truncation; defaults as for :func:`hemkit.grid.build_grid`. G integrates nu_I over
        ``interaction_range`` only, so results match a truncated O(N_I N_c) grid.
    interaction_density : NormalMixture or TabulatedDensity, optional
        Overrides ``densities`` for nu_I (a tabulated density requires
        ``interaction_integral='tabulated'``).
    interaction_integral : {'erfc', 'tabulated'}, default 'erfc'
        Closed-form G for normal mixtures (one erfc per node, component and step), or linear
        interpolation in a table of ``n_tabulation`` values (any density; error <= h^2/8 max|nu'|).
    n_tabulation : int, default 16385
    dt : float, optional
        Nominal step [s] of :meth:`step`; the slow-input rule is rate independent, so it only
        labels the time axis.

    Raises
    ------
    ParameterError
        If ``material`` is not a Ferro180Material, the coercive densities are missing, neither
        densities nor ``interaction_density`` is given (or it is of another type),
        ``interaction_range`` is not ordered, or ``interaction_integral='erfc'`` is used without a
        NormalMixture.

    Notes
    -----
    Model contract (``hemkit.models.contract``): :attr:`weights` has shape (1, n_coercive) (the
    coercive weights v_k; the E_I integral is done exactly by G) and the integrand of
    ``int_xplus`` at node k is G(f_k), so per-basis integrals take weights of shape
    (n_basis, 1, n_coercive).
    """

    output_names = ("polarization",)
    output_units = ("C/m^2",)
    integral_names = ("int_xplus",)
    material_type = Ferro180Material
    densities_type = DensityParams
    input_type = InputParams
    default_rates = "athermal"

    @classmethod
    def linear_parameters(cls, rates=None):
        """P_R and 1/eta: P = u/eta - P_R + 2 P_R S (eq. 2.43); the slow-input rule has no rates."""
        return (
            LinearParameter("remanence_polarization", "polarization", constant=(-1.0, 2.0)),
            LinearParameter("inverse_susceptibility", "polarization", slope=(1.0,), reciprocal=True),
        )

    def __init__(self, material: Ferro180Material, densities: DensityParams | None = None, *,
                 n_coercive: int = 80, coercive_rule: str = "gauss4", coercive_range=None,
                 interaction_range=None, interaction_density=None,
                 interaction_integral: str = "erfc", n_tabulation: int = 16385,
                 dt: float | None = None):  # fmt: skip
        check_instance("material", material, Ferro180Material)
        check_choice("interaction_integral", interaction_integral, G_METHODS)
        self.material = material
        self.densities = densities
        self.dt = None if dt is None else check_positive("dt", dt)
        self._options = {"n_coercive": n_coercive, "coercive_rule": coercive_rule,
                         "coercive_range": coercive_range, "interaction_range": interaction_range,
                         "interaction_density": interaction_density,
                         "interaction_integral": interaction_integral, "n_tabulation": n_tabulation,
                         "dt": dt}  # fmt: skip
        if interaction_density is None:
            if densities is None:
                raise ParameterError("give densities or interaction_density")
            interaction_density = densities.interaction_density()
        if densities is None:
            raise ParameterError("densities (for the coercive density) are required")
        cdens = densities.coercive_density()
        clo, chi = coercive_range if coercive_range is not None else cdens.default_range()
        nodes, q = quadrature(coercive_rule, check_int("n_coercive", n_coercive), clo, chi)
        self._options["coercive_range"] = (clo, chi)  # replace() keeps these nodes
        self.coercive_nodes = np.ascontiguousarray(nodes)
        self.coercive_weights = np.ascontiguousarray(q * cdens.pdf(nodes))
        self.coercive_quadrature = np.ascontiguousarray(q)  # the adaptive law's basis weights use it
        lo, hi = (interaction_range if interaction_range is not None
                  else interaction_density.default_range())  # fmt: skip
        if not lo < hi:
            raise ParameterError(f"interaction_range must satisfy lo < hi, got {(lo, hi)}")
        self.interaction_range = (float(lo), float(hi))
        self._options["interaction_range"] = self.interaction_range
        self.interaction_integral = interaction_integral
        self._mode = 0 if interaction_integral == "erfc" else 1
        if self._mode == 0:
            if not isinstance(interaction_density, NormalMixture):
                raise ParameterError("interaction_integral='erfc' needs a NormalMixture; use 'tabulated'")
            sd = np.array(interaction_density.scales) * interaction_density.std
            self._w_mix = np.array(interaction_density.weights)
            self._inv = 1.0 / (np.sqrt(2.0) * sd)
            self._erfc_hi = special.erfc(hi * self._inv)
            self._table = np.zeros(2)
            self._inv_h = 1.0
        else:
            n = check_int("n_tabulation", n_tabulation, minimum=2)
            x = np.linspace(lo, hi, n)
            if isinstance(interaction_density, NormalMixture):
                sd = np.array(interaction_density.scales) * interaction_density.std
                inv = 1.0 / (np.sqrt(2.0) * sd)
                tail = special.erfc(x[:, None] * inv) - special.erfc(hi * inv)
                g = 0.5 * (np.array(interaction_density.weights)[None, :] * tail).sum(axis=1)
            elif isinstance(interaction_density, TabulatedDensity):
                pdf = interaction_density.pdf(x)
                seg = 0.5 * (pdf[1:] + pdf[:-1]) * np.diff(x)
                g = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
            else:
                raise ParameterError("interaction_density must be a NormalMixture or TabulatedDensity")
            self._table = np.ascontiguousarray(g)
            self._inv_h = (n - 1) / (hi - lo)
            self._w_mix = np.zeros(1)
            self._inv = np.ones(1)
            self._erfc_hi = np.zeros(1)

    @property
    def interaction_mass(self) -> float:
        """G(lo) = int nu_I over the truncation range."""
        return self._g(np.array([self.interaction_range[0]]))[0]

    def _g(self, f: np.ndarray) -> np.ndarray:
        out = np.empty(1)
        vals = np.empty(f.size)
        for i, fi in enumerate(f):
            _k.evolve_threshold(np.array([0.0]), np.array([fi]), np.array([0.0]), np.array([1.0]),
                                self._mode, *self.interaction_range, self._w_mix, self._inv,
                                self._erfc_hi, self._inv_h, self._table, out)  # fmt: skip
            vals[i] = out[0]
        return vals

    _initial_states = ("poled", "poled_negative", "depoled")

    def initial_state(self, kind="poled") -> ThresholdState:
        """'poled' (f = -inf), 'poled_negative' (f = +inf), 'depoled' (f = 0) or thresholds."""
        if isinstance(kind, ThresholdState):
            return kind.copy()
        nc = self.coercive_nodes.size
        kind = "poled" if kind is None else kind
        if isinstance(kind, str):
            check_choice("initial state", kind, self._initial_states)
            value = {"poled": -np.inf, "poled_negative": np.inf, "depoled": 0.0}[kind]
            return ThresholdState(np.full(nc, value))
        f = np.array(kind, dtype=float)
        if f.shape != (nc,) or np.isnan(f).any():
            raise ParameterError(f"thresholds must be a NaN-free array of shape ({nc},), got {f.shape}")
        return ThresholdState(f)

    # ------------------------------------------------------------------ contract
    @property
    def state_shape(self) -> tuple[int, ...]:
        """Shape of ``ThresholdState.thresholds``: (n_coercive,)."""
        return (self.coercive_nodes.size,)

    @property
    def weights(self) -> np.ndarray:
        """Coercive weights v_k as shape (1, n_coercive) (read-only)."""
        w = self.coercive_weights.reshape(1, -1).copy()
        w.setflags(write=False)
        return w

    def _check_state(self, state) -> ThresholdState:
        check_instance("state", state, ThresholdState)
        f = np.asarray(state.thresholds)
        if f.shape != self.state_shape or np.isnan(f).any():
            raise ParameterError(f"thresholds must be a NaN-free array of shape {self.state_shape}")
        return state

    def _integrands(self, state) -> np.ndarray:
        return self._g(np.asarray(state.thresholds, dtype=float)).reshape(1, 1, -1)

    def output_coefficients(self, inputs=None):
        """P = -P_R + 2 P_R S + E/eta (eq. 2.7), as for :class:`Ferroelectric180`."""
        m = self.material
        pr = m.remanence_polarization
        return np.array([[-pr, 2.0 * pr]]), np.array([[1.0 / m.inverse_susceptibility, 0.0]])

    def _candidate_sums(self, u: np.ndarray, state: ThresholdState) -> np.ndarray:
        out = np.empty(u.size)
        f = np.ascontiguousarray(state.thresholds, dtype=float)
        _kc.candidates_threshold(u, f, self.coercive_nodes, self.coercive_weights, self._mode,
                                 *self.interaction_range, self._w_mix, self._inv, self._erfc_hi,
                                 self._inv_h, self._table, out)  # fmt: skip
        return out

    def step_outputs(self, candidates, state: ThresholdState, dt: float | None = None) -> np.ndarray:
        """P one (slow-input) step ahead of ``state`` for each candidate field [V/m], read-only.

        ``dt`` is accepted for the common signature; the rule does not depend on it.
        """
        u = np.ascontiguousarray(as_finite_array("candidates", candidates).reshape(-1))
        s = self._candidate_sums(u, self._check_state(state))
        return polarization_180(self.material, u, s)[None, :]

    def step(self, u, state: ThresholdState):
        """Apply field ``u`` [V/m]; return (P [C/m^2], new state). ``state`` is not modified."""
        v = np.array([float(as_finite_array("u", u, ndim=0))] * 2)
        new = self._check_state(state).copy()
        sums = np.empty(2)
        _k.evolve_threshold(v, new.thresholds, self.coercive_nodes, self.coercive_weights, self._mode,
                            *self.interaction_range, self._w_mix, self._inv, self._erfc_hi,
                            self._inv_h, self._table, sums)  # fmt: skip
        return float(polarization_180(self.material, v[1], sums[1])), new

    def _replaced(self, material, densities, material_changed: bool):
        opts = dict(self._options)
        if densities is not self.densities and self._options["interaction_density"] is not None:
            opts["interaction_density"] = None  # the new densities define nu_I
        return type(self)(material, densities, **opts)

    def simulate(self, timepts, inputs, initial_state="poled") -> HysteresisResponse:
        """Simulate; same conventions as :meth:`HysteresisModel.simulate`."""
        t = check_timepts(timepts)
        u = np.ascontiguousarray(as_finite_array("inputs", inputs).reshape(-1))
        if u.size != t.size:
            raise ParameterError(f"inputs has {u.size} samples but timepts has {t.size}; they must match")
        state = self.initial_state(initial_state)
        sums = np.empty(u.size)
        _k.evolve_threshold(u, state.thresholds, self.coercive_nodes, self.coercive_weights,
                            self._mode, *self.interaction_range, self._w_mix, self._inv,
                            self._erfc_hi, self._inv_h, self._table, sums)  # fmt: skip
        pol = polarization_180(self.material, u, sums)
        return HysteresisResponse(t, u[None, :].copy(), pol[None, :], self.output_names,
                                  self.output_units, sums[None, :], self.integral_names, state,
                                  method="slow_input_threshold", rates="athermal")  # fmt: skip
