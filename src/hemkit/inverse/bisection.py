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
from .._kernels.search import ceil_log2
from .._validate import as_finite_array, check_choice, check_finite, check_int, check_timepts
from ..exceptions import HemkitWarning, InversionError, ParameterError
from ..models.base import HemState, HysteresisModel
from ..models.ferro90 import Ferroelectric90
from ..models.ferro180 import Ferroelectric180
from ..models.sma import ShapeMemoryAlloy

__all__ = ["InverseCompensator", "InverseResponse", "invert", "worst_case_forward_calls"]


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


def _affine(fun, scale: float, n_int: int):
    """(k, m) with fun(u, S) = k0 + k1 S1 + k2 S2 + u (m0 + m1 S1 + m2 S2), checked."""
    basis = [np.zeros(n_int)] + [np.eye(n_int)[i] for i in range(n_int)]
    f0 = [float(fun(0.0, *b)) for b in basis]
    f1 = [float(fun(scale, *b)) for b in basis]
    k = np.zeros(3)
    m = np.zeros(3)
    k[0] = f0[0]
    m[0] = (f1[0] - f0[0]) / scale
    for i in range(n_int):
        k[i + 1] = f0[i + 1] - f0[0]
        m[i + 1] = (f1[i + 1] - f0[i + 1]) / scale - m[0]
    probe = np.array([0.37, 0.58])[:n_int]
    u = 0.61 * scale
    want = float(fun(u, *probe))
    got = k[0] + k[1 : 1 + n_int] @ probe + u * (m[0] + m[1 : 1 + n_int] @ probe)
    if not np.isclose(got, want, rtol=1e-9, atol=1e-14 * max(1.0, abs(want))):
        raise InversionError("the model's output is not affine in (input, integrals); no inverse")
    return k, m


class _Plan:
    """Everything the kernels need for one model/output/range, validated once."""

    def __init__(self, model, output, input_range, exact, ytol, warm_start, warm_half_width,
                 stress):  # fmt: skip
        self.model = model
        if isinstance(model, ShapeMemoryAlloy):
            self._plan_sma(model, output, input_range, ytol, stress)
        elif isinstance(model, Ferroelectric180 | Ferroelectric90):
            self._plan_ferro(model, output, input_range, exact, ytol)
        else:
            raise ParameterError(f"no inverse for {type(model).__name__}")
        self.warm = bool(warm_start)
        self.half = check_int("warm_half_width", warm_half_width, minimum=1)
        self.worst = None if self.m is None else worst_case_forward_calls(self.m)

    def _levels_in(self, levels: np.ndarray, input_range, name: str):
        lo, hi = input_range
        idx = np.nonzero((levels >= lo - 1e-9 * abs(lo)) & (levels <= hi + 1e-9 * abs(hi)))[0]
        if idx.size < 2:
            raise ParameterError(f"input_range {input_range} holds fewer than 2 {name} levels")
        return int(idx[0]), int(idx.size)

    def _plan_ferro(self, model, output, input_range, exact, ytol):
        if model.table is None:
            raise ParameterError(
                "the inverse searches a quantized input set: build the model with table=... "
                "(e.g. from_preset(dt=..., table='shifted'))"
            )
        output = output or model.output_names[-1]
        check_choice("output", output, model.output_names)
        q = model.table.inputs
        if isinstance(model, Ferroelectric90) and output == "strain":
            default = (0.0, q.maximum)
            if input_range is not None and min(input_range) < 0:
                raise ParameterError(
                    "the 90-degree strain is not monotone in E for E < 0 (seed Remark 6); "
                    "use an input_range within E >= 0"
                )
        else:
            default = (q.minimum, q.maximum)
        rng = default if input_range is None else tuple(check_finite("input_range", v) for v in input_range)
        self.lev0, self.m = self._levels_in(q.levels, rng, "input")
        self.u_min, self.step, self.n_full = q.minimum, q.step, q.n_levels
        idx = model.output_names.index(output)
        scale = max(abs(q.minimum), abs(q.maximum))
        n_int = len(model.integral_names)
        self.kc, self.mc = _affine(lambda u, *s: model._output_values(u, *s)[idx], scale, n_int)
        self.direction = 1.0
        self.exact = bool(exact)
        self.tol = float(ytol)
        self.output, self.input_name = output, "field"

    def _plan_sma(self, model, output, input_range, ytol, stress):
        if model.rate_table is None:
            raise ParameterError("the temperature inverse needs the SMA rate table: table='rates'")
        check_choice("output", output or "strain", ("strain",))
        if stress is None:
            raise ParameterError("the SMA temperature inverse needs the (constant) stress [Pa]")
        tq = model.temperature_levels
        self.stress_value = stress
        self.u_min, self.step, self.n_full = tq.minimum, tq.step, tq.n_levels
        self.direction = -1.0  # strain decreases with temperature
        self.exact = False
        self.tol = float(ytol)
        self.output, self.input_name = "strain", "temperature"
        self._sma_range = input_range
        self.lev0, self.m = None, None

    def sma_prepare(self, stress: np.ndarray):
        """Per-step tabulated stress levels, affine coefficients and the level range."""
        model = self.model
        s_vals = np.asarray(model._stress_values)
        s_idx = np.abs(stress[:, None] - s_vals[None, :]).argmin(axis=1)
        if not np.allclose(s_vals[s_idx], stress, rtol=1e-12, atol=0.0):
            i = int(np.argmax(~np.isclose(s_vals[s_idx], stress, rtol=1e-12, atol=0.0)))
            raise ParameterError(f"stress[{i}] = {stress[i]!r} Pa is not a tabulated stress {list(s_vals)}")
        t_floor = max(model.monotone_temperature_min(s) for s in np.unique(s_vals[s_idx]))
        tq = model.temperature_levels
        if self._sma_range is None:
            rng = (max(tq.minimum, t_floor), tq.maximum)
        else:
            rng = tuple(check_finite("input_range", v) for v in self._sma_range)
            if rng[0] < t_floor - 1e-9:
                raise ParameterError(
                    f"the SMA strain is not monotone in T below {t_floor:.2f} K at these stresses "
                    "(ShapeMemoryAlloy.monotone_temperature_min); raise input_range[0]"
                )
        self.lev0, self.m = self._levels_in(tq.levels, rng, "temperature")
        self.worst = worst_case_forward_calls(self.m)
        kc = np.empty((stress.size, 3))
        for s in np.unique(stress):
            k, _ = _affine(lambda u, s1, s2, s=s: model._output_values((s, u), s1, s2)[0], 1.0, 2)
            kc[stress == s] = k
        return s_idx.astype(np.int64), np.ascontiguousarray(kc)


