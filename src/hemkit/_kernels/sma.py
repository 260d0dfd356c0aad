"""Time loops of the uniaxial SMA model (seed sec. 3.4, eqs. 3.17-3.25, Algorithm 3).

State layout: ``xp[j * nr + i]`` = x_{M+} and ``xm[j * nr + i]`` = x_{M-} at interaction-stress
node j and relative-stress node i; x_A = 1 - x_{M+} - x_{M-}. Kernels return
``sum w x_{M+}`` and ``sum w x_{M-}`` per time; the strain is applied by the model.

Rates (derivation in docs/sma-model.md): with effective stress s_e = sigma + sigma_I and
temperature T, the driving forces of leaving M+ and M- for A are
F_{+A} = eps_T (slope (T - T0) - s_e) - q,  F_{-A} = eps_T (slope (T - T0) + s_e) - q,
q = s_e^2 / 2 (1/E_M - 1/E_A), with critical value F_c = eps_T sigma_R. Leaving A: one
nucleation rate on the lower of the two A/M barriers, F_{AM} = max(-F_{+A}, -F_{-A}), split
between the variants by w+ = Phi(s_e / sigma_O) (sigma_O = ``orient_std``; 0: the favoured
variant only). Direct reorientation M+ <-> M-: F_{+-} = -2 eps_T s_e with critical value
2 rho eps_T sigma_R (switching at |s_e| = rho sigma_R; rho = 2 is the equal-curvature lower
envelope). Every rate is the activation-energy law (2.30) with gamma = V / (k_B T) (or its
athermal limit). The six rates are, in this order everywhere (tables too):
p_{+A}, p_{A+}, p_{-A}, p_{A-}, p_{+-}, p_{-+}.
"""

from __future__ import annotations

import math

from . import jit
from .cells import flush, quantize
from .rates import switch_rate

BOLTZMANN = 1.380649e-23  # J/K (exact, SI 2019)
N_SMA_RATES = 6


@jit
def variant_share(s_e, orient_std):
    """Share w+ of A -> M nucleation that goes to M+ (w- = 1 - w+): Phi(s_e / sigma_O)."""
    if orient_std > 0.0:
        return 0.5 * math.erfc(-s_e / (math.sqrt(2.0) * orient_std))
    if s_e > 0.0:
        return 1.0
    if s_e < 0.0:
        return 0.0
    return 0.5


