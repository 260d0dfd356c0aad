"""Streaming table steps on one flat buffer: callable from Python at the dispatch floor and from numba.

A real-time stepper or compensator is one float64 array (``buf``): a header of settings,
counters and segment starts (indices below), then the 64-byte-aligned segments (state x+
(and x-), weights, table planes, level offsets, band rows, search scratch). Every kernel here
takes ``(value, buf)`` only: one array argument is the cheapest call numba's dispatcher (and
its compiled entry point) has, and a user's own ``@njit`` loop calls the same functions with no
Python in between. Integers (sizes, offsets, band edges, counters) are stored as exact floats
(< 2^53); the search state is an int64 view of its segment.

Models: kind 0 is the 180-degree table step (one integral S1 = sum w x+), through the active
band when the table says so (``hemkit.tables``); kind 1 the 90-degree step (S1 = sum w (x+ - x-),
S2 = sum w (x+ + x-)). Outputs are y_o = K_o . (1, S1, S2, 0) + (M_o . (1, S1, S2, 0)) u, the
rows of the model's ``output_coefficients``. The update and the search are the functions the
batch kernels use (``ferro180``, ``ferro90``, ``search``, ``inverse``).
"""

from __future__ import annotations

import math

import numpy as np

from . import jit
from .cells import FLUSH_EVERY, flush_array, quantize, specialize
from .ferro90 import eval90_table, step90_table
from .ferro180 import eval180_band, eval180_table, step180_band, step180_table, weighted_sum
from .inverse import EXACT, INFEASIBLE, NONMONOTONE, _centre, _consider, _finish
from .search import NEVAL, SF_SIZE, ST_SIZE, search_init, search_next
from .tracking import TF_SIZE, TI_LEV0, TI_M, TI_SIZE
from .tracking import _solve as _tracking_solve

# ---- header layout (indices into buf)
H_KIND = 0  # 0: 180-degree, 1: 90-degree
H_N = 1  # cells N_I N_c
H_NC = 2  # N_c
H_NLEV = 3  # quantized levels
H_UMIN = 4
H_INVSTEP = 5
H_ROUND = 6  # rounding code (cells.quantize)
H_BAND = 7  # 1: step through the active band
H_COUNT = 8  # steps taken (flush schedule)
H_CLAMPED = 9  # inputs clamped to the end levels
H_S = 10  # running S1 of the band step
H_REJECTED = 11  # non-finite inputs rejected (state untouched)
H_Y0 = 12  # last outputs
H_Y1 = 13
H_LEVEL = 14  # last level
H_OUT = 16  # output rows: K_o at H_OUT + 8 o, M_o at H_OUT + 8 o + 4 (o = 0, 1)
O_X = 32  # segment starts
O_XM = 33
O_W = 34
O_PLANE0 = 35
O_PLANE_STRIDE = 36
O_OFFSETS = 37
O_LO = 38
O_HI = 39
I_LEV0 = 40  # inverse settings: first level searched and number of levels
I_M = 41
I_EXACT = 42
I_WARM = 43
I_HALF = 44
I_DIRECTION = 45
I_TOL = 46
I_ROW = 47  # output row inverted
I_STEP = 48  # level step [V/m]
I_CALLS = 49  # last step's evaluations and flags
I_FLAGS = 50
O_ST = 51  # search scratch: int64 state (ST_SIZE + 2 history slots), floats, 4 x 2 affine rows
O_SF = 52
O_AB = 53
O_TI = 54  # tracking search settings: int64 (tracking.TI_*) and float64 (tracking.TF_*) segments
O_TF = 55
I_SEARCH = 56  # compensator search: SEARCH_BISECTION or SEARCH_TRACKING
I_SLOPE = 57  # tracking: slope dy/dl remembered from the last step (NaN: none)
HEADER = 64
#: values of buf[I_SEARCH]
SEARCH_BISECTION = 0
SEARCH_TRACKING = 1
#: sizes of the tracking settings segments
N_TRACK_INT = TI_SIZE
N_TRACK_FLOAT = TF_SIZE
#: int64 slots of the search segment: the search state, then the warm-start history
N_SEARCH_INT = ST_SIZE + 2
N_SEARCH_FLOAT = SF_SIZE
#: flag bits of I_FLAGS (as ``inverse``)
FLAG_INFEASIBLE = INFEASIBLE
FLAG_NONMONOTONE = NONMONOTONE
FLAG_EXACT = EXACT


