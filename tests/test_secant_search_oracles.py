"""Independent oracles for the secant inverse searches (issue 27: ``search.secant_proposal``,
``closedloop._secant90`` / ``_inverse90``'s warm starts).

The claim under test: every warm start finds the level, input and output of the cold bisection
(bit for bit) wherever the searched output is strictly monotone in the level, and a search's
work stays bounded. The oracles are written from the definitions, not from the kernels:

- ``secant_proposal``: the safeguarded step as the docstring states it (regula falsi between
  two level ends, else a secant step from the probe, round half up, clamp strictly inside).
- ``_inverse90``: brute force over every level of a one-cell 90-degree table whose level
  outputs are chosen freely (n00 = n01 = n10 = n11 = 0, d0 = v_l, d1 = 0 and a unit weight give
  sum_diff = sum_total = v_l, so with kc = (0, 1, 0, 0) and mc = (b, 0, 0, 0) the searched
  output is y_l = v_l + b u_l). The final gap holding y* is then found from all levels, and the
  input chosen in it by the in-cell rule (clamp (y* - A)/B into the level's cell).
"""

import math

import numpy as np
import pytest

from hemkit._kernels import closedloop as _k
from hemkit._kernels.search import (
    HI,
    LO,
    M_LEVELS,
    SF_SIZE,
    SLOW_SECANT,
    ST_SIZE,
    Y_HI,
    Y_LO,
    ceil_log2,
    secant_proposal,
)

N_FULL = 12  # table levels
LEV0 = 2  # first searched level (so the local/global offset matters)
M = 8  # searched levels
U_MIN = -0.25  # dyadic level grid: u_l = U_MIN + l STEP is exact, however it is compiled
STEP = 0.125
INFEASIBLE, NONMONOTONE, EXACT = 1, 2, 4
WARMS = (_k.WARM_OFF, _k.WARM_WINDOW, _k.WARM_CENTRE, _k.WARM_SECANT)


# --------------------------------------------------------------------------- secant_proposal
def _proposal_oracle(lo, hi, m, y_lo, y_hi, p, y, slope, slow, target, direction):
    """The safeguarded proposal from its definition; -1 means 'bisect'."""
    if slow >= SLOW_SECANT:
        return -1
    if 0 <= lo and hi < m:  # both ends are levels: regula falsi through (lo, y_lo), (hi, y_hi)
        if not direction * (y_hi - y_lo) > 0:
            return -1
        r = lo + (target - y_lo) / (y_hi - y_lo) * (hi - lo)
    else:  # a virtual end: secant (Newton) step from the probe
        if not direction * slope > 0:
            return -1
        r = p + (target - y) / slope
    if not math.isfinite(r):
        return -1
    r = min(max(r, lo + 1), hi - 1)
    return int(math.floor(r + 0.5))


def _call_proposal(lo, hi, m, y_lo, y_hi, p, y, slope, slow, target, direction):
    st = np.zeros(ST_SIZE, dtype=np.int64)
    sf = np.zeros(SF_SIZE)
    st[LO], st[HI], st[M_LEVELS] = lo, hi, m
    sf[Y_LO], sf[Y_HI] = y_lo, y_hi
    return secant_proposal(st, sf, p, y, slope, slow, target, direction)


