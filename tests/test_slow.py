"""Long reference cases at the published resolution (``python -m pytest -m slow``)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("dt", [1e-4, 1e-3])
def test_remark6_at_the_published_grid(preset90, dt):
    m = hk.Ferroelectric90.from_preset(preset90)  # 80 x 80
    levels = np.linspace(0.0, 2e6, 257)
    t = dt * np.arange(2001)
    for amp, bias, freq in [(1e6, 1e6, 1.0), (4e5, 1.2e6, 10.0)]:
        u = bias + amp * np.sin(2 * np.pi * freq * t)
        state = m.initial_state("poled")
        for k in range(0, t.size - 1, 250):
            state = m.simulate(t[k : k + 251], u[k : k + 251], initial_state=state).final_state
            assert (np.diff(m.step_outputs(levels, state, dt)[1]) >= 0).all()


@pytest.mark.parametrize("kind", ["ferro180", "ferro90"])
def test_published_grid_table_equals_direct(kind, preset180, preset90):
    p = preset180 if kind == "ferro180" else preset90
    cls = hk.Ferroelectric180 if kind == "ferro180" else hk.Ferroelectric90
    tabled = cls.from_preset(p, dt=1e-4, table="shifted")
    direct = cls(p.material, p.densities, tabled.grid, rates=tabled.rates)
    t = 1e-4 * np.arange(3001)
    u = 2e6 * np.sin(2 * np.pi * 10 * t)
    got = tabled.simulate(t, u)
    ref = direct.simulate(t, got.quantized_inputs[0])
    assert_allclose(got.integrals, ref.integrals, rtol=1e-11, atol=1e-13)


def test_threshold_model_converges_at_fine_grids(preset180):
    rng = np.random.default_rng(5)
    u = 2e6 * np.tanh(np.cumsum(rng.normal(0, 3e5, 300)) / 2e6)
    t = np.arange(u.size, dtype=float)
    fast = hk.SlowInputFerroelectric180(preset180.material, preset180.densities, n_coercive=80)
    ref = fast.simulate(t, u, "depoled").polarization
    grid = hk.GridParams(80, 8192, rule="gauss4", interaction_rule="trapezoid")
    m = hk.Ferroelectric180(
        preset180.material, preset180.densities, grid, rates="athermal", method="slow_input"
    )
    assert np.abs(m.simulate(t, u, "depoled").polarization - ref).max() < 3e-5
