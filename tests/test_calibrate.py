"""Calibration: records, parameter specs, separable least squares, recovery, nuisance terms."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit.calibrate import FitParameter, FitProblem, Nuisance, Record, fit, read_record, record_from_charge
from hemkit.exceptions import ParameterError

from .tolerances import RECOVERY_SIGMAS, STATES_VS_SIMULATE

P180 = "pzt_180deg_smith2005"
P90 = "pzt_90deg_smith2005"
PSMA = "sma_niti_illustrative"


def quasi_static_loop(n=200):
    s = np.linspace(0.0, 1.0, n)
    return 1.8e6 * np.sin(4 * np.pi * s) * np.minimum(1.0, 0.3 + s)


def recover(preset, records, truth, start, noise, seed=3, **options):
    """Fit synthetic data from the fit's own discretized model at ``truth``; return the result."""
    prob0 = FitProblem(records, preset, list(truth), start=start, **options)
    prob = prob0.with_records(prob0.synthetic_records(truth, noise, seed=seed))
    return fit(prob)


def assert_recovered(res, truth):
    for name, value in truth.items():
        err = abs(res.values[name] - value)
        assert err < RECOVERY_SIGMAS * res.std[name], (name, res.values[name], value, res.std[name])
        lo, hi = res.intervals[name]
        assert lo < res.values[name] < hi


# ---------------------------------------------------------------------------- synthetic recovery


def test_recovery_180_athermal_slow_input():
    u = quasi_static_loop(300)
    rec = Record(u, np.zeros(u.size))  # no time base: slow-input rule
    truth = dict(
        remanence_polarization=0.3,
        inverse_susceptibility=1.0308e7,
        coercive_mean=7.581e5,
        coercive_log_std=0.3387,
        interaction_std=1.2217e5,
    )
    start = dict(
        remanence_polarization=0.26,
        inverse_susceptibility=1.25e7,
        coercive_mean=6.6e5,
        coercive_log_std=0.39,
        interaction_std=1.45e5,
    )
    res = recover(P180, rec, truth, start, 2e-3, grid=8, rates="athermal", method="slow_input")
    assert res.success
    assert res.problem.n_nonlinear == 3  # P_R and 1/eta are solved linearly
    assert res.problem._weights_only  # density-only: stored histories reused
    assert_recovered(res, truth)
    assert res.sigma["polarization"] == pytest.approx(2e-3, rel=0.2)


def test_recovery_180_thermal():
    t = np.linspace(0.0, 2.0, 300)
    rec = Record(1.8e6 * np.sin(2 * np.pi * t), np.zeros(t.size), timepts=t)
    truth = dict(
        remanence_polarization=0.3,
        thermal_beta=3.75e-3,
        coercive_mean=7.581e5,
        interaction_std=1.2217e5,
        relaxation_time=0.07,
    )
    start = dict(
        remanence_polarization=0.27,
        thermal_beta=4.5e-3,
        coercive_mean=7.0e5,
        interaction_std=1.4e5,
        relaxation_time=0.05,
    )
    res = recover(P180, rec, truth, start, 3e-3, grid=8)
    assert res.problem.rates == "thermal"
    assert_recovered(res, truth)


def test_recovery_90_strain():
    t = np.linspace(0.0, 1.0, 300)
    rec = Record(
        1.9e6 * np.sin(2 * np.pi * t), np.zeros(t.size), ("strain",), timepts=t, initial_state="depoled"
    )
    truth = dict(coercive_mean=1.2e5, interaction_std=2.5e5, remanence_strain_90=-2e-4)
    start = dict(coercive_mean=1.05e5, interaction_std=2.2e5, remanence_strain_90=-1.7e-4)
    res = recover(P90, rec, truth, start, 5e-6, grid=16)  # 8x8 is too coarse: a rough, non-convex cost
    assert_recovered(res, truth)


def test_recovery_sma_joint_records():
    t = np.linspace(0.0, 20.0, 300)
    temp = 335.0 + 55.0 * np.cos(2 * np.pi * t / 20.0)
    recs = [
        Record(
            np.vstack([np.full(t.size, s), temp]),
            np.zeros(t.size),
            ("strain",),
            timepts=t,
            initial_state="austenite",
            name=f"s{int(s / 1e6)}",
        )
        for s in (1e8, 2e8, 3e8)
    ]
    truth = dict(
        relative_stress_mean=7e7,
        relative_stress_log_std=0.3,
        interaction_stress_std=2e7,
        stress_temperature_slope=7e6,
    )
    start = dict(
        relative_stress_mean=6.5e7,
        relative_stress_log_std=0.33,
        interaction_stress_std=2.2e7,
        stress_temperature_slope=6.5e6,
    )
    res = recover(PSMA, recs, truth, start, 5e-4, grid=8)
    assert_recovered(res, truth)


