"""Switching-aware BDF2 (method='bdf2_restart') of the 180-degree model."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit import exact as ex


def benchmark_error(method, period, n, n_cycles=3):
    grid = ex.benchmark_grid(201)
    m = hk.Ferroelectric180(hk.Ferro180Material(1.0, 1.0, 0.05), None, grid, rates="athermal", method=method)
    t = np.linspace(0.0, n_cycles * period, n_cycles * n + 1)
    xe = ex.exact_periodic_fraction(t, grid.interaction_nodes, 5.0, 10.0, period, 0.05)
    exact = grid.interaction_weights @ xe
    num = m.simulate(t, ex.triangle_wave(t, 10.0, period), initial_state=xe[:, 0][:, None]).integrals[0]
    return float(np.mean(np.abs(num - exact)[1:] / np.abs(exact[1:])))


def test_second_order_on_the_exact_benchmark():
    """Crossings located inside steps: order ~2 where plain BDF2 falls to 0.6-0.8."""
    e = {m: [benchmark_error(m, 0.1, n) for n in (100, 1000)] for m in ("bdf2", "bdf2_restart")}
    order = np.log10(e["bdf2_restart"][0] / e["bdf2_restart"][1])
    assert order > 1.8
    assert np.log10(e["bdf2"][0] / e["bdf2"][1]) < 1.0
    assert e["bdf2_restart"][1] < 0.05 * e["bdf2"][1]


def test_equals_bdf2_for_a_continuous_rate_law():
    p = hk.load_preset("pzt_180deg_smith2005")
    kw = {"grid": hk.GridParams(8, 8), "rates": "thermal"}
    t = np.linspace(0.0, 0.2, 81)
    e = 1.5e6 * np.sin(2 * np.pi * 10 * t)
    a = hk.Ferroelectric180.from_preset(p, method="bdf2", **kw).simulate(t, e)
    b = hk.Ferroelectric180.from_preset(p, method="bdf2_restart", **kw).simulate(t, e)
    assert_allclose(b.outputs, a.outputs, rtol=1e-13, atol=1e-16)


def test_fractions_stay_in_unit_interval():
    grid = ex.benchmark_grid(41)
    m = hk.Ferroelectric180(hk.Ferro180Material(1.0, 1.0, 0.05), None, grid, rates="athermal",
                            method="bdf2_restart")  # fmt: skip
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.002, 0.004, 400))
    x = m.simulate(t, rng.uniform(-12, 12, 400), "depoled").final_state.fractions
    assert (x >= 0).all() and (x <= 1).all()


def test_needs_simulate():
    p = hk.load_preset("pzt_180deg_smith2005")
    with pytest.raises(hk.ParameterError, match="simulate"):
        hk.Ferroelectric180.from_preset(p, grid=hk.GridParams(8, 8), method="bdf2_restart", dt=1e-3)
    m = hk.Ferroelectric180.from_preset(p, grid=hk.GridParams(8, 8), method="bdf2_restart")
    with pytest.raises(hk.ParameterError, match="simulate"):
        m.step_outputs([0.0, 1e6], m.initial_state("poled"), dt=1e-3)
