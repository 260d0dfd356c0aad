import math

import pytest

import hemkit as hk
from hemkit.params import preset_from_dict
from hemkit.tables import QuantizedInputs


def test_shipped_presets_load(preset180, preset90):
    assert set(hk.list_presets()) >= {"pzt_180deg_smith2005", "pzt_90deg_smith2005"}
    assert preset180.kind == "ferro180" and preset180.rates == "thermal"
    assert preset90.kind == "ferro90" and preset90.material.remanence_strain_delta == pytest.approx(6.638e-4)
    assert preset90.grid.n_coercive == 80 and preset90.input.n_levels == 257


def test_actuator_coefficients_match_the_published_numbers(preset90):
    a, b = preset90.actuator.coefficients(preset90.material.elastic_compliance)
    assert a == pytest.approx(-1.1372e5, rel=1e-4)
    assert b == pytest.approx(1.1237e5, rel=1e-4)


def test_saturation_strain_bound_eq_4_16(preset90):
    m = preset90.material
    eps_max = (
        m.elastic_compliance * m.prestress
        + m.remanence_strain_90
        + m.piezoelectric_constant * 2e6
        + m.remanence_strain_delta
    )
    assert eps_max == pytest.approx(1.0125e-3, rel=1e-4)


@pytest.mark.parametrize(
    "field,value,match",
    [
        ("relaxation_time", 0.0, "relaxation_time must be > 0"),
        ("relaxation_time", -1.0, "relaxation_time"),
        ("remanence_polarization", math.nan, "remanence_polarization must be finite"),
        ("inverse_susceptibility", math.inf, "inverse_susceptibility must be finite"),
        ("thermal_beta", -1e-3, "thermal_beta"),
    ],
)
def test_material_validation(field, value, match):
    kw = dict(remanence_polarization=0.3, inverse_susceptibility=1e7, relaxation_time=0.07)
    kw[field] = value
    with pytest.raises(hk.ParameterError, match=match):
        hk.Ferro180Material(**kw)


def test_density_validation():
    with pytest.raises(hk.ParameterError, match="same length"):
        hk.DensityParams(1e5, 0.3, 1e5, interaction_scales=[1, 2], interaction_weights=[1])
    with pytest.raises(hk.ParameterError, match="coercive_log_std must be > 0"):
        hk.DensityParams(1e5, -0.3, 1e5)
    with pytest.raises(hk.ParameterError, match=r"coercive_scales\[1\]"):
        hk.DensityParams(1e5, 0.3, 1e5, coercive_scales=[1, 0], coercive_weights=[1, 1])


F90 = dict(remanence_polarization=0.3, remanence_strain_180=1e-3, remanence_strain_90=-5e-4,
           susceptibility=1e-8, piezoelectric_constant=1e-10, elastic_compliance=1e-11,
           prestress=-1e6, relaxation_time=1e-3, activation_gamma=1e-5)  # fmt: skip


def test_ferro90_material_signs_field_by_field():
    # the signed fields take any sign and zero; the optional one may be None
    m = hk.Ferro90Material(**{**F90, "remanence_strain_90": 0.0, "piezoelectric_constant": -1e-10,
                              "prestress": 0.0, "activation_gamma": None})  # fmt: skip
    assert (m.prestress, m.piezoelectric_constant, m.activation_gamma) == (0.0, -1e-10, None)
    for field, value, match in [
        ("susceptibility", 0.0, "susceptibility must be > 0"),
        ("elastic_compliance", -1e-11, "elastic_compliance must be > 0"),
        ("activation_gamma", 0.0, "activation_gamma must be > 0"),
        ("prestress", math.nan, "prestress must be finite"),
        ("remanence_strain_180", "1e-3", "remanence_strain_180 must be a real number"),
        ("remanence_polarization", None, "remanence_polarization must be a real number"),
    ]:
        with pytest.raises(hk.ParameterError, match=match):
            hk.Ferro90Material(**{**F90, field: value})
    # wrong in two fields: the first in field order is named (susceptibility precedes d)
    with pytest.raises(hk.ParameterError, match="susceptibility must be > 0"):
        hk.Ferro90Material(**{**F90, "piezoelectric_constant": math.inf, "susceptibility": -1.0})


