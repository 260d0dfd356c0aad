"""Per-cell implicit-Euler coefficients: the one place the (2.36) solve is written.

The direct-rate time loops and the look-up-table builders both call these, so a table entry
is bit-for-bit the coefficient the direct loop would use at the same effective field.
"""

from __future__ import annotations

import math

import numpy as np

from . import jit
from .rates import switch_rate

#: Magnitudes below this are set to 0 in coefficients and states. Fractions of 1e-150 are
#: physically zero, and since 1e-150 > sqrt(2.2e-308) no product of two unflushed values is
#: subnormal: decaying cells otherwise walk through the subnormal range, where every
#: multiply costs ~100 cycles (measured: the 40x40 table step ran 3x slower).
FLUSH = 1e-150


#: Table time loops flush the state every FLUSH_EVERY steps (and on return) instead of per
#: cell: a fraction decaying by g per step needs log(1e-158)/log(g) > 16 steps to fall from
#: FLUSH to the subnormal range unless g < 1e-10 (then it is only slower, never wrong).
FLUSH_EVERY = 16


@jit
def flush(v):
    """``v``, or 0.0 if ``|v| < FLUSH``."""
    return 0.0 if abs(v) < FLUSH else v


@jit
def flush_array(x):
    """Apply :func:`flush` to every entry of a 1-D array in place."""
    for i in range(x.shape[0]):
        x[i] = flush(x[i])


#: rounding codes of :func:`quantize`
HALF_EVEN = 0
HALF_AWAY = 1


@jit
def quantize(u, u_min, inv_step, n_levels, rounding=HALF_EVEN):
    """Nearest level index of ``u`` and whether it was clamped.

    Ties (exact half-bin inputs) go to the even level (``rounding`` = HALF_EVEN, NumPy's
    ``rint``) or away from zero in the level index (HALF_AWAY, MATLAB's ``round`` as hemtool
    uses it); the index r = (u - u_min)/du >= 0 inside the range, so away from zero is up.
    """
    s = (u - u_min) * inv_step
    if rounding == HALF_EVEN:
        r = np.rint(s)
    else:
        r = math.floor(s)
        if s - r >= 0.5:  # exact for |s| < 2^52, unlike floor(s + 0.5) near 0.5 - ulp
            r += 1.0
    if r < 0.0:
        return 0, True
    if r > n_levels - 1:
        return n_levels - 1, True
    return int(r), False


@jit
def quantize_array(u, u_min, inv_step, n_levels, levels, rounding=HALF_EVEN):
    """:func:`quantize` over a 1-D array; fills ``levels`` and returns the clamped count."""
    clamped = 0
    for n in range(u.shape[0]):
        lev, out = quantize(u[n], u_min, inv_step, n_levels, rounding)
        levels[n] = lev
        clamped += out
    return clamped


@jit
def ie180_coefficients(law, f, fc, c1, c2, hb):
    """(g, d) with x_new = g * rhs + d for the 180-degree cell (eq. 2.36).

    ``f`` = scale * E_e is the driving variable of p- (minus to plus); p+ uses -f. With
    A = -(p+ + p-) and B = p-: g = 1/(1 + hb (p+ + p-)), d = hb p- g. ``hb`` is the step
    (times beta for BDF2); ``rhs`` is x (implicit Euler) or a x - b x_prev (BDF2).
    """
    p_minus = switch_rate(law, f, fc, c1, c2)
    p_plus = switch_rate(law, -f, fc, c1, c2)
    g = 1.0 / (1.0 + hb * (p_plus + p_minus))
    return flush(g), flush(hb * p_minus * g)


@jit(inline="always")
def ie90_coefficients(law, qe, e_stress, fc, c1, c2, hb):
    """(n00, n01, n10, n11, d0, d1): X_new = N rhs + d for the 90-degree cell.

    X = (x+, x-). Rates from :func:`ie90_rates`, M = I - hb A from :func:`ie90_matrix`;
    N = M^{-1} by Cramer's rule and d = hb N B (:func:`ie90_solve`).
    """
    p_9p, p_p9, p_m9, p_9m = ie90_rates(law, qe, e_stress, fc, c1, c2)
    return ie90_solve(p_9p, p_p9, p_m9, p_9m, hb)


@jit(inline="always")
def ie90_rates(law, qe, e_stress, fc, c1, c2):
    """(p90+, p+90, p-90, p90-) [1/s]: the four rates of the 90-degree cell at one field.

    Driving forces (2.28)-(2.29): f_{+90} = -qe - e_stress, f_{90+} = -f_{+90},
    f_{-90} = qe - e_stress, f_{90-} = -f_{-90} with qe = (d sigma0 + P_R) E_e and
    e_stress = eps_Delta_R sigma0 [J/m^3].
    """
    f_p9 = -qe - e_stress
    f_m9 = qe - e_stress
    p_p9 = switch_rate(law, f_p9, fc, c1, c2)  # + -> 90
    p_9p = switch_rate(law, -f_p9, fc, c1, c2)  # 90 -> +
    p_m9 = switch_rate(law, f_m9, fc, c1, c2)  # - -> 90
    p_9m = switch_rate(law, -f_m9, fc, c1, c2)  # 90 -> -
    return p_9p, p_p9, p_m9, p_9m