# ---------------------------------------------------------------------------- structure


@pytest.mark.parametrize(
    ("preset", "names", "inputs", "outputs", "opts"),
    [
        (P180, ["coercive_mean", "interaction_std"], None, ("polarization",), {}),
        (P90, ["coercive_log_std", "interaction_std"], None, ("polarization", "strain"), {}),
        (PSMA, ["relative_stress_mean"], "sma", ("strain",), {}),
    ],
)
def test_stored_histories_match_simulate(preset, names, inputs, outputs, opts):
    """Density-only fits reuse the cell histories: outputs equal a direct simulation."""
    t = np.linspace(0.0, 1.0, 60)
    if inputs == "sma":
        u = np.vstack([np.linspace(1e8, 3e8, t.size), 330.0 + 40 * np.cos(2 * np.pi * t)])
    else:
        u = 1.5e6 * np.sin(2 * np.pi * t)
    y = np.zeros((len(outputs), t.size))
    rec = Record(u, y, outputs, timepts=t, initial_state="austenite" if inputs == "sma" else "depoled")
    prob = FitProblem(rec, preset, names, grid=8, **opts)
    assert prob._weights_only
    z = prob.z0() + 0.05
    direct = prob.with_options()
    direct._weights_only = False
    assert_allclose(prob.predict(z), direct.predict(z), **STATES_VS_SIMULATE)


def test_separable_solution_equals_full_nonlinear_fit():
    u = quasi_static_loop(200)
    rec = Record(u, np.zeros(u.size), nuisance=Nuisance(offset=True))
    truth = dict(remanence_polarization=0.3, coercive_mean=7.581e5)
    opts = dict(grid=8, rates="athermal", method="slow_input")
    prob0 = FitProblem(rec, P180, list(truth), start=dict(coercive_mean=7e5), **opts)
    recs = prob0.synthetic_records({**truth, "offset[record:polarization]": 0.01}, 2e-3, seed=1)
    sep = fit(recs, P180, list(truth), start=dict(coercive_mean=7e5), **opts)
    full = fit(recs, P180, list(truth), start=dict(coercive_mean=7e5), linear=False, **opts)
    assert sep.problem.n_nonlinear == 1 and full.problem.n_nonlinear == 2
    for n in sep.names:
        assert sep.values[n] == pytest.approx(full.values[n], rel=1e-4, abs=1e-6)
    assert_allclose(sep.std[sep.names[0]], full.std[sep.names[0]], rtol=1e-3)
    assert sep.values["offset[record:polarization]"] == pytest.approx(
        0.01, abs=4 * sep.std["offset[record:polarization]"]
    )


def test_mixture_weights_fitted_linearly():
    t = np.linspace(0.0, 1.0, 250)
    rec = Record(
        1.9e6 * np.sin(2 * np.pi * t), np.zeros(t.size), ("polarization",), timepts=t, initial_state="depoled"
    )
    truth_w = (0.3, 0.2, 0.5)
    prob0 = FitProblem(rec, P90, ["interaction_weights"], grid=8)
    names = prob0.names
    assert names == ["interaction_weights[0]", "interaction_weights[1]"]
    assert prob0.n_nonlinear == 0
    recs = prob0.synthetic_records(dict(zip(names, truth_w[:2], strict=False)), 1e-4, seed=2)
    res = fit(recs, P90, ["interaction_weights"], grid=8)
    for k, n in enumerate(names):
        assert abs(res.values[n] - truth_w[k]) < RECOVERY_SIGMAS * res.std[n]
    w = res.preset.densities.interaction_weights
    assert sum(w) == pytest.approx(1.0) and w[2] == pytest.approx(1 - sum(res.values[n] for n in names))


