"""Uncertainty quantification against exact constants, closed-form moments and coverage (issue 22).

Monte Carlo statistics on fixed inputs by hand; the 95 % half-width's coverage over 2000
replications within a binomial bound that a 90 % interval cannot meet; the uniform and
normal parameter maps; Smolyak and Genz-Keister rules on moments of the uniform and normal
laws; first-order vs total Sobol indices of a model with an interaction.
"""

import math

import numpy as np
import pytest
from scipy import stats

from hemkit.uq import (
    Normal,
    Uniform,
    fit_polynomial_chaos,
    gauss_hermite,
    genz_keister,
    monte_carlo,
    quadrature_moments,
    sample_statistics,
    smolyak_grid,
    tensor_grid,
)

from .tolerances import QUADRATURE_EXACT


def test_sample_statistics_by_hand():
    x = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    n = 5
    mean = 31.0 / 5
    var = sum((v - mean) ** 2 for v in x) / (n - 1)
    m4 = sum((v - mean) ** 4 for v in x) / n
    z = stats.norm.ppf(0.975)
    m, v, hm, hv = sample_statistics(x, 0.95)
    np.testing.assert_allclose([m, v], [mean, var], rtol=1e-14)
    np.testing.assert_allclose(hm, z * math.sqrt(var / n), rtol=1e-14)
    np.testing.assert_allclose(hv, z * math.sqrt((m4 - var**2 * (n - 3) / (n - 1)) / n), rtol=1e-13)
    _, _, hm90, _ = sample_statistics(x, 0.90)
    np.testing.assert_allclose(hm90, stats.norm.ppf(0.95) * math.sqrt(var / n), rtol=1e-14)


def test_mean_half_width_covers_at_the_stated_rate():
    """2000 replications of n = 60 normal samples: coverage within 0.95 +- 0.015 (3 binomial sd).

    A 90 % interval (one-sided quantile) would cover 0.90 on average, far outside the bound.
    """
    rng = np.random.default_rng(5)
    hits = 0
    reps = 2000
    for _ in range(reps):
        m, _, hm, _ = sample_statistics(rng.normal(3.0, 2.0, 60), 0.95)
        hits += abs(m - 3.0) <= hm
    sd = math.sqrt(0.95 * 0.05 / reps)
    assert abs(hits / reps - 0.95) < 3 * sd + 0.005  # + the t vs normal quantile gap at n = 60


def test_monte_carlo_moments_of_a_linear_model_and_the_parameter_maps():
    """f = 2 a - 3 b with a ~ N(1, 0.5^2), b ~ U(2, 6): mean -10, variance 1 + 9 (16/12) = 13."""
    rng = np.random.default_rng(8)
    res = monte_carlo(lambda a, b: 2.0 * a - 3.0 * b, {"a": Normal(1.0, 0.5), "b": Uniform(2.0, 6.0)},
                      4000, rng)  # fmt: skip
    a, b = res.parameters["a"], res.parameters["b"]
    assert 2.0 <= b.min() < 2.01 and 5.99 < b.max() <= 6.0  # the uniform map fills [lower, upper]
    assert abs(a.mean() - 1.0) < 4 * 0.5 / math.sqrt(4000)
    assert abs(a.std(ddof=1) / 0.5 - 1.0) < 4 / math.sqrt(2 * 4000)
    m, v, hm, hv = sample_statistics(res.samples)
    np.testing.assert_allclose(
        [res.mean, res.variance, res.mean_halfwidth, res.variance_halfwidth], [m, v, hm, hv]
    )
    assert abs(res.mean + 10.0) < 2.5 * hm / 1.96 * 1.96  # within 2.5 standard errors
    assert abs(res.variance - 13.0) < 4 * hv / 1.96


def test_uniform_and_normal_moments_are_the_closed_forms():
    u = Uniform(2.0, 6.0)
    assert u.mean == 4.0
    np.testing.assert_allclose(u.std, 4.0 / math.sqrt(12.0), rtol=1e-15)
    np.testing.assert_allclose(u.from_standard([-1.0, 0.0, 1.0]), [2.0, 4.0, 6.0], rtol=1e-15)
    n = Normal(1.0, 0.5)
    np.testing.assert_allclose(n.from_standard([-2.0, 1.0]), [0.0, 1.5], rtol=1e-15)