@jit(inline="always")
def _seg(buf, slot, n):
    o = int(buf[slot])
    return buf[o : o + n]


@jit(inline="always")
def _plane(buf, p):
    o = int(buf[O_PLANE0]) + p * int(buf[O_PLANE_STRIDE])
    return buf[o : o + int(buf[O_PLANE_STRIDE])]


@jit(inline="always")
def _output(buf, row, s1, s2, u):
    b = H_OUT + 8 * row
    a_c = buf[b] + buf[b + 1] * s1 + buf[b + 2] * s2
    b_c = buf[b + 4] + buf[b + 5] * s1 + buf[b + 6] * s2
    return a_c + b_c * u


@jit(inline="always")
def _advance(buf, lev, count):
    """Apply level ``lev`` to the state in place; return (S1, S2) of the new state."""
    n = int(buf[H_N])
    offset = int(_seg(buf, O_OFFSETS, int(buf[H_NLEV]))[lev])
    w = _seg(buf, O_W, n)
    x = _seg(buf, O_X, n)
    flush_now = count % FLUSH_EVERY == 0
    if buf[H_KIND] == 0.0:
        g = _plane(buf, 0)
        d = _plane(buf, 1)
        if buf[H_BAND] != 0.0:
            n_rows = int(buf[O_PLANE_STRIDE]) // int(buf[H_NC])
            s = buf[H_S] + step180_band(offset, g, d, x, w, _seg(buf, O_LO, n_rows), _seg(buf, O_HI, n_rows),
                                        int(buf[H_NC]))  # fmt: skip
        else:
            s = step180_table(offset, g, d, x, w)
        if flush_now:
            flush_array(x)
            buf[H_S] = weighted_sum(w, x)  # resynchronize the running sum (see ferro180)
        else:
            buf[H_S] = s
        return s, 0.0
    xm = _seg(buf, O_XM, n)
    sd, st = step90_table(offset, _plane(buf, 0), _plane(buf, 1), _plane(buf, 2), _plane(buf, 3),
                          _plane(buf, 4), _plane(buf, 5), x, xm, w)  # fmt: skip
    if flush_now:
        flush_array(x)
        flush_array(xm)
    return sd, st


@jit(inline="always")
def _evaluate(buf, lev):
    """Read-only (S1, S2) one step ahead at level ``lev``."""
    n = int(buf[H_N])
    offset = int(_seg(buf, O_OFFSETS, int(buf[H_NLEV]))[lev])
    w = _seg(buf, O_W, n)
    x = _seg(buf, O_X, n)
    if buf[H_KIND] == 0.0:
        g = _plane(buf, 0)
        d = _plane(buf, 1)
        if buf[H_BAND] != 0.0:
            n_rows = int(buf[O_PLANE_STRIDE]) // int(buf[H_NC])
            return buf[H_S] + eval180_band(offset, g, d, x, w, _seg(buf, O_LO, n_rows),
                                           _seg(buf, O_HI, n_rows), int(buf[H_NC])), 0.0  # fmt: skip
        return eval180_table(offset, g, d, x, w), 0.0
    xm = _seg(buf, O_XM, n)
    return eval90_table(offset, _plane(buf, 0), _plane(buf, 1), _plane(buf, 2), _plane(buf, 3),
                        _plane(buf, 4), _plane(buf, 5), x, xm, w)  # fmt: skip


