"""Closed loop of the composite adaptive controller (seed Ch. 5), compiled.

Plant: an n-state linear system (the stage (5.2) is n = 2) driven by the 180-degree HEM's
force; the controller's design model is the stage. HEM state layout as in ``ferro180``:
``x[j * nc + l]`` is x+ at interaction node j and coercive node l. The density basis
Phi_k(E_I, F_c) = phi_i(E_I) psi_m(F_c) (eq. 5.16) enters through the separable quadrature
factors ``basis_i[i, j] = q_j phi_i(E_I^j)`` and ``basis_c[m, l] = q_l psi_m(F_c^l)``; the
flat basis index is ``k = i + n_alpha * m``. The regressors are
W_k = int Phi_k x+ ~ sum_j basis_i[i, j] sum_l basis_c[m, l] x[j, l] (eq. 5.18).

Cell update ``rule``: 0 = athermal slow-input rule (2.18) (x+ -> 1 above F_c, -> 0 below
-F_c, unchanged between); 1 = implicit Euler (2.36) with the rate law ``law``;
2 = the slow-input rule on thresholds (sec. 2.2.3): the state is one threshold f_l per
coercive node (x+ = 1 for E_I > f_l, 0 below) and the E_I integrals are G_i(f) = int_f^hi phi_i,
linear interpolation in per-component tables ``tables[i]`` (uniform from ``lo``, spacing
1/inv_h). On an E_I grid the slow-input P_hat[u] is a staircase in u; with thresholds it is
continuous, so the implicit law (5.4) has an exact root at every step.
For rule 2 the "cell weights" ``w`` are M[i * nc + l] = sum_m xi_{i,m} basis_c[m, l].
"""

from __future__ import annotations

from . import jit
from .cells import flush, ie180_coefficients

SLOW_INPUT = 0
IMPLICIT_EULER = 1
THRESHOLD = 2

SOLVE_EXACT = 0
SOLVE_NEWTON = 1
SOLVE_NEWTON_PLAIN = 2


@jit
def cell_update(rule, x_old, ee, fc, law, scale, rc1, rc2, h):
    """New x+ of one cell at effective field ``ee`` = E_I + u [V/m] after a step ``h`` [s]."""
    if rule == SLOW_INPUT:
        if ee > fc:
            return 1.0
        if ee < -fc:
            return 0.0
        return x_old
    g, d = ie180_coefficients(law, scale * ee, fc, rc1, rc2, h)
    return flush(g * x_old + d)


@jit
def g_table(f, lo, inv_h, table, i):
    """G_i(f) by linear interpolation in row ``i`` of ``table`` (clamped at both ends)."""
    s = (f - lo) * inv_h
    last = table.shape[1] - 1
    if s <= 0.0:
        return table[i, 0]
    if s >= last:
        return table[i, last]
    k = int(s)
    t = s - k
    return table[i, k] + t * (table[i, k + 1] - table[i, k])


@jit
def clip_threshold(fk, fc, u):
    """Rule (2.18) on a threshold: cells above F_c - u switch up, below -F_c - u down."""
    top = fc - u
    bottom = -fc - u
    if fk > top:
        fk = top
    if fk < bottom:
        fk = bottom
    return fk


@jit
def eval_weighted(u, x, ei, fc, w, rule, law, params, h, lo, inv_h, tables):
    """Read-only sum_cells w * x_new(u): the one-step-ahead value of int p x+ at input u.

    ``law`` and ``params`` = (scale, c1, c2) are the packed rate law (``hemkit.rates.RateLaw``).
    """
    scale = params[0]
    rc1 = params[1]
    rc2 = params[2]
    ni = ei.shape[0]
    nc = fc.shape[0]
    acc = 0.0
    if rule == THRESHOLD:
        ka = tables.shape[0]
        for k in range(nc):
            fk = clip_threshold(x[k], fc[k], u)
            for i in range(ka):
                acc += w[i * nc + k] * g_table(fk, lo, inv_h, tables, i)
        return acc
    if rule == SLOW_INPUT:
        for j in range(ni):
            ee = ei[j] + u
            base = j * nc
            for k in range(nc):
                xo = x[base + k]
                xn = 1.0 if ee > fc[k] else (0.0 if ee < -fc[k] else xo)
                acc += w[base + k] * xn
        return acc
    for j in range(ni):
        ee = ei[j] + u
        base = j * nc
        for k in range(nc):
            acc += w[base + k] * cell_update(rule, x[base + k], ee, fc[k], law, scale, rc1, rc2, h)
    return acc


