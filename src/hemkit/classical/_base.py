"""Shared contract layer of the classical (rate-independent) hysteresis models.

The models follow hemkit's model contract: ``initial_state``, ``step``, ``simulate`` (a
:class:`~hemkit.models.contract.HysteresisResponse`), ``step_outputs``, ``affine_output`` and an
``invert`` returning an :class:`~hemkit.inverse.InverseResponse`. They are rate-independent:
``dt`` and the time vector only label the samples.
"""

from __future__ import annotations

import functools
import inspect
import warnings
from dataclasses import dataclass

import numpy as np

from .._kernels.search import SF_SIZE, ST_SIZE, ceil_log2
from .._validate import as_finite_array, check_finite, check_int, check_positive, check_timepts
from ..exceptions import HemkitWarning, ParameterError
from ..inverse import InverseResponse
from ..models.contract import HysteresisResponse, ModelContract

__all__ = ["ClassicalCompensator", "ClassicalModel", "ClassicalState"]

#: default number of input levels searched by the bisection inverses (2^12 + 1: 13 evaluations)
DEFAULT_INVERSE_LEVELS = 4097

#: the signal keywords every classical model takes after its own: (name, default, annotation)
_SIGNAL_KEYWORDS = tuple(
    inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=default, annotation=annotation)
    for name, default, annotation in (
        ("dt", None, "float | None"),
        ("input_name", "field", "str"),
        ("input_unit", "V/m", "str"),
        ("output_name", "polarization", "str"),
        ("output_unit", "C/m^2", "str"),
    )
)


def signal_keywords(init):
    """Give a classical model's ``__init__`` the signal keywords ``dt`` and the names and units.

    ``init`` ends in ``**signals`` and receives all five keywords of ``_SIGNAL_KEYWORDS``, defaults
    filled in (hand them to :meth:`ClassicalModel._set_signals`). Its public signature
    (``inspect.signature``, ``help()``) lists them after its own parameters, with their defaults;
    any other keyword raises TypeError as for a plain function.
    """
    own = inspect.signature(init)
    mine = [p for p in own.parameters.values() if p.kind is not inspect.Parameter.VAR_KEYWORD]
    sig = own.replace(parameters=[*mine, *_SIGNAL_KEYWORDS])
    defaults = {p.name: p.default for p in _SIGNAL_KEYWORDS}
    names = {p.name for p in mine if p.kind is not inspect.Parameter.POSITIONAL_ONLY} | defaults.keys()

    @functools.wraps(init)
    def __init__(self, *args, **kwargs):  # noqa: N807 - it is the decorated class's __init__
        unknown = sorted(kwargs.keys() - names)
        if unknown:
            raise TypeError(f"{type(self).__name__}() got an unexpected keyword argument {unknown[0]!r}")
        init(self, *args, **{**defaults, **kwargs})

    __init__.__signature__ = sig
    return __init__


@dataclass
class ClassicalState:
    """State of a classical model at one time.

    Attributes
    ----------
    values : ndarray
        Play-operator outputs z_i (Prandtl-Ishlinskii, in input units) or the alternating
        list of dominant input extrema (Preisach, length ``2 n + 2``; only ``values[:length]``
        is meaningful).
    last_input : float
        The input at this time (NaN before the first input).
    length : int
        Used entries of ``values`` (Preisach memory length; equals ``values.size`` for PI).
    """

    values: np.ndarray
    last_input: float = float("nan")
    length: int = 0

    def copy(self) -> ClassicalState:
        """An independent copy."""
        return ClassicalState(self.values.copy(), self.last_input, self.length)


