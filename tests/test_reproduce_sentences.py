"""The computed sentences of reproduce ch4/ch5/ch6 follow their numbers (issue 24).

Each sentence builder is fed synthetic numbers on both sides of every threshold it states, and
the test checks the wording and the printed values (formatted by hand here) change with them.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from hemkit.reproduce.ch4 import _saturation_sentence, _where, anti_windup_part
from hemkit.reproduce.ch5 import fig_5_1_sentence
from hemkit.reproduce.ch6 import mc_sentence


# ------------------------------------------------------------------------------------ ch4
def _resp(feasible, overall):
    return SimpleNamespace(max_abs_inversion_error_feasible=feasible, max_abs_inversion_error=overall)


def test_saturation_sentence_says_where_the_largest_error_comes_from():
    s = _saturation_sentence(_resp(2.0e-6, 5.0e-6), _resp(3.0e-6, 3.0e-6))
    assert s == (
        "case 1: the largest |e| comes from the saturated steps (about K/b there); over the unsaturated "
        "steps max |e| is 2e-06; case 2: the largest |e| (3e-06) occurs on unsaturated steps."
    )
    # just above the unsaturated maximum flips case 2; no unsaturated step at all is its own case
    s = _saturation_sentence(_resp(float("nan"), 1e-5), _resp(3.0e-6, 3.0000001e-6))
    assert s.startswith("case 1: every step has the inverse saturated; case 2: the largest |e| comes from")
    assert "max |e| is 3e-06." in s


def test_where_lists_the_saturated_fields():
    field = np.array([0.0, 1.0e6, 0.0, 2.0e6, -1.5e6, 3.0e6])
    none = np.zeros(6, dtype=bool)
    assert _where(SimpleNamespace(field=field, saturated=none)) == "none"
    some = np.array([True, True, True, False, False, False])
    assert _where(SimpleNamespace(field=field, saturated=some)) == "at E = 0, 1 MV/m"
    assert _where(SimpleNamespace(field=field, saturated=~none)) == "at E = -1.5, 0, 1 MV/m ..."


@pytest.mark.parametrize(
    "on, verdict", [(0.02, "within"), (-0.02, "within"), (0.0201, "NOT within"), (-0.0201, "NOT within")]
)
def test_anti_windup_clause_follows_the_two_percent_target(on, verdict):
    s = anti_windup_part("sign", 0.119, on, 0.024)
    assert s == (
        f"sign law: worst peak shortfall 11.90% of A without anti-windup, {100 * on:.2f}% with it "
        f"({verdict} the 2% target; without saturation, offset 0.04%: 2.40%)"
    )


# ------------------------------------------------------------------------------------ ch5
def _fig51(**kw):
    args = {"rms_noncomposite": [4.0e-3, 1.0e-4], "rms_composite": [2.0e-3, 5.0e-5], "bias": 2.0e-5,
            "bias_wide": 5.0e-6, "rms_wide": 6.0e-5, "t80_wide": 12.5, "t80": 7.25}  # fmt: skip
    args.update(kw)
    return fig_5_1_sentence(**args)


def test_fig_5_1_sentence_reports_its_numbers():
    s = _fig51()
    assert "first reference period is 4.00e-03 m (non-composite) and 2.00e-03 m (composite)" in s
    assert "the composite is faster at first; over the last period 1.00e-04 vs 5.00e-05 m" in s
    assert "so the composite is also better in the long run." in s
    assert "the mean of y1 - y_d over the last period is +2.0e-05 m (above y_d)" in s
    assert "its last-period RMS is 0.5x the non-composite's, a small difference" in s
    assert "gives a mean of +5.0e-06 m and a last-period RMS of 6.00e-05 m, removing the bias" in s
    assert "(80% of the initial weight error after 12.5 s instead of 7.2 s)" in s


def test_fig_5_1_sentence_flips_on_each_threshold():
    # first-period speed: equal RMS is "not faster"
    assert "composite is not faster at first" in _fig51(rms_composite=[4.0e-3, 5.0e-5])
    # long run: composite worse -> "not better" and the spike remark
    s = _fig51(rms_composite=[2.0e-3, 1.6e-4])
    assert "composite is not better in the long run (it keeps spikes at the input reversals)" in s
    # 1.5x: 1.6 understates "slightly", exactly 1.5 does not
    assert "1.6x the non-composite's, so 'slightly' understates it" in s
    assert "1.5x the non-composite's, a small difference" in _fig51(rms_composite=[2.0e-3, 1.5e-4])
    # bias below y_d
    assert "(below, not above, y_d)" in _fig51(bias=-2.0e-5)
    # the wider filter removes the bias only below half of it, and only for a positive bias
    assert "which does not remove the bias" in _fig51(bias_wide=1.0e-5)
    assert "removing the bias" in _fig51(bias_wide=-0.99e-5)
    assert "which does not remove the bias" in _fig51(bias=-2.0e-5, bias_wide=1.0e-7)


# ------------------------------------------------------------------------------------ ch6
@pytest.mark.parametrize(
    "z_mean, z_var, verdict",
    [(3.99, 1.0, "agreement"), (1.0, 3.99, "agreement"), (4.0, 1.0, "disagreement"),
     (0.5, 4.5, "disagreement")],  # fmt: skip
)
def test_mc_sentence_follows_the_four_standard_error_criterion(z_mean, z_var, verdict):
    s = mc_sentence(101, z_mean, z_var, 400, -0.4987, 0.0123)
    assert s.startswith(
        f"With d random, at the J_avg optimum: over all 101 times the 4-point GPC mean lies within "
        f"{z_mean:.2f} and the GPC variance within {z_var:.2f} Monte Carlo standard errors of 400 samples "
        f"({verdict} by the criterion"
    )
    assert s.endswith(
        "falls like N^-0.50 (theory N^-0.5). Relative GPC-MC difference of the final variance: 1.2 %."
    )
