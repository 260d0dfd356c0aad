"""The inverse of any contract model without a compiled table binding.

:func:`hemkit.invert` and :class:`hemkit.InverseCompensator` come here for models that have
no ``inverse_binding`` (the table-driven HEM models have one, ``bisection.py``):

- a model with an ``invert`` method of its own (the classical Prandtl-Ishlinskii and
  Preisach models, compiled bisections over evenly spaced levels) is inverted by it;
- any other model is inverted by the same bounded bisection (``hemkit._kernels.search``)
  over ``n_levels`` evenly spaced inputs in ``input_range``, evaluating candidates with the
  contract's read-only look-ahead ``step_outputs`` and committing the accepted input with
  ``simulate`` over one step. At most ceil(log2(M + 1)) evaluations per step, as for the
  table models; no exact correction inside a level (``exact`` is False throughout).

The search range must be finite (a ParameterError otherwise): ``input_range`` or the
model's own ``input_range`` attribute.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .._kernels import search as _s
from .._validate import as_finite_array, check_choice, check_finite, check_int, check_timepts
from ..exceptions import HemkitWarning, ParameterError

# This module imports nothing else of hemkit.inverse: bisection.py dispatches here and passes
# its InverseResponse class, so the two modules form no import cycle.
__all__ = ["DEFAULT_LEVELS", "ContractStreaming", "invert_contract"]

#: default number of evenly spaced input levels searched (2^12 + 1: at most 13 evaluations)
DEFAULT_LEVELS = 4097


def _search_range(model, input_range) -> tuple[float, float]:
    """The finite, increasing (lo, hi) searched: ``input_range`` or the model's own."""
    rng = input_range if input_range is not None else getattr(model, "input_range", None)
    if rng is None:
        raise ParameterError(
            f"the inverse of {type(model).__name__} searches evenly spaced inputs: pass "
            "input_range=(lo, hi), the finite range of the controlled input"
        )
    try:
        lo, hi = rng
    except (TypeError, ValueError):
        raise ParameterError(f"input_range must be a pair (lo, hi), got {rng!r}") from None
    for v in (lo, hi):
        try:
            float(v)
        except (TypeError, ValueError):
            continue  # check_finite reports the type
        if not math.isfinite(float(v)):
            where = "" if input_range is not None else " (the model's own input_range)"
            raise ParameterError(
                f"input_range must be finite to place the inverse's levels, got ({lo!r}, {hi!r}){where}; "
                "pass input_range=(lo, hi) spanning the inputs the target needs"
            )
    lo, hi = check_finite("input_range", lo), check_finite("input_range", hi)
    if not hi > lo:
        raise ParameterError(f"input_range must be increasing, got ({lo!r}, {hi!r})")
    return lo, hi


