"""Compiled sampled-data closed loop of the 90-degree plant, rod, inverse and SMC laws.

Table-driven 90-degree plant, a linear actuator (the lumped rod (4.3) or any discrete n-state
LTI plant, e.g. the reduced distributed rod), bisection inverse and hemkit's sliding-mode laws,
the whole time loop in one call.

The plant and inverse use the same table kernels as ``simulate`` and ``invert``: the inverse's
90-degree binding (``inverse.evaluate90`` read-only, ``inverse.commit90`` committing), the plant
``ferro90.step90_table``, and the same bisection (``search`` / ``inverse._consider`` /
``inverse._finish``); nothing is copied. Outputs are the model's affine rows
(``model.output_coefficients`` padded to (1 + 3) entries, ``models.base.pad_coefficients``), as in
the inverse loop: strain = kc . [1, S1, S2, S3] + E mc . [1, S1, S2, S3].

Sliding-mode law (seed eqs. 4.5-4.13), state ``cs = (y1, v, t_prev, started)``::

    y2 = y - y_d;  y1 <- y1 + (t - t_prev) y2          (backward rectangle of (4.7))
    s  = lam y1 + y2                                    (4.5)
    u  = (dy_d - a y - lam y2)/b + w/b                  (4.10), (4.11)
    w  = -K sign(s) (law 0) | -K sat(s/phi) (law 1)
       | -alpha sqrt|s| sign(s) + v,  v <- v - (t - t_prev) beta sign(s)   (law 2, super-twisting)

flags per plant step: bit 0 update step, bit 1 fixed point not converged, bit 2 inverse
infeasible, bit 3 inverse non-monotone bracket, bit 4 plant field clamped to the table range,
bit 5 the fixed-point iteration revisited an earlier iterate exactly (a cycle: with a quantized
field and the sign law the map g is piecewise constant and may have no fixed point; the
iteration stops there instead of running to the cap; also counted as not converged).
"""

from __future__ import annotations

import math

import numpy as np

from . import jit
from .cells import FLUSH_EVERY, flush_array, quantize
from .ferro90 import _sums90, step90_table
from .inverse import _centre, _consider, _finish, commit90, evaluate90
from .search import (
    HI,
    HIT,
    LO,
    PHASE,
    Q2,
    SF_SIZE,
    SLOW_SECANT,
    ST_SIZE,
    Y_HI,
    Y_LO,
    search_init,
    search_next,
    secant_proposal,
)

LAW_SIGN = 0
LAW_SATURATION = 1
LAW_SUPER_TWISTING = 2

F_UPDATE = 1
F_NOT_CONVERGED = 2
F_INFEASIBLE = 4
F_NONMONOTONE = 8
F_CLAMPED = 16
F_CYCLE = 32
#: iterates remembered for the cycle test of the fixed-point iteration
N_RING = 8

# controller parameter vector: a, b, lam, K, phi, alpha, beta, anti-windup switch
P_A = 0
P_B = 1
P_LAM = 2
P_K = 3
P_PHI = 4
P_ALPHA = 5
P_BETA = 6
#: > 0: conditional integration (anti-windup): an update whose inverse saturated keeps the
#: surface integral y1 (and the super-twisting v) of the previous update
P_ANTI_WINDUP = 7
N_PARAMS = 8
N_CSTATE = 4


@jit
def _sign(s):
    if s > 0.0:
        return 1.0
    if s < 0.0:
        return -1.0
    return 0.0


