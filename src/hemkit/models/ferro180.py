"""Ferroelectric 180-degree polarization model (seed sec. 2.1.1).

x+(t, E_I, F_c) obeys dx+/dt = -[p+(E + E_I, F_c) + p-(E + E_I, F_c)] x+ + p-(E + E_I, F_c)
(eq. 2.5) and the polarization is P = E/eta - P_R + 2 P_R int int x+ nu_I nu_c (eq. 2.7).
"""

from __future__ import annotations

import numpy as np

from .._kernels import candidates as _kc
from .._kernels import ferro180 as _k
from ..exceptions import ParameterError
from ..params import DensityParams, Ferro180Material, GridParams, InputParams  # noqa: F401 - Examples use GridParams
from ..rates import rate_law_180
from ._construct import BY_INTERACTION
from .base import HemState, HysteresisModel, InverseBinding, LinearParameter, pad_coefficients

__all__ = ["Ferroelectric180", "polarization_180"]


def polarization_180(material: Ferro180Material, field, int_xplus):
    """Eq. (2.7): P = E/eta - P_R + 2 P_R int x+ nu [C/m^2]; floats or arrays.

    Examples
    --------
    All dipoles up (int x+ nu = 1) at E = 0 gives the remanence P_R:

    >>> import hemkit as hk
    >>> material = hk.load_preset("pzt_180deg_smith2005").material
    >>> polarization_180(material, 0.0, 1.0), material.remanence_polarization
    (0.3, 0.3)
    """
    pr = material.remanence_polarization
    return field / material.inverse_susceptibility - pr + 2.0 * pr * int_xplus


