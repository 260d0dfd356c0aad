"""Feasibility bounds (4.14)-(4.23), re-derived, and the general check via (4.15)."""

import math
import warnings

import numpy as np
import pytest

import hemkit as hk
from hemkit.actuators import RodActuator
from hemkit.controllers import check_reference, sinusoid_feasibility, strain_bounds

from .control_setup import models, reference


@pytest.fixture(scope="module")
def setup(preset90):
    return preset90.material, RodActuator.from_preset(preset90)


def test_seed_bounds_by_hand(setup):
    mat, rod = setup
    # hand computation from the preset numbers
    s_sig = 1.88e-11 * -10.6e6
    eps_max = s_sig - 2.0e-4 + 3.74e-10 * 2e6 + 6.638e-4
    assert eps_max == pytest.approx(1.0125e-3, abs=5e-8)  # the seed's printed eps_max
    rate_rhs = 3.74e-10 * 2e9 + 2 / 7.0e-2 * (3.74e-10 * 2e6 + 6.638e-4)
    assert rate_rhs == pytest.approx(7.8834e-1, rel=1e-4)  # the seed's printed value (dE_max = E_max/1 ms)
    res = sinusoid_feasibility(mat, rod, amplitude=1e-4, frequency=20 * math.pi, offset=3e-4,
                               field_max=2e6, field_rate_max=2e9)  # fmt: skip
    assert res["max_strain (4.17)"].rhs == pytest.approx(eps_max, rel=1e-12)
    assert res["rate (4.23, seed)"].rhs == pytest.approx(rate_rhs, rel=1e-12)
    r = 1e-4 * math.hypot(20 * math.pi, rod.a) / rod.b
    assert res.r == pytest.approx(r, rel=1e-14)
    assert res["max_strain (4.17)"].lhs == pytest.approx(r - rod.a * 3e-4 / rod.b, rel=1e-14)
    assert res.feasible


def test_seed_printed_lhs_is_the_sign_slip(setup):
    """p. 72 prints -1.0120e-4 and 1.2717e-2: A = 2e-4 with +aK/b instead of -aK/b."""
    mat, rod = setup
    res = sinusoid_feasibility(mat, rod, amplitude=2e-4, frequency=20 * math.pi, offset=3e-4,
                               field_max=2e6, field_rate_max=2e9)  # fmt: skip
    assert res.r + rod.a * 3e-4 / rod.b == pytest.approx(-1.0120e-4, rel=2e-3)  # slipped sign
    assert res["max_strain (4.17)"].lhs == pytest.approx(5.06e-4, rel=2e-3)  # correct sign
    assert res["rate (4.23, seed)"].lhs == pytest.approx(1.2717e-2, rel=1e-3)


def test_phase_quadrant_and_failing_case(setup):
    mat, rod = setup
    res = sinusoid_feasibility(mat, rod, amplitude=1e-4, frequency=100.0, offset=3e-4, field_max=2e6,
                               field_rate_max=2e9)  # fmt: skip
    t = np.linspace(0, 0.1, 1001)
    direct = (1e-4 * 100.0 * np.cos(100.0 * t) - rod.a * (1e-4 * np.sin(100.0 * t) + 3e-4)) / rod.b
    np.testing.assert_allclose(res.r * np.sin(100.0 * t + res.phase) + res.offset, direct, rtol=1e-12)
    big = sinusoid_feasibility(mat, rod, amplitude=8e-4, frequency=100.0, offset=3e-4, field_max=2e6,
                               field_rate_max=2e9)  # fmt: skip
    assert not big["max_strain (4.17)"].holds and not big.feasible
    # the rate bound fails for a fast reference
    fast = sinusoid_feasibility(mat, rod, amplitude=1e-5, frequency=2e5, offset=3e-4, field_max=2e6,
                                field_rate_max=2e9)  # fmt: skip
    assert not fast["rate lower (re-derived)"].holds


def test_strain_bounds_are_reached_by_the_model():
    plant, _, rod = models()
    lo, hi = strain_bounds(plant.material, 2e6)
    t = 1e-4 * np.arange(200)
    eps = plant.simulate(t, np.full(t.size, 2e6), "poled").strain
    grid_mass = plant.grid.density_integral
    assert eps.max() <= hi + 1e-15
    assert eps.min() >= lo - 1e-15
    assert grid_mass < 1  # small table grid: the bound is not reached, only respected


