"""Compiled tracking-control inverse loops (seed Ch. 7's future work).

Ch. 7: "treat the inversion problem as a tracking control problem", with the HEM as the
control system (2.1)-(2.2).

The plant is the table-driven HEM step y_{k+1} = g(x_k, u_k): a model binding's read-only
``evaluate`` gives the one-step-ahead output at a quantized level, its ``commit`` applies a
level to the state -- the same compiled pair the bisection inverse uses
(``hemkit._kernels.inverse``); nothing of the model is re-implemented here. The output is affine
in the unquantized input given the level, y = A_l + B_l u (``inverse.py``).

One step, from the committed state x_k and the previous input u_{k-1}:

1. Safeguarded secant search for the level whose output brackets the target y*: the first
   evaluation is at the previous level (linearly extrapolated from the last two, as the warm
   start), the second a secant (Newton) step with the slope dy/dl remembered from the last
   step, then regula falsi inside the monotone bracket (y(a) < y* < y(b), virtual ends -1 and
   M), every proposal rounded and clamped strictly inside the bracket. After two proposals in
   a row that fail to halve the bracket the next one bisects, so the search ends in at most
   about 2 ceil(log2(M + 1)) + 1 evaluations and, on a monotone output, finds the same gap
   and level as the bisection (the gap holding y* is unique).
2. Rate penalty rho > 0: minimise J(u) = (y(u) - y*)^2 + rho (u - u_{k-1})^2 over the levels
   between u_{k-1}'s level and the inverse's level l* (outside that interval both terms grow
   on a monotone output). A Gauss-Newton step on the linearisation y ~ y* + s (u - u*) gives
   u_GN = (s^2 u* + rho u_{k-1}) / (s^2 + rho) (s the bracket's secant slope dy/du), then a
   discrete descent over neighbouring levels; within a level the input is the cell's
   minimiser (B_l (y* - A_l) + rho u_{k-1}) / (B_l^2 + rho), clipped to the cell.
3. Horizon N >= 2 (predictive): the first move is chosen among the 2W + 1 levels around the
   step-1/2 level by the cost over the horizon, the later moves given by the one-step
   controller (a rollout): J = sum_{j<N} (y_{k+1+j} - y*_{k+1+j})^2 + rho (u_{k+j} - u_{k+j-1})^2.
   The rollout commits to the state and a scratch copy restores it (``save``/``restore``).

The loop's per-step count ``out_calls`` holds every full pass over the cells except the final
commit: read-only evaluations plus the rollout's commits (as ``invert``'s count of evaluations).

flags: as ``inverse.py`` (bit 0 infeasible, bit 1 non-monotone bracket, bit 2 exact hit).
"""

from __future__ import annotations

import math

import numpy as np
from numba import literal_unroll

from . import jit
from .cells import FLUSH_EVERY, quantize, specialize
from .inverse import (
    EXACT,
    _centre,
    _consider,
    _finish,
    affine_output,
    commit90,
    commit180,
    commit180_band,
    commit_sma,
    evaluate90,
    evaluate90_ei,
    evaluate180,
    evaluate180_band,
    evaluate_sma,
    search_settings,
)
from .search import HI, HIT, LO, NEVAL, SF_SIZE, ST_SIZE, Y_HI, Y_LO, search_init

#: layout of the packed int64 settings of a tracking loop (the first six entries, like the first
#: four float ones, are the inverse loop's ``SI_*``/``SF_*``: ``inverse.search_settings`` reads them)
(TI_N_LEVELS, TI_ROUNDING, TI_LEV0, TI_M, TI_EXACT, TI_QUANTIZED, TI_HORIZON, TI_WINDOW,
 TI_HAS_U0, TI_SIZE) = range(10)  # fmt: skip
#: layout of the packed float64 settings
TF_U_MIN, TF_STEP, TF_DIRECTION, TF_TOL, TF_RHO, TF_U0, TF_SIZE = range(7)

#: fraction of a level step that keeps an in-cell input inside its rounding cell (inverse.py)
_CELL = 0.4999999


