import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import hemkit as hk
from hemkit.tables import QuantizedInputs, seed_table_bytes, table_grid_params

MIB, KIB = 2**20, 2**10

MAT180 = hk.Ferro180Material(0.3, 1.0308e7, 0.07, thermal_beta=3.75e-3, activation_gamma=5e-5)
DENS180 = hk.DensityParams(7.581e5, 0.3387, 1.2217e5)


def _models(preset90, rates, grid, **kw):
    if rates in ("thermal",):
        return [hk.Ferroelectric180(MAT180, DENS180, grid, rates=rates, **kw)]
    return [
        hk.Ferroelectric180(MAT180, DENS180, grid, rates=rates, **kw),
        hk.Ferroelectric90(preset90.material, preset90.densities, grid, rates=rates, **kw),
    ]


# ------------------------------------------------------------------ Table 2.2
@pytest.mark.parametrize("kind,coefs", [("ferro180", 2), ("ferro90", 6)])
def test_table_2_2_sizes(preset90, kind, coefs):
    """N_I = N_c = 40, K = 100 (naive, shifted) and J = 100, L = 4 (interleaved)."""
    cls = hk.Ferroelectric180 if kind == "ferro180" else hk.Ferroelectric90
    mat, dens = (MAT180, DENS180) if kind == "ferro180" else (preset90.material, preset90.densities)
    g = hk.GridParams(40, 40)
    naive_q = QuantizedInputs(-1.98e6, 1.98e6, 100)  # 40 kV/m resolution
    shift_q = QuantizedInputs(-2.475e6, 2.475e6, 100)  # 50 kV/m = the E_I spacing
    inter_q = QuantizedInputs(-2.49375e6, 2.49375e6, 400)  # 12.5 kV/m, L = 4
    naive = cls(mat, dens, g, dt=1e-3, table="naive", input_set=naive_q).table
    shifted = cls(mat, dens, table_grid_params(g, shift_q), dt=1e-3, table="shifted", input_set=shift_q).table
    inter = cls(
        mat,
        dens,
        table_grid_params(g, inter_q, 4),
        dt=1e-3,
        table="interleaved",
        interleave=4,
        input_set=inter_q,
    ).table
    assert naive_q.step == pytest.approx(40e3) and shift_q.step == pytest.approx(50e3)
    assert inter_q.step == pytest.approx(12.5e3)
    assert naive.nbytes == seed_table_bytes("naive", 40, 40, 100, n_coefficients=coefs)
    assert shifted.nbytes == seed_table_bytes("shifted", 40, 40, 100, n_coefficients=coefs)
    assert inter.nbytes == seed_table_bytes("interleaved", 40, 40, 400, 4, n_coefficients=coefs)
    printed = {
        "ferro180": (2.44 * MIB, 86.9 * KIB, 348 * KIB),
        "ferro90": (7.32 * MIB, 261 * KIB, 1.018 * MIB),
    }[kind]  # 1.018: errata E4
    for got, want in zip((naive.nbytes, shifted.nbytes, inter.nbytes), printed, strict=True):
        assert got == pytest.approx(want, rel=3e-3)


def test_seed_indexing_example():
    """N_I = 2, N_c = 3, J = 2, L = 3, K = 6 (seed p. 21, corrected in errata E5)."""
    q = QuantizedInputs(0.0, 5.0, 6)  # du = 1, dE_I = L du = 3
    grid = hk.Grid.from_nodes([1.0, 2.0, 3.0], [1 / 3] * 3, [0.0, 3.0], [0.5, 0.5])
    m = hk.Ferroelectric180(
        hk.Ferro180Material(0.3, 1e7, 0.07),
        None,
        grid,
        rates="athermal",
        dt=1e-3,
        table="interleaved",
        interleave=3,
        input_set=q,
    )
    tab = m.table
    assert tab.n_entries == 27  # (N_I + J - 1) N_c L
    assert tab.coefficients.shape[1] == 32  # padded to whole 64-byte lines
    # 1-based i = 6 (u = u_1 + 5 du): l = ((i-1) mod L) + 1 = 3, j = (i - l)/L + 1 = 2,
    # i.e. 0-based sub-table 2, row 1: entry offset (2 * 3 + 1) * N_c
    assert tab.offsets[5] == (2 * 3 + 1) * 3
    assert tab.offsets.tolist() == [0, 9, 18, 3, 12, 21]


