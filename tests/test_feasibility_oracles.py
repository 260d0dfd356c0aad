"""Feasibility bounds against independent oracles (issue 22).

strain_bounds: a brute-force extremum of the strain (2.27) over the admissible set
(0 <= E <= E_max, |int (x+ - x-) nu| <= int (x+ + x-) nu <= 1); sinusoid_feasibility: the
extrema of the required strain (dy_d/dt - a y_d)/b sampled densely; the rate bounds by hand;
both sides of every inequality. Material values are chosen so that every term matters
(eps_Delta_R on both sides of d E_max, a non-zero offset, |a| comparable to w).
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest

import hemkit as hk
from hemkit.actuators import RodActuator
from hemkit.controllers import check_reference, sinusoid_feasibility, strain_bounds

from .tolerances import CLOSED_FORM, DENSE_SAMPLING


def _material(delta):
    """A 90-degree material whose numbers make each term of (2.27) distinct."""
    return SimpleNamespace(elastic_compliance=2.0e-11, prestress=-1.0e7, remanence_strain_90=-3.0e-4,
                           piezoelectric_constant=4.0e-10, remanence_strain_delta=delta,
                           relaxation_time=5.0e-2)  # fmt: skip


def _brute_force_bounds(mat, e_max):
    """min/max of s sigma + eps90 + d E p + de q over 0 <= E <= E_max, |p| <= q <= 1.

    The objective is bilinear, so the extrema sit on the vertices of the admissible set:
    E in {0, E_max}, (p, q) in {(0, 0), (1, 1), (-1, 1)}.
    """
    base = mat.elastic_compliance * mat.prestress + mat.remanence_strain_90
    vals = [base + mat.piezoelectric_constant * e * p + mat.remanence_strain_delta * q
            for e in (0.0, e_max) for p, q in ((0.0, 0.0), (1.0, 1.0), (-1.0, 1.0))]  # fmt: skip
    # and a dense interior sample, which must never beat the vertices
    e = np.linspace(0.0, e_max, 41)[:, None, None]
    q = np.linspace(0.0, 1.0, 21)[None, :, None]
    p = np.linspace(-1.0, 1.0, 21)[None, None, :] * q
    inner = base + mat.piezoelectric_constant * e * p + mat.remanence_strain_delta * q
    assert min(vals) <= inner.min() + 1e-18 and inner.max() <= max(vals) + 1e-18
    return min(vals), max(vals)


@pytest.mark.parametrize("delta", [1.0e-3, 2.0e-4, 0.0])  # de > d E_max, de < d E_max, de = 0
def test_strain_bounds_are_the_extrema_of_the_strain_over_the_admissible_set(delta):
    mat = _material(delta)
    e_max = 2.0e6  # d E_max = 8e-4
    lo, hi = strain_bounds(mat, e_max)
    want_lo, want_hi = _brute_force_bounds(mat, e_max)
    assert lo == pytest.approx(want_lo, rel=1e-12, abs=1e-18)
    assert hi == pytest.approx(want_hi, rel=1e-12, abs=1e-18)


def _rod():
    # |a| comparable to w below, so hypot(w, a) differs from both w and |a|
    return RodActuator(a=-300.0, b=50.0)


def test_sinusoid_amplitude_offset_and_phase_are_the_required_strain_extrema():
    """r sin(w t + phase) + off equals (dy_d/dt - a y_d)/b; r and off are its extrema."""
    rod, w, amp, k = _rod(), 400.0, 2.0e-4, 3.0e-4
    res = sinusoid_feasibility(_material(1e-3), rod, amplitude=amp, frequency=w, offset=k,
                               field_max=2e6, field_rate_max=2e9)  # fmt: skip
    t = np.linspace(0.0, 2 * math.pi / w, 200001)
    req = (amp * w * np.cos(w * t) - rod.a * (amp * np.sin(w * t) + k)) / rod.b
    np.testing.assert_allclose(res.r * np.sin(w * t + res.phase) + res.offset, req, rtol=0, atol=1e-15)
    np.testing.assert_allclose(res.r + res.offset, req.max(), **DENSE_SAMPLING)
    np.testing.assert_allclose(res.offset - res.r, req.min(), **DENSE_SAMPLING)
    np.testing.assert_allclose(res["max_strain (4.17)"].lhs, req.max(), **DENSE_SAMPLING)
    np.testing.assert_allclose(res["min_strain"].lhs, req.min(), **DENSE_SAMPLING)
    # the rate bound's left side is max |d eps_req/dt| = r w
    rate = np.abs(np.gradient(req, t))
    assert res["rate (4.23, seed)"].lhs == pytest.approx(rate.max(), rel=1e-6)


def _offset_for_min(mat, rod, amp, w, target_min):
    """The offset K whose required strain has its minimum exactly at ``target_min``."""
    r = amp * math.hypot(w, rod.a) / rod.b
    return -(target_min + r) * rod.b / rod.a


@pytest.mark.parametrize("side", [+1, -1])
def test_min_strain_holds_just_above_the_bound_and_fails_just_below(side):
    mat, rod, amp, w = _material(2e-4), _rod(), 1.0e-5, 400.0
    eps_min, _ = strain_bounds(mat, 2e6)
    k = _offset_for_min(mat, rod, amp, w, eps_min + side * 1e-7)
    res = sinusoid_feasibility(mat, rod, amplitude=amp, frequency=w, offset=k, field_max=2e6,
                               field_rate_max=2e9)  # fmt: skip
    ineq = res["min_strain"]
    np.testing.assert_allclose(ineq.rhs, eps_min, **CLOSED_FORM)
    assert ineq.lhs == pytest.approx(eps_min + side * 1e-7, rel=1e-9)
    assert ineq.holds is (side > 0)


@pytest.mark.parametrize("side", [+1, -1])
def test_max_strain_holds_just_below_the_bound_and_fails_just_above(side):
    mat, rod, amp, w = _material(2e-4), _rod(), 1.0e-5, 400.0
    _, eps_max = strain_bounds(mat, 2e6)
    r = amp * math.hypot(w, rod.a) / rod.b
    k = -(eps_max - side * 1e-7 - r) * rod.b / rod.a
    res = sinusoid_feasibility(mat, rod, amplitude=amp, frequency=w, offset=k, field_max=2e6,
                               field_rate_max=2e9)  # fmt: skip
    assert res["max_strain (4.17)"].holds is (side > 0)


def test_rate_bounds_by_hand_and_a_rate_between_the_re_derived_bounds():
    """upper = d dE + (d E_max + 2 de)/tau, lower = d dE + (d E_max + de)/tau by hand.

    The seed's (4.23) is d dE + 2 (d E_max + de)/tau.
    A reference whose r w lies strictly between lower and upper fails the lower and passes the
    upper bound (they coincide if eps_Delta_R entered the upper bound once).
    """
    mat, rod = _material(1e-3), _rod()
    d, de, tau, e_max, de_max = 4e-10, 1e-3, 5e-2, 2e6, 2e4
    upper = d * de_max + (d * e_max + 2 * de) / tau  # 8e-6 + 0.056
    lower = d * de_max + (d * e_max + de) / tau  # 8e-6 + 0.036
    seed = d * de_max + 2.0 / tau * (d * e_max + de)
    w = 400.0
    r_w = 0.5 * (upper + lower)
    amp = r_w / w * rod.b / math.hypot(w, rod.a)
    res = sinusoid_feasibility(mat, rod, amplitude=amp, frequency=w, offset=0.0, field_max=e_max,
                               field_rate_max=de_max)  # fmt: skip
    np.testing.assert_allclose(res["rate upper (re-derived)"].rhs, upper, **CLOSED_FORM)
    np.testing.assert_allclose(res["rate lower (re-derived)"].rhs, lower, **CLOSED_FORM)
    np.testing.assert_allclose(res["rate (4.23, seed)"].rhs, seed, **CLOSED_FORM)
    np.testing.assert_allclose(res["rate (4.23, seed)"].lhs, r_w, **CLOSED_FORM)
    assert res["rate upper (re-derived)"].holds
    assert not res["rate lower (re-derived)"].holds


def test_check_reference_required_strain_is_the_closed_form():
    """(dy_d/dt - a y_d)/b for y_d = A sin(w t) + K with its exact derivative."""
    with pytest.warns(hk.HemkitWarning):  # a small table grid truncates nu_I
        model = hk.Ferroelectric90.from_preset("pzt_90deg_smith2005", grid=hk.GridParams(8, 8), dt=1e-4,
                                               table="shifted")  # fmt: skip
    rod = RodActuator.from_preset(hk.load_preset("pzt_90deg_smith2005"))
    t = 1e-4 * np.arange(40)
    w, amp, k = 300.0, 2e-5, 3e-4
    yd = amp * np.sin(w * t) + k
    dyd = amp * w * np.cos(w * t)
    chk = check_reference(model, rod, t, yd, reference_derivative=dyd)
    want = (amp * w * np.cos(w * t) - rod.a * (amp * np.sin(w * t) + k)) / rod.b
    np.testing.assert_allclose(chk.required_strain, want, **CLOSED_FORM)
    tol = 0.5 * model.table.inputs.step * model.material.piezoelectric_constant
    np.testing.assert_allclose(chk.tolerance, tol, **CLOSED_FORM)


def test_check_reference_without_a_derivative_differentiates_in_time_and_flags_on_both_sides():
    """np.gradient in t (dt = 1e-4, not 1): second-order close to the exact derivative.

    The verdict is max_residual <= tolerance, so equality (0 <= 0 here) is feasible.
    """
    with pytest.warns(hk.HemkitWarning):  # a small table grid truncates nu_I
        model = hk.Ferroelectric90.from_preset("pzt_90deg_smith2005", grid=hk.GridParams(8, 8), dt=1e-4,
                                               table="shifted")  # fmt: skip
    rod = RodActuator.from_preset(hk.load_preset("pzt_90deg_smith2005"))
    t = 1e-4 * np.arange(40)
    w, amp, k = 300.0, 2e-5, 3e-4
    yd = amp * np.sin(w * t) + k
    chk = check_reference(model, rod, t, yd)
    want = (amp * w * np.cos(w * t) - rod.a * yd) / rod.b
    interior = slice(1, -1)  # central differences: error ~ (w dt)^2 / 6 of the derivative term
    err = np.abs(chk.required_strain - want)[interior].max()
    assert err < 0.5 * (w * 1e-4) ** 2 * amp * w / abs(rod.b)
    # the exact inverse leaves no residual: feasible even at tolerance 0 (max_residual <= tol)
    assert chk.max_residual == 0.0 and chk.n_infeasible == 0
    assert check_reference(model, rod, t, yd, tolerance=0.0).feasible
