"""Low-overhead real-time stepping of table-driven models.

:meth:`HysteresisModel.step` validates, copies the state and allocates on every call
(~10-40 µs). :class:`TableStepper` validates once, at construction, and then makes one
compiled call per step on a single flat buffer (:func:`realtime_buffer`: settings, state,
weights and the table in one float64 array, ``hemkit._kernels.realtime``), through numba's
compiled entry point, so a call costs little more than the step itself. The same compiled
functions (:data:`stream_step`, :data:`stream_invert`) can be called with the buffer from a
user's own ``@njit`` loop (docs/realtime.md). They run the table step kernels ``simulate``
runs (dense or active band, :attr:`hemkit.tables.LookupTable.uses_band`).
"""

from __future__ import annotations

import math

import numpy as np

from .._kernels import realtime as _kr
from .._memory import aligned_empty
from .._validate import as_real_scalar
from ..exceptions import ParameterError
from .base import HemState, HysteresisModel

__all__ = ["TableStepper", "realtime_buffer", "stream_invert", "stream_step", "stream_track"]

#: ``stream_step(u, buf) -> y0``: the compiled forward step (callable from numba code)
stream_step = _kr.stream_step
#: ``stream_invert(y_target, buf) -> u``: the compiled compensator step (callable from numba code)
stream_invert = _kr.stream_invert
#: ``stream_track(y_target, buf) -> u``: the same with the one-step secant search (``search='tracking'``)
stream_track = _kr.stream_track

_ALIGN = 8  # doubles: every segment starts on a 64-byte boundary


