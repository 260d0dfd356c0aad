import numba
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import hemkit as hk
from hemkit.models.realtime import stream_invert, stream_step, stream_track
from hemkit.tables import QuantizedInputs
from tests.tolerances import STEP_VS_SIMULATE


@pytest.mark.parametrize("kind", ["ferro180", "ferro90"])
def test_stepper_matches_simulate(kind):
    cls = hk.Ferroelectric180 if kind == "ferro180" else hk.Ferroelectric90
    m = cls.from_preset(grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")
    t = 1e-3 * np.arange(80)  # > FLUSH_EVERY steps
    u = 1.8e6 * np.sin(2 * np.pi * 7 * t)
    resp = m.simulate(t, u, "depoled")
    s = hk.TableStepper(m, "depoled")
    ys = np.array([s.step(v) for v in u[1:]]).reshape(len(u) - 1, -1).T
    assert_allclose(ys, resp.outputs[:, 1:], rtol=0, atol=1e-14)
    assert s.n_steps == 79


def test_stepper_snapshot_restore_and_clamping():
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")
    s = hk.TableStepper(m)
    s.step(1e6)
    snap = s.snapshot()
    a = [s.step(v) for v in (-5e6, 3e5)]
    assert s.n_clamped == 1
    s.restore(snap)
    assert [s.step(v) for v in (-5e6, 3e5)] == a
    with pytest.raises(hk.ParameterError, match="finite"):
        s.step(float("nan"))
    with pytest.raises(hk.ParameterError, match="table"):
        hk.TableStepper(hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8)))


# ---------------------------------------------------------------- flat-buffer fast path (issue 27)
Q33 = QuantizedInputs(-2e6, 2e6, 33)


def _m180(band="auto", grid=(16, 8)):
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(*grid), dt=1e-4, table="shifted", input_set=Q33)
    m.table = m.table.with_band(band)
    return m


def test_one_step_by_hand():
    """x_new = g x + d from the table entries of the input's level; P = -P_R + 2 P_R sum w x + E/eta."""
    m = _m180("off", grid=(8, 8))
    s = hk.TableStepper(m, "depoled")
    x = m.initial_state("depoled").fractions.reshape(-1)
    u = 7.1e5  # level round((u + 2e6)/125e3) = 22 (u_l = 7.5e5)
    lev = int(np.rint((u - Q33.minimum) / Q33.step))
    o = m.table.offsets[lev]
    g, d = m.table.coefficients[:, o : o + 64]
    x_new = g * x + d
    mat = m.material
    p = -mat.remanence_polarization + 2 * mat.remanence_polarization * (m.weights.reshape(-1) @ x_new)
    p += u / mat.inverse_susceptibility
    assert np.abs(x_new - x).max() > 1e-3  # the step does something
    assert s.step(u) == pytest.approx(p, rel=1e-14, abs=0)
    assert_allclose(s.snapshot().fractions.reshape(-1), x_new, rtol=1e-15, atol=0)


@pytest.mark.parametrize("band", ["off", "on"])
def test_fast_stepper_matches_simulate_with_creep_and_clamping(band):
    m = _m180(band)
    n = 100
    u = 2.4e6 * np.sin(2 * np.pi * np.arange(n) / 45)
    u[70:] = -6.2e5  # held
    t = 1e-4 * np.arange(n)
    with pytest.warns(hk.HemkitWarning, match="clamped"):
        resp = m.simulate(t, u, "depoled")
    s = hk.TableStepper(m, "depoled")
    assert s.buffer is not None
    ys = np.array([s.step(v) for v in u[1:]])
    assert_allclose(ys, resp.outputs[0, 1:], **STEP_VS_SIMULATE)
    assert s.n_clamped == resp.n_clamped > 0
    assert_array_equal(s.snapshot().fractions, resp.final_state.fractions)