@pytest.mark.parametrize(
    "case, expected",
    [
        # regula falsi between levels 1 (y=1) and 7 (y=4): y*=2.5 -> r = 1 + 1.5/3*6 = 4
        ((1, 7, 8, 1.0, 4.0, 7, 4.0, 9.0, 0, 2.5, 1.0), 4),
        # the same bracket read with direction -1 has no step of the output's direction
        ((1, 7, 8, 1.0, 4.0, 7, 4.0, 9.0, 0, 2.5, -1.0), -1),
        # decreasing output, direction -1: r = 1 + (2.5 - 4)/(1 - 4)*6 = 4
        ((1, 7, 8, 4.0, 1.0, 7, 1.0, 9.0, 0, 2.5, -1.0), 4),
        # high end virtual: secant from p=2 (y=1) with slope 0.5: r = 2 + 1.3/0.5 = 4.6 -> 5
        ((2, 8, 8, 1.0, 0.0, 2, 1.0, 0.5, 0, 2.3, 1.0), 5),
        # secant overshoot is clamped to hi - 1 = 7 (virtual end m = 8)
        ((2, 8, 8, 1.0, 0.0, 2, 1.0, 0.5, 0, 50.0, 1.0), 7),
        # low end virtual, target below: r = 3 - 2/1 = 1 -> clamped to lo + 1 = 0
        ((-1, 3, 8, 0.0, 5.0, 3, 5.0, 1.0, 0, -100.0, 1.0), 0),
        # NaN, zero, negative and infinite slopes: no secant step
        ((2, 8, 8, 1.0, 0.0, 2, 1.0, math.nan, 0, 2.3, 1.0), -1),
        ((2, 8, 8, 1.0, 0.0, 2, 1.0, 0.0, 0, 2.3, 1.0), -1),
        ((2, 8, 8, 1.0, 0.0, 2, 1.0, -0.5, 0, 2.3, 1.0), -1),
        ((2, 8, 8, 1.0, 0.0, 2, 1.0, math.inf, 0, 2.3, 1.0), 3),  # step 0 -> clamped to lo + 1
        # flat bracket (y_lo == y_hi): regula falsi undefined -> bisect
        ((1, 7, 8, 2.0, 2.0, 7, 2.0, 1.0, 0, 2.0, 1.0), -1),
        # too many slow proposals -> bisect, one fewer -> propose
        ((1, 7, 8, 1.0, 4.0, 7, 4.0, 9.0, SLOW_SECANT, 2.5, 1.0), -1),
        ((1, 7, 8, 1.0, 4.0, 7, 4.0, 9.0, SLOW_SECANT - 1, 2.5, 1.0), 4),
        # half-way rounds up: r = 0 + (1.5 - 1)/(2 - 1)*1 ... lo=0, hi=3, y 0 -> 3: r = 1.5 -> 2
        ((0, 3, 8, 0.0, 3.0, 3, 3.0, 1.0, 0, 1.5, 1.0), 2),
    ],
)
def test_secant_proposal_hand_cases(case, expected):
    assert _proposal_oracle(*case) == expected  # the oracle itself is right on hand values
    assert _call_proposal(*case) == expected


def test_secant_proposal_matches_the_definition_on_random_brackets():
    rng = np.random.default_rng(27)
    for _ in range(2000):
        m = int(rng.integers(3, 17))
        lo = int(rng.integers(-1, m - 1))
        hi = int(rng.integers(lo + 2, m + 1))
        y_lo, y_hi = rng.normal(size=2)
        p = lo if rng.random() < 0.5 and lo >= 0 else (hi if hi < m else max(lo, 0))
        y = float(rng.normal())
        slope = float(rng.choice([rng.normal(), math.nan, 0.0, 1e-300, 1e300]))
        slow = int(rng.integers(0, 3))
        target = float(rng.normal() * 3)
        direction = float(rng.choice([1.0, -1.0]))
        args = (lo, hi, m, y_lo, y_hi, p, y, slope, slow, target, direction)
        got = _call_proposal(*args)
        assert got == _proposal_oracle(*args), args
        if got >= 0:
            assert lo < got < hi  # strictly inside the bracket: every probe shrinks it


# --------------------------------------------------------------------------- _inverse90
def _pack(v, b, m=M):
    """One-cell 90-degree inverse whose level l outputs y_l = v[l] + b u_l (module docstring)."""
    n_full = len(v)
    tab = np.zeros((6, n_full))
    tab[4] = v
    offsets = np.arange(n_full, dtype=np.int64)
    kc = np.array([0.0, 1.0, 0.0, 0.0])
    mc = np.array([b, 0.0, 0.0, 0.0])
    return (offsets, tab, np.zeros(1), np.zeros(1), np.ones(1), kc, mc, U_MIN, STEP, n_full, 0, LEV0, m)


