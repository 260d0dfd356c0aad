from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit import Ferroelectric90, GridParams
from hemkit.controllers.optimal import (
    ControlParameterization,
    RodStrainPlant,
    TrackingProblem,
    solve_tracking,
)
from hemkit.exceptions import ParameterError
from hemkit.uq import LogNormal, Normal, TruncatedNormal, Uniform, fit_polynomial_chaos, monte_carlo

from .tolerances import ADJOINT_VS_FD_RTOL, KERNEL_VS_NAIVE

GRID = GridParams(8, 8)


@pytest.fixture(scope="module")
def plant():
    return RodStrainPlant.from_preset(grid=GRID)


def small_problem(plant, basis="constant", **kw):
    ctrl = ControlParameterization(0.5, 10, dt=0.01, basis=basis)
    t = ctrl.timepts
    ref = plant.simulate(ctrl.dt, 0.5e6 + 0.25e6 * np.sin(2 * np.pi * 2 * t))["strain"]
    return TrackingProblem(plant, ctrl, ref, **kw)


def test_forward_kernel_matches_the_model(plant):
    t = 0.01 * np.arange(80)
    u = 0.5e6 + 0.25e6 * np.sin(2 * np.pi * t) - 1.6e6 * (t > 0.4)
    sim = plant.simulate(0.01, u)
    m = Ferroelectric90.from_preset(grid=GRID, rates="activation")
    r = m.simulate(t, u, m.initial_state("poled"))
    assert_allclose(sim["sum_diff"], r.integrals[0], **KERNEL_VS_NAIVE)
    assert_allclose(sim["material_strain"], r.strain, **KERNEL_VS_NAIVE)
    a, b = plant.actuator.coefficients(plant.material.elastic_compliance)
    y = np.zeros(t.size)
    for n in range(1, t.size):  # implicit Euler of dy/dt = a y + b eps written out
        y[n] = (y[n - 1] + 0.01 * b * r.strain[n]) / (1 - 0.01 * a)
    assert_allclose(sim["strain"], y, rtol=1e-12, atol=1e-18)


def fd_gradient(problem, x, idx, step=20.0):
    out = []
    for i in idx:
        e = np.zeros_like(x)
        e[i] = step
        out.append((problem.evaluate(x + e, gradient=False).value
                    - problem.evaluate(x - e, gradient=False).value) / (2 * step))  # fmt: skip
    return np.array(out)


@pytest.mark.parametrize(
    "basis, kw",
    [
        ("constant", {}),
        ("linear", {"final_weight": 0.3, "effort_weight": 1e-6}),
        ("constant", {"uncertain": {"relaxation_time": Normal(0.07, 0.007)}, "objective": "var", "c2": 1e5}),
        ("linear", {"uncertain": {"piezoelectric_constant": Normal(3.74e-10, 3e-11)}, "objective": "std",
                    "c2": 3.0, "final_weight": 0.2}),
        ("constant", {"uncertain": {"remanence_strain_delta": Uniform(6e-4, 7e-4),
                                    "piezoelectric_constant": Normal(3.74e-10, 2e-11)}, "order": 2}),
        ("constant", {"uncertain": {"relaxation_time": Normal(0.07, 0.007),
                                    "interaction_std": Normal(2.5e5, 2e4),
                                    "remanence_strain_delta": Normal(6.6e-4, 3e-5)}, "objective": "var",
                                    "sparse_level": 2, "nested": True, "c2": 1e4}),
    ],
)  # fmt: skip
def test_adjoint_gradient_matches_finite_differences(plant, basis, kw):
    prob = small_problem(plant, basis, **kw)
    rng = np.random.default_rng(3)
    x = rng.uniform(-1.8e6, 1.8e6, prob.control.n_params)
    g = prob.evaluate(x).gradient
    idx = [0, 3, prob.control.n_params - 1]
    fd = fd_gradient(prob, x, idx)
    assert_allclose(g[idx], fd, rtol=ADJOINT_VS_FD_RTOL)


