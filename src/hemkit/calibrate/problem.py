"""The calibration problem: records + preset + fitted names -> residuals in scaled variables.

Parameters split in two sets (variable projection, Golub and Pereyra):

- nonlinear ones change the cell evolution and need a simulation (tau, beta, F̄_c, sigma_c,
  sigma_I, a field shift, ...);
- linear ones enter the outputs linearly for a fixed simulation: the nuisance offset, drift
  and leakage, the mixture weights (the outputs are integrals against the density, so they
  are affine combinations of the per-component outputs when the weights sum to 1), and
  output amplitudes that the rates do not see -- P_R in the 180-degree model with thermal or
  athermal rates (P = E/eta + P_R (2 int x+ nu - 1), eq. 2.7), 1/eta with athermal or
  activation rates (the thermal rates' gamma_2 contains eta), chi_sigma in the 90-degree model
  (eq. 2.26).

For fixed nonlinear parameters the model is ``y = base + D c`` with coefficients c and a
design matrix D built from one simulation (per mixture component when weights are fitted).
"""

from __future__ import annotations

import copy
import dataclasses
import threading

import numpy as np

from .._validate import reject_unknown
from ..exceptions import ParameterError
from ..params import GridParams, Preset, load_preset
from ._checks import FIELD_RATIO, POLARIZATION_RATIO, RecordChecks  # noqa: F401 - re-exported
from ._histories import STATE_BYTES, StoredHistories  # noqa: F401 - re-exported
from ._terms import LinearTerm, LinearTerms  # noqa: F401 - re-exported
from .data import Record
from .params import apply_values, model_parameter_names

__all__ = ["FitProblem", "model_class"]


def model_class(kind: str):
    """The model class of a preset kind (the model registry's)."""
    from ..models.registry import model_class as registered

    return registered(kind)


