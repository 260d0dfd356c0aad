import math
import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hemkit.exceptions import HemkitWarning, ParameterError
from hemkit.uq import (
    Normal,
    Uniform,
    as_distribution,
    fit_polynomial_chaos,
    gauss_hermite,
    gauss_legendre,
    genz_keister,
    map_tasks,
    monte_carlo,
    orthonormal_polynomials,
    quadrature_moments,
    smolyak_grid,
    tensor_grid,
)
from hemkit.uq.quadrature import GENZ_KEISTER_DEGREE

from .tolerances import QUADRATURE_EXACT


def normal_moment(k):
    """E Z^k for Z ~ N(0, 1): (k-1)!! for even k, 0 for odd k."""
    return 0.0 if k % 2 else float(math.prod(range(k - 1, 0, -2)))


def scale(k):
    """Magnitude of E |Z|^k-sized sums: the absolute rounding scale of odd moments."""
    return max(1.0, normal_moment(k + k % 2))


def uniform_moment(k):
    return 0.0 if k % 2 else 1.0 / (k + 1)


@pytest.mark.parametrize("n", [1, 2, 4, 7])
def test_gauss_hermite_exact_to_degree_2n_minus_1(n):
    r = gauss_hermite(n)
    z = r.nodes[0]
    for k in range(2 * n):
        assert_allclose(r.expect(z**k), normal_moment(k), rtol=1e-12, atol=1e-13 * scale(k))
    assert abs(r.expect(z ** (2 * n)) - normal_moment(2 * n)) > 1e-6  # not exact beyond


def test_gauss_hermite_four_points_match_chaospy():
    import chaospy  # test oracle only (in the test extra); the production path never imports it

    nodes, weights = chaospy.generate_quadrature(3, chaospy.Normal(0, 1), rule="gaussian")
    r = gauss_hermite(4)
    assert_allclose(r.nodes[0], np.sort(nodes[0]), rtol=1e-12)
    assert_allclose(r.weights, weights[np.argsort(nodes[0])], rtol=1e-12)


@pytest.mark.parametrize("n", [1, 3, 5])
def test_gauss_legendre_uniform_moments(n):
    r = gauss_legendre(n)
    for k in range(2 * n):
        assert_allclose(r.expect(r.nodes[0] ** k), uniform_moment(k), **QUADRATURE_EXACT)


@pytest.mark.parametrize("level", [1, 2, 3, 4])
def test_genz_keister_exactness_and_nesting(level):
    r = genz_keister(level)
    deg = GENZ_KEISTER_DEGREE[level]
    for k in range(deg + 1):
        assert_allclose(r.expect(r.nodes[0] ** k), normal_moment(k), rtol=1e-11, atol=1e-13 * scale(k))
    assert abs(r.expect(r.nodes[0] ** (deg + 1)) - normal_moment(deg + 1)) > 1e-6
    if level > 1:  # nested: the previous level's nodes are a subset
        prev = genz_keister(level - 1).nodes[0]
        assert all(np.isclose(r.nodes[0], p).any() for p in prev)


def test_tensor_grid_integrates_products():
    r = tensor_grid([gauss_hermite(3), gauss_legendre(2)])
    assert r.n_nodes == 6 and r.n_dims == 2
    z1, z2 = r.nodes
    assert_allclose(r.expect(z1**4 * z2**2), 3.0 / 3.0, **QUADRATURE_EXACT)
    assert_allclose(r.weights.sum(), 1.0, **QUADRATURE_EXACT)