def _padded(n: int) -> int:
    return -(-n // _ALIGN) * _ALIGN


def realtime_buffer(model: HysteresisModel, state: HemState):
    """The flat float64 buffer of ``model``'s table step at ``state``, or None if unsupported.

    Supported: table-driven models whose table has 2 planes (180-degree, integral sum w x+)
    or 6 planes (90-degree, integrals sum w (x+ - x-) and sum w (x+ + x-)) and whose outputs
    are affine in the input with constant coefficients (``model.output_coefficients()``;
    the 90-degree 'hemtool' strain and the mesoscopic-strain variant are not). The layout is
    ``hemkit._kernels.realtime``'s header; the state is copied in.
    """
    tab = getattr(model, "table", None)
    if tab is None:
        return None
    planes = tab.coefficients.shape[0]
    if planes not in (2, 6):
        return None
    n_int = 1 if planes == 2 else 2
    try:
        k, m = (np.asarray(a, dtype=float) for a in model.output_coefficients())
    except ParameterError:  # outputs that depend on the quantized level
        return None
    if k.ndim != 2 or k.shape[1] != 1 + n_int or k.shape[0] > 2 or m.shape != k.shape:
        return None
    frac = np.asarray(state.fractions, dtype=float)
    ni, nc = frac.shape[-2:]
    n = ni * nc
    q = tab.inputs
    stride = tab.coefficients.shape[1]
    n_rows = tab.n_entries // nc
    sizes = {_kr.O_X: n, _kr.O_XM: n if planes == 6 else 0, _kr.O_W: n, _kr.O_PLANE0: planes * stride,
             _kr.O_OFFSETS: q.n_levels, _kr.O_LO: n_rows, _kr.O_HI: n_rows,
             _kr.O_ST: _kr.N_SEARCH_INT, _kr.O_SF: _kr.N_SEARCH_FLOAT, _kr.O_AB: 8,
             _kr.O_TI: _kr.N_TRACK_INT, _kr.O_TF: _kr.N_TRACK_FLOAT}  # fmt: skip
    starts = {}
    pos = _kr.HEADER
    for slot, size in sizes.items():
        starts[slot] = pos
        pos += _padded(size)
    buf = aligned_empty(pos)
    buf[:] = 0.0
    for slot, start in starts.items():
        buf[slot] = start
    buf[_kr.O_PLANE_STRIDE] = stride
    buf[_kr.H_KIND] = 0.0 if planes == 2 else 1.0
    buf[_kr.H_N] = n
    buf[_kr.H_NC] = nc
    buf[_kr.H_NLEV] = q.n_levels
    buf[_kr.H_UMIN] = q.minimum
    buf[_kr.H_INVSTEP] = q.inverse_step
    buf[_kr.H_ROUND] = q.rounding_code
    buf[_kr.I_STEP] = q.step
    buf[_kr.H_BAND] = 1.0 if tab.uses_band else 0.0
    buf[_kr.I_SLOPE] = math.nan
    for o in range(k.shape[0]):
        b = _kr.H_OUT + 8 * o
        buf[b : b + 1 + n_int] = k[o]
        buf[b + 4 : b + 5 + n_int] = m[o]
    buf[starts[_kr.O_W] : starts[_kr.O_W] + n] = np.asarray(model.weights, dtype=float).reshape(-1)
    p0 = starts[_kr.O_PLANE0]
    buf[p0 : p0 + planes * stride] = tab.coefficients.reshape(-1)
    o = starts[_kr.O_OFFSETS]
    buf[o : o + q.n_levels] = tab.offsets
    if tab.band_lo is not None:
        buf[starts[_kr.O_LO] : starts[_kr.O_LO] + n_rows] = tab.band_lo
        buf[starts[_kr.O_HI] : starts[_kr.O_HI] + n_rows] = tab.band_hi
    hist = buf[starts[_kr.O_ST] : starts[_kr.O_ST] + _kr.N_SEARCH_INT].view(np.int64)
    hist[_kr.ST_SIZE :] = -1
    load_state(buf, frac)
    return buf


def load_state(buf: np.ndarray, fractions: np.ndarray) -> None:
    """Copy ``fractions`` (180: (N_I, N_c); 90: (2, N_I, N_c)) into the buffer's state."""
    n = int(buf[_kr.H_N])
    f = np.asarray(fractions, dtype=float).reshape(-1, n)
    buf[int(buf[_kr.O_X]) : int(buf[_kr.O_X]) + n] = f[0]
    if buf[_kr.H_KIND] != 0.0:
        buf[int(buf[_kr.O_XM]) : int(buf[_kr.O_XM]) + n] = f[1]
    _kr.resync(buf)


def state_of(buf: np.ndarray, shape: tuple) -> HemState:
    """A copy of the buffer's state as a :class:`HemState` of ``shape``."""
    n = int(buf[_kr.H_N])
    x = buf[int(buf[_kr.O_X]) : int(buf[_kr.O_X]) + n]
    if buf[_kr.H_KIND] != 0.0:
        xm = buf[int(buf[_kr.O_XM]) : int(buf[_kr.O_XM]) + n]
        x = np.stack([x, xm])
    return HemState(np.array(x, dtype=float).reshape(shape))


def compiled_entry(kernel):
    """``kernel``'s compiled ``(float64, float64[::1])`` entry point, skipping numba's type dispatch.

    Calling the entry point unboxes the two arguments and runs the machine code (~0.15 µs);
    the dispatcher first resolves the argument types (~0.5 µs on the benchmark machine). Falls
    back to ``kernel`` itself (e.g. with NUMBA_DISABLE_JIT=1).
    """
    try:
        from numba import types

        sig = (types.float64, types.Array(types.float64, 1, "C"))
        kernel.compile(sig)
        return kernel.overloads[sig].entry_point
    except Exception:  # pragma: no cover - pure-Python mode or a numba without the attribute
        return kernel


class TableStepper:
    """Advance a table-driven model one fixed step per call, state held internally.

    Parameters
    ----------
    model : Ferroelectric180 or Ferroelectric90
        Built with ``table=...`` (and therefore a fixed ``dt``).
    initial_state : str, array or HemState, default 'poled'

    Attributes
    ----------
    n_steps : int
        Steps taken so far.
    n_clamped : int
        Inputs outside the quantized range so far (clamped to the end levels).
    buffer : ndarray or None
        The flat buffer (:func:`realtime_buffer`) that :data:`stream_step` steps; None for the
        models it does not cover (the 90-degree 'hemtool' and mesoscopic strains), which run
        the model's ``table_stepper`` instead.

    Raises
    ------
    ParameterError
        If the model has no look-up table.

    Notes
    -----
    Everything is validated at construction. :meth:`step` is the fast path: the input goes
    straight to the compiled step, which rejects a non-finite input without touching the
    state (ParameterError); a bool or a numeric string is not caught there. :meth:`checked_step`
    validates the input's type first.

    The state is explicit: :meth:`snapshot` returns a copy as a :class:`HemState` and
    :meth:`restore` loads one, so a controller can branch and roll back.

    Examples
    --------
    >>> import hemkit as hk
    >>> m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 64), dt=1e-3, table="shifted")
    >>> s = TableStepper(m, "poled")
    >>> p = s.step(1e5)  # V/m; returns P in C/m^2
    >>> s.n_steps, round(p, 4)
    (1, 0.3097)
    """

    def __init__(self, model: HysteresisModel, initial_state="poled"):
        if getattr(model, "table", None) is None or not hasattr(model, "table_stepper"):
            raise ParameterError("TableStepper needs a table-driven model (build it with table=...)")
        self.model = model
        state = model.initial_state(initial_state)
        self._shape = state.fractions.shape
        self._buffer = realtime_buffer(model, state)
        self._two = len(model.output_names) > 1
        if self._buffer is None:  # the model's own closure (one dispatch per step)
            self._state = state
            self._count = 0
            self._clamped = 0
            self._advance = model.table_stepper(state)
            self.step = self._step_closure
        else:
            # two outputs: a kernel returning the (P, strain) tuple instead of reading output 1
            # back from the buffer (a NumPy scalar index): 45-80 ns less per call in an isolated
            # A/B at 40x40; bench_tables.py section 2's A/B line is within that run's noise
            self._fn = compiled_entry(_kr.stream_step2 if self._two else _kr.stream_step)
            self.step = _fast_step(self._fn, self._buffer, self._two)

    @property
    def buffer(self):
        """The flat buffer :data:`stream_step` works on (None for the closure path)."""
        return self._buffer

    @property
    def n_steps(self) -> int:
        """Steps taken so far."""
        return self._count if self._buffer is None else int(self._buffer[_kr.H_COUNT])

    @property
    def n_clamped(self) -> int:
        """Inputs clamped to the end levels so far."""
        return self._clamped if self._buffer is None else int(self._buffer[_kr.H_CLAMPED])

    def step(self, u: float):
        """Apply input ``u`` [V/m] for one step; return the output(s) at the new time.

        Returns P [C/m^2] (180-degree) or (P, strain) (90-degree).
        """
        if u.__class__ is not float:
            u = _as_float(u)
        try:
            y = self._fn(u, self._buffer)
        except (TypeError, ValueError):
            raise ParameterError(f"u must be one real number (the input [V/m]), got {u!r}") from None
        y0 = y[0] if self._two else y
        if y0 != y0:  # non-finite input: rejected by the kernel, state unchanged
            raise ParameterError(f"u must be finite, got {u!r}")
        return y

    def __deepcopy__(self, memo):
        """An independent copy: its own buffer, and a fast step bound to that buffer."""
        return _deepcopy_rebinding(self, memo, lambda new: _fast_step(new._fn, new._buffer, new._two))

    def checked_step(self, u):
        """:meth:`step` after validating ``u`` (one finite real number, not a bool or string)."""
        u = _as_float(u)
        if not math.isfinite(u):
            raise ParameterError(f"u must be finite, got {u!r}")
        return self.step(u)

    def _step_closure(self, u: float):
        if not isinstance(u, float):  # float and np.float64 pass without a call
            u = _as_float(u)
        if not math.isfinite(u):
            raise ParameterError(f"u must be finite, got {u!r}")
        self._count += 1
        clamped, y = self._advance(u, self._count)
        self._clamped += clamped
        return y

    def snapshot(self) -> HemState:
        """A copy of the current state."""
        if self._buffer is None:
            return self._state.copy()
        return state_of(self._buffer, self._shape)

    def restore(self, state: HemState) -> None:
        """Replace the internal state by a copy of ``state``."""
        st = self.model.initial_state(state)
        if self._buffer is None:
            self._state = st
            self._advance = self.model.table_stepper(st)
        else:
            load_state(self._buffer, st.fractions)


def _fast_step(fn, buf, two: bool):
    """TableStepper's per-call path (:func:`fast_call`).

    ``fn`` is the entry point of ``_kernels.realtime.stream_step2`` (a (y0, y1) tuple) when
    ``two``, else of :data:`stream_step` (y0); the closure is the same for both.
    """
    return fast_call(fn, buf, _as_float, "u", TableStepper.step.__doc__)


def fast_call(fn, buf, convert, name: str, doc: str | None = None):
    """The per-call path of a streaming object as a closure over its entry point and buffer.

    ``fn(value, buf)`` is a compiled entry point (:func:`compiled_entry`); ``convert`` turns
    anything but a Python float into one or raises ParameterError (a Python float passes with
    one compare). A non-finite value is still handed to the kernel, which counts it in
    buf[H_REJECTED] and leaves the state untouched, and then raises ParameterError naming
    ``name``. Checking the input instead of the output (NaN) serves float and tuple results
    alike, and no attribute is looked up per call (~30 ns less than a method).
    """

    def call(value):
        if value.__class__ is not float:
            value = convert(value)
        if value - value != 0.0:  # inf or NaN
            fn(value, buf)
            raise ParameterError(f"{name} must be finite, got {value!r}")
        return fn(value, buf)

    call.__doc__ = doc
    return call


def _deepcopy_rebinding(obj, memo, make_step):
    """Deep copy of a stepper/compensator whose ``step`` is an instance closure over its buffer.

    Every attribute is deep-copied except the closure and the compiled entry point (shared);
    the copy's ``step`` is then rebuilt on the copy's buffer (``make_step(new)``), so the two
    no longer share state.
    """
    import copy

    new = object.__new__(obj.__class__)
    memo[id(obj)] = new
    fast = obj.__dict__.get("_buffer") is not None and "step" in obj.__dict__
    for k, v in obj.__dict__.items():
        if fast and k == "step":
            continue
        new.__dict__[k] = v if k == "_fn" else copy.deepcopy(v, memo)
    if fast:
        new.step = make_step(new)
    return new


def _as_float(u) -> float:
    """One real number from ``u`` (the input [V/m]), else ParameterError."""
    return as_real_scalar("u", u, " (the input [V/m])")
