"""Compiled inverse time loops: bisection over quantized levels inside the kernel.

Per time step each candidate level is evaluated read-only from the committed state (the
one-step-ahead output integrals, no stores), and the accepted level is then applied to the
state in place once -- the structure of the C reference's ``inv180`` (n read-only evaluations
plus one state-writing update). Evaluations per step <= ceil(log2(M + 1)).

Outputs are affine in the unquantized input given the candidate state,
y = A + B u with A = k0 + k1 S1 + k2 S2 + k3 S3 and B = m0 + m1 S1 + m2 S2 + m3 S3 (S the
model's integrals, ``model.output_coefficients``), which gives Algorithm 1's exact
correction: if u* = (y* - A)/B rounds to the candidate level the target is met exactly
(line 15 of Algorithm 1, generalised).

The time loop is written once (:func:`make_inverse_loop`); a model contributes an
``evaluate``/``commit`` pair and its data tuple (``model.inverse_binding``), and the loops
``invert180``, ``invert90``, ``invert90_ei`` and ``invert_sma`` are generated from it.

flags: bit 0 infeasible (saturated), bit 1 non-monotone bracket seen, bit 2 exact hit.
"""

from __future__ import annotations

import math

import numpy as np

from . import jit
from .candidates import sma_eval
from .cells import FLUSH_EVERY, flush_array, quantize, specialize
from .ferro90 import eval90_table, eval90_table_ei, step90_table
from .ferro180 import eval180_band, eval180_table, step180_band, step180_table, weighted_sum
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

INFEASIBLE = 1
NONMONOTONE = 2
EXACT = 4

# per-role affine coefficients: 0 low end, 1 high end, 2 hit, 3 best
R_LO = 0
R_HI = 1
R_HIT = 2
R_BEST = 3


@jit
def _exact(a_coef, b_coef, target, level, u_min, inv_step, n_full, rounding):
    """(True, u*) if u* = (target - A)/B rounds to ``level`` without clamping."""
    if b_coef == 0.0:
        return False, 0.0
    u = (target - a_coef) / b_coef
    if not math.isfinite(u):
        return False, 0.0
    lev, clamped = quantize(u, u_min, inv_step, n_full, rounding)
    return (lev == level) and not clamped, u


@jit
def _best_in_cell(a_coef, b_coef, target, level, u_min, step, inv_step, n_full, rounding):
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
    lev, clamped = quantize(u, u_min, inv_step, n_full, rounding)
    return u if (lev == level and not clamped) else u_l


@jit
def _consider(st, sf, ab, lev, a_c, b_c, target, direction, exact, tol, big, u_min, step,
              inv_step, n_full, rounding):  # fmt: skip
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
        ok, u_star = _exact(a_c, b_c, target, big, u_min, inv_step, n_full, rounding)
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
def _finish(st, sf, ab, target, lev0, u_min, step, inv_step, n_full, rounding):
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
    u = _best_in_cell(a_c, b_c, target, lev0 + lev, u_min, step, inv_step, n_full, rounding)
    return lev, u, a_c + b_c * u, flags


#: layout of the packed search settings of :func:`make_inverse_loop`'s loop
SI_N_LEVELS, SI_ROUNDING, SI_LEV0, SI_M, SI_EXACT, SI_QUANTIZED, SI_WARM, SI_HALF = range(8)
SF_U_MIN, SF_STEP, SF_DIRECTION, SF_TOL = range(4)