def test_rejected_input_leaves_the_state_untouched():
    m = _m180("on")
    s = hk.TableStepper(m, "depoled")
    s.step(3e5)
    before = s.snapshot().fractions
    for bad in (float("nan"), float("inf"), -float("inf")):
        with pytest.raises(hk.ParameterError, match="finite"):
            s.step(bad)
    with pytest.raises(hk.ParameterError, match="real number"):
        s.step("a lot")
    for bad in (True, "1e5", np.ones(2)):
        with pytest.raises(hk.ParameterError, match="real number"):
            s.checked_step(bad)
    assert s.n_steps == 1
    assert_array_equal(s.snapshot().fractions, before)
    assert isinstance(s.checked_step(np.float32(2e5)), float) and s.n_steps == 2


def test_stream_step_from_a_user_numba_loop():
    """A user's @njit loop calls the same compiled step on the stepper's buffer."""

    @numba.njit
    def user_loop(inputs, buf, out):
        for k in range(inputs.shape[0]):
            out[k] = stream_step(inputs[k], buf)

    m90 = hk.Ferroelectric90.from_preset(grid=hk.GridParams(8, 8), dt=1e-4, table="shifted", input_set=Q33)
    for m in (_m180("on"), m90):
        u = 1.7e6 * np.sin(2 * np.pi * np.arange(60) / 25)
        a = hk.TableStepper(m, "depoled")
        b = hk.TableStepper(m, "depoled")
        ref = np.array([np.atleast_1d(a.step(v))[0] for v in u])
        out = np.empty(u.size)
        user_loop(u, b.buffer, out)
        assert_array_equal(out, ref)
        assert b.n_steps == u.size


@pytest.mark.parametrize("band", ["off", "on"])
def test_fast_compensator_matches_the_batch_inverse_180(band):
    m = _m180(band)
    n = 90
    t = 1e-4 * np.arange(n)
    target = 0.27 * np.sin(2 * np.pi * np.arange(n) / 40) + 0.02
    target[60:] = 5.0  # beyond reach: saturates (infeasible)
    with pytest.warns(hk.HemkitWarning, match="infeasible"):
        batch = hk.invert(m, t, target, initial_state="depoled", warm_start=True)
    comp = hk.InverseCompensator(m, initial_state="depoled", warm_start=True)
    assert comp.buffer is not None
    us, calls, exact, infeasible = [], [], [], []
    for v in target[1:]:
        us.append(comp.step(v))
        last = comp.last
        calls.append(last["forward_calls"])
        exact.append(last["exact"])
        infeasible.append(last["infeasible"])
    assert_allclose(us, batch.inputs[1:], rtol=1e-13, atol=0)
    assert_array_equal(calls, batch.forward_calls[1:])
    assert_array_equal(exact, batch.exact[1:])
    assert_array_equal(infeasible, batch.infeasible[1:])
    assert 0 < sum(exact) < n - 1 and any(infeasible)
    # forward check through another path: simulating the inputs meets the exact-flagged targets
    fwd = m.simulate(t, np.concatenate([[0.0], us]), "depoled").polarization
    hit = batch.exact
    assert_allclose(fwd[hit], target[hit], rtol=0, atol=1e-12)
    assert (np.abs(fwd[~hit][1:] - target[~hit][1:]) > 1e-6).any()  # the others are quantized


def test_fast_compensator_90_strain_and_numba_loop():
    m = hk.Ferroelectric90.from_preset(grid=hk.GridParams(8, 8), dt=1e-4, table="shifted", input_set=Q33)
    n = 60
    t = 1e-4 * np.arange(n)
    e = 0.9e6 * (1 - np.cos(2 * np.pi * np.arange(n) / 30))  # E >= 0
    target = m.simulate(t, e, "depoled").strain
    batch = hk.invert(m, t, target, initial_state="depoled", output="strain")
    comp = hk.InverseCompensator(m, initial_state="depoled", output="strain")
    us = np.array([comp.step(v) for v in target[1:]])
    assert_allclose(us, batch.inputs[1:], rtol=1e-13, atol=0)
    assert (us >= 0).all() and batch.exact[1:].sum() > 10  # E >= 0 (Remark 6); exact hits happen
    fwd = m.simulate(t, np.concatenate([[0.0], us]), "depoled").strain  # forward path meets the hits
    hit = batch.exact
    assert_allclose(fwd[hit], target[hit], rtol=1e-12, atol=0)

    @numba.njit
    def user_loop(targets, buf, out):
        for k in range(targets.shape[0]):
            out[k] = stream_invert(targets[k], buf)

    comp2 = hk.InverseCompensator(m, initial_state="depoled", output="strain")
    out = np.empty(n - 1)
    user_loop(target[1:], comp2.buffer, out)
    assert_array_equal(out, us)


