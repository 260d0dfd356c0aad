"""Time loops of the 180-degree model (seed secs. 2.1.1, 2.2.1).

State layout: ``x[j * nc + k]`` is the positive dipole fraction x+ at interaction node j
and coercive node k (the flattened ``(n_interaction, n_coercive)`` array, the seed's X of
eq. 2.38). ``w`` holds the combined weights U (eq. 2.41) in the same layout. Kernels return
the integral ``sum w x`` per time; the output equation (2.7) is applied by the model.

Look-up tables store, per effective-field row r, the ``nc`` coefficients g and d of
``x_new = g x + d``. Quantized level l uses the ``ni * nc`` entries starting at
``offsets[l]``: every layout (naive, shifted, interleaved) feeds the same contiguous loop,
only the offsets differ.
"""

from __future__ import annotations

import numpy as np

from . import jit
from .cells import FLUSH, FLUSH_EVERY, flush, flush_array, ie180_coefficients, quantize, quantize_array


@jit
def bdf2_coefficients(h, h_prev):
    """Variable-step BDF2 coefficients (a, b, beta) for step ``h`` after ``h_prev``.

    x_{n+1} = a x_n - b x_{n-1} + beta h f(x_{n+1}); a = (1+r)^2/(1+2r), b = r^2/(1+2r),
    beta = (1+r)/(1+2r) with r = h/h_prev (r = 1: 4/3, 1/3, 2/3).
    """
    r = h / h_prev
    d = 1.0 + 2.0 * r
    return (1.0 + r) * (1.0 + r) / d, r * r / d, (1.0 + r) / d


@jit(inline="always")
def step_weights(bdf2, h, h_prev):
    """(a, b, beta h) of a step: x_new = g (a x - b x_prev) + d with the cell solved for beta h.

    Implicit Euler (1, 0, h), or variable-step BDF2 (:func:`bdf2_coefficients`) when ``bdf2``
    and a previous step ``h_prev`` > 0 exists. Shared by the 180- and 90-degree direct steps.
    """
    a = 1.0
    b = 0.0
    beta = 1.0
    if bdf2 and h_prev > 0.0:
        a, b, beta = bdf2_coefficients(h, h_prev)
    return a, b, beta * h


@jit(inline="always")
def law_constants(params):
    """(scale, c1, c2) of the packed rate law ``params`` (``hemkit.rates.RateLaw``)."""
    return params[0], params[1], params[2]


@jit
def weighted_sum(w, x):
    """sum(w * x) over equal-length 1-D arrays."""
    acc = 0.0
    for i in range(x.shape[0]):
        acc += w[i] * x[i]
    return acc


@jit
def direct_step180(u, h, h_prev, bdf2, x, x_prev, ei, fc, w, law, params, store):
    """One step of every cell to input ``u`` with rates evaluated per cell; return sum w x_new.

    Implicit Euler (2.36), or BDF2 when ``bdf2`` and ``h_prev`` > 0: x_new = g (a x - b x_prev)
    + d. With ``store`` the new state goes to ``x`` (the old one to ``x_prev``); without, nothing
    is written (the read-only look-ahead of ``candidates180``). ``law`` and ``params`` = (scale,
    c1, c2) are the packed rate law (``hemkit.rates.RateLaw``).
    """
    scale, c1, c2 = law_constants(params)
    ni = ei.shape[0]
    nc = fc.shape[0]
    a, b, hb = step_weights(bdf2, h, h_prev)
    acc = 0.0
    for j in range(ni):
        f = scale * (ei[j] + u)
        base = j * nc
        for k in range(nc):
            i = base + k
            g, d = ie180_coefficients(law, f, fc[k], c1, c2, hb)
            xn = flush(g * (a * x[i] - b * x_prev[i]) + d)
            if store:
                x_prev[i] = x[i]
                x[i] = xn
            acc += w[i] * xn
    return acc


@jit
def evolve180(timepts, inputs, x, x_prev, h_prev, ei, fc, w, law, params, bdf2, sums):
    """Advance x+ through ``inputs`` by implicit Euler (2.36) or BDF2; fill ``sums``.

    ``x`` holds the state at ``timepts[0]`` and is overwritten by the final state;
    ``x_prev`` the state one step earlier (BDF2 only) and ``h_prev`` that step (<= 0: none,
    the first step is then implicit Euler). Returns the last step.
    """
    sums[0] = weighted_sum(w, x)
    for n in range(1, inputs.shape[0]):
        h = timepts[n] - timepts[n - 1]
        sums[n] = direct_step180(inputs[n], h, h_prev, bdf2, x, x_prev, ei, fc, w, law, params, True)
        h_prev = h
    return h_prev


