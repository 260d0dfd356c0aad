"""Ferroelectric 90-degree polarization-and-strain model (seed sec. 2.1.2).

State (x+, x-) with x90 = 1 - x+ - x-; only 90-degree switching. Outputs
P = chi E + (d sigma0 + P_R) int (x+ - x-) nu (eq. 2.26) and
eps = s_E sigma0 + eps90_R + d E int (x+ - x-) nu + eps_Delta_R int (x+ + x-) nu (eq. 2.27).
"""

from __future__ import annotations

import math

import numpy as np

from .._kernels import candidates as _kc
from .._kernels import ferro90 as _k
from ..exceptions import ParameterError
from ..grid import Grid
from ..params import DensityParams, Ferro90Material, GridParams
from ..rates import rate_law_90
from .base import HemState, HysteresisModel, InverseBinding, pad_coefficients

__all__ = ["Ferroelectric90"]


class Ferroelectric90(HysteresisModel):
    """The 90-degree switching HEM: electric field in, polarization and strain out.

    The stress is the constant prestress ``material.prestress`` (the seed's single-input
    use of the model, sec. 2.1.2 Remark).

    Parameters
    ----------
    material : Ferro90Material
    densities : DensityParams or None
        Critical driving force density (lognormal mixture, J/m^3) and interaction-field
        density (normal mixture, V/m); may be None if ``grid`` is a ready Grid.
    grid : GridParams or Grid, optional
        Default ``GridParams()`` (80 x 80 composite 4-point Gauss).
    rates : {'activation', 'athermal'}, default 'activation'
        Eq. (2.30) or (2.32).
    method : {'implicit_euler', 'bdf2'}, default 'implicit_euler'
    dt : float, optional
        Fixed step [s] used by :meth:`step`.
    table, interleave, input_set : optional
        Look-up-table evaluation, as for :class:`Ferroelectric180`.

    Examples
    --------
    >>> m = Ferroelectric90.from_preset(grid=GridParams(8, 8))
    >>> t = np.linspace(0.0, 0.5, 51)
    >>> resp = m.simulate(t, 1e6 * (1 - np.cos(4 * np.pi * t)))
    >>> resp.output_names
    ('polarization', 'strain')
    """

    output_names = ("polarization", "strain")
    output_units = ("C/m^2", "-")
    integral_names = ("int_xplus_minus_xminus", "int_xplus_plus_xminus")
    _preset_kind = "ferro90"
    _default_preset = "pzt_90deg_smith2005"
    n_components = 2
    _initial_states = ("poled", "poled_negative", "depoled", "ninety")
    _methods = ("implicit_euler", "bdf2")

    def __init__(
        self,
        material: Ferro90Material,
        densities: DensityParams | None = None,
        grid: GridParams | Grid | None = None,
        *,
        rates: str = "activation",
        method: str = "implicit_euler",
        dt: float | None = None,
        table: str | None = None,
        interleave: int = 1,
        input_set=None,
    ):
        if not isinstance(material, Ferro90Material):
            raise ParameterError(f"material must be a Ferro90Material, got {type(material).__name__}")
        self.material = material
        self.law = rate_law_90(rates, material)
        self._law_params = self.law.params
        # eps_Delta_R sigma0 [J/m^3], the stress part of the driving forces (2.28)-(2.29)
        self._prestress_force = material.remanence_strain_delta * material.prestress
        super().__init__(densities, grid, rates, method, dt, table, interleave, input_set)

    def _named_state(self, name: str) -> np.ndarray:
        x = np.zeros((2, *self.grid.shape))
        if name == "poled":
            x[0] = 1.0
        elif name == "poled_negative":
            x[1] = 1.0
        elif name == "depoled":
            ei = self.grid.interaction_nodes
            x[0] = np.where(ei > 0, 1.0, np.where(ei < 0, 0.0, 0.5))[:, None]
            x[1] = np.where(ei < 0, 1.0, np.where(ei > 0, 0.0, 0.5))[:, None]
        return x  # 'ninety': all zero, x90 = 1

    def _advance_table(self, inputs, state: HemState, levels):
        tab = self.table
        q = tab.inputs
        f = state.fractions
        out = np.empty((2, inputs.size))
        clamped = _k.evolve90_table(inputs, q.minimum, q.inverse_step, q.n_levels, tab.offsets,
                                    tab.coefficients, f[0].reshape(-1), f[1].reshape(-1), self._w,
                                    levels, out[0], out[1])  # fmt: skip
        return out, clamped

    def _advance(self, timepts, inputs, state: HemState) -> np.ndarray:
        if state.previous is None:
            state.previous = state.fractions.copy()
            state.previous_step = 0.0
        f, p = state.fractions, state.previous
        out = np.empty((2, inputs.size))
        law = self.law
        state.previous_step = _k.evolve90(
            timepts, inputs, f[0].reshape(-1), f[1].reshape(-1),
            p[0].reshape(-1), p[1].reshape(-1), state.previous_step,
            self._ei, self._fc, self._w, law.code, self._law_params, self._prestress_force,
            self.method == "bdf2", out[0], out[1],
        )  # fmt: skip
        return out

    def _component_integrands(self, f: np.ndarray) -> np.ndarray:
        return np.stack([f[0] - f[1], f[0] + f[1]])

    def _candidate_integrals(self, candidates, state: HemState, dt: float) -> np.ndarray:
        u = candidates[0]
        out = np.empty((2, u.size))
        f = state.fractions
        xp, xm = f[0].reshape(-1), f[1].reshape(-1)
        if self.table is not None:
            self._table_dt(dt)
            tab, q = self.table, self.table.inputs
            _kc.candidates90_table(u, q.minimum, q.inverse_step, q.n_levels, tab.offsets,
                                   tab.coefficients, xp, xm, self._w, out[0], out[1])  # fmt: skip
        else:
            p = f if state.previous is None else state.previous
            h_prev = 0.0 if state.previous is None else state.previous_step
            law = self.law
            _kc.candidates90(u, dt, h_prev, xp, xm, p[0].reshape(-1), p[1].reshape(-1), self._ei,
                             self._fc, self._w, law.code, self._law_params, self._prestress_force,
                             self.method == "bdf2", out[0], out[1])  # fmt: skip
        return out

    table_planes = 6

    def fill_table(self, rows, dt, out):
        """Planes (n00, n01, n10, n11, d0, d1) of X_new = N X + d at effective fields ``rows``."""
        _k.build_table90(rows, self._fc, self.law.code, self._law_params, self._prestress_force, dt, out)

    def table_stepper(self, state):
        """One compiled call per step: ``advance(u, count) -> (clamped, (P, strain))``."""
        if self.table is None:
            return super().table_stepper(state)
        q, tab = self.table.inputs, self.table
        f = state.fractions
        args = (q.minimum, q.inverse_step, q.n_levels, tab.offsets, tab.coefficients, f[0].reshape(-1),
                f[1].reshape(-1), self._w)  # fmt: skip
        kernel = _k.stream_step90
        m = self.material
        chi, q, d, e_delta = (m.susceptibility, m.field_coupling, m.piezoelectric_constant,
                              m.remanence_strain_delta)  # fmt: skip
        e0 = m.elastic_compliance * m.prestress + m.remanence_strain_90

        def advance(u, count):
            sd, st, clamped = kernel(u, *args, count)
            return clamped, (chi * u + q * sd, e0 + d * u * sd + e_delta * st)  # (2.26), (2.27)

        return advance

    def monotone_range(self, output, fixed=None):
        """The strain is monotone in E only for E >= 0 (seed Remark 6); P everywhere."""
        lo, hi, direction, reason = super().monotone_range(output, fixed)
        if output == "strain":
            return 0.0, math.inf, 1.0, "the 90-degree strain is not monotone in E for E < 0 (seed Remark 6)"
        return lo, hi, direction, reason

    def inverse_binding(self, output, state, dts, fixed=None):
        """Table-driven inverse over the six 90-degree coefficient planes."""
        from .._kernels import inverse as _ki

        self.inverse_levels()
        self._check_uniform(dts)
        f = state.fractions
        planes = tuple(self.table.coefficients[i] for i in range(6))
        data = (self.table.offsets, *planes, f[0].reshape(-1), f[1].reshape(-1), self._w)
        kc, mc = pad_coefficients(*self._output_row(output))
        return InverseBinding(_ki.invert90, data, kc, mc)

    def output_coefficients(self, inputs=None):
        """Rows P (2.26) and strain (2.27) in [1, int (x+ - x-), int (x+ + x-)] and E."""
        m = self.material
        k = np.array([[0.0, m.field_coupling, 0.0],
                      [m.elastic_compliance * m.prestress + m.remanence_strain_90, 0.0,
                       m.remanence_strain_delta]])  # fmt: skip
        mm = np.array([[m.susceptibility, 0.0, 0.0], [0.0, m.piezoelectric_constant, 0.0]])
        return k, mm

    def _output_values(self, u, int_diff, int_total):
        """(P, strain) by eqs. (2.26)-(2.27) from int (x+ - x-) nu and int (x+ + x-) nu."""
        m = self.material
        pol = m.susceptibility * u + m.field_coupling * int_diff
        strain = (
            m.elastic_compliance * m.prestress
            + m.remanence_strain_90
            + m.piezoelectric_constant * u * int_diff
            + m.remanence_strain_delta * int_total
        )
        return pol, strain