@jit
def stream_step(u, buf):
    """One forward step to input ``u`` [V/m]; return output 0 (output 1 is left in buf[H_Y1]).

    A non-finite ``u`` leaves the state untouched, counts in buf[H_REJECTED] and returns NaN.
    """
    if not (u - u == 0.0):
        buf[H_REJECTED] += 1.0
        return math.nan
    lev, clamped = quantize(u, buf[H_UMIN], buf[H_INVSTEP], int(buf[H_NLEV]), int(buf[H_ROUND]))
    count = int(buf[H_COUNT]) + 1
    buf[H_COUNT] = count
    if clamped:
        buf[H_CLAMPED] += 1.0
    s1, s2 = _advance(buf, lev, count)
    y0 = _output(buf, 0, s1, s2, u)
    buf[H_Y0] = y0
    if buf[H_KIND] != 0.0:
        buf[H_Y1] = _output(buf, 1, s1, s2, u)
    buf[H_LEVEL] = lev
    return y0


@jit
def stream_step2(u, buf):
    """:func:`stream_step` returning both outputs as a tuple (90-degree: (P, strain)).

    From Python this is a little cheaper than reading output 1 back from ``buf`` (a NumPy
    scalar index, ~0.14 us on the benchmark machine, against ~0.09 us for boxing the tuple).
    """
    y0 = stream_step(u, buf)
    return y0, buf[H_Y1]


@jit(inline="always")
def _search_scratch(buf):
    """Views of the search scratch in ``buf``: int64 state, warm-start history, floats, affine rows."""
    o_st = int(buf[O_ST])
    ints = buf[o_st : o_st + N_SEARCH_INT].view(np.int64)
    o_ab = int(buf[O_AB])
    ab = buf[o_ab : o_ab + 8].reshape((4, 2))
    return ints[:ST_SIZE], ints[ST_SIZE:], _seg(buf, O_SF, N_SEARCH_FLOAT), ab


@jit
def stream_invert(target, buf):
    """One compensator step: the input [V/m] whose one-step-ahead output is closest to ``target``.

    The bisection of ``inverse.make_inverse_loop`` (same search and exact correction, warm start
    from the last two levels when enabled), then the accepted level is applied to the state.
    The outputs are left in buf[H_Y0], buf[H_Y1] (the inverted one is the search's achieved value),
    evaluations in buf[I_CALLS], flags in buf[I_FLAGS]. A non-finite target returns NaN and
    leaves the state untouched.
    """
    if not (target - target == 0.0):
        buf[H_REJECTED] += 1.0
        return math.nan
    st, hist, sf, ab = _search_scratch(buf)
    n_full = int(buf[H_NLEV])
    rounding = int(buf[H_ROUND])
    lev0 = int(buf[I_LEV0])
    m = int(buf[I_M])
    exact = buf[I_EXACT] != 0.0
    u_min = buf[H_UMIN]
    step = buf[I_STEP]
    inv_step = buf[H_INVSTEP]
    direction = buf[I_DIRECTION]
    tol = buf[I_TOL]
    row = int(buf[I_ROW])
    search_init(st, sf, m, _centre(hist, m), buf[I_WARM] != 0.0, int(buf[I_HALF]))
    while True:
        lev = search_next(st)
        if lev < 0:
            break
        big = lev0 + lev
        s1, s2 = _evaluate(buf, big)
        b = H_OUT + 8 * row
        a_c = buf[b] + buf[b + 1] * s1 + buf[b + 2] * s2
        b_c = buf[b + 4] + buf[b + 5] * s1 + buf[b + 6] * s2
        _consider(st, sf, ab, lev, a_c, b_c, target, direction, exact, tol, big, u_min, step, inv_step,
                  n_full, rounding)  # fmt: skip
    lev, u, y, flags = _finish(st, sf, ab, target, lev0, u_min, step, inv_step, n_full, rounding)
    _commit(buf, hist, lev0, lev, u, y, flags, st[NEVAL])
    return u


@jit(inline="always")
def _commit(buf, hist, lev0, lev, u, y, flags, calls):
    """Apply the accepted local level ``lev`` (input ``u``, inverted output ``y``) and record the step."""
    row = int(buf[I_ROW])
    count = int(buf[H_COUNT]) + 1
    buf[H_COUNT] = count
    s1, s2 = _advance(buf, lev0 + lev, count)
    buf[H_Y0 + row] = y
    if buf[H_KIND] != 0.0:
        buf[H_Y0 + 1 - row] = _output(buf, 1 - row, s1, s2, u)
    buf[H_LEVEL] = lev0 + lev
    buf[I_CALLS] = calls
    buf[I_FLAGS] = flags
    hist[1] = hist[0]
    hist[0] = lev


