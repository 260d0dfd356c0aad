"""Rod actuator + 90-degree HEM on a uniform step: forward run and discrete adjoint.

The plant of the seed's Chapter 6 is the rod (6.11) dy/dt = a y + b eps_mat[E] driven by the
90-degree strain model with the activation-energy rates (2.30) evaluated directly per cell
(no tables, so the discrete cost is a smooth function of the field). Both parts are advanced
by implicit Euler with the field at the new time u_n:

* cell (2.36): M(u_n) x_n = x_{n-1} + h B(u_n), x = (x+, x-),
  M = [[1 + h (p90+ + p+90), h p90+], [h p90-, 1 + h (p-90 + p90-)]], B = (p90+, p90-);
* sums sd_n = sum_i w_i (x+ - x-), st_n = sum_i w_i (x+ + x-);
* strain (2.27) eps_n = c0 + d u_n sd_n + eps_Delta_R st_n, c0 = s_E sigma0 + eps_R^90;
* rod: y_n = alpha y_{n-1} + beta eps_n with alpha = 1/(1 - h a), beta = h b/(1 - h a).

Cells are independent given the field, so the loops run cell-outer / time-inner: the
adjoint of one cell needs only that cell's trajectory (a few kB, kept in cache), never the
whole grid history. With lam_n the cell adjoint (lam_{N} = g_N), the recursion is
mu_n = M(u_n)^{-T} lam_n, lam_{n-1} = g_{n-1} + mu_n, and
dJ/du_n += mu_n . (h dB/du - (dM/du) x_n), from differentiating M x_n = x_{n-1} + h B.

The rates, M and the cell step are the forward kernels' own: ``cells.ie90_rates`` (law 1 of
``rates.switch_rate``), ``cells.ie90_matrix`` and ``cells.ie90_step`` (Cramer's rule on the
right-hand side; the forward kernels apply N = M^{-1} from ``cells.ie90_solve``, built on the
same ``ie90_matrix``). The backward pass solves M^T mu = lam with the same M.
"""

from __future__ import annotations

from . import jit
from .cells import FLUSH_EVERY, flush, ie90_matrix, ie90_rates, ie90_step
from .rates import ACTIVATION, switch_rate


@jit(inline="always")
def _rate_slope(f, fc, c1, c2):
    """Activation-energy rate (2.30) and its derivative d rate / d f (units 1/s, 1/(s J/m^3)).

    The rate is ``rates.switch_rate`` law 1: 1/tau above fc, the Gaussian
    (1/tau) exp(-c2 fc/4 (1 - f/fc)^2) on |f| <= fc, (1/tau) exp(-c2 fc) below -fc. The
    slope of the Gaussian is rate * c2/2 (1 - f/fc); it is continuous at f = fc (0) and
    jumps at f = -fc from c2 exp(-c2 fc)/tau to 0 (2.4e-89 to 4.3e-3 1/(s J/m^3) over the 90-degree
    preset grid's coercive nodes: docs/optimal-control.md).
    """
    p = switch_rate(ACTIVATION, f, fc, c1, c2)
    if f >= fc or f <= -fc:
        return p, 0.0
    return p, p * 0.5 * c2 * (1.0 - f / fc)


@jit(inline="always")
def _cell_start(i, nc, fc, w, xp0, xm0):
    """(j, fc_k, w_i, x+, x-) of cell i = j * nc + k: its interaction row, coercive node, weight, state."""
    j = i // nc
    return j, fc[i - j * nc], w[i], xp0[i], xm0[i]