def _outputs(v, b):
    """(A_l, y_l) of the searched levels, computed as the model defines them."""
    a = np.array([v[LEV0 + i] for i in range(M)])
    u = np.array([U_MIN + (LEV0 + i) * STEP for i in range(M)])
    return a, a + b * u, u


def _level_of(u):
    """Nearest table level of u (half to even) and whether it was clamped."""
    r = float(np.rint((u - U_MIN) * (1.0 / STEP)))
    if r < 0 or r > N_FULL - 1:
        return int(min(max(r, 0), N_FULL - 1)), True
    return int(r), False


def _brute(v, b, target, exact, direction=1.0):
    """(global level, u, y, flags) of the inverse of a strictly monotone y (increasing for
    ``direction`` 1, decreasing for -1), from all levels."""
    a, y, u = _outputs(v, b)
    assert np.all(direction * np.diff(y) > 0)
    hit = [i for i in range(M) if y[i] == target]
    if hit:
        return LEV0 + hit[0], u[hit[0]], y[hit[0]], EXACT  # y(u_l) == y*: an exact hit
    if exact and b != 0.0:
        ok = []
        for i in range(M):
            us = (target - a[i]) / b
            lev, cl = _level_of(us)
            if lev == LEV0 + i and not cl:
                ok.append((i, us))
        assert len(ok) <= 1  # the test data keep the exact hit unique
        if ok:
            i, us = ok[0]
            return LEV0 + i, us, a[i] + b * us, EXACT
    below = [i for i in range(M) if direction * (y[i] - target) < 0]  # the bracket's low side
    lo = below[-1] if below else -1
    hi = lo + 1
    if lo < 0:
        i, infeasible = 0, abs(y[0] - target) > 1e-12 * (abs(target) + abs(y[0]))
    elif hi >= M:
        i, infeasible = M - 1, abs(y[-1] - target) > 1e-12 * (abs(target) + abs(y[-1]))
    else:
        i = lo if abs(y[lo] - target) <= abs(y[hi] - target) else hi
        infeasible = False
    ui = u[i]
    if b != 0.0:
        uc = min(max((target - a[i]) / b, u[i] - 0.4999999 * STEP), u[i] + 0.4999999 * STEP)
        lev, cl = _level_of(uc)
        ui = uc if (lev == LEV0 + i and not cl) else u[i]
    return LEV0 + i, ui, a[i] + b * ui, INFEASIBLE if infeasible else 0


def _same_as(got, want):
    """Level, input and flags exactly; the output A + B u within 2 ulp (fast-math may fuse it)."""
    assert (got[0], got[1], got[3]) == (want[0], want[1], want[3]), (got, want)
    assert abs(got[2] - want[2]) <= 2 * np.spacing(abs(want[2])), (got, want)


def _search(pack, target, exact, warm, hist, centre=-1, slope=math.nan):
    m = pack[-1]
    st, sf, ab = np.zeros(ST_SIZE, dtype=np.int64), np.zeros(SF_SIZE), np.zeros((4, 2))
    cache = (np.zeros(m), np.zeros(m), np.full(m, -1, dtype=np.int64))
    slope_mem = np.full(1, slope)
    hist = np.array(hist, dtype=np.int64)
    lev, u, y, flags, passes = _k._inverse90(target, pack, exact, hist, st, sf, ab, cache, 0, warm, centre,
                                             slope_mem)  # fmt: skip
    return (lev, u, y, flags), passes, slope_mem[0]


