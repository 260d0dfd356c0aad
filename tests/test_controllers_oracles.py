"""Control laws of hemkit.controllers against hand-computed steps (issue 22).

Sliding mode (4.5)-(4.13), super-twisting (Levant's constants), the e_max fixed point, the PI
law with back-calculation, SIMC tuning on an exact first-order-plus-delay record, the gain
refinement rule, the temperature observer's stability limit and the bender's sliding-mode
law (4.27)-(4.28), each with unequal gains and active terms so that a swapped or dropped term
changes the number. The tests moved here from the former tests/test_mutation_gaps.py name the
mutant they kill.
"""

import math

import numpy as np
import pytest

import hemkit as hk
from hemkit.bender import HeatBalance, SmaBender
from hemkit.controllers import (
    BenderSlidingModeController,
    PIController,
    TemperatureObserver,
    observer_gain_limit,
    refine_pi,
    tune_pi,
)
from hemkit.controllers.sliding_mode import (
    SlidingModeController,
    SuperTwistingController,
    estimate_e_max,
)

from .tolerances import CLOSED_FORM

ROD = hk.RodActuator(a=-1.137e5, b=1.124e5)


# ------------------------------------------------------------------ sliding mode (4.5)-(4.13)


def test_sign_law_two_steps_by_hand_from_a_nonzero_start_time():
    """u = (dy_d - a y - lam y2)/b - K sgn(s)/b, s = lam y1 + y2, y1 by right rectangles.

    The record starts at t0 = 0.37 s: the first call integrates nothing (y1 = 0).
    """
    lam, eta, e_max = 40.0, 2e-3, 7e-3
    c = SlidingModeController(ROD, lam=lam, eta=eta, e_max=e_max)
    assert c.gain == pytest.approx(eta + e_max, rel=1e-15)
    t0, dt = 0.37, 1e-4
    yd0, dyd0, y0 = 3e-4, 2e-2, 3.2e-4
    u0, i0 = c.step(t0, (yd0, dyd0), y0)
    s0 = y0 - yd0
    ueq0 = (dyd0 - ROD.a * y0 - lam * (y0 - yd0)) / ROD.b
    np.testing.assert_allclose([i0["surface"], i0["u_eq"]], [s0, ueq0], **CLOSED_FORM)
    np.testing.assert_allclose(u0, ueq0 - (eta + e_max) * np.sign(s0) / ROD.b, **CLOSED_FORM)
    yd1, dyd1, y1 = 3.1e-4, 1e-2, 2.9e-4  # y2 < 0 now
    u1, i1 = c.step(t0 + dt, (yd1, dyd1), y1)
    s1 = lam * dt * (y1 - yd1) + (y1 - yd1)
    ueq1 = (dyd1 - ROD.a * y1 - lam * (y1 - yd1)) / ROD.b
    np.testing.assert_allclose([i1["surface"], i1["u_eq"], i1["integral"]], [s1, ueq1, dt * (y1 - yd1)],
                               **CLOSED_FORM)  # fmt: skip
    np.testing.assert_allclose(u1, ueq1 - (eta + e_max) * np.sign(s1) / ROD.b, **CLOSED_FORM)


def test_super_twisting_two_steps_by_hand():
    """w = -alpha |s|^(1/2) sgn(s) + v, v_{k+1} = v_k - dt beta sgn(s); alpha != beta, |s| != 1."""
    lam, alpha, beta = 25.0, 3.0, 700.0
    c = SuperTwistingController(ROD, lam=lam, alpha=alpha, beta=beta)
    t0, dt = 0.5, 2e-4
    yd, y = 1e-4, 1.5e-4
    u0, i0 = c.step(t0, (yd, 0.0), y)
    s0 = y - yd
    w0 = -alpha * math.sqrt(abs(s0)) * np.sign(s0) + 0.0  # v starts at 0 and the first dt is 0
    np.testing.assert_allclose(u0, (-ROD.a * y - lam * s0) / ROD.b + w0 / ROD.b, **CLOSED_FORM)
    u1, i1 = c.step(t0 + dt, (yd, 0.0), y)
    s1 = lam * dt * (y - yd) + (y - yd)
    v1 = -dt * beta * np.sign(s1)
    w1 = -alpha * math.sqrt(abs(s1)) * np.sign(s1) + v1
    np.testing.assert_allclose(i1["surface"], s1, **CLOSED_FORM)
    np.testing.assert_allclose(u1, (-ROD.a * y - lam * (y - yd)) / ROD.b + w1 / ROD.b, **CLOSED_FORM)


