"""Bounded bisection over quantized input levels, shared by every inverse kernel.

The search runs over local levels 0 .. M-1 of a monotone output y(l). It keeps the gap
(a, b) with y(a) < y* < y(b) (direction-adjusted), where a = -1 and b = M are virtual -inf /
+inf ends, so a balanced bisection over the M + 1 gaps needs at most ceil(log2(M + 1))
evaluations (n + 1 for M = 2^n + 1) and evaluates an end level only when the target lies
beyond its neighbour. The optional warm start probes a window around the previous level
first (the side nearer the centre first) when the region sizes keep the same bound.

State: ``st`` (int64) and ``sf`` (float64) arrays; indices below.

``search_record``, ``search_record_tol``, ``search_choose`` and ``search_flags`` are inlined
into their callers (``inline="always"``): they run once per evaluation, and in the PI inverse
an evaluation (50 plays) costs little more than the calls. As plain calls, with the monotone
slack computed on every record, ``pi.invert`` was ~1.1x its time before the redesign
(benchmarks/bench_ab.md, tools/ab_bench.py).
"""

from __future__ import annotations

import math

from . import jit

# st
LO = 0  # a
HI = 1  # b
PHASE = 2  # 0, 1: warm probes pending; 2: bisection
Q1 = 3
Q2 = 4
HIT = 5  # level hit exactly (or within tolerance), -1 if none
NEVAL = 6
NONMONO = 7
BEST = 8  # closest level evaluated
M_LEVELS = 9
ST_SIZE = 10
# sf
Y_LO = 0
Y_HI = 1
U_HIT = 2
Y_HIT = 3
BEST_ERR = 4
Y_BEST = 5
SF_SIZE = 6

#: relative difference below which a target beyond an end level counts as reached
ROUNDING = 1e-12

#: relative slack of the monotone check: outputs that go back by less than this (a few ulps of
#: the two values compared) are rounding of a monotone sum, not a non-monotone output. Without
#: it, the SMA strain on adjacent temperature levels (a 1-ulp step back, 6.9e-18 on 0.053, in
#: one compilation of the kernels but not another) raised a non-monotone warning.
MONOTONE_SLACK = 4e-16

#: bits of an inverse step's flags (``hemkit.inverse``'s ``flags`` output)
INFEASIBLE = 1
NONMONOTONE = 2


@jit
def ceil_log2(v):
    """Smallest d with 2**d >= v (v >= 1)."""
    d = 0
    p = 1
    while p < v:
        p *= 2
        d += 1
    return d


@jit
def search_init(st, sf, m, prev, warm, half):
    """Start a search over ``m`` levels; ``prev`` is the previous local level (or -1)."""
    st[LO] = -1
    st[HI] = m
    st[HIT] = -1
    st[NEVAL] = 0
    st[NONMONO] = 0
    st[BEST] = -1
    st[M_LEVELS] = m
    st[PHASE] = 2
    sf[BEST_ERR] = math.inf
    if warm and 0 <= prev < m and m > 4 and half >= 1:
        bound = ceil_log2(m + 1)
        q_lo = max(prev - half, 0)
        q_hi = min(prev + half, m - 1)
        inner = q_hi - q_lo
        if prev < (m - 1) // 2:  # lower half: probe q_hi, then q_lo
            ok = (m - q_hi <= 2 ** (bound - 1) and q_lo + 1 <= 2 ** (bound - 2)
                  and inner <= 2 ** (bound - 2))  # fmt: skip
            first = q_hi
            second = q_lo
        else:  # upper half: probe q_lo, then q_hi
            ok = (q_lo + 1 <= 2 ** (bound - 1) and m - q_hi <= 2 ** (bound - 2)
                  and inner <= 2 ** (bound - 2))  # fmt: skip
            first = q_lo
            second = q_hi
        if ok:
            st[Q1] = first
            st[Q2] = second
            st[PHASE] = 0


@jit
def search_next(st):
    """The next local level to evaluate, or -1 when the search is over."""
    a = st[LO]
    b = st[HI]
    if st[HIT] >= 0 or b - a <= 1:
        return -1
    while st[PHASE] < 2:
        q = st[Q1] if st[PHASE] == 0 else st[Q2]
        st[PHASE] += 1
        if a < q < b:
            return q
    return (a + b) // 2


