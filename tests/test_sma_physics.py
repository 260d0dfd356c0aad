"""Physics of the SMA model: phase diagram, hysteresis, pseudoelasticity, shape memory.

The references here are derived by hand from the energy wells of docs/sma-model.md (not
from tests/naive.py, which re-implements the kernel's formulas): single-layer switching
stresses in closed form, the Clausius-Clapeyron slope of the transformation lines and the
thermal hysteresis 2 sigma_R / s of the stress-free transformation.
"""

import dataclasses
import math

import numpy as np
import pytest

import hemkit as hk

GRID = hk.GridParams(16, 16)


@pytest.fixture(scope="module")
def preset():
    return hk.load_preset("sma_niti_illustrative")


@pytest.fixture(scope="module")
def sma(preset):
    return hk.ShapeMemoryAlloy.from_preset(preset, grid=GRID)


def run(m, temps, stresses, init, dt=0.5):
    """Simulate with dt >> tau (quasi-static) through temperature and stress samples."""
    temps = np.broadcast_to(np.asarray(temps, float), np.shape(stresses) or np.shape(temps))
    stresses = np.broadcast_to(np.asarray(stresses, float), temps.shape)
    t = dt * np.arange(temps.size)
    return m.simulate(t, np.vstack([stresses, temps]), init)


def martensite(m, resp):
    return resp.integrals.sum(axis=0) / m.grid.weights.sum()  # the mass the (renormalized) weights carry


def crossing(x, y, level):
    """First x where y crosses ``level`` (linear interpolation)."""
    above = y >= level
    i = int(np.argmax(above != above[0]))
    assert i > 0, "no crossing"
    return x[i - 1] + (level - y[i - 1]) * (x[i] - x[i - 1]) / (y[i] - y[i - 1])


# ---------------------------------------------------------------- single layer, by hand
def single_layer(preset, **material):
    mat = dataclasses.replace(preset.material, **material)
    grid = hk.Grid.from_nodes([1.0e8], [1.0], [0.0], [1.0])  # sigma_R = 100 MPa, sigma_I = 0
    return hk.ShapeMemoryAlloy(mat, None, grid, rates="athermal")


def first_switch(m, temp, stresses, init, component, threshold=0.5):
    r = run(m, temp, stresses, init, dt=1.0)  # dt = 100 tau: a switching layer completes
    x = r.integrals[component]
    up = x > threshold if x[0] < threshold else x < threshold
    return stresses[int(np.argmax(up))]


def test_single_layer_switching_stresses_match_hand_computed_values(preset):
    """A -> M+ and M+ -> A at 340 K, M- -> M+ below M_f, for sigma_R = 100 MPa, sigma_I = 0.

    A -> M+ when eps_T (sigma - s (T - T0)) + q(sigma) > eps_T sigma_R with q = sigma^2/2
    (1/E_M - 1/E_A): c sigma^2 + sigma = sigma_R + s (T - T0), c = (1/E_M - 1/E_A)/(2 eps_T).
    With E_A = 67 GPa, E_M = 26.3 GPa, eps_T = 0.05, s = 6.5 MPa/K, T0 = 315 K at 340 K:
    c = 2.3098e-10 /Pa, right-hand side 262.5 MPa, sigma = 248.26 MPa. M+ -> A when
    c sigma^2 + sigma < s (T - T0) - sigma_R = 62.5 MPa: sigma = 61.62 MPa. Reorientation
    M- -> M+ when 2 eps_T sigma > 2 rho eps_T sigma_R: sigma = rho sigma_R = 120 MPa, the
    same at every temperature where the A route stays closed (M- -> A needs sigma - c sigma^2
    > sigma_R + s (T0 - T), > 327 MPa at 280 K).
    """
    m = single_layer(preset)
    load = np.arange(0.0, 4.0e8, 1e5)
    assert first_switch(m, 340.0, load, "austenite", 0) == pytest.approx(248.26e6, abs=0.15e6)
    unload = load[::-1]
    assert first_switch(m, 340.0, unload, "martensite_plus", 0) == pytest.approx(61.62e6, abs=0.15e6)
    for temp in (200.0, 250.0, 280.0):
        assert first_switch(m, temp, load, "martensite_minus", 0) == pytest.approx(120e6, abs=0.15e6)
    # without the direct channel the reorientation runs through A and rises on cooling
    # (M- -> A at sigma - c sigma^2 = sigma_R + s (T0 - T)): the defect the channel removes
    old = single_layer(preset, reorientation_ratio=math.inf)
    c = (1 / preset.material.martensite_modulus - 1 / preset.material.austenite_modulus) / 0.1
    for temp in (290.0, 300.0):
        rhs = 1e8 + 6.5e6 * (315.0 - temp)
        expected = (1 - math.sqrt(1 - 4 * c * rhs)) / (2 * c)
        got = first_switch(old, temp, load, "martensite_minus", 1)
        assert got == pytest.approx(expected, abs=0.15e6)
        assert got > 120e6


