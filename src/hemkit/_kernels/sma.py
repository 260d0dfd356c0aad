"""Time loops of the uniaxial SMA model (seed sec. 3.4, eqs. 3.17-3.25, Algorithm 3).

State layout: ``xp[j * nr + i]`` = x_{M+}, ``xm[...]`` = x_{M-} and ``xt[...]`` = x_{Mt}
(twinned, self-accommodated martensite, zero transformation strain) at interaction-stress
node j and relative-stress node i; x_A = 1 - x_{M+} - x_{M-} - x_{Mt}. Kernels return
``sum w x_{M+}``, ``sum w x_{M-}`` and ``sum w x_{Mt}`` per time; the strain is applied by
the model.

Rates (derivation in docs/sma-model.md): with effective stress s_e = sigma + sigma_I and
temperature T, the driving forces of leaving M+, M- and Mt for A are
F_{+A} = eps_T (slope (T - T0) - s_e) - q,  F_{-A} = eps_T (slope (T - T0) + s_e) - q,
F_{tA} = eps_T slope (T - T0) - q,  q = s_e^2 / 2 (1/E_M - 1/E_A), with critical value
F_c = eps_T sigma_R. Leaving A: one nucleation rate on the lowest A/M barrier,
F_{AM} = max(-F_{+A}, -F_{-A}) (>= -F_{tA}), split by the local stress s_e + sigma_b at
nucleation (sigma_b ~ N(0, sigma_O^2), sigma_O = ``orient_std``): of the shares
w+ = Phi(s_e / sigma_O) and w- = 1 - w+ the matched part 2 min(w+, w-) self-accommodates into
Mt and the excess |w+ - w-| forms the favoured variant. Reorientation M+ <-> M-:
F_{+-} = -2 eps_T s_e with critical value 2 rho eps_T sigma_R (switching at |s_e| = rho sigma_R).
Detwinning Mt -> M+ is the reorientation of Mt's M- lamellae, so it runs at p_{-+} (and
Mt -> M- at p_{+-}). Tension-compression asymmetry: the M- well may sit at -kappa eps_T
(``kappa`` = compression_strain_ratio; F_{-A} = F_{tA} + kappa eps_T s_e). Every rate is the
activation-energy law (2.30) with gamma = V / (k_B T) (or its athermal limit). The eight rates
are, in this order everywhere (tables too):
p_{+A}, p_{A+}, p_{-A}, p_{A-}, p_{+-}, p_{-+}, p_{tA}, p_{At}.
"""

from __future__ import annotations

import math

from . import jit
from .cells import flush, quantize
from .rates import switch_rate

BOLTZMANN = 1.380649e-23  # J/K (exact, SI 2019)
N_SMA_RATES = 8


@jit
def variant_share(s_e, orient_std):
    """P(s_e + sigma_b > 0) = Phi(s_e / sigma_O) (sigma_O = 0: the sign of s_e, 1/2 at 0)."""
    if orient_std > 0.0:
        return 0.5 * math.erfc(-s_e / (math.sqrt(2.0) * orient_std))
    if s_e > 0.0:
        return 1.0
    if s_e < 0.0:
        return 0.0
    return 0.5


@jit
def nucleation_shares(s_e, orient_std, kappa):
    """(w_{A+}, w_{A-}, w_{At}) of A -> M nucleation: excess to the favoured variant, rest twinned.

    Nuclei would be M+ (strain eps_T) with w+ = Phi(s_e / sigma_O) and M- (strain -kappa eps_T)
    with w- = 1 - w+; strain-matched pairs form twinned martensite and the net strain
    eps_T (w+ - kappa w-) goes to the favoured variant: M+ share w+ - kappa w- if >= 0, else
    M- share w- - w+ / kappa.
    """
    w_p = variant_share(s_e, orient_std)
    w_m = 1.0 - w_p
    d = w_p - kappa * w_m
    if d >= 0.0:
        return d, 0.0, 1.0 - d
    d = w_m - w_p / kappa
    return 0.0, d, 1.0 - d