def test_check_reference_general():
    plant, _, rod = models(control_every=1)
    t, yd, dyd = reference(plant, rod, n_steps=60)
    ok = check_reference(plant, rod, t, yd, reference_derivative=dyd)
    np.testing.assert_allclose(ok.required_strain, (dyd - rod.a * yd) / rod.b, rtol=1e-14)
    assert ok.n_infeasible == 0 and ok.feasible
    low = check_reference(plant, rod, t, yd - 1e-3)  # below the E = 0 strain: unreachable
    assert low.n_infeasible > 0 and not low.feasible
    with pytest.raises(hk.ParameterError, match="reference has"):
        check_reference(plant, rod, t, yd[:-1])


def test_bad_input(setup):
    mat, rod = setup
    with pytest.raises(hk.ParameterError, match="frequency must be > 0"):
        sinusoid_feasibility(mat, rod, amplitude=1e-4, frequency=0.0, offset=0.0, field_max=2e6,
                             field_rate_max=1e9)  # fmt: skip
    with pytest.raises(hk.ParameterError, match="actuator must be a RodActuator"):
        with warnings.catch_warnings():
            sinusoid_feasibility(mat, None, amplitude=1e-4, frequency=1.0, offset=0.0, field_max=2e6,
                                 field_rate_max=1e9)  # fmt: skip


def test_reachable_range_bounds_random_field_histories():
    """No admissible field history (0 <= E <= E_max) from the poled state goes below the E = 0 hold."""
    from hemkit.controllers import reachable_strain_range

    plant, _, _ = models(control_every=1)
    lo, hi = reachable_strain_range(plant, duration=0.01, field_max=2e6)
    t = 1e-4 * np.arange(101)
    zero = plant.simulate(t, np.zeros(t.size), "poled").strain[1:]
    assert lo == pytest.approx(zero.min(), rel=1e-15)
    full_lo, full_hi = strain_bounds(plant.material, 2e6)
    assert full_lo < lo < hi <= full_hi + 1e-15  # tighter than the all-states bound (4.16)
    rng = np.random.default_rng(7)
    lows, highs = [], []
    for _ in range(12):  # piecewise-constant random fields, random switching times
        e = np.repeat(rng.uniform(0, 2e6, 20), 5)[: t.size - 1]
        eps = plant.simulate(t, np.concatenate([[0.0], e]), "poled").strain[1:]
        lows.append(eps.min())
        highs.append(eps.max())
    assert min(lows) >= lo - 1e-15 and max(highs) <= hi + 1e-15
    assert min(lows) < lo + 0.5 * (hi - lo)  # the histories do explore the range


def test_reachable_bound_declares_the_seed_trough_infeasible(setup):
    """Seed reference (K = 3e-4): eps_req down to 2.02e-4 < eps(E = 0) when poled; K = 4e-4 holds."""
    from hemkit.controllers import reachable_strain_range

    mat, rod = setup
    plant, _, _ = models(control_every=1)
    reach = reachable_strain_range(plant, duration=0.5, field_max=2e6)
    w = 20 * math.pi
    kw = dict(amplitude=1e-4, frequency=w, field_max=2e6, field_rate_max=2e9, reachable=reach)
    seed = sinusoid_feasibility(mat, rod, offset=3e-4, **kw)
    r = 1e-4 * math.hypot(w, rod.a) / rod.b
    need = -rod.a * 3e-4 / rod.b - r  # hand computation of min eps_req, (4.15)
    assert seed["min_strain (reachable)"].lhs == pytest.approx(need, rel=1e-14)
    assert need < reach[0]
    assert not seed["min_strain (reachable)"].holds and not seed.feasible
    assert seed["min_strain"].holds  # the all-states bound misses it
    high = sinusoid_feasibility(mat, rod, offset=4e-4, **kw)
    assert high["min_strain (reachable)"].holds and high.feasible
    # the general check through the inverse agrees on both sides
    t = 1e-4 * np.arange(1000)  # one period: the trough is at 75 ms
    for offset, feasible in ((3e-4, False), (4e-4, True)):
        yd = 1e-4 * np.sin(w * t) + offset
        chk = check_reference(plant, rod, t, yd, reference_derivative=1e-4 * w * np.cos(w * t))
        assert (chk.n_infeasible == 0) is feasible
    with pytest.raises(hk.ParameterError, match="eps_lo <= eps_hi"):
        sinusoid_feasibility(mat, rod, offset=3e-4, **dict(kw, reachable=(1e-3, 1e-4)))
    with pytest.raises(hk.ParameterError, match="duration must be > 0"):
        reachable_strain_range(plant, duration=0.0)