@jit
def build_table180(rows, fc, law, params, h, g_out, d_out):
    """Fill g, d for every effective field ``rows[r]`` and coercive node: entry r*nc + k."""
    scale, c1, c2 = law_constants(params)
    nc = fc.shape[0]
    for r in range(rows.shape[0]):
        f = scale * rows[r]
        for k in range(nc):
            g, d = ie180_coefficients(law, f, fc[k], c1, c2, h)
            g_out[r * nc + k] = g
            d_out[r * nc + k] = d


@jit(inline="always")
def table180_block(offset, g_tab, d_tab, x, w, store):
    """Sum w (g x + d) for the table block at ``offset``; with ``store`` also x <- g x + d.

    The one source of the 180-degree table update. Inlined at the numba IR level into its
    callers (``inline="always"``): called from the generated inverse loops through an
    evaluate/commit wrapper it otherwise stayed a separate call and the 40x40 inverse ran
    ~15-20% slower. Callers pass a literal ``store``, which LLVM folds after inlining.

    In place on purpose: a two-array version called with ``out is x`` makes LLVM's runtime
    alias check fail and run the scalar fallback loop (measured ~1000 vs ~270 ns at 40x40),
    and writing into a second buffer costs ~2x (write-allocate traffic). The read-only form
    (``store`` false) is what the inverse evaluates candidates with, applying the accepted
    level in place once: stores to a second buffer cost ~2x per evaluation (write-allocate
    traffic and an L1 working set of three arrays), measured at 40x40.
    """
    n = x.shape[0]
    half = n // 2
    g = g_tab[offset : offset + n]
    d = d_tab[offset : offset + n]
    acc0 = 0.0
    acc1 = 0.0
    for i in range(half):
        j = i + half
        x0 = g[i] * x[i] + d[i]
        x1 = g[j] * x[j] + d[j]
        if store:
            x[i] = x0
            x[j] = x1
        acc0 += w[i] * x0
        acc1 += w[j] * x1
    for i in range(2 * half, n):
        xn = g[i] * x[i] + d[i]
        if store:
            x[i] = xn
        acc0 += w[i] * xn
    return acc0 + acc1


@jit(inline="always")
def step180_table(offset, g_tab, d_tab, x, w):
    """One table-driven step in place: x <- g x + d; return sum w x (:func:`table180_block`)."""
    return table180_block(offset, g_tab, d_tab, x, w, True)


@jit(inline="always")
def eval180_table(offset, g_tab, d_tab, x, w):
    """Read-only evaluation: sum w (g x + d) for the block at ``offset`` (no stores)."""
    return table180_block(offset, g_tab, d_tab, x, w, False)


@jit
def evolve180_table(inputs, u_min, inv_step, n_levels, rounding, offsets, g_tab, d_tab, x, w, levels, sums):
    """Whole time loop: quantize ``inputs[n]``, step from its table block, fill ``sums``.

    ``levels`` receives the level indices (levels[0] too; inputs[0] only enters the output).
    Returns the number of clamped samples. The state is flushed every FLUSH_EVERY steps
    and on return (see ``cells.FLUSH``).
    """
    clamped = quantize_array(inputs, u_min, inv_step, n_levels, levels, rounding)
    sums[0] = weighted_sum(w, x)
    for n in range(1, inputs.shape[0]):
        sums[n] = step180_table(offsets[levels[n]], g_tab, d_tab, x, w)
        if n % FLUSH_EVERY == 0:
            flush_array(x)
    flush_array(x)
    return clamped


@jit
def slow_step180(u, x, ei, fc, w, store):
    """Rule (2.18) at input ``u``: switched cells become 0 or 1; return sum w x_new.

    With ``store`` the state is updated in place, otherwise nothing is written. Strict
    inequalities, as (2.18) and the athermal rate (2.16): a tie E + E_I = +-F_c keeps the
    cell's state (docs/testing.md, "Tie convention").
    """
    ni = ei.shape[0]
    nc = fc.shape[0]
    acc = 0.0
    for j in range(ni):
        ee = ei[j] + u
        base = j * nc
        for k in range(nc):
            i = base + k
            if ee > fc[k]:  # stores only where a cell switches, as before the look-ahead existed
                v = 1.0
                if store:
                    x[i] = v
            elif ee < -fc[k]:
                v = 0.0
                if store:
                    x[i] = v
            else:
                v = x[i]
            acc += w[i] * v
    return acc


@jit
def evolve180_slow(inputs, x, ei, fc, w, sums):
    """Athermal slow-input rule (2.18), O(ni*nc): each sample sets switched cells to 0 or 1."""
    sums[0] = weighted_sum(w, x)
    for n in range(1, inputs.shape[0]):
        sums[n] = slow_step180(inputs[n], x, ei, fc, w, True)


