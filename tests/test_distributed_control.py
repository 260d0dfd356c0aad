"""The adaptive law and the optimal-control plant on n-state (distributed) plants (issue 25)."""

import dataclasses
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hemkit import HemkitWarning, ParameterError
from hemkit.loops.adaptive import SineReference, simulate_adaptive
from hemkit.params import GridParams
from hemkit.plants.distributed import DistributedRod
from hemkit.plants.linear import LinearActuator, RodActuator
from hemkit.plants.rod_strain import RodStrainPlant
from hemkit.reproduce.ch5 import seed_ch5_setup
from hemkit.reproduce.ch7_control import distributed_stage

from .tolerances import ADJOINT_VS_FD_RTOL, KERNEL_VS_NAIVE


@pytest.fixture(scope="module")
def setup():
    return seed_ch5_setup(grid=GridParams(8, 16))


def _run(s, law="noncomposite", plant=None, n=400, t_end=80.0, omega=0.1, **ctrl):
    c = dataclasses.replace(s[law], **ctrl) if ctrl else s[law]
    t = np.linspace(0.0, t_end, n)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)
        return simulate_adaptive(
            c,
            s["stage"],
            s["model"],
            s["basis"],
            s["true_weights"],
            s["initial_weights"],
            t,
            SineReference((0.05,), (omega,)),
            plant=plant,
        )


@pytest.mark.parametrize("law", ["noncomposite", "composite"])
def test_stage_states_follow_the_explicit_3x3_update(setup, law):
    """Oracle: the pre-generalisation kernel's formula, s+ = ad s + bd (F, f0), by hand in Python."""
    r = _run(setup, law, n=200)
    st, lam = setup["stage"], setup[law].filter_pole
    h = r.timepts[1] - r.timepts[0]
    ad, bd = st.discretize(h, "zoh", filter_pole=lam)
    s = np.vstack([r.outputs, r.filtered_known])
    assert_allclose(r.states, r.outputs, rtol=0, atol=0)  # the stage's state is (y1, y2)
    cgain = st.eta / st.b
    for n in range(r.timepts.size - 1):
        f0 = r.inputs[0, n] / cgain - st.b * st.remanence_polarization
        force = f0 + r.hysteresis_force[n]
        y1, y2, k = s[:, n]
        expect = [
            ad[i, 0] * y1 + ad[i, 1] * y2 + ad[i, 2] * k + bd[i, 0] * force + bd[i, 1] * f0 for i in range(3)
        ]
        assert_allclose(s[:, n + 1], expect, rtol=1e-13, atol=1e-16)


def test_the_stage_in_other_coordinates_gives_the_same_loop(setup):
    """The generic n-state path: z = T x is the same plant, so the loop must not notice."""
    st = setup["stage"]
    T = np.array([[2.0, 0.5], [-1.0, 3.0]])
    Ti = np.linalg.inv(T)
    plant = LinearActuator(T @ st.state_matrix @ Ti, T @ st.input_vector, st.output_vector @ Ti)
    for law in ("noncomposite", "composite"):
        a, b = _run(setup, law), _run(setup, law, plant=plant)
        assert_allclose(b.outputs, a.outputs, rtol=1e-9, atol=1e-12)
        assert_allclose(b.inputs, a.inputs, rtol=1e-9, atol=1e-3)
        assert_allclose(b.weights, a.weights, rtol=1e-9)
        assert_allclose(Ti @ b.states, a.states, rtol=1e-9, atol=1e-12)
        assert b.plant is plant and a.plant is st


