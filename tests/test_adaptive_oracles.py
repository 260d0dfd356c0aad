"""Adaptive control of chapter 5 against closed forms and hand-computed steps (issue 22).

* the prediction error (5.11) is e = (xi - xi*) . v exactly, where v is the regressor filtered
  by dv/dt = -lam v + W (exact ZOH, or explicit Euler): the filtered known signal obeys the
  same filter driven by xi* . W, so any slip in the filter row, its gain or the sign of (5.11)
  breaks the identity;
* with exact weights the tracking errors follow dz/dt = [[-c1, 1], [-1, -c2]] z (the closed
  loop that (5.5) is designed to produce), compared with the matrix exponential (c1 != c2);
* one step of each adaptation law (5.7), (5.13) by hand from the recorded signals;
* the basis densities against scipy.stats, the weight vector's order, the reference's
  derivatives, the Lyapunov function and its rate bound, the regressor Gram matrices.
"""

import warnings

import numpy as np
import pytest
from scipy import stats
from scipy.integrate import quad
from scipy.linalg import expm

import hemkit as hk
from hemkit.controllers.adaptive import (
    AdaptiveController,
    MixtureBasis,
    SineReference,
    regressor_gram,
    seed_ch5_setup,
    simulate_adaptive,
)

LAM_F = 0.4  # regressor filter pole (1/s), != 1 so that a missing 1/lam shows
C1, C2 = 2.0, 5.0  # unequal tracking gains


@pytest.fixture(scope="module")
def ch5():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return seed_ch5_setup(grid=hk.GridParams(8, 8), n_points=2)