class Ferroelectric180(HysteresisModel):
    """The 180-degree switching HEM: electric field in, polarization out.

    Parameters
    ----------
    material : Ferro180Material
        P_R, eta, tau and the rate-law constants.
    densities : DensityParams or None
        Coercive-field (lognormal mixture, V/m) and interaction-field (normal mixture,
        V/m) densities; may be None if ``grid`` is a ready :class:`~hemkit.grid.Grid`.
    grid : GridParams or Grid, optional
        Discretization; default ``GridParams()`` (80 x 80 composite 4-point Gauss).
    rates : {'thermal', 'activation', 'athermal'}, default 'thermal'
        Transition-rate law (eqs. 2.8, 2.12-2.13, 2.16).
    method : {'implicit_euler', 'bdf2', 'bdf2_restart', 'slow_input'}, default 'implicit_euler'
        Time integration; ``'slow_input'`` is the athermal rule (2.18) and needs
        ``rates='athermal'``.
    dt : float, optional
        Fixed step [s] used by :meth:`step` (``simulate`` takes its steps from timepts).
    table : {None, 'naive', 'shifted', 'interleaved'}, optional
        Drive the implicit-Euler update from a look-up table (:mod:`hemkit.tables`) over
        the quantized ``input_set``; needs ``dt`` and uniform steps. Inputs are rounded to
        the nearest level for the state update (the output's linear terms use the exact
        input); samples outside the range are clamped, counted and warned about.
    interleave : int, default 1
        L of the interleaved layout.
    input_set : QuantizedInputs or InputParams, optional
        Quantized input set of the table.

    Raises
    ------
    ParameterError
        If ``material`` is not a Ferro180Material, ``method='bdf2_restart'`` is combined with
        ``dt``, or ``method='slow_input'`` with rates other than ``'athermal'``; and for invalid
        densities, grids or tables.

    Examples
    --------
    >>> m = Ferroelectric180.from_preset("pzt_180deg_smith2005", grid=GridParams(8, 8))
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> resp = m.simulate(t, 2e6 * np.sin(2 * np.pi * t))
    >>> resp.outputs.shape
    (1, 101)
    """

    output_names = ("polarization",)
    output_units = ("C/m^2",)
    integral_names = ("int_xplus",)
    kind = "ferro180"
    material_type = Ferro180Material
    densities_type = DensityParams
    input_type = InputParams
    default_rates = "thermal"
    _default_preset = "pzt_180deg_smith2005"
    n_components = 1
    #: the initial states: x+ = 1, x- = 1 (implied), by E_I (see ``_construct.named_fractions``)
    _named_states = {"poled": 0, "poled_negative": None, "depoled": BY_INTERACTION}
    _initial_states = tuple(_named_states)

    @classmethod
    def linear_parameters(cls, rates=None):
        """P_R and 1/eta, each where the rate law does not contain it (eq. 2.7).

        P = E/eta - P_R + 2 P_R S: dP/dP_R = 2 S - 1 and dP/d(1/eta) = E. The thermal rates'
        gamma_2 = 1/(sqrt(2) beta eta) (eq. 2.9) contains eta; both activation-energy laws
        weigh the barrier by 2 P_R (eq. 2.12, ``rates._activation180``); the athermal rates
        contain neither (tests/test_contract.py checks this against every registered law).
        """
        rates = rates or cls.default_rates
        out = []
        if rates not in ("activation", "activation_quadratic"):
            out.append(LinearParameter("remanence_polarization", "polarization", constant=(-1.0, 2.0)))
        if rates != "thermal":
            eta = LinearParameter("inverse_susceptibility", "polarization", slope=(1.0,), reciprocal=True)
            out.append(eta)
        return tuple(out)

    def _bind(self, rates: str, interleave: int) -> None:
        self.law = rate_law_180(rates, self.material)
        self._law_params = self.law.params

    def _finish(self, rates, method, dt, table, interleave, input_set) -> None:
        if method == "bdf2_restart" and dt is not None:
            raise ParameterError(
                "method='bdf2_restart' locates switching instants between input samples and needs "
                "the previous input: it runs in simulate() only, so construct it without dt"
            )
        if method == "slow_input" and rates != "athermal":
            raise ParameterError(
                "method='slow_input' is the athermal rule (2.18); use rates='athermal' with it"
            )

    def _advance_table(self, inputs, state: HemState, levels):
        tab = self.table
        q = tab.inputs
        sums = np.empty(inputs.size)
        c = tab.coefficients
        if tab.uses_settle:  # exact: + the cells a held level leaves unchanged (hemkit.tables)
            clamped = _k.evolve180_settle(inputs, q.minimum, q.inverse_step, q.n_levels, q.rounding_code,
                                          tab.offsets, c[0], c[1], state.fractions.reshape(-1), self._w,
                                          tab.band_lo, tab.band_hi, self.grid.shape[1], levels, sums,
                                          np.zeros(1, dtype=np.int64))  # fmt: skip
            return sums[None, :], clamped
        if tab.uses_band:  # exact: the cells outside the band keep their bits (hemkit.tables)
            clamped = _k.evolve180_band(inputs, q.minimum, q.inverse_step, q.n_levels, q.rounding_code,
                                        tab.offsets, c[0], c[1], state.fractions.reshape(-1), self._w,
                                        tab.band_lo, tab.band_hi, self.grid.shape[1], levels,
                                        sums)  # fmt: skip
            return sums[None, :], clamped
        clamped = _k.evolve180_table(inputs, q.minimum, q.inverse_step, q.n_levels, q.rounding_code,
                                     tab.offsets, c[0], c[1], state.fractions.reshape(-1), self._w,
                                     levels, sums)  # fmt: skip
        return sums[None, :], clamped

    def _advance(self, timepts, inputs, state: HemState) -> np.ndarray:
        x = state.fractions.reshape(-1)  # a view: the kernel updates the state in place
        sums = np.empty(inputs.size)
        if self.method == "slow_input":
            _k.evolve180_slow(inputs, x, self._ei, self._fc, self._w, sums)
            state.previous, state.previous_step = None, 0.0
            return sums[None, :]
        if state.previous is None:
            state.previous = state.fractions.copy()
            state.previous_step = 0.0
        law = self.law
        if self.method == "bdf2_restart":
            from .._kernels.bdf2 import evolve180_bdf2_restart

            state.previous_step = evolve180_bdf2_restart(
                timepts, inputs, x, state.previous.reshape(-1), state.previous_step, self._ei, self._fc,
                self._w, law.code, self._law_params, sums, np.empty(inputs.size, dtype=np.int64),
            )  # fmt: skip
            return sums[None, :]
        state.previous_step = _k.evolve180(
            timepts, inputs, x, state.previous.reshape(-1), state.previous_step,
            self._ei, self._fc, self._w, law.code, self._law_params, self.method == "bdf2", sums,
        )  # fmt: skip
        return sums[None, :]

    def _candidate_integrals(self, candidates, state: HemState, dt: float) -> np.ndarray:
        u = candidates[0]
        out = np.empty(u.size)
        x = state.fractions.reshape(-1)
        if self.table is not None:
            self._table_dt(dt)
            tab, q = self.table, self.table.inputs
            c = tab.coefficients
            _kc.candidates180_table(u, q.minimum, q.inverse_step, q.n_levels, q.rounding_code,
                                    tab.offsets, c[0], c[1], x, self._w, out)  # fmt: skip
        elif self.method == "slow_input":
            _kc.candidates180_slow(u, x, self._ei, self._fc, self._w, out)
        else:
            prev = x if state.previous is None else state.previous.reshape(-1)
            h_prev = 0.0 if state.previous is None else state.previous_step
            law = self.law
            if self.method == "bdf2_restart":
                raise ParameterError(
                    "method='bdf2_restart' locates switching instants between input samples and "
                    "needs the previous input: it runs in simulate() only"
                )
            _kc.candidates180(u, dt, h_prev, x, prev, self._ei, self._fc, self._w, law.code,
                              self._law_params, self.method == "bdf2", out)  # fmt: skip
        return out[None, :]

    table_planes = 2

    def fill_table(self, rows, dt, out):
        """Planes (g, d) of x_new = g x + d at effective fields ``rows`` [V/m] (eq. 2.36)."""
        _k.build_table180(rows, self._fc, self.law.code, self._law_params, dt, out[0], out[1])

    def table_stepper(self, state):
        """One compiled call per step: ``advance(u, count) -> (clamped, P)``."""
        if self.table is None:
            return super().table_stepper(state)
        q, tab = self.table.inputs, self.table
        args = (q.minimum, q.inverse_step, q.n_levels, q.rounding_code, tab.offsets, tab.coefficients[0],
                tab.coefficients[1], state.fractions.reshape(-1), self._w)  # fmt: skip
        kernel = _k.stream_step180
        pr = self.material.remanence_polarization
        eta = self.material.inverse_susceptibility

        def advance(u, count):
            s, clamped = kernel(u, *args, count)
            return clamped, u / eta - pr + 2.0 * pr * s  # eq. (2.7), as polarization_180

        return advance

    def inverse_binding(self, output, state, dts, fixed=None):
        """Table-driven inverse: evaluate/commit the 180-degree table blocks (``_kernels.inverse``)."""
        from .._kernels import inverse as _ki

        self.inverse_levels()
        self._check_uniform(dts)
        c = self.table.coefficients
        data = (self.table.offsets, c[0], c[1], state.fractions.reshape(-1), self._w)
        kc, mc = pad_coefficients(*self._output_row(output))
        if self.table.uses_band:  # + band rows and the running sum (S, N_c)
            tab = self.table
            running = np.array([_k.weighted_sum(self._w, data[3]), float(self.grid.shape[1])])
            return InverseBinding(_ki.invert180_band, (*data, tab.band_lo, tab.band_hi, running), kc, mc)
        return InverseBinding(_ki.invert180, data, kc, mc)

    def output_coefficients(self, inputs=None):
        """P = -P_R + 2 P_R S + E (1/eta) (eq. 2.7): K = [[-P_R, 2 P_R]], M = [[1/eta, 0]]."""
        m = self.material
        pr = m.remanence_polarization
        return np.array([[-pr, 2.0 * pr]]), np.array([[1.0 / m.inverse_susceptibility, 0.0]])

    def _output_values(self, u, int_xplus):
        return (polarization_180(self.material, u, int_xplus),)
