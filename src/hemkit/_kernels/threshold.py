"""O(N_c) slow-input algorithm of the athermal 180-degree model (seed sec. 2.2.3).

The state at coercive node k is a threshold f_k: x+(E_I) = 1 for E_I > f_k, 0 for
E_I < f_k (eq. 2.42). Rule (2.18) maps a threshold state to a threshold state with
f_k <- clip(f_k, -F_c^k - u, F_c^k - u) for any input u; the polarization needs
G(f) = int_f^hi nu_I, evaluated by closed-form erfc or by a fine table (eq. 2.43).

Tie convention: the same as the grid rule (strict (2.18): a cell with E + E_I = +-F_c keeps
its state). The point E_I = f_k itself is not represented: it carries no mass of the
continuous nu_I, and the clip gives the same f_k whichever way a tie is read.
"""

from __future__ import annotations

import math

from . import jit


@jit
def g_erfc(f, lo, hi, weights, inv_sqrt2_std, erfc_hi):
    """G(f) = int_max(f,lo)^hi of a normal mixture: sum_m w_m (erfc(a) - erfc(hi'))/2."""
    if f >= hi:
        return 0.0
    if f < lo:
        f = lo
    acc = 0.0
    for m in range(weights.shape[0]):
        acc += weights[m] * (math.erfc(f * inv_sqrt2_std[m]) - erfc_hi[m])
    return 0.5 * acc


@jit
def g_table(f, lo, inv_h, table):
    """G(f) by linear interpolation in ``table`` (uniform nodes from ``lo``, spacing 1/inv_h)."""
    s = (f - lo) * inv_h
    last = table.shape[0] - 1
    if s <= 0.0:
        return table[0]
    if s >= last:
        return table[last]
    i = int(s)
    t = s - i
    return table[i] + t * (table[i + 1] - table[i])


@jit
def threshold_step(u, f, fc, v, mode, lo, hi, weights, inv_sqrt2_std, erfc_hi, inv_h, table, clip, store):
    """sum_k v_k G(f_k) after the update f_k <- clip(f_k, -F_c - u, F_c - u) (if ``clip``).

    With ``store`` the thresholds are updated in place; without, nothing is written (the
    read-only look-ahead). mode 0: closed-form erfc (normal mixtures); mode 1: tabulated G.
    """
    acc = 0.0
    for k in range(fc.shape[0]):
        fk = f[k]
        if clip:
            top = fc[k] - u  # cells above F_c - u have switched up
            bottom = -fc[k] - u  # cells below -F_c - u have switched down
            if fk > top:
                fk = top
            if fk < bottom:
                fk = bottom
            if store:
                f[k] = fk
        if mode == 0:
            acc += v[k] * g_erfc(fk, lo, hi, weights, inv_sqrt2_std, erfc_hi)
        else:
            acc += v[k] * g_table(fk, lo, inv_h, table)
    return acc


@jit
def evolve_threshold(inputs, f, fc, v, mode, lo, hi, weights, inv_sqrt2_std, erfc_hi,
                     inv_h, table, sums):  # fmt: skip
    """Advance thresholds ``f`` (n_c) through ``inputs``; sums[n] = sum_k v_k G(f_k).

    ``inputs[0]`` only enters the output (the state there is the initial one).
    """
    for n in range(inputs.shape[0]):
        sums[n] = threshold_step(inputs[n], f, fc, v, mode, lo, hi, weights, inv_sqrt2_std, erfc_hi, inv_h,
                                 table, n > 0, True)  # fmt: skip