def _targets(y):
    """Adversarial targets: every level's output exactly, every gap's midpoint and quarter
    points, just beside each level (1 ulp), beyond both ends, and the ends within rounding."""
    t = list(y)
    t += list(0.5 * (y[1:] + y[:-1])) + list(0.75 * y[1:] + 0.25 * y[:-1])
    t += [np.nextafter(v, np.inf) for v in y] + [np.nextafter(v, -np.inf) for v in y]
    t += [y[0] - 1.0, y[-1] + 1.0, y[0] * (1 - 1e-14), y[-1] * (1 + 1e-14)]
    return t


def _histories():
    """hist pairs: none, one level, every extrapolation (including those clamped to the range)."""
    out = [(-1, -1)]
    out += [(p, -1) for p in range(M)]
    out += [(p, q) for p in range(M) for q in (p - 3, p - 1, p, p + 2) if 0 <= q < M]
    return out


CURVES = {
    # strictly increasing level outputs of very different shapes (b = 0: level-only output)
    "linear": (np.linspace(-1.0, 2.0, N_FULL), 0.0),
    "convex": (np.expm1(np.linspace(0.0, 6.0, N_FULL)), 0.0),  # regula falsi creeps here
    "concave": (-np.expm1(-np.linspace(0.0, 6.0, N_FULL)), 0.0),
    "step": (np.r_[np.zeros(6), np.ones(6)] + 1e-3 * np.arange(N_FULL), 0.0),  # near-saturated
    # affine in u within a level (b != 0), the exact correction possible, hits unique
    "affine": (np.linspace(0.0, 3.0, N_FULL) ** 2, 0.375),
}


@pytest.mark.parametrize("curve", sorted(CURVES))
@pytest.mark.parametrize("exact", [False, True])
def test_every_warm_start_returns_the_brute_force_inverse(curve, exact):
    v, b = CURVES[curve]
    pack = _pack(v, b)
    _, y, _ = _outputs(v, b)
    bound = ceil_log2(M + 1)
    for target in _targets(y):
        want = _brute(v, b, target, exact)
        for warm in WARMS:
            for hist in _histories() if warm != _k.WARM_OFF else [(-1, -1)]:
                for slope in (math.nan, 0.3, -0.3, 1e-300, 1e300):
                    got, passes, _ = _search(pack, target, exact, warm, hist, slope=slope)
                    if warm == _k.WARM_OFF:
                        cold = got
                        _same_as(got, want)
                    assert got == cold, (curve, target, warm, hist, slope)  # bit for bit
                    limit = {_k.WARM_OFF: bound, _k.WARM_SECANT: 2 * bound + 1}.get(warm, bound + 2)
                    assert 1 <= passes <= limit, (curve, target, warm, hist, slope, passes)
                    if warm == _k.WARM_OFF:
                        break


def test_warm_starts_from_an_iterate_centre_match_brute_force():
    """``centre`` (the previous fixed-point iterate's level) overrides the history."""
    v, b = CURVES["convex"]
    pack = _pack(v, b)
    _, y, _ = _outputs(v, b)
    for target in _targets(y):
        want = _brute(v, b, target, False)
        for warm in WARMS[2:]:
            for c in range(M):
                got, passes, _ = _search(pack, target, False, warm, (0, 7), centre=c, slope=2.0)
                _same_as(got, want)
                if want[3] == 0 and got[0] == LEV0 + c and y[c] == target:
                    assert passes == 1  # a hit on the centre is its first evaluation