class ClassicalModel(ModelContract):
    """Contract methods shared by :class:`PrandtlIshlinskii` and :class:`PreisachModel`.

    In contract terms the output is y = offset + S + p0 u with the single integral
    S = sum of weights x integrands (weighted play outputs, or relay weights x relay states),
    so ``output_coefficients`` is K = [[offset, 1]], M = [[p0, 0]] and ``integrals(state,
    weights=basis)`` gives per-basis sums (the adaptive controller's regressors).
    """

    control_input = "field"

    input_names: tuple[str, ...] = ("field",)
    input_units: tuple[str, ...] = ("V/m",)
    output_names: tuple[str, ...] = ("polarization",)
    output_units: tuple[str, ...] = ("C/m^2",)
    integral_names: tuple[str, ...] = ()
    _initial_states: tuple[str, ...] = ()

    @staticmethod
    def _increasing_range(input_range) -> tuple[float, float]:
        """``input_range`` as floats (lo, hi) with lo < hi (+-inf allowed, NaN not)."""
        lo, hi = (float(v) for v in input_range)
        if np.isnan(lo) or np.isnan(hi) or not hi > lo:
            raise ParameterError(f"input_range must be an increasing pair, got {input_range!r}")
        return lo, hi

    def _set_signals(self, signals, **params):
        """Validate and set the signal names, units and ``dt``; record the constructor arguments.

        ``signals`` holds the keywords of :func:`signal_keywords`; ``params`` are the model's own
        constructor arguments. Together they are what :meth:`replace` rebuilds the model from.
        """
        for label in ("input_name", "input_unit", "output_name", "output_unit"):
            v = signals[label]
            if not isinstance(v, str) or not v:
                raise ParameterError(f"{label} must be a non-empty string, got {v!r}")
        self.input_names, self.input_units = (signals["input_name"],), (signals["input_unit"],)
        self.output_names, self.output_units = (signals["output_name"],), (signals["output_unit"],)
        dt = signals["dt"]
        self.dt = None if dt is None else check_positive("dt", dt)
        self._init_kwargs = dict(params, **signals)
        self._init_kwargs["dt"] = self.dt

    # -------------------------------------------------------------- hooks of the subclasses
    def _run(self, u: np.ndarray, state: ClassicalState) -> np.ndarray:
        """Advance ``state`` in place over inputs ``u``; return the hysteretic sums (n_times,)."""
        raise NotImplementedError

    def _linear(self, u):
        """Offset + p0 u (the non-hysteretic part of the output)."""
        return self.offset + self.linear_weight * u

    def _check_range(self, u: np.ndarray, where: str) -> int:
        """Count (and warn about) inputs outside ``input_range``."""
        lo, hi = self.input_range
        span = hi - lo
        out = int(np.count_nonzero((u < lo - 1e-9 * span) | (u > hi + 1e-9 * span)))
        if out:
            warnings.warn(
                f"{out} {where} sample(s) lie outside the model's input range [{lo:.6g}, {hi:.6g}] "
                f"{self.input_units[0]} (the range it was identified on); its outputs there are "
                "extrapolations (count: resp.n_clamped)",
                HemkitWarning,
                stacklevel=3,
            )
        return out

    # -------------------------------------------------------------- contract
    def initial_state(self, kind=None) -> ClassicalState:
        """A state by name, a copy of a :class:`ClassicalState`, or (PI) an array of play outputs."""
        if kind is None:
            kind = self._initial_states[0]
        if isinstance(kind, ClassicalState):
            self._check_state(kind)
            return kind.copy()
        return self._named_or_array_state(kind)

    def _check_state(self, state) -> ClassicalState:
        if not isinstance(state, ClassicalState):
            raise ParameterError(f"state must be a ClassicalState, got {type(state).__name__}")
        if state.values.shape != self.state_shape:
            raise ParameterError(f"state has shape {state.values.shape}, this model needs {self.state_shape}")
        return state

    def simulate(self, timepts, inputs, initial_state=None) -> HysteresisResponse:
        """Run the model over ``inputs`` (rate-independent: ``timepts`` only labels samples).

        Parameters
        ----------
        timepts : array_like, shape (n_times,)
            Strictly increasing times [s].
        inputs : array_like, shape (n_times,) or (1, n_times)
            The input signal (units ``input_units``).
        initial_state : str, array or ClassicalState, optional
            See :meth:`initial_state`.

        Returns
        -------
        HysteresisResponse
            ``integrals`` holds the hysteretic part of the output (sum of weighted plays or
            relays); ``n_clamped`` counts inputs outside ``input_range``.
        """
        t = check_timepts(timepts)
        u = as_finite_array("inputs", inputs)
        if u.ndim == 2 and u.shape[0] == 1:
            u = u[0]
        if u.ndim != 1 or u.size != t.size:
            raise ParameterError(f"inputs must have shape ({t.size},) to match timepts, got {u.shape}")
        outside = self._check_range(u, "input")
        state = self.initial_state(initial_state)
        sums = self._run(np.ascontiguousarray(u), state)
        return HysteresisResponse(
            timepts=t,
            inputs=u[None, :].copy(),
            outputs=(self._linear(u) + sums)[None, :],
            output_names=self.output_names,
            output_units=self.output_units,
            integrals=sums[None, :],
            integral_names=self.integral_names,
            final_state=state,
            method="rate_independent",
            rates="",
            n_clamped=outside,
            input_names=self.input_names,
            input_units=self.input_units,
        )

    def step(self, u, state: ClassicalState):
        """Advance one sample to input ``u``; return ``(y, new_state)`` (``state`` is kept)."""
        v = check_finite("u", u)
        new = self._check_state(state).copy()
        s = self._run(np.array([v]), new)
        return float(self._linear(v) + s[0]), new

    def step_outputs(self, candidates, state: ClassicalState, dt: float | None = None) -> np.ndarray:
        """Outputs one sample ahead of ``state`` for each candidate input; shape (1, n).

        ``dt`` is accepted for the contract and ignored (the model is rate-independent).
        """
        c = as_finite_array("candidates", candidates).reshape(-1)
        self._check_state(state)
        return self._eval_candidates(c, state)[None, :]

    def output_coefficients(self, inputs=None):
        """(K, M) = ([[offset, 1]], [[p0, 0]]): y = K [1, S] + u M [1, S]."""
        return np.array([[self.offset, 1.0]]), np.array([[self.linear_weight, 0.0]])

    def replace(self, **params):
        """A new model with some constructor arguments changed (e.g. ``linear_weight=...``)."""
        unknown = sorted(set(params) - set(self._init_kwargs))
        if unknown:
            raise ParameterError(
                f"unknown parameter(s) {', '.join(map(repr, unknown))} for {type(self).__name__}; "
                f"valid: {', '.join(self._init_kwargs)}"
            )
        return type(self)(**{**self._init_kwargs, **params})

    def _replaced(self, material, densities, material_changed):  # pragma: no cover - replace() overrides
        raise NotImplementedError

    # -------------------------------------------------------------- inverse
    def _levels(self, n_levels, input_range):
        m = check_int("n_levels", n_levels, minimum=2)
        lo, hi = (
            self.input_range if input_range is None else (check_finite("input_range", v) for v in input_range)
        )
        if not (np.isfinite(lo) and np.isfinite(hi)):  # the default (-inf, inf) gave NaN inputs
            raise ParameterError(
                f"the inverse searches levels over input_range, which must be finite, got ({lo!r}, {hi!r}); "
                "pass input_range=(lo, hi) here or when building the model"
            )
        if not hi > lo:
            raise ParameterError(f"input_range must be increasing, got ({lo!r}, {hi!r})")
        return np.linspace(lo, hi, m)

    def invert(
        self,
        timepts,
        targets,
        *,
        initial_state=None,
        n_levels: int = DEFAULT_INVERSE_LEVELS,
        input_range=None,
        ytol: float = 0.0,
    ) -> InverseResponse:
        """Inputs that make the model track ``targets`` (bisection over quantized inputs).

        Parameters
        ----------
        timepts, targets : array_like, shape (n_times,)
            Times [s] (labels only) and desired outputs; ``targets[0]`` is not inverted.
        initial_state : optional
            As for :meth:`simulate`.
        n_levels : int, default 4097
            Quantized inputs M searched, evenly spaced over ``input_range``; at most
            ceil(log2(M + 1)) read-only evaluations per step (13 for the default).
        input_range : (float, float), optional
            Default the model's ``input_range``.
        ytol : float, default 0
            Stop a step's search once |y - target| <= ytol.

        Returns
        -------
        InverseResponse
        """
        t = check_timepts(timepts)
        y = as_finite_array("targets", targets, ndim=1)
        if y.size != t.size:
            raise ParameterError(f"targets has {y.size} samples but timepts has {t.size}; they must match")
        if not (np.isfinite(ytol) and ytol >= 0):
            raise ParameterError(f"ytol must be a finite number >= 0, got {ytol!r}")
        self._check_monotone()
        levels = self._levels(n_levels, input_range)
        state = self.initial_state(initial_state)
        u0 = state.last_input if np.isfinite(state.last_input) else 0.5 * (levels[0] + levels[-1])
        n = y.size - 1
        out_u, out_y = np.empty(n), np.empty(n)
        calls, flags = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.uint8)
        self._invert_kernel(
            np.ascontiguousarray(y[1:]), levels, state, float(ytol), out_u, out_y, calls, flags
        )
        y0 = self.step(u0, self.initial_state(initial_state))[0] if np.isfinite(state.last_input) else y[0]
        resp = InverseResponse(
            timepts=t,
            targets=y,
            inputs=np.concatenate([[out_u[0] if n else u0], out_u]),
            outputs=np.concatenate([[y0], out_y]),
            forward_calls=np.concatenate([[0], calls]),
            infeasible=np.concatenate([[False], (flags & 1) > 0]),
            nonmonotone=np.concatenate([[False], (flags & 2) > 0]),
            exact=np.zeros(y.size, bool),
            levels=np.concatenate([[-1], np.rint((out_u - levels[0]) / (levels[1] - levels[0]))]).astype(int),
            final_state=state,
            output_name=self.output_names[0],
            input_name=self.input_names[0],
            worst_case_calls=int(ceil_log2(levels.size + 1)),
        )
        bad = int(resp.infeasible.sum())
        if bad:
            warnings.warn(
                f"{bad} target(s) were outside what any input level reaches; the saturating "
                "input was returned (flag: resp.infeasible)",
                HemkitWarning,
                stacklevel=2,
            )
        return resp

    @staticmethod
    def _search_arrays():
        return np.zeros(ST_SIZE, dtype=np.int64), np.zeros(SF_SIZE)

    def _check_monotone(self) -> None:
        """Raise if the output is not monotone in the input (the bisection needs it)."""


