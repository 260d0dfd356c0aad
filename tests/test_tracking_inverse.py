"""Inversion as tracking control (hemkit.inverse.tracking), against independent oracles:
a brute-force inverse over every level, the closed-form rate-penalised controller of a linear
toy plant (and a naive rollout for the predictive variant), and the reachable output range."""

import numpy as np
import pytest
from numba import njit

import hemkit as hk
from hemkit._kernels import tracking as kt
from hemkit.classical import PrandtlIshlinskii
from hemkit.exceptions import HemkitWarning, ParameterError
from hemkit.inverse.tracking import invert_tracking
from hemkit.tables import QuantizedInputs


@pytest.fixture(scope="module")
def m180():
    q = QuantizedInputs(-2e6, 2e6, 65)
    with pytest.warns(HemkitWarning):  # the 8-node grid truncates the density (renormalized)
        return hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), dt=0.05, table="shifted",
                                               input_set=q)


def _field(n):
    k = np.arange(n)
    return 1.6e6 * np.sin(2 * np.pi * k / 50) * np.exp(-k / 200) + 0.2e6 * np.sin(2 * np.pi * k / 7)


def _brute_force_inverse(model, t, targets, levels):
    """Every level evaluated read-only (step_outputs) per step; the closer end of the bracket."""
    state = model.initial_state("poled")
    u_prev = None
    chosen = []
    for k in range(1, t.size):
        y = model.step_outputs(levels, state, model.dt)[0]
        assert np.all(np.diff(y) > 0)  # the case is monotone in the input, as the oracle needs
        i = int(np.searchsorted(y, targets[k]))  # y[i-1] < y* <= y[i]
        if i == 0:
            lev = 0
        elif i == levels.size:
            lev = levels.size - 1
        else:
            lev = i - 1 if abs(y[i - 1] - targets[k]) <= abs(y[i] - targets[k]) else i
        u = levels[lev]
        state = model.simulate(t[:2], np.array([u if u_prev is None else u_prev, u]), state).final_state
        u_prev = u
        chosen.append(lev)
    return np.array(chosen)


def test_one_step_ahead_is_the_exact_inverse_on_a_monotone_case(m180):
    t = m180.dt * np.arange(121)
    ref = m180.simulate(t, _field(t.size), "poled").polarization
    ref = ref + 2e-4 * np.cos(np.arange(t.size))  # off the levels' outputs: ties cannot occur
    levels = m180.inverse_levels().levels
    oracle = _brute_force_inverse(m180, t, ref, levels)
    r = invert_tracking(m180, t, ref, initial_state="poled", exact=False)
    np.testing.assert_array_equal(r.levels[1:], oracle)
    b = hk.invert(m180, t, ref, initial_state="poled")
    e = invert_tracking(m180, t, ref, initial_state="poled")
    np.testing.assert_array_equal(e.levels, b.levels)
    np.testing.assert_array_equal(e.outputs, b.outputs)  # with the in-level correction too
    # within the quantization: each residual is at most half the output change of one level
    assert not e.infeasible.any() and not e.nonmonotone.any()
    # the search starts from the previous input: fewer evaluations than the cold bisection
    assert e.mean_forward_calls < 0.7 * b.mean_forward_calls
    assert e.forward_calls[1:].min() >= 1


def test_feasibility_flag_on_both_sides_of_the_reachable_range(m180):
    """Reachable: the end levels' outputs extended by the affine term E / eta over half a level
    (the in-level correction may go half a step beyond an end level before it clamps)."""
    state = m180.initial_state("poled")
    q = m180.inverse_levels()
    y_top, y_bottom = m180.step_outputs(np.array([q.maximum, q.minimum]), state, m180.dt)[0]
    half = 0.5 * q.step / m180.material.inverse_susceptibility
    span = y_top - y_bottom
    t = np.array([0.0, m180.dt])
    y0 = m180.simulate(t, np.zeros(2), "poled").polarization[0]
    for y_end, sign, u_end in ((y_top, 1.0, q.maximum), (y_bottom, -1.0, q.minimum)):  # both ends
        inside = invert_tracking(m180, t, [y0, y_end + sign * 0.98 * half], initial_state="poled")
        assert not inside.infeasible[1] and inside.exact[1]
        assert inside.residuals[1] == pytest.approx(0.0, abs=1e-12 * span)
        with pytest.warns(HemkitWarning, match="infeasible"):
            outside = invert_tracking(m180, t, [y0, y_end + sign * (half + 1e-6 * span)],
                                      initial_state="poled")  # fmt: skip
        # saturated: the input at the edge of the end level's cell, its output the edge of the range
        assert outside.infeasible[1]
        assert outside.inputs[1] == pytest.approx(u_end + sign * 0.5 * q.step, abs=1e-6 * q.step)
        assert outside.outputs[1] == pytest.approx(y_end + sign * half, abs=1e-6 * half)


