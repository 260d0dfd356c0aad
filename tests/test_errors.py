import numpy as np
import pytest

import hemkit as hk

MAT = hk.Ferro180Material(0.3, 1.03e7, 0.07, thermal_beta=3.75e-3)
DENS = hk.DensityParams(7.581e5, 0.34, 1.22e5)


@pytest.fixture(scope="module")
def m():
    return hk.Ferroelectric180(MAT, DENS, hk.GridParams(8, 8), dt=1e-3)


def test_nan_input_names_the_index(m):
    u = np.zeros(5)
    u[3] = np.nan
    with pytest.raises(hk.ParameterError, match=r"inputs\[3\]"):
        m.simulate(np.arange(5.0), u)


def test_inf_input_is_rejected(m):
    with pytest.raises(hk.ParameterError, match="finite"):
        m.simulate([0.0, 1.0], [0.0, np.inf])
    with pytest.raises(hk.ParameterError, match="u must be finite"):
        m.step(np.nan, m.initial_state())


def test_length_mismatch(m):
    with pytest.raises(hk.ParameterError, match="inputs has 3 samples but timepts has 4"):
        m.simulate(np.arange(4.0), np.zeros(3))


def test_non_monotone_time(m):
    with pytest.raises(hk.ParameterError, match=r"timepts\[2\]"):
        m.simulate([0.0, 1.0, 1.0, 2.0], np.zeros(4))


def test_unknown_options_list_valid_names():
    with pytest.raises(hk.ParameterError, match="'implicit_euler', 'bdf2', 'bdf2_restart', 'slow_input'"):
        hk.Ferroelectric180(MAT, DENS, hk.GridParams(8, 8), method="rk4")
    with pytest.raises(hk.ParameterError, match="'thermal', 'activation', 'athermal'"):
        hk.Ferroelectric180(MAT, DENS, hk.GridParams(8, 8), rates="arrhenius")
    with pytest.raises(hk.ParameterError, match="unknown option"):
        hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), quadrature="gauss")


def test_invalid_state_arguments(m):
    with pytest.raises(hk.ParameterError, match="'poled', 'poled_negative', 'depoled'"):
        m.initial_state("random")
    with pytest.raises(hk.ParameterError, match=r"shape \(8, 8\)"):
        m.initial_state(np.ones((4, 4)))
    with pytest.raises(hk.ParameterError, match=r"\[0, 1\]"):
        m.initial_state(np.full((8, 8), 1.5))
    with pytest.raises(hk.ParameterError, match="HemState"):
        m.step(0.0, np.ones((8, 8)))


def test_step_needs_dt():
    m = hk.Ferroelectric180(MAT, DENS, hk.GridParams(8, 8))
    with pytest.raises(hk.ParameterError, match="dt="):
        m.step(0.0, m.initial_state())


def test_slow_input_needs_athermal_rates():
    with pytest.raises(hk.ParameterError, match="athermal"):
        hk.Ferroelectric180(MAT, DENS, hk.GridParams(8, 8), method="slow_input")


def test_grid_too_small_for_rule():
    with pytest.raises(hk.ParameterError, match="multiple of 4"):
        hk.Ferroelectric180(MAT, DENS, hk.GridParams(6, 8))


def test_wrong_preset_kind_and_material_type(preset90):
    with pytest.raises(hk.ParameterError, match="not ferro180"):
        hk.Ferroelectric180.from_preset("pzt_90deg_smith2005")
    with pytest.raises(hk.ParameterError, match="Ferro90Material"):
        hk.Ferroelectric90(MAT, DENS)
    with pytest.raises(hk.ParameterError, match="'activation', 'athermal'"):
        hk.Ferroelectric90.from_preset(grid=hk.GridParams(8, 8), rates="thermal")


def test_errors_are_value_errors_and_hemkit_errors():
    assert issubclass(hk.ParameterError, ValueError)
    assert issubclass(hk.ParameterError, hk.HemkitError)


# ---------------------------------------------------------------------------- issue 10 (API side)
def test_string_numbers_are_refused_at_construction():
    with pytest.raises(hk.ParameterError, match="must be a real number, got str '0.3'"):
        hk.Ferro180Material("0.3", 1.03e7, 0.07)


def test_overflowing_magnitudes_are_refused():
    with pytest.raises(hk.ParameterError, match="remanence_polarization = 1e\\+308 is beyond"):
        hk.Ferro180Material(1e308, 1.03e7, 0.07)


@pytest.mark.parametrize(
    "change,message",
    [
        ({"grid": 5}, r"grid must be a \[grid\] section"),
        ({"densities": 5}, r"densities must be a \[densities\] section"),
        ({"input": 5}, r"input must be a \[input\] section"),
        ({"model": "x"}, r"model must be a \[model\] section"),
        ({"densities": {"interaction_scales": "abc"}}, "interaction_scales must be an array of numbers"),
        ({"grid": {"coercive_range": [0, 1, 2]}}, "coercive_range must be an array of 2 numbers"),
        ({"densities": {"coercive_scales": [[1.0]]}}, r"coercive_scales\[0\] must be a number"),
        ({"material": {"remanence_polarization": "0.3"}}, "must be a number, got string '0.3'"),
        ({"grid": {"n_coercive": 8.5}}, "n_coercive must be an integer"),
        ({"grid": {"renormalize": 1}}, "renormalize must be true or false"),
    ],
)
def test_preset_dict_shapes_and_types(change, message):
    import tomllib

    from hemkit.params import _preset_dir, preset_from_dict

    data = tomllib.loads((_preset_dir() / "pzt_180deg_smith2005.toml").read_text())
    for key, value in change.items():
        if isinstance(value, dict) and isinstance(data.get(key), dict):
            data[key] = {**data[key], **value}
        else:
            data[key] = value
    with pytest.raises(hk.ParameterError, match=message):
        preset_from_dict(data)


def test_non_utf8_preset_file(tmp_path):
    from hemkit.params import _preset_dir

    f = tmp_path / "p.toml"
    f.write_bytes((_preset_dir() / "pzt_180deg_smith2005.toml").read_bytes().replace(b"# PZT", b"# \xe9", 1))
    with pytest.raises(hk.ParameterError, match="not a UTF-8 TOML file"):
        hk.load_preset(f)


def test_grid_and_table_builders_refuse_what_does_not_fit(monkeypatch):
    from hemkit import _memory
    from hemkit.grid import LognormalMixture, NormalMixture, build_grid
    from hemkit.tables import QuantizedInputs

    monkeypatch.setattr(_memory, "available_bytes", lambda: 10 * 2**20)  # a 10 MiB machine
    with pytest.raises(hk.ParameterError, match=r"grid 1000 x 1000: .*MiB\) but 10.0 MiB is available"):
        build_grid(LognormalMixture(1e5, 0.3), NormalMixture(1e5), 1000, 1000)
    m = hk.Ferroelectric180(MAT, DENS, hk.GridParams(8, 8), dt=1e-3)
    with pytest.raises(hk.ParameterError, match="naive table of 1000000 levels"):
        hk.tables.build_table(m, QuantizedInputs(-2e6, 2e6, 1_000_000), "naive")
    with _memory.allow_large_allocations():  # the expert override
        g = build_grid(LognormalMixture(1e5, 0.3), NormalMixture(1e5), 400, 400)
    assert g.shape == (400, 400)
