"""Slow, obviously correct references, written from the seed's equations directly.

Nothing here imports hemkit's rate or kernel code: the rates use scipy.special.erfcx and
the 90-degree step solves the full 3-state system (2.19)-(2.21) with numpy.linalg.solve.
"""

import math

import numpy as np
from scipy.special import erfcx


def rate_180(law, ee, fc, material):
    """(p_plus, p_minus) of one cell from eqs. (2.8)-(2.16); fc is a coercive field [V/m]."""
    tau = material.relaxation_time
    if law == "thermal":
        beta, eta = material.thermal_beta, material.inverse_susceptibility
        g1 = math.sqrt(2 / math.pi) / (beta * tau)
        g2 = 1 / (math.sqrt(2) * beta * eta)  # corrected gamma_2 (errata E2)
        return g1 / erfcx(g2 * (-ee - fc)), g1 / erfcx(g2 * (ee - fc))
    if law == "activation":
        pr, gamma = material.remanence_polarization, material.activation_gamma
        fce = 2 * pr * fc  # energy-valued critical value

        def p(force):
            if force > fce:
                return 1 / tau
            if force < -fce:
                return math.exp(-gamma * fce) / tau
            return math.exp(-gamma * fce / 4 * (1 - force / fce) ** 2) / tau

        return p(-2 * ee * pr), p(2 * ee * pr)  # F+ = -2 Ee PR, F- = 2 Ee PR
    # athermal (2.16)
    return (1 / tau if ee < -fc else 0.0), (1 / tau if ee > fc else 0.0)


def simulate_180(model, timepts, inputs, x0, law, method="implicit_euler"):
    """Double loop over the grid with rates evaluated cell by cell; returns sum U x per time."""
    g = model.grid
    x = np.array(x0, dtype=float)
    xprev = x.copy()
    out = [float((g.weights * x).sum())]
    hprev = 0.0
    for n in range(1, len(timepts)):
        h = timepts[n] - timepts[n - 1]
        new = np.empty_like(x)
        for k, fc in enumerate(g.coercive_nodes):
            for j, ei in enumerate(g.interaction_nodes):
                ee = inputs[n] + ei
                if method == "slow_input":
                    new[j, k] = 1.0 if ee > fc else (0.0 if ee < -fc else x[j, k])
                    continue
                pp, pm = rate_180(law, ee, fc, model.material)
                if method == "bdf2" and hprev > 0:
                    r = h / hprev
                    a, b, beta = (1 + r) ** 2 / (1 + 2 * r), r**2 / (1 + 2 * r), (1 + r) / (1 + 2 * r)
                    rhs = a * x[j, k] - b * xprev[j, k] + beta * h * pm
                    new[j, k] = rhs / (1 + beta * h * (pp + pm))
                else:
                    new[j, k] = (x[j, k] + h * pm) / (1 + h * (pp + pm))
        xprev, x, hprev = x, new, h
        out.append(float((g.weights * x).sum()))
    return np.array(out), x


def rate_90(law, ee, fc, material):
    """Dict of the four 90-degree rates from (2.28)-(2.32)."""
    tau, gamma = material.relaxation_time, material.activation_gamma
    q = material.piezoelectric_constant * material.prestress + material.remanence_polarization
    eps_d = material.remanence_strain_180 - material.remanence_strain_90
    sigma = material.prestress
    forces = {
        "+90": -q * ee - eps_d * sigma,
        "-90": q * ee - eps_d * sigma,
    }
    forces["90+"] = -forces["+90"]
    forces["90-"] = -forces["-90"]

    def p(force):
        if law == "athermal":
            return 1 / tau if force > fc else 0.0
        if force > fc:
            return 1 / tau
        if force < -fc:
            return math.exp(-gamma * fc) / tau
        return math.exp(-gamma * fc / 4 * (1 - force / fc) ** 2) / tau

    return {k: p(v) for k, v in forces.items()}


