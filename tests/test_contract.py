"""The model contract (hemkit.models.base): every model keeps the same hooks."""

import dataclasses
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk
from hemkit.tables import table_grid_params

from .tolerances import STEP_VS_SIMULATE

# explicit truncation ranges: a model rebuilt from scratch then has the same nodes
GRID180 = hk.GridParams(8, 8, coercive_range=(0.0, 4e6), interaction_range=(-6e5, 6e5))
GRID90 = hk.GridParams(8, 8, coercive_range=(0.0, 1.2e6), interaction_range=(-1e6, 1e6))
GRID_SMA = hk.GridParams(8, 8, coercive_range=(0.0, 3e8), interaction_range=(-8e7, 8e7))
SMA = hk.load_preset("sma_niti_illustrative")


def _preset(kind, densities=None, material=None):
    p = SMA if kind == "sma" else hk.load_preset(f"pzt_{kind}deg_smith2005")
    if densities:
        p = p.replace(densities=dataclasses.replace(p.densities, **densities))
    if material:
        p = p.replace(material=dataclasses.replace(p.material, **material))
    return p


def _build(name, densities=None, material=None):
    """The contract's test models; ``densities``/``material`` change the preset first."""
    kind = "sma" if name.startswith("sma") else ("90" if name.startswith("90") else "180")
    p180, p90, psma = (
        _preset(k, *((densities, material) if k == kind else ())) for k in ("180", "90", "sma")
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)  # small table grids carry little mass
        if name == "180-ie":
            return hk.Ferroelectric180.from_preset(p180, grid=GRID180, dt=1e-3)
        if name == "180-bdf2":
            return hk.Ferroelectric180.from_preset(p180, grid=GRID180, dt=1e-3, method="bdf2")
        if name == "180-slow":
            return hk.Ferroelectric180.from_preset(
                p180, grid=GRID180, dt=1e-3, rates="athermal", method="slow_input"
            )
        if name == "180-table":
            return hk.Ferroelectric180.from_preset(p180, grid=GRID180, dt=1e-3, table="shifted")
        if name == "90-ie":
            return hk.Ferroelectric90.from_preset(p90, grid=GRID90, dt=1e-3)
        if name == "90-bdf2":
            return hk.Ferroelectric90.from_preset(p90, grid=GRID90, dt=1e-3, method="bdf2")
        if name == "90-meso":
            return hk.Ferroelectric90.from_preset(p90, grid=GRID90, dt=1e-3, strain="mesoscopic")
        if name == "90-hemtool-table":
            return hk.Ferroelectric90.from_preset(p90, grid=GRID90, dt=1e-3, table="naive", strain="hemtool")
        if name == "90-table":
            return hk.Ferroelectric90.from_preset(p90, grid=GRID90, dt=1e-3, table="naive")
        if name == "sma":
            return hk.ShapeMemoryAlloy.from_preset(psma, grid=GRID_SMA, dt=0.5)
        if name == "sma-table":
            return hk.ShapeMemoryAlloy.from_preset(
                psma, grid=GRID_SMA, dt=0.5, table="rates", input_set=SMA.input
            )
        return hk.SlowInputFerroelectric180(p180.material, p180.densities, n_coercive=8, dt=1e-3,
                                            coercive_range=(0.0, 4e6))  # fmt: skip


MODELS = ["180-ie", "180-bdf2", "180-slow", "180-table", "90-ie", "90-bdf2", "90-table", "90-meso",
          "90-hemtool-table", "sma", "sma-table", "threshold"]  # fmt: skip


@pytest.fixture(scope="module", params=MODELS)
def model(request):
    return _build(request.param)


def _inputs(m, values):
    """Candidate inputs: fields [V/m], or (stress, temperature) columns for the SMA."""
    if len(m.input_names) == 1:
        return np.asarray(values, float)
    stress = SMA.input.stress_levels[0]
    return np.vstack([np.full(len(values), stress), values])


def _probe(m):
    return [3e5, -4e5, 1.2e6] if len(m.input_names) == 1 else [330.0, 300.0, 350.0]


def _state_after_two_steps(m):
    s = m.initial_state("depoled" if len(m.input_names) == 1 else "austenite")
    for v in _probe(m)[:2]:
        _, s = m.step(_inputs(m, [v])[..., 0], s)
    return s


