"""Adaptive control of unknown hysteresis (seed Ch. 5): kernel, solve, Lyapunov, errors."""

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import special

from hemkit import HemkitWarning, ParameterError
from hemkit._kernels import adaptive as _k
from hemkit.controllers.adaptive import (
    AdaptiveController,
    MixtureBasis,
    _factors,
    basis_weights,
    build_adaptive_model,
    solve_control_input,
)
from hemkit.loops.adaptive import SineReference, regressor_gram, simulate_adaptive
from hemkit.params import GridParams
from hemkit.plants.stage import AdaptiveStage, stage_zoh_matrices
from hemkit.reproduce.ch5 import seed_ch5_setup

from .tolerances import KERNEL_VS_NAIVE

T_SHORT = 60.0


@pytest.fixture(scope="module")
def setup():
    return seed_ch5_setup(grid=GridParams(8, 16))


@pytest.fixture(scope="module")
def grid_setup():
    return seed_ch5_setup(grid=GridParams(8, 8), method="slow_input")


def _run(s, law, n=1200, t_end=T_SHORT, integrator="zoh", **ctrl):
    c = dataclasses.replace(s[law], **ctrl) if ctrl else s[law]
    t = np.linspace(0.0, t_end, n)
    return simulate_adaptive(
        c,
        s["stage"],
        s["model"],
        s["basis"],
        s["true_weights"],
        s["initial_weights"],
        t,
        s["reference"],
        integrator=integrator,
    )


def _slow_input_numpy(x, ei, fc, u):
    """Rule (2.18) on a grid state, vectorised: the obviously-correct reference."""
    ee = ei[:, None] + u
    return np.where(ee > fc[None, :], 1.0, np.where(ee < -fc[None, :], 0.0, x))


# ----------------------------------------------------------------------------- regressors
def test_regressor_kernel_matches_direct_sum(grid_setup, rng):
    m, basis = grid_setup["model"], grid_setup["basis"]
    weights = basis_weights(m, basis)
    assert weights.shape == (9, 8, 8)
    x = rng.uniform(size=m.grid.shape)
    reg = np.empty(9)
    fi, fcb = _factors(m, basis)
    # the state update + regressors of one committed step vs NumPy
    u = 3.1e5
    xk = x.reshape(-1).copy()
    _k.commit_regressors(
        u,
        xk,
        m.grid.interaction_nodes,
        m.grid.coercive_nodes,
        fi,
        fcb,
        _k.SLOW_INPUT,
        2,
        np.array([1.0, 0.0, 0.0]),  # packed (scale, c1, c2); unused by the slow-input rule
        1.0,
        0.0,
        1.0,
        np.zeros((1, 2)),
        np.empty(3),
        reg,
    )
    xn = _slow_input_numpy(x, m.grid.interaction_nodes, m.grid.coercive_nodes, u)
    assert_allclose(xk.reshape(x.shape), xn, rtol=0, atol=0)
    assert_allclose(reg, np.einsum("kjl,jl->k", weights, xn), **KERNEL_VS_NAIVE)


def test_regressors_match_the_model_contract_integrals(grid_setup):
    """W_k of the loop = model.integrals(state, basis weights) (contract-v1)."""
    r = _run(grid_setup, "noncomposite", n=300)
    m = grid_setup["model"]
    w = basis_weights(m, grid_setup["basis"])
    got = m.integrals(m.initial_state(r.final_state), w)
    assert got.shape == (1, 9)
    assert_allclose(r.regressors[:, -1], got[0], **KERNEL_VS_NAIVE)


def test_basis_weights_sum_to_the_mixture(grid_setup):
    """sum_k xi_k Phi_k with xi = alpha beta^T / (sum alpha sum beta) is the model's density."""
    m, basis = grid_setup["model"], grid_setup["basis"]
    w = basis_weights(m, basis)
    xi = basis.weights(np.ones(3) / 3, np.ones(3) / 3)
    assert_allclose(np.tensordot(xi, w, axes=1), m.grid.weights, rtol=1e-12)


def test_loop_state_update_equals_the_model(grid_setup, setup):
    """The loop's HEM update is the model's own: replay u through model.simulate."""
    for s in (grid_setup, setup):
        r = _run(s, "noncomposite", n=300)
        t = np.concatenate([[-1.0], r.timepts])
        u = np.concatenate([[0.0], r.inputs[0]])
        fin = s["model"].simulate(t, u, initial_state="depoled").final_state
        got = fin.fractions if hasattr(fin, "fractions") else fin.thresholds
        assert_allclose(r.final_state.reshape(got.shape), got, rtol=0, atol=0)
    # and the last regressors are the direct sum over the final grid state
    r = _run(grid_setup, "composite", n=300)
    w = basis_weights(grid_setup["model"], grid_setup["basis"])
    assert_allclose(r.regressors[:, -1], np.einsum("kjl,jl->k", w, r.final_state), **KERNEL_VS_NAIVE)


