"""Time loops of the 90-degree model (seed secs. 2.1.2, 2.2.1).

State layout: ``xp[j * nc + k]`` = x+ and ``xm[j * nc + k]`` = x- at interaction node j and
coercive node k; x90 = 1 - x+ - x-. Only 90-degree switching (p+- = p-+ = 0). Kernels return
``sum w (x+ - x-)`` and ``sum w (x+ + x-)`` per time; the outputs (2.26), (2.27) are applied
by the model. Tables hold six coefficient planes (n00, n01, n10, n11, d0, d1) laid out like
the 180-degree tables (see ``ferro180``).
"""

from __future__ import annotations

from . import jit
from .cells import FLUSH_EVERY, flush, flush_array, ie90_coefficients, quantize, quantize_array
from .ferro180 import law_constants, step_weights


@jit
def _sums90(w, xp, xm):
    sd = 0.0
    st = 0.0
    for i in range(xp.shape[0]):
        sd += w[i] * (xp[i] - xm[i])
        st += w[i] * (xp[i] + xm[i])
    return sd, st


@jit
def weighted_difference(w_ei, xp, xm):
    """Sum w_ei (x+ - x-): the E_I-weighted integral of the mesoscopic strain (2.25)."""
    acc = 0.0
    for i in range(xp.shape[0]):
        acc += w_ei[i] * (xp[i] - xm[i])
    return acc


@jit
def direct_step90(u, h, h_prev, bdf2, xp, xm, xp_prev, xm_prev, ei, fc, w, w_ei, law, params, e_stress,
                  store):  # fmt: skip
    """One step of every cell to input ``u``; return (sum_diff, sum_total, sum_ei) of the new state.

    Implicit Euler (2.36) or BDF2 with rates evaluated per cell; ``params`` = (q, c1, c2) with
    q = d sigma0 + P_R (the law's scale), e_stress = eps_Delta_R sigma0 (see
    ``cells.ie90_coefficients``). ``sum_ei`` = sum w E_I (x+ - x-) (``w_ei`` = w E_I, the
    mesoscopic strain's extra integral; one FMA per cell in a loop bound by the rate
    evaluation). With ``store`` the state is updated in place, otherwise nothing is written.
    """
    q, c1, c2 = law_constants(params)
    ni = ei.shape[0]
    nc = fc.shape[0]
    a, b, hb = step_weights(bdf2, h, h_prev)
    sd = 0.0
    st = 0.0
    se = 0.0
    for j in range(ni):
        qe = q * (ei[j] + u)
        base = j * nc
        for k in range(nc):
            i = base + k
            n00, n01, n10, n11, d0, d1 = ie90_coefficients(law, qe, e_stress, fc[k], c1, c2, hb)
            r0 = a * xp[i] - b * xp_prev[i]
            r1 = a * xm[i] - b * xm_prev[i]
            xpn = flush(n00 * r0 + n01 * r1 + d0)
            xmn = flush(n10 * r0 + n11 * r1 + d1)
            if store:
                xp_prev[i] = xp[i]
                xm_prev[i] = xm[i]
                xp[i] = xpn
                xm[i] = xmn
            sd += w[i] * (xpn - xmn)
            st += w[i] * (xpn + xmn)
            se += w_ei[i] * (xpn - xmn)
    return sd, st, se


@jit
def evolve90(
    timepts, inputs, xp, xm, xp_prev, xm_prev, h_prev, ei, fc, w, w_ei,
    law, params, e_stress, bdf2, sum_diff, sum_total, sum_ei,
):  # fmt: skip
    """Advance (x+, x-) through ``inputs`` (:func:`direct_step90` per sample); return the last step."""
    sum_diff[0], sum_total[0] = _sums90(w, xp, xm)
    sum_ei[0] = weighted_difference(w_ei, xp, xm)
    for n in range(1, inputs.shape[0]):
        h = timepts[n] - timepts[n - 1]
        sum_diff[n], sum_total[n], sum_ei[n] = direct_step90(
            inputs[n], h, h_prev, bdf2, xp, xm, xp_prev, xm_prev, ei, fc, w, w_ei, law, params, e_stress, True
        )
        h_prev = h
    return h_prev


@jit
def build_table90(rows, fc, law, params, e_stress, h, out):
    """Fill the six planes ``out[0..5]`` for every effective field ``rows[r]``."""
    q, c1, c2 = law_constants(params)
    nc = fc.shape[0]
    for r in range(rows.shape[0]):
        qe = q * rows[r]
        for k in range(nc):
            i = r * nc + k
            n00, n01, n10, n11, d0, d1 = ie90_coefficients(law, qe, e_stress, fc[k], c1, c2, h)
            out[0, i] = n00
            out[1, i] = n01
            out[2, i] = n10
            out[3, i] = n11
            out[4, i] = d0
            out[5, i] = d1