def test_realistic_pv_loop_nuisance_terms_absorb_offset_drift_leakage():
    """A P-V loop like a Sawyer-Tower measurement: charge offset, leakage, drift, noise, imprint."""
    t = np.linspace(0.0, 2.0, 400)
    volts = 360.0 * np.sin(2 * np.pi * t)  # 1 Hz, 1.8 MV/m on a 0.2 mm sample
    h, area = 2e-4, 1e-4
    rec = record_from_charge(
        volts,
        np.zeros(t.size),
        thickness=h,
        area=area,
        timepts=t,
        nuisance=Nuisance(offset=True, drift=True, leakage=True, field_shift=True),
    )
    names = ["remanence_polarization", "coercive_mean"]
    prob = FitProblem(rec, P180, names, start=dict(coercive_mean=7.0e5), grid=8)
    truth = {
        "remanence_polarization": 0.3,
        "coercive_mean": 7.581e5,
        "offset[record:polarization]": 0.02,
        "drift[record:polarization]": 4e-3,
        "leakage[record]": 2e-9,
        "field_shift[record]": 5e4,
    }
    data = prob.synthetic_records(truth, 1.5e-3, seed=4)
    res = fit(prob.with_records(data))
    assert_recovered(res, truth)
    assert res.rmse["polarization"] == pytest.approx(1.5e-3, rel=0.15)
    # without the nuisance terms the same loop cannot be fitted to the noise level
    bare = fit(data[0].replace(nuisance=Nuisance()), P180, names, start=dict(coercive_mean=7.0e5), grid=8)
    assert bare.rmse["polarization"] > 5 * res.rmse["polarization"]


def test_charge_voltage_units():
    rec = record_from_charge([0.0, 100.0] * 5, [1e-5, 2e-5] * 5, thickness=1e-4, area=1e-4)
    assert_allclose(rec.inputs[0, :2], [0.0, 1e6])
    assert_allclose(rec.outputs[0, :2], [0.1, 0.2])


def test_multistart_executor_independent():
    u = quasi_static_loop(150)
    opts = dict(grid=8, rates="athermal", method="slow_input", start=dict(coercive_mean=7e5))
    prob0 = FitProblem(Record(u, np.zeros(u.size)), P180, ["coercive_mean", "coercive_log_std"], **opts)
    recs = prob0.synthetic_records({"coercive_mean": 7.581e5, "coercive_log_std": 0.3387}, 2e-3)
    a = fit(recs, P180, ["coercive_mean", "coercive_log_std"], starts=3, seed=5, **opts)
    with ThreadPoolExecutor(max_workers=1) as pool:
        b = fit(recs, P180, ["coercive_mean", "coercive_log_std"], starts=3, seed=5, executor=pool, **opts)
    assert a.starts == b.starts and len(a.starts) == 3
    assert_allclose(a.z, b.z, rtol=0, atol=0)


def test_fitted_preset_toml_round_trip(tmp_path):
    u = quasi_static_loop(120)
    opts = dict(grid=8, rates="athermal", method="slow_input")
    prob0 = FitProblem(Record(u, np.zeros(u.size)), P180, ["coercive_mean"], **opts)
    res = fit(prob0.with_records(prob0.synthetic_records({"coercive_mean": 7.3e5}, 1e-3)))
    path = tmp_path / "fitted.toml"
    res.to_toml(path)
    back = hk.load_preset(path)
    assert back.densities.coercive_mean == res.values["coercive_mean"]
    assert back.rates == "athermal" and back.grid == res.preset.grid
    assert back.material == res.preset.material


def test_read_record_csv_with_and_without_time(tmp_path):
    p = tmp_path / "loop.csv"
    u = quasi_static_loop(20)
    np.savetxt(
        p,
        np.c_[np.arange(20) * 0.1, u, 0.1 * np.sin(np.arange(20))],
        delimiter=",",
        header="t,u,y",
        comments="",
    )
    rec = read_record(p)
    assert_allclose(rec.timepts, np.arange(20) * 0.1)
    p2 = tmp_path / "qs.csv"
    np.savetxt(p2, np.c_[u, u * 0], delimiter=",", header="u,y", comments="")
    assert read_record(p2).timepts is None
    assert read_record(p2).time_base(1e6)[-1] > 0


# ---------------------------------------------------------------------------- bad input


def test_nan_data_rejected():
    y = np.zeros(20)
    y[7] = np.nan
    with pytest.raises(ParameterError, match=r"outputs must be finite.*outputs\[7\] = nan"):
        Record(quasi_static_loop(20), y)


