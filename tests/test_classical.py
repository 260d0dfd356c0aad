"""Prandtl-Ishlinskii and Preisach baselines: operators, memory, inverses, contract, errors."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from hemkit import HemkitWarning, ParameterError
from hemkit.classical import (
    ClassicalCompensator,
    Envelope,
    PrandtlIshlinskii,
    PreisachModel,
    fit_generalized_pi,
    fit_pi,
    fit_preisach,
    fit_preisach_forc,
    forc_inputs,
)

from .tolerances import BOUC_WEN_RK4, KERNEL_VS_NAIVE, STEP_VS_SIMULATE

ROUNDING = dict(rtol=0.0, atol=1e-12)
PROPS = settings(deadline=None, max_examples=40)


def _t(n):
    return np.arange(n, dtype=float)


def naive_play(u, r, z0):
    z = np.array(z0, dtype=float)
    out = np.empty((r.size, len(u)))
    for k, v in enumerate(u):
        for i, ri in enumerate(r):
            z[i] = max(v - ri, min(v + ri, z[i]))
        out[:, k] = z
    return out


def random_pi(rng, n=6, p0=0.7):
    r = np.sort(rng.uniform(0.05, 2.0, n))
    r = np.unique(r)
    return PrandtlIshlinskii(
        r, rng.uniform(0.0, 1.0, r.size), linear_weight=p0, offset=rng.normal(), input_range=(-3.0, 3.0)
    )


def random_preisach(rng, n=7):
    return PreisachModel(np.tril(rng.uniform(0.0, 1.0, (n, n))), (-1.0, 1.0), linear_weight=0.2, offset=0.1)


def walk(rng, n, lo, hi, scale=0.3):
    return np.clip(np.cumsum(rng.normal(0.0, scale, n)), lo, hi)


inputs_1 = st.lists(st.floats(-1.0, 1.0, allow_nan=False), min_size=1, max_size=40)
# grid-aligned inputs too: values on a relay threshold must switch exactly like the relay rule
inputs_2 = st.lists(
    st.one_of(st.floats(-1.0, 1.0, allow_nan=False), st.integers(0, 6).map(lambda i: -1 + (i + 0.5) * 2 / 7)),
    min_size=2,
    max_size=40,
)


@pytest.mark.parametrize(
    "name",
    [
        "hemkit.classical.pi",
        "hemkit.classical.preisach",
        "hemkit.classical.identify",
        "hemkit.classical._base",
    ],
)
def test_docstring_examples(name):
    import doctest
    import importlib

    mod = importlib.import_module(name)
    result = doctest.testmod(mod, extraglobs={"np": np}, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


# ------------------------------------------------------------------------------------------------ PI
def test_play_kernel_matches_naive_play(rng):
    pi = random_pi(rng)
    u = walk(rng, 300, -3, 3)
    z = pi.play_outputs(u)
    assert_allclose(z, naive_play(u, pi.thresholds, np.zeros(pi.thresholds.size)), **KERNEL_VS_NAIVE)
    y = pi.simulate(_t(u.size), u).outputs[0]
    assert_allclose(y, pi.offset + pi.linear_weight * u + pi.play_weights @ z, **KERNEL_VS_NAIVE)


def test_initial_loading_curve_closed_form(rng):
    pi = random_pi(rng)
    u = np.linspace(-3, 3, 41)
    want = (
        pi.offset
        + pi.linear_weight * u
        + np.sign(u)
        * (pi.play_weights[None, :] * np.maximum(np.abs(u)[:, None] - pi.thresholds[None, :], 0)).sum(1)
    )
    assert_allclose(pi.initial_loading_curve(u), want, **ROUNDING)
    # and a monotone ramp from the virgin state ends on the same curve
    ramp = np.linspace(0, 2.5, 50)
    assert_allclose(pi.simulate(_t(50), ramp).outputs[0, -1], pi.initial_loading_curve([2.5])[0], **ROUNDING)


@PROPS
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 8), p0=st.floats(0.05, 3.0))
def test_pi_inverse_composed_with_pi_is_identity(seed, n, p0):
    rng = np.random.default_rng(seed)
    pi = random_pi(rng, n, p0)
    s0 = pi.initial_state()
    for v in rng.uniform(-3, 3, 3):  # a reachable, non-virgin state
        _, s0 = pi.step(v, s0)
    u = walk(rng, 200, -3, 3, 0.6)
    y = pi.simulate(_t(u.size), u, initial_state=s0).outputs[0]
    inv = pi.inverse()
    back = inv.simulate(_t(u.size), y, initial_state=pi.inverse_state(s0)).outputs[0]
    assert_allclose(back, u, rtol=0, atol=1e-11 * (1 + np.abs(u).max() / p0))
    # and PI o PI^-1 on the output side
    y2 = pi.simulate(_t(u.size), back, initial_state=s0).outputs[0]
    assert_allclose(y2, y, rtol=0, atol=1e-10 * (1 + np.abs(y).max()))


def test_inverse_of_inverse_is_the_operator(rng):
    pi = random_pi(rng)
    twice = pi.inverse().inverse()
    assert_allclose(twice.thresholds, pi.thresholds, rtol=1e-12)
    assert_allclose(twice.play_weights, pi.play_weights, rtol=1e-10, atol=1e-13)
    assert twice.linear_weight == pytest.approx(pi.linear_weight, rel=1e-12)
    assert twice.offset == pytest.approx(pi.offset, rel=1e-12)


def test_generalized_pi_with_one_envelope_is_pi_of_the_transformed_input(rng):
    env = Envelope(scale=1.5, rate=0.8, center=0.2, offset=0.1)
    r = np.array([0.2, 0.5, 0.9])
    w = np.array([0.3, 0.2, 0.4])
    gpi = PrandtlIshlinskii(r, w, loading_envelope=env, unloading_envelope=env, input_range=(-3, 3))
    pi = PrandtlIshlinskii(r, w, input_range=(-10, 10))
    u = walk(rng, 200, -3, 3)
    g = env.evaluate(u)
    s = pi.initial_state(gpi.initial_state().values)
    assert_allclose(
        gpi.simulate(_t(200), u).outputs[0],
        pi.simulate(_t(200), g, initial_state=s).outputs[0],
        **KERNEL_VS_NAIVE,
    )
    assert_allclose(env.invert(env.evaluate([0.3, -1.0])), [0.3, -1.0], rtol=1e-12)


def test_pi_bisection_inverse_bounded_and_within_a_level(rng):
    pi = random_pi(rng)
    u = walk(rng, 200, -3, 3)
    y = pi.simulate(_t(200), u).outputs[0]
    resp = pi.invert(_t(200), y, n_levels=1025)
    assert resp.forward_calls.max() <= resp.worst_case_calls == math.ceil(math.log2(1026))
    slope = pi.linear_weight + pi.play_weights.sum()
    assert np.abs(resp.residuals[1:]).max() <= slope * 6.0 / 1024 * (1 + 1e-9)


def test_compensator_exact_for_pi_and_close_for_preisach(rng):
    pi = random_pi(rng)
    comp = ClassicalCompensator(pi)
    for yd in np.linspace(-1, 2, 15):
        comp.step(yd)
        assert comp.last["output"] == pytest.approx(yd, abs=1e-12)
    pre = random_preisach(rng)
    comp = ClassicalCompensator(pre, n_levels=4097)
    levels = np.linspace(-1, 1, 4097)
    state = pre.initial_state()
    for yd in (0.5, -0.3, 1.1, 15.0):
        # the output is a staircase in u (relay switches) plus p0 u: the closest reachable output
        # is at most one jump of the staircase away (targets beyond its ends: the end level)
        ys = pre.step_outputs(levels, state)[0]
        u = comp.step(yd)
        y, state = pre.step(u, state)
        assert comp.last["output"] == pytest.approx(y, abs=1e-12)
        assert abs(y - yd) <= max(np.diff(ys).max(), yd - ys[-1], ys[0] - yd) + 1e-12
        assert comp.last["forward_calls"] <= comp.worst_case_calls == 13


# ------------------------------------------------------------------------------------------------ Preisach
@PROPS
@given(u=inputs_2, seed=st.integers(0, 1000), start=st.sampled_from(["negative", "positive"]))
def test_preisach_memory_matches_relay_by_relay_reference(u, seed, start):
    pre = random_preisach(np.random.default_rng(seed))
    u = np.array(u)
    got = pre.simulate(_t(u.size), u, initial_state=start).integrals[0]
    want = pre.weight_vector @ pre.relay_states(u, start)
    assert_allclose(got, want, **KERNEL_VS_NAIVE)


@PROPS
@given(h=inputs_1, s=inputs_1, seed=st.integers(0, 1000))
@pytest.mark.filterwarnings("ignore:.*outside the model's input range")
def test_preisach_wiping_out(h, s, seed):
    """An input above every earlier one wipes the history (from negative saturation); one below
    every earlier one does the same from positive saturation."""
    pre = random_preisach(np.random.default_rng(seed))
    top = max(h) + 0.05
    a = np.array(h + [top] + s)
    b = np.array([top] + s)
    ya = pre.simulate(_t(a.size), a, initial_state="negative").outputs[0][len(h) :]
    yb = pre.simulate(_t(b.size), b, initial_state="negative").outputs[0]
    assert_allclose(ya, yb, **ROUNDING)
    bottom = min(h) - 0.05
    a = np.array(h + [bottom] + s)
    b = np.array([bottom] + s)
    ya = pre.simulate(_t(a.size), a, initial_state="positive").outputs[0][len(h) :]
    yb = pre.simulate(_t(b.size), b, initial_state="positive").outputs[0]
    assert_allclose(ya, yb, **ROUNDING)


@PROPS
@given(h1=inputs_1, h2=inputs_1, ua=st.floats(-0.9, 0.0), ub=st.floats(0.1, 0.9), seed=st.integers(0, 1000))
def test_preisach_congruency(h1, h2, ua, ub, seed):
    """Minor loops between the same inputs ua < ub are congruent whatever the history."""
    pre = random_preisach(np.random.default_rng(seed))
    up = np.linspace(ua, ub, 9)
    cycle = np.concatenate([[ub], up[::-1], up[1:], up[::-1][1:]])  # ub -> ua -> ub -> ua
    loops = []
    for h in (h1, h2):
        u = np.concatenate([h, cycle])
        y = pre.simulate(_t(u.size), u).outputs[0][len(h) + 9 :]  # from the first return to ua
        loops.append(y - y[0])
    assert_allclose(loops[0], loops[1], **ROUNDING)


def test_everett_form_on_the_initial_curve(rng):
    pre = random_preisach(rng)
    u = np.linspace(-1, 1, 23)
    for v in u:
        y, _ = pre.step(v, pre.initial_state("negative"))
        want = pre.offset + pre.linear_weight * v - pre.everett(np.inf, -np.inf) + 2 * pre.everett(v, -np.inf)
        assert y == pytest.approx(float(want), abs=1e-12)
    # first-order reversal: down from positive saturation to ur, up to v >= ur
    for ur, v in ((-0.6, 0.3), (0.1, 0.8), (-0.95, -0.2)):
        s = pre.initial_state("positive")
        _, s = pre.step(ur, s)
        y, _ = pre.step(v, s)
        want = (
            pre.offset
            + pre.linear_weight * v
            + pre.everett(np.inf, -np.inf)
            - 2 * pre.everett(np.inf, ur)
            + 2 * pre.everett(v, ur)
        )
        assert y == pytest.approx(float(want), abs=1e-12)


def test_preisach_memory_stays_bounded(rng):
    pre = random_preisach(rng, 5)
    # a decaying oscillation: infinitely many extrema, but one memory of <= 2 n + 2 entries
    k = np.arange(2000)
    u = 0.99 * (-1.0) ** k * 0.999**k
    state = pre.initial_state()
    resp = pre.simulate(_t(u.size), u, initial_state=state)
    assert resp.final_state.length <= 2 * pre.n_cells + 2


def test_preisach_inverse_hits_reachable_targets(rng):
    pre = random_preisach(rng)
    levels = np.linspace(-1, 1, 257)
    u = levels[rng.integers(0, 257, 150)]
    y = pre.simulate(_t(150), u).outputs[0]
    resp = pre.invert(_t(150), y, n_levels=257)
    assert_allclose(resp.outputs[1:], y[1:], **ROUNDING)
    assert resp.forward_calls.max() <= resp.worst_case_calls == 9
    assert not resp.infeasible.any()


def test_demagnetized_state_of_a_symmetric_plane_is_centred():
    n = 8
    i, j = np.tril_indices(n)
    mu = np.zeros((n, n))
    mu[i, j] = np.exp(-((i - (n - 1 - j)) ** 2) / 4.0)  # symmetric under (alpha, beta) -> (-beta, -alpha)
    pre = PreisachModel(mu, (-1.0, 1.0))
    s = pre.initial_state("demagnetized")
    y = pre.step(0.0, s)[0]
    # relays on the anti-diagonal alpha = -beta map onto themselves, so no +-1 state is symmetric
    # there; every other relay has a mirror image in the opposite state
    anti = i + j == n - 1
    assert abs(y) <= mu[i[anti], j[anti]].sum() + 1e-12
    gamma = pre._integrands(s)[0]
    off = ~anti
    assert_allclose(gamma[i[off], j[off]], -gamma[n - 1 - j[off], n - 1 - i[off]], rtol=0, atol=0)


# ------------------------------------------------------------------------------------------------ contract
@pytest.mark.parametrize("kind", ["pi", "gpi", "preisach"])
def test_contract_step_simulate_affine_step_outputs(kind, rng):
    if kind == "pi":
        m = random_pi(rng)
    elif kind == "gpi":
        env = Envelope(2.0, 0.6)
        m = PrandtlIshlinskii(
            [0.3, 0.7],
            [0.5, 0.2],
            linear_weight=0.1,
            loading_envelope=env,
            unloading_envelope=env,
            input_range=(-3, 3),
        )
    else:
        m = random_preisach(rng)
    lo, hi = m.input_range
    u = walk(rng, 60, lo, hi)
    resp = m.simulate(_t(60), u)
    s = m.initial_state()
    for k, v in enumerate(u):
        before = s.copy()
        look = m.step_outputs([v, lo, hi], s)[0]
        assert_allclose(s.values, before.values, rtol=0, atol=0)  # read-only
        y, s = m.step(v, s)
        assert_allclose(y, resp.outputs[0, k], **STEP_VS_SIMULATE)
        assert_allclose(look[0], y, **STEP_VS_SIMULATE)
        a, b = m.affine_output(s)
        assert_allclose(a + b * v, [y], rtol=0, atol=1e-12)
    assert_allclose(m.integrals(s), resp.integrals[:, -1], rtol=0, atol=1e-12)
    basis = np.stack([m.weights, 2 * m.weights])
    assert_allclose(
        m.integrals(s, weights=basis)[0],
        [resp.integrals[0, -1], 2 * resp.integrals[0, -1]],
        rtol=0,
        atol=1e-12,
    )
    assert m.replace(offset=3.0).offset == 3.0


# ------------------------------------------------------------------------------------- identification
def test_nnls_recovers_known_pi_weights(rng):
    r = np.array([0.2, 0.5, 0.9, 1.4])
    true = PrandtlIshlinskii(r, [0.4, 0.0, 0.3, 0.2], linear_weight=0.25, offset=-0.1, input_range=(-2, 2))
    u = 2.0 * np.sin(np.linspace(0, 8 * np.pi, 800)) * np.linspace(1, 0.2, 800)
    y = true.simulate(_t(800), u).outputs[0]
    fit = fit_pi(u, y, thresholds=r, input_range=(-2, 2))
    assert_allclose(fit.model.play_weights, true.play_weights, rtol=0, atol=1e-9)
    assert fit.model.linear_weight == pytest.approx(0.25, abs=1e-9)
    assert fit.model.offset == pytest.approx(-0.1, abs=1e-9)
    assert fit.rms < 1e-9


def test_forc_identification_recovers_relay_weights(rng):
    pre = PreisachModel(np.tril(rng.uniform(0, 1, (6, 6))), (-1, 1), linear_weight=0.3, offset=0.05)
    x, curves = forc_inputs(np.linspace(-1, 0.95, 14), (-1, 1), 25)
    y = pre.simulate(_t(x.size), x, initial_state="positive").outputs[0]
    fit = fit_preisach_forc(x, y, curves, n_cells=6, input_range=(-1, 1))
    assert_allclose(fit.model.relay_weights, pre.relay_weights, rtol=0, atol=1e-9)
    assert fit.model.linear_weight == pytest.approx(0.3, abs=1e-9)


def test_preisach_fit_and_smoothness_penalty(rng):
    pre = random_preisach(rng, 6)
    u = np.concatenate([[1.0], walk(rng, 1500, -1, 1, 0.2)])
    y = pre.simulate(_t(u.size), u).outputs[0] + 0.01 * rng.standard_normal(u.size)
    plain = fit_preisach(u, y, n_cells=6, input_range=(-1, 1), skip=1)
    smooth = fit_preisach(u, y, n_cells=6, input_range=(-1, 1), skip=1, smoothness=1.0)
    assert plain.rms < 0.0125 and plain.rms_percent < 1.0
    rough = [np.abs(np.diff(f.model.relay_weights[np.tril_indices(6)])).sum() for f in (plain, smooth)]
    assert rough[1] < rough[0]  # the penalty smooths the plane ...
    assert smooth.rms > plain.rms  # ... at the price of the fit


def test_a_calibration_record_gives_the_same_fit_as_the_arrays(rng):
    from hemkit.calibrate import Nuisance, Record

    true = PrandtlIshlinskii([0.2, 0.6, 1.1], [0.4, 0.3, 0.2], linear_weight=0.25, input_range=(-2, 2))
    u = 2.0 * np.sin(np.linspace(0, 8 * np.pi, 400)) * np.linspace(1, 0.3, 400)
    y = true.simulate(_t(400), u).outputs[0] + 0.05 + 0.002 * rng.standard_normal(400)
    with_offset = Record(u, y, timepts=_t(400), nuisance=Nuisance(offset=True))
    no_offset = Record(u, y, timepts=_t(400))
    kw = {"input_range": (-2, 2), "skip": 10}
    cases = [
        (fit_pi, {**kw, "thresholds": [0.2, 0.6, 1.1]}),
        (fit_generalized_pi, {**kw, "n_thresholds": 4, "max_nfev": 5}),
        (fit_preisach, {**kw, "n_cells": 6}),
    ]
    for fn, opts in cases:
        for rec, offset in ((with_offset, True), (no_offset, False)):
            a, b = fn(rec, **opts), fn(u, y, offset=offset, **opts)
            assert a.rms == b.rms and a.model.offset == b.model.offset
            assert (a.model.offset != 0.0) is offset  # the record's nuisance switches the offset
        assert fn(no_offset, offset=True, **opts).rms == fn(u, y, **opts).rms  # explicit offset wins
    assert fit_pi(with_offset, **kw).model.offset == pytest.approx(0.05, abs=0.01)
    with pytest.raises(ParameterError, match="not both"):
        fit_pi(with_offset, y)
    with pytest.raises(ParameterError, match="drift are not supported"):
        fit_pi(Record(u, y, timepts=_t(400), nuisance=Nuisance(offset=True, drift=True)))
    with pytest.raises(ParameterError, match="give the outputs"):
        fit_preisach(u)


# ------------------------------------------------------------------------------------------------ errors
@pytest.mark.parametrize(
    "thresholds,message",
    [
        ([-0.1, 0.5], "thresholds must be > 0"),
        ([0.0, 0.5], "thresholds must be > 0"),
        ([0.5, 0.3], "strictly increasing"),
        ([0.5, 0.5], "strictly increasing"),
        ([0.2, np.nan], "must be finite"),
    ],
)
def test_bad_thresholds(thresholds, message):
    with pytest.raises(ParameterError, match=message):
        PrandtlIshlinskii(thresholds, [1.0, 1.0])
    with pytest.raises(ParameterError, match=message):
        fit_pi(np.linspace(-1, 1, 10), np.linspace(-1, 1, 10), thresholds=thresholds)


def test_data_outside_the_identified_range():
    u = np.linspace(-1.5, 1.0, 20)
    with pytest.raises(ParameterError, match=r"leave the identification range .*inputs\[0\]"):
        fit_pi(u, u, input_range=(-1, 1))
    with pytest.raises(ParameterError, match="leave the identification range"):
        fit_preisach(u, u, n_cells=4, input_range=(-1, 1))
    pre = PreisachModel(np.tril(np.ones((3, 3))), (-1, 1))
    with pytest.warns(HemkitWarning, match="outside the model's input range"):
        resp = pre.simulate(_t(3), [0.0, 1.5, -2.0])
    assert resp.n_clamped == 2


def test_other_bad_input():
    with pytest.raises(ParameterError, match="weights must have shape"):
        PrandtlIshlinskii([0.1, 0.2], [1.0])
    with pytest.raises(ParameterError, match="above the diagonal"):
        PreisachModel(np.ones((3, 3)), (-1, 1))
    with pytest.raises(ParameterError, match="input_range must be increasing"):
        PreisachModel(np.tril(np.ones((3, 3))), (1, -1))
    with pytest.raises(ParameterError, match="both loading_envelope and unloading_envelope"):
        PrandtlIshlinskii([0.1], [1.0], loading_envelope=Envelope(1, 1), input_range=(-1, 1))
    with pytest.raises(ParameterError, match="not a play"):
        PrandtlIshlinskii(
            [0.1],
            [1.0],
            loading_envelope=Envelope(1, 1, -0.5),
            unloading_envelope=Envelope(1, 1),
            input_range=(-1, 1),
        )
    with pytest.raises(ParameterError, match="exact PI inverse needs"):
        PrandtlIshlinskii([0.1], [1.0]).inverse()
    with pytest.raises(ParameterError, match="monotone"):
        PrandtlIshlinskii([0.1], [-1.0], input_range=(-1, 1)).invert(_t(3), [0.0, 0.1, 0.2])
    with pytest.raises(ParameterError, match="smoothness must be >= 0"):
        fit_preisach(np.linspace(-1, 1, 10), np.linspace(-1, 1, 10), n_cells=3, smoothness=-1.0)
    with pytest.raises(ParameterError, match="unknown keyword"):
        fit_pi(np.linspace(-1, 1, 10), np.linspace(-1, 1, 10), bogus=1)
    with pytest.raises(ParameterError, match="fit_generalized_pi: unknown keyword"):  # before any fit
        fit_generalized_pi(np.linspace(-1, 1, 10), np.linspace(-1, 1, 10), bogus=1)
    with pytest.raises(ParameterError, match="unknown initial state"):
        PreisachModel(np.tril(np.ones((3, 3))), (-1, 1)).initial_state("sideways")
    with pytest.raises(ParameterError, match="unknown parameter"):
        PreisachModel(np.tril(np.ones((3, 3))), (-1, 1)).replace(tau=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        PreisachModel(np.tril(np.ones((3, 3))), (-1, 1)).simulate(_t(2), [0.0, 1.0])
    with pytest.raises(ParameterError, match="regressor matrix .* GB"):
        fit_preisach(
            np.zeros(2_000_000) + np.r_[-1.0, 1.0, np.zeros(1_999_998)], np.zeros(2_000_000), n_cells=64
        )


# ---------------------------------------------------------------------------- inverse range, import layout


def test_inverse_with_infinite_default_range_is_refused():
    pi = PrandtlIshlinskii([0.5, 1.0], [0.4, 0.2], linear_weight=1.0)  # default (-inf, inf)
    t = np.arange(4.0)
    y = pi.simulate(t, np.array([0.0, 1.0, -1.0, 0.5])).outputs[0]
    with pytest.raises(ParameterError, match="must be finite"):
        pi.invert(t, y)
    res = pi.invert(t, y, input_range=(-2.0, 2.0))  # a finite range given at the call works
    assert np.all(np.isfinite(res.inputs))


def test_classical_and_compare_modules_import_without_cycles():
    """_base must not import pi/preisach, nor plot/baselines classical/compare."""
    import ast
    from pathlib import Path

    src = Path(__file__).resolve().parents[1] / "src" / "hemkit"

    def imported(path):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        return {(n.module or "") for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}

    assert not {"pi", "preisach"} & imported(src / "classical" / "_base.py")
    assert not any("classical" in m for m in imported(src / "plot" / "baselines.py"))
    from hemkit.calibrate import Record
    from hemkit.classical import compare

    assert not hasattr(compare, "Record") and compare.ComparisonRecord is not Record


# ---------------------------------------------------------------------------- Bouc-Wen


def test_bouc_wen_n1_matches_closed_form_through_the_kink():
    """n = 1: dw/dx = rho (1 - (2 sigma - 1) w) for w < 0, rho (1 - w) for w >= 0 (dx > 0)."""
    from hemkit.classical import BoucWen

    rho, sigma, w0 = 2.0, 0.9, -0.5
    bw = BoucWen(rho, sigma, 1.0, 1.0, input_range=(-3, 3))
    x = np.linspace(0.0, 3.0, 31)
    a = 2 * sigma - 1
    xs = np.log(1 - a * w0) / (rho * a)  # where w reaches 0
    ref = np.where(x < xs, 1 / a - (1 / a - w0) * np.exp(-rho * a * x), 1 - np.exp(-rho * (x - xs)))
    assert (x < xs).sum() >= 2 and (x > xs).sum() >= 2  # both branches are exercised
    assert_allclose(bw.hysteretic_states(x, w0), ref, **BOUC_WEN_RK4)
    # decreasing input: the mirror image (w -> -w, x -> -x)
    assert_allclose(bw.hysteretic_states(-x, -w0), -ref, **BOUC_WEN_RK4)


def test_bouc_wen_n2_sigma1_is_a_tanh():
    """sigma = 1, n = 2: dw/dx = rho (1 - w^2) on loading from w >= 0, so w = tanh(rho x + atanh w0)."""
    from hemkit.classical import BoucWen

    bw = BoucWen(1.5, 1.0, 2.0, 0.7, kappa_x=0.1, offset=-0.2, input_range=(-4, 4))
    x = np.linspace(0.0, 2.0, 21)
    w = np.tanh(1.5 * x + np.arctanh(0.3))
    y = bw.simulate(np.arange(x.size, dtype=float), x, initial_state=0.3).outputs[0]
    assert_allclose(y, -0.2 + 0.1 * x + 0.7 * w, **BOUC_WEN_RK4)


def test_bouc_wen_step_equals_simulate_and_step_outputs_is_read_only():
    from hemkit.classical import BoucWen

    bw = BoucWen(2e-6, 1.3, 1.6, 0.2, kappa_x=3e-8, offset=0.01, input_range=(-2e6, 2e6))
    rng = np.random.default_rng(4)
    u = np.cumsum(rng.normal(0, 3e5, 60)).clip(-2e6, 2e6)
    t = np.arange(u.size, dtype=float)
    resp = bw.simulate(t, u, initial_state="negative")
    state = bw.initial_state("negative")
    ys = []
    for v in u:
        before = state.copy()
        ahead = bw.step_outputs([v, -v], state)
        assert np.array_equal(state.values, before.values)  # read-only
        y, state = bw.step(v, state)
        assert ahead[0, 0] == pytest.approx(y, abs=STEP_VS_SIMULATE["atol"])
        ys.append(y)
    assert_allclose(ys, resp.outputs[0], **STEP_VS_SIMULATE)


def test_bouc_wen_identification_recovers_the_parameters():
    from hemkit.classical import BoucWen, fit_bouc_wen

    true = BoucWen(3e-6, 1.2, 1.7, 0.25, kappa_x=2e-8, offset=0.01, input_range=(-2e6, 2e6))
    t = np.linspace(0, 1, 400)
    u = 1.8e6 * np.sin(4 * np.pi * t) * np.minimum(1, 0.3 + t)
    y = true.simulate(t, u, initial_state="demagnetized").outputs[0]
    y = y + 1e-3 * np.random.default_rng(0).standard_normal(t.size)
    f = fit_bouc_wen(u, y)
    m = f.model
    for got, want in ((m.rho, 3e-6), (m.sigma, 1.2), (m.n, 1.7), (m.kappa_w, 0.25), (m.kappa_x, 2e-8)):
        assert got == pytest.approx(want, rel=0.03)
    assert f.rms == pytest.approx(1e-3, rel=0.15)  # down to the noise
    assert m.n_parameters == 6


def test_bouc_wen_inverse_reproduces_targets_within_quantization():
    from hemkit.classical import BoucWen

    bw = BoucWen(3e-6, 1.2, 1.7, 0.25, kappa_x=2e-8, input_range=(-2e6, 2e6))
    t = np.linspace(0, 1, 120)
    u = 1.5e6 * np.sin(4 * np.pi * t)
    y = bw.simulate(t, u, initial_state="demagnetized").outputs[0]
    inv = bw.invert(t, y, initial_state="demagnetized", n_levels=4097)
    assert not inv.infeasible.any()
    fwd = bw.simulate(t, inv.inputs, initial_state="demagnetized").outputs[0]
    # one level step of the input moves y by at most max slope x step
    step = 4e6 / 4096
    slope = 2e-8 + 0.25 * 3e-6 * (1 + 1.2)  # kappa_x + kappa_w max |dw/du|
    assert np.abs(fwd - y)[1:].max() <= slope * step
    with pytest.raises(ParameterError, match="must be finite"):
        BoucWen(1.0, 1.0, 1.0, 1.0).invert(t, y)


def test_bouc_wen_bad_parameters():
    from hemkit.classical import BoucWen

    with pytest.raises(ParameterError, match="sigma must be >= 1/2"):
        BoucWen(1.0, 0.4, 1.0, 1.0)
    with pytest.raises(ParameterError, match="n must be >= 1"):
        BoucWen(1.0, 1.0, 0.5, 1.0)
    with pytest.raises(ParameterError, match="rho"):
        BoucWen(-1.0, 1.0, 1.0, 1.0)
    with pytest.raises(ParameterError, match=r"\[-1, 1\]"):
        BoucWen(1.0, 1.0, 1.0, 1.0).initial_state(1.5)


def test_preisach_demagnetized_regressors_match_the_memory_algorithm():
    from hemkit.classical import fit_preisach

    rng = np.random.default_rng(0)
    n = 6
    m = PreisachModel(rng.uniform(0, 1, n * (n + 1) // 2), (-1, 1))
    u = 0.8 * np.sin(np.linspace(0, 7, 50))
    g = m.relay_states(u, "demagnetized")
    y = m.simulate(np.arange(50.0), u, initial_state="demagnetized").outputs[0]
    mu = m.weights[np.tril_indices(n)] if m.weights.ndim == 2 else m.weights
    assert_allclose(np.asarray(mu).reshape(-1) @ g, y, **KERNEL_VS_NAIVE)
    assert not np.allclose(y, m.simulate(np.arange(50.0), u, initial_state="negative").outputs[0])
    fitted = fit_preisach(u, y, n_cells=n, input_range=(-1, 1), initial_state="demagnetized", linear=False)
    assert fitted.rms < 1e-8


def test_signal_keywords_are_listed_passed_and_checked():
    # the public signatures as they were written out by hand before signal_keywords declared the tail
    import inspect

    from hemkit.classical import BoucWen, PrandtlIshlinskii

    tail = [("dt", None), ("input_name", "field"), ("input_unit", "V/m"), ("output_name", "polarization"),
            ("output_unit", "C/m^2")]  # fmt: skip
    expected = {
        PrandtlIshlinskii: [("linear_weight", 0.0), ("offset", 0.0), ("input_range", (-np.inf, np.inf)),
                            ("loading_envelope", None), ("unloading_envelope", None)],
        PreisachModel: [("linear_weight", 0.0), ("offset", 0.0)],
        BoucWen: [("kappa_x", 0.0), ("offset", 0.0), ("input_range", (-np.inf, np.inf))],
    }  # fmt: skip
    for cls, own in expected.items():
        params = list(inspect.signature(cls).parameters.values())
        keywords = [(p.name, p.default) for p in params if p.kind is inspect.Parameter.KEYWORD_ONLY]
        assert keywords == own + tail, cls.__name__
    m = PreisachModel(np.tril(np.full((2, 2), 0.5)), (-1, 1), dt=0.5, output_name="strain", output_unit="-")
    assert (m.output_names, m.output_units, m.input_names, m.dt) == (("strain",), ("-",), ("field",), 0.5)
    assert m.replace(offset=1.0).output_names == ("strain",)
    with pytest.raises(TypeError, match="unexpected keyword argument 'output'"):
        PreisachModel(np.tril(np.full((2, 2), 0.5)), (-1, 1), output="strain")
    with pytest.raises(ParameterError, match="input_unit must be a non-empty string"):
        BoucWen(1.0, 1.0, 1.0, 1.0, input_unit="")
