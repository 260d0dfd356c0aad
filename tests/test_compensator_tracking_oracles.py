"""Independent oracles for the one-step secant search of ``InverseCompensator(search='tracking')``
(issue 27: ``tracking._solve`` compiled on the flat buffer).

1. ``tracking._solve`` specialised with a test ``affine`` that returns freely chosen level
   outputs (A_l from an array, one slope B): brute force over every level (the oracle of
   ``test_secant_search_oracles``), increasing and decreasing outputs, every centre and slope
   memory, and the guarantee ``tracking_worst_case``.
2. The public compensator on a tiny 180-degree table model: at every step the level outputs are
   measured with a ``TableStepper`` (snapshot, step, restore: the forward model, not the
   inverse), the brute-force inverse is formed from them, and the compensator's input must be
   in the oracle's level, at the oracle's in-cell input; the stepper is then advanced with it.
"""

import math

import numpy as np
import pytest

import hemkit as hk
from hemkit._kernels import jit
from hemkit._kernels import tracking as _kt
from hemkit._kernels.cells import specialize
from hemkit._kernels.search import SF_SIZE, ST_SIZE, ceil_log2
from hemkit.inverse.bisection import tracking_worst_case
from hemkit.tables import QuantizedInputs

from . import test_secant_search_oracles as _o
from .test_secant_search_oracles import (
    CURVES,
    LEV0,
    STEP,
    U_MIN,
    M,
    _brute,
    _outputs,
    _same_as,
    _secant_probes,
    _targets,
)


@jit(inline="always")
def _array_affine(k, big, kc, mc, quantized, u_min, step, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10):
    """(A_l, B) = (a0[big], a1[0]): level outputs chosen by the test."""
    return a0[big], a1[0]


def _make_solve():
    ns = dict(vars(_kt))
    ns["affine"] = _array_affine
    return specialize(_kt._solve, "review_array_solve", ns, deps=(_array_affine,))


SOLVE = _make_solve()


def _solve(v, b, target, exact, direction, centre, slope):
    ints = np.zeros(_kt.TI_SIZE, dtype=np.int64)
    slots = [_kt.TI_N_LEVELS, _kt.TI_ROUNDING, _kt.TI_LEV0, _kt.TI_M, _kt.TI_EXACT]
    ints[slots] = [_o.N_FULL, 0, LEV0, M, exact]
    flts = np.zeros(_kt.TF_SIZE)
    flts[[_kt.TF_U_MIN, _kt.TF_STEP, _kt.TF_DIRECTION]] = [U_MIN, STEP, direction]
    st, sf, ab = np.zeros(ST_SIZE, dtype=np.int64), np.zeros(SF_SIZE), np.zeros((4, 2))
    a = np.asarray(v, dtype=float)
    bb = np.array([b])
    # kc, mc, a0 = the level outputs, a1 = (B,); a2..a10 unused
    lev, u, y, flags, _, ne = SOLVE(0, target, centre, slope, st, sf, ab, ints, flts, a, a, a, bb, a, a, a, a,
                                    a, a, a, a, a)  # fmt: skip
    return (LEV0 + lev, u, y, flags), ne  # _solve returns the local level


@pytest.mark.parametrize("curve", sorted(CURVES))
@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_solve_returns_the_brute_force_inverse_from_any_start(curve, direction):
    v, b = CURVES[curve]
    v, b = direction * v, direction * b  # direction -1: the mirrored, decreasing output
    _, y, _ = _outputs(v, b)
    worst = 0
    for exact in (False, True):
        for target in _targets(y):
            want = _brute(v, b, target, exact, direction)
            for centre in range(-1, M):
                for slope in (math.nan, 0.4, -0.4, 1e-300, 1e300):
                    got, ne = _solve(v, b, target, exact, direction, centre, slope)
                    _same_as(got, want)
                    worst = max(worst, ne)
    assert worst <= tracking_worst_case(M)


def test_worst_case_bound_holds_on_creeping_outputs_and_is_tight_for_few_levels():
    """tracking_worst_case(m) = min(m, 3 (ceil(log2(m + 1)) + 1) + 1): every evaluation lies
    strictly inside the gap bracket (m + 1 gaps), so m is a hard bound; on 8 levels some start
    reaches more than the cold bisection's ceil(log2 9) = 4 (the price of the secant start)."""
    assert tracking_worst_case(8) == 8 and tracking_worst_case(257) == 31
    worst = 0
    for scale in (0.5, 2.0, 4.0):
        v = np.exp(scale * np.arange(_o.N_FULL, dtype=float))  # convex: regula falsi creeps
        _, y, _ = _outputs(v, 0.0)
        for target in _targets(y):
            for centre in range(M):
                for slope in (math.nan, 1e-3, 1.0, 1e3):
                    got, ne = _solve(v, 0.0, target, False, 1.0, centre, slope)
                    _same_as(got, _brute(v, 0.0, target, False))
                    worst = max(worst, ne)
    assert ceil_log2(M + 1) < worst <= tracking_worst_case(M)


def test_solve_makes_the_documented_probes():
    """The work of ``_solve``, probe for probe: the secant rule of ``_secant90`` without the
    neighbour probe (no usable slope: bisect); an invalid centre starts at (M - 1) // 2."""
    for name in ("linear", "convex", "concave", "step"):
        v, _ = CURVES[name]
        _, y, _ = _outputs(v, 0.0)
        for target in _targets(y):
            for centre in range(-1, M):
                for slope in (math.nan, 0.05, 0.3, 3.0, -1.0):
                    _, ne = _solve(v, 0.0, target, False, 1.0, centre, slope)
                    c = centre if centre >= 0 else (M - 1) // 2
                    assert ne == len(_secant_probes(y, target, c, slope, M, neighbour=False)), (name, target)