def test_tension_compression_asymmetry_single_layer_by_hand(preset):
    """kappa = 0.7: the M- well at -kappa eps_T with the same latent heat. A -> M- when
    -F_{-A} > F_c, i.e. c sigma^2 + kappa |sigma| > sigma_R + s (T - T0) (c as above), M- -> A
    when c sigma^2 + kappa |sigma| < s (T - T0) - sigma_R; tension is unchanged. At 340 K
    (right-hand sides 262.5 and 62.5 MPa): |sigma| = 337.43 and 86.80 MPa against 248.26 and
    61.62 MPa in tension; the strain of M- is -(kappa eps_T + |sigma|/E_M)."""
    kappa = 0.7
    m = single_layer(preset, compression_strain_ratio=kappa)
    mat = m.material
    c = (1 / mat.martensite_modulus - 1 / mat.austenite_modulus) / (2 * mat.transformation_strain)

    def root(rhs, k):
        return (-k + math.sqrt(k * k + 4 * c * rhs)) / (2 * c)

    load = -np.arange(0.0, 6.0e8, 1e5)
    fwd = first_switch(m, 340.0, load, "austenite", 1)
    assert -fwd == pytest.approx(root(262.5e6, kappa), abs=0.15e6)
    assert root(262.5e6, kappa) == pytest.approx(337.43e6, abs=0.01e6)
    assert root(62.5e6, kappa) == pytest.approx(86.80e6, abs=0.01e6)
    back = first_switch(m, 340.0, load[::-1], "martensite_minus", 1)
    assert -back == pytest.approx(root(62.5e6, kappa), abs=0.15e6)
    r = run(m, 340.0, load, "austenite", dt=1.0)
    oriented = -(kappa * mat.transformation_strain - load[-1] / mat.martensite_modulus)
    assert r.strain[-1] == pytest.approx(oriented, rel=1e-9)
    # tension is untouched by kappa
    assert first_switch(m, 340.0, -load, "austenite", 0) == pytest.approx(248.26e6, abs=0.15e6)
    # Clausius-Clapeyron in compression: d|sigma|/dT = s / (kappa + 2 c |sigma|), steeper than tension
    s360 = -first_switch(m, 360.0, load, "austenite", 1)
    slope = (s360 + fwd) / 20.0
    sig = 0.5 * (s360 - fwd)
    assert slope == pytest.approx(mat.stress_temperature_slope / (kappa + 2 * c * sig), rel=0.02)
    assert slope > mat.stress_temperature_slope / (1 + 2 * c * sig)