def _run(ch5, controller, *, weights="initial", t_end=6.0, n=601, integrator="zoh", phase=1.0):
    t = np.linspace(0.0, t_end, n)
    ref = SineReference((0.05,), (0.3,), (phase,))
    w0 = ch5["true_weights"] if weights == "true" else ch5["initial_weights"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return simulate_adaptive(controller, ch5["stage"], ch5["model"], ch5["basis"], ch5["true_weights"],
                                 w0, t, ref, integrator=integrator)  # fmt: skip


def _filtered(resp, integrator):
    h = resp.timepts[1] - resp.timepts[0]
    lam = resp.controller.filter_pole
    if integrator == "zoh":
        decay, gain = np.exp(-lam * h), (1.0 - np.exp(-lam * h)) / lam
    else:
        decay, gain = 1.0 - h * lam, h
    w = resp.regressors
    v = np.zeros_like(w)
    for n in range(1, w.shape[1]):
        v[:, n] = decay * v[:, n - 1] + gain * w[:, n - 1]
    return v


def _composite(gamma=0.3, pred=0.8):
    return AdaptiveController.composite(gamma, pred, LAM_F, tracking_gains=(C1, C2))


@pytest.mark.parametrize("integrator", ["zoh", "euler"])
def test_prediction_error_is_the_weight_error_along_the_filtered_regressor(ch5, integrator):
    resp = _run(ch5, _composite(), integrator=integrator, n=301)
    v = _filtered(resp, integrator)
    want = ((resp.weights - resp.true_weights[:, None]) * v).sum(axis=0)
    assert np.abs(want).max() > 1e-3 * np.abs(resp.weights).max() * np.abs(v).max()  # a non-trivial error
    np.testing.assert_allclose(resp.prediction_errors, want, rtol=0, atol=1e-9 * np.abs(want).max())
    # and the filtered known signal carries the filtered true force: y2 - s = xi* . v
    np.testing.assert_allclose(resp.outputs[1] - resp.filtered_known, resp.true_weights @ v, rtol=0,
                               atol=1e-9 * np.abs(resp.true_weights @ v).max())  # fmt: skip


def test_tracking_errors_with_exact_weights_follow_the_designed_linear_loop(ch5):
    """dz/dt = [[-c1, 1], [-1, -c2]] z from z(0) != 0; first order in h (h = 2e-3 s, then 1e-3 s)."""
    ctrl = AdaptiveController.noncomposite(1e-14, tracking_gains=(C1, C2))
    resp = _run(ch5, ctrl, weights="true", t_end=1.5, n=751)
    z = resp.tracking_error
    m = np.array([[-C1, 1.0], [-1.0, -C2]])
    want = np.stack([expm(m * tk) @ z[:, 0] for tk in resp.timepts], axis=1)
    assert np.abs(z[:, 0]).min() > 1e-2  # both components start away from zero
    err = np.abs(z - want).max()
    assert err < 1e-2 * np.abs(z[:, 0]).max(), err
    # halving the step halves the error (first order): the match is the discretisation, not luck
    fine = _run(ch5, ctrl, weights="true", t_end=1.5, n=1501).tracking_error
    want_f = np.stack([expm(m * tk) @ fine[:, 0] for tk in np.linspace(0.0, 1.5, 1501)], axis=1)
    ratio = err / np.abs(fine - want_f).max()
    assert 1.6 < ratio < 2.4, ratio


def test_noncomposite_update_is_one_euler_step_of_5_7(ch5):
    gamma = 0.7
    ctrl = AdaptiveController.noncomposite(gamma, tracking_gains=(C1, C2))
    resp = _run(ch5, ctrl, n=201)
    h = resp.timepts[1] - resp.timepts[0]
    z2 = resp.outputs[1] - resp.reference[1] + C1 * (resp.outputs[0] - resp.reference[0])
    want = h * gamma * resp.regressors[:, :-1] * z2[:-1]
    # differences of weights ~0.1 apart by ~1e-7: rounding of the weights themselves sets atol
    atol = 1e-14 * np.abs(resp.weights).max()
    np.testing.assert_allclose(np.diff(resp.weights, axis=1), want, rtol=1e-10, atol=atol)


@pytest.mark.parametrize("integrator", ["zoh", "euler"])
def test_composite_update_by_hand(ch5, integrator):
    """(5.13): xi' = gamma W z2 - G V e; Euler explicitly, ZOH with the linearly implicit G term."""
    gamma, pred = 0.3, 0.8
    resp = _run(ch5, _composite(gamma, pred), integrator=integrator, n=201)
    h = resp.timepts[1] - resp.timepts[0]
    v = _filtered(resp, integrator)
    z2 = resp.tracking_error[1]
    q = resp.outputs[1] - resp.filtered_known
    for n in (0, 10, 57, 150, 199):
        xi, w, vn = resp.weights[:, n], resp.regressors[:, n], v[:, n]
        xp = xi + h * gamma * w * z2[n]
        if integrator == "euler":
            want = xp - h * pred * vn * resp.prediction_errors[n]
        else:  # (I + hG v v^T) xi_new = xi_p + hG v q
            a = np.eye(xi.size) + h * pred * np.outer(vn, vn)
            want = np.linalg.solve(a, xp + h * pred * vn * q[n])
        np.testing.assert_allclose(resp.weights[:, n + 1], want, rtol=1e-10, atol=1e-13, err_msg=str(n))


def test_lyapunov_function_and_rate_bound_by_hand(ch5):
    gamma, pred = 0.3, 0.8
    resp = _run(ch5, _composite(gamma, pred), n=101)
    z = resp.tracking_error
    xe = resp.weights - resp.true_weights[:, None]
    v_want = 0.5 * (z**2).sum(axis=0) + 0.5 / gamma * (xe**2).sum(axis=0)
    np.testing.assert_allclose(resp.lyapunov(), v_want, rtol=1e-13)
    rate = -C1 * z[0] ** 2 - C2 * z[1] ** 2 - pred / gamma * resp.prediction_errors**2
    np.testing.assert_allclose(resp.lyapunov_rate_bound(), rate, rtol=1e-13)
    # z2 is built with c1 (not c2): y2 - yd' + c1 (y1 - yd)
    z2 = resp.outputs[1] - resp.reference[1] + C1 * (resp.outputs[0] - resp.reference[0])
    np.testing.assert_allclose(z[1], z2, rtol=1e-14, atol=1e-16)


def test_regressor_gram_matrices_by_hand(ch5):
    resp = _run(ch5, _composite(), n=101)
    dt = np.gradient(resp.timepts)
    sel = resp.timepts >= 2.0
    w = resp.regressors[:, sel]
    np.testing.assert_allclose(regressor_gram(resp, start=2.0), (w * dt[sel]) @ w.T, rtol=1e-12)
    v = _filtered(resp, "zoh")[:, sel]
    np.testing.assert_allclose(regressor_gram(resp, "filtered", start=2.0), (v * dt[sel]) @ v.T, rtol=1e-10)


def test_basis_densities_are_normal_and_lognormal_pdfs():
    b = MixtureBasis(2.0e5, 0.45, 6.0e5, interaction_scales=(0.5, 1.0, 2.0), coercive_scales=(0.5, 1.5))
    x = np.linspace(-6e5, 6e5, 13)
    want = np.stack([stats.norm.pdf(x, scale=s * 2.0e5) for s in (0.5, 1.0, 2.0)])
    np.testing.assert_allclose(b.interaction_factors(x), want, rtol=1e-12)
    f = np.linspace(0.0, 3e6, 16)
    want = np.stack([stats.lognorm.pdf(f, s * 0.45, scale=6.0e5) for s in (0.5, 1.5)])
    np.testing.assert_allclose(b.coercive_factors(f), want, rtol=1e-12, atol=1e-300)
    for k, s in enumerate((0.5, 1.5)):  # unit mass, integrated in y = log F (dF = F dy)
        lo, hi = np.log(6.0e5) - 12 * s * 0.45, np.log(6.0e5) + 12 * s * 0.45
        mass = quad(lambda y, k=k: b.coercive_factors(np.array([np.exp(y)]))[k, 0] * np.exp(y), lo, hi)[0]
        assert mass == pytest.approx(1.0, rel=1e-9)


def test_basis_weight_vector_runs_over_interaction_first():
    """k = i + n_alpha m holds beta_m alpha_i (asymmetric factors, equal counts)."""
    b = MixtureBasis(1.0, 1.0, 1.0)
    a, c = np.array([1.0, 2.0, 3.0]), np.array([10.0, 100.0, 1000.0])
    w = b.weights(a, c)
    for m in range(3):
        for i in range(3):
            assert w[i + 3 * m] == c[m] * a[i]


def test_sine_reference_derivatives_are_the_closed_form():
    ref = SineReference((0.05, 0.02), (0.3, 2.5), (1.0, -0.4))
    t = np.linspace(0.0, 7.0, 50)
    out = ref.evaluate(t)
    y = 0.05 * np.sin(0.3 * t + 1.0) + 0.02 * np.sin(2.5 * t - 0.4)
    dy = 0.05 * 0.3 * np.cos(0.3 * t + 1.0) + 0.02 * 2.5 * np.cos(2.5 * t - 0.4)
    ddy = -0.05 * 0.09 * np.sin(0.3 * t + 1.0) - 0.02 * 6.25 * np.sin(2.5 * t - 0.4)
    np.testing.assert_allclose(out, np.stack([y, dy, ddy]), rtol=1e-13, atol=1e-16)


def test_stage_zoh_matrices_are_the_closed_form_of_a_damped_mass():
    """a1 = 0, a2 = -c, e = exp(-c h).

    Ad = [[1, (1 - e)/c], [0, e]], Bd = [[(h - (1 - e)/c)/c], [(1 - e)/c]].
    """
    from hemkit.controllers.adaptive import AdaptiveStage, stage_zoh_matrices

    c, h = 1.7, 0.3
    ad, bd = stage_zoh_matrices(AdaptiveStage(0.0, -c), h)
    e = np.exp(-c * h)
    np.testing.assert_allclose(ad, [[1.0, (1 - e) / c], [0.0, e]], rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(bd, [[(h - (1 - e) / c) / c], [(1 - e) / c]], rtol=1e-13)