def test_an_unreachable_unobservable_mode_changes_nothing_but_a_reachable_one_does(setup):
    st = setup["stage"]
    f = np.zeros((4, 4))
    f[:2, :2] = st.state_matrix
    f[2:, 2:] = [[0.0, 1.0], [-49.0, -0.7]]  # a mode at 7 rad/s
    hidden = LinearActuator(f, np.array([0.0, 1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0, 0.0]))
    a, b = _run(setup), _run(setup, plant=hidden)
    assert_allclose(b.outputs, a.outputs, rtol=1e-10, atol=1e-13)
    assert_allclose(b.states[2:], 0.0, atol=0)
    # the same mode, forced and seen with 5 % of the static gain: the output changes
    seen = LinearActuator(f, np.array([0.0, 0.95, 0.0, 0.05 * 49.0 / 5.4]), np.array([1.0, 0.0, 1.0, 0.0]))
    assert abs(seen.static_gain - st.static_gain) < 1e-12 * st.static_gain
    c = _run(setup, plant=seen)
    assert np.abs(c.outputs[0] - a.outputs[0]).max() > 1e-4


def test_loop_system_matrices_by_hand(setup):
    st = setup["stage"]
    f = np.array(
        [[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0], [-5.0, 0.0, -1.1, 0.0], [0.0, -60.0, 0.0, -0.2]]
    )
    g = np.array([0.0, 0.0, 0.9, 3.0])
    c = np.array([0.2, -0.1, 0.0, 0.0])
    F, G, C = st.loop_system(0.3, LinearActuator(f, g, c))
    cv = np.array([0.0, 0.0, 0.2, -0.1])  # c F: the velocity row
    assert_allclose(F[:4, :4], f, rtol=0, atol=0)
    assert_allclose(F[4], np.r_[st.a1 * c + (st.a2 + 0.3) * cv, -0.3], rtol=1e-15)
    assert_allclose(G, np.c_[np.r_[g, 0.0], [0, 0, 0, 0, 1.0]], rtol=0, atol=0)
    assert_allclose(C, [np.r_[c, 0.0], np.r_[cv, 0.0]], rtol=0, atol=0)


def test_loop_system_rejects_plants_the_law_cannot_measure(setup):
    st = setup["stage"]
    with pytest.raises(ParameterError, match="relative degree"):
        st.loop_system(0.1, LinearActuator(st.state_matrix, st.input_vector, np.array([0.0, 1.0])))
    with pytest.raises(ParameterError, match="feedthrough"):
        st.loop_system(0.1, LinearActuator(st.state_matrix, st.input_vector, st.output_vector, 0.1))
    with pytest.raises(ParameterError, match="LinearActuator"):
        st.loop_system(0.1, "stage")
    with pytest.raises(ParameterError, match="feedthrough"):
        _run(setup, plant=DistributedRod(1.0, 1.0, 1.0, tip_mass=1.0, n_elements=4).reduce(2))


def test_distributed_stage_first_mode_is_the_stage(setup):
    st = setup["stage"]
    w_s, zeta_s = np.sqrt(-st.a1), -st.a2 / (2 * np.sqrt(-st.a1))
    for frac in (1.0, 0.5):
        p = distributed_stage(st, active_fraction=frac, n_modes=2, n_elements=16)
        lam = np.linalg.eigvals(p.state_matrix)
        first = lam[np.argmin(np.abs(lam))]
        assert abs(abs(first) - w_s) < 2e-3 * w_s  # projected damping couples the modes slightly
        assert abs(-first.real / abs(first) - zeta_s) < 2e-3
        assert abs(p.static_gain - st.static_gain) < 1e-12 * st.static_gain
        second = -p.output_vector[1] * p.input_vector[3] / p.state_matrix[3, 1]  # c_2 g_2 / omega_2^2
        assert (second > 0) if frac == 1.0 else (second < 0)  # non-collocated: opposite sign


def test_non_collocated_output_destabilises_the_law_and_collocated_does_not(setup):
    st = setup["stage"]
    col = distributed_stage(st, n_modes=2, n_elements=16)
    non = distributed_stage(st, active_fraction=0.5, n_modes=2, n_elements=16)
    lump = _run(setup, n=600, t_end=120.0)
    a = _run(setup, plant=col, n=600, t_end=120.0)
    b = _run(setup, plant=non, n=600, t_end=120.0)
    last = slice(-60, None)
    ra = np.sqrt(np.mean(a.state_errors[0, last] ** 2))
    rl = np.sqrt(np.mean(lump.state_errors[0, last] ** 2))
    assert abs(ra / rl - 1) < 0.05
    assert not np.isfinite(b.state_errors[0]).all() or np.abs(b.state_errors[0]).max() > 10.0
    assert a.success and lump.success and not b.success and "diverged" in b.message
    with pytest.warns(HemkitWarning, match="non-collocated"):  # finite but unbounded is flagged too
        s = setup
        t = np.linspace(0.0, 120.0, 600)
        args = (s["model"], s["basis"], s["true_weights"], s["initial_weights"], t)
        simulate_adaptive(s["noncomposite"], st, *args, SineReference((0.05,), (0.1,)), plant=non)


