"""Sampled-data closed loop: engines, the implicit coupling, the (4.8) band, export, errors."""

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit.controllers import (
    BoundaryLayerController,
    ControllerBase,
    SlidingModeController,
    SuperTwistingController,
)
from hemkit.inverse import InverseCompensator
from hemkit.loops.sliding_mode import build_sliding_mode_models, simulate_closed_loop

from .control_setup import DT, ENGINE_AGREEMENT, ITERATION_AGREEMENT, models, reference


def _run(ctrl, **kw):
    n = kw.setdefault("control_every", 10)
    plant, inv, rod = models(control_every=n)
    t, yd, dyd = reference(plant, rod, kw.pop("n_steps", 300))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)  # non-convergence is flagged, tested below
        return simulate_closed_loop(plant, rod, ctrl(rod), t, yd, reference_derivative=dyd, inverse_model=inv,
                                    **kw)  # fmt: skip


LAWS = {
    "sign": lambda rod: SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.05),
    "layer": lambda rod: BoundaryLayerController(rod, lam=10.0, eta=1e-3, e_max=0.05, phi=2e-6),
    "twist": lambda rod: SuperTwistingController(rod, lam=10.0, alpha=0.05, beta=50.0),
}


@pytest.mark.parametrize("law", sorted(LAWS))
@pytest.mark.parametrize(
    "opts",
    [{}, {"coupling": "explicit"}, {"method": "secant", "quantize_field": False},
     {"noise_std": 1e-7, "seed": 3, "delay": 2}, {"discretization": "zoh", "control_every": 1}],
)  # fmt: skip
def test_compiled_loop_equals_python_loop(law, opts):
    a = _run(LAWS[law], **opts)
    b = _run(LAWS[law], engine="python", **opts)
    assert a.engine == "compiled" and b.engine == "python"
    # with an unquantized field the iterates carry the inverse's rounding (the two engines reach the
    # same search through different compiled callers): agreement to the iteration tolerance
    tol = ENGINE_AGREEMENT if opts.get("quantize_field", True) else ITERATION_AGREEMENT
    for name in ("outputs", "material_strain", "field", "control", "surface"):
        assert_allclose(getattr(a, name), getattr(b, name), **tol, err_msg=name)
    np.testing.assert_array_equal(a.iterations, b.iterations)
    np.testing.assert_array_equal(a.flags, b.flags)


@pytest.mark.slow
def test_engines_agree_on_the_published_grid():
    """The seed's 80 x 80 set-up, 1000 steps: compiled and Python loops give the same run."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        plant, inv, rod = build_sliding_mode_models(dt=DT, control_every=10)
        t = DT * np.arange(1000)
        yd = 1e-4 * np.sin(20 * np.pi * t) + 3e-4
        dyd = 1e-4 * 20 * np.pi * np.cos(20 * np.pi * t)
        ctrl = SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.56184)
        runs = [simulate_closed_loop(plant, rod, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv,
                                     engine=e) for e in ("compiled", "python")]  # fmt: skip
    assert_allclose(runs[0].outputs, runs[1].outputs, **ENGINE_AGREEMENT)
    np.testing.assert_array_equal(runs[0].flags, runs[1].flags)


def test_loop_is_reproducible_and_resets_the_controller():
    plant, inv, rod = models()
    t, yd, dyd = reference(plant, rod, 200)
    c = LAWS["twist"](rod)
    r1 = simulate_closed_loop(plant, rod, c, t, yd, reference_derivative=dyd, inverse_model=inv)
    r2 = simulate_closed_loop(plant, rod, c, t, yd, reference_derivative=dyd, inverse_model=inv)
    np.testing.assert_array_equal(r1.outputs, r2.outputs)
    np.testing.assert_array_equal(r1.field, r2.field)


def test_implicit_fixed_point_against_brute_force():
    """First update with a continuous law: the loop's y_1 is the root of g(y) - y."""
    plant, inv, rod = models()
    t, yd, dyd = reference(plant, rod, 20)
    make = LAWS["layer"]
    r = simulate_closed_loop(plant, rod, make(rod), t, yd, reference_derivative=dyd, inverse_model=inv,
                             quantize_field=False, rtol=1e-15, xtol=0.0, max_iter=500)  # fmt: skip
    assert r.success and r.iterations[1] > 3  # slow contraction (~0.92 per iteration)
    phi, gam = rod.discretize(DT)
    y0 = yd[0]

    def g(y):
        ctrl = make(rod)
        u, _, _ = ctrl.evaluate(t[1], (yd[1], dyd[1]), y)
        e = InverseCompensator(inv, initial_state="poled", output="strain").step(u)
        eps = plant.step(e, plant.initial_state("poled"))[0][1]
        return float(phi[0, 0] * y0 + gam[0] * eps)

    lo, hi = y0 - 5e-5, y0 + 5e-5
    assert g(lo) - lo > 0 > g(hi) - hi
    for _ in range(200):  # bisection on the strictly decreasing g(y) - y
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(mid) - mid > 0 else (lo, mid)
    assert r.outputs[1] == pytest.approx(0.5 * (lo + hi), rel=1e-12, abs=1e-19)