def test_parameterization_bases():
    c = ControlParameterization(1.0, 4, dt=0.05)
    assert c.steps_per_piece == 5 and c.n_times == 21
    assert_allclose(c.field([1, 2, 3, 4])[[0, 1, 5, 6, 20]], [1, 1, 1, 2, 4])
    lin = ControlParameterization(1.0, 4, dt=0.05, basis="linear")
    assert lin.n_params == 5
    assert_allclose(lin.field([0, 1, 1, 0, 2])[[0, 2, 5, 15, 20]], [0, 0.4, 1, 0, 2])
    assert_allclose(lin.project(lin.field([0, 1, 1, 0, 2])), [0, 1, 1, 0, 2], atol=1e-12)


def test_optimiser_reduces_the_cost_and_respects_bounds(plant):
    prob = small_problem(plant, field_bounds=(-1e6, 1.5e6), rate_bound=2e7)
    res = solve_tracking(prob, maxiter=30)
    assert res.value < 0.2 * res.initial_value
    assert res.params.min() >= -1e6 and res.params.max() <= 1.5e6
    rates = np.abs(np.diff(res.params)) / 0.05
    assert rates.max() <= 2e7 * (1 + 1e-6)


def test_infeasible_reference_saturates_at_the_bound(plant):
    prob = small_problem(plant)
    big = TrackingProblem(plant, prob.control, 3 * prob.reference)
    res = solve_tracking(big, maxiter=30)
    assert np.isclose(res.params, 2e6).sum() >= 8  # the field sits at E_max
    assert res.value > 0.3 * res.initial_value


def test_collocation_results_identical_on_every_executor(plant):
    from concurrent.futures import ThreadPoolExecutor

    kw = {"uncertain": {"piezoelectric_constant": Normal(3.74e-10, 2e-11)}, "objective": "var"}
    x = np.linspace(-1e6, 1.5e6, 10)
    ref = small_problem(plant, executor="serial", **kw).evaluate(x)
    with ThreadPoolExecutor(2) as pool:
        thr = small_problem(plant, executor=pool, **kw).evaluate(x)
    dflt = small_problem(plant, **kw).evaluate(x)
    for other in (thr, dflt):
        assert other.value == ref.value
        np.testing.assert_array_equal(other.gradient, ref.gradient)


def test_dask_local_cluster_identical_to_serial(plant):
    from dask.distributed import Client, LocalCluster

    kw = {"uncertain": {"relaxation_time": Normal(0.07, 0.007)}, "objective": "var"}
    x = np.linspace(-1e6, 1.5e6, 10)
    ref = small_problem(plant, executor="serial", **kw).evaluate(x)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cl:
        with Client(cl) as client:
            got = small_problem(plant, executor=client, **kw).evaluate(x)
    assert got.value == ref.value
    np.testing.assert_array_equal(got.gradient, ref.gradient)


def _final_strain(piezoelectric_constant):
    p = RodStrainPlant.from_preset(grid=GRID).replace(piezoelectric_constant=piezoelectric_constant)
    t = 0.01 * np.arange(31)
    return p.simulate(0.01, 0.8e6 - 1.2e6 * (t > 0.15))["strain"][[10, -1]]


def test_gpc_agrees_with_monte_carlo(plant):
    d = {"piezoelectric_constant": Normal(3.74e-10, 3e-11)}
    prob = TrackingProblem(plant, ControlParameterization(0.3, 3, dt=0.01), np.zeros(31), uncertain=d)
    vals = np.array([_final_strain(**p) for p in prob.node_parameters()])
    pce = fit_polynomial_chaos(prob.rule, vals, ["hermite"], 3)
    mc = monte_carlo(_final_strain, d, 400, np.random.default_rng(5), executor="serial")
    assert np.all(np.abs(pce.mean - mc.mean) < 3 * mc.mean_halfwidth / 1.96)  # 3 standard errors
    assert np.all(np.abs(pce.variance - mc.variance) < 3 * mc.variance_halfwidth / 1.96)