@jit(inline="always")
def table90_block(o, t00, t01, t10, t11, t0, t1, xp, xm, w, w_ei, store, with_ei):
    """The table-driven step of the block at ``o``: (sum_diff, sum_total, sum_ei or 0) of the new state.

    The one source of the 90-degree table update x+ <- n00 x+ + n01 x- + d0,
    x- <- n10 x+ + n11 x- + d1. With ``store`` the new state is written in place (as
    ``ferro180.step180_table``), otherwise nothing is stored; with ``with_ei`` the third sum
    is sum w E_I (x+ - x-) (``w_ei`` = w E_I; pass any array of the state's length without it).
    Callers pass literal flags: after inlining LLVM folds the branches, so each wrapper below
    compiles to its own loop as before.
    """
    n = xp.shape[0]
    a = t00[o : o + n]
    b = t01[o : o + n]
    c = t10[o : o + n]
    e = t11[o : o + n]
    f = t0[o : o + n]
    g = t1[o : o + n]
    sd = 0.0
    st = 0.0
    se = 0.0
    for i in range(n):
        p = xp[i]
        m = xm[i]
        pn = a[i] * p + b[i] * m + f[i]
        mn = c[i] * p + e[i] * m + g[i]
        if store:
            xp[i] = pn
            xm[i] = mn
        sd += w[i] * (pn - mn)
        st += w[i] * (pn + mn)
        if with_ei:
            se += w_ei[i] * (pn - mn)
    return sd, st, se


@jit(inline="always")
def step90_table(o, t00, t01, t10, t11, t0, t1, xp, xm, w):
    """One table-driven step in place; return (sum_diff, sum_total) (:func:`table90_block`)."""
    sd, st, _ = table90_block(o, t00, t01, t10, t11, t0, t1, xp, xm, w, w, True, False)
    return sd, st


@jit(inline="always")
def eval90_table(o, t00, t01, t10, t11, t0, t1, xp, xm, w):
    """Read-only evaluation of (sum_diff, sum_total) for the block at ``o`` (no stores)."""
    sd, st, _ = table90_block(o, t00, t01, t10, t11, t0, t1, xp, xm, w, w, False, False)
    return sd, st


@jit(inline="always")
def eval90_table_ei(o, t00, t01, t10, t11, t0, t1, xp, xm, w, w_ei):
    """As :func:`eval90_table` plus sum w E_I (x+ - x-) (``w_ei`` = w E_I), no stores."""
    return table90_block(o, t00, t01, t10, t11, t0, t1, xp, xm, w, w_ei, False, True)


@jit
def evolve90_table(inputs, u_min, inv_step, n_levels, rounding, offsets, tab, xp, xm, w, w_ei, with_ei,
                   levels, sum_diff, sum_total, sum_ei):  # fmt: skip
    """Whole time loop through the quantized ``inputs``; returns the clamped count.

    As ``ferro180.evolve180_table``: levels are written to ``levels`` and the state is flushed
    every FLUSH_EVERY steps and on return. With ``with_ei`` a second pass per step fills
    ``sum_ei`` = sum w E_I (x+ - x-) (mesoscopic strains); the default path is unchanged.
    """
    clamped = quantize_array(inputs, u_min, inv_step, n_levels, levels, rounding)
    sum_diff[0], sum_total[0] = _sums90(w, xp, xm)
    if with_ei:
        sum_ei[0] = weighted_difference(w_ei, xp, xm)
    t00 = tab[0]
    t01 = tab[1]
    t10 = tab[2]
    t11 = tab[3]
    t0 = tab[4]
    t1 = tab[5]
    for n in range(1, inputs.shape[0]):
        sum_diff[n], sum_total[n] = step90_table(offsets[levels[n]], t00, t01, t10, t11, t0, t1,
                                                 xp, xm, w)  # fmt: skip
        if with_ei:
            sum_ei[n] = weighted_difference(w_ei, xp, xm)
        if n % FLUSH_EVERY == 0:
            flush_array(xp)
            flush_array(xm)
    flush_array(xp)
    flush_array(xm)
    return clamped


@jit
def stream_step90(u, u_min, inv_step, n_levels, rounding, offsets, tab, xp, xm, w, w_ei, with_ei, count):
    """One real-time step; return (sum_diff, sum_total, sum_ei or 0, level, clamped)."""
    lev, clamped = quantize(u, u_min, inv_step, n_levels, rounding)
    sd, st = step90_table(offsets[lev], tab[0], tab[1], tab[2], tab[3], tab[4], tab[5], xp, xm, w)
    se = weighted_difference(w_ei, xp, xm) if with_ei else 0.0
    if count % FLUSH_EVERY == 0:
        flush_array(xp)
        flush_array(xm)
    return sd, st, se, lev, clamped