def test_fixed_point_satisfies_implicit_euler_with_the_law():
    """At converged updates (N = 1): (y_{k+1} - y_k)/h = dy_d - lam y2 - K sat(s/phi) + b e (4.9)."""
    r = _run(LAWS["layer"], control_every=1, quantize_field=False, rtol=1e-15, max_iter=500, n_steps=60)
    assert r.success
    c = LAWS["layer"](models(control_every=1)[2])
    y2 = r.tracking_error
    w = -c.gain * np.clip(r.surface / c.phi, -1, 1)
    rhs = r.reference_derivative - c.lam * y2 + w + r.actuator_gain * r.inversion_error
    assert_allclose(np.diff(r.outputs) / DT, rhs[1:], rtol=1e-9, atol=1e-12)


def test_surface_reaches_and_stays_in_the_band():
    """(4.8): |s| falls by >= h eta per step outside the band, then stays within h K + |delta|."""
    plant, inv, rod = models(control_every=1)
    t, yd, dyd = reference(plant, rod, 300)
    c = SlidingModeController(rod, lam=10.0, eta=0.01, e_max=0.02)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)  # no fixed point inside the band (sign law)
        r = simulate_closed_loop(plant, rod, c, t, yd, reference_derivative=dyd, inverse_model=inv,
                                 control_every=1, quantize_field=False,
                                 initial_output=yd[0] - 1e-5)  # fmt: skip
    assert r.max_abs_be <= c.e_max  # the premise of (4.12)
    s = np.abs(r.trajectory_surface(c.lam))
    delta = np.abs(DT * dyd[1:] - np.diff(yd)).max()  # reference increment vs h dy_d
    band = DT * c.gain + delta + DT * r.max_abs_be
    inside = np.nonzero(s <= band)[0]
    assert inside.size and inside[0] > 2  # starts outside (s0 = 1e-5 > band = 3e-6)
    k0 = inside[0]
    assert np.all(s[1 : k0 + 1] <= s[:k0] - DT * c.eta)  # reaching at rate >= eta
    assert np.all(s[k0:] <= band)  # and it stays


def test_results_and_export(tmp_path):
    r = _run(LAWS["sign"], n_steps=100)
    ch = r.chatter()
    assert set(ch) >= {"field_total_variation", "field_reversals_per_s", "rms_tracking_error"}
    assert ch["field_total_variation"] == pytest.approx(np.abs(np.diff(r.field[1:])).sum())
    assert r.update.sum() == 10 and np.isnan(r.control[0])
    p = r.to_csv(tmp_path / "loop.csv")
    data = np.genfromtxt(p, delimiter=",", names=True)
    assert_allclose(data["output"], r.outputs, rtol=1e-15)
    from scipy.io import loadmat

    m = loadmat(r.to_mat(tmp_path / "loop.mat"))
    assert_allclose(m["field_V_per_m"].ravel(), r.field)


class _Proportional(ControllerBase):
    """u = y_d + k (y_d - y): a user controller in plain Python."""

    def __init__(self, k):
        self.k = k
        self._initial = np.zeros(1)
        self.reset()

    def step(self, t, reference, measurement):
        self._state = self._state + 1.0
        return reference[0] + self.k * (reference[0] - measurement), {"calls": float(self._state[0])}