def test_sma_densities_build_their_mixtures_from_their_own_fields():
    d = hk.SmaDensityParams(2e8, 0.3, 3e7, interaction_scales=[1, 2], interaction_weights=[1, 3],
                            relative_scales=(1, 0.5), relative_weights=(2, 2))  # fmt: skip
    assert d.interaction_scales == (1.0, 2.0) and isinstance(d.interaction_scales[0], float)
    nu_r, nu_i = d.coercive_density(), d.interaction_density()
    assert (nu_r.median, nu_r.log_std, nu_r.scales, nu_r.weights) == (2e8, 0.3, (1.0, 0.5), (0.5, 0.5))
    assert (nu_i.std, nu_i.scales, nu_i.weights) == (3e7, (1.0, 2.0), (0.25, 0.75))
    with pytest.raises(hk.ParameterError, match="same length"):
        hk.SmaDensityParams(2e8, 0.3, 3e7, relative_scales=(1, 2), relative_weights=(1,))


def test_grid_params_validation():
    with pytest.raises(hk.ParameterError, match="n_coercive must be >= 1"):
        hk.GridParams(0, 8)
    with pytest.raises(hk.ParameterError, match="unknown quadrature rule"):
        hk.GridParams(8, 8, rule="simpson")
    with pytest.raises(hk.ParameterError, match="lo < hi"):
        hk.GridParams(8, 8, interaction_range=(1.0, -1.0))


def test_unknown_keys_and_sections_are_named():
    base = {
        "material": {"remanence_polarization": 0.3, "inverse_susceptibility": 1e7, "relaxation_time": 0.07},
        "densities": {"coercive_mean": 7e5, "coercive_log_std": 0.3, "interaction_std": 1e5},
    }
    preset_from_dict(base)
    with pytest.raises(hk.ParameterError, match="'tau'"):
        preset_from_dict({**base, "material": {**base["material"], "tau": 1.0}})
    with pytest.raises(hk.ParameterError, match="'extras'"):
        preset_from_dict({**base, "extras": {}})
    with pytest.raises(hk.ParameterError, match="missing key"):
        preset_from_dict({**base, "material": {"remanence_polarization": 0.3}})


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(hk.ParameterError, match="no preset or file named"):
        hk.load_preset("no_such_preset")
    bad = tmp_path / "bad.toml"
    bad.write_text("[material\nx = 1\n")
    with pytest.raises(hk.ParameterError, match="malformed TOML"):
        hk.load_preset(bad)


def test_user_toml_roundtrip(tmp_path):
    f = tmp_path / "mine.toml"
    f.write_text(
        "[material]\nremanence_polarization = 0.3\ninverse_susceptibility = 1e7\n"
        "relaxation_time = 0.07\n[densities]\ncoercive_mean = 7e5\ncoercive_log_std = 0.3\n"
        "interaction_std = 1e5\n[grid]\nn_coercive = 8\nn_interaction = 8\n"
        "interaction_range = [-4e5, 4e5]\n"
    )
    p = hk.load_preset(f)
    assert p.kind == "ferro180" and p.name == "mine" and p.grid.interaction_range == (-4e5, 4e5)


# ------------------------------------------------ shared validators (_validate, issue 21)
@pytest.mark.parametrize(
    "make,low,high",
    [
        (lambda lo, hi: hk.InputParams(lo, hi), "field_min", "field_max"),
        (lambda lo, hi: hk.SmaInputParams(lo, hi), "temperature_min", "temperature_max"),
        (lambda lo, hi: QuantizedInputs(lo, hi, 3), "input minimum", "input maximum"),
    ],
)
def test_every_input_range_needs_its_low_end_below_its_high_end(make, low, high):
    make(290.0, 290.5)  # low < high: accepted
    for lo, hi in ((290.0, 290.0), (300.0, 290.0)):  # equal and reversed: refused, both ends named
        with pytest.raises(hk.ParameterError, match=rf"^{low} must be < {high}, got {lo} and {hi}$"):
            make(lo, hi)
    with pytest.raises(hk.ParameterError, match=f"^{high} must be "):  # each end checked on its own
        make(290.0, math.inf)


