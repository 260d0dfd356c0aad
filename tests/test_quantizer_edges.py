"""The quantized input range at its ends: clamping one level past each end.

Inputs 0.6 and 1.4 steps beyond the range must act exactly as the end levels, in the
quantizer, the table simulate, the streaming stepper and the inverse. (Split from the former
tests/test_mutation_gaps.py, issue 17; each docstring names the mutant it kills.)
"""

import warnings

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import hemkit as hk
from hemkit.models.realtime import TableStepper

# ------------------------------------------------------------------ quantizer at the range ends


def _table_model(preset, cls):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return cls.from_preset(preset, grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")


def _edge_inputs(q):
    """0.6 and 1.4 steps beyond each end, and the end levels they must clamp to."""
    s = q.step
    beyond = np.array([q.maximum + 0.6 * s, q.maximum + 1.4 * s, q.minimum - 0.6 * s, q.minimum - 1.4 * s])
    ends = np.array([q.maximum, q.maximum, q.minimum, q.minimum])
    return beyond, ends


def test_quantizer_clamps_just_beyond_each_end(preset180):
    """Kills cells.quantize-upper-clamp / -lower-clamp (clamping one level too late)."""
    q = _table_model(preset180, hk.Ferroelectric180).table.inputs
    beyond, _ = _edge_inputs(q)
    levels, clamped = q.quantize(beyond)
    assert_array_equal(levels, [q.n_levels - 1, q.n_levels - 1, 0, 0])
    assert clamped == 4
    inside = np.array([q.maximum - 0.4 * q.step, q.minimum + 0.4 * q.step])
    levels, clamped = q.quantize(inside)
    assert_array_equal(levels, [q.n_levels - 1, 0])
    assert clamped == 0


@pytest.mark.parametrize("kind", ["ferro180", "ferro90"])
def test_table_simulate_beyond_the_ends_equals_the_end_levels(kind, preset180, preset90):
    """Table simulate: the same state and integrals as at the end level, clamps counted."""
    preset, cls = (preset180, hk.Ferroelectric180) if kind == "ferro180" else (preset90, hk.Ferroelectric90)
    m = _table_model(preset, cls)
    q = m.table.inputs
    beyond, ends = _edge_inputs(q)
    t = m.dt * np.arange(5)
    with pytest.warns(hk.HemkitWarning, match="4 input sample"):
        got = m.simulate(t, np.concatenate([[0.0], beyond]), "depoled")
    ref = m.simulate(t, np.concatenate([[0.0], ends]), "depoled")
    assert got.n_clamped == 4 and ref.n_clamped == 0
    assert_array_equal(got.quantized_inputs, ref.quantized_inputs)
    assert_array_equal(got.integrals, ref.integrals)
    assert_array_equal(got.final_state.fractions, ref.final_state.fractions)


@pytest.mark.parametrize("kind", ["ferro180", "ferro90"])
def test_table_stepper_beyond_the_ends_equals_the_end_levels(kind, preset180, preset90):
    """TableStepper (stream_step kernels): same state as at the end level, clamps counted."""
    preset, cls = (preset180, hk.Ferroelectric180) if kind == "ferro180" else (preset90, hk.Ferroelectric90)
    m = _table_model(preset, cls)
    beyond, ends = _edge_inputs(m.table.inputs)
    a = TableStepper(m, "depoled")
    b = TableStepper(m, "depoled")
    for u_out, u_end in zip(beyond, ends, strict=True):
        a.step(u_out)
        b.step(u_end)
        assert_array_equal(a.snapshot().fractions, b.snapshot().fractions)
    assert a.n_clamped == 4 and b.n_clamped == 0


def test_inverse_beyond_reach_ends_on_the_end_levels(preset180):
    """Infeasible targets above and below: the end levels, and the state they produce."""
    m = _table_model(preset180, hk.Ferroelectric180)
    q = m.table.inputs
    t = m.dt * np.arange(5)
    targets = np.array([0.0, 5.0, 5.0, -5.0, -5.0])  # C/m^2, far beyond +-P_R
    with pytest.warns(hk.HemkitWarning, match="infeasible"):
        resp = hk.invert(m, t, targets, initial_state="depoled")
    assert resp.infeasible[1:].all()
    assert_array_equal(resp.levels[1:], [q.n_levels - 1, q.n_levels - 1, 0, 0])
    ends = np.concatenate([[0.0], q.levels[resp.levels[1:]]])
    ref = m.simulate(t, ends, "depoled")
    assert_array_equal(resp.final_state.fractions, ref.final_state.fractions)
