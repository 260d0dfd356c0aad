"""PI controller with anti-windup, SIMC tuning from a step test, bench refinement."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hemkit import ParameterError
from hemkit.controllers import PIController, refine_pi, tune_pi


def _first_order(pi, tau=1.0, k=1.0, t_end=30.0, dt=0.01, ref=lambda t: 1.0):
    """y' = (k u - y)/tau under PI control; returns (t, y, u)."""
    n = int(t_end / dt)
    y, ys, us = 0.0, [], []
    pi.reset()
    for i in range(n):
        t = i * dt
        u, _ = pi.step(t, (ref(t), 0.0), y)
        y += dt * (k * u - y) / tau
        ys.append(y)
        us.append(u)
    return np.arange(n) * dt, np.array(ys), np.array(us)


def test_tracks_a_step_without_offset():
    pi = PIController(kp=2.0, ki=2.0, output_max=10.0)
    t, y, _ = _first_order(pi)
    assert abs(y[-1] - 1.0) < 1e-3


def test_anti_windup_limits_overshoot_after_saturation():
    """Reference beyond reach for 10 s, then reachable: back-calculation recovers fast."""

    def ref(t):
        return 3.0 if t < 10.0 else 0.5

    aw = PIController(kp=1.0, ki=2.0, output_max=1.0)  # T_t = T_i = 0.5 s
    wind = PIController(kp=1.0, ki=2.0, output_max=1.0, tracking_time=1e9)  # effectively none
    t, y_aw, u_aw = _first_order(aw, ref=ref, t_end=20.0)
    _, y_w, _ = _first_order(wind, ref=ref, t_end=20.0)
    assert u_aw.max() == 1.0 and u_aw.min() >= 0.0
    late = t > 12.0
    assert np.abs(y_aw[late] - 0.5).max() < 0.1
    assert np.abs(y_w[late] - 0.5).max() > 0.2  # the wound-up integral holds the output high


def test_reset_reproducible_and_time_must_increase():
    pi = PIController(kp=0.5, ki=1.0, output_max=2.0, bias=0.1)
    _, _, u1 = _first_order(pi, t_end=2.0)
    _, _, u2 = _first_order(pi, t_end=2.0)
    assert_allclose(u1, u2, rtol=0, atol=0)
    pi.reset()
    pi.step(1.0, (1.0, 0.0), 0.0)
    with pytest.raises(ParameterError, match="t must increase"):
        pi.step(1.0, (1.0, 0.0), 0.0)
    with pytest.raises(ParameterError, match="output_min"):
        PIController(kp=1.0, ki=1.0, output_max=0.0)
    with pytest.raises(ParameterError, match="kp"):
        PIController(kp=-1.0, ki=1.0, output_max=1.0)


def test_tune_pi_recovers_fopdt_and_applies_simc(rng):
    k, tau, d, ts, du = 500.0, 2.0, 0.3, 5.0, 0.04
    t = np.arange(0, 25, 0.01)
    u = np.where(t < ts, 0.29, 0.29 + du)
    x = np.clip(t - ts - d, 0, None)
    y = 10.0 + k * du * (1 - np.exp(-x / tau)) + 0.05 * rng.standard_normal(t.size)
    tu = tune_pi(t, u, y, ts)
    assert_allclose([tu.gain, tu.time_constant, tu.delay], [k, tau, d], rtol=0.03)
    tc = max(tu.delay, tu.time_constant / 4)
    assert_allclose(tu.kp, tu.time_constant / (tu.gain * (tc + tu.delay)), rtol=1e-12)
    assert_allclose(tu.kp / tu.ki, min(tu.time_constant, 4 * (tc + tu.delay)), rtol=1e-12)
    assert_allclose(tu.bias, 0.29 + du / 2, rtol=1e-12)
    with pytest.raises(ParameterError, match="does not change"):
        tune_pi(t, np.full(t.size, 0.3), y, ts)


def test_refine_pi_stops_when_improvement_ends():
    tu = tune_pi(*_synthetic_step(), 5.0)
    rms = {1: 10.0, 2: 5.0, 4: 4.8, 8: 1.0}

    def evaluate(cand):
        f = round(cand.kp / tu.kp)
        return rms[f], 0.0

    best, log = refine_pi(tu, evaluate, factors=(1, 2, 4, 8))
    assert_allclose(best.kp / tu.kp, 2.0)  # x4 improves by only 4 % < 10 %: stop there
    assert [f for f, _, _ in log] == [1.0, 2.0, 4.0]
    best, _ = refine_pi(tu, lambda c: (1.0 / c.kp, c.kp), factors=(1, 2, 4), max_chatter=1.5 * tu.kp)
    assert_allclose(best.kp, tu.kp)  # chatter limit


def _synthetic_step():
    t = np.arange(0, 20, 0.01)
    u = np.where(t < 5.0, 0.2, 0.3)
    y = 100 * 0.1 * (1 - np.exp(-np.clip(t - 5.0, 0, None) / 1.5))
    return t, u, y


def test_output_is_float_and_saturated():
    pi = PIController(kp=1.0, ki=0.0, output_max=0.45)
    u, info = pi.step(0.0, (100.0, 0.0), 0.0)
    assert isinstance(u, float) and u == 0.45 and math.isclose(info["unsaturated"], 100.0)
