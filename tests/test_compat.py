"""hemtool compatibility options: rounding, 90-degree strain variants, activation cap, density mass."""

import math
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit import rates
from hemkit.tables import QuantizedInputs

# a power-of-two input step: u_min + (l + 1/2) du is an exact half-bin input in floating point
Q2 = QuantizedInputs(-(2.0**21), 2.0**21, 257)  # du = 2^14 V/m


def _quiet(fn, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return fn(*args, **kw)


# ----------------------------------------------------------------------------- rounding
def test_quantizer_ties_half_even_and_half_away():
    half = Q2.minimum + (np.arange(6) + 0.5) * Q2.step  # exactly between levels l and l + 1
    even, _ = Q2.quantize(half)
    away, _ = QuantizedInputs(Q2.minimum, Q2.maximum, 257, rounding="half_away").quantize(half)
    np.testing.assert_array_equal(even, [0, 2, 2, 4, 4, 6])
    np.testing.assert_array_equal(away, [1, 2, 3, 4, 5, 6])
    below = np.nextafter(half, -np.inf)  # one ulp below the tie: both round down
    away_below = QuantizedInputs(Q2.minimum, Q2.maximum, 257, "half_away").quantize(below)[0]
    np.testing.assert_array_equal(away_below, np.arange(6))
    with pytest.raises(hk.ParameterError, match="'half_even', 'half_away'"):
        QuantizedInputs(0.0, 1.0, 3, rounding="up")


@pytest.mark.parametrize("rounding, expected", [("half_even", [0, 2, 2, 4]), ("half_away", [1, 2, 3, 4])])
def test_models_use_the_rounding_rule(rounding, expected):
    m = _quiet(hk.Ferroelectric180.from_preset, grid=hk.GridParams(8, 8), dt=1e-3, table="shifted",
               input_set=Q2, rounding=rounding)  # fmt: skip
    lev = np.array(expected)
    u = np.concatenate([[0.0], Q2.minimum + (np.arange(4) + 0.5) * Q2.step])
    resp = m.simulate(1e-3 * np.arange(5), u, "poled")
    assert_allclose(resp.quantized_inputs[0, 1:], Q2.levels[lev], rtol=0, atol=0)
    # the stepper and the read-only look-ahead quantize the same way
    s = hk.TableStepper(m, "poled")
    ys = [s.step(v) for v in u[1:]]
    assert_allclose(ys, resp.polarization[1:], rtol=0, atol=1e-14)
    state = m.initial_state("poled")
    look = m.step_outputs(u[1:], state)[0]
    ref = [m.step(v, state)[0] for v in u[1:]]
    assert_allclose(look, ref, rtol=0, atol=1e-14)
    # the inverse quantizes by the same rule: its outputs are what the forward model gives for
    # its inputs (tie targets are ill-conditioned, so the exact correction may end a hair off)
    r = hk.invert(m, 1e-3 * np.arange(5), resp.polarization, initial_state="poled")
    again = m.simulate(1e-3 * np.arange(5), r.inputs, "poled")
    assert_allclose(again.polarization[1:], r.outputs[1:], rtol=0, atol=1e-14)
    np.testing.assert_array_equal(Q2.levels[r.levels[1:]], again.quantized_inputs[0, 1:])
    assert np.abs(r.residuals[1:]).max() < 1e-9


def test_rounding_needs_a_table():
    with pytest.raises(hk.ParameterError, match="rounding applies"):
        hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), rounding="half_away")


# ----------------------------------------------------------------------------- 90-degree strain
def _m90(strain, table=None):
    opts = {"table": table, "input_set": hk.InputParams(0.0, 2e6, 129)} if table else {}
    return _quiet(hk.Ferroelectric90.from_preset, grid=hk.GridParams(8, 8), dt=1e-3, strain=strain, **opts)


T90 = 1e-3 * np.arange(121)
E90 = 1.0e6 * (1.0 - np.cos(2 * np.pi * 5 * T90))  # V/m, 0 .. 2 MV/m


