"""Tests that close the gaps a mutation run found (issue 17; harness: tools/mutate.py).

Each test names the mutant(s) of ``tools/mutate.py`` it kills. They pin behaviour at the
edges the rest of the suite never lands on: one level past the quantized range, inputs that
put E + E_I exactly on +-F_c, the bracket choice of the bisection, the 90-degree 2x2 solve
with both 90 -> +- rates active, and the row count of every CSV the command line writes.
"""

import csv
import dataclasses
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import hemkit as hk
from hemkit._kernels import threshold as _kt
from hemkit.models.realtime import TableStepper
from hemkit.tables import QuantizedInputs, seed_table_bytes

from . import naive
from .tolerances import KERNEL_VS_NAIVE

# ------------------------------------------------------------------ quantizer at the range ends


def _table_model(preset, cls):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        return cls.from_preset(preset, grid=hk.GridParams(8, 8), dt=1e-3, table="shifted")


def _edge_inputs(q):
    """0.6 and 1.4 steps beyond each end, and the end levels they must clamp to."""
    s = q.step
    beyond = np.array([q.maximum + 0.6 * s, q.maximum + 1.4 * s, q.minimum - 0.6 * s, q.minimum - 1.4 * s])
    ends = np.array([q.maximum, q.maximum, q.minimum, q.minimum])
    return beyond, ends


def test_quantizer_clamps_just_beyond_each_end(preset180):
    """Kills cells.quantize-upper-clamp / -lower-clamp (clamping one level too late)."""
    q = _table_model(preset180, hk.Ferroelectric180).table.inputs
    beyond, _ = _edge_inputs(q)
    levels, clamped = q.quantize(beyond)
    assert_array_equal(levels, [q.n_levels - 1, q.n_levels - 1, 0, 0])
    assert clamped == 4
    inside = np.array([q.maximum - 0.4 * q.step, q.minimum + 0.4 * q.step])
    levels, clamped = q.quantize(inside)
    assert_array_equal(levels, [q.n_levels - 1, 0])
    assert clamped == 0


@pytest.mark.parametrize("kind", ["ferro180", "ferro90"])
def test_table_simulate_beyond_the_ends_equals_the_end_levels(kind, preset180, preset90):
    """Table simulate: the same state and integrals as at the end level, clamps counted."""
    preset, cls = (preset180, hk.Ferroelectric180) if kind == "ferro180" else (preset90, hk.Ferroelectric90)
    m = _table_model(preset, cls)
    q = m.table.inputs
    beyond, ends = _edge_inputs(q)
    t = m.dt * np.arange(5)
    with pytest.warns(hk.HemkitWarning, match="4 input sample"):
        got = m.simulate(t, np.concatenate([[0.0], beyond]), "depoled")
    ref = m.simulate(t, np.concatenate([[0.0], ends]), "depoled")
    assert got.n_clamped == 4 and ref.n_clamped == 0
    assert_array_equal(got.quantized_inputs, ref.quantized_inputs)
    assert_array_equal(got.integrals, ref.integrals)
    assert_array_equal(got.final_state.fractions, ref.final_state.fractions)


@pytest.mark.parametrize("kind", ["ferro180", "ferro90"])
def test_table_stepper_beyond_the_ends_equals_the_end_levels(kind, preset180, preset90):
    """TableStepper (stream_step kernels): same state as at the end level, clamps counted."""
    preset, cls = (preset180, hk.Ferroelectric180) if kind == "ferro180" else (preset90, hk.Ferroelectric90)
    m = _table_model(preset, cls)
    beyond, ends = _edge_inputs(m.table.inputs)
    a = TableStepper(m, "depoled")
    b = TableStepper(m, "depoled")
    for u_out, u_end in zip(beyond, ends, strict=True):
        a.step(u_out)
        b.step(u_end)
        assert_array_equal(a.snapshot().fractions, b.snapshot().fractions)
    assert a.n_clamped == 4 and b.n_clamped == 0


