"""The computed sentences of ``hemkit reproduce ch2/ch3``: each claim on both sides of its threshold.

Every sentence that compares with the seed is a small function of numbers; these tests feed it
hand-made numbers just inside and just outside each threshold and check the claim flips.
"""

import numpy as np
import pytest

from hemkit.reproduce import ch2, ch3

# ------------------------------------------------------------------ Fig. 2.3: BDF2 vs Euler


def _bdf2(order_bdf2, error_ratio=(2.0, 6.0, 4.0)):
    err_euler = np.array([[1e-2, 1e-3, 1e-4]])
    err_bdf2 = err_euler / np.array(error_ratio)
    return ch2.bdf2_vs_euler_sentence([1.0], [1.01], [order_bdf2], err_euler, err_bdf2)


def test_bdf2_faster_only_beyond_the_order_margin():
    above = _bdf2(1.01 + ch2.ORDER_MARGIN + 0.01)
    below = _bdf2(1.01 + ch2.ORDER_MARGIN - 0.01)
    assert above.startswith("As the seed states, plain BDF2 converges faster")
    assert below.startswith("Unlike the seed's statement, plain BDF2 converges no faster")
    assert "once a cell stops switching" in below and "once a cell stops switching" not in above


def test_bdf2_sentence_per_frequency_names_where_it_holds():
    # the numbers: at 1 Hz order 1.40 vs 1.01 and 2-6x smaller errors; at 10 Hz not faster
    err_e = np.array([[6e-2, 3e-3, 2e-4], [1e-2, 1e-3, 1e-4]])
    err_b = err_e / np.array([[2.0, 6.0, 3.0], [0.5, 2.0, 1.5]])
    text = ch2.bdf2_vs_euler_sentence([1.0, 10.0], [1.01, 0.95], [1.40, 0.74], err_e, err_b)
    holds = "holds on the finest refinement at 1 Hz (order 1.40 vs 1.01, its error 2-6x smaller at every step"
    assert holds in text
    assert "it does not at 10 Hz (order 0.74 vs 0.95, its error smaller at 2 of 3 steps)" in text


def test_bdf2_sentence_reports_larger_errors():
    text = _bdf2(0.5, error_ratio=(0.5, 0.25, 0.8))
    # error_bdf2 / error_euler = 2, 4, 1.25: larger at every step by 1.25-4x
    assert "its error 1.2-4x larger at every step" in text


# ----------------------------------------------------------------------- Table 2.3: timing


def _row(median, spread=1.02):
    return (median / spread**0.5, median, median * spread**0.5)


def test_timings_differ_only_beyond_the_resolution():
    assert not ch2._differ(_row(1.0), _row(0.99 * ch2.TIMING_SPREAD))
    assert ch2._differ(_row(1.0), _row(1.01 * ch2.TIMING_SPREAD))
    # a row whose own reruns spread by 1.5x widens the resolution to 1.5
    assert not ch2._differ(_row(1.0, 1.5), _row(1.4))
    assert ch2._differ(_row(1.0, 1.5), _row(1.6))


def test_scaling_sentence_flat_and_not_flat():
    slow = [_row(8e-6), _row(30e-6), _row(60e-6)]
    flat = ch2.scaling_sentence([80, 320, 160], slow, [_row(1.0e-6), _row(1.15e-6), _row(1.1e-6)])
    changes = ch2.scaling_sentence([80, 320, 160], slow, [_row(1.0e-6), _row(1.3e-6), _row(1.1e-6)])
    assert "the O(N_c) time is flat in N_I = 80-320 within the timing spread" in flat
    assert "medians 1 µs/step at N_I = 80 to 1.15 at 320" in flat
    assert "the O(N_c) rows differ beyond their reruns' spread in 1 pair(s)" in changes
    assert "the 1.30x is drift of the shared machine between rows" in changes
    assert "medians 1 µs/step at N_I = 80 to 1.3 at 320" in changes


