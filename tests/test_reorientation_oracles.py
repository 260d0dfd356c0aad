"""SMA rates and one implicit-Euler step by hand (issue 22: independent oracles).

Oracles: the driving forces and critical values of docs/sma-model.md sections 3 and 10
(hemkit's extension of the seed's sec. 3.4: reorientation M+ <-> M-, twinned martensite,
tension-compression asymmetry kappa), the activation-energy law (2.30) written out here,
Phi from scipy, and the 4-phase generator of the documented ODEs solved with numpy. The
parameters make every term matter: kappa = 0.7 (not 1), rho = 0.8, T != T0 (gamma = V/(k_B T)
at the current temperature), unequal moduli (q != 0), an orientation stress with
0 < w+ < 1, and both signs of the effective stress.
"""

import math

import numpy as np
import pytest
from scipy.stats import norm

from hemkit._kernels import sma as ks
from hemkit._kernels.rates import ACTIVATION, ATHERMAL

K_B = 1.380649e-23
# one layer's material data (SI); gamma fc ~ 8 keeps every rate between 1e-6 and 1 of 1/tau
EPS_T = 0.04
SIGMA_R = 60e6
T0 = 330.0
SLOPE = 6e6  # Pa/K
E_A, E_M = 60e9, 30e9
INV_TAU = 50.0
TEMP = 300.0
FC = EPS_T * SIGMA_R
VOLUME = 8.0 * K_B * TEMP / FC
RHO = 0.8
ORIENT = 40e6
KAPPA = 0.7


def rate(f, fc, gamma):
    """(2.30): 1/tau above fc, Gaussian barrier (fc/4)(1 - f/fc)^2 inside, saturated below."""
    if f >= fc:
        return INV_TAU
    if f <= -fc:
        return INV_TAU * math.exp(-gamma * fc)
    return INV_TAU * math.exp(-gamma * fc / 4.0 * (1.0 - f / fc) ** 2)


def hand_rates(s_e, temp=TEMP, kappa=KAPPA):
    """The eight rates (p+A, pA+, p-A, pA-, p+-, p-+, ptA, pAt) from docs/sma-model.md."""
    gamma = VOLUME / (K_B * temp)
    q = 0.5 * s_e**2 * (1.0 / E_M - 1.0 / E_A)
    chem = EPS_T * SLOPE * (temp - T0)
    f_ta = chem - q
    f_pa = chem - EPS_T * s_e - q
    f_ma = chem + kappa * EPS_T * s_e - q
    p_form = rate(max(-f_pa, -f_ma), FC, gamma)
    w_p = norm.cdf(s_e / ORIENT)
    w_m = 1.0 - w_p
    net = w_p - kappa * w_m  # net strain eps_T (w+ - kappa w-) goes to the favoured variant
    if net >= 0:
        shares = (net, 0.0, 1.0 - net)
    else:
        d = w_m - w_p / kappa
        shares = (0.0, d, 1.0 - d)
    f_pm = -(1.0 + kappa) * EPS_T * s_e
    fc_r = (1.0 + kappa) * RHO * FC
    return (rate(f_pa, FC, gamma), p_form * shares[0], rate(f_ma, FC, gamma), p_form * shares[1],
            rate(f_pm, fc_r, gamma), rate(-f_pm, fc_r, gamma), rate(f_ta, FC, gamma), p_form * shares[2])


def kernel_rates(s_e, temp=TEMP, kappa=KAPPA, law=ACTIVATION):
    return ks.sma_rates(law, s_e, temp, SIGMA_R, 1.0 / E_A, 1.0 / E_M, EPS_T, T0, SLOPE, INV_TAU,
                        VOLUME, RHO, ORIENT, kappa)


def generator(p):
    """4 x 4 generator of (x+, x-, xt, xA) from the documented ODEs (columns sum to 0)."""
    p_pa, p_ap, p_ma, p_am, p_pm, p_mp, p_ta, p_at = p
    return np.array([
        [-(p_pa + p_pm), p_mp, p_mp, p_ap],
        [p_pm, -(p_ma + p_mp), p_pm, p_am],
        [0.0, 0.0, -(p_ta + p_pm + p_mp), p_at],
        [p_pa, p_ma, p_ta, -(p_ap + p_am + p_at)],
    ])


def ie_step(p, h, x):
    """Implicit Euler (I - h Q) x1 = x0 on the four phases; returns (x+, x-, xt)."""
    x4 = np.array([x[0], x[1], x[2], 1.0 - sum(x)])
    return np.linalg.solve(np.eye(4) - h * generator(p), x4)[:3]