@jit
def stream_step180(u, u_min, inv_step, n_levels, rounding, offsets, g_tab, d_tab, x, w, count):
    """One real-time step (quantize, table step, periodic flush); return (sum w x, clamped)."""
    lev, clamped = quantize(u, u_min, inv_step, n_levels, rounding)
    acc = step180_table(offsets[lev], g_tab, d_tab, x, w)
    if count % FLUSH_EVERY == 0:
        flush_array(x)
    return acc, clamped


# ------------------------------------------------------------------ active band
# An identity entry (g, d) = (1, 0) leaves its cell bit for bit unchanged: fma(1, x, 0) = x
# (and 1 * x + 0 = x without contraction). ``band.table_band`` records, per table row r, the
# range [band_lo[r], band_hi[r]) of coercive nodes holding every non-identity entry of the
# row; a level's block uses rows offset // nc + j, so the band kernels update only those
# cells and return the change of sum w x. The state stays bit-identical to the dense step;
# the output integral is the same sum in another order (running sum, resynchronized from the
# whole state at every flush), see docs/performance-notes.md.


@jit(inline="always")
def row_update(g_tab, d_tab, x, w, o, base, lo, hi, store, delta):
    """``delta`` + sum w (g x + d - x) over cells [lo, hi) of the row at state ``base``, table entry ``o``.

    With ``store`` (a literal at every call, folded after inlining) also x <- g x + d there.
    The row loop of the band and held-input (settle) kernels. ``delta`` is what the sum starts
    from: :func:`band180_block` passes 0.0 and adds the row sums afterwards (one short
    reduction chain per row); a caller that carries a running sum through the rows passes it.
    """
    g = g_tab[o + lo : o + hi]
    d = d_tab[o + lo : o + hi]
    xs = x[base + lo : base + hi]
    ws = w[base + lo : base + hi]
    for i in range(hi - lo):
        xo = xs[i]
        xn = g[i] * xo + d[i]
        if store:
            xs[i] = xn
        delta += ws[i] * (xn - xo)
    return delta


@jit(inline="always")
def band180_block(offset, g_tab, d_tab, x, w, band_lo, band_hi, nc, store):
    """Sum w (g x + d - x) over the active cells of block ``offset``; with ``store`` also x <- g x + d.

    The one source of the band update; callers pass a literal ``store`` (folded after inlining).
    Each row's sum starts from 0 and is added afterwards: carried through the rows, the running
    sum put every row's vector reduction on one dependency chain (the band step at 40x40 ran
    1.1-1.9x the dense step; per row: 0.85-1.1x in the scratch A/B of docs/performance-notes.md).
    Empty rows (the table's identity rows) are skipped.
    """
    ni = x.shape[0] // nc
    r0 = offset // nc
    delta = 0.0
    for j in range(ni):
        lo = int(band_lo[r0 + j])
        hi = int(band_hi[r0 + j])
        if hi > lo:
            base = j * nc
            delta += row_update(g_tab, d_tab, x, w, offset + base, base, lo, hi, store, 0.0)
    return delta


@jit(inline="always")
def step180_band(offset, g_tab, d_tab, x, w, band_lo, band_hi, nc):
    """Update x <- g x + d on the active cells of block ``offset``; return sum w (x_new - x_old)."""
    return band180_block(offset, g_tab, d_tab, x, w, band_lo, band_hi, nc, True)


@jit(inline="always")
def eval180_band(offset, g_tab, d_tab, x, w, band_lo, band_hi, nc):
    """Read-only: sum w (g x + d - x) over the active cells of the block at ``offset``."""
    return band180_block(offset, g_tab, d_tab, x, w, band_lo, band_hi, nc, False)


@jit
def evolve180_band(inputs, u_min, inv_step, n_levels, rounding, offsets, g_tab, d_tab, x, w, band_lo,
                   band_hi, nc, levels, sums):  # fmt: skip
    """:func:`evolve180_table` through the active band (the same state bit for bit).

    The output integral is carried as a running sum s += sum w (x_new - x_old) and recomputed
    from the whole state at every flush (every FLUSH_EVERY steps), so it is the dense kernel's
    sum up to the rounding of at most FLUSH_EVERY increments.
    """
    clamped = quantize_array(inputs, u_min, inv_step, n_levels, levels, rounding)
    s = weighted_sum(w, x)
    sums[0] = s
    for n in range(1, inputs.shape[0]):
        s += step180_band(offsets[levels[n]], g_tab, d_tab, x, w, band_lo, band_hi, nc)
        sums[n] = s
        if n % FLUSH_EVERY == 0:
            flush_array(x)
            s = weighted_sum(w, x)
    flush_array(x)
    return clamped