def test_inverse_beyond_reach_ends_on_the_end_levels(preset180):
    """Infeasible targets above and below: the end levels, and the state they produce."""
    m = _table_model(preset180, hk.Ferroelectric180)
    q = m.table.inputs
    t = m.dt * np.arange(5)
    targets = np.array([0.0, 5.0, 5.0, -5.0, -5.0])  # C/m^2, far beyond +-P_R
    with pytest.warns(hk.HemkitWarning, match="infeasible"):
        resp = hk.invert(m, t, targets, initial_state="depoled")
    assert resp.infeasible[1:].all()
    assert_array_equal(resp.levels[1:], [q.n_levels - 1, q.n_levels - 1, 0, 0])
    ends = np.concatenate([[0.0], q.levels[resp.levels[1:]]])
    ref = m.simulate(t, ends, "depoled")
    assert_array_equal(resp.final_state.fractions, ref.final_state.fractions)


# ------------------------------------------------------------------ slow-input rule at a tie

#: Hand-built grid with integer fields [V/m] (exact in binary) and dyadic weights, so that
#: E + E_I lands exactly on +-F_c and every weighted sum is exact in any order.
TIE_COERCIVE = np.array([2.0, 3.0])
TIE_INTERACTION = np.array([-1.0, 0.0, 1.0])
#: inputs hitting E + E_I = +-F_c at several cells (2: E_I = 0 on F_c = 2, E_I = 1 on F_c = 3, ...)
TIE_INPUTS = np.array([0.0, 2.0, 1.0, 3.0, 0.0, -2.0, -1.0, -3.0, 4.0, -4.0])


def _tie_model(preset180):
    grid = hk.Grid.from_nodes(TIE_COERCIVE, [0.5, 0.25], TIE_INTERACTION, [0.25, 0.5, 0.25])
    return hk.Ferroelectric180(preset180.material, None, grid, rates="athermal", method="slow_input")


def test_slow_input_tie_keeps_the_state_exactly_as_naive(preset180):
    """Convention: a tie |E + E_I| = F_c keeps the state (strict (2.18), as the athermal (2.16)).

    Kills ferro180.slow-up-tie / slow-down-tie (>= / <= in evolve180_slow).
    """
    m = _tie_model(preset180)
    x0 = np.full(m.state_shape, 0.5)  # half-switched: a tie that switches is visible either way
    t = np.arange(TIE_INPUTS.size, dtype=float)
    ref_sums, ref_x = naive.simulate_180(m, t, TIE_INPUTS, x0, "athermal", method="slow_input")
    resp = m.simulate(t, TIE_INPUTS, initial_state=x0)
    assert_array_equal(resp.integrals[0], ref_sums)
    assert_array_equal(resp.final_state.fractions, ref_x)
    # by hand, after u = 2 only (E_I, F_c) = (1, 2) switches up; the ties (0, 2), (1, 3) keep 0.5
    one = m.simulate(t[:2], TIE_INPUTS[:2], initial_state=x0).final_state.fractions
    assert_array_equal(one, [[0.5, 0.5], [0.5, 0.5], [1.0, 0.5]])
    # u = -2: only (-1, 2) switches down; (0, 2) and (-1, 3) are ties
    down = m.simulate(t[:2], [0.0, -2.0], initial_state=x0).final_state.fractions
    assert_array_equal(down, [[0.0, 0.5], [0.5, 0.5], [0.5, 0.5]])


def test_athermal_rates_at_a_tie_match_naive(preset180):
    """Implicit Euler with the athermal law (2.16) at ties: no switching, as naive.

    Kills rates.athermal-tie.
    """
    m = _tie_model(preset180)
    m = hk.Ferroelectric180(preset180.material, None, m.grid, rates="athermal")
    x0 = np.full(m.state_shape, 0.5)
    t = 1e-2 * np.arange(TIE_INPUTS.size)
    ref_sums, ref_x = naive.simulate_180(m, t, TIE_INPUTS, x0, "athermal")
    resp = m.simulate(t, TIE_INPUTS, initial_state=x0)
    np.testing.assert_allclose(resp.integrals[0], ref_sums, **KERNEL_VS_NAIVE)
    np.testing.assert_allclose(resp.final_state.fractions, ref_x, **KERNEL_VS_NAIVE)
    one = m.simulate(t[:2], TIE_INPUTS[:2], initial_state=x0).final_state.fractions
    assert_array_equal(one[:2], 0.5)  # E_I = -1, 0 at u = 2: inside or on F_c, rates zero
    assert one[2, 1] == 0.5 and one[2, 0] > 0.5  # (1, 3) is a tie; (1, 2) switches up