def test_scaling_sentence_growth_needs_each_step_beyond_the_spread():
    fast = [_row(1e-6)] * 3
    grows = ch2.scaling_sentence([80, 160, 320], [_row(8e-6), _row(10e-6), _row(30e-6)], fast)
    stalls = ch2.scaling_sentence([80, 160, 320], [_row(8e-6), _row(9e-6), _row(30e-6)], fast)
    assert grows.startswith("As in the seed, the O(N_I N_c) time grows with N_I")
    assert stalls.startswith("Unlike the seed, the O(N_I N_c) time does not grow")


def test_table_2_3_sentence_follows_synthetic_timings(monkeypatch, tmp_path):
    """Feed table_2_3 synthetic reruns: the O(N_c) column flat, then not; the sentence follows."""

    def fake(fast_times):
        def timing(ni, nc, rng, preset=None, min_seconds=0.2):
            slow = 1e-9 * ni * nc * np.array([1.0, 1.01, 1.02])
            return slow, fast_times.get(ni, 1e-6) * np.array([1.0, 1.01, 1.02])

        return timing

    monkeypatch.setattr(ch2, "time_slow_input_spread", fake({80: 1.0e-6, 320: 1.1e-6}))
    flat = ch2.table_2_3(tmp_path, True).sentence
    monkeypatch.setattr(ch2, "time_slow_input_spread", fake({80: 1.0e-6, 320: 2.0e-6}))
    changed = ch2.table_2_3(tmp_path, True).sentence
    assert "the O(N_c) time is flat in N_I = 80-320" in flat
    assert "the 2.00x is drift of the shared machine" in changed
    assert "all reruns agree within 20 %" in flat
    assert "8000 x 8000 is not run at fast resolution" in flat
    # largest fast case 1000 x 1000: slow 1e-9 * 1e6 * 1.01 s over fast 1e-6 * 1.01 s = 1000x
    assert "1000 x 1000: 1,000x faster" in flat



def test_same_size_drift_flags_equal_nc_rows_beyond_the_spread():
    """Last round's full run: O(N_c) at N_c = 8000 read 974 (80 x 8000) vs 141 µs/step (8000 x 8000)."""
    slow = _row(1e-3)
    rows = [(80, 8000, slow, _row(974e-6)), (8000, 8000, _row(2e-1), _row(141e-6)),
            (80, 80, slow, _row(1e-6))]  # fmt: skip
    drift, text, per_row = ch2.same_size_drift(rows)
    assert drift == pytest.approx(974 / 141)
    assert "differ by up to 6.91x (O(N_c) at N_c = 8000: 974 vs 141 µs/step)" in text
    assert ", although each of these rows' own reruns agree; " in text
    assert "the O(N_I N_c) growth is claimed only beyond it" in text
    # a row whose own reruns spread by 1.5x: the sentence does not say they agree
    wide = [(80, 8000, slow, _row(974e-6, 1.5)), (8000, 8000, slow, _row(141e-6))]
    assert "own reruns agree" not in ch2.same_size_drift(wide)[1]
    # the 80 x 80 row has no partner: no ratio for either column
    assert per_row == [(None, pytest.approx(974 / 141)), (None, pytest.approx(974 / 141)), (None, None)]


def test_same_size_drift_both_sides_of_the_threshold_and_the_rerun_row():
    def table(ratio):
        # (80, 80) timed first and again at the end: the O(N_I N_c) rule drifts by ratio
        return [(80, 80, _row(8e-6), _row(1e-6)), (320, 80, _row(30e-6), _row(1e-6)),
                (80, 80, _row(8e-6 * ratio), _row(1e-6))]  # fmt: skip

    inside = ch2.same_size_drift(table(0.99 * ch2.TIMING_SPREAD))
    outside = ch2.same_size_drift(table(1.01 * ch2.TIMING_SPREAD))
    assert inside[1].startswith("Rows that time the same computation agree within 20 % (largest drift 1.19x")
    assert outside[1].startswith("The machine's speed drifted between rows by more than 20 %")
    assert "O(N_I N_c) at 80 x 80" in outside[1]
    assert outside[2][0][0] == pytest.approx(1.01 * ch2.TIMING_SPREAD) and outside[2][1][0] is None
    assert ch2.same_size_drift([(80, 80, _row(1.0), _row(1.0))])[0] == 1.0