def test_secant_steps_with_the_true_slope_land_on_the_target_gap():
    """Hand trace on a linear output y_l = l (local levels), y* = 6.5 (a tie: the lower end 6
    is chosen). Secant from c = 1 with the remembered slope 1: probe 1; r = 1 + 5.5 = 6.5 ->
    round half up 7; regula falsi in (1, 7) gives 6.5 -> 7, clamped to 6: 3 passes. Cold
    bisection over the gaps -1 .. 8: 3, 5, 6, 7 (4 passes); 'centre': 1, 2, then 5, 6, 7 (5)."""
    v = np.arange(N_FULL, dtype=float) - LEV0  # y_local(l) = l
    pack = _pack(v, 0.0)
    (lev, _, y, flags), passes, slope_after = _search(pack, 6.5, False, _k.WARM_SECANT, (1, 1), slope=1.0)
    assert (lev, y, flags) == (LEV0 + 6, 6.0, 0) and passes == 3
    # a remembered slope of 0.5: r = 1 + 5.5/0.5 = 12, clamped to 7; the slope of the probes
    # (1) then drives regula falsi to 6: 3 passes, and the memory holds the final bracket's 1
    (lev, _, y, flags), passes, slope_after = _search(pack, 6.5, False, _k.WARM_SECANT, (1, 1), slope=0.5)
    assert (lev, passes, slope_after) == (LEV0 + 6, 3, 1.0)
    assert _search(pack, 6.5, False, _k.WARM_OFF, (-1, -1))[1] == 4
    assert _search(pack, 6.5, False, _k.WARM_CENTRE, (1, 1))[1] == 5
    # a remembered slope of the wrong sign: the second probe is c's neighbour 2 (counted as a
    # proposal: bracket 7 -> 6 does not halve it, slow = 1), then the slope of the two probes
    # (1): r = 2 + 4.5 -> 7 (bracket 6 -> 5, slow = 2), so the next probe bisects (2 + 7) // 2
    # = 4, and regula falsi in (4, 7) gives 6.5 -> 7, clamped to 6: 1, 2, 7, 4, 6 = 5 passes
    assert _search(pack, 6.5, False, _k.WARM_SECANT, (1, 1), slope=-1.0)[1] == 5


def test_secant_search_on_a_convex_output_bisects_instead_of_creeping():
    """On exp-like outputs regula falsi from the low end moves one level per pass; the slow
    counter must switch to bisection, keeping the worst case at 2 ceil(log2(M + 1)) + 1."""
    v = np.r_[np.zeros(LEV0), np.exp(np.arange(M) * 3.0), np.zeros(N_FULL - LEV0 - M)]
    pack = _pack(v, 0.0)
    _, y, _ = _outputs(v, 0.0)
    worst = 0
    for target in _targets(y):
        for c in range(M):
            got, passes, _ = _search(pack, target, False, _k.WARM_SECANT, (c, c), slope=1.0)
            _same_as(got, _brute(v, 0.0, target, False))
            worst = max(worst, passes)
    assert worst <= 2 * ceil_log2(M + 1) + 1


def test_non_monotone_outputs_end_in_a_true_bracket_or_say_so():
    """For outputs that turn back no search can promise the cold result; what every one must
    keep: an unflagged result is a genuine adjacent gap (or hit, or end) of the evaluated y,
    and a flagged one returns an output of one of the levels."""
    rng = np.random.default_rng(5)
    for _ in range(60):
        v = rng.normal(size=N_FULL)
        pack = _pack(v, 0.0)
        _, y, _ = _outputs(v, 0.0)
        for target in rng.normal(size=6):
            for warm in WARMS:
                for hist in ((-1, -1), (3, 1), (6, 7)):
                    (lev, u, yy, flags), _, _ = _search(pack, target, False, warm, hist, slope=1.0)
                    i = lev - LEV0
                    assert 0 <= i < M and yy == y[i]
                    if flags & NONMONOTONE:
                        continue
                    ok = (yy == target or (i == 0 and target < y[0]) or (i == M - 1 and target > y[-1])
                          or (i + 1 < M and y[i] < target < y[i + 1])
                          or (i >= 1 and y[i - 1] < target < y[i]))  # fmt: skip
                    assert ok, (v, target, warm, hist, lev)


