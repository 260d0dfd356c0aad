"""Read-only one-step-ahead integrals for many candidate inputs (the models' ``step_outputs``).

Each kernel evaluates, from one committed state, the integrals the model's outputs are built
from after one step with each candidate input, storing nothing into the state. They use the
same per-cell coefficient functions as the time loops, so a candidate's value equals the
corresponding ``step`` up to the summation order of the reduction.
"""

from __future__ import annotations

from . import jit
from .cells import flush, ie90_coefficients, ie180_coefficients, quantize
from .ferro90 import eval90_table_ei
from .ferro180 import bdf2_coefficients, eval180_table
from .sma import sma_rates, sma_update
from .threshold import g_erfc, g_table


@jit
def _multistep(h, h_prev, bdf2):
    """(a, b, beta) of the update x_new = coef(a x - b x_prev) with step beta h."""
    if bdf2 and h_prev > 0.0:
        return bdf2_coefficients(h, h_prev)
    return 1.0, 0.0, 1.0


@jit
def candidates180(cands, h, h_prev, x, x_prev, ei, fc, w, law, params, bdf2, out):
    """Sum of w x+_new for each candidate field ``cands[c]`` (implicit Euler or BDF2)."""
    scale = params[0]
    c1 = params[1]
    c2 = params[2]
    ni = ei.shape[0]
    nc = fc.shape[0]
    a, b, beta = _multistep(h, h_prev, bdf2)
    hb = beta * h
    for c in range(cands.shape[0]):
        u = cands[c]
        acc = 0.0
        for j in range(ni):
            f = scale * (ei[j] + u)
            base = j * nc
            for k in range(nc):
                i = base + k
                g, d = ie180_coefficients(law, f, fc[k], c1, c2, hb)
                acc += w[i] * flush(g * (a * x[i] - b * x_prev[i]) + d)
        out[c] = acc


@jit
def candidates180_slow(cands, x, ei, fc, w, out):
    """Sum of w x+_new under the athermal slow-input rule (2.18) for each candidate."""
    ni = ei.shape[0]
    nc = fc.shape[0]
    for c in range(cands.shape[0]):
        u = cands[c]
        acc = 0.0
        for j in range(ni):
            ee = ei[j] + u
            base = j * nc
            for k in range(nc):
                i = base + k
                v = x[i]
                if ee > fc[k]:
                    v = 1.0
                elif ee < -fc[k]:
                    v = 0.0
                acc += w[i] * v
        out[c] = acc


@jit
def candidates180_table(cands, u_min, inv_step, n_levels, rounding, offsets, g_tab, d_tab, x, w, out):
    """Sum of w (g x + d) at each candidate's quantized level (table-driven 180-degree model)."""
    for c in range(cands.shape[0]):
        lev, _ = quantize(cands[c], u_min, inv_step, n_levels, rounding)
        out[c] = eval180_table(offsets[lev], g_tab, d_tab, x, w)


@jit
def candidates90(cands, h, h_prev, xp, xm, xp_prev, xm_prev, ei, fc, w, w_ei, law, params, e_stress, bdf2,
                 out_diff, out_total, out_ei):  # fmt: skip
    """(sum w (x+ - x-), sum w (x+ + x-), sum w E_I (x+ - x-)) after one step per candidate."""
    q = params[0]
    c1 = params[1]
    c2 = params[2]
    ni = ei.shape[0]
    nc = fc.shape[0]
    a, b, beta = _multistep(h, h_prev, bdf2)
    hb = beta * h
    for c in range(cands.shape[0]):
        u = cands[c]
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
                sd += w[i] * (xpn - xmn)
                st += w[i] * (xpn + xmn)
                se += w_ei[i] * (xpn - xmn)
        out_diff[c] = sd
        out_total[c] = st
        out_ei[c] = se


@jit
def candidates90_table(cands, u_min, inv_step, n_levels, rounding, offsets, tab, xp, xm, w, w_ei,
                       out_diff, out_total, out_ei):  # fmt: skip
    """Table-driven 90-degree integrals (with the E_I-weighted one) at each candidate's level."""
    for c in range(cands.shape[0]):
        lev, _ = quantize(cands[c], u_min, inv_step, n_levels, rounding)
        out_diff[c], out_total[c], out_ei[c] = eval90_table_ei(offsets[lev], tab[0], tab[1], tab[2], tab[3],
                                                               tab[4], tab[5], xp, xm, w, w_ei)  # fmt: skip


@jit
def candidates_sma(stress, temp, h, xp, xm, si, sr, w, law, inv_ea, inv_em, eps_t, t0, slope,
                   inv_tau, volume, out_p, out_m):  # fmt: skip
    """(sum w x_M+, sum w x_M-) after one step with each candidate (stress[c], temp[c])."""
    ni = si.shape[0]
    nr = sr.shape[0]
    for c in range(stress.shape[0]):
        ap = 0.0
        am = 0.0
        for j in range(ni):
            s_e = stress[c] + si[j]
            base = j * nr
            for k in range(nr):
                i = base + k
                p_pa, p_ap, p_ma, p_am = sma_rates(law, s_e, temp[c], sr[k], inv_ea, inv_em, eps_t, t0,
                                                   slope, inv_tau, volume)  # fmt: skip
                a, b = sma_update(p_pa, p_ap, p_ma, p_am, h, xp[i], xm[i])
                ap += w[i] * a
                am += w[i] * b
        out_p[c] = ap
        out_m[c] = am


@jit
def sma_eval(rates, s_level, t_level, h, xp, xm, w, commit):
    """Integrals (sum w x_M+, sum w x_M-) one step ahead; writes the state if ``commit``."""
    p_pa = rates[0, s_level, t_level]
    p_ap = rates[1, s_level, t_level]
    p_ma = rates[2, s_level, t_level]
    p_am = rates[3, s_level, t_level]
    sp = 0.0
    sm = 0.0
    for i in range(xp.shape[0]):
        a, b = sma_update(p_pa[i], p_ap[i], p_ma[i], p_am[i], h, xp[i], xm[i])
        if commit:
            xp[i] = a
            xm[i] = b
        sp += w[i] * a
        sm += w[i] * b
    return sp, sm


@jit
def candidates_sma_table(stress, temp, h, s_min, s_inv, n_s, t_min, t_inv, n_t, rates, xp, xm, w,
                         out_p, out_m):  # fmt: skip
    """As :func:`candidates_sma` with rates read at the nearest tabulated (stress, temperature)."""
    for c in range(stress.shape[0]):
        sl, _ = quantize(stress[c], s_min, s_inv, n_s)
        tl, _ = quantize(temp[c], t_min, t_inv, n_t)
        out_p[c], out_m[c] = sma_eval(rates, sl, tl, h, xp, xm, w, False)


@jit
def candidates_threshold(cands, f, fc, v, mode, lo, hi, weights, inv_sqrt2_std, erfc_hi, inv_h, table,
                         out):  # fmt: skip
    """sum_k v_k G(f_k') with f_k' = clip(f_k, -F_c - u, F_c - u) for each candidate u."""
    nc = fc.shape[0]
    for c in range(cands.shape[0]):
        u = cands[c]
        acc = 0.0
        for k in range(nc):
            fk = f[k]
            top = fc[k] - u
            bottom = -fc[k] - u
            if fk > top:
                fk = top
            if fk < bottom:
                fk = bottom
            if mode == 0:
                acc += v[k] * g_erfc(fk, lo, hi, weights, inv_sqrt2_std, erfc_hi)
            else:
                acc += v[k] * g_table(fk, lo, inv_h, table)
        out[c] = acc
