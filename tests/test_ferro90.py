import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import hemkit as hk

from . import naive
from .tolerances import FRACTION_ROUNDING, KERNEL_VS_NAIVE, STEP_VS_SIMULATE

SMALL = hk.GridParams(8, 8)


@pytest.fixture(scope="module")
def material(preset90):
    return preset90.material


def model(preset, rates="activation", method="implicit_euler", dt=None, grid=SMALL):
    return hk.Ferroelectric90(preset.material, preset.densities, grid, rates=rates, method=method, dt=dt)


def drive(n=40, dt=2e-3):
    t = dt * np.arange(n)
    return t, 2e6 * np.sin(2 * np.pi * 8 * t)


@pytest.mark.parametrize("rates", ["activation", "athermal"])
@pytest.mark.parametrize("method", ["implicit_euler", "bdf2"])
def test_reduced_2x2_kernel_matches_full_three_state_system(preset90, rates, method):
    m = model(preset90, rates, method)
    t, u = drive()
    t[25:] += 1e-3  # one longer step: variable-step BDF2
    x0 = m.initial_state("depoled").fractions
    sd, st_, (xp, xm) = naive.simulate_90(m, t, u, x0, rates, method)
    resp = m.simulate(t, u, initial_state="depoled")
    assert_allclose(resp.integrals[0], sd, **KERNEL_VS_NAIVE)
    assert_allclose(resp.integrals[1], st_, **KERNEL_VS_NAIVE)
    assert_allclose(resp.final_state.fractions[0], xp, **KERNEL_VS_NAIVE)
    assert_allclose(resp.final_state.fractions[1], xm, **KERNEL_VS_NAIVE)


def test_outputs_follow_eqs_2_26_and_2_27(preset90, material):
    m = model(preset90)
    t, u = drive()
    r = m.simulate(t, u)
    q = material.piezoelectric_constant * material.prestress + material.remanence_polarization
    assert_allclose(r.polarization, material.susceptibility * u + q * r.integrals[0], rtol=1e-14)
    eps = (
        material.elastic_compliance * material.prestress
        + material.remanence_strain_90
        + material.piezoelectric_constant * u * r.integrals[0]
        + material.remanence_strain_delta * r.integrals[1]
    )
    assert_allclose(r.strain, eps, rtol=1e-14)


@pytest.mark.parametrize("method", ["implicit_euler", "bdf2"])
def test_step_and_simulate_agree(preset90, method):
    dt = 2e-3
    m = model(preset90, method=method, dt=dt)
    t, u = drive(30, dt)
    resp = m.simulate(t, u, initial_state="ninety")
    state = m.initial_state("ninety")
    ys = [resp.outputs[:, 0]]
    for v in u[1:]:
        y, state = m.step(v, state)
        ys.append(y)
    assert_allclose(np.array(ys).T, resp.outputs, **STEP_VS_SIMULATE)


def test_saturated_strain_reaches_the_published_bound(preset90):
    # Full positive poling at E_max = 2 MV/m: eps = s_E sigma0 + eps90 + d E_max + eps_Delta
    # = 1.0125e-3 (seed eq. 4.16); the published 80x80 grid carries mass 0.99992.
    m = model(preset90, grid=preset90.grid)
    t = np.array([0.0, 1e-3])
    eps = m.simulate(t, [2e6, 2e6], "poled").strain[0]
    mass = m.grid.density_integral
    mat = preset90.material
    expected = (
        mat.elastic_compliance * mat.prestress
        + mat.remanence_strain_90
        + (mat.piezoelectric_constant * 2e6 + mat.remanence_strain_delta) * mass
    )
    assert eps == pytest.approx(expected, rel=1e-12)
    assert eps == pytest.approx(1.0125e-3, rel=1e-4)


def test_ninety_state_has_no_polarization(preset90):
    m = model(preset90)
    r = m.simulate([0.0, 1e-3], [0.0, 0.0], "ninety")
    assert r.polarization[0] == 0.0
    assert r.strain[0] == pytest.approx(
        preset90.material.elastic_compliance * preset90.material.prestress
        + preset90.material.remanence_strain_90
    )