def _secant_probes(y, target, c, slope, m, neighbour=True, final_slope=False):
    """The probe sequence of the documented secant rule (``_secant90``'s docstring), naively.

    Probe c; while the bracket (a, b) (virtual ends -1, m) is open: regula falsi between two
    level ends, else a secant step from the last probe with the slope of the last two probes
    (the remembered one before the second probe), else c's neighbour on the target's side
    (second probe only; with ``neighbour=False``, as ``tracking._solve``: bisect); round half
    up, clamp into [a + 1, b - 1]. A proposal that leaves more than half of the bracket is
    slow; after two slow proposals in a row the next probe bisects.
    """
    a, b = -1, m
    probes = []
    p, slow, last, proposal = c, 0, None, False
    while True:
        probes.append(p)
        if y[p] == target:
            break
        width = b - a
        if y[p] < target:
            a = p
        else:
            b = p
        if b - a <= 1:
            break
        if proposal:
            slow = slow + 1 if 2 * (b - a) > width else 0
        if last is not None:
            slope = (y[p] - y[last]) / (p - last)
        last = p
        r = None
        if slow < SLOW_SECANT:
            if a >= 0 and b < m:
                if y[b] > y[a]:
                    r = a + (target - y[a]) * (b - a) / (y[b] - y[a])
            elif slope > 0:
                r = p + (target - y[p]) / slope
        if r is not None and math.isfinite(r):
            p, proposal = int(math.floor(min(max(r, a + 1.0), b - 1.0) + 0.5)), True
        elif neighbour and len(probes) == 1 and slow < SLOW_SECANT:
            p, proposal = (c + 1 if a == c else c - 1), True
        else:
            p, proposal, slow = (a + b) // 2, False, 0
    if final_slope:  # the slope handed to the next search: the final bracket's, else the last
        return probes, (y[b] - y[a]) / (b - a) if a >= 0 and b < m else slope
    return probes


def test_secant_search_makes_the_documented_probes():
    """The work of the secant start, probe for probe, on level-only outputs (no exact stop),
    over 8 and 16 levels (16: searches long enough that a halving proposal between two slow
    ones must reset the slow count)."""
    for m in (M, 16):
        ls = np.arange(m + 4, dtype=float) - LEV0
        curves = {"linear": ls, "convex": np.expm1(ls * 6.0 / (m - 1)), "exp": np.exp(1.5 * ls),
                  "concave": -np.expm1(-ls * 6.0 / (m - 1)), "cubic": (ls - m / 3) ** 3}  # fmt: skip
        for name, v in curves.items():
            pack = _pack(v, 0.0, m)
            y = v[LEV0 : LEV0 + m]
            assert np.all(np.diff(y) > 0)
            for target in _targets(y):
                for c in range(m):
                    for slope in (math.nan, 0.05, 0.3, 3.0, -1.0):
                        _, passes, _ = _search(pack, target, False, _k.WARM_SECANT, (c, c), slope=slope)
                        want = len(_secant_probes(y, target, c, slope, m))
                        assert passes == want, (m, name, target, c, slope)


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_monotone_check_ignores_rounding_but_not_a_real_step_back(direction):
    """search_record flags a level inside the bracket whose output goes back past an end, unless
    it goes back by rounding only (MONOTONE_SLACK of the two values: a 1-ulp step back of a sum
    is not a non-monotone output; 1e-13 relative is)."""
    from hemkit._kernels.search import MONOTONE_SLACK, NONMONO, search_init, search_record

    y_lo = direction * 0.05277948661019576
    for back, flagged in ((0.0, False), (1.0, False), (2.0, False), (1e3, True)):
        st, sf = np.zeros(ST_SIZE, dtype=np.int64), np.zeros(SF_SIZE)
        search_init(st, sf, 9, -1, False, 0)
        search_record(st, sf, 2, y_lo, direction * 1.0, direction)  # low end at level 2
        y = y_lo - direction * back * math.ulp(abs(y_lo))  # back ulps below y(2), in the direction
        search_record(st, sf, 5, y, direction * 1.0, direction)
        assert bool(st[NONMONO]) is flagged, (back, flagged)
    assert 2 * math.ulp(0.053) < MONOTONE_SLACK * 2 * 0.053 < 1e3 * math.ulp(0.053)