@pytest.mark.parametrize("table", [None, "naive"])
def test_mesoscopic_strain_adds_d_int_ei_diff(table):
    macro, meso = _m90("macroscopic", table), _m90("mesoscopic", table)
    assert meso.integral_names[-1] == "int_EI_xplus_minus_xminus" and len(macro.integral_names) == 2
    a = macro.simulate(T90, E90, "depoled")
    b = meso.simulate(T90, E90, "depoled")
    np.testing.assert_array_equal(a.polarization, b.polarization)
    np.testing.assert_array_equal(a.integrals, b.integrals[:2])
    d = meso.material.piezoelectric_constant
    assert_allclose(b.strain - a.strain, d * b.integrals[2], rtol=1e-12, atol=1e-18)
    # S3 recomputed from the final state: sum over cells of w E_I (x+ - x-)
    x = b.final_state.fractions
    s3 = float(np.sum(meso.weights * meso.grid.interaction_nodes[:, None] * (x[0] - x[1])))
    assert s3 == pytest.approx(b.integrals[2, -1], rel=1e-12)
    assert np.abs(b.strain - a.strain).max() > 1e-6  # the E_I term is not negligible


def test_mesoscopic_difference_on_the_pzt_preset_is_about_ten_percent():
    """The issue's estimate: d int E_I (x+ - x-) nu is ~10% of the strain after a depoled start."""
    meso = _m90("mesoscopic")
    b = meso.simulate(T90, E90, "depoled")
    rel = np.abs(meso.material.piezoelectric_constant * b.integrals[2]).max() / np.abs(b.strain).max()
    assert 0.01 < rel < 0.5


def test_hemtool_strain_uses_the_quantized_level():
    meso, hem = _m90("mesoscopic", "naive"), _m90("hemtool", "naive")
    a = meso.simulate(T90, E90, "depoled")
    b = hem.simulate(T90, E90, "depoled")
    d = hem.material.piezoelectric_constant
    uq = b.quantized_inputs[0]
    assert_allclose(b.strain, a.strain + d * (uq - E90) * b.integrals[0], rtol=1e-12, atol=1e-18)
    np.testing.assert_array_equal(a.polarization, b.polarization)  # P keeps the exact field
    # without a table there is nothing to quantize: hemtool == mesoscopic
    assert_allclose(_m90("hemtool").simulate(T90, E90, "depoled").strain,
                    _m90("mesoscopic").simulate(T90, E90, "depoled").strain, rtol=0, atol=0)  # fmt: skip
    s = hk.TableStepper(hem, "depoled")
    ys = np.array([s.step(v) for v in E90[1:]]).T
    assert_allclose(ys, b.outputs[:, 1:], rtol=0, atol=1e-14)
    with pytest.raises(hk.ParameterError, match="level"):
        hem.affine_output(b.final_state)


@pytest.mark.parametrize("strain", ["macroscopic", "mesoscopic", "hemtool"])
def test_strain_inverse_works_with_each_variant(strain):
    """From a poled start the strain inverse recovers the field with every strain output.

    (From a depoled start int (x+ - x-) nu ~ 0, the strain barely depends on E for many steps
    and different fields meet the same targets: the inverse then matches the strain, not E.)
    """
    m = _m90(strain, "naive")
    ref = m.simulate(T90, E90, "poled")
    r = hk.invert(m, T90, ref.strain, initial_state="poled")
    assert not r.infeasible.any() and not r.nonmonotone.any()
    again = m.simulate(T90, r.inputs, "poled")
    assert_allclose(again.strain[1:], r.outputs[1:], rtol=0, atol=1e-15)
    du = m.table.inputs.step
    if strain == "hemtool":  # the strain is fixed per level: the level is recovered, not E
        np.testing.assert_array_equal(again.quantized_inputs[0, 1:], ref.quantized_inputs[0, 1:])
        assert np.abs(r.inputs[1:] - E90[1:]).max() <= 0.5 * du
        assert np.abs(r.residuals[1:]).max() < 1e-15
    else:  # the exact correction through B = d int (x+ - x-) nu recovers E itself
        assert r.exact[1:].all()
        assert np.abs(r.residuals[1:]).max() < 1e-15
        assert_allclose(r.inputs[1:], E90[1:], rtol=0, atol=1e-9 * du)
    with pytest.raises(hk.ParameterError, match="Remark 6"):
        hk.invert(m, T90[:3], ref.strain[:3], input_range=(-1e6, 1e6))


