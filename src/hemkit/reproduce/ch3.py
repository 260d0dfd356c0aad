"""Chapter 3 of the seed: inverse compensation figures, Table 3.2 and the SMA model's loops.

Words used in every sentence: a step is *matched* when the forward model under the inverse
input reproduces the target to rounding (|error| <= 1e-12 of the output range); the
*affine correction* is the inverse's use of the output's linear term in the unquantized
input (Algorithm 1, line 15); a target is *unreachable* when no input in the searched range
reaches it from the current state (the inverse flags it infeasible and returns the closest).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..inverse import invert
from ..models import Ferroelectric90, Ferroelectric180
from ..params import GridParams, load_preset
from ..signals import biased_minor_loops
from ..tables import QuantizedInputs
from ._common import ReportItem, md_table, save_figure, write_csv

#: relative tolerance (of the output range) below which a step counts as matched
from ._inverse_case import MATCH_RTOL, _inverse_figures, _matched, _summary
from .ch3_sma import fig_3_14_17, fig_sma_loops, sma_rate_limited

#: What ``--fast`` changes in this chapter (the report's banner).
FAST_CHANGES = ("16 x 48 table grids instead of the presets' (the small uniform grids truncate nu_I, so "
                "absolute outputs differ), 65 instead of 257 candidate fields in Fig. 3.2, 1500 instead "
                "of 4000 steps for the 90-degree loops, one repetition in Table 3.2, a 12 x 12 SMA grid, "
                "and figures for one case of each family")


def _ferro(cls, fast, dt, preset=None, **kw):
    grid = GridParams(16, 48) if fast else None
    opts = {"dt": dt, "table": "shifted", **kw}
    if grid is not None:
        opts["grid"] = grid
    return cls.from_preset(preset, **opts)


# ------------------------------------------------------------------------------- Fig. 3.2
def monotonicity_sentence(n_against: int, n_steps: int, n_decreasing, n_levels: int, times) -> str:
    """Fig. 3.2's two claims, from the counts.

    ``n_against``: steps of the time series where P moves against E(t) (dP dE < 0);
    ``n_decreasing``: per fixed time T, how many of the ``n_levels - 1`` level-to-level
    differences of the one-step map E -> P(E, T) are negative.
    """
    if n_against:
        a = (f"As in the seed's Fig. 3.2(a), P is not monotone in the time-varying input E(t): it "
             f"moves against E at {n_against} of {n_steps} steps (cells still relaxing after a "
             "reversal)")  # fmt: skip
    else:
        a = (f"Unlike the seed's Fig. 3.2(a), P never moves against E(t) in these {n_steps} steps (it is "
             "multivalued in E only through the loop)")  # fmt: skip
    when = ", ".join(f"{t:g}" for t in times)
    bad = [f"{t:g} s ({n})" for t, n in zip(times, n_decreasing, strict=True) if n]
    if not bad:
        c = (f"as in Fig. 3.2(c), at each fixed time T = {when} s the one-step map E -> P(E, T) from "
             f"the state at T is nondecreasing over all {n_levels} candidate fields, so bisection "
             "applies")  # fmt: skip
    else:
        c = ("unlike the seed's Fig. 3.2(c), the one-step map E -> P(E, T) decreases between levels at "
             + ", ".join(bad) + f" of {n_levels - 1} level pairs")
    return f"{a}; {c}."


#: fixed times [s] at which Fig. 3.2's one-step map is evaluated
FIG_3_2_TIMES = (0.15, 0.3, 0.55)


def fig_3_2(out, fast):
    """Fig. 3.2: P is not monotone in E(t), but P(E, T) at a fixed time T is monotone in E."""
    from ..plot.reproduction import plot_monotonicity

    m = _ferro(Ferroelectric180, fast, 1e-3, rates="athermal")
    t = 1e-3 * np.arange(751)
    e = 2e6 * np.sin(2 * np.pi * 2.0 * t)  # 2 Hz: fast enough against tau that cells lag
    p = m.simulate(t, e, "poled").polarization
    dp, de = np.diff(p), np.diff(e)
    tol = MATCH_RTOL * float(np.ptp(p))  # changes below rounding do not count
    against = int(np.count_nonzero((dp * de < 0) & (np.abs(dp) > tol)))
    levels = np.linspace(-2e6, 2e6, 65 if fast else 257)
    maps, n_dec = [], []
    for tk in FIG_3_2_TIMES:
        k = int(round(tk / 1e-3))
        state = m.simulate(t[: k + 1], e[: k + 1], "poled").final_state
        pk = np.array([m.simulate(t[k : k + 2], np.array([e[k], lv]), state).polarization[-1]
                       for lv in levels])  # fmt: skip
        maps.append((tk, e[k], p[k], pk))
        n_dec.append(int(np.count_nonzero(np.diff(pk) < -tol)))
    fig = plot_monotonicity((e, p, t), levels, maps)
    return ReportItem(
        "fig3_2",
        "Fig. 3.2 - P against E(t) and the one-step map P(E, T) at fixed times",
        [save_figure(fig, out, "fig3_2_monotonicity.png",
                     "Fig. 3.2: P along a run against E(t), and one step ahead from fixed "
                     "states")],  # fmt: skip
        monotonicity_sentence(against, dp.size, n_dec, levels.size, FIG_3_2_TIMES)
        + " Set-up: the 180° preset with athermal rates (tau = "
        f"{m.material.relaxation_time:g} s), a 2 Hz, 2 MV/m sine from the poled state, h = 1 ms.",
    )


# ------------------------------------------------------------------------ Figs. 3.8-3.9
def creep_field(coercive_field: float, relaxation_time: float, dt: float, amplitude: float = 1.5e6,
                n_cycles: int = 2) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Minor loops with creep: fast ramps, holds at +-``coercive_field`` on the rising branch.

    The ramps take tau/2 (fast against tau, so the fractions lag); each hold lasts 10 tau at
    the median coercive field, where half the cells (by density mass) are past their
    threshold and still relaxing with time constant tau. A minor loop (back to 0 and up to
    the hold again) follows the first hold of each cycle.
    """
    ramp = max(int(round(0.5 * relaxation_time / dt)), 2)
    hold = max(int(round(10 * relaxation_time / dt)), 2)
    ec = coercive_field
    pieces = []
    for _ in range(n_cycles):
        pieces += [np.linspace(-amplitude, ec, ramp), np.full(hold, ec), np.linspace(ec, 0.0, ramp),
                   np.linspace(0.0, ec, ramp), np.full(hold, ec), np.linspace(ec, amplitude, ramp),
                   np.linspace(amplitude, -ec, ramp), np.full(hold, -ec),
                   np.linspace(-ec, -amplitude, ramp)]  # fmt: skip
    # drop each piece's first sample (it repeats the previous piece's last)
    e = np.concatenate([pieces[0]] + [p[1:] for p in pieces[1:]])
    return dt * np.arange(e.size), e


