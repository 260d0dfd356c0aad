import dataclasses
import math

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
def preset():
    return hk.load_preset("sma_niti_illustrative")


def model(preset, rates="thermal", grid=SMALL, **kw):
    return hk.ShapeMemoryAlloy(preset.material, preset.densities, grid, rates=rates, **kw)


def thermal_cycle(n=40, sigma=2e8):
    t = 0.5 * np.arange(n)
    temp = 340 + 60 * np.cos(2 * np.pi * t / t[-1])
    return t, np.vstack([np.full(n, sigma) + 2e7 * np.sin(t), temp])


def mixed_state(m, rng):
    """A state holding all four phases in every cell (fractions sum to < 1)."""
    x = rng.dirichlet([1.0, 1.0, 1.0, 1.0], size=m.grid.shape).transpose(2, 0, 1)[:3]
    return m.initial_state(np.ascontiguousarray(x))


@pytest.mark.parametrize("rates", ["thermal", "athermal"])
def test_kernel_matches_full_four_phase_system(preset, rates):
    m = model(preset, rates)
    t, u = thermal_cycle()
    t[20:] += 0.3  # a longer step
    u[0, 25:] *= -1  # compression too: M+ -> M- and Mt -> M-
    x0 = mixed_state(m, np.random.default_rng(4))
    ref = naive.simulate_sma(m, t, u[0], u[1], x0.fractions, rates)
    r = m.simulate(t, u, x0)
    for c in range(3):
        assert_allclose(r.integrals[c], ref[c], **KERNEL_VS_NAIVE)
    assert np.ptp(r.integrals[2]) > 0.1  # the twinned phase took part


@pytest.mark.parametrize("rates", ["thermal", "athermal"])
def test_kernel_matches_four_phase_system_with_asymmetry(preset, rates):
    mat = dataclasses.replace(preset.material, compression_strain_ratio=0.7)
    m = hk.ShapeMemoryAlloy(mat, preset.densities, SMALL, rates=rates)
    t, u = thermal_cycle()
    u[0, 15:] *= -1.5  # into compression: A -> M-, M+ -> M-, Mt -> M-
    x0 = mixed_state(m, np.random.default_rng(5))
    ref = naive.simulate_sma(m, t, u[0], u[1], x0.fractions, rates)
    r = m.simulate(t, u, x0)
    for c in range(3):
        assert_allclose(r.integrals[c], ref[c], **KERNEL_VS_NAIVE)
    assert r.integrals[1].max() > 0.5  # M- took part
    strain = (u[0] / mat.austenite_modulus * (m.grid.weights.sum() - r.integrals.sum(axis=0))
              + u[0] / mat.martensite_modulus * r.integrals.sum(axis=0)
              + mat.transformation_strain * (r.integrals[0] - 0.7 * r.integrals[1]))  # fmt: skip
    assert_allclose(r.strain, strain, rtol=1e-12, atol=1e-15)


def test_single_cell_step_against_hand_derived_closed_forms():
    """sma_update with one channel open at a time (implicit Euler by hand), then all eight
    rates against the 4-phase generator solved by LU (numpy), an independent linear solve."""
    from hemkit._kernels.sma import sma_update

    h, xp, xm, xt = 0.1, 0.2, 0.3, 0.15
    xa = 1 - xp - xm - xt
    z = (0.0,) * 8

    def only(idx, rate):
        p = list(z)
        p[idx] = rate
        return sma_update(*p, h, xp, xm, xt)

    r = 3.0
    # Mt -> A only: xt' = -r xt -> xt / (1 + h r)
    assert_allclose(only(6, r), (xp, xm, xt / (1 + h * r)), rtol=1e-15)
    # A -> Mt only: x_A' = -r x_A -> x_A / (1 + h r), the rest joins Mt
    assert_allclose(only(7, r), (xp, xm, xt + h * r * xa / (1 + h * r)), rtol=1e-15)
    # detwinning/reorientation to M+ only (p_{-+}): x- and xt decay as 1/(1 + h r) into M+
    d = 1 / (1 + h * r)
    assert_allclose(only(5, r), (xp + (xm + xt) * (1 - d), xm * d, xt * d), rtol=1e-14)
    # ... and to M- (p_{+-})
    assert_allclose(only(4, r), (xp * d, xm + (xp + xt) * (1 - d), xt * d), rtol=1e-14)
    rates = {"+A": 2.0, "A+": 3.0, "-A": 5.0, "A-": 0.7, "+-": 1.1, "-+": 0.4, "tA": 1.9, "At": 2.3}
    order = ("+A", "A+", "-A", "A-", "+-", "-+", "tA", "At")
    exact = np.linalg.solve(np.eye(4) - h * naive.generator_sma(rates), [xp, xm, xt, xa])
    ours = sma_update(*(rates[k] for k in order), h, xp, xm, xt)
    assert_allclose(ours, exact[:3], rtol=1e-13)
    assert min(ours) > 0 and sum(ours) < 1