def test_threshold_rule_agrees_with_the_grid_rule_off_the_boundary(preset180):
    """The O(N_c) thresholds bound the grid's switched set; a cell on the boundary keeps its state.

    Same convention as the grid rule: the threshold f_k separates x+ = 1 (E_I > f_k) from 0
    (E_I < f_k); the point E_I = f_k carries no interaction mass in the O(N_c) model, and on a
    grid it keeps its previous value. Kills threshold.clip-* and the grid tie mutants.
    """
    m = _tie_model(preset180)
    t = np.arange(2, dtype=float)
    ei = TIE_INTERACTION[:, None]
    for start in ("poled", "poled_negative"):
        state = m.initial_state(start)
        f = np.full(TIE_COERCIVE.size, -np.inf if start == "poled" else np.inf)
        for u in TIE_INPUTS[1:]:
            prev = state.fractions.copy()
            state = m.simulate(t, [0.0, u], initial_state=state).final_state
            sums = np.empty(2)
            _kt.evolve_threshold(np.array([0.0, u]), f, TIE_COERCIVE, np.ones(2), 1, -10.0, 10.0,
                                 np.zeros(1), np.ones(1), np.zeros(1), 1.0, np.zeros(2), sums)  # fmt: skip
            x = state.fractions
            above, below, on = ei > f[None, :], ei < f[None, :], ei == f[None, :]
            assert (x[above] == 1.0).all() and (x[below] == 0.0).all(), (start, u)
            assert_array_equal(x[on], prev[on])


def test_threshold_one_step_clip_at_a_fixed_input(preset180):
    """One step at a fixed field: f <- clip(f, -F_c - u, F_c - u), exactly (ties included).

    Kills threshold.clip-sign / clip-swap (a sign slip in the clip range).
    """
    m = hk.SlowInputFerroelectric180(preset180.material, preset180.densities, n_coercive=4)
    fc = m.coercive_nodes
    u = 3.0e5
    top, bottom = fc - u, -fc - u
    cases = {
        "above": top + 1e5,
        "on top": top,
        "inside": 0.5 * (top + bottom),
        "on bottom": bottom,
        "below": bottom - 1e5,
    }
    for name, f in cases.items():
        _, new = m.step(u, hk.ThresholdState(np.array(f)))
        assert_array_equal(new.thresholds, np.clip(f, bottom, top), err_msg=name)
    # the same through simulate, from the named states
    up = m.simulate([0.0, 1.0], [0.0, u], "poled_negative").final_state.thresholds
    dn = m.simulate([0.0, 1.0], [0.0, u], "poled").final_state.thresholds
    assert_array_equal(up, top)
    assert_array_equal(dn, bottom)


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


# ------------------------------------------------------------------ inverse: bounds


@pytest.mark.parametrize(
    ("n_levels", "calls"), [(1, 1), (2, 2), (3, 2), (7, 3), (8, 4), (255, 8), (256, 9), (257, 9)]
)
def test_worst_case_calls_at_powers_of_two(n_levels, calls):
    """ceil(log2(M + 1)) exactly, also where M + 1 is a power of two. Kills search.ceil-log2."""
    assert hk.worst_case_forward_calls(n_levels) == calls


def test_exact_correction_never_leaves_the_range(preset180):
    """A target 0.8 steps' worth above the top level: infeasible, input inside the top cell.

    The linear correction u* = (y* - A)/B lies beyond the range and must not be accepted.
    Kills inverse.exact-accepts-clamped.
    """
    m = _table_model(preset180, hk.Ferroelectric180)
    q = m.table.inputs
    state = m.initial_state("poled")
    y_top, y_in = m.step_outputs([q.maximum, q.maximum - 0.4 * q.step], state)[0]
    slope = (y_top - y_in) / (0.4 * q.step)
    target = y_top + 0.8 * q.step * slope
    with pytest.warns(hk.HemkitWarning, match="infeasible"):
        resp = hk.invert(m, m.dt * np.arange(2), [0.0, target], initial_state="poled")
    assert resp.infeasible[1] and not resp.exact[1]
    assert resp.levels[1] == q.n_levels - 1
    assert q.maximum <= resp.inputs[1] < q.maximum + 0.5 * q.step