@settings(deadline=None, max_examples=40)
@given(
    st.sampled_from(["activation", "athermal"]),
    st.lists(st.tuples(st.floats(-5e6, 5e6), st.floats(1e-6, 1.0)), min_size=1, max_size=10),
    st.sampled_from(["poled", "depoled", "ninety", "poled_negative"]),
)
def test_fractions_stay_in_the_simplex(preset90, rates, seq, init):
    m = model(preset90, rates)
    t = np.concatenate([[0.0], np.cumsum([h for _, h in seq])])
    u = np.concatenate([[0.0], [v for v, _ in seq]])
    x = m.simulate(t, u, init).final_state.fractions
    tol = FRACTION_ROUNDING
    assert (x >= -tol).all() and (x <= 1 + tol).all()
    assert (x.sum(axis=0) <= 1 + tol).all()


# ----------------------------------------------------- seed Remark 6 (strain monotone on E >= 0)
LEVELS = np.linspace(0.0, 2e6, 257)


def _strain_ahead(m, state, dt):
    return m.step_outputs(LEVELS, state, dt)[1]


def test_remark6_holds_for_unipolar_drive_from_the_poled_state(preset90):
    """Shipped PZT parameters, published 40x40-equivalent resolution, realistic unipolar inputs."""
    m = model(preset90, grid=hk.GridParams(40, 40))
    dt = 1e-3
    t = dt * np.arange(400)
    for amp, bias, freq in [(1e6, 1e6, 2.0), (5e5, 1e6, 10.0), (3e5, 3e5, 5.0)]:
        u = bias + amp * np.sin(2 * np.pi * freq * t)
        state = m.initial_state("poled")
        for k in range(0, t.size - 1, 50):
            state = m.simulate(t[k : k + 51], u[k : k + 51], initial_state=state).final_state
            assert (np.diff(_strain_ahead(m, state, dt)) >= 0).all()


def test_remark6_fails_where_the_net_polarization_is_not_positive(preset90):
    """Where it fails, precisely: d * int(x+ - x-) < 0 dominates one step ahead.

    From the depoled state the strain one step ahead (dt = 1 ms) decreases with E on
    [0, ~0.9 MV/m]; after a negative half cycle it decreases on all of [0, 2 MV/m],
    because one step can switch only ~dt/tau of the dipoles.
    """
    m = model(preset90, grid=hk.GridParams(40, 40))
    dt = 1e-3
    dep = np.diff(_strain_ahead(m, m.initial_state("depoled"), dt))
    bad = LEVELS[1:][dep < 0]
    assert bad.size > 0 and bad.min() < 1e5 and 8e5 < bad.max() < 1e6
    t = dt * np.arange(501)
    neg = m.simulate(t, -2e6 * np.sin(np.pi * t / t[-1]), "poled").final_state
    assert (np.diff(_strain_ahead(m, neg, dt)) < 0).all()


def test_model_constructor_signatures_list_every_option_with_the_class_default():
    # the signatures as written out by hand before HysteresisModel.__init__ held the shared ones
    import inspect

    shared = [("method", "implicit_euler"), ("dt", None), ("table", None), ("interleave", 1),
              ("input_set", None)]  # fmt: skip
    expected = {
        hk.Ferroelectric180: [("rates", "thermal"), *shared],
        hk.Ferroelectric90: [("rates", "activation"), *shared, ("strain", "macroscopic")],
        hk.ShapeMemoryAlloy: [("rates", "thermal"), *shared],
    }
    for cls, keywords in expected.items():
        params = list(inspect.signature(cls).parameters.values())
        assert [(p.name, p.default) for p in params[:3]] == [
            ("material", inspect.Parameter.empty), ("densities", None), ("grid", None)]  # fmt: skip
        assert [(p.name, p.default) for p in params[3:]] == keywords, cls.__name__
        assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in params[3:])
        assert params[0].annotation == cls.material_type.__name__
    p90 = hk.load_preset("pzt_90deg_smith2005")
    grid = hk.GridParams(4, 4)
    m = hk.Ferroelectric90(p90.material, p90.densities, grid, strain="macroscopic")
    assert m.rates == "activation" and m.strain_output == "macroscopic"
    with pytest.raises(TypeError, match="unexpected keyword argument 'strain'"):
        hk.Ferroelectric180(hk.load_preset("pzt_180deg_smith2005").material, strain="macroscopic")
    with pytest.raises(TypeError, match="unexpected keyword argument 'strains'"):
        hk.Ferroelectric90(p90.material, p90.densities, grid, strains="macroscopic")