def test_algorithm_3_as_printed_is_wrong(preset):
    """Printed: a22 = 1 + dt (p-A + pA-) dt, C22 := C12 slot reused, X+ = C11 X+ + C13 X- + C13.
    One step from a mixed state, compared with the 3-phase generator (errata E12-E14)."""
    mat = preset.material
    r = naive.rates_sma("thermal", 1e8, 400.0, 7e7, mat)  # heating: M+ and M- convert at 1/tau
    assert r["+A"] == r["-A"] == 1 / mat.relaxation_time
    h, xp, xm = 0.05, 0.3, 0.4
    q = np.array([[-r["+A"], 0, r["A+"]], [0, -r["-A"], r["A-"]], [r["+A"], r["-A"], -(r["A+"] + r["A-"])]])
    exact = np.linalg.solve(np.eye(3) - h * q, [xp, xm, 1 - xp - xm])
    from hemkit._kernels.sma import sma_update

    ours = sma_update(r["+A"], r["A+"], r["-A"], r["A-"], 0.0, 0.0, 0.0, 0.0, h, xp, xm, 0.0)
    assert_allclose(ours[:2], exact[:2], rtol=1e-13)
    assert ours[2] == 0.0
    a11, a12, a13 = 1 + h * (r["+A"] + r["A+"]), r["A+"] * h, r["A+"] * h
    a21, a22, a23 = r["A-"] * h, 1 + h * (r["-A"] + r["A-"]) * h, r["A-"] * h  # line 5: dt twice
    det = a11 * a22 - a12 * a21
    c21, c23 = -a21 / det, (a11 * a23 - a13 * a21) / det
    printed_xm = c21 * xp + c23 * xm + c23  # (3.25): C23 where C22 belongs
    assert abs(printed_xm - exact[1]) > 0.05


def test_step_and_simulate_agree(preset):
    m = model(preset, dt=0.5)
    t, u = thermal_cycle(30)
    r = m.simulate(t, u, "austenite")
    state = m.initial_state("austenite")
    ys = [r.strain[0]]
    for k in range(1, t.size):
        y, state = m.step(u[:, k], state)
        ys.append(y)
    assert_allclose(ys, r.strain, **STEP_VS_SIMULATE)


def test_rate_table_equals_direct_at_tabulated_inputs(preset):
    inputs = hk.SmaInputParams(273.0, 400.0, 128, (1e8, 2e8, 3e8, 4e8))
    tab = model(preset, table="rates", input_set=inputs)
    direct = model(preset)
    rng = np.random.default_rng(2)
    n = 50
    t = np.cumsum(rng.uniform(0.1, 1.0, n))
    temps = np.linspace(273.0, 400.0, 128)[rng.integers(0, 128, n)]
    stress = np.array([1e8, 2e8, 3e8, 4e8])[rng.integers(0, 4, n)]
    u_exact = np.vstack([stress, temps])
    jitter = np.vstack([rng.uniform(-4e7, 4e7, n), rng.uniform(-0.45, 0.45, n) * 127 / 127])
    got = tab.simulate(t, u_exact + jitter, "martensite_plus")
    ref = direct.simulate(t, u_exact, "martensite_plus")
    assert_allclose(got.quantized_inputs, u_exact)
    assert got.n_clamped == 0
    assert_allclose(got.integrals, ref.integrals, rtol=1e-13, atol=1e-15)
    assert tab.rate_table_bytes == 8 * 4 * 128 * 64 * 8


def test_rate_table_clamps_and_warns(preset):
    inputs = hk.SmaInputParams(300.0, 350.0, 11, (2e8,))
    m = model(preset, table="rates", input_set=inputs)
    t = np.arange(5.0)
    u = np.vstack([[2e8, 2e8, 2.5e8, 2e8, 2e8], [320, 290, 320, 360, 330]])
    with pytest.warns(hk.HemkitWarning, match="3 input sample"):
        r = m.simulate(t, u)
    assert r.n_clamped == 3
    assert_allclose(r.quantized_inputs[1], [320, 300, 320, 350, 330])