def _holds(e) -> list[tuple[int, int]]:
    """(first, last) sample index of each constant-field run of the signal."""
    flat = np.concatenate([[False], np.diff(e) == 0])
    runs, start = [], None
    for k in range(1, e.size):
        if flat[k] and start is None:
            start = k - 1
        if start is not None and (not flat[k] or k == e.size - 1):
            runs.append((start, k if flat[k] else k - 1))
            start = None
    return runs


def _hold_creep(t, e, p, skip: float = 0.0) -> float:
    """Largest change of P during a constant-field run of the signal (the creep) [C/m^2].

    ``skip`` [s]: measure from that long after the hold's start (the late creep).
    """
    best = 0.0
    for start, end in _holds(e):
        k = min(int(np.searchsorted(t, t[start] + skip - 1e-12)), end)
        best = max(best, abs(p[end] - p[k]))
    return best


#: creep below this fraction of the plotted polarization range is "not visible"
VISIBLE_CREEP = 0.01


def thermal_creep_sentence(total: float, late: float, skip: float, span: float) -> str:
    """What the thermal Smith fit's creep on the same holds is, from the numbers.

    ``total``/``late``: largest change of P during a hold, from its start and from ``skip``
    seconds after it [C/m^2]; ``span``: the plotted range of P. Creep is visible when the late
    part is at least :data:`VISIBLE_CREEP` of the range.
    """
    nums = (f"P changes by up to {total:.3f} C/m^2 per hold ({100 * total / span:.1f} % of the range), "
            f"{late:.3f} of it after the first {1e3 * skip:g} ms ({100 * late / span:.1f} %)")  # fmt: skip
    if late >= VISIBLE_CREEP * span:
        return f"The thermal Smith fit (the preset's rates) creeps too on the same holds: {nums}"
    return (f"The thermal Smith fit (the preset's rates) shows no visible creep after the first "
            f"{1e3 * skip:g} ms on the same holds: {nums}, below {100 * VISIBLE_CREEP:g} % of the "
            "range")  # fmt: skip