def simulate_90(model, timepts, inputs, x0, law, method="implicit_euler"):
    """Implicit Euler / BDF2 on the full 3-state generator Q, y = (x+, x-, x90).

    IE: (I - hQ) y' = y; BDF2: (I - beta h Q) y' = a y - b y_prev.
    """
    g = model.grid
    xp, xm = np.array(x0[0], float), np.array(x0[1], float)
    xp_old, xm_old = xp.copy(), xm.copy()
    hprev = 0.0
    sd = [float((g.weights * (xp - xm)).sum())]
    st = [float((g.weights * (xp + xm)).sum())]
    for n in range(1, len(timepts)):
        h = timepts[n] - timepts[n - 1]
        a, b, beta = 1.0, 0.0, 1.0
        if method == "bdf2" and hprev > 0:
            r = h / hprev
            a, b, beta = (1 + r) ** 2 / (1 + 2 * r), r**2 / (1 + 2 * r), (1 + r) / (1 + 2 * r)
        new_p, new_m = np.empty_like(xp), np.empty_like(xm)
        for k, fc in enumerate(g.coercive_nodes):
            for j, ei in enumerate(g.interaction_nodes):
                r = rate_90(law, inputs[n] + ei, fc, model.material)
                q = np.array(
                    [
                        [-r["+90"], 0.0, r["90+"]],
                        [0.0, -r["-90"], r["90-"]],
                        [r["+90"], r["-90"], -(r["90+"] + r["90-"])],
                    ]
                )
                y = np.array([xp[j, k], xm[j, k], 1 - xp[j, k] - xm[j, k]])
                y_old = np.array([xp_old[j, k], xm_old[j, k], 1 - xp_old[j, k] - xm_old[j, k]])
                y1 = np.linalg.solve(np.eye(3) - beta * h * q, a * y - b * y_old)
                new_p[j, k], new_m[j, k] = y1[0], y1[1]
        xp_old, xm_old, xp, xm, hprev = xp, xm, new_p, new_m, h
        sd.append(float((g.weights * (xp - xm)).sum()))
        st.append(float((g.weights * (xp + xm)).sum()))
    return np.array(sd), np.array(st), (xp, xm)


K_B = 1.380649e-23


def rates_sma(law, s_e, temp, sigma_r, mat):
    """The eight SMA rates written out from docs/sma-model.md (driving forces, F_c, gamma)."""
    eps_t, slope, t0 = mat.transformation_strain, mat.stress_temperature_slope, mat.reference_temperature
    q = 0.5 * s_e**2 * (1 / mat.martensite_modulus - 1 / mat.austenite_modulus)
    f_pa = eps_t * (slope * (temp - t0) - s_e) - q
    kappa = mat.compression_strain_ratio  # M- well at -kappa eps_T
    f_ma = eps_t * (slope * (temp - t0) + kappa * s_e) - q
    f_ta = eps_t * slope * (temp - t0) - q  # twinned: no transformation strain
    fc = eps_t * sigma_r
    gamma = mat.layer_volume / (K_B * temp)
    tau = mat.relaxation_time

    def p(f, fc):
        if law == "athermal":
            return 1 / tau if f > fc else 0.0
        if f > fc:
            return 1 / tau
        if f < -fc:
            return math.exp(-gamma * fc) / tau
        return math.exp(-gamma * fc / 4 * (1 - f / fc) ** 2) / tau

    so = mat.orientation_stress
    w_plus = 0.5 * math.erfc(-s_e / (math.sqrt(2) * so)) if so > 0 else float(np.sign(s_e) + 1) / 2
    w_minus = 1 - w_plus
    # strain-matched M+/M- nuclei self-accommodate: eps_T a = kappa eps_T b, a + b twinned
    net = w_plus - kappa * w_minus  # net nucleation strain / eps_T
    share_p, share_m = (net, 0.0) if net >= 0 else (0.0, -net / kappa)
    nucleation = p(max(-f_pa, -f_ma), fc)
    fc_r = (1 + kappa) * mat.reorientation_ratio * fc  # switching at |s_e| = rho sigma_R
    return {
        "+A": p(f_pa, fc),
        "-A": p(f_ma, fc),
        "tA": p(f_ta, fc),
        "A+": nucleation * share_p,
        "A-": nucleation * share_m,
        "At": nucleation * (1 - share_p - share_m),
        "+-": p(-(1 + kappa) * eps_t * s_e, fc_r),
        "-+": p((1 + kappa) * eps_t * s_e, fc_r),
    }


def generator_sma(r):
    """4-phase generator Q (y' = Q y) for y = (x_M+, x_M-, x_Mt, x_A); detwinning Mt -> M+ at p_{-+}."""
    return np.array(
        [
            [-r["+A"] - r["+-"], r["-+"], r["-+"], r["A+"]],
            [r["+-"], -r["-A"] - r["-+"], r["+-"], r["A-"]],
            [0.0, 0.0, -(r["tA"] + r["+-"] + r["-+"]), r["At"]],
            [r["+A"], r["-A"], r["tA"], -(r["A+"] + r["A-"] + r["At"])],
        ]
    )


def simulate_sma(model, timepts, stress, temp, x0, law):
    """Implicit Euler on the full 4-phase generator, y = (x_M+, x_M-, x_Mt, x_A)."""
    g = model.grid
    x = np.array(x0, float)
    sums = [[float((g.weights * x[c]).sum()) for c in range(3)]]
    for n in range(1, len(timepts)):
        h = timepts[n] - timepts[n - 1]
        for j, si in enumerate(g.interaction_nodes):
            for k, sr in enumerate(g.coercive_nodes):
                q = generator_sma(rates_sma(law, stress[n] + si, temp[n], sr, model.material))
                y = np.append(x[:, j, k], 1 - x[:, j, k].sum())
                x[:, j, k] = np.linalg.solve(np.eye(4) - h * q, y)[:3]
        sums.append([float((g.weights * x[c]).sum()) for c in range(3)])
    return np.array(sums).T
