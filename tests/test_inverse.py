import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit.signals import biased_minor_loops, creep_signal


@pytest.fixture(scope="module")
def m180():
    return hk.Ferroelectric180.from_preset(grid=hk.GridParams(16, 32), dt=0.05, table="shifted")


@pytest.fixture(scope="module")
def m90():
    return hk.Ferroelectric90.from_preset(grid=hk.GridParams(16, 32), dt=1e-3, table="shifted")


@pytest.fixture(scope="module")
def sma():
    p = hk.load_preset("sma_niti_illustrative")
    # sharp variant choice (orientation_stress = 0): the strain is then monotone in T above
    # monotone_temperature_min; with the preset's partial orientation the unfavoured variant
    # reverts first on heating under load (docs/sma-model.md sec. 6)
    p = dataclasses.replace(p, material=dataclasses.replace(p.material, orientation_stress=0.0))
    return hk.ShapeMemoryAlloy.from_preset(
        p, grid=hk.GridParams(8, 8), table="rates", input_set=p.input, dt=0.5
    )


def test_biased_minor_loop_signal_matches_inputs_md():
    t, e = biased_minor_loops()
    assert e.size == 1461 and t[1] == pytest.approx(0.05)
    assert e[0] == 0.0 and e[-1] == pytest.approx(-2e6) and e.max() == pytest.approx(2e6)


@pytest.mark.parametrize("warm", [False, True])
def test_180_inverse_is_exact_on_biased_minor_loops(m180, warm):
    t, e = biased_minor_loops()
    ref = m180.simulate(t, e, "poled")
    r = hk.invert(m180, t, ref.polarization, initial_state="poled", warm_start=warm)
    assert r.exact[1:].all() and not r.infeasible.any()
    assert np.abs(r.residuals[1:]).max() < 1e-15
    check = m180.simulate(t, r.inputs, "poled")
    assert_allclose(check.polarization[1:], ref.polarization[1:], rtol=0, atol=1e-14)
    assert_allclose(r.inputs[1:], e[1:], rtol=0, atol=1e-6)  # V/m
    assert r.forward_calls.max() <= r.worst_case_calls == 9


