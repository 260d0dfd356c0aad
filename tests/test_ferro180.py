import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

import hemkit as hk

from . import naive
from .tolerances import FRACTION_ROUNDING, KERNEL_VS_NAIVE, STEP_VS_SIMULATE

MAT = hk.Ferro180Material(0.3, 1.0308396819793936e7, 0.07, thermal_beta=3.75e-3, activation_gamma=5e-5)
DENS = hk.DensityParams(7.581e5, 0.3386563, 1.2216575e5)
SMALL = hk.GridParams(8, 8)


def model(rates="thermal", method="implicit_euler", dt=None, grid=SMALL, material=MAT):
    return hk.Ferroelectric180(material, DENS, grid, rates=rates, method=method, dt=dt)


def sine(n=40, dt=5e-3, amp=2e6, f=5.0):
    t = dt * np.arange(n)
    return t, amp * np.sin(2 * np.pi * f * t)


@pytest.mark.parametrize("rates", ["thermal", "activation", "athermal"])
@pytest.mark.parametrize("method", ["implicit_euler", "bdf2"])
def test_kernel_matches_naive_double_loop(rates, method):
    m = model(rates, method)
    t, u = sine()
    t[20:] += 0.5 * (t[1] - t[0])  # a variable step exercises the variable-step BDF2
    x0 = m.initial_state("depoled").fractions
    ref, xref = naive.simulate_180(m, t, u, x0, rates, method)
    resp = m.simulate(t, u, initial_state="depoled")
    assert_allclose(resp.integrals[0], ref, **KERNEL_VS_NAIVE)
    assert_allclose(resp.final_state.fractions, xref, **KERNEL_VS_NAIVE)
    P = MAT.remanence_polarization
    assert_allclose(resp.polarization, u / MAT.inverse_susceptibility - P + 2 * P * ref, **KERNEL_VS_NAIVE)


def test_slow_input_rule_matches_naive():
    m = model("athermal", "slow_input")
    t, u = sine(60)
    ref, xref = naive.simulate_180(m, t, u, m.initial_state("depoled").fractions, "athermal", "slow_input")
    resp = m.simulate(t, u, initial_state="depoled")
    assert_allclose(resp.integrals[0], ref, **KERNEL_VS_NAIVE)
    assert set(np.unique(resp.final_state.fractions)) <= {0.0, 0.5, 1.0}


@pytest.mark.parametrize("method", ["implicit_euler", "bdf2", "slow_input"])
def test_step_and_simulate_agree(method):
    rates = "athermal" if method == "slow_input" else "thermal"
    dt = 5e-3
    m = model(rates, method, dt=dt)
    t, u = sine(30, dt)
    resp = m.simulate(t, u, initial_state="poled")
    state = m.initial_state("poled")
    ys = [resp.polarization[0]]
    for v in u[1:]:
        y, state = m.step(v, state)
        ys.append(y)
    assert_allclose(ys, resp.polarization, **STEP_VS_SIMULATE)
    assert_allclose(state.fractions, resp.final_state.fractions, **STEP_VS_SIMULATE)


def test_step_does_not_modify_its_argument():
    m = model(dt=1e-3)
    s0 = m.initial_state("poled")
    before = s0.fractions.copy()
    _, s1 = m.step(-2e6, s0)
    assert_array_equal(s0.fractions, before)
    assert not np.array_equal(s1.fractions, before)


def test_continuing_from_final_state_equals_one_long_run():
    m = model(method="bdf2")
    t, u = sine(40)
    whole = m.simulate(t, u)
    first = m.simulate(t[:21], u[:21])
    second = m.simulate(t[20:], u[20:], initial_state=first.final_state)
    assert_allclose(second.polarization, whole.polarization[20:], rtol=0, atol=1e-15)