@jit
def sma_rates(law, s_e, temp, sigma_r, inv_ea, inv_em, eps_t, t0, slope, inv_tau, volume, reo_ratio,
              orient_std, kappa):  # fmt: skip
    """(p_{+A}, p_{A+}, p_{-A}, p_{A-}, p_{+-}, p_{-+}, p_{tA}, p_{At}) [1/s] of one cell.

    ``kappa``: the M- well sits at -kappa eps_T (tension-compression asymmetry; 1 symmetric).
    """
    q = 0.5 * s_e * s_e * (inv_em - inv_ea)
    chem = eps_t * slope * (temp - t0)
    f_ta = chem - q
    f_pa = f_ta - eps_t * s_e
    f_ma = f_ta + kappa * eps_t * s_e
    fc = eps_t * sigma_r
    gamma = volume / (BOLTZMANN * temp)
    # leaving A: the lowest of the cusps (largest driving force) sets the nucleation rate
    p_form = switch_rate(law, max(-f_pa, -f_ma), fc, inv_tau, gamma)
    w_p, w_m, w_t = nucleation_shares(s_e, orient_std, kappa)
    # M+ -> M-: g_{M+} - g_{M-} = -(1 + kappa) eps_T s_e (equal moduli: q cancels); the critical
    # value (1 + kappa) rho eps_T sigma_R keeps the switching stress at |s_e| = rho sigma_R
    f_pm = -(1.0 + kappa) * eps_t * s_e
    fc_r = (1.0 + kappa) * reo_ratio * fc
    return (
        switch_rate(law, f_pa, fc, inv_tau, gamma),
        p_form * w_p,
        switch_rate(law, f_ma, fc, inv_tau, gamma),
        p_form * w_m,
        switch_rate(law, f_pm, fc_r, inv_tau, gamma),
        switch_rate(law, -f_pm, fc_r, inv_tau, gamma),
        switch_rate(law, f_ta, fc, inv_tau, gamma),
        p_form * w_t,
    )


@jit
def weighted_sums(w, xp, xm, xt):
    """(sum w x_{M+}, sum w x_{M-}, sum w x_{Mt})."""
    ap = 0.0
    am = 0.0
    at = 0.0
    for i in range(xp.shape[0]):
        ap += w[i] * xp[i]
        am += w[i] * xm[i]
        at += w[i] * xt[i]
    return ap, am, at


@jit
def sma_update(p_pa, p_ap, p_ma, p_am, p_pm, p_mp, p_ta, p_at, h, xp, xm, xt):
    """Implicit-Euler step of (3.17) with reorientation and twinned martensite.

    x+' = -(p_{+A} + p_{+-}) x+ + p_{-+} (x- + xt) + p_{A+} x_A,
    x-' = -(p_{-A} + p_{-+}) x- + p_{+-} (x+ + xt) + p_{A-} x_A,
    xt' = -(p_{tA} + p_{+-} + p_{-+}) xt + p_{At} x_A, x_A = 1 - x+ - x- - xt;
    with x_A eliminated, (I - hQ) x^{k+1} = x^k + h (p_{A+}, p_{A-}, p_{At}) with rows
    (1 + h (p_{+A} + p_{+-} + p_{A+}), h (p_{A+} - p_{-+}), h (p_{A+} - p_{-+})),
    (h (p_{A-} - p_{+-}), 1 + h (p_{-A} + p_{-+} + p_{A-}), h (p_{A-} - p_{+-})),
    (h p_{At}, h p_{At}, 1 + h (p_{tA} + p_{+-} + p_{-+} + p_{At})), solved by Cramer's rule.
    With p_{tA} = p_{At} = 0 and xt = 0 the first two rows are (3.22)-(3.23) plus
    reorientation. (Algorithm 3 prints a22 with a second factor dt, assigns C12 where C22
    belongs, and (3.25) uses C13/C23 where C12/C22 belong: errata E12-E14.) The solution
    equals the first three components of the 4-phase implicit-Euler step, whose matrix
    (I - hQ)^{-1} is stochastic, so fractions stay in [0, 1] although off-diagonal entries
    may be negative.
    """
    a11 = 1.0 + h * (p_pa + p_pm + p_ap)
    a12 = h * (p_ap - p_mp)
    a21 = h * (p_am - p_pm)
    a22 = 1.0 + h * (p_ma + p_mp + p_am)
    a31 = h * p_at
    a33 = 1.0 + h * (p_ta + p_pm + p_mp + p_at)
    # columns 2 and 3 of rows 1-2 are equal (a13 = a12, a23 = a21) and a32 = a31
    r1 = xp + h * p_ap
    r2 = xm + h * p_am
    r3 = xt + h * p_at
    m11 = a22 * a33 - a21 * a31  # minors of the first row
    m12 = a21 * a33 - a21 * a31
    m13 = a21 * a31 - a22 * a31
    inv_det = 1.0 / (a11 * m11 - a12 * m12 + a12 * m13)
    x1 = (r1 * m11 - a12 * (r2 * a33 - a21 * r3) + a12 * (r2 * a31 - a22 * r3)) * inv_det
    x2 = (a11 * (r2 * a33 - a21 * r3) - r1 * m12 + a12 * (a21 * r3 - r2 * a31)) * inv_det
    x3 = (a11 * (a22 * r3 - r2 * a31) - a12 * (a21 * r3 - r2 * a31) + r1 * m13) * inv_det
    return flush(x1), flush(x2), flush(x3)


