"""Compiled inverse time loops: bisection over quantized levels inside the kernel.

Per time step each candidate level is evaluated read-only from the committed state (the
one-step-ahead output integrals, no stores), and the accepted level is then applied to the
state in place once -- the structure of the C reference's ``inv180`` (n read-only evaluations
plus one state-writing update). Evaluations per step <= ceil(log2(M + 1)).

Outputs are affine in the unquantized input given the candidate state,
y = A + B u with A = k0 + k1 S1 + k2 S2 and B = m0 + m1 S1 + m2 S2 (S1, S2 the model's two
integrals), which gives Algorithm 1's exact correction: if u* = (y* - A)/B rounds to the
candidate level the target is met exactly (line 15 of Algorithm 1, generalised).

flags: bit 0 infeasible (saturated), bit 1 non-monotone bracket seen, bit 2 exact hit.
"""

from __future__ import annotations

import math

import numpy as np

from . import jit
from .cells import FLUSH_EVERY, flush_array, quantize
from .ferro90 import eval90_table, step90_table
from .ferro180 import eval180_table, step180_table
from .search import (
    BEST,
    HIT,
    LO,
    NEVAL,
    NONMONO,
    SF_SIZE,
    ST_SIZE,
    U_HIT,
    Y_HIT,
    search_choose,
    search_init,
    search_next,
    search_record,
)
from .sma import sma_update

INFEASIBLE = 1
NONMONOTONE = 2
EXACT = 4

# per-role affine coefficients: 0 low end, 1 high end, 2 hit, 3 best
R_LO = 0
R_HI = 1
R_HIT = 2
R_BEST = 3


@jit
def _affine(kc, mc, s1, s2):
    return kc[0] + kc[1] * s1 + kc[2] * s2, mc[0] + mc[1] * s1 + mc[2] * s2


@jit
def _exact(a_coef, b_coef, target, level, u_min, inv_step, n_full):
    """(True, u*) if u* = (target - A)/B rounds to ``level`` without clamping."""
    if b_coef == 0.0:
        return False, 0.0
    u = (target - a_coef) / b_coef
    if not math.isfinite(u):
        return False, 0.0
    lev, clamped = quantize(u, u_min, inv_step, n_full)
    return (lev == level) and not clamped, u


@jit
def _best_in_cell(a_coef, b_coef, target, level, u_min, step, inv_step, n_full):
    """The input inside ``level``'s rounding cell closest to the target (B != 0), or u_l."""
    u_l = u_min + level * step
    if b_coef == 0.0:
        return u_l
    u = (target - a_coef) / b_coef
    lo = u_l - 0.4999999 * step
    hi = u_l + 0.4999999 * step
    if u < lo:
        u = lo
    if u > hi:
        u = hi
    lev, clamped = quantize(u, u_min, inv_step, n_full)
    return u if (lev == level and not clamped) else u_l


@jit
def _consider(st, sf, ab, lev, a_c, b_c, target, direction, exact, tol, big, u_min, step,
              inv_step, n_full):  # fmt: skip
    """Record one evaluated level (affine output a_c + b_c u); keep per-role coefficients."""
    u_l = u_min + big * step
    y = a_c + b_c * u_l
    best_before = st[BEST]
    role = search_record(st, sf, lev, y, target, direction)
    if st[BEST] != best_before:
        ab[R_BEST, 0] = a_c
        ab[R_BEST, 1] = b_c
    if role == 2:  # y(u_l) == target exactly
        sf[U_HIT] = u_l
        ab[R_HIT, 0] = a_c
        ab[R_HIT, 1] = b_c
        return
    ab[role, 0] = a_c
    ab[role, 1] = b_c
    if exact and abs(y - target) <= abs(b_c) * step:  # only then can u* round to this level
        ok, u_star = _exact(a_c, b_c, target, big, u_min, inv_step, n_full)
        if ok:
            st[HIT] = lev
            sf[U_HIT] = u_star
            sf[Y_HIT] = a_c + b_c * u_star
            return
    if abs(y - target) <= tol:
        st[HIT] = lev
        sf[U_HIT] = math.nan
        sf[Y_HIT] = y


@jit
def _finish(st, sf, ab, target, lev0, u_min, step, inv_step, n_full):
    """(local level, input, output, flags) of the step."""
    lev, infeasible = search_choose(st, sf, target)
    flags = INFEASIBLE if infeasible else 0
    if st[NONMONO]:
        flags |= NONMONOTONE
    if st[HIT] >= 0:
        u = sf[U_HIT]
        if math.isnan(u):  # within tolerance
            return lev, u_min + (lev0 + lev) * step, sf[Y_HIT], flags
        return lev, u, sf[Y_HIT], flags | EXACT
    role = R_BEST if st[NONMONO] else (R_LO if lev == st[LO] else R_HI)
    a_c = ab[role, 0]
    b_c = ab[role, 1]
    u = _best_in_cell(a_c, b_c, target, lev0 + lev, u_min, step, inv_step, n_full)
    return lev, u, a_c + b_c * u, flags


