"""Classical baselines against textbook closed forms.

The exact inverse of a Prandtl-Ishlinskii operator (Krejci; Al Janaideh & Krejci 2013) with
two plays by hand, the inverse's initial state, the envelope's inverse with a rate != 1, and
both sides of the generalised play's admissibility bound gamma_l - gamma_u <= 2 r_1.
"""

import numpy as np
import pytest

import hemkit as hk
from hemkit.classical import Envelope, PrandtlIshlinskii

from .tolerances import CLOSED_FORM


def test_pi_inverse_with_two_plays_by_hand():
    """p0 = 0.5, w = (0.3, -0.1), r = (0.2, 0.5), c = 0.25.

    Partial slopes W_0 = 0.5, W_1 = 0.8, W_2 = 0.7; inverse thresholds r'_j = sum_{i<=j} w_i (r_j - r_i)
    = (0.1, 0.34); weights w'_j = -w_j / (W_j W_{j-1}) = (-0.75, 0.1 / 0.56); p0' = 2; c' = -c / W_2.
    """
    pi = PrandtlIshlinskii([0.2, 0.5], [0.3, -0.1], linear_weight=0.5, offset=0.25)
    inv = pi.inverse()
    np.testing.assert_allclose(inv.thresholds, [0.5 * 0.2, 0.5 * 0.5 + 0.3 * 0.3], **CLOSED_FORM)
    np.testing.assert_allclose(inv.play_weights, [-0.3 / (0.8 * 0.5), 0.1 / (0.7 * 0.8)], **CLOSED_FORM)
    np.testing.assert_allclose([inv.linear_weight, inv.offset], [2.0, -0.25 / 0.7], **CLOSED_FORM)


def test_pi_inverse_state_after_a_history_and_the_round_trip():
    """z'_j = W_j z_j + sum_{i>j} w_i z_i + c (z_0 = u), then PI^-1[PI[u]] = u from that state."""
    pi = PrandtlIshlinskii([0.2, 0.5], [0.3, -0.1], linear_weight=0.5, offset=0.25)
    s = pi.initial_state()
    for v in (1.3, -0.4, 0.7):
        _, s = pi.step(v, s)
    z1, z2 = s.values
    si = pi.inverse_state(s)
    np.testing.assert_allclose(si.values, [0.8 * z1 - 0.1 * z2 + 0.25, 0.7 * z2 + 0.25], **CLOSED_FORM)
    t = np.arange(40.0)
    u = 1.2 * np.sin(0.37 * t) + 0.2 * np.cos(1.3 * t)
    y = pi.simulate(t, u, initial_state=s).outputs[0]
    back = pi.inverse().simulate(t, y, initial_state=si).outputs[0]
    np.testing.assert_allclose(back, u, rtol=0, atol=1e-13)


def test_envelope_inverse_with_a_rate_and_a_centre():
    env = Envelope(scale=2.0, rate=3.0, center=0.5, offset=0.1)
    u = np.linspace(-0.2, 1.1, 14)
    g = 0.1 + 2.0 * np.tanh(3.0 * (u - 0.5))
    np.testing.assert_allclose(env.evaluate(u), g, **CLOSED_FORM)
    np.testing.assert_allclose(env.invert(g), u, rtol=0, atol=1e-13)


@pytest.mark.parametrize(("gap", "ok"), [(0.3, True), (0.39, True), (0.41, False)])
def test_generalised_play_admits_envelope_gaps_up_to_twice_the_first_threshold(gap, ok):
    """r_1 = 0.2: a gap gamma_l - gamma_u of 0.3 or 0.39 (between r_1 and 2 r_1) is a valid play."""
    load = Envelope(scale=1.0, rate=1.0, offset=gap)
    unload = Envelope(scale=1.0, rate=1.0)
    kw = dict(linear_weight=0.1, input_range=(-2.0, 2.0), loading_envelope=load, unloading_envelope=unload)
    if ok:
        m = PrandtlIshlinskii([0.2, 0.6], [0.5, 0.4], **kw)
        assert m.generalized
    else:
        with pytest.raises(hk.ParameterError, match="thresholds"):
            PrandtlIshlinskii([0.2, 0.6], [0.5, 0.4], **kw)


def test_default_thresholds_and_relay_grid_by_hand():
    from hemkit.classical import default_pi_thresholds, relay_thresholds

    u = np.array([-1.0, 3.0, 0.5])  # span 4: r_i = i 4 / (2 (n + 1))
    np.testing.assert_allclose(default_pi_thresholds(u, 3), [0.5, 1.0, 1.5], **CLOSED_FORM)
    alpha, beta = relay_thresholds(2, (-1.0, 1.0))  # cell centres -0.5, 0.5; alpha >= beta
    np.testing.assert_allclose(alpha, [-0.5, 0.5, 0.5], **CLOSED_FORM)
    np.testing.assert_allclose(beta, [-0.5, -0.5, 0.5], **CLOSED_FORM)


def test_fit_pi_recovers_a_known_operator_from_its_record():
    """Noise-free record of a PI operator whose thresholds are the fit's: exact weights."""
    from hemkit.classical import fit_pi

    r = np.array([0.3, 0.7, 1.1])
    truth = PrandtlIshlinskii(r, [0.4, 0.25, 0.1], linear_weight=0.6, offset=0.2)
    t = np.arange(300.0)
    u = 2.0 * np.sin(0.05 * t) * (1 + 0.3 * np.sin(0.011 * t))
    y = truth.simulate(t, u, initial_state="virgin").outputs[0]
    res = fit_pi(u, y, thresholds=r, offset=True)
    np.testing.assert_allclose(res.model.play_weights, [0.4, 0.25, 0.1], rtol=1e-8)
    np.testing.assert_allclose([res.model.linear_weight, res.model.offset], [0.6, 0.2], rtol=1e-8)
    assert res.rms < 1e-9