def test_clausius_clapeyron_slope_of_the_upper_plateau(sma, preset):
    """d sigma / dT of the A -> M+ line = s / (1 + c sigma) (the q term bends it), at 50 %."""
    load = np.linspace(0.0, 8e8, 801)
    stresses = []
    temps = (350.0, 370.0)
    for temp in temps:
        r = run(sma, temp, load, "austenite")
        stresses.append(crossing(load, martensite(sma, r), 0.5))
    slope = (stresses[1] - stresses[0]) / (temps[1] - temps[0])
    mat = preset.material
    c = (1 / mat.martensite_modulus - 1 / mat.austenite_modulus) / (2 * mat.transformation_strain)
    expected = mat.stress_temperature_slope / (1 + 2 * c * 0.5 * sum(stresses))
    assert slope == pytest.approx(expected, rel=0.03)
    assert 4.5e6 < slope < 6.5e6


def test_thermal_hysteresis_is_two_sigma_r_over_slope(sma, preset):
    """Stress-free: 50 % points of cooling and heating at T0 -/+ sigma_R,median / s."""
    temps = np.concatenate([np.linspace(400.0, 250.0, 601), np.linspace(250.0, 400.0, 601)])
    x = martensite(sma, run(sma, temps, 0.0, "austenite"))
    t_cool = crossing(temps[:601], x[:601], 0.5)
    t_heat = crossing(temps[601:], x[601:], 0.5)
    mat, dens = preset.material, preset.densities
    width = 2 * dens.relative_stress_mean / mat.stress_temperature_slope
    # cooling picks the larger of the two driving forces, which moves its thresholds up by
    # |sigma_I| / s (mean sqrt(2/pi) std_I = 8 MPa, 1.2 K); heating reverts each variant at
    # its own threshold, +-sigma_I / s, which averages out
    shift = math.sqrt(2 / math.pi) * dens.interaction_stress_std / mat.stress_temperature_slope
    assert t_heat - t_cool == pytest.approx(width - shift, abs=0.5)  # 30.8 K - 1.2 K
    assert t_heat - t_cool == pytest.approx(width, abs=2.0)
    assert 0.5 * (t_heat + t_cool) == pytest.approx(mat.reference_temperature + 0.5 * shift, abs=0.5)


def threshold_counts(m, mat, sigma=0.0):
    """Athermal threshold temperatures of every layer at stress ``sigma`` and nucleation shares.

    A layer (sigma_R, sigma_I), s_e = sigma + sigma_I, transforms on cooling below
    T0 - (sigma_R - |s_e| - q/eps_T)/s into M+ (share max(2 w+ - 1, 0), w+ = Phi(s_e/sigma_O)),
    M- (max(1 - 2 w+, 0)) and twinned martensite (the rest); M+ reverts above
    T0 + (sigma_R + s_e + q/eps_T)/s, M- above T0 + (sigma_R - s_e + q/eps_T)/s and the twinned
    phase above T0 + (sigma_R + q/eps_T)/s (no transformation strain: no stress term).
    """
    g = m.grid
    s_e = sigma + g.interaction_nodes[:, None]
    sr = g.coercive_nodes[None, :]
    q = 0.5 * s_e**2 * (1 / mat.martensite_modulus - 1 / mat.austenite_modulus) / mat.transformation_strain
    t0, slope = mat.reference_temperature, mat.stress_temperature_slope
    w_plus = 0.5 * np.vectorize(math.erfc)(-s_e / (math.sqrt(2) * mat.orientation_stress))
    d = 2 * w_plus - 1
    shares = (np.maximum(d, 0), np.maximum(-d, 0), 1 - np.abs(d))
    back = (t0 + (sr + s_e + q) / slope, t0 + (sr - s_e + q) / slope, t0 + (sr + q) / slope)
    return t0 - (sr - np.abs(s_e) - q) / slope, shares, back