@jit
def invert180(targets, u_min, step, n_full, lev0, m, offsets, g_tab, d_tab, x, w, kc, mc,
              direction, exact, tol, warm, half, hist, out_u, out_y, out_calls, out_flags,
              out_level):  # fmt: skip
    """Inverse of the table-driven 180-degree model through ``targets``.

    ``x`` holds the state and receives the final state; ``hist`` = (previous local level,
    the one before) for the warm start, updated in place.
    """
    inv_step = 1.0 / step
    st = np.zeros(ST_SIZE, dtype=np.int64)
    sf = np.zeros(SF_SIZE)
    ab = np.zeros((4, 2))
    for k in range(targets.shape[0]):
        target = targets[k]
        search_init(st, sf, m, _centre(hist, m), warm, half)
        while True:
            lev = search_next(st)
            if lev < 0:
                break
            big = lev0 + lev
            s1 = eval180_table(offsets[big], g_tab, d_tab, x, w)
            a_c, b_c = _affine(kc, mc, s1, 0.0)
            _consider(st, sf, ab, lev, a_c, b_c, target, direction, exact, tol, big, u_min, step,
                      inv_step, n_full)  # fmt: skip
        lev, u, y, flags = _finish(st, sf, ab, target, lev0, u_min, step, inv_step, n_full)
        step180_table(offsets[lev0 + lev], g_tab, d_tab, x, w)  # commit the accepted level
        _store(k, lev, lev0, u, y, st[NEVAL], flags, hist, out_u, out_y, out_calls, out_flags,
               out_level)  # fmt: skip
        if (k + 1) % FLUSH_EVERY == 0:
            flush_array(x)
    flush_array(x)


@jit
def invert90(targets, u_min, step, n_full, lev0, m, offsets, tab, xp, xm, w, kc, mc, direction,
             exact, tol, warm, half, hist, out_u, out_y, out_calls, out_flags, out_level):  # fmt: skip
    """Inverse of the table-driven 90-degree model (strain or polarization via kc, mc)."""
    inv_step = 1.0 / step
    st = np.zeros(ST_SIZE, dtype=np.int64)
    sf = np.zeros(SF_SIZE)
    ab = np.zeros((4, 2))
    t00 = tab[0]
    t01 = tab[1]
    t10 = tab[2]
    t11 = tab[3]
    t0 = tab[4]
    t1 = tab[5]
    for k in range(targets.shape[0]):
        target = targets[k]
        search_init(st, sf, m, _centre(hist, m), warm, half)
        while True:
            lev = search_next(st)
            if lev < 0:
                break
            big = lev0 + lev
            s1, s2 = eval90_table(offsets[big], t00, t01, t10, t11, t0, t1, xp, xm, w)
            a_c, b_c = _affine(kc, mc, s1, s2)
            _consider(st, sf, ab, lev, a_c, b_c, target, direction, exact, tol, big, u_min, step,
                      inv_step, n_full)  # fmt: skip
        lev, u, y, flags = _finish(st, sf, ab, target, lev0, u_min, step, inv_step, n_full)
        step90_table(offsets[lev0 + lev], t00, t01, t10, t11, t0, t1, xp, xm, w)
        _store(k, lev, lev0, u, y, st[NEVAL], flags, hist, out_u, out_y, out_calls, out_flags,
               out_level)  # fmt: skip
        if (k + 1) % FLUSH_EVERY == 0:
            flush_array(xp)
            flush_array(xm)
    flush_array(xp)
    flush_array(xm)


@jit
def _centre(hist, m):
    """Warm-start centre: linear extrapolation of the last two levels (or the last one)."""
    p = hist[0]
    if p < 0:
        return -1
    c = 2 * p - hist[1] if hist[1] >= 0 else p
    if c < 0:
        c = 0
    if c > m - 1:
        c = m - 1
    return c


@jit
def _store(k, lev, lev0, u, y, calls, flags, hist, out_u, out_y, out_calls, out_flags, out_level):
    out_u[k] = u
    out_y[k] = y
    out_calls[k] = calls
    out_flags[k] = flags
    out_level[k] = lev0 + lev
    hist[1] = hist[0]
    hist[0] = lev


@jit
def _sma_eval(rates, s_level, t_level, h, xp, xm, w, commit):
    """Integrals (sum w x_M+, sum w x_M-) one step ahead; writes the state if ``commit``."""
    r = rates[:, s_level, t_level]
    sp = 0.0
    sm = 0.0
    for i in range(xp.shape[0]):
        a, b = sma_update(r[0, i], r[1, i], r[2, i], r[3, i], r[4, i], r[5, i], h, xp[i], xm[i])
        if commit:
            xp[i] = a
            xm[i] = b
        sp += w[i] * a
        sm += w[i] * b
    return sp, sm


@jit
def invert_sma(targets, dts, s_levels, u_min, step, n_full, lev0, m, rates, xp, xm, w, kc,
               direction, tol, warm, half, hist, out_u, out_y, out_calls, out_flags,
               out_level):  # fmt: skip
    """Temperature inverse of the SMA model at tabulated stresses ``s_levels[k]`` (per step)."""
    st = np.zeros(ST_SIZE, dtype=np.int64)
    sf = np.zeros(SF_SIZE)
    ab = np.zeros((4, 2))
    mc0 = np.zeros(3)
    inv_step = 1.0 / step
    for k in range(targets.shape[0]):
        target = targets[k]
        sl = s_levels[k]
        search_init(st, sf, m, _centre(hist, m), warm, half)
        while True:
            lev = search_next(st)
            if lev < 0:
                break
            big = lev0 + lev
            s1, s2 = _sma_eval(rates, sl, big, dts[k], xp, xm, w, False)
            a_c, _ = _affine(kc[k], mc0, s1, s2)
            _consider(st, sf, ab, lev, a_c, 0.0, target, direction, False, tol, big, u_min, step,
                      inv_step, n_full)  # fmt: skip
        lev, u, y, flags = _finish(st, sf, ab, target, lev0, u_min, step, inv_step, n_full)
        _sma_eval(rates, sl, lev0 + lev, dts[k], xp, xm, w, True)
        _store(k, lev, lev0, u, y, st[NEVAL], flags, hist, out_u, out_y, out_calls, out_flags,
               out_level)  # fmt: skip
