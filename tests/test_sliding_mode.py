"""Sliding mode laws (4.5)-(4.13), boundary layer, super-twisting, the e_max procedure."""

import numpy as np
import pytest

import hemkit as hk
from hemkit.actuators import RodActuator
from hemkit.controllers import (
    BoundaryLayerController,
    Controller,
    SlidingModeController,
    SuperTwistingController,
    estimate_e_max,
)

ROD = RodActuator(a=-1.137e5, b=1.124e5)


def test_law_is_eq_4_13():
    c = SlidingModeController(ROD, lam=10.0, eta=1e-3, e_max=0.5)
    u0, i0 = c.step(0.0, (3e-4, 0.0), 3e-4)
    assert i0["surface"] == 0.0  # y1 = 0 and y2 = 0: sign(0) = 0
    t, yd, dyd, y = 1e-3, 3.05e-4, 6e-3, 3.1e-4
    u, info = c.step(t, (yd, dyd), y)
    y2 = y - yd
    y1 = t * y2  # backward rectangle from 0
    s = 10.0 * y1 + y2
    want = (dyd - ROD.a * y - 10.0 * y2) / ROD.b - (0.5 + 1e-3) * np.sign(s) / ROD.b
    assert info["surface"] == pytest.approx(s, rel=1e-14)
    assert u == pytest.approx(want, rel=1e-13)
    assert isinstance(c, Controller)


def test_boundary_layer_and_super_twisting():
    bl = BoundaryLayerController(ROD, lam=10.0, eta=1e-3, e_max=0.5, phi=1e-5)
    sm = SlidingModeController(ROD, lam=10.0, eta=1e-3, e_max=0.5)
    for c in (bl, sm):
        c.step(0.0, (3e-4, 0.0), 3e-4)
    # far outside the layer: same as the sign law; inside: proportional
    assert bl.evaluate(1e-3, (3e-4, 0.0), 4e-4)[0] == pytest.approx(sm.evaluate(1e-3, (3e-4, 0.0), 4e-4)[0])
    ub, sb, _ = bl.evaluate(1e-3, (3e-4, 0.0), 3e-4 + 2e-6)
    ueq = (-ROD.a * (3e-4 + 2e-6) - 10.0 * 2e-6) / ROD.b
    assert ub == pytest.approx(ueq - 0.501 * (sb / 1e-5) / ROD.b, rel=1e-12)
    st = SuperTwistingController.from_bound(ROD, lam=10.0, rate_bound=100.0)
    assert (st.alpha, st.beta) == pytest.approx((15.0, 110.0))
    st.step(0.0, (3e-4, 0.0), 3e-4)
    u1, i1 = st.step(1e-3, (3e-4, 0.0), 3.01e-4)
    v = -1e-3 * 110.0  # v integrates -beta sign(s)
    s = i1["surface"]
    want = (-ROD.a * 3.01e-4 - 10.0 * 1e-6) / ROD.b + (-15.0 * np.sqrt(s) + v) / ROD.b
    assert u1 == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("cls", ["sign", "layer", "twist"])
def test_reset_reproduces(cls, rng):
    c = {
        "sign": SlidingModeController(ROD, lam=10.0, eta=1e-3, e_max=0.5),
        "layer": BoundaryLayerController(ROD, lam=10.0, eta=1e-3, e_max=0.5, phi=1e-6),
        "twist": SuperTwistingController(ROD, lam=10.0, alpha=1.0, beta=10.0),
    }[cls]
    ys = 3e-4 + 1e-5 * rng.standard_normal(20)

    def run():
        return [c.step(1e-3 * k, (3e-4, 1e-3), y)[0] for k, y in enumerate(ys)]

    initial = c.snapshot()
    first = run()
    assert not np.array_equal(c.snapshot(), initial)  # the run committed its integrals
    c.reset()
    np.testing.assert_array_equal(c.snapshot(), initial)
    assert run() == first


def test_evaluate_does_not_commit():
    c = SlidingModeController(ROD, lam=10.0, eta=1e-3, e_max=0.5)
    c.step(0.0, (3e-4, 0.0), 3e-4)
    snap = c.snapshot()
    c.evaluate(1e-3, (3e-4, 0.0), 3.2e-4)
    np.testing.assert_array_equal(c.snapshot(), snap)


def test_bad_parameters():
    with pytest.raises(hk.ParameterError, match="lam"):
        SlidingModeController(ROD, lam=0.0, eta=1e-3, e_max=0.5)
    with pytest.raises(hk.ParameterError, match="lam"):
        SlidingModeController(ROD, lam=-1.0, eta=1e-3, e_max=0.5)
    with pytest.raises(hk.ParameterError, match="e_max"):  # K = eta + e_max < 0
        SlidingModeController(ROD, lam=10.0, eta=1e-3, e_max=-0.5)
    with pytest.raises(hk.ParameterError, match="eta"):
        SlidingModeController(ROD, lam=10.0, eta=0.0, e_max=0.5)
    with pytest.raises(hk.ParameterError, match="phi"):
        BoundaryLayerController(ROD, lam=10.0, eta=1e-3, e_max=0.5, phi=0.0)
    with pytest.raises(hk.ParameterError, match="actuator"):
        SlidingModeController(None, lam=10.0, eta=1e-3, e_max=0.5)
    c = SlidingModeController(ROD, lam=10.0, eta=1e-3, e_max=0.5)
    with pytest.raises(hk.ParameterError, match="reference"):
        c.step(0.0, 3e-4, 3e-4)
    with pytest.raises(hk.ParameterError, match="measurement must be finite"):
        c.step(0.0, (3e-4, 0.0), float("nan"))


class _FakeResponse:
    def __init__(self, be):
        self.max_abs_be = be


def test_e_max_procedure():
    # measured max|b e| = 0.3 + 0.5 e_max: from below, e <- measured only approaches 0.6 and the
    # bound never holds exactly; a safety factor 1.1 ends with a bound that holds
    res = estimate_e_max(lambda e: _FakeResponse(0.3 + 0.5 * e), initial=0.01, max_runs=40)
    assert not res.converged and res.e_max == pytest.approx(0.6, rel=1e-6)
    res = estimate_e_max(lambda e: _FakeResponse(0.3 + 0.5 * e), initial=0.01, safety=1.1, max_runs=40)
    assert res.converged and res.history[0] == (0.01, 0.305)
    assert res.history[-1][1] <= res.e_max < 0.34 / 0.45
    # measured grows with the bound (e + 0.02): never holds, reported as not converged
    bad = estimate_e_max(lambda e: _FakeResponse(e + 0.02), initial=0.01, max_runs=5)
    assert not bad.converged and len(bad.history) == 5
    with pytest.raises(hk.ParameterError, match="safety"):
        estimate_e_max(lambda e: _FakeResponse(e), initial=0.01, safety=0.5)