@jit
def hem90_sums(h, inputs, xp0, xm0, ei, fc, w, params, e_stress, sum_diff, sum_total):
    """Forward run: fill ``sum_diff[n]``, ``sum_total[n]`` for every time n (cell-outer).

    ``inputs`` [V/m] has n_times entries, ``inputs[0]`` is the field at t = 0 (it enters no
    step). ``xp0``, ``xm0`` are the initial fractions per cell (j * nc + k), ``w`` the grid
    weights, ``params`` = (q, c1, c2) the packed activation law (``hemkit.rates.rate_law_90``):
    q = d sigma0 + P_R [C/m^2], c1 = 1/tau, c2 = gamma [m^3/J]; e_stress = eps_Delta_R sigma0
    [J/m^3].
    """
    q, c1, c2 = params[0], params[1], params[2]
    nt = inputs.shape[0]
    nc = fc.shape[0]
    for n in range(nt):
        sum_diff[n] = 0.0
        sum_total[n] = 0.0
    for i in range(xp0.shape[0]):
        j, fck, wi, xp, xm = _cell_start(i, nc, fc, w, xp0, xm0)
        sum_diff[0] += wi * (xp - xm)
        sum_total[0] += wi * (xp + xm)
        for n in range(1, nt):
            qe = q * (ei[j] + inputs[n])
            p9p, pp9, pm9, p9m = ie90_rates(ACTIVATION, qe, e_stress, fck, c1, c2)
            xp, xm = ie90_step(xp, xm, p9p, pp9, pm9, p9m, h)
            if n % FLUSH_EVERY == 0:  # keep decaying fractions out of the subnormal range
                xp, xm = flush(xp), flush(xm)
            sum_diff[n] += wi * (xp - xm)
            sum_total[n] += wi * (xp + xm)


@jit
def rod_strain(inputs, sum_diff, sum_total, c0, d, eps_delta, alpha, beta, y0, eps_mat, y):
    """Material strain (2.27) and rod strain (implicit Euler of 6.11); y[0] = y0."""
    nt = inputs.shape[0]
    for n in range(nt):
        eps_mat[n] = c0 + d * inputs[n] * sum_diff[n] + eps_delta * sum_total[n]
    y[0] = y0
    for n in range(1, nt):
        y[n] = alpha * y[n - 1] + beta * eps_mat[n]


@jit
def rod_adjoint(inputs, sum_diff, d, eps_delta, alpha, beta, grad_y, grad_u, g_diff, g_total):
    """Adjoint of :func:`rod_strain`: seeds ``grad_y[n]`` = dJ/dy_n -> sums and direct terms.

    Writes ``g_diff[n]`` = dJ/d sd_n, ``g_total[n]`` = dJ/d st_n and adds the direct
    dependence of eps_n on u_n (d sd_n dJ/d eps_n) to ``grad_u[n]``. y_0 is fixed, so n = 0
    gets no seed.
    """
    nt = inputs.shape[0]
    lam = 0.0
    g_diff[0] = 0.0
    g_total[0] = 0.0
    for n in range(nt - 1, 0, -1):
        lam = grad_y[n] + alpha * lam
        ge = beta * lam
        g_diff[n] = ge * d * inputs[n]
        g_total[n] = ge * eps_delta
        grad_u[n] += ge * d * sum_diff[n]


@jit
def hem90_adjoint(h, inputs, xp0, xm0, ei, fc, w, params, e_stress, g_diff, g_total, grad_u,
                  xp_traj, xm_traj, rates):  # fmt: skip
    """Add dJ/du_n of the cell part to ``grad_u`` given dJ/d sd_n and dJ/d st_n.

    Per cell: a forward pass stores x_n, the four rates (rows 0-3) and their slopes times
    df/du (rows 4-7) in the work arrays ``xp_traj``, ``xm_traj`` (n_times,) and ``rates``
    (8, n_times), then the backward pass (module docstring) rebuilds M from the rates.
    Derivatives of the driving forces: d f/du = +q for p90+ and p-90, -q for p+90 and p90-.
    ``params``, ``e_stress`` as :func:`hem90_sums`.
    """
    q, c1, c2 = params[0], params[1], params[2]
    nt = inputs.shape[0]
    nc = fc.shape[0]
    for i in range(xp0.shape[0]):
        j, fck, wi, xp, xm = _cell_start(i, nc, fc, w, xp0, xm0)
        xp_traj[0] = xp
        xm_traj[0] = xm
        for n in range(1, nt):
            qe = q * (ei[j] + inputs[n])
            p9p, s9p = _rate_slope(qe + e_stress, fck, c1, c2)
            pp9, sp9 = _rate_slope(-qe - e_stress, fck, c1, c2)
            pm9, sm9 = _rate_slope(qe - e_stress, fck, c1, c2)
            p9m, s9m = _rate_slope(-qe + e_stress, fck, c1, c2)
            xp, xm = ie90_step(xp, xm, p9p, pp9, pm9, p9m, h)
            if n % FLUSH_EVERY == 0:  # keep decaying fractions out of the subnormal range
                xp, xm = flush(xp), flush(xm)
            xp_traj[n] = xp
            xm_traj[n] = xm
            rates[0, n] = p9p
            rates[1, n] = pp9
            rates[2, n] = pm9
            rates[3, n] = p9m
            rates[4, n] = s9p * q
            rates[5, n] = -sp9 * q
            rates[6, n] = sm9 * q
            rates[7, n] = -s9m * q
        lp = 0.0
        lm = 0.0
        for n in range(nt - 1, 0, -1):
            # lam_n = g_n + mu_{n+1}; g_n = w (dJ/dsd (1, -1) + dJ/dst (1, 1))
            lp += wi * (g_diff[n] + g_total[n])
            lm += wi * (g_total[n] - g_diff[n])
            # mu = M^{-T} lam by Cramer's rule, M rebuilt from the stored rates
            m00, m01, m10, m11, inv_det = ie90_matrix(rates[0, n], rates[1, n], rates[2, n], rates[3, n], h)
            mp = (m11 * lp - m10 * lm) * inv_det
            mm = (m00 * lm - m01 * lp) * inv_det
            d9p = rates[4, n]
            dp9 = rates[5, n]
            dm9 = rates[6, n]
            d9m = rates[7, n]
            x0 = xp_traj[n]
            x1 = xm_traj[n]
            # h dB/du - (dM/du) x_n
            v0 = h * (d9p - (d9p + dp9) * x0 - d9p * x1)
            v1 = h * (d9m - d9m * x0 - (dm9 + d9m) * x1)
            grad_u[n] += mp * v0 + mm * v1
            lp = mp
            lm = mm


