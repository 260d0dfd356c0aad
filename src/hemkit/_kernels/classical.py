"""Compiled time loops of the classical baselines: play operators and the Preisach memory.

Prandtl-Ishlinskii (PI). A (generalised) play operator with threshold r >= 0 maps the
loading and unloading envelope values gl = gamma_l(u), gr = gamma_r(u) to
z_k = max(gl_k - r, min(gr_k + r, z_{k-1})); the classical play has gl = gr = u. The PI
output is p0 u + sum_i w_i z_i (+ offset, added by the caller).

Preisach. Relays with up/down thresholds alpha_i = u_min + (i + 1/2) h, beta_j = u_min +
(j + 1/2) h, 0 <= j <= i < n, switch to +1 when u >= alpha and to -1 when u < beta (a
diagonal relay alpha = beta is then a plain step, with no tie to break). The
state is the alternating list of dominant extrema ``mem`` = (M_1, m_1, M_2, m_2, ...)
(maxima at even positions, minima at odd ones; empty = negative saturation, M_1 = +inf =
positive saturation). The set of +1 relays is the union over pairs of
{alpha <= M_p, m_{p-1} < beta <= m_p} (m_0 = -inf, a trailing maximum pairs with +inf),
so the relay sum is -mu_total + 2 sum_p [C(a(M_p), b(m_p)) - C(a(M_p), b(m_{p-1}))] with
C the 2-D prefix sum of the relay weights, a(v) = #{alpha_i <= v}, b(v) = #{beta_j <= v}
(thr: the n cell-centre thresholds shared by alpha and beta, so a = b):
O(memory length) per step. An extremum is wiped out once a later one of the same kind
switches at least the same relays (compared through the counts a, b), which keeps the
memory at most 2 n + 2 long and leaves every relay state unchanged.
"""

from __future__ import annotations

import math

from . import jit
from .search import INFEASIBLE as INFEASIBLE  # flag bits, re-exported
from .search import NEVAL, search_flags, search_init, search_next, search_record_tol
from .search import NONMONOTONE as NONMONOTONE


# ---------------------------------------------------------------------------- play operators
@jit
def play_run(gl, gr, r, w, z, out):
    """Advance the plays over the series in place; out[k] = sum_i w_i z_i after step k."""
    n = r.shape[0]
    for k in range(gl.shape[0]):
        lo = gl[k]
        hi = gr[k]
        s = 0.0
        for i in range(n):
            v = min(hi + r[i], z[i])
            v = max(lo - r[i], v)
            z[i] = v
            s += w[i] * v
        out[k] = s


@jit
def play_history(gl, gr, r, z, out_z):
    """Advance the plays in place and store every play output: out_z[i, k]."""
    n = r.shape[0]
    for k in range(gl.shape[0]):
        for i in range(n):
            v = max(gl[k] - r[i], min(gr[k] + r[i], z[i]))
            z[i] = v
            out_z[i, k] = v


@jit
def play_eval(lo, hi, r, w, z):
    """sum_i w_i F_i one step ahead for envelope values (lo, hi); z is not modified."""
    s = 0.0
    for i in range(r.shape[0]):
        s += w[i] * max(lo - r[i], min(hi + r[i], z[i]))
    return s


@jit
def pi_invert(
    targets, levels, gl_lev, gr_lev, r, w, p0, offset, z, tol, st, sf, out_u, out_y, out_calls, out_flags
):
    """Bisection inverse of a (generalised) PI operator over the input ``levels``.

    Each candidate level is evaluated read-only from the committed plays; the chosen level is
    then applied once. At most ceil(log2(M + 1)) evaluations per step.
    """
    m = levels.shape[0]
    n = r.shape[0]
    for k in range(targets.shape[0]):
        target = targets[k]
        search_init(st, sf, m, -1, False, 1)
        while True:
            lev = search_next(st)
            if lev < 0:
                break
            y = offset + p0 * levels[lev] + play_eval(gl_lev[lev], gr_lev[lev], r, w, z)
            search_record_tol(st, sf, lev, y, target, tol)
        lev, flags = search_flags(st, sf, target)
        s = 0.0
        for i in range(n):
            v = max(gl_lev[lev] - r[i], min(gr_lev[lev] + r[i], z[i]))
            z[i] = v
            s += w[i] * v
        out_u[k] = levels[lev]
        out_y[k] = offset + p0 * levels[lev] + s
        out_calls[k] = st[NEVAL]
        out_flags[k] = flags