def test_threshold_regressors_are_exact_ei_integrals(setup):
    r = _run(setup, "noncomposite", n=200)
    m, basis = setup["model"], setup["basis"]
    lo, hi = m.interaction_range
    sd = np.array(basis.interaction_scales) * basis.interaction_std
    f = r.final_state
    g = 0.5 * (
        special.erfc(np.maximum(f, lo)[None, :] / (np.sqrt(2) * sd[:, None]))
        - special.erfc(hi / (np.sqrt(2) * sd[:, None]))
    )
    _, bc = _factors(m, basis)
    direct = np.einsum("ml,il->mi", bc, g).ravel()  # k = i + 3 m
    # linear interpolation of G_i: error <= h^2/8 max|phi_i'| ~ 1.2e-7 for the narrowest phi_i
    assert_allclose(r.regressors[:, -1], direct, rtol=0, atol=2e-7)


def _fine_regressors(basis, inputs, n_coercive=2000):
    """Independent reference: the slow-input relay rule as a play operator on the threshold f per
    coercive node (x+ = 1 for E_I > f), exact E_I tails (scipy ndtr), and an n-point Gauss-Legendre
    rule in ln F_c over +-9 of the widest log-std; depoled start f = 0. Returns (9, n_times)."""
    mu = np.log(basis.coercive_mean)
    half = 9 * basis.coercive_log_std * max(basis.coercive_scales)
    x, w = np.polynomial.legendre.leggauss(n_coercive)
    lnf = mu + half * x
    fc = np.exp(lnf)
    sc = np.array(basis.coercive_scales)[:, None] * basis.coercive_log_std
    g = np.exp(-0.5 * ((lnf - mu) / sc) ** 2) / (np.sqrt(2 * np.pi) * sc) * half * w  # psi_m dF_c
    si = np.array(basis.interaction_scales)[:, None] * basis.interaction_std
    f = np.zeros(n_coercive)
    hist = np.empty((inputs.size, n_coercive))
    for n, u in enumerate(inputs):
        f = np.maximum(np.minimum(f, fc - u), -fc - u)  # switch up where E_I >= F_c - u, down <= -F_c - u
        hist[n] = f
    tail = special.ndtr(-hist[None, :, :] / si[:, :, None])  # P(E_I > f) per interaction component
    return np.einsum("mc,itc->mit", g, tail).reshape(-1, inputs.size)  # k = i + n_alpha m


@pytest.mark.slow  # two 1250-step runs at the default resolution and a 2000/3000-node reference
def test_default_regressors_within_0p01_of_a_fine_reference():
    """Seed's run (first period, 1250 of 12,000 steps): default 192 coercive nodes <= 0.01; 48 not."""
    errs = {}
    for grid in (None, GridParams(48, 48)):
        s = seed_ch5_setup(grid=grid)
        r = simulate_adaptive(s["composite"], s["stage"], s["model"], s["basis"], s["true_weights"],
                              s["initial_weights"], s["timepts"][:1250], s["reference"])  # fmt: skip
        ref = _fine_regressors(s["basis"], r.inputs[0])
        if grid is None:  # the reference has converged
            assert np.abs(ref - _fine_regressors(s["basis"], r.inputs[0], 3000)).max() < 1e-3
        errs[grid] = np.abs(r.regressors - ref).max()
    assert s["model"].coercive_nodes.size == 48
    assert errs[None] <= 0.01 < errs[GridParams(48, 48)]


def test_implicit_euler_rule_matches_the_model():
    s = seed_ch5_setup(grid=GridParams(8, 8), method="slow_input")
    m = build_adaptive_model(
        s["stage"], s["basis"], grid=GridParams(8, 8), method="implicit_euler", relaxation_time=0.05
    )
    s = dict(s, model=m)
    r = _run(s, "noncomposite", n=200, t_end=20.0)
    t = np.concatenate([[r.timepts[0] - (r.timepts[1] - r.timepts[0])], r.timepts])
    u = np.concatenate([[0.0], r.inputs[0]])
    fin = m.simulate(t, u, initial_state="depoled").final_state.fractions
    assert_allclose(r.final_state, fin, rtol=1e-12, atol=1e-14)
    lyap = r.lyapunov()
    assert lyap[-1] < lyap[0]


