"""Preisach identification against hand-built relays (issue 22: independent oracles).

Oracle: relays written out here from the definition in ``hemkit.classical.preisach`` (thresholds
on the cell centres alpha_i = u_min + (i + 1/2) h, switch up when u >= alpha, down when
u < beta), the output y = offset + p0 u + sum mu gamma with known weights. On noise-free data
``fit_preisach`` must return those weights exactly; with a smoothness penalty the result must
be the bounded least-squares solution of the stacked system [A / sqrt(T); sqrt(lambda) D]
(scipy's BVLS, with D the first differences between neighbouring relays built by hand). The
weights include a zero (an active bound), the offset is negative, the initial state differs
from the generating one before ``skip``, and the input lands between cell centres and nodes.
"""

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from hemkit.classical import fit_preisach, fit_preisach_forc

MU = np.array([[0.3, 0, 0], [0.0, 0.5, 0], [0.2, 0.4, 0.1]])  # mu[i, j], alpha index i >= j
P0, OFFSET = 0.25, -0.6
# starts mid-range (the initial state matters there), visits both ends, reverses often
U = np.array([0.6, -1.0, 2.0, 0.0, 1.0, -0.2, 1.7, 0.7, -1.0, 0.9, 0.2, 1.6, -0.6, 2.0, 0.4,
              1.2, -0.4, 0.55, 1.55, -0.45, 1.95, -0.95, 0.3, 1.1, -1.0])  # fmt: skip


def thresholds(n, lo, hi):
    h = (hi - lo) / n
    i, j = np.tril_indices(n)
    return lo + (i + 0.5) * h, lo + (j + 0.5) * h


def relays(u, alpha, beta, start):
    g = np.full(alpha.size, start)
    out = np.empty((alpha.size, u.size))
    for k, v in enumerate(u):
        for q in range(alpha.size):
            if v >= alpha[q]:
                g[q] = 1.0
            elif v < beta[q]:
                g[q] = -1.0
        out[:, k] = g
    return out


def outputs(u, mu, lo, hi, start=-1.0):
    n = mu.shape[0]
    gam = relays(u, *thresholds(n, lo, hi), start)
    return OFFSET + P0 * u + mu[np.tril_indices(n)] @ gam, gam


def differences(n):
    """Rows mu[a] - mu[b] for neighbouring relays (i, j)-(i+1, j) and (i, j)-(i, j+1)."""
    pos = {ij: q for q, ij in enumerate(zip(*np.tril_indices(n), strict=True))}
    rows = []
    for (i, j), q in pos.items():
        for nb in ((i + 1, j), (i, j + 1)):
            if nb in pos:
                r = np.zeros(len(pos))
                r[q], r[pos[nb]] = -1.0, 1.0
                rows.append(r)
    return np.array(rows)


def test_known_weights_are_recovered_exactly_from_noise_free_data():
    y, _ = outputs(U, MU, -1.0, 2.0)
    fit = fit_preisach(U, y, n_cells=3)
    assert fit.model.weight_vector == pytest.approx(MU[np.tril_indices(3)], abs=1e-10)
    assert fit.model.linear_weight == pytest.approx(P0, abs=1e-10)
    assert fit.model.offset == pytest.approx(OFFSET, abs=1e-10)
    assert fit.rms < 1e-10 and fit.n_samples == U.size


def test_known_weights_on_a_wider_identification_range():
    lo, hi = -1.3, 2.3  # h = 1.2: thresholds -0.7, 0.5, 1.7 (not the data's range)
    mu = np.array([[0.15, 0, 0], [0.35, 0.05, 0], [0.0, 0.45, 0.25]])
    y, _ = outputs(U, mu, lo, hi)
    fit = fit_preisach(U, y, n_cells=3, input_range=(lo, hi))
    assert fit.model.weight_vector == pytest.approx(mu[np.tril_indices(3)], abs=1e-10)
    assert fit.model.offset == pytest.approx(OFFSET, abs=1e-10)


def test_skip_drops_the_samples_where_the_initial_state_is_unknown():
    # generated from positive saturation, fitted from the negative state: only sample 0 differs
    y, _ = outputs(U, MU, -1.0, 2.0, start=1.0)
    fit = fit_preisach(U, y, n_cells=3, skip=1)
    assert fit.model.weight_vector == pytest.approx(MU[np.tril_indices(3)], abs=1e-10)
    assert fit.rms < 1e-10 and fit.n_samples == U.size - 1
    # without skip the first sample cannot be matched: the fit is no longer exact
    assert fit_preisach(U, y, n_cells=3).rms > 1e-3


def test_smoothness_penalty_is_the_stated_least_squares_problem():
    lam = 0.05
    rng = np.random.default_rng(3)
    y, gam = outputs(U, MU, -1.0, 2.0)
    y = y + 0.05 * rng.standard_normal(U.size)
    t = U.size
    a = np.column_stack([gam.T, U, np.ones(t)]) / np.sqrt(t)
    d = differences(3)
    assert d.shape == (6, 6)
    pen = np.hstack([d, np.zeros((d.shape[0], 2))]) * np.sqrt(lam)
    sol = lsq_linear(np.vstack([a, pen]), np.r_[y / np.sqrt(t), np.zeros(d.shape[0])],
                     bounds=([0.0] * 7 + [-np.inf], np.inf), method="bvls", tol=1e-14)  # fmt: skip
    fit = fit_preisach(U, y, n_cells=3, smoothness=lam)
    got = np.r_[fit.model.weight_vector, fit.model.linear_weight, fit.model.offset]
    assert got == pytest.approx(sol.x, abs=1e-8)
    free = fit_preisach(U, y, n_cells=3)
    assert np.max(np.abs(free.model.weight_vector - sol.x[:6])) > 0.02  # the penalty matters here


def test_forc_fit_uses_only_the_ascending_curves_and_their_count():
    lo, hi = -1.0, 2.0
    rev = [1.2, 0.3, -0.4, -1.0]
    u, curves = [hi], []
    for r in rev:  # down from positive saturation to r, then up again (the measured curve)
        u += list(np.linspace(hi, r, 4)[1:])
        start = len(u) - 1
        u += list(np.linspace(r, hi, 6)[1:])
        curves.append(np.arange(start, len(u)))
    u = np.array(u)
    y, gam = outputs(u, MU, lo, hi, start=1.0)
    idx = np.concatenate(curves)
    fit = fit_preisach_forc(u, y, curves, n_cells=3)
    assert fit.model.weight_vector == pytest.approx(MU[np.tril_indices(3)], abs=1e-9)
    assert fit.n_samples == idx.size < u.size
    lam = 0.02
    yn = y + 0.05 * np.sin(7.0 * np.arange(u.size))
    t = idx.size
    a = np.column_stack([gam[:, idx].T, u[idx], np.ones(t)]) / np.sqrt(t)
    pen = np.hstack([differences(3), np.zeros((6, 2))]) * np.sqrt(lam)
    sol = lsq_linear(np.vstack([a, pen]), np.r_[yn[idx] / np.sqrt(t), np.zeros(6)],
                     bounds=([0.0] * 7 + [-np.inf], np.inf), method="bvls", tol=1e-14)  # fmt: skip
    fit = fit_preisach_forc(u, yn, curves, n_cells=3, smoothness=lam)
    got = np.r_[fit.model.weight_vector, fit.model.linear_weight, fit.model.offset]
    assert got == pytest.approx(sol.x, abs=1e-8)
