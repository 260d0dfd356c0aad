"""The bender's tracking figures hand-computed on a 16-sample record (issue 22).

Oracle: the definitions of :class:`hemkit.bender.TrackingMetrics` evaluated by hand on a record
built so that each one is decided by a different sample: the largest error sits exactly at
``t_start``, the mean error is not zero, the largest error is negative, an edge lies before
``t_start``, a later level is higher than an earlier overshoot window, the uncertain term
exceeds its bound with both signs and the controller runs every other sample.
"""

import math

import numpy as np
import pytest

from hemkit.bender import BenderResponse, tracking_metrics
from hemkit.exceptions import ParameterError

T = np.arange(16) / 10.0  # 0.3 is exactly T[3]
REF = np.array([5, 5, 10, 10, 20, 20, 20, 20, 12, 12, 12, 12, 25, 25, 25, 25], float)
ANGLE = np.array([5, 6, 8, 4, 15, 23, 21, 19.5, 14, 10.5, 9.8, 12.5, 22, 25.4, 25.1, 24.9])
CURRENT = np.array([0, 0.5, 0.7, 0.2, 0.9, 0.9, 0.4, 0.4, 0.0, 0.1, 0.3, 0.3, 1.0, 0.8, 0.8, 0.6])


def response(info=None):
    z = np.zeros(T.size)
    return BenderResponse(T, ANGLE, z, z, z, CURRENT, measured_angle=ANGLE, reference=REF,
                          info=info or {})  # fmt: skip


def controller_info():
    bound = np.full(T.size, np.nan)
    truth = np.full(T.size, np.nan)
    bound[::2] = [1.0, 1.0, 2.0, 2.0, 1.0, 1.0, 0.5, 0.5]
    truth[::2] = [0.5, -1.5, 2.5, -0.2, -3.0, 0.9, -0.4, 0.6]
    return {"bound": bound, "uncertain_true": truth}


def test_rms_and_max_error_over_the_window_starting_at_t_start():
    m = tracking_metrics(response(), t_start=0.3)
    e = np.array([-6, -5, 3, 1, -0.5, 2, -1.5, -2.2, 0.5, -3, 0.4, 0.1, -0.1])  # samples 3..15
    assert m.rms_error == pytest.approx(math.sqrt(np.sum(e**2) / 13), rel=1e-12)
    assert m.max_error == 6.0  # negative, and exactly at t_start
    # the window starts at the sample t = t_start: a later start drops it
    later = tracking_metrics(response(), t_start=0.35)
    assert later.max_error == 5.0
    assert later.rms_error == pytest.approx(math.sqrt(np.sum(e[1:] ** 2) / 12), rel=1e-12)


def test_overshoot_after_each_edge_until_the_next_one():
    m = tracking_metrics(response(), t_start=0.3)
    # edges at samples 4 (up to 20), 8 (down to 12), 12 (up to 25); the edge at 2 precedes t_start
    assert m.overshoot_up.tolist() == pytest.approx([3.0, 0.4], rel=1e-12)
    assert m.overshoot_down.tolist() == pytest.approx([2.2], rel=1e-12)
    # with t_start = 0 the edge at sample 2 counts: y[2:4] never exceeds 10, so 0 (not negative)
    m0 = tracking_metrics(response(), t_start=0.0)
    assert m0.overshoot_up.tolist() == pytest.approx([0.0, 3.0, 0.4], abs=1e-12)


def test_bound_exceeded_counts_both_signs_over_controller_samples_only():
    m = tracking_metrics(response(controller_info()), t_start=0.3)
    # |d| > b at controller samples: F T T F T F F T -> 4 of 8 (two of them negative d)
    assert m.bound_exceeded == 0.5
    assert math.isnan(tracking_metrics(response(), t_start=0.3).bound_exceeded)


def test_current_chatter_is_the_rms_sample_to_sample_change():
    m = tracking_metrics(response(), t_start=0.3)
    d = np.diff(CURRENT)
    assert m.current_chatter == pytest.approx(math.sqrt(np.sum(d * d) / 15), rel=1e-12)


def test_open_loop_response_is_refused():
    z = np.zeros(T.size)
    with pytest.raises(ParameterError, match="closed-loop"):
        tracking_metrics(BenderResponse(T, ANGLE, z, z, z, CURRENT))