def fig_3_8_9(out, fast):
    """Figs. 3.8-3.9: 180-degree inverse on biased minor loops and on minor loops with creep."""
    m = _ferro(Ferroelectric180, fast, 0.05)
    t, e = biased_minor_loops()
    mc = _ferro(Ferroelectric180, fast, 5e-3, rates="athermal")
    ec = mc.densities.coercive_mean
    tau = mc.material.relaxation_time
    tc, ecr = creep_field(ec, tau, 5e-3)
    files, sentences = [], []
    creep, span = 0.0, 1.0
    for name, model, tt, ee in (("minor_loops", m, t, e), ("creep", mc, tc, ecr)):
        ref = model.simulate(tt, ee, "poled").polarization
        inv = invert(model, tt, ref, initial_state="poled")
        files += _inverse_figures(out, name, ("3_8", "3_9"), tt, ee, ref, inv, "field", "polarization",
                                  "180° polarization inverse (M = 257): "
                                  + name.replace("_", " "))  # fmt: skip
        sentences.append(f"{name.replace('_', ' ')}: {_summary(inv, 1.0, 'C/m^2')}")
        if name == "creep":
            creep = _hold_creep(tt, ee, ref)
            span = float(np.ptp(ref))
    thermal = _ferro(Ferroelectric180, fast, 5e-3).simulate(tc, ecr, "poled").polarization
    thermal_text = thermal_creep_sentence(_hold_creep(tc, ecr, thermal), _hold_creep(tc, ecr, thermal, 0.05),
                                          0.05, float(np.ptp(thermal)))  # fmt: skip
    return ReportItem(
        "fig3_8_9",
        "Figs. 3.8-3.9 - 180° polarization inverse (M = 257)",
        files,
        "; ".join(sentences) + ". Creep set-up (athermal rates, the preset's tau = "
        f"{tau:g} s): ramps of tau/2, 10-tau holds at +-{ec / 1e6:.3f} MV/m (the median coercive field, "
        "where half the cells by density mass are past their threshold and relax with time constant "
        f"tau); P creeps by up to {creep:.3f} C/m^2 during a hold, {100 * creep / span:.0f} % of the "
        f"plotted range (the seed: creep 'evident'). {thermal_text}. inputs[0] is the field that "
        "produced the initial state (the inverse does not invert targets[0]).",
    )


# ---------------------------------------------------------------------- Figs. 3.12-3.13
#: compressive prestress [Pa] of the minor-loop case: below ~-F_c/eps_Delta_R the low-F_c cells
#: switch + -> 90 at small positive fields, so unipolar loops are hysteretic
PRESTRESS_MINOR_LOOPS = -150e6


def _ninety_signals(dt, n, tau):
    t = dt * np.arange(n)
    minor = 1e6 + 0.95e6 * np.sin(2 * np.pi * 1.0 * t) * (0.4 + 0.6 * np.abs(np.cos(2 * np.pi * 0.25 * t)))
    ramp = int(0.5 * tau / dt)
    hold = int(5 * tau / dt)
    pieces, last = [], 0.0
    for lev in (1.8e6, 0.6e6, 1.4e6):
        pieces += [np.linspace(last, lev, ramp), np.full(hold, lev)]
        last = lev
    creep = np.concatenate(pieces)
    return t, minor, dt * np.arange(creep.size), creep


#: a branch gap below this fraction of the cycle's strain span counts as "retraces"
HYSTERETIC_GAP = 0.05


def prestress_sentence(cases) -> str:
    """Why the 90° minor loops use -150 MPa, from the branch gaps at both prestresses.

    ``cases``: list of ``(prestress [Pa], gap, span)``: the strain difference between the
    falling and rising branch at 1 MV/m on a 0-2 MV/m unipolar cycle, and the cycle's strain
    span. A loop is hysteretic when the gap is at least :data:`HYSTERETIC_GAP` of the span.
    """
    parts = []
    for ps, gap, span in cases:
        kind = "hysteretic" if abs(gap) >= HYSTERETIC_GAP * span else "it retraces"
        parts.append(f"{ps / 1e6:g} MPa {100 * gap:.2g} % strain ({100 * abs(gap) / span:.2g} % of the "
                     f"cycle's span: {kind})")  # fmt: skip
    return ("Falling minus rising branch at 1 MV/m on a 0-2 MV/m unipolar cycle (third cycle): "
            + "; ".join(parts))  # fmt: skip