@jit
def sma_rates(law, s_e, temp, sigma_r, inv_ea, inv_em, eps_t, t0, slope, inv_tau, volume, reo_ratio,
              orient_std):  # fmt: skip
    """(p_{+A}, p_{A+}, p_{-A}, p_{A-}, p_{+-}, p_{-+}) [1/s] of one cell."""
    q = 0.5 * s_e * s_e * (inv_em - inv_ea)
    chem = eps_t * slope * (temp - t0)
    f_pa = chem - eps_t * s_e - q
    f_ma = chem + eps_t * s_e - q
    fc = eps_t * sigma_r
    gamma = volume / (BOLTZMANN * temp)
    # leaving A: the lower of the two cusps (larger driving force) sets the nucleation rate
    p_form = switch_rate(law, max(-f_pa, -f_ma), fc, inv_tau, gamma)
    w_plus = variant_share(s_e, orient_std)
    # M+ -> M-: g_{M+} - g_{M-} = -2 eps_T s_e (equal moduli: q cancels)
    f_pm = -2.0 * eps_t * s_e
    fc_r = 2.0 * reo_ratio * fc
    return (
        switch_rate(law, f_pa, fc, inv_tau, gamma),
        p_form * w_plus,
        switch_rate(law, f_ma, fc, inv_tau, gamma),
        p_form * (1.0 - w_plus),
        switch_rate(law, f_pm, fc_r, inv_tau, gamma),
        switch_rate(law, -f_pm, fc_r, inv_tau, gamma),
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
def sma_update(p_pa, p_ap, p_ma, p_am, p_pm, p_mp, h, xp, xm):
    """Implicit-Euler step of (3.17) plus reorientation, x_A = 1 - x_{M+} - x_{M-}.

    x+' = -(p_{+A} + p_{+-}) x+ + p_{-+} x- + p_{A+} x_A and the mirror image for x-; with
    x_A eliminated, (I - hQ) x^{k+1} = x^k + h (p_{A+}, p_{A-}) has a11 = 1 + h (p_{+A} + p_{+-}
    + p_{A+}), a12 = h (p_{A+} - p_{-+}), a21 = h (p_{A-} - p_{+-}), a22 = 1 + h (p_{-A} + p_{-+}
    + p_{A-}); solved by Cramer's rule (3.23). With p_{+-} = p_{-+} = 0 this is (3.22).
    (Algorithm 3 prints a22 with a second factor dt, assigns C12 where C22 belongs, and
    (3.25) uses C13/C23 where C12/C22 belong: errata E12-E14.) The solution equals the first
    two components of the 3-phase implicit-Euler step, whose matrix (I - hQ)^{-1} is
    stochastic, so fractions stay in [0, 1] although a12, a21 may be negative.
    """
    a11 = 1.0 + h * (p_pa + p_pm + p_ap)
    a12 = h * (p_ap - p_mp)
    a21 = h * (p_am - p_pm)
    a22 = 1.0 + h * (p_ma + p_mp + p_am)
    inv_det = 1.0 / (a11 * a22 - a12 * a21)
    r0 = xp + h * p_ap  # x^k + a13
    r1 = xm + h * p_am  # x^k + a23
    return flush((a22 * r0 - a12 * r1) * inv_det), flush((a11 * r1 - a21 * r0) * inv_det)


@jit
def evolve_sma(timepts, stress, temp, xp, xm, si, sr, w, law, inv_ea, inv_em, eps_t, t0, slope,
               inv_tau, volume, reo_ratio, orient_std, sum_p, sum_m):  # fmt: skip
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
                p = sma_rates(law, s_e, temp[n], sr[k], inv_ea, inv_em, eps_t, t0, slope, inv_tau,
                              volume, reo_ratio, orient_std)  # fmt: skip
                xpn, xmn = sma_update(p[0], p[1], p[2], p[3], p[4], p[5], h, xp[i], xm[i])
                xp[i] = xpn
                xm[i] = xmn
                ap += w[i] * xpn
                am += w[i] * xmn
        sum_p[n] = ap
        sum_m[n] = am


@jit
def build_sma_rate_table(stress_levels, temp_levels, si, sr, law, inv_ea, inv_em, eps_t, t0,
                         slope, inv_tau, volume, reo_ratio, orient_std, out):  # fmt: skip
    """The 4-D rate arrays of Algorithm 3: out[r, l, m, j * nr + k], r = +A, A+, -A, A-, +-, -+."""
    ni = si.shape[0]
    nr = sr.shape[0]
    for ell in range(stress_levels.shape[0]):
        for m in range(temp_levels.shape[0]):
            for j in range(ni):
                s_e = stress_levels[ell] + si[j]
                for k in range(nr):
                    i = j * nr + k
                    p = sma_rates(law, s_e, temp_levels[m], sr[k], inv_ea, inv_em, eps_t, t0,
                                  slope, inv_tau, volume, reo_ratio, orient_std)  # fmt: skip
                    for r in range(N_SMA_RATES):
                        out[r, ell, m, i] = p[r]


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
        r = rates[:, s_idx[n], t_idx[n]]
        ap = 0.0
        am = 0.0
        for i in range(xp.shape[0]):
            xpn, xmn = sma_update(r[0, i], r[1, i], r[2, i], r[3, i], r[4, i], r[5, i], h, xp[i], xm[i])
            xp[i] = xpn
            xm[i] = xmn
            ap += w[i] * xpn
            am += w[i] * xmn
        sum_p[n] = ap
        sum_m[n] = am


@jit
def evolve_sma_thermal(timepts, stress, current, xp, xm, si, sr, w, law, inv_ea, inv_em, eps_t, t0, slope,
                       inv_tau, volume, reo_ratio, orient_std, conv, joule, t_inf, rise, mass, temp,
                       sum_p, sum_m, temps):  # fmt: skip
    """Phase fractions and temperature T through (stress, current) samples.

    Heat balance T' = -h (T - T_inf) + H (x_M+ + x_M-)' + gamma u^2 (the SMA-bender plant's),
    by Lie splitting per step: first heat exchange and Joule heating, implicit in the
    convective term, T* = (T + dt (h T_inf + gamma u^2)) / (1 + dt h); then the phase step
    at T*; then the latent heat of the martensite formed, T = T* + H dX / (1 + dt h), with dX
    the change of int (x_M+ + x_M-) nu / mass. First order in dt. ``temp`` is T at
    ``timepts[0]``; ``temps`` receives T per sample; returns the final T.
    """
    ni = si.shape[0]
    nr = sr.shape[0]
    sum_p[0], sum_m[0] = weighted_sums(w, xp, xm)
    temps[0] = temp
    for n in range(1, timepts.shape[0]):
        h = timepts[n] - timepts[n - 1]
        damp = 1.0 / (1.0 + h * conv)
        t_star = (temp + h * (conv * t_inf + joule * current[n] * current[n])) * damp
        ap = 0.0
        am = 0.0
        for j in range(ni):
            s_e = stress[n] + si[j]
            base = j * nr
            for k in range(nr):
                i = base + k
                p = sma_rates(law, s_e, t_star, sr[k], inv_ea, inv_em, eps_t, t0, slope, inv_tau, volume,
                              reo_ratio, orient_std)  # fmt: skip
                xpn, xmn = sma_update(p[0], p[1], p[2], p[3], p[4], p[5], h, xp[i], xm[i])
                xp[i] = xpn
                xm[i] = xmn
                ap += w[i] * xpn
                am += w[i] * xmn
        formed = (ap + am - sum_p[n - 1] - sum_m[n - 1]) / mass
        temp = t_star + rise * formed * damp
        sum_p[n] = ap
        sum_m[n] = am
        temps[n] = temp
    return temp
