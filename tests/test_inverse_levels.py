"""The bisection inverse: worst-case call counts, the range ends, the closer level."""

import warnings

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import hemkit as hk


def _table_model(preset, cls):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return cls.from_preset(preset, grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")


# ------------------------------------------------------------------ inverse: bounds


@pytest.mark.parametrize(
    ("n_levels", "calls"), [(1, 1), (2, 2), (3, 2), (7, 3), (8, 4), (255, 8), (256, 9), (257, 9)]
)
def test_worst_case_calls_at_powers_of_two(n_levels, calls):
    """ceil(log2(M + 1)) exactly, also where M + 1 is a power of two. Kills search.ceil-log2."""
    assert hk.worst_case_forward_calls(n_levels) == calls


def test_exact_correction_never_leaves_the_range(preset180):
    """A target 0.8 steps' worth above the top level: infeasible, input inside the top cell.

    The linear correction u* = (y* - A)/B lies beyond the range and must not be accepted.
    Kills inverse.exact-accepts-clamped.
    """
    m = _table_model(preset180, hk.Ferroelectric180)
    q = m.table.inputs
    state = m.initial_state("poled")
    y_top, y_in = m.step_outputs([q.maximum, q.maximum - 0.4 * q.step], state)[0]
    slope = (y_top - y_in) / (0.4 * q.step)
    target = y_top + 0.8 * q.step * slope
    with pytest.warns(hk.HemkitWarning, match="infeasible"):
        resp = hk.invert(m, m.dt * np.arange(2), [0.0, target], initial_state="poled")
    assert resp.infeasible[1] and not resp.exact[1]
    assert resp.levels[1] == q.n_levels - 1
    assert q.maximum <= resp.inputs[1] < q.maximum + 0.5 * q.step


# ------------------------------------------------------------------ bisection: the closer level


def _check_closer_level(m, t, targets, output, lo_level):
    q = m.table.inputs
    resp = hk.invert(m, t, targets, output=output, exact=False)
    assert not resp.exact.any() and not resp.infeasible.any()
    sim = m.simulate(t, resp.inputs)
    assert_array_equal(np.rint((sim.quantized_inputs[0] - q.minimum) / q.step), resp.levels)
    values = q.levels[lo_level:]
    idx = m.output_names.index(output)
    state = m.initial_state()
    n_upper = 0
    for k in range(1, t.size):
        y = m.step_outputs(values, state)[idx]
        err = np.abs(y - targets[k])
        want = lo_level + int(np.argmin(err))
        assert resp.levels[k] == want, (k, resp.levels[k], want)
        n_upper += int(y[want - lo_level] > targets[k])
        state = m.simulate(t[k - 1 : k + 1], resp.inputs[k - 1 : k + 1], initial_state=state).final_state
    assert 0 < n_upper < t.size - 1  # both bracket ends were chosen somewhere


def _noisy_targets(m, t, u, output, lo_level, seed):
    """Forward outputs plus noise of up to 0.45 output steps between levels (no exact hits)."""
    idx = m.output_names.index(output)
    y = m.simulate(t, u).output(output)
    spacing = np.median(
        np.abs(np.diff(m.step_outputs(m.table.inputs.levels[lo_level:], m.initial_state())[idx]))
    )
    return y + np.random.default_rng(seed).uniform(-0.45, 0.45, t.size) * spacing


def test_bisection_picks_the_closer_level_180(preset180):
    """Kills search.choose-always-upper / -always-lower (exact=False: no linear correction)."""
    m = _table_model(preset180, hk.Ferroelectric180)
    t = m.dt * np.arange(25)
    u = 8e5 * np.sin(np.linspace(0, 3 * np.pi, t.size))
    _check_closer_level(m, t, _noisy_targets(m, t, u, "polarization", 0, 17), "polarization", 0)


def test_bisection_picks_the_closer_level_90_strain(preset90):
    m = _table_model(preset90, hk.Ferroelectric90)
    q = m.table.inputs
    t = m.dt * np.arange(20)
    u = 1e6 + 6e5 * np.sin(np.linspace(0, 2 * np.pi, t.size))
    lo = int(np.argmax(q.levels >= 0.0))
    _check_closer_level(m, t, _noisy_targets(m, t, u, "strain", lo, 4), "strain", lo)
