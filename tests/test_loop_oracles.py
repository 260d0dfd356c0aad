"""The sampled-data closed loop (seed sec. 4.4) against hand-computed control steps (issue 22).

At every control update the compiled loop's surface and control must equal the sliding-mode
law (4.5)-(4.13) evaluated by hand from the loop's own outputs: s = lam y1 + y2 with y1 by
right rectangles over the control instants, u = (dy_d - a y_m - lam y2)/b - K sat(s/phi)/b,
y_m the measured output (with its noise and delay). Options the seed's runs never used are
exercised: a start time t0 != 0, a control period of 3 steps, explicit and implicit coupling,
a delay, a non-zero-mean noise array, a control period given in seconds whose ratio to the
step is inexact in floating point, and an inverse model with a parameter error.
"""

import warnings

import numpy as np
import pytest

import hemkit as hk
from hemkit.loop import build_sliding_mode_models, simulate_closed_loop

from .control_setup import DT, reference

EVERY = 3
LAM, ETA, E_MAX, PHI = 300.0, 1e-3, 4e-3, 2e-7


@pytest.fixture(scope="module")
def setup():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)  # small table grids truncate nu_I
        return build_sliding_mode_models(grid=hk.GridParams(8, 8), dt=DT, control_every=EVERY)


def _run(setup, *, coupling, delay=0, noise=None, t0=0.0, n=60):
    plant, inv, rod = setup
    t, yd, dyd = reference(plant, rod, n_steps=n)
    ctrl = hk.BoundaryLayerController(rod, lam=LAM, eta=ETA, e_max=E_MAX, phi=PHI)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        resp = simulate_closed_loop(plant, rod, ctrl, t + t0, yd, reference_derivative=dyd, inverse_model=inv,
                                    control_every=EVERY, coupling=coupling, delay=delay, noise=noise,
                                    initial_output=yd[0] + 2e-6)  # fmt: skip
    return resp, rod


def _hand_law(resp, rod, *, implicit, delay, noise):
    """Surface and control at every update from the law, the outputs and the measurement model."""
    t, y, yd, dyd = resp.timepts, resp.outputs, resp.reference, resp.reference_derivative
    gain = ETA + E_MAX
    y1, t_prev, rows = 0.0, None, []
    for k in range(0, t.size - 1, EVERY):
        kc = k + 1 if implicit else k
        meas = y[max(kc - delay, 0)] + noise[kc]
        y2 = meas - yd[kc]
        if t_prev is not None:
            y1 += (t[kc] - t_prev) * y2
        t_prev = t[kc]
        s = LAM * y1 + y2
        u = (dyd[kc] - rod.a * meas - LAM * y2) / rod.b - gain * np.clip(s / PHI, -1.0, 1.0) / rod.b
        rows.append((k, s, u))
    return rows


def _check(resp, rod, *, implicit, delay, noise):
    scale_s = np.abs(resp.surface[1:]).max()
    for k, s, u in _hand_law(resp, rod, implicit=implicit, delay=delay, noise=noise):
        # implicit coupling: y_{k+1} is the fixed point to rtol = 1e-12 (the loop's default)
        assert resp.surface[k + 1] == pytest.approx(s, rel=1e-9, abs=1e-9 * scale_s), k
        assert resp.control[k + 1] == pytest.approx(u, rel=1e-9, abs=1e-12 * abs(u) + 1e-18), k


def test_explicit_loop_updates_every_third_step_with_the_law_by_hand_from_t0(setup):
    """Explicit coupling, t0 = 0.25 s, an initial output off the reference, noise with a mean."""
    n = 60
    noise = 1e-7 + 3e-8 * np.sin(np.arange(n))
    resp, rod = _run(setup, coupling="explicit", noise=noise, t0=0.25, n=n)
    upd = np.zeros(n, dtype=bool)
    upd[1 + np.arange(0, n - 1, EVERY)] = True
    np.testing.assert_array_equal(resp.update, upd)
    # the control is held between updates
    for k in range(0, n - 1, EVERY):
        seg = resp.control[k + 1 : min(k + 1 + EVERY, n)]
        assert (seg == seg[0]).all()
    _check(resp, rod, implicit=False, delay=0, noise=noise)


def test_implicit_loop_solves_the_law_at_t_k_plus_1_with_noise(setup):
    n = 45
    noise = 2e-7 + 5e-8 * np.cos(0.7 * np.arange(n))
    resp, rod = _run(setup, coupling="implicit", noise=noise, t0=0.1, n=n)
    assert resp.success
    _check(resp, rod, implicit=True, delay=0, noise=noise)


@pytest.mark.parametrize("coupling", ["implicit", "explicit"])
def test_delayed_measurement_is_the_output_delay_samples_back(setup, coupling):
    n, delay = 45, 2
    noise = np.full(n, 1e-7)
    resp, rod = _run(setup, coupling=coupling, delay=delay, noise=noise, n=n)
    _check(resp, rod, implicit=coupling == "implicit", delay=delay, noise=noise)


def test_control_period_in_seconds_with_an_inexact_ratio(setup):
    """3e-4 / 1e-4 = 2.9999999999999996 in floating point: still 3 steps per control period."""
    plant, inv, rod = setup
    assert 3e-4 / DT != 3.0
    t, yd, dyd = reference(plant, rod, n_steps=20)
    ctrl = hk.BoundaryLayerController(rod, lam=LAM, eta=ETA, e_max=E_MAX, phi=PHI)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        resp = simulate_closed_loop(plant, rod, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv,
                                    control_period=3e-4, coupling="explicit")  # fmt: skip
    assert resp.control_every == 3
    assert np.nonzero(resp.update)[0].tolist() == [1, 4, 7, 10, 13, 16, 19]


def test_trajectory_surface_is_the_right_rectangle_integral_by_hand(setup):
    resp, _ = _run(setup, coupling="explicit", n=30)
    y2 = resp.outputs - resp.reference
    want = np.empty_like(y2)
    acc = 0.0
    for k in range(y2.size):
        if k:
            acc += (resp.timepts[k] - resp.timepts[k - 1]) * y2[k]
        want[k] = LAM * acc + y2[k]
    np.testing.assert_allclose(resp.trajectory_surface(LAM), want, rtol=1e-12, atol=1e-20)


@pytest.mark.parametrize("log_mean", [False, True])
def test_inverse_model_parameter_error_scales_every_density_parameter(log_mean):
    err = 0.1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        plant, inv, _ = build_sliding_mode_models(grid=hk.GridParams(8, 8), dt=DT, control_every=2,
                                                  inverse_error=err, log_mean_error=log_mean)  # fmt: skip
    d, di = plant.densities, inv.densities
    mean = d.coercive_mean ** (1 + err) if log_mean else (1 + err) * d.coercive_mean
    np.testing.assert_allclose(
        [di.coercive_mean, di.coercive_log_std, di.interaction_std],
        [mean, (1 + err) * d.coercive_log_std, (1 + err) * d.interaction_std],
        rtol=1e-12,
    )
    assert inv.dt == pytest.approx(2 * DT, rel=1e-15)