def _run(plan: _Plan, targets: np.ndarray, state: HemState, hist: np.ndarray, dts=None, stress=None):
    """Run the kernel; ``state`` and ``hist`` (last two levels) are updated in place."""
    model = plan.model
    n = targets.size
    out_u = np.empty(n)
    out_y = np.empty(n)
    calls = np.empty(n, dtype=np.int64)
    flags = np.empty(n, dtype=np.uint8)
    levels = np.empty(n, dtype=np.int64)
    f = state.fractions
    search = (plan.tol, plan.warm, plan.half, hist, out_u, out_y, calls, flags, levels)
    if isinstance(model, ShapeMemoryAlloy):
        s_idx, kc = plan.sma_prepare(stress)
        _k.invert_sma(targets, dts, s_idx, plan.u_min, plan.step, plan.n_full, plan.lev0, plan.m,
                      model.rate_table, f[0].reshape(-1), f[1].reshape(-1), model._w, kc,
                      plan.direction, *search)  # fmt: skip
    elif isinstance(model, Ferroelectric180):
        c = model.table.coefficients
        _k.invert180(targets, plan.u_min, plan.step, plan.n_full, plan.lev0, plan.m,
                     model.table.offsets, c[0], c[1], f.reshape(-1), model._w, plan.kc, plan.mc,
                     plan.direction, plan.exact, *search)  # fmt: skip
    else:
        _k.invert90(targets, plan.u_min, plan.step, plan.n_full, plan.lev0, plan.m,
                    model.table.offsets, model.table.coefficients, f[0].reshape(-1),
                    f[1].reshape(-1), model._w, plan.kc, plan.mc, plan.direction, plan.exact,
                    *search)  # fmt: skip
    state.previous, state.previous_step = None, 0.0
    return out_u, out_y, calls, flags, levels