def test_scaling_sentence_growth_is_claimed_only_beyond_the_drift():
    fast = [_row(1e-6)] * 3
    slow = [_row(8e-6), _row(20e-6), _row(60e-6)]  # 2.5x and 3x steps
    assert ch2.scaling_sentence([80, 160, 320], slow, fast, resolution=2.4).startswith("As in the seed")
    held = ch2.scaling_sentence([80, 160, 320], slow, fast, resolution=2.6)
    assert held.startswith("Unlike the seed, the O(N_I N_c) time does not grow with N_I beyond the timing "
                           "spread and the 2.60x drift between rows at every step")  # fmt: skip


def test_the_o_nc_input_does_not_depend_on_what_the_rule_drew(monkeypatch):
    """Rows of equal N_c time the O(N_c) algorithm on the same input, however long the rule ran before.

    The rule's run length follows its measured time (here: 1e-4 s vs 0.03 s of steps), so with
    one generator shared by both algorithms the O(N_c) input would start elsewhere.
    """
    seen = []

    class Recording(ch2.SlowInputFerroelectric180):
        def simulate(self, t, u, *args, **kw):
            seen.append(np.array(u))
            return super().simulate(t, u, *args, **kw)

    monkeypatch.setattr(ch2, "SlowInputFerroelectric180", Recording)
    inputs = []
    for seconds in (1e-4, 0.03):
        seen.clear()
        ch2.time_slow_input_spread(8, 4, np.random.default_rng(0), min_seconds=seconds, repeats=1)
        inputs.append(seen[1])  # its first full run (seen[0]: the 3-sample warm-up)
    assert inputs[0].size > 100 and np.array_equal(inputs[0], inputs[1])
    # a different seed is a different input (the comparison can fail)
    seen.clear()
    ch2.time_slow_input_spread(8, 4, np.random.default_rng(1), min_seconds=1e-4, repeats=1)
    assert not np.array_equal(seen[1], inputs[0])

def test_table_2_3_reports_the_drift_of_the_rerun_row(monkeypatch, tmp_path):
    """Synthetic reruns where the O(N_I N_c) rule reads 5x slower in the last row: flagged, no growth."""
    calls = []

    def timing(ni, nc, rng, preset=None, min_seconds=0.2):
        calls.append((ni, nc))
        slow_machine = 5.0 if len(calls) == len(ch2.TABLE_2_3_FAST) + 1 else 1.0
        spread = np.array([1.0, 1.01, 1.02])
        return 1e-9 * ni * nc * spread * slow_machine, 1e-6 * spread

    monkeypatch.setattr(ch2, "time_slow_input_spread", timing)
    item = ch2.table_2_3(tmp_path, True)
    assert calls == [*ch2.TABLE_2_3_FAST, ch2.TABLE_2_3_FAST[0]]
    assert "differ by up to 5.00x (O(N_I N_c) at 80 x 80: 32.3 vs 6.46 µs/step)" in item.sentence
    # 80 -> 320 is 4x, below the 5x drift: no growth claimed
    assert "does not grow with N_I beyond the timing spread and the 5.00x drift" in item.sentence
    assert "| 80 (rerun) | 80 | 32.32 |" in item.table_md and "| 5.00x / 1.00x |" in item.table_md
    assert "| 320 | 80 | 25.86 | 25.6-26.1 | 1.010 | 1-1.02 | 26x | — / 1.00x |" in item.table_md

# ------------------------------------------------------------------- Figs. 3.8-3.9: creep