def test_super_twisting_from_bound_uses_levants_constants():
    """alpha = 1.5 sqrt(L), beta = 1.1 L (L = 9: sqrt(L) != L)."""
    c = SuperTwistingController.from_bound(ROD, lam=10.0, rate_bound=9.0)
    assert (c.alpha, c.beta) == (pytest.approx(4.5, rel=1e-15), pytest.approx(9.9, rel=1e-15))


class _Resp:
    def __init__(self, value):
        self.max_abs_be = value


@pytest.mark.parametrize("excess", [0.0, 1e-9])
def test_e_max_fixed_point_accepts_equality_and_rejects_anything_above(excess):
    """measured <= assumed stops at once; measured = assumed (1 + 1e-9) needs a second run."""
    calls = []

    def run(e):
        calls.append(e)
        return _Resp(2.0e-3 * (1.0 + excess) if len(calls) == 1 else 0.5 * e)

    res = estimate_e_max(run, initial=2.0e-3, safety=1.5)
    if excess == 0.0:
        assert res.converged and calls == [2.0e-3] and res.e_max == 2.0e-3
    else:
        assert res.converged and len(calls) == 2
        assert calls[1] == pytest.approx(1.5 * 2.0e-3 * (1 + 1e-9), rel=1e-15)


def test_e_max_gives_up_after_max_runs_with_the_last_safety_scaled_value():
    res = estimate_e_max(lambda e: _Resp(2.0 * e), initial=1.0, safety=1.25, max_runs=3)
    assert not res.converged
    assert [h[0] for h in res.history] == [1.0, 2.5, 6.25]
    assert res.e_max == pytest.approx(1.25 * 12.5, rel=1e-15)


# ------------------------------------------------------------------ PI with back-calculation


def test_pi_two_unsaturated_steps_by_hand_with_kp_different_from_ki():
    kp, ki, bias = 0.03, 0.5, 0.1
    c = PIController(kp=kp, ki=ki, output_max=10.0, output_min=-10.0, bias=bias)
    u0, _ = c.step(1.0, (5.0, 0.0), 3.0)  # e0 = 2
    assert u0 == pytest.approx(bias + kp * 2.0, rel=1e-15)
    u1, i1 = c.step(1.2, (5.0, 0.0), 4.5)  # e1 = 0.5, integral = 0.2 ki e0
    assert i1["integral"] == pytest.approx(0.2 * ki * 2.0, rel=1e-14)
    assert u1 == pytest.approx(bias + kp * 0.5 + 0.2 * ki * 2.0, rel=1e-14)


def test_pi_default_tracking_time_is_the_integral_time():
    """T_t defaults to T_i = kp/ki; checked on a saturated step by hand."""
    kp, ki = 0.3, 0.02
    c = PIController(kp=kp, ki=ki, output_max=1.0)
    assert c.tracking_time == pytest.approx(kp / ki, rel=1e-15)
    c.step(0.0, (10.0, 0.0), 0.0)  # e = 10: v = 3 -> u = 1, excess = -2
    _, i1 = c.step(0.5, (10.0, 0.0), 0.0)
    assert i1["integral"] == pytest.approx(0.5 * (ki * 10.0 - 2.0 / (kp / ki)), rel=1e-14)


def test_pi_back_calculation_reduces_the_integral_while_saturated():
    """dI/dt = k_i e + (u - v)/T_t: one saturated step, by hand. Kills pi.antiwindup-sign."""
    c = PIController(kp=0.01, ki=0.02, output_max=0.45, tracking_time=0.5)
    u0, i0 = c.step(0.0, (120.0, 0.0), 20.0)  # e = 100: v = 1.0, saturated at 0.45
    assert u0 == 0.45 and i0["unsaturated"] == pytest.approx(1.0)
    _, i1 = c.step(0.1, (120.0, 0.0), 20.0)
    assert i1["integral"] == pytest.approx(0.1 * (0.02 * 100.0 + (0.45 - 1.0) / 0.5), rel=1e-12)


def _fopdt_record(k, tau, delay, u_before=0.2, u_after=0.5, step_time=5.0, dt=0.01, duration=40.0):
    t = dt * np.arange(int(round(duration / dt)))
    u = np.where(t < step_time, u_before, u_after)
    x = np.clip(t - step_time - delay, 0.0, None)
    y = 30.0 + k * (u_after - u_before) * (1.0 - np.exp(-x / tau)) * (t > step_time)
    return t, u, y, step_time


