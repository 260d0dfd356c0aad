"""Rod (4.3) and stage (5.2) actuators: coefficients, IE (4.24)-(4.25) and ZOH discretisations."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import quad
from scipy.linalg import expm

import hemkit as hk
from hemkit.plants import LinearActuator, NanopositioningStage, RodActuator

from .control_setup import ZOH_VS_EXPM


def test_rod_from_physical_matches_eq_4_3(preset90):
    act, s_e = preset90.actuator, preset90.material.elastic_compliance
    rod = RodActuator.from_physical(act.area, act.length, s_e, act.stiffness, act.damping)
    den = s_e * act.length * act.damping
    assert rod.a == pytest.approx(-(act.area + s_e * act.length * act.stiffness) / den, rel=1e-15)
    assert rod.b == pytest.approx(act.area / den, rel=1e-15)
    # the params README: b = e_max / max|e| = 0.56184 / 5e-6 = 1.1237e5 1/s
    assert rod.b == pytest.approx(0.56184 / 5e-6, rel=1e-3)
    assert RodActuator.from_preset(preset90).a == rod.a


def test_implicit_euler_is_eq_4_25():
    rod = RodActuator(a=-1.1e5, b=1.2e5)
    h = 1e-4
    phi, gam = rod.discretize(h, "implicit_euler")
    y, eps = 3e-4, 2.5e-4
    assert phi[0, 0] * y + gam[0] * eps == pytest.approx((y + h * rod.b * eps) / (1 - h * rod.a), rel=1e-15)


@pytest.mark.parametrize(
    "act",
    [RodActuator(a=-1.137e5, b=1.124e5), NanopositioningStage(-5.4, -1.2, 1.0, 1.031e7, 1.0),
     LinearActuator(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([0.0, 1.0]), np.array([1.0, 0.0]))],
)  # fmt: skip
def test_zoh_matches_expm_and_quadrature(act):
    h = 1e-4 if isinstance(act, RodActuator) else 0.05
    phi, gam = act.discretize(h, "zoh")
    assert_allclose(phi, expm(act.state_matrix * h), **ZOH_VS_EXPM)
    ref = [quad(lambda s, i=i: (expm(act.state_matrix * s) @ act.input_vector)[i], 0.0, h,
                epsabs=1e-16, epsrel=1e-13)[0] for i in range(act.n_states)]  # fmt: skip
    assert_allclose(gam, ref, **ZOH_VS_EXPM)


def test_ie_and_zoh_against_fine_step_reference():
    st = NanopositioningStage(-5.4, -1.2, 1.0, 1.031e7, 1.0)
    h = 0.1
    t = h * np.arange(21)
    w = np.sin(t)  # held over each step: w[k+1] on (t_k, t_k+1]
    zoh = st.simulate(t, w, [0.01, 0.0], method="zoh")
    ie = st.simulate(t, w, [0.01, 0.0], method="implicit_euler")
    # fine implicit-Euler reference with the same held forcing
    m = 1000
    phi, gam = st.discretize(h / m, "implicit_euler")
    x = np.array([0.01, 0.0])
    fine = [x.copy()]
    for k in range(20):
        for _ in range(m):
            x = phi @ x + gam * w[k + 1]
        fine.append(x.copy())
    fine = np.array(fine).T
    err_zoh = np.abs(zoh - fine).max()
    err_ie = np.abs(ie - fine).max()
    assert err_zoh < 1e-3 * np.abs(fine).max()  # O(h/m) of the reference
    assert err_ie > 20 * err_zoh  # first order in h


def test_stage_forcing_and_bad_input():
    st = NanopositioningStage(-5.4, -1.2, 2.0, 4.0, 0.5)
    assert st.forcing(8.0, 0.25) == pytest.approx(2.0 / 4.0 * 8.0 - 2.0 * 0.5 + 0.25)
    with pytest.raises(hk.ParameterError, match="b must be > 0"):
        RodActuator(a=-1.0, b=0.0)
    with pytest.raises(hk.ParameterError, match="square"):
        LinearActuator(np.zeros((2, 3)), np.zeros(2), np.zeros(2))
    with pytest.raises(hk.ParameterError, match="discretization"):
        RodActuator(-1.0, 1.0).discretize(0.1, "euler")
    with pytest.raises(hk.ParameterError, match="h must be > 0"):
        RodActuator(-1.0, 1.0).discretize(0.0)


@pytest.mark.parametrize(
    "name",
    [
        "hemkit.plants.linear",
        "hemkit.plants.stage",
        "hemkit.controllers.sliding_mode",
        "hemkit.controllers.feasibility",
    ],
)
def test_docstring_examples(name):
    import doctest
    import importlib

    mod = importlib.import_module(name)
    res = doctest.testmod(mod, extraglobs={"np": np}, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0 and res.failed == 0


def test_stage_discretizes_itself_with_the_prediction_filter():
    """One stage class (issue 21): the adaptive loop's filter-augmented steps, written out by hand."""
    from scipy.linalg import expm

    from hemkit.plants import AdaptiveStage, stage_zoh_matrices

    st = NanopositioningStage(-5.4, -1.2, 2.0, 4.0, 0.5)
    h, lam = 0.05, 0.3
    f = np.array([[0.0, 1.0, 0.0], [-5.4, -1.2, 0.0], [-5.4, -0.9, -0.3]])
    g = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    phi, gam = st.discretize(h, "explicit_euler", filter_pole=lam)
    np.testing.assert_allclose(phi, np.eye(3) + h * f, rtol=1e-15, atol=0)  # -1.2 + 0.3 != -0.9 exactly
    np.testing.assert_array_equal(gam, h * g)
    phi, gam = st.discretize(h, "implicit_euler", filter_pole=lam)
    m = np.linalg.inv(np.eye(3) - h * f)
    np.testing.assert_allclose(phi, m, rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(gam, h * m @ g, rtol=1e-14, atol=1e-16)
    big = expm(np.block([[f, g], [np.zeros((2, 5))]]) * h)
    phi, gam = st.discretize(h, "zoh", filter_pole=lam)
    np.testing.assert_allclose(phi, big[:3, :3], rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(gam, big[:3, 3:], rtol=1e-14, atol=1e-16)
    # without the filter: the plain stage, and the Chapter 5 constructor builds the same class
    ad, bd = stage_zoh_matrices(AdaptiveStage(-5.4, -1.2, 2.0, 4.0, 0.5), h)
    p2, g2 = st.discretize(h, "zoh")
    np.testing.assert_array_equal(ad, p2)
    np.testing.assert_array_equal(bd[:, 0], g2)
    assert isinstance(AdaptiveStage(-5.4, -1.2), NanopositioningStage)
    with pytest.raises(hk.ParameterError, match="filter_pole"):
        st.discretize(h, "zoh", filter_pole=-1.0)
    with pytest.raises(hk.ParameterError, match="remanence_polarization"):
        AdaptiveStage(-5.4, -1.2, remanence_polarization=0.0)