def test_thermal_creep_visible_only_above_one_percent_of_the_range():
    span = 1.0
    visible = ch3.thermal_creep_sentence(0.059, 1.01 * ch3.VISIBLE_CREEP * span, 0.05, span)
    hidden = ch3.thermal_creep_sentence(0.059, 0.99 * ch3.VISIBLE_CREEP * span, 0.05, span)
    assert "creeps too" in visible and "no visible creep" not in visible
    assert "shows no visible creep after the first 50 ms" in hidden
    assert "up to 0.059 C/m^2 per hold (5.9 % of the range)" in visible


def test_hold_creep_after_a_skip():
    # hold from sample 1 to 5 (dt = 0.01 s); P rises 0.2 at first, then 0.05 after 20 ms
    t = 0.01 * np.arange(7)
    e = np.array([0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0])
    p = np.array([0.0, 0.1, 0.3, 0.35, 0.37, 0.40, 0.5])
    assert ch3._hold_creep(t, e, p) == pytest.approx(0.30)
    assert ch3._hold_creep(t, e, p, skip=0.02) == pytest.approx(0.40 - 0.35)


# ------------------------------------------------------------------------ Fig. 3.2


def test_monotonicity_sentence_both_claims_flip():
    ok = ch3.monotonicity_sentence(84, 750, [0, 0, 0], 257, (0.15, 0.3, 0.55))
    no_lag = ch3.monotonicity_sentence(0, 750, [0, 0, 0], 257, (0.15, 0.3, 0.55))
    broken = ch3.monotonicity_sentence(84, 750, [0, 2, 0], 257, (0.15, 0.3, 0.55))
    assert "P is not monotone in the time-varying input E(t): it moves against E at 84 of 750 steps" in ok
    assert "nondecreasing over all 257 candidate fields" in ok
    assert "P never moves against E(t) in these 750 steps" in no_lag
    assert "decreases between levels at 0.3 s (2) of 256 level pairs" in broken


def test_one_step_map_is_monotone_and_the_series_is_not(tmp_path):
    """The model's own Fig. 3.2 on the fast grid: both counts computed, figure written."""
    item = ch3.fig_3_2(tmp_path, True)
    assert "moves against E at" in item.sentence and "nondecreasing over all 65" in item.sentence
    assert (tmp_path / "fig3_2_monotonicity.png").stat().st_size > 0


# ------------------------------------------------------------- Figs. 3.12-3.13: prestress


def test_prestress_sentence_hysteretic_threshold():
    span = 1e-3
    just_above = (ch3.HYSTERETIC_GAP + 0.001) * span
    just_below = (ch3.HYSTERETIC_GAP - 0.001) * span
    text = ch3.prestress_sentence([(-10.6e6, just_below, span), (-150e6, just_above, span)])
    assert "-10.6 MPa 0.0049 % strain (4.9 % of the cycle's span: it retraces)" in text
    assert "-150 MPa 0.0051 % strain (5.1 % of the cycle's span: hysteretic)" in text


# ------------------------------------------------------------ fast and full agree (slow)


def _verdicts(sentence: str, phrases) -> list[bool]:
    return [p in sentence for p in phrases]


@pytest.mark.slow  # the full-resolution Chapter 3 ferroelectric items: about a minute under load
@pytest.mark.parametrize(
    ("item", "phrases"),
    [
        ("fig_3_2", ("is not monotone in the time-varying input", "nondecreasing over all")),
        ("fig_3_8_9", ("creeps too on the same holds", "shows no visible creep")),
        ("fig_3_12_13", ("span: it retraces); -150 MPa", "span: hysteretic). The creep")),
    ],
)
def test_fast_mode_reaches_the_full_runs_conclusions(tmp_path, item, phrases):
    func = getattr(ch3, item)
    results = {}
    for name, fast in (("fast", True), ("full", False)):
        (tmp_path / name).mkdir()
        results[name] = func(tmp_path / name, fast).sentence
    assert _verdicts(results["fast"], phrases) == _verdicts(results["full"], phrases)