@jit
def lti_strain(inputs, sum_diff, sum_total, material, linear, eps_mat, y, x):
    """Material strain (2.27) into an n-state linear part (implicit Euler); y[0] = y0.

    ``material`` = (c0, d, eps_Delta_R) as :func:`rod_strain`; ``linear`` = (phi, gamma, c,
    dt, x0, y0): x_n = phi x_{n-1} + gamma eps_n, y_n = c . x_n + dt eps_n (n >= 1) from
    x_0 = x0, phi = (I - hF)^{-1}, gamma = h phi G (the rod (6.11) is n = 1, phi = alpha,
    gamma = beta, c = 1, dt = 0). ``x`` is scratch of 2 n.
    """
    c0, d, eps_delta = material
    phi, gamma, c, dt, x0, y0 = linear
    nt = inputs.shape[0]
    ns = x0.shape[0]
    for n in range(nt):
        eps_mat[n] = c0 + d * inputs[n] * sum_diff[n] + eps_delta * sum_total[n]
    for i in range(ns):
        x[i] = x0[i]
    y[0] = y0
    for n in range(1, nt):
        e = eps_mat[n]
        for i in range(ns):
            acc = gamma[i] * e
            for j in range(ns):
                acc += phi[i, j] * x[j]
            x[ns + i] = acc
        acc = dt * e
        for i in range(ns):
            x[i] = x[ns + i]
            acc += c[i] * x[i]
        y[n] = acc


@jit
def lti_adjoint(inputs, sum_diff, material, linear, grad_y, grad_u, g_diff, g_total, p):
    """Adjoint of :func:`lti_strain`: seeds ``grad_y[n]`` = dJ/dy_n -> sums and direct terms.

    p_n = dJ/dx_n = c grad_y[n] + phi^T p_{n+1} (p_{N+1} = 0) and
    dJ/d eps_n = gamma . p_n + dt grad_y[n]; then as :func:`rod_adjoint`. ``p`` is scratch
    of 2 n.
    """
    c0, d, eps_delta = material
    phi, gamma, c, dt, x0, y0 = linear
    nt = inputs.shape[0]
    ns = x0.shape[0]
    for i in range(2 * ns):
        p[i] = 0.0
    g_diff[0] = 0.0
    g_total[0] = 0.0
    for n in range(nt - 1, 0, -1):
        gy = grad_y[n]
        ge = dt * gy
        for i in range(ns):
            acc = c[i] * gy
            for j in range(ns):
                acc += phi[j, i] * p[j]
            p[ns + i] = acc
        for i in range(ns):
            p[i] = p[ns + i]
            ge += gamma[i] * p[i]
        g_diff[n] = ge * d * inputs[n]
        g_total[n] = ge * eps_delta
        grad_u[n] += ge * d * sum_diff[n]