@jit
def cell_cost(a_c, b_c, target, big, u_prev, rho, u_min, step, inv_step, n_full, rounding):
    """(J, u, y): the best input inside level ``big``'s cell for J = (y - y*)^2 + rho (u - u_prev)^2.

    y = a_c + b_c u; with b_c = 0 (or the minimiser outside the cell) u is the level value.
    """
    u_l = u_min + big * step
    u = u_l
    if b_c != 0.0:
        uc = (b_c * (target - a_c) + rho * u_prev) / (b_c * b_c + rho)
        lo = u_l - _CELL * step
        hi = u_l + _CELL * step
        if uc < lo:
            uc = lo
        if uc > hi:
            uc = hi
        lev, clamped = quantize(uc, u_min, inv_step, n_full, rounding)
        if lev == big and not clamped:
            u = uc
    y = a_c + b_c * u
    e = y - target
    du = u - u_prev
    return e * e + rho * du * du, u, y


def make_tracking_loop(evaluate, commit, save, restore, name=None):
    """Compile the tracking-control loop for a model's ``evaluate``/``commit`` pair.

    ``save(a0, ..., a10, buf)`` / ``restore(a0, ..., a10, buf)`` copy the state held in the
    arrays to and from the scratch ``buf`` (the predictive rollout). The loop:
    ``loop(a0, ..., a10, targets, settings, settings_f, kc, mc, hist, scratch, out_u, out_y,
    out_calls, out_flags, out_level)`` with ``settings`` (``TI_*``) and ``settings_f``
    (``TF_*``); ``kc``/``mc`` and ``hist`` as in ``inverse.make_inverse_loop``. ``name``
    names the cached compiled functions (``cells.specialize``, with a digest of the four
    functions' bytecode); without one nothing is cached.
    """
    ns = dict(globals())
    pair = (evaluate, commit, save, restore)
    ns.update(evaluate=evaluate, commit=commit, save=save, restore=restore)
    base = name or "tracking_loop"
    for key in ("affine", "solve", "penalize", "one_step"):
        ns[key] = specialize(ns["_" + key], f"{base}_{key}", ns, cache=name is not None, deps=pair)
    return specialize(_loop, base, ns, cache=name is not None, deps=pair)


# The templates below read ``evaluate``, ``commit``, ``save``, ``restore`` and each other
# (``affine`` ...) as globals of the namespace ``make_tracking_loop`` compiles them in; these
# module-level names are placeholders and the templates are never compiled as they stand.
evaluate = commit = save = restore = affine = solve = penalize = one_step = None


def _affine(k, big, kc, mc, quantized, u_min, step, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10):
    """(A, B) of the one-step-ahead output y = A + B u at level ``big`` (read-only)."""
    kk = k if kc.shape[0] > 1 else 0
    s1, s2, s3 = evaluate(k, big, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)
    return affine_output(kc, mc, kk, s1, s2, s3, quantized, u_min + big * step)