# ------------------------------------------------------------------ the public compensator
Q = QuantizedInputs(-2e6, 2e6, 17)


def _measure(stepper, levels):
    """(A_l, B) of the one-step output P = A_l + B u at every level, from the forward model."""
    a = np.empty(levels.size)
    b = np.empty(levels.size)
    for i, u in enumerate(levels):
        snap = stepper.snapshot()
        y0 = float(stepper.step(u))
        stepper.restore(snap)
        y1 = float(stepper.step(u + 0.25 * Q.step))  # same rounding cell
        stepper.restore(snap)
        b[i] = (y1 - y0) / (0.25 * Q.step)
        a[i] = y0 - b[i] * u
    return a, b


def _oracle(a, b, levels, target):
    """Brute-force inverse of a strictly increasing level output: (level index, input).

    The level: the one whose cell holds u* = (y* - A_l)/B (exact correction), else the closer
    end of the gap holding y* (an end level beyond the range). The input: the point of the
    level's cell [u_l - 0.4999999 du, u_l + 0.4999999 du] closest to u* (y affine in u).
    """
    y = a + b * levels
    assert np.all(np.diff(y) > 0)
    for i in range(levels.size):
        us = (target - a[i]) / b[i]
        if abs(us - levels[i]) < 0.5 * Q.step:
            return i, us
    below = np.flatnonzero(y < target)
    if below.size == 0:
        i = 0
    elif below[-1] == levels.size - 1:
        i = levels.size - 1
    else:
        lo = int(below[-1])
        i = lo if abs(y[lo] - target) <= abs(y[lo + 1] - target) else lo + 1
    half = 0.4999999 * Q.step
    return i, min(max((target - a[i]) / b[i], levels[i] - half), levels[i] + half)


def test_tracking_compensator_inverts_like_brute_force_over_the_levels():
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), dt=1e-4, table="shifted", input_set=Q)
    comp = hk.InverseCompensator(m, initial_state="depoled", search="tracking")
    bis = hk.InverseCompensator(m, initial_state="depoled")
    fwd = hk.TableStepper(m, "depoled")
    levels = Q.minimum + Q.step * np.arange(Q.n_levels)
    rng = np.random.default_rng(11)
    for k in range(48):
        a, b = _measure(fwd, levels)
        y = a + b * levels
        kind = ("level", "gap", "sine", "high", "low", "level")[k % 6]
        if kind == "level":  # exactly a level's output
            target = float(y[rng.integers(0, y.size)])
        elif kind == "gap":
            i = int(rng.integers(0, y.size - 1))
            target = float(y[i] + rng.uniform(0.2, 0.8) * (y[i + 1] - y[i]))
        elif kind == "sine":
            target = float(0.25 * math.sin(2 * math.pi * k / 16))
        else:  # beyond the range: the end level, infeasible
            target = float(y[-1] + 1.0) if kind == "high" else float(y[0] - 1.0)
        i, u_want = _oracle(a, b, levels, target)
        u = comp.step(target)
        assert bis.step(target) == u  # same input as the bisection, bit for bit
        assert int(np.rint((u - Q.minimum) / Q.step)) == i, (k, kind)
        assert abs(u - u_want) <= 1e-9 * Q.step, (k, kind, u, u_want)
        assert comp.last["infeasible"] == (kind in ("high", "low"))
        assert 1 <= comp.last["forward_calls"] <= comp.worst_case_calls
        fwd.step(u)  # advance the forward model with the applied input
    assert comp.worst_case_calls == tracking_worst_case(Q.n_levels) == 17  # min(17, 3 (5 + 1) + 1)


def test_tracking_compensator_work_follows_the_rule_with_the_slope_carried_over():
    """Evaluations per step, from the measured level outputs: the documented probe rule from
    the centre extrapolated from the last two levels, with the previous step's final bracket
    slope (dy/dl) carried over (restore() drops it). exact=False and targets off the level
    outputs, so no step stops early on a hit."""
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), dt=1e-4, table="shifted", input_set=Q)
    comp = hk.InverseCompensator(m, initial_state="depoled", search="tracking", exact=False)
    fwd = hk.TableStepper(m, "depoled")
    levels = Q.minimum + Q.step * np.arange(Q.n_levels)
    n = levels.size
    hist = [-1, -1]
    slope = math.nan
    for k in range(40):
        a, b = _measure(fwd, levels)
        y = a + b * levels
        frac = 0.3 + 0.4 * (0.5 + 0.5 * math.sin(2 * math.pi * k / 13))
        i = int(np.clip(n // 2 + round(6 * math.sin(2 * math.pi * k / 20)), 0, n - 2))
        target = float(y[i] + frac * (y[i + 1] - y[i]))
        if hist[0] < 0:
            c = (n - 1) // 2
        else:
            c = min(max(2 * hist[0] - hist[1] if hist[1] >= 0 else hist[0], 0), n - 1)
        probes, slope = _secant_probes(y, target, c, slope, n, neighbour=False, final_slope=True)
        u = comp.step(target)
        assert comp.last["forward_calls"] == len(probes), k
        lev = int(np.rint((u - Q.minimum) / Q.step))
        hist = [lev, hist[0]]
        fwd.step(u)
