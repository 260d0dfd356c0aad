"""The compiled loop's warm-started inverse and memoised plant change the work, never the run.

Oracle: the cold bisection (``warm_start='off'``, every update searches all levels from scratch,
as the Python engine's compensator does), against which each warm start must be bit-identical
on the seed's laws, on a reference with jumps (fast reference changes: the level moves many
steps between updates, so the warm probes miss and the search falls back to bisection) and on
the published 80 x 80 case. The work is checked against hand counts of the search.
"""

import warnings

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import hemkit as hk
from hemkit._kernels import closedloop as _k
from hemkit._kernels.search import SF_SIZE, ST_SIZE, ceil_log2
from hemkit.controllers import BoundaryLayerController, SlidingModeController, SuperTwistingController
from hemkit.loops.sliding_mode import KernelPlan, build_sliding_mode_models, simulate_closed_loop

from .control_setup import DT, models, reference

SIGNALS = ("outputs", "material_strain", "field", "control", "surface", "iterations", "flags")
# gains large enough that the field moves over 9-16 levels on the 16 x 16 set-up (with
# e_max = 0.05 the field stays on one level and every search is trivially the same)
LAWS = {
    "sign": lambda rod: SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.5),
    "layer": lambda rod: BoundaryLayerController(rod, lam=10.0, eta=1e-3, e_max=0.5, phi=2e-6),
    "twist": lambda rod: SuperTwistingController(rod, lam=10.0, alpha=0.5, beta=500.0),
}


def _jumps(plant, rod, n_steps):
    """The small plant's sinusoid plus a square wave of a quarter of the range every 4 updates."""
    t, yd, dyd = reference(plant, rod, n_steps)
    amp = 0.5 * (yd.max() - yd.min())
    square = 0.5 * amp * np.sign(np.sin(2 * np.pi * t / (80 * DT)))
    return t, yd + square, dyd


def _run(law, warm, ref=reference, n_steps=240, **kw):
    plant, inv, rod = models()
    t, yd, dyd = ref(plant, rod, n_steps)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return simulate_closed_loop(plant, rod, LAWS[law](rod), t, yd, reference_derivative=dyd,
                                    inverse_model=inv, warm_start=warm, **kw)  # fmt: skip


def _levels(r):
    ip = KernelPlan(models()[1])
    return np.round((r.field[r.update] - ip.u_min) / ip.step)


def _same(a, b):
    for name in SIGNALS:
        assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert_array_equal(a.final_states["plant"].fractions, b.final_states["plant"].fractions)
    assert_array_equal(a.final_states["inverse"].fractions, b.final_states["inverse"].fractions)


@pytest.mark.parametrize("law", sorted(LAWS))
@pytest.mark.parametrize("opts", [{}, {"coupling": "explicit"}, {"exact": False}])
def test_warm_starts_are_bit_identical_to_the_cold_search(law, opts):
    cold = _run(law, "off", **opts)
    assert np.unique(_levels(cold)).size >= 5  # the searches differ from update to update
    for warm in ("window", "centre", "secant"):
        r = _run(law, warm, **opts)
        _same(r, cold)
    if not opts:  # the default implicit case: the centre start saves passes (hand count below)
        assert r.evaluations.sum() < cold.evaluations.sum()


def test_fast_reference_changes_are_bit_identical():
    for law in sorted(LAWS):
        cold = _run(law, "off", ref=_jumps)
        assert np.abs(np.diff(_levels(cold))).max() >= 4  # beyond the warm probes' reach
        for warm in ("window", "centre", "secant"):
            _same(_run(law, warm, ref=_jumps), cold)


def test_cold_search_work_is_the_bisection_bound():
    """Cold, explicit: one search (<= ceil(log2(m + 1)) passes) and no plant pass per update (the
    trial output only decides the implicit iteration; the plant step applies the one input)."""
    plant, inv, _ = models()
    m = KernelPlan(inv).m
    r = _run("layer", "off", coupling="explicit")
    ev = r.evaluations[r.update]
    assert ev.max() == ceil_log2(m + 1)  # a full bisection, with nothing added
    assert ev.min() >= 1
    assert_array_equal(r.evaluations[~r.update], 0)
    imp = _run("layer", "off")  # implicit: each iteration adds the plant's trial level
    assert imp.evaluations[imp.update].max() > ceil_log2(m + 1)