def test_180_inverse_with_creep():
    """Creep needs rates capped near 1/tau: with the thermally activated Smith fit every cell
    above threshold relaxes in < 1 ms (measured creep < 1e-6 C/m^2 at 80x80), so the
    rate-limited athermal law of the same material carries the creep case."""
    m = hk.Ferroelectric180.from_preset(
        grid=hk.GridParams(16, 32), dt=5e-3, table="shifted", rates="athermal"
    )
    t, e = creep_signal(m.material.relaxation_time, 5e-3)
    ref = m.simulate(t, e)
    held = np.flatnonzero(e == 0.3e6)
    first_hold = held[: held.size // 2]
    assert np.ptp(ref.polarization[first_hold]) > 1e-4  # P creeps at constant field
    r = hk.invert(m, t, ref.polarization)
    assert np.abs(r.residuals[1:]).max() < 1e-15 and r.exact[1:].all()
    assert_allclose(m.simulate(t, r.inputs).polarization[1:], ref.polarization[1:], atol=1e-14)


def test_warm_start_saves_calls_on_smooth_references(m180):
    t = 0.05 * np.arange(400)
    saving = {}
    for period in (10.0, 40.0):  # ~3 and ~1 levels per step at the zero crossings
        ref = m180.simulate(t, 1.5e6 * np.sin(2 * np.pi * t / period)).polarization
        cold = hk.invert(m180, t, ref)
        warm = hk.invert(m180, t, ref, warm_start=True)
        assert_allclose(warm.inputs, cold.inputs, rtol=0, atol=1e-6)  # same answers
        assert warm.exact[1:].all() and warm.forward_calls.max() <= 9
        saving[period] = warm.mean_forward_calls / cold.mean_forward_calls
    assert saving[10.0] < 0.8 and saving[40.0] < 0.6


def test_90_strain_inverse_on_unipolar_minor_loops(m90):
    t = 1e-3 * np.arange(600)
    e = 1e6 + 0.9e6 * np.sin(2 * np.pi * 3 * t) * np.exp(-t)
    ref = m90.simulate(t, e)
    r = hk.invert(m90, t, ref.strain)
    assert r.output_name == "strain" and (r.inputs >= 0).all()
    # strain is linear in E through d E int(x+ - x-): the exact correction applies too
    assert np.abs(r.residuals[1:]).max() < 1e-18
    assert_allclose(m90.simulate(t, r.inputs).strain[1:], ref.strain[1:], rtol=0, atol=1e-17)
    loose = hk.invert(m90, t, ref.strain, exact=False, ytol=0.0)
    quant = np.abs(np.diff(m90.table.inputs.levels[:2]))[0]
    assert np.abs(loose.inputs[1:] - e[1:]).max() <= 0.5 * quant + 1e-6


def test_90_polarization_inverse(m90):
    t = 1e-3 * np.arange(300)
    ref = m90.simulate(t, 1.8e6 * np.sin(2 * np.pi * 4 * t))
    r = hk.invert(m90, t, ref.polarization, output="polarization")
    assert np.abs(r.residuals[1:]).max() < 1e-15


def test_sma_temperature_inverse_major_and_minor_loops(sma):
    t = 0.5 * np.arange(240)
    temp = 340 + 50 * np.cos(2 * np.pi * t / 60.0) + 8 * np.sin(2 * np.pi * t / 7.0)
    q = sma.temperature_levels
    temp_q = q.levels[q.quantize(temp)[0]]
    for sigma in (2e8, 3e8):
        u = np.vstack([np.full(t.size, sigma), temp_q])
        ref = sma.simulate(t, u, "martensite_plus")
        r = hk.invert(sma, t, ref.strain, initial_state="martensite_plus", stress=sigma)
        # strain depends on T only through the quantized levels: exact up to ties
        assert np.abs(r.residuals[1:]).max() < 1e-12
        check = sma.simulate(t, np.vstack([np.full(t.size, sigma), r.inputs]), "martensite_plus")
        assert_allclose(check.strain[1:], ref.strain[1:], atol=1e-12)
        assert r.forward_calls.max() <= r.worst_case_calls


def test_infeasible_targets_saturate_and_are_flagged(m180):
    t = 0.05 * np.arange(5)
    with pytest.warns(hk.HemkitWarning, match="infeasible"):
        r = hk.invert(m180, t, [0.0, 0.9, -0.9, 0.0, 5.0])
    assert r.infeasible.tolist() == [False, True, True, False, True]
    q = m180.table.inputs
    assert r.inputs[1] >= q.maximum - 0.5 * q.step and r.inputs[2] <= q.minimum + 0.5 * q.step


def test_rate_limit_makes_fast_targets_infeasible():
    # rates capped at 1/tau (athermal law): one 10 µs step switches at most dt/tau = 1.4e-4
    m = hk.Ferroelectric180.from_preset(
        grid=hk.GridParams(16, 32), dt=1e-5, table="shifted", rates="athermal"
    )
    t = 1e-5 * np.arange(4)
    with pytest.warns(hk.HemkitWarning):
        r = hk.invert(m, t, [0.3, -0.3, -0.3, -0.3], initial_state="poled")
    assert r.infeasible[1:].all()  # one 10 µs step cannot switch the poled material


@settings(deadline=None, max_examples=25)
@given(st.lists(st.floats(-0.6, 0.6), min_size=1, max_size=6), st.booleans(), st.integers(1, 4))
def test_forward_calls_never_exceed_the_bound(targets, warm, half):
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(4, 16), dt=0.05, table="shifted")
    t = 0.05 * np.arange(len(targets) + 1)
    with np.errstate(all="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = hk.invert(m, t, [0.0, *targets], warm_start=warm, warm_half_width=half)
    assert r.forward_calls[1:].max() <= hk.worst_case_forward_calls(257) == 9
    # the worst case is attained: a saturating target needs n + 1 evaluations
    assert not r.nonmonotone.any()


def test_worst_case_is_n_plus_one_at_the_ends(m180):
    t = 0.05 * np.arange(3)
    with pytest.warns(hk.HemkitWarning):
        r = hk.invert(m180, t, [0.0, 2.0, 2.0])
    assert r.forward_calls[1:].tolist() == [9, 9]


def test_non_monotone_bracket_is_detected_and_flagged(m90):
    """Strain from a state with negative net polarization decreases with E (Remark 6)."""
    t = 1e-3 * np.arange(3)
    neg = m90.initial_state("poled_negative")
    levels = np.linspace(0, 2e6, 129)
    eps = m90.step_outputs(levels, neg)[1]
    assert (np.diff(eps) < 0).all()  # decreasing: the increasing-output bisection is wrong here
    target = 0.5 * (eps[40] + eps[41])
    with pytest.warns(hk.HemkitWarning, match="non-monotone"):
        r = hk.invert(m90, t, [0.0, target, target], initial_state=neg)
    assert r.nonmonotone[1]
    # the best input evaluated is returned: never worse than the first (centre) evaluation
    assert abs(r.residuals[1]) <= abs(eps[64] - target) + 1e-15
    check = m90.simulate(t[:2], r.inputs[:2], neg).strain[1]
    assert check == pytest.approx(r.outputs[1], abs=1e-15)


def test_compensator_matches_batch_and_restores(m180):
    t, e = biased_minor_loops()
    t, e = t[:120], e[:120]
    ref = m180.simulate(t, e, "poled").polarization
    batch = hk.invert(m180, t, ref, initial_state="poled", warm_start=True)
    comp = hk.InverseCompensator(m180, initial_state="poled", warm_start=True)
    us = [comp.step(v) for v in ref[1:]]
    assert_allclose(us, batch.inputs[1:], rtol=0, atol=1e-9)
    snap = comp.snapshot()
    a = comp.step(0.2)
    comp.restore(snap)
    assert comp.step(0.2) == a
    assert comp.last["forward_calls"] <= comp.worst_case_calls


def test_inverse_errors(m180, m90, sma):
    t = 0.05 * np.arange(3)
    with pytest.raises(hk.ParameterError, match=r"targets must be finite; targets\[1\]"):
        hk.invert(m180, t, [0.0, np.nan, 0.0])
    with pytest.raises(hk.ParameterError, match="targets has 2 samples"):
        hk.invert(m180, t, [0.0, 0.1])
    with pytest.raises(hk.ParameterError, match="table="):
        hk.invert(hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8)), t, [0, 0, 0])
    with pytest.raises(hk.ParameterError, match="Remark 6"):
        hk.invert(m90, 1e-3 * np.arange(3), [0, 0, 0], input_range=(-1e6, 1e6))
    with pytest.raises(hk.ParameterError, match="uniform steps"):
        hk.invert(m180, [0.0, 0.05, 0.2], [0, 0, 0])
    with pytest.raises(hk.ParameterError, match="not monotone in T below"):
        unloaded = hk.ShapeMemoryAlloy.from_preset(
            grid=hk.GridParams(8, 8), table="rates", input_set=hk.SmaInputParams(273.0, 400.0, 16), dt=0.5
        )  # at zero stress the layers with sigma_I < 0 form M- below ~320 K
        hk.invert(unloaded, [0.0, 0.5, 1.0], [0.0] * 3, stress=0.0, input_range=(273.0, 400.0))
    with pytest.raises(hk.ParameterError, match="not a tabulated stress"):
        hk.invert(sma, [0.0, 0.5, 1.0], [0.05] * 3, stress=1.5e8)
    with pytest.raises(hk.ParameterError, match="needs the"):
        hk.invert(sma, [0.0, 0.5, 1.0], [0.05] * 3)
    with pytest.raises(hk.ParameterError, match="'polarization'"):
        hk.invert(m180, t, [0, 0, 0], output="strain")