# ------------------------------------------------------------------ bisection: the closer level


def _check_closer_level(m, t, targets, output, lo_level):
    q = m.table.inputs
    resp = hk.invert(m, t, targets, output=output, exact=False)
    assert not resp.exact.any() and not resp.infeasible.any()
    sim = m.simulate(t, resp.inputs)
    assert_array_equal(np.rint((sim.quantized_inputs[0] - q.minimum) / q.step), resp.levels)
    values = q.levels[lo_level:]
    idx = m.output_names.index(output)
    state = m.initial_state()
    n_upper = 0
    for k in range(1, t.size):
        y = m.step_outputs(values, state)[idx]
        err = np.abs(y - targets[k])
        want = lo_level + int(np.argmin(err))
        assert resp.levels[k] == want, (k, resp.levels[k], want)
        n_upper += int(y[want - lo_level] > targets[k])
        state = m.simulate(t[k - 1 : k + 1], resp.inputs[k - 1 : k + 1], initial_state=state).final_state
    assert 0 < n_upper < t.size - 1  # both bracket ends were chosen somewhere


def _noisy_targets(m, t, u, output, lo_level, seed):
    """Forward outputs plus noise of up to 0.45 output steps between levels (no exact hits)."""
    idx = m.output_names.index(output)
    y = m.simulate(t, u).output(output)
    spacing = np.median(
        np.abs(np.diff(m.step_outputs(m.table.inputs.levels[lo_level:], m.initial_state())[idx]))
    )
    return y + np.random.default_rng(seed).uniform(-0.45, 0.45, t.size) * spacing


def test_bisection_picks_the_closer_level_180(preset180):
    """Kills search.choose-always-upper / -always-lower (exact=False: no linear correction)."""
    m = _table_model(preset180, hk.Ferroelectric180)
    t = m.dt * np.arange(25)
    u = 8e5 * np.sin(np.linspace(0, 3 * np.pi, t.size))
    _check_closer_level(m, t, _noisy_targets(m, t, u, "polarization", 0, 17), "polarization", 0)


def test_bisection_picks_the_closer_level_90_strain(preset90):
    m = _table_model(preset90, hk.Ferroelectric90)
    q = m.table.inputs
    t = m.dt * np.arange(20)
    u = 1e6 + 6e5 * np.sin(np.linspace(0, 2 * np.pi, t.size))
    lo = int(np.argmax(q.levels >= 0.0))
    _check_closer_level(m, t, _noisy_targets(m, t, u, "strain", lo, 4), "strain", lo)


# ------------------------------------------------------------------ 90-degree 2x2 solve


def test_90_kernel_matches_naive_with_tensile_prestress(preset90):
    """Tensile prestress: the athermal 90 -> + and 90 -> - rates are both non-zero somewhere.

    With the preset's compressive prestress they never are, so a dropped off-diagonal term of
    the 2x2 determinant (m01 m10) goes unseen. Kills cells.ie90-det-drop-offdiag.
    """
    mat = dataclasses.replace(preset90.material, prestress=6.0e8)
    m = hk.Ferroelectric90(mat, preset90.densities, hk.GridParams(8, 8), rates="athermal")
    t = 2e-3 * np.arange(30)
    u = 2e5 * np.sin(2 * np.pi * 8 * t)
    both = [
        (r["90+"] > 0 and r["90-"] > 0)
        for fc in m.grid.coercive_nodes
        for ei in m.grid.interaction_nodes
        for r in [naive.rate_90("athermal", u[3] + ei, fc, mat)]
    ]
    assert any(both)
    x0 = m.initial_state("poled").fractions
    sd, st, (xp, xm) = naive.simulate_90(m, t, u, x0, "athermal")
    resp = m.simulate(t, u, initial_state="poled")
    np.testing.assert_allclose(resp.integrals[0], sd, **KERNEL_VS_NAIVE)
    np.testing.assert_allclose(resp.integrals[1], st, **KERNEL_VS_NAIVE)
    np.testing.assert_allclose(resp.final_state.fractions[0], xp, **KERNEL_VS_NAIVE)
    np.testing.assert_allclose(resp.final_state.fractions[1], xm, **KERNEL_VS_NAIVE)