@jit
def commit_regressors(
    u, x, ei, fc, basis_i, basis_c, rule, law, params, h, lo, inv_h, tables, row, regressors
):
    """Apply input ``u`` to ``x`` in place and fill the n_alpha*n_beta regressors W_k (5.18).

    One pass over the grid: per E_I row the n_beta coercive sums, then the E_I factors
    (rule 2: per coercive node the n_alpha table values G_i). ``row`` is scratch of length
    max(n_alpha, n_beta).
    """
    scale = params[0]
    rc1 = params[1]
    rc2 = params[2]
    ni = ei.shape[0]
    nc = fc.shape[0]
    ka = basis_i.shape[0]
    kb = basis_c.shape[0]
    for k in range(regressors.shape[0]):
        regressors[k] = 0.0
    if rule == THRESHOLD:
        for k in range(nc):
            fk = clip_threshold(x[k], fc[k], u)
            x[k] = fk
            for i in range(ka):
                row[i] = g_table(fk, lo, inv_h, tables, i)
            for m in range(kb):
                bcm = basis_c[m, k]
                for i in range(ka):
                    regressors[i + ka * m] += bcm * row[i]
        return
    for j in range(ni):
        ee = ei[j] + u
        base = j * nc
        for m in range(kb):
            row[m] = 0.0
        for k in range(nc):
            xn = cell_update(rule, x[base + k], ee, fc[k], law, scale, rc1, rc2, h)
            x[base + k] = xn
            for m in range(kb):
                row[m] += basis_c[m, k] * xn
        for m in range(kb):
            for i in range(ka):
                regressors[i + ka * m] += basis_i[i, j] * row[m]


@jit
def combined_weights(xi, basis_i, basis_c, tmp, w, rule):
    """Cell weights w[j, l] = sum_k xi_k Phi_k-weight[j, l] of the estimate (5.16), in place.

    ``tmp`` is scratch (n_alpha, n_c); for rule 2, ``w`` receives tmp flattened.
    """
    ka = basis_i.shape[0]
    kb = basis_c.shape[0]
    ni = basis_i.shape[1]
    nc = basis_c.shape[1]
    for i in range(ka):
        for k in range(nc):
            acc = 0.0
            for m in range(kb):
                acc += xi[i + ka * m] * basis_c[m, k]
            tmp[i, k] = acc
    if rule == THRESHOLD:
        for i in range(ka):
            for k in range(nc):
                w[i * nc + k] = tmp[i, k]
        return
    for j in range(ni):
        base = j * nc
        for k in range(nc):
            acc = 0.0
            for i in range(ka):
                acc += basis_i[i, j] * tmp[i, k]
            w[base + k] = acc


