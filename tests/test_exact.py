import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit.exact import (
    benchmark_grid,
    exact_periodic_fraction,
    run_benchmark_study,
    triangle_wave,
)

A, FC, TAU = 10.0, 5.0, 0.05


def test_triangle_wave_matches_eq_2_46():
    t = np.array([0.0, 0.25, 0.5, 0.75, 1.0, 1.25])
    assert_allclose(triangle_wave(t, 10.0, 1.0), [-10, 0, 10, 0, -10, 0], atol=1e-12)


@pytest.mark.parametrize("period", [1.0, 0.1, 0.01])
def test_exact_solution_is_periodic_and_continuous(period):
    ei = np.linspace(-4.9, 4.9, 25)
    t = np.linspace(0.0, period, 20001)
    x = exact_periodic_fraction(t, ei, FC, A, period, TAU)
    assert_allclose(x[:, 0], x[:, -1], atol=1e-12)  # periodic
    jumps = np.abs(np.diff(x, axis=1)).max()
    assert jumps < 2 * (t[1] - t[0]) / TAU  # |dx/dt| <= 1/tau: no jumps
    assert (x >= 0).all() and (x <= 1).all()


def test_exact_solution_matches_fine_step_integration():
    """Integrate from a wrong initial state for many periods with a fine step; the periodic
    attractor must be the closed form (errors O(h))."""
    period = 0.1
    grid = benchmark_grid(41)
    m = hk.Ferroelectric180(hk.Ferro180Material(1.0, 1.0, TAU), None, grid, rates="athermal")
    errors = []
    for h in (1e-5, 5e-6):
        n = int(round(8 * period / h))
        t = np.linspace(0.0, 8 * period, n + 1)
        resp = m.simulate(t, triangle_wave(t, A, period), initial_state=np.full((41, 1), 0.5))
        last = t >= 7 * period
        exact = exact_periodic_fraction(t[last], grid.interaction_nodes, FC, A, period, TAU)
        err = np.abs(resp.integrals[0, last] - grid.interaction_weights @ exact).max()
        errors.append(err)
    assert errors[0] < 5e-4
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=0.15)  # first order in h


def test_cases_outside_the_switching_band():
    t = np.linspace(0, 1, 11)
    x = exact_periodic_fraction(t, [-20.0, 8.0, 20.0], FC, A, 1.0, TAU)
    assert_allclose(x[0], 0.0)
    assert_allclose(x[1:], 1.0)
    static = exact_periodic_fraction(t, [0.0], 12.0, A, 1.0, TAU, static_fraction=0.3)
    assert_allclose(static, 0.3)


@pytest.fixture(scope="module")
def study():
    return run_benchmark_study()


def test_implicit_euler_converges_with_order_one(study):
    orders = study.observed_order("implicit_euler", "mean")
    assert ((orders > 0.85) & (orders < 1.2)).all()


def test_bdf2_is_more_accurate_and_faster_converging_at_first(study):
    ie, bdf = study.mean_error["implicit_euler"], study.mean_error["bdf2"]
    assert (bdf < ie).all()
    # Observed: ~1.5 on the first refinement, then ~0.75-1.4: the athermal rates switch
    # discontinuously inside time steps, which caps any one-step method at first order.
    first = study.observed_order("bdf2", "mean")[:, 0]
    assert (first > 1.3).all()
    assert (
        study.observed_order("bdf2", "mean")[:, 0] > study.observed_order("implicit_euler", "mean")[:, 0]
    ).all()


def test_loop_shrinks_when_the_period_falls_below_tau():
    """Fig. 2.5: the exact periodic response flattens as 2T drops below tau."""
    grid = benchmark_grid(201)
    areas, spans = [], []
    for period in (1.0, 0.1, 0.01, 0.001):
        t = np.linspace(0, period, 4001)
        s = grid.interaction_weights @ exact_periodic_fraction(t, grid.interaction_nodes, FC, A, period, TAU)
        u = triangle_wave(t, A, period)
        areas.append(abs(np.trapezoid(s, u)))
        spans.append(s.max() - s.min())
    assert all(np.diff(areas) < 0) and all(np.diff(spans) < 0)
    assert spans[-1] < 0.05 * spans[0]
