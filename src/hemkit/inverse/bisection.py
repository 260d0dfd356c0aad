"""Bisection inverse of a table-driven HEM model (seed Algorithms 1, 2 and 4, generalised).

At each time step the inverse finds the quantized input whose one-step-ahead output is
closest to the target, evaluating every candidate from the committed state and committing
only the accepted one. The output must be monotone in the input at a fixed time; the search
range is chosen accordingly (90-degree strain: E >= 0, seed Remark 6; SMA strain: T above
``monotone_temperature_min``). Cost per step: at most ceil(log2(M + 1)) read-only forward
evaluations for M levels (n + 1 for M = 2^n + 1), then one state update with the accepted
input (the structure of the C reference's inverse).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._kernels import inverse as _k
from .._kernels import realtime as _kr
from .._kernels import tracking as _kt
from .._kernels.search import ceil_log2
from .._validate import as_finite_array, as_real_scalar, check_choice, check_finite, check_int, check_timepts
from ..exceptions import HemkitWarning, ParameterError
from ..models import realtime as _rt
from ..models.base import HemState, HysteresisModel
from .contract import ContractStreaming, invert_contract

__all__ = ["ContractCompensator", "InverseCompensator", "InverseResponse", "invert",
           "worst_case_forward_calls"]  # fmt: skip


def worst_case_forward_calls(n_levels: int) -> int:
    """ceil(log2(M + 1)): the most forward evaluations per step over M levels.

    Examples
    --------
    >>> worst_case_forward_calls(257)  # M = 2^8 + 1
    9
    """
    return int(ceil_log2(check_int("n_levels", n_levels, minimum=1) + 1))


@dataclass(frozen=True)
class InverseResponse:
    """Result of :func:`invert`.

    Attributes
    ----------
    timepts, targets : ndarray, shape (n_times,)
    inputs : ndarray, shape (n_times,)
        The inputs found (field [V/m] or temperature [K]); ``inputs[0]`` repeats ``inputs[1]``
        (the output at ``timepts[0]`` is set by the initial state).
    outputs : ndarray, shape (n_times,)
        Outputs the model produces with ``inputs`` (one-step-ahead values of the search).
    residuals : ndarray
        ``outputs - targets``.
    forward_calls : ndarray of int, shape (n_times,)
        Read-only forward evaluations per step (0 at ``timepts[0]``); the accepted input is
        then applied to the state once. At most ``worst_case_calls`` = ceil(log2(M + 1)).
    infeasible, nonmonotone, exact : ndarray of bool
        Per-sample flags: target outside what any level can produce at that step (the
        saturating input is returned); a bracket contradicting monotonicity was seen (the best
        input evaluated is returned); the target was met exactly through the output's linear
        term in the unquantized input.
    levels : ndarray of int
        Table level of each input.
    final_state : HemState
    """

    timepts: np.ndarray
    targets: np.ndarray
    inputs: np.ndarray
    outputs: np.ndarray
    forward_calls: np.ndarray
    infeasible: np.ndarray
    nonmonotone: np.ndarray
    exact: np.ndarray
    levels: np.ndarray
    final_state: HemState = field(repr=False)
    output_name: str = ""
    input_name: str = ""
    worst_case_calls: int = 0

    @property
    def residuals(self) -> np.ndarray:
        """Outputs - targets."""
        return self.outputs - self.targets

    @property
    def mean_forward_calls(self) -> float:
        """Average forward evaluations per inverted step."""
        return float(self.forward_calls[1:].mean()) if self.forward_calls.size > 1 else 0.0

    def to_csv(self, path) -> Path:
        """Write time, target, input, output, calls and flags as CSV; return the path."""
        from ..io import write_csv  # unique temporary file + atomic rename, compiled formatting

        cols = ["time_s", f"target_{self.output_name}", f"input_{self.input_name}",
                f"output_{self.output_name}", "forward_calls", "infeasible", "nonmonotone",
                "exact"]  # fmt: skip
        data = np.vstack([self.timepts, self.targets, self.inputs, self.outputs, self.forward_calls,
                          self.infeasible, self.nonmonotone, self.exact])  # fmt: skip
        return write_csv(Path(path), cols, data, int_columns=(4, 5, 6, 7))


class _Plan:
    """Everything the kernel needs for one model/output/range, validated once (asks the model)."""

    def __init__(self, model, output, input_range, exact, ytol, warm_start, warm_half_width):
        if not hasattr(model, "inverse_binding"):
            raise ParameterError(f"no inverse for {type(model).__name__}: it has no inverse_binding()")
        self.model = model
        self.levels = model.inverse_levels()  # QuantizedInputs of the controlled input
        output = output or model.output_names[-1]
        check_choice("output", output, model.output_names)
        self.output, self.input_name = output, model.control_input
        self.n_other = len(model.input_names) - 1
        self.input_range = None if input_range is None else tuple(
            check_finite("input_range", v) for v in input_range)  # fmt: skip
        self.exact = bool(exact)
        self.tol = float(ytol)
        self.warm = bool(warm_start)
        self.half = check_int("warm_half_width", warm_half_width, minimum=1)
        self.lev0 = self.m = self.worst = None

    def check_fixed(self, fixed):
        if self.n_other and fixed is None:
            others = [n for n in self.model.input_names if n != self.input_name]
            raise ParameterError(
                f"the {self.input_name} inverse of {type(self.model).__name__} needs the (constant) "
                f"{', '.join(others)} (argument stress=...)"
            )

    def prepare(self, fixed) -> None:
        """Search range (the model's monotone range, or input_range inside it) for ``fixed``."""
        lo, hi, self.direction, reason = self.model.monotone_range(self.output, fixed)
        q = self.levels
        if self.input_range is None:
            rng = (max(lo, q.minimum), min(hi, q.maximum))
        else:
            rng = self.input_range
            if min(rng) < lo - 1e-9 * max(1.0, abs(lo)) or max(rng) > hi + 1e-9 * max(1.0, abs(hi)):
                raise ParameterError(f"{reason}; use an input_range within [{lo:.6g}, {hi:.6g}]")
        levels = q.levels
        idx = np.nonzero((levels >= rng[0] - 1e-9 * abs(rng[0])) & (levels <= rng[1] + 1e-9 * abs(rng[1])))[0]
        if idx.size < 2:
            raise ParameterError(f"input_range {rng} holds fewer than 2 {self.input_name} levels")
        self.lev0, self.m = int(idx[0]), int(idx.size)
        self.worst = worst_case_forward_calls(self.m)


def _bind(plan: _Plan, state: HemState, dts: np.ndarray, fixed=None):
    """Search range and the model's kernel binding for ``state`` (views into its arrays)."""
    plan.prepare(fixed)
    return plan.model.inverse_binding(plan.output, state, dts, fixed)


def _run(plan: _Plan, b, targets: np.ndarray, state: HemState, hist: np.ndarray):
    """Run the kernel; ``state`` and ``hist`` (last two levels) are updated in place."""
    n = targets.size
    out_u = np.empty(n)
    out_y = np.empty(n)
    calls = np.empty(n, dtype=np.int64)
    flags = np.empty(n, dtype=np.uint8)
    levels = np.empty(n, dtype=np.int64)
    q = plan.levels
    exact = plan.exact and not b.quantized
    settings = np.array([q.n_levels, q.rounding_code, plan.lev0, plan.m, exact, b.quantized, plan.warm,
                         plan.half], dtype=np.int64)  # fmt: skip
    settings_f = np.array([q.minimum, q.step, plan.direction, plan.tol])
    b.loop(*b.slots, targets, settings, settings_f, b.kc, b.mc, hist, out_u, out_y, calls, flags, levels)
    state.previous, state.previous_step = None, 0.0
    return out_u, out_y, calls, flags, levels


def invert(model: HysteresisModel, timepts, targets, *, initial_state=None, output: str | None = None,
           input_range=None, exact: bool = True, ytol: float = 0.0, warm_start: bool = False,
           warm_half_width: int = 2, stress=None,
           n_levels: int | None = None) -> InverseResponse:  # fmt: skip
    """Find inputs that make ``model`` track ``targets`` (bisection per time step).

    Every model that keeps the contract is accepted: table-driven HEM models through their
    compiled binding (below); models without one (the classical Prandtl-Ishlinskii and
    Preisach models, a model of your own) through :mod:`hemkit.inverse.contract`, which
    searches ``n_levels`` evenly spaced inputs over a finite ``input_range``.

    Parameters
    ----------
    model : contract model
        Ferroelectric180, Ferroelectric90 (table-driven), ShapeMemoryAlloy (table='rates'),
        or any model without ``inverse_binding`` (see above).
    timepts : array_like, shape (n_times,)
        Times [s] (uniform and equal to ``model.dt`` for table-driven ferroelectric models).
    targets : array_like, shape (n_times,)
        Desired outputs; ``targets[0]`` is not inverted (set by the initial state).
    initial_state : optional
        As for :meth:`HysteresisModel.simulate`.
    output : str, optional
        'polarization' (180-degree), 'strain' (default) or 'polarization' (90-degree), 'strain'
        (SMA).
    input_range : (float, float), optional
        Inputs searched; default the full quantized range, E >= 0 for the 90-degree strain
        (Remark 6), T >= ``monotone_temperature_min`` for the SMA strain.
    exact : bool, default True
        Use the output's linear term in the unquantized input to meet targets exactly
        (Algorithm 1, line 15; also the 90-degree outputs). No effect for the SMA.
    ytol : float, default 0
        Stop a step's search early when |y - target| <= ytol (Algorithm 2's errtol).
    warm_start : bool, default False
        Probe a window of ``warm_half_width`` levels first, centred on the linear
        extrapolation of the last two levels (beyond the seed); the probe order keeps the
        worst-case bound, and the exactness is unchanged.
    stress : float or array_like, optional
        SMA only: the tabulated stress [Pa] per step (constant or array of n_times).
    n_levels : int, optional
        Models without a table binding only: evenly spaced inputs searched over
        ``input_range`` (default 4097); a table-driven model searches its table's levels.

    Returns
    -------
    InverseResponse

    Raises
    ------
    ParameterError
        If ``targets`` and ``timepts`` differ in length, ``ytol`` is not a finite number >= 0, or
        ``n_levels`` is given for a table-driven model.
    """
    if not hasattr(model, "inverse_binding"):  # no table binding: the contract's generic inverse
        return invert_contract(model, timepts, targets, response_type=InverseResponse,
                               initial_state=initial_state, output=output, input_range=input_range,
                               ytol=ytol, n_levels=n_levels, stress=stress)  # fmt: skip
    if n_levels is not None:
        raise ParameterError("n_levels applies to models without a look-up table; this one searches "
                             "its table's levels")  # fmt: skip
    t = check_timepts(timepts)
    y = as_finite_array("targets", targets, ndim=1)
    if y.size != t.size:
        raise ParameterError(f"targets has {y.size} samples but timepts has {t.size}; they must match")
    if ytol < 0 or not np.isfinite(ytol):
        raise ParameterError(f"ytol must be a finite number >= 0, got {ytol!r}")
    plan = _Plan(model, output, input_range, exact, ytol, warm_start, warm_half_width)
    plan.check_fixed(stress)
    state = model.initial_state(initial_state)
    fixed = (
        None if stress is None else np.broadcast_to(as_finite_array("stress", stress), t.shape).astype(float)
    )
    hist = np.full(2, -1, dtype=np.int64)
    binding = _bind(plan, state, np.diff(t), None if fixed is None else fixed[1:])
    u, yo, calls, flags, levels = _run(plan, binding, np.ascontiguousarray(y[1:]), state, hist)
    inputs = np.concatenate([[u[0]], u])
    resp = InverseResponse(
        **_response_fields(model, plan, t, y, inputs, yo, calls, flags, state, initial_state, fixed),
        levels=np.concatenate([[levels[0]], levels]),
    )
    _warn_flags(resp)
    return resp


def _response_fields(model, plan, t, y, inputs, yo, calls, flags, state, initial_state, fixed) -> dict:
    """The :class:`InverseResponse` fields of a kernel run (outputs from step 1) but ``levels``.

    Step 0 is prepended: its output is simulated from ``initial_state`` with ``inputs[0]``, no
    forward calls and no flags. Shared by :func:`invert` and ``tracking.invert_tracking``.
    """
    x0 = model.initial_state(initial_state)
    first = model.full_inputs(inputs[:2], None if fixed is None else fixed[:2])
    y0 = model.simulate(t[:2], first, x0).output(plan.output)[0]
    fl = np.concatenate([[0], flags])
    return dict(
        timepts=t, targets=y, inputs=inputs, outputs=np.concatenate([[y0], yo]),
        forward_calls=np.concatenate([[0], calls]), infeasible=(fl & _k.INFEASIBLE) > 0,
        nonmonotone=(fl & _k.NONMONOTONE) > 0, exact=(fl & _k.EXACT) > 0, final_state=state,
        output_name=plan.output, input_name=plan.input_name, worst_case_calls=plan.worst,
    )  # fmt: skip


def _warn_flags(resp) -> None:
    """HemkitWarning for infeasible targets and non-monotone brackets, at the inverse's caller.

    A step flagged both ways (the search ran past an end level of a non-monotone bracket) is
    said as "not reached", not as saturated: on an output that is not monotone in the input, a
    level the bisection did not evaluate may still reach the target.
    """
    both = resp.infeasible & resp.nonmonotone
    n_sat = int((resp.infeasible & ~both).sum())
    if n_sat:
        warnings.warn(f"{n_sat} target(s) were infeasible at their step; the saturating input was "
                      "returned (flag: resp.infeasible)", HemkitWarning, stacklevel=3)  # fmt: skip
    if both.any():
        warnings.warn(f"{int(both.sum())} target(s) were not reached where the bracket was non-monotone "
                      "(a level the bisection did not evaluate may reach them); the best input "
                      "evaluated was returned (flags: resp.infeasible, resp.nonmonotone)", HemkitWarning,
                      stacklevel=3)  # fmt: skip
    n_non = int((resp.nonmonotone & ~both).sum())
    if n_non:
        warnings.warn(f"{n_non} step(s) met a non-monotone bracket; the best "
                      "input evaluated was returned (flag: resp.nonmonotone)", HemkitWarning,
                      stacklevel=3)  # fmt: skip


#: ``search`` options of :class:`InverseCompensator`
SEARCHES = ("bisection", "tracking")


def tracking_worst_case(m: int) -> int:
    """Bound on the evaluations of one step of the one-step secant search over ``m`` levels.

    The search (``_kernels/tracking._solve``) keeps the gap bracket (a, b) over the m + 1 gaps
    and evaluates strictly inside it, so every evaluation narrows it by at least one gap: at
    most m evaluations. Of any three evaluations after the first, one halves it (two secant
    proposals in a row that do not halve it are followed by a bisection), and ceil(log2(m + 1))
    + 1 halvings close any bracket: at most 3 (ceil(log2(m + 1)) + 1) + 1. The smaller bound is
    returned. This is a guarantee, not a typical count (1.3-1.9 on the benchmark cases,
    docs/tracking-inverse.md): for a budget set by the worst case keep the bisection.

    Examples
    --------
    >>> tracking_worst_case(257)
    31
    >>> tracking_worst_case(5)
    5
    """
    return int(min(m, 3 * (ceil_log2(m + 1) + 1) + 1))


class InverseCompensator:
    """Streaming inverse: ``u = comp.step(y_desired)`` per control step, fixed worst-case cost.

    Parameters are those of :func:`invert`; the model is advanced with the accepted input
    at every call. ``comp.last`` holds the achieved output, forward calls and flags of the last
    call; ``snapshot()`` / ``restore()`` save and load the internal state.

    ``search='tracking'`` (table-driven ferroelectric models) replaces the bisection by the
    one-step safeguarded secant search of :func:`hemkit.inverse.invert_tracking` (rate penalty
    0): it starts at the previous level and remembers the slope, so it needs fewer
    evaluations on a smooth target (about 1.3-1.9 against 3.3-3.9 for the warm bisection,
    docs/tracking-inverse.md) and picks the same level on a monotone output; its worst case is
    larger (:func:`tracking_worst_case`, in ``worst_case_calls``). ``warm_start`` does not
    apply to it. :meth:`restore` clears its slope memory.

    Raises
    ------
    ParameterError
        If the model has no fixed ``dt``, ``ytol`` is not a finite number >= 0, ``search`` is
        not 'bisection' or 'tracking', or ``search='tracking'`` is asked of a model without the
        flat real-time buffer.

    Notes
    -----
    Everything is validated at construction. For the table-driven ferroelectric models the
    compensator is one flat buffer (:attr:`buffer`, ``hemkit.models.realtime.realtime_buffer``)
    and :meth:`step` one call of the compiled :func:`~hemkit.models.realtime.stream_invert`
    through numba's entry point (the same search as :func:`invert`, the active band when the
    table uses it); a user's ``@njit`` loop can call ``stream_invert(y, comp.buffer)`` itself
    (``stream_track`` for ``search='tracking'``).
    A non-finite target raises ParameterError and leaves the state untouched; use
    :meth:`checked_step` to reject bools and strings too. Other models (SMA, the 90-degree
    'hemtool' strain) run the batch kernel on one sample per call.

    Examples
    --------
    >>> import hemkit as hk
    >>> m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 64), dt=1e-3, table="shifted")
    >>> comp = InverseCompensator(m, initial_state="poled")
    >>> u = comp.step(0.31)      # C/m^2 -> V/m
    >>> comp.last["exact"], comp.last["forward_calls"] <= comp.worst_case_calls
    (True, True)
    """

    def __new__(cls, model=None, **options):
        """A :class:`~hemkit.inverse.contract.ContractCompensator` for a model without a binding."""
        # model is None when copy/pickle re-create an instance: keep its class then
        if cls is InverseCompensator and model is not None and not hasattr(model, "inverse_binding"):
            cls = ContractCompensator
        return super().__new__(cls)

    def __init__(self, model: HysteresisModel, *, initial_state=None, output=None, input_range=None,
                 exact=True, ytol=0.0, warm_start=False, warm_half_width=2, stress=None,
                 search="bisection"):  # fmt: skip
        check_choice("search", search, SEARCHES)
        self.search = search
        self._plan = _Plan(model, output, input_range, exact, ytol, warm_start, warm_half_width)
        self._plan.check_fixed(stress)
        if model.dt is None:
            raise ParameterError("InverseCompensator needs the model's fixed dt")
        if ytol < 0 or not np.isfinite(ytol):
            raise ParameterError(f"ytol must be a finite number >= 0, got {ytol!r}")
        self.model = model
        self._state = model.initial_state(initial_state)
        self._hist = np.full(2, -1, dtype=np.int64)
        self._fixed = None if stress is None else np.array([check_finite("stress", stress)])
        self._dts = np.array([model.dt])
        self._binding = _bind(self._plan, self._state, self._dts, self._fixed)
        self.worst_case_calls = self._plan.worst
        self._last: dict = {}
        self._buffer = None
        if not self._binding.quantized and self._fixed is None:
            self._buffer = _rt.realtime_buffer(model, self._state)
        if search == "tracking" and self._buffer is None:
            raise ParameterError("search='tracking' needs a table-driven ferroelectric model with outputs "
                                 "affine in the input (the flat real-time buffer); use search='bisection'")
        if self._buffer is not None:
            self._setup_buffer()
            self._fn = _rt.compiled_entry(_kr.stream_track if search == "tracking" else _kr.stream_invert)
            self.step = _fast_invert(self._fn, self._buffer)
        else:
            self.step = self._step_batch
        if search == "tracking":
            self.worst_case_calls = tracking_worst_case(self._plan.m)

    def _setup_buffer(self) -> None:
        b, plan = self._buffer, self._plan
        b[_kr.I_LEV0] = plan.lev0
        b[_kr.I_M] = plan.m
        b[_kr.I_EXACT] = 1.0 if plan.exact else 0.0
        b[_kr.I_WARM] = 1.0 if plan.warm else 0.0
        b[_kr.I_HALF] = plan.half
        b[_kr.I_DIRECTION] = plan.direction
        b[_kr.I_TOL] = plan.tol
        b[_kr.I_ROW] = self.model.output_names.index(plan.output)
        b[_kr.I_SEARCH] = _kr.SEARCH_TRACKING if self.search == "tracking" else _kr.SEARCH_BISECTION
        o = int(b[_kr.O_TI])
        ti = b[o : o + _kr.N_TRACK_INT].view(np.int64)
        ti[[_kt.TI_N_LEVELS, _kt.TI_ROUNDING, _kt.TI_LEV0, _kt.TI_M, _kt.TI_EXACT]] = [
            plan.levels.n_levels, plan.levels.rounding_code, plan.lev0, plan.m, plan.exact]  # fmt: skip
        o = int(b[_kr.O_TF])
        b[o + _kt.TF_U_MIN] = plan.levels.minimum
        b[o + _kt.TF_STEP] = plan.levels.step
        b[o + _kt.TF_DIRECTION] = plan.direction
        b[o + _kt.TF_TOL] = plan.tol
        self._set_hist(self._hist)

    def _set_hist(self, hist) -> None:
        o = int(self._buffer[_kr.O_ST])
        self._buffer[o : o + _kr.N_SEARCH_INT].view(np.int64)[_kr.ST_SIZE :] = hist

    def _get_hist(self) -> np.ndarray:
        o = int(self._buffer[_kr.O_ST])
        return self._buffer[o : o + _kr.N_SEARCH_INT].view(np.int64)[_kr.ST_SIZE :].copy()

    @property
    def buffer(self):
        """The flat buffer :func:`~hemkit.models.realtime.stream_invert` works on (or None)."""
        return getattr(self, "_buffer", None)

    @property
    def last(self) -> dict:
        """Achieved output, forward calls and flags of the last step."""
        b = getattr(self, "_buffer", None)  # subclasses without the flat buffer keep a dict
        if b is None or b[_kr.H_COUNT] == 0:
            return getattr(self, "_last", {})
        f = int(b[_kr.I_FLAGS])
        return {"output": float(b[_kr.H_Y0 + int(b[_kr.I_ROW])]), "forward_calls": int(b[_kr.I_CALLS]),
                "infeasible": bool(f & _k.INFEASIBLE), "nonmonotone": bool(f & _k.NONMONOTONE),
                "exact": bool(f & _k.EXACT)}  # fmt: skip

    @last.setter
    def last(self, value: dict) -> None:
        self._last = value

    def step(self, y_desired: float) -> float:
        """The input for the next step that makes the output closest to ``y_desired``."""
        if y_desired.__class__ is not float:
            y_desired = _as_target(y_desired)
        try:
            u = self._fn(y_desired, self._buffer)
        except (TypeError, ValueError):
            raise ParameterError(f"y_desired must be one real number, got {y_desired!r}") from None
        if u != u:  # non-finite target: rejected by the kernel, state unchanged
            raise ParameterError(f"y_desired must be finite, got {y_desired!r}")
        return u

    def __deepcopy__(self, memo):
        """An independent copy: its own buffer, and a fast step bound to that buffer."""
        return _rt._deepcopy_rebinding(self, memo, lambda new: _fast_invert(new._fn, new._buffer))

    def checked_step(self, y_desired) -> float:
        """:meth:`step` after validating ``y_desired`` (one finite real number)."""
        if isinstance(y_desired, bool | str | bytes) or np.ndim(y_desired) != 0:
            raise ParameterError(f"y_desired must be one real number, got {y_desired!r}")
        return self.step(check_finite("y_desired", y_desired))

    def _step_batch(self, y_desired: float) -> float:
        y = np.array([check_finite("y_desired", y_desired)])
        u, yo, calls, flags, _ = _run(self._plan, self._binding, y, self._state, self._hist)
        f = int(flags[0])
        self._last = {"output": float(yo[0]), "forward_calls": int(calls[0]),
                      "infeasible": bool(f & _k.INFEASIBLE), "nonmonotone": bool(f & _k.NONMONOTONE),
                      "exact": bool(f & _k.EXACT)}  # fmt: skip
        return float(u[0])

    def snapshot(self) -> tuple:
        """A copy of the internal state (model state, last two levels of the warm start)."""
        if self._buffer is not None:
            return _rt.state_of(self._buffer, self._state.fractions.shape), self._get_hist()
        return self._state.copy(), self._hist.copy()

    def restore(self, snap: tuple) -> None:
        """Load a :meth:`snapshot`."""
        state, hist = snap
        self._state = self.model.initial_state(state)
        self._hist = np.array(hist, dtype=np.int64).reshape(2)
        if self._buffer is not None:
            _rt.load_state(self._buffer, self._state.fractions)
            self._set_hist(self._hist)
            self._buffer[_kr.I_SLOPE] = np.nan  # the secant search's slope memory starts afresh
            return
        self._binding = _bind(self._plan, self._state, self._dts, self._fixed)


class ContractCompensator(ContractStreaming, InverseCompensator):
    """:class:`InverseCompensator` of a contract model without a table binding (``contract.py``)."""


def _as_target(y) -> float:
    """One real number from ``y`` (the desired output), else ParameterError."""
    return as_real_scalar("y_desired", y)


def _fast_invert(fn, buf):
    """The per-call path (``models.realtime.fast_call``): no attribute look-ups."""
    return _rt.fast_call(fn, buf, _as_target, "y_desired", InverseCompensator.step.__doc__)