def _state_arrays(s):
    if isinstance(s, hk.ThresholdState):
        return [s.thresholds.copy()]
    return [s.fractions.copy(), None if s.previous is None else s.previous.copy(), s.previous_step]


def test_every_model_has_the_hooks(model):
    for name in ("input_names", "input_units", "output_names", "output_units", "integral_names"):
        assert isinstance(getattr(model, name), tuple) and all(
            isinstance(v, str) for v in getattr(model, name)
        )
    assert model.control_input in model.input_names
    assert model.dt == (0.5 if "stress" in model.input_names else 1e-3)
    for hook in (
        "affine_output",
        "step_outputs",
        "integrals",
        "replace",
        "step",
        "simulate",
        "initial_state",
    ):
        assert callable(getattr(model, hook))


def test_step_outputs_equal_step_and_leave_state_untouched(model):
    s = _state_after_two_steps(model)
    before = _state_arrays(s)
    cand = _inputs(model, np.linspace(*((-1.5e6, 2e6) if len(model.input_names) == 1 else (285.0, 390.0)), 9))
    got = model.step_outputs(cand, s)
    assert got.shape == (len(model.output_names), 9)
    for b, a in zip(before, _state_arrays(s), strict=True):  # read-only
        if b is None:
            assert a is None
        else:
            np.testing.assert_array_equal(a, b)
    for i in range(9):
        y, _ = model.step(cand[..., i], s)
        assert_allclose(np.atleast_1d(y), got[:, i], **STEP_VS_SIMULATE)