def _solve(k, target, centre, slope_mem, st, sf, ab, ints, flts, kc, mc, a0, a1, a2, a3, a4, a5, a6,
          a7, a8, a9, a10):  # fmt: skip
    """Safeguarded secant search: (local level, u, y, flags, slope dy/dl, evaluations)."""
    n_full, rounding, lev0, m, exact, quantized, u_min, step, direction, tol, inv_step = search_settings(
        ints, flts
    )
    search_init(st, sf, m, -1, False, 1)
    p = centre if 0 <= centre < m else (m - 1) // 2
    last_l = -1
    last_y = 0.0
    slope = slope_mem
    width = m + 1
    slow = 0
    was_secant = False
    while True:
        big = lev0 + p
        a_c, b_c = affine(k, big, kc, mc, quantized, u_min, step, a0, a1, a2, a3, a4, a5, a6, a7, a8,
                          a9, a10)  # fmt: skip
        _consider(st, sf, ab, p, a_c, b_c, target, direction, exact, tol, big, u_min, step, inv_step,
                  n_full, rounding)  # fmt: skip
        lo = st[LO]
        hi = st[HI]
        if st[HIT] >= 0 or hi - lo <= 1:
            break
        y = a_c + b_c * (u_min + big * step)
        new_width = hi - lo
        if was_secant:
            slow = slow + 1 if 2 * new_width > width else 0
        width = new_width
        if last_l >= 0 and last_l != p:
            slope = (y - last_y) / (p - last_l)
        last_l = p
        last_y = y
        r = math.nan
        if slow < 2:
            if lo >= 0 and hi < m:
                dy = sf[Y_HI] - sf[Y_LO]
                if direction * dy > 0.0:
                    r = lo + (target - sf[Y_LO]) * (hi - lo) / dy
            elif direction * slope > 0.0:
                r = p + (target - y) / slope
        if math.isfinite(r):
            if r < lo + 1.0:
                r = lo + 1.0
            if r > hi - 1.0:
                r = hi - 1.0
            p = int(math.floor(r + 0.5))
            was_secant = True
        else:
            p = (lo + hi) // 2
            was_secant = False
            slow = 0
    lev, u, y, flags = _finish(st, sf, ab, target, lev0, u_min, step, inv_step, n_full, rounding)
    if st[LO] >= 0 and st[HI] < m:
        slope = (sf[Y_HI] - sf[Y_LO]) / (st[HI] - st[LO])
    return lev, u, y, flags, slope, st[NEVAL]


@jit(inline="always")
def _settings(ints, flts):
    """(n_full, rounding, lev0, m, quantized, u_min, step, rho) from the ``TI_*``/``TF_*`` settings."""
    return (ints[TI_N_LEVELS], ints[TI_ROUNDING], ints[TI_LEV0], ints[TI_M], ints[TI_QUANTIZED] != 0,
            flts[TF_U_MIN], flts[TF_STEP], flts[TF_RHO])  # fmt: skip


def _penalize(k, target, big_star, u_star, y_star, u_prev, slope_u, ints, flts, kc, mc, a0, a1, a2, a3,
             a4, a5, a6, a7, a8, a9, a10):  # fmt: skip
    """Rate-penalised level between u_prev's and ``big_star``: (level, u, y, J, evaluations)."""
    n_full, rounding, lev0, m, quantized, u_min, step, rho = _settings(ints, flts)
    inv_step = 1.0 / step
    e = y_star - target
    du = u_star - u_prev
    c_star = e * e + rho * du * du
    lp, _ = quantize(u_prev, u_min, inv_step, n_full, rounding)
    lp = min(max(lp, lev0), lev0 + m - 1)
    lo_l = min(lp, big_star)
    hi_l = max(lp, big_star)
    g = big_star
    if math.isfinite(slope_u):
        s2 = slope_u * slope_u
        u_gn = (s2 * u_star + rho * u_prev) / (s2 + rho)
        g, _ = quantize(u_gn, u_min, inv_step, n_full, rounding)
        g = min(max(g, lo_l), hi_l)
    evals = 0
    cur = big_star
    c_cur = c_star
    u_cur = u_star
    y_cur = y_star
    if g != big_star:
        a_c, b_c = affine(k, g, kc, mc, quantized, u_min, step, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9,
                          a10)  # fmt: skip
        evals += 1
        cur = g
        c_cur, u_cur, y_cur = cell_cost(a_c, b_c, target, g, u_prev, rho, u_min, step, inv_step,
                                        n_full, rounding)  # fmt: skip
    for d in (-1, 1):  # discrete descent: walk while J falls, then stop
        moved = False
        while True:
            nxt = cur + d
            if nxt < lo_l or nxt > hi_l:
                break
            if nxt == big_star:
                c, u, y = c_star, u_star, y_star
            else:
                a_c, b_c = affine(k, nxt, kc, mc, quantized, u_min, step, a0, a1, a2, a3, a4, a5, a6, a7,
                                  a8, a9, a10)  # fmt: skip
                evals += 1
                c, u, y = cell_cost(a_c, b_c, target, nxt, u_prev, rho, u_min, step, inv_step, n_full,
                                    rounding)  # fmt: skip
            if c < c_cur:
                cur, c_cur, u_cur, y_cur = nxt, c, u, y
                moved = True
            else:
                break
        if moved:
            break
    if c_star <= c_cur:
        return big_star, u_star, y_star, c_star, evals
    return cur, u_cur, y_cur, c_cur, evals

