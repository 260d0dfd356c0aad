"""Time loops of the 180-degree model with directly evaluated rates (seed sec. 2.1.1).

State layout: ``x[k * ni + j]`` is the positive dipole fraction x+ at coercive node k and
interaction node j (the flattened ``(n_coercive, n_interaction)`` array). ``w`` holds the
combined quadrature-and-density weights U (eq. 2.41) in the same layout. Kernels return
the integral ``sum w x`` per time; the output equation (2.7) is applied by the model.
"""

from __future__ import annotations

from . import jit
from .rates import switch_rate


@jit
def bdf2_coefficients(h, h_prev):
    """Variable-step BDF2 coefficients (a, b, beta) for step ``h`` after ``h_prev``.

    x_{n+1} = a x_n - b x_{n-1} + beta h f(x_{n+1}); a = (1+r)^2/(1+2r), b = r^2/(1+2r),
    beta = (1+r)/(1+2r) with r = h/h_prev (r = 1: 4/3, 1/3, 2/3).
    """
    r = h / h_prev
    d = 1.0 + 2.0 * r
    return (1.0 + r) * (1.0 + r) / d, r * r / d, (1.0 + r) / d


@jit
def evolve180(timepts, inputs, x, x_prev, h_prev, ei, fc, w, law, scale, c1, c2, bdf2, sums):
    """Advance x+ through ``inputs`` by implicit Euler (2.36) or BDF2; fill ``sums``.

    ``x`` holds the state at ``timepts[0]`` and is overwritten by the final state;
    ``x_prev`` the state one step earlier (BDF2 only) and ``h_prev`` that step (<= 0: none,
    the first step is then implicit Euler). Driving variables: f- = scale*Ee for the
    minus-to-plus rate p-, f+ = -scale*Ee for p+ (Ee = E + E_I). Returns the last step.
    """
    ni = ei.shape[0]
    nc = fc.shape[0]
    acc = 0.0
    for i in range(ni * nc):
        acc += w[i] * x[i]
    sums[0] = acc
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
        acc = 0.0
        for k in range(nc):
            fck = fc[k]
            base = k * ni
            for j in range(ni):
                i = base + j
                f = scale * (ei[j] + u)
                p_minus = switch_rate(law, f, fck, c1, c2)  # - -> +
                p_plus = switch_rate(law, -f, fck, c1, c2)  # + -> -
                # (1 - hb*A) x_new = a x - b x_prev + hb*B with A = -(p+ + p-), B = p-
                xn = (a * x[i] - b * x_prev[i] + hb * p_minus) / (1.0 + hb * (p_plus + p_minus))
                x_prev[i] = x[i]
                x[i] = xn
                acc += w[i] * xn
        sums[n] = acc
        h_prev = h
    return h_prev


@jit
def evolve180_slow(inputs, x, ei, fc, w, sums):
    """Athermal slow-input rule (2.18): no ODE, each sample sets switched cells to 0 or 1."""
    ni = ei.shape[0]
    nc = fc.shape[0]
    acc = 0.0
    for i in range(ni * nc):
        acc += w[i] * x[i]
    sums[0] = acc
    for n in range(1, inputs.shape[0]):
        u = inputs[n]
        acc = 0.0
        for k in range(nc):
            fck = fc[k]
            base = k * ni
            for j in range(ni):
                i = base + j
                ee = ei[j] + u
                if ee > fck:
                    x[i] = 1.0
                elif ee < -fck:
                    x[i] = 0.0
                acc += w[i] * x[i]
        sums[n] = acc