# ---------------------------------------------------------------------------- Preisach memory
@jit
def threshold_count(v, thr, u_min, inv_h, n):
    """#{i: thr_i <= v} for the uniform thresholds thr_i = u_min + (i + 1/2) h.

    Both a(v) = #{alpha_i <= v} and b(v) = #{beta_j <= v} (alpha and beta share thr).

    The floor estimate is corrected against the stored thresholds, so the count agrees
    exactly with the relay rule ``v >= alpha`` (also for inputs on a threshold).
    """
    x = (v - u_min) * inv_h - 0.5
    if not x >= 0.0:  # also -inf
        k = 0
    elif x >= n - 1:
        k = n
    else:
        k = int(math.floor(x)) + 1
    while k < n and thr[k] <= v:
        k += 1
    while k > 0 and thr[k - 1] > v:
        k -= 1
    return k


@jit
def preisach_top(mem, length, v, thr, u_min, inv_h, n):
    """Position j at which input ``v`` sits after the update (the memory becomes mem[:j] + [v]).

    Parity of j: even = running maximum, odd = running minimum.
    """
    if length == 0:
        j = 0
    elif (length - 1) % 2 == 0:  # top is a running maximum
        j = length - 1 if v >= mem[length - 1] else length
    else:  # top is a running minimum
        j = length - 1 if v <= mem[length - 1] else length
    if j % 2 == 0:
        a = threshold_count(v, thr, u_min, inv_h, n)
        while j >= 2 and a >= threshold_count(mem[j - 2], thr, u_min, inv_h, n):
            j -= 2
    else:
        b = threshold_count(v, thr, u_min, inv_h, n)
        while j >= 2 and b <= threshold_count(mem[j - 2], thr, u_min, inv_h, n):
            j -= 2
    return j


@jit
def preisach_sum(mem, j, v, cum, thr, u_min, inv_h, n):
    """Relay sum sum mu gamma for the memory mem[:j] + [v] (v may be NaN: memory mem[:j])."""
    n1 = n + 1
    total = cum[n * n1 + n]
    s = 0.0
    length = j + 1 if v == v else j
    b_prev = 0
    p = 0
    while p < length:
        big = mem[p] if p < j else v
        a = threshold_count(big, thr, u_min, inv_h, n)
        if p + 1 < length:
            small = mem[p + 1] if p + 1 < j else v
            b = threshold_count(small, thr, u_min, inv_h, n)
        else:
            b = n
        s += cum[a * n1 + b] - cum[a * n1 + b_prev]
        b_prev = b
        p += 2
    return 2.0 * s - total


@jit
def preisach_run(inputs, mem, st, cum, thr, u_min, inv_h, n, out):
    """Advance the memory (mem, st[0] = length) over the series; out[k] = relay sum."""
    for k in range(inputs.shape[0]):
        v = inputs[k]
        j = preisach_top(mem, st[0], v, thr, u_min, inv_h, n)
        mem[j] = v
        st[0] = j + 1
        out[k] = preisach_sum(mem, j + 1, math.nan, cum, thr, u_min, inv_h, n)


@jit
def preisach_relays(inputs, alpha, beta, gamma, out):
    """Relay-by-relay reference and regressors: gamma[q] updated in place, out[q, k] stored."""
    for k in range(inputs.shape[0]):
        v = inputs[k]
        for q in range(alpha.shape[0]):
            if v >= alpha[q]:
                gamma[q] = 1.0
            elif v < beta[q]:
                gamma[q] = -1.0
            out[q, k] = gamma[q]


@jit
def preisach_invert(
    targets,
    levels,
    p0,
    offset,
    mem,
    st,
    cum,
    thr,
    u_min,
    inv_h,
    n,
    tol,
    sst,
    ssf,
    out_u,
    out_y,
    out_calls,
    out_flags,
):
    """Bisection inverse of the Preisach model over input ``levels`` (O(memory) per evaluation)."""
    m = levels.shape[0]
    for k in range(targets.shape[0]):
        target = targets[k]
        length = st[0]
        search_init(sst, ssf, m, -1, False, 1)
        while True:
            lev = search_next(sst)
            if lev < 0:
                break
            v = levels[lev]
            j = preisach_top(mem, length, v, thr, u_min, inv_h, n)
            y = offset + p0 * v + preisach_sum(mem, j, v, cum, thr, u_min, inv_h, n)
            search_record_tol(sst, ssf, lev, y, target, tol)
        lev, flags = search_flags(sst, ssf, target)
        v = levels[lev]
        j = preisach_top(mem, length, v, thr, u_min, inv_h, n)
        mem[j] = v
        st[0] = j + 1
        out_u[k] = v
        out_y[k] = offset + p0 * v + preisach_sum(mem, j + 1, math.nan, cum, thr, u_min, inv_h, n)
        out_calls[k] = sst[NEVAL]
        out_flags[k] = flags