def _one_step(k, target, centre, slope_mem, u_prev, has_prev, st, sf, ab, ints, flts, kc, mc, a0, a1, a2,
             a3, a4, a5, a6, a7, a8, a9, a10):  # fmt: skip
    """Steps 1-2 of the module doc: (global level, u, y, J, flags, slope dy/dl, evaluations)."""
    lev0 = ints[TI_LEV0]
    step = flts[TF_STEP]
    rho = flts[TF_RHO]
    lev, u, y, flags, slope, ne = solve(k, target, centre, slope_mem, st, sf, ab, ints, flts, kc, mc,
                                        a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)  # fmt: skip
    big = lev0 + lev
    e = y - target
    cost = e * e
    if rho > 0.0 and has_prev:
        du = u - u_prev
        cost += rho * du * du
        b2, u2, y2, c2, ne2 = penalize(k, target, big, u, y, u_prev, slope / step, ints, flts, kc, mc,
                                       a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)  # fmt: skip
        ne += ne2
        if b2 != big or u2 != u:
            flags &= ~EXACT
        big, u, y, cost = b2, u2, y2, c2
    return big, u, y, cost, flags, slope, ne

def _loop(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, targets, ints, flts, kc, mc, hist, scratch,
         out_u, out_y, out_calls, out_flags, out_level):  # fmt: skip
    n_full, rounding, lev0, m, quantized, u_min, step, rho = _settings(ints, flts)
    horizon = ints[TI_HORIZON]
    window = ints[TI_WINDOW]
    has_prev = ints[TI_HAS_U0] != 0
    u_prev = flts[TF_U0]
    inv_step = 1.0 / step
    st = np.zeros(ST_SIZE, dtype=np.int64)
    sf = np.zeros(SF_SIZE)
    ab = np.zeros((4, 2))
    hh = np.empty(2, dtype=np.int64)
    n = targets.shape[0]
    slope = math.nan
    for k in range(n):
        target = targets[k]
        big, u, y, cost, flags, slope, ne = one_step(k, target, _centre(hist, m), slope, u_prev, has_prev,
                                                     st, sf, ab, ints, flts, kc, mc, a0, a1, a2, a3, a4,
                                                     a5, a6, a7, a8, a9, a10)  # fmt: skip
        if horizon >= 2 and k + 1 < n:
            rho_k = rho if has_prev else 0.0
            best = math.inf
            b_best, u_best, y_best = big, u, y
            c_lo = max(big - window, lev0)
            c_hi = min(big + window, lev0 + m - 1)
            for c in range(c_lo, c_hi + 1):
                a_c, b_c = affine(k, c, kc, mc, quantized, u_min, step, a0, a1, a2, a3, a4, a5, a6, a7,
                                  a8, a9, a10)  # fmt: skip
                ne += 1
                total, uc, yc = cell_cost(a_c, b_c, target, c, u_prev, rho_k, u_min, step, inv_step,
                                          n_full, rounding)  # fmt: skip
                save(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, scratch)
                commit(k, c, False, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)
                h0 = c - lev0
                h1 = hist[0]
                up = uc
                sm = slope
                for j in range(1, horizon):
                    if k + j >= n:
                        break
                    hh[0] = h0
                    hh[1] = h1
                    bj, uj, yj, cj, _f, sm, nej = one_step(k + j, targets[k + j], _centre(hh, m), sm, up,
                                                           True, st, sf, ab, ints, flts, kc, mc, a0, a1,
                                                           a2, a3, a4, a5, a6, a7, a8, a9, a10)  # fmt: skip
                    ne += nej
                    total += cj
                    if j < horizon - 1 and k + j + 1 < n:
                        commit(k + j, bj, False, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)
                        ne += 1
                    h1 = h0
                    h0 = bj - lev0
                    up = uj
                ne += 1  # the candidate's own commit
                restore(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, scratch)
                if total < best:
                    best = total
                    b_best, u_best, y_best = c, uc, yc
            if b_best != big or u_best != u:
                flags &= ~EXACT
            big, u, y = b_best, u_best, y_best
        flush_now = (k + 1) % FLUSH_EVERY == 0 or k == n - 1
        commit(k, big, flush_now, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)
        out_u[k] = u
        out_y[k] = y
        out_calls[k] = ne
        out_flags[k] = flags
        out_level[k] = big
        hist[1] = hist[0]
        hist[0] = big - lev0
        u_prev = u
        has_prev = True