@settings(deadline=None, max_examples=30)
@given(
    st.lists(
        st.tuples(st.floats(-5e8, 5e8), st.floats(200.0, 500.0), st.floats(1e-4, 10.0)),
        min_size=1,
        max_size=10,
    ),
    st.sampled_from(["austenite", "martensite_plus", "martensite_twinned"]),
    st.sampled_from(["thermal", "athermal"]),
)
def test_fractions_in_unit_interval_and_conserved(preset, seq, init, rates):
    m = model(preset, rates)
    t = np.concatenate([[0.0], np.cumsum([h for *_, h in seq])])
    u = np.vstack(
        [np.concatenate([[0.0], [s for s, *_ in seq]]), np.concatenate([[300.0], [T for _, T, _ in seq]])]
    )
    x = m.simulate(t, u, init).final_state.fractions
    tol = FRACTION_ROUNDING
    assert (x >= -tol).all() and (x <= 1 + tol).all() and (x.sum(axis=0) <= 1 + tol).all()


def test_heating_recovers_the_austenite_strain(preset):
    m = model(preset, grid=hk.GridParams(16, 16))
    for sigma in (1e8, 2e8, 4e8):
        t = np.linspace(0, 50, 101)
        u = np.vstack([np.full(t.size, sigma), np.linspace(293, 460, t.size)])
        r = m.simulate(t, u, "martensite_plus")
        xa = 1 - r.final_state.fractions.sum(axis=0)
        assert xa.min() > 1 - 1e-9
        assert r.strain[-1] == pytest.approx(
            sigma / preset.material.austenite_modulus * m.grid.density_integral, rel=1e-8
        )
        assert r.strain[0] > 0.045  # started as oriented martensite


def test_cold_tension_gives_m_plus_and_compression_m_minus(preset):
    m = model(preset, grid=hk.GridParams(16, 16))
    t = np.linspace(0, 20, 41)
    for sigma, comp in ((3e8, 0), (-3e8, 1)):
        u = np.vstack([np.full(t.size, sigma), np.linspace(400, 280, t.size)])
        x = m.simulate(t, u, "austenite").final_state.fractions
        w = m.grid.weights
        assert (w * x[comp]).sum() > 0.99 * w.sum()
    # eps(+sigma) = -eps(-sigma) by the symmetry of the model
    up = m.simulate(t, np.vstack([np.full(t.size, 2e8), np.linspace(400, 280, t.size)]))
    down = m.simulate(t, np.vstack([np.full(t.size, -2e8), np.linspace(400, 280, t.size)]))
    assert_allclose(up.strain, -down.strain, rtol=1e-12, atol=1e-15)


def _ahead(m, state, sigma, dt, temps):
    return m.step_outputs(np.vstack([np.full(temps.size, sigma), temps]), state, dt)[0]


def sharp(preset):
    """The preset with the sharp variant choice (orientation_stress = 0)."""
    return dataclasses.replace(preset.material, orientation_stress=0.0)


def test_strain_nonincreasing_in_temperature_under_tension(preset):
    """What the temperature inverse needs, from states reached by thermal cycling under load,
    on T >= monotone_temperature_min(stress) (0 K from 100 MPa up: no layer has sigma + sigma_I
    < 0 on this grid; so the whole tabulated range 273-420 K), for the sharp variant choice."""
    m = hk.ShapeMemoryAlloy(sharp(preset), preset.densities, hk.GridParams(16, 16))
    dt = 0.5
    for sigma in (1e8, 2e8, 3e8):
        temps = np.linspace(max(273.0, m.monotone_temperature_min(sigma)), 420.0, 200)
        t = dt * np.arange(121)
        temp = 350 + 60 * np.cos(2 * np.pi * t / 30.0)
        u = np.vstack([np.full(t.size, sigma), temp])
        for init in ("austenite", "martensite_plus"):
            state = m.initial_state(init)
            for k in range(0, t.size - 1, 10):
                state = m.simulate(t[k : k + 11], u[:, k : k + 11], initial_state=state).final_state
                assert (np.diff(_ahead(m, state, sigma, dt, temps)) <= 1e-15).all()


