"""Time loops of the uniaxial SMA model (seed sec. 3.4, eqs. 3.17-3.25, Algorithm 3).

State layout: ``xp[j * nr + i]`` = x_{M+} and ``xm[j * nr + i]`` = x_{M-} at interaction-stress
node j and relative-stress node i; x_A = 1 - x_{M+} - x_{M-}. Kernels return
``sum w x_{M+}`` and ``sum w x_{M-}`` per time; the strain is applied by the model.

Rates (derivation in docs/sma-model.md): with effective stress s_e = sigma + sigma_I and
temperature T, the driving forces of leaving M+ and M- for A are
F_{+A} = eps_T (slope (T - T0) - s_e) - q,  F_{-A} = eps_T (slope (T - T0) + s_e) - q,
q = s_e^2 / 2 (1/E_M - 1/E_A), with F_{A+} = -F_{+A}, F_{A-} = -F_{-A}; the critical
value is F_c = eps_T sigma_R and each rate is the activation-energy law (2.30) with
gamma = V / (k_B T) (or its athermal limit).
"""

from __future__ import annotations

from . import jit
from .cells import flush, quantize
from .rates import switch_rate

BOLTZMANN = 1.380649e-23  # J/K (exact, SI 2019)


@jit
def sma_rates(law, s_e, temp, sigma_r, inv_ea, inv_em, eps_t, t0, slope, inv_tau, volume):
    """(p_{+A}, p_{A+}, p_{-A}, p_{A-}) [1/s] of one cell."""
    q = 0.5 * s_e * s_e * (inv_em - inv_ea)
    chem = eps_t * slope * (temp - t0)
    f_pa = chem - eps_t * s_e - q
    f_ma = chem + eps_t * s_e - q
    fc = eps_t * sigma_r
    gamma = volume / (BOLTZMANN * temp)
    return (
        switch_rate(law, f_pa, fc, inv_tau, gamma),
        switch_rate(law, -f_pa, fc, inv_tau, gamma),
        switch_rate(law, f_ma, fc, inv_tau, gamma),
        switch_rate(law, -f_ma, fc, inv_tau, gamma),
    )


@jit
def weighted_sums(w, xp, xm):
    """(sum w x_{M+}, sum w x_{M-})."""
    ap = 0.0
    am = 0.0
    for i in range(xp.shape[0]):
        ap += w[i] * xp[i]
        am += w[i] * xm[i]
    return ap, am


@jit
def sma_update(p_pa, p_ap, p_ma, p_am, h, xp, xm):
    """Implicit-Euler step of (3.17) with x_A = 1 - x_{M+} - x_{M-}: new (x_{M+}, x_{M-}).

    (3.22): a11 = 1 + h (p_{+A} + p_{A+}), a12 = h p_{A+}, a13 = h p_{A+},
    a21 = h p_{A-}, a22 = 1 + h (p_{-A} + p_{A-}), a23 = h p_{A-}; (3.23): Cramer's rule.
    (Algorithm 3 prints a22 with a second factor dt, assigns C12 where C22 belongs, and
    (3.25) uses C13/C23 where C12/C22 belong: errata E12-E14.)
    """
    a11 = 1.0 + h * (p_pa + p_ap)
    a12 = h * p_ap
    a21 = h * p_am
    a22 = 1.0 + h * (p_ma + p_am)
    inv_det = 1.0 / (a11 * a22 - a12 * a21)
    r0 = xp + h * p_ap  # x^k + a13
    r1 = xm + h * p_am  # x^k + a23
    return flush((a22 * r0 - a12 * r1) * inv_det), flush((a11 * r1 - a21 * r0) * inv_det)


@jit
def evolve_sma(timepts, stress, temp, xp, xm, si, sr, w, law, inv_ea, inv_em, eps_t, t0, slope,
               inv_tau, volume, sum_p, sum_m):  # fmt: skip
    """Direct-rate implicit Euler through (stress, temperature) samples."""
    ni = si.shape[0]
    nr = sr.shape[0]
    sum_p[0], sum_m[0] = weighted_sums(w, xp, xm)
    for n in range(1, timepts.shape[0]):
        h = timepts[n] - timepts[n - 1]
        ap = 0.0
        am = 0.0
        for j in range(ni):
            s_e = stress[n] + si[j]
            base = j * nr
            for k in range(nr):
                i = base + k
                p_pa, p_ap, p_ma, p_am = sma_rates(law, s_e, temp[n], sr[k], inv_ea, inv_em, eps_t,
                                                   t0, slope, inv_tau, volume)  # fmt: skip
                xpn, xmn = sma_update(p_pa, p_ap, p_ma, p_am, h, xp[i], xm[i])
                xp[i] = xpn
                xm[i] = xmn
                ap += w[i] * xpn
                am += w[i] * xmn
        sum_p[n] = ap
        sum_m[n] = am


@jit
def build_sma_rate_table(stress_levels, temp_levels, si, sr, law, inv_ea, inv_em, eps_t, t0,
                         slope, inv_tau, volume, out):  # fmt: skip
    """The 4-D rate arrays of Algorithm 3: out[r, l, m, j * nr + k], r = +A, A+, -A, A-."""
    ni = si.shape[0]
    nr = sr.shape[0]
    for ell in range(stress_levels.shape[0]):
        for m in range(temp_levels.shape[0]):
            for j in range(ni):
                s_e = stress_levels[ell] + si[j]
                for k in range(nr):
                    i = j * nr + k
                    p = sma_rates(law, s_e, temp_levels[m], sr[k], inv_ea, inv_em, eps_t, t0,
                                  slope, inv_tau, volume)  # fmt: skip
                    out[0, ell, m, i] = p[0]
                    out[1, ell, m, i] = p[1]
                    out[2, ell, m, i] = p[2]
                    out[3, ell, m, i] = p[3]


@jit
def evolve_sma_table(timepts, stress, temp, s_min, s_inv, n_s, t_min, t_inv, n_t, rates, xp, xm,
                     w, s_idx, t_idx, flags, sum_p, sum_m):  # fmt: skip
    """Algorithm 3 (corrected) through (stress, temperature) samples.

    Nearest tabulated (stress, temperature), rates read from ``rates``, implicit-Euler
    coefficients formed with each step's dt. ``flags[n]`` = 1 where either channel was
    clamped. (Algorithm 3's index formula scales by the number of levels instead of
    levels - 1: errata E15.)
    """
    for n in range(timepts.shape[0]):
        a, ca = quantize(stress[n], s_min, s_inv, n_s)
        b, cb = quantize(temp[n], t_min, t_inv, n_t)
        s_idx[n] = a
        t_idx[n] = b
        flags[n] = 1 if (ca or cb) else 0
    sum_p[0], sum_m[0] = weighted_sums(w, xp, xm)
    for n in range(1, timepts.shape[0]):
        h = timepts[n] - timepts[n - 1]
        p_pa = rates[0, s_idx[n], t_idx[n]]
        p_ap = rates[1, s_idx[n], t_idx[n]]
        p_ma = rates[2, s_idx[n], t_idx[n]]
        p_am = rates[3, s_idx[n], t_idx[n]]
        ap = 0.0
        am = 0.0
        for i in range(xp.shape[0]):
            xpn, xmn = sma_update(p_pa[i], p_ap[i], p_ma[i], p_am[i], h, xp[i], xm[i])
            xp[i] = xpn
            xm[i] = xmn
            ap += w[i] * xpn
            am += w[i] * xmn
        sum_p[n] = ap
        sum_m[n] = am