@pytest.mark.parametrize("layout,lmul", [("shifted", 1), ("interleaved", 2), ("interleaved", 3)])
def test_uniform_layouts_hold_the_naive_blocks(preset90, layout, lmul):
    q = QuantizedInputs(-1e6, 1e6, 31)
    grid = table_grid_params(hk.GridParams(8, 8), q, lmul)
    for rates in ("activation", "athermal"):
        for naive_m in _models(preset90, rates, grid, dt=1e-3, table="naive", input_set=q):
            other = type(naive_m)(
                naive_m.material,
                naive_m.densities,
                grid,
                rates=rates,
                dt=1e-3,
                table=layout,
                interleave=lmul,
                input_set=q,
            )
            n = naive_m.grid.shape[0] * naive_m.grid.shape[1]
            for lev in range(q.n_levels):
                a = naive_m.table.coefficients[:, naive_m.table.offsets[lev] :][:, :n]
                b = other.table.coefficients[:, other.table.offsets[lev] :][:, :n]
                assert_allclose(b, a, rtol=1e-12, atol=1e-300)


@pytest.mark.parametrize("rates", ["thermal", "activation", "athermal"])
@pytest.mark.parametrize("layout,lmul", [("naive", 1), ("shifted", 1), ("interleaved", 4)])
def test_every_layout_reproduces_direct_rates_at_quantized_inputs(preset90, rates, layout, lmul):
    q = QuantizedInputs(-2e6, 2e6, 129)
    dt = 2e-3
    grid = table_grid_params(hk.GridParams(8, 8), q, lmul)
    t = dt * np.arange(60)
    rng = np.random.default_rng(7)
    u_exact = q.levels[rng.integers(0, q.n_levels, t.size)]
    u = u_exact + rng.uniform(-0.49, 0.49, t.size) * q.step  # rounds back to u_exact
    for direct in _models(preset90, rates, grid):
        tabled = type(direct)(
            direct.material,
            direct.densities,
            grid,
            rates=rates,
            dt=dt,
            table=layout,
            interleave=lmul,
            input_set=q,
        )
        ref = direct.simulate(t, u_exact, "depoled")
        got = tabled.simulate(t, u, "depoled")
        assert_array_equal(got.quantized_inputs[0], u_exact)
        assert got.n_clamped == 0
        assert_allclose(got.integrals, ref.integrals, rtol=1e-12, atol=1e-14)
        assert_allclose(got.final_state.fractions, ref.final_state.fractions, rtol=1e-12, atol=1e-14)


def test_table_step_matches_simulate(preset90):
    m = hk.Ferroelectric90.from_preset(preset90, grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")
    t = 1e-3 * np.arange(25)
    u = 1.5e6 * np.sin(2 * np.pi * 10 * t)
    resp = m.simulate(t, u)
    state = m.initial_state()
    ys = [resp.outputs[:, 0]]
    for v in u[1:]:
        y, state = m.step(v, state)
        ys.append(y)
    assert_allclose(np.array(ys).T, resp.outputs, rtol=0, atol=1e-14)


def test_out_of_range_inputs_are_clamped_counted_and_warned():
    q = QuantizedInputs(-1e6, 1e6, 65)
    m = hk.Ferroelectric180(
        MAT180, DENS180, table_grid_params(hk.GridParams(8, 8), q), dt=1e-3, table="shifted", input_set=q
    )
    t = 1e-3 * np.arange(6)
    u = np.array([0.0, 2e6, 5e5, -3e6, -1e6, 1.2e6])
    with pytest.warns(hk.HemkitWarning, match="3 input sample"):
        r = m.simulate(t, u)
    assert r.n_clamped == 3
    assert_array_equal(r.quantized_inputs[0], np.clip(u, -1e6, 1e6))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ref = m.simulate(t, np.clip(u, -1e6, 1e6))
    assert_array_equal(r.final_state.fractions, ref.final_state.fractions)


def test_from_preset_builds_a_compatible_grid(preset180):
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(16, 16), dt=1e-3, table="shifted")
    q = m.table.inputs
    assert q.n_levels == preset180.input.n_levels
    assert_allclose(np.diff(m.grid.interaction_nodes), q.step, rtol=1e-12)


def test_table_errors(preset90):
    q = QuantizedInputs(-1e6, 1e6, 65)
    with pytest.raises(hk.ParameterError, match="uniform E_I grid"):
        hk.Ferroelectric180(MAT180, DENS180, hk.GridParams(8, 8), dt=1e-3, table="shifted", input_set=q)
    with pytest.raises(hk.ParameterError, match="time step"):
        hk.Ferroelectric180(MAT180, DENS180, hk.GridParams(8, 8), table="naive", input_set=q)
    with pytest.raises(hk.ParameterError, match="implicit-Euler"):
        hk.Ferroelectric180(
            MAT180, DENS180, hk.GridParams(8, 8), dt=1e-3, method="bdf2", table="naive", input_set=q
        )
    with pytest.raises(hk.ParameterError, match="interleave >= 2"):
        hk.Ferroelectric180(MAT180, DENS180, hk.GridParams(8, 8), dt=1e-3, table="interleaved", input_set=q)
    with pytest.raises(hk.ParameterError, match="'naive', 'shifted', 'interleaved'"):
        hk.Ferroelectric180(MAT180, DENS180, hk.GridParams(8, 8), dt=1e-3, table="compressed", input_set=q)
    with pytest.raises(hk.ParameterError, match="input_set"):
        hk.Ferroelectric180(MAT180, DENS180, hk.GridParams(8, 8), dt=1e-3, table="naive")
    m = hk.Ferroelectric180(MAT180, DENS180, hk.GridParams(8, 8), dt=1e-3, table="naive", input_set=q)
    with pytest.raises(hk.ParameterError, match="uniform steps equal to dt"):
        m.simulate([0.0, 1e-3, 3e-3], [0.0, 0.0, 0.0])
    with pytest.raises(hk.ParameterError, match="n_levels must be >= 2"):
        QuantizedInputs(0.0, 1.0, 1)