def test_stress_free_transformation_temperatures(sma, preset):
    """M_s, M_f, A_s, A_f (1 % / 99 %) against the athermal threshold count on the same grid."""
    temps = np.concatenate([np.linspace(400.0, 250.0, 1501), np.linspace(250.0, 400.0, 1501)])
    x = martensite(sma, run(sma, temps, 0.0, "austenite", dt=0.1))
    t_form, shares, back = threshold_counts(sma, preset.material)
    w = sma.grid.weights / sma.grid.weights.sum()
    tc, th = temps[:1501], temps[1501:]
    count_cool = np.array([(w * (t_form > T)).sum() for T in tc])
    pairs = list(zip(shares, back, strict=True))
    count_heat = np.array([(w * sum(f * (b > T) for f, b in pairs)).sum() for T in th])
    for lev in (0.01, 0.99):
        assert crossing(tc, x[:1501], lev) == pytest.approx(crossing(tc, count_cool, lev), abs=0.5)
        assert crossing(th, x[1501:], 1 - lev) == pytest.approx(crossing(th, count_heat, 1 - lev), abs=0.5)
    m_s = crossing(tc, x[:1501], 0.01)
    a_f = crossing(th, x[1501:], 0.01)
    assert 300 < m_s < 312 and 335 < a_f < 350  # a 70 C wire grade: A_f ~ 340 K


@pytest.mark.parametrize("sigma", [2.5e7, 5e7, 1e8, 2e8, 4e8])
def test_isobaric_heating_only_contracts(sma, preset, sigma):
    """Cool under constant tension, heat back: the strain never rises (within 0.01 %), and the
    oriented strain gained on cooling, eps_T int (2 Phi(s_e/sigma_O) - 1)^+ (the favoured
    variant's share of the nucleating martensite; detwinned further where s_e > rho sigma_R), is
    recovered."""
    temps = np.linspace(470.0, 250.0, 441)  # above A_f at 400 MPa (~430 K)
    cooled = run(sma, temps, sigma, "austenite")
    heated = run(sma, temps[::-1], sigma, cooled.final_state)
    assert np.diff(heated.strain).max() <= 1e-4
    assert heated.strain.max() - heated.strain[0] <= 1e-4
    mat = preset.material
    g = sma.grid
    _, shares, _ = threshold_counts(sma, mat, sigma)
    s_e = sigma + g.interaction_nodes[:, None]
    detwinned = s_e > mat.reorientation_ratio * g.coercive_nodes[None, :]
    oriented = np.where(detwinned, shares[0] + shares[2], shares[0]) - shares[1]
    soft = sigma * (1 / mat.martensite_modulus - 1 / mat.austenite_modulus)
    gained = (g.weights * (mat.transformation_strain * oriented + soft)).sum()
    assert cooled.strain[-1] - cooled.strain[0] == pytest.approx(gained, rel=0.01)
    assert heated.strain[0] - heated.strain[-1] == pytest.approx(gained, rel=0.01)
    assert abs(heated.strain[-1] - sigma / mat.austenite_modulus * g.weights.sum()) < 1e-9


def test_forward_and_reverse_clausius_clapeyron_slopes_agree_with_the_latent_heat(sma, preset):
    """50 % points of isobaric cooling (A -> M+) and heating (M+ -> A) at 150-300 MPa.

    Both lines are T = T0 + (sigma + c sigma^2 -/+ sigma_R)/s with c = (1/E_M - 1/E_A)/(2 eps_T),
    so d sigma/dT = s/(1 + 2 c sigma) on both; s itself is L / (T0 eps_T) with the latent heat
    L = T0 eps_T s of the model (Clausius-Clapeyron: d sigma/dT = Delta S / Delta eps).
    """
    mat = preset.material
    s_latent = sma.latent_heat / (mat.reference_temperature * mat.transformation_strain)
    c = (1 / mat.martensite_modulus - 1 / mat.austenite_modulus) / (2 * mat.transformation_strain)
    stresses = np.array([1.5e8, 2e8, 2.5e8, 3e8])
    temps = np.linspace(420.0, 260.0, 801)
    fwd, rev = [], []
    for sigma in stresses:
        cooled = run(sma, temps, sigma, "austenite", dt=0.2)
        heated = run(sma, temps[::-1], sigma, cooled.final_state, dt=0.2)
        fwd.append(crossing(temps, martensite(sma, cooled), 0.5))
        rev.append(crossing(temps[::-1], martensite(sma, heated), 0.5))
    for line in (fwd, rev):
        slope = np.diff(stresses) / np.diff(line)
        expected = s_latent / (1 + c * (stresses[1:] + stresses[:-1]))
        np.testing.assert_allclose(slope, expected, rtol=0.03)
    # the same stress-free hysteresis width at every stress (parallel lines)
    width = np.array(rev) - np.array(fwd)
    assert np.ptp(width) < 0.5
    assert width.mean() == pytest.approx(2 * preset.densities.relative_stress_mean / s_latent, abs=1.5)