def test_sma_temperatures_must_be_positive_field_ends_only_finite():
    assert hk.InputParams(-2e6, -1e6).field_min == -2e6  # a field range may lie below zero
    with pytest.raises(hk.ParameterError, match="^temperature_min must be > 0"):
        hk.SmaInputParams(-10.0, 300.0)


def test_models_name_the_wrong_material_type():
    preset = hk.load_preset("pzt_180deg_smith2005")
    with pytest.raises(hk.ParameterError, match="^material must be a Ferro180Material, got DensityParams$"):
        hk.Ferroelectric180(preset.densities)
    with pytest.raises(hk.ParameterError, match="^material must be a SmaMaterial, got Ferro180Material$"):
        hk.ShapeMemoryAlloy(preset.material)


def test_timepts_name_the_first_pair_out_of_order():
    preset = hk.load_preset("pzt_180deg_smith2005")
    model = hk.Ferroelectric180(preset.material, preset.densities, hk.GridParams(4, 4))
    with pytest.raises(hk.ParameterError, match=r"timepts\[3\] = .*0\.2.* <= timepts\[2\] = .*0\.2"):
        model.simulate([0.0, 0.1, 0.2, 0.2, 0.3], [0.0, 1e5, 2e5, 3e5, 4e5])


def test_read_toml_takes_a_shipped_name_or_a_path_and_names_the_shipped_ones(tmp_path):
    from hemkit.params import read_toml

    shipped = tmp_path / "shipped"
    shipped.mkdir()
    (shipped / "b.toml").write_text("x = 2\n", encoding="utf-8")
    (shipped / "a.toml").write_text("x = 1\n", encoding="utf-8")
    (shipped / "notes.txt").write_text("not a preset", encoding="utf-8")
    assert read_toml("a", shipped, "thing") == ({"x": 1}, "a")
    own = tmp_path / "mine.toml"
    own.write_bytes(b"\xef\xbb\xbfx = 3\n")  # a byte-order mark is accepted
    assert read_toml(own, shipped, "thing") == ({"x": 3}, "mine")
    with pytest.raises(hk.ParameterError, match=r"^no thing or file named 'c'; shipped things: a, b$"):
        read_toml("c", shipped, "thing")
    own.write_bytes(b"x = \xff\n")
    with pytest.raises(hk.ParameterError, match="mine.toml: not a UTF-8 TOML file"):
        read_toml(own, shipped, "thing")
    own.write_text("x = \n", encoding="utf-8")
    with pytest.raises(hk.ParameterError, match="mine.toml: malformed TOML"):
        read_toml(own, shipped, "thing")


@pytest.mark.parametrize(
    ("field", "bad"),
    [("relative_stress_mean", -1.0), ("relative_stress_log_std", 0.0), ("interaction_stress_std", -2.0),
     ("relative_scales", (1.0, -1.0)), ("interaction_weights", (-1.0,))],
)  # fmt: skip
def test_sma_density_errors_name_the_sma_field(field, bad):
    from hemkit._sma_params import SmaDensityParams

    good = {"relative_stress_mean": 1e8, "relative_stress_log_std": 0.3, "interaction_stress_std": 1e7,
            "relative_scales": (1.0, 2.0), "relative_weights": (0.5, 0.5)}  # fmt: skip
    with pytest.raises(hk.ParameterError, match=rf"^{field}\b") as err:
        SmaDensityParams(**{**good, field: bad})
    assert "coercive" not in str(err.value)  # the ferroelectric names of the mixture arguments