def test_nan_in_csv_names_the_line(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("u,y\n" + "\n".join(f"{v},0.1" for v in range(10)) + "\n1.0,nan\n")
    with pytest.raises(ParameterError, match="line 12"):
        read_record(p)


def test_too_few_samples():
    with pytest.raises(ParameterError, match="at least 8"):
        Record(np.zeros(5), np.zeros(5))
    u = quasi_static_loop(9)
    with pytest.raises(ParameterError, match="too few samples"):
        FitProblem(
            Record(u, np.zeros(9), nuisance=Nuisance(offset=True, drift=True)),
            P180,
            model_parameter_names_180()[:8],
            grid=8,
            rates="athermal",
            method="slow_input",
        )


def model_parameter_names_180():
    from hemkit.calibrate import model_parameter_names

    return model_parameter_names(hk.load_preset(P180))


def test_unknown_parameter_lists_valid_names():
    rec = Record(quasi_static_loop(20), np.zeros(20))
    with pytest.raises(ParameterError, match=r"no parameter 'coercive_field'.*valid names:.*coercive_mean"):
        FitProblem(rec, P180, ["coercive_field"], rates="athermal", method="slow_input")


def test_bounds_excluding_start():
    rec = Record(quasi_static_loop(20), np.zeros(20))
    with pytest.raises(ParameterError, match="exclude the start"):
        FitProblem(
            rec,
            P180,
            ["coercive_mean"],
            bounds={"coercive_mean": (1e6, 2e6)},
            rates="athermal",
            method="slow_input",
        )
    with pytest.raises(ParameterError, match="lower bound must be > 0"):
        FitParameter("x", 1.0, -1.0, 2.0, "log")


def test_sweep_outside_input_range():
    rec = Record(quasi_static_loop(20) * 2.0, np.zeros(20))  # 3.6 MV/m > the preset's 2 MV/m
    opts = dict(rates="athermal", method="slow_input")
    with pytest.raises(ParameterError, match="outside the model's input range"):
        FitProblem(rec, P180, ["coercive_mean"], check_range=True, **opts)
    assert FitProblem(rec, P180, ["coercive_mean"], check_range=False, **opts).range_widened is None
    wide = FitProblem(rec, P180, ["coercive_mean"], **opts)  # default 'auto': widened to the data
    assert wide.range_widened == (rec.inputs.min(), rec.inputs.max())
    assert wide.preset.input.field_max == rec.inputs.max() and wide.preset.input.field_min == rec.inputs.min()
    inside = FitProblem(Record(quasi_static_loop(20), np.zeros(20)), P180, ["coercive_mean"], **opts)
    assert inside.range_widened is None and inside.preset.input.field_max == 2e6


def test_no_time_base_needs_rule_or_rate():
    rec = Record(quasi_static_loop(20), np.zeros(20))
    with pytest.raises(ParameterError, match="no time base"):
        FitProblem(rec, P180, ["coercive_mean"])
    FitProblem(rec, P180, ["coercive_mean"], nominal_rate=4e6)


def test_output_and_nuisance_names_checked():
    with pytest.raises(ParameterError, match="outputs polarization"):
        FitProblem(
            Record(quasi_static_loop(20), np.zeros(20), ("strain",)),
            P180,
            ["coercive_mean"],
            rates="athermal",
            method="slow_input",
        )
    with pytest.raises(ParameterError, match="unknown nuisance"):
        Nuisance.parse("offset,imprint")


def test_sma_temperature_outside_range():
    t = np.linspace(0.0, 1.0, 20)
    u = np.vstack([np.full(20, 2e8), np.linspace(300.0, 450.0, 20)])  # preset tabulates 273-400 K
    rec = Record(u, np.zeros(20), ("strain",), timepts=t)
    with pytest.raises(ParameterError, match=r"temperature spans \[300, 450\] K, outside"):
        FitProblem(rec, PSMA, ["relative_stress_mean"], grid=8, check_range=True)
    wide = FitProblem(rec, PSMA, ["relative_stress_mean"], grid=8)  # 'auto': widened to the data
    assert wide.range_widened == (273.0, 450.0) and wide.preset.input.temperature_max == 450.0


def test_nominal_time_base_is_increasing_with_held_inputs():
    u = np.r_[np.linspace(0, 1e6, 10), np.full(5, 1e6), np.linspace(1e6, -1e6, 10)]
    t = Record(u, np.zeros(u.size)).time_base(1e6)
    assert np.all(np.diff(t) > 0)
    assert t[9] == pytest.approx(1.0)  # 1 MV/m at 1 MV/m/s
