"""Table layouts at sizes the presets never use: odd cell counts, levels not dividing K."""

import warnings

import numpy as np
import pytest

import hemkit as hk
from hemkit.tables import QuantizedInputs, seed_table_bytes

from .tolerances import KERNEL_VS_NAIVE


def _table_model(preset, cls):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return cls.from_preset(preset, grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")


# ------------------------------------------------------------------ odd cell counts


@pytest.mark.parametrize("kind", ["ferro180", "ferro90"])
def test_table_step_with_an_odd_cell_count(kind, preset180, preset90):
    """N_I N_c odd (5 x 3): the unrolled table loops' scalar tail is used. Kills ferro180.table-odd-tail."""
    preset, cls = (preset180, hk.Ferroelectric180) if kind == "ferro180" else (preset90, hk.Ferroelectric90)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        tabled = cls.from_preset(preset, grid=hk.GridParams(3, 5, rule="gauss"), dt=1e-3, table="shifted")
    assert tabled.grid.shape == (5, 3)
    direct = cls(preset.material, preset.densities, tabled.grid, rates=tabled.rates)
    t = 1e-3 * np.arange(30)
    u = 1.5e6 * np.sin(2 * np.pi * 20 * t)
    got = tabled.simulate(t, u)
    ref = direct.simulate(t, got.quantized_inputs[0])
    np.testing.assert_allclose(got.integrals, ref.integrals, **KERNEL_VS_NAIVE)
    # read-only candidates (the inverse's evaluation kernel) against committed steps
    q = tabled.table.inputs
    cands = q.levels[::16]
    y = tabled.step_outputs(cands, got.final_state)
    for i, c in enumerate(cands):
        yi, _ = tabled.step(c, got.final_state)
        np.testing.assert_allclose(y[:, i], np.atleast_1d(yi), rtol=1e-13, atol=1e-15)


# ------------------------------------------------------------------ table sizes


def test_interleaved_size_when_levels_do_not_divide(preset180):
    """K = 7 levels, L = 3: J = ceil(7/3) = 3 rows per sub-table. Kills tables.seed-bytes-floor."""
    q = QuantizedInputs(0.0, 6.0, 7)  # du = 1, dE_I = L du = 3
    grid = hk.Grid.from_nodes([1.0, 2.0, 3.0], [1 / 3] * 3, [0.0, 3.0], [0.5, 0.5])
    m = hk.Ferroelectric180(preset180.material, None, grid, rates="athermal", dt=1e-3, table="interleaved",
                            interleave=3, input_set=q)  # fmt: skip
    assert m.table.n_entries == (2 + 3 - 1) * 3 * 3
    assert seed_table_bytes("interleaved", 2, 3, 7, 3) == 16 * (2 + 3 - 1) * 3 * 3
    assert m.table.nbytes == seed_table_bytes("interleaved", 2, 3, 7, 3)
    # every level's block of N_I N_c entries lies inside its own sub-table
    sub_size = m.table.n_entries // 3
    for lev, start in enumerate(m.table.offsets):
        sub = lev % 3
        assert sub * sub_size <= start and start + 2 * 3 <= (sub + 1) * sub_size
