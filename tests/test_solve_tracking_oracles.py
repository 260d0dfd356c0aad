"""Optimal tracking on a linear plant: closed-form optimum and cost terms by hand (issue 22).

With a relaxation time of 1e100 s no dipole switches (every rate is <= 1e-100 1/s, the
fractions stay x+ = 1 to the last bit), so the 90-degree strain (2.27) is the poled one,
eps = s_E sigma_0 + d E + eps_R^+, affine in the field, and the rod (6.11)
dy/dt = a y + b eps with a, b from (4.3) stepped by implicit Euler,
y_n = (y_{n-1} + dt b eps_n) / (1 - dt a), is a linear system: y = G u + g. Everything here is
built from those equations (not from hemkit's kernels): the field of the piecewise-constant
parameterisation (piece k on (t_k, t_{k+1}], t = 0 in piece 0), the tracking norm
||v||^2 = w_t dt sum_{n>=1} v_n^2 + w_f v_N^2, the effort w_e sqrt(dt sum_{n>=1} (u_n/1e6)^2),
the collocation statistics (6.20)-(6.23) on the 3-point Gauss-Hermite rule (nodes 0, +-sqrt 3,
weights 2/3, 1/6, 1/6). The minimiser of the tracking norm alone is a weighted linear
least-squares problem (closed form; BVLS with field bounds; a 1-D problem on the boundary
line when a rate bound is active). The damping makes |a| dt ~ 1 (the rod's memory matters),
y_D(0) != y(0), the final weight is not zero and c1 != 1.
"""

import math

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from hemkit.controllers.optimal import ControlParameterization, TrackingProblem, solve_tracking
from hemkit.params import GridParams
from hemkit.plants.rod_strain import RodStrainPlant
from hemkit.uq import Normal

N_PIECES, STEPS, DT = 4, 3, 0.05
HORIZON = N_PIECES * STEPS * DT
NT = N_PIECES * STEPS + 1
TIMES = DT * np.arange(NT)
REF = 3.0e-4 + 1.2e-4 * np.sin(2 * np.pi * TIMES / HORIZON + 0.4)  # y_D(0) != y(0) = 0


@pytest.fixture(scope="module")
def plant():
    base = RodStrainPlant.from_preset(grid=GridParams(4, 4))
    return base.replace(relaxation_time=1e100, damping=1.1e7)


def control():
    return ControlParameterization(HORIZON, N_PIECES, DT)