def _prestress_loops(preset, fast, prestresses, minor_t, minor):
    """Branch gap of a unipolar cycle and the minor-loop response at each prestress."""
    n = 500
    cyc = np.concatenate([np.linspace(0.0, 2e6, n), np.linspace(2e6, 0.0, n)[1:]])
    e = np.concatenate([cyc, cyc[1:], cyc[1:]])
    t = 1e-3 * np.arange(e.size)
    cases, curves = [], []
    for ps in prestresses:
        pre = dataclasses.replace(preset, material=dataclasses.replace(preset.material, prestress=ps))
        m = _ferro(Ferroelectric90, fast, 1e-3, pre)
        strain = m.simulate(t, e, "poled").strain[-cyc.size :]
        el = e[-cyc.size :]
        up = np.interp(1e6, el[:n], strain[:n])
        down = np.interp(1e6, el[n - 1 :][::-1], strain[n - 1 :][::-1])
        cases.append((ps, float(down - up), float(np.ptp(strain))))
        curves.append((ps, (el, strain), (minor, m.simulate(minor_t, minor, "poled").strain)))
    return cases, curves


def fig_3_12_13(out, fast):
    """Figs. 3.12-3.13: 90-degree strain inverse, the seed's set-up and hemkit's."""
    p = load_preset("pzt_90deg_smith2005")
    pre = dataclasses.replace(p, material=dataclasses.replace(p.material, prestress=PRESTRESS_MINOR_LOOPS))
    seed_q = QuantizedInputs(0.0, 2e6, 257)  # the seed: 257 levels on E >= 0, errtol = 0
    tau = p.material.relaxation_time
    t, minor, tc, creep = _ninety_signals(1e-3, 1500 if fast else 4000, tau)
    files, rows, sentences = [], [], []
    for case, preset, init, tt, ee in (("minor_loops", pre, "poled", t, minor),
                                       ("creep", p, "ninety", tc, creep)):  # fmt: skip
        for setup in ("seed", "hemkit"):
            if setup == "seed":
                m = _ferro(Ferroelectric90, fast, 1e-3, preset, input_set=seed_q)
                kw = {"exact": False, "ytol": 0.0}
            else:
                m = _ferro(Ferroelectric90, fast, 1e-3, preset)
                kw = {}
            ref = m.simulate(tt, ee, init).strain
            inv = invert(m, tt, ref, initial_state=init, **kw)
            name = f"{case}_{setup}"
            label = "seed set-up: 257 levels on [0, 2] MV/m, errtol = 0" if setup == "seed" else (
                "hemkit: 257 levels on [-2, 2] MV/m, E >= 0 searched (129), affine correction")  # fmt: skip
            if not fast or setup == "hemkit":  # the fast mode draws hemkit's set-up only
                files += _inverse_figures(out, name, ("3_12", "3_13"), tt, ee, ref, inv, "field",
                                          "strain", f"{case.replace('_', ' ')}, {label}")  # fmt: skip
            n_lev = int(inv.worst_case_calls)
            rows.append([case, setup, f"{100 * np.abs(inv.residuals[1:]).max():.2e}", _matched(inv)[0],
                         f"{inv.mean_forward_calls:.3f}", int(inv.forward_calls.max()), n_lev])  # fmt: skip
            sentences.append(f"{case.replace('_', ' ')}, {setup} set-up: {_summary(inv, 100.0, '% strain')}")
    from ..plot.reproduction import plot_prestress_loops

    cases, curves = _prestress_loops(p, fast, (p.material.prestress, PRESTRESS_MINOR_LOOPS), t, minor)
    files.append(save_figure(plot_prestress_loops(curves), out, "fig3_12_prestress.png",
                             "90° strain against the field at the seed's prestress and at the minor-loop "
                             "runs' (at -10.6 MPa the curves coincide)"))  # fmt: skip
    header = ["case", "set-up", "max abs. error [% strain]", "steps matched", "mean evaluations", "max",
              "bound"]  # fmt: skip
    seed_rows = [r for r in rows if r[1] == "seed"]
    return ReportItem(
        "fig3_12_13",
        "Figs. 3.12-3.13 - 90° strain inverse on E >= 0",
        files,
        "; ".join(sentences)
        + ". With the seed's set-up (errtol = 0) the search runs "
        + f"{seed_rows[0][4]} and {seed_rows[1][4]} evaluations per step on average (minor loops, "
        "creep; the seed: always log2(M - 1) = 8); hemkit's search takes one more at the end "
        "levels (errata E17). The minor-loop case uses "
        f"a compressive prestress of {PRESTRESS_MINOR_LOOPS / 1e6:g} MPa where the seed uses the preset's "
        f"{p.material.prestress / 1e6:g} MPa (both drawn in fig3_12_prestress.png): with "
        f"{p.material.prestress / 1e6:g} MPa a unipolar field never switches dipoles back (F_+90 < 0 "
        "for E > 0), so the minor loops have almost no hysteresis for the inverse to undo. "
        + prestress_sentence(cases)
        + ". The creep case starts from the 90-degree state.",
        md_table(header, rows),
    )


