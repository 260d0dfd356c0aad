import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import integrate

import hemkit as hk
from hemkit.grid import QUADRATURE_RULES


@pytest.mark.parametrize("rule,n,degree", [("gauss4", 8, 7), ("gauss", 6, 11)])
def test_gauss_rules_are_exact_for_polynomials(rule, n, degree):
    x, w = hk.quadrature(rule, n, -1.0, 2.0)
    for p in range(degree + 1):
        exact = (2.0 ** (p + 1) - (-1.0) ** (p + 1)) / (p + 1)
        assert w @ x**p == pytest.approx(exact, rel=1e-13)


def test_trapezoid_is_uniform_and_exact_for_lines():
    x, w = hk.quadrature("trapezoid", 11, -5.0, 5.0)
    assert_allclose(np.diff(x), 1.0)
    assert w @ (3 * x + 2) == pytest.approx(20.0)


def test_gauss4_needs_a_multiple_of_four():
    with pytest.raises(hk.ParameterError, match="multiple of 4"):
        hk.quadrature("gauss4", 10, 0, 1)


def test_unknown_rule_lists_valid_names():
    with pytest.raises(hk.ParameterError) as exc:
        hk.quadrature("simpson", 8, 0, 1)
    for name in QUADRATURE_RULES:
        assert repr(name) in str(exc.value)


def test_mixture_densities_integrate_to_one(preset90):
    d = preset90.densities
    for dens in (d.coercive_density(), d.interaction_density()):
        lo, hi = dens.default_range()
        val, _ = integrate.quad(dens.pdf, lo, hi, limit=200)
        assert val == pytest.approx(1.0, abs=2e-4)  # 4-sigma truncation


def test_mixture_weights_are_normalized():
    d = hk.NormalMixture(2.0, scales=[0.5, 1.0], weights=[1.0, 3.0])
    assert d.weights == (0.25, 0.75)
    x = np.linspace(-3, 3, 7)
    ref = 0.25 * np.exp(-(x**2) / 2) / np.sqrt(2 * np.pi) + 0.75 * np.exp(-(x**2) / 8) / (
        2 * np.sqrt(2 * np.pi)
    )
    assert_allclose(d.pdf(x), ref, rtol=1e-14)


def test_lognormal_median_is_coercive_mean():
    d = hk.LognormalMixture(7.5e5, 0.34)
    val, _ = integrate.quad(d.pdf, 0, 7.5e5)
    assert val == pytest.approx(0.5, rel=1e-8)


def test_grid_reports_density_integral_and_can_renormalize(preset90):
    d = preset90.densities
    coarse = hk.build_grid(d.coercive_density(), d.interaction_density(), 16, 16)
    g = hk.build_grid(d.coercive_density(), d.interaction_density(), 80, 80)
    assert g.weights.shape == (80, 80)
    assert g.weights.sum() == pytest.approx(g.density_integral)
    # the published 80x80 grid resolves the 0.25-sigma mixture components; 16x16 does not
    assert abs(g.density_integral - 1) < 2e-4 < abs(coarse.density_integral - 1)
    gn = hk.build_grid(d.coercive_density(), d.interaction_density(), 80, 80, renormalize=True)
    assert gn.weights.sum() == pytest.approx(1.0, abs=1e-15)
    assert gn.density_integral == g.density_integral and gn.renormalized


def test_grid_default_truncation_follows_the_published_fits(preset90):
    d = preset90.densities
    g = hk.build_grid(d.coercive_density(), d.interaction_density(), 8, 8, rule="trapezoid")
    assert g.coercive_nodes[-1] == pytest.approx(1.2e5 * np.exp(4 * 0.2554))
    assert g.interaction_nodes[0] == pytest.approx(-4 * 2.5e5)
    assert g.interaction_nodes[-1] == pytest.approx(4 * 2.5e5)


def test_per_direction_rules_and_ranges():
    g = hk.build_grid(
        hk.LognormalMixture(1.0, 0.3),
        hk.NormalMixture(1.0),
        8,
        5,
        coercive_rule="gauss4",
        interaction_rule="trapezoid",
        interaction_range=(-2.0, 2.0),
    )
    assert_allclose(g.interaction_nodes, np.linspace(-2, 2, 5))


def test_tabulated_density_reproduces_sampled_normal():
    ref = hk.build_grid(
        hk.LognormalMixture(1.0, 0.3), hk.NormalMixture(1.0), 8, 40, interaction_range=(-5, 5)
    )
    errors = []
    for n in (1001, 2001):
        nodes = np.linspace(-5, 5, n)
        tab = hk.TabulatedDensity(nodes, np.exp(-(nodes**2) / 2) / np.sqrt(2 * np.pi))
        g = hk.build_grid(hk.LognormalMixture(1.0, 0.3), tab, 8, 40)
        rel = np.abs(g.interaction_weights / ref.interaction_weights - 1)
        # linear interpolation: |error| <= h^2/8 max|f''| and f''/f = x^2 - 1 <= 24 on [-5, 5]
        h = nodes[1] - nodes[0]
        assert rel.max() <= h**2 / 8 * 24
        errors.append(rel.max())
    assert errors[1] < errors[0]


def test_tabulated_density_rejects_negative_or_unsorted():
    with pytest.raises(hk.ParameterError, match=r"values\[1\]"):
        hk.TabulatedDensity([0, 1, 2], [1, -1, 0])
    with pytest.raises(hk.ParameterError, match="increasing"):
        hk.TabulatedDensity([0, 2, 1], [1, 1, 1])


def test_grid_arrays_are_read_only_copies():
    cn = np.array([1.0, 2.0])
    g = hk.Grid.from_nodes(cn, [0.5, 0.5], [0.0], [1.0])
    cn[0] = 99.0
    assert g.coercive_nodes[0] == 1.0
    with pytest.raises(ValueError):
        g.weights[0, 0] = 2.0