# ------------------------------------------------------------------------ implicit solve
def _p_hat_numpy(m, basis, xi, u):
    """P_hat after applying u to the depoled state, by NumPy (grid) or erfc (thresholds)."""
    fi, fcb = _factors(m, basis)
    if fi is None:
        lo, hi = m.interaction_range
        fc = m.coercive_nodes
        f = np.clip(0.0, -fc - u, fc - u)
        sd = np.array(basis.interaction_scales) * basis.interaction_std
        g = 0.5 * (
            special.erfc(np.maximum(f, lo)[None, :] / (np.sqrt(2) * sd[:, None]))
            - special.erfc(hi / (np.sqrt(2) * sd[:, None]))
        )
        return xi @ np.einsum("ml,il->mi", fcb, g).ravel()
    x0 = m.initial_state("depoled").fractions
    xn = _slow_input_numpy(x0, m.grid.interaction_nodes, m.grid.coercive_nodes, u)
    return xi @ np.einsum("kjl,jl->k", basis_weights(m, basis), xn)


@pytest.mark.parametrize("method", ["slow_input_threshold", "slow_input"])
def test_exact_solve_vs_brute_force(method, rng):
    s = seed_ch5_setup(grid=GridParams(8, 16), method=method)
    m, basis = s["model"], s["basis"]
    xi = rng.uniform(0.0, 1.0, 9)
    gain = 1.031e7
    us = np.linspace(-3e6, 3e6, 6001)
    p = np.array([_p_hat_numpy(m, basis, xi, v) for v in us])
    for target in (0.2, 0.5, 1.0, 1.6):
        u, res, n_eval = solve_control_input(m, basis, xi, "depoled", target, gain=gain)
        f = us / gain + p - target  # F(u)/gain, nondecreasing for xi >= 0
        assert (np.diff(f) >= -1e-15).all()
        k = int(np.argmax(f >= 0))
        assert f[0] < 0 <= f[-1]
        assert us[k - 1] - 1e-6 <= u <= us[k] + 1e-6
        # the kernel interpolates G_i in tables (error ~1e-7 per regressor); the grid sum is exact
        tol = 1e-6 if method == "slow_input_threshold" else 1e-12
        assert res == pytest.approx(u / gain + _p_hat_numpy(m, basis, xi, u) - target, abs=tol)
        if method == "slow_input_threshold":
            assert abs(res) < 1e-9  # P_hat continuous: an exact root
        else:
            assert abs(res) <= np.abs(np.diff(p)).max() + 1e-12  # at most one staircase jump
        assert n_eval <= 200


def test_newton_solves_and_the_grid_staircase(setup, grid_setup):
    exact = _run(setup, "noncomposite", n=600)
    damped = _run(setup, "noncomposite", n=600, solver="newton")
    plain = _run(setup, "noncomposite", n=600, solver="newton_plain")
    assert np.abs(exact.residuals).max() < 1e-9
    assert np.abs(damped.residuals).max() <= 1e-6 * (1 + 1e-9)  # its stop tolerance
    assert np.abs(plain.residuals).max() > 1e-3  # full Newton steps overshoot the hysteresis
    # on an E_I grid P_hat is piecewise constant: no exact root at many steps, for any solver
    grid = _run(grid_setup, "noncomposite", n=600)
    assert (np.abs(grid.residuals) > 1e-4).sum() > 10


# ------------------------------------------------------------------------------ Lyapunov
@pytest.mark.parametrize("law", ["noncomposite", "composite"])
def test_lyapunov_nonincreasing_within_integration_error(setup, law):
    """L (5.8) decreases along the loop; the increases are O(h^2) per step (vanish as h -> 0)."""
    ups = []
    for n in (1200, 2400):
        r = _run(setup, law, n=n)
        lyap = r.lyapunov()
        d = np.diff(lyap)
        ups.append(d[d > 0].sum())
        assert lyap[-1] < 0.8 * lyap[0]
        # L(T) - L(0) against the integral of the analytic rate (5.9)/(5.14)
        rate = r.lyapunov_rate_bound()
        integral = np.sum(0.5 * (rate[1:] + rate[:-1]) * np.diff(r.timepts))
        assert lyap[-1] - lyap[0] <= 0.5 * integral  # integral < 0: L falls by at least half of it
    assert ups[0] < 1e-3 * setup["initial_weights"] @ setup["initial_weights"]
    assert ups[1] < 0.5 * ups[0]