def test_flush_window_rule_against_brute_force():
    """_flush_due(k, every, n): a periodic flush (after plant step j, j % FLUSH_EVERY == 0) falls in
    j = k + 1 .. min(k + every, n - 1) -- enumerated over every small case, both answers seen."""
    from hemkit._kernels.cells import FLUSH_EVERY

    seen = set()
    for n in (2, 15, 17, 40):
        for every in (1, 3, 10, 16, 17, 40):
            for k in range(0, n - 1, every):
                want = any(j % FLUSH_EVERY == 0 for j in range(k + 1, min(k + every, n - 1) + 1))
                assert _k._flush_due(k, every, n) == want, (k, every, n)
                seen.add(want)
    assert seen == {True, False}


@pytest.mark.parametrize("coupling", ["implicit", "explicit"])
def test_deferred_commits_leave_the_inverse_state_of_eager_commits(coupling):
    """The loop commits an explicit update's level right after its search and an implicit one's at
    the next update, flushing with the commit when a periodic flush falls before the next read.
    Oracle: the eager schedule replayed with the kernels -- commit every accepted level at its update,
    flush every FLUSH_EVERY plant steps and at the end -- gives the same state, bit for bit."""
    from hemkit._kernels.cells import FLUSH_EVERY, flush_array
    from hemkit._kernels.inverse import commit90

    plant, inv, _ = models()
    ip = KernelPlan(inv)
    r = _run("sign", "secant", coupling=coupling, n_steps=250)  # 250 - 1 steps: the last window is cut
    assert np.unique(_levels(r)).size >= 5
    xi = inv.initial_state("poled").fractions
    xp, xm = xi[0].reshape(-1).copy(), xi[1].reshape(-1).copy()
    tab = ip.coefficients
    levels = iter(_levels(r).astype(np.int64))
    for k in range(r.timepts.size - 1):
        if r.update[k + 1]:
            commit90(0, next(levels), False, ip.offsets, tab[0], tab[1], tab[2], tab[3], tab[4], tab[5],
                     xp, xm, ip.weights, ip.weights[:0])  # fmt: skip
        if (k + 1) % FLUSH_EVERY == 0:
            flush_array(xp)
            flush_array(xm)
    flush_array(xp)
    flush_array(xm)
    fin = r.final_states["inverse"].fractions
    assert_array_equal(fin[0].reshape(-1), xp)
    assert_array_equal(fin[1].reshape(-1), xm)


def test_centre_start_costs_one_pass_on_a_hit_of_the_centre():
    """Hand-traced search: with hist = (p, p) the centre is p; a target inside p's rounding cell
    (exact correction) is found by its first evaluation, a target in the gap above p by at most
    two, where the cold bisection from the middle needs more."""
    plant, inv, _ = models()
    ip = KernelPlan(inv)
    xi = inv.initial_state("poled").fractions
    pack = (ip.offsets, ip.coefficients, xi[0].reshape(-1).copy(), xi[1].reshape(-1).copy(), ip.weights,
            ip.kc, ip.mc, ip.u_min, ip.step, ip.n_full, ip.rounding, ip.lev0, ip.m)  # fmt: skip
    p = ip.m // 3  # away from the cold search's first probe (m - 1) // 2
    u_p = ip.u_min + (ip.lev0 + p) * ip.step
    y = inv.simulate(np.array([0.0, inv.dt]), np.array([0.0, u_p]), "poled").strain[-1]  # y at level p
    def search(target, warm):
        st, sf, ab = np.zeros(ST_SIZE, dtype=np.int64), np.zeros(SF_SIZE), np.zeros((4, 2))
        cache = (np.zeros(ip.m), np.zeros(ip.m), np.full(ip.m, -1, dtype=np.int64))
        hist = np.array([p, p], dtype=np.int64)
        return _k._inverse90(target, pack, True, hist, st, sf, ab, cache, 0, warm, -1, np.full(1, np.nan))

    lev, u, yy, flags, passes = search(y, _k.WARM_CENTRE)
    assert (lev, passes) == (ip.lev0 + p, 1) and flags & 4  # exact hit at the centre
    assert search(y, _k.WARM_WINDOW)[4] == 3  # c - 1, c + 1, then c
    y_up = inv.simulate(np.array([0.0, inv.dt]), np.array([0.0, u_p + ip.step]), "poled").strain[-1]
    target = y + 0.5 * (y_up - y)  # midway between the outputs of levels p and p + 1
    res = search(target, _k.WARM_CENTRE)
    cold = search(target, _k.WARM_OFF)
    assert res[:4] == cold[:4]
    assert res[4] <= 2 < cold[4]


