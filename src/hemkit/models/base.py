"""HysteresisModel: the shared machinery of the grid-based HEM models (180, 90 degree, SMA).

A model is immutable after construction. Its state lives in a :class:`HemState` that the
caller owns: ``y, state = model.step(u, state)`` returns a *new* state, and
``model.simulate(timepts, inputs, initial_state=...)`` runs the whole time loop in one
compiled kernel. Both paths call the same kernel.

The contract itself (the hooks code outside ``hemkit.models`` may use, and the state,
response and binding types) lives in :mod:`hemkit.models.contract`; its names are
re-exported here, where earlier releases defined them.
"""

from __future__ import annotations

import copy
import math
from abc import abstractmethod

import numpy as np

from .._memory import aligned_copy
from .._validate import as_finite_array, check_choice, check_instance, check_positive, check_timepts
from ..exceptions import ParameterError
from ..grid import Grid
from ..params import GridParams, Preset, load_preset
from ._construct import model_grid, model_signature, model_table, named_fractions
from .contract import (  # noqa: F401 - re-exported: hemkit.models.base was their home
    HemState,
    HysteresisResponse,
    InverseBinding,
    LinearParameter,
    ModelContract,
    pad_coefficients,
)

__all__ = [
    "BDF2_MAX_STEP_RATIO",
    "METHODS",
    "HemState",
    "HysteresisModel",
    "HysteresisResponse",
    "LinearParameter",
    "ModelContract",
]

#: Variable-step BDF2 is zero-stable for step ratios h_n / h_{n-1} < 1 + sqrt(2)
#: (Grigorieff 1983); at larger ratios errors grow without bound.
BDF2_MAX_STEP_RATIO = 1.0 + math.sqrt(2.0)

#: Time-integration methods by name (seed sec. 2.2.1 and eq. 2.18).
METHODS = {
    "implicit_euler": "implicit Euler (eq. 2.36), rates at the new input",
    "bdf2": "variable-step BDF2, implicit Euler on the first step",
    "bdf2_restart": "BDF2 with a per-cell implicit-Euler restart where the slope jumps (180-degree)",
    "slow_input": "athermal slow-input rule (eq. 2.18), no ODE (180-degree, athermal only)",
}


def check_bdf2_ratios(steps: np.ndarray) -> None:
    """Reject consecutive steps whose ratio h_n / h_{n-1} leaves BDF2's zero-stable range."""
    if steps.size < 2:
        return
    r = steps[1:] / steps[:-1]
    bad = ~(r < BDF2_MAX_STEP_RATIO)
    if bad.any():
        i = int(np.argmax(bad))
        raise ParameterError(
            f"variable-step BDF2 is zero-stable only for step ratios h_n/h_(n-1) < 1 + sqrt(2) "
            f"= {BDF2_MAX_STEP_RATIO:.6g}; a step of {float(steps[i + 1]):.6g} s after one of "
            f"{float(steps[i]):.6g} s has ratio {float(r[i]):.6g}. Use steps that grow "
            "more slowly or method='implicit_euler'"
        )