def test_table_grid_that_truncates_the_density_warns():
    with pytest.warns(hk.HemkitWarning, match="density mass"):  # 8 nodes: mass ~0.4
        hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")


# ------------------------------------------------------------------ active band (issue 27)
SKIPPING_LAWS = ("thermal", "athermal")

def _identity_mask(tab):
    """Entries equal to the identity update, computed from the planes directly."""
    c = tab.coefficients[:, : tab.n_entries]
    ident = (1.0, 0.0) if c.shape[0] == 2 else (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    return np.all(c == np.array(ident)[:, None], axis=0)


@pytest.mark.parametrize("rates", sorted(hk.rates.RATE_LAWS_180))
@pytest.mark.parametrize("layout,lmul", [("naive", 1), ("shifted", 1), ("interleaved", 2)])
def test_band_holds_every_entry_that_can_change_a_cell(preset180, rates, layout, lmul):
    """Outside [band_lo, band_hi) of a row every entry is exactly (g, d) = (1, 0)."""
    from hemkit.tables import BAND_ALIGN

    q = QuantizedInputs(-2e6, 2e6, 33)
    grid = table_grid_params(hk.GridParams(24, 12), q, lmul) if layout != "naive" else hk.GridParams(24, 12)
    m = hk.Ferroelectric180(MAT180, DENS180, grid, rates=rates, dt=1e-4,
                            table=layout, interleave=lmul, input_set=q)  # fmt: skip
    tab = m.table
    nc = 24
    ident = _identity_mask(tab).reshape(-1, nc)
    k = np.arange(nc)
    inside = (k[None, :] >= tab.band_lo[:, None]) & (k[None, :] < tab.band_hi[:, None])
    assert np.all(ident | inside)  # nothing that changes a cell is skipped
    assert (~ident).any()
    if rates in SKIPPING_LAWS:  # the band skips cells (activation laws: no rate underflows to 0)
        assert ident.any() and (~inside).any()
    nonempty = tab.band_hi > tab.band_lo
    assert np.all(tab.band_lo[nonempty] % BAND_ALIGN == 0)
    assert np.all((tab.band_hi[nonempty] % BAND_ALIGN == 0) | (tab.band_hi[nonempty] == nc))
    rows = tab.offsets // nc
    frac = np.array([inside[r : r + 12].sum() / (12 * nc) for r in rows])
    assert_allclose(tab.level_active, frac, rtol=1e-15, atol=0)  # one division (arcp) per level


@pytest.mark.parametrize("rates", sorted(hk.rates.RATE_LAWS_180))
@pytest.mark.parametrize("layout,lmul", [("naive", 1), ("shifted", 1), ("interleaved", 2)])
def test_band_step_is_bit_identical_to_the_dense_step(preset180, rates, layout, lmul):
    """Same state bits after a sine, a held input (creep) and clamped samples; outputs to 1e-14."""
    q = QuantizedInputs(-2e6, 2e6, 33)
    grid = table_grid_params(hk.GridParams(24, 12), q, lmul) if layout != "naive" else hk.GridParams(24, 12)
    m = hk.Ferroelectric180(MAT180, DENS180, grid, rates=rates, dt=1e-4,
                            table=layout, interleave=lmul, input_set=q)  # fmt: skip
    n = 150
    u = 2.3e6 * np.sin(2 * np.pi * np.arange(n) / 60)
    u[90:] = 7.3e5  # held: cells creep towards their fixed points
    t = 1e-4 * np.arange(n)
    dense_tab = m.table.with_band("off")
    band_tab = m.table.with_band("on")
    assert band_tab.uses_band and not dense_tab.uses_band
    m.table = dense_tab
    with pytest.warns(hk.HemkitWarning, match="clamped"):
        ref = m.simulate(t, u, "depoled")
    m.table = band_tab
    with pytest.warns(hk.HemkitWarning, match="clamped"):
        got = m.simulate(t, u, "depoled")
    assert_array_equal(got.final_state.fractions, ref.final_state.fractions)
    assert got.n_clamped == ref.n_clamped > 0
    assert_allclose(got.outputs, ref.outputs, rtol=0, atol=1e-14)
    m.table = band_tab.with_band("settle")  # + the state-based skip of held levels
    assert m.table.uses_settle and not band_tab.uses_settle
    with pytest.warns(hk.HemkitWarning, match="clamped"):
        got = m.simulate(t, u, "depoled")
    assert_array_equal(got.final_state.fractions.view(np.uint64), ref.final_state.fractions.view(np.uint64))
    assert_allclose(got.outputs, ref.outputs, rtol=0, atol=1e-14)


def test_settle_skip_is_bit_identical_and_skips_on_a_held_input(preset180):
    """Held input: every state bit equals the dense loop's at every step while the updated cells
    fall well below the band's; a sine keeps most band cells active (both sides)."""
    from hemkit._kernels import ferro180 as k

    q = QuantizedInputs(-2e6, 2e6, 33)
    m = hk.Ferroelectric180(MAT180, DENS180, table_grid_params(hk.GridParams(24, 12), q, 1), rates="thermal",
                            dt=1e-4, table="shifted", input_set=q)  # fmt: skip
    tab, nc, w = m.table, 24, m._w
    x0 = m.initial_state("depoled").fractions.reshape(-1)
    n = 400
    sine = 1.7e6 * np.sin(2 * np.pi * np.arange(n) / 50)
    held = sine.copy()
    held[30:] = 6.1e5
    for u, most in ((held, False), (sine, True)):
        args = (q.minimum, q.inverse_step, q.n_levels, q.rounding_code, tab.offsets, *tab.coefficients[:2])
        xd, xs = x0.copy(), x0.copy()
        lev, sd, ss = np.empty(n, dtype=np.int64), np.empty(n), np.empty(n)
        work = np.zeros(1, dtype=np.int64)
        for j in (2, 17, 33, 100, n):  # bit-identical after prefixes around flushes (every 16 steps)
            xd[:], xs[:] = x0, x0
            k.evolve180_table(u[:j], *args, xd, w, lev[:j], sd[:j])
            work[0] = 0
            k.evolve180_settle(u[:j], *args, xs, w, tab.band_lo, tab.band_hi, nc, lev[:j], ss[:j], work)
            assert_array_equal(xs.view(np.uint64), xd.view(np.uint64))
        assert_allclose(ss, sd, rtol=0, atol=1e-14)
        band_cells = sum(tab.level_active[v] for v in lev[1:]) * x0.size
        assert (work[0] > 0.5 * band_cells) == most


def test_band_auto_detection(preset90):
    """'auto' keeps the dense step where the band cannot pay; 90-degree tables are all active."""
    from hemkit.tables import BAND_MAX_ACTIVE, BAND_ROW_COST

    q = QuantizedInputs(-2e6, 2e6, 65)
    m90 = hk.Ferroelectric90.from_preset(preset90, grid=hk.GridParams(16, 16), dt=1e-4, table="shifted",
                                         input_set=q)  # fmt: skip
    assert not _identity_mask(m90.table).any()
    assert m90.table.active_fraction == 1.0
    assert not m90.table.uses_band and not m90.table.with_band("on").uses_band  # no 90-degree band kernel
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(16, 16), dt=1e-4, table="shifted", input_set=q)
    tab = m.table
    assert tab.band_cost == pytest.approx(tab.active_fraction + BAND_ROW_COST / 16, rel=1e-15)
    assert tab.uses_band == (tab.band_cost <= BAND_MAX_ACTIVE)
    assert not tab.with_band("off").uses_band and tab.with_band("on").uses_band
    with pytest.raises(hk.ParameterError, match="band"):
        tab.with_band("sometimes")


def test_band_inverse_matches_the_dense_inverse(preset180):
    q = QuantizedInputs(-2e6, 2e6, 65)
    m = hk.Ferroelectric180.from_preset(preset180, grid=hk.GridParams(16, 16), dt=1e-4, table="shifted",
                                        input_set=q)  # fmt: skip
    t = 1e-4 * np.arange(120)
    target = 0.25 * np.sin(2 * np.pi * np.arange(120) / 50)
    out = {}
    for mode in ("off", "on"):
        m.table = m.table.with_band(mode)
        out[mode] = hk.invert(m, t, target, initial_state="depoled", warm_start=True)
    a, b = out["off"], out["on"]
    assert_array_equal(b.levels, a.levels)
    assert_allclose(b.inputs, a.inputs, rtol=1e-12, atol=0)
    assert_array_equal(b.final_state.fractions, a.final_state.fractions)
    assert 30 < b.exact.sum() < 119  # both the exact correction and the bracket ends are exercised