@jit(inline="always")
def store_cell(store, i, a, b, c, xp, xm, xt):
    """Write cell i's new fractions (x_M+, x_M-, x_Mt) = (a, b, c) if ``store``."""
    if store:
        xp[i] = a
        xm[i] = b
        xt[i] = c


@jit
def sma_direct_pass(stress, temp, h, xp, xm, xt, si, sr, w, law, inv_ea, inv_em, eps_t, t0, slope, inv_tau,
                    volume, reo_ratio, orient_std, kappa, store):  # fmt: skip
    """One implicit-Euler step of every cell at (stress, temp) with rates evaluated per cell.

    Returns (sum w x_M+, sum w x_M-, sum w x_Mt, sum w (x_M+ + x_M- + x_Mt)) after the step:
    the three integrals and, summed cell by cell, the martensite integral of the heat balance
    (``evolve_sma_thermal``). With ``store`` the new fractions go to ``xp``, ``xm``, ``xt``;
    without, nothing is written (the read-only look-ahead of ``candidates_sma``).
    """
    ni = si.shape[0]
    nr = sr.shape[0]
    ap = 0.0
    am = 0.0
    at = 0.0
    total = 0.0
    for j in range(ni):
        s_e = stress + si[j]
        base = j * nr
        for k in range(nr):
            i = base + k
            p = sma_rates(law, s_e, temp, sr[k], inv_ea, inv_em, eps_t, t0, slope, inv_tau,
                          volume, reo_ratio, orient_std, kappa)  # fmt: skip
            a, b, c = sma_update(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], h, xp[i], xm[i], xt[i])
            store_cell(store, i, a, b, c, xp, xm, xt)
            ap += w[i] * a
            am += w[i] * b
            at += w[i] * c
            total += w[i] * (a + b + c)
    return ap, am, at, total


@jit
def evolve_sma(timepts, stress, temp, xp, xm, xt, si, sr, w, law, inv_ea, inv_em, eps_t, t0, slope,
               inv_tau, volume, reo_ratio, orient_std, kappa, sum_p, sum_m, sum_t):  # fmt: skip
    """Direct-rate implicit Euler through (stress, temperature) samples."""
    sum_p[0], sum_m[0], sum_t[0] = weighted_sums(w, xp, xm, xt)
    for n in range(1, timepts.shape[0]):
        h = timepts[n] - timepts[n - 1]
        sum_p[n], sum_m[n], sum_t[n], _ = sma_direct_pass(stress[n], temp[n], h, xp, xm, xt, si, sr, w, law,
                                                          inv_ea, inv_em, eps_t, t0, slope, inv_tau, volume,
                                                          reo_ratio, orient_std, kappa, True)  # fmt: skip


