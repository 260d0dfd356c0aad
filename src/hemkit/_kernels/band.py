"""Active bands of look-up tables: which cells a table level can change at all.

A table entry equal to the identity update (180-degree: g = 1, d = 0; 90-degree: N = I,
d = 0) leaves its cell bit for bit unchanged. Per table row (one effective field) the
non-identity entries lie in one range of coercive nodes; the band kernels of ``ferro180``
update only that range.
"""

from __future__ import annotations

from . import jit


@jit
def table_band(coef, n_entries, nc, identity, band_lo, band_hi):
    """Per row r: [band_lo[r], band_hi[r]) spans every entry differing from ``identity``.

    ``coef`` has shape (n_planes, >= n_entries); ``identity[p]`` is plane p's identity value.
    A row with no such entry gets the empty range [0, 0). Returns the number of non-identity
    entries.
    """
    n_planes = coef.shape[0]
    n_rows = n_entries // nc
    count = 0
    for r in range(n_rows):
        first = -1
        last = -1
        for k in range(nc):
            i = r * nc + k
            same = True
            for p in range(n_planes):
                if coef[p, i] != identity[p]:
                    same = False
                    break
            if not same:
                count += 1
                if first < 0:
                    first = k
                last = k
        if first < 0:
            band_lo[r] = 0
            band_hi[r] = 0
        else:
            band_lo[r] = first
            band_hi[r] = last + 1
    return count


@jit
def level_fractions(offsets, nc, ni, band_lo, band_hi, out):
    """Fraction of the ni * nc cells inside the band, per level (block at ``offsets[l]``)."""
    for lev in range(offsets.shape[0]):
        r0 = offsets[lev] // nc
        total = 0
        for j in range(ni):
            total += band_hi[r0 + j] - band_lo[r0 + j]
        out[lev] = total / (ni * nc)