class ClassicalCompensator:
    """Streaming inverse compensator: ``u = comp.step(y_desired)`` per sample.

    Uses the model's exact inverse operator where it has one (classical PI), otherwise the
    bounded bisection of :meth:`ClassicalModel.invert`. The model state follows the accepted
    inputs; ``comp.last`` holds the model output reached at the last call.

    Examples
    --------
    >>> import numpy as np
    >>> from hemkit.classical import PrandtlIshlinskii
    >>> pi = PrandtlIshlinskii([0.5, 1.0], [0.4, 0.2], linear_weight=1.0, input_range=(-2, 2))
    >>> comp = ClassicalCompensator(pi)
    >>> u = comp.step(0.7)
    >>> bool(abs(comp.last["output"] - 0.7) < 1e-12)
    True
    """

    def __init__(self, model: ClassicalModel, *, initial_state=None, n_levels: int = DEFAULT_INVERSE_LEVELS):
        self.model = model
        self._state = model.initial_state(initial_state)
        self._exact = getattr(model, "has_exact_inverse", False)
        if self._exact:
            self._inverse = model.inverse()
            self._inv_state = model.inverse_state(self._state)
        else:
            self._levels = model._levels(n_levels, None)
        self.worst_case_calls = 0 if self._exact else int(ceil_log2(self._levels.size + 1))
        self.last: dict = {}

    def step(self, y_desired: float) -> float:
        """The input that makes the model's next output ``y_desired`` (or the closest level)."""
        y = check_finite("y_desired", y_desired)
        if self._exact:
            u, self._inv_state = self._inverse.step(y, self._inv_state)
            out, self._state = self.model.step(u, self._state)
            self.last = {"output": out, "forward_calls": 0, "infeasible": False}
            return u
        o_u, o_y = np.empty(1), np.empty(1)
        calls, flags = np.empty(1, dtype=np.int64), np.empty(1, dtype=np.uint8)
        self.model._invert_kernel(np.array([y]), self._levels, self._state, 0.0, o_u, o_y, calls, flags)
        self.last = {
            "output": float(o_y[0]),
            "forward_calls": int(calls[0]),
            "infeasible": bool(flags[0] & 1),
        }
        return float(o_u[0])