def test_affine_output_reproduces_the_step_output(model):
    s = _state_after_two_steps(model)
    u = _inputs(model, [_probe(model)[2]])[..., 0]
    y, s1 = model.step(u, s)
    a, b = model.affine_output(s1, np.atleast_1d(u))
    uc = u[model.input_names.index(model.control_input)] if u.ndim else u
    assert a.shape == b.shape == (len(model.output_names),)
    assert_allclose(a + b * uc, np.atleast_1d(y), rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("name", ["180-table", "90-table", "90-hemtool-table"])
def test_affine_output_matches_finite_differences_of_step_outputs(name):
    """Within one quantization cell the state update is fixed: outputs are exactly A + B u."""
    m = _build(name)
    s = _state_after_two_steps(m)
    q = m.table.inputs
    u_l = q.levels[q.n_levels // 2 + 3]
    du = 0.3 * q.step
    y = m.step_outputs([u_l - du, u_l, u_l + du], s)
    _, s1 = m.step(u_l, s)
    a, b = m.affine_output(s1, [u_l])
    assert_allclose((y[:, 2] - y[:, 0]) / (2 * du), b, rtol=1e-7, atol=1e-20)
    assert_allclose(y[:, 1], a + b * u_l, rtol=1e-13, atol=1e-16)


def test_affine_slope_is_the_physical_one():
    """dP/dE at a fixed state is 1/eta (2.7) and chi (2.26); d strain/dE is d int (x+ - x-) (2.27)."""
    m = _build("180-ie")
    _, b = m.affine_output(_state_after_two_steps(m))
    assert b[0] == pytest.approx(1.0 / m.material.inverse_susceptibility, rel=1e-15)
    m = _build("90-ie")
    s = _state_after_two_steps(m)
    _, b = m.affine_output(s)
    x = s.fractions
    s1 = float(np.sum(m.weights * (x[0] - x[1])))
    assert b[0] == pytest.approx(m.material.susceptibility, rel=1e-15)
    assert b[1] == pytest.approx(m.material.piezoelectric_constant * s1, rel=1e-12)


def test_integrals_with_own_weights_equal_the_model_integrals(model):
    s = _state_after_two_steps(model)
    own = model.integrals(s)
    assert own.shape == (len(model.integral_names),)
    np.testing.assert_array_equal(model.integrals(s, weights=model.weights[None])[:, 0], own)
    np.testing.assert_array_equal(model.integrals(s, weights=model.weights), own)


def test_integrals_equal_the_simulated_integrals(model):
    t = model.dt * np.arange(6)
    v = np.array(_probe(model) + _probe(model))
    u = _inputs(model, v)
    kind = "depoled" if len(model.input_names) == 1 else "austenite"
    resp = model.simulate(t, u, initial_state=kind)
    assert_allclose(model.integrals(resp.final_state), resp.integrals[:, -1], rtol=1e-13, atol=1e-15)


def test_per_basis_integrals_are_linear_in_the_weights(model, rng):
    s = _state_after_two_steps(model)
    w = model.weights
    split = rng.uniform(0.0, 1.0, w.shape)
    basis = np.stack([w * split, w * (1.0 - split), 2.0 * w])
    got = model.integrals(s, weights=basis)
    assert got.shape == (len(model.integral_names), 3)
    own = model.integrals(s)
    assert_allclose(got[:, 0] + got[:, 1], own, rtol=1e-13, atol=1e-15)
    assert_allclose(got[:, 2], 2.0 * own, rtol=1e-13, atol=1e-15)
    with pytest.raises(hk.ParameterError, match="weights must have shape"):
        model.integrals(s, weights=np.ones((2, 3)))


def _density_change(m):
    return {"relative_stress_log_std": 0.35} if "stress" in m.input_names else {"coercive_log_std": 0.31}


def _run(m):
    t = m.dt * np.arange(8)
    v = np.array(_probe(m) * 3)[:8]
    kind = "depoled" if len(m.input_names) == 1 else "austenite"
    return m.simulate(t, _inputs(m, v), initial_state=kind).outputs


def test_replace_round_trips(model):
    change = _density_change(model)
    ((name, value),) = change.items()
    old = getattr(model.densities, name)
    back = model.replace(**change).replace(**{name: old})
    np.testing.assert_array_equal(_run(back), _run(model))
    assert not np.array_equal(_run(model.replace(**change)), _run(model))


@pytest.mark.parametrize("name", ["180-ie", "180-table", "90-table", "sma-table", "threshold"])
def test_replace_densities_equals_a_fresh_model_and_reuses_tables(name):
    m = _build(name)
    change = _density_change(m)
    new = m.replace(**change)
    fresh = _build(name, densities=change)
    np.testing.assert_array_equal(new.weights.shape, fresh.weights.shape)
    assert_allclose(new.weights, fresh.weights, rtol=1e-14, atol=0)
    if name != "threshold":
        np.testing.assert_array_equal(new.grid.coercive_nodes, fresh.grid.coercive_nodes)
        assert new.table is m.table and getattr(new, "rate_table", None) is getattr(m, "rate_table", None)
    assert_allclose(_run(new), _run(fresh), rtol=1e-13, atol=1e-15)


def test_replace_material_rebuilds_on_the_same_nodes():
    m = _build("180-table")
    change = {"remanence_polarization": 0.31, "relaxation_time": 0.05}
    new = m.replace(**change)
    assert new.table is not m.table
    assert new.material.remanence_polarization == 0.31 and new.material.relaxation_time == 0.05
    np.testing.assert_array_equal(new.grid.interaction_nodes, m.grid.interaction_nodes)
    assert_allclose(_run(new), _run(_build("180-table", material=change)), rtol=1e-13, atol=1e-15)


def test_replace_rejects_unknown_and_invalid_names(model):
    with pytest.raises(hk.ParameterError, match="unknown parameter.*'speed'.*valid: .*relaxation_time"):
        model.replace(speed=1.0)
    with pytest.raises(hk.ParameterError):
        model.replace(relaxation_time=-1.0)


def test_table_grid_of_the_fixture_is_the_uniform_one():
    """The table fixtures use the grid that from_preset derives (so fresh models match)."""
    m = _build("180-table")
    g = table_grid_params(GRID180, m.table.inputs)
    assert np.allclose(np.diff(m.grid.interaction_nodes), g.interaction_range[1] * 2 / 7)


# ---------------------------------------------------------------- registry and structural hooks
KIND_PRESETS = {"ferro180": "pzt_180deg_smith2005", "ferro90": "pzt_90deg_smith2005",
                "sma": "sma_niti_illustrative"}  # fmt: skip


@pytest.mark.parametrize("kind", sorted(KIND_PRESETS))
def test_registry_maps_each_kind_to_the_class_that_loads_its_presets(kind):
    from hemkit.models.registry import model_class, model_kinds

    assert kind in model_kinds()
    cls = model_class(kind)
    p = hk.load_preset(KIND_PRESETS[kind])
    assert p.kind == kind and cls.kind == kind
    assert type(p.material) is cls.material_type and type(p.densities) is cls.densities_type
    assert type(p.input) is cls.input_type
    assert cls.from_preset(p, grid=hk.GridParams(4, 4)).kind == kind
    q = p.input
    expected = (q.temperature_min, q.temperature_max) if kind == "sma" else (q.field_min, q.field_max)
    assert cls.control_range(q) == expected
    assert cls.default_rates in hk.rates.rate_laws_for(kind)


def test_registry_rejects_unknown_kinds_and_incomplete_classes():
    from hemkit.models.registry import model_class, register_model, unregister_model

    with pytest.raises(hk.ParameterError, match="unknown model kind 'ferro45'; valid names: 'ferro180'"):
        model_class("ferro45")
    with pytest.raises(hk.ParameterError, match="no material_type, densities_type, input_type, from_preset"):
        register_model("bare", type("Bare", (), {}))
    with pytest.raises(hk.ParameterError, match="already registered"):
        register_model("ferro90", hk.Ferroelectric180)
    with pytest.raises(hk.ParameterError, match="cannot be unregistered"):
        unregister_model("sma")


def test_n_components_is_the_leading_state_axis(model):
    if isinstance(model, hk.SlowInputFerroelectric180):
        assert model.n_components == 1
        return
    shape = model.initial_state(model._initial_states[0]).fractions.shape
    assert shape == ((model.n_components, *model.grid.shape) if model.n_components > 1 else model.grid.shape)


@pytest.mark.parametrize("law", hk.rates.rate_laws_for("ferro180"))
def test_linear_parameters_are_exactly_those_the_rate_law_does_not_contain(law):
    """Oracle: bind the law with the parameter changed; the packed rate constants must not move."""
    p = hk.load_preset("pzt_180deg_smith2005")
    mat = dataclasses.replace(p.material, thermal_beta=p.material.thermal_beta or 3.75e-3,
                              activation_gamma=p.material.activation_gamma or 1e-4)  # fmt: skip
    linear = {lp.name for lp in hk.Ferroelectric180.linear_parameters(law)}
    base = hk.rates.rate_law_180(law, mat).params
    for name in ("remanence_polarization", "inverse_susceptibility"):
        changed = dataclasses.replace(mat, **{name: 1.7 * getattr(mat, name)})
        moved = hk.rates.rate_law_180(law, changed).params
        assert (name in linear) == bool(np.array_equal(moved, base)), (law, name)


@pytest.mark.parametrize(
    ("cls", "rates", "name"),
    [
        (hk.Ferroelectric180, "athermal", "remanence_polarization"),
        (hk.Ferroelectric180, "athermal", "inverse_susceptibility"),
        (hk.Ferroelectric180, "thermal", "remanence_polarization"),
        (hk.Ferroelectric90, "activation", "susceptibility"),
    ],
)
def test_linear_parameter_column_predicts_the_change_of_the_output(cls, rates, name):
    """y(theta') - y(theta) = (c(theta') - c(theta)) column, exactly, for a linear parameter."""
    grid = GRID180 if cls is hk.Ferroelectric180 else GRID90
    m = cls.from_preset(grid=grid, rates=rates)
    (lp,) = [lp for lp in cls.linear_parameters(rates) if lp.name == name]
    t = np.linspace(0.0, 0.05, 11)
    u = 2.5e6 * np.sin(2 * np.pi * 20 * t) + 4e5
    r0 = m.simulate(t, u, initial_state="depoled")
    old = getattr(m.material, name)
    r1 = m.replace(**{name: 1.3 * old}).simulate(t, u, initial_state="depoled")
    row = m.output_names.index(lp.output)
    dc = lp.coefficient(1.3 * old) - lp.coefficient(old)
    assert_allclose(r1.outputs[row] - r0.outputs[row], dc * lp.column(u, r0.integrals), rtol=1e-9, atol=1e-12)
    assert np.ptp(lp.column(u, r0.integrals)) > 0
    for other in set(m.output_names) - {lp.output}:  # the other outputs do not see it
        j = m.output_names.index(other)
        assert_allclose(r1.outputs[j], r0.outputs[j], rtol=1e-13, atol=1e-18)


def test_a_parameter_inside_the_rates_is_not_linear():
    """Both sides: eta in the thermal rates changes the history, so the column does not predict y."""
    names = {lp.name for lp in hk.Ferroelectric180.linear_parameters("thermal")}
    assert "inverse_susceptibility" not in names
    m = hk.Ferroelectric180.from_preset(grid=GRID180, rates="thermal")
    lp = hk.models.base.LinearParameter("inverse_susceptibility", "polarization", slope=(1.0,),
                                        reciprocal=True)  # fmt: skip
    t = np.linspace(0.0, 0.05, 11)
    u = 2.5e6 * np.sin(2 * np.pi * 20 * t) + 4e5
    r0 = m.simulate(t, u, initial_state="depoled")
    eta = m.material.inverse_susceptibility
    r1 = m.replace(inverse_susceptibility=1.3 * eta).simulate(t, u, initial_state="depoled")
    pred = (lp.coefficient(1.3 * eta) - lp.coefficient(eta)) * lp.column(u, r0.integrals)
    assert np.abs(r1.outputs[0] - r0.outputs[0] - pred).max() > 1e-4 * np.ptp(r0.outputs[0])


# ---------------------------------------------------------------- hemkit.testing.check_model
def test_every_model_passes_check_model(model):
    from hemkit.testing import check_model

    v = np.array(_probe(model) * 3)[:8]
    kind = "depoled" if len(model.input_names) == 1 else "austenite"
    change = _density_change(model)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)  # rebuilt small table grids carry little mass
        report = check_model(model, inputs=_inputs(model, v), initial_state=kind, change=change)
    skipped = {k for k, r in report.items() if r != "passed"}
    expected = {"linear_parameters"} if "stress" in model.input_names else set()  # the SMA declares none
    if isinstance(model, hk.SlowInputFerroelectric180):
        expected = {"registry"}  # not a preset kind
    assert skipped == expected, report


@pytest.mark.parametrize("which", ["pi", "preisach"])
def test_the_classical_models_pass_check_model(which):
    from hemkit.testing import check_model

    if which == "pi":
        m = hk.PrandtlIshlinskii([0.5, 1.0], [0.4, 0.2], linear_weight=1.0, input_range=(-2, 2))
    else:
        m = hk.PreisachModel(np.tril(np.ones((4, 4))), (-1.0, 1.0), linear_weight=1.0)
    report = check_model(m, change={"linear_weight": 1.2})
    assert {k for k, r in report.items() if r != "passed"} == {"registry", "linear_parameters"}


def _named_state_oracle(kind, name, ei, n_coercive):
    """The named initial states written out cell by cell (docstring of initial_state, sec. 3.4)."""
    n = {"180": 1, "90": 2, "sma": 3}[kind]
    x = np.zeros((n, ei.size, n_coercive))
    for j, e in enumerate(ei):
        plus = 1.0 if e > 0 else (0.0 if e < 0 else 0.5)  # depoled: the orientation E_I favours
        cell = {
            "poled": [1.0, 0.0],
            "poled_negative": [0.0, 1.0],
            "depoled": [plus, 1.0 - plus],
            "ninety": [0.0, 0.0],
            "austenite": [0.0, 0.0, 0.0],
            "martensite_plus": [1.0, 0.0, 0.0],
            "martensite_minus": [0.0, 1.0, 0.0],
            "martensite_twinned": [0.0, 0.0, 1.0],
        }[name]
        x[:, j, :] = np.asarray(cell[:n])[:, None]  # 180: x+ only stored (x- = 1 - x+)
    return x[0] if n == 1 else x


@pytest.mark.parametrize(
    "cls,kind,names",
    [
        (hk.Ferroelectric180, "180", ("poled", "poled_negative", "depoled")),
        (hk.Ferroelectric90, "90", ("poled", "poled_negative", "depoled", "ninety")),
        (
            hk.ShapeMemoryAlloy,
            "sma",
            ("austenite", "martensite_plus", "martensite_minus", "martensite_twinned"),
        ),
    ],
)
def test_named_initial_states_cell_by_cell(cls, kind, names):
    p = SMA if kind == "sma" else hk.load_preset(f"pzt_{kind}deg_smith2005")
    span = 8e7 if kind == "sma" else 1e6
    # 5 interaction nodes on a symmetric range: the middle one is E_I = 0 (the half-half rows)
    m = cls.from_preset(p, grid=hk.GridParams(3, 5, rule="gauss", interaction_range=(-span, span)))
    ei = np.asarray(m.grid.interaction_nodes)
    assert (ei > 0).any() and (ei < 0).any() and (ei == 0).sum() == 1
    assert m._initial_states == names  # the default state is the first one
    for name in names:
        x = m.initial_state(name).fractions
        assert x.shape == m.state_shape
        np.testing.assert_array_equal(x, _named_state_oracle(kind, name, ei, 3))
