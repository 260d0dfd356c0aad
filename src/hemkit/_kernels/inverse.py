"""Compiled inverse time loops: bisection over quantized levels inside the kernel.

Per time step every candidate level is a full forward step from the committed state into a
scratch buffer (4 rotating buffers: committed, low end, high end, free), so the accepted
level is committed by swapping buffers: forward calls = evaluations <= ceil(log2(M + 1)).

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
from .cells import flush_array, quantize
from .ferro90 import step90_into
from .ferro180 import step180_into
from .search import (
    HIT,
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


@jit
def _free(c, r1, r2):
    for j in range(4):
        if j != c and j != r1 and j != r2:
            return j
    return -1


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
def _finish(st, sf, target, roles_lo, roles_hi, role_hit, acoef, bcoef, lev0, u_min, step,
            inv_step, n_full):  # fmt: skip
    """Chosen (local level, buffer or -1 if it must be re-evaluated, u, y, flags)."""
    lev, infeasible = search_choose(st, sf, target)
    flags = INFEASIBLE if infeasible else 0
    if st[NONMONO]:
        flags |= NONMONOTONE
    if st[HIT] >= 0:
        u = sf[U_HIT]
        if math.isnan(u):
            u = u_min + (lev0 + lev) * step
        else:
            flags |= EXACT
        return lev, role_hit, u, sf[Y_HIT], flags
    if st[NONMONO]:
        return lev, -1, 0.0, 0.0, flags
    buf = roles_lo if lev == st[0] else roles_hi
    big = lev0 + lev
    u = _best_in_cell(acoef[buf], bcoef[buf], target, big, u_min, step, inv_step, n_full)
    return lev, buf, u, acoef[buf] + bcoef[buf] * u, flags


@jit
def invert180(targets, u_min, step, n_full, lev0, m, offsets, g_tab, d_tab, x, w, bufs, kc, mc,
              direction, exact, tol, warm, half, prev, out_u, out_y, out_calls, out_flags,
              out_level):  # fmt: skip
    """Inverse of the table-driven 180-degree model through ``targets``.

    ``x`` holds the state and receives the final state; returns the last local level.
    """
    inv_step = 1.0 / step
    st = np.zeros(ST_SIZE, dtype=np.int64)
    sf = np.zeros(SF_SIZE)
    acoef = np.zeros(4)
    bcoef = np.zeros(4)
    n = x.shape[0]
    bufs[0, :n] = x
    c = 0
    for k in range(targets.shape[0]):
        target = targets[k]
        search_init(st, sf, m, prev, warm, half)
        r_lo = -1
        r_hi = -1
        r_hit = -1
        while True:
            lev = search_next(st)
            if lev < 0:
                break
            j = _free(c, r_lo, r_hi)
            big = lev0 + lev
            s1 = step180_into(offsets[big], g_tab, d_tab, bufs[c, :n], bufs[j, :n], w)
            a_c, b_c = _affine(kc, mc, s1, 0.0)
            acoef[j] = a_c
            bcoef[j] = b_c
            u_l = u_min + big * step
            y = a_c + b_c * u_l
            role = search_record(st, sf, lev, y, target, direction)
            if role == 0:
                r_lo = j
            elif role == 1:
                r_hi = j
            else:  # y(u_l) == target exactly
                r_hit = j
                sf[U_HIT] = u_l
            if exact and st[HIT] < 0:
                ok, u_star = _exact(a_c, b_c, target, big, u_min, inv_step, n_full)
                if ok:
                    st[HIT] = lev
                    sf[U_HIT] = u_star
                    sf[Y_HIT] = a_c + b_c * u_star
                    r_hit = j
            if st[HIT] < 0 and abs(y - target) <= tol:
                st[HIT] = lev
                sf[U_HIT] = math.nan
                sf[Y_HIT] = y
                r_hit = j
        lev, buf, u, y, flags = _finish(st, sf, target, r_lo, r_hi, r_hit, acoef, bcoef, lev0,
                                        u_min, step, inv_step, n_full)  # fmt: skip
        if buf < 0:  # non-monotone: re-evaluate the best level seen
            buf = _free(c, -1, -1)
            big = lev0 + lev
            s1 = step180_into(offsets[big], g_tab, d_tab, bufs[c, :n], bufs[buf, :n], w)
            a_c, b_c = _affine(kc, mc, s1, 0.0)
            u = _best_in_cell(a_c, b_c, target, big, u_min, step, inv_step, n_full)
            y = a_c + b_c * u
            st[NEVAL] += 1
        c = buf
        out_u[k] = u
        out_y[k] = y
        out_calls[k] = st[NEVAL]
        out_flags[k] = flags
        out_level[k] = lev0 + lev
        prev = lev
        if (k + 1) % 16 == 0:
            flush_array(bufs[c, :n])
    flush_array(bufs[c, :n])
    x[:] = bufs[c, :n]
    return prev


@jit
def invert90(targets, u_min, step, n_full, lev0, m, offsets, tab, xp, xm, w, bufs, kc, mc,
             direction, exact, tol, warm, half, prev, out_u, out_y, out_calls, out_flags,
             out_level):  # fmt: skip
    """Inverse of the table-driven 90-degree model (strain or polarization via kc, mc)."""
    inv_step = 1.0 / step
    st = np.zeros(ST_SIZE, dtype=np.int64)
    sf = np.zeros(SF_SIZE)
    acoef = np.zeros(4)
    bcoef = np.zeros(4)
    n = xp.shape[0]
    bufs[0, 0, :n] = xp
    bufs[0, 1, :n] = xm
    c = 0
    t00 = tab[0]
    t01 = tab[1]
    t10 = tab[2]
    t11 = tab[3]
    t0 = tab[4]
    t1 = tab[5]
    for k in range(targets.shape[0]):
        target = targets[k]
        search_init(st, sf, m, prev, warm, half)
        r_lo = -1
        r_hi = -1
        r_hit = -1
        while True:
            lev = search_next(st)
            if lev < 0:
                break
            j = _free(c, r_lo, r_hi)
            big = lev0 + lev
            s1, s2 = step90_into(offsets[big], t00, t01, t10, t11, t0, t1, bufs[c, 0, :n],
                                 bufs[c, 1, :n], bufs[j, 0, :n], bufs[j, 1, :n], w)  # fmt: skip
            a_c, b_c = _affine(kc, mc, s1, s2)
            acoef[j] = a_c
            bcoef[j] = b_c
            u_l = u_min + big * step
            y = a_c + b_c * u_l
            role = search_record(st, sf, lev, y, target, direction)
            if role == 0:
                r_lo = j
            elif role == 1:
                r_hi = j
            else:  # y(u_l) == target exactly
                r_hit = j
                sf[U_HIT] = u_l
            if exact and st[HIT] < 0:
                ok, u_star = _exact(a_c, b_c, target, big, u_min, inv_step, n_full)
                if ok:
                    st[HIT] = lev
                    sf[U_HIT] = u_star
                    sf[Y_HIT] = a_c + b_c * u_star
                    r_hit = j
            if st[HIT] < 0 and abs(y - target) <= tol:
                st[HIT] = lev
                sf[U_HIT] = math.nan
                sf[Y_HIT] = y
                r_hit = j
        lev, buf, u, y, flags = _finish(st, sf, target, r_lo, r_hi, r_hit, acoef, bcoef, lev0,
                                        u_min, step, inv_step, n_full)  # fmt: skip
        if buf < 0:
            buf = _free(c, -1, -1)
            big = lev0 + lev
            s1, s2 = step90_into(offsets[big], t00, t01, t10, t11, t0, t1, bufs[c, 0, :n],
                                 bufs[c, 1, :n], bufs[buf, 0, :n], bufs[buf, 1, :n], w)  # fmt: skip
            a_c, b_c = _affine(kc, mc, s1, s2)
            u = _best_in_cell(a_c, b_c, target, big, u_min, step, inv_step, n_full)
            y = a_c + b_c * u
            st[NEVAL] += 1
        c = buf
        out_u[k] = u
        out_y[k] = y
        out_calls[k] = st[NEVAL]
        out_flags[k] = flags
        out_level[k] = lev0 + lev
        prev = lev
        if (k + 1) % 16 == 0:
            flush_array(bufs[c, 0, :n])
            flush_array(bufs[c, 1, :n])
    flush_array(bufs[c, 0, :n])
    flush_array(bufs[c, 1, :n])
    xp[:] = bufs[c, 0, :n]
    xm[:] = bufs[c, 1, :n]
    return prev


@jit
def _sma_into(rates, s_level, t_level, h, xp, xm, op, om, w):
    p_pa = rates[0, s_level, t_level]
    p_ap = rates[1, s_level, t_level]
    p_ma = rates[2, s_level, t_level]
    p_am = rates[3, s_level, t_level]
    sp = 0.0
    sm = 0.0
    for i in range(xp.shape[0]):
        a, b = sma_update(p_pa[i], p_ap[i], p_ma[i], p_am[i], h, xp[i], xm[i])
        op[i] = a
        om[i] = b
        sp += w[i] * a
        sm += w[i] * b
    return sp, sm


@jit
def invert_sma(targets, dts, s_levels, u_min, step, n_full, lev0, m, rates, xp, xm, w, bufs, kc,
               direction, tol, warm, half, prev, out_u, out_y, out_calls, out_flags,
               out_level):  # fmt: skip
    """Temperature inverse of the SMA model at tabulated stresses ``s_levels[k]`` (per step)."""
    st = np.zeros(ST_SIZE, dtype=np.int64)
    sf = np.zeros(SF_SIZE)
    acoef = np.zeros(4)
    bcoef = np.zeros(4)
    mc0 = np.zeros(3)
    n = xp.shape[0]
    bufs[0, 0, :n] = xp
    bufs[0, 1, :n] = xm
    c = 0
    inv_step = 1.0 / step
    for k in range(targets.shape[0]):
        target = targets[k]
        sl = s_levels[k]
        search_init(st, sf, m, prev, warm, half)
        r_lo = -1
        r_hi = -1
        r_hit = -1
        while True:
            lev = search_next(st)
            if lev < 0:
                break
            j = _free(c, r_lo, r_hi)
            big = lev0 + lev
            s1, s2 = _sma_into(rates, sl, big, dts[k], bufs[c, 0, :n], bufs[c, 1, :n],
                               bufs[j, 0, :n], bufs[j, 1, :n], w)  # fmt: skip
            a_c, b_c = _affine(kc[k], mc0, s1, s2)
            acoef[j] = a_c
            bcoef[j] = 0.0
            y = a_c
            role = search_record(st, sf, lev, y, target, direction)
            if role == 0:
                r_lo = j
            elif role == 1:
                r_hi = j
            else:  # y(u_l) == target exactly
                r_hit = j
                sf[U_HIT] = u_min + big * step
            if st[HIT] < 0 and abs(y - target) <= tol:
                st[HIT] = lev
                sf[U_HIT] = math.nan
                sf[Y_HIT] = y
                r_hit = j
        lev, buf, u, y, flags = _finish(st, sf, target, r_lo, r_hi, r_hit, acoef, bcoef, lev0,
                                        u_min, step, inv_step, n_full)  # fmt: skip
        if buf < 0:
            buf = _free(c, -1, -1)
            big = lev0 + lev
            s1, s2 = _sma_into(rates, sl, big, dts[k], bufs[c, 0, :n], bufs[c, 1, :n],
                               bufs[buf, 0, :n], bufs[buf, 1, :n], w)  # fmt: skip
            y, _ = _affine(kc[k], mc0, s1, s2)
            u = u_min + big * step
            st[NEVAL] += 1
        c = buf
        out_u[k] = u
        out_y[k] = y
        out_calls[k] = st[NEVAL]
        out_flags[k] = flags
        out_level[k] = lev0 + lev
        prev = lev
    xp[:] = bufs[c, 0, :n]
    xm[:] = bufs[c, 1, :n]
    return prev