@jit
def smc_law(law, p, cs, t, yd, dyd, y, cs_new):
    """(u, s) of the sliding-mode law at ``t``; the updated state goes to ``cs_new``."""
    a = p[P_A]
    b = p[P_B]
    lam = p[P_LAM]
    y2 = y - yd
    dt = t - cs[2] if cs[3] > 0.0 else 0.0
    y1 = cs[0] + dt * y2
    s = lam * y1 + y2
    sg = _sign(s)
    v = cs[1]
    if law == LAW_SIGN:
        w = -p[P_K] * sg
    elif law == LAW_SATURATION:
        r = s / p[P_PHI]
        if r > 1.0:
            r = 1.0
        elif r < -1.0:
            r = -1.0
        w = -p[P_K] * r
    else:
        v = v - dt * p[P_BETA] * sg
        w = -p[P_ALPHA] * math.sqrt(abs(s)) * sg + v
    cs_new[0] = y1
    cs_new[1] = v
    cs_new[2] = t
    cs_new[3] = 1.0
    return (dyd - a * y - lam * y2) / b + w / b, s


@jit(inline="always")
def _output(kc, mc, s1, s2, s3):
    """(A, B) of the output A + B u from a padded coefficient row and the integrals."""
    return (kc[0] + kc[1] * s1 + kc[2] * s2 + kc[3] * s3,
            mc[0] + mc[1] * s1 + mc[2] * s2 + mc[3] * s3)  # fmt: skip


@jit(inline="always")
def _planes(tab):
    """The six planes (n00, n01, n10, n11, d0, d1) of a 90-degree table (``ferro90.table90_block``)."""
    return tab[0], tab[1], tab[2], tab[3], tab[4], tab[5]


#: warm-start modes of the loop's inverse (``settings``' ``warm``)
WARM_OFF = 0  # cold bisection over all levels
WARM_WINDOW = 1  # search.py's window: probe c - 1 and c + 1 first (InverseCompensator's warm start)
WARM_CENTRE = 2  # probe c, then its neighbour on the target's side, then bisect what is left
WARM_SECANT = 3  # probe c, then secant / regula falsi steps with the remembered slope dy/dl


@jit(inline="always")
def _level90(lev, target, inverse, exact, st, sf, ab, cache, stamp):
    """Evaluate (or recall) local level ``lev`` and record it in the search; 1 if it was a grid pass."""
    offsets, tab, xp, xm, w, kc, mc, u_min, step, n_full, rounding, lev0, m = inverse
    cache_a, cache_b, cache_id = cache
    big = lev0 + lev
    passes = 0
    if cache_id[lev] == stamp:
        a_c = cache_a[lev]
        b_c = cache_b[lev]
    else:
        t00, t01, t10, t11, t0, t1 = _planes(tab)
        s1, s2, s3 = evaluate90(0, big, offsets, t00, t01, t10, t11, t0, t1, xp, xm, w, xp[:0])
        a_c, b_c = _output(kc, mc, s1, s2, s3)
        cache_a[lev] = a_c
        cache_b[lev] = b_c
        cache_id[lev] = stamp
        passes = 1
    _consider(st, sf, ab, lev, a_c, b_c, target, 1.0, exact, 0.0, big, u_min, step, 1.0 / step, n_full,
              rounding)  # fmt: skip
    return passes