# ------------------------------------------------ one-step tracking (secant) search
# The compensator's second search: ``tracking._solve`` (the one-step safeguarded secant of
# ``hemkit.inverse.invert_tracking`` with rate penalty 0), compiled here with an ``affine``
# that evaluates on the buffer. Its eleven state arguments a0..a10 are all the buffer (only
# ``_buf_affine`` reads them) and kc/mc are unused placeholders (the output rows are in the
# header).


@jit(inline="always")
def _buf_affine(k, big, kc, mc, quantized, u_min, step, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10):
    """(A, B) of the inverted output A + B u one step ahead at level ``big`` (read-only), on buffer a0."""
    s1, s2 = _evaluate(a0, big)
    b = H_OUT + 8 * int(a0[I_ROW])
    return a0[b] + a0[b + 1] * s1 + a0[b + 2] * s2, a0[b + 4] + a0[b + 5] * s1 + a0[b + 6] * s2


def _make_stream_solve():
    from . import tracking

    ns = dict(vars(tracking))
    ns["affine"] = _buf_affine
    deps = (_buf_affine, _evaluate, _tracking_solve)
    return specialize(_tracking_solve, "stream_track_solve", ns, deps=deps)


_stream_solve = _make_stream_solve()


@jit
def stream_track(target, buf):
    """:func:`stream_invert` with the one-step secant search of ``tracking._solve`` (rate penalty 0).

    For a compensator built with ``search='tracking'`` (buf[I_SEARCH] == SEARCH_TRACKING; its
    settings segments filled). A separate kernel rather than a branch of :func:`stream_invert`,
    so that a bisection compensator does not compile the secant search (first step in a fresh
    numba cache 20.6 s CPU with both in one kernel, 13.8 s now; docs/realtime.md). Same
    outputs, flags and state layout as :func:`stream_invert`; a non-finite target returns NaN
    and leaves the state untouched.
    """
    if not (target - target == 0.0):
        buf[H_REJECTED] += 1.0
        return math.nan
    st, hist, sf, ab = _search_scratch(buf)
    o_ti = int(buf[O_TI])
    ti = buf[o_ti : o_ti + N_TRACK_INT].view(np.int64)
    tf = _seg(buf, O_TF, N_TRACK_FLOAT)
    lev0 = ti[TI_LEV0]
    centre = _centre(hist, ti[TI_M])
    b = buf
    lev, u, y, flags, slope, ne = _stream_solve(0, target, centre, buf[I_SLOPE], st, sf, ab, ti, tf, ab, ab,
                                                b, b, b, b, b, b, b, b, b, b, b)  # fmt: skip
    buf[I_SLOPE] = slope
    _commit(buf, hist, lev0, lev, u, y, flags, ne)
    return u


@jit
def stream_run(inputs, buf, out):
    """:func:`stream_step` over an array (a compiled loop calling the streaming step)."""
    for k in range(inputs.shape[0]):
        out[k] = stream_step(inputs[k], buf)


@jit
def stream_invert_run(targets, buf, out):
    """:func:`stream_invert` over an array (a compiled loop calling the compensator step)."""
    for k in range(targets.shape[0]):
        out[k] = stream_invert(targets[k], buf)


@jit
def stream_track_run(targets, buf, out):
    """:func:`stream_track` over an array (a compiled loop calling the tracking compensator step)."""
    for k in range(targets.shape[0]):
        out[k] = stream_track(targets[k], buf)


@jit
def resync(buf):
    """Recompute the running S1 from the state (after the state was written from outside)."""
    n = int(buf[H_N])
    buf[H_S] = weighted_sum(_seg(buf, O_W, n), _seg(buf, O_X, n))