class _Search:
    """Validated settings of one contract inverse: output, levels, direction, other inputs."""

    def __init__(self, model, output, input_range, ytol, n_levels, stress):
        self.model = model
        self.output = check_choice("output", output or model.output_names[-1], model.output_names)
        self.row = model.output_names.index(self.output)
        self.control = model.input_names.index(model.control_input)
        self.n_inputs = len(model.input_names)
        if self.n_inputs > 1 and stress is None:
            others = [n for n in model.input_names if n != model.control_input]
            raise ParameterError(
                f"the {model.control_input} inverse of {type(model).__name__} needs the other "
                f"input(s) {', '.join(others)} (argument stress=...)"
            )
        if self.n_inputs == 1 and stress is not None:
            raise ParameterError(f"{type(model).__name__} has one input; stress= does not apply")
        if not (np.isfinite(ytol) and ytol >= 0):
            raise ParameterError(f"ytol must be a finite number >= 0, got {ytol!r}")
        self.tol = float(ytol)
        self.lo, self.hi = _search_range(model, input_range)
        self.n_levels = check_int("n_levels", DEFAULT_LEVELS if n_levels is None else n_levels, minimum=2)
        self.levels = np.linspace(self.lo, self.hi, self.n_levels)
        self.worst = int(_s.ceil_log2(self.n_levels + 1))
        self.direction = 1.0
        mono = getattr(model, "monotone_range", None)
        if callable(mono):
            self.direction = float(mono(self.output, stress)[2])
        self.st = np.zeros(_s.ST_SIZE, dtype=np.int64)
        self.sf = np.zeros(_s.SF_SIZE)

    def columns(self, control: np.ndarray, other) -> np.ndarray:
        """Model inputs for controlled values ``control``: (n,) or (n_inputs, n)."""
        if self.n_inputs == 1:
            return control
        rows = np.empty((self.n_inputs, control.size))
        others = np.atleast_1d(np.asarray(other, dtype=float))
        j = 0
        for i in range(self.n_inputs):
            if i == self.control:
                rows[i] = control
            else:
                rows[i] = others[j]
                j += 1
        return rows

    def step(self, state, target: float, dt, other):
        """Search one step from ``state``: (input, output, evaluations, infeasible, nonmonotone, level)."""
        st, sf = self.st, self.sf
        _s.search_init(st, sf, self.n_levels, -1, False, 1)
        while True:
            lev = int(_s.search_next(st))
            if lev < 0:
                break
            u = self.levels[lev : lev + 1]
            y = float(self.model.step_outputs(self.columns(u, other), state, dt)[self.row, 0])
            _s.search_record(st, sf, lev, y, target, self.direction)
            if st[_s.HIT] < 0 and abs(y - target) <= self.tol:
                st[_s.HIT], sf[_s.Y_HIT] = lev, y
        lev, infeasible = _s.search_choose(st, sf, target)
        lev = int(lev)
        if st[_s.HIT] >= 0:
            y = sf[_s.Y_HIT]
        elif st[_s.NONMONO]:
            y = sf[_s.Y_BEST]
        else:
            y = sf[_s.Y_LO] if lev == st[_s.LO] else sf[_s.Y_HI]
        return (
            float(self.levels[lev]),
            float(y),
            int(st[_s.NEVAL]),
            bool(infeasible),
            bool(st[_s.NONMONO]),
            lev,
        )

    def commit(self, state, u_prev: float, u: float, dt, other):
        """The state after one step of length ``dt`` to input ``u`` (``state`` is not modified)."""
        t = np.array([0.0, 1.0 if dt is None else dt])
        resp = self.model.simulate(t, self.columns(np.array([u_prev, u]), other), initial_state=state)
        return resp.final_state


def _own_inverse(model) -> bool:
    return callable(getattr(model, "invert", None))


def invert_contract(model, timepts, targets, *, response_type, initial_state=None, output=None,
                    input_range=None, ytol: float = 0.0, n_levels=None, stress=None):  # fmt: skip
    """:func:`hemkit.invert` for a contract model without a table binding (see the module doc).

    ``response_type`` is :class:`~hemkit.inverse.InverseResponse` (passed in by the caller).

    Raises
    ------
    ParameterError
        If ``targets`` and ``timepts`` differ in length.
    """
    t = check_timepts(timepts)
    y = as_finite_array("targets", targets, ndim=1)
    if y.size != t.size:
        raise ParameterError(f"targets has {y.size} samples but timepts has {t.size}; they must match")
    search = _Search(model, output, input_range, ytol, n_levels, stress)
    if _own_inverse(model) and search.n_inputs == 1:
        return model.invert(t, y, initial_state=initial_state, n_levels=search.n_levels,
                            input_range=(search.lo, search.hi), ytol=search.tol)  # fmt: skip
    fixed = None
    if stress is not None:
        fixed = np.broadcast_to(as_finite_array("stress", stress), t.shape).astype(float)
    state = model.initial_state(initial_state)
    n = y.size - 1
    u, yo = np.empty(n), np.empty(n)
    calls, lev = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    bad, nonmono = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    u_prev = None
    for k in range(n):
        other = None if fixed is None else fixed[k + 1]
        dt = float(t[k + 1] - t[k])
        u[k], yo[k], calls[k], bad[k], nonmono[k], lev[k] = search.step(state, float(y[k + 1]), dt, other)
        state = search.commit(state, u[k] if u_prev is None else u_prev, u[k], dt, other)
        u_prev = u[k]
    u0 = u[0] if n else 0.5 * (search.lo + search.hi)
    first = search.columns(np.array([u0, u0]), None if fixed is None else fixed[0])
    y0 = model.simulate(t[:2] if t.size > 1 else np.array([0.0, 1.0]), first,
                        initial_state=model.initial_state(initial_state)).outputs[search.row, 0]  # fmt: skip
    resp = response_type(
        timepts=t, targets=y, inputs=np.concatenate([[u0], u]), outputs=np.concatenate([[y0], yo]),
        forward_calls=np.concatenate([[0], calls]), infeasible=np.concatenate([[False], bad]),
        nonmonotone=np.concatenate([[False], nonmono]), exact=np.zeros(y.size, dtype=bool),
        levels=np.concatenate([[lev[0] if n else -1], lev]), final_state=state, output_name=search.output,
        input_name=model.control_input, worst_case_calls=search.worst,
    )  # fmt: skip
    if bad.any():
        warnings.warn(f"{int(bad.sum())} target(s) were infeasible at their step; the saturating input "
                      "was returned (flag: resp.infeasible)", HemkitWarning, stacklevel=3)  # fmt: skip
    if nonmono.any():
        warnings.warn(f"{int(nonmono.sum())} step(s) met a non-monotone bracket; the best input "
                      "evaluated was returned (flag: resp.nonmonotone)", HemkitWarning,
                      stacklevel=3)  # fmt: skip
    return resp


