"""Transition-rate laws evaluated per cell (seed eqs. 2.8-2.16, 2.30-2.32).

Every law is written as a function of a *driving variable* ``f`` and the cell's critical
value ``fc``; the model maps the effective field to ``f`` (see ``hemkit.rates``):

* law 0, thermally activated (2.8): ``c1 / erfcx(c2 (f - fc))`` with ``c1 = gamma1``,
  ``c2 = gamma2``;
* law 1, activation energy (2.12-2.15, 2.30): ``1/tau`` above ``fc``, the Gaussian
  ``(1/tau) exp(-c2 fc/4 (1 - f/fc)^2)`` on ``|f| <= fc`` and ``(1/tau) exp(-c2 fc)`` below
  ``-fc``, with ``c1 = 1/tau`` and ``c2 = gamma * (energy per unit of f)``;
* law 2, athermal (2.16, 2.32): ``c1 = 1/tau`` if ``f > fc``, else 0;
* law 3, activation energy without the cap (hemtool): as law 1 but the quadratic barrier
  ``(1/tau) exp(-c2 fc/4 (1 - f/fc)^2)`` is kept for ``f < -fc`` too.

Adding a law: give it the next code here, a branch in :func:`switch_rate`, and register its
constants in ``hemkit.rates`` (one :func:`~hemkit.rates.register_rate_law` call). Kernels
receive a law as ``law`` (the code) and ``params``, the packed float64 array
``(scale, c1, c2)`` of :attr:`hemkit.rates.RateLaw.params`.
"""

from __future__ import annotations

import math

from . import jit
from .special import erfcx

THERMAL = 0
ACTIVATION = 1
ATHERMAL = 2
ACTIVATION_QUADRATIC = 3


@jit
def switch_rate(law, f, fc, c1, c2):
    """Rate [1/s] of one transition with driving variable ``f`` and critical value ``fc``."""
    if law == THERMAL:
        return c1 / erfcx(c2 * (f - fc))
    if law == ACTIVATION:
        if f >= fc:  # also covers fc == 0 without dividing by it
            return c1
        if f <= -fc:
            return c1 * math.exp(-c2 * fc)
        r = 1.0 - f / fc
        return c1 * math.exp(-0.25 * c2 * fc * r * r)
    if law == ACTIVATION_QUADRATIC:
        if f >= fc:
            return c1
        if fc <= 0.0:  # the barrier (fc - f)^2 / fc grows without bound as fc -> 0
            return 0.0
        r = 1.0 - f / fc
        return c1 * math.exp(-0.25 * c2 * fc * r * r)
    # athermal: strict inequality as printed in (2.16)
    return c1 if f > fc else 0.0


@jit
def rate_array(law, f, fc, c1, c2, out):
    """Elementwise ``switch_rate`` over equal-length 1-D arrays ``f`` and ``fc``."""
    for i in range(f.shape[0]):
        out[i] = switch_rate(law, f[i], fc[i], c1, c2)
