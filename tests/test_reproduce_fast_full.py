"""Fast mode keeps the full run's conclusions (issue 24), and the new Ch. 4-5 sentence pieces.

The slow tests run each Chapter 4-6 item in fast and in full mode and compare the verdicts the
items report (``ReportItem.conclusions``): each fast verdict equals the full one or says
"not supported at fast resolution". The default-run tests feed the sentence builders synthetic
numbers on both sides of their thresholds.
"""

import pytest

from hemkit.reproduce import ch4, ch5, ch6, fast_note
from hemkit.reproduce._common import NOT_AT_FAST
from hemkit.reproduce.ch4 import fig_4_2_sentence, fig_4_2_verdict
from hemkit.reproduce.ch5 import FAST_RANK_MARGIN, fig_5_1_verdicts, smallest_rms_clause


# ------------------------------------------------------------------------------ the banner
def test_fast_banner_says_what_fast_changes_per_chapter():
    note = fast_note(["ch4", "ch5", "ch6"])
    for mod in (ch4, ch5, ch6):
        assert f"{mod.__name__.rsplit('.', 1)[1]}: {mod.FAST_CHANGES}" in note
    assert "not supported at fast resolution" in note
    # a chapter module without FAST_CHANGES falls back to the generic description
    assert "chX: small grids and short signals" in fast_note(["chX"])


# ------------------------------------------------------------------------------ Fig. 4.2
def test_fig_4_2_sentence_follows_the_loop_width():
    flat = fig_4_2_sentence(0.422e6, 3.1e-7, 1.48e-4, 1.29e-4, 1.32e-4, -10.6e6)
    # 3.1e-7 / 1.48e-4 = 0.21 % of the span, below the 1 % threshold
    assert "opens the strain-field loop by 3.1e-05 % strain over a 0.0148 % span (0.21% of it)" in flat
    assert "so the seed's 'confirming a hysteretic regime' is not supported at -10.6 MPa" in flat
    assert "width 0.0129 % over 0.0132 %." in flat
    wide = fig_4_2_sentence(0.422e6, 1.5e-6, 1.48e-4, 1.29e-4, 1.32e-4, -150e6)  # 1.01 %
    assert "(1% of it): a visible loop, confirming the seed's 'hysteretic regime'" in wide
    assert "not supported" not in wide


@pytest.mark.parametrize(("width", "verdict"), [(0.99e-6, "anhysteretic"), (1.01e-6, "hysteretic")])
def test_fig_4_2_verdict_threshold_is_one_percent_of_the_span(width, verdict):
    assert fig_4_2_verdict(width, 1.0e-4) == verdict


# ------------------------------------------------------------------------------ Ch. 5
def test_fig_5_1_verdicts_flip_with_their_numbers():
    base = {"rms_noncomposite": [4e-3, 1e-4], "rms_composite": [2e-3, 4.5e-4], "bias": 2e-3,
            "bias_wide": -2.5e-5}
    v = fig_5_1_verdicts(**base)
    assert v == {"composite faster at first": "yes", "composite better in the long run": "no",
                 "composite mean vs y_d": "above", "'slightly'": "understates",
                 "filter pole 1.0": "removes the bias"}  # fmt: skip
    # a negative bias (the 16-node fast run's -3.9e-6) is "below", and nothing is removed
    v = fig_5_1_verdicts(**{**base, "bias": -3.9e-6, "bias_wide": -2.1e-5})
    assert (v["composite mean vs y_d"], v["filter pole 1.0"]) == ("below", "does not remove the bias")
    # the wide-pole bias must fall below half of the seed pole's
    assert fig_5_1_verdicts(**{**base, "bias_wide": 0.999e-3})["filter pole 1.0"] == "removes the bias"
    assert fig_5_1_verdicts(**{**base, "bias_wide": -1.0e-3})["filter pole 1.0"] == "does not remove the bias"
    assert fig_5_1_verdicts(**{**base, "rms_composite": [2e-3, 1.5e-4]})["'slightly'"] == "fits"


def test_smallest_rms_is_undecided_in_fast_mode_within_the_margin():
    rms = {"a": 3.354e-3, "b": 3.621e-3, "c": 1.89e-2}
    assert smallest_rms_clause(rms, fast=False) == ("Smallest last-period RMS: a (3.35e-03 m)", "a")
    text, verdict = smallest_rms_clause(rms, fast=True)
    assert verdict == NOT_AT_FAST
    assert text == ("Smallest last-period RMS: not supported at fast resolution (a, 3.35e-03 m, and b, "
                    "3.62e-03 m, are within 25 %, which the 4x step can reverse)")  # fmt: skip
    # just beyond the margin the fast mode decides
    clear = {"a": 1.0e-3, "b": FAST_RANK_MARGIN * 1.0e-3 * 1.0001}
    assert smallest_rms_clause(clear, fast=True)[1] == "a"


# ------------------------------------------------------------ fast and full agree (slow)
def _own(mod):
    return [f for f in mod.ITEMS if f.__module__ == mod.__name__]


def _compare(func, tmp_path):
    verdicts = {}
    for name, fast in (("fast", True), ("full", False)):
        (tmp_path / name).mkdir(exist_ok=True)
        verdicts[name] = func(tmp_path / name, fast).conclusions
    fast, full = verdicts["fast"], verdicts["full"]
    assert full, f"{func.__name__} states no conclusions"
    assert fast.keys() == full.keys()
    assert NOT_AT_FAST not in full.values()
    return {k: (fast[k], full[k]) for k in full if fast[k] not in (full[k], NOT_AT_FAST)}


@pytest.mark.slow  # full Chapter 4 (80 x 80, 5000 steps, 160 e_max runs): about 6 min under load
@pytest.mark.parametrize("func", _own(ch4), ids=lambda f: f.__name__)
def test_ch4_fast_mode_reaches_the_full_runs_conclusions(tmp_path, func):
    assert _compare(func, tmp_path) == {}


@pytest.mark.slow  # full Chapter 5 (12,000 points, 192 nodes): about 4 min under load
@pytest.mark.parametrize("func", _own(ch5), ids=lambda f: f.__name__)
def test_ch5_fast_mode_reaches_the_full_runs_conclusions(tmp_path, func):
    assert _compare(func, tmp_path) == {}


@pytest.mark.slow  # full Chapter 6 (100 pieces, 200 iterations, 400 MC samples): 15-25 min under load
@pytest.mark.parametrize("func", _own(ch6), ids=lambda f: f.__name__)
def test_ch6_fast_mode_reaches_the_full_runs_conclusions(tmp_path, func):
    assert _compare(func, tmp_path) == {}


# ------------------------------------------------------------------------------ Ch. 6
def test_ch6_variance_clause_prints_the_terms_and_flips_at_five_percent():
    from hemkit.reproduce.ch6 import variance_term_clause

    small = variance_term_clause([2.5e-14, 4.3e-9, 1e-12], 5.8e-6, 7.4e-3)
    assert "(strain^2, 2.5e-14-4.3e-09 at the J_var optima)" in small
    assert "(at most 5.8e-06)" in small and "at most 7.4e-03 of c1" in small
    assert small.endswith("so c2 = 10 cannot matter.")
    assert variance_term_clause([1e-6], 1e-5, 0.051).endswith("so c2 = 10 matters.")
    assert variance_term_clause([1e-6], 1e-5, 0.049).endswith("cannot matter.")