@jit
def _secant90(c, target, inverse, exact, st, sf, ab, cache, stamp, slope_mem):
    """Safeguarded secant search from local level ``c``; returns the grid passes made.

    The probes of ``tracking._solve`` (docs/tracking-inverse.md) on the memoised evaluations:
    c first; then, while the bracket (a, b) is open, regula falsi between a and b when both
    are levels, else a secant step r = p + (y* - y(p)) / s from the last probe p with the
    slope s = dy/dl of the last two probes (``slope_mem[0]``, the previous search's final
    bracket slope, before the second probe); with no usable slope the neighbour of c on the
    target's side. Every proposal is rounded and clamped strictly inside (a, b); after
    ``SLOW_SECANT`` proposals in a row that fail to halve the bracket the next one bisects, so
    the search ends in at most about 2 ceil(log2(m + 1)) + 1 evaluations. Only the order of
    the probes differs from the bisection (see :func:`_inverse90`). ``slope_mem[0]`` is
    updated for the next search.
    """
    cache_a, cache_b, _id = cache
    u_min, step, lev0, m = inverse[7], inverse[8], inverse[11], inverse[12]
    passes = 0
    p = c
    last_l = -1
    last_y = 0.0
    slope = slope_mem[0]
    width = m + 1
    slow = 0
    was_secant = False
    while True:
        passes += _level90(p, target, inverse, exact, st, sf, ab, cache, stamp)
        lo = st[LO]
        hi = st[HI]
        if st[HIT] >= 0 or hi - lo <= 1:
            break
        y = cache_a[p] + cache_b[p] * (u_min + (lev0 + p) * step)
        new_width = hi - lo
        if was_secant:
            slow = slow + 1 if 2 * new_width > width else 0
        width = new_width
        if last_l >= 0:
            slope = (y - last_y) / (p - last_l)
        last_l = p
        last_y = y
        q = secant_proposal(st, sf, p, y, slope, slow, target, 1.0)
        if q < 0 and p == c and slow < SLOW_SECANT:  # no slope yet: c's neighbour on the target's side
            q = c + 1 if lo == c else c - 1
        if q >= 0:
            p = q
            was_secant = True
        else:
            p = (lo + hi) // 2
            was_secant = False
            slow = 0
    if st[LO] >= 0 and st[HI] < m:
        slope = (sf[Y_HI] - sf[Y_LO]) / (st[HI] - st[LO])
    if slope > 0.0:
        slope_mem[0] = slope
    return passes


@jit
def _inverse90(target, inverse, exact, hist, st, sf, ab, cache, stamp, warm, centre, slope_mem):
    """Read-only bisection of the 90-degree model: (global level, input, output, flags, passes).

    The evaluations are the inverse loop's (``inverse.evaluate90``) and the search its
    ``_consider``/``_finish``; the accepted level is committed by the caller (``commit90``).
    ``inverse`` is packed as in :func:`closed_loop90`. ``cache`` = (a, b, id) memoises the
    output coefficients per local level for the current state: entries with id == ``stamp``
    are reused (the implicit coupling's iterations search the same, uncommitted state, so their
    bisection paths share most levels); the result is bit-for-bit the uncached one. ``passes``
    counts the grid passes made (memoised levels are not passes).

    ``warm`` (``WARM_*``) starts the search at c = ``centre`` if >= 0 (the loop passes the
    previous fixed-point iterate's level, whose evaluation is memoised), else c = ``_centre(hist)``
    (the extrapolated previous update's level). ``WARM_CENTRE`` evaluates c first and then the
    neighbour on the target's side, so a target in c's cell (with the exact correction) costs one
    pass and one in an adjacent gap two, against three for ``WARM_WINDOW`` (c - 1, c + 1, then c).
    ``WARM_SECANT`` evaluates c and then steps by secant / regula falsi (:func:`_secant90`, the
    slope remembered in ``slope_mem``): where the extrapolation misses by two levels (the level
    turning back), the second probe lands on the target's level instead of starting a bisection
    over the half-range beyond c's neighbour.

    Why the level is the cold search's: every search keeps a bracket (a, b) with
    y(a) < y* < y(b) and stops when b = a + 1 or a level is hit; for a strictly increasing y the
    final gap is the unique one containing y*, whatever levels were probed, and the level and
    input chosen in it depend only on y and the affine coefficients at a and b (the same
    numbers, memoised or not). A start that probes other levels can differ only where the
    search stops early at an exact hit (u* = (y* - A)/B rounds to a probed level) and another
    level also admits one, or where y is not monotone (then ``BEST`` is over different probes);
    ``tests/test_loop_warm.py`` checks bit-identity on the seed's cases. The worst case is the
    cold bound + 2 passes ('centre', 'window'), about twice the cold bound + 1 ('secant').
    """
    m = inverse[12]
    passes = 0
    c = -1
    if warm != WARM_OFF:
        c = centre if 0 <= centre < m else _centre(hist, m)
    if warm == WARM_WINDOW:
        search_init(st, sf, m, c, True, 1)
    elif warm == WARM_SECANT and c >= 0:
        search_init(st, sf, m, -1, False, 1)
        passes += _secant90(c, target, inverse, exact, st, sf, ab, cache, stamp, slope_mem)
    else:
        search_init(st, sf, m, -1, False, 1)
        if c >= 0:
            passes += _level90(c, target, inverse, exact, st, sf, ab, cache, stamp)
            q = c + 1 if st[LO] == c else c - 1
            if st[HIT] < 0 and 0 <= q < m:
                st[Q2] = q  # search_next probes Q2 first when it lies inside the bracket
                st[PHASE] = 1
    while True:
        lev = search_next(st)
        if lev < 0:
            break
        passes += _level90(lev, target, inverse, exact, st, sf, ab, cache, stamp)
    lev0 = inverse[11]
    u_min, step, n_full, rounding = inverse[7], inverse[8], inverse[9], inverse[10]
    lev, u, y, flags = _finish(st, sf, ab, target, lev0, u_min, step, 1.0 / step, n_full, rounding)
    return lev0 + lev, u, y, flags, passes


