"""Per-cell implicit-Euler coefficients: the one place the (2.36) solve is written.

The direct-rate time loops and the look-up-table builders both call these, so a table entry
is bit-for-bit the coefficient the direct loop would use at the same effective field.
"""

from __future__ import annotations

from . import jit
from .rates import switch_rate


@jit
def ie180_coefficients(law, f, fc, c1, c2, hb):
    """(g, d) with x_new = g * rhs + d for the 180-degree cell (eq. 2.36).

    ``f`` = scale * E_e is the driving variable of p- (minus to plus); p+ uses -f. With
    A = -(p+ + p-) and B = p-: g = 1/(1 + hb (p+ + p-)), d = hb p- g. ``hb`` is the step
    (times beta for BDF2); ``rhs`` is x (implicit Euler) or a x - b x_prev (BDF2).
    """
    p_minus = switch_rate(law, f, fc, c1, c2)
    p_plus = switch_rate(law, -f, fc, c1, c2)
    g = 1.0 / (1.0 + hb * (p_plus + p_minus))
    return g, hb * p_minus * g


@jit
def ie90_coefficients(law, qe, e_stress, fc, c1, c2, hb):
    """(n00, n01, n10, n11, d0, d1): X_new = N rhs + d for the 90-degree cell.

    X = (x+, x-). Driving forces (2.28)-(2.29): f_{+90} = -qe - e_stress, f_{90+} = -f_{+90},
    f_{-90} = qe - e_stress, f_{90-} = -f_{-90} with qe = (d sigma0 + P_R) E_e and
    e_stress = eps_Delta_R sigma0. From (2.22): A = -[[p90+ + p+90, p90+], [p90-, p-90 + p90-]],
    B = (p90+, p90-); N = (I - hb A)^{-1} by Cramer's rule and d = hb N B.
    """
    f_p9 = -qe - e_stress
    f_m9 = qe - e_stress
    p_p9 = switch_rate(law, f_p9, fc, c1, c2)  # + -> 90
    p_9p = switch_rate(law, -f_p9, fc, c1, c2)  # 90 -> +
    p_m9 = switch_rate(law, f_m9, fc, c1, c2)  # - -> 90
    p_9m = switch_rate(law, -f_m9, fc, c1, c2)  # 90 -> -
    m00 = 1.0 + hb * (p_9p + p_p9)
    m01 = hb * p_9p
    m10 = hb * p_9m
    m11 = 1.0 + hb * (p_m9 + p_9m)
    inv_det = 1.0 / (m00 * m11 - m01 * m10)
    n00 = m11 * inv_det
    n01 = -m01 * inv_det
    n10 = -m10 * inv_det
    n11 = m00 * inv_det
    return n00, n01, n10, n11, hb * (n00 * p_9p + n01 * p_9m), hb * (n10 * p_9p + n11 * p_9m)