@pytest.mark.parametrize("band", ["off", "on"])
def test_compensator_snapshot_restore_and_rejection(band):
    """restore() returns to the snapshot: the same state and the same inputs bit for bit
    afterwards, on the dense step and through the band (the snapshot carries the band's running
    output sum and the flush phase; recomputing the sum from the state is 1 ulp off at times)."""
    m = _m180(band)
    comp = hk.InverseCompensator(m, initial_state="depoled", warm_start=True)
    for v in (0.05, 0.1, 0.12):
        comp.step(v)
    snap = comp.snapshot()
    a = [comp.step(v) for v in (0.14, 0.1)]
    after = comp.snapshot()[0].fractions.copy()
    comp.restore(snap)
    with pytest.raises(hk.ParameterError, match="finite"):
        comp.step(float("nan"))
    with pytest.raises(hk.ParameterError, match="real number"):
        comp.step([0.1, 0.2])
    with pytest.raises(hk.ParameterError, match="real number"):
        comp.checked_step("0.1")
    b = [comp.step(v) for v in (0.14, 0.1)]
    assert b == a
    assert_array_equal(comp.snapshot()[0].fractions, after)


@pytest.mark.parametrize("cls", ["180", "90"])
def test_fast_paths_reject_bool_and_string_and_deepcopy_is_independent(cls):
    """The one-call paths reject a bool, a numeric string and a list (ParameterError, state
    untouched), accept NumPy and int scalars as floats, and a deep copy steps its own buffer."""
    import copy

    from hemkit.exceptions import ParameterError

    kind = hk.Ferroelectric180 if cls == "180" else hk.Ferroelectric90
    m = kind.from_preset(grid=hk.GridParams(8, 16), dt=1e-3, table="shifted")
    s = hk.TableStepper(m)
    c = hk.InverseCompensator(m)
    assert s.buffer is not None and c.buffer is not None
    s.step(1e5)
    c.step(0.1 if cls == "180" else 1e-4)
    before_s, before_c = s.snapshot().fractions.copy(), c.snapshot()[0].fractions.copy()
    for bad in ("1e6", True, [1.0]):
        with pytest.raises(ParameterError):
            s.step(bad)
        with pytest.raises(ParameterError):
            c.step(bad)
    np.testing.assert_array_equal(s.snapshot().fractions, before_s)
    np.testing.assert_array_equal(c.snapshot()[0].fractions, before_c)
    assert s.n_steps == 1
    # a NumPy scalar and an int step exactly like the same Python float
    twin = copy.deepcopy(s)
    assert np.all(np.asarray(twin.step(np.float64(2e5))) == np.asarray(s.step(2e5)))
    assert np.all(np.asarray(twin.step(300000)) == np.asarray(s.step(3e5)))
    # deep copies are independent: stepping the copy leaves the original unchanged
    ct = copy.deepcopy(c)
    snap = c.snapshot()[0].fractions.copy()
    y = 0.2 if cls == "180" else 2e-4
    u_t = ct.step(y)
    np.testing.assert_array_equal(c.snapshot()[0].fractions, snap)
    ct.step(y)  # the copy steps on; the original has not moved
    assert c.step(y) == u_t  # the original, one step behind the copy, gives the copy's first answer
    st = copy.deepcopy(s)
    st.step(-4e5)
    assert not np.array_equal(st.snapshot().fractions, s.snapshot().fractions)


