import numpy as np
import pytest
from numpy.testing import assert_allclose

import hemkit as hk


@pytest.mark.parametrize("kind", ["ferro180", "ferro90"])
def test_stepper_matches_simulate(kind):
    cls = hk.Ferroelectric180 if kind == "ferro180" else hk.Ferroelectric90
    m = cls.from_preset(grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")
    t = 1e-3 * np.arange(80)  # > FLUSH_EVERY steps
    u = 1.8e6 * np.sin(2 * np.pi * 7 * t)
    resp = m.simulate(t, u, "depoled")
    s = hk.TableStepper(m, "depoled")
    ys = np.array([s.step(v) for v in u[1:]]).reshape(len(u) - 1, -1).T
    assert_allclose(ys, resp.outputs[:, 1:], rtol=0, atol=1e-14)
    assert s.n_steps == 79


def test_stepper_snapshot_restore_and_clamping():
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")
    s = hk.TableStepper(m)
    s.step(1e6)
    snap = s.snapshot()
    a = [s.step(v) for v in (-5e6, 3e5)]
    assert s.n_clamped == 1
    s.restore(snap)
    assert [s.step(v) for v in (-5e6, 3e5)] == a
    with pytest.raises(hk.ParameterError, match="finite"):
        s.step(float("nan"))
    with pytest.raises(hk.ParameterError, match="table"):
        hk.TableStepper(hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8)))
