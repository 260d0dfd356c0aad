"""The 90-degree cell building blocks of ``_kernels/cells.py`` against hand-written oracles.

The forward kernels apply N = M^-1 (``ie90_solve``); the Chapter 6 adjoint solves
M X_new = X + h B on the right-hand side (``ie90_step``). Both rest on ``ie90_matrix``.
"""

import math

import numpy as np
from numpy.testing import assert_allclose

from hemkit._kernels import adjoint as _adj
from hemkit._kernels import cells as _c
from hemkit._kernels.rates import ACTIVATION

from .tolerances import CLOSED_FORM

# four distinct rates [1/s] and a step [s] with h p ~ 1, so every entry of M matters
P9P, PP9, PM9, P9M = 3.0e2, 7.0e1, 1.3e2, 4.1e2
H = 4e-3


def _implicit_euler_oracle(xp, xm, p9p, pp9, pm9, p9m, h):
    """x_new = x + h f(x_new) with the rate equations (2.22) written out, x90 = 1 - x+ - x-."""
    # dx+/dt = -p+90 x+ + p90+ x90,  dx-/dt = -p-90 x- + p90- x90
    a = np.array([[-pp9 - p9p, -p9p], [-p9m, -pm9 - p9m]])
    b = np.array([p9p, p9m])
    return np.linalg.solve(np.eye(2) - h * a, np.array([xp, xm]) + h * b)


def test_ie90_step_is_the_implicit_euler_solve_of_the_rate_equations():
    for xp, xm in ((0.62, 0.21), (0.0, 1.0), (0.3, 0.0)):
        got = _c.ie90_step(xp, xm, P9P, PP9, PM9, P9M, H)
        assert_allclose(got, _implicit_euler_oracle(xp, xm, P9P, PP9, PM9, P9M, H), **CLOSED_FORM)


def test_ie90_step_equals_the_forward_kernels_n_x_plus_d():
    n00, n01, n10, n11, d0, d1 = _c.ie90_solve(P9P, PP9, PM9, P9M, H)
    xp, xm = 0.62, 0.21
    got = _c.ie90_step(xp, xm, P9P, PP9, PM9, P9M, H)
    assert_allclose(got, (n00 * xp + n01 * xm + d0, n10 * xp + n11 * xm + d1), **CLOSED_FORM)
    # and a different rate order gives a different step (the test sees every argument)
    other = _c.ie90_step(xp, xm, PP9, P9P, PM9, P9M, H)
    assert abs(other[0] - got[0]) > 1e-3


def test_ie90_rates_use_the_printed_driving_forces():
    # activation law (2.30): c1 above fc, c1 exp(-c2 fc/4 (1 - f/fc)^2) on |f| <= fc
    qe, e_stress, fc, c1, c2 = 4.0e5, 1.5e5, 1.0e6, 2.0e3, 2.0e-5

    def law(f):
        return c1 if f >= fc else c1 * math.exp(-0.25 * c2 * fc * (1.0 - f / fc) ** 2)

    # f_{+90} = -qe - e_stress, f_{90+} = qe + e_stress, f_{-90} = qe - e_stress, f_{90-} = -qe + e_stress
    want = (law(qe + e_stress), law(-qe - e_stress), law(qe - e_stress), law(-qe + e_stress))
    assert_allclose(_c.ie90_rates(ACTIVATION, qe, e_stress, fc, c1, c2), want, **CLOSED_FORM)


def test_adjoint_forward_pass_flushes_decaying_fractions_instead_of_going_subnormal():
    # one cell, field far above fc: x- -> 90 at c1 = 1e5 /s with h = 0.01 s, x- shrinks ~1e3x per
    # step and would be subnormal (< 2.2e-308) by step ~103 of 200 without the periodic flush
    n = 200
    inputs = np.full(n, 1e7)
    xp0, xm0 = np.zeros(1), np.ones(1)
    ei, fc, w = np.zeros(1), np.array([1e6]), np.ones(1)
    params = np.array([1.0, 1e5, 1e-3])  # c2 fc = 1000: the reverse rates c1 exp(-c2 fc) are 0
    xp_traj, xm_traj, work = np.empty(n), np.empty(n), np.empty((8, n))
    grad_u = np.zeros(n)
    _adj.hem90_adjoint(0.01, inputs, xp0, xm0, ei, fc, w, params, 0.0, np.zeros(n), np.zeros(n), grad_u,
                       xp_traj, xm_traj, work)  # fmt: skip
    tiny = np.abs(xm_traj)
    assert tiny[40] > 1e-150  # still decaying (not flushed early) ...
    assert (tiny[100:] == 0.0).all()  # ... flushed to 0 long before the subnormal range
    assert not ((tiny > 0.0) & (tiny < 2.3e-308)).any()
    # the forward sums see the same trajectory: sum_diff = x+ - x-, sum_total = x+ + x-
    sd, st = np.empty(n), np.empty(n)
    _adj.hem90_sums(0.01, inputs, xp0, xm0, ei, fc, w, params, 0.0, sd, st)
    assert_allclose(sd, xp_traj - xm_traj, rtol=0.0, atol=0.0)
    assert_allclose(st, xp_traj + xm_traj, rtol=0.0, atol=0.0)