# ------------------------------------------------------------------ linear toy plant
# x_{k+1} = A x_k + C u_l, y_{k+1} = x_{k+1}: slot 0 the level values, slot 1 the state.
A, C = 0.8, 2.0


@njit(inline="always")
def _toy_eval(k, level, lv, x, a2, a3, a4, a5, a6, a7, a8, a9, a10):
    return A * x[0] + C * lv[level], 0.0, 0.0


@njit(inline="always")
def _toy_commit(k, level, flush_now, lv, x, a2, a3, a4, a5, a6, a7, a8, a9, a10):
    x[0] = A * x[0] + C * lv[level]


@njit(inline="always")
def _toy_save(a0, x, a2, a3, a4, a5, a6, a7, a8, a9, a10, buf):
    buf[0] = x[0]


@njit(inline="always")
def _toy_restore(a0, x, a2, a3, a4, a5, a6, a7, a8, a9, a10, buf):
    x[0] = buf[0]


# cached under a name with the toy functions' bytecode digest: editing them compiles anew
_toy_loop = kt.make_tracking_loop(_toy_eval, _toy_commit, _toy_save, _toy_restore, "test_toy")
LV = np.linspace(-1.0, 1.0, 201)  # levels, step 0.01


def _run_toy(targets, rho, horizon=1, window=2, u0=None):
    x = np.zeros(1)
    e = np.zeros(0)
    ints = np.zeros(kt.TI_SIZE, dtype=np.int64)
    ints[[kt.TI_N_LEVELS, kt.TI_M, kt.TI_HORIZON, kt.TI_WINDOW, kt.TI_HAS_U0]] = [
        LV.size, LV.size, horizon, window, u0 is not None]
    flts = np.zeros(kt.TF_SIZE)
    flts[[kt.TF_U_MIN, kt.TF_STEP, kt.TF_DIRECTION, kt.TF_RHO, kt.TF_U0]] = [
        LV[0], LV[1] - LV[0], 1.0, rho, 0.0 if u0 is None else u0]
    kc = np.array([[0.0, 1.0, 0.0, 0.0]])
    mc = np.zeros((1, 4))
    n = targets.size
    out = [np.empty(n), np.empty(n), np.empty(n, dtype=np.int64), np.empty(n, dtype=np.uint8),
           np.empty(n, dtype=np.int64)]
    _toy_loop(LV, x, e, e, e, e, e, e, e, e, e, targets, ints, flts, kc, mc, np.full(2, -1, dtype=np.int64),
              np.empty(1), *out)
    return out


def _nearest(u):
    return int(np.clip(np.rint((u - LV[0]) / (LV[1] - LV[0])), 0, LV.size - 1))


def _one_step_oracle(x, target, u_prev, rho):
    """argmin over levels of (A x + C u - y*)^2 + rho (u - u_prev)^2: the level nearest the
    closed-form minimiser (C (y* - A x) + rho u_prev) / (C^2 + rho) (a parabola in u)."""
    return _nearest((C * (target - A * x) + rho * u_prev) / (C * C + rho))


def test_rate_penalty_is_the_closed_form_controller_on_a_linear_plant():
    rng = np.random.default_rng(7)
    targets = rng.uniform(-1.2, 1.2, 60)
    rho, u0 = 3.0, 0.25
    u, y, calls, flags, lev = _run_toy(targets, rho, u0=u0)
    x, u_prev, want = 0.0, u0, []
    for tk in targets:
        lv = _one_step_oracle(x, tk, u_prev, rho)
        want.append(lv)
        x = A * x + C * LV[lv]
        u_prev = LV[lv]
    np.testing.assert_array_equal(lev, want)
    np.testing.assert_allclose(u, LV[want], rtol=0, atol=1e-14)  # u_min + level * step
    # the penalty matters: the unpenalised controller chooses other levels at most steps
    u_free, *_ = _run_toy(targets, 0.0)
    assert np.mean(np.abs(u_free - u) > 0.015) > 0.5
    assert np.sqrt(np.mean(np.diff(u) ** 2)) < 0.8 * np.sqrt(np.mean(np.diff(u_free) ** 2))


