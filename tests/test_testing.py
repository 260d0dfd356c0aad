"""hemkit.testing.check_model, and a new model defined in this file alone.

The play model below (a weighted sum of play operators plus a linear term, a small
Prandtl-Ishlinskii operator written against the contract) is registered under the kind
'play' and then loaded from a TOML preset, checked, simulated and inverted without any
change to hemkit itself: the "Adding a model" recipe of docs/guide.md.
"""

from __future__ import annotations

import dataclasses
import doctest
import math
import warnings
from dataclasses import dataclass

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit._validate import as_finite_array, check_timepts
from hemkit.models.base import HysteresisResponse, LinearParameter, ModelContract
from hemkit.models.registry import model_class, model_kinds, register_model, unregister_model
from hemkit.testing import CHECKS, check_model

from .tolerances import STEP_VS_SIMULATE


# ---------------------------------------------------------------------------- the new model
@dataclass(frozen=True)
class PlayMaterial:
    """Linear gain p0 [C/m^2 per V/m] and offset [C/m^2]."""

    linear_gain: float
    offset: float = 0.0


@dataclass(frozen=True)
class PlayDensities:
    """Play radii r_k = radius_step (k + 1) [V/m]; weights w_k = weight_scale exp(-weight_decay k)."""

    radius_step: float
    weight_scale: float
    weight_decay: float = 0.0
    n_plays: int = 4


@dataclass(frozen=True)
class PlayInput:
    """The field range [V/m] the model is used on."""

    field_min: float
    field_max: float


@dataclass
class PlayState:
    """Play outputs z_k [V/m]."""

    plays: np.ndarray

    def copy(self) -> PlayState:
        return PlayState(self.plays.copy())


class PlayModel(ModelContract):
    """y = offset + p0 u + sum_k w_k z_k with plays z_k <- clip(z_k, u - r_k, u + r_k)."""

    input_names = ("field",)
    input_units = ("V/m",)
    output_names = ("polarization",)
    output_units = ("C/m^2",)
    integral_names = ("int_play",)
    material_type, densities_type, input_type = PlayMaterial, PlayDensities, PlayInput

    def __init__(self, material: PlayMaterial, densities: PlayDensities, *, dt: float | None = None):
        self.material, self.densities, self.dt, self.rates = material, densities, dt, ""
        k = np.arange(densities.n_plays)
        self.radii = densities.radius_step * (k + 1.0)
        self._weights = (densities.weight_scale * np.exp(-densities.weight_decay * k))[None, :]

    #: options callers pass to every model's from_preset that a play model has no use for
    _IGNORED = ("grid", "rates", "method", "renormalize")

    @classmethod
    def from_preset(cls, preset, *, dt=None, **options):
        unknown = sorted(set(options) - set(cls._IGNORED))
        if unknown:
            raise hk.ParameterError(f"PlayModel takes dt=... only, got {unknown}")
        return cls(preset.material, preset.densities, dt=dt)

    @classmethod
    def linear_parameters(cls, rates=None):
        return (
            LinearParameter("linear_gain", "polarization", slope=(1.0,)),
            LinearParameter("offset", "polarization", constant=(1.0,)),
        )

    @classmethod
    def initial_state_names(cls):
        return ("relaxed",)

    @property
    def weights(self):
        return self._weights.copy()

    @property
    def state_shape(self):
        return self.radii.shape

    def initial_state(self, kind=None):
        if kind is None or kind == "relaxed":
            return PlayState(np.zeros(self.state_shape))
        if isinstance(kind, PlayState):
            return self._check_state(kind).copy()
        return PlayState(as_finite_array("initial state", kind).reshape(self.state_shape).copy())

    def _check_state(self, state):
        if not isinstance(state, PlayState) or state.plays.shape != self.state_shape:
            raise hk.ParameterError(f"state must be a PlayState of shape {self.state_shape}")
        return state

    def _integrands(self, state):
        return state.plays[None, None, :]

    def _update(self, z, u):
        return np.clip(z, u - self.radii, u + self.radii)

    def _output(self, u, s):
        return self.material.offset + self.material.linear_gain * u + s

    def simulate(self, timepts, inputs, initial_state=None):
        t = check_timepts(timepts)
        u = as_finite_array("inputs", inputs).reshape(-1)
        state = self.initial_state(initial_state)
        z, w = state.plays, self._weights[0]
        s = np.empty(u.size)
        s[0] = w @ z  # the state at timepts[0] is the initial state (the HEM convention)
        for k in range(1, u.size):
            z = self._update(z, u[k])
            s[k] = w @ z
        state.plays = z
        return HysteresisResponse(timepts=t, inputs=u[None, :].copy(), outputs=self._output(u, s)[None, :],
                                  output_names=self.output_names, output_units=self.output_units,
                                  integrals=s[None, :], integral_names=self.integral_names,
                                  final_state=state, method="play")  # fmt: skip

    def step(self, u, state):
        z = self._update(self._check_state(state).plays, float(u))
        return float(self._output(float(u), self._weights[0] @ z)), PlayState(z)

    def step_outputs(self, candidates, state, dt=None):
        c = as_finite_array("candidates", candidates).reshape(-1)
        z = np.clip(self._check_state(state).plays[None, :], c[:, None] - self.radii, c[:, None] + self.radii)
        return self._output(c, z @ self._weights[0])[None, :]

    def output_coefficients(self, inputs=None):
        return np.array([[self.material.offset, 1.0]]), np.array([[self.material.linear_gain, 0.0]])

    def _replaced(self, material, densities, material_changed):
        return PlayModel(material, densities, dt=self.dt)


