"""Rate-limited SMA temperature inverse (hemkit.inverse.invert_rate_limited).

Oracles: the rate limits themselves (the commanded temperature may not move faster), the
model's own read-only one-step outputs (``step_outputs``, a different kernel from the inverse
loop) for the closest-output choice and a dense search over every level, the forward model
re-run on the commanded temperatures, and the closed-form ramp T_k = T_0 + r k dt through the
flat part of the hysteresis band.
"""

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit.inverse import count_reversals, invert_rate_limited

SIGMA = 1e8
LEVELS = hk.SmaInputParams(273.0, 420.0, 148, (SIGMA,))  # 1 K apart


@pytest.fixture(scope="module")
def sma():
    return hk.ShapeMemoryAlloy.from_preset(grid=hk.GridParams(8, 8), table="rates", input_set=LEVELS)


def reference(t):
    """A strain reference with inner loops inside the major one (5 % down to 0.7 % and back)."""
    knots = np.linspace(t[0], t[-1], 7)
    return np.interp(t, knots, [0.05, 0.01, 0.035, 0.015, 0.04, 0.007, 0.05])


def quiet(fn, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return fn(*args, **kw)


def test_commanded_temperature_respects_unequal_heating_and_cooling_limits(sma):
    t = 0.5 * np.arange(161)
    r = quiet(invert_rate_limited, sma, t, reference(t), heating_rate=3.0, cooling_rate=1.5,
              initial_state="martensite_plus", initial_input=300.0, stress=SIGMA)  # fmt: skip
    rate = np.diff(r.inputs) / np.diff(t)
    assert rate.max() <= 3.0 + 1e-9 and -rate.min() <= 1.5 + 1e-9
    assert rate.max() > 2.9 and -rate.min() > 1.4  # both limits bind somewhere
    assert abs(r.inputs[0] - 300.0) < 1e-12
    # the model driven by the commanded temperatures reproduces the inverse's outputs
    fwd = sma.simulate(t, np.vstack([np.full(t.size, SIGMA), r.inputs]), "martensite_plus")
    assert_allclose(fwd.strain[1:], r.outputs[1:], rtol=0, atol=1e-13)
    assert_allclose(fwd.quantized_inputs[1], LEVELS.temperature_min + r.levels * 1.0, atol=1e-9)


def test_each_step_takes_the_closest_output_the_window_allows(sma):
    """At every step: |y_k - y*_k| <= min over the levels reachable from T_{k-1} (+ ytol)."""
    t = 0.5 * np.arange(41)
    y = reference(t)
    rate = 4.0
    r = quiet(invert_rate_limited, sma, t, y, heating_rate=rate, initial_state="martensite_plus",
              initial_input=330.0, stress=SIGMA, ytol=1e-9)  # fmt: skip
    state = sma.initial_state("martensite_plus")
    for k in range(1, t.size):
        lo = r.inputs[k - 1] - rate * 0.5
        hi = r.inputs[k - 1] + rate * 0.5
        levels = np.arange(273.0, 421.0)
        window = levels[(levels >= np.round(lo) - 1e-9) & (levels <= np.round(hi) + 1e-9)]
        ahead = sma.step_outputs(np.vstack([np.full(window.size, SIGMA), window]), state, 0.5)[0]
        assert abs(r.outputs[k] - y[k]) <= np.abs(ahead - y[k]).min() + 1e-9
        assert np.min(np.abs(ahead - r.outputs[k])) < 1e-12  # it is one of the window's outputs
        state = sma.simulate(t[k - 1 : k + 1], np.vstack([[SIGMA, SIGMA], r.inputs[k - 1 : k + 1]]),
                             state).final_state  # fmt: skip


def test_without_a_binding_limit_it_is_the_dense_closest_level_search(sma):
    """Rates of 1e4 K/s: every level is reachable each step; the choice equals a dense search."""
    t = 0.5 * np.arange(31)
    y = reference(t)
    r = quiet(invert_rate_limited, sma, t, y, heating_rate=1e4, initial_state="martensite_plus",
              stress=SIGMA, ytol=0.0)  # fmt: skip
    levels = np.arange(273.0, 421.0)
    state = sma.initial_state("martensite_plus")
    for k in range(1, t.size):
        ahead = sma.step_outputs(np.vstack([np.full(levels.size, SIGMA), levels]), state, 0.5)[0]
        err = np.abs(ahead - y[k])
        assert abs(r.outputs[k] - y[k]) == pytest.approx(err.min(), abs=1e-13)
        choice = r.levels[k] + 273.0
        state = sma.simulate([0.0, 0.5], np.vstack([[SIGMA, SIGMA], [choice, choice]]), state).final_state


def test_ramps_at_the_full_rate_through_the_flat_band(sma):
    """From oriented martensite at 280 K the strain does not change with T until A_s (~340 K at
    100 MPa): asked for the austenite strain, the heater ramps at exactly r, T_k = 280 + r k dt."""
    t = 0.5 * np.arange(41)
    y = np.full(t.size, 0.002)
    r = quiet(invert_rate_limited, sma, t, y, heating_rate=2.0, cooling_rate=0.5,
              initial_state="martensite_plus", initial_input=280.0, stress=SIGMA)  # fmt: skip
    assert_allclose(r.inputs, 280.0 + 2.0 * t, atol=1e-9)  # 280 -> 320 K, still inside the band
    assert r.limited[1:].all()
    assert count_reversals(r.inputs) == 0
    # the unlimited bisection inverse jumps straight to the hot end instead
    inv = quiet(hk.invert, sma, t, y, initial_state="martensite_plus", stress=SIGMA)
    assert np.abs(np.diff(inv.inputs)).max() > 30.0


def test_tracking_error_falls_as_the_rate_limit_rises(sma):
    t = 0.5 * np.arange(161)
    y = reference(t)
    errs = []
    for rate in (0.5, 2.0, 8.0):
        r = quiet(invert_rate_limited, sma, t, y, heating_rate=rate, initial_state="martensite_plus",
                  initial_input=330.0, stress=SIGMA)  # fmt: skip
        errs.append(r.rms_error)
    assert errs[0] > errs[1] > errs[2]


def test_count_reversals_by_hand():
    assert count_reversals([1, 2, 2, 3, 1, 1, 4, 5, 0]) == 3
    assert count_reversals([1, 1, 1]) == 0
    assert count_reversals([0, 1, 2, 3]) == 0


def test_bad_arguments(sma):
    t = 0.5 * np.arange(5)
    y = np.full(5, 0.03)
    with pytest.raises(hk.ParameterError, match="heating_rate must be > 0"):
        invert_rate_limited(sma, t, y, heating_rate=0.0, stress=SIGMA)
    with pytest.raises(hk.ParameterError, match="cooling_rate"):
        invert_rate_limited(sma, t, y, heating_rate=1.0, cooling_rate=-1.0, stress=SIGMA)
    with pytest.raises(hk.ParameterError, match="stress"):
        invert_rate_limited(sma, t, y, heating_rate=1.0)
    with pytest.raises(hk.ParameterError, match="must match"):
        invert_rate_limited(sma, t, y[:3], heating_rate=1.0, stress=SIGMA)
    with pytest.raises(hk.ParameterError, match="table='rates'"):
        invert_rate_limited(hk.ShapeMemoryAlloy.from_preset(grid=hk.GridParams(8, 8)), t, y,
                            heating_rate=1.0, stress=SIGMA)  # fmt: skip
    with pytest.warns(hk.HemkitWarning, match="rate limits"):
        invert_rate_limited(sma, t, np.full(5, 0.2), heating_rate=1.0, stress=SIGMA)


def _search(outputs, target):
    """Run the shared bisection (``_kernels.search``) over levels with the given outputs."""
    from hemkit._kernels import search as ks

    st = np.zeros(ks.ST_SIZE, dtype=np.int64)
    sf = np.zeros(ks.SF_SIZE)
    ks.search_init(st, sf, len(outputs), -1, False, 0)
    seen = []
    while (lev := ks.search_next(st)) >= 0:
        seen.append(lev)
        ks.search_record(st, sf, lev, outputs[lev], target, 1.0)
    return seen, bool(st[ks.NONMONO]), ks.search_choose(st, sf, target)


def test_non_monotone_bracket_with_an_unreachable_target_is_infeasible():
    """Issue 23: a non-monotone search that ends beyond the top level is flagged infeasible.

    Hand-traced on y = (0, 1, 2, 5, 6, 4, 7, 7.5): the bisection visits 3 (5), then 5 (4 < 5:
    non-monotone), 6, 7. Target 10 lies above every level: infeasible, best level 7. Target
    6.5 is bracketed by levels 5 and 6 after the same non-monotone step: not infeasible.
    """
    y = np.array([0.0, 1.0, 2.0, 5.0, 6.0, 4.0, 7.0, 7.5])
    seen, nonmono, (lev, infeasible) = _search(y, 10.0)
    assert seen == [3, 5, 6, 7] and nonmono
    assert infeasible and lev == 7
    seen, nonmono, (lev, infeasible) = _search(y, 6.5)
    assert seen == [3, 5, 6] and nonmono
    assert not infeasible and lev == 6  # |7 - 6.5| = 0.5 < |4 - 6.5|


def test_every_target_above_the_oriented_martensite_ceiling_is_flagged(sma):
    """Targets above eps_T + sigma/E_M (fully oriented M+) are unreachable: all flagged infeasible."""
    mat = sma.material
    top = (mat.transformation_strain + SIGMA / mat.martensite_modulus) * sma.grid.density_integral
    t = 0.5 * np.arange(40)
    ref = np.where(np.arange(40) % 2 == 0, top + 0.004, 0.5 * top)  # above the ceiling, then inside
    inv = quiet(hk.invert, sma, t, ref, initial_state="martensite_plus", stress=SIGMA)
    above = ref[1:] > top
    assert inv.infeasible[1:][above].all()
    assert not inv.infeasible[1:][~above].any()