def test_bad_input(plant):
    with pytest.raises(ParameterError, match="not divisible"):
        ControlParameterization(1.0, 3, dt=0.1)
    with pytest.raises(ParameterError, match="unknown parameter 'tau'"):
        small_problem(plant, uncertain={"tau": Normal(0.07, 0.01)})
    with pytest.raises(ParameterError, match="std must be > 0"):
        small_problem(plant, uncertain={"relaxation_time": Normal(0.07, -0.01)})
    with pytest.raises(ParameterError, match=r"start\[0\].*outside field_bounds"):
        solve_tracking(small_problem(plant, field_bounds=(0.0, 1e6)), start=np.full(10, -5e5))
    with pytest.raises(ParameterError, match=r"relaxation_time must be > 0") as exc:
        small_problem(plant, uncertain={"relaxation_time": Normal(0.07, 0.05)})  # nodes below 0
    z = -2.3344142183389773  # the lowest 4-point Gauss-Hermite node (probabilists')
    msg = str(exc.value)
    assert "collocation node 1 of 4" in msg and "is a quadrature node of the given distribution" in msg
    assert f"relaxation_time = {0.07 + 0.05 * z:.4g}" in msg and "LogNormal" in msg
    with pytest.raises(ParameterError, match="reference must have"):
        TrackingProblem(plant, ControlParameterization(0.5, 10, dt=0.01), np.zeros(7))
    with pytest.raises(ParameterError, match="control basis"):
        ControlParameterization(1.0, 4, basis="spline")


def _cli(*args):
    import os
    import subprocess
    import sys

    env = {
        **os.environ,
        "PYTHONPATH": os.path.join(os.path.dirname(__file__), "..", "src"),
        "MPLBACKEND": "Agg",
    }
    return subprocess.run(
        [sys.executable, "-m", "hemkit.cli", *args], capture_output=True, text=True, env=env
    )


def test_cli_optimize_writes_results_and_rejects_bad_specs(tmp_path):
    import json

    spec = tmp_path / "p.toml"
    spec.write_text(
        "[grid]\nn_coercive = 8\nn_interaction = 8\n[control]\nhorizon = 0.2\nn_pieces = 4\ndt = 0.01\n"
        "[cost]\nobjective = 'var'\n[uncertain]\npiezoelectric_constant = { normal = [3.74e-10, 2e-11] }\n"
        "[collocation]\norder = 2\n[solver]\nmaxiter = 5\n"
    )
    r = _cli("optimize", str(spec), "--out", str(tmp_path / "o"))  # pipes, not a terminal: no progress
    assert r.returncode == 0, r.stderr
    assert "iteration" not in r.stderr and "solving" not in r.stderr and "iteration 1," not in r.stdout
    assert r.stdout.startswith("J = ")
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["value"] < summary["initial_value"]
    assert (tmp_path / "o" / "optimal_control.png").exists()
    assert len((tmp_path / "o" / "optimal_control.csv").read_text().splitlines()) == 22
    bad = tmp_path / "bad.toml"
    bad.write_text("[control]\nhorizon = 0.2\n[cost]\nobjective = 'median'\n")
    r = _cli("optimize", str(bad), "--out", str(tmp_path / "o2"))
    assert r.returncode == 2 and r.stderr.startswith("hemkit: error:") and "objective" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("name", ["hemkit.uq.quadrature", "hemkit.uq.montecarlo"])
def test_docstring_examples(name):
    import doctest
    import importlib

    res = doctest.testmod(importlib.import_module(name), extraglobs={"np": np})
    assert res.attempted > 0 and res.failed == 0


def test_plant_replace_agrees_with_the_model_contract(plant):
    t = 0.01 * np.arange(40)
    u = 0.5e6 - 1.4e6 * (t > 0.2)
    new = {"relaxation_time": 0.05, "piezoelectric_constant": 4e-10, "coercive_log_std": 0.3}
    sim = plant.replace(**new).simulate(0.01, u)
    m = Ferroelectric90.from_preset(grid=GRID, rates="activation").replace(**new)
    r = m.simulate(t, u, m.initial_state("poled"))
    assert_allclose(sim["material_strain"], r.strain, **KERNEL_VS_NAIVE)
    k, mm = m.output_coefficients()  # strain row: [c0, 0, eps_Delta] + u [0, d, 0]
    assert_allclose([k[1, 0], mm[1, 1], k[1, 2]],
                    [sim["material_strain"][0] - 4e-10 * u[0] * sim["sum_diff"][0]
                     - plant.material.remanence_strain_delta * sim["sum_total"][0], 4e-10,
                     plant.material.remanence_strain_delta], rtol=1e-12)  # fmt: skip


