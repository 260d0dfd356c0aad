"""The distributed rod (plants/distributed.py) against closed forms and field-level energy sums.

Oracles: the fixed/tip-mass rod's frequency equation beta tan beta = rho A L / M_L (roots by
bracketing, not the code's eigen-solve); the static solution of the bar with an eigenstrain on
[0, L_p] and a tip spring (piecewise linear, derived by hand); kinetic and strain energy summed
element by element from the nodal field (not q'Mq); the trapezoidal rule's exact discrete
energy identity; the lumped rod (4.3) of the same preset.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq

from hemkit.exceptions import ParameterError
from hemkit.plants import DistributedRod, RodActuator

#: a closed form evaluated in another order / linear solves on <= 64 unknowns
EXACT = dict(rtol=1e-11, atol=0.0)
#: the trapezoidal rule's energy identity after 400 steps (round-off accumulation only)
ENERGY_IDENTITY = 1e-10

# unequal, order-one-ish values so that every term of the boundary condition matters
L, A, E, RHO = 0.02, 3e-5, 6e10, 7600.0
M_TIP = 0.3 * RHO * A * L  # rho A L / M_L = 3.33


def _beta_roots(mu, n):
    """Roots of beta sin(beta) - mu cos(beta) = 0 (= beta tan beta = mu), one per branch."""
    f = lambda b: b * math.sin(b) - mu * math.cos(b)  # noqa: E731
    return np.array([brentq(f, i * math.pi + 1e-12, i * math.pi + math.pi / 2 - 1e-12) for i in range(n)])


def _rod(**kw):
    base = dict(length=L, area=A, elastic_modulus=E, density=RHO, tip_mass=M_TIP)
    base.update(kw)
    return DistributedRod(**base)


def test_frequencies_converge_to_the_tip_mass_closed_form_at_second_order():
    exact = _beta_roots(RHO * A * L / M_TIP, 3) / L * math.sqrt(E / RHO)
    errs = []
    for n in (16, 32):
        w = _rod(n_elements=n).natural_frequencies(3)
        assert np.all(w > exact)  # Rayleigh-Ritz with a consistent mass: upper bounds
        errs.append((w - exact) / exact)
    order = np.log2(errs[0] / errs[1])
    assert np.all(order > 1.9) and np.all(order < 2.1), order
    assert errs[1][0] < 1e-4 and errs[1][2] < 1e-2  # and small on the finer mesh


def test_tip_spring_enters_the_frequency_equation():
    # fixed / mass + spring: tan(beta) = E A beta / L / (M beta^2 E/(rho L^2) - k)
    k = 0.7 * E * A / L
    rod = _rod(tip_stiffness=k, n_elements=64)
    f = lambda b: (E * A * b / L) * math.cos(b) - (M_TIP * b * b * E / (RHO * L * L) - k) * math.sin(b)  # noqa: E731
    grid = np.linspace(1e-6, 4.0, 4001)
    vals = np.array([f(b) for b in grid])
    i = int(np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0][0])
    beta1 = brentq(f, grid[i], grid[i + 1])
    w1 = beta1 / L * math.sqrt(E / RHO)
    got = rod.natural_frequencies(1)[0]
    assert 0 < (got - w1) / w1 < 1e-4
    assert abs(_rod(n_elements=64).natural_frequencies(1)[0] - w1) / w1 > 0.05  # the spring mattered


def test_static_tip_displacement_equals_the_lumped_rod_and_the_closed_form():
    lumped = RodActuator.from_preset()
    rod = DistributedRod.from_preset(n_elements=8, tip_mass=0.05, kelvin_voigt=3.0)
    assert_allclose(rod.static_gain, lumped.static_gain, **EXACT)
    ea, k = rod.elastic_modulus * rod.area, rod.tip_stiffness
    assert_allclose(rod.static_gain, ea / (ea + k * rod.length), **EXACT)
    assert rod.static_gain < 1.0 - 1e-3  # the spring's share is visible


@pytest.mark.parametrize("output", ["tip", "active"])
def test_static_field_with_a_passive_segment(output):
    # u = (eps + N/EA) x on [0, Lp], u = eps Lp + N x/EA on [Lp, L], N = -k u(L)
    lp, k, eps = 0.6 * L, 0.4 * E * A / L, 2.5e-4
    rod = _rod(active_length=lp, tip_stiffness=k, n_elements=10, output=output)
    ea = E * A
    u_tip = eps * lp * ea / (ea + k * L)
    nforce = -k * u_tip
    x = rod.nodes[1:]
    exact = np.where(x <= lp + 1e-15, (eps + nforce / ea) * x, eps * lp + nforce * x / ea)
    assert_allclose(rod.static_displacement(eps), exact, **EXACT)
    y = u_tip / L if output == "tip" else (eps + nforce / ea)
    assert_allclose(rod.static_gain * eps, y, **EXACT)
    assert_allclose(rod.nodes[rod.active_node], lp, **EXACT)


def _field_energy(rod, q, v):
    """Kinetic + strain + tip-spring energy summed element by element from the nodal field."""
    x = rod.nodes
    he = np.diff(x)
    u = np.concatenate([[0.0], q])
    w = np.concatenate([[0.0], v])
    strain = 0.5 * E * A * np.sum((np.diff(u)) ** 2 / he)  # u_x constant per element
    # int_e rho A (linear v)^2 dx = rho A h/3 (v0^2 + v0 v1 + v1^2)
    kin = 0.5 * RHO * A * np.sum(he / 3 * (w[:-1] ** 2 + w[:-1] * w[1:] + w[1:] ** 2))
    return strain + kin + 0.5 * rod.tip_mass * w[-1] ** 2 + 0.5 * rod.tip_stiffness * u[-1] ** 2


def _dissipation(rod, v):
    """Dissipated power c_KV A int v_x^2 dx + c_L v(L)^2 from the nodal velocities."""
    w = np.concatenate([[0.0], v])
    return rod.kelvin_voigt * A * np.sum(np.diff(w) ** 2 / np.diff(rod.nodes)) + rod.tip_damping * w[-1] ** 2


def _free_response(rod, h, n_steps):
    ss = rod.state_space()
    phi, _ = ss.discretize(h, "trapezoidal")
    n = rod.n_elements
    x = np.concatenate([rod.static_displacement(1e-3), np.zeros(n)])  # released from the static shape
    xs = [x]
    for _ in range(n_steps):
        x = phi @ x
        xs.append(x)
    xs = np.array(xs)
    return xs[:, :n], xs[:, n:]


def test_undamped_free_response_conserves_energy_with_the_trapezoidal_rule():
    rod = _rod(tip_stiffness=0.5 * E * A / L, n_elements=12)
    h = 2 * math.pi / rod.natural_frequencies(1)[0] / 25
    q, v = _free_response(rod, h, 400)
    en = np.array([_field_energy(rod, qi, vi) for qi, vi in zip(q, v, strict=True)])
    assert np.max(np.abs(en / en[0] - 1)) < ENERGY_IDENTITY
    kin = np.array([_field_energy(rod, 0 * qi, vi) for qi, vi in zip(q, v, strict=True)])  # q = 0: kinetic
    assert kin.max() > 0.3 * en[0]  # the energy really moves between strain and motion
    assert_allclose(rod.energy(q.T, v.T), en, rtol=1e-12)


def test_damped_energy_decays_by_the_dissipated_power_integral():
    rod = _rod(tip_stiffness=0.5 * E * A / L, tip_damping=0.3 * math.sqrt(E * A / L * M_TIP),
               kelvin_voigt=2e-7 * E, n_elements=12)  # fmt: skip
    h = 2 * math.pi / rod.natural_frequencies(1)[0] / 25
    q, v = _free_response(rod, h, 400)
    en = np.array([_field_energy(rod, qi, vi) for qi, vi in zip(q, v, strict=True)])
    vm = 0.5 * (v[1:] + v[:-1])  # the rule's midpoint velocities: E_{k+1} - E_k = -h P(v_mid) exactly
    lost = h * np.cumsum([_dissipation(rod, vi) for vi in vm])
    assert_allclose(en[1:] - en[0], -lost, rtol=0, atol=ENERGY_IDENTITY * en[0])
    assert en[-1] < 0.5 * en[0]  # the damping did something
    kv_only = _dissipation(DistributedRod(L, A, E, RHO, tip_mass=M_TIP, kelvin_voigt=rod.kelvin_voigt,
                                          n_elements=12), vm[5])  # fmt: skip
    assert kv_only > 1e-3 * _dissipation(rod, vm[5])  # both damping terms matter


def test_modal_truncation_error_decreases_and_the_dc_gain_is_exact():
    rod = _rod(tip_stiffness=0.3 * E * A / L, tip_damping=0.2 * math.sqrt(E * A / L * M_TIP),
               kelvin_voigt=1e-7 * E, n_elements=24)  # fmt: skip
    w1 = rod.natural_frequencies(1)[0]
    omega = np.concatenate([[0.0], np.geomspace(1e-2 * w1, 8 * w1, 300)])
    full = rod.frequency_response(omega)
    errs = []
    for n in (1, 2, 4, 8):
        red = rod.reduce(n)
        assert red.n_states == 2 * n
        assert_allclose(red.static_gain, rod.static_gain, **EXACT)
        errs.append(np.max(np.abs(red.frequency_response(omega) - full)) / abs(full[0]))
        raw = rod.reduce(n, static_correction=False)
        assert abs(raw.static_gain / rod.static_gain - 1) > 1e-4  # the correction is what makes it exact
    assert np.all(np.diff(errs) < 0), errs
    assert errs[-1] < 0.2 * errs[0]
    # all modes kept: the modal form is the mesh (second-order solve vs the projected state space)
    assert_allclose(rod.reduce(24).frequency_response(omega), full, rtol=1e-9, atol=1e-12 * abs(full[0]))
    assert_allclose(rod.state_space().frequency_response(omega[:40]), full[:40], rtol=1e-9)


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(length=0.0), "length must be > 0"),
        (dict(active_length=2 * L), "active_length must be <="),
        (dict(active_length=-1.0), "active_length must be > 0"),
        (dict(n_elements=0), "n_elements must be >= 1"),
        (dict(n_elements=2.5), "n_elements must be an integer"),
        (dict(n_elements=1, active_length=0.5 * L), "one element per segment"),
        (dict(tip_mass=-1.0), "tip_mass must be >= 0"),
        (dict(kelvin_voigt=float("nan")), "kelvin_voigt must be finite"),
        (dict(output="middle"), "output"),
    ],
)
def test_bad_geometry_and_mesh_raise(kw, match):
    with pytest.raises(ParameterError, match=match):
        _rod(**kw)


def test_bad_reduction_and_preset_options_raise():
    with pytest.raises(ParameterError, match="n_modes must be <= 4"):
        _rod(n_elements=4).reduce(5)
    with pytest.raises(ParameterError, match="unknown DistributedRod option"):
        DistributedRod.from_preset(n_modes=3)


def test_hankel_singular_values_are_coordinate_free_and_bound_the_gain():
    from scipy.linalg import solve_continuous_lyapunov

    rod = DistributedRod(1.0, 1.0, 2.0, 1.5, tip_mass=0.7, tip_stiffness=0.4, tip_damping=0.3,
                         kelvin_voigt=0.05, n_elements=3)  # fmt: skip
    s = rod.hankel_singular_values()
    ss = rod.state_space()  # physical coordinates [q, q'], not the code's scaled modal ones
    f, g, c = ss.state_matrix, ss.input_vector, ss.output_vector
    p = solve_continuous_lyapunov(f, -np.outer(g, g))
    q = solve_continuous_lyapunov(f.T, -np.outer(c, c))
    naive = np.sort(np.sqrt(np.abs(np.linalg.eigvals(p @ q))))[::-1]
    assert_allclose(s, naive, rtol=1e-8, atol=1e-12 * s[0])
    omega = np.linspace(0.0, 5 * rod.natural_frequencies()[-1], 20001)
    peak = np.abs(rod.frequency_response(omega)).max()
    assert s[0] <= peak <= 2 * s.sum()  # sigma_1 <= ||G||_inf <= 2 sum sigma_i
    with pytest.raises(ParameterError, match="undamped rod has no Gramians"):
        _rod(n_elements=3).hankel_singular_values()
