"""API hardening (issue 10, API part): clear ParameterErrors instead of TypeError/NaN."""

import warnings

import numpy as np
import pytest

import hemkit as hk


@pytest.fixture(scope="module")
def table180():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")


@pytest.mark.parametrize("bad", [[1e6], None, "1e6", np.array([1e6, 2e6]), True, {"u": 1.0}])
def test_table_stepper_rejects_non_scalars(table180, bad):
    s = hk.TableStepper(table180)
    with pytest.raises(hk.ParameterError, match="u must be one real number"):
        s.step(bad)
    assert s.n_steps == 0  # nothing was applied


def test_table_stepper_accepts_numpy_scalars(table180):
    a, b = hk.TableStepper(table180), hk.TableStepper(table180)
    assert a.step(np.float64(1e5)) == b.step(np.array(1e5)) == hk.TableStepper(table180).step(100000)


def _nan_state(m):
    x = m.initial_state("depoled").fractions.copy()
    x[1, 2] = np.nan
    return hk.HemState(x)


@pytest.mark.parametrize("kind", ["ferro180", "ferro90"])
def test_user_built_state_with_nan_is_rejected(kind):
    cls = hk.Ferroelectric180 if kind == "ferro180" else hk.Ferroelectric90
    m = cls.from_preset(grid=hk.GridParams(8, 8), dt=1e-3)
    bad = _nan_state(m)
    t = np.array([0.0, 1e-3])
    with pytest.raises(hk.ParameterError, match=r"state.fractions must be finite; entry .* is nan"):
        m.simulate(t, [0.0, 1e5], initial_state=bad)
    with pytest.raises(hk.ParameterError, match="finite"):
        m.step(1e5, bad)
    with pytest.raises(hk.ParameterError, match="finite"):
        m.step_outputs([1e5], bad)
    with pytest.raises(hk.ParameterError, match="finite"):
        m.integrals(bad)
    good = m.initial_state("depoled")
    good.previous = np.full(m.state_shape, np.inf)
    good.previous_step = 1e-3
    with pytest.raises(hk.ParameterError, match="state.previous must be finite"):
        m.step(1e5, good)
    with pytest.raises(hk.ParameterError, match="array of fractions|must be finite"):
        m.initial_state(bad.fractions)


def test_table_stepper_rejects_a_nan_state(table180):
    s = hk.TableStepper(table180)
    with pytest.raises(hk.ParameterError, match="finite"):
        s.restore(_nan_state(table180))
    with pytest.raises(hk.ParameterError, match="finite"):
        hk.TableStepper(table180, _nan_state(table180))


def test_bdf2_rejects_step_ratios_outside_its_stable_range():
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), method="bdf2", dt=1e-3)
    t = np.array([0.0, 1e-3, 1e-3 + 1e-2])  # ratio 10
    msg = r"1 \+ sqrt\(2\) = 2\.41421; a step of 0\.01 s after one of 0\.001 s has ratio 10"
    with pytest.raises(hk.ParameterError, match=msg):
        m.simulate(t, [0.0, 1e5, 2e5])
    # a state whose previous step was 1e-300 s: ratio 1e297 (returned NaN before)
    s = m.initial_state("depoled")
    s.previous, s.previous_step = s.fractions.copy(), 1e-300
    with pytest.raises(hk.ParameterError, match="2.41421"):
        m.step(1e6, s)
    with pytest.raises(hk.ParameterError, match="2.41421"):
        m.step_outputs([1e6], s)
    # ratios inside the range are fine, and implicit Euler has no such limit
    ok = m.simulate(np.array([0.0, 1e-3, 3.4e-3]), [0.0, 1e5, 2e5])
    assert np.isfinite(ok.polarization).all()
    ie = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8))
    assert np.isfinite(ie.simulate(t, [0.0, 1e5, 2e5]).polarization).all()
    m90 = hk.Ferroelectric90.from_preset(grid=hk.GridParams(8, 8), method="bdf2")
    with pytest.raises(hk.ParameterError, match="2.41421"):
        m90.simulate(t, [0.0, 1e5, 2e5])
