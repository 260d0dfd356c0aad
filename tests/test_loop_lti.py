"""The closed loop on an n-state linear plant (the reduced distributed rod) vs the scalar rod.

Oracles: the rod recursion y_{k+1} = phi y_k + gam eps_{k+1} written out in Python (the seed's
(4.24)-(4.25)); the LTI recursion x_{k+1} = Phi x_k + Gam eps_{k+1}, y = C x + D eps replayed in
NumPy on the loop's own recorded material strain; a plant augmented by a decoupled,
unobservable state, which must not change a single bit.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import hemkit as hk
from hemkit.controllers import SlidingModeController
from hemkit.exceptions import ParameterError
from hemkit.loops.sliding_mode import simulate_closed_loop
from hemkit.plants import DistributedRod, LinearActuator

from .control_setup import ENGINE_AGREEMENT, models, reference

#: compiled recursion (LLVM may contract a*b + c into one FMA) vs the same recursion in Python
FMA_ROUNDING = dict(rtol=1e-14, atol=1e-20)


def _run(act, engine="compiled", n_steps=300, **kw):
    plant, inv, rod = models()
    t, yd, dyd = reference(plant, rod, n_steps)
    ctrl = SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.5)  # the lumped design model
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return simulate_closed_loop(plant, act, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv,
                                    control_every=10, engine=engine, **kw)  # fmt: skip


def test_scalar_rod_follows_the_seed_recursion():
    _, _, rod = models()
    phi, gam = rod.discretize(1e-4)
    phi, gam = float(phi[0, 0]), float(gam[0])
    for engine, tol in (("python", None), ("compiled", FMA_ROUNDING)):
        r = _run(rod, engine)
        y = [r.outputs[0]]
        for e in r.material_strain[1:]:
            y.append(phi * y[-1] + gam * e)
        if tol is None:  # plain float arithmetic: the same operations, bit for bit
            assert_array_equal(r.outputs, y)
        else:
            assert_allclose(r.outputs, y, **tol)
        assert r.final_states["actuator"][0] == r.outputs[-1]


def test_an_unobservable_decoupled_state_changes_no_bit():
    _, _, rod = models()
    f = np.array([[rod.a, 0.0], [0.0, -3.0e4]])
    aug = LinearActuator(f, np.array([rod.b, 0.0]), np.array([1.0, 0.0]))
    for engine in ("compiled", "python"):
        r1, r2 = _run(rod, engine, coupling="implicit"), _run(aug, engine, coupling="implicit")
        for name in ("outputs", "material_strain", "field", "control", "iterations", "evaluations", "flags"):
            assert_array_equal(getattr(r2, name), getattr(r1, name), err_msg=name)


@pytest.fixture(scope="module")
def reduced():
    # a tip mass brings the first resonance to ~170 Hz, so the dynamics are visible at h = 0.1 ms
    return DistributedRod.from_preset(tip_mass=200.0, n_elements=8, kelvin_voigt=50.0).reduce(3)


def test_reduced_distributed_plant_output_is_its_lti_recursion(reduced):
    r = _run(reduced, discretization="zoh")
    phi, gam = reduced.discretize(1e-4, "zoh")
    x = reduced.equilibrium_state(r.outputs[0])
    w0 = r.outputs[0] / reduced.static_gain  # the equilibrium's constant strain: C x + D w0 = y(0)
    assert_allclose(reduced.output_vector @ x + reduced.feedthrough * w0, r.outputs[0], rtol=1e-14)
    y = [r.outputs[0]]
    for e in r.material_strain[1:]:
        x = phi @ x + gam * e
        y.append(reduced.output_vector @ x + reduced.feedthrough * e)
    assert_allclose(r.outputs, y, rtol=1e-12, atol=1e-18)
    assert_allclose(r.final_states["actuator"], x, rtol=1e-12, atol=1e-18)
    # the resonance is really there: the output is not the lumped rod's
    lumped = _run(models()[2], discretization="zoh")
    assert np.max(np.abs(r.outputs - lumped.outputs)) > 1e-3 * np.ptp(lumped.reference)


def test_engines_agree_on_the_reduced_plant(reduced):
    for coupling in ("implicit", "explicit"):
        rc, rp = _run(reduced, "compiled", coupling=coupling), _run(reduced, "python", coupling=coupling)
        assert_allclose(rp.outputs, rc.outputs, **ENGINE_AGREEMENT)
        assert_array_equal(rp.field, rc.field)


def test_loop_rejects_a_non_linear_plant():
    with pytest.raises(ParameterError, match="LinearActuator"):
        _run(DistributedRod.from_preset(n_elements=4))  # the rod itself, not its state space


def test_spec_distributed_plant_is_the_reduced_rod():
    from hemkit.loops.spec import simulate_from_spec

    spec = {"plant": {"grid": 8, "kind": "distributed", "n_elements": 6, "n_modes": 2, "tip_mass": 200.0},
            "reference": {"duration": 0.01, "offset": 4e-4}}  # fmt: skip
    r = simulate_from_spec(spec)
    plant, inv, rod = models(8)
    act = DistributedRod.from_preset(n_elements=6, tip_mass=200.0).reduce(2)
    t = 1e-4 * np.arange(100)
    w = 2 * np.pi * 10.0
    yd, dyd = 1e-4 * np.sin(w * t) + 4e-4, 1e-4 * w * np.cos(w * t)
    ctrl = SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.56184)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        ref = simulate_closed_loop(plant, act, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv)
    assert_array_equal(r.outputs, ref.outputs)
    lumped = simulate_from_spec({"plant": {"grid": 8}, "reference": spec["reference"]})
    assert np.max(np.abs(r.outputs - lumped.outputs)) > 1e-7  # the 170 Hz resonance is visible
    with pytest.raises(ParameterError, match=r"\[plant\] n_elements, tip_mass need kind = 'distributed'"):
        simulate_from_spec({"plant": {"n_elements": 4, "tip_mass": 1.0}})
    with pytest.raises(ParameterError, match="unknown \\[controller\\] design 'exact'"):
        simulate_from_spec({"controller": {"design": "exact"}})


def test_control_cli_selects_the_plant(tmp_path):
    import subprocess
    import sys

    spec = tmp_path / "spec.toml"
    spec.write_text('[plant]\ngrid = 8\nn_elements = 4\nn_modes = 2\n[controller]\ndesign = "dc_matched"\n'
                    "[reference]\nduration = 0.01\noffset = 4e-4\n", encoding="utf-8")  # fmt: skip
    out = str(tmp_path / "o")
    cmd = [sys.executable, "-m", "hemkit.cli", "control", str(spec), "--out", out, "--overwrite"]
    r = subprocess.run(cmd + ["--plant", "distributed"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "o" / "control.csv").is_file() and "SlidingModeController" in r.stdout



def test_control_cli_bad_plant_option_is_one_line(tmp_path, capsys):
    from hemkit import cli

    spec = tmp_path / "spec.toml"
    spec.write_text('[plant]\nkind = "distributed"\nn_elements = 4\nn_modes = 5\n', encoding="utf-8")
    assert cli.main(["control", str(spec), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("hemkit: error: [plant] kind = 'distributed': n_modes must be <= 4, got 5")


def test_trapezoidal_rule_matches_its_closed_form_for_the_rod_and_the_filtered_stage():
    from hemkit.plants import NanopositioningStage, RodActuator

    a, b, h = -3.0e3, 2.0e3, 1e-4
    phi, gam = RodActuator(a, b).discretize(h, "trapezoidal")
    den = 1 - h * a / 2
    assert_allclose([phi[0, 0], gam[0]], [(1 + h * a / 2) / den, h * b / den], rtol=1e-14)
    st = NanopositioningStage(-4.0e6, -1.2e3, 3.0)
    f, g = st.filter_system(5.0e2)
    phi, gam = st.discretize(h, "trapezoidal", filter_pole=5.0e2)
    # (I - hF/2) Phi = I + hF/2 and (I - hF/2) Gam = h G, checked as residuals
    m = np.eye(3) - 0.5 * h * f
    assert_allclose(m @ phi, np.eye(3) + 0.5 * h * f, atol=1e-13)
    assert_allclose(m @ gam, h * g, atol=1e-13 * np.abs(h * g).max())
    ie, _ = st.discretize(h, "implicit_euler", filter_pole=5.0e2)
    assert np.abs(phi - ie).max() > 1e-3  # not the implicit-Euler fall-through


def test_linear_actuator_equilibrium_and_feedthrough():
    # dx/dt = F x + G w, y = C x + D w, statics by hand: -2 x1 + 2 = 0, x1 - 4 x2 = 0: x_s = (1, 0.25)
    f = np.array([[-2.0, 0.0], [1.0, -4.0]])
    act = LinearActuator(f, np.array([2.0, 0.0]), np.array([1.0, 4.0]), 0.25)
    assert_allclose(act.static_gain, 1.0 + 4.0 * 0.25 + 0.25, rtol=1e-15)
    assert_allclose(act.equilibrium_state(6.0), np.array([1.0, 0.25]) * 6.0 / 2.25, rtol=1e-15)  # C x + D w
    assert_allclose(act.frequency_response([0.0]), [2.25], rtol=1e-15)
    with pytest.raises(ParameterError, match="feedthrough must be finite"):
        LinearActuator(f, np.array([2.0, 0.0]), np.array([1.0, 4.0]), float("nan"))
    with pytest.raises(ParameterError, match="no equilibrium"):
        LinearActuator(f, np.array([2.0, 0.0]), np.array([-0.25, 1.0])).equilibrium_state(1.0)  # C x_s = 0