def test_secant_start_reaches_a_level_two_below_the_centre_in_two_passes():
    """Hand-traced search for the level turning back (the extrapolation misses by 2): with hist =
    (p, p), the remembered slope s = (y(p) - y(p - 2)) / 2 and the target y(p - 2), the secant
    start probes p (above the target) and then p + (y* - y(p)) / s = p - 2, an exact hit; the
    centre start probes p, p - 1 and then bisects the levels below p - 1."""
    plant, inv, _ = models()
    ip = KernelPlan(inv)
    xi = inv.initial_state("poled").fractions
    pack = (ip.offsets, ip.coefficients, xi[0].reshape(-1).copy(), xi[1].reshape(-1).copy(), ip.weights,
            ip.kc, ip.mc, ip.u_min, ip.step, ip.n_full, ip.rounding, ip.lev0, ip.m)  # fmt: skip
    p = ip.m // 3

    def y_at(lev):
        u = ip.u_min + (ip.lev0 + lev) * ip.step
        return inv.simulate(np.array([0.0, inv.dt]), np.array([0.0, u]), "poled").strain[-1]

    target = y_at(p - 2)
    slope = (y_at(p) - target) / 2
    assert slope > 0

    def search(warm, slope_mem):
        st, sf, ab = np.zeros(ST_SIZE, dtype=np.int64), np.zeros(SF_SIZE), np.zeros((4, 2))
        cache = (np.zeros(ip.m), np.zeros(ip.m), np.full(ip.m, -1, dtype=np.int64))
        hist = np.array([p, p], dtype=np.int64)
        mem = np.array([slope_mem])
        return _k._inverse90(target, pack, True, hist, st, sf, ab, cache, 0, warm, -1, mem), mem[0]

    cold, _ = search(_k.WARM_OFF, np.nan)
    sec, mem = search(_k.WARM_SECANT, slope)
    centre, _ = search(_k.WARM_CENTRE, np.nan)
    assert cold[0] == ip.lev0 + p - 2 and cold[3] & 4  # the exact hit the probes must find
    assert sec[:4] == cold[:4] and centre[:4] == cold[:4]
    assert sec[4] == 2
    assert centre[4] >= 2 + ceil_log2(p - 1)  # p, p - 1, then a bisection over levels 0 .. p - 2
    # no remembered slope: the second probe is c's neighbour (as 'centre'), whose slope steers the third
    nos, mem2 = search(_k.WARM_SECANT, np.nan)
    assert nos[:4] == cold[:4] and nos[4] == 3
    assert 0.5 * slope < mem2 < 2.0 * slope  # the slope of the last two probes is remembered


@pytest.mark.slow
def test_seed_case_warm_equals_cold_on_the_published_grid():
    """The seed's sec. 4.4 case (80 x 80, 5000 steps): every warm start gives the cold run, bit for bit."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        plant, inv, rod = build_sliding_mode_models(dt=DT, control_every=10)
        t = DT * np.arange(5000)
        yd = 1e-4 * np.sin(20 * np.pi * t) + 3e-4
        dyd = 1e-4 * 20 * np.pi * np.cos(20 * np.pi * t)
        def run(w):
            ctrl = SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.56184)
            return simulate_closed_loop(plant, rod, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv,
                                        warm_start=w)  # fmt: skip

        runs = {w: run(w) for w in ("off", "window", "centre", "secant")}
    for w in ("window", "centre", "secant"):
        _same(runs[w], runs["off"])
    passes = {w: r.evaluations.sum() / r.update.sum() for w, r in runs.items()}
    assert passes["secant"] < passes["centre"] < passes["window"] < passes["off"]


def test_bad_warm_start():
    with pytest.raises(hk.ParameterError, match="warm_start"):
        _run("sign", "hot", n_steps=20)
