"""Scaled complementary error function for compiled code.

numba does not compile ``scipy.special.erfcx``; this is a double-precision version
(checked against SciPy to ~1e-14 relative in ``tests/test_rates.py``).
"""

from __future__ import annotations

import math

from . import jit

_INV_SQRT_PI = 0.5641895835477563  # 1/sqrt(pi)


@jit
def erfcx_nonneg(x):
    """erfcx(x) = exp(x^2) erfc(x) for x >= 0."""
    if x < 4.0:
        # exp(x^2) erfc(x) loses only ~x^2 * eps relative accuracy here (x^2 < 16).
        return math.exp(x * x) * math.erfc(x)
    # Laplace continued fraction erfc(x) exp(x^2) sqrt(pi) = 1/(x + (1/2)/(x + 1/(x + ...)))
    # evaluated bottom-up; partial numerators n/2. Measured against SciPy, double precision
    # needs ~80/x terms (20 at x = 4, 3 at x = 100); 2 + 100/x keeps a margin.
    f = x
    for n in range(2 + int(100.0 / x), 0, -1):
        f = x + 0.5 * n / f
    return _INV_SQRT_PI / f


@jit
def erfcx(x):
    """Scaled complementary error function exp(x^2) erfc(x), overflowing to +inf."""
    if x >= 0.0:
        return erfcx_nonneg(x)
    if x < -26.6:  # exp(x^2) > 1.8e308
        return math.inf
    # erfc(-y) = 2 - erfc(y)  =>  erfcx(-y) = 2 exp(y^2) - erfcx(y)
    return 2.0 * math.exp(x * x) - erfcx_nonneg(-x)