# ------------------------------------------------------------------- optimal-control plant
@pytest.fixture(scope="module")
def rod_plants():
    lumped = RodStrainPlant.from_preset(grid=GridParams(8, 8))
    rod = DistributedRod.from_preset(n_elements=8, tip_mass=1e-3)
    return lumped, rod


def _field(n, dt):
    t = dt * np.arange(n)
    return 0.5e6 + 0.4e6 * np.sin(2 * np.pi * t / (n * dt) * 2)


def test_a_one_state_linear_part_is_the_lumped_rod(rod_plants):
    lumped, _ = rod_plants
    a, b = lumped.actuator.coefficients(lumped.material.elastic_compliance)
    same = dataclasses.replace(lumped, linear_part=RodActuator(a, b))
    u = _field(40, 1e-5)
    assert_allclose(same.simulate(1e-5, u)["strain"], lumped.simulate(1e-5, u)["strain"], **KERNEL_VS_NAIVE)


def test_linear_part_forward_matches_the_actuator_simulation_and_dc_gain(rod_plants):
    lumped, rod = rod_plants
    lp = rod.reduce(3)
    p = dataclasses.replace(lumped, linear_part=lp)
    dt = 2e-6
    u = _field(60, dt)
    sim = p.simulate(dt, u)
    ref = (
        lp.output_vector @ lp.simulate(dt * np.arange(60), sim["material_strain"])
        + lp.feedthrough * sim["material_strain"]
    )
    assert_allclose(sim["strain"][1:], ref[1:], rtol=1e-12, atol=1e-18)
    # a long constant strain settles at the static gain (closed form c K^-1 B of the mesh)
    eps = np.full(4000, 1e-3)
    x = lp.simulate(1e-5 * np.arange(eps.size), eps)
    assert abs(lp.output_vector @ x[:, -1] + lp.feedthrough * 1e-3 - rod.static_gain * 1e-3) < 1e-9 * 1e-3


@pytest.mark.parametrize("static_correction", [False, True])
def test_adjoint_on_the_distributed_rod_matches_central_differences(rod_plants, static_correction):
    lumped, rod = rod_plants
    p = dataclasses.replace(lumped, linear_part=rod.reduce(3, static_correction=static_correction))
    dt = 1e-5
    u = _field(30, dt)
    gy = np.random.default_rng(3).normal(size=u.size)
    grad = p.gradient(dt, u, p.simulate(dt, u), gy)

    def cost(v):
        return float(gy @ p.simulate(dt, v)["strain"])

    step = 50.0
    fd = np.array([(cost(u + step * e) - cost(u - step * e)) / (2 * step) for e in np.eye(u.size)])
    assert_allclose(grad, fd, rtol=ADJOINT_VS_FD_RTOL, atol=ADJOINT_VS_FD_RTOL * np.abs(fd).max())
    assert np.abs(fd).max() > 0


def test_linear_part_rejects_actuator_parameters_and_non_linear_objects(rod_plants):
    lumped, rod = rod_plants
    p = dataclasses.replace(lumped, linear_part=rod.reduce(2))
    with pytest.raises(ParameterError, match="actuator parameter"):
        p.replace(stiffness=1e6)
    assert p.replace(piezoelectric_constant=3e-10).linear_part is p.linear_part
    with pytest.raises(ParameterError, match="LinearActuator"):
        dataclasses.replace(lumped, linear_part=np.eye(2))