PLAY_TOML = """
[model]
kind = "play"

[material]
linear_gain = 3e-8
offset = 0.01

[densities]
radius_step = 5e5
weight_scale = 4e-8
weight_decay = 0.6931471805599453
n_plays = 2

[input]
field_min = -2.5e6
field_max = 2.5e6
"""


@pytest.fixture(scope="module")
def play_kind():
    register_model("play", PlayModel)
    yield "play"
    unregister_model("play")


@pytest.fixture
def play_preset(play_kind, tmp_path):
    path = tmp_path / "play.toml"
    path.write_text(PLAY_TOML)
    return hk.load_preset(path)


def _play_model(preset, dt=1e-3):
    return model_class(preset.kind).from_preset(preset, dt=dt)


# ---------------------------------------------------------------------------- registry + preset
def test_the_registered_model_loads_from_a_toml_preset(play_preset):
    assert "play" in model_kinds() and model_class("play") is PlayModel and PlayModel.kind == "play"
    p = play_preset
    assert p.kind == "play" and isinstance(p.material, PlayMaterial) and isinstance(p.input, PlayInput)
    assert p.densities == PlayDensities(5e5, 4e-8, math.log(2.0), 2)
    assert PlayModel.control_range(p.input) == (-2.5e6, 2.5e6)


def test_a_preset_of_an_unregistered_kind_is_refused(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text(PLAY_TOML.replace('kind = "play"', 'kind = "play2"'))
    with pytest.raises(hk.ParameterError, match="unknown model kind 'play2'; valid names: 'ferro180'"):
        hk.load_preset(path)


def test_the_play_model_passes_every_contract_check(play_preset):
    m = _play_model(play_preset)
    u = 1e6 * np.array([0.0, 1.0, 2.0, 1.0, 0.0, -1.5, 0.5, 1.8])
    report = check_model(m, inputs=u, change={"radius_step": 4e5})
    assert report == {name: "passed" for name in CHECKS}


def test_play_simulate_matches_a_hand_computed_sequence(play_preset):
    """r = (0.5, 1.0) MV/m, w = (4, 2)e-8: plays worked out by hand (module docstring)."""
    m = _play_model(play_preset)
    u = 1e6 * np.array([0.0, 1.0, 2.0, 1.0, 0.0, -1.5, 0.5])
    # z1: 0, .5, 1.5, 1.5, .5, -1, 0 and z2: 0, 0, 1, 1, 1, -.5, -.5 [MV/m]
    s = np.array([0.0, 0.02, 0.08, 0.08, 0.04, -0.05, -0.01])
    resp = m.simulate(np.arange(7) * 1e-3, u)
    assert_allclose(resp.integrals[0], s, rtol=1e-14, atol=1e-17)
    assert_allclose(resp.outputs[0], 0.01 + 3e-8 * u + s, rtol=1e-14, atol=1e-17)
    ys = [m.step(v, st)[0] for v, st in [(u[1], m.initial_state())]]
    assert_allclose(ys, [0.01 + 0.03 + 0.02], **STEP_VS_SIMULATE)


# ---------------------------------------------------------------------------- invert, stream
def _sine(m, n=121):
    t = np.arange(n) * 1e-3
    u = 2e6 * np.sin(2 * np.pi * 8 * t) + 2e5 * np.cos(2 * np.pi * 21 * t)
    return t, u, m.simulate(t, u).outputs[0]


def test_invert_recovers_the_play_model_inputs_within_one_level(play_preset):
    m = _play_model(play_preset)
    t, u, y = _sine(m)
    resp = hk.invert(m, t, y, input_range=(-2.5e6, 2.5e6), n_levels=2049)
    step = 5e6 / 2048
    err = np.abs(resp.inputs[1:] - u[1:])
    assert err.max() <= step and not resp.infeasible.any()  # output strictly increasing in u
    assert err.max() > 1e-3 * step  # the levels are a quantization: not exact
    # the reported outputs are the forward model's at the inputs found (committed state)
    assert_allclose(m.simulate(t, resp.inputs).outputs[0][1:], resp.outputs[1:], **STEP_VS_SIMULATE)
    assert np.abs(resp.residuals[1:]).max() <= (3e-8 + 6e-8) * step  # max slope x one level
    assert resp.forward_calls.max() <= resp.worst_case_calls == 12  # ceil(log2(2049 + 1))


def test_the_compensator_streams_the_batch_inverse(play_preset):
    m = _play_model(play_preset)
    t, _, y = _sine(m, 41)
    batch = hk.invert(m, t, y, input_range=(-2.5e6, 2.5e6), n_levels=513)
    comp = hk.InverseCompensator(m, input_range=(-2.5e6, 2.5e6), n_levels=513)
    assert isinstance(comp, hk.InverseCompensator)
    got = np.array([comp.step(v) for v in y[1:]])
    np.testing.assert_array_equal(got, batch.inputs[1:])
    assert comp.last["output"] == batch.outputs[-1]
    snap = comp.snapshot()
    u1 = comp.step(0.02)
    comp.restore(snap)
    assert comp.step(0.02) == u1


def test_infeasible_targets_saturate_and_warn(play_preset):
    m = _play_model(play_preset)
    t = np.arange(4) * 1e-3
    with pytest.warns(hk.HemkitWarning, match="1 target"):
        resp = hk.invert(m, t, [0.0, 0.05, 5.0, 0.05], input_range=(-2.5e6, 2.5e6), n_levels=65)
    assert resp.infeasible.tolist() == [False, False, True, False]
    assert resp.inputs[2] == 2.5e6


def test_the_inverse_range_must_be_given_and_finite(play_preset):
    m = _play_model(play_preset)
    t, _, y = _sine(m, 5)
    with pytest.raises(hk.ParameterError, match="pass input_range"):
        hk.invert(m, t, y)
    with pytest.raises(hk.ParameterError, match="input_range must be finite"):
        hk.invert(m, t, y, input_range=(-np.inf, 1e6))
    with pytest.raises(hk.ParameterError, match="input_range must be increasing"):
        hk.invert(m, t, y, input_range=(1e6, -1e6))


# ---------------------------------------------------------------------------- check_model catches breakage
def _small180(**kw):
    return hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), dt=1e-3, **kw)