@jit(inline="always")
def _flush_due(k, every, n):
    """Whether a flush of the inverse state is due in the window of the update at step k.

    The state committed at update k is read next at update k + every; a periodic flush (after
    plant step j, j % FLUSH_EVERY == 0) in j = k + 1 .. min(k + every, n - 1) flushes it, so
    flushing right after its commit is the same (flush is idempotent, and nothing reads the
    state in between).
    """
    first = (k + FLUSH_EVERY) // FLUSH_EVERY * FLUSH_EVERY
    return first <= min(k + every, n - 1)


@jit(inline="always")
def _search_scratch(m):
    """(st, sf, ab, hist, slope_mem, cache) of :func:`_inverse90` for ``m`` levels, empty."""
    cache = (np.zeros(m), np.zeros(m), np.full(m, -1, dtype=np.int64))
    st = np.zeros(ST_SIZE, dtype=np.int64)
    hist = np.full(2, -1, dtype=np.int64)
    return st, np.zeros(SF_SIZE), np.zeros((4, 2)), hist, np.full(1, math.nan), cache


@jit
def closed_loop90(signals, settings, plant, inverse, controller, outputs):
    """Run the loop over ``timepts``; states ``p_x*``, ``i_x*``, ``cs`` end at the final time.

    Step k -> k+1 applies field E_{k+1} to the discrete n-state linear plant
    x_{k+1} = Phi x_k + Gam eps_{k+1}, y_{k+1} = C x_{k+1} + D eps_{k+1} = C Phi x_k + cb eps_{k+1}
    with cb = C Gam + D (the lumped rod (4.3) is n = 1, C = 1, D = 0: y_{k+1} = phi y_k +
    gam eps_{k+1}). Control updates happen on steps with k % every == 0: explicit, u from the
    measurement at t_k; implicit, u from the measurement at t_{k+1}, solved by fixed-point (or
    secant) iteration from y_k; C Phi x_k is computed once per step, so an iteration costs the
    same for any n.

    Packed arguments (tuples, unpacked once here; built by ``hemkit.loops.sliding_mode``):

    - ``signals`` = (timepts, yd, dyd, noise);
    - ``settings`` = (every, implicit, delay, secant, xtol, rtol, max_iter, quantize_field,
      lti, y0, e0, exact, warm) with ``lti`` = (Phi (n, n), Gam (n,), C (n,), cb, x (n,)); ``x``
      holds x_0 on entry and the final state on exit; ``warm`` the inverse's ``WARM_*`` start;
    - ``plant`` = (offsets, tab, xp, xm, w, kc, mc, u_min, step, n_levels, rounding) of the
      table-driven 90-degree plant;
    - ``inverse`` = (offsets, tab, xp, xm, w, kc, mc, u_min, step, n_full, rounding, lev0, m);
    - ``controller`` = (law, parameters, state);
    - ``outputs`` = (y, eps, field, u, s, iter, flags, evals), filled per plant step; ``evals``
      counts the grid passes of the update's read-only evaluations (the inverse's levels not
      memoised and, where the update iterates, the plant's distinct levels), not the commit and
      the plant step. An update that does not iterate (explicit, or a delayed measurement)
      commits the inverse right after its search; an iterating one commits at the next update
      (``pending``), the state's periodic flushes done with the commit (:func:`_flush_due`).
    """
    timepts, yd, dyd, noise = signals
    (every, implicit, delay, secant, xtol, rtol, max_iter, quantize_field,
     lti, y0, e0, exact, warm) = settings  # fmt: skip
    l_phi, l_gam, l_c, l_cb, l_x = lti
    n_x = l_x.shape[0]
    l_ax = np.zeros(n_x)
    p_offsets, p_tab, p_xp, p_xm, p_w, p_kc, p_mc, p_umin, p_step, p_nlev, p_round = plant
    i_offsets, i_tab, i_xp, i_xm, i_w, i_kc, i_mc, i_umin, i_step, i_nfull, i_round, i_lev0, i_m = inverse
    law, cp, cs = controller
    out_y, out_eps, out_field, out_u, out_s, out_iter, out_flags, out_evals = outputs
    n = timepts.shape[0]
    p_inv = 1.0 / p_step
    q00, q01, q10, q11, q0, q1 = _planes(p_tab)
    r00, r01, r10, r11, r0, r1 = _planes(i_tab)
    st, sf, ab, hist, slope_mem, cache = _search_scratch(i_m)
    cs_trial = np.zeros(cs.shape[0])
    cs_best = np.zeros(cs.shape[0])
    ring = np.zeros(N_RING)
    empty = p_w[:0]  # the unused E_I-weight slot of the 90-degree binding
    p_memo_a = np.zeros(p_nlev)  # the plant's (A, B) per level within the update k = p_memo_id
    p_memo_b = np.zeros(p_nlev)
    p_memo_id = np.full(p_nlev, -1, dtype=np.int64)
    # initial outputs
    s1, s2 = _sums90(p_w, p_xp, p_xm)
    a0, b0 = _output(p_kc, p_mc, s1, s2, 0.0)
    out_y[0] = y0
    out_eps[0] = a0 + b0 * e0
    out_field[0] = e0
    out_u[0] = math.nan
    out_s[0] = math.nan
    out_iter[0] = 0
    out_flags[0] = 0
    out_evals[0] = 0
    e_held = e0
    lev_held, clamp_held = quantize(e0, p_umin, p_inv, p_nlev, p_round)
    u_held = math.nan
    s_held = math.nan
    pending = -1  # inverse level accepted by the last iterated update, not yet committed
    pending_flush = False
    for k in range(n - 1):
        flags = 0
        iters = 0
        evals = 0
        yk = out_y[k]
        # y_{k+1} = C Phi x_k + cb eps_{k+1}: the state part once per step
        for i in range(n_x):
            acc = 0.0
            for j in range(n_x):
                acc += l_phi[i, j] * l_x[j]
            l_ax[i] = acc
        y_free = 0.0
        for i in range(n_x):
            y_free += l_c[i] * l_ax[i]
        if k % every == 0:
            flags |= F_UPDATE
            if implicit:
                t_c = timepts[k + 1]
                ydc = yd[k + 1]
                dydc = dyd[k + 1]
                nz = noise[k + 1]
            else:
                t_c = timepts[k]
                ydc = yd[k]
                dydc = dyd[k]
                nz = noise[k]
            # trial loop: g(yj) = C Phi x_k + cb eps(E(u(yj)))
            yj = yk
            y_prev = 0.0
            r_prev = 0.0
            converged = False
            best_lev = 0
            best_e = 0.0
            best_u = 0.0
            best_s = 0.0
            best_if = 0
            best_clamp = False
            best_ilev = i_lev0
            y_new = yk
            iterate = implicit and delay == 0
            if pending >= 0:  # the previous update's level, committed now that its state is needed
                commit90(0, pending, pending_flush, i_offsets, r00, r01, r10, r11, r0, r1, i_xp, i_xm, i_w,
                         empty)  # fmt: skip
                pending = -1
            for it in range(max_iter):
                if implicit and delay == 0:
                    meas = yj + nz
                elif implicit:
                    meas = out_y[k + 1 - delay] + nz if k + 1 - delay >= 0 else out_y[0] + nz
                else:
                    meas = out_y[k - delay] + nz if k - delay >= 0 else out_y[0] + nz
                u, s = smc_law(law, cp, cs, t_c, ydc, dydc, meas, cs_trial)
                # iterations after the first start at the previous iterate's level (memoised)
                c_it = best_ilev - i_lev0 if it > 0 and warm >= WARM_CENTRE else -1
                lev_i, e_i, y_i, f_i, ne = _inverse90(u, inverse, exact, hist, st, sf, ab, cache, k, warm,
                                                      c_it, slope_mem)  # fmt: skip
                evals += ne
                if not iterate:  # the only search of the update: commit while its data is in cache
                    due = _flush_due(k, every, n)
                    commit90(0, lev_i, due, i_offsets, r00, r01, r10, r11, r0, r1, i_xp, i_xm, i_w, empty)
                lev_p, clamp = quantize(e_i, p_umin, p_inv, p_nlev, p_round)
                e_app = p_umin + lev_p * p_step if quantize_field else e_i
                # the trial output y_{k+1} = g(y_j) only decides the iteration (an explicit or delayed
                # update applies its one input, found by the plant step itself). The plant state is
                # not advanced during the iteration: one evaluation per level and update (a cycle
                # L1 -> L2 -> L1 reuses L1's)
                if iterate:
                    if p_memo_id[lev_p] != k:
                        s1, s2, s3 = evaluate90(0, lev_p, p_offsets, q00, q01, q10, q11, q0, q1, p_xp, p_xm,
                                                p_w, empty)  # fmt: skip
                        p_memo_a[lev_p], p_memo_b[lev_p] = _output(p_kc, p_mc, s1, s2, s3)
                        p_memo_id[lev_p] = k
                        evals += 1
                    y_new = y_free + l_cb * (p_memo_a[lev_p] + p_memo_b[lev_p] * e_app)
                iters = it + 1
                best_lev = lev_p
                best_e = e_app
                best_u = u
                best_s = s
                best_if = f_i
                best_clamp = clamp
                best_ilev = lev_i
                for j in range(cs.shape[0]):
                    cs_best[j] = cs_trial[j]
                if not iterate:
                    converged = True
                    break
                r = y_new - yj
                if abs(r) <= xtol + rtol * abs(y_new):
                    converged = True
                    break
                ring[it % N_RING] = yj
                cyc = False
                for j in range(min(it + 1, N_RING)):
                    if ring[j] == y_new:
                        cyc = True
                if cyc and not secant:
                    flags |= F_CYCLE
                    break
                if secant and it > 0 and r != r_prev:
                    y_next = yj - r * (yj - y_prev) / (r - r_prev)
                else:
                    y_next = y_new
                y_prev = yj
                r_prev = r
                yj = y_next
            if not converged:
                flags |= F_NOT_CONVERGED
            if best_if & 1:
                flags |= F_INFEASIBLE
            if best_if & 2:
                flags |= F_NONMONOTONE
            # commit: controller, inverse model state, held input
            hold = cp[P_ANTI_WINDUP] > 0.0 and (best_if & 1) != 0
            for j in range(cs.shape[0]):
                if not (hold and j < 2):  # conditional integration: y1 and v frozen while saturated
                    cs[j] = cs_best[j]
            if iterate:  # committed at the next update (or the end): no search reads the state before
                pending = best_ilev
                pending_flush = _flush_due(k, every, n)
            hist[1] = hist[0]
            hist[0] = best_ilev - i_lev0
            e_held = best_e
            lev_held = best_lev
            clamp_held = best_clamp
            u_held = best_u
            s_held = best_s
        s1, s2 = step90_table(p_offsets[lev_held], q00, q01, q10, q11, q0, q1, p_xp, p_xm, p_w)
        a_c, b_c = _output(p_kc, p_mc, s1, s2, 0.0)
        eps = a_c + b_c * e_held
        if clamp_held:
            flags |= F_CLAMPED
        out_eps[k + 1] = eps
        out_y[k + 1] = y_free + l_cb * eps
        for i in range(n_x):
            l_x[i] = l_ax[i] + l_gam[i] * eps
        out_field[k + 1] = e_held
        out_u[k + 1] = u_held
        out_s[k + 1] = s_held
        out_iter[k + 1] = iters
        out_flags[k + 1] = flags
        out_evals[k + 1] = evals
        if (k + 1) % FLUSH_EVERY == 0:
            flush_array(p_xp)  # the inverse state's flushes are its commits' (_flush_due)
            flush_array(p_xm)
    if pending >= 0:
        commit90(0, pending, False, i_offsets, r00, r01, r10, r11, r0, r1, i_xp, i_xm, i_w, empty)
    flush_array(p_xp)
    flush_array(p_xm)
    flush_array(i_xp)
    flush_array(i_xm)


