"""Time loops of the 90-degree model with directly evaluated rates (seed sec. 2.1.2).

State layout: ``xp[k * ni + j]`` = x+ and ``xm[k * ni + j]`` = x- at coercive node k and
interaction node j; x90 = 1 - x+ - x-. Only 90-degree switching (p+- = p-+ = 0).
Kernels return ``sum w (x+ - x-)`` and ``sum w (x+ + x-)`` per time; the outputs (2.26),
(2.27) are applied by the model.
"""

from __future__ import annotations

from . import jit
from .ferro180 import bdf2_coefficients
from .rates import switch_rate


@jit
def evolve90(
    timepts, inputs, xp, xm, xp_prev, xm_prev, h_prev, ei, fc, w,
    law, q, e_stress, c1, c2, bdf2, sum_diff, sum_total,
):  # fmt: skip
    """Advance (x+, x-) by implicit Euler (2.36) or BDF2, the 2x2 solve done per cell.

    Driving forces (2.28)-(2.29) with constant prestress: f_{+90} = -q Ee - e_stress,
    f_{90+} = -f_{+90}, f_{-90} = q Ee - e_stress, f_{90-} = -f_{-90}, where
    q = d sigma0 + P_R and e_stress = eps_Delta_R sigma0. Returns the last step.
    """
    ni = ei.shape[0]
    nc = fc.shape[0]
    sd = 0.0
    st = 0.0
    for i in range(ni * nc):
        sd += w[i] * (xp[i] - xm[i])
        st += w[i] * (xp[i] + xm[i])
    sum_diff[0] = sd
    sum_total[0] = st
    for n in range(1, inputs.shape[0]):
        h = timepts[n] - timepts[n - 1]
        u = inputs[n]
        use_bdf2 = bdf2 and h_prev > 0.0
        a = 1.0
        b = 0.0
        beta = 1.0
        if use_bdf2:
            a, b, beta = bdf2_coefficients(h, h_prev)
        hb = beta * h
        sd = 0.0
        st = 0.0
        for k in range(nc):
            fck = fc[k]
            base = k * ni
            for j in range(ni):
                i = base + j
                qe = q * (ei[j] + u)
                f_p9 = -qe - e_stress
                f_m9 = qe - e_stress
                p_p9 = switch_rate(law, f_p9, fck, c1, c2)  # + -> 90
                p_9p = switch_rate(law, -f_p9, fck, c1, c2)  # 90 -> +
                p_m9 = switch_rate(law, f_m9, fck, c1, c2)  # - -> 90
                p_9m = switch_rate(law, -f_m9, fck, c1, c2)  # 90 -> -
                # dx+/dt = -(p90+ + p+90) x+ - p90+ x- + p90+   (eq. 2.22)
                # dx-/dt = -p90- x+ - (p-90 + p90-) x- + p90-
                # (I - hb A) X_new = a X - b X_prev + hb B, solved by Cramer's rule.
                m00 = 1.0 + hb * (p_9p + p_p9)
                m01 = hb * p_9p
                m10 = hb * p_9m
                m11 = 1.0 + hb * (p_m9 + p_9m)
                r0 = a * xp[i] - b * xp_prev[i] + hb * p_9p
                r1 = a * xm[i] - b * xm_prev[i] + hb * p_9m
                inv_det = 1.0 / (m00 * m11 - m01 * m10)
                xpn = (m11 * r0 - m01 * r1) * inv_det
                xmn = (m00 * r1 - m10 * r0) * inv_det
                xp_prev[i] = xp[i]
                xm_prev[i] = xm[i]
                xp[i] = xpn
                xm[i] = xmn
                sd += w[i] * (xpn - xmn)
                st += w[i] * (xpn + xmn)
        sum_diff[n] = sd
        sum_total[n] = st
        h_prev = h
    return h_prev