@jit
def build_sma_rate_table(stress_levels, temp_levels, si, sr, law, inv_ea, inv_em, eps_t, t0,
                         slope, inv_tau, volume, reo_ratio, orient_std, kappa, out):  # fmt: skip
    """The 4-D rate arrays of Algorithm 3: out[r, l, m, j * nr + k], r in the order above."""
    ni = si.shape[0]
    nr = sr.shape[0]
    for ell in range(stress_levels.shape[0]):
        for m in range(temp_levels.shape[0]):
            for j in range(ni):
                s_e = stress_levels[ell] + si[j]
                for k in range(nr):
                    i = j * nr + k
                    p = sma_rates(law, s_e, temp_levels[m], sr[k], inv_ea, inv_em, eps_t, t0,
                                  slope, inv_tau, volume, reo_ratio, orient_std, kappa)  # fmt: skip
                    for r in range(N_SMA_RATES):
                        out[r, ell, m, i] = p[r]


@jit
def table_update(r, i, h, xp, xm, xt):
    """sma_update of cell i with its eight rates read from ``r[:, i]``."""
    return sma_update(r[0, i], r[1, i], r[2, i], r[3, i], r[4, i], r[5, i], r[6, i], r[7, i], h,
                      xp[i], xm[i], xt[i])  # fmt: skip


@jit
def sma_eval(rates, s_level, t_level, h, xp, xm, xt, w, store):
    """Integrals (sum w x_M+, sum w x_M-, sum w x_Mt) one step ahead at tabulated rates.

    The eight rates of every cell are read at (``s_level``, ``t_level``) of ``rates`` (order
    above); with ``store`` the new fractions are written to the state.
    """
    r = rates[:, s_level, t_level]
    sp = 0.0
    sm = 0.0
    st = 0.0
    for i in range(xp.shape[0]):
        a, b, d = table_update(r, i, h, xp, xm, xt)
        store_cell(store, i, a, b, d, xp, xm, xt)
        sp += w[i] * a
        sm += w[i] * b
        st += w[i] * d
    return sp, sm, st


@jit
def evolve_sma_table(timepts, stress, temp, s_min, s_inv, n_s, t_min, t_inv, n_t, rates, xp, xm,
                     xt, w, s_idx, t_idx, flags, sum_p, sum_m, sum_t):  # fmt: skip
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
    sum_p[0], sum_m[0], sum_t[0] = weighted_sums(w, xp, xm, xt)
    for n in range(1, timepts.shape[0]):
        h = timepts[n] - timepts[n - 1]
        sum_p[n], sum_m[n], sum_t[n] = sma_eval(rates, s_idx[n], t_idx[n], h, xp, xm, xt, w, True)


@jit
def thermal_phase_pass(stress, temp, h, write, xp, xm, xt, si, sr, w, law, inv_ea, inv_em, eps_t, t0, slope,
                       inv_tau, volume, reo_ratio, orient_std, kappa):  # fmt: skip
    """Sum w (x_M+ + x_M- + x_Mt) after one phase step at (stress, temp); stored if ``write``."""
    return sma_direct_pass(stress, temp, h, xp, xm, xt, si, sr, w, law, inv_ea, inv_em, eps_t, t0, slope,
                           inv_tau, volume, reo_ratio, orient_std, kappa, write)[3]  # fmt: skip