def test_prediction_identity_and_zero_error_at_true_weights(setup):
    s = dict(setup, initial_weights=setup["true_weights"])
    r = _run(s, "composite", n=600)
    assert np.abs(r.prediction_errors).max() < 1e-2
    assert r.weight_error_norm.max() < 1e-2
    assert np.abs(r.state_errors[0]).max() < 5e-3


# ------------------------------------------------------------------------------- pieces
def test_stage_zoh_matches_fine_integration():
    stage = AdaptiveStage(-5.4, -1.2)
    ad, bd = stage_zoh_matrices(stage, 0.05, 0.1)
    a = np.array([[0.0, 1.0, 0.0], [-5.4, -1.2, 0.0], [-5.4, -1.1, -0.1]])
    b = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    x0, w = np.array([0.1, -0.2, 0.3]), np.array([0.7, -0.4])
    x = x0.copy()
    hh = 0.05 / 20000
    for _ in range(20000):  # RK2 reference
        k1 = a @ x + b @ w
        k2 = a @ (x + hh * k1) + b @ w
        x = x + 0.5 * hh * (k1 + k2)
    assert_allclose(ad @ x0 + bd @ w, x, rtol=1e-9)
    ad2, bd2 = stage_zoh_matrices(stage, 0.05)
    assert_allclose(ad2, ad[:2, :2], rtol=1e-14)
    assert bd2.shape == (2, 1)


def test_explicit_composite_step_unstable_beyond_its_limit_and_loop_terminates(setup):
    """h G |V|^2 ~ 7 at h = 0.2: the seed's explicit Euler diverges, the ZOH/implicit step does not."""
    with pytest.warns(HemkitWarning, match="diverged"):
        euler = _run(setup, "composite", n=3000, t_end=600.0, integrator="euler")
    assert not euler.success and "diverged" in euler.message
    zoh = _run(setup, "composite", n=3000, t_end=600.0)
    assert zoh.success and np.abs(zoh.weights).max() < 3.0


def test_projection_keeps_weights_in_bounds(setup):
    r = _run(setup, "composite", n=600, projection=True, weight_bounds=(0.0, 3.0))
    assert r.weights.min() >= 0.0 and r.weights.max() <= 3.0
    free = _run(setup, "composite", n=600)
    assert free.weights.min() < 0.0  # without projection the estimate leaves the admissible set


def test_basis_weights_ordering():
    b = MixtureBasis(1.0, 0.5, 2.0, (0.5, 1.0), (0.25, 0.5, 1.0))
    xi = b.weights([1.0, 2.0], [10.0, 20.0, 30.0])
    assert_allclose(xi, [10, 20, 20, 40, 30, 60])  # k = i + n_alpha m


def test_corrected_lognormal_integrates_to_one():
    b = MixtureBasis(1e5, 0.4789, 7.581e5)
    x = np.linspace(1.0, 3e7, 2_000_001)
    psi = b.coercive_factors(x)
    assert_allclose(np.trapezoid(psi, x, axis=1), 1.0, rtol=1e-4)
    assert x[np.argmax(psi[0])] == pytest.approx(7.581e5 * np.exp(-((0.25 * 0.4789) ** 2)), rel=1e-3)


def test_gram_and_reference():
    ref = SineReference((0.05,), (0.1,)).evaluate(np.array([0.0, np.pi / 0.2]))
    assert_allclose(ref[:, 1], [0.05, 0.0, -0.0005], atol=1e-15)
    s = seed_ch5_setup(grid=GridParams(8, 8))
    r = _run(s, "noncomposite", n=300)
    g = regressor_gram(r)
    assert g.shape == (9, 9)
    assert_allclose(g, g.T)
    assert np.linalg.eigvalsh(g).min() > -1e-10 * np.abs(g).max()


# ------------------------------------------------------------------------------- errors
@pytest.mark.parametrize(
    "kw, match",
    [
        ({"tracking_gains": (0.0, 1.0)}, "tracking_gains"),
        ({"tracking_gains": (1.0, -1.0)}, "tracking_gains"),
        ({"adaptation_gain": 0.0}, "gamma"),
        ({"adaptation_gain": -0.1}, "gamma"),
        ({"adaptation": "composite", "prediction_gain": 0.0}, "prediction_gain"),
        ({"filter_pole": 0.0}, "filter_pole"),
        ({"filter_pole": -0.1}, "filter_pole"),
        ({"adaptation": "mrac"}, "adaptation law"),
        ({"solver": "brent"}, "implicit solver"),
        ({"weight_bounds": (1.0, 0.0)}, "weight_bounds"),
    ],
)
def test_controller_errors(kw, match):
    with pytest.raises(ParameterError, match=match):
        AdaptiveController(**kw)


