import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.special import erfcx as sp_erfcx

import hemkit as hk
from hemkit import rates
from hemkit._kernels.special import erfcx

from . import naive
from .tolerances import ERFCX_RTOL, KERNEL_VS_NAIVE


def test_erfcx_matches_scipy_over_the_whole_range():
    x = np.concatenate(
        [
            np.linspace(-26, 30, 4001),
            np.geomspace(30, 1e300, 200),
            [-1e-300, 0.0, 1e-300, 3.999999, 4.0, 4.000001],
        ]
    )
    ours = np.array([erfcx(v) for v in x])
    assert_allclose(ours, sp_erfcx(x), rtol=ERFCX_RTOL)


def test_erfcx_overflows_to_inf_not_nan():
    assert erfcx(-30.0) == math.inf
    assert erfcx(-26.7) == math.inf


def test_thermal_constants_use_corrected_gamma2():
    g1, g2 = rates.thermal_constants(0.07, 1.03e7, 3.75e-3)
    assert g1 == pytest.approx(math.sqrt(2 / math.pi) / (3.75e-3 * 0.07))
    assert g2 == pytest.approx(1 / (math.sqrt(2) * 3.75e-3 * 1.03e7))
    # the seed's printed sqrt(2)/(beta eta) is 2x larger
    assert math.sqrt(2) / (3.75e-3 * 1.03e7) == pytest.approx(2 * g2)


@pytest.mark.parametrize("law", ["thermal", "activation", "athermal"])
def test_180_rates_match_direct_formulas(preset180, law):
    mat = hk.Ferro180Material(0.3, 1.03e7, 0.07, thermal_beta=3.75e-3, activation_gamma=2e-4)
    bound = rates.rate_law_180(law, mat)
    ee = np.linspace(-3e6, 3e6, 61)
    fc = np.array([1e5, 7.5e5, 2e6])[:, None]
    pp, pm = rates.rates_180(bound, ee[None, :], fc)
    ref = np.array([[naive.rate_180(law, e, c, mat) for e in ee] for c in fc[:, 0]])
    assert_allclose(pp, ref[..., 0], **KERNEL_VS_NAIVE)
    assert_allclose(pm, ref[..., 1], **KERNEL_VS_NAIVE)


@pytest.mark.parametrize("law", ["thermal", "activation", "athermal"])
def test_180_rates_are_monotone_in_field(law):
    mat = hk.Ferro180Material(0.3, 1.03e7, 0.07, thermal_beta=3.75e-3, activation_gamma=2e-4)
    bound = rates.rate_law_180(law, mat)
    ee = np.linspace(-3e6, 3e6, 2001)
    pp, pm = rates.rates_180(bound, ee, 7.5e5)
    assert (np.diff(pm) >= 0).all() and (np.diff(pp) <= 0).all()
    assert (pp >= 0).all() and (pm >= 0).all()


def test_activation_rate_is_continuous_and_saturates():
    law = rates.RateLaw("activation", 1, 1.0, 1 / 0.07, 50.0)
    fc = 2.0
    eps = 1e-9
    for edge in (fc, -fc):
        lo, hi = rates.switch_rate(law, [edge - eps, edge + eps], fc)
        assert lo == pytest.approx(hi, rel=1e-6)
    assert rates.switch_rate(law, 10.0, fc) == pytest.approx(1 / 0.07)
    assert rates.switch_rate(law, -10.0, fc) == pytest.approx(math.exp(-50 * fc) / 0.07)


def test_activation_tends_to_athermal_as_gamma_grows():
    f = np.array([-3.0, -1.0, 0.5, 1.5, 3.0])
    athermal = rates.switch_rate(rates.RateLaw("a", 2, 1.0, 10.0, 0.0), f, 2.0)
    sharp = rates.switch_rate(rates.RateLaw("a", 1, 1.0, 10.0, 1e4), f, 2.0)
    assert_allclose(sharp, athermal, atol=1e-12)


def test_90_rates_match_direct_formulas(preset90):
    mat = preset90.material
    for law in ("activation", "athermal"):
        bound = rates.rate_law_90(law, mat)
        ee = np.linspace(-2e6, 2e6, 41)
        got = rates.rates_90(bound, ee, 1.2e5, mat.remanence_strain_delta * mat.prestress)
        for i, e in enumerate(ee):
            ref = naive.rate_90(law, e, 1.2e5, mat)
            for key in ref:
                assert got["p" + key][i] == pytest.approx(ref[key], rel=1e-12, abs=1e-300)


def test_unknown_rate_law_lists_valid_names(preset90):
    with pytest.raises(hk.ParameterError, match="'activation', 'athermal'"):
        rates.rate_law_90("thermal", preset90.material)
    with pytest.raises(hk.ParameterError, match="thermal_beta"):
        rates.rate_law_180("thermal", hk.Ferro180Material(0.3, 1e7, 0.07))