def test_unknown_strain_variant():
    with pytest.raises(hk.ParameterError, match="'macroscopic', 'mesoscopic', 'hemtool'"):
        _m90("local")


# ----------------------------------------------------------------------------- activation cap
def test_activation_quadratic_keeps_the_barrier_below_minus_fc():
    mat = hk.Ferro180Material(0.3, 1e7, 0.07, activation_gamma=1e-4)
    capped = rates.rate_law_180("activation", mat)
    barrier = rates.rate_law_180("activation_quadratic", mat)
    fc = 2e5
    f = np.array([-3 * fc, -2 * fc, -fc, -0.5 * fc, 0.0, fc, 2 * fc])
    a = rates.switch_rate(capped, f, fc)
    b = rates.switch_rate(barrier, f, fc)
    np.testing.assert_array_equal(a[2:], b[2:])  # identical on f >= -F_c
    c2 = capped.c2
    assert a[0] == pytest.approx(math.exp(-c2 * fc) / 0.07, rel=1e-14)  # seed's cap (2.12)
    assert b[0] == pytest.approx(math.exp(-0.25 * c2 * fc * 16.0) / 0.07, rel=1e-14)  # (1 + 3)^2
    assert b[1] == pytest.approx(math.exp(-0.25 * c2 * fc * 9.0) / 0.07, rel=1e-14)
    assert rates.switch_rate(barrier, -1.0, 0.0)[()] == 0.0  # F_c = 0: infinite barrier
    assert "activation_quadratic" in rates.rate_laws_for("ferro90")


def test_activation_quadratic_in_the_models():
    """The 90-degree preset uses the activation law; the hemtool variant reaches its kernels."""
    t = 1e-3 * np.arange(60)
    u = 2e6 * np.sin(2 * np.pi * 8 * t)
    a = hk.Ferroelectric90.from_preset(grid=hk.GridParams(8, 8), rates="activation").simulate(t, u)
    b = hk.Ferroelectric90.from_preset(grid=hk.GridParams(8, 8), rates="activation_quadratic").simulate(t, u)
    assert b.rates == "activation_quadratic"
    diff = np.abs(a.outputs - b.outputs).max(axis=1)
    assert (diff > 0.0).all()  # the law changes the state evolution
    assert (diff < 0.1 * np.ptp(a.outputs, axis=1)).all()  # only below -F_c


# ----------------------------------------------------------------------------- density mass
def test_presets_renormalize_the_density_by_default():
    t = np.array([0.0, 1e-3])
    norm = hk.Ferroelectric180.from_preset()
    raw = hk.Ferroelectric180.from_preset(renormalize=False)
    assert norm.grid.renormalized and not raw.grid.renormalized
    assert norm.weights.sum() == pytest.approx(1.0, abs=1e-14)
    assert norm.grid.density_integral == raw.grid.density_integral < 1.0  # raw mass kept
    p_norm = norm.simulate(t, [0.0, 0.0], "depoled").polarization[0]
    p_raw = raw.simulate(t, [0.0, 0.0], "depoled").polarization[0]
    assert abs(p_norm) < 1e-15
    pr = raw.material.remanence_polarization
    assert p_raw == pytest.approx(-pr * (1.0 - raw.grid.density_integral), rel=1e-9)
    assert -1e-4 < p_raw < -1e-6  # the issue's -2.9e-5 C/m^2 on the preset grid