def test_detwinning_stresses_match_the_threshold_count_at_every_temperature(sma, preset):
    """Loading twinned martensite below M_f: a layer detwins (Mt, M- -> M+) where
    sigma + sigma_I > rho sigma_R, whatever T; the strain at each stress is that count."""
    mat = preset.material
    g = sma.grid
    cooled = run(sma, np.linspace(400.0, 240.0, 161), 0.0, "austenite").final_state
    x0 = cooled.fractions
    load = np.linspace(0.0, 2.5e8, 501)
    res = []
    for temp in (240.0, 260.0, 280.0):
        r = run(sma, temp, load, cooled)
        found = [crossing(load, r.strain, e) for e in (0.01, 0.025, 0.04)]
        res.append(found)
    res = np.array(res)
    assert np.ptp(res, axis=0).max() < 2e6  # independent of T
    count = []
    for sigma in load:
        on = (sigma + g.interaction_nodes[:, None]) > mat.reorientation_ratio * g.coercive_nodes[None, :]
        plus = np.where(on, x0.sum(axis=0), x0[0])
        minus = np.where(on, 0.0, x0[1])
        count.append((g.weights * (mat.transformation_strain * (plus - minus))).sum()
                     + sigma / mat.martensite_modulus * g.weights.sum())
    expected = [crossing(load, np.array(count), e) for e in (0.01, 0.025, 0.04)]
    np.testing.assert_allclose(res.mean(axis=0), expected, atol=2e6)
    assert 1.0e8 < res[0, 1] < 1.7e8  # NiTi detwins at ~100-170 MPa (Brinson 1993)


def test_shape_memory_recovery_on_heating_matches_the_reversion_count(sma, preset):
    """Detwinned at 250 K to 600 MPa, unloaded: the residual strain reverts on stress-free
    heating as M+ layers pass T0 + (sigma_R + sigma_I + q/eps_T)/s (1 % / 99 % points)."""
    mat = preset.material
    cooled = run(sma, np.linspace(400.0, 250.0, 151), 0.0, "austenite")
    load = np.concatenate([np.linspace(0.0, 6e8, 201), np.linspace(6e8, 0.0, 201)])
    loaded = run(sma, 250.0, load, cooled.final_state)
    residual = loaded.strain[-1]
    x0 = loaded.final_state.fractions
    # detwinned almost everywhere (the few layers with sigma_I < -rho sigma_R turn back to M-
    # on unloading): ~5 % residual, all of it transformation strain
    assert residual > 0.9 * mat.transformation_strain * sma.grid.weights.sum()
    w = sma.grid.weights
    assert residual == pytest.approx(mat.transformation_strain * (w * (x0[0] - x0[1])).sum(), rel=1e-9)
    temps = np.linspace(250.0, 400.0, 1501)
    heated = run(sma, temps, 0.0, loaded.final_state, dt=0.1)
    _, _, back = threshold_counts(sma, mat)
    count = np.array([(w * (x0[0] * (back[0] > T) - x0[1] * (back[1] > T))).sum() for T in temps])
    count *= mat.transformation_strain
    frac = heated.strain / residual
    for lev in (0.99, 0.01):
        assert crossing(temps, frac, lev) == pytest.approx(crossing(temps, count / residual, lev), abs=0.5)
    assert abs(heated.strain[-1]) < 1e-9