def test_predictive_first_move_is_the_naive_rollout_minimiser():
    rng = np.random.default_rng(3)
    targets = rng.uniform(-1.0, 1.0, 40)
    rho, u0, window = 1.5, 0.0, 3
    u, y, calls, flags, lev = _run_toy(targets, rho, horizon=2, window=window, u0=u0)
    x, u_prev, want = 0.0, u0, []
    n = targets.size
    for k in range(n):
        l1 = _one_step_oracle(x, targets[k], u_prev, rho)
        if k + 1 < n:
            best, choice = np.inf, l1
            for c in range(max(l1 - window, 0), min(l1 + window, LV.size - 1) + 1):
                x1 = A * x + C * LV[c]
                cost = (x1 - targets[k]) ** 2 + rho * (LV[c] - u_prev) ** 2
                l2 = _one_step_oracle(x1, targets[k + 1], LV[c], rho)
                cost += (A * x1 + C * LV[l2] - targets[k + 1]) ** 2 + rho * (LV[l2] - LV[c]) ** 2
                if cost < best:
                    best, choice = cost, c
            l1 = choice
        want.append(l1)
        x = A * x + C * LV[l1]
        u_prev = LV[l1]
    np.testing.assert_array_equal(lev, want)
    one, *_ = _run_toy(targets, rho, u0=u0)
    assert np.any(one != u)  # the horizon changes the choice somewhere


@pytest.mark.parametrize(
    "kwargs, match",
    [({"rate_penalty": -1.0}, "rate_penalty"), ({"rate_penalty": float("nan")}, "rate_penalty"),
     ({"horizon": 0}, "horizon"), ({"window": -1}, "window"),
     ({"initial_input": float("inf")}, "initial_input"), ({"ytol": -1.0}, "ytol")],
)  # fmt: skip
def test_bad_settings_raise(m180, kwargs, match):
    t = m180.dt * np.arange(3)
    with pytest.raises(ParameterError, match=match):
        invert_tracking(m180, t, np.zeros(3), **kwargs)


def test_mismatched_targets_and_a_model_without_table_inverse_raise(m180):
    with pytest.raises(ParameterError, match="must match"):
        invert_tracking(m180, m180.dt * np.arange(3), np.zeros(4))
    pi = PrandtlIshlinskii(np.linspace(0.1, 1, 5), np.full(5, 0.2), input_range=(-3.0, 3.0))
    with pytest.raises(ParameterError, match="no tracking inverse"):
        invert_tracking(pi, np.arange(3.0), np.zeros(3))


def test_state_copies_save_the_listed_slots_in_order_and_restore_them():
    """save/restore compiled from a slot tuple: buf is the concatenation of those arrays (numpy
    oracle), the other arguments are untouched, and restore writes the same values back."""
    save, restore = kt.state_copies((4, 1), "test_state_copies")

    @njit
    def round_trip(a, b, c, buf):
        save(0.0, a, 0.0, 0.0, b, 0.0, 0.0, c, 0.0, 0.0, 0.0, buf)
        a[:] = -1.0
        b[:] = -1.0
        restore(0.0, a, 0.0, 0.0, b, 0.0, 0.0, c, 0.0, 0.0, 0.0, buf)

    a, b, c = np.array([1.0, 2.0]), np.array([3.0, 4.0, 5.0]), np.array([6.0])
    buf = np.zeros(6)
    round_trip(a, b, c, buf)
    assert buf.tolist() == [3.0, 4.0, 5.0, 1.0, 2.0, 0.0]  # slot 4 (b) first, then slot 1 (a)
    assert a.tolist() == [1.0, 2.0] and b.tolist() == [3.0, 4.0, 5.0] and c.tolist() == [6.0]


def test_predictive_rollout_leaves_the_state_of_the_chosen_inputs(m180):
    """horizon 3 commits trial moves and restores the state: the final state and outputs are
    those of a plain forward simulation of the inputs it chose (an unrestored rollout leaves
    the trial moves in the state)."""
    t = m180.dt * np.arange(40)
    ref = m180.simulate(t, _field(t.size), "poled").polarization * 0.9
    r = invert_tracking(m180, t, ref, initial_state="poled", rate_penalty=1e-16, horizon=3)
    sim = m180.simulate(t, r.inputs, "poled")
    np.testing.assert_array_equal(r.final_state.fractions, sim.final_state.fractions)
    np.testing.assert_allclose(r.outputs[1:], sim.polarization[1:], rtol=1e-12, atol=0.0)
