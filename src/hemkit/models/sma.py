"""Uniaxial shape-memory-alloy HEM: austenite and two martensite variants (seed sec. 3.4).

Phase fractions x_{M+}, x_{M-} (x_A = 1 - x_{M+} - x_{M-}, eq. 3.18) are distributed over the
interaction stress sigma_I (normal mixture) and the relative stress sigma_R (lognormal
mixture) and evolve by (3.17) with thermally activated rates derived in docs/sma-model.md.
Inputs are the stress sigma(t) [Pa] and temperature T(t) [K]; the output is the strain
(3.20) with the local constitutive law below (3.18).
"""

from __future__ import annotations

import math
import time

import numpy as np

from .._kernels import candidates as _kc
from .._kernels import sma as _k
from .._memory import aligned_empty
from .._validate import as_finite_array, check_choice
from ..exceptions import ParameterError
from ..grid import Grid
from ..params import GridParams, SmaDensityParams, SmaInputParams, SmaMaterial
from ..rates import RATE_LAWS, bind_rate_law, rate_laws_for
from ..tables import QuantizedInputs, warn_clamped_range
from .base import HemState, HysteresisModel, InverseBinding, pad_coefficients

__all__ = ["SMA_RATE_LAWS", "ShapeMemoryAlloy"]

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
        Tabulate the four rates over ``input_set`` (the 4-D arrays of Algorithm 3); inputs are
        rounded to the nearest tabulated stress and temperature (clamped outside, counted,
        warned). Steps may vary: the implicit-Euler coefficients are formed each step.
    input_set : SmaInputParams, optional
        Tabulated temperatures and stresses (needed with ``table='rates'``).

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
    integral_names = ("int_xMplus", "int_xMminus")
    n_components = 2
    _initial_states = ("austenite", "martensite_plus", "martensite_minus", "martensite_twinned")
    _methods = ("implicit_euler",)
    _grid_labels = ("sigma_I", "sigma_R")
    _preset_kind = "sma"
    _default_preset = "sma_niti_illustrative"

    def __init__(
        self,
        material: SmaMaterial,
        densities: SmaDensityParams | None = None,
        grid: GridParams | Grid | None = None,
        *,
        rates: str = "thermal",
        method: str = "implicit_euler",
        dt: float | None = None,
        table: str | None = None,
        interleave: int = 1,
        input_set: SmaInputParams | None = None,
    ):
        from .._validate import check_choice

        if not isinstance(material, SmaMaterial):
            raise ParameterError(f"material must be a SmaMaterial, got {type(material).__name__}")
        law = bind_rate_law(rates, material, "sma")
        if interleave != 1:
            raise ParameterError("interleave does not apply to the SMA model")
        self.material = material
        super().__init__(densities, GridParams(40, 40) if grid is None else grid, rates, method,
                         dt, None, 1, None)  # fmt: skip
        m = material
        self._law = law.code
        self._consts = (1.0 / m.austenite_modulus, 1.0 / m.martensite_modulus,
                        m.transformation_strain, m.reference_temperature,
                        m.stress_temperature_slope, 1.0 / m.relaxation_time, m.layer_volume)  # fmt: skip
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
        out = aligned_empty((4, s.size, t_lev.size, self._w.size))
        t0 = time.perf_counter()
        _k.build_sma_rate_table(s, t_lev, self._ei, self._fc, self._law, *self._consts, out)
        self.table_build_seconds = time.perf_counter() - t0
        self.rate_table = out
        self._stress_values = s

    @property
    def rate_table_bytes(self) -> int:
        """Bytes of the 4-D rate arrays (0 without a table)."""
        return 0 if self.rate_table is None else int(self.rate_table.nbytes)

    def monotone_temperature_min(self, stress: float) -> float:
        """Lowest temperature [K] above which no cell can form M- at constant ``stress`` [Pa].

        M- forms from A when F_{A-} = -eps_T (s (T - T0) + s_e) + q(s_e) exceeds F_c >= 0. With
        the smallest effective stress of the grid, s_e = stress + min(sigma_I), and F_c -> 0,
        no cell transforms to M- for T >= T0 + (q(s_e)/eps_T - s_e)/s. Above this bound the
        strain one step ahead is non-increasing in T (tested); below it, A -> M- competes
        with A -> M+ and the strain can rise with T, so a temperature inverse must search
        only above it (cf. Remark 6 for the 90-degree strain).
        """
        m = self.material
        s_e = float(stress) + float(self.grid.interaction_nodes.min())
        q = 0.5 * s_e * s_e * (1.0 / m.martensite_modulus - 1.0 / m.austenite_modulus)
        eps_t = m.transformation_strain
        return m.reference_temperature + (q / eps_t - s_e) / m.stress_temperature_slope

    def _check_input_values(self, u: np.ndarray) -> None:
        temp = u[1]
        bad = temp <= 0
        if bad.any():
            i = int(np.argmax(bad))
            raise ParameterError(f"temperature must be > 0 K; inputs[1, {i}] = {float(temp[i])!r}")

    def _named_state(self, name: str) -> np.ndarray:
        x = np.zeros((2, *self.grid.shape))
        if name == "martensite_plus":
            x[0] = 1.0
        elif name == "martensite_minus":
            x[1] = 1.0
        elif name == "martensite_twinned":
            x[:] = 0.5
        return x  # 'austenite': x_A = 1

    def _advance(self, timepts, inputs, state: HemState) -> np.ndarray:
        f = state.fractions
        out = np.empty((2, timepts.size))
        _k.evolve_sma(timepts, inputs[0], inputs[1], f[0].reshape(-1), f[1].reshape(-1),
                      self._ei, self._fc, self._w, self._law, *self._consts, out[0], out[1])  # fmt: skip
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
        out = np.empty((2, n))
        _k.evolve_sma_table(
            timepts, inputs[0], inputs[1], s_min, s_inv, n_s, tq.minimum, tq.inverse_step,
            tq.n_levels, self.rate_table, f[0].reshape(-1), f[1].reshape(-1), self._w, s_idx,
            t_idx, flags, out[0], out[1],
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
        out = np.empty((2, stress.size))
        f = state.fractions
        xp, xm = f[0].reshape(-1), f[1].reshape(-1)
        if self.rate_table is None:
            _kc.candidates_sma(stress, temp, dt, xp, xm, self._ei, self._fc, self._w, self._law,
                               *self._consts, out[0], out[1])  # fmt: skip
        else:
            sq, tq = self.stress_levels, self.temperature_levels
            s_min, s_inv, n_s = (sq.minimum, sq.inverse_step, sq.n_levels) if sq else (0.0, 0.0, 1)
            _kc.candidates_sma_table(stress, temp, dt, s_min, s_inv, n_s, tq.minimum, tq.inverse_step,
                                     tq.n_levels, self.rate_table, xp, xm, self._w, out[0],
                                     out[1])  # fmt: skip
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
        f = state.fractions
        data = (self.rate_table, s_idx, np.ascontiguousarray(dts, dtype=float), f[0].reshape(-1),
                f[1].reshape(-1), self._w)  # fmt: skip
        kc = np.empty((dts.size, 4))
        mc = np.zeros((dts.size, 4))
        for s in np.unique(stress):
            kc[stress == s] = pad_coefficients(*self._output_row(output, (s, 0.0)))[0]
        return InverseBinding(_ki.invert_sma, data, kc, mc)

    def output_coefficients(self, inputs=None):
        """Strain (3.20) in [1, int x_M+, int x_M-] at the stress ``inputs[0]`` [Pa].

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
        k = np.array([[sigma / m.austenite_modulus * self._mass, soft + eps, soft - eps]])
        return k, np.zeros((1, 3))

    def _output_values(self, u, int_plus, int_minus):
        """Strain (3.20) with the local law below (3.18), applied stress in the elastic terms."""
        m = self.material
        sigma = u[0]
        martensite = int_plus + int_minus
        return (
            sigma / m.austenite_modulus * (self._mass - martensite)
            + sigma / m.martensite_modulus * martensite
            + m.transformation_strain * (int_plus - int_minus),
        )
