"""Independent oracle for the closed loop's moved inverse commits and flushes (issue 27 item 5:
explicit updates commit right after their search, implicit ones at the next update, the
periodic flush of the inverse state folded into the commit by ``_flush_due``).

The claim: the inverse state read by every update is the one of the eager loop, which commits
at the update and flushes the state after every plant step j with j % FLUSH_EVERY == 0. To see
a flush at all, the inverse here is a two-cell 90-degree table (dyadic numbers, so every value
is exact whatever the compiler fuses):

- cell 0 carries the level output: x+ <- v_l / 2, x- <- -v_l / 2 (no memory), so
  sum_diff = v_l and cell 0 adds nothing to sum_total;
- cell 1 is the identity update holding x+ = x- = 2^-520 (< FLUSH = 1e-150) from the start,
  so sum_total = 2^-519 until the first flush sets it to 0, and never changes otherwise;
- cell 2 remembers the committed levels: x+ <- x+/2 + D_l, x- = -x+ (so sum_diff gains 2 x+
  and sum_total nothing): every update's outputs depend on which levels were committed before.

With kc = (0, 1, 0, 0) and mc = (b0, 0, 2^517, 0) the searched output is y_l = v_l + B u_l with
B = b0 + 1/4 before the first flush (plant step j = 16) and B = b0 after it, and
A_l = v_l + 2 (x+/2 + D_l) from cell 2's state, replayed from the applied levels. The eager rule:
an update at step k reads the state after the flushes j <= k, so updates k <= 15 see
b0 + 1/4 and k >= 16 see b0. The oracle checks the applied field of every update against the
brute-force inverse (``test_secant_search_oracles._brute``) of the controller's output with
that B; the controller and plant are not under test (their outputs are read back).
"""

import numpy as np
import pytest

from hemkit._kernels import closedloop as _k
from hemkit._kernels.cells import FLUSH_EVERY

from .test_secant_search_oracles import LEV0, STEP, U_MIN, M, _brute, _same_as

N_FULL = 12
TINY = 2.0**-520
B0 = 0.375
V = 0.5 * np.arange(N_FULL)  # y_l = v_l + B u_l, strictly increasing, exact hits unique


D2 = np.arange(N_FULL) / 64.0  # cell 2's input per level


def _inverse():
    tab = np.zeros((6, 3 * N_FULL))
    tab[4, 0::3] = V / 2  # cell 0: d0, d1 of every level
    tab[5, 0::3] = -V / 2
    tab[0, 1::3] = 1.0  # cell 1: identity (n00 = n11 = 1)
    tab[3, 1::3] = 1.0
    tab[0, 2::3] = 0.5  # cell 2: x+ <- x+/2 + D2_l, x- <- x-/2 - D2_l (x- = -x+: no sum_total)
    tab[3, 2::3] = 0.5
    tab[4, 2::3] = D2
    tab[5, 2::3] = -D2
    offsets = 3 * np.arange(N_FULL, dtype=np.int64)
    xp = np.array([0.0, TINY, 0.0])
    xm = np.array([0.0, TINY, 0.0])
    kc = np.array([0.0, 1.0, 0.0, 0.0])
    mc = np.array([B0, 0.0, 2.0**517, 0.0])
    return (offsets, tab, xp, xm, np.ones(3), kc, mc, U_MIN, STEP, N_FULL, 0, LEV0, M)


def _plant():
    """A one-cell plant of the same kind (its output only drives the controller)."""
    tab = np.zeros((6, N_FULL))
    tab[4] = V / 2
    tab[5] = -V / 2
    kc = np.array([0.0, 1.0, 0.0, 0.0])
    mc = np.array([0.25, 0.0, 0.0, 0.0])
    return (np.arange(N_FULL, dtype=np.int64), tab, np.zeros(1), np.zeros(1), np.ones(1), kc, mc, U_MIN, STEP,
            N_FULL, 0)  # fmt: skip


def _run(every, implicit, delay, warm, n=60):
    t = 0.01 * np.arange(n)
    yd = 3.0 + 1.5 * np.sin(2 * np.pi * t / 6.0)
    dyd = 1.5 * 2 * np.pi / 6.0 * np.cos(2 * np.pi * t / 6.0)
    lti = (np.array([[0.5]]), np.array([0.5]), np.array([1.0]), 0.5, np.zeros(1))
    settings = (every, implicit, delay, False, 1e-12, 0.0, 6, False, lti, 0.0, 0.0, True, warm)
    params = np.zeros(_k.N_PARAMS)
    params[[_k.P_A, _k.P_B, _k.P_LAM, _k.P_K, _k.P_PHI]] = [-1.0, 1.0, 2.0, 0.5, 1.0]
    out = (np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.zeros(n, dtype=np.int64),
           np.zeros(n, dtype=np.uint8), np.zeros(n, dtype=np.int64))  # fmt: skip
    inverse = _inverse()
    controller = (_k.LAW_SIGN, params, np.zeros(4))
    _k.closed_loop90((t, yd, dyd, np.zeros(n)), settings, _plant(), inverse, controller, out)
    return out, inverse


@pytest.mark.parametrize("every", [1, 3, 5])
@pytest.mark.parametrize("coupling", ["explicit", "implicit", "delayed"])
@pytest.mark.parametrize("warm", [_k.WARM_OFF, _k.WARM_SECANT])
def test_every_update_reads_the_eagerly_flushed_inverse_state(every, coupling, warm):
    implicit = coupling != "explicit"
    delay = 1 if coupling == "delayed" else 0
    (y, eps, field, u, s, iters, flags, evals), inverse = _run(every, implicit, delay, warm)
    n = y.size
    sensitive = 0
    x2 = 0.0  # cell 2's x+ after the updates so far, committed eagerly
    for k in range(0, n - 1, every):
        b = B0 + 0.25 if k < FLUSH_EVERY else B0  # the eager loop's state at update k
        a = V + 2.0 * (0.5 * x2 + D2)  # sum_diff at each level: cell 0 plus cell 2 (x+ - x-)
        got = field[k + 1]
        want = _brute(a, b, u[k + 1], True)
        lev = int(np.rint((got - U_MIN) / STEP))
        _same_as((lev, got, want[2], want[3]), want)
        assert bool(flags[k + 1] & _k.F_INFEASIBLE) == bool(want[3] & 1)
        other = _brute(a, B0 + 0.25 if k >= FLUSH_EVERY else B0, u[k + 1], True)
        sensitive += other[1] != want[1]  # the flush changes this update's input
        x2 = 0.5 * x2 + D2[lev]  # the commit of the accepted level
    assert sensitive >= 3  # both before and after the flush the test can fail
    np.testing.assert_array_equal(inverse[2], [V[lev] / 2, 0.0, x2])  # flushed; the last commits'
    np.testing.assert_array_equal(inverse[3], [-V[lev] / 2, 0.0, -x2])