@jit
def solve_exact(r, c, u_prev, x, w, cells, xtol, max_eval, out):
    """Root of F(u) = u + c P(u) - r with P(u) = sum w x_new(u) nondecreasing (c > 0).

    Bracket from u_prev: P(u) >= P(u_prev) above u_prev, so F(r - c P(u_prev)) has the
    opposite sign to F(u_prev). Each round tries both affine corrections r - c P(lo) (an
    upper bound of the root) and r - c P(hi) (a lower bound), which are the root itself when
    no cell switches between them and the bracket end (the grid slow-input P is piecewise
    constant), then the secant of the bracket (the root itself once the bracket lies on one
    linear piece of the threshold plant's P), then bisects if the bracket has not halved.
    Returns u; ``out`` = (F(u)/c [force units], evaluations).
    If P jumps across the root (no exact solution on the grid) the bracket end with the
    smaller |F| is returned once the bracket is below ``xtol``. Negative weights can make P
    decreasing somewhere; the bracket is then expanded until F changes sign and bisection
    still converges to a root (possibly one of several).

    ``cells`` = (ei, fc, rule, law, params, h, g_lo, inv_h, tables): the plant's grid and
    cell rule as :func:`eval_weighted` takes them (packed, issue 21).
    """
    ei, fc, rule, law, params, h, g_lo, inv_h, tables = cells
    p = eval_weighted(u_prev, x, ei, fc, w, rule, law, params, h, g_lo, inv_h, tables)
    f = u_prev + c * p - r
    n_eval = 1
    if abs(f) <= xtol:
        out[0] = f / c
        out[1] = n_eval
        return u_prev
    u1 = r - c * p
    p1 = eval_weighted(u1, x, ei, fc, w, rule, law, params, h, g_lo, inv_h, tables)
    f1 = u1 + c * p1 - r
    n_eval += 1
    if abs(f1) <= xtol:
        out[0] = f1 / c
        out[1] = n_eval
        return u1
    # With non-negative weights F(u1) has the sign opposite to F(u_prev). Negative weights
    # (possible without projection) can break monotonicity: expand until the sign changes.
    step = u1 - u_prev
    while (f1 < 0.0) == (f < 0.0) and n_eval < max_eval:
        step *= 2.0
        u1 = u_prev + step
        p1 = eval_weighted(u1, x, ei, fc, w, rule, law, params, h, g_lo, inv_h, tables)
        f1 = u1 + c * p1 - r
        n_eval += 1
    if f < 0.0:
        lo, plo, flo, hi, phi, fhi = u_prev, p, f, u1, p1, f1
    else:
        lo, plo, flo, hi, phi, fhi = u1, p1, f1, u_prev, p, f
    best = lo if -flo < fhi else hi
    fbest = flo if -flo < fhi else fhi
    while n_eval < max_eval and hi - lo > xtol:
        width = hi - lo
        start = n_eval
        for stage in range(4):
            if stage == 0:
                cand = r - c * plo  # affine correction from below (root <= cand)
            elif stage == 1:
                cand = r - c * phi  # affine correction from above (root >= cand)
            elif stage == 2:
                cand = lo - flo * (hi - lo) / (fhi - flo)  # secant: exact on one linear piece
            else:
                if hi - lo <= 0.5 * width:
                    break
                cand = 0.5 * (lo + hi)  # guarantees the bracket halves every round
            if not (lo < cand < hi):
                continue
            pc = eval_weighted(cand, x, ei, fc, w, rule, law, params, h, g_lo, inv_h, tables)
            fcand = cand + c * pc - r
            n_eval += 1
            if abs(fcand) <= xtol:
                out[0] = fcand / c
                out[1] = n_eval
                return cand
            if fcand < 0.0:
                lo, plo, flo = cand, pc, fcand
            else:
                hi, phi, fhi = cand, pc, fcand
            if hi - lo <= xtol or n_eval >= max_eval:
                break
        if n_eval == start:  # no representable point inside the bracket (|u| so large that
            break  # its spacing exceeds xtol, e.g. a diverging run): stop, do not spin
        best = lo if -flo < fhi else hi
        fbest = flo if -flo < fhi else fhi
    out[0] = fbest / c
    out[1] = n_eval
    return best