def invert(model: HysteresisModel, timepts, targets, *, initial_state=None, output: str | None = None,
           input_range=None, exact: bool = True, ytol: float = 0.0, warm_start: bool = False,
           warm_half_width: int = 2, stress=None) -> InverseResponse:  # fmt: skip
    """Find inputs that make ``model`` track ``targets`` (bisection per time step).

    Parameters
    ----------
    model : Ferroelectric180, Ferroelectric90 (table-driven) or ShapeMemoryAlloy (table='rates')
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

    Returns
    -------
    InverseResponse
    """
    t = check_timepts(timepts)
    y = as_finite_array("targets", targets, ndim=1)
    if y.size != t.size:
        raise ParameterError(f"targets has {y.size} samples but timepts has {t.size}; they must match")
    if ytol < 0 or not np.isfinite(ytol):
        raise ParameterError(f"ytol must be a finite number >= 0, got {ytol!r}")
    plan = _Plan(model, output, input_range, exact, ytol, warm_start, warm_half_width, stress)
    state = model.initial_state(initial_state)
    sma = isinstance(model, ShapeMemoryAlloy)
    if not sma:
        steps = np.diff(t)
        if np.abs(steps - model.dt).max() > 1e-9 * model.dt:
            raise ParameterError(
                f"a table-driven model needs uniform steps equal to dt = {model.dt!r} s; "
                f"timepts has steps in [{steps.min()!r}, {steps.max()!r}]"
            )
        s_arr = None
    else:
        s_arr = np.broadcast_to(as_finite_array("stress", stress), t.shape).astype(float)
    stress_steps = None if s_arr is None else s_arr[1:]
    hist = np.full(2, -1, dtype=np.int64)
    u, yo, calls, flags, levels = _run(plan, np.ascontiguousarray(y[1:]), state, hist,
                                       dts=np.diff(t), stress=stress_steps)  # fmt: skip
    inputs = np.concatenate([[u[0]], u])
    x0 = model.initial_state(initial_state)
    if sma:
        y0 = model.simulate(t[:2], np.vstack([s_arr[:2], inputs[:2]]), x0).outputs[0, 0]
    else:
        y0 = model.simulate(t[:2], inputs[:2], x0).output(plan.output)[0]
    fl = np.concatenate([[0], flags])
    resp = InverseResponse(
        timepts=t, targets=y, inputs=inputs, outputs=np.concatenate([[y0], yo]),
        forward_calls=np.concatenate([[0], calls]), infeasible=(fl & _k.INFEASIBLE) > 0,
        nonmonotone=(fl & _k.NONMONOTONE) > 0, exact=(fl & _k.EXACT) > 0,
        levels=np.concatenate([[levels[0]], levels]), final_state=state, output_name=plan.output,
        input_name=plan.input_name, worst_case_calls=plan.worst,
    )  # fmt: skip
    n_bad = int(resp.infeasible.sum())
    if n_bad:
        warnings.warn(f"{n_bad} target(s) were infeasible at their step; the saturating input was "
                      "returned (flag: resp.infeasible)", HemkitWarning, stacklevel=2)  # fmt: skip
    if resp.nonmonotone.any():
        warnings.warn(f"{int(resp.nonmonotone.sum())} step(s) met a non-monotone bracket; the best "
                      "input evaluated was returned (flag: resp.nonmonotone)", HemkitWarning,
                      stacklevel=2)  # fmt: skip
    return resp


class InverseCompensator:
    """Streaming inverse: ``u = comp.step(y_desired)`` per control step, fixed worst-case cost.

    Parameters are those of :func:`invert`; the model is advanced with the accepted input
    at every call. ``comp.last`` holds the achieved output, forward calls and flags of the last
    call; ``snapshot()`` / ``restore()`` save and load the internal state.

    Examples
    --------
    >>> import hemkit as hk
    >>> m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 64), dt=1e-3, table="shifted")
    >>> comp = InverseCompensator(m, initial_state="poled")
    >>> u = comp.step(0.31)      # C/m^2 -> V/m
    >>> comp.last["exact"], comp.last["forward_calls"] <= comp.worst_case_calls
    (True, True)
    """

    def __init__(self, model: HysteresisModel, *, initial_state=None, output=None, input_range=None,
                 exact=True, ytol=0.0, warm_start=False, warm_half_width=2, stress=None):  # fmt: skip
        if isinstance(model, ShapeMemoryAlloy):
            if stress is None:
                raise ParameterError("the SMA temperature inverse needs the (constant) stress [Pa]")
            if model.dt is None:
                raise ParameterError("InverseCompensator needs the model's fixed dt")
        self._plan = _Plan(model, output, input_range, exact, ytol, warm_start, warm_half_width, stress)
        self.model = model
        self._state = model.initial_state(initial_state)
        self._hist = np.full(2, -1, dtype=np.int64)
        self._stress = None if stress is None else np.array([float(stress)])
        self._dts = None if model.dt is None else np.array([model.dt])
        self.worst_case_calls = self._plan.worst if not isinstance(model, ShapeMemoryAlloy) else None
        self.last: dict = {}

    def step(self, y_desired: float) -> float:
        """The input for the next step that makes the output closest to ``y_desired``."""
        y = np.array([check_finite("y_desired", y_desired)])
        u, yo, calls, flags, _ = _run(self._plan, y, self._state, self._hist, dts=self._dts,
                                      stress=self._stress)  # fmt: skip
        if self.worst_case_calls is None:
            self.worst_case_calls = self._plan.worst
        f = int(flags[0])
        self.last = {"output": float(yo[0]), "forward_calls": int(calls[0]),
                     "infeasible": bool(f & _k.INFEASIBLE), "nonmonotone": bool(f & _k.NONMONOTONE),
                     "exact": bool(f & _k.EXACT)}  # fmt: skip
        return float(u[0])

    def snapshot(self) -> tuple:
        """A copy of the internal state (model state, last two levels of the warm start)."""
        return self._state.copy(), self._hist.copy()

    def restore(self, snap: tuple) -> None:
        """Load a :meth:`snapshot`."""
        state, hist = snap
        self._state = self.model.initial_state(state)
        self._hist = np.array(hist, dtype=np.int64).reshape(2)