@jit
def open_loop_inverse90(targets, every, plant, inverse, exact, warm, out_eps):
    """Open-loop inverse on the same steps: invert every ``every`` steps, hold, step the plant.

    The comparison of the closed loop's cost with plain inverse compensation (no controller,
    no fixed point): ``targets[k]`` is the material strain wanted over step k -> k+1. ``plant``
    and ``inverse`` are packed as in :func:`closed_loop90`, ``warm`` is the inverse's ``WARM_*``
    start. Returns the grid passes of the searches.
    """
    p_offsets, p_tab, p_xp, p_xm, p_w, p_kc, p_mc, p_umin, p_step, p_nlev, p_round = plant
    i_offsets, i_tab, i_xp, i_xm, i_w, i_kc, i_mc, i_umin, i_step, i_nfull, i_round, i_lev0, i_m = inverse
    n = targets.shape[0]
    p_inv = 1.0 / p_step
    q00, q01, q10, q11, q0, q1 = _planes(p_tab)
    r00, r01, r10, r11, r0, r1 = _planes(i_tab)
    st, sf, ab, hist, slope_mem, cache = _search_scratch(i_m)  # one search per stamp k
    lev_p = 0
    e_app = 0.0
    passes = 0
    for k in range(n - 1):
        if k % every == 0:
            lev_i, e_i, y_i, f_i, ne = _inverse90(targets[k + 1], inverse, exact, hist, st, sf, ab, cache, k,
                                                  warm, -1, slope_mem)  # fmt: skip
            passes += ne
            hist[1] = hist[0]
            hist[0] = lev_i - i_lev0
            commit90(0, lev_i, False, i_offsets, r00, r01, r10, r11, r0, r1, i_xp, i_xm, i_w, i_w[:0])
            lev_p, _c = quantize(e_i, p_umin, p_inv, p_nlev, p_round)
            e_app = p_umin + lev_p * p_step
        s1, s2 = step90_table(p_offsets[lev_p], q00, q01, q10, q11, q0, q1, p_xp, p_xm, p_w)
        a_c, b_c = _output(p_kc, p_mc, s1, s2, 0.0)
        out_eps[k + 1] = a_c + b_c * e_app
        if (k + 1) % FLUSH_EVERY == 0:
            flush_array(p_xp)
            flush_array(p_xm)
            flush_array(i_xp)
            flush_array(i_xm)
    return passes