@jit(inline="always")
def ie90_matrix(p_9p, p_p9, p_m9, p_9m, hb):
    """(m00, m01, m10, m11, 1/det M): M = I - hb A of the 90-degree cell (2.22), (2.36).

    A = -[[p90+ + p+90, p90+], [p90-, p-90 + p90-]] and B = (p90+, p90-), so implicit Euler is
    M X_new = X + hb B. The one place M is written: :func:`ie90_solve` (forward kernels, tables)
    and :func:`ie90_step` (the Chapter 6 adjoint, which also needs M^{-T}) build on it.
    """
    m00 = 1.0 + hb * (p_9p + p_p9)
    m01 = hb * p_9p
    m10 = hb * p_9m
    m11 = 1.0 + hb * (p_m9 + p_9m)
    inv_det = 1.0 / (m00 * m11 - m01 * m10)
    return m00, m01, m10, m11, inv_det


@jit(inline="always")
def ie90_solve(p_9p, p_p9, p_m9, p_9m, hb):
    """(n00, n01, n10, n11, d0, d1) of :func:`ie90_coefficients` from the four rates.

    N = M^{-1} and d = hb N B with every entry flushed (:func:`flush`): a table stores them,
    and a direct loop applies them to a BDF2 right-hand side as well.
    """
    m00, m01, m10, m11, inv_det = ie90_matrix(p_9p, p_p9, p_m9, p_9m, hb)
    n00 = flush(m11 * inv_det)
    n01 = flush(-m01 * inv_det)
    n10 = flush(-m10 * inv_det)
    n11 = flush(m00 * inv_det)
    d0 = flush(hb * (n00 * p_9p + n01 * p_9m))
    d1 = flush(hb * (n10 * p_9p + n11 * p_9m))
    return n00, n01, n10, n11, d0, d1


@jit(inline="always")
def ie90_step(xp, xm, p_9p, p_p9, p_m9, p_9m, hb):
    """One implicit-Euler step of the 90-degree cell: the new (x+, x-), not flushed.

    Solves M X_new = X + hb B (:func:`ie90_matrix`) by Cramer's rule on the right-hand side
    without forming N: fewer products than :func:`ie90_solve` plus its application, and no
    flushes (the caller flushes the state every FLUSH_EVERY steps). The Chapter 6 cost + adjoint
    was 1.24x slower than before the redesign through N and its eight flushes per step
    (benchmarks/bench_ab.md). Equal to N X + d up to rounding (tests/test_cells.py).
    """
    m00, m01, m10, m11, inv_det = ie90_matrix(p_9p, p_p9, p_m9, p_9m, hb)
    r0 = xp + hb * p_9p
    r1 = xm + hb * p_9m
    return (m11 * r0 - m01 * r1) * inv_det, (m00 * r1 - m10 * r0) * inv_det


def code_digest(*funcs) -> str:
    """8 hex digits of the bytecode and constants of ``funcs`` (plain or numba-dispatched)."""
    import hashlib

    h = hashlib.sha1()
    for f in funcs:
        code = getattr(f, "py_func", f).__code__
        h.update(code.co_code)
        h.update(repr(code.co_consts).encode())
        h.update(repr(code.co_names).encode())
    return h.hexdigest()[:8]


def specialize(template, name: str, namespace: dict, cache: bool = True, deps=(), **options):
    """Compile a copy of the plain function ``template`` that reads its globals from ``namespace``.

    The kernel factories (``inverse.make_inverse_loop``, ``tracking.make_tracking_loop``) bind
    a model's evaluate/commit pair this way instead of through a closure: numba keys a cached
    closure by the pickled cell contents, and a dispatcher pickles with a fresh id in every
    process, so a cached closure never hits its cache and recompiles at every start (measured
    ~2.5 s CPU for the 40x40 ``invert180`` on this machine). A function with globals and its
    own ``name`` (the cache file's name) is keyed by its bytecode and signature. The bytecode of
    ``deps`` (the bound pair) is hashed into the name, so editing one of them compiles anew; as
    for any cached numba function, editing a function *they* call in another file does not
    (clear ``NUMBA_CACHE_DIR``).
    """
    import types

    from . import jit as _jit

    if deps:
        name = f"{name}_{code_digest(*deps)}"
    fn = types.FunctionType(template.__code__, namespace, name, template.__defaults__)
    fn.__qualname__ = name
    fn.__module__ = namespace["__name__"]
    fn.__doc__ = template.__doc__
    return _jit(fn, cache=cache, **options)
