"""Rule (2.18) at a tie |E + E_I| = F_c: the state is kept (strict inequalities).

Hand-built grids with integer fields and dyadic weights make the ties exact; the grid rule,
the athermal rates, the threshold model and the adaptive loop's copy of the rule are checked
against tests/naive.py or by hand. See docs/testing.md (tie convention).
"""

import numpy as np
from numpy.testing import assert_array_equal

import hemkit as hk
from hemkit._kernels import threshold as _kt

from . import naive
from .tolerances import KERNEL_VS_NAIVE

# ------------------------------------------------------------------ slow-input rule at a tie

#: Hand-built grid with integer fields [V/m] (exact in binary) and dyadic weights, so that
#: E + E_I lands exactly on +-F_c and every weighted sum is exact in any order.
TIE_COERCIVE = np.array([2.0, 3.0])
TIE_INTERACTION = np.array([-1.0, 0.0, 1.0])
#: inputs hitting E + E_I = +-F_c at several cells (2: E_I = 0 on F_c = 2, E_I = 1 on F_c = 3, ...)
TIE_INPUTS = np.array([0.0, 2.0, 1.0, 3.0, 0.0, -2.0, -1.0, -3.0, 4.0, -4.0])


def _tie_model(preset180):
    grid = hk.Grid.from_nodes(TIE_COERCIVE, [0.5, 0.25], TIE_INTERACTION, [0.25, 0.5, 0.25])
    return hk.Ferroelectric180(preset180.material, None, grid, rates="athermal", method="slow_input")


def test_slow_input_tie_keeps_the_state_exactly_as_naive(preset180):
    """Convention: a tie |E + E_I| = F_c keeps the state (strict (2.18), as the athermal (2.16)).

    Kills ferro180.slow-up-tie / slow-down-tie (>= / <= in evolve180_slow).
    """
    m = _tie_model(preset180)
    x0 = np.full(m.state_shape, 0.5)  # half-switched: a tie that switches is visible either way
    t = np.arange(TIE_INPUTS.size, dtype=float)
    ref_sums, ref_x = naive.simulate_180(m, t, TIE_INPUTS, x0, "athermal", method="slow_input")
    resp = m.simulate(t, TIE_INPUTS, initial_state=x0)
    assert_array_equal(resp.integrals[0], ref_sums)
    assert_array_equal(resp.final_state.fractions, ref_x)
    # by hand, after u = 2 only (E_I, F_c) = (1, 2) switches up; the ties (0, 2), (1, 3) keep 0.5
    one = m.simulate(t[:2], TIE_INPUTS[:2], initial_state=x0).final_state.fractions
    assert_array_equal(one, [[0.5, 0.5], [0.5, 0.5], [1.0, 0.5]])
    # u = -2: only (-1, 2) switches down; (0, 2) and (-1, 3) are ties
    down = m.simulate(t[:2], [0.0, -2.0], initial_state=x0).final_state.fractions
    assert_array_equal(down, [[0.0, 0.5], [0.5, 0.5], [0.5, 0.5]])


def test_athermal_rates_at_a_tie_match_naive(preset180):
    """Implicit Euler with the athermal law (2.16) at ties: no switching, as naive.

    Kills rates.athermal-tie.
    """
    m = _tie_model(preset180)
    m = hk.Ferroelectric180(preset180.material, None, m.grid, rates="athermal")
    x0 = np.full(m.state_shape, 0.5)
    t = 1e-2 * np.arange(TIE_INPUTS.size)
    ref_sums, ref_x = naive.simulate_180(m, t, TIE_INPUTS, x0, "athermal")
    resp = m.simulate(t, TIE_INPUTS, initial_state=x0)
    np.testing.assert_allclose(resp.integrals[0], ref_sums, **KERNEL_VS_NAIVE)
    np.testing.assert_allclose(resp.final_state.fractions, ref_x, **KERNEL_VS_NAIVE)
    one = m.simulate(t[:2], TIE_INPUTS[:2], initial_state=x0).final_state.fractions
    assert_array_equal(one[:2], 0.5)  # E_I = -1, 0 at u = 2: inside or on F_c, rates zero
    assert one[2, 1] == 0.5 and one[2, 0] > 0.5  # (1, 3) is a tie; (1, 2) switches up