PROBE = [3e5, -4e5, 1.2e6, 0.0, 8e5, -1e6]


class _MutatingLookahead(hk.Ferroelectric180):
    def step_outputs(self, candidates, state, dt=None):
        out = super().step_outputs(candidates, state, dt)
        state.fractions *= 0.999  # a look-ahead that stores something
        return out


class _WrongSlope(hk.Ferroelectric180):
    def output_coefficients(self, inputs=None):
        k, m = super().output_coefficients(inputs)
        return k, 1.01 * m


class _FalseLinear(hk.Ferroelectric180):
    @classmethod
    def linear_parameters(cls, rates=None):  # eta sits in the thermal rates: not linear there
        return (LinearParameter("inverse_susceptibility", "polarization", slope=(1.0,), reciprocal=True),)


@pytest.mark.parametrize(
    ("cls", "check"),
    [(_MutatingLookahead, "step_outputs_read_only"), (_WrongSlope, "affine_output"),
     (_FalseLinear, "linear_parameters")],
)  # fmt: skip
def test_check_model_names_the_broken_check(cls, check):
    broken = cls.from_preset(grid=hk.GridParams(8, 8), dt=1e-3)
    with pytest.raises(AssertionError, match=f"check {check} failed for {cls.__name__}"):
        check_model(broken, inputs=PROBE, initial_state="depoled", checks=[check])
    # the unbroken model passes the same check (both sides)
    assert check_model(_small180(), inputs=PROBE, initial_state="depoled", checks=[check]) == {
        check: "passed"
    }


def test_check_model_skips_what_does_not_apply_and_says_why():
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), method="bdf2_restart")
    report = check_model(m, inputs=PROBE, dt=1e-3, initial_state="depoled")
    assert report["step_equals_simulate"].startswith("skipped: step() is unavailable: step() needs a fixed")
    assert report["continuation"] == report["replace"] == report["linear_parameters"] == "passed"


def test_check_model_rejects_bad_arguments():
    m = _small180()
    with pytest.raises(hk.ParameterError, match="unknown check"):
        check_model(m, inputs=PROBE, checks=["nope"])
    with pytest.raises(hk.ParameterError, match="at least 6 probe samples"):
        check_model(m, inputs=PROBE[:3])
    with pytest.raises(hk.ParameterError, match="needs probe inputs"):
        check_model(m)


