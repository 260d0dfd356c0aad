"""Switching-aware BDF2 for the 180-degree model (``method='bdf2_restart'``).

Under the athermal law (2.16) a cell's rates jump when its effective field crosses +-F_c, and
the crossing falls inside a step. Any one-step-per-sample method then makes an O(h) error in
that cell once per crossing (the whole step is integrated with the rates of its end point),
and plain BDF2 makes a second O(h) error on the following step: its two-step formula assumes
a smooth solution across the kink (residual theta h (s1 - s2) / 3 for slopes s1, s2 and the
kink at the fraction theta of the step), seen as a drift by a third of the previous increment
when switching stops. This variant

* locates the crossing: the input is linear between samples, so the effective field
  f(theta) = f0 + theta (f1 - f0) reaches the threshold at theta = (+-F_c - f0) / (f1 - f0);
* integrates the two parts [0, theta h] and [theta h, h] by implicit Euler with the rates of
  each part (constant for the athermal law), an O(h^2) local error;
* restarts the cell with one implicit-Euler step after the crossing, then resumes BDF2.

For the other laws the rates are continuous in the field and the variant is plain BDF2. The
previous input sample is needed, so the method runs in ``simulate`` only.
"""

from __future__ import annotations

import numpy as np

from . import jit
from .cells import flush
from .ferro180 import bdf2_coefficients, weighted_sum
from .rates import ATHERMAL, switch_rate


@jit
def _implicit_euler(x, h, p_minus, p_sum):
    return (x + h * p_minus) / (1.0 + h * p_sum)


@jit
def evolve180_bdf2_restart(timepts, inputs, x, x_prev, h_prev, ei, fc, w, law, params, sums, restarts):
    """Advance x+ through ``inputs`` by switching-aware BDF2; fill ``sums`` and ``restarts``.

    ``restarts[n]`` counts the cells whose rates jumped inside step n (split and restarted).
    Arguments as :func:`hemkit._kernels.ferro180.evolve180` (``law`` and the packed ``params``
    = (scale, c1, c2) of ``hemkit.rates.RateLaw``); returns the last step.
    """
    scale = params[0]
    c1 = params[1]
    c2 = params[2]
    ni = ei.shape[0]
    nc = fc.shape[0]
    fresh = np.zeros(x.shape[0], dtype=np.uint8)  # 1: implicit Euler on this step (after a kink)
    sums[0] = weighted_sum(w, x)
    restarts[0] = 0
    for n in range(1, inputs.shape[0]):
        h = timepts[n] - timepts[n - 1]
        a, b, beta = 1.0, 0.0, 1.0
        if h_prev > 0.0:
            a, b, beta = bdf2_coefficients(h, h_prev)
        hb = beta * h
        acc = 0.0
        count = 0
        for j in range(ni):
            f0 = scale * (ei[j] + inputs[n - 1])
            f1 = scale * (ei[j] + inputs[n])
            base = j * nc
            for k in range(nc):
                i = base + k
                pm1 = switch_rate(law, f1, fc[k], c1, c2)
                ps1 = pm1 + switch_rate(law, -f1, fc[k], c1, c2)
                xi = x[i]
                split = False
                if law == ATHERMAL:
                    pm0 = switch_rate(law, f0, fc[k], c1, c2)
                    pp0 = switch_rate(law, -f0, fc[k], c1, c2)
                    up = pm0 != pm1
                    down = pp0 != ps1 - pm1
                    if up and down:  # both thresholds inside one step: no single kink
                        xn = _implicit_euler(xi, h, pm1, ps1)
                        split = True
                    elif up or down:
                        thr = fc[k] if up else -fc[k]
                        theta = min(max((thr - f0) / (f1 - f0), 0.0), 1.0)
                        xm = _implicit_euler(xi, theta * h, pm0, pm0 + pp0)
                        xn = _implicit_euler(xm, (1.0 - theta) * h, pm1, ps1)
                        split = True
                if split:
                    fresh[i] = 1
                    count += 1
                elif h_prev <= 0.0 or fresh[i] == 1:
                    xn = _implicit_euler(xi, h, pm1, ps1)
                    fresh[i] = 0
                else:
                    xn = (a * xi - b * x_prev[i] + hb * pm1) / (1.0 + hb * ps1)
                xn = flush(xn)
                x_prev[i] = xi
                x[i] = xn
                acc += w[i] * xn
        sums[n] = acc
        restarts[n] = count
        h_prev = h
    return h_prev
