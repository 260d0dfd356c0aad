"""hk.invert and InverseCompensator on models without a table binding (hemkit.inverse.contract)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk

from .tolerances import STEP_VS_SIMULATE


def _pi(**kw):
    return hk.PrandtlIshlinskii([0.5, 1.0], [0.4, 0.2], linear_weight=1.0, **kw)


def _signal(n=201):
    t = np.linspace(0.0, 1.0, n)
    return t, 1.5 * np.sin(2 * np.pi * t) + 0.3 * np.sin(2 * np.pi * 5 * t)


def test_hk_invert_takes_a_classical_model_and_recovers_its_input():
    """Exact oracle: the PI output is strictly increasing in u (p0 = 1 > 0), so the inverse is
    unique and the levels found lie within one level of the true input."""
    m = _pi(input_range=(-2.0, 2.0))
    t, u = _signal()
    y = m.simulate(t, u).outputs[0]
    resp = hk.invert(m, t, y)
    step = 4.0 / 4096
    err = np.abs(resp.inputs[1:] - u[1:])
    assert err.max() <= step and err.max() > 0.01 * step
    assert not resp.infeasible.any() and resp.worst_case_calls == 13
    assert_allclose(m.simulate(t, resp.inputs).outputs[0][1:], resp.outputs[1:], **STEP_VS_SIMULATE)


def test_hk_invert_equals_the_models_own_invert():
    m = _pi(input_range=(-2.0, 2.0))
    t, u = _signal(61)
    y = m.simulate(t, u).outputs[0]
    a = hk.invert(m, t, y, n_levels=257, input_range=(-1.9, 1.9))
    b = m.invert(t, y, n_levels=257, input_range=(-1.9, 1.9))
    np.testing.assert_array_equal(a.inputs, b.inputs)
    np.testing.assert_array_equal(a.outputs, b.outputs)


@pytest.mark.parametrize("which", ["pi", "preisach"])
def test_the_compensator_of_a_classical_model_streams_its_batch_inverse(which):
    if which == "pi":
        m = _pi(input_range=(-2.0, 2.0))
    else:
        m = hk.PreisachModel(np.tril(np.ones((8, 8))), (-2.0, 2.0), linear_weight=0.5)
    t, u = _signal(41)
    y = m.simulate(t, u).outputs[0]
    batch = hk.invert(m, t, y, n_levels=513)
    comp = hk.InverseCompensator(m, n_levels=513)
    got = np.array([comp.step(v) for v in y[1:]])
    np.testing.assert_array_equal(got, batch.inputs[1:])
    assert comp.worst_case_calls == batch.worst_case_calls == 10  # ceil(log2(514))


def test_a_non_finite_range_is_a_parameter_error_not_nans():
    """The PI default input_range is (-inf, inf): every sample used to come back NaN."""
    m = _pi()
    t, u = _signal(21)
    y = m.simulate(t, u).outputs[0]
    with pytest.raises(
        hk.ParameterError, match=r"input_range must be finite .*\(the model's own input_range\)"
    ):
        hk.invert(m, t, y)
    with pytest.raises(hk.ParameterError, match="input_range must be finite"):
        hk.InverseCompensator(m)
    with pytest.raises(hk.ParameterError, match="input_range must be finite"):
        hk.invert(_pi(input_range=(-2.0, 2.0)), t, y, input_range=(-2.0, np.nan))
    resp = hk.invert(m, t, y, input_range=(-2.0, 2.0))  # an explicit finite range works
    assert np.isfinite(resp.inputs).all()


def test_table_models_keep_their_own_levels():
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 64), dt=1e-3, table="shifted")
    t = np.arange(5) * 1e-3
    with pytest.raises(hk.ParameterError, match="n_levels applies to models without a look-up table"):
        hk.invert(m, t, np.full(5, 0.1), n_levels=65)
    with pytest.raises(hk.ParameterError, match="input_range"):
        hk.invert(m, t, np.full(5, 0.1), input_range=(-np.inf, 1e6))


def test_compensators_copy_as_their_own_class():
    """__new__ dispatches on the model only for a new compensator, not when copy re-creates one."""
    import copy

    table = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 64), dt=1e-3, table="shifted")
    assert type(copy.deepcopy(hk.InverseCompensator(table))) is hk.InverseCompensator
    comp = hk.InverseCompensator(_pi(input_range=(-2.0, 2.0)))
    comp.step(0.5)
    twin = copy.deepcopy(comp)
    assert type(twin) is type(comp) is hk.inverse.ContractCompensator
    assert twin.step(0.7) == comp.step(0.7)  # independent states, same answer
    assert twin.step(-0.4) == comp.step(-0.4)


def test_contract_compensator_refuses_the_tracking_search_and_copies_keep_it():
    """search='tracking' needs the flat buffer: a contract model says so by name; a table
    compensator built with it deep-copies with it (same inputs from the copy)."""
    import copy

    with pytest.raises(hk.ParameterError, match="search='tracking' needs a table-driven"):
        hk.InverseCompensator(_pi(input_range=(-2.0, 2.0)), search="tracking")
    with pytest.raises(hk.ParameterError, match="unknown search 'newton'"):
        hk.InverseCompensator(_pi(input_range=(-2.0, 2.0)), search="newton")
    table = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 64), dt=1e-3, table="shifted")
    comp = hk.InverseCompensator(table, initial_state="poled", search="tracking")
    comp.step(0.2)
    twin = copy.deepcopy(comp)
    assert twin.search == "tracking"
    assert [twin.step(v) for v in (0.25, 0.1)] == [comp.step(v) for v in (0.25, 0.1)]