def test_pseudoelastic_loop_closes_above_a_f(sma):
    load = np.concatenate([np.linspace(0.0, 8e8, 401), np.linspace(8e8, 0.0, 401)])
    for temp in (355.0, 375.0):
        r = run(sma, temp, load, "austenite")
        assert r.strain.max() > 0.05  # transformed
        assert abs(r.strain[-1]) < 1e-12  # no residual strain
        area = -np.trapezoid(r.strain, load)  # loop area [J/m^3], > 0 for a clockwise loop
        assert area > 1e6


def test_shape_memory_effect_below_m_f(sma):
    """Cool stress-free, load to 200 MPa and unload below M_f: >= 3 % residual; heat: recovered."""
    cooled = run(sma, np.linspace(400.0, 250.0, 151), 0.0, "austenite")
    assert martensite(sma, cooled)[-1] > 0.999
    assert abs(cooled.strain[-1]) < 5e-3  # self-accommodated: no macroscopic strain
    load = np.concatenate([np.linspace(0.0, 2e8, 101), np.linspace(2e8, 0.0, 101)])
    loaded = run(sma, 250.0, load, cooled.final_state)
    assert loaded.strain[-1] >= 0.03
    heated = run(sma, np.linspace(250.0, 400.0, 151), 0.0, loaded.final_state)
    assert abs(heated.strain[-1]) < 1e-9
    assert martensite(sma, heated)[-1] < 1e-9


def test_reorientation_stress_does_not_rise_on_cooling(sma):
    """Detwinning stress (half of the transformation strain gained) within 5 MPa at 240-280 K."""
    cooled = run(sma, np.linspace(400.0, 240.0, 161), 0.0, "austenite").final_state
    load = np.linspace(0.0, 3e8, 301)
    found = []
    for temp in (240.0, 260.0, 280.0):
        r = run(sma, temp, load, cooled)
        found.append(crossing(load, r.strain, 0.5 * (r.strain.max() + r.strain[0])))
    assert np.ptp(found) < 5e6
    assert 1.0e8 < np.mean(found) < 1.8e8  # NiTi detwins at ~100-170 MPa


def test_partial_orientation_at_low_stress(sma):
    """Cooling under 50 MPa gives 2-3 % strain (stress-dependent variant choice), ~5 % at 200."""
    temps = np.linspace(400.0, 260.0, 141)
    gained = []
    for sigma in (5e7, 2e8):
        r = run(sma, temps, sigma, "austenite")
        gained.append(r.strain[-1] - r.strain[0])
    assert 0.02 < gained[0] < 0.03
    assert gained[1] > 0.045


def test_latent_heat_and_entropy_jump(sma, preset):
    mat = preset.material
    assert sma.entropy_jump == pytest.approx(mat.transformation_strain * mat.stress_temperature_slope)
    assert sma.latent_heat == pytest.approx(mat.reference_temperature * sma.entropy_jump)
    per_gram = sma.latent_heat / 6450.0 / 1e3  # NiTi density 6450 kg/m^3
    assert 12.0 < per_gram < 25.0  # 15.9 J/g; measured NiTi 15-25 J/g


# ------------------------------------------------------------------ temperature as state
def thermal(sma, **kw):
    params = {"convection_rate": 0.15, "joule_coefficient": 60.0, "ambient_temperature": 295.0, **kw}
    return hk.ThermalShapeMemoryAlloy(sma, hk.SmaThermalParams(**params))