def test_factory_rejects_unknown_options():
    with pytest.raises(ParameterError, match="'gain'"):
        AdaptiveController.composite(gain=1.0)
    with pytest.raises(ParameterError, match="'adaptation'"):
        AdaptiveController.noncomposite(adaptation="composite")


def test_simulation_errors(setup):
    s = setup
    t = np.linspace(0.0, 1.0, 11)
    args = (s["noncomposite"], s["stage"], s["model"], s["basis"])
    with pytest.raises(ParameterError, match="initial_weights must have 9 entries"):
        simulate_adaptive(*args, s["true_weights"], np.ones(8), t)
    with pytest.raises(ParameterError, match="true_weights must have 9 entries"):
        simulate_adaptive(*args, np.ones(10), s["initial_weights"], t)
    with pytest.raises(ParameterError, match="uniformly spaced"):
        simulate_adaptive(*args, s["true_weights"], s["initial_weights"], t**2)
    with pytest.raises(ParameterError, match="reference must have shape"):
        simulate_adaptive(*args, s["true_weights"], s["initial_weights"], t, np.zeros((2, 11)))
    with pytest.raises(ParameterError, match="integrator"):
        simulate_adaptive(*args, s["true_weights"], s["initial_weights"], t, integrator="rk4")
    with pytest.raises(ParameterError, match="input_gain"):
        AdaptiveStage(-5.4, -1.2, input_gain=0.0)
    with pytest.raises(ParameterError, match="filter_pole"):
        stage_zoh_matrices(s["stage"], 0.1, filter_pole=0.0)
    with pytest.raises(ParameterError, match="coercive_scales"):
        MixtureBasis(1.0, 1.0, 1.0, coercive_scales=(0.5, -1.0))


def test_docstring_examples():
    import doctest

    import hemkit.controllers.adaptive as mod

    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0
    assert result.failed == 0


@pytest.mark.slow
def test_seed_experiment_full_size():
    """The seed's 12,000-step set-up: composite adapts faster, both stall, exact solve exact."""
    s = seed_ch5_setup()
    resp = {
        law: simulate_adaptive(
            s[law],
            s["stage"],
            s["model"],
            s["basis"],
            s["true_weights"],
            s["initial_weights"],
            s["timepts"],
            s["reference"],
        )  # fmt: skip
        for law in ("noncomposite", "composite")
    }
    nc, co = resp["noncomposite"], resp["composite"]
    assert co.time_to_fraction(0.8) < 0.2 * nc.time_to_fraction(0.8)
    for r in resp.values():
        assert np.abs(r.residuals).max() < 1e-9
        assert 0.6 < r.weight_error_norm[-1] / r.weight_error_norm[0] < 0.8  # the stall
    t = np.linspace(0, s["timepts"][-1], 48000)
    fine = simulate_adaptive(s["noncomposite"], s["stage"], s["model"], s["basis"], s["true_weights"],
                             s["initial_weights"], t, s["reference"])  # fmt: skip
    assert abs(fine.weight_error_norm[-1] - nc.weight_error_norm[-1]) < 0.01


def test_basis_factors_take_the_grids_quadrature_weights(grid_setup):
    """Issue 21: the basis weights are quadrature x basis density, not weights / model density."""
    from hemkit.grid import quadrature

    m, basis = grid_setup["model"], grid_setup["basis"]
    dens = m.densities
    _, qc = quadrature("gauss4", 8, *dens.coercive_density().default_range())
    _, qi = quadrature("gauss4", 8, *dens.interaction_density().default_range())
    fi, fcb = _factors(m, basis)
    assert_allclose(fcb, basis.coercive_factors(m.grid.coercive_nodes) * qc[None, :], rtol=1e-15, atol=0)
    assert_allclose(fi, basis.interaction_factors(m.grid.interaction_nodes) * qi[None, :], rtol=1e-15, atol=0)
    # a grid without stored quadrature weights still recovers them from the density, to rounding
    g = m.grid
    explicit = dataclasses.replace(g, coercive_quadrature=None, interaction_quadrature=None)
    m2 = m.__class__.__new__(m.__class__)
    m2.__dict__.update(m.__dict__, grid=explicit)
    fi2, fcb2 = _factors(m2, basis)
    assert_allclose(fcb2, fcb, rtol=1e-13, atol=0)
    assert_allclose(fi2, fi, rtol=1e-13, atol=0)
    # and refuses a model whose weights are not quadrature x its density
    m2.__dict__["grid"] = dataclasses.replace(explicit, coercive_weights=2.0 * g.coercive_weights)
    with pytest.raises(ParameterError, match="not quadrature"):
        _factors(m2, basis)
