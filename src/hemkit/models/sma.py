"""Uniaxial shape-memory-alloy HEM: austenite, two martensite variants and twinned martensite.

Phase fractions x_{M+}, x_{M-} (the seed's sec. 3.4) and x_{Mt} (twinned, self-accommodated
martensite with zero transformation strain; docs/sma-model.md) with x_A = 1 - x_{M+} - x_{M-}
- x_{Mt} (eq. 3.18 extended) are distributed over the
interaction stress sigma_I (normal mixture) and the relative stress sigma_R (lognormal
mixture) and evolve by (3.17) with thermally activated rates derived in docs/sma-model.md.
Inputs are the stress sigma(t) [Pa] and temperature T(t) [K]; the output is the strain
(3.20) with the local constitutive law below (3.18).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .._kernels import candidates as _kc
from .._kernels import sma as _k
from .._memory import aligned_empty
from .._validate import as_finite_array, check_choice, check_instance
from ..exceptions import ParameterError
from ..grid import Grid
from ..params import GridParams, SmaDensityParams, SmaInputParams, SmaMaterial, SmaThermalParams
from ..rates import RATE_LAWS, bind_rate_law, rate_laws_for
from ..tables import QuantizedInputs, warn_clamped_range
from .base import HemState, HysteresisModel, HysteresisResponse, InverseBinding, pad_coefficients

__all__ = ["SMA_RATE_LAWS", "ShapeMemoryAlloy", "SmaThermalState", "ThermalShapeMemoryAlloy"]

#: name -> kernel code, a view of the one registry ``hemkit.rates.RATE_LAWS``
SMA_RATE_LAWS = {n: RATE_LAWS[n].binders["sma"](None).code for n in rate_laws_for("sma")}


class ShapeMemoryAlloy(HysteresisModel):
    """Uniaxial SMA homogenized energy model: (stress, temperature) in, strain out.

    Parameters
    ----------
    material : SmaMaterial
    densities : SmaDensityParams or None
        None if ``grid`` is a ready :class:`~hemkit.grid.Grid` (coercive nodes = sigma_R [Pa],
        interaction nodes = sigma_I [Pa]).
    grid : GridParams or Grid, optional
        Default ``GridParams(40, 40)``.
    rates : {'thermal', 'athermal'}, default 'thermal'
        Thermally activated rates (activation-energy law with gamma = V/(k_B T)) or their
        athermal limit.
    dt : float, optional
        Fixed step [s] for :meth:`step`.
    table : {None, 'rates'}, optional
        Tabulate the eight rates over ``input_set`` (the 4-D arrays of Algorithm 3); inputs are
        rounded to the nearest tabulated stress and temperature (clamped outside, counted,
        warned). Steps may vary: the implicit-Euler coefficients are formed each step.
    input_set : SmaInputParams, optional
        Tabulated temperatures and stresses (needed with ``table='rates'``).

    Raises
    ------
    ParameterError
        If ``material`` is not a SmaMaterial, ``interleave`` is given, or ``table='rates'`` lacks
        ``input_set``.

    Examples
    --------
    >>> m = ShapeMemoryAlloy.from_preset(grid=GridParams(8, 8))
    >>> t = np.linspace(0.0, 10.0, 11)
    >>> u = np.vstack([np.full(11, 2e8), np.linspace(400.0, 280.0, 11)])  # Pa, K
    >>> resp = m.simulate(t, u, initial_state="austenite")
    >>> bool(resp.strain[-1] > 0.02)  # cooled under load: oriented martensite
    True
    """

    output_names = ("strain",)
    output_units = ("-",)
    input_names = ("stress", "temperature")
    input_units = ("Pa", "K")
    control_input = "temperature"
    integral_names = ("int_xMplus", "int_xMminus", "int_xMtwinned")
    n_components = 3
    #: the initial states: x_A = 1 (implied), x_M+ = 1, x_M- = 1, x_MT = 1 (``_construct.named_fractions``)
    _named_states = {"austenite": None, "martensite_plus": 0, "martensite_minus": 1, "martensite_twinned": 2}
    _initial_states = tuple(_named_states)
    _methods = ("implicit_euler",)
    _grid_labels = ("sigma_I", "sigma_R")
    kind = "sma"
    material_type, densities_type, input_type = SmaMaterial, SmaDensityParams, SmaInputParams
    default_rates, table_layouts = "thermal", ("rates",)
    _default_preset = "sma_niti_illustrative"

    _default_grid = GridParams(40, 40)
    _shared_tables = False  # its table is the 4-D rate table (table='rates'), built in _finish

    def _bind(self, rates: str, interleave: int) -> None:
        self._law = bind_rate_law(rates, self.material, "sma").code
        if interleave != 1:
            raise ParameterError("interleave does not apply to the SMA model")

    def _finish(self, rates, method, dt, table, interleave, input_set) -> None:
        from .._validate import check_choice

        m = self.material
        self._consts = (1.0 / m.austenite_modulus, 1.0 / m.martensite_modulus,
                        m.transformation_strain, m.reference_temperature,
                        m.stress_temperature_slope, 1.0 / m.relaxation_time, m.layer_volume,
                        m.reorientation_ratio, m.orientation_stress, m.compression_strain_ratio)  # fmt: skip
        self._options.update(table=table, interleave=interleave, input_set=input_set)
        self.rate_table = None
        if table is not None:
            check_choice("SMA table", table, ("rates",))
            if not isinstance(input_set, SmaInputParams):
                raise ParameterError("table='rates' needs input_set=SmaInputParams(...)")
            self._build_rate_table(input_set)

    def _build_rate_table(self, inputs: SmaInputParams) -> None:
        s = np.asarray(inputs.stress_levels, dtype=float)
        self.stress_levels = QuantizedInputs(s[0], s[-1], s.size) if s.size > 1 else None
        self.temperature_levels = QuantizedInputs(inputs.temperature_min, inputs.temperature_max,
                                                  inputs.n_temperature_levels)  # fmt: skip
        t_lev = self.temperature_levels.levels
        out = aligned_empty((_k.N_SMA_RATES, s.size, t_lev.size, self._w.size))
        t0 = time.perf_counter()
        _k.build_sma_rate_table(s, t_lev, self._ei, self._fc, self._law, *self._consts, out)
        self.table_build_seconds = time.perf_counter() - t0
        self.rate_table = out
        self._stress_values = s

    @property
    def rate_table_bytes(self) -> int:
        """Bytes of the eight 4-D rate arrays (0 without a table)."""
        return 0 if self.rate_table is None else int(self.rate_table.nbytes)

    @property
    def entropy_jump(self) -> float:
        """Entropy of A minus M per unit volume [J/(m^3 K)] the parameters imply: eps_T s.

        From Delta psi(T) = -eps_T s (T - T0) (the A well's free-energy offset): s_A - s_M =
        -d Delta psi / dT = eps_T s.
        """
        m = self.material
        return m.transformation_strain * m.stress_temperature_slope

    @property
    def latent_heat(self) -> float:
        """Latent heat of the stress-free M -> A transformation per unit volume [J/m^3]: T0 eps_T s.

        Divide by the mass density (NiTi: 6450 kg/m^3) for J/kg; the preset gives 15.9 J/g.
        """
        return self.material.reference_temperature * self.entropy_jump

    def monotone_temperature_min(self, stress: float) -> float:
        """Lowest temperature [K] above which no layer forms M- from A at constant ``stress`` [Pa].

        Nucleation from A goes to M+ and twinned martensite where s_e = stress + sigma_I > 0
        (M- only where s_e < 0), so a layer's strain can fall on cooling only if s_e < 0,
        where the nucleation driving force is F_{A-} = -eps_T (s (T - T0) + kappa s_e) + q(s_e)
        >= F_c >= 0, i.e. T <= T0 + (q(s_e)/eps_T - kappa s_e)/s. With the smallest effective
        stress of the grid this is the bound; 0.0 if every layer has s_e > 0. Above it the
        strain one step ahead is non-increasing in T from states without M- (tested; twinned
        martensite carries no strain), up to thermally activated detwinning of order 1e-7 per
        level; from states holding M- (left by compression) heating under tension reverts M-
        first and the strain rises (docs/sma-model.md sec. 6), which a temperature inverse
        reports as non-monotone brackets.
        """
        m = self.material
        s_e = float(stress) + float(self.grid.interaction_nodes.min())
        if s_e > 0.0:
            return 0.0
        q = 0.5 * s_e * s_e * (1.0 / m.martensite_modulus - 1.0 / m.austenite_modulus)
        eps_t = m.transformation_strain
        kappa = m.compression_strain_ratio  # F_{A-} = -eps_T (s (T - T0) + kappa s_e) + q
        return m.reference_temperature + (q / eps_t - kappa * s_e) / m.stress_temperature_slope

    def _check_input_values(self, u: np.ndarray) -> None:
        temp = u[1]
        bad = temp <= 0
        if bad.any():
            i = int(np.argmax(bad))
            raise ParameterError(f"temperature must be > 0 K; inputs[1, {i}] = {float(temp[i])!r}")

    def _advance(self, timepts, inputs, state: HemState) -> np.ndarray:
        f = state.fractions
        out = np.empty((3, timepts.size))
        _k.evolve_sma(timepts, inputs[0], inputs[1], *self._flat(f), self._ei, self._fc, self._w,
                      self._law, *self._consts, out[0], out[1], out[2])  # fmt: skip
        return out

    def _run(self, timepts, inputs, state: HemState):
        if self.rate_table is None:
            return self._advance(timepts, inputs, state), None, 0
        f = state.fractions
        n = timepts.size
        s_idx = np.empty(n, dtype=np.int64)
        t_idx = np.empty(n, dtype=np.int64)
        sq, tq = self.stress_levels, self.temperature_levels
        # one tabulated stress: every sample maps to it (index 0); others count as clamped
        s_min, s_inv, n_s = (sq.minimum, sq.inverse_step, sq.n_levels) if sq else (0.0, 0.0, 1)
        flags = np.empty(n, dtype=np.uint8)
        out = np.empty((3, n))
        _k.evolve_sma_table(
            timepts, inputs[0], inputs[1], s_min, s_inv, n_s, tq.minimum, tq.inverse_step,
            tq.n_levels, self.rate_table, *self._flat(f), self._w, s_idx, t_idx, flags, out[0],
            out[1], out[2],
        )  # fmt: skip
        clamped = flags.astype(bool)
        if sq is None:
            clamped |= ~np.isclose(inputs[0], self._stress_values[0], rtol=1e-12, atol=0.0)
        quantized = np.vstack([self._stress_values[s_idx], tq.levels[t_idx]])
        return out, quantized, int(np.count_nonzero(clamped))

    def _warn_clamped(self, clamped: int) -> None:
        tq = self.temperature_levels
        s = self._stress_values
        warn_clamped_range(clamped, f"stress [{s[0]:.6g}, {s[-1]:.6g}] Pa x temperature "
                                    f"[{tq.minimum:.6g}, {tq.maximum:.6g}] K")  # fmt: skip

    def _set_grid(self, grid: Grid) -> None:
        super()._set_grid(grid)
        self._mass = float(grid.weights.sum())  # int nu of the austenite elastic term

    @property
    def stress_values(self) -> np.ndarray:
        """Tabulated stresses [Pa] of the rate table (read-only copy; empty without a table)."""
        return np.array(getattr(self, "_stress_values", ()), dtype=float)

    def _candidate_integrals(self, candidates, state: HemState, dt: float) -> np.ndarray:
        stress = np.ascontiguousarray(candidates[0])
        temp = np.ascontiguousarray(candidates[1])
        out = np.empty((3, stress.size))
        x = self._flat(state.fractions)
        if self.rate_table is None:
            _kc.candidates_sma(stress, temp, dt, *x, self._ei, self._fc, self._w, self._law,
                               *self._consts, out[0], out[1], out[2])  # fmt: skip
        else:
            sq, tq = self.stress_levels, self.temperature_levels
            s_min, s_inv, n_s = (sq.minimum, sq.inverse_step, sq.n_levels) if sq else (0.0, 0.0, 1)
            _kc.candidates_sma_table(stress, temp, dt, s_min, s_inv, n_s, tq.minimum, tq.inverse_step,
                                     tq.n_levels, self.rate_table, *x, self._w, out[0], out[1],
                                     out[2])  # fmt: skip
        return out

    def inverse_levels(self):
        """The tabulated temperatures (the temperature inverse searches them)."""
        if self.rate_table is None:
            raise ParameterError("the temperature inverse needs the SMA rate table: table='rates'")
        return self.temperature_levels

    def _stress_indices(self, stress: np.ndarray) -> np.ndarray:
        s_vals = self._stress_values
        s_idx = np.abs(stress[:, None] - s_vals[None, :]).argmin(axis=1)
        bad = ~np.isclose(s_vals[s_idx], stress, rtol=1e-12, atol=0.0)
        if bad.any():
            i = int(np.argmax(bad))
            raise ParameterError(
                f"stress[{i}] = {float(stress[i])!r} Pa is not a tabulated stress {s_vals.tolist()}"
            )
        return s_idx.astype(np.int64)

    def _fixed_stress(self, fixed) -> np.ndarray:
        if fixed is None:
            raise ParameterError("the SMA temperature inverse needs the (constant) stress [Pa]")
        return np.atleast_1d(as_finite_array("stress", fixed)).astype(float).ravel()

    def monotone_range(self, output, fixed=None):
        """Strain decreases with T above :meth:`monotone_temperature_min` at the given stresses."""
        check_choice("output", output, self.output_names)
        stress = self._fixed_stress(fixed)
        s_vals = self._stress_values[self._stress_indices(stress)] if self.rate_table is not None else stress
        t_floor = max(self.monotone_temperature_min(s) for s in np.unique(s_vals))
        return (t_floor, math.inf, -1.0,
                f"the SMA strain is not monotone in T below {t_floor:.2f} K at these stresses "
                "(ShapeMemoryAlloy.monotone_temperature_min)")  # fmt: skip

    def inverse_binding(self, output, state, dts, fixed=None):
        """Temperature inverse at tabulated stresses ``fixed`` (one per step, or constant)."""
        from .._kernels import inverse as _ki

        self.inverse_levels()
        stress = np.broadcast_to(self._fixed_stress(fixed), dts.shape)
        s_idx = self._stress_indices(np.ascontiguousarray(stress))
        data = (self.rate_table, s_idx, np.ascontiguousarray(dts, dtype=float),
                *self._flat(state.fractions), self._w)  # fmt: skip
        kc = np.empty((dts.size, 4))
        mc = np.zeros((dts.size, 4))
        for s in np.unique(stress):
            kc[stress == s] = pad_coefficients(*self._output_row(output, (s, 0.0)))[0]
        return InverseBinding(_ki.invert_sma, data, kc, mc)

    def output_coefficients(self, inputs=None):
        """Strain (3.20) in [1, int x_M+, int x_M-, int x_Mt] at the stress ``inputs[0]`` [Pa].

        The controlled input is the temperature, which enters the strain only through the
        phase fractions: M = 0.
        """
        if inputs is None:
            raise ParameterError("the SMA strain coefficients need the stress: inputs=(stress, temperature)")
        v = np.atleast_1d(as_finite_array("inputs", inputs))
        if v.size != 2:
            raise ParameterError(f"inputs must be (stress [Pa], temperature [K]), got {v.size} values")
        m = self.material
        sigma = float(v[0])
        soft = sigma * (1.0 / m.martensite_modulus - 1.0 / m.austenite_modulus)
        eps = m.transformation_strain
        k = np.array([[sigma / m.austenite_modulus * self._mass, soft + eps,
                       soft - m.compression_strain_ratio * eps, soft]])  # fmt: skip
        return k, np.zeros((1, 4))

    @staticmethod
    def _flat(f: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Flat views (x_M+, x_M-, x_Mt) of a (3, n_I, n_c) state for the kernels."""
        return f[0].reshape(-1), f[1].reshape(-1), f[2].reshape(-1)

    def _output_values(self, u, int_plus, int_minus, int_twinned):
        """Strain (3.20) with the local law below (3.18), applied stress in the elastic terms.

        Twinned martensite carries the martensite compliance and no transformation strain.
        """
        m = self.material
        sigma = u[0]
        martensite = int_plus + int_minus + int_twinned
        return (
            sigma / m.austenite_modulus * (self._mass - martensite)
            + sigma / m.martensite_modulus * martensite
            + m.transformation_strain * (int_plus - m.compression_strain_ratio * int_minus),
        )


@dataclass
class SmaThermalState(HemState):
    """:class:`HemState` plus the temperature [K] of a :class:`ThermalShapeMemoryAlloy`."""

    temperature: float = float("nan")

    def copy(self) -> SmaThermalState:
        """An independent copy."""
        base = HemState.copy(self)
        return SmaThermalState(base.fractions, base.previous, base.previous_step, self.temperature)


class ThermalShapeMemoryAlloy:
    """The SMA model with temperature as state: (stress, current) in, (strain, temperature) out.

    The phase fractions evolve as in :class:`ShapeMemoryAlloy`; the temperature follows the
    heat balance of :class:`~hemkit.params.SmaThermalParams` (convection, latent heat of the
    phase change, Joule heating by the current), implicit Euler in the convection and the
    latent heat as documented in ``hemkit._kernels.sma.evolve_sma_thermal`` (first order in
    dt): each phase step runs at the temperature after its own latent heat, so the HEM driven
    by the resulting temperature record reproduces the phase fractions. This is the plant of
    the seed's Algorithm 3 (line 12 updates the temperature) and of the SMA bender.

    Parameters
    ----------
    model : ShapeMemoryAlloy
        Material, densities, grid and rate law (its rate table, if any, is not used).
    thermal : SmaThermalParams
    dt : float, optional
        Fixed step [s] for :meth:`step`.

    Raises
    ------
    ParameterError
        If ``model`` is not a ShapeMemoryAlloy or ``thermal`` not a SmaThermalParams.

    Examples
    --------
    >>> sma = ShapeMemoryAlloy.from_preset(grid=GridParams(8, 8))
    >>> th = ThermalShapeMemoryAlloy(sma, SmaThermalParams(0.15, 60.0, 295.0))
    >>> t = np.linspace(0.0, 60.0, 121)
    >>> u = np.vstack([np.full(121, 1.5e8), np.where(t < 30, 0.6, 0.0)])  # Pa, A
    >>> resp = th.simulate(t, u, th.initial_state("martensite_plus"))
    >>> bool(resp.outputs[1].max() > 340.0)  # Joule heating above A_f
    True
    """

    input_names = ("stress", "current")
    input_units = ("Pa", "A")
    output_names = ("strain", "temperature")
    output_units = ("-", "K")
    integral_names = ShapeMemoryAlloy.integral_names

    def __init__(self, model: ShapeMemoryAlloy, thermal: SmaThermalParams, dt: float | None = None):
        from .._validate import check_positive

        check_instance("model", model, ShapeMemoryAlloy)
        check_instance("thermal", thermal, SmaThermalParams)
        self.model = model
        self.thermal = thermal
        self.dt = None if dt is None else check_positive("dt", dt)
        th = thermal
        rise = th.latent_heat_rise
        if rise is None:
            rise = model.latent_heat / (th.mass_density * th.specific_heat)
        self.latent_heat_rise = float(rise)

    @property
    def state_shape(self) -> tuple[int, ...]:
        """Shape of the phase fractions."""
        return self.model.state_shape

    def initial_state(self, kind=None, temperature: float | None = None) -> SmaThermalState:
        """Phase fractions as :meth:`ShapeMemoryAlloy.initial_state` at ``temperature`` [K].

        Default temperature: the ambient.
        """
        from .._validate import check_positive

        s = self.model.initial_state(kind)
        temp = self.thermal.ambient_temperature if temperature is None else temperature
        return SmaThermalState(s.fractions, None, 0.0, check_positive("temperature", temp))

    def _check_state(self, state) -> SmaThermalState:
        if not isinstance(state, SmaThermalState):
            raise ParameterError(
                "state must be a SmaThermalState (from ThermalShapeMemoryAlloy.initial_state), "
                f"got {type(state).__name__}"
            )
        self.model._check_state(state)
        return state

    def simulate(self, timepts, inputs, initial_state=None) -> HysteresisResponse:
        """Simulate through (stress [Pa], current [A]) samples; outputs strain and temperature [K].

        ``initial_state``: a name, fraction array or :class:`SmaThermalState` (default
        austenite at the ambient temperature).
        """
        from .._validate import as_finite_array, check_timepts

        t = check_timepts(timepts)
        u = as_finite_array("inputs", inputs)
        if u.ndim != 2 or u.shape != (2, t.size):
            raise ParameterError(f"inputs must have shape (2, {t.size}) (stress, current), got {u.shape}")
        u = np.ascontiguousarray(u)
        if isinstance(initial_state, SmaThermalState):
            state = self._check_state(initial_state).copy()
        else:
            state = self.initial_state(initial_state)
        m, th = self.model, self.thermal
        out = np.empty((3, t.size))
        temps = np.empty(t.size)
        state.temperature = _k.evolve_sma_thermal(
            t, u[0], u[1], *m._flat(state.fractions), m._ei, m._fc, m._w, m._law, *m._consts,
            th.convection_rate, th.joule_coefficient, th.ambient_temperature, self.latent_heat_rise,
            m._mass, state.temperature, out[0], out[1], out[2], temps,
        )  # fmt: skip
        strain = m._output_values(u, out[0], out[1], out[2])[0]
        return HysteresisResponse(
            timepts=t, inputs=u.copy(), outputs=np.vstack([strain, temps]), output_names=self.output_names,
            output_units=self.output_units, integrals=out, integral_names=self.integral_names,
            final_state=state, method="implicit_euler", rates=m.rates, input_names=self.input_names,
            input_units=self.input_units,
        )  # fmt: skip

    def step(self, u, state: SmaThermalState):
        """Advance one step ``dt`` to inputs ``u = (stress, current)``; return ([strain, T], state)."""
        if self.dt is None:
            raise ParameterError("step() needs a fixed time step: construct with dt=...")
        v = np.asarray(u, dtype=float)
        if v.shape != (2,):
            raise ParameterError(f"u must be (stress [Pa], current [A]), got shape {v.shape}")
        r = self.simulate([0.0, self.dt], np.repeat(v[:, None], 2, axis=1), self._check_state(state))
        return r.outputs[:, 1], r.final_state