def test_smolyak_gauss_legendre_integrates_total_degree_moments_of_the_uniform():
    """Level 3, d = 2: exact to total degree 5; E[x^2] = 1/3, E[x^4] = 1/5, E[x^2 y^2] = 1/9."""
    r = smolyak_grid(["gauss_legendre", "gauss_legendre"], 3, warn=False)
    x, y = r.nodes
    got = [
        r.expect(np.ones_like(x)),
        r.expect(x**2),
        r.expect(x**4),
        r.expect(x**2 * y**2),
        r.expect(x * y**3),
    ]
    np.testing.assert_allclose(got, [1.0, 1 / 3, 1 / 5, 1 / 9, 0.0], **QUADRATURE_EXACT)


def test_smolyak_level_2_combination_by_hand():
    """q = 3: rules (1,2) + (2,1) - (1,1) of Gauss-Hermite (nodes 0 and +-1, weights 1 and 1/2).

    Nodes (0, +-1) and (+-1, 0) with weight 1/2 each, the centre with 1 - 1 - 1 = -1.
    """
    r = smolyak_grid(["gauss_hermite", "gauss_hermite"], 2, warn=False)
    got = {tuple(r.nodes[:, k]): r.weights[k] for k in range(r.n_nodes)}
    want = {(0.0, -1.0): 0.5, (0.0, 1.0): 0.5, (-1.0, 0.0): 0.5, (1.0, 0.0): 0.5, (0.0, 0.0): -1.0}
    assert got.keys() == want.keys()
    np.testing.assert_allclose([got[k] for k in want], list(want.values()), **QUADRATURE_EXACT)
    assert r.has_negative_weights and r.negative_weight_sum == -1.0


@pytest.mark.parametrize(("level", "moments"), [(2, (1.0, 3.0)), (3, (1.0, 3.0, 15.0, 105.0))])
def test_genz_keister_has_the_standard_normal_moments(level, moments):
    r = genz_keister(level)
    x = r.nodes[0]
    got = [r.expect(x ** (2 * k + 2)) for k in range(len(moments))]
    np.testing.assert_allclose(got, moments, **QUADRATURE_EXACT)
    np.testing.assert_allclose(r.expect(x), 0.0, atol=1e-14)


def test_sobol_first_order_excludes_interactions():
    """f = z1 + 2 z2 + z1 z2 (standard normals): D = 1 + 4 + 1; S = (1/6, 4/6), T = (2/6, 5/6)."""
    rule = tensor_grid([gauss_hermite(4), gauss_hermite(4)])
    z1, z2 = rule.nodes
    pce = fit_polynomial_chaos(rule, z1 + 2.0 * z2 + z1 * z2, ["hermite", "hermite"], 2)
    np.testing.assert_allclose(pce.mean, 0.0, atol=1e-13)
    np.testing.assert_allclose(pce.variance, 6.0, rtol=1e-12)
    np.testing.assert_allclose(pce.sobol_first(), [1 / 6, 4 / 6], rtol=1e-12)
    np.testing.assert_allclose(pce.sobol_total(), [2 / 6, 5 / 6], rtol=1e-12)
    mean, var = quadrature_moments(rule, z1 + 2.0 * z2 + z1 * z2)
    np.testing.assert_allclose([mean, var], [0.0, 6.0], rtol=1e-12, atol=1e-13)


@pytest.mark.parametrize(("d", "p"), [(1, 4), (2, 3), (3, 2)])
def test_total_degree_index_set_has_binomial_size_and_order(d, p):
    from hemkit.uq import total_degree_indices

    idx = total_degree_indices(d, p)
    assert idx.shape == (math.comb(d + p, d), d)
    assert (idx.sum(axis=1) <= p).all() and len({tuple(a) for a in idx}) == idx.shape[0]
    assert (np.diff(idx.sum(axis=1)) >= 0).all() and (idx[0] == 0).all()
