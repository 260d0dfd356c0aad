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
from .._memory import aligned_copy
from .._validate import as_finite_array, check_choice
from ..exceptions import ParameterError
from ..params import DensityParams, Ferro90Material, GridParams, InputParams  # noqa: F401 - Examples use GridParams
from ..rates import rate_law_90
from ._construct import BY_INTERACTION
from .base import HemState, HysteresisModel, InverseBinding, LinearParameter, pad_coefficients

__all__ = ["STRAIN_OUTPUTS", "Ferroelectric90"]

#: The 90-degree strain outputs by name (see :class:`Ferroelectric90`, Notes).
STRAIN_OUTPUTS = {
    "macroscopic": "eq. (2.27): d E int (x+ - x-) nu, the macroscopic field (default)",
    "mesoscopic": "eq. (2.25): d int (E + E_I)(x+ - x-) nu, each cell's effective field",
    "hemtool": "hemtool's table path: d int (u_l + E_I)(x+ - x-) nu at the quantized level u_l",
}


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
    strain : {'macroscopic', 'mesoscopic', 'hemtool'}, default 'macroscopic'
        Which strain output (see Notes).

    Raises
    ------
    ParameterError
        If ``material`` is not a Ferro90Material; and for invalid densities, grids or tables.

    Notes
    -----
    Strain outputs. The local strain of a cell with effective field E_e = E + E_I is
    eps = s_E sigma0 + eps90_R + d E_e (x+ - x-) + eps_Delta_R (x+ + x-) (the local
    constitutive law behind (2.25)); its mesoscopic average over the densities is

    * ``'mesoscopic'`` (2.25): s_E sigma0 + eps90_R + d int (E + E_I)(x+ - x-) nu
      + eps_Delta_R int (x+ + x-) nu, which adds the integral S3 = int E_I (x+ - x-) nu to the
      macroscopic form;
    * ``'macroscopic'`` (2.27, default): the same with the macroscopic field E in place of
      E + E_I, i.e. without d S3. Chapter 4's bounds use this form. The two differ by
      d int E_I (x+ - x-) nu, about 10% of the strain for the PZT preset after a depoled start;
    * ``'hemtool'``: the mesoscopic strain at the field the state update of a table-driven
      model sees, the quantized level u_l plus E_I: ... + d u_l S1 + d S3. It reproduces
      hemtool's table path to rounding; without a table it equals ``'mesoscopic'``.

    The polarization (2.26) uses the exact input in every variant. With ``'hemtool'`` and a
    table the strain depends on E only through its level, so the inverse has no exact
    correction inside a cell for it; with ``'mesoscopic'`` the correction solves
    A + B E = target with B = d S1 as for (2.27).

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
    _ei_integral = "int_EI_xplus_minus_xminus"
    _extra_keywords = (("strain", "macroscopic", "str"),)
    kind = "ferro90"
    material_type = Ferro90Material
    densities_type = DensityParams
    input_type = InputParams
    default_rates = "activation"
    _default_preset = "pzt_90deg_smith2005"
    n_components = 2

    @classmethod
    def linear_parameters(cls, rates=None):
        """chi_sigma: P = chi E + (d sigma0 + P_R) S1 (eq. 2.26), dP/dchi = E; no rate law uses chi."""
        return (LinearParameter("susceptibility", "polarization", slope=(1.0,)),)

    #: the initial states: x+ = 1, x- = 1, by E_I, x90 = 1 (implied; ``_construct.named_fractions``)
    _named_states = {"poled": 0, "poled_negative": 1, "depoled": BY_INTERACTION, "ninety": None}
    _initial_states = tuple(_named_states)
    _methods = ("implicit_euler", "bdf2")

    def _bind(self, rates: str, interleave: int, strain: str) -> None:
        self.strain_output = check_choice("strain", strain, STRAIN_OUTPUTS)
        self._with_ei = strain != "macroscopic"
        if self._with_ei:  # the variants integrate E_I (x+ - x-) too
            self.integral_names = (*type(self).integral_names, self._ei_integral)
        material = self.material
        self.law = rate_law_90(rates, material)
        self._law_params = self.law.params
        # eps_Delta_R sigma0 [J/m^3], the stress part of the driving forces (2.28)-(2.29)
        self._prestress_force = material.remanence_strain_delta * material.prestress

    def _finish(self, rates, method, dt, table, interleave, input_set, strain: str) -> None:
        self._options["strain"] = strain

    def _set_grid(self, grid) -> None:
        super()._set_grid(grid)
        ei = np.repeat(np.asarray(grid.interaction_nodes, dtype=float), grid.shape[1])
        self._w_ei = aligned_copy(self._w * ei)  # w E_I per cell, for S3 = int E_I (x+ - x-)

    def _advance_table(self, inputs, state: HemState, levels):
        tab = self.table
        q = tab.inputs
        f = state.fractions
        out = np.zeros((3, inputs.size))
        clamped = _k.evolve90_table(inputs, q.minimum, q.inverse_step, q.n_levels, q.rounding_code,
                                    tab.offsets, tab.coefficients, f[0].reshape(-1), f[1].reshape(-1),
                                    self._w, self._w_ei, self._with_ei, levels, out[0], out[1],
                                    out[2])  # fmt: skip
        return out[: len(self.integral_names)], clamped

    def _advance(self, timepts, inputs, state: HemState) -> np.ndarray:
        if state.previous is None:
            state.previous = state.fractions.copy()
            state.previous_step = 0.0
        f, p = state.fractions, state.previous
        out = np.empty((3, inputs.size))
        law = self.law
        state.previous_step = _k.evolve90(
            timepts, inputs, f[0].reshape(-1), f[1].reshape(-1),
            p[0].reshape(-1), p[1].reshape(-1), state.previous_step,
            self._ei, self._fc, self._w, self._w_ei, law.code, self._law_params, self._prestress_force,
            self.method == "bdf2", out[0], out[1], out[2],
        )  # fmt: skip
        return out[: len(self.integral_names)]

    def _component_integrands(self, f: np.ndarray) -> np.ndarray:
        diff = f[0] - f[1]
        rows = [diff, f[0] + f[1]]
        if self._with_ei:
            rows.append(self.grid.interaction_nodes[:, None] * diff)
        return np.stack(rows)

    def _candidate_integrals(self, candidates, state: HemState, dt: float) -> np.ndarray:
        u = candidates[0]
        out = np.empty((3, u.size))
        f = state.fractions
        xp, xm = f[0].reshape(-1), f[1].reshape(-1)
        if self.table is not None:
            self._table_dt(dt)
            tab, q = self.table, self.table.inputs
            _kc.candidates90_table(u, q.minimum, q.inverse_step, q.n_levels, q.rounding_code, tab.offsets,
                                   tab.coefficients, xp, xm, self._w, self._w_ei, out[0], out[1],
                                   out[2])  # fmt: skip
        else:
            p = f if state.previous is None else state.previous
            h_prev = 0.0 if state.previous is None else state.previous_step
            _kc.candidates90(u, dt, h_prev, xp, xm, p[0].reshape(-1), p[1].reshape(-1), self._ei, self._fc,
                             self._w, self._w_ei, self.law.code, self._law_params, self._prestress_force,
                             self.method == "bdf2", out[0], out[1], out[2])  # fmt: skip
        return out[: len(self.integral_names)]

    @property
    def _strain_uses_level(self) -> bool:
        """Hemtool's table path: the strain sees the quantized level, not the exact field."""
        return self.strain_output == "hemtool" and self.table is not None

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
        args = (q.minimum, q.inverse_step, q.n_levels, q.rounding_code, tab.offsets, tab.coefficients,
                f[0].reshape(-1), f[1].reshape(-1), self._w, self._w_ei, self._with_ei)  # fmt: skip
        kernel = _k.stream_step90
        m = self.material
        chi, qf, d, e_delta = (m.susceptibility, m.field_coupling, m.piezoelectric_constant,
                               m.remanence_strain_delta)  # fmt: skip
        e0 = m.elastic_compliance * m.prestress + m.remanence_strain_90
        levels = q.levels.tolist() if self._strain_uses_level else None

        def advance(u, count):
            sd, st, se, lev, clamped = kernel(u, *args, count)
            ue = u if levels is None else levels[lev]
            # as _output_values: (2.26) and the strain variant (se = 0 for (2.27))
            return clamped, (chi * u + qf * sd, e0 + d * ue * sd + e_delta * st + d * se)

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
        k, m = self._coefficients()
        i = self.output_names.index(output)
        kc, mc = pad_coefficients(k[i : i + 1], m[i : i + 1])
        if not self._with_ei:
            return InverseBinding(_ki.invert90, data, kc, mc)
        quantized = output == "strain" and self._strain_uses_level
        return InverseBinding(_ki.invert90_ei, (*data, self._w_ei), kc, mc, quantized)

    def _coefficients(self):
        """(K, M) in [1, S1, S2(, S3)] with the strain's u taken as the exact input."""
        m = self.material
        e0 = m.elastic_compliance * m.prestress + m.remanence_strain_90
        k = [[0.0, m.field_coupling, 0.0], [e0, 0.0, m.remanence_strain_delta]]
        mm = [[m.susceptibility, 0.0, 0.0], [0.0, m.piezoelectric_constant, 0.0]]
        if self._with_ei:  # mesoscopic strain: + d S3
            k[0].append(0.0)
            k[1].append(m.piezoelectric_constant)
            mm[0].append(0.0)
            mm[1].append(0.0)
        return np.array(k), np.array(mm)

    def output_coefficients(self, inputs=None):
        """Rows P (2.26) and strain (2.27, or the variant) in [1, S1, S2(, S3)] and E.

        With ``strain='hemtool'`` on a table-driven model the strain's d u S1 term uses the
        quantized level of ``inputs[0]`` (required): it is folded into K and M's strain row is 0.
        """
        k, mm = self._coefficients()
        if self._strain_uses_level:
            if inputs is None:
                raise ParameterError(
                    "strain='hemtool' on a table model: the strain coefficients depend on the input's "
                    "level; pass inputs=(E,)"
                )
            u = float(np.atleast_1d(as_finite_array("inputs", inputs))[0])
            q = self.table.inputs
            u_l = float(q.levels[q.quantize([u])[0][0]])
            k[1, 1] += mm[1, 1] * u_l
            mm[1] = 0.0
        return k, mm

    def affine_output(self, state, inputs=None):
        """(A, B) with outputs = A + B E; see :meth:`output_coefficients` for ``strain='hemtool'``."""
        return super().affine_output(state, inputs)

    def _outputs(self, inputs, integrals, quantized=None):
        u_strain = inputs
        if self._strain_uses_level and quantized is not None:
            u_strain = quantized[0]
        return np.vstack(self._output_values(inputs, *integrals, strain_input=u_strain))

    def _output_values(self, u, int_diff, int_total, int_ei=None, strain_input=None):
        """(P, strain) by eqs. (2.26) and (2.27), or the strain variant with int E_I (x+ - x-) nu."""
        m = self.material
        ue = u if strain_input is None else strain_input
        pol = m.susceptibility * u + m.field_coupling * int_diff
        strain = (
            m.elastic_compliance * m.prestress
            + m.remanence_strain_90
            + m.piezoelectric_constant * ue * int_diff
            + m.remanence_strain_delta * int_total
        )
        if int_ei is not None:
            strain = strain + m.piezoelectric_constant * int_ei
        return pol, strain