def test_smolyak_exact_on_total_degree_and_flags_negative_weights():
    with pytest.warns(HemkitWarning, match="negative weights"):
        r = smolyak_grid(["gauss_hermite", "gauss_hermite"], 3)
    assert r.has_negative_weights and r.negative_weight_sum < 0
    z1, z2 = r.nodes
    # a level-3 Gauss Smolyak grid integrates total degree <= 5 exactly
    for a, b in [(2, 2), (4, 0), (0, 4), (2, 0), (1, 3), (5, 0)]:
        assert_allclose(r.expect(z1**a * z2**b), normal_moment(a) * normal_moment(b), **QUADRATURE_EXACT)
    assert r.n_nodes < gauss_hermite(3).n_nodes ** 2 + 5
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not smolyak_grid(["gauss_hermite"] * 2, 1).has_negative_weights


def test_nested_smolyak_reuses_nodes():
    a = smolyak_grid(["genz_keister"] * 2, 2, warn=False)
    b = smolyak_grid(["genz_keister"] * 2, 3, warn=False)
    for q in range(a.n_nodes):
        assert np.isclose(b.nodes, a.nodes[:, [q]]).all(axis=0).any()


def test_orthonormal_polynomials():
    r = gauss_hermite(8)
    p = orthonormal_polynomials("hermite", 5, r.nodes[0])
    assert_allclose((p * r.weights) @ p.T, np.eye(6), atol=1e-12)
    r = gauss_legendre(8)
    p = orthonormal_polynomials("legendre", 5, r.nodes[0])
    assert_allclose((p * r.weights) @ p.T, np.eye(6), atol=1e-12)


def test_moments_of_affine_gaussian_and_the_seed_formula():
    mu, sigma = 0.07, 0.007
    r = gauss_hermite(4)
    y = Normal(mu, sigma).from_standard(r.nodes[0])
    mean, var = quadrature_moments(r, y)
    assert_allclose([mean, var], [mu, sigma**2], rtol=1e-12)
    pce = fit_polynomial_chaos(r, y, ["hermite"], 3)
    assert_allclose(pce.coefficients, [mu, sigma, 0.0, 0.0], atol=1e-14)
    assert_allclose(pce.variance, sigma**2, rtol=1e-12)
    # seed (6.33): sum H1 Y w + sum H2 Y w (unnormalised He) = sigma, not sigma^2
    z, w = r.nodes[0], r.weights
    seed = np.sum(z * y * w) + np.sum((z**2 - 1) * y * w)
    assert_allclose(seed, sigma, rtol=1e-12)
    assert not np.isclose(seed, sigma**2)


def test_pce_of_cubic_is_exact_with_four_points():
    r = gauss_hermite(4)
    z = r.nodes[0]
    f = 1.0 + 2.0 * z + 0.5 * z**3
    mean, var = quadrature_moments(r, f)
    # E f = 1; var = E (2z + 0.5 z^3)^2 = 4 + 2*3 + 0.25*15
    assert_allclose([mean, var], [1.0, 4 + 6 + 3.75], rtol=1e-12)
    pce = fit_polynomial_chaos(r, f, ["hermite"], 3)
    assert_allclose(pce.variance, var, rtol=1e-12)


def test_sobol_indices_of_a_known_function():
    r = tensor_grid([gauss_hermite(3), gauss_legendre(3)])
    z1, z2 = r.nodes
    a, b, c = 2.0, 1.0, 0.5  # f = a Z1 + b sqrt(3) Z2 + c sqrt(3) Z1 Z2 (orthonormal terms)
    f = a * z1 + b * math.sqrt(3) * z2 + c * math.sqrt(3) * z1 * z2
    pce = fit_polynomial_chaos(r, f, ["hermite", "legendre"], 2)
    tot = a * a + b * b + c * c
    assert_allclose(pce.variance, tot, rtol=1e-12)
    assert_allclose(pce.sobol_first(), [a * a / tot, b * b / tot], rtol=1e-12)
    assert_allclose(pce.sobol_total(), [(a * a + c * c) / tot, (b * b + c * c) / tot], rtol=1e-12)
    assert_allclose(pce.evaluate(np.array([[0.3], [0.2]]))[0], 2 * 0.3 + math.sqrt(3) * (0.2 + 0.5 * 0.06))


def _quad(x):
    return np.array([x, x * x])