def test_heat_balance_steady_state_and_time_constant(sma):
    """Austenite at zero stress (no transformation): T -> T_inf + gamma u^2 / h with rate h."""
    th = thermal(sma, ambient_temperature=380.0)
    t = np.linspace(0.0, 40.0, 40001)  # dt = 1 ms: the first-order splitting error is ~h dt
    u = np.vstack([np.zeros(t.size), np.full(t.size, 0.3)])
    r = th.simulate(t, u, th.initial_state("austenite", temperature=380.0))
    steady = 380.0 + 60.0 * 0.09 / 0.15  # 416 K
    exact = steady + (380.0 - steady) * np.exp(-0.15 * t)
    np.testing.assert_allclose(r.outputs[1], exact, rtol=0, atol=0.01)
    assert np.abs(r.integrals).max() < 1e-12


def test_latent_heat_raises_the_temperature_by_h_per_transformed_fraction(sma, preset):
    """Adiabatic (h -> 0, no current) stress-induced transformation: Delta T = H Delta x_M."""
    th = thermal(sma, convection_rate=1e-12, ambient_temperature=360.0)
    mat = preset.material
    expected_rise = mat.reference_temperature * mat.transformation_strain * mat.stress_temperature_slope
    assert th.latent_heat_rise == pytest.approx(expected_rise / (6450.0 * 837.0))  # 18.96 K
    load = np.linspace(0.0, 8e8, 801)
    u = np.vstack([load, np.zeros(load.size)])
    r = th.simulate(0.5 * np.arange(load.size), u, th.initial_state("austenite", temperature=360.0))
    # the martensite fraction: the integrals over the mass the weights carry (1 for the presets'
    # renormalized density; density_integral is the raw quadrature mass before renormalizing)
    x_m = r.integrals.sum(axis=0) / sma.grid.weights.sum()
    np.testing.assert_allclose(r.outputs[1] - 360.0, th.latent_heat_rise * x_m, rtol=1e-6, atol=1e-9)
    # self-heating raises the adiabatic plateau above the isothermal one (Clausius-Clapeyron)
    iso = run(sma, 360.0, load, "austenite")
    half_adiabatic = crossing(load, x_m, 0.5)
    half_iso = crossing(load, martensite(sma, iso), 0.5)
    assert half_adiabatic - half_iso > 0.3 * th.latent_heat_rise * 4.5e6


def test_joule_heating_recovers_the_strain_and_cooling_restores_it(sma):
    """Actuation under 150 MPa: current on -> above A_f, strain recovered; off -> re-transforms."""
    th = thermal(sma)
    t = np.linspace(0.0, 120.0, 1201)
    u = np.vstack([np.full(t.size, 1.5e8), np.where(t < 40.0, 0.5, 0.0)])
    r = th.simulate(t, u, th.initial_state("martensite_plus"))
    strain, temp = r.outputs
    on, off = t < 40.0, t > 110.0
    assert temp[on].max() > 360.0 and strain[on][-1] < 0.005
    assert temp[-1] < 300.0 and strain[off].min() > 0.045


def test_thermal_step_matches_simulate_and_rejects_bad_input(sma):
    th = hk.ThermalShapeMemoryAlloy(sma, hk.SmaThermalParams(0.15, 60.0, 295.0), dt=0.5)
    t = 0.5 * np.arange(11)
    u = np.vstack([np.full(11, 1e8), np.linspace(0.0, 0.5, 11)])
    r = th.simulate(t, u, th.initial_state("martensite_plus"))
    state = th.initial_state("martensite_plus")
    for k in range(1, 11):
        y, state = th.step(u[:, k], state)
    np.testing.assert_allclose(y, r.outputs[:, -1], rtol=1e-14)
    with pytest.raises(hk.ParameterError, match=r"shape \(2, 11\)"):
        th.simulate(t, u[0])
    with pytest.raises(hk.ParameterError, match="SmaThermalState"):
        th.step([1e8, 0.1], sma.initial_state("austenite"))
    with pytest.raises(hk.ParameterError, match="convection_rate must be > 0"):
        hk.SmaThermalParams(0.0, 60.0, 295.0)
    with pytest.raises(hk.ParameterError, match="joule_coefficient"):
        hk.SmaThermalParams(0.1, -1.0, 295.0)
