"""Property: forward(invert(y)) reproduces feasible targets y, for every model with an inverse."""

import dataclasses
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import hemkit as hk


def _quiet(fn, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return fn(*args, **kw)


M180 = _quiet(hk.Ferroelectric180.from_preset, grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")
M90 = _quiet(hk.Ferroelectric90.from_preset, grid=hk.GridParams(8, 8), dt=1e-3, table="naive")
M90_MESO = _quiet(hk.Ferroelectric90.from_preset, grid=hk.GridParams(8, 8), dt=1e-3, table="naive",
                  strain="mesoscopic")  # fmt: skip
# sigma_O = 0: nucleation from A forms only M+ where s_e > 0, so above monotone_temperature_min the
# strain one step ahead is monotone in T from every reachable state. With the preset's partial
# orientation (sigma_O = 70 MPa, the six-rate SMA physics) cooling also forms M-, heating under
# tension then reverts M- first and the strain rises (docs/sma-model.md sec. 6): the temperature
# inverse meets non-monotone brackets there and the forward(invert(y)) == y property does not hold.
_NITI = hk.load_preset("sma_niti_illustrative")
SMA_PRESET = dataclasses.replace(_NITI, material=dataclasses.replace(_NITI.material, orientation_stress=0.0))
SMA = hk.ShapeMemoryAlloy.from_preset(SMA_PRESET, grid=hk.GridParams(8, 8), dt=0.5, table="rates",
                                      input_set=SMA_PRESET.input)  # fmt: skip

fractions = st.lists(st.floats(0.0, 1.0), min_size=4, max_size=12)


def _check(model, t, u, output, kind, stress=None, exact=True):
    drive = u if stress is None else np.vstack([np.full(t.size, stress), u])
    ref = model.simulate(t, drive, kind)
    y = ref.output(output)
    r = hk.invert(model, t, y, initial_state=kind, output=output, stress=stress)
    assert not r.infeasible.any()
    again = model.simulate(t, r.inputs if stress is None else np.vstack([np.full(t.size, stress), r.inputs]),
                           kind)  # fmt: skip
    assert_allclose(again.output(output)[1:], r.outputs[1:], rtol=0, atol=1e-14)  # outputs are honest
    scale = np.abs(y).max()
    bound = 1e-12 * scale if exact else 0.0
    if not r.nonmonotone.any():
        assert np.abs(again.output(output)[1:] - y[1:]).max() <= bound + 1e-15


@settings(deadline=None, max_examples=12)
@given(fractions)
def test_180_polarization(frac):
    q = M180.table.inputs
    u = np.concatenate([[0.0], q.minimum + np.array(frac) * (q.maximum - q.minimum)])
    _check(M180, 1e-3 * np.arange(u.size), u, "polarization", "depoled")


@settings(deadline=None, max_examples=12)
@given(fractions, st.sampled_from(["polarization", "strain"]), st.booleans())
def test_90_outputs(frac, output, meso):
    model = M90_MESO if meso else M90
    q = model.table.inputs
    lo = 0.0 if output == "strain" else q.minimum  # Remark 6 range for the strain
    u = np.concatenate([[0.0], lo + np.array(frac) * (q.maximum - lo)])
    _check(model, 1e-3 * np.arange(u.size), u, output, "poled")


@settings(deadline=None, max_examples=10)
@given(st.lists(st.integers(0, 10**6), min_size=4, max_size=10), st.sampled_from([0, 1]))
def test_sma_strain_from_tabulated_temperatures(picks, which):
    """Targets made by temperatures on the table's levels above the monotone floor."""
    stress = SMA_PRESET.input.stress_levels[which]
    tq = SMA.temperature_levels
    floor = SMA.monotone_temperature_min(stress)
    levels = tq.levels[tq.levels >= floor]
    if levels.size < 2:
        pytest.skip("no monotone temperature range at this stress")
    temps = levels[np.array(picks) % levels.size]
    u = np.concatenate([[levels[-1]], temps])
    _check(SMA, 0.5 * np.arange(u.size), u, "strain", "austenite", stress=stress)