def phi():
    m = np.zeros((NT, N_PIECES))
    m[0, 0] = 1.0
    for n in range(1, NT):
        m[n, (n - 1) // STEPS] = 1.0
    return m


def linear_rod(plant, damping=None):
    """(G, g): rod strain y = G u + g for field samples u [V/m] (no switching)."""
    mat, act = plant.material, plant.actuator
    d = mat.piezoelectric_constant
    c = act.damping if damping is None else damping
    s = mat.elastic_compliance
    den = s * act.length * c
    a, b = -(act.area + s * act.length * act.stiffness) / den, act.area / den
    assert 0.3 < -a * DT < 3.0  # the rod's memory spans a few steps

    def run(u, d0):
        eps = s * mat.prestress + d * u + mat.remanence_strain_180 if d0 else d * u
        y = np.zeros(NT)
        for n in range(1, NT):
            y[n] = (y[n - 1] + DT * b * eps[n]) / (1.0 - DT * a)
        return y

    g = run(np.zeros(NT), True)
    G = np.column_stack([run(e, False) for e in np.eye(NT)])
    return G, g


def weights(wt=1.0, wf=0.0):
    w = np.full(NT, wt * DT)
    w[0] = 0.0
    w[-1] += wf
    return w


def norm(v, w):
    return math.sqrt(float(np.sum(w * v * v)))


def effort(u, we):
    us = u / 1e6
    return we * math.sqrt(DT * float(np.sum(us[1:] ** 2)))


P_TEST = np.array([0.4e6, -0.3e6, 0.9e6, -0.5e6])


def fd_gradient(fun, p, step=1e3):
    return np.array([(fun(p + step * e) - fun(p - step * e)) / (2 * step) for e in np.eye(p.size)])


def test_deterministic_cost_and_gradient_by_hand(plant):
    wt, wf, we = 0.7, 0.3, 3e-4  # effort and tracking terms of the same size
    prob = TrackingProblem(plant, control(), REF, tracking_weight=wt, final_weight=wf, effort_weight=we)
    G, g = linear_rod(plant)
    w = weights(wt, wf)

    def cost(p):
        u = phi() @ p
        return norm(G @ u + g - REF, w) + effort(u, we)

    r = prob.evaluate(P_TEST)
    assert prob.control.field(P_TEST) == pytest.approx(phi() @ P_TEST, rel=1e-15)
    assert r.value == pytest.approx(cost(P_TEST), rel=1e-9)
    assert r.norm_mean == pytest.approx(norm(G @ phi() @ P_TEST + g - REF, w), rel=1e-9)
    assert r.gradient == pytest.approx(fd_gradient(cost, P_TEST), rel=1e-6)
    # every term matters: dropping the effort, the final weight or the t = 0 sample changes J
    u = phi() @ P_TEST
    e = G @ u + g - REF
    for other in (norm(e, w), norm(e, weights(wt, 0.0)) + effort(u, we),
                  math.sqrt(norm(e, w) ** 2 + wt * DT * e[0] ** 2) + effort(u, we)):  # fmt: skip
        assert abs(other - r.value) > 1e-3 * r.value


def hermite3(mean, std):
    return mean + std * np.array([-math.sqrt(3.0), 0.0, math.sqrt(3.0)]), np.array([1, 4, 1]) / 6.0


@pytest.mark.parametrize("objective", ["avg", "var", "std"])
def test_collocation_statistics_and_gradient_by_hand(plant, objective):
    # the damping enters the rod nonlinearly, so a symmetric rule's plain average is not (6.20)
    c0 = plant.actuator.damping
    c1, c2 = 0.6, {"avg": 10.0, "var": 4.0e4, "std": 3.0}[objective]
    prob = TrackingProblem(plant, control(), REF, uncertain={"damping": Normal(c0, 0.25 * c0)},
                           objective=objective, c1=c1, c2=c2, order=3, final_weight=0.4)  # fmt: skip
    nodes, wq = hermite3(c0, 0.25 * c0)
    rods = [linear_rod(plant, c) for c in nodes]
    w = weights(1.0, 0.4)

    def stats(p):
        u = phi() @ p
        err = np.array([G @ u + g - REF for G, g in rods])
        avg = wq @ err
        var = wq @ (err - avg) ** 2
        return avg, var

    def cost(p):
        avg, var = stats(p)
        if objective == "avg":
            return norm(avg, w)
        if objective == "var":
            return c1 * norm(avg, w) + c2 * norm(var, w)
        return c1 * norm(avg, w) + c2 * norm(np.sqrt(var), w)

    r = prob.evaluate(P_TEST)
    avg, var = stats(P_TEST)
    assert r.mean_error == pytest.approx(avg, rel=1e-9, abs=1e-16)
    assert r.variance_error == pytest.approx(var, rel=1e-8, abs=1e-22)
    assert r.value == pytest.approx(cost(P_TEST), rel=1e-9)
    assert r.gradient == pytest.approx(fd_gradient(cost, P_TEST), rel=1e-5)
    # the rule's weights are not equal, and the spread term is not negligible
    plain = np.mean([G @ phi() @ P_TEST + g - REF for G, g in rods], axis=0)
    assert norm(plain - avg, w) > 1e-3 * norm(avg, w)
    if objective != "avg":
        assert cost(P_TEST) - c1 * norm(avg, w) > 0.05 * cost(P_TEST)


def weighted_lstsq(plant, wt, wf, lower=-np.inf, upper=np.inf):
    G, g = linear_rod(plant)
    sw = np.sqrt(weights(wt, wf))
    a = sw[:, None] * (G @ phi())
    return lsq_linear(a, sw * (REF - g), bounds=(lower, upper), method="bvls", tol=1e-15).x


def test_solve_tracking_reaches_the_closed_form_optimum(plant):
    prob = TrackingProblem(plant, control(), REF, tracking_weight=0.7, final_weight=0.3,
                           field_bounds=(-5e6, 5e6))  # fmt: skip
    best = np.linalg.lstsq(np.sqrt(weights(0.7, 0.3))[:, None] * (linear_rod(plant)[0] @ phi()),
                           np.sqrt(weights(0.7, 0.3)) * (REF - linear_rod(plant)[1]), rcond=None)[0]
    assert best == pytest.approx(weighted_lstsq(plant, 0.7, 0.3), rel=1e-9)
    assert np.all(np.abs(best) < 4e6)  # interior: the bounds are not active
    res = solve_tracking(prob)
    assert res.params == pytest.approx(best, abs=1e-4 * np.max(np.abs(best)))
    jbest = prob.evaluate(best, gradient=False).value
    assert jbest > 0  # the reference is not reachable: a genuine compromise
    assert res.value == pytest.approx(jbest, rel=1e-7)
    assert res.initial_value == pytest.approx(prob.evaluate(np.zeros(N_PIECES)).value, rel=1e-12)


def test_solve_tracking_with_active_field_bounds_is_the_bounded_least_squares(plant):
    free = weighted_lstsq(plant, 1.0, 0.0)
    lo, hi = -1e6, float(np.sort(free)[-2])  # the largest parameter cannot reach its optimum
    assert free.max() > hi
    want = weighted_lstsq(plant, 1.0, 0.0, lo, hi)
    assert np.max(np.abs(want - np.clip(free, lo, hi))) > 1e-2 * hi  # clipping is not the optimum
    prob = TrackingProblem(plant, control(), REF, field_bounds=(lo, hi))
    res = solve_tracking(prob, start=np.full(N_PIECES, 0.5 * (lo + hi)))
    assert res.params == pytest.approx(want, abs=1e-4 * hi)


def test_rate_bound_on_two_pieces_puts_the_optimum_on_the_bound_line(plant):
    """Both sides: a bound above the free optimum's rate leaves it; one below moves it."""
    global N_PIECES, STEPS, HORIZON, NT, TIMES, REF
    saved = N_PIECES, STEPS, HORIZON, NT, TIMES, REF
    N_PIECES, STEPS = 2, 4
    HORIZON = N_PIECES * STEPS * DT
    NT = N_PIECES * STEPS + 1
    TIMES = DT * np.arange(NT)
    REF = 4.0e-4 - 2.5e-4 * TIMES / HORIZON  # falling: the free optimum's field falls
    try:
        piece = HORIZON / N_PIECES
        free = weighted_lstsq(plant, 1.0, 0.0)
        rate = (free[1] - free[0]) / piece
        assert rate < 0
        loose = TrackingProblem(plant, control(), REF, rate_bound=1.05 * abs(rate),
                                field_bounds=(-5e6, 5e6))  # fmt: skip
        got = solve_tracking(loose, start=np.zeros(2)).params
        assert got == pytest.approx(free, abs=1e-4 * abs(free).max())
        rb = 0.5 * abs(rate)
        G, g = linear_rod(plant)
        sw = np.sqrt(weights())
        a = sw[:, None] * (G @ phi())
        # on the line p1 = p0 - rb * piece: one unknown p0, a closed-form least squares
        col = a @ np.array([1.0, 1.0])
        rhs = sw * (REF - g) + rb * piece * a[:, 1]
        p0 = float(col @ rhs / (col @ col))
        want = np.array([p0, p0 - rb * piece])
        tight = TrackingProblem(plant, control(), REF, rate_bound=rb, field_bounds=(-5e6, 5e6))
        got = solve_tracking(tight, start=np.zeros(2)).params
        assert got == pytest.approx(want, abs=1e-4 * abs(want).max())
    finally:
        N_PIECES, STEPS, HORIZON, NT, TIMES, REF = saved
