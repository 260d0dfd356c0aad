"""Independent oracle for the 180-degree active-band step (issue 27: per-row sums, empty rows
skipped).

The band step must give the dense table step x <- g x + d over every cell of a level's block,
and the increment sum w (x_new - x_old), because outside a row's band [band_lo, band_hi) every
entry is the identity (g, d) = (1, 0). The oracle is that dense step in NumPy on a hand-built
table whose bands are chosen adversarially (empty rows, single cells, bands touching either
row end, full rows, a different band per level so the level's rows must be the ones read).
All values are small dyadic rationals, so every product and sum is exact in binary floating
point whatever the summation order or fused multiply-adds: the comparisons are bit for bit.
"""

import numpy as np

from hemkit._kernels.band import table_band
from hemkit._kernels.ferro180 import eval180_band, evolve180_band, step180_band

NI, NC, LEVELS = 6, 8, 5  # 6 x 8 grid (rows x coercive nodes), 5 table levels


def _table(seed):
    """(g, d, band_lo, band_hi) with chosen bands; entries at both band ends are non-identity."""
    rng = np.random.default_rng(seed)
    n = NI * NC
    g = np.ones(LEVELS * n)
    d = np.zeros(LEVELS * n)
    lo = np.zeros(LEVELS * NI, dtype=np.int64)
    hi = np.zeros(LEVELS * NI, dtype=np.int64)
    shapes = [(0, 0), (0, NC), (0, 1), (NC - 1, NC), (3, 4), (2, 7)]  # empty, full, ends, single
    for lev in range(LEVELS):
        order = rng.permutation(len(shapes))
        for j in range(NI):
            a, b = shapes[order[j]]
            r = lev * NI + j
            lo[r], hi[r] = a, b
            base = lev * n + j * NC
            for k in range(a, b):
                g[base + k] = rng.integers(0, 16) / 16.0  # dyadic g in [0, 1)
                d[base + k] = rng.integers(-8, 9) / 32.0
            if b > a:  # the band is tight: its end entries differ from the identity
                g[base + a] = 0.5
                g[base + b - 1] = 0.25
    return g, d, lo, hi


def _dense(g, d, x, w, lev):
    """The dense step in NumPy: (new state, sum w (x_new - x_old))."""
    o = lev * NI * NC
    xn = g[o : o + x.size] * x + d[o : o + x.size]
    return xn, float(np.sum(w * (xn - x)))


def _state(seed):
    rng = np.random.default_rng(seed)
    x = rng.integers(0, 17, NI * NC) / 16.0
    w = rng.integers(1, 5, NI * NC) / 8.0
    return x, w


def test_table_band_finds_the_chosen_bands():
    g, d, lo, hi = _table(1)
    coef = np.vstack([g, d])
    got_lo = np.zeros_like(lo)
    got_hi = np.zeros_like(hi)
    count = table_band(coef, g.size, NC, np.array([1.0, 0.0]), got_lo, got_hi)
    np.testing.assert_array_equal(got_lo, lo)
    np.testing.assert_array_equal(got_hi, hi)
    assert count == int(np.sum((g != 1.0) | (d != 0.0)))


def test_band_step_and_evaluation_equal_the_dense_step_on_every_level():
    """Every level has its own band rows (a permutation of the shapes): reading another level's
    rows, a wrong row range or a skipped row misses changed cells or touches identity ones."""
    for seed in range(4):
        g, d, lo, hi = _table(seed)
        for lev in range(LEVELS):
            x, w = _state(100 + seed)
            want_x, want_delta = _dense(g, d, x, w, lev)
            assert np.any(want_x != x)  # the level changes something
            x_eval = x.copy()
            assert eval180_band(lev * NI * NC, g, d, x_eval, w, lo, hi, NC) == want_delta
            np.testing.assert_array_equal(x_eval, x)  # read-only
            delta = step180_band(lev * NI * NC, g, d, x, w, lo, hi, NC)
            assert delta == want_delta
            np.testing.assert_array_equal(x, want_x)


def test_evolve_band_equals_the_dense_loop():
    """Three steps through levels chosen by the quantizer (dyadic values stay exact for three
    steps): state bit for bit, and the running sum equals the dense sums w . x."""
    g, d, lo, hi = _table(3)
    x, w = _state(4)
    u_min, step = -1.0, 0.5
    inputs = np.array([0.0, 1.0, -1.0, 0.5])  # levels 2, 4, 0, 3
    offsets = np.arange(LEVELS, dtype=np.int64) * NI * NC
    levels = np.zeros(inputs.size, dtype=np.int64)
    sums = np.zeros(inputs.size)
    want = [float(np.sum(w * x))]
    xd = x.copy()
    for u in inputs[1:]:
        lev = int(np.rint((u - u_min) / step))
        xd, _ = _dense(g, d, xd, w, lev)
        want.append(float(np.sum(w * xd)))
    clamped = evolve180_band(inputs, u_min, 1.0 / step, LEVELS, 0, offsets, g, d, x, w, lo, hi, NC, levels,
                             sums)  # fmt: skip
    assert clamped == 0
    np.testing.assert_array_equal(levels, [2, 4, 0, 3])
    np.testing.assert_array_equal(x, xd)
    np.testing.assert_array_equal(sums, want)