def test_python_controller_runs_in_the_python_loop():
    plant, inv, rod = models()
    t, yd, dyd = reference(plant, rod, 100)
    r = simulate_closed_loop(plant, rod, _Proportional(0.5), t, yd, inverse_model=inv, coupling="explicit")
    assert r.engine == "python" and np.isnan(r.surface[-1])
    assert np.abs(r.tracking_error).max() < np.abs(yd - yd.mean()).max()
    with pytest.raises(hk.ParameterError, match="engine='compiled'"):
        simulate_closed_loop(plant, rod, _Proportional(0.5), t, yd, inverse_model=inv, engine="compiled")


def test_bad_input():
    plant, inv, rod = models()
    t, yd, dyd = reference(plant, rod, 50)
    c = LAWS["sign"](rod)
    kw = {"inverse_model": inv}
    with pytest.raises(hk.ParameterError, match="not a multiple of the plant step"):
        simulate_closed_loop(plant, rod, c, t, yd, control_period=1.5e-4, **kw)
    with pytest.raises(hk.ParameterError, match="outside the output range"):
        simulate_closed_loop(plant, rod, c, t, yd + 1e-2, **kw)
    with pytest.raises(hk.ParameterError, match="outside the output range"):
        simulate_closed_loop(plant, rod, c, t, yd - 2e-3, **kw)
    with pytest.raises(hk.ParameterError, match="inverse_model.dt"):
        simulate_closed_loop(plant, rod, c, t, yd, control_every=5, **kw)
    with pytest.raises(hk.ParameterError, match="pass inverse_model"):
        simulate_closed_loop(plant, rod, c, t, yd)
    with pytest.raises(hk.ParameterError, match="unknown coupling"):
        simulate_closed_loop(plant, rod, c, t, yd, coupling="semi", **kw)
    with pytest.raises(hk.ParameterError, match="uniform"):
        simulate_closed_loop(plant, rod, c, t * 1.5, yd, **kw)
    with pytest.raises(hk.ParameterError, match="reference has"):
        simulate_closed_loop(plant, rod, c, t, yd[:-1], **kw)
    with pytest.raises(hk.ParameterError, match="max_iter"):
        simulate_closed_loop(plant, rod, c, t, yd, max_iter=0, **kw)
    with pytest.raises(hk.ParameterError, match="reset"):
        simulate_closed_loop(plant, rod, object(), t, yd, **kw)

    class _NoSnapshot:
        def reset(self):
            pass

        def step(self, t, reference, measurement):
            return reference[0], {}

    with pytest.raises(hk.ParameterError, match="snapshot"):
        simulate_closed_loop(plant, rod, _NoSnapshot(), t, yd, **kw)


