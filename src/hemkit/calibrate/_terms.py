"""The linear terms of a calibration problem: nuisance terms, output amplitudes, mixture weights.

:class:`LinearTerms` is a mixin of :class:`~hemkit.calibrate.problem.FitProblem` (split out of
``problem.py`` to keep modules short): it builds the fitted parameter lists (``nonlinear``,
``linear``, ``terms``, ``specs``) and the design columns of the offset, drift and leakage terms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import ParameterError
from .params import WEIGHT_FIELDS, FitParameter, preset_value


@dataclass(frozen=True)
class LinearTerm:
    """A linear coefficient: what it is, where its column lives, how it maps to a parameter."""

    name: str
    kind: str  # offset | drift | leakage | amplitude | inverse_amplitude | weight
    record: int = -1  # -1: all records
    row: int = -1  # output row within the record (-1: by output name)
    output: str = ""
    field: str = ""  # weight vector name for kind == 'weight'
    index: int = 0  # component index for kind == 'weight'


class LinearTerms:
    """Fitted-parameter lists and the linear terms' design columns (a FitProblem mixin)."""

    def _build_terms(self, fit, bounds, linear) -> None:
        p = self.preset
        weights = [n for n in fit if n in WEIGHT_FIELDS]
        if len(weights) > 1:
            raise ParameterError(f"fit one mixture-weight vector at a time, got {weights}")
        amp_ok = linear and not weights
        # output amplitudes the rates do not contain, from the model (eq. 2.7, eq. 2.26)
        self.linear_params = {lp.name: lp for lp in self.cls.linear_parameters(self.rates)}
        self.nonlinear: list[FitParameter] = []
        self.linear: list[FitParameter] = []
        self.terms: list[LinearTerm] = []
        for n in fit:
            if n in WEIGHT_FIELDS:
                w = np.asarray(preset_value(p, n), dtype=float)
                w = w / w.sum()
                w = np.clip(w, 1e-6, 1 - 1e-6)
                for k in range(w.size - 1):  # the last weight is 1 - sum of the others
                    self.linear.append(FitParameter(f"{n}[{k}]", float(w[k]), 0.0, 1.0, "linear", 0.1))
                    self.terms.append(LinearTerm(f"{n}[{k}]", "weight", field=n, index=k))
                continue
            spec = FitParameter.default(n, preset_value(p, n), bounds.get(n))
            lp = self.linear_params.get(n)
            if amp_ok and lp is not None:
                self.linear.append(spec)
                kind = "inverse_amplitude" if lp.reciprocal else "amplitude"
                self.terms.append(LinearTerm(n, kind, output=lp.output))
            else:
                self.nonlinear.append(spec)
        for i, r in enumerate(self.records):
            nz = r.nuisance
            if nz.field_shift:
                span = float(np.ptp(r.inputs[0]))
                self.nonlinear.append(
                    FitParameter(
                        f"field_shift[{r.name}]", 0.0, -0.5 * span, 0.5 * span, "linear", 0.05 * span
                    )
                )
            for j, out in enumerate(r.output_names):
                s = float(np.std(r.outputs[j])) or 1.0
                if nz.offset:
                    self._add_lin(f"offset[{r.name}:{out}]", "offset", i, j, out, s)
                if nz.drift:
                    dur = float(np.ptp(r.time_base(self.nominal_rate))) or 1.0
                    self._add_lin(f"drift[{r.name}:{out}]", "drift", i, j, out, s / dur)
                if nz.leakage and out == "polarization":
                    t = r.time_base(self.nominal_rate)
                    q = float(np.abs(_cumtrapz(r.inputs[0], t)).max()) or 1.0
                    # a conductivity is >= 0 (J = g E): a negative g is the fit trading
                    # hysteresis for an unphysical gain, not a leakage (issue 29, item 5)
                    self._add_lin(f"leakage[{r.name}]", "leakage", i, j, out, s / q, lower=0.0)
        self.weight_field = weights[0] if weights else None
        self.specs = self.nonlinear + self.linear
        names = [s.name for s in self.specs]
        if len(set(names)) != len(names):
            raise ParameterError(f"record names must be distinct (parameter names {names})")

    def _add_lin(self, name, kind, record, row, output, scale, lower=-np.inf) -> None:
        spec = FitParameter(name, 0.0, -np.inf, np.inf, "linear", scale)
        if lower > -np.inf:  # linear terms may start on a bound: the bounded linear solve
            object.__setattr__(spec, "lower", float(lower))  # (BVLS) never needs an interior start
        self.linear.append(spec)
        self.terms.append(LinearTerm(name, kind, record, row, output))

    def unit_of(self, name: str) -> str:
        """SI unit of a fitted scalar (nuisance units follow the time base: per second or per sample)."""
        base, _, rest = name.partition("[")
        out_units = dict(zip(self.cls.output_names, self.cls.output_units, strict=True))
        timed = all(r.timepts is not None for r in self.records) or self.nominal_rate is not None
        per = "s" if timed else "sample"
        if base == "offset":
            return out_units.get(rest.rstrip("]").split(":")[-1], "")
        if base == "drift":
            return f"{out_units.get(rest.rstrip(']').split(':')[-1], '')}/{per}"
        if base == "leakage":
            return "S/m" if timed else "S/m x s/sample (no time base)"
        if base == "field_shift":
            return "V/m"
        return _PARAMETER_UNITS.get(base, "")

    def _nuisance_columns(self, i: int, j: int) -> np.ndarray:
        """Design columns of the offset, drift and leakage terms of record i, row j (cached)."""
        cache = self.__dict__.setdefault("_nuisance_cols", {})
        d = cache.get((i, j))
        if d is None:
            r = self.records[i]
            t = r.time_base(self.nominal_rate)
            d = np.zeros((r.n_times, len(self.linear)))
            for c, term in enumerate(self.terms):
                if term.record == i and term.row == j:
                    if term.kind == "offset":
                        d[:, c] = 1.0
                    elif term.kind == "drift":
                        d[:, c] = t - t[0]
                    elif term.kind == "leakage":
                        d[:, c] = _cumtrapz(r.inputs[0], t)
            cache[(i, j)] = d
        return d

    @staticmethod
    def _coefficient(term: LinearTerm, value):
        """Physical value -> linear coefficient (1/eta for the inverse susceptibility)."""
        return 1.0 / value if term.kind == "inverse_amplitude" else value

    @staticmethod
    def _value(term: LinearTerm, coefficient):
        return 1.0 / coefficient if term.kind == "inverse_amplitude" else coefficient


#: units of the common fitted parameters (the dataclass docstrings give all of them)
_PARAMETER_UNITS = {
    "remanence_polarization": "C/m^2",
    "inverse_susceptibility": "m/F",
    "coercive_mean": "V/m",
    "coercive_log_std": "-",
    "interaction_std": "V/m",
    "relaxation_time": "s",
    "thermal_beta": "C/m^2",
    "susceptibility": "F/m",
}


def _cumtrapz(u, t) -> np.ndarray:
    """int_{t_0}^{t} u dt' by the trapezoid rule, starting at 0."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (u[1:] + u[:-1]) * np.diff(t))])