@pytest.mark.parametrize("band", ["off", "on"])
def test_tracking_compensator_matches_the_bisection_with_fewer_evaluations(band):
    """search='tracking' (the one-step secant of invert_tracking, streaming): on the monotone
    180-degree output it picks the bisection's input bit for bit (oracle: the batch bisection
    hk.invert, another search), with the same flags, its evaluation counts equal the batch
    invert_tracking's, are within the bound and fewer than the cold bisection's; the state
    after the run is the bisection compensator's, bit for bit."""
    m = _m180(band)
    n = 90
    t = 1e-4 * np.arange(n)
    target = 0.27 * np.sin(2 * np.pi * np.arange(n) / 40) + 0.02
    target[60:70] = 5.0  # beyond reach: saturates (infeasible), then back
    with pytest.warns(hk.HemkitWarning, match="infeasible"):
        bis = hk.invert(m, t, target, initial_state="depoled")
    with pytest.warns(hk.HemkitWarning, match="infeasible"):
        trk = hk.inverse.invert_tracking(m, t, target, initial_state="depoled")
    comp = hk.InverseCompensator(m, initial_state="depoled", search="tracking")
    ref = hk.InverseCompensator(m, initial_state="depoled")
    us, us_ref, calls, flags = [], [], [], []
    for v in target[1:]:
        us.append(comp.step(v))
        us_ref.append(ref.step(v))
        last = comp.last
        calls.append(last["forward_calls"])
        flags.append((last["exact"], last["infeasible"], last["nonmonotone"]))
    # the streaming bisection: bit for bit on the dense step; through the band the output sum's
    # order follows the inlining context (docs/realtime.md), observed <= 5.7e-16 relative
    assert_allclose(us, us_ref, rtol=0 if band == "off" else 1e-14, atol=0)
    assert_allclose(us, bis.inputs[1:], rtol=1e-13, atol=0)  # the batch one (band: running sum)
    assert flags == list(zip(bis.exact[1:], bis.infeasible[1:], bis.nonmonotone[1:], strict=True))
    assert_array_equal(calls, trk.forward_calls[1:])
    assert max(calls) <= comp.worst_case_calls == 3 * (6 + 1) + 1  # M = 33: ceil(log2 34) = 6
    assert np.mean(calls) < 0.6 * np.mean(bis.forward_calls[1:])
    assert_array_equal(comp.snapshot()[0].fractions, ref.snapshot()[0].fractions)
    # a restored compensator repeats the inputs (the slope memory only steers the search; the
    # band's running sum is recomputed from the state on restore, hence rounding-level changes)
    snap = comp.snapshot()
    a = [comp.step(v) for v in target[5:15]]
    comp.restore(snap)
    assert_allclose([comp.step(v) for v in target[5:15]], a, rtol=1e-13, atol=0)


def test_tracking_compensator_90_strain_from_numba_and_bad_search():
    m = hk.Ferroelectric90.from_preset(grid=hk.GridParams(8, 8), dt=1e-4, table="shifted", input_set=Q33)
    n = 60
    t = 1e-4 * np.arange(n)
    e = 0.9e6 * (1 - np.cos(2 * np.pi * np.arange(n) / 30))  # E >= 0
    target = m.simulate(t, e, "depoled").strain
    bis = hk.invert(m, t, target, initial_state="depoled", output="strain")
    comp = hk.InverseCompensator(m, initial_state="depoled", output="strain", search="tracking")

    @numba.njit
    def user_loop(targets, buf, out):
        for k in range(targets.shape[0]):
            out[k] = stream_track(targets[k], buf)

    out = np.empty(n - 1)
    user_loop(target[1:], comp.buffer, out)
    assert_array_equal(out, bis.inputs[1:])
    fwd = m.simulate(t, np.concatenate([[0.0], out]), "depoled").strain  # forward path meets the hits
    assert_allclose(fwd[bis.exact], target[bis.exact], rtol=1e-12, atol=0)
    with pytest.raises(hk.ParameterError, match="search"):
        hk.InverseCompensator(m, output="strain", search="secant")
    hemtool = hk.Ferroelectric90.from_preset(grid=hk.GridParams(8, 8), dt=1e-4, table="shifted",
                                             input_set=Q33, strain="hemtool")  # fmt: skip
    with pytest.raises(hk.ParameterError, match="tracking"):
        hk.InverseCompensator(hemtool, output="strain", search="tracking")
