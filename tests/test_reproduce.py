"""The reproduction's computed sentences and signals (hemkit.reproduce.ch2 / ch3)."""

from types import SimpleNamespace

import numpy as np
import pytest

from hemkit.reproduce import _inverse_case, ch2, ch3


def test_table_2_2_sentence_is_computed_from_the_bytes():
    seed = [(v180, v90) for _, v180, _, v90 in ch2.SEED_TABLE_2_2]
    exact = ch2._table_2_2_sentence([round(a) for a, _ in seed], [round(b) for _, b in seed])
    assert "6 of 6 entries match" in exact and "differing" not in exact
    measured = [round(a) for a, _ in seed[:2]] + [356_352], [round(b) for _, b in seed[:2]] + [1_067_520]
    text = ch2._table_2_2_sentence(*measured)
    assert "5 of 6 entries match" in text
    assert "printed 1.081 MB where the table holds 1,067,520 B" in text


def test_winners_pick_the_smallest_mean_error():
    study = SimpleNamespace(
        methods=("a", "b"),
        mean_error={"a": np.array([[1.0, 0.1]]), "b": np.array([[2.0, 0.01]])},
    )
    assert ch2._winners(study).tolist() == [["a", "b"]]


def test_creep_field_holds_at_the_coercive_field_for_ten_tau():
    t, e = ch3.creep_field(0.75e6, 0.07, 5e-3, n_cycles=1)
    assert np.allclose(np.diff(t), 5e-3)
    flat = np.flatnonzero(np.diff(e) == 0)
    runs = np.split(flat, np.flatnonzero(np.diff(flat) > 1) + 1)
    assert [round(e[r[0]] / 1e6, 2) for r in runs] == [0.75, 0.75, -0.75]
    assert all(abs(r.size * 5e-3 - 0.7) <= 5e-3 for r in runs)  # 10 tau at the hold


def test_hold_creep_measures_the_change_at_constant_field():
    e = np.array([0.0, 1.0, 1.0, 1.0, 2.0, 2.0])
    p = np.array([0.0, 0.5, 0.7, 0.8, 0.9, 0.95])
    assert ch3._hold_creep(np.arange(6.0), e, p) == pytest.approx(0.3)


def test_first_inverse_input_is_the_one_that_made_the_initial_state():
    inv = SimpleNamespace(inputs=np.array([-1.0, -1.0, 0.5]))
    u = _inverse_case._with_first_input(inv, -1.5)
    assert u.tolist() == [-1.5, -1.0, 0.5] and inv.inputs[0] == -1.0


def test_table_3_2_sentence_follows_the_numbers(tmp_path, monkeypatch):
    item = ch3.table_3_2(tmp_path, True)
    assert "about one above" in item.sentence  # hemkit bisects to the exact level
    # with seed counts equal to hemkit's the explanation no longer applies, and the text says so
    calls = {int(r.split("|")[1]): float(r.split("|")[2]) for r in item.table_md.splitlines()[2:]}
    fake = {m: (c, ch3.SEED_TABLE_3_2[m][1]) for m, c in calls.items()}
    monkeypatch.setattr(ch3, "SEED_TABLE_3_2", fake)
    other = ch3.table_3_2(tmp_path, True)
    assert "about one above" not in other.sentence and "would predict about +1" in other.sentence


def test_sma_loops_item_reports_shape_memory_and_pseudoelasticity(tmp_path):
    item = ch3.fig_sma_loops(tmp_path, True)
    assert all((tmp_path / f).stat().st_size > 10_000 for f in item.files)
    residual = {float(r.split("|")[1].strip().rstrip(" K")): float(r.split("|")[2]) for r in
                item.table_md.splitlines()[2:]}  # fmt: skip
    assert residual[250.0] > 3.0  # % strain left below M_f
    assert abs(residual[370.0]) < 1e-6  # pseudoelastic loop closes above A_f