# ------------------------------------------------- state copies of the bindings (rollout)
# Which of the binding's arrays are state (``models/*.inverse_binding``): 180-degree x (slot 3);
# its band variant also the running sum (slot 7); 90-degree x+, x- (slots 7, 8); SMA x_M+,
# x_M-, x_Mt (slots 3, 4, 5). These tuples are the one statement of it: the rollout's
# ``save``/``restore`` are compiled from them (:func:`state_copies`), and the Python side sizes
# the scratch buffer from them (``hemkit.inverse.tracking``).

#: state slots per tracking loop (the scratch buffer holds their concatenation)
STATE_SLOTS_180 = (3,)
STATE_SLOTS_180_BAND = (3, 7)
STATE_SLOTS_90 = (7, 8)
STATE_SLOTS_SMA = (3, 4, 5)


@jit(inline="always")
def _copy_into(dst, off, src):
    for i in range(src.shape[0]):
        dst[off + i] = src[i]
    return off + src.shape[0]


@jit(inline="always")
def _copy_from(src, off, dst):
    for i in range(dst.shape[0]):
        dst[i] = src[off + i]
    return off + dst.shape[0]


SLOTS = ()  # placeholder: state_copies compiles the templates below with the loop's own slots


def _save(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, buf):
    """Copy the state arrays ``args[s]``, s in ``SLOTS``, one after another into ``buf``."""
    args = (a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)
    off = 0
    for s in literal_unroll(SLOTS):
        off = _copy_into(buf, off, args[s])


def _restore(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, buf):
    """Copy ``buf`` back into the state arrays ``args[s]``, s in ``SLOTS`` (inverse of ``_save``)."""
    args = (a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)
    off = 0
    for s in literal_unroll(SLOTS):
        off = _copy_from(buf, off, args[s])


def state_copies(slots, name: str):
    """``(save, restore)`` of a binding whose state arrays are ``a{s}``, s in ``slots``.

    Compiled inline from the ``_save``/``_restore`` templates with ``SLOTS = slots`` (the slot
    numbers are compile-time constants, so the loops over them unroll); ``name`` names the cached
    functions.
    """
    ns = dict(globals())
    ns["SLOTS"] = tuple(int(s) for s in slots)
    tag = "_".join(str(s) for s in ns["SLOTS"])
    return tuple(specialize(t, f"{name}_{t.__name__[1:]}_{tag}", ns, inline="always")
                 for t in (_save, _restore))  # fmt: skip


def _tracking_loop(evaluate, commit, slots, name):
    return make_tracking_loop(evaluate, commit, *state_copies(slots, name), name)


track180 = _tracking_loop(evaluate180, commit180, STATE_SLOTS_180, "track180")
track180_band = _tracking_loop(evaluate180_band, commit180_band, STATE_SLOTS_180_BAND, "track180_band")
track90 = _tracking_loop(evaluate90, commit90, STATE_SLOTS_90, "track90")
track90_ei = _tracking_loop(evaluate90_ei, commit90, STATE_SLOTS_90, "track90_ei")
track_sma = _tracking_loop(evaluate_sma, commit_sma, STATE_SLOTS_SMA, "track_sma")