@pytest.mark.parametrize("s_e", [35e6, -20e6])
def test_eight_rates_are_the_activation_law_of_the_documented_forces(s_e):
    got = np.array(kernel_rates(s_e))
    want = np.array(hand_rates(s_e))
    assert got == pytest.approx(want, rel=1e-12)
    # every channel but the unfavoured variant's nucleation is open (no term is negligible),
    # and the reorientation pair differs (the stress favours one variant)
    closed = 3 if s_e > 0 else 1
    assert want[closed] == 0.0
    assert np.all(np.delete(want, closed) > 1e-4 * INV_TAU)
    assert want[4] != pytest.approx(want[5], rel=0.1)


def test_gamma_is_taken_at_the_current_temperature():
    s_e = 10e6
    hot = np.array(kernel_rates(s_e, temp=T0 + 5.0))
    assert hot == pytest.approx(np.array(hand_rates(s_e, temp=T0 + 5.0)), rel=1e-12)
    # the reorientation rates depend on T only through gamma = V/(k_B T)
    g1, g2 = VOLUME / (K_B * TEMP), VOLUME / (K_B * (T0 + 5.0))
    fc_r = (1.0 + KAPPA) * RHO * FC
    f_pm = -(1.0 + KAPPA) * EPS_T * s_e
    barrier = fc_r / 4.0 * (1.0 - f_pm / fc_r) ** 2
    assert hot[4] / kernel_rates(s_e)[4] == pytest.approx(math.exp(-(g2 - g1) * barrier), rel=1e-10)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_athermal_reorientation_switches_at_rho_sigma_r_with_asymmetry(sign):
    """Both sides of |s_e| = rho sigma_R: just above reorients, just below does not."""
    s_c = RHO * SIGMA_R
    # M+ -> M- (index 4) under compression, M- -> M+ (index 5) under tension
    idx = 4 if sign < 0 else 5
    above = kernel_rates(sign * s_c * (1 + 1e-6), law=ATHERMAL)
    below = kernel_rates(sign * s_c * (1 - 1e-6), law=ATHERMAL)
    assert above[idx] == INV_TAU
    assert below[idx] == 0.0
    assert above[9 - idx] == 0.0  # the other direction stays shut


def test_one_implicit_euler_step_solves_the_four_phase_generator():
    # eight distinct rates with h p ~ 1 so every coupling of the 3 x 3 solve matters
    p = (0.7, 1.9, 0.4, 1.3, 2.6, 0.9, 1.7, 0.5)
    h = 0.45
    x0 = (0.35, 0.2, 0.3)
    got = np.array(ks.sma_update(*p, h, *x0))
    want = ie_step(p, h, x0)
    assert got == pytest.approx(want, rel=1e-12, abs=1e-15)
    # the step conserves mass and keeps every fraction inside [0, 1]
    assert 0.0 < 1.0 - want.sum() < 1.0 and np.all((0 < want) & (want < 1))


def test_evolve_two_layers_two_unequal_steps_by_hand():
    """The time loop: rates at (stress + sigma_I, T) of the new time, h from the time points."""
    timepts = np.array([0.0, 0.013, 0.04])
    stress = np.array([0.0, -30e6, 45e6])
    temp = np.array([300.0, 305.0, 296.0])
    si = np.array([4e6])
    sr = np.array([50e6, 70e6])
    w = np.array([0.3, 0.7])
    xp0 = np.array([0.5, 0.1])
    xm0 = np.array([0.2, 0.3])
    xt0 = np.array([0.1, 0.4])
    xp, xm, xt = xp0.copy(), xm0.copy(), xt0.copy()
    sums = [np.empty(3) for _ in range(3)]
    ks.evolve_sma(timepts, stress, temp, xp, xm, xt, si, sr, w, ACTIVATION, 1.0 / E_A, 1.0 / E_M,
                  EPS_T, T0, SLOPE, INV_TAU, VOLUME, RHO, ORIENT, KAPPA, *sums)
    want = np.zeros((3, 3))
    for k in range(2):
        x = (xp0[k], xm0[k], xt0[k])
        want[:, 0] += w[k] * np.array(x)
        for n in (1, 2):
            sig_r = sr[k]
            p = hand_rates_at(stress[n] + si[0], temp[n], sig_r)
            x = ie_step(p, timepts[n] - timepts[n - 1], x)
            want[:, n] += w[k] * x
        assert (xp[k], xm[k], xt[k]) == pytest.approx(tuple(x), rel=1e-10)
    assert np.array(sums) == pytest.approx(want, rel=1e-10)


def hand_rates_at(s_e, temp, sigma_r):
    """hand_rates for another relative stress sigma_R (fc = eps_T sigma_R)."""
    global FC, SIGMA_R
    saved = FC, SIGMA_R
    FC, SIGMA_R = EPS_T * sigma_r, sigma_r
    try:
        return hand_rates(s_e, temp)
    finally:
        FC, SIGMA_R = saved