def test_control_cli(tmp_path):
    import subprocess
    import sys

    spec = tmp_path / "spec.toml"
    spec.write_text('[plant]\ngrid = 8\n[controller]\nlaw = "saturation"\nphi = 5e-6\n'
                    '[loop]\ncoupling = "explicit"\n[reference]\nduration = 0.01\noffset = 1e-5\n'
                    'amplitude = 1e-6\n', encoding="utf-8")  # fmt: skip
    cmd = [sys.executable, "-m", "hemkit.cli", "control", str(spec), "--out", str(tmp_path / "o"), "--mat"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "o" / "control.csv").is_file() and (tmp_path / "o" / "control.mat").is_file()
    assert "BoundaryLayerController" in r.stdout
    # offset 1e-5 is far below the poled E = 0 strain: every update saturates, said in one sentence
    assert "the inverse saturated on 10 of 10 updates in 1 window" in r.stdout
    assert "no unsaturated step" in r.stdout
    spec.write_text("[plant]\ngrid = 8\n[reference]\nduration = 0.02\noffset = 4e-4\n", encoding="utf-8")
    r = subprocess.run(cmd + ["--overwrite"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "SlidingModeController" in r.stdout, r.stderr
    assert "NOT tracked" not in r.stdout and "warning" not in r.stderr  # reachable: nothing to say
    # the seed's reference on a small grid: one plain sentence, and anti-windup from the spec
    spec.write_text("[plant]\ngrid = 8\n[controller]\nanti_windup = true\n[reference]\nduration = 0.1\n",
                    encoding="utf-8")  # fmt: skip
    r = subprocess.run(cmd + ["--overwrite"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "anti_windup=True" in r.stdout and "saturated" not in r.stderr
    line = [x for x in r.stdout.splitlines() if x.startswith("reference NOT tracked")]
    assert len(line) == 1 and "below the reachable minimum (held at E = 0 V/m" in line[0]
    spec.write_text("[controller]\nlaw = 'bang'\n", encoding="utf-8")
    r = subprocess.run(cmd + ["--overwrite"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and r.stderr.startswith("hemkit: error: unknown [controller] law 'bang'")
    assert "Traceback" not in r.stderr


# ---------------------------------------------------------------- results that say when they fail
def _trough_reference(plant, rod, n_steps=400, freq=50.0):
    """A sinusoid whose troughs lie below the E = 0 strain reachable from the poled state."""
    from hemkit.controllers import reachable_strain_range

    lo, _ = reachable_strain_range(plant, duration=n_steps * DT, field_max=2e6)
    t, yd, dyd = reference(plant, rod, n_steps, freq)
    amp = 0.5 * (yd.max() - yd.min())
    shift = rod.static_gain * lo + 0.5 * amp - yd.mean()  # trough = g lo - amp/2, peak = g lo + 3 amp/2
    return t, yd + shift, dyd, lo


def test_reachable_sign_law_run_is_quiet_and_counts_cycles():
    """A reachable reference: no warning although the sign law has no fixed point while sliding."""
    plant, inv, rod = models()
    t, yd, dyd = reference(plant, rod, 300)
    with warnings.catch_warnings():
        warnings.simplefilter("error", hk.HemkitWarning)
        # the seed's switching gain: K/b (5e-6) spans several field levels, no fixed point exists
        c = SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.56184)
        r = simulate_closed_loop(plant, rod, c, t, yd, reference_derivative=dyd, inverse_model=inv)
    n_upd = int(r.update.sum())
    cyc = int(((r.flags & 32) > 0).sum())  # bit 5 of the kernel's flags, counted independently
    assert r.n_infeasible == 0 and 0 < cyc == r.n_cycled <= n_upd
    assert r.success and r.n_max_iter == 0 and r.saturation_windows() == []
    assert r.message.startswith("ok") and f"{cyc} of {n_upd} updates had no fixed point" in r.message
    st = r.iteration_stats()
    assert st["cycled"] + st["max_iter"] == st["not_converged"] == r.n_not_converged


def _seed_gain(rod, anti_windup=False):
    return SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.56184, anti_windup=anti_windup)


def test_saturation_warns_with_count_windows_and_bound():
    plant, inv, rod = models()
    t, yd, dyd, lo = _trough_reference(plant, rod)
    with pytest.warns(hk.HemkitWarning, match="the inverse saturated on") as rec:
        r = simulate_closed_loop(plant, rod, _seed_gain(rod), t, yd, reference_derivative=dyd,
                                 inverse_model=inv)  # fmt: skip
    assert not any("max_iter" in str(w.message) for w in rec)  # cycles are counted, not warned about
    upd = np.nonzero(r.update)[0]
    bad = upd[(r.flags[upd] & 4) > 0]
    assert r.n_infeasible == bad.size > 0 and not r.success
    # every update asking for less than the reachable minimum is one of them, held at E = 0
    assert np.all((r.flags[upd][r.control[upd] < lo] & 4) > 0)
    assert np.all(r.field[bad] == 0.0) and np.all(r.control[bad] < r.material_strain[bad])
    # windows: naive count of runs of steps held at a saturated field
    held = np.zeros(t.size, dtype=bool)
    for i0, i1 in zip(upd, np.append(upd[1:], t.size), strict=True):
        held[i0:i1] = (r.flags[i0] & 4) > 0
    runs = [i for i in range(t.size) if held[i] and (i == 0 or not held[i - 1])]
    win = r.saturation_windows()
    assert len(win) == len(runs) >= 2  # one per trough (50 Hz over 40 ms)
    assert [a for a, _ in win] == pytest.approx(t[runs].tolist())
    text = str(rec[0].message)
    assert f"{bad.size} of {upd.size} updates in {len(runs)} windows" in text
    assert f"{bad.size} below the reachable minimum (held at E = 0 V/m" in text


def test_max_iter_is_a_warned_failure():
    """A continuous law that converges slowly (~0.92 per iteration): max_iter = 2 is a real failure."""
    plant, inv, rod = models()
    t, yd, dyd = reference(plant, rod, 40)
    kw = dict(reference_derivative=dyd, inverse_model=inv, quantize_field=False, rtol=1e-15)
    with pytest.warns(hk.HemkitWarning, match=r"hit max_iter=2 without converging"):
        r = simulate_closed_loop(plant, rod, LAWS["layer"](rod), t, yd, max_iter=2, **kw)
    assert r.n_max_iter > 0 and r.n_cycled == 0 and not r.success and "hit max_iter" in r.message
    with warnings.catch_warnings():
        warnings.simplefilter("error", hk.HemkitWarning)
        ok = simulate_closed_loop(plant, rod, LAWS["layer"](rod), t, yd, max_iter=500, **kw)
    assert ok.success and ok.n_max_iter == 0 and ok.message == "ok"


def _replay_integral(r, lam, anti_windup):
    """Surface of the explicit loop rebuilt from the recorded outputs: y1 += dt y2 unless frozen."""
    upd = np.nonzero(r.update)[0]  # the update at t_k is recorded on step k + 1
    y1, t_prev, s = 0.0, None, []
    for k in upd - 1:
        y2 = r.outputs[k] - r.reference[k]
        trial = y1 + (0.0 if t_prev is None else r.timepts[k] - t_prev) * y2
        s.append(lam * trial + y2)
        t_prev = r.timepts[k]
        if not (anti_windup and (r.flags[k + 1] & 4)):
            y1 = trial
    return np.array(s), upd


@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_anti_windup_is_conditional_integration(engine):
    plant, inv, rod = models()
    t, yd, dyd, _ = _trough_reference(plant, rod, 300)
    runs = {}
    for aw in (False, True):
        c = _seed_gain(rod, aw)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", hk.HemkitWarning)  # saturation: tested above
            runs[aw] = simulate_closed_loop(plant, rod, c, t, yd, reference_derivative=dyd, inverse_model=inv,
                                            coupling="explicit", engine=engine)  # fmt: skip
    for aw, r in runs.items():
        assert r.n_infeasible > 0
        s_right, upd = _replay_integral(r, 10.0, aw)
        s_wrong, _ = _replay_integral(r, 10.0, not aw)
        assert_allclose(r.surface[upd], s_right, rtol=1e-12, atol=1e-18)
        assert np.abs(r.surface[upd] - s_wrong).max() > 1e-3 * np.abs(s_right).max()


def test_anti_windup_engines_agree():
    plant, inv, rod = models()
    t, yd, dyd, _ = _trough_reference(plant, rod, 300)
    out = []
    for engine in ("compiled", "python"):
        c = _seed_gain(rod, True)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", hk.HemkitWarning)
            out.append(simulate_closed_loop(plant, rod, c, t, yd, reference_derivative=dyd, inverse_model=inv,
                                            engine=engine))  # fmt: skip
    assert_allclose(out[0].outputs, out[1].outputs, **ENGINE_AGREEMENT)
    np.testing.assert_array_equal(out[0].flags, out[1].flags)
    with pytest.raises(hk.ParameterError, match="anti_windup must be True or False"):
        SlidingModeController(models()[2], lam=10.0, eta=1e-3, e_max=0.05, anti_windup="yes")


def test_default_plant_is_the_presets_model():
    """build_sliding_mode_models keeps the preset's grid: its table equals the untabled model."""
    from hemkit.models import Ferroelectric90

    g = hk.GridParams(12, 12)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        plant, _, _ = build_sliding_mode_models(grid=g, dt=DT)
        shifted, _, _ = build_sliding_mode_models(grid=g, dt=DT, table="shifted")
        ref = Ferroelectric90.from_preset("pzt_90deg_smith2005", grid=g, dt=DT)
    t = DT * np.arange(200)
    e = np.round(4e5 * (1 - np.cos(2 * np.pi * 25 * t)) / 15625) * 15625  # on the field levels
    eps = ref.simulate(t, e, "poled").strain
    assert_allclose(plant.simulate(t, e, "poled").strain, eps, rtol=0, atol=1e-15)
    assert np.abs(shifted.simulate(t, e, "poled").strain - eps).max() > 1e-9  # truncated E_I grid