# ---------------------------------------------------------------------------- Table 3.2
#: the seed's Table 3.2: M -> (forward calls per step, inverse/forward time ratio)
SEED_TABLE_3_2 = {129: (5.0287, 7.8025), 257: (5.9904, 8.7481), 513: (6.9589, 10.010), 1025: (7.9206, 11.336)}


def table_3_2(out, fast):
    """Table 3.2: forward evaluations per inverse step."""
    p = load_preset("pzt_180deg_smith2005")
    t, e = biased_minor_loops()
    reps = 1 if fast else 8
    e = np.tile(e, reps)
    t = 0.05 * np.arange(e.size)
    rows, calls_by_m = [], {}
    for n in (7, 8, 9, 10):
        size = 2**n + 1
        q = QuantizedInputs(-2e6, 2e6, size)
        g = GridParams(16, 48) if fast else GridParams(40, 40)
        m = Ferroelectric180.from_preset(p, grid=g, dt=0.05, table="shifted", input_set=q)
        ref = m.simulate(t, e, "poled").polarization
        invert(m, t[:4], ref[:4], initial_state="poled")
        tf, ti = [], []
        for _ in range(3 if fast else 5):
            t0 = time.perf_counter()
            m.simulate(t, e, "poled")
            tf.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            r = invert(m, t, ref, initial_state="poled")
            ti.append(time.perf_counter() - t0)
        ratio = float(np.median(np.array(ti) / np.array(tf)))
        calls = r.mean_forward_calls
        calls_by_m[size] = (calls, ratio)
        seed_calls, seed_ratio = SEED_TABLE_3_2[size]
        rows.append([size, f"{calls:.3f}", f"{seed_calls}", f"{calls - seed_calls:+.3f}", f"{ratio:.3f}",
                     f"{seed_ratio}", f"{ratio / (calls + 1):.2f}"])  # fmt: skip
    header = ["M", "avg evaluations", "seed calls", "difference", "inverse/forward time", "seed ratio",
              "time ratio / (evaluations + 1)"]  # fmt: skip
    sizes = sorted(calls_by_m)
    diffs = np.array([calls_by_m[s][0] - SEED_TABLE_3_2[s][0] for s in sizes])
    growth = np.diff([calls_by_m[s][0] for s in sizes])
    seed_growth = np.diff([SEED_TABLE_3_2[s][0] for s in sizes])
    per_pass = np.array([calls_by_m[s][1] / (calls_by_m[s][0] + 1) for s in sizes])
    seed_per_call = np.array([SEED_TABLE_3_2[s][1] / SEED_TABLE_3_2[s][0] for s in sizes])
    return ReportItem(
        "table3_2",
        "Table 3.2 - 180° inverse cost against M",
        [write_csv(out, "table3_2.csv", header, rows)],
        f"Evaluations per step grow by {growth.min():.2f}-{growth.max():.2f} per doubling of M (seed "
        f"{seed_growth.min():.2f}-{seed_growth.max():.2f}). hemkit's count runs {diffs.min():+.2f} to "
        f"{diffs.max():+.2f} against the seed's"
        + (
            ": about one above, because the seed stops a step's search once the error is below its "
            "tolerance (Algorithm 1's while condition) while hemkit bisects to the exact level and then "
            "applies the affine correction"
            if 0.5 <= diffs.mean() <= 1.5
            else f" (mean {diffs.mean():+.2f}; the seed's early stop on a tolerance against hemkit's "
            "bisection to the exact level would predict about +1)"
        )
        + ". The inverse/forward time "
        f"ratio is {per_pass.min():.2f}-{per_pass.max():.2f}x the number of forward passes (evaluations "
        f"+ the state update), the seed's {seed_per_call.min():.2f}-{seed_per_call.max():.2f}x its call "
        "count.",
        md_table(header, rows),
    )


ITEMS = [fig_3_2, fig_3_8_9, fig_3_12_13, fig_3_14_17, sma_rate_limited, fig_sma_loops, table_3_2]