class ContractStreaming:
    """The streaming inverse of a contract model without a table binding.

    The behaviour of :class:`~hemkit.inverse.ContractCompensator`, which
    ``InverseCompensator(model, ...)`` returns for such a model; the options are those of
    :func:`invert_contract` (``exact`` and the warm start do not apply and are ignored). A
    model with its own ``invert`` is stepped through it one sample at a time, so the
    streaming inputs equal the batch ones. ``search`` must be 'bisection' (the one-step secant
    search needs a table model's flat buffer).

    Raises
    ------
    ParameterError
        If ``search`` is not 'bisection', or an option is invalid as for
        :func:`invert_contract` (e.g. a non-finite ``input_range``, a ``stress`` the model does
        not take or that is not finite).
    """

    def __init__(self, model, *, initial_state=None, output=None, input_range=None, exact=True, ytol=0.0,
                 warm_start=False, warm_half_width=2, stress=None, n_levels=None,
                 search="bisection"):  # fmt: skip
        if check_choice("search", search, ("bisection", "tracking")) != "bisection":
            raise ParameterError("search='tracking' needs a table-driven ferroelectric model (the flat "
                                 "real-time buffer); a contract model has the bisection only")
        self.search = search
        self._search = _Search(model, output, input_range, ytol, n_levels, stress)
        if self._search.n_inputs > 1:
            self._other = np.atleast_1d(np.asarray([check_finite("stress", stress)]))
        else:
            self._other = None
        self.model = model
        self._state = model.initial_state(initial_state)
        self._u_prev = None
        self._buffer = None  # InverseCompensator's flat real-time buffer: table models only
        self.worst_case_calls = self._search.worst
        self.last: dict = {}

    def step(self, y_desired: float) -> float:
        """The input for the next step that makes the output closest to ``y_desired``."""
        y = check_finite("y_desired", y_desired)
        s, m = self._search, self.model
        if _own_inverse(m) and s.n_inputs == 1:
            with warnings.catch_warnings():  # reported per call in ``last`` instead
                warnings.simplefilter("ignore", HemkitWarning)
                resp = m.invert(np.array([0.0, 1.0]), np.array([y, y]), initial_state=self._state,
                                n_levels=s.n_levels, input_range=(s.lo, s.hi), ytol=s.tol)  # fmt: skip
            u, out = float(resp.inputs[1]), float(resp.outputs[1])
            calls, bad, nonmono = (
                int(resp.forward_calls[1]),
                bool(resp.infeasible[1]),
                bool(resp.nonmonotone[1]),
            )
            self._state = resp.final_state
        else:
            dt = m.dt
            u, out, calls, bad, nonmono, _ = s.step(self._state, y, dt, self._other)
            self._state = s.commit(
                self._state, u if self._u_prev is None else self._u_prev, u, dt, self._other
            )
        self._u_prev = u
        self.last = {"output": out, "forward_calls": calls, "infeasible": bad, "nonmonotone": nonmono,
                     "exact": False}  # fmt: skip
        return u

    def snapshot(self) -> tuple:
        """A copy of the internal state (model state, previous input)."""
        return self._state.copy(), self._u_prev

    def restore(self, snap: tuple) -> None:
        """Load a :meth:`snapshot`."""
        state, self._u_prev = snap
        self._state = self.model.initial_state(state)