# ------------------------------------------------------------------ CSV row counts of the CLI

ENV = {**os.environ, "PYTHONWARNINGS": "ignore"}


def _cli(*args, cwd):
    r = subprocess.run([sys.executable, "-m", "hemkit.cli", *args, "--quiet"], capture_output=True,
                       text=True, cwd=cwd, env=ENV, timeout=300)  # fmt: skip
    assert r.returncode == 0, r.stderr
    return r


def _rows(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.reader(fh))


def _signal_args(duration, dt):
    return ["--duration", repr(duration), "--dt", repr(dt)]


@pytest.mark.parametrize(
    "args,n_samples",
    [
        (["simulate", "pzt_180deg_smith2005", "--grid", "8", *_signal_args(0.05, 1e-3)], 51),
        (["simulate", "pzt_90deg_smith2005", "--grid", "8", "--table", "shifted",
          *_signal_args(0.03, 1e-3)], 31),
        (["simulate", "sma_niti_illustrative", "--grid", "8", "--amplitude", "40", "--offset", "345",
          "--frequency", "0.02", "--stress", "2e8", *_signal_args(10.0, 0.5)], 21),
        (["invert", "pzt_180deg_smith2005", "--grid", "8", *_signal_args(0.04, 1e-3)], 41),
        (["invert", "pzt_90deg_smith2005", "--grid", "8", "--amplitude", "5e5", "--offset", "1e6",
          *_signal_args(0.02, 1e-3)], 21),
    ],
)  # fmt: skip
def test_cli_csv_has_one_row_per_sample(args, n_samples, tmp_path):
    """Header plus one row per time sample, every row full. Kills base.to_csv-drop-last etc."""
    out = tmp_path / "o"
    _cli(*args, "--out", str(out), cwd=tmp_path)
    rows = _rows(out / f"{args[0]}.csv")
    assert len(rows) == 1 + n_samples
    assert len({len(r) for r in rows}) == 1
    times = np.array([float(r[0]) for r in rows[1:]])
    dt = float(args[args.index("--dt") + 1])
    np.testing.assert_allclose(times, dt * np.arange(n_samples), rtol=0, atol=1e-12 * dt * n_samples)


def test_cli_demo_and_control_csv_row_counts(tmp_path):
    _cli("demo", "--grid", "8", "--duration", "0.03", "--out", str(tmp_path / "d"), cwd=tmp_path)
    assert len(_rows(tmp_path / "d" / "demo.csv")) == 1 + 31
    spec = tmp_path / "spec.toml"
    spec.write_text("[plant]\ngrid = 8\n[reference]\nduration = 0.01\n")
    _cli("control", str(spec), "--out", str(tmp_path / "c"), cwd=tmp_path)
    rows = _rows(tmp_path / "c" / "control.csv")
    assert len(rows) == 1 + 100  # t = dt * arange(round(0.01 / 1e-4))
    assert len({len(r) for r in rows}) == 1


def test_reproduce_csv_tables_have_every_row(tmp_path):
    """The reproduction's CSV writer (every ``hemkit reproduce`` table).

    Kills reproduce.write_csv-drop-last.
    """
    from hemkit.reproduce._common import write_csv

    rows = [[i, i * i] for i in range(7)]
    assert write_csv(tmp_path, "t.csv", ["a", "b"], rows) == "t.csv"
    got = _rows(tmp_path / "t.csv")
    assert got[0] == ["a", "b"] and len(got) == 1 + len(rows)
    assert got[-1] == ["6", "36"]


# ------------------------------------------------------------------ sliding-mode laws