class HysteresisModel(ModelContract):
    """Base class: grid, rate law, integration method, state handling, step/simulate.

    Raises
    ------
    ParameterError
        From the constructor: if ``method`` is not one of the model's methods; ``dt`` is not
        positive; ``grid`` is neither a Grid nor a GridParams; ``densities`` is not a
        DensityParams while ``grid`` is not a built Grid; or a ``table`` is asked for with a
        method other than implicit Euler, without ``dt`` or without ``input_set``.
    """

    _initial_states: tuple[str, ...] = ("poled", "poled_negative", "depoled")
    _methods: tuple[str, ...] = tuple(METHODS)
    table_layouts = ("naive", "shifted", "interleaved")

    _default_preset: str = ""
    _grid_labels: tuple[str, str] = ("E_I", "F_c")

    #: keyword-only constructor options a subclass adds after the shared ones: (name, default, annotation)
    _extra_keywords: tuple[tuple[str, object, str], ...] = ()
    #: the discretization when ``grid`` is None
    _default_grid = GridParams()
    #: whether the shared constructor builds the look-up ``table`` (False: the subclass's own tables)
    _shared_tables = True

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "material_type" in cls.__dict__:  # a concrete model: its public constructor signature
            cls.__signature__ = model_signature(cls)

    def __init__(
        self,
        material,
        densities=None,
        grid=None,
        *,
        rates: str | None = None,
        method: str = "implicit_euler",
        dt: float | None = None,
        table: str | None = None,
        interleave: int = 1,
        input_set=None,
        **extra,
    ):
        """Shared constructor (``rates`` None: ``default_rates``; ``extra``: ``_extra_keywords``)."""
        allowed = {name: default for name, default, _ in self._extra_keywords}
        unknown = sorted(extra.keys() - allowed.keys())
        if unknown:
            raise TypeError(f"{type(self).__name__}() got an unexpected keyword argument {unknown[0]!r}")
        extra = {**allowed, **extra}
        rates = self.default_rates if rates is None else rates
        check_instance("material", material, self.material_type)
        self.material = material
        self._bind(rates, interleave, **extra)
        check_choice("method", method, self._methods)
        self.method = method
        self.rates = rates
        self.dt = None if dt is None else check_positive("dt", dt)
        self.grid = model_grid(densities, self._default_grid if grid is None else grid)
        self.densities = densities
        shared = self._shared_tables  # else the subclass records and builds its own in _finish
        self._options = {"rates": rates, "method": method, "dt": dt, "table": table if shared else None,
                         "interleave": interleave if shared else 1,
                         "input_set": input_set if shared else None}  # fmt: skip
        self._set_grid(self.grid)
        self.table = None if table is None or not shared else model_table(self, method, input_set, table,
                                                                          interleave)  # fmt: skip
        self._finish(rates, method, dt, table, interleave, input_set, **extra)

    def _bind(self, rates: str, interleave: int, **extra) -> None:
        """Hook before the grid is built: bind the rate law to ``self.material``, check own options."""

    def _finish(self, rates, method, dt, table, interleave, input_set, **extra) -> None:
        """Hook after: checks and state that need the grid (and the shared table) built."""

    @classmethod
    def from_preset(cls, preset: str | Preset | None = None, **options):
        """Build from a shipped preset name, a TOML path or a :class:`Preset`.

        ``options`` override the preset's choices: ``grid``, ``rates``, ``method``, ``dt``,
        ``table``, ``interleave``, ``input_set`` and the model's own options (90-degree:
        ``strain``). With ``table='shifted'`` or ``'interleaved'`` and a :class:`GridParams`
        grid, the E_I rule becomes the uniform trapezoid grid the layout needs
        (:func:`hemkit.tables.table_grid_params`), and the quantized inputs default to the
        preset's ``[input]`` section. Two compatibility options:

        ``renormalize`` : bool, default True
            Divide the discrete density by its mass so it integrates to exactly 1 (as hemtool
            normalises the product of its two weight vectors): a depoled start then gives
            P(0) = 0 instead of -P_R (1 - mass). ``False`` keeps the raw quadrature mass; the
            raw value is always ``model.grid.density_integral``. Applies to a GridParams grid
            (a ready :class:`~hemkit.grid.Grid` is used as it is).
        ``rounding`` : {'half_even', 'half_away'}, default 'half_even'
            Tie rule of the quantized input set (:class:`~hemkit.tables.QuantizedInputs`).
        """
        import dataclasses as _dc

        from ..tables import QuantizedInputs, table_grid_params

        p = load_preset(preset or cls._default_preset) if not isinstance(preset, Preset) else preset
        if p.kind != cls.kind:
            raise ParameterError(f"preset {p.name!r} is a {p.kind} model, not {cls.kind}")
        valid = {"grid", "rates", "method", "dt", "table", "interleave", "input_set", "renormalize",
                 "rounding", *(name for name, _, _ in cls._extra_keywords)}  # fmt: skip
        unknown = set(options) - valid
        if unknown:
            raise ParameterError(f"unknown option(s) {sorted(unknown)}; valid: {', '.join(sorted(valid))}")
        renormalize = bool(options.pop("renormalize", True))
        rounding = options.pop("rounding", None)
        options.setdefault("grid", p.grid)
        if isinstance(options["grid"], GridParams):
            options["grid"] = _dc.replace(options["grid"], renormalize=renormalize)
        if p.rates:
            options.setdefault("rates", p.rates)
        if p.method:  # a fitted preset names the rule it was fitted with
            options.setdefault("method", p.method)
        if options.get("table") is not None:
            if options.get("input_set") is None:
                if p.input is None:
                    raise ParameterError(f"preset {p.name!r} has no [input] section; pass input_set")
                options["input_set"] = p.input
            if rounding is not None and options["table"] in ("naive", "shifted", "interleaved"):
                q = options["input_set"]
                q = q if isinstance(q, QuantizedInputs) else QuantizedInputs.from_params(q)
                options["input_set"] = _dc.replace(q, rounding=rounding)
            if options["table"] in ("shifted", "interleaved") and isinstance(options["grid"], GridParams):
                options["grid"] = table_grid_params(
                    options["grid"], options["input_set"], options.get("interleave", 1)
                )
        elif rounding is not None:
            raise ParameterError("rounding applies to the quantized inputs of a table: pass table=... too")
        return cls(p.material, p.densities, **options)

    def _set_grid(self, grid: Grid) -> None:
        """Install ``grid`` and the flat arrays the kernels read (subclasses add derived data)."""
        self.grid = grid
        self._ei = np.ascontiguousarray(grid.interaction_nodes, dtype=np.float64)
        self._fc = np.ascontiguousarray(grid.coercive_nodes, dtype=np.float64)
        self._w = aligned_copy(grid.weights).reshape(-1)

    def _replaced(self, material, densities, material_changed: bool) -> HysteresisModel:
        grid = self.grid
        if densities is not self.densities:
            grid = grid.reweighted(densities.coercive_density(), densities.interaction_density())
        if not material_changed:  # same nodes, same rates: share law and tables
            new = copy.copy(self)
            new.densities = densities
            new._set_grid(grid)
            return new
        return type(self)(material, densities, grid, **self._options)

    # ------------------------------------------------------------------ contract
    @property
    def weights(self) -> np.ndarray:
        """Combined weights U (eq. 2.41), shape (n_interaction, n_coercive), read-only."""
        return self.grid.weights

    @property
    def n_weights(self) -> int:
        """Number of grid cells N_I N_c (the work per time step)."""
        return int(self._w.size)

    def _integrands(self, state) -> np.ndarray:
        f = state.fractions
        return f[None] if self.n_components == 1 else self._component_integrands(f)

    def _component_integrands(self, f: np.ndarray) -> np.ndarray:
        """(n_integrals, n_I, n_c) integrands of a two-component state (models override)."""
        return f

    # ------------------------------------------------------------------ state
    @property
    def state_shape(self) -> tuple[int, ...]:
        """Shape of ``HemState.fractions``."""
        shape = self.grid.shape  # (n_interaction, n_coercive)
        return shape if self.n_components == 1 else (self.n_components, *shape)

    def _named_state(self, name: str) -> np.ndarray:
        return named_fractions(self, name)  # from the class's _named_states table

    def initial_state(self, kind=None) -> HemState:
        """A state by name or from an array of fractions.

        Parameters
        ----------
        kind : str or array_like
            ``'poled'`` (x+ = 1), ``'poled_negative'`` (x- = 1), ``'depoled'`` (x+ = 1 where
            E_I > 0 and the negative orientation where E_I < 0, half-half at E_I = 0), for
            the 90-degree model also ``'ninety'`` (x90 = 1); or an array of shape
            :attr:`state_shape` with fractions in [0, 1].
        """
        if kind is None:
            kind = self._initial_states[0]
        if isinstance(kind, HemState):  # finite, right shape (BDF2 may overshoot [0, 1] slightly)
            return self._check_state(kind).copy()
        if isinstance(kind, str):
            check_choice("initial state", kind, self._initial_states)
            return HemState(aligned_copy(self._named_state(kind)))
        x = as_finite_array("initial state", kind)
        if x.shape != self.state_shape:
            raise ParameterError(f"initial state array must have shape {self.state_shape}, got {x.shape}")
        self._check_fractions(x)
        return HemState(aligned_copy(x))

    def _check_fractions(self, x: np.ndarray) -> None:
        tol = 1e-12
        if not np.isfinite(x).all():
            raise ParameterError("state fractions must be finite (got NaN or inf)")
        if (x < -tol).any() or (x > 1 + tol).any():
            raise ParameterError("initial state fractions must lie in [0, 1]")
        if self.n_components >= 2 and (x.sum(axis=0) > 1 + tol).any():
            raise ParameterError("initial state must satisfy x+ + x- <= 1 (sum of the components)")

    def _check_state(self, state) -> HemState:
        check_instance("state", state, HemState)
        for name in ("fractions", "previous"):
            x = getattr(state, name)
            if x is None and name == "previous":
                continue
            if not isinstance(x, np.ndarray) or x.dtype != np.float64:
                raise ParameterError(f"state.{name} must be a float64 ndarray, got {type(x).__name__}")
            if x.shape != self.state_shape:
                raise ParameterError(f"state.{name} has shape {x.shape}, this model needs {self.state_shape}")
            if not np.isfinite(x).all():
                i = np.unravel_index(int(np.argmax(~np.isfinite(x))), x.shape)
                raise ParameterError(
                    f"state.{name} must be finite; entry {tuple(int(v) for v in i)} is {float(x[i])!r}"
                )
        if not math.isfinite(state.previous_step) or state.previous_step < 0:
            raise ParameterError(
                f"state.previous_step must be a finite step >= 0 s, got {state.previous_step!r}"
            )
        return state

    # ------------------------------------------------------------------ running
    @abstractmethod
    def _advance(self, timepts, inputs, state: HemState) -> np.ndarray:
        """Run the direct kernel, updating ``state`` in place; return integrals (n_int, n_t)."""

    def _advance_table(self, inputs, state: HemState, levels) -> tuple[np.ndarray, int]:
        """Run the table kernel (fills ``levels``); return (integrals, clamped count).

        Models with a coefficient table override this; others override :meth:`_run`.
        """
        raise ParameterError(f"{type(self).__name__} has no coefficient look-up table")

    def _run(self, timepts, inputs, state: HemState):
        """Advance ``state`` in place; return (integrals, quantized inputs or None, clamped)."""
        if self.table is None:
            if self.method in ("bdf2", "bdf2_restart"):
                steps = np.diff(timepts)
                if state.previous is not None and state.previous_step > 0:
                    steps = np.concatenate([[state.previous_step], steps])
                check_bdf2_ratios(steps)
            return self._advance(timepts, inputs, state), None, 0
        self._check_uniform(np.diff(timepts))
        levels = np.empty(inputs.size, dtype=np.int64)
        integrals, clamped = self._advance_table(inputs, state, levels)
        state.previous, state.previous_step = None, 0.0
        return integrals, self.table.inputs.levels[levels][None, :], int(clamped)

    def _warn_clamped(self, clamped: int) -> None:
        from ..tables import warn_clamped

        warn_clamped(self.table, clamped)

    @abstractmethod
    def _output_values(self, u, *integrals) -> tuple:
        """The output equations on floats or arrays: one value per output name."""

    def _outputs(self, inputs: np.ndarray, integrals: np.ndarray, quantized=None) -> np.ndarray:
        """Apply the output equations: (n_t,) inputs, (n_int, n_t) -> (n_out, n_t).

        ``quantized`` (n_inputs, n_t) holds the levels a table model's state update used, for
        outputs defined at the level (the 90-degree ``strain='hemtool'``).
        """
        return np.vstack(self._output_values(inputs, *integrals))

    def _check_input_values(self, u: np.ndarray) -> None:  # noqa: B027 - optional hook
        """Physical range checks of validated, finite inputs (hook for subclasses)."""

    def _prepare_inputs(self, inputs, n_times: int) -> np.ndarray:
        """Validate inputs: 1-D (n_times,) for one channel, (n_inputs, n_times) otherwise."""
        k = len(self.input_names)
        try:
            u = as_finite_array("inputs", inputs)
        except ParameterError:
            raise
        except Exception:  # ragged lists of channels
            raise ParameterError(f"inputs must be an array of shape ({k}, n_times)") from None
        if k == 1:
            if u.ndim == 2 and u.shape[0] == 1:
                u = u[0]
            if u.ndim != 1:
                raise ParameterError(f"inputs must have shape (n_times,) or (1, n_times), got {u.shape}")
            size = u.size
        else:
            if u.ndim != 2 or u.shape[0] != k:
                names = ", ".join(self.input_names)
                raise ParameterError(f"inputs must have shape ({k}, n_times) ({names}), got {u.shape}")
            size = u.shape[1]
        if size != n_times:
            raise ParameterError(f"inputs has {size} samples but timepts has {n_times}; they must match")
        self._check_input_values(u)
        return np.ascontiguousarray(u)

    def simulate(self, timepts, inputs, initial_state=None) -> HysteresisResponse:
        """Simulate the model over ``timepts`` driven by ``inputs``.

        Parameters
        ----------
        timepts : array_like, shape (n_times,)
            Strictly increasing times [s]; steps may vary.
        inputs : array_like, shape (n_times,) or (n_inputs, n_times)
            Input signals at ``timepts`` (ferroelectric models: the field E [V/m]). The first
            sample only enters the output at ``timepts[0]``; the state there is
            ``initial_state``.
        initial_state : str, array or HemState, optional
            See :meth:`initial_state`; default the model's first named state ('poled' for
            ferroelectric models, 'austenite' for SMA). A :class:`HemState` (e.g. a previous
            ``final_state``) is copied, never modified.

        Returns
        -------
        HysteresisResponse
        """
        t = check_timepts(timepts)
        u = self._prepare_inputs(inputs, t.size)
        state = self.initial_state(self._initial_states[0] if initial_state is None else initial_state)
        integrals, quantized, clamped = self._run(t, u, state)
        if clamped:
            self._warn_clamped(clamped)
        return HysteresisResponse(
            timepts=t,
            inputs=np.atleast_2d(u).copy(),
            outputs=self._outputs(u, integrals, quantized),
            output_names=self.output_names,
            output_units=self.output_units,
            integrals=integrals,
            integral_names=self.integral_names,
            final_state=state,
            method=self.method,
            rates=self.rates,
            quantized_inputs=quantized,
            n_clamped=clamped,
            input_names=self.input_names,
            input_units=self.input_units,
        )

    def step(self, u, state: HemState):
        """Advance one time step ``dt`` (set at construction) to input ``u``.

        ``u`` is the field [V/m] for ferroelectric models, ``(stress, temperature)`` for SMA.

        Returns
        -------
        y : float or ndarray
            The output(s) at the new time: P [C/m^2] for the 180-degree model, the array
            [P, strain] for the 90-degree model.
        state : HemState
            The new state (the argument is not modified).
        """
        if self.dt is None:
            raise ParameterError("step() needs a fixed time step: construct the model with dt=...")
        inp = self._step_inputs(u)
        new = self._check_state(state).copy()
        integrals, quantized, _ = self._run(np.array([0.0, self.dt]), inp, new)
        y = self._outputs(inp[..., 1:], integrals[:, 1:], None if quantized is None else quantized[:, 1:])[
            :, 0
        ]
        return (float(y[0]) if y.size == 1 else y), new

    def _step_inputs(self, u) -> np.ndarray:
        """A two-sample input series holding ``u`` twice (validated)."""
        k = len(self.input_names)
        v = as_finite_array("u", u, ndim=0 if k == 1 else 1)
        if k > 1 and v.shape != (k,):
            raise ParameterError(f"u must have {k} values ({', '.join(self.input_names)}), got {v.shape}")
        inp = np.repeat(np.atleast_1d(v)[:, None], 2, axis=1)
        inp = inp[0] if k == 1 else inp
        self._check_input_values(inp)
        return np.ascontiguousarray(inp)

    def step_outputs(self, candidates, state: HemState, dt: float | None = None) -> np.ndarray:
        """Outputs one step ahead of ``state`` for each candidate input (read-only).

        One compiled kernel call evaluates every candidate from the same ``state``; nothing
        is stored (``state`` is not modified). Each column equals ``step(u, state)[0]``.

        Parameters
        ----------
        candidates : array_like, shape (n,) or (n_inputs, n)
            Inputs to try (ferroelectric: the field [V/m]; SMA: rows stress [Pa] and
            temperature [K]).
        state : HemState
        dt : float, optional
            Step [s]; default the model's ``dt`` (table-driven models only have ``dt``).

        Returns
        -------
        ndarray, shape (n_outputs, n)
        """
        dt = self.dt if dt is None else dt
        if dt is None:
            raise ParameterError("step_outputs() needs dt (argument or model dt)")
        dt = check_positive("dt", dt)
        k = len(self.input_names)
        u = as_finite_array("candidates", candidates)
        if u.ndim == 0:
            u = u.reshape(1, 1)
        elif u.ndim == 1:
            if k > 1:
                if u.size != k:
                    raise ParameterError(
                        f"candidates must have shape ({k}, n) ({', '.join(self.input_names)})"
                    )
                u = u.reshape(k, 1)
            else:
                u = u.reshape(1, -1)
        if u.ndim != 2 or u.shape[0] != k:
            raise ParameterError(f"candidates must have shape (n,) or ({k}, n), got {u.shape}")
        u = np.ascontiguousarray(u)
        self._check_input_values(u[0] if k == 1 else u)
        st = self._check_state(state)
        if st.previous is not None and self.method in ("bdf2", "bdf2_restart") and st.previous_step > 0:
            check_bdf2_ratios(np.array([st.previous_step, dt]))
        integrals = self._candidate_integrals(u, st, dt)
        quantized = None
        if self.table is not None:
            q = self.table.inputs
            quantized = q.levels[q.quantize(u[0])[0]][None, :]
        return self._outputs(u[0] if k == 1 else u, integrals, quantized)

    @abstractmethod
    def _candidate_integrals(self, candidates: np.ndarray, state: HemState, dt: float) -> np.ndarray:
        """Integrals (n_integrals, n) one step ahead for each column of ``candidates``."""

    # ------------------------------------------------------------------ inverse hooks
    def inverse_levels(self):
        """The quantized levels of :attr:`control_input` the inverse searches (QuantizedInputs)."""
        if self.table is None:
            raise ParameterError(
                "the inverse searches a quantized input set: build the model with table=... "
                "(e.g. from_preset(dt=..., table='shifted'))"
            )
        return self.table.inputs

    def monotone_range(self, output: str, fixed=None) -> tuple[float, float, float, str]:
        """(lo, hi, direction, reason): where ``output`` is monotone in the controlled input.

        ``direction`` is +1 if the output one step ahead increases with the input, -1 if it
        decreases; ``reason`` names the result that sets the range. ``fixed`` holds the
        other inputs per step (SMA: stress).
        """
        check_choice("output", output, self.output_names)
        return -math.inf, math.inf, 1.0, ""

    def inverse_binding(self, output: str, state: HemState, dts: np.ndarray, fixed=None) -> InverseBinding:
        """The compiled evaluate/commit pair and data for :func:`hemkit.invert` (see InverseBinding).

        ``state`` is advanced in place by the inverse through the arrays in ``data``.
        """
        raise ParameterError(f"{type(self).__name__} has no compiled inverse")

    def full_inputs(self, control, fixed=None) -> np.ndarray:
        """Input rows from the controlled input's values and the others' (``fixed``)."""
        control = np.atleast_1d(np.asarray(control, dtype=float))
        if len(self.input_names) == 1:
            return control
        rows = np.empty((len(self.input_names), control.size))
        others = np.atleast_2d(np.asarray(fixed, dtype=float))
        j = 0
        for i, name in enumerate(self.input_names):
            if name == self.control_input:
                rows[i] = control
            else:
                rows[i] = np.broadcast_to(others[j], control.shape)
                j += 1
        return rows

    def _output_row(self, output: str, inputs=None) -> tuple[np.ndarray, np.ndarray]:
        check_choice("output", output, self.output_names)
        i = self.output_names.index(output)
        k, m = self.output_coefficients(inputs)
        return k[i : i + 1], m[i : i + 1]

    def _check_uniform(self, steps: np.ndarray) -> None:
        if steps.size and np.abs(steps - self.dt).max() > 1e-9 * self.dt:
            raise ParameterError(
                f"a table-driven model needs uniform steps equal to dt = {self.dt!r} s; "
                f"timepts has steps in [{float(steps.min())!r}, {float(steps.max())!r}]"
            )

    #: coefficient planes per table entry (0: no implicit-Euler look-up table)
    table_planes: int = 0

    def fill_table(self, rows: np.ndarray, dt: float, out: np.ndarray) -> None:
        """Fill ``out[p, r * n_c + k]`` with the step-``dt`` coefficients at effective field ``rows[r]``."""
        raise ParameterError(f"{type(self).__name__} has no implicit-Euler coefficient table")

    def table_stepper(self, state: HemState):
        """A function ``advance(u, count) -> (clamped, y)`` stepping ``state`` in place.

        One compiled call per step (quantize, table step, periodic flush) plus the output
        equations on floats, for :class:`~hemkit.models.TableStepper`; ``count`` is the step
        number (flush schedule); ``y`` is a float for one output, else a tuple.
        """
        raise ParameterError("TableStepper needs a table-driven model (build it with table=...)")

    def _table_dt(self, dt: float) -> None:
        if abs(dt - self.dt) > 1e-9 * self.dt:
            raise ParameterError(f"a table-driven model steps by its dt = {self.dt!r} s only, got dt={dt!r}")

    def describe(self) -> str:
        """One-line description (model, rates, method, grid)."""
        ni, nc = self.grid.shape
        tab = "" if self.table is None else f", table={self.table.layout!r}"
        return (
            f"{type(self).__name__}(rates={self.rates!r}, method={self.method!r}{tab}, "
            f"grid {ni}x{nc} ({' x '.join(self._grid_labels)}) [{self.grid.description}], density integral "
            f"{self.grid.density_integral:.6f})"
        )

    __repr__ = describe
