"""python-control adapter: reproduces hemkit's open-loop simulation; pure update/output."""

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk

from .control_setup import INTEROP, models

control = pytest.importorskip("control")


def test_input_output_response_matches_hemkit():
    from hemkit.interop import to_control_system
    from hemkit.interop.control import initial_vector

    plant, _, rod = models(n=8, control_every=1)
    t = 1e-4 * np.arange(40)
    field = 1e6 + 5e5 * np.sin(2 * np.pi * 200 * t)
    resp = plant.simulate(t, field, "poled")
    y0 = rod.static_gain * resp.strain[0]
    y = rod.simulate(t, resp.strain, [y0])[0]
    sys = to_control_system(plant, rod)
    # python-control's u[k] drives t_k -> t_{k+1}: hemkit's inputs[k + 1]
    u = np.append(field[1:], field[-1])
    x0 = initial_vector(plant, rod, "poled", y0, field[0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        out = control.input_output_response(sys, t, u, x0)
    assert_allclose(out.outputs[0], y, **INTEROP)
    assert_allclose(out.outputs[1], resp.strain, **INTEROP)


def test_update_and_output_are_side_effect_free():
    from hemkit.interop import to_control_system
    from hemkit.interop.control import initial_vector

    plant, _, rod = models(n=8, control_every=1)
    sys = to_control_system(plant, rod)
    x = initial_vector(plant, rod, "poled", 1e-5, 0.0)
    x_copy = x.copy()
    y1 = sys.outfcn(0.0, x, [1e6], {})
    y2 = sys.outfcn(0.0, x, [1e6], {})
    n1 = sys.updfcn(0.0, x, [1e6], {})
    n2 = sys.updfcn(0.0, x, [1e6], {})
    np.testing.assert_array_equal(x, x_copy)
    np.testing.assert_array_equal(y1, y2)
    np.testing.assert_array_equal(n1, n2)
    assert not np.array_equal(n1, x)


def test_bad_input():
    from hemkit.interop import to_control_system

    plant, _, rod = models(n=8, control_every=1)
    with pytest.raises(hk.ParameterError, match="RodActuator"):
        to_control_system(plant, None)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        m180 = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), dt=1e-4)
    with pytest.raises(hk.ParameterError, match="90-degree"):
        to_control_system(m180, rod)
