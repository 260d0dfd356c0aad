"""Chapter 7 (future work): the inversion as a tracking-control problem, against the bisection.

Words used in the sentences: *bisection* is :func:`hemkit.invert` (seed Algorithm 1 over the
quantized levels, cold bracket), *warm bisection* the same with the warm-started bracket;
*one-step* is :func:`hemkit.inverse.invert_tracking` with horizon 1 and no rate penalty (a
safeguarded secant search from the previous input); *evaluations* are read-only forward
passes over the cells per step (the final state update not counted), for the predictive
variant including its rollout's state updates.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..exceptions import HemkitWarning
from ..inverse import invert
from ..inverse.tracking import invert_tracking
from ..models import Ferroelectric90, Ferroelectric180
from ..params import GridParams, load_preset
from ..signals import biased_minor_loops
from ..tables import QuantizedInputs
from ._common import ReportItem, md_table, write_csv

#: Table 3.2's numbers of levels
LEVELS = (129, 257, 513, 1025)
#: noise added to the trade-off case's reference, as a fraction of its range (seeded)
NOISE = 0.005
#: rate penalties of the trade-off case, in units of s^2 (s the median |dP/dE| of the reference)
RHO_FACTORS = (0.1, 1.0, 10.0)

METHODS = {
    "bisection": lambda m, t, y, **kw: invert(m, t, y, **kw),
    "warm bisection": lambda m, t, y, **kw: invert(m, t, y, warm_start=True, **kw),
    "one-step": lambda m, t, y, **kw: invert_tracking(m, t, y, **kw),
}


def model180(n_levels: int, fast: bool) -> Ferroelectric180:
    """The Table 3.2 model: 180-degree thermal preset, shifted table, dt = 0.05 s."""
    g = GridParams(16, 48) if fast else GridParams(40, 40)
    q = QuantizedInputs(-2e6, 2e6, n_levels)
    return Ferroelectric180.from_preset(load_preset("pzt_180deg_smith2005"), grid=g, dt=0.05,
                                        table="shifted", input_set=q)  # fmt: skip


def case180(n_levels: int, fast: bool, reps: int):
    """(model, times, reference polarization) on the biased minor loops repeated ``reps`` times."""
    m = model180(n_levels, fast)
    _, e = biased_minor_loops()
    e = np.tile(e, reps)
    t = 0.05 * np.arange(e.size)
    return m, t, m.simulate(t, e, "poled").polarization, e


def case90(fast: bool, steps: int):
    """(model, times, reference strain): 90-degree preset, sine field on [0, 2] MV/m, 1000 steps a period."""
    g = GridParams(16, 48) if fast else GridParams(40, 40)
    m = Ferroelectric90.from_preset(grid=g, dt=1e-4, table="shifted")
    k = np.arange(steps + 1)
    t = 1e-4 * k
    return m, t, m.simulate(t, 1e6 * (1 + np.sin(2 * np.pi * k / 1000))).strain


def run(method: str, m, t, ref, repeats: int = 3, **kw):
    """(response, seconds per step: best of ``repeats``) of one method on one case."""
    fn = METHODS[method]
    best = np.inf
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)
        r = fn(m, t[:4], ref[:4], **kw)  # compile / load outside the timing
        for _ in range(repeats):
            t0 = time.perf_counter()
            r = fn(m, t, ref, **kw)
            best = min(best, time.perf_counter() - t0)
    return r, best / (t.size - 1)


def errors(r, ref=None) -> tuple[float, float]:
    """(max, rms) |output - reference| over the inverted steps (reference: the targets)."""
    e = r.outputs[1:] - (r.targets[1:] if ref is None else ref[1:])
    return float(np.abs(e).max()), float(np.sqrt(np.mean(e * e)))


def _case_rows(name, n, m, t, ref, repeats, **kw):
    rows, levels = [], None
    for meth in METHODS:
        r, sec = run(meth, m, t, ref, repeats, **kw)
        levels = r.levels if levels is None else levels
        rows.append([name, n, meth, *errors(r), r.mean_forward_calls, int(r.forward_calls.max()),
                     1e6 * sec, bool(np.array_equal(r.levels, levels))])  # fmt: skip
    return rows


def comparison_rows(fast: bool, repeats: int = 3):
    """Rows (case, M, method, max err, rms err, mean evals, max evals, µs/step, levels = bisection's)."""
    rows = []
    reps = 1 if fast else 8
    for n in LEVELS:
        m, t, ref, _ = case180(n, fast, reps)
        rows += _case_rows("180 P, biased minor loops", n, m, t, ref, repeats, initial_state="poled")
    m, t, ref = case90(fast, 2000 if fast else 20_000)
    rows += _case_rows("90 strain, sine E >= 0", m.inverse_levels().n_levels, m, t, ref, repeats,
                       output="strain")  # fmt: skip
    return rows


def tradeoff_rows(fast: bool, repeats: int = 3):
    """Rows (variant, rho/s^2, horizon, rms err vs clean, rms err vs noisy, rms du, mean evals, µs/step)."""
    m, t, clean, e = case180(257, fast, 1)
    rng = np.random.default_rng(1)
    noisy = clean + NOISE * np.ptp(clean) * rng.standard_normal(clean.size)
    de, dp = np.diff(e[1:]), np.diff(clean[1:])
    s = float(np.median(np.abs(dp[de != 0] / de[de != 0])))
    rows = []

    def add(name, factor, horizon, r, sec):
        du = np.diff(r.inputs[1:])
        rows.append([name, factor, horizon, errors(r, clean)[1], errors(r)[1],
                     float(np.sqrt(np.mean(du * du))), r.mean_forward_calls, 1e6 * sec])  # fmt: skip

    add("bisection", 0.0, 1, *run("bisection", m, t, noisy, repeats, initial_state="poled"))
    for f in RHO_FACTORS:
        for h in (1, 2, 3):
            r, sec = run("one-step", m, t, noisy, repeats, initial_state="poled", rate_penalty=f * s * s,
                         horizon=h)  # fmt: skip
            add("one-step" if h == 1 else "predictive", f, h, r, sec)
    return rows, s


def _fmt(rows, formats):
    return [[f.format(v) for f, v in zip(formats, r, strict=True)] for r in rows]


def tracking_table(out, fast):
    """The one-step tracking controller against the bisection on the Table 3.2 cases and a 90° case."""
    rows = comparison_rows(fast)
    header = ["case", "M", "method", "max |error|", "rms error", "evaluations/step", "max evaluations",
              "µs/step", "levels = bisection's"]  # fmt: skip
    fmts = ["{}", "{}", "{}", "{:.2e}", "{:.2e}", "{:.3f}", "{}", "{:.2f}", "{}"]
    by = {(r[0], r[1], r[2]): r for r in rows}
    cases = sorted({(r[0], r[1]) for r in rows}, key=lambda c: (c[0], c[1]))
    same = all(by[c + ("one-step",)][3] <= by[c + ("bisection",)][3] * (1 + 1e-9) + 1e-18 for c in cases)
    ratio = [by[c + ("one-step",)][5] / by[c + ("bisection",)][5] for c in cases]
    ratio_w = [by[c + ("one-step",)][5] / by[c + ("warm bisection",)][5] for c in cases]
    worst = max(by[c + ("one-step",)][6] for c in cases)
    worst_b = max(by[c + ("bisection",)][6] for c in cases)
    evals = [by[c + ("one-step",)][5] for c in cases]
    n_same = sum(by[c + ("one-step",)][8] for c in cases)
    sentence = (
        f"On every case the one-step controller's maximum error is "
        f"{'no larger than' if same else 'NOT always within'} the bisection's; it chose the "
        f"bisection's level at every step on {n_same} of {len(cases)} cases, with "
        f"{min(evals):.2f}-{max(evals):.2f} evaluations per step: "
        f"{min(ratio):.2f}-{max(ratio):.2f}x the cold bisection's and "
        f"{min(ratio_w):.2f}-{max(ratio_w):.2f}x the warm-started bracket's; its worst step took "
        f"{worst} evaluations against the bisection's {worst_b}"
        + (", so the bisection keeps the better worst case while the secant search wins on average"
           if worst > worst_b else ", so the secant search wins on average and in the worst case")
        + (" (mean evaluations below the bisection's on every case)." if max(ratio) < 1 else
           " (NOT below the bisection's mean evaluations on every case).")
        + " Times per step are in the table (this machine, best of 3)."
    )
    return ReportItem("ch7_tracking_table",
                      "Ch. 7 - inversion as tracking control vs the bisection (Table 3.2 cases)",
                      [write_csv(out, "ch7_tracking_table.csv", header, rows)], sentence,
                      md_table(header, _fmt(rows, fmts)))  # fmt: skip


def tracking_tradeoff(out, fast):
    """Rate penalty and horizon on a noisy 180° reference: tracking error against input smoothness."""
    rows, s = tradeoff_rows(fast)
    header = ["variant", "rho / s^2", "horizon", "rms error vs clean", "rms error vs noisy target",
              "rms input step [V/m]", "evaluations/step", "µs/step"]  # fmt: skip
    fmts = ["{}", "{:g}", "{}", "{:.3e}", "{:.3e}", "{:.4g}", "{:.2f}", "{:.2f}"]
    base = rows[0]
    one = {r[1]: r for r in rows if r[2] == 1 and r[0] == "one-step"}
    pred = {(r[1], r[2]): r for r in rows if r[2] >= 2}
    smoother = [f for f in RHO_FACTORS if one[f][5] < base[5]]
    better_clean = [f for f in RHO_FACTORS if one[f][3] < base[3]]
    h_gain = [f for f in RHO_FACTORS if pred[(f, 2)][4] < one[f][4]]
    cost = [pred[(f, h)][6] / one[f][6] for f in RHO_FACTORS for h in (2, 3)]
    sentence = (
        f"With the reference perturbed by {100 * NOISE:g}% noise, the exact inverse follows the noise "
        f"(rms input step {base[5]:.3g} V/m). The rate penalty smooths the input at "
        f"{len(smoother)} of {len(RHO_FACTORS)} weights (rho/s^2 = "
        f"{', '.join(f'{f:g}' for f in smoother) or 'none'}; s = {s:.3g} C/m^2 per V/m) and lowers the "
        f"error against the clean reference at {', '.join(f'{f:g}' for f in better_clean) or 'none'}. "
        f"The horizon-2 rollout tracks the noisy target more closely than the one-step controller at "
        f"the same rho at {len(h_gain)} of {len(RHO_FACTORS)} weights, for "
        f"{min(cost):.1f}-{max(cost):.1f}x its evaluations."
    )
    return ReportItem("ch7_tracking_tradeoff", "Ch. 7 - rate penalty and horizon: error against smoothness",
                      [write_csv(out, "ch7_tracking_tradeoff.csv", header, rows)], sentence,
                      md_table(header, _fmt(rows, fmts)))  # fmt: skip


ITEMS = [tracking_table, tracking_tradeoff]