@pytest.mark.parametrize("ratio", [-10.0, -1.5, -0.5, 0.0, 0.5, 1.5, 10.0])
def test_boundary_layer_saturates_on_both_sides(ratio):
    """w = -K sat(s / phi) for s on either side of the layer. Kills closedloop.sat-lower."""
    rod = hk.RodActuator(a=-1.137e5, b=1.124e5)
    phi = 1e-5
    c = hk.BoundaryLayerController(rod, lam=10.0, eta=1e-3, e_max=0.5, phi=phi)
    yd, y = 3e-4, 3e-4 + ratio * phi  # first call: y1 = 0, so s = y - y_d
    u, info = c.step(0.0, (yd, 0.0), y)
    assert info["surface"] == pytest.approx(ratio * phi, rel=1e-9, abs=1e-20)
    want = info["u_eq"] - c.gain * float(np.clip(ratio, -1.0, 1.0)) / rod.b
    assert u == pytest.approx(want, rel=1e-12, abs=1e-18)


def test_adaptive_plant_rule_at_a_tie():
    """The adaptive loop's own copy of rule (2.18): strict at ties, commit and read-only evaluation.

    Kills adaptive.commit-slow-tie / adaptive.eval-slow-tie.
    """
    from hemkit._kernels import adaptive as _ka

    ei, fc = TIE_INTERACTION, TIE_COERCIVE
    fi, fcb = np.ones((1, ei.size)), np.ones((1, fc.size))
    w = np.full(ei.size * fc.size, 0.25)
    for u in TIE_INPUTS[1:]:
        x = np.full(ei.size * fc.size, 0.5)
        ee = ei[:, None] + u
        want = np.where(ee > fc[None, :], 1.0, np.where(ee < -fc[None, :], 0.0, 0.5)).reshape(-1)
        params = np.array([1.0, 0.0, 0.0])  # packed (scale, c1, c2); unused by the slow-input rule
        got = _ka.eval_weighted(u, x, ei, fc, w, _ka.SLOW_INPUT, 2, params, 1.0, 0.0, 1.0, np.zeros((1, 2)))
        assert got == float(w @ want), u
        reg = np.empty(1)
        _ka.commit_regressors(u, x, ei, fc, fi, fcb, _ka.SLOW_INPUT, 2, params, 1.0, 0.0, 1.0,
                              np.zeros((1, 2)), np.empty(1), reg)  # fmt: skip
        assert_array_equal(x, want)
        assert reg[0] == want.sum()


# ------------------------------------------------------------------ calibration Jacobian


def test_lsq_jacobian_matches_central_differences_for_every_parameter():
    """The analytic columns of the linear coefficients (1/eta enters as 1/x) vs differences.

    Kills lsq.inverse-amplitude-sign (a sign slip there leaves every standard deviation
    unchanged; only correlations flip).
    """
    from hemkit.calibrate import FitProblem, Record
    from hemkit.calibrate.lsq import jacobian

    u = 1.8e6 * np.sin(np.linspace(0.0, 4 * np.pi, 80))
    names = ["remanence_polarization", "inverse_susceptibility", "coercive_mean"]
    prob = FitProblem(Record(u, np.zeros(u.size)), "pzt_180deg_smith2005", names, grid=8, rates="athermal",
                      method="slow_input")  # fmt: skip
    assert prob.n_nonlinear == 1  # P_R and 1/eta are linear coefficients, F_c_bar is not
    z = prob.z0() + 0.05  # off the reference point
    w = np.full(prob.data().size, 2.0)
    jac = jacobian(prob, z, w)
    for k in range(z.size):
        h = 1e-4 * max(1.0, abs(z[k]))
        zp, zm = z.copy(), z.copy()
        zp[k] += h
        zm[k] -= h
        col = -w * (prob.predict(zp) - prob.predict(zm)) / (2 * h)
        tol = dict(rtol=1e-4, atol=1e-9 * np.abs(col).max())
        np.testing.assert_allclose(jac[:, k], col, **tol, err_msg=prob.names[k])


# ------------------------------------------------------------------ CSV writers, direct