# ------------------------------------------------------- state-based skip (held input)
# Exact by determinism: at an unchanged level a cell's update x <- g x + d uses the same (g, d)
# as in the last step, so a cell that the last update left bit for bit unchanged is unchanged
# again. Per row the kernel keeps the range [act_lo, act_hi) that spans every cell changed by
# the last update (a superset: unchanged cells inside it are recomputed, which is exact too).
# A new level resets the ranges to the level's table band; a flush re-activates every cell
# it changes. Leading and trailing unchanged cells of a range are found by a scan that stores
# nothing, the interior is updated as in the band step.


@jit(inline="always")
def settle_step180(offset, g_tab, d_tab, x, w, nc, act_lo, act_hi, shrink, work):
    """One step on the rows' active ranges, first shrinking them if ``shrink``; return delta S.

    Shrinking drops the leading and trailing cells of a range that this step leaves unchanged
    (found by a scan that stores nothing; they are fixed points of the level's update).
    ``work[0]`` += cells updated.
    """
    ni = x.shape[0] // nc
    delta = 0.0
    updated = 0
    for j in range(ni):
        lo = act_lo[j]
        hi = act_hi[j]
        if lo >= hi:
            continue
        base = j * nc
        o = offset + base
        if shrink:
            while lo < hi:  # leading cells the step leaves unchanged
                xo = x[base + lo]
                if g_tab[o + lo] * xo + d_tab[o + lo] != xo:
                    break
                lo += 1
            while hi > lo:  # trailing unchanged cells
                xo = x[base + hi - 1]
                if g_tab[o + hi - 1] * xo + d_tab[o + hi - 1] != xo:
                    break
                hi -= 1
            act_lo[j] = lo
            act_hi[j] = hi
        delta = row_update(g_tab, d_tab, x, w, o, base, lo, hi, True, delta)
        updated += hi - lo
    work[0] += updated
    return delta


@jit
def settle_reset(offset, band_lo, band_hi, nc, ni, act_lo, act_hi):
    """Active ranges = the table band of the level whose block starts at ``offset``."""
    r0 = offset // nc
    for j in range(ni):
        act_lo[j] = band_lo[r0 + j]
        act_hi[j] = band_hi[r0 + j]


@jit
def settle_flush(x, nc, act_lo, act_hi):
    """:func:`cells.flush_array` that widens each row's range over the cells it changes."""
    ni = x.shape[0] // nc
    for j in range(ni):
        base = j * nc
        for k in range(nc):
            v = x[base + k]
            if v != 0.0 and abs(v) < FLUSH:
                x[base + k] = 0.0
                if act_lo[j] >= act_hi[j]:
                    act_lo[j] = k
                    act_hi[j] = k + 1
                else:
                    if k < act_lo[j]:
                        act_lo[j] = k
                    if k + 1 > act_hi[j]:
                        act_hi[j] = k + 1


#: steps between the shrink scans of the held-input skip (the scan costs about a step of the range)
SHRINK_EVERY = 8


@jit
def evolve180_settle(inputs, u_min, inv_step, n_levels, rounding, offsets, g_tab, d_tab, x, w, band_lo,
                     band_hi, nc, levels, sums, work):  # fmt: skip
    """:func:`evolve180_table` skipping the cells a held level leaves unchanged (same state bits).

    Output integral as :func:`evolve180_band` (running sum, recomputed at every flush).
    The ranges shrink every SHRINK_EVERY steps (a scan per row end). ``work`` (int64, 1): cells
    updated over the run (the active fraction is its ratio to (n - 1) N_I N_c). Returns the
    number of clamped samples.
    """
    clamped = quantize_array(inputs, u_min, inv_step, n_levels, levels, rounding)
    ni = x.shape[0] // nc
    act_lo = np.zeros(ni, dtype=np.int64)
    act_hi = np.zeros(ni, dtype=np.int64)
    s = weighted_sum(w, x)
    sums[0] = s
    prev = -1
    for n in range(1, inputs.shape[0]):
        lev = levels[n]
        off = offsets[lev]
        if lev != prev:
            settle_reset(off, band_lo, band_hi, nc, ni, act_lo, act_hi)
            prev = lev
        s += settle_step180(off, g_tab, d_tab, x, w, nc, act_lo, act_hi, n % SHRINK_EVERY == 1, work)
        sums[n] = s
        if n % FLUSH_EVERY == 0:
            settle_flush(x, nc, act_lo, act_hi)
            s = weighted_sum(w, x)
    settle_flush(x, nc, act_lo, act_hi)
    return clamped