def make_inverse_loop(evaluate, commit, name=None):
    """Compile the one inverse time loop for a model's ``evaluate``/``commit`` pair.

    ``evaluate(k, level, a0, ..., a10)`` returns the model's three integrals (zeros where it
    has fewer) one step ahead at ``level`` without storing anything; ``commit(k, level,
    flush_now, a0, ..., a10)`` applies the accepted level to the state held in the arrays. The
    pair is a compile-time constant of the returned loop, so the evaluation inlines as in a
    hand-written loop.

    The loop: ``loop(a0, ..., a10, targets, settings, settings_f, kc, mc, hist, out_u, out_y,
    out_calls, out_flags, out_level)``: ``a0..a10`` the model's arrays (``N_SLOTS``), the
    search settings packed as int64 ``settings`` (``SI_*``: number of levels, rounding code,
    first level and number of levels searched, exact correction, level-only output, warm
    start, warm half width) and float64 ``settings_f`` (``SF_*``: u_min, level step,
    direction, ytol). ``kc``/``mc`` (rows of 4: constant and three integrals) give the affine
    output A + B u (one row, or one per step); with the level-only flag B u_l is folded into A,
    so there is no exact correction inside a cell. ``hist`` = (previous local level, the one
    before) for the warm start, updated in place. ``name`` names the cached compiled loop
    (``cells.specialize``; a closure would recompile in every process); without one it is
    not cached.
    """
    ns = dict(globals())
    ns.update(evaluate=evaluate, commit=commit)
    return specialize(_loop, name or "inverse_loop", ns, cache=name is not None, deps=(evaluate, commit))


# ``_loop`` reads ``evaluate`` and ``commit`` as globals of the namespace ``make_inverse_loop``
# compiles it in (``cells.specialize``); these module-level names are placeholders.
evaluate = commit = None


def _loop(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, targets, settings, settings_f, kc, mc, hist,
         out_u, out_y, out_calls, out_flags, out_level):  # fmt: skip
    n_full = settings[SI_N_LEVELS]
    rounding = settings[SI_ROUNDING]
    lev0 = settings[SI_LEV0]
    m = settings[SI_M]
    exact = settings[SI_EXACT] != 0
    quantized = settings[SI_QUANTIZED] != 0
    warm = settings[SI_WARM] != 0
    half = settings[SI_HALF]
    u_min = settings_f[SF_U_MIN]
    step = settings_f[SF_STEP]
    direction = settings_f[SF_DIRECTION]
    tol = settings_f[SF_TOL]
    inv_step = 1.0 / step
    st = np.zeros(ST_SIZE, dtype=np.int64)
    sf = np.zeros(SF_SIZE)
    ab = np.zeros((4, 2))
    n = targets.shape[0]
    per_step = kc.shape[0] > 1
    for k in range(n):
        target = targets[k]
        kk = k if per_step else 0
        search_init(st, sf, m, _centre(hist, m), warm, half)
        while True:
            lev = search_next(st)
            if lev < 0:
                break
            big = lev0 + lev
            s1, s2, s3 = evaluate(k, big, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)
            a_c = kc[kk, 0] + kc[kk, 1] * s1 + kc[kk, 2] * s2 + kc[kk, 3] * s3
            b_c = mc[kk, 0] + mc[kk, 1] * s1 + mc[kk, 2] * s2 + mc[kk, 3] * s3
            if quantized:
                a_c += b_c * (u_min + big * step)
                b_c = 0.0
            _consider(st, sf, ab, lev, a_c, b_c, target, direction, exact, tol, big, u_min, step,
                      inv_step, n_full, rounding)  # fmt: skip
        lev, u, y, flags = _finish(st, sf, ab, target, lev0, u_min, step, inv_step, n_full, rounding)
        flush_now = (k + 1) % FLUSH_EVERY == 0 or k == n - 1
        commit(k, lev0 + lev, flush_now, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)
        _store(k, lev, lev0, u, y, st[NEVAL], flags, hist, out_u, out_y, out_calls, out_flags,
               out_level)  # fmt: skip



# --------------------------------------------------------------- model bindings
# The loop passes N_SLOTS arrays as separate arguments (the binding's data padded with empty
# arrays; each function names the slots it does not use _5.._10). Measured at 40x40, indexing
# a data tuple inside the evaluation ran ~15% slower and star-unpacking it ~50%; the pairs
# and the table eval/step kernels are inlined at the IR level (inline="always").
N_SLOTS = 11