def test_process_pool_receives_plain_parameters(plant):
    """Workers in other processes get pickled dataclasses and arrays, and the same numbers."""
    import pickle
    from concurrent.futures import ProcessPoolExecutor

    assert len(pickle.dumps(plant)) < 4000  # parameters only: no grid arrays, no compiled code
    kw = {"uncertain": {"relaxation_time": Normal(0.07, 0.007)}, "objective": "var"}
    x = np.linspace(-1e6, 1.5e6, 10)
    ref = small_problem(plant, executor="serial", **kw).evaluate(x)
    with ProcessPoolExecutor(2) as pool:
        got = small_problem(plant, executor=pool, **kw).evaluate(x)
    assert got.value == ref.value
    np.testing.assert_array_equal(got.gradient, ref.gradient)


def test_positive_distributions_keep_every_node_in_the_support(plant):
    """The seed's tau = N(0.07, 0.07) fails; its lognormal and truncated-normal versions run."""
    with pytest.raises(ParameterError, match="quadrature node of the given distribution"):
        small_problem(plant, uncertain={"relaxation_time": Normal(0.07, 0.07)})
    for d in (LogNormal.from_mean_std(0.07, 0.07), TruncatedNormal(0.07, 0.07, 0.0)):
        prob = small_problem(plant, uncertain={"relaxation_time": d})
        taus = np.array([p["relaxation_time"] for p in prob.node_parameters()])
        assert np.all(taus > 0) and prob.rule.n_nodes == 4
        assert prob.rule.weights @ taus == pytest.approx(d.mean, rel=0.05)  # 4-point rule, mapped


def test_std_objective_is_the_norm_of_the_standard_deviation(plant):
    """J_std = c1 ||avg|| + c2 ||sd|| with sd computed by hand from the node strains."""
    d = {"piezoelectric_constant": Normal(3.74e-10, 3e-11)}
    prob = small_problem(plant, uncertain=d, objective="std", c2=3.0, final_weight=0.2)
    x = np.linspace(-5e5, 1.5e6, prob.control.n_params)
    o = prob.evaluate(x, gradient=False)
    y = np.array([plant.replace(**p).simulate(prob.control.dt, prob.control.field(x))["strain"]
                  for p in prob.node_parameters()])  # fmt: skip
    w = prob.rule.weights
    err = y - prob.reference
    avg = w @ err
    sd = np.sqrt(w @ (err - avg) ** 2)
    h = prob.control.dt

    def norm(v):
        return np.sqrt(h * np.sum(v[1:] ** 2) + 0.2 * v[-1] ** 2)

    assert o.value == pytest.approx(norm(avg) + 3.0 * norm(sd), rel=1e-10)
    assert 3.0 * norm(sd) > 0.1 * norm(avg)  # both terms matter at these values
    pv = small_problem(plant, uncertain=d, objective="var", c2=3.0, final_weight=0.2)
    var = pv.evaluate(x, gradient=False)
    assert var.value == pytest.approx(norm(avg) + 3.0 * norm(sd**2), rel=1e-10) and var.value < o.value


