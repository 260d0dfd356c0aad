import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk


@pytest.fixture(scope="module")
def signal():
    """A random walk through the field range: many nested minor loops, repeated samples."""
    rng = np.random.default_rng(0)
    steps = rng.normal(0, 3e5, 400)
    steps[::7] = 0.0  # repeated samples (the seed's printed rule fails on these)
    u = 2e6 * np.tanh(np.cumsum(steps) / 2e6)
    return np.arange(u.size, dtype=float), u


def test_matches_the_grid_rule_under_refinement(preset180, signal):
    t, u = signal
    fast = hk.SlowInputFerroelectric180(preset180.material, preset180.densities, n_coercive=40)
    ref = fast.simulate(t, u, "depoled").polarization
    errors = []
    for ni in (16, 64, 256, 1024):
        grid = hk.GridParams(40, ni, rule="gauss4", interaction_rule="trapezoid")
        m = hk.Ferroelectric180(
            preset180.material, preset180.densities, grid, rates="athermal", method="slow_input"
        )
        errors.append(np.abs(m.simulate(t, u, "depoled").polarization - ref).max())
    # the E_I integrand is a step function: first-order convergence of the grid rule
    assert all(e1 / e2 > 2.5 for e1, e2 in zip(errors[:-1], errors[1:], strict=True))
    assert errors[-1] < 3e-4


def test_tabulated_and_erfc_integrals_agree(preset180, signal):
    t, u = signal
    a = hk.SlowInputFerroelectric180(preset180.material, preset180.densities, n_coercive=24)
    b = hk.SlowInputFerroelectric180(
        preset180.material, preset180.densities, n_coercive=24, interaction_integral="tabulated"
    )
    assert_allclose(a.simulate(t, u).polarization, b.simulate(t, u).polarization, atol=1e-8)


def test_tabulated_general_density(preset180, signal):
    t, u = signal
    nodes = np.linspace(-6e5, 6e5, 4001)
    sd = preset180.densities.interaction_std
    tab = hk.TabulatedDensity(nodes, np.exp(-0.5 * (nodes / sd) ** 2) / (sd * np.sqrt(2 * np.pi)))
    a = hk.SlowInputFerroelectric180(
        preset180.material, preset180.densities, n_coercive=24, interaction_range=(-6e5, 6e5)
    )
    b = hk.SlowInputFerroelectric180(
        preset180.material,
        preset180.densities,
        n_coercive=24,
        interaction_density=tab,
        interaction_integral="tabulated",
        interaction_range=(-6e5, 6e5),
    )
    assert_allclose(a.simulate(t, u).polarization, b.simulate(t, u).polarization, atol=1e-6)


def _seed_rule(f1, fc, u1, u2):
    """Eqs. (2.44)-(2.45) as printed, with f(t1, 0) = -u1 (the threshold of an F_c = 0 cell)."""
    du = u2 - u1
    line = -u1 - du + np.sign(du) * fc
    return np.where(np.sign(line - f1) != np.sign(du), line, f1)


def test_threshold_update_equals_the_seed_rule_except_for_repeated_samples():
    """hemkit's compiled update (model.step) against (2.44)-(2.45) as printed."""
    rng = np.random.default_rng(3)
    m = hk.SlowInputFerroelectric180(
        hk.Ferro180Material(0.3, 1e7, 0.07), hk.DensityParams(7e5, 0.3, 1.2e5), n_coercive=48
    )
    fc = m.coercive_nodes
    state = hk.ThresholdState(rng.normal(0, 5e5, fc.size))
    u_prev = 0.0
    _, state = m.step(u_prev, state)  # a state reachable at u_prev
    for u in (1e6, -3e5, -1e6, 4e5):
        f1 = state.thresholds.copy()
        _, state = m.step(u, state)
        assert_allclose(state.thresholds, _seed_rule(f1, fc, u_prev, u), rtol=1e-15, atol=1e-9)
        u_prev = u
    # a repeated sample leaves a reachable state unchanged; the printed rule resets every
    # threshold to -u (errata E11)
    f1 = state.thresholds.copy()
    _, again = m.step(u_prev, state)
    np.testing.assert_array_equal(again.thresholds, f1)
    assert not np.allclose(_seed_rule(f1, fc, u_prev, u_prev), f1)


def test_named_states_and_errors(preset180):
    m = hk.SlowInputFerroelectric180(preset180.material, preset180.densities, n_coercive=8)
    t = np.array([0.0, 1.0])
    P = preset180.material.remanence_polarization
    mass = m.coercive_weights.sum() * m.interaction_mass
    assert m.simulate(t, [0.0, 0.0], "poled").polarization[0] == pytest.approx(-P + 2 * P * mass)
    assert m.simulate(t, [0.0, 0.0], "poled_negative").polarization[0] == pytest.approx(-P)
    with pytest.raises(hk.ParameterError, match="shape"):
        m.initial_state(np.zeros(3))
    with pytest.raises(hk.ParameterError, match=r"inputs\[1\]"):
        m.simulate(t, [0.0, np.nan])
    with pytest.raises(hk.ParameterError, match="'erfc', 'tabulated'"):
        hk.SlowInputFerroelectric180(preset180.material, preset180.densities, interaction_integral="quad")