# ---------------------------------------------------------------------------- Bouc-Wen
# Normalized Bouc-Wen (Ikhouane and Rodellar, Systems with Hysteresis, Wiley 2007, eq. 2.4):
# dw/dt = rho (dx/dt - sigma |dx/dt| |w|^(n-1) w + (sigma - 1) dx/dt |w|^n), rate independent,
# so along an input increment dw/dx = rho (1 - sigma s |w|^(n-1) w + (sigma - 1) |w|^n) with
# s = sign(dx); w = +-1 are its fixed points (the saturated states).
BW_H = 0.02  # largest RK4 substep in rho x (global error ~1e-9 on smooth paths)
BW_SATURATED = 60.0  # rho a x beyond which w sits on its fixed point to e^-60


@jit
def bw_rhs(w, s, rho, sigma, n):
    """dw/dx of the normalized Bouc-Wen model along an increment of sign s."""
    aw = abs(w)
    p = 1.0 if n == 1.0 else aw ** (n - 1.0)  # |w|^(n-1)
    return rho * (1.0 - sigma * s * p * w + (sigma - 1.0) * p * aw)


@jit
def bw_advance(w, du, rho, sigma, n):
    """The state w after an input increment du (classical RK4 in x, substeps rho h <= BW_H)."""
    if not (du > 0.0 or du < 0.0):  # zero, or NaN (no previous input): no increment
        return w
    s = 1.0 if du > 0.0 else -1.0
    a = max(min(2.0 * sigma - 1.0, 1.0), 0.02)  # slowest approach rate / rho (from the far side)
    length = min(abs(du), BW_SATURATED / (rho * a))  # the rest of the path stays saturated
    m = max(int(math.ceil(rho * length / BW_H)), 1)
    h = s * length / m
    for _ in range(m):
        new = bw_rk4(w, h, s, rho, sigma, n)
        if w * new < 0.0:  # |w| has a kink at 0 (n = 1): RK4 is O(h^2) there, refine the step
            for _ in range(32):
                w = bw_rk4(w, h / 32.0, s, rho, sigma, n)
        else:
            w = new
    return w


@jit
def bw_rk4(w, h, s, rho, sigma, n):
    """One classical Runge-Kutta step of dw/dx over dx = h."""
    k1 = bw_rhs(w, s, rho, sigma, n)
    k2 = bw_rhs(w + 0.5 * h * k1, s, rho, sigma, n)
    k3 = bw_rhs(w + 0.5 * h * k2, s, rho, sigma, n)
    k4 = bw_rhs(w + h * k3, s, rho, sigma, n)
    return w + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0


@jit
def bw_run(u, state, rho, sigma, n, out_w):
    """Advance state = (w, last input) over the series u in place; out_w[k] = w after step k."""
    w = state[0]
    last = state[1]
    for k in range(u.shape[0]):
        w = bw_advance(w, u[k] - last, rho, sigma, n)
        last = u[k]
        out_w[k] = w
    state[0] = w
    state[1] = last


@jit(inline="always")
def _first_level(st, sf, m):
    """Start a cold search over ``m`` levels (``search.search_init``); its first level."""
    search_init(st, sf, m, -1, False, 1)
    return search_next(st)


@jit(inline="always")
def _next_level(st, sf, lev, y, target, tol):
    """Record y(lev) (ends the search within ``tol``); the next level, or -1 when done."""
    search_record_tol(st, sf, lev, y, target, tol)
    return search_next(st)


@jit
def bw_invert(targets, levels, rho, sigma, n, kx, kw, offset, state, tol, st, sf,
              out_u, out_y, out_calls, out_flags):  # fmt: skip
    """Bisection inverse of a Bouc-Wen model over the input ``levels`` (as :func:`pi_invert`).

    The search loop is written with :func:`_first_level` / :func:`_next_level`. The PI and
    Preisach inverses keep the ``while True`` form: in ``pi_invert``, where an evaluation is
    cheap, this form compiled to a clearly slower loop (a scratch timing, not kept); here the
    RK4 steps dominate.
    """
    m = levels.shape[0]
    for k in range(targets.shape[0]):
        target = targets[k]
        lev = _first_level(st, sf, m)
        while lev >= 0:
            y = offset + kx * levels[lev] + kw * bw_advance(state[0], levels[lev] - state[1], rho, sigma, n)
            lev = _next_level(st, sf, lev, y, target, tol)
        lev, flags = search_flags(st, sf, target)
        state[0] = bw_advance(state[0], levels[lev] - state[1], rho, sigma, n)
        state[1] = levels[lev]
        out_u[k] = levels[lev]
        out_y[k] = offset + kx * levels[lev] + kw * state[0]
        out_calls[k] = st[NEVAL]
        out_flags[k] = flags