@jit(inline="always")
def evaluate180(k, level, offsets, g_tab, d_tab, x, w, _5, _6, _7, _8, _9, _10):
    """Read-only sum w (g x + d) at ``level`` (180-degree table)."""
    return eval180_table(offsets[level], g_tab, d_tab, x, w), 0.0, 0.0


@jit(inline="always")
def commit180(k, level, flush_now, offsets, g_tab, d_tab, x, w, _5, _6, _7, _8, _9, _10):
    """Apply ``level`` to x in place (periodic subnormal flush, see ``cells.FLUSH``)."""
    step180_table(offsets[level], g_tab, d_tab, x, w)
    if flush_now:
        flush_array(x)


@jit(inline="always")
def evaluate180_band(k, level, offsets, g_tab, d_tab, x, w, band_lo, band_hi, running, _8, _9, _10):
    """Read-only S + sum w (g x + d - x) over level's active band; ``running`` = (S, N_c)."""
    nc = int(running[1])
    return running[0] + eval180_band(offsets[level], g_tab, d_tab, x, w, band_lo, band_hi, nc), 0.0, 0.0


@jit(inline="always")
def commit180_band(k, level, flush_now, offsets, g_tab, d_tab, x, w, band_lo, band_hi, running, _8,
                   _9, _10):  # fmt: skip
    """Apply ``level`` on its band and update S; at a flush S is recomputed from the state."""
    nc = int(running[1])
    running[0] += step180_band(offsets[level], g_tab, d_tab, x, w, band_lo, band_hi, nc)
    if flush_now:
        flush_array(x)
        running[0] = weighted_sum(w, x)


@jit(inline="always")
def evaluate90(k, level, offsets, t00, t01, t10, t11, t0, t1, xp, xm, w, _10):
    """Read-only (sum w (x+ - x-), sum w (x+ + x-), 0) at ``level`` (90-degree table)."""
    sd, st = eval90_table(offsets[level], t00, t01, t10, t11, t0, t1, xp, xm, w)
    return sd, st, 0.0


@jit(inline="always")
def commit90(k, level, flush_now, offsets, t00, t01, t10, t11, t0, t1, xp, xm, w, _10):
    """Apply ``level`` to (x+, x-) in place."""
    step90_table(offsets[level], t00, t01, t10, t11, t0, t1, xp, xm, w)
    if flush_now:
        flush_array(xp)
        flush_array(xm)


@jit(inline="always")
def evaluate90_ei(k, level, offsets, t00, t01, t10, t11, t0, t1, xp, xm, w, w_ei):
    """Read-only (sum w (x+ - x-), sum w (x+ + x-), sum w E_I (x+ - x-)) at ``level``."""
    return eval90_table_ei(offsets[level], t00, t01, t10, t11, t0, t1, xp, xm, w, w_ei)


@jit(inline="always")
def evaluate_sma(k, level, rates, s_levels, dts, xp, xm, xt, w, _7, _8, _9, _10):
    """Read-only (sum w x_M+, sum w x_M-, sum w x_Mt) at temperature ``level`` and step k's stress."""
    return sma_eval(rates, s_levels[k], level, dts[k], xp, xm, xt, w, False)


@jit(inline="always")
def commit_sma(k, level, flush_now, rates, s_levels, dts, xp, xm, xt, w, _7, _8, _9, _10):
    """Apply temperature ``level`` at step k's stress (sma_update flushes each value)."""
    sma_eval(rates, s_levels[k], level, dts[k], xp, xm, xt, w, True)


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


#: The inverse loops, one per model binding (all from :func:`make_inverse_loop`).
invert180 = make_inverse_loop(evaluate180, commit180, "invert180")
invert180_band = make_inverse_loop(evaluate180_band, commit180_band, "invert180_band")
invert90 = make_inverse_loop(evaluate90, commit90, "invert90")
invert90_ei = make_inverse_loop(evaluate90_ei, commit90, "invert90_ei")  # w_ei fills commit90's spare slot
invert_sma = make_inverse_loop(evaluate_sma, commit_sma, "invert_sma")