@pytest.mark.parametrize(("tau", "tc"), [(2.0, 0.8), (6.0, 0.3)])  # tau < 4 (tc + d), tau > 4 (tc + d)
def test_tune_pi_recovers_an_exact_fopdt_record_and_applies_simc(tau, tc):
    """K, tau, theta of an exact record; kp = tau / (K (tc + theta)), T_i = min(tau, 4 (tc + theta))."""
    k, d = 40.0, 0.5
    t, u, y, ts = _fopdt_record(k, tau, d)
    tun = tune_pi(t, u, y, ts, closed_loop_time_constant=tc)
    np.testing.assert_allclose([tun.gain, tun.time_constant, tun.delay], [k, tau, d], rtol=1e-4)
    ti = min(tau, 4 * (tc + d))
    assert (ti == tau) is (tau < 4 * (tc + d))
    np.testing.assert_allclose(tun.kp, tau / (k * (tc + d)), rtol=2e-4)
    np.testing.assert_allclose(tun.tracking_time, ti, rtol=2e-4)
    np.testing.assert_allclose(tun.ki, tun.kp / ti, rtol=1e-12)
    np.testing.assert_allclose(tun.bias, 0.5 * (0.2 + 0.5), rtol=1e-15)


@pytest.mark.parametrize(("second_rms", "accepted"), [(0.95, False), (0.85, True)])
def test_refine_pi_needs_the_stated_improvement(second_rms, accepted):
    """A factor is kept only if its rms is below (1 - improvement) times the best so far."""
    tun = tune_pi(*_fopdt_record(40.0, 2.0, 0.5), closed_loop_time_constant=0.8)
    rms = {1.0: 1.0, 2.0: second_rms, 4.0: 0.1}

    def evaluate(cand):
        return rms[round(cand.kp / tun.kp, 6)], 0.0

    best, log = refine_pi(tun, evaluate, factors=(1, 2, 4), improvement=0.1)
    if accepted:
        assert best.kp == pytest.approx(4 * tun.kp) and len(log) == 3
    else:
        assert best.kp == pytest.approx(tun.kp) and len(log) == 2


# ------------------------------------------------------------------ temperature observer


def _bender(dt=0.5):
    return SmaBender.from_preset(grid=hk.GridParams(8, 8), dt=dt)


def test_observer_gain_limit_keeps_the_implicit_h_dt_term():
    """L < (2 + h dt) / (dt g): the error e_{k+1} = (1 - dt L g) e_k / (1 + h dt) then contracts.

    With h dt = 1 the limit is 1.5 x the explicit-only 2 / (dt g); a gain between the two is
    accepted and its error contracts, a gain just above the limit is refused and diverges.
    """
    b = _bender(dt=0.5)
    hb = HeatBalance(h=2.0, H=b.thermal.H, gamma=b.thermal.gamma, T_inf=b.thermal.T_inf)
    g = b.angle_temperature_slope()
    assert g > 0
    limit = observer_gain_limit(b, hb)
    np.testing.assert_allclose(limit, (2.0 + 2.0 * 0.5) / (0.5 * g), **CLOSED_FORM)
    for frac, stable in ((0.99, True), (1.01, False)):
        lg = frac * limit
        factor = (1.0 - 0.5 * lg * g) / (1.0 + 2.0 * 0.5)
        assert (abs(factor) < 1.0) is stable
    between = 2.5 / (0.5 * g)  # above 2/(dt g), below (2 + h dt)/(dt g)
    TemperatureObserver(b, gain=between, thermal=hb)
    with pytest.raises(hk.ParameterError, match="unstable"):
        TemperatureObserver(b, gain=1.01 * limit, thermal=hb)


def test_temperature_observer_corrects_towards_the_measured_angle():
    """L (theta - theta_o) pulls T_o up for a larger measured angle. Kills observer.correction-sign."""
    b = SmaBender.from_preset(grid=hk.GridParams(8, 8), dt=0.02)
    temps = {}
    for gain in (0.0, 1.0):
        for offset in (-5.0, 5.0):
            obs = TemperatureObserver(b, gain=gain, initial_temperature=330.0)
            temps[gain, offset] = obs.update(0.5, obs.state.angle + offset).temperature
    assert temps[0.0, -5.0] == temps[0.0, 5.0]
    assert temps[1.0, 5.0] > temps[0.0, 5.0] > temps[1.0, -5.0]


def test_observer_update_is_one_heat_balance_step_with_the_correction():
    """T_o' = (T_o + dt (h T_inf + gamma u^2 + L (theta - theta_o)) + H dX) / (1 + h dt)."""
    b = SmaBender.from_preset(grid=hk.GridParams(8, 8), dt=0.02)
    obs = TemperatureObserver(b, gain=0.7, initial_temperature=300.0)
    s0 = obs.state
    meas = s0.angle + 3.0
    s1 = obs.update(0.4, meas)
    hb = b.thermal
    d_x = s1.martensite - s0.martensite
    want = (s0.temperature + 0.02 * (hb.h * hb.T_inf + hb.gamma * 0.16 + 0.7 * 3.0) + hb.H * d_x) / (
        1.0 + hb.h * 0.02
    )
    np.testing.assert_allclose(s1.temperature, want, rtol=1e-13)