def test_threshold_rule_agrees_with_the_grid_rule_off_the_boundary(preset180):
    """The O(N_c) thresholds bound the grid's switched set; a cell on the boundary keeps its state.

    Same convention as the grid rule: the threshold f_k separates x+ = 1 (E_I > f_k) from 0
    (E_I < f_k); the point E_I = f_k carries no interaction mass in the O(N_c) model, and on a
    grid it keeps its previous value. Kills threshold.clip-* and the grid tie mutants.
    """
    m = _tie_model(preset180)
    t = np.arange(2, dtype=float)
    ei = TIE_INTERACTION[:, None]
    for start in ("poled", "poled_negative"):
        state = m.initial_state(start)
        f = np.full(TIE_COERCIVE.size, -np.inf if start == "poled" else np.inf)
        for u in TIE_INPUTS[1:]:
            prev = state.fractions.copy()
            state = m.simulate(t, [0.0, u], initial_state=state).final_state
            sums = np.empty(2)
            _kt.evolve_threshold(np.array([0.0, u]), f, TIE_COERCIVE, np.ones(2), 1, -10.0, 10.0,
                                 np.zeros(1), np.ones(1), np.zeros(1), 1.0, np.zeros(2), sums)  # fmt: skip
            x = state.fractions
            above, below, on = ei > f[None, :], ei < f[None, :], ei == f[None, :]
            assert (x[above] == 1.0).all() and (x[below] == 0.0).all(), (start, u)
            assert_array_equal(x[on], prev[on])


def test_threshold_one_step_clip_at_a_fixed_input(preset180):
    """One step at a fixed field: f <- clip(f, -F_c - u, F_c - u), exactly (ties included).

    Kills threshold.clip-sign / clip-swap (a sign slip in the clip range).
    """
    m = hk.SlowInputFerroelectric180(preset180.material, preset180.densities, n_coercive=4)
    fc = m.coercive_nodes
    u = 3.0e5
    top, bottom = fc - u, -fc - u
    cases = {
        "above": top + 1e5,
        "on top": top,
        "inside": 0.5 * (top + bottom),
        "on bottom": bottom,
        "below": bottom - 1e5,
    }
    for name, f in cases.items():
        _, new = m.step(u, hk.ThresholdState(np.array(f)))
        assert_array_equal(new.thresholds, np.clip(f, bottom, top), err_msg=name)
    # the same through simulate, from the named states
    up = m.simulate([0.0, 1.0], [0.0, u], "poled_negative").final_state.thresholds
    dn = m.simulate([0.0, 1.0], [0.0, u], "poled").final_state.thresholds
    assert_array_equal(up, top)
    assert_array_equal(dn, bottom)


def test_adaptive_plant_rule_at_a_tie():
    """The adaptive loop's own copy of rule (2.18): strict at ties, commit and read-only evaluation.

    Kills adaptive.commit-slow-tie / adaptive.eval-slow-tie.
    """
    from hemkit._kernels import adaptive as _ka

    ei, fc = TIE_INTERACTION, TIE_COERCIVE
    fi, fcb = np.ones((1, ei.size)), np.ones((1, fc.size))
    w = np.full(ei.size * fc.size, 0.25)
    for u in TIE_INPUTS[1:]:
        x = np.full(ei.size * fc.size, 0.5)
        ee = ei[:, None] + u
        want = np.where(ee > fc[None, :], 1.0, np.where(ee < -fc[None, :], 0.0, 0.5)).reshape(-1)
        params = np.array([1.0, 0.0, 0.0])  # packed (scale, c1, c2); unused by the slow-input rule
        got = _ka.eval_weighted(u, x, ei, fc, w, _ka.SLOW_INPUT, 2, params, 1.0, 0.0, 1.0, np.zeros((1, 2)))
        assert got == float(w @ want), u
        reg = np.empty(1)
        _ka.commit_regressors(u, x, ei, fc, fi, fcb, _ka.SLOW_INPUT, 2, params, 1.0, 0.0, 1.0,
                              np.zeros((1, 2)), np.empty(1), reg)  # fmt: skip
        assert_array_equal(x, want)
        assert reg[0] == want.sum()