@jit(inline="always")
def search_record(st, sf, lev, y, target, direction):
    """Record y(lev); returns 0 (became the low end), 1 (high end) or 2 (exact hit)."""
    st[NEVAL] += 1
    err = abs(y - target)
    if err < sf[BEST_ERR]:
        sf[BEST_ERR] = err
        st[BEST] = lev
        sf[Y_BEST] = y
    s = direction * (y - target)
    # monotone check: a new level inside (a, b) must give a value between y(a) and y(b), up to
    # rounding (MONOTONE_SLACK). The bound -slack (|y| + |y(a)|) is <= 0, so testing the sign
    # first gives the same verdict and skips the slack for the usual monotone output
    if st[LO] >= 0:
        back = direction * (y - sf[Y_LO])
        if back < 0.0 and back < -MONOTONE_SLACK * (abs(y) + abs(sf[Y_LO])):
            st[NONMONO] = 1
    if st[HI] < st[M_LEVELS]:
        ahead = direction * (y - sf[Y_HI])
        if ahead > 0.0 and ahead > MONOTONE_SLACK * (abs(y) + abs(sf[Y_HI])):
            st[NONMONO] = 1
    if s < 0.0:
        st[LO] = lev
        sf[Y_LO] = y
        return 0
    if s > 0.0:
        st[HI] = lev
        sf[Y_HI] = y
        return 1
    st[HIT] = lev
    sf[U_HIT] = math.nan
    sf[Y_HIT] = y
    return 2


@jit(inline="always")
def search_choose(st, sf, target):
    """Final local level and whether the target was infeasible.

    The hit if any, else the closer bracket end (or the best evaluated level if the output
    was not monotone). A non-monotone search that still ends beyond an end level (the end
    level evaluated and short of the target) is infeasible too.
    """
    if st[HIT] >= 0:
        return st[HIT], False
    if st[NONMONO]:
        beyond = st[LO] < 0 or st[HI] >= st[M_LEVELS]
        return st[BEST], beyond and sf[BEST_ERR] > ROUNDING * (abs(target) + abs(sf[Y_BEST]))
    a = st[LO]
    b = st[HI]
    m = st[M_LEVELS]
    # beyond an end level: infeasible unless only by rounding (e.g. a saturated plateau)
    if a < 0:
        return b, abs(sf[Y_HI] - target) > ROUNDING * (abs(target) + abs(sf[Y_HI]))
    if b >= m:
        return a, abs(sf[Y_LO] - target) > ROUNDING * (abs(target) + abs(sf[Y_LO]))
    if abs(sf[Y_LO] - target) <= abs(sf[Y_HI] - target):
        return a, False
    return b, False


@jit(inline="always")
def search_flags(st, sf, target):
    """(local level, flags) at the end of a search: :func:`search_choose` with the flag bits.

    ``flags`` has INFEASIBLE where the target was beyond the range and NONMONOTONE where the
    evaluated outputs were not monotone in the level.
    """
    lev, infeasible = search_choose(st, sf, target)
    flags = INFEASIBLE if infeasible else 0
    if st[NONMONO]:
        flags |= NONMONOTONE
    return lev, flags


@jit(inline="always")
def search_record_tol(st, sf, lev, y, target, tol):
    """:func:`search_record` (increasing output) that also ends the search within ``tol``."""
    search_record(st, sf, lev, y, target, 1.0)
    if abs(y - target) <= tol:
        st[HIT] = lev


#: secant proposals in a row that may fail to halve the bracket before a search bisects
SLOW_SECANT = 2


@jit
def secant_proposal(st, sf, p, y, slope, slow, target, direction):
    """The next level of a safeguarded secant search after probing ``p`` (output ``y``), or -1.

    Regula falsi between the bracket ends a and b when both are levels, else a secant step
    p + (y* - y) / ``slope`` (dy/dl); rounded and clamped strictly inside (a, b). -1 (bisect)
    when ``slow`` >= SLOW_SECANT (proposals in a row that failed to halve the bracket) or no
    step has the output's direction. Used by ``tracking._solve`` and ``closedloop._secant90``.
    """
    lo = st[LO]
    hi = st[HI]
    r = math.nan
    if slow < SLOW_SECANT:
        if lo >= 0 and hi < st[M_LEVELS]:
            dy = sf[Y_HI] - sf[Y_LO]
            if direction * dy > 0.0:
                r = lo + (target - sf[Y_LO]) * (hi - lo) / dy
        elif direction * slope > 0.0:
            r = p + (target - y) / slope
    if not math.isfinite(r):
        return -1
    if r < lo + 1.0:
        r = lo + 1.0
    if r > hi - 1.0:
        r = hi - 1.0
    return int(math.floor(r + 0.5))