def test_initial_states():
    m = model()
    assert_array_equal(m.initial_state("poled").fractions, 1.0)
    assert_array_equal(m.initial_state("poled_negative").fractions, 0.0)
    dep = m.initial_state("depoled").fractions
    ei = m.grid.interaction_nodes
    assert_array_equal(dep[ei > 0, :], 1.0)
    assert_array_equal(dep[ei < 0, :], 0.0)
    # symmetric grid and density: int x+ nu = (density mass)/2, and (2.7)'s -P_R assumes
    # unit mass, so P = -P_R (1 - mass); zero once the grid is renormalized.
    t = np.array([0.0, 1e-3])
    resp = m.simulate(t, [0.0, 0.0], initial_state="depoled")
    mass = m.grid.density_integral
    assert resp.polarization[0] == pytest.approx(-MAT.remanence_polarization * (1 - mass), rel=1e-12)
    mn = model(grid=hk.GridParams(8, 8, renormalize=True))
    assert mn.simulate(t, [0.0, 0.0], "depoled").polarization[0] == pytest.approx(0.0, abs=1e-15)


def test_fast_relaxation_tends_to_the_slow_input_rule():
    t, u = sine(50, dt=1e-2, f=1.0)
    fast = hk.Ferro180Material(0.3, 1.03e7, 1e-12)
    ie = model("athermal", material=fast).simulate(t, u, "depoled")
    slow = model("athermal", "slow_input", material=fast).simulate(t, u, "depoled")
    assert_allclose(ie.integrals, slow.integrals, atol=1e-9)


def test_grid_order_invariance():
    m = model("thermal")
    g = m.grid
    pi = np.random.default_rng(1).permutation(g.shape[0])
    pc = np.random.default_rng(2).permutation(g.shape[1])
    g2 = hk.Grid.from_nodes(
        g.coercive_nodes[pc], g.coercive_weights[pc], g.interaction_nodes[pi], g.interaction_weights[pi]
    )
    m2 = hk.Ferroelectric180(MAT, None, g2, rates="thermal")
    t, u = sine()
    assert_allclose(m2.simulate(t, u).polarization, m.simulate(t, u).polarization, rtol=1e-13, atol=1e-15)


# ---------------------------------------------------------------- hypothesis properties
fields = st.floats(-5e6, 5e6, allow_nan=False)
steps = st.floats(1e-6, 1.0)


@settings(deadline=None, max_examples=40)
@given(
    st.sampled_from(["thermal", "activation", "athermal"]),
    st.lists(st.tuples(fields, steps), min_size=1, max_size=12),
)
def test_fractions_stay_in_unit_interval(rates, seq):
    m = model(rates)
    t = np.concatenate([[0.0], np.cumsum([h for _, h in seq])])
    u = np.concatenate([[0.0], [v for v, _ in seq]])
    x = m.simulate(t, u, "depoled").final_state.fractions
    assert (x >= -FRACTION_ROUNDING).all() and (x <= 1 + FRACTION_ROUNDING).all()


@settings(deadline=None, max_examples=30)
@given(
    st.sampled_from(["thermal", "activation", "athermal"]), st.lists(fields, min_size=1, max_size=8), steps
)
def test_polarization_one_step_ahead_is_nondecreasing_in_field(rates, history, dt):
    m = model(rates)
    t = 1e-2 * np.arange(len(history) + 1)
    state = m.simulate(t, [0.0, *history], "poled").final_state
    candidates = np.linspace(-3e6, 3e6, 41)
    P = m.step_outputs(candidates, state, dt)[0]
    assert (np.diff(P) > 0).all()


@settings(deadline=None, max_examples=40)
@given(
    st.lists(fields, min_size=1, max_size=6),
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
    st.lists(st.floats(0.0, 1.0), min_size=1, max_size=6),
)
def test_return_point_memory_of_the_slow_input_rule(history, top, bottom, inner):
    # After reaching u_c and descending to the turning point u_a, any excursion inside
    # [u_a, u_b] with u_b <= u_c that returns to u_a restores the state exactly.
    m = model("athermal", "slow_input")
    u_c = 3e6 * top
    u_a = u_c - 4e6 * bottom
    u_b = u_a + (u_c - u_a) * max(inner)
    excursion = [u_a + (u_b - u_a) * s for s in inner]
    seq = [0.0, *history, u_c, u_a]
    t = np.arange(len(seq), dtype=float)
    at_a = m.simulate(t, seq, "depoled").final_state
    t2 = np.arange(len(excursion) + 2, dtype=float)
    back = m.simulate(t2, [u_a, *excursion, u_a], initial_state=at_a).final_state
    assert_array_equal(back.fractions, at_a.fractions)