@jit
def solve_newton(r, c, u_prev, x, w, cells, newton, out):
    """The seed's solve (sec. 5.4.1): damped Newton on F(u) with a forward-difference slope.

    Initial guess (5.19): u0 = r - c P(u_prev). Each Newton step is halved (up to
    ``max_halvings`` times) until |F| decreases, as library solvers safeguard their steps;
    ``max_halvings = 0`` takes every full step (plain Newton). Stops when
    |F/c| <= ``tol`` (force units), when no decrease is found, or after ``max_iter`` steps,
    keeping the last iterate. The difference step is ``fd_rel * max(|u|, 1)`` V/m.
    ``cells`` as :func:`solve_exact`; ``newton`` = (tol, fd_rel, max_iter, max_halvings).
    """
    ei, fc, rule, law, params, h, g_lo, inv_h, tables = cells
    tol, fd_rel, max_iter, max_halvings = newton
    p = eval_weighted(u_prev, x, ei, fc, w, rule, law, params, h, g_lo, inv_h, tables)
    u = r - c * p
    p = eval_weighted(u, x, ei, fc, w, rule, law, params, h, g_lo, inv_h, tables)
    f = u + c * p - r
    n_eval = 2
    for _ in range(max_iter):
        if abs(f) / c <= tol:
            break
        d = fd_rel * max(abs(u), 1.0)
        pd = eval_weighted(u + d, x, ei, fc, w, rule, law, params, h, g_lo, inv_h, tables)
        n_eval += 1
        slope = (u + d + c * pd - r - f) / d
        step = -f / slope
        improved = max_halvings == 0
        for _ls in range(max(max_halvings, 1)):
            un = u + step
            pn = eval_weighted(un, x, ei, fc, w, rule, law, params, h, g_lo, inv_h, tables)
            fn = un + c * pn - r
            n_eval += 1
            if abs(fn) < abs(f):
                improved = True
                break
            step *= 0.5
        if not improved:
            break
        u = un
        f = fn
    out[0] = f / c
    out[1] = n_eval
    return u


