"""Oracle tests of the distributed plant and the n-state loops (issue 25 part 1, independent review).

Every expected value here is derived by hand, not taken from the code under test:

- the element matrices of a 1-element and a 2-element (unequal, passive) mesh written out entry
  by entry (consistent mass rho A h/6 [[2, 1], [1, 2]], Kelvin-Voigt c_KV A/h [[1, -1], [-1, 1]],
  tip mass/spring/dashpot on the tip entry, eigenstrain load E A at the node x = L_p);
- the exact *discrete* frequency equation of a uniform linear-element chain (q_j = sin(j theta),
  omega^2 = 6E/(rho h^2) (1 - cos theta)/(2 + cos theta), the tip row closing it) with a tip mass
  AND a tip spring, and the continuous one E A (beta/L) cos beta = (M_L omega^2 - k_L) sin beta;
- the bar statics u(L) = eps L_p E A/(E A + k_L L) for a non-collocated L_p < L;
- the modal sum G(j w) = sum_i (c phi_i)(phi_i' B)/(w_i^2 - w^2 + j w zeta_i) of a rod whose
  damping is stiffness-proportional, and G(0) = the static gain;
- the linear part's adjoint against central differences, which are exact (to rounding) because
  y is linear in eps and eps is bilinear in (u, sum_diff) and linear in sum_total;
- the implicit-Euler / trapezoidal one-step formulas of a scalar system.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.linalg import eigh
from scipy.optimize import brentq

from hemkit._kernels import adjoint as _k
from hemkit.exceptions import ParameterError
from hemkit.plants import DistributedRod
from hemkit.plants.linear import LinearActuator
from hemkit.plants.stage import NanopositioningStage

from .tolerances import CLOSED_FORM

# unequal values so that every term matters (none is 1, none dominates by > 1e3)
L, A, E, RHO = 0.03, 2e-5, 5e10, 7000.0
M_L, K_L, C_L, C_KV = 0.02, 4e7, 300.0, 5e4   # rho A L = 4.2e-3 kg; E A/L = 3.33e7 N/m
EA, RA = E * A, RHO * A


def _rod(**kw):
    base = dict(length=L, area=A, elastic_modulus=E, density=RHO, tip_mass=M_L, tip_stiffness=K_L,
                tip_damping=C_L, kelvin_voigt=C_KV)  # fmt: skip
    base.update(kw)
    return DistributedRod(**base)


# ------------------------------------------------------------------ hand-assembled meshes
def test_one_element_mesh_by_hand():
    rod = _rod(n_elements=1)
    # one free node (the tip): M = rho A L/3 + M_L, K = E A/L + k_L, C = c_KV A/L + c_L, B = E A
    assert_allclose(rod.mass_matrix, [[RA * L / 3 + M_L]], **CLOSED_FORM)
    assert_allclose(rod.stiffness_matrix, [[EA / L + K_L]], **CLOSED_FORM)
    assert_allclose(rod.damping_matrix, [[C_KV * A / L + C_L]], **CLOSED_FORM)
    assert_allclose(rod.load_vector, [EA], **CLOSED_FORM)
    assert_allclose(rod.output_vector, [1 / L], **CLOSED_FORM)
    # a single mass-spring-dashpot: omega^2 = K/M, static y/eps = E A/(E A + k_L L)
    w1 = math.sqrt((EA / L + K_L) / (RA * L / 3 + M_L))
    assert_allclose(rod.natural_frequencies(), [w1], **CLOSED_FORM)
    assert_allclose(rod.static_gain, EA / (EA + K_L * L), **CLOSED_FORM)


@pytest.mark.parametrize("output", ["tip", "active"])
def test_two_unequal_elements_with_a_passive_segment_by_hand(output):
    lp = 0.3 * L  # round(2 * 0.3) = 1 active element: nodes 0, 0.3 L, L
    rod = _rod(n_elements=2, active_length=lp, output=output)
    h1, h2 = lp, L - lp
    assert_allclose(rod.nodes, [0.0, h1, L], **CLOSED_FORM)
    m = RA / 6 * np.array([[2 * (h1 + h2), h2], [h2, 2 * h2]]) + np.diag([0.0, M_L])
    k = EA * np.array([[1 / h1 + 1 / h2, -1 / h2], [-1 / h2, 1 / h2]]) + np.diag([0.0, K_L])
    c = C_KV * A * np.array([[1 / h1 + 1 / h2, -1 / h2], [-1 / h2, 1 / h2]]) + np.diag([0.0, C_L])
    assert_allclose(rod.mass_matrix, m, **CLOSED_FORM)
    assert_allclose(rod.stiffness_matrix, k, **CLOSED_FORM)
    assert_allclose(rod.damping_matrix, c, **CLOSED_FORM)
    # element 1 is active: E A (-1, +1) on nodes (0, 1); node 0 is the support -> B = (E A, 0)
    assert_allclose(rod.load_vector, [EA, 0.0], **CLOSED_FORM)
    assert_allclose(rod.output_vector, [0.0, 1 / L] if output == "tip" else [1 / lp, 0.0], **CLOSED_FORM)
    # non-collocated statics: N = -k_L u(L) uniform, u(L) = eps L_p E A/(E A + k_L L)
    u_tip = lp * EA / (EA + K_L * L)
    u_p = lp * (1 - K_L * u_tip / EA)
    assert_allclose(rod.static_displacement(1.0), [u_p, u_tip], **CLOSED_FORM)
    assert_allclose(rod.static_gain, u_tip / L if output == "tip" else u_p / lp, **CLOSED_FORM)
    assert u_tip / L < 0.5 * EA / (EA + K_L * L)  # the passive segment matters (gain < the collocated)


def test_two_equal_active_elements_telescope_the_load_to_the_tip():
    rod = _rod(n_elements=2)  # L_p = L: both elements active, the inner node's +-E A cancel
    assert_allclose(rod.load_vector, [0.0, EA], rtol=0, atol=1e-9 * EA)
    h = L / 2
    assert_allclose(rod.mass_matrix, RA * h / 6 * np.array([[4.0, 1.0], [1.0, 2.0]]) + np.diag([0, M_L]),
                    **CLOSED_FORM)  # fmt: skip


# ------------------------------------------------------------------ frequency equations
def _discrete_residual(theta, n):
    """Tip row of the uniform chain with q_j = sin(j theta) (the interior rows hold by construction)."""
    h = L / n
    w2 = 6 * E / (RHO * h * h) * (1 - math.cos(theta)) / (2 + math.cos(theta))
    sn, sn1 = math.sin(n * theta), math.sin((n - 1) * theta)
    return EA / h * (sn - sn1) + K_L * sn - w2 * (RA * h / 6 * (2 * sn + sn1) + M_L * sn)


def test_discrete_frequency_equation_with_tip_mass_and_spring():
    n = 4
    grid = np.linspace(1e-6, math.pi - 1e-6, 2001)
    r = np.array([_discrete_residual(th, n) for th in grid])
    idx = np.nonzero(np.sign(r[:-1]) != np.sign(r[1:]))[0][:3]
    thetas = [brentq(_discrete_residual, grid[i], grid[i + 1], args=(n,), xtol=1e-15) for i in idx]
    h = L / n
    w = [math.sqrt(6 * E / (RHO * h * h) * (1 - math.cos(t)) / (2 + math.cos(t))) for t in thetas]
    got = _rod(n_elements=n).natural_frequencies(len(w))
    assert len(w) == 3
    assert_allclose(got, w, rtol=1e-10)
    # both boundary terms matter at this size: dropping either moves omega_1 by > 5%
    for kw in (dict(tip_mass=0.0), dict(tip_stiffness=0.0)):
        assert abs(_rod(n_elements=n, **kw).natural_frequencies(1)[0] / w[0] - 1) > 0.05


def test_continuous_frequency_equation_with_tip_mass_and_spring_second_order():
    def f(beta):  # E A (beta/L) cos(beta) = (M_L omega^2 - k_L) sin(beta), omega = beta/L sqrt(E/rho)
        return EA * beta / L * math.cos(beta) - (M_L * beta * beta * E / (RHO * L * L) - K_L) * math.sin(beta)

    grid = np.linspace(1e-6, 7.0, 7001)
    v = np.array([f(b) for b in grid])
    idx = np.nonzero(np.sign(v[:-1]) != np.sign(v[1:]))[0][:2]
    exact = np.array([brentq(f, grid[i], grid[i + 1], xtol=1e-15) for i in idx]) / L * math.sqrt(E / RHO)
    errs = [(_rod(n_elements=n).natural_frequencies(2) - exact) / exact for n in (8, 16)]
    assert np.all(errs[0] > 0) and np.all(errs[1] > 0)  # Rayleigh-Ritz: from above
    order = np.log2(errs[0] / errs[1])
    assert np.all((order > 1.9) & (order < 2.1)), order


# ------------------------------------------------------------------ frequency responses
def test_frequency_response_at_zero_and_at_a_mode_vs_the_modal_formula():
    # stiffness-proportional damping (k_L = c_L = 0): C = (c_KV/E) K is modal, zeta-term = c_KV w_i^2/E
    rod = _rod(n_elements=6, active_length=0.5 * L, tip_stiffness=0.0, tip_damping=0.0)
    m, k, b, c = rod.mass_matrix, rod.stiffness_matrix, rod.load_vector, rod.output_vector
    w2, phi = eigh(k, m)
    wi = np.sqrt(w2)

    def modal(om):
        return np.sum((c @ phi) * (phi.T @ b) / (w2 - om * om + 1j * om * C_KV * w2 / E))

    oms = np.array([0.0, wi[0], wi[1], 0.5 * (wi[0] + wi[1])])
    expect = np.array([modal(o) for o in oms])
    assert_allclose(rod.frequency_response(oms), expect, rtol=1e-9)
    assert_allclose(rod.state_space().frequency_response(oms), expect, rtol=1e-9)
    # at omega = 0: the bar statics with no spring, u(L) = eps L_p -> y_tip = L_p/L = 0.5
    assert_allclose(expect[0].real, 0.5, **CLOSED_FORM)
    assert abs(expect[1]) > 10 * abs(expect[0])  # the mode is resonant (light damping)
    # reduced with the static correction: exact at 0; all modes kept -> exact everywhere, D = 0
    red = rod.reduce(1)
    assert_allclose(red.frequency_response([0.0]), [rod.static_gain], rtol=1e-12)
    assert_allclose(red.static_gain, rod.static_gain, rtol=1e-12)
    full = rod.reduce(6)
    assert abs(full.feedthrough) < 1e-12 * rod.static_gain
    assert_allclose(full.frequency_response(oms), expect, rtol=1e-9)
    # without the correction the 1-mode DC gain misses the truncated modes' static share exactly
    trunc = np.sum(((c @ phi) * (phi.T @ b) / w2)[1:])
    assert abs(trunc) > 1e-3 * rod.static_gain
    assert_allclose(rod.reduce(1, static_correction=False).static_gain, rod.static_gain - trunc, rtol=1e-10)
    assert_allclose(red.feedthrough, trunc, rtol=1e-10)


def test_frequency_response_with_the_tip_dashpot_is_not_modal_but_matches_the_mesh():
    rod = _rod(n_elements=5)
    m, k, cm, b, c = (rod.mass_matrix, rod.stiffness_matrix, rod.damping_matrix, rod.load_vector,
                      rod.output_vector)  # fmt: skip
    om = rod.natural_frequencies(1)[0]
    # by hand: (K - w^2 M + j w C) q = B with C from the hand formula (c_KV A/h chain + c_L at the tip)
    h = L / 5
    chain = 2 * np.eye(5) - np.eye(5, k=1) - np.eye(5, k=-1)
    chain[-1, -1] = 1.0
    c_hand = C_KV * A / h * chain
    c_hand[-1, -1] += C_L
    assert_allclose(cm, c_hand, **CLOSED_FORM)
    expect = c @ np.linalg.solve(k - om * om * m + 1j * om * c_hand, b)
    assert_allclose(rod.frequency_response([om])[0], expect, rtol=1e-10)
    assert_allclose(rod.reduce(5).frequency_response([om])[0], expect, rtol=1e-8)


# ------------------------------------------------------------------ equilibrium with D
def test_reduced_equilibrium_is_the_mesh_equilibrium_projected_on_the_modes():
    rod = _rod(n_elements=6, active_length=0.5 * L)
    n = 2
    red = rod.reduce(n)
    assert abs(red.feedthrough) > 1e-3 * abs(rod.static_gain)  # D matters
    y = 3e-4
    w = y / rod.static_gain  # the constant strain whose steady output is y
    q = np.linalg.solve(rod.stiffness_matrix, rod.load_vector * w)  # the mesh equilibrium
    _, phi = eigh(rod.stiffness_matrix, rod.mass_matrix)
    eta = phi[:, :n].T @ rod.mass_matrix @ q  # its modal coordinates (M-normalised modes)
    x = red.equilibrium_state(y)
    assert_allclose(np.abs(x[:n]), np.abs(eta), rtol=1e-10)  # (mode signs are arbitrary)
    assert_allclose(x[n:], 0.0, atol=0)
    assert_allclose(red.output_vector @ x + red.feedthrough * w, y, rtol=1e-12)


# ------------------------------------------------------------------ discretisations
def test_scalar_trapezoidal_and_implicit_euler_steps_by_hand():
    a, b, h = -3.0, 2.0, 0.25
    act = LinearActuator(np.array([[a]]), np.array([b]), np.array([1.0]), 0.4)
    phi, gam = act.discretize(h, "trapezoidal")
    assert_allclose([phi[0, 0], gam[0]], [(1 + h * a / 2) / (1 - h * a / 2), h * b / (1 - h * a / 2)],
                    **CLOSED_FORM)  # fmt: skip
    phi, gam = act.discretize(h, "implicit_euler")
    assert_allclose([phi[0, 0], gam[0]], [1 / (1 - h * a), h * b / (1 - h * a)], **CLOSED_FORM)
    assert_allclose(act.static_gain, -b / a + 0.4, **CLOSED_FORM)
    assert_allclose(act.frequency_response([0.0, 2.0]), [-b / a + 0.4, b / (2j - a) + 0.4], **CLOSED_FORM)


# ------------------------------------------------------------------ the linear part's adjoint
def _lti_setup(ns=3, nt=9, seed=7):
    rng = np.random.default_rng(seed)
    f = rng.normal(size=(ns, ns)) - 3 * np.eye(ns)  # non-symmetric: a transposed phi is caught
    act = LinearActuator(f, rng.normal(size=ns), rng.normal(size=ns), 0.7)
    phi, gam = act.discretize(0.1, "implicit_euler")
    x0 = rng.normal(size=ns)
    lin = (np.ascontiguousarray(phi), np.ascontiguousarray(gam), act.output_vector, 0.7, x0, 0.3)
    mat = (0.11, 1.7, 0.45)  # c0, d, eps_Delta_R
    u, sd, st = rng.normal(size=nt), rng.normal(size=nt), rng.normal(size=nt)
    return act, lin, mat, u, sd, st, rng.normal(size=nt)


def _lti_y(lin, mat, u, sd, st):
    eps, y = np.empty(u.size), np.empty(u.size)
    _k.lti_strain(u, sd, st, mat, lin, eps, y, np.empty(2 * lin[4].size))
    return eps, y


def test_lti_strain_is_the_hand_recursion_with_feedthrough():
    act, lin, mat, u, sd, st, _ = _lti_setup()
    eps, y = _lti_y(lin, mat, u, sd, st)
    c0, d, ed = mat
    assert_allclose(eps, c0 + d * u * sd + ed * st, **CLOSED_FORM)
    phi, gam, c, dd, x, y0 = lin
    ref = [y0]
    for n in range(1, u.size):
        x = phi @ x + gam * eps[n]
        ref.append(c @ x + dd * eps[n])
    assert_allclose(y, ref, rtol=1e-12, atol=1e-15)


def test_lti_adjoint_is_exact_against_central_differences():
    act, lin, mat, u, sd, st, gy = _lti_setup()
    nt = u.size
    grad_u, g_diff, g_total = np.zeros(nt), np.empty(nt), np.empty(nt)
    _k.lti_adjoint(u, sd, mat, lin, gy, grad_u, g_diff, g_total, np.empty(2 * lin[4].size))

    def cost(uu, ss, tt):
        return float(gy @ _lti_y(lin, mat, uu, ss, tt)[1])

    step = 1e-3
    eye = np.eye(nt)
    fd_u = [(cost(u + step * e, sd, st) - cost(u - step * e, sd, st)) / (2 * step) for e in eye]
    fd_d = [(cost(u, sd + step * e, st) - cost(u, sd - step * e, st)) / (2 * step) for e in eye]
    fd_t = [(cost(u, sd, st + step * e) - cost(u, sd, st - step * e)) / (2 * step) for e in eye]
    tol = dict(rtol=1e-9, atol=1e-9 * np.abs(fd_u).max())
    assert_allclose(grad_u, fd_u, **tol)  # the direct term d sd_n dJ/d eps_n
    assert_allclose(g_diff, fd_d, **tol)
    assert_allclose(g_total, fd_t, **tol)
    assert g_diff[0] == 0.0 and grad_u[0] == 0.0  # y_0 is fixed: no dependence on step 0
    # the feedthrough's share is visible: with D = 0 the gradient changes by more than 1%
    lin0 = lin[:3] + (0.0,) + lin[4:]
    g0 = np.zeros(nt)
    _k.lti_adjoint(u, sd, mat, lin0, gy, g0, np.empty(nt), np.empty(nt), np.empty(2 * lin[4].size))
    assert np.abs(g0 - grad_u).max() > 1e-2 * np.abs(grad_u).max()


# ------------------------------------------------------------------ the adaptive loop's plant check
def test_loop_system_refuses_a_plant_with_c_g_nonzero_and_accepts_c_g_zero():
    st = NanopositioningStage(-5.4, -1.2)
    f = np.array([[0.0, 1.0], [-30.0, -0.4]])
    st.loop_system(0.2, LinearActuator(f, np.array([0.0, 2.0]), np.array([1.0, 0.0])))  # c G = 0: fine
    for g, c in (([1e-4, 2.0], [1.0, 0.0]), ([0.0, 2.0], [1.0, 1e-6])):  # small but non-zero c G
        with pytest.raises(ParameterError, match="relative degree"):
            st.loop_system(0.2, LinearActuator(f, np.array(g), np.array(c)))
    # the reduced distributed rod without the static correction: c G = 0 exactly (modal form)
    red = _rod(n_elements=4).reduce(2, static_correction=False)
    ff, gg, cc = st.loop_system(0.2, red)
    assert ff.shape == (5, 5) and cc.shape == (2, 5)
    assert_allclose(cc[1, :4], red.output_vector @ red.state_matrix, **CLOSED_FORM)
