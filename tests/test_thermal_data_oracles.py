"""The bender's ``prepare_thermal_data`` against a hand-smoothed tiny record (issue 22).

Oracle: the centred moving average of ``smooth`` samples with the end values repeated,
computed by hand here (odd and even widths; the even one is where left and right padding
differ), then the nominal bender at the *record's* step driven through those temperatures.
Physical checks: heating through the austenite transformation only removes martensite and
cooling below M_s adds it.
"""

import numpy as np
import pytest

from hemkit.bender import SmaBender, ThermalRecord, prepare_thermal_data
from hemkit.params import GridParams


@pytest.fixture(scope="module")
def nominal():
    return SmaBender.from_preset(grid=GridParams(4, 4), dt=0.05)


def record(temps, dt):
    n = len(temps)
    t = dt * np.arange(n)
    return ThermalRecord(t, np.linspace(0.0, 0.3, n), np.asarray(temps, float), np.zeros(n))


def moving_average(x, w):
    """Centred window: samples k - w//2 .. k + (w - 1 - w//2), indices clamped to the ends."""
    n = len(x)
    return np.array([np.mean([x[min(max(i, 0), n - 1)] for i in range(k - w // 2, k + w - w // 2)])
                     for k in range(n)])  # fmt: skip


def changes_by_hand(bender, temps):
    s = bender.initial_state()
    dm = np.zeros(len(temps))
    for k in range(1, len(temps)):
        m0 = s.martensite
        _, s = bender.step_temperature(float(temps[k]), s)
        dm[k] = s.martensite - m0
    return dm


# a heating ramp through A_s..A_f with alternating +-3 K "noise" and a first sample far off
HEAT = [300.0] + [310.0 + 6.0 * k + (3.0 if k % 2 else -3.0) for k in range(1, 12)]


def test_moving_average_of_the_oracle_itself():
    # the hand oracle on a line: a centred window reproduces it away from the ends
    x = np.arange(10.0)
    assert moving_average(x, 3)[1:-1] == pytest.approx(x[1:-1])
    assert moving_average(x, 4)[2:-1] == pytest.approx(x[2:-1] - 0.5)
    assert moving_average(x, 4)[0] == pytest.approx((0 + 0 + 0 + 1) / 4)


@pytest.mark.parametrize("w", [3, 4])
def test_phase_changes_follow_the_hand_smoothed_temperature(nominal, w):
    rec = record(HEAT, nominal.dt)
    data = prepare_thermal_data(rec, nominal, smooth=w)
    want = changes_by_hand(nominal, moving_average(np.array(HEAT), w))
    assert data.martensite_change == pytest.approx(want, rel=1e-10, abs=1e-14)
    assert data.temperature.tolist() == HEAT  # the raw record is what the heat balance fits
    assert data.dt == nominal.dt and data.T_inf == nominal.thermal.T_inf
    # heating only removes martensite, and something is removed
    assert np.all(data.martensite_change <= 1e-15) and data.martensite_change.sum() < -0.05


def test_the_smoothing_width_matters_for_an_even_window(nominal):
    rec = record(HEAT, nominal.dt)
    a = prepare_thermal_data(rec, nominal, smooth=4).martensite_change
    b = changes_by_hand(nominal, moving_average(np.array(HEAT)[::-1], 4)[::-1])  # the mirrored window
    assert np.max(np.abs(a - b)) > 1e-4  # so the previous test can tell the two windows apart


def test_phase_changes_use_the_records_step_not_the_nominal_one(nominal):
    dt = 0.02
    cool = [360.0 - 5.0 * k for k in range(12)]
    data = prepare_thermal_data(record(cool, dt), nominal, smooth=1)
    want = changes_by_hand(nominal.with_dt(dt), cool)
    assert data.dt == dt
    assert data.martensite_change == pytest.approx(want, rel=1e-10, abs=1e-14)
    # the record starts from the bender's initial state (all M+): at 360 K it first reverts,
    # then cooling below M_s forms martensite again
    dm = data.martensite_change
    assert np.all(dm[1:3] < 0) and np.all(dm[6:] > 0) and dm[6:].sum() > 0.01
    other = changes_by_hand(nominal, cool)
    assert np.max(np.abs(other - want)) > 1e-4  # the step matters on this record