class FitProblem(RecordChecks, LinearTerms, StoredHistories):
    """Records, a preset and the fitted parameter names, with residuals in scaled variables.

    Parameters
    ----------
    records : Record or sequence of Record
        Measured data, fitted jointly (each record's own nuisance terms).
    preset : str or Preset
        Start values and all fixed parameters (a shipped name or TOML path).
    fit : sequence of str
        Model parameters to fit (see :func:`~hemkit.calibrate.params.model_parameter_names`).
    bounds : dict, optional
        ``{name: (lower, upper)}`` in physical units; default a factor 10 around the start
        for positive parameters.
    start : dict, optional
        ``{name: value}`` start values overriding the preset.
    grid : GridParams or int, optional
        Grid (an int N means N x N); default the preset's.
    rates, method : str, optional
        Model options (default: the preset's rates, implicit Euler; records without a time
        base and no ``nominal_rate`` need ``rates='athermal', method='slow_input'``).
    nominal_rate : float, optional
        Sweep rate |du/dt| [input unit / s] assumed for records without a time base.
    check_range : bool or 'auto', default 'auto'
        ``True``: reject inputs outside the preset's ``[input]`` range (the range the model
        and its tables were set up for); ``'auto'``: widen that range to the data
        (``range_widened``; the fitted preset keeps it); ``False``: no check. Whatever the
        choice, records whose magnitudes are far from the model's own scales (|E| against
        the start coercive field, |P| against the start P_R) raise a HemkitWarning naming
        the likely unit slip (``unit_warnings``).
    range_margin : float, None or "auto", default 1.5
        Fix the grid's truncation ranges during the fit at ``range_margin`` times the default
        ranges of the start densities (unless the grid sets them). With fixed nodes the
        outputs are smooth in the density parameters, which then only change the weights;
        with moving nodes (None) the athermal and slow-input models are piecewise constant
        in F̄_c and sigma_I (the nodes scale with them and the density weights do not change),
        so finite-difference gradients vanish. The fitted preset keeps the fixed ranges.
        Fixed nodes make the fitted model a different quadrature of the density than
        ``simulate`` on the same ``grid`` (on a 16 x 16 grid the difference biased
        sigma_c by 26 % in a self-fit against data simulated on the preset's moving nodes;
        use a finer grid or None for such comparisons). ``"auto"`` fixes them (at 1.5)
        only where moving nodes make the objective piecewise constant: athermal rates or the
        slow-input rule.
    linear : bool, default True
        Solve output amplitudes (P_R, 1/eta, chi_sigma) in the linear inner problem where
        the rates do not depend on them.

    Raises
    ------
    ParameterError
        If ``records`` is empty or not Records; nothing is fitted (no parameter, no nuisance
        term); ``bounds``/``start`` name a parameter that is not fitted; a fitted name is not
        a parameter of the preset's model; ``check_range`` or ``range_margin`` is not one of
        its allowed values; a record's inputs or outputs do not fit the model (number of
        input rows, output names, no time base without ``nominal_rate`` or the slow-input
        rule, leakage without a measured polarization, leakage or field shift on a
        non-ferroelectric record, inputs outside the model's range with
        ``check_range=True``); two records share a name; more than one mixture-weight vector
        is fitted; or the records hold no more measured values than fitted parameters.
    """

    def __init__(
        self,
        records,
        preset,
        fit,
        *,
        bounds=None,
        start=None,
        grid=None,
        rates=None,
        method=None,
        nominal_rate=None,
        check_range: bool | str = "auto",
        range_margin: float | str | None = 1.5,
        linear: bool = True,
    ):
        self.records = (records,) if isinstance(records, Record) else tuple(records)
        if not self.records or not all(isinstance(r, Record) for r in self.records):
            raise ParameterError("records must be a Record or a non-empty sequence of Record")
        self.preset = preset if isinstance(preset, Preset) else load_preset(preset)
        self.cls = model_class(self.preset.kind)
        if isinstance(grid, int):
            grid = GridParams(grid, grid)
        self.grid = grid if grid is not None else self.preset.grid
        self.rates = rates or self.preset.rates or self.cls.default_rates
        self.method = method or "implicit_euler"
        self.nominal_rate = nominal_rate
        if isinstance(fit, str):
            fit = [n.strip() for n in fit.split(",") if n.strip()]
        fit = list(dict.fromkeys(fit))
        if not fit and not any(r.nuisance.names for r in self.records):
            raise ParameterError("nothing to fit: name at least one parameter or nuisance term")
        bounds = dict(bounds or {})
        start = dict(start or {})
        valid = model_parameter_names(self.preset)
        for n in list(bounds) + list(start):
            if n not in fit:
                raise ParameterError(
                    f"bounds/start given for {n!r}, which is not fitted (fit: {', '.join(fit)})"
                )
        for n in fit:
            if n not in valid:
                raise ParameterError(
                    f"the {self.preset.kind} model has no parameter {n!r}; valid names: {', '.join(valid)}"
                )
        if check_range not in (True, False, "auto"):
            raise ParameterError(f"check_range must be True, False or 'auto', got {check_range!r}")
        self.check_range = check_range
        self.range_widened = None
        self._check_records()
        if start:
            self.preset = apply_values(self.preset, start)
        self.unit_warnings = self._check_units()
        if isinstance(range_margin, str):
            if range_margin != "auto":
                raise ParameterError(
                    f"range_margin must be a number >= 1, None or 'auto', got {range_margin!r}"
                )
            staircase = self.rates == "athermal" or self.method == "slow_input"
            range_margin = 1.5 if staircase else None
        if range_margin is not None:
            self.grid = _fixed_ranges(self.grid, self.preset.densities, float(range_margin))
            self.preset = dataclasses.replace(self.preset, grid=self.grid)
        self._build_terms(fit, bounds, linear)
        self._setup_states()
        self._lock = threading.Lock()
        self._cache: dict = {}
        n_obs = sum(r.outputs.size for r in self.records)
        if n_obs <= self.n_params:
            raise ParameterError(
                f"too few samples: {n_obs} measured values for {self.n_params} fitted "
                "parameters; give longer records or fit fewer parameters"
            )

    # set-up: record checks in _checks.RecordChecks, fitted terms in _terms.LinearTerms,
    # stored histories of density-only fits in _histories.StoredHistories

    # ------------------------------------------------------------------ layout
    @property
    def names(self) -> list[str]:
        """Names of all fitted scalars, nonlinear first."""
        return [s.name for s in self.specs]

    @property
    def n_params(self) -> int:
        """Number of fitted scalars."""
        return len(self.specs)

    @property
    def n_nonlinear(self) -> int:
        """Number of parameters that need a simulation."""
        return len(self.nonlinear)

    @property
    def groups(self) -> list[str]:
        """Noise groups: one per measured output name."""
        out = []
        for r in self.records:
            out.extend(n for n in r.output_names if n not in out)
        return out

    def z0(self) -> np.ndarray:
        """Scaled start vector (zeros by construction: the start is the reference)."""
        return np.array([float(s.to_z(s.initial)) for s in self.specs])

    def z_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of the scaled vector (copies)."""
        b = self.__dict__.get("_zb")
        if b is None:
            b = self._zb = np.array([s.z_bounds for s in self.specs]).reshape(-1, 2)
        return b[:, 0].copy(), b[:, 1].copy()

    def values(self, z) -> dict[str, float]:
        """Physical values by name for a scaled vector."""
        z = np.asarray(z, dtype=float)
        return {s.name: float(s.from_z(v)) for s, v in zip(self.specs, z, strict=True)}

    def feasible(self, z) -> bool:
        """Inside the bounds and (weights) the last mixture weight >= 0."""
        self.z_bounds()
        z = np.asarray(z, dtype=float)
        if not (np.all(z >= self._zb[:, 0]) and np.all(z <= self._zb[:, 1])):
            return False
        if self.weight_field:
            w = [v for n, v in self.values(z).items() if n.startswith(self.weight_field + "[")]
            return sum(w) <= 1.0 + 1e-12
        return True

    # ------------------------------------------------------------------ model
    def preset_at(self, z) -> Preset:
        """The preset with the fitted values of ``z`` (mixture weights completed to sum 1)."""
        vals = self.values(z)
        model_vals = {}
        weights = []
        for s in self.specs:
            n = s.name
            if self.weight_field and n.startswith(self.weight_field + "["):
                weights.append(vals[n])
            elif not n.startswith(("offset[", "drift[", "leakage[", "field_shift[")):
                model_vals[n] = vals[n]
        if self.weight_field:
            w = np.array(weights + [1.0 - sum(weights)])
            w = np.clip(w, 0.0, None)
            model_vals[self.weight_field] = tuple(w / w.sum())
        out = apply_values(self.preset, model_vals)
        return out if out.rates == self.rates else dataclasses.replace(out, rates=self.rates)

    def fitted_preset(self, z) -> Preset:
        """:meth:`preset_at` that also names the fit's method and (common) initial state.

        So ``load_preset`` + ``from_preset`` reproduce the fitted model (issue 29: without the
        method a slow-input fit reloaded as implicit Euler moved the output by 0.13 % of the
        loop height).
        """
        states = {r.initial_state or self.cls.initial_state_names()[0] for r in self.records}
        state = states.pop() if len(states) == 1 else None
        return dataclasses.replace(self.preset_at(z), method=self.method, initial_state=state)

    def build_model(self, preset: Preset):
        """A model for ``preset`` with this problem's grid, rates and method.

        Built once; later presets go through the contract's ``model.replace`` (density-only
        changes reweight the same nodes and share the rate law).
        """
        base = self.__dict__.get("_base_model")
        if base is None:
            # Mixture-weight fits are separable only if the outputs are linear in the weights: a
            # density renormalized by its mass (the presets' default) divides by sum_k c_k m_k,
            # so those fits keep the raw quadrature mass; all others use the preset default.
            base = self.cls.from_preset(self.preset, grid=self.grid, rates=self.rates, method=self.method,
                                        renormalize=not self.weight_field)  # fmt: skip
            self._base_model = base
        if preset is self.preset:
            return base
        changes = {}
        for section in ("material", "densities"):
            new, old = getattr(preset, section), getattr(base, section)
            for f in dataclasses.fields(new):
                v = getattr(new, f.name)
                if v != getattr(old, f.name):
                    changes[f.name] = v
        return base.replace(**changes) if changes else base

    def _shift(self, vals, i):
        return vals.get(f"field_shift[{self.records[i].name}]", 0.0)

    def _simulate_all(self, preset, vals):
        """Per record: full model outputs (n_outputs, n) and integrals, for ``preset``."""
        model = self.build_model(preset)
        if self._weights_only:
            return self._from_states(model)
        out = []
        for i, r in enumerate(self.records):
            u = r.inputs.copy()
            u[0] -= self._shift(vals, i) if self.cls.control_input == "field" else 0.0
            t = r.time_base(self.nominal_rate)
            resp = model.simulate(t, u[0] if u.shape[0] == 1 else u, initial_state=r.initial_state)
            out.append((resp.outputs, resp.integrals, u[0]))
        return out

    def _design(self, z):
        """(base, D) for the nonlinear part of ``z``: y_model = base + D @ coefficients (cached)."""
        zn = np.asarray(z[: self.n_nonlinear], dtype=float)
        key = tuple(np.round(zn, 15))
        with self._lock:
            hit = self._cache.get(key)
        if hit is not None:
            return hit
        # Simulate with the linear parameters at their reference values (z = 0), never at the
        # caller's: the entry must be a function of the key alone. Built from the caller's P_R
        # and 1/eta, ``base = outputs - P_R (2I - 1) - E/eta`` differed in its rounding between
        # callers, and which caller filled the entry depended on thread timing (the cache is
        # shared by the multi-start threads and cleared when full): multi-start fits on threads
        # then ended in different optima (issue 29, item 1; tests/test_calibrate.py).
        z = np.concatenate([zn, np.zeros(len(self.linear))])
        vals = self.values(z)
        fast = self._fast_path()
        if fast:  # density-only: weights on the stored histories, no model is built
            dens = self._fast_densities(vals)
            material = self.build_model(self.preset).material
        else:
            preset = self.preset_at(z)
            material = preset.material
        if self.weight_field:
            wf = self.weight_field
            kcomp = len(getattr(self.preset.densities, wf))
            comps = []
            for k in range(kcomp):
                e = tuple(1.0 if j == k else 0.0 for j in range(kcomp))
                if fast:
                    dk = copy.copy(dens)
                    object.__setattr__(dk, wf, e)
                    comps.append(self._fast_outputs(dk))
                else:
                    comps.append(self._simulate_all(apply_values(preset, {wf: e}), vals))
        else:
            comps = [self._fast_outputs(dens) if fast else self._simulate_all(preset, vals)]
        base_rows, d_rows = [], []
        for i, r in enumerate(self.records):
            last_out, last_int, u = comps[-1][i]
            for j, name in enumerate(r.output_names):
                o = self.cls.output_names.index(name)
                base = last_out[o].copy()
                d = self._nuisance_columns(i, j).copy()
                for c, term in enumerate(self.terms):
                    if term.kind == "weight":
                        d[:, c] = comps[term.index][i][0][o] - last_out[o]
                    elif term.kind in ("amplitude", "inverse_amplitude") and name == term.output:
                        col = self.linear_params[term.name].column(u, last_int)
                        cur = self._coefficient(term, getattr(material, term.name))
                        base -= cur * col
                        d[:, c] = col
                base_rows.append(base)
                d_rows.append(d)
        res = (np.concatenate(base_rows), np.vstack(d_rows))
        with self._lock:
            if len(self._cache) > 64:
                self._cache.clear()
            self._cache[key] = res
        return res

    # ------------------------------------------------------------------ residuals
    def data(self) -> np.ndarray:
        """All measured values stacked (record by record, row by row)."""
        return np.concatenate([row for r in self.records for row in r.outputs])

    def group_index(self) -> np.ndarray:
        """Noise-group index of each stacked value."""
        g = self.groups
        return np.concatenate([np.full(r.n_times, g.index(n)) for r in self.records for n in r.output_names])

    def known_sigma(self) -> np.ndarray | None:
        """Stacked known standard deviations, or None if no record gives them."""
        if all(r.sigma is None for r in self.records):
            return None
        if any(r.sigma is None for r in self.records):
            raise ParameterError("give sigma for every record or for none")
        return np.concatenate([np.full(r.n_times, s) for r in self.records for s in r.sigma])

    def coefficients(self, z) -> np.ndarray:
        """Linear coefficients of ``z``."""
        vals = self.values(z)
        return np.array([self._coefficient(t, vals[t.name]) for t in self.terms])

    def predict(self, z) -> np.ndarray:
        """Stacked model prediction at the scaled vector ``z``."""
        base, d = self._design(z)
        return base + d @ self.coefficients(z) if d.shape[1] else base

    def residuals(self, z) -> np.ndarray:
        """Stacked data - model at ``z`` (unweighted, in output units)."""
        return self.data() - self.predict(z)

    def predictions_by_record(self, z) -> list[np.ndarray]:
        """The prediction split back into per-record arrays (n_measured, n_times)."""
        y = self.predict(z)
        out, a = [], 0
        for r in self.records:
            n = r.outputs.size
            out.append(y[a : a + n].reshape(r.outputs.shape))
            a += n
        return out

    def solve_linear(self, z_nonlinear, weights) -> np.ndarray:
        """Full scaled vector with the best linear coefficients for given nonlinear ones.

        Weighted bounded linear least squares (``scipy.optimize.lsq_linear``) on ``weights *
        (data - base - D c)``.
        """
        from scipy.optimize import lsq_linear

        zn = np.asarray(z_nonlinear, dtype=float)
        z = np.concatenate([zn, np.zeros(len(self.linear))])
        if not self.linear:
            return z
        base, d = self._design(z)
        rhs = weights * (self.data() - base)
        a = weights[:, None] * d
        norms = np.linalg.norm(a, axis=0)
        norms[norms == 0] = 1.0
        lo, hi = [], []
        for t, s in zip(self.terms, self.linear, strict=True):
            cl, ch = self._coefficient(t, s.lower), self._coefficient(t, s.upper)
            lo.append(min(cl, ch))
            hi.append(max(cl, ch))
        lo, hi = np.array(lo) * norms, np.array(hi) * norms
        if np.all(np.isinf(lo)) and np.all(np.isinf(hi)):
            sol = np.linalg.lstsq(a / norms, rhs, rcond=None)[0]
        else:
            sol = lsq_linear(a / norms, rhs, bounds=(lo, hi), method="bvls").x
        c = sol / norms
        for k, (t, s) in enumerate(zip(self.terms, self.linear, strict=True)):
            v = self._value(t, c[k]) if c[k] != 0 or t.kind != "inverse_amplitude" else s.upper
            lo_z, hi_z = s.z_bounds
            z[self.n_nonlinear + k] = np.clip(s.to_z(np.clip(v, s.lower, s.upper)), lo_z, hi_z)
        if self.weight_field:  # keep the last weight >= 0
            idx = [self.n_nonlinear + k for k, t in enumerate(self.terms) if t.kind == "weight"]
            w = np.array([self.linear[i - self.n_nonlinear].from_z(z[i]) for i in idx])
            if w.sum() > 1.0:
                w = w / w.sum()
                for i, v in zip(idx, w, strict=True):
                    z[i] = self.linear[i - self.n_nonlinear].to_z(v)
        return z

    def z_of(self, values: dict) -> np.ndarray:
        """Scaled vector of physical ``values`` by name (missing names: the start values)."""
        unknown = set(values) - set(self.names)
        if unknown:
            raise ParameterError(f"unknown fitted name(s) {sorted(unknown)}; fitted: {', '.join(self.names)}")
        return np.array([float(s.to_z(values.get(s.name, s.initial))) for s in self.specs])

    def synthetic_records(self, values: dict, noise: float | dict, seed=0) -> list[Record]:
        """The records with outputs replaced by the model at ``values`` plus noise.

        ``noise`` is a standard deviation (one, or per output group by name); the rng is
        ``numpy.random.default_rng(seed)``. The data come from the same discretized model the
        fit uses (a test of the statistics, not of the discretization).
        """
        rng = np.random.default_rng(seed)
        preds = self.predictions_by_record(self.z_of(values))
        out = []
        for r, y in zip(self.records, preds, strict=True):
            sd = np.array([noise[n] if isinstance(noise, dict) else noise for n in r.output_names])
            out.append(r.replace(outputs=y + sd[:, None] * rng.standard_normal(y.shape)))
        return out

    def with_records(self, records) -> FitProblem:
        """A copy with other records of the same shapes and names (e.g. synthetic data)."""
        records = tuple(records)
        if [(r.name, r.outputs.shape, r.output_names) for r in records] != [
            (r.name, r.outputs.shape, r.output_names) for r in self.records
        ]:
            raise ParameterError("with_records needs records with the same names, shapes and outputs")
        return self.with_options(records=records)

    def with_options(self, **changes) -> FitProblem:
        """A shallow copy with different model options (e.g. ``grid``)."""
        options = ("records", "grid", "rates", "method", "preset", "nominal_rate", "check_range")
        reject_unknown("FitProblem.with_options", changes, options)
        new = object.__new__(FitProblem)
        new.__dict__.update(self.__dict__)
        new.__dict__.update(changes)
        new._lock = threading.Lock()
        new._cache = {}
        new.__dict__.pop("_nuisance_cols", None)
        if set(changes) & {"grid", "rates", "method", "preset"}:
            for key in ("_base_model", "_fast", "_quadrature", "_amap", "_coef"):
                new.__dict__.pop(key, None)
            new._states = None
        if "records" not in changes or any(  # stored histories depend on the inputs and start
            not np.array_equal(a.inputs, b.inputs) or a.initial_state != b.initial_state
            for a, b in zip(self.records, new.records, strict=True)
        ):
            new._states = None
        return new

    def __getstate__(self):  # picklable for process executors
        d = self.__dict__.copy()
        d.pop("_lock")
        d["_cache"] = {}
        return d

    def __setstate__(self, d):
        self.__dict__.update(d)
        self._lock = threading.Lock()


def _fixed_ranges(grid: GridParams, densities, margin: float) -> GridParams:
    """``grid`` with truncation ranges fixed at ``margin`` x the densities' default ranges."""
    if margin < 1.0:
        raise ParameterError(f"range_margin must be >= 1, got {margin}")
    changes = {}
    if grid.coercive_range is None:
        changes["coercive_range"] = (0.0, margin * densities.coercive_density().default_range()[1])
    if grid.interaction_range is None:
        lo, hi = densities.interaction_density().default_range()
        changes["interaction_range"] = (margin * lo, margin * hi)
    return dataclasses.replace(grid, **changes) if changes else grid