def test_to_csv_writes_every_row(preset180, tmp_path):
    """HysteresisResponse / InverseResponse .to_csv (the CLI writes through io.write_csv).

    Kills base.to_csv-drop-last, bisection.to_csv-drop-last.
    """
    m = _table_model(preset180, hk.Ferroelectric180)
    t = m.dt * np.arange(23)
    resp = m.simulate(t, 5e5 * np.sin(t * 300.0))
    rows = _rows(resp.to_csv(tmp_path / "s.csv"))
    assert len(rows) == 1 + t.size and float(rows[-1][0]) == t[-1]
    inv = hk.invert(m, t, resp.polarization)
    rows = _rows(inv.to_csv(tmp_path / "i.csv"))
    assert len(rows) == 1 + t.size and float(rows[-1][0]) == t[-1]


def test_write_csv_across_block_boundaries(tmp_path):
    """The blocked writer (65536 rows per block): every row, in order. Kills io.write_csv-block-edge."""
    from hemkit.io import WRITE_BLOCK, write_csv

    n = 2 * WRITE_BLOCK + 3
    data = np.vstack([np.arange(n, dtype=float), np.arange(n) % 2])
    write_csv(tmp_path / "big.csv", ["k", "flag"], data, int_columns=(1,))
    lines = (tmp_path / "big.csv").read_text().splitlines()
    assert len(lines) == 1 + n
    for k in (WRITE_BLOCK - 1, WRITE_BLOCK, 2 * WRITE_BLOCK - 1, n - 1):
        assert lines[1 + k] == f"{float(k)!r},{k % 2}"


# ------------------------------------------------------------------ bender controllers


def test_pi_back_calculation_reduces_the_integral_while_saturated():
    """dI/dt = k_i e + (u - v)/T_t: one saturated step, by hand. Kills pi.antiwindup-sign."""
    from hemkit.controllers import PIController

    c = PIController(kp=0.01, ki=0.02, output_max=0.45, tracking_time=0.5)
    u0, i0 = c.step(0.0, (120.0, 0.0), 20.0)  # e = 100: v = 1.0, saturated at 0.45
    assert u0 == 0.45 and i0["unsaturated"] == pytest.approx(1.0)
    _, i1 = c.step(0.1, (120.0, 0.0), 20.0)
    assert i1["integral"] == pytest.approx(0.1 * (0.02 * 100.0 + (0.45 - 1.0) / 0.5), rel=1e-12)


def test_temperature_observer_corrects_towards_the_measured_angle():
    """L (theta - theta_o) pulls T_o up for a larger measured angle. Kills observer.correction-sign."""
    from hemkit.bender import SmaBender
    from hemkit.controllers import TemperatureObserver

    b = SmaBender.from_preset(grid=hk.GridParams(8, 8), dt=0.02)
    temps = {}
    for gain in (0.0, 1.0):
        for offset in (-5.0, 5.0):
            obs = TemperatureObserver(b, gain=gain, initial_temperature=330.0)
            temps[gain, offset] = obs.update(0.5, obs.state.angle + offset).temperature
    assert temps[0.0, -5.0] == temps[0.0, 5.0]
    assert temps[1.0, 5.0] > temps[0.0, 5.0] > temps[1.0, -5.0]


def test_bender_smc_never_drives_current_to_cool():
    """v < 0 (the target is colder) gives u = 0, v > 0 a current. Kills bender_smc.cooling-current."""
    from hemkit.bender import SmaBender
    from hemkit.controllers import BenderSlidingModeController, TemperatureObserver

    b = SmaBender.from_preset(grid=hk.GridParams(8, 8), dt=0.02)
    lo, hi = b.angle_range()
    seen = set()
    for start in (b.thermal.T_inf, b.thermal.T_inf + 80.0):
        for ref in (lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo)):
            obs = TemperatureObserver(b, gain=0.0, initial_temperature=start)
            c = BenderSlidingModeController(obs, (0.0, 0.0, 0.0), lam=5.0, eta=1.0, current_max=2.0)
            u, info = c.step(0.0, (ref, 0.0), obs.state.angle)
            colder = info["desired_temperature"] < info["observer_temperature"] - 5.0
            hotter = info["desired_temperature"] > info["observer_temperature"] + 5.0
            if colder:
                assert u == 0.0, (start, ref)
                seen.add("cool")
            elif hotter:
                assert u > 0.0, (start, ref)
                seen.add("heat")
    assert seen == {"cool", "heat"}