# ------------------------------------------------------------------ bender sliding mode (4.27)


def test_bender_smc_gain_and_current_by_hand_over_a_heating_run():
    """k = (eta + Dh |T - T_inf| + DH |F| + Dg |v_eq|) / (1 - Dg / gamma), u = sqrt(sat(v)).

    v_eq = (dT_d/dt + h (T - T_inf) - H F - L (theta - theta_o) - lam y2) / gamma; checked at
    every step of a heating run where F < 0, the measured angle is offset from the observer's
    and every uncertainty is non-zero.
    """
    b = SmaBender.from_preset(grid=hk.GridParams(8, 8), dt=0.02)
    hb = b.thermal
    lg = 0.3 * observer_gain_limit(b)
    obs = TemperatureObserver(b, gain=lg, initial_temperature=hb.T_inf + 10.0)
    unc = (0.2 * hb.h, 0.3 * hb.H + 1.0, 0.25 * hb.gamma)
    lam, eta = 4.0, 2.0
    c = BenderSlidingModeController(obs, unc, lam=lam, eta=eta, current_max=1.5)
    lo, hi = b.angle_range()
    ref = lo + 0.7 * (hi - lo)
    plant = b.initial_state(temperature=hb.T_inf + 10.0)
    y1, td_prev, seen_negative_f = 0.0, None, False
    for k in range(60):
        meas = plant.angle + 0.8  # a biased sensor: theta - theta_o != 0
        u, info = c.step(0.02 * k, (ref, 0.0), meas)
        st = c.observer.state
        td = info["desired_temperature"]
        dtd = 0.0 if td_prev is None else (td - td_prev) / 0.02
        y2 = st.temperature - td
        if k:
            y1 += 0.02 * y2
        s = lam * y1 + y2
        tt = st.temperature - hb.T_inf
        f = st.martensite_rate
        seen_negative_f |= f < -1e-3
        v_eq = (dtd + hb.h * tt - hb.H * f - lg * (meas - st.angle) - lam * y2) / hb.gamma
        gain = (eta + unc[0] * abs(tt) + unc[1] * abs(f) + unc[2] * abs(v_eq)) / (1.0 - unc[2] / hb.gamma)
        np.testing.assert_allclose([info["surface"], info["gain"]], [s, gain], rtol=1e-9, err_msg=str(k))
        v = v_eq - gain * np.sign(s) / hb.gamma
        np.testing.assert_allclose(u, math.sqrt(min(max(v, 0.0), 1.5**2)), rtol=1e-9, atol=1e-12)
        td_prev = td
        _, plant = b.step(u, plant)
    assert seen_negative_f


def test_bender_smc_never_drives_current_to_cool():
    """v < 0 (the target is colder) gives u = 0, v > 0 a current. Kills bender_smc.cooling-current."""
    b = SmaBender.from_preset(grid=hk.GridParams(8, 8), dt=0.02)
    lo, hi = b.angle_range()
    seen = set()
    for start in (b.thermal.T_inf, b.thermal.T_inf + 80.0):
        for ref in (lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo)):
            obs = TemperatureObserver(b, gain=0.0, initial_temperature=start)
            c = BenderSlidingModeController(obs, (0.0, 0.0, 0.0), lam=5.0, eta=1.0, current_max=2.0)
            u, info = c.step(0.0, (ref, 0.0), obs.state.angle)
            colder = info["desired_temperature"] < info["observer_temperature"] - 5.0
            hotter = info["desired_temperature"] > info["observer_temperature"] + 5.0
            if colder:
                assert u == 0.0, (start, ref)
                seen.add("cool")
            elif hotter:
                assert u > 0.0, (start, ref)
                seen.add("heat")
    assert seen == {"cool", "heat"}


@pytest.mark.parametrize("ratio", [-10.0, -1.5, -0.5, 0.0, 0.5, 1.5, 10.0])
def test_boundary_layer_saturates_on_both_sides(ratio):
    """w = -K sat(s / phi) for s on either side of the layer. Kills closedloop.sat-lower."""
    phi = 1e-5
    c = hk.BoundaryLayerController(ROD, lam=10.0, eta=1e-3, e_max=0.5, phi=phi)
    yd, y = 3e-4, 3e-4 + ratio * phi  # first call: y1 = 0, so s = y - y_d
    u, info = c.step(0.0, (yd, 0.0), y)
    assert info["surface"] == pytest.approx(ratio * phi, rel=1e-9, abs=1e-20)
    want = info["u_eq"] - c.gain * float(np.clip(ratio, -1.0, 1.0)) / ROD.b
    assert u == pytest.approx(want, rel=1e-12, abs=1e-18)
