"""Read-only one-step-ahead integrals for many candidate inputs (the models' ``step_outputs``).

Each kernel evaluates, from one committed state, the integrals the model's outputs are built
from after one step with each candidate input, storing nothing into the state. They use the
same per-cell coefficient functions as the time loops, so a candidate's value equals the
corresponding ``step`` up to the summation order of the reduction.
"""

from __future__ import annotations

from . import jit
from .cells import quantize
from .ferro90 import direct_step90, eval90_table_ei
from .ferro180 import direct_step180, eval180_table, slow_step180
from .sma import sma_direct_pass, sma_eval
from .threshold import threshold_step


@jit
def candidates180(cands, h, h_prev, x, x_prev, ei, fc, w, law, params, bdf2, out):
    """Sum of w x+_new for each candidate field ``cands[c]`` (implicit Euler or BDF2)."""
    for c in range(cands.shape[0]):
        out[c] = direct_step180(cands[c], h, h_prev, bdf2, x, x_prev, ei, fc, w, law, params, False)


@jit
def candidates180_slow(cands, x, ei, fc, w, out):
    """Sum of w x+_new under the athermal slow-input rule (2.18) for each candidate."""
    for c in range(cands.shape[0]):
        out[c] = slow_step180(cands[c], x, ei, fc, w, False)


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
    for c in range(cands.shape[0]):
        out_diff[c], out_total[c], out_ei[c] = direct_step90(cands[c], h, h_prev, bdf2, xp, xm, xp_prev,
                                                             xm_prev, ei, fc, w, w_ei, law, params,
                                                             e_stress, False)  # fmt: skip


@jit
def candidates90_table(cands, u_min, inv_step, n_levels, rounding, offsets, tab, xp, xm, w, w_ei,
                       out_diff, out_total, out_ei):  # fmt: skip
    """Table-driven 90-degree integrals (with the E_I-weighted one) at each candidate's level."""
    for c in range(cands.shape[0]):
        lev, _ = quantize(cands[c], u_min, inv_step, n_levels, rounding)
        out_diff[c], out_total[c], out_ei[c] = eval90_table_ei(offsets[lev], tab[0], tab[1], tab[2], tab[3],
                                                               tab[4], tab[5], xp, xm, w, w_ei)  # fmt: skip


@jit
def candidates_sma(stress, temp, h, xp, xm, xt, si, sr, w, law, inv_ea, inv_em, eps_t, t0, slope,
                   inv_tau, volume, reo_ratio, orient_std, kappa, out_p, out_m, out_t):  # fmt: skip
    """(sum w x_M+, sum w x_M-, sum w x_Mt) after one step with each candidate (stress[c], temp[c])."""
    for c in range(stress.shape[0]):
        out_p[c], out_m[c], out_t[c], _ = sma_direct_pass(stress[c], temp[c], h, xp, xm, xt, si, sr, w, law,
                                                          inv_ea, inv_em, eps_t, t0, slope, inv_tau, volume,
                                                          reo_ratio, orient_std, kappa, False)  # fmt: skip


@jit
def candidates_sma_table(stress, temp, h, s_min, s_inv, n_s, t_min, t_inv, n_t, rates, xp, xm, xt, w,
                         out_p, out_m, out_t):  # fmt: skip
    """As :func:`candidates_sma` with rates read at the nearest tabulated (stress, temperature)."""
    for c in range(stress.shape[0]):
        sl, _ = quantize(stress[c], s_min, s_inv, n_s)
        tl, _ = quantize(temp[c], t_min, t_inv, n_t)
        out_p[c], out_m[c], out_t[c] = sma_eval(rates, sl, tl, h, xp, xm, xt, w, False)


@jit
def candidates_threshold(cands, f, fc, v, mode, lo, hi, weights, inv_sqrt2_std, erfc_hi, inv_h, table,
                         out):  # fmt: skip
    """sum_k v_k G(f_k') with f_k' = clip(f_k, -F_c - u, F_c - u) for each candidate u."""
    for c in range(cands.shape[0]):
        out[c] = threshold_step(cands[c], f, fc, v, mode, lo, hi, weights, inv_sqrt2_std, erfc_hi, inv_h,
                                table, True, False)  # fmt: skip
