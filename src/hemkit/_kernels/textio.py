"""Float-to-text kernel of the CSV writer (round-trip exact decimal strings).

Python's ``repr`` (shortest round-trip digits) costs ~1 us per value, so a 10-million-row
file took half a minute to write. This kernel prints each float64 with 16 significant
digits when those read back to the same double and with 17 otherwise (17 correctly
rounded digits always read back exactly). The digits come from ``|x| * 10^p`` evaluated
in double-double arithmetic (Dekker's error-free product; ~1e-32 relative error, far
below the 1e-17 a correctly rounded digit needs), so every written value parses back to
the identical double. Layout follows ``repr``: positional for decimal exponents -4..15
(with a trailing ``.0`` for integers), otherwise ``d.ddde+XX``.

Compiled without fast-math: reassociation or contraction would destroy the error-free
transformations.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from . import jit

#: decimal exponents handled here; values outside (|x| < 1e-280 or > 1e290, inf, NaN) are
#: left to the Python fallback (the kernel reports the first one)
P_MIN, P_MAX = -300, 300


def _pow10_table():
    hi = np.empty(P_MAX - P_MIN + 1)
    lo = np.empty(P_MAX - P_MIN + 1)
    for i, p in enumerate(range(P_MIN, P_MAX + 1)):
        exact = Fraction(10) ** p
        h = float(exact)
        hi[i], lo[i] = h, float(exact - Fraction(h))
    return hi, lo


POW10_HI, POW10_LO = _pow10_table()
_SPLIT = 134217729.0  # 2^27 + 1 (Dekker)


@jit(fastmath=False, inline="always")  # no per-call array reference counting
def _two_prod(a, b):
    p = a * b
    c = _SPLIT * a
    ah = c - (c - a)
    al = a - ah
    c = _SPLIT * b
    bh = c - (c - b)
    bl = b - bh
    err = ((ah * bh - p) + ah * bl + al * bh) + al * bl
    return p, err


@jit(fastmath=False, inline="always")  # no per-call array reference counting
def _scaled_round(a, p, phi, plo):
    """round(a * 10^p) as int64 (a * 10^p < 9.2e18)."""
    i = p - P_MIN
    h, e = _two_prod(a, phi[i])
    e += a * plo[i]
    s = h + e  # fast two-sum: |h| >= |e|
    err = e - (s - h)
    f = np.floor(s)
    frac = (s - f) + err
    return np.int64(f) + np.int64(np.floor(frac + 0.5))


@jit(fastmath=False, inline="always")  # no per-call array reference counting
def _reads_back(n, p, a, phi, plo):
    """Whether n * 10^-p rounds to the double a."""
    nh = float(n)
    nl = float(n - np.int64(nh))
    i = -p - P_MIN
    h, e = _two_prod(nh, phi[i])
    e += nh * plo[i] + nl * phi[i]
    return h + e == a


@jit(fastmath=False, inline="always")  # no per-call array reference counting
def _put_int(out, pos, v, buf):
    """Decimal digits of v >= 0 at out[pos:] (``buf``: 20-byte scratch); return the new position."""
    if v == 0:
        out[pos] = 48
        return pos + 1
    m = 0
    while v > 0:
        buf[m] = 48 + v % 10
        v //= 10
        m += 1
    for j in range(m):
        out[pos + j] = buf[m - 1 - j]
    return pos + m


@jit(fastmath=False, inline="always")  # no per-call array reference counting
def _put_float(out, pos, x, phi, plo, buf):
    """Write x (finite, representable range); return the new position or -1 (fallback)."""
    if x == 0.0:
        if np.signbit(x):
            out[pos] = 45
            pos += 1
        out[pos] = 48
        out[pos + 1] = 46
        out[pos + 2] = 48
        return pos + 3
    a = abs(x)
    if not (1e-280 < a < 1e290):
        return -1
    k = np.int64(np.floor(np.log10(a)))
    n = np.int64(0)
    for digits in (15, 16, 17):
        top = (
            np.int64(1000000000000000)
            if digits == 15
            else (np.int64(10000000000000000) if digits == 16 else np.int64(100000000000000000))
        )
        for _ in range(3):  # log10 may be one off near powers of ten
            n = _scaled_round(a, digits - 1 - k, phi, plo)
            if n >= top:
                k += 1
            elif n < top // 10:
                k -= 1
            else:
                break
        if digits == 17 or _reads_back(n, digits - 1 - k, a, phi, plo):
            break
    # digits of n without trailing zeros
    m = 0
    while n > 0:
        buf[m] = 48 + n % 10
        n //= 10
        m += 1
    first = 0
    while first < m - 1 and buf[first] == 48:
        first += 1
    nd = m - first  # significant digits, most significant at buf[m - 1]
    if x < 0:
        out[pos] = 45
        pos += 1
    if -4 <= k < 16:
        if k < 0:
            out[pos] = 48
            out[pos + 1] = 46
            pos += 2
            for _ in range(-k - 1):
                out[pos] = 48
                pos += 1
            for j in range(nd):
                out[pos] = buf[m - 1 - j]
                pos += 1
        else:
            for j in range(k + 1):
                out[pos] = buf[m - 1 - j] if j < nd else 48
                pos += 1
            out[pos] = 46
            pos += 1
            if nd <= k + 1:
                out[pos] = 48
                pos += 1
            else:
                for j in range(k + 1, nd):
                    out[pos] = buf[m - 1 - j]
                    pos += 1
    else:
        out[pos] = buf[m - 1]
        pos += 1
        if nd > 1:
            out[pos] = 46
            pos += 1
            for j in range(1, nd):
                out[pos] = buf[m - 1 - j]
                pos += 1
        out[pos] = 101
        out[pos + 1] = 45 if k < 0 else 43
        pos += 2
        e = -k if k < 0 else k
        if e < 10:
            out[pos] = 48
            pos += 1
        pos = _put_int(out, pos, e, buf[10:])
    return pos


@jit(fastmath=False)
def format_rows(data, int_columns, out, phi, plo):
    """CSV text of ``data`` (n_rows, n_columns) into ``out`` (uint8, >= 27 bytes per value).

    Returns (bytes written, -1) or (0, flat index of the first value needing the fallback).
    """
    n, c = data.shape
    pos = 0
    buf = np.empty(40, dtype=np.uint8)
    for r in range(n):
        for j in range(c):
            x = data[r, j]
            if int_columns[j]:
                if not (abs(x) < 9e18):
                    return 0, r * c + j
                v = np.int64(x)
                if v < 0:
                    out[pos] = 45
                    pos += 1
                    v = -v
                pos = _put_int(out, pos, v, buf)
            else:
                if not np.isfinite(x):
                    return 0, r * c + j
                pos = _put_float(out, pos, x, phi, plo, buf)
                if pos < 0:
                    return 0, r * c + j
            out[pos] = 44 if j < c - 1 else 10
            pos += 1
    return pos, -1