@jit
def run_adaptive(reference, loop, plant, solve, weights, work, outputs):
    """Whole closed-loop time loop (eqs. 5.2, 5.4-5.7, 5.10-5.13) on a uniform step ``h``.

    ``s`` = (plant state, K): the n plant states and the filtered known part
    K = H[k + lam y2] with H = 1/(s + lam), so that y2 = K + V xi exactly (V = H[W]); the
    measured (y1, y2) = ``c_out`` s (for the stage (5.2) s = (y1, y2, K) and ``c_out`` picks
    the first two entries); ``s`` advances by s <- ad s + bd (F, f0) with
    F = (b/eta) u - b P_R + P_B the force and f0 = (b/eta) u - b P_R (ZOH: exact for inputs
    held over the step). ``v`` = V, advanced
    by v <- f_decay v + f_gain W. Adaptation: explicit Euler of gamma W z2; the composite
    term -G V e, e = V xi - (y2 - K), explicitly or (``implicit_prediction``) linearly
    implicitly; then clipped to [xi_min, xi_max] if ``project``. Outputs per time n: (y1, y2, s)
    (``out_s`` has n + 3 rows), u, xi (before the update at n), W, e, P_B, P_B_hat, the
    control-law residual and solver evaluations.

    Packed arguments (tuples, unpacked once here; built by ``hemkit.loops.adaptive``):

    - ``reference`` = (yd, yd', yd'');
    - ``loop`` = (h, a1, a2, b, eta, P_R, c1, c2, gamma, G, composite, implicit_prediction,
      project, xi_min, xi_max, ad, bd, c_out, f_decay, f_gain) with ad (n + 1, n + 1),
      bd (n + 1, 2), c_out (2, n + 1);
    - ``plant`` = (x, ei, fc, basis_i, basis_c, rule, law, params, g_lo, inv_h, tables);
    - ``solve`` = (solver, xtol, max_eval, newton_tol, newton_fd, newton_iter);
    - ``weights`` = (xi_true, xi); ``work`` = (s, v, w, tmp, row, reg, res, s_new);
    - ``outputs`` = (s, u, xi, W, e, P_B, P_B_hat, residual, evaluations).
    """
    yd, yd1, yd2 = reference
    (h, a1, a2, b, eta, pr, c1, c2, gamma, gpred, composite, implicit_prediction, project,
     xi_min, xi_max, ad, bd, c_out, f_decay, f_gain) = loop  # fmt: skip
    x, ei, fc, basis_i, basis_c, rule, law, params, g_lo, inv_h, tables = plant
    solver, xtol, max_eval, newton_tol, newton_fd, newton_iter = solve
    cells = (ei, fc, rule, law, params, h, g_lo, inv_h, tables)
    newton = (newton_tol, newton_fd, newton_iter, 30 if solver == SOLVE_NEWTON else 0)
    xi_true, xi = weights
    s, v, w, tmp, row, reg, res, s_new = work
    out_s, out_u, out_xi, out_w, out_e, out_pb, out_pbhat, out_res, out_eval = outputs
    nt = yd.shape[0]
    nb = xi.shape[0]
    ns = s.shape[0]
    kf = ns - 1  # index of the filter state K
    cgain = eta / b
    u_prev = 0.0
    for n in range(nt):
        y1 = 0.0
        y2 = 0.0
        for j in range(ns):
            y1 += c_out[0, j] * s[j]
            y2 += c_out[1, j] * s[j]
        z1 = y1 - yd[n]
        alpha1 = -c1 * z1
        z2 = y2 - yd1[n] - alpha1
        alpha1_dot = -c1 * (y2 - yd1[n])
        k1 = yd2[n] - a1 * y1 - a2 * y2 - c2 * z2 - z1 + alpha1_dot + b * pr  # (5.5)
        combined_weights(xi, basis_i, basis_c, tmp, w, rule)
        r = cgain * k1
        if solver == SOLVE_EXACT:
            u = solve_exact(r, cgain, u_prev, x, w, cells, xtol, max_eval, res)
        else:
            u = solve_newton(r, cgain, u_prev, x, w, cells, newton, res)
        commit_regressors(u, x, ei, fc, basis_i, basis_c, rule, law, params, h, g_lo, inv_h, tables, row, reg)
        pb = 0.0
        pbhat = 0.0
        vxi = 0.0
        for k in range(nb):
            pb += xi_true[k] * reg[k]
            pbhat += xi[k] * reg[k]
            vxi += v[k] * xi[k]
        e = vxi - (y2 - s[kf])  # (5.11)
        out_s[0, n] = y1
        out_s[1, n] = y2
        for j in range(ns):
            out_s[2 + j, n] = s[j]
        out_u[n] = u
        out_e[n] = e
        out_pb[n] = pb
        out_pbhat[n] = pbhat
        out_res[n] = res[0]
        out_eval[n] = res[1]
        for k in range(nb):
            out_xi[k, n] = xi[k]
            out_w[k, n] = reg[k]
        u_prev = u
        if n == nt - 1:
            break
        s_k = s[kf]
        f0 = u / cgain - b * pr
        force = f0 + pb
        for i in range(ns):
            acc = 0.0
            for j in range(ns):
                acc += ad[i, j] * s[j]
            s_new[i] = acc + bd[i, 0] * force + bd[i, 1] * f0
        for i in range(ns):
            s[i] = s_new[i]
        for k in range(nb):
            xi[k] += h * gamma * reg[k] * z2
        if composite:
            if implicit_prediction:
                # linearly implicit Euler of -G V e (e is affine in xi): Sherman-Morrison of
                # (I + hG V V^T) xi_new = xi_p + hG V (y2 - K); stable for any h G |V|^2
                ep = 0.0
                vv = 0.0
                for k in range(nb):
                    ep += v[k] * xi[k]
                    vv += v[k] * v[k]
                ep -= y2 - s_k
                a = h * gpred
                scale_e = a * ep / (1.0 + a * vv)
                for k in range(nb):
                    xi[k] -= scale_e * v[k]
            else:
                for k in range(nb):
                    xi[k] -= h * gpred * v[k] * e
        for k in range(nb):
            if project:
                if xi[k] < xi_min[k]:
                    xi[k] = xi_min[k]
                elif xi[k] > xi_max[k]:
                    xi[k] = xi_max[k]
            v[k] = f_decay * v[k] + f_gain * reg[k]
    return u_prev