def test_the_docstring_examples_run():
    import hemkit.models.registry
    import hemkit.testing

    for mod in (hemkit.testing, hemkit.models.registry):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", hk.HemkitWarning)
            result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
        assert result.attempted > 0 and result.failed == 0, mod.__name__


def test_play_replace_keeps_options(play_preset):
    m = _play_model(play_preset, dt=2e-3)
    new = m.replace(linear_gain=5e-8)
    assert new.dt == 2e-3 and new.material == dataclasses.replace(m.material, linear_gain=5e-8)


def test_describe_and_initial_state_names_are_contract_hooks(play_preset):
    m = _play_model(play_preset)
    assert m.describe() == "PlayModel(kind='play', field [V/m] -> polarization [C/m^2])"
    assert PlayModel.initial_state_names() == ("relaxed",)
    assert hk.SlowInputFerroelectric180.initial_state_names() == ("poled", "poled_negative", "depoled")
    assert hk.Ferroelectric90.initial_state_names()[-1] == "ninety"


def test_the_package_is_lazy_and_its_surface_complete():
    """import hemkit loads no heavy module; every __all__ name and listed subpackage resolves."""
    import subprocess
    import sys

    code = ("import sys, hemkit; heavy = [m for m in ('numba', 'scipy', 'matplotlib', 'hemkit.calibrate', "
            "'hemkit.uq', 'hemkit.models.base') if m in sys.modules]; print(heavy)")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    assert hk.__all__ == sorted(hk.__all__) and len(set(hk.__all__)) == len(hk.__all__)
    for name in hk.__all__:
        assert getattr(hk, name) is not None
    for name in hk._SUBMODULES:
        assert getattr(hk, name).__name__ == f"hemkit.{name}"
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        hk.nope  # noqa: B018
    assert set(hk.__all__) <= set(dir(hk))


@pytest.mark.parametrize("opt_in", [None, "0", "1"])
def test_numba_configuration_changes_only_on_opt_in(opt_in):
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("HEMKIT_PREFER_512", "NUMBA_CPU_FEATURES")}
    if opt_in is not None:
        env["HEMKIT_PREFER_512"] = opt_in
    code = ("import numba, llvmlite.binding as llb; before = numba.config.CPU_FEATURES; "
            "import hemkit._kernels; "
            "avx512 = '+avx512f' in llb.get_host_cpu_features().flatten().split(','); "
            "print(before == numba.config.CPU_FEATURES, avx512)")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    unchanged, avx512 = (w == "True" for w in out.stdout.split())
    assert unchanged == (opt_in != "1" or not avx512)  # (this CI host has no AVX-512: always unchanged)


# ---------------------------------------------------------------------------- the command line
def test_hemkit_simulate_runs_the_play_model(play_kind, tmp_path):
    """The command line builds the registered model from the preset file (in-process: the
    registration lives in this test module) and writes what the model computes."""
    from hemkit.cli import main

    path = tmp_path / "play.toml"
    path.write_text(PLAY_TOML)
    out = tmp_path / "out"
    args = ["--duration", "0.1", "--dt", "1e-3", "--frequency", "20", "--amplitude", "2e6"]
    assert main(["simulate", str(path), "--out", str(out), "--quiet", *args]) == 0
    data = np.genfromtxt(out / "simulate.csv", delimiter=",", names=True)
    t, u, y = data["time_s"], data["field_V_per_m"], data["polarization_C_per_m2"]
    assert t.size == 101 and np.ptp(u) > 3.9e6
    ref = _play_model(hk.load_preset(path)).simulate(t, u).outputs[0]
    assert_allclose(y, ref, rtol=1e-12, atol=1e-15)


# ---------------------------------------------------------------------------- calibration
def test_the_play_model_calibrates_from_a_perturbed_start(play_preset):
    """Noise-free data of the true model: the fit recovers r, p0 and the offset; p0 and the offset
    go to the separable linear solve because the model declares them linear_parameters."""
    m = _play_model(play_preset)
    t = np.arange(161) * 1e-3
    u = 2e6 * np.sin(2 * np.pi * 8 * t) + 3e5 * np.sin(2 * np.pi * 19 * t)
    y = m.simulate(t, u).outputs[0]
    rec = hk.calibrate.Record(inputs=u[None, :], outputs=y[None, :], timepts=t, initial_state="relaxed")
    start = {"radius_step": 3.5e5, "linear_gain": 2e-8, "offset": 0.002}
    prob = hk.calibrate.FitProblem(rec, play_preset, fit=list(start), start=start, range_margin=None)
    assert {s.name for s in prob.linear} == {"linear_gain", "offset"}
    res = hk.calibrate.fit(prob)
    assert res.success
    assert_allclose([res.values[n] for n in start], [5e5, 3e-8, 0.01], rtol=1e-6)
    assert res.preset.kind == "play" and isinstance(res.preset.material, PlayMaterial)