def test_spec_names_the_model_with_model_and_keeps_preset_as_alias(tmp_path):
    from hemkit.controllers.optimal import problem_from_spec

    base = {"grid": {"n_coercive": 8, "n_interaction": 8}, "control": {"horizon": 0.1, "n_pieces": 2}}
    # a 90-degree TOML file with a different piezoelectric constant: the plant must come from it
    src = (Path(hk.__file__).parent / "presets" / "pzt_90deg_smith2005.toml").read_text(encoding="utf-8")
    assert "piezoelectric_constant" in src
    new = [ln if not ln.strip().startswith("piezoelectric_constant") else "piezoelectric_constant = 1e-10"
           for ln in src.splitlines()]
    other = tmp_path / "other.toml"
    other.write_text("\n".join(new) + "\n", encoding="utf-8")
    by_model, _ = problem_from_spec({**base, "model": str(other)})
    by_preset, _ = problem_from_spec({**base, "preset": str(other)})
    default, _ = problem_from_spec(base)
    assert by_model.plant.material.piezoelectric_constant == 1e-10
    assert by_preset.plant.material.piezoelectric_constant == 1e-10
    assert default.plant.material.piezoelectric_constant != 1e-10
    with pytest.raises(hk.ParameterError, match="give the model once"):
        problem_from_spec({**base, "model": str(other), "preset": "pzt_90deg_smith2005"})


def test_rod_strain_plant_needs_the_90_degree_material_and_an_actuator(tmp_path):
    from hemkit.plants import RodStrainPlant

    assert RodStrainPlant.from_preset("pzt_90deg_smith2005", grid=GridParams(8, 8)) is not None
    with pytest.raises(ParameterError, match="must be a ferro90 model with an \\[actuator\\] section"):
        RodStrainPlant.from_preset("pzt_180deg_smith2005")
    src = (Path(hk.__file__).parent / "presets" / "pzt_90deg_smith2005.toml").read_text(encoding="utf-8")
    head, sep, _ = src.partition("[actuator]")
    assert sep  # the preset has the section this test removes
    bare = tmp_path / "no_actuator.toml"
    bare.write_text(head, encoding="utf-8")
    with pytest.raises(ParameterError, match="must be a ferro90 model with an \\[actuator\\] section"):
        RodStrainPlant.from_preset(str(bare))


def test_progress_reports_every_iteration_with_its_cost(plant):
    prob = small_problem(plant)
    calls, iterates = [], []
    res = solve_tracking(prob, maxiter=6, progress=lambda k, cost: calls.append((k, cost)),
                         callback=lambda z: iterates.append(z.copy()))  # fmt: skip
    assert res.n_iterations >= 2
    assert [k for k, _ in calls] == list(range(1, res.n_iterations + 1))
    assert len(iterates) == len(calls)
    for (_, cost), z in zip(calls, iterates, strict=True):  # the cost at that iterate, in SI units
        assert_allclose(cost, prob.evaluate(z * 1e6, gradient=False).value, rtol=1e-12)
    costs = np.array([c for _, c in calls])
    assert np.all(np.diff(costs) <= 0) and costs[0] < res.initial_value  # L-BFGS-B decreases J
    assert_allclose(costs[-1], res.value, rtol=1e-12)


def _optimize_spec(tmp_path, maxiter=4):
    spec = tmp_path / "p.toml"
    spec.write_text(
        "[grid]\nn_coercive = 8\nn_interaction = 8\n[control]\nhorizon = 0.5\nn_pieces = 10\ndt = 0.01\n"
        f"[solver]\nmaxiter = {maxiter}\n"
    )
    return spec


@pytest.mark.slow
def test_cli_optimize_shows_progress_on_a_terminal(tmp_path):
    """The other side of the non-terminal check in test_cli_optimize_writes_results_...: a pty."""
    import os
    import pty
    import re
    import subprocess
    import sys

    spec = _optimize_spec(tmp_path)
    master, slave = pty.openpty()
    env = {**os.environ, "PYTHONPATH": str(Path(hk.__file__).parents[1]), "MPLBACKEND": "Agg",
           "COLUMNS": "120"}  # fmt: skip
    cmd = [sys.executable, "-m", "hemkit.cli", "optimize", str(spec), "--out", str(tmp_path / "t")]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=slave, env=env)
    os.close(slave)
    seen = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except OSError:
            break
        if not chunk:
            break
        seen += chunk
    p.wait()
    os.close(master)
    assert p.returncode == 0
    assert re.search(rb"iteration \d+, J = \d\.\d{4}e", seen), seen[-400:]