@jit
def evolve_sma_thermal(timepts, stress, current, xp, xm, xt, si, sr, w, law, inv_ea, inv_em, eps_t, t0,
                       slope, inv_tau, volume, reo_ratio, orient_std, kappa, conv, joule, t_inf, rise, mass,
                       temp, sum_p, sum_m, sum_t, temps):  # fmt: skip
    """Phase fractions and temperature T through (stress, current) samples.

    Heat balance T' = -h (T - T_inf) + H (x_M+ + x_M- + x_Mt)' + gamma u^2 (the SMA-bender
    plant's), implicit Euler in the convection and the latent heat: with
    T* = (T_k + dt (h T_inf + gamma u^2)) / (1 + dt h) (heat exchange and Joule heating),
    T_{k+1} = T* + H (X(T_{k+1}) - X_k) / (1 + dt h), where X(T) is the martensite fraction
    int (x_M+ + x_M- + x_Mt) nu / mass after the phase step at temperature T. So the phase
    step sees the temperature *after* its own latent heat, the temperature a thermocouple
    records at t_{k+1}: the HEM driven by the recorded T reproduces the plant's phase change.
    g(T) = T - T* - H (X(T) - X_k) / (1 + dt h) is increasing (X does not increase with T
    over one step), so its root is bracketed by T* and the explicit (Lie) value
    T* + H (X(T*) - X_k) / (1 + dt h); Illinois regula falsi finds it to 1e-11 K. First order
    in dt. ``temp`` is T at ``timepts[0]``; ``temps`` receives T per sample; returns the final T.
    """
    sum_p[0], sum_m[0], sum_t[0] = weighted_sums(w, xp, xm, xt)
    temps[0] = temp
    for n in range(1, timepts.shape[0]):
        h = timepts[n] - timepts[n - 1]
        damp = 1.0 / (1.0 + h * conv)
        t_star = (temp + h * (conv * t_inf + joule * current[n] * current[n])) * damp
        x_k = sum_p[n - 1] + sum_m[n - 1] + sum_t[n - 1]
        gain = rise * damp / mass
        t_new = t_star
        if gain != 0.0:
            t_a = t_star
            g_a = -gain * (thermal_phase_pass(stress[n], t_a, h, False, xp, xm, xt, si, sr, w, law, inv_ea,
                                              inv_em, eps_t, t0, slope, inv_tau, volume, reo_ratio,
                                              orient_std, kappa) - x_k)  # fmt: skip
            t_new = t_a - g_a  # the explicit (Lie) value
            if abs(g_a) > 1e-11:
                t_b = t_new
                g_b = t_b - t_star - gain * (thermal_phase_pass(stress[n], t_b, h, False, xp, xm, xt, si, sr,
                                                                w, law, inv_ea, inv_em, eps_t, t0, slope,
                                                                inv_tau, volume, reo_ratio, orient_std,
                                                                kappa) - x_k)  # fmt: skip
                t_new = t_b
                for _ in range(100):
                    if abs(g_b) <= 1e-11 or g_a * g_b > 0.0:  # converged (or not bracketed: keep t_b)
                        break
                    t_c = t_b - g_b * (t_b - t_a) / (g_b - g_a)
                    g_c = t_c - t_star - gain * (thermal_phase_pass(stress[n], t_c, h, False, xp, xm, xt, si,
                                                                    sr, w, law, inv_ea, inv_em, eps_t, t0,
                                                                    slope, inv_tau, volume, reo_ratio,
                                                                    orient_std, kappa) - x_k)  # fmt: skip
                    if g_c * g_b < 0.0:
                        t_a, g_a = t_b, g_b
                    else:
                        g_a *= 0.5  # Illinois: halve the retained end's value
                    t_b, g_b = t_c, g_c
                    t_new = t_b
        formed = thermal_phase_pass(stress[n], t_new, h, True, xp, xm, xt, si, sr, w, law, inv_ea,
                                    inv_em, eps_t, t0, slope, inv_tau, volume, reo_ratio, orient_std,
                                    kappa) - x_k  # fmt: skip
        # T_{k+1} (1 + h dt) = T_k + dt (h T_inf + gamma u^2) + H dX to round-off
        temp = t_star + gain * formed
        sum_p[n], sum_m[n], sum_t[n] = weighted_sums(w, xp, xm, xt)
        temps[n] = temp
    return temp