def test_strain_can_increase_with_temperature_below_the_bound(preset):
    """Where monotonicity fails: below the bound, layers with sigma + sigma_I < 0 form M- (10 MPa);
    from states holding M- (left by compression), heating under tension reverts M- first."""
    m = hk.ShapeMemoryAlloy(sharp(preset), preset.densities, hk.GridParams(16, 16))
    assert m.monotone_temperature_min(1e8) == 0.0  # no layer has sigma + sigma_I < 0
    bound = m.monotone_temperature_min(1e7)
    assert 300.0 < bound < 330.0

    # one step from austenite: some layer forms M- below the bound, none above it
    def m_minus(temp):
        u = np.vstack([[1e7, 1e7], [temp, temp]])
        return m.simulate([0.0, 0.5], u, "austenite").integrals[1, 1]

    assert m_minus(bound - 30.0) > 1e-4
    assert m_minus(bound + 0.5) < 1e-12
    temps = np.linspace(273.0, 400.0, 100)
    d = np.diff(_ahead(m, m.initial_state("martensite_minus"), 1e8, 0.5, temps))
    assert (d > 1e-6).any()
    # twinned martensite carries no transformation strain: from it heating reverts Mt (down by
    # the compliance change); the only rise is the thermally activated detwinning of layers just
    # below rho sigma_R, whose rate grows with T through gamma = V / (k_B T): ~1e-7 per level
    y = _ahead(m, m.initial_state("martensite_twinned"), 1e8, 0.5, temps)
    assert 0 < np.diff(y).max() < 1e-6
    mat = preset.material
    assert y[0] - y[-1] > 0.5 * 1e8 * (1 / mat.martensite_modulus - 1 / mat.austenite_modulus)


def test_partial_orientation_leaves_twinned_not_m_minus(preset):
    """With sigma_O > 0, cooling under 100 MPa splits nucleation into M+ (share 2 Phi - 1) and
    twinned martensite (the rest), no M-; heating then contracts monotonically."""
    m = model(preset, grid=hk.GridParams(16, 16))
    t = 0.5 * np.arange(241)
    temp = np.concatenate([np.linspace(400, 260, 121), np.linspace(260, 400, 121)[1:]])
    r = m.simulate(t, np.vstack([np.full(t.size, 1e8), temp]), "austenite")
    mass = m.grid.density_integral
    assert r.integrals[1, 120] < 1e-12 * mass
    # twinned share 2 (1 - Phi(100/70)) = 0.153 of the nucleating martensite; the layers with
    # rho sigma_R below 100 MPa + sigma_I detwin part of it to M+
    x_twin = r.integrals[2, 120] / mass
    assert 0.05 < x_twin < 2 * (1 - 0.5 * math.erfc(-1e8 / (math.sqrt(2) * 7e7)))
    assert np.diff(r.strain[120:]).max() <= 1e-12
    assert r.strain[120] - r.strain[-1] > 0.04


def test_bad_inputs(preset):
    m = model(preset)
    t = np.arange(3.0)
    with pytest.raises(hk.ParameterError, match=r"temperature must be > 0 K; inputs\[1, 2\]"):
        m.simulate(t, [[1e8] * 3, [300, 300, 0.0]])
    with pytest.raises(hk.ParameterError, match=r"shape \(2, n_times\)"):
        m.simulate(t, [1e8, 1e8, 1e8])
    with pytest.raises(hk.ParameterError):
        m.simulate(t, [[1e8] * 3, [300.0, 300.0]])
    with pytest.raises(hk.ParameterError, match=r"inputs\[0, 1\]"):
        m.simulate(t, [[1e8, np.nan, 1e8], [300.0] * 3])
    with pytest.raises(hk.ParameterError, match="'thermal', 'athermal'"):
        model(preset, rates="activation")
    with pytest.raises(hk.ParameterError, match="SmaInputParams"):
        model(preset, table="rates")
    with pytest.raises(hk.ParameterError, match="uniformly spaced"):
        hk.SmaInputParams(273.0, 400.0, 10, (1e8, 2e8, 4e8))
    with pytest.raises(hk.ParameterError, match="temperature_min must be > 0"):
        hk.SmaInputParams(0.0, 400.0, 10)
    with pytest.raises(hk.ParameterError, match="transformation_strain must be > 0"):
        hk.SmaMaterial(35e9, 25e9, 0.0, 293, 7e6, 5e-23, 0.01)