def test_monte_carlo_agrees_with_quadrature_within_its_interval(rng):
    d = {"x": Normal(1.0, 0.2)}
    r = monte_carlo(_quad, d, 4000, rng, executor="serial")
    exact_mean = np.array([1.0, 1.04])
    exact_var = np.array([0.04, 4 * 0.04 + 2 * 0.04**2])
    assert np.all(np.abs(r.mean - exact_mean) < 4 * r.mean_halfwidth / 1.96)
    assert np.all(np.abs(r.variance - exact_var) < 4 * r.variance_halfwidth / 1.96)
    conv = r.convergence([100, 1000, 4000])
    assert conv["mean_halfwidth"][0, 0] > conv["mean_halfwidth"][-1, 0]


def test_monte_carlo_is_the_same_on_every_executor():
    d = {"x": Uniform(0.0, 2.0)}
    serial = monte_carlo(_quad, d, 64, np.random.default_rng(1), executor="serial")
    with ThreadPoolExecutor(2) as pool:
        threads = monte_carlo(_quad, d, 64, np.random.default_rng(1), executor=pool)
    default = monte_carlo(_quad, d, 64, np.random.default_rng(1))
    for other in (threads, default):
        np.testing.assert_array_equal(serial.samples, other.samples)


def test_bad_input():
    with pytest.raises(ParameterError, match="std must be > 0"):
        Normal(1.0, -0.1)
    with pytest.raises(ParameterError, match="lower < upper"):
        Uniform(2.0, 1.0)
    with pytest.raises(ParameterError, match="executor must be"):
        map_tasks(_quad, [(1.0,), (2.0,)], executor=object())
    with pytest.raises(ParameterError, match="rows"):
        fit_polynomial_chaos(gauss_hermite(4), np.ones(3), ["hermite"], 2)
    with pytest.raises(ParameterError, match="at least 4 samples"):
        monte_carlo(_quad, {"x": Normal(0, 1)}, 2, np.random.default_rng(0))


def test_lognormal_and_truncated_normal_moments():
    """Closed forms: lognormal E Y = exp(mu + s^2/2) (Gauss-Hermite exact in the limit); the
    half-normal (truncated at the mean) has E Y = m + s sqrt(2/pi), Var = s^2 (1 - 2/pi)."""
    from hemkit.uq import LogNormal, TruncatedNormal

    ln = LogNormal.from_mean_std(0.07, 0.035)
    assert ln.mean == pytest.approx(0.07, rel=1e-14) and ln.std == pytest.approx(0.035, rel=1e-13)
    r = gauss_hermite(20)
    y = ln.from_standard(r.nodes[0])
    assert np.all(y > 0)
    assert r.expect(y) == pytest.approx(0.07, rel=1e-12)
    assert r.expect((y - 0.07) ** 2) == pytest.approx(0.035**2, rel=1e-8)
    half = TruncatedNormal(0.07, 0.07, 0.07)
    assert half.mean == pytest.approx(0.07 + 0.07 * math.sqrt(2 / math.pi), rel=1e-12)
    assert half.variance == pytest.approx(0.07**2 * (1 - 2 / math.pi), rel=1e-12)
    g = gauss_legendre(40)
    yt = half.from_standard(g.nodes[0])
    assert np.all(yt > 0.07)
    assert g.expect(yt) == pytest.approx(half.mean, rel=1e-4)  # mapped rule, F^-1 not polynomial
    assert as_distribution({"lognormal": [-3.0, 0.5]}) == LogNormal(-3.0, 0.5)
    assert as_distribution({"truncated_normal": [0.07, 0.07, 0.0, 1.0]}).upper == 1.0
    with pytest.raises(ParameterError, match="sigma must be > 0"):
        LogNormal(0.0, 0.0)
    with pytest.raises(ParameterError, match="lower < upper"):
        TruncatedNormal(0.0, 1.0, 1.0, 0.0)
