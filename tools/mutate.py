#!/usr/bin/env python
"""Mutation harness for hemkit's kernels, grid, tables, inverse, baselines and controllers.

Each mutant is one plausible bug: an exact snippet of a source file and its mutated form.
The harness applies a mutant to a *temporary copy* of ``src/`` and ``tests/`` (the working
tree is never touched), points ``NUMBA_CACHE_DIR`` at a fresh directory (numba's cache does
not notice that an inlined callee in another file changed), runs the selected tests with a
per-mutant timeout and prints a kill table:

``killed``      the tests failed (or crashed: the first failing test is listed);
``timeout``     the tests hung past ``--timeout`` (counted as killed: a hang is detected);
``survived``    every selected test passed: a gap in the suite, unless the mutant carries a
                written equivalence argument (then ``equivalent``);
``stale``       the original snippet no longer occurs exactly once in the recorded file
                nor in exactly one other file of the package (the code changed, or a move
                left two copies): update the entry, it is never skipped silently;
``error``       the tests could not run (collection error, no tests selected).

Usage (from the repository root; never part of the default test run)::

    python tools/mutate.py --list
    python tools/mutate.py --check              # where each snippet and named test is now
    python tools/mutate.py --only cells.quantize-upper-clamp
    python tools/mutate.py                      # all mutants: named tests + the files' tests
    python tools/mutate.py --named-only -j 2    # only each mutant's named tests, 2 at a time
    python tools/mutate.py --all-tests          # the full default suite per mutant (slow)
    python tools/mutate.py --markdown           # table as Markdown (docs/testing.md)
    python tools/mutate.py --named-only --json docs/_mutants/<run>.json   # also record the run
    python tools/mutate.py --markdown-from docs/_mutants/<run>.json       # its table again

A recorded run (``--json``) is what docs/testing.md's kill tables are generated from: each
table sits in a ``<!-- generated: mutants docs/_mutants/<run>.json -->`` block that
``tools/docs_numbers.py`` regenerates with :func:`markdown_of_record` and compares exactly.

A mutant's ``file`` is where its snippet was written; when that code has moved to another
module (a file split, a new subpackage) the snippet is looked up in every source file and used
where it occurs exactly once (``locate``). Absent or ambiguous snippets are ``stale``.

Exit status: 0 when every mutant is killed or documented as equivalent, 1 otherwise.
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = "src/hemkit"
#: what is copied into each temporary tree (tests read docs/ and pyproject.toml)
COPY = ("src", "tests", "docs", "pyproject.toml")

#: the files the former tests/test_mutation_gaps.py (issue 17) was split into, by unit
QE = "tests/test_quantizer_edges.py"
TIE = "tests/test_slow_input_ties.py"
TS = "tests/test_table_sizes.py"
IL = "tests/test_inverse_levels.py"
F90 = "tests/test_ferro90_prestress.py"
CSV = "tests/test_csv_row_counts.py"
CO = "tests/test_controllers_oracles.py"
CAL = "tests/test_calibrate_oracles.py"
#: issue 22, round 2: the oracle files of the second mutant block
ORC = "tests/test_solve_tracking_oracles.py"
POST = "tests/test_posterior_oracles.py"
PRE = "tests/test_preisach_oracles.py"
THD = "tests/test_thermal_data_oracles.py"
TRM = "tests/test_tracking_metrics_oracles.py"
REO = "tests/test_reorientation_oracles.py"

#: the distributed rod (the round-3 review's 19 hand-applied mutants)
DIO = "tests/test_distributed_oracles.py"
DPL = "tests/test_distributed_plant.py"
DCT = "tests/test_distributed_control.py"
LTI = "tests/test_loop_lti.py"

#: test files exercising each source file; a full run adds them to each mutant's own tests
FILE_TESTS = {
    "_kernels/cells.py": ["tests/test_tables.py", "tests/test_ferro180.py", "tests/test_ferro90.py"],
    "_kernels/rates.py": ["tests/test_rates.py", "tests/test_ferro180.py"],
    "_kernels/special.py": ["tests/test_rates.py"],
    "_kernels/ferro180.py": ["tests/test_ferro180.py", "tests/test_tables.py"],
    "_kernels/ferro90.py": ["tests/test_ferro90.py", "tests/test_tables.py"],
    "_kernels/sma.py": ["tests/test_sma.py"],
    "_kernels/threshold.py": ["tests/test_threshold.py"],
    "_kernels/search.py": ["tests/test_inverse.py"],
    "_kernels/inverse.py": ["tests/test_inverse.py"],
    "_kernels/classical.py": ["tests/test_classical.py"],
    "_kernels/closedloop.py": ["tests/test_loop.py", "tests/test_sliding_mode.py"],
    "grid.py": ["tests/test_grid.py"],
    "tables.py": ["tests/test_tables.py"],
    "inverse/bisection.py": ["tests/test_inverse.py"],
    "models/ferro180.py": ["tests/test_ferro180.py", "tests/test_contract.py"],
    "controllers/sliding_mode.py": ["tests/test_sliding_mode.py"],
    "models/base.py": ["tests/test_contract.py"],
    "models/contract.py": ["tests/test_contract.py"],
    "loop.py": ["tests/test_loop.py"],
    "_kernels/adjoint.py": ["tests/test_optimal.py"],
    "controllers/optimal.py": ["tests/test_optimal.py"],
    "reproduce/_common.py": [],
    "_kernels/adaptive.py": ["tests/test_adaptive.py"],
    "controllers/adaptive.py": ["tests/test_adaptive.py"],
    "calibrate/lsq.py": ["tests/test_calibrate.py"],
    "uq/pce.py": ["tests/test_uq.py"],
    "uq/quadrature.py": ["tests/test_uq.py"],
    "io.py": ["tests/test_io.py"],
    "controllers/pi.py": ["tests/test_bender.py"],
    "controllers/observer.py": ["tests/test_bender.py"],
    "controllers/bender_sliding_mode.py": ["tests/test_bender.py"],
    "_kernels/textio.py": ["tests/test_io.py"],
    # issue 22: the new oracle files beside each module's own tests
    "controllers/feasibility.py": ["tests/test_feasibility.py", "tests/test_feasibility_oracles.py"],
    "uq/montecarlo.py": ["tests/test_uq.py", "tests/test_uq_oracles.py"],
    "uq/distributions.py": ["tests/test_uq.py", "tests/test_uq_oracles.py"],
    "calibrate/diagnostics.py": ["tests/test_calibrate.py", "tests/test_calibrate_oracles.py"],
    "calibrate/predict.py": ["tests/test_calibrate.py", "tests/test_calibrate_oracles.py"],
    "calibrate/sampler.py": ["tests/test_calibrate.py", "tests/test_calibrate_oracles.py"],
    "calibrate/dram.py": ["tests/test_calibrate.py", "tests/test_calibrate_oracles.py"],
    "classical/pi.py": ["tests/test_classical.py", "tests/test_classical_oracles.py"],
    "bender.py": ["tests/test_bender.py", "tests/test_bender_oracles.py"],
    "classical/identify.py": ["tests/test_classical.py"],
    "classical/preisach.py": ["tests/test_classical.py"],
    "plants/distributed.py": [DPL, DIO],
    "plants/linear.py": [LTI, DIO],
    "plants/stage.py": [DCT, LTI],
}


@dataclass(frozen=True)
class Mutant:
    """One documented mutant: ``original`` in ``file`` becomes ``mutated``."""

    name: str
    file: str  # relative to src/hemkit
    original: str
    mutated: str
    reason: str  # the bug it models
    tests: tuple[str, ...]  # pytest node ids or files that should kill it
    equivalent: str = ""  # written argument why no test can kill it (then it may survive)


def M(name, file, original, mutated, reason, *tests, equivalent=""):  # noqa: N802 - table constructor
    """Shorthand for one :class:`Mutant` row of the table."""
    return Mutant(name, file, original, mutated, reason, tuple(tests), equivalent)


# fmt: off
MUTANTS = [
    # ---------------------------------------------------------------- quantizer, cell solves
    M("cells.quantize-upper-clamp", "_kernels/cells.py",
      "    if r > n_levels - 1:\n", "    if r > n_levels:\n",
      "clamp one level too late at the top: inputs 0.5..1.5 steps beyond read past the table",
      f"{QE}::test_quantizer_clamps_just_beyond_each_end", "tests/test_tables.py"),
    M("cells.quantize-lower-clamp", "_kernels/cells.py",
      "    if r < 0.0:\n        return 0, True\n", "    if r < -1.0:\n        return 0, True\n",
      "clamp one level too late at the bottom: level -1 wraps to the last table block",
      f"{QE}::test_quantizer_clamps_just_beyond_each_end", "tests/test_tables.py"),
    M("cells.quantize-floor", "_kernels/cells.py",
      "        r = np.rint(s)\n", "        r = np.floor(s)\n",
      "truncation instead of rounding to the nearest level",
      "tests/test_tables.py", "tests/test_inverse.py"),
    M("cells.ie180-d-wrong-rate", "_kernels/cells.py",
      "    return flush(g), flush(hb * p_minus * g)\n", "    return flush(g), flush(hb * p_plus * g)\n",
      "source term of (2.36) with p+ instead of p- (switching direction swapped)",
      "tests/test_ferro180.py"),
    M("cells.ie180-g-drop-rate", "_kernels/cells.py",
      "    g = 1.0 / (1.0 + hb * (p_plus + p_minus))\n", "    g = 1.0 / (1.0 + hb * p_minus)\n",
      "implicit-Euler denominator missing p+ (A = -(p+ + p-) of (2.36) half dropped)",
      "tests/test_ferro180.py"),
    M("cells.ie90-det-drop-offdiag", "_kernels/cells.py",
      "    inv_det = 1.0 / (m00 * m11 - m01 * m10)\n", "    inv_det = 1.0 / (m00 * m11)\n",
      "2x2 determinant without the off-diagonal product (both 90 -> +- rates needed to see it)",
      f"{F90}::test_90_kernel_matches_naive_with_tensile_prestress", "tests/test_ferro90.py"),
    M("cells.ie90-m01-wrong-rate", "_kernels/cells.py",
      "    m01 = hb * p_9p\n", "    m01 = hb * p_9m\n",
      "coupling entry of I - hA with the 90 -> - rate instead of 90 -> +",
      "tests/test_ferro90.py", f"{F90}::test_90_kernel_matches_naive_with_tensile_prestress"),
    M("cells.ie90-force-sign", "_kernels/cells.py",
      "    f_m9 = qe - e_stress\n", "    f_m9 = qe + e_stress\n",
      "prestress term of the - -> 90 driving force (2.29) with the wrong sign",
      "tests/test_ferro90.py"),
    M("cells.flush-signed", "_kernels/cells.py",
      "    return 0.0 if abs(v) < FLUSH else v\n", "    return 0.0 if v < FLUSH else v\n",
      "flush without abs(): every negative coefficient (n01, n10 of the 90-degree solve) becomes 0",
      "tests/test_ferro90.py"),
    # ---------------------------------------------------------------- rate laws
    M("rates.athermal-tie", "_kernels/rates.py",
      "    return c1 if f > fc else 0.0\n", "    return c1 if f >= fc else 0.0\n",
      "athermal rate (2.16) switching at a tie f = F_c (the law is strict)",
      f"{TIE}::test_athermal_rates_at_a_tie_match_naive"),
    M("rates.activation-gauss-factor", "_kernels/rates.py",
      "        r = 1.0 - f / fc\n        return c1 * math.exp(-0.25 * c2 * fc * r * r)\n"
      "    if law == ACTIVATION_QUADRATIC:",
      "        r = 1.0 - f / fc\n        return c1 * math.exp(-0.5 * c2 * fc * r * r)\n"
      "    if law == ACTIVATION_QUADRATIC:",
      "activation-energy barrier (2.13) with 1/2 instead of 1/4",
      "tests/test_rates.py", "tests/test_ferro180.py"),
    M("rates.activation-below", "_kernels/rates.py",
      "            return c1 * math.exp(-c2 * fc)\n", "            return c1 * math.exp(-0.5 * c2 * fc)\n",
      "rate below -F_c not continuous with the Gaussian branch (exp(-gamma F_c) halved)",
      "tests/test_rates.py", "tests/test_ferro90.py"),
    M("special.erfcx-reflection", "_kernels/special.py",
      "    return 2.0 * math.exp(x * x) - erfcx_nonneg(-x)\n",
      "    return 2.0 * math.exp(x * x) + erfcx_nonneg(-x)\n",
      "reflection formula erfcx(-y) = 2 exp(y^2) - erfcx(y) with the wrong sign",
      "tests/test_rates.py"),
    M("special.erfcx-cf-numerator", "_kernels/special.py",
      "        f = x + 0.5 * n / f\n", "        f = x + n / f\n",
      "continued fraction of erfcx for x >= 4 with partial numerators n instead of n/2",
      "tests/test_rates.py"),
    # ---------------------------------------------------------------- 180-degree loops
    M("ferro180.bdf2-b", "_kernels/ferro180.py",
      "    return (1.0 + r) * (1.0 + r) / d, r * r / d, (1.0 + r) / d\n",
      "    return (1.0 + r) * (1.0 + r) / d, r / d, (1.0 + r) / d\n",
      "variable-step BDF2 coefficient b = r/(1+2r) instead of r^2/(1+2r) (right at r = 1 only)",
      "tests/test_ferro180.py"),
    M("ferro180.bdf2-history-sign", "_kernels/ferro180.py",
      "            xn = flush(g * (a * x[i] - b * x_prev[i]) + d)\n",
      "            xn = flush(g * (a * x[i] + b * x_prev[i]) + d)\n",
      "BDF2 right-hand side a x_n + b x_{n-1}",
      "tests/test_ferro180.py"),
    M("ferro180.slow-up-tie", "_kernels/ferro180.py",
      "            if ee > fc[k]:  # stores only", "            if ee >= fc[k]:  # stores only",
      "slow-input rule (2.18) switching up at a tie E + E_I = F_c",
      f"{TIE}::test_slow_input_tie_keeps_the_state_exactly_as_naive"),
    M("ferro180.slow-down-tie", "_kernels/ferro180.py",
      "            elif ee < -fc[k]:\n", "            elif ee <= -fc[k]:\n",
      "slow-input rule (2.18) switching down at a tie E + E_I = -F_c",
      f"{TIE}::test_slow_input_tie_keeps_the_state_exactly_as_naive"),
    M("ferro180.table-odd-tail", "_kernels/ferro180.py",
      "        xn = g[i] * x[i] + d[i]\n        if store:\n            x[i] = xn\n"
      "        acc0 += w[i] * xn\n",
      "        xn = g[i] * x[i] + d[i]\n        if store:\n            x[i] = xn\n",
      "the unrolled table block (step and evaluation share it since issue 21) forgets the last "
      "cell's weight when N_I N_c is odd",
      f"{TS}::test_table_step_with_an_odd_cell_count"),
    M("ferro180.eval-mixed-index", "_kernels/ferro180.py",
      "        x1 = g[j] * x[j] + d[j]\n", "        x1 = g[j] * x[j] + d[i]\n",
      "table block reading d of the wrong cell in the second half (re-pointed in issue 21: the "
      "read-only evaluation of the inverse candidates and the step are one function now)",
      "tests/test_inverse.py", "tests/test_contract.py"),
    # ---------------------------------------------------------------- 90-degree loops
    M("ferro90.eval-wrong-plane", "_kernels/ferro90.py",
      "        mn = c[i] * p + e[i] * m + g[i]\n", "        mn = c[i] * p + b[i] * m + g[i]\n",
      "90-degree table block (evaluation and step share it since issue 21) using n01 where n11 "
      "belongs",
      "tests/test_inverse.py", "tests/test_contract.py"),
    M("ferro90.bdf2-history-swap", "_kernels/ferro90.py",
      "            r1 = a * xm[i] - b * xm_prev[i]\n",
      "            r1 = a * xm[i] - b * xp_prev[i]\n",
      "BDF2 history of x- taken from x+",
      "tests/test_ferro90.py"),
    # ---------------------------------------------------------------- SMA
    M("sma.det-sign", "_kernels/sma.py",
      "    inv_det = 1.0 / (a11 * m11 - a12 * m12 + a12 * m13)\n",
      "    inv_det = 1.0 / (a11 * m11 + a12 * m12 + a12 * m13)\n",
      "Cramer determinant of (3.22) with a wrong sign (re-pointed to sma's 3x3 solve, 2026-12-18)",
      "tests/test_sma.py"),
    M("sma.force-q-sign", "_kernels/sma.py",
      "    f_ma = f_ta + kappa * eps_t * s_e\n", "    f_ma = f_ta - kappa * eps_t * s_e\n",
      "the stress work enters F_{-A} with the wrong sign (re-pointed to sma's new force, 2026-12-18)",
      "tests/test_sma.py"),
    M("sma.table-clamp-flag", "_kernels/sma.py",
      "        flags[n] = 1 if (ca or cb) else 0\n", "        flags[n] = 1 if ca else 0\n",
      "a clamped temperature is not reported (only a clamped stress)",
      "tests/test_sma.py"),
    # ---------------------------------------------------------------- O(N_c) threshold model
    M("threshold.clip-bottom-sign", "_kernels/threshold.py",
      "            bottom = -fc[k] - u  # cells below -F_c - u have switched down\n",
      "            bottom = -fc[k] + u  # cells below -F_c - u have switched down\n",
      "sign slip in the lower clip bound -F_c - u",
      f"{TIE}::test_threshold_one_step_clip_at_a_fixed_input", "tests/test_threshold.py"),
    M("threshold.clip-top-sign", "_kernels/threshold.py",
      "            top = fc[k] - u  # cells above F_c - u have switched up\n",
      "            top = fc[k] + u  # cells above F_c - u have switched up\n",
      "sign slip in the upper clip bound F_c - u",
      f"{TIE}::test_threshold_one_step_clip_at_a_fixed_input", "tests/test_threshold.py"),
    M("threshold.clip-tie", "_kernels/threshold.py",
      "            if fk > top:\n", "            if fk >= top:\n",
      "non-strict comparison in the clip",
      f"{TIE}::test_threshold_one_step_clip_at_a_fixed_input",
      equivalent="when fk == top the branch assigns fk = top, the value it already has: the "
      "mutated program computes the same numbers for every input"),
    M("threshold.g-no-truncation", "_kernels/threshold.py",
      "    if f < lo:\n        f = lo\n", "",
      "G(f) integrates nu_I below the truncation range (mass beyond the grid's range)",
      "tests/test_threshold.py"),
    M("threshold.g-table-no-interp", "_kernels/threshold.py",
      "    return table[i] + t * (table[i + 1] - table[i])\n", "    return table[i]\n",
      "tabulated G read without linear interpolation",
      "tests/test_threshold.py"),
    # ---------------------------------------------------------------- bisection search
    M("search.choose-always-lower", "_kernels/search.py",
      "        return a, False\n    return b, False\n", "        return a, False\n    return a, False\n",
      "the bracket's lower level is returned even when the upper one is closer",
      f"{IL}::test_bisection_picks_the_closer_level_180", "tests/test_inverse.py"),
    M("search.choose-always-upper", "_kernels/search.py",
      "    if abs(sf[Y_LO] - target) <= abs(sf[Y_HI] - target):\n        return a, False\n",
      "    if False:\n        return a, False\n",
      "the bracket's upper level is returned even when the lower one is closer",
      f"{IL}::test_bisection_picks_the_closer_level_180", "tests/test_inverse.py"),
    M("search.no-infeasible-below", "_kernels/search.py",
      "        return b, abs(sf[Y_HI] - target) > ROUNDING * (abs(target) + abs(sf[Y_HI]))\n",
      "        return b, False\n",
      "a target below the lowest level's output is not flagged infeasible",
      f"{QE}::test_inverse_beyond_reach_ends_on_the_end_levels", "tests/test_inverse.py"),
    M("search.monotone-check-sign", "_kernels/search.py",
      "        if back < 0.0 and back < -MONOTONE_SLACK * (abs(y) + abs(sf[Y_LO])):\n",
      "        if back > 0.0 and back > MONOTONE_SLACK * (abs(y) + abs(sf[Y_LO])):\n",
      "monotonicity check inverted: every regular bracket is flagged non-monotone",
      "tests/test_inverse.py"),
    M("search.linear-probe", "_kernels/search.py",
      "    return (a + b) // 2\n", "    return a + 1\n",
      "linear scan instead of bisection: right answers, worst case M instead of ceil(log2(M + 1))",
      "tests/test_inverse.py"),
    M("search.ceil-log2", "_kernels/search.py",
      "    while p < v:\n", "    while p <= v:\n",
      "off-by-one worst-case bound at powers of two (the warm-start window uses it too)",
      "tests/test_inverse.py", f"{IL}::test_worst_case_calls_at_powers_of_two"),
    # ---------------------------------------------------------------- inverse kernels
    M("inverse.exact-accepts-clamped", "_kernels/inverse.py",
      "    return (lev == level) and not clamped, u\n", "    return (lev == level), u\n",
      "Algorithm 1's exact correction accepted for an input outside the table range",
      f"{IL}::test_exact_correction_never_leaves_the_range", "tests/test_inverse.py"),
    M("inverse.exact-window", "_kernels/inverse.py",
      "    if exact and abs(y - target) <= abs(b_c) * step:",
      "    if exact and abs(y - target) <= 0.25 * abs(b_c) * step:",
      "the exact-correction window too narrow: reachable targets missed by up to a level",
      "tests/test_inverse.py"),
    M("inverse.commit-wrong-level", "_kernels/inverse.py",
      "    step180_table(offsets[level], g_tab, d_tab, x, w)\n",
      "    step180_table(offsets[0], g_tab, d_tab, x, w)\n",
      "the 180-degree inverse commits the lowest table level instead of the accepted one",
      "tests/test_inverse.py"),
    # ---------------------------------------------------------------- grid, tables, inverse API
    M("grid.trapezoid-ends", "grid.py",
      "    w[[0, -1]] *= 0.5\n", "    w[[0]] *= 0.5\n",
      "trapezoid rule with a full weight on the last node",
      "tests/test_grid.py"),
    M("grid.lognormal-log", "grid.py",
      "        lx = np.log(x[pos] / self.median)\n", "        lx = np.log(x[pos] * self.median)\n",
      "lognormal density centred at 1/median",
      "tests/test_grid.py"),
    M("grid.gauss4-half", "grid.py",
      "    half = 0.5 * np.diff(edges)\n", "    half = np.diff(edges)\n",
      "composite Gauss panels with the full width as the half width (nodes leave the panel)",
      "tests/test_grid.py"),
    M("tables.naive-rows-order", "tables.py",
      "        rows = (q.levels[:, None] + ei[None, :]).ravel()\n",
      "        rows = (q.levels[None, :] + ei[:, None]).ravel()\n",
      "naive table rows in E_I-major instead of level-major order",
      "tests/test_tables.py"),
    M("tables.interleaved-offsets", "tables.py",
      "    offsets = (lev % lmul) * n_rows + lev // lmul  # in rows; times n_c below\n",
      "    offsets = (lev // lmul) * n_rows + lev % lmul  # in rows; times n_c below\n",
      "interleaved layout: sub-table and row index swapped",
      "tests/test_tables.py"),
    M("tables.seed-bytes-floor", "tables.py",
      "    j = math.ceil(n_levels / lmul)\n    return c", "    j = n_levels // lmul\n    return c",
      "seed_table_bytes with floor(K / L) instead of ceil(K / L)",
      "tests/test_tables.py", f"{TS}::test_interleaved_size_when_levels_do_not_divide"),
    M("tables.rows-floor", "tables.py",
      "    j = math.ceil(k / lmul)\n    n_rows = ei.size + j - 1\n",
      "    j = k // lmul\n    n_rows = ei.size + j - 1\n",
      "interleaved sub-tables one row short when L does not divide K (last level reads the next one)",
      f"{TS}::test_interleaved_size_when_levels_do_not_divide", "tests/test_tables.py"),
    M("ferro180.output-coefficients", "models/ferro180.py",
      "        return np.array([[-pr, 2.0 * pr]]), np.array([[1.0 / m.inverse_susceptibility, 0.0]])\n",
      "        return np.array([[-pr, 2.0 * pr]]), np.array([[m.inverse_susceptibility, 0.0]])\n",
      "affine output coefficients the inverse uses: eta instead of 1/eta (eq. 2.7)",
      "tests/test_inverse.py", "tests/test_contract.py"),
    M("base.to_csv-drop-last", "models/contract.py",
      "        return write_csv(Path(path), names, data)\n",
      "        return write_csv(Path(path), names, np.asarray(data)[:, :-1])\n",
      "HysteresisResponse.to_csv loses its last row",
      f"{CSV}::test_to_csv_writes_every_row"),
    M("bisection.to_csv-drop-last", "inverse/bisection.py",
      "        return write_csv(Path(path), cols, data, int_columns=(4, 5, 6, 7))\n",
      "        return write_csv(Path(path), cols, data[:, :-1], int_columns=(4, 5, 6, 7))\n",
      "InverseResponse.to_csv loses its last row",
      f"{CSV}::test_to_csv_writes_every_row"),
    M("io.write_csv-block-edge", "io.py",
      "            fh.write(format_rows(data[:, a : a + WRITE_BLOCK].T, tuple(int_columns)))\n",
      "            fh.write(format_rows(data[:, a : a + WRITE_BLOCK - 1].T, tuple(int_columns)))\n",
      "the blocked CSV writer drops the last row of every (65536-row) block",
      f"{CSV}::test_write_csv_across_block_boundaries", "tests/test_io.py"),
    M("textio.digits-16", "_kernels/textio.py",
      "        if digits == 17 or _reads_back(n, digits - 1 - k, a, phi, plo):\n",
      "        if digits == 16 or _reads_back(n, digits - 1 - k, a, phi, plo):\n",
      "CSV floats capped at 16 significant digits: some doubles no longer read back exactly",
      "tests/test_io.py"),
    M("textio.exponent-layout", "_kernels/textio.py",
      "    if -4 <= k < 16:\n", "    if -5 <= k < 16:\n",
      "positional layout for 1e-5 <= |x| < 1e-4 (repr switches to 1e-05 there)",
      "tests/test_io.py"),
    M("loop.to_csv-drop-last", "loop.py",
      "        return write_csv(Path(path), names, data, int_columns=(n - 3, n - 2, n - 1))\n",
      "        return write_csv(Path(path), names, [d[:-1] for d in data], "
      "int_columns=(n - 3, n - 2, n - 1))\n",
      "ClosedLoopResponse.to_csv loses its last row (re-pointed: it writes through io.write_csv now)",
      f"{CSV}::test_cli_demo_and_control_csv_row_counts"),
    M("reproduce.write_csv-drop-last", "reproduce/_common.py",
      "        w.writerows(rows)\n", "        w.writerows(rows[:-1])\n",
      "the reproduction's CSV tables lose their last row",
      f"{CSV}::test_reproduce_csv_tables_have_every_row"),
    M("optimal.to_csv-drop-last", "controllers/optimal.py",
      "            for row in zip(*cols, strict=True):\n",
      "            for row in list(zip(*cols, strict=True))[:-1]:\n",
      "optimal-control result CSV loses its last row",
      "tests/test_optimal.py::test_cli_optimize_writes_results_and_rejects_bad_specs"),
    # ---------------------------------------------------------------- optimal control (ch. 6)
    M("adjoint.mu-transpose", "_kernels/adjoint.py",
      "            mp = (m11 * lp - m10 * lm) * inv_det\n",
      "            mp = (m11 * lp - m01 * lm) * inv_det\n",
      "cell adjoint with M^-1 instead of M^-T (first component)",
      "tests/test_optimal.py"),
    M("adjoint.rate-slope", "_kernels/adjoint.py",
      "    return p, p * 0.5 * c2 * (1.0 - f / fc)\n", "    return p, p * 0.25 * c2 * (1.0 - f / fc)\n",
      "derivative of the activation-energy rate off by a factor 2",
      "tests/test_optimal.py"),
    M("adjoint.rod-lambda", "_kernels/adjoint.py",
      "        lam = grad_y[n] + alpha * lam\n", "        lam = grad_y[n] + lam\n",
      "rod adjoint recursion without the factor alpha = 1/(1 - h a)",
      "tests/test_optimal.py"),
    M("adjoint.rod-forward-lag", "_kernels/adjoint.py",
      "        y[n] = alpha * y[n - 1] + beta * eps_mat[n]\n",
      "        y[n] = alpha * y[n - 1] + beta * eps_mat[n - 1]\n",
      "rod strain by explicit instead of implicit Euler (material strain one step late)",
      "tests/test_optimal.py"),
    M("optimal.var-gradient", "controllers/optimal.py",
      "self.c2 * 2.0 * w[:, None] * dev * gv", "self.c2 * w[:, None] * dev * gv",
      "J_var (6.23) gradient seed missing the factor 2 of d var / d err",
      "tests/test_optimal.py"),
    # ---------------------------------------------------------------- adaptive control (ch. 5)
    M("adaptive.commit-slow-tie", "_kernels/adaptive.py",
      "        if ee > fc:\n            return 1.0\n", "        if ee >= fc:\n            return 1.0\n",
      "the adaptive loop's copy of rule (2.18) switching up at a tie",
      f"{TIE}::test_adaptive_plant_rule_at_a_tie", "tests/test_adaptive.py"),
    M("adaptive.eval-slow-tie", "_kernels/adaptive.py",
      "                xn = 1.0 if ee > fc[k] else (0.0 if ee < -fc[k] else xo)\n",
      "                xn = 1.0 if ee > fc[k] else (0.0 if ee <= -fc[k] else xo)\n",
      "read-only evaluation of the loop's plant switching down at a tie (commit does not)",
      f"{TIE}::test_adaptive_plant_rule_at_a_tie", "tests/test_adaptive.py"),
    M("adaptive.no-commit", "_kernels/adaptive.py",
      "            x[base + k] = xn\n", "",
      "the loop computes the regressors of the new state but never stores it",
      "tests/test_adaptive.py"),
    M("adaptive.weights-index", "_kernels/adaptive.py",
      "                acc += xi[i + ka * m] * basis_c[m, k]\n",
      "                acc += xi[m + kb * i] * basis_c[m, k]\n",
      "estimated density weights read with the basis index transposed (k = i + n_alpha m)",
      "tests/test_adaptive.py"),
    # ---------------------------------------------------------------- calibration, UQ
    M("lsq.jacobian-step", "calibrate/lsq.py",
      "        jac[:, k] = -w * (problem.predict(zp) - problem.predict(zm)) / (zp[k] - zm[k])\n",
      "        jac[:, k] = -w * (problem.predict(zp) - problem.predict(zm)) / (zp[k] - z[k])\n",
      "central-difference Jacobian divided by the forward step only (covariance 4x too small)",
      f"{CAL}::test_lsq_jacobian_matches_central_differences_for_every_parameter", "tests/test_calibrate.py"),
    M("lsq.inverse-amplitude-sign", "calibrate/lsq.py",
      "            dc_dx = -1.0 / x**2 if term.kind", "            dc_dx = 1.0 / x**2 if term.kind",
      "d(1/x)/dx with the wrong sign: standard deviations unchanged, correlations flip",
      f"{CAL}::test_lsq_jacobian_matches_central_differences_for_every_parameter",
      "tests/test_calibrate.py"),
    M("uq.hermite-recurrence", "uq/pce.py",
      "            p[n + 1] = z * p[n] - n * p[n - 1]\n",
      "            p[n + 1] = z * p[n] - (n + 1) * p[n - 1]\n",
      "Hermite recurrence He_{n+1} = z He_n - (n+1) He_{n-1} (an index slip)",
      "tests/test_uq.py"),
    M("uq.tensor-weights", "uq/quadrature.py",
      "    weights = np.array([math.prod(c) for c in itertools.product(*[r.weights for r in rules])])\n",
      "    weights = np.array([math.fsum(c) for c in itertools.product(*[r.weights for r in rules])])\n",
      "tensor-grid weights summed instead of multiplied",
      "tests/test_uq.py"),
    # ---------------------------------------------------------------- SMA bender controllers (sec. 4.5)
    M("pi.antiwindup-sign", "controllers/pi.py",
      "            integral += dt * (self.ki * e_prev + excess / self.tracking_time)\n",
      "            integral += dt * (self.ki * e_prev - excess / self.tracking_time)\n",
      "back-calculation anti-windup with the wrong sign (winds up while saturated)",
      f"{CO}::test_pi_back_calculation_reduces_the_integral_while_saturated", "tests/test_bender.py"),
    M("observer.correction-sign", "controllers/observer.py",
      "        corr = self.gain * (th - self.state.angle)\n",
      "        corr = self.gain * (self.state.angle - th)\n",
      "temperature observer corrected away from the measured angle",
      f"{CO}::test_temperature_observer_corrects_towards_the_measured_angle", "tests/test_bender.py"),
    M("bender_smc.cooling-current", "controllers/bender_sliding_mode.py",
      "        u = math.sqrt(min(max(v, 0.0), self.current_max**2))\n",
      "        u = math.sqrt(min(abs(v), self.current_max**2))\n",
      "a negative heating command drives current (Joule heating cannot cool: v < 0 must give 0)",
      f"{CO}::test_bender_smc_never_drives_current_to_cool", "tests/test_bender.py"),
    # ---------------------------------------------------------------- baselines
    M("classical.threshold-count-tie", "_kernels/classical.py",
      "    while k < n and thr[k] <= v:\n", "    while k < n and thr[k] < v:\n",
      "Preisach relay count misses an input exactly on a threshold (relay rule is u >= alpha)",
      "tests/test_classical.py"),
    M("classical.relay-down-tie", "_kernels/classical.py",
      "            elif v < beta[q]:\n", "            elif v <= beta[q]:\n",
      "relay-by-relay reference switching down at u = beta (rule: u < beta)",
      "tests/test_classical.py"),
    M("classical.play-order", "_kernels/classical.py",
      "            v = min(hi + r[i], z[i])\n            v = max(lo - r[i], v)\n",
      "            v = max(lo - r[i], z[i])\n            v = min(hi + r[i], v)\n",
      "play operator max/min nested the other way round (differs when gl - r > gr + r)",
      "tests/test_classical.py",
      equivalent="max(lo, min(hi, z)) == min(hi, max(lo, z)) whenever lo <= hi; the play has "
      "lo = gamma_l(u) - r <= hi = gamma_u(u) + r for the classical play (gamma_l = gamma_u = u, "
      "r >= 0) and PrandtlIshlinskii refuses envelopes with gamma_l - gamma_u > 2 r_1 on its "
      "input range, so the two orders differ only on inputs the operator rejects"),
    # ---------------------------------------------------------------- sliding-mode controllers
    M("closedloop.sat-lower", "_kernels/closedloop.py",
      "        elif r < -1.0:\n            r = -1.0\n", "        elif r < -1.0:\n            r = 1.0\n",
      "boundary-layer saturation clips s/phi < -1 to +1",
      f"{CO}::test_boundary_layer_saturates_on_both_sides", "tests/test_sliding_mode.py",
      "tests/test_loop.py"),
    M("closedloop.supertwist-v-sign", "_kernels/closedloop.py",
      "        v = v - dt * p[P_BETA] * sg\n", "        v = v + dt * p[P_BETA] * sg\n",
      "super-twisting integral term dv/dt = +beta sign(s)",
      "tests/test_sliding_mode.py", "tests/test_loop.py"),
    M("closedloop.ueq-lambda-sign", "_kernels/closedloop.py",
      "    return (dyd - a * y - lam * y2) / b + w / b, s\n",
      "    return (dyd - a * y + lam * y2) / b + w / b, s\n",
      "equivalent control (4.10) with +lambda y2",
      "tests/test_sliding_mode.py", "tests/test_loop.py"),
    M("sliding_mode.gain", "controllers/sliding_mode.py",
      "        return self.eta + self.e_max\n", "        return self.eta + 0.5 * self.e_max\n",
      "switching gain K = eta + e_max/2 (4.13 violated: reaching condition lost)",
      "tests/test_sliding_mode.py", "tests/test_loop.py"),
    # ======================================================== issue 22: written before the tests
    # ---------------------------------------------------------------- feasibility (4.17)-(4.23)
    M("feas.min-strain-unclipped", "controllers/feasibility.py",
      "    return base + min(0.0, de - d * e_max), base + d * e_max + de\n",
      "    return base + de - d * e_max, base + d * e_max + de\n",
      "minimum strain without min(0, .): wrong once eps_Delta_R > d E_max (the seed's values hide it)",
      "tests/test_feasibility_oracles.py", "tests/test_feasibility.py"),
    M("feas.amplitude-drops-a", "controllers/feasibility.py",
      "    r = amp * math.hypot(w, a) / b\n", "    r = amp * w / b\n",
      "required strain amplitude |i w - a| A / b without the plant pole a",
      "tests/test_feasibility_oracles.py", "tests/test_feasibility.py"),
    M("feas.offset-sign", "controllers/feasibility.py",
      "    off = -a * k_off / b\n", "    off = a * k_off / b\n",
      "strain offset -a k / b with the wrong sign (zero offset in every seed case)",
      "tests/test_feasibility_oracles.py", "tests/test_feasibility.py"),
    M("feas.upper-rate-single-delta", "controllers/feasibility.py",
      "    upper = d * de_max + (d * e_max + 2.0 * de) / tau\n",
      "    upper = d * de_max + (d * e_max + de) / tau\n",
      "re-derived upper rate bound with eps_Delta once instead of twice (= the lower bound)",
      "tests/test_feasibility_oracles.py", "tests/test_feasibility.py"),
    M("feas.min-strain-sense", "controllers/feasibility.py",
      "        Inequality(\"min_strain\", off - r, eps_min, \">=\"),\n",
      "        Inequality(\"min_strain\", off - r, eps_min, \"<=\"),\n",
      "minimum-strain inequality tested the wrong way round",
      "tests/test_feasibility_oracles.py", "tests/test_feasibility.py"),
    M("feas.required-strain-sign", "controllers/feasibility.py",
      "    req = (dyd - actuator.a * yd) / actuator.b\n", "    req = (dyd + actuator.a * yd) / actuator.b\n",
      "required material strain (dy/dt - a y)/b with +a",
      "tests/test_feasibility_oracles.py", "tests/test_feasibility.py"),
    # ---------------------------------------------------------------- sliding mode, PI, observer
    M("smc.supertwist-alpha-linear", "controllers/sliding_mode.py",
      "alpha=1.5 * math.sqrt(lip), beta=1.1 * lip,", "alpha=1.5 * lip, beta=1.1 * lip,",
      "Levant's alpha = 1.5 sqrt(L) written as 1.5 L",
      "tests/test_controllers_oracles.py", "tests/test_sliding_mode.py"),
    M("smc.emax-fixed-point-strict", "controllers/sliding_mode.py",
      "        if measured <= e:\n", "        if measured < e:\n",
      "e_max iteration not accepting a measured bound equal to the assumed one (one side)",
      "tests/test_controllers_oracles.py", "tests/test_sliding_mode.py"),
    M("smc.ueq-info-sign", "controllers/sliding_mode.py",
      "        u_eq = (dyd - self.actuator.a * y - self.lam * (y - yd)) / self.actuator.b\n",
      "        u_eq = (dyd - self.actuator.a * y + self.lam * (y - yd)) / self.actuator.b\n",
      "reported equivalent control with +lambda y2",
      "tests/test_controllers_oracles.py", "tests/test_sliding_mode.py"),
    M("pi.integral-uses-kp", "controllers/pi.py",
      "            integral += dt * (self.ki * e_prev + excess / self.tracking_time)\n",
      "            integral += dt * (self.kp * e_prev + excess / self.tracking_time)\n",
      "integral term accumulated with kp instead of ki (swapped gains)",
      "tests/test_controllers_oracles.py", "tests/test_bender.py"),
    M("pi.tracking-time-inverted", "controllers/pi.py",
      "            (self.kp / self.ki if self.ki > 0 and self.kp > 0 else 1.0)\n",
      "            (self.ki / self.kp if self.ki > 0 and self.kp > 0 else 1.0)\n",
      "default anti-windup tracking time T_t = ki/kp instead of T_i = kp/ki",
      "tests/test_controllers_oracles.py", "tests/test_bender.py"),
    M("pi.tune-ti-max", "controllers/pi.py",
      "    ti = min(tau, 4 * (tc + d))\n", "    ti = max(tau, 4 * (tc + d))\n",
      "SIMC integral time min(tau, 4 (tc + theta)) with max",
      "tests/test_controllers_oracles.py", "tests/test_bender.py"),
    M("pi.refine-improvement-sign", "controllers/pi.py",
      "        if chatter > max_chatter or rms > (1.0 - improvement) * best_rms:\n",
      "        if chatter > max_chatter or rms > (1.0 + improvement) * best_rms:\n",
      "gain refinement accepting a 10% worse rms as an improvement",
      "tests/test_controllers_oracles.py", "tests/test_bender.py"),
    M("observer.limit-drops-h", "controllers/observer.py",
      "    return (2.0 + hb.h * bender.dt) / (bender.dt * g) if g > 0 else float(\"inf\")\n",
      "    return 2.0 / (bender.dt * g) if g > 0 else float(\"inf\")\n",
      "explicit-correction stability limit without the implicit h dt term",
      "tests/test_controllers_oracles.py", "tests/test_bender.py"),
    M("bender_smc.gain-denominator-sign", "controllers/bender_sliding_mode.py",
      "        k = (self.eta + dh * abs(tt) + dbig * abs(f) + dg * abs(v_eq)) / (1.0 - dg / hb.gamma)\n",
      "        k = (self.eta + dh * abs(tt) + dbig * abs(f) + dg * abs(v_eq)) / (1.0 + dg / hb.gamma)\n",
      "switching gain divided by 1 + Dgamma/gamma instead of 1 - Dgamma/gamma (4.8 violated)",
      "tests/test_controllers_oracles.py", "tests/test_bender.py"),
    M("bender_smc.veq-observer-sign", "controllers/bender_sliding_mode.py",
      "        v_eq = (dtd + hb.h * tt - hb.H * f - obs.gain * th - self.lam * y2) / hb.gamma\n",
      "        v_eq = (dtd + hb.h * tt - hb.H * f + obs.gain * th - self.lam * y2) / hb.gamma\n",
      "observer correction L (theta - theta_o) entering the equivalent control with + sign",
      "tests/test_controllers_oracles.py", "tests/test_bender.py"),
    M("bender_smc.gain-signed-rate", "controllers/bender_sliding_mode.py",
      "        k = (self.eta + dh * abs(tt) + dbig * abs(f) + dg * abs(v_eq))",
      "        k = (self.eta + dh * abs(tt) + dbig * f + dg * abs(v_eq))",
      "bound on the latent-heat term with F instead of |F| (negative while cooling)",
      "tests/test_controllers_oracles.py", "tests/test_bender.py"),
    # ---------------------------------------------------------------- compiled closed loop
    M("closedloop.first-step-dt", "_kernels/closedloop.py",
      "    dt = t - cs[2] if cs[3] > 0.0 else 0.0\n", "    dt = t - cs[2]\n",
      "first integral step from t = 0 instead of zero (invisible when the record starts at t = 0)",
      "tests/test_loop_oracles.py", "tests/test_controllers_oracles.py",
      "tests/test_sliding_mode.py"),
    M("closedloop.supertwist-beta-alpha", "_kernels/closedloop.py",
      "        v = v - dt * p[P_BETA] * sg\n", "        v = v - dt * p[P_ALPHA] * sg\n",
      "super-twisting integral term with alpha instead of beta (swapped gains)",
      "tests/test_loop_oracles.py", "tests/test_controllers_oracles.py",
      "tests/test_sliding_mode.py"),
    M("closedloop.supertwist-no-sqrt", "_kernels/closedloop.py",
      "        w = -p[P_ALPHA] * math.sqrt(abs(s)) * sg + v\n", "        w = -p[P_ALPHA] * abs(s) * sg + v\n",
      "super-twisting proportional term |s| instead of |s|^(1/2)",
      "tests/test_loop_oracles.py", "tests/test_controllers_oracles.py",
      "tests/test_sliding_mode.py"),
    M("closedloop.ueq-uses-reference", "_kernels/closedloop.py",
      "    return (dyd - a * y - lam * y2) / b + w / b, s\n",
      "    return (dyd - a * yd - lam * y2) / b + w / b, s\n",
      "equivalent control cancelling a y_d instead of the measured a y",
      "tests/test_loop_oracles.py", "tests/test_controllers_oracles.py",
      "tests/test_sliding_mode.py"),
    M("closedloop.delay-off-by-one", "_kernels/closedloop.py",
      "                    meas = out_y[k + 1 - delay] + nz if k + 1 - delay >= 0 else out_y[0] + nz\n",
      "                    meas = out_y[k - delay] + nz if k - delay >= 0 else out_y[0] + nz\n",
      "implicit coupling with delay d reads y_{k-d} instead of y_{k+1-d}",
      "tests/test_loop_oracles.py", "tests/test_loop.py"),
    M("closedloop.noise-sign", "_kernels/closedloop.py",
      "                    meas = yj + nz\n", "                    meas = yj - nz\n",
      "measurement noise subtracted in the implicit loop (zero-mean noise hides it statistically)",
      "tests/test_loop_oracles.py", "tests/test_loop.py"),
    M("closedloop.implicit-derivative-lag", "_kernels/closedloop.py",
      "                dydc = dyd[k + 1]\n", "                dydc = dyd[k]\n",
      "implicit coupling using dy_d/dt at t_k with y_d at t_{k+1}",
      "tests/test_loop_oracles.py", "tests/test_loop.py"),
    M("closedloop.update-window", "_kernels/closedloop.py",
      "        if k % every == 0:\n            flags |= F_UPDATE\n",
      "        if (k + 1) % every == 0:\n            flags |= F_UPDATE\n",
      "control updates one sample late in each period (identical when every = 1)",
      "tests/test_loop_oracles.py", "tests/test_loop.py"),
    # ---------------------------------------------------------------- loop.py
    M("loop.control-period-truncated", "loop.py",
      "        control_every = int(round(ratio))\n", "        control_every = int(ratio)\n",
      "control period / step truncated: 1e-3 / 1e-4 = 9.999999999999998 -> 9",
      "tests/test_loop_oracles.py", "tests/test_loop.py"),
    M("loop.surface-left-rectangle", "loop.py",
      "        y1 = np.concatenate([[0.0], np.cumsum(np.diff(self.timepts) * y2[1:])])\n",
      "        y1 = np.concatenate([[0.0], np.cumsum(np.diff(self.timepts) * y2[:-1])])\n",
      "trajectory surface integral with the left instead of the right rectangle rule",
      "tests/test_loop_oracles.py", "tests/test_loop.py"),
    M("loop.inverse-error-misses-log-std", "loop.py",
      "    dens = dataclasses.replace(d, coercive_mean=float(fc), "
      "coercive_log_std=(1 + err) * d.coercive_log_std,\n",
      "    dens = dataclasses.replace(d, coercive_mean=float(fc), coercive_log_std=d.coercive_log_std,\n",
      "the inverse model's parameter error not applied to the coercive log-std",
      "tests/test_loop_oracles.py", "tests/test_loop.py"),
    # ---------------------------------------------------------------- adaptive (Python side)
    M("adaptive.filter-gain-no-pole", "controllers/adaptive.py",
      "        f_gain = float(-np.expm1(-lam * h) / lam)\n", "        f_gain = float(-np.expm1(-lam * h))\n",
      "ZOH gain of the regressor filter (1 - e^{-lam h})/lam without 1/lam",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    M("adaptive.gram-filter-lag", "controllers/adaptive.py",
      "            v[:, n] = decay * v[:, n - 1] + (1 - decay) / lam * s[:, n - 1]\n",
      "            v[:, n] = decay * v[:, n - 1] + (1 - decay) / lam * s[:, n]\n",
      "filtered regressor in regressor_gram fed with W_n instead of the held W_{n-1}",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    M("adaptive.sine-acceleration", "controllers/adaptive.py",
      "            out[2] -= a * w * w * np.sin(ph)\n", "            out[2] -= a * w * np.sin(ph)\n",
      "reference acceleration with w instead of w^2 (invisible at w = 1)",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    M("adaptive.tracking-error-gain", "controllers/adaptive.py",
      "        c1 = self.controller.tracking_gains[0]\n        z1 = self.outputs[0] - self.reference[0]\n",
      "        c1 = self.controller.tracking_gains[1]\n        z1 = self.outputs[0] - self.reference[0]\n",
      "z2 = y2 - yd' + c1 z1 built with c2 (equal default gains hide it)",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    M("adaptive.lyapunov-gamma", "controllers/adaptive.py",
      "        return 0.5 * (z**2).sum(axis=0) + 0.5 / self.controller.adaptation_gain",
      "        return 0.5 * (z**2).sum(axis=0) + 0.5 * self.controller.adaptation_gain",
      "Lyapunov function with gamma instead of 1/gamma on the weight error",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    M("adaptive.rate-bound-gamma", "controllers/adaptive.py",
      "            rate = rate - c.prediction_gain / c.adaptation_gain * self.prediction_errors**2\n",
      "            rate = rate - c.prediction_gain * self.prediction_errors**2\n",
      "composite Lyapunov rate bound without the 1/gamma",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    M("adaptive.basis-weights-order", "controllers/adaptive.py",
      "        return np.outer(c, a).ravel()  # row m, column i -> k = i + n_alpha m\n",
      "        return np.outer(a, c).ravel()  # row m, column i -> k = i + n_alpha m\n",
      "basis weight vector flattened in the transposed order (same size when n_alpha = n_beta)",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    M("adaptive.lognormal-jacobian", "controllers/adaptive.py",
      "        out[:, pos] = np.exp(-0.5 * (lx / s) ** 2) / (s * x[pos] * np.sqrt(2.0 * np.pi))\n",
      "        out[:, pos] = np.exp(-0.5 * (lx / s) ** 2) / (s * np.sqrt(2.0 * np.pi))\n",
      "log-normal coercive basis density without the 1/F_c Jacobian",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    # ---------------------------------------------------------------- adaptive kernel (5.5)-(5.13)
    M("adaptive_k.alpha-dot-gain", "_kernels/adaptive.py",
      "        alpha1_dot = -c1 * (y2 - yd1[n])\n", "        alpha1_dot = -c2 * (y2 - yd1[n])\n",
      "derivative of the virtual control with c2 instead of c1",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    M("adaptive_k.k1-gain", "_kernels/adaptive.py",
      "- c2 * z2 - z1 + alpha1_dot + b * pr  # (5.5)", "- c1 * z2 - z1 + alpha1_dot + b * pr  # (5.5)",
      "control law (5.5) damping z2 with c1 instead of c2",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    M("adaptive_k.update-z1", "_kernels/adaptive.py",
      "            xi[k] += h * gamma * reg[k] * z2\n", "            xi[k] += h * gamma * reg[k] * z1\n",
      "adaptation law (5.7) driven by z1 instead of z2",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    M("adaptive_k.prediction-error-sign", "_kernels/adaptive.py",
      "        e = vxi - (y2 - s[kf])  # (5.11)\n", "        e = vxi - (y2 + s[kf])  # (5.11)\n",
      "prediction error (5.11) with + on the filtered known signal",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    M("adaptive_k.remanence-sign", "_kernels/adaptive.py",
      "        f0 = u / cgain - b * pr\n", "        f0 = u / cgain + b * pr\n",
      "known force u eta/b... with + b P_R (the remanence offset of the stage)",
      "tests/test_adaptive_oracles.py", "tests/test_adaptive.py"),
    # ---------------------------------------------------------------- calibration statistics
    M("lsq.z95-one-sided", "calibrate/lsq.py",
      "Z95 = 1.959963984540054  # standard normal 97.5% quantile\n",
      "Z95 = 1.6448536269514722  # standard normal 97.5% quantile\n",
      "95% interval with the 95% (one-sided) quantile: a 90% interval",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("lsq.sigma-no-dof", "calibrate/lsq.py",
      "        dof = max(rk.size - p * rk.size / n, 1.0)\n", "        dof = max(rk.size, 1.0)\n",
      "noise sigma^2 = RSS/n instead of RSS/(n - p)",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("diag.rhat-within-weight", "calibrate/diagnostics.py",
      "    var = (n - 1) / n * w + b / n\n", "    var = w + b / n\n",
      "split-Rhat pooled variance without the (n-1)/n weight on W",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("diag.rhat-between-ddof", "calibrate/diagnostics.py",
      "    b = n * s.mean(axis=1).var(ddof=1)\n", "    b = n * s.mean(axis=1).var(ddof=0)\n",
      "between-chain variance B without the m - 1 correction",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("diag.iat-no-minus-one", "calibrate/diagnostics.py",
      "    taus = 2.0 * np.cumsum(rho) - 1.0\n", "    taus = 2.0 * np.cumsum(rho)\n",
      "integrated autocorrelation time 1 + 2 sum rho_k counted with rho_0 twice",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("diag.summary-std-ddof", "calibrate/diagnostics.py",
      "            \"std\": float(flat.std(ddof=1)),\n", "            \"std\": float(flat.std()),\n",
      "posterior standard deviation without the n - 1 correction",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("diag.summary-quantiles", "calibrate/diagnostics.py",
      "    q = (0.5 * (1 - level), 0.5 * (1 + level))\n", "    q = (1 - level, level)\n",
      "central interval from the (1-level, level) quantiles: a 90% interval for level 0.95",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("predict.band-quantiles", "calibrate/predict.py",
      "    q = (0.5 * (1 - level), 0.5 * (1 + level))\n", "    q = (1 - level, level)\n",
      "prediction band from the (1-level, level) quantiles",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("predict.draws-with-replacement", "calibrate/predict.py",
      "    idx = np.sort(rng.choice(s.shape[0], size=n, replace=False))\n",
      "    idx = np.sort(rng.choice(s.shape[0], size=n, replace=True))\n",
      "posterior draws with replacement (duplicated draws narrow the band)",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    # ---------------------------------------------------------------- DRAM
    M("dram.second-stage-q-sign", "calibrate/sampler.py",
      "                    log_q = -0.5 * (r1 @ r1 - r0 @ r0)\n",
      "                    log_q = -0.5 * (r0 @ r0 - r1 @ r1)\n",
      "second-stage proposal ratio q1(y2->y1)/q1(x->y1) inverted",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("dram.second-stage-no-alpha12", "calibrate/sampler.py",
      "                    num = p2 + log_q + math.log1p(-a12)\n", "                    num = p2 + log_q\n",
      "second-stage acceptance without the 1 - alpha1(y2 -> y1) factor",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("dram.alpha12-direction", "calibrate/sampler.py",
      "                a12 = 0.0 if v1 is None else math.exp(min(0.0, p1 - p2))  # alpha1(y2 -> y1)\n",
      "                a12 = 0.0 if v1 is None else math.exp(min(0.0, p2 - p1))  # alpha1(y2 -> y1)\n",
      "alpha1(y2 -> y1) evaluated as alpha1(y1 -> y2)",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("dram.sigma-prior-rate", "calibrate/sampler.py",
      "            rate = 0.5 * (prior_n0 * s2_prior + ss)\n", "            rate = 0.5 * (prior_n0 + ss)\n",
      "inverse-gamma rate n0 + SS instead of n0 s0^2 + SS (equal when n0 = 0, the default)",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    M("dram.logpost-half", "calibrate/sampler.py",
      "            return -0.5 * float(np.sum(v / s2)) + lpr\n",
      "            return -float(np.sum(v / s2)) + lpr\n",
      "Gaussian log-likelihood -SS/sigma^2 without the 1/2 (posterior too narrow by sqrt 2)",
      "tests/test_calibrate_oracles.py", "tests/test_calibrate.py"),
    # ---------------------------------------------------------------- uq
    M("mc.quantile-one-sided", "uq/montecarlo.py",
      "    z = norm.ppf(0.5 + 0.5 * confidence)\n", "    z = norm.ppf(confidence)\n",
      "half-width from the one-sided quantile (a 90% interval for 95%)",
      "tests/test_uq_oracles.py", "tests/test_uq.py"),
    M("mc.variance-ddof", "uq/montecarlo.py",
      "    var = x.var(axis=0, ddof=1)\n", "    var = x.var(axis=0)\n",
      "sample variance without Bessel's correction",
      "tests/test_uq_oracles.py", "tests/test_uq.py"),
    M("mc.variance-se-correction", "uq/montecarlo.py",
      "    var_se = np.sqrt(np.maximum(m4 - var**2 * (n - 3) / (n - 1), 0.0) / n)\n",
      "    var_se = np.sqrt(np.maximum(m4 - var**2, 0.0) / n)\n",
      "standard error of the variance without the (n-3)/(n-1) factor",
      "tests/test_uq_oracles.py", "tests/test_uq.py"),
    M("mc.mean-halfwidth-n1", "uq/montecarlo.py",
      "    return mean, var, z * np.sqrt(var / n), z * var_se\n",
      "    return mean, var, z * np.sqrt(var / (n - 1)), z * var_se\n",
      "standard error of the mean s/sqrt(n - 1)",
      "tests/test_uq_oracles.py", "tests/test_uq.py"),
    M("smolyak.coefficient-sign", "uq/quadrature.py",
      "        coef = (-1) ** (q - s) * math.comb(d - 1, q - s)\n",
      "        coef = math.comb(d - 1, q - s)\n",
      "Smolyak combination coefficient without (-1)^(q - |i|)",
      "tests/test_uq_oracles.py", "tests/test_uq.py"),
    M("smolyak.level-window", "uq/quadrature.py",
      "        if not (q - d + 1 <= s <= q):\n", "        if not (q - d + 1 < s <= q):\n",
      "Smolyak index window missing its lowest layer |i| = q - d + 1",
      "tests/test_uq_oracles.py", "tests/test_uq.py"),
    M("genz_keister.node-scale", "uq/quadrature.py",
      "    nodes = np.concatenate([-x[:0:-1], x]) * math.sqrt(2.0)\n",
      "    nodes = np.concatenate([-x[:0:-1], x])\n",
      "Genz-Keister nodes for exp(-x^2) not rescaled to the standard normal",
      "tests/test_uq_oracles.py", "tests/test_uq.py"),
    M("uniform.std-sqrt3", "uq/distributions.py",
      "        return (self.upper - self.lower) / math.sqrt(12.0)\n",
      "        return (self.upper - self.lower) / math.sqrt(3.0)\n",
      "uniform standard deviation (b - a)/sqrt(3): the half-width's, not the width's",
      "tests/test_uq_oracles.py", "tests/test_uq.py"),
    M("uniform.from-standard-width", "uq/distributions.py",
      "        return self.mean + 0.5 * (self.upper - self.lower) * np.asarray(z, dtype=float)\n",
      "        return self.mean + (self.upper - self.lower) * np.asarray(z, dtype=float)\n",
      "standard variable on [-1, 1] mapped with the full width",
      "tests/test_uq_oracles.py", "tests/test_uq.py"),
    M("pce.sobol-first-includes-interactions", "uq/pce.py",
      "            self._partial(lambda a, i=i: a[i] > 0 and a.sum() == a[i]) "
      "for i in range(self.indices.shape[1])\n",
      "            self._partial(lambda a, i=i: a[i] > 0) for i in range(self.indices.shape[1])\n",
      "first-order Sobol index counting interaction terms (= total index; equal for additive models)",
      "tests/test_uq_oracles.py", "tests/test_uq.py"),
    # ---------------------------------------------------------------- classical
    M("pi.inverse-weights", "classical/pi.py",
      "        w_inv = -self.play_weights / (cum[1:] * cum[:-1])\n",
      "        w_inv = -self.play_weights / cum[1:] ** 2\n",
      "inverse PI weights -w_j/(W_j W_{j-1}) with W_j^2",
      "tests/test_classical_oracles.py", "tests/test_classical.py"),
    M("pi.inverse-offset", "classical/pi.py",
      "            offset=-self.offset / cum[-1],\n",
      "            offset=-self.offset / self.linear_weight,\n",
      "inverse offset -c/p0 instead of -c/W_n (zero offset hides it)",
      "tests/test_classical_oracles.py", "tests/test_classical.py"),
    M("pi.inverse-state-slope", "classical/pi.py",
      "            zi[j - 1] = w_all[: j + 1].sum() * z_all[j] + np.dot(w_all[j + 1 :], z_all[j + 1 :])\n",
      "            zi[j - 1] = w_all[:j].sum() * z_all[j] + np.dot(w_all[j + 1 :], z_all[j + 1 :])\n",
      "inverse operator's play states with W_{j-1} instead of W_j",
      "tests/test_classical_oracles.py", "tests/test_classical.py"),
    M("pi.envelope-invert-order", "classical/pi.py",
      "        return self.center + np.arctanh((np.asarray(g, dtype=float) - self.offset) "
      "/ self.scale) / self.rate\n",
      "        return self.center + np.arctanh((np.asarray(g, dtype=float) - self.offset) "
      "/ self.scale / self.rate)\n",
      "envelope inverse dividing by the rate inside arctanh",
      "tests/test_classical_oracles.py", "tests/test_classical.py"),
    M("pi.envelope-gap-bound", "classical/pi.py",
      "            if gap.max() > 2 * self.thresholds[0]:\n",
      "            if gap.max() > self.thresholds[0]:\n",
      "generalised play rejected for gamma_l - gamma_u in (r_1, 2 r_1], which is a valid play",
      "tests/test_classical_oracles.py", "tests/test_classical.py"),
    # ---------------------------------------------------------------- io
    M("io.temp-outside-target", "io.py",
      "    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f\".{name}.\", suffix=f\".part{suffix}\")\n",
      "    fd, tmp = tempfile.mkstemp(prefix=f\".{name}.\", suffix=f\".part{suffix}\")\n",
      "temporary file in the system temp folder: the rename fails across file systems",
      "tests/test_io_oracles.py", "tests/test_io.py"),
    M("io.temp-private-mode", "io.py",
      "        os.fchmod(fd, 0o666 & ~_umask())\n", "        os.fchmod(fd, 0o600)\n",
      "outputs left with mkstemp's private mode 0600 instead of 0666 minus the umask",
      "tests/test_io_oracles.py", "tests/test_io.py"),
    # ---------------------------------------------------------------- bender
    M("bender.latent-heat-sign", "bender.py",
      "            + self.H * martensite_change\n        ) / (1.0 + self.h * dt)\n",
      "            - self.H * martensite_change\n        ) / (1.0 + self.h * dt)\n",
      "latent heat of the heat balance with the wrong sign",
      "tests/test_bender_oracles.py", "tests/test_bender.py"),
    M("bender.heat-record-scale", "bender.py",
      "    x = c * (data.dt * (h * data.T_inf + gamma * data.current**2) + big_h * dm)\n",
      "    x = data.dt * (h * data.T_inf + gamma * data.current**2) + c * big_h * dm\n",
      "heat-balance recursion of the estimator missing 1/(1 + h dt) on the source",
      "tests/test_bender_oracles.py", "tests/test_bender.py"),
    M("bender.current-for-temperature-h", "bender.py",
      "        return math.sqrt(self.h * (t - self.T_inf) / self.gamma)\n",
      "        return math.sqrt((t - self.T_inf) / self.gamma)\n",
      "steady-state current without h",
      "tests/test_bender_oracles.py", "tests/test_bender.py"),
    M("bender.record-noise-swapped", "bender.py",
      "            r.temperature + st.temperature_noise_std * rng.standard_normal(n),\n",
      "            r.temperature + st.angle_noise_std * rng.standard_normal(n),\n",
      "thermocouple noise drawn with the angle sensor's standard deviation",
      "tests/test_bender_oracles.py", "tests/test_bender.py"),
    M("bender.laplace-dof", "calibrate/thermal.py",
      "    s2 = float(r @ r) / (r.size - n_par)\n", "    s2 = float(r @ r) / r.size\n",
      "heat-balance noise variance without the 3 degrees of freedom of q",
      "tests/test_bender_oracles.py", "tests/test_bender.py"),
    M("bender.ar1-inflation-inverted", "calibrate/thermal.py",
      "        inflation = (1.0 + rho_plus) / (1.0 - rho_plus)\n",
      "        inflation = (1.0 - rho_plus) / (1.0 + rho_plus)\n",
      "AR(1) variance inflation inverted (intervals narrowed by correlated residuals)",
      "tests/test_bender_oracles.py", "tests/test_bender.py"),
    M("bender.laplace-quantile", "bender.py",
      "        z = norm.ppf(0.975)\n", "        z = norm.ppf(0.95)\n",
      "Laplace 95% interval with the 95% quantile",
      "tests/test_bender_oracles.py", "tests/test_bender.py"),
    # ---------------------------------------------------------------- issue 22, round 2: written
    # from the source before the tests that target them (optimal tracking, posterior sampling
    # and prediction, Preisach identification, the bender's thermal data and tracking
    # figures, SMA reorientation)
    M("opt.norm-counts-t0", "controllers/optimal.py",
      "        wt[0] = 0.0\n        wt[-1] += self.final_weight\n", "        wt[-1] += self.final_weight\n",
      "tracking norm (6.14) counts the error at t = 0 (fixed by y(0), not by the control)",
      ORC, "tests/test_optimal.py"),
    M("opt.final-weight-overwrites", "controllers/optimal.py",
      "        wt[-1] += self.final_weight\n", "        wt[-1] = self.final_weight\n",
      "final-position weight replaces the last sample's tracking weight instead of adding to it",
      ORC, "tests/test_optimal.py"),
    M("opt.avg-unweighted", "controllers/optimal.py",
      "        avg = w @ err\n", "        avg = err.mean(axis=0)\n",
      "(6.20) mean error as a plain average over collocation nodes (equal only for 2-point rules)",
      ORC, "tests/test_optimal.py"),
    M("opt.var-c1-dropped", "controllers/optimal.py",
      "            value = self.c1 * na + self.c2 * nv\n", "            value = na + self.c2 * nv\n",
      "J_var (6.23) without c1 (invisible at the seed's c1 = 1)",
      ORC, "tests/test_optimal.py"),
    M("opt.std-norm-of-variance", "controllers/optimal.py",
      "            ns, gs = self._norm(sd)\n", "            ns, gs = self._norm(var)\n",
      "J_std takes the norm of the variance instead of the standard deviation",
      ORC, "tests/test_optimal.py"),
    M("opt.effort-counts-t0", "controllers/optimal.py",
      "            eff = math.sqrt(dt * float(np.dot(us[1:], us[1:])))\n",
      "            eff = math.sqrt(dt * float(np.dot(us, us)))\n",
      "control effort includes the field at t = 0 (the gradient does not)",
      ORC, "tests/test_optimal.py"),
    M("opt.effort-grad-unscaled", "controllers/optimal.py",
      "effort_grad[1:] = self.effort_weight * dt * us[1:] / eff / FIELD_SCALE",
      "effort_grad[1:] = self.effort_weight * dt * us[1:] / eff",
      "effort gradient in 1/(MV/m) instead of 1/(V/m)",
      ORC, "tests/test_optimal.py"),
    M("opt.solver-gradient-unscaled", "controllers/optimal.py",
      "        return r.value / scale, r.gradient * (FIELD_SCALE / scale)\n",
      "        return r.value / scale, r.gradient / scale\n",
      "the solver works in MV/m but gets the gradient per V/m (1e6 too small: stops early)",
      ORC, "tests/test_optimal.py"),
    M("opt.rate-bound-one-sided", "controllers/optimal.py",
      "        constraints = (LinearConstraint(D, -rb, rb),)\n",
      "        constraints = (LinearConstraint(D, -np.inf, rb),)\n",
      "rate bound only on rising fields",
      ORC, "tests/test_optimal.py"),
    M("opt.rate-matrix-per-step", "controllers/optimal.py",
      "        step = self.horizon / self.n_pieces\n", "        step = self.dt\n",
      "field rate between pieces divided by the simulation step instead of the piece length",
      ORC, "tests/test_optimal.py"),
    M("opt.bounds-unscaled", "controllers/optimal.py",
      "bounds=[(lo / FIELD_SCALE, hi / FIELD_SCALE)] * ctrl.n_params,",
      "bounds=[(lo, hi)] * ctrl.n_params,",
      "field bounds given to the solver in V/m while its variables are MV/m (bounds never active)",
      ORC, "tests/test_optimal.py"),
    M("opt.constant-piece-shift", "controllers/optimal.py",
      "            piece = np.clip((idx - 1) // s, 0, n - 1)\n",
      "            piece = np.clip(idx // s, 0, n - 1)\n",
      "piecewise-constant field on [t_k, t_{k+1}) instead of (t_k, t_{k+1}] (implicit Euler uses u_n)",
      ORC, "tests/test_optimal.py"),
    M("post.known-sigma-ignored", "calibrate/dram.py",
      "        if known is not None:\n            r = r / known\n", "",
      "posterior with known measurement sigma: residuals not whitened (sigma^2 = 1 assumed)",
      POST, "tests/test_calibrate_bayes.py"),
    M("post.proposal-scale-not-squared", "calibrate/dram.py",
      "            cov * 2.38**2 / d,\n", "            cov * 2.38 / d,\n",
      "proposal covariance scaled by 2.38/d instead of 2.38^2/d",
      POST, "tests/test_calibrate_bayes.py"),
    M("post.ar1-whitening-no-sqrt", "calibrate/dram.py",
      "(r[1:] - rr[1:] * r[:-1]) / np.sqrt(1.0 - rr[1:] ** 2)",
      "(r[1:] - rr[1:] * r[:-1]) / (1.0 - rr[1:] ** 2)",
      "AR(1) innovations divided by 1 - rho^2 instead of its square root",
      POST, "tests/test_calibrate_bayes.py"),
    M("predict.noise-sd-of-mean-variance", "calibrate/predict.py",
      "        sd = np.sqrt(posterior.sigma2.reshape(-1, len(posterior.groups))).mean(axis=0)\n",
      "        sd = np.sqrt(posterior.sigma2.reshape(-1, len(posterior.groups)).mean(axis=0))\n",
      "prediction noise sqrt(E sigma^2) instead of the documented posterior-mean sd E sigma",
      POST, "tests/test_calibrate_bayes.py"),
    M("predict.samples-physical-as-z", "calibrate/predict.py",
      "    zs = posterior.flat_z\n", "    zs = posterior.flat\n",
      "physical posterior samples used as scaled variables",
      POST, "tests/test_calibrate_bayes.py"),
    M("preisach.thresholds-on-nodes", "classical/preisach.py",
      "        self._thr = np.ascontiguousarray(lo + (np.arange(self.n_cells) + 0.5) * self.cell_width)\n",
      "        self._thr = np.ascontiguousarray(lo + (np.arange(self.n_cells) + 1.0) * self.cell_width)\n",
      "relay thresholds on the cells' upper nodes instead of their centres",
      PRE, "tests/test_classical.py"),
    M("identify.free-part-sign", "classical/identify.py",
      "    coef[free] -= x[a.shape[1] :]\n", "    coef[free] += x[a.shape[1] :]\n",
      "free coefficient (offset) rebuilt as positive part + negative part",
      PRE, "tests/test_classical.py"),
    M("identify.penalty-no-sample-count", "classical/identify.py",
      "gam.shape[0]))]) * np.sqrt(lam * t)\n",
      "gam.shape[0]))]) * np.sqrt(lam)\n",
      "smoothness penalty against the sum (not the mean) of squared residuals",
      PRE, "tests/test_classical.py"),
    M("identify.penalty-not-rescaled", "classical/identify.py",
      "        a = np.vstack([a, penalty / norms])\n", "        a = np.vstack([a, penalty])\n",
      "penalty rows not divided by the column norms (penalises the scaled coefficients)",
      PRE, "tests/test_classical.py"),
    M("identify.difference-one-direction", "classical/identify.py",
      "        for a, b in ((i + 1, j), (i, j + 1)):\n", "        for a, b in ((i + 1, j),):\n",
      "smoothness differences only along alpha, not along beta",
      PRE, "tests/test_classical.py"),
    M("identify.forc-penalty-record-length", "classical/identify.py",
      "* np.sqrt(lam * t)", "* np.sqrt(lam * u.size)",
      "penalty scaled by the record length instead of the fitted samples (FORC curves, skip)",
      PRE, "tests/test_classical.py"),
    M("identify.rms-includes-skipped", "classical/identify.py",
      "    return _classical_fit(model, pred[skip:], y[skip:], res)\n",
      "    return _classical_fit(model, pred, y, res)\n",
      "reported rms (and height, sample count) include the skipped leading samples",
      PRE, "tests/test_classical.py"),
    M("thermal.pad-order", "bender.py",
      'np.pad(t, (w // 2, w - 1 - w // 2), mode="edge")', 'np.pad(t, (w - 1 - w // 2, w // 2), mode="edge")',
      "moving-average window shifted by one sample for an even width",
      THD, "tests/test_bender.py"),
    M("thermal.pad-reflect", "bender.py",
      'np.pad(t, (w // 2, w - 1 - w // 2), mode="edge")',
      'np.pad(t, (w // 2, w - 1 - w // 2), mode="reflect")',
      "ends of the smoothed temperature padded by reflection, not the end value",
      THD, "tests/test_bender.py"),
    M("thermal.initial-state-raw", "bender.py",
      "    s = bender.initial_state(temperature=float(temps[0]))\n",
      "    s = bender.initial_state()\n",
      "SMA start state at T_inf instead of the first (smoothed) temperature (re-pointed after "
      "sma's replay helper, 2026-12-18)",
      THD, "tests/test_bender.py",
      equivalent="SmaBender.initial_state(temperature) only stores T in the BenderState; the phase "
                 "state is the named one ('martensite_plus') whatever T, and step_temperature "
                 "prescribes the next T and reads only the stress and the HEM state, so every dm "
                 "is the same (found when writing the test, after the mutant)"),
    M("thermal.record-dt-ignored", "bender.py",
      "    b = nominal if abs(nominal.dt - dt) < 1e-12 else nominal.with_dt(dt)\n", "    b = nominal\n",
      "phase changes computed on the nominal bender's step, not the record's",
      THD, "tests/test_bender.py"),
    M("metrics.rms-is-std", "bender.py",
      "        float(np.sqrt(np.mean(e * e))),\n", "        float(np.std(e)),\n",
      "rms tracking error without the mean error (a constant offset disappears)",
      TRM, "tests/test_bender.py"),
    M("metrics.max-one-sided", "bender.py",
      "        float(np.max(np.abs(e))),\n", "        float(np.max(e)),\n",
      "max error only above the reference",
      TRM, "tests/test_bender.py"),
    M("metrics.jump-index", "bender.py",
      "    jumps = np.flatnonzero(np.abs(np.diff(r)) > 1.0) + 1\n",
      "    jumps = np.flatnonzero(np.abs(np.diff(r)) > 1.0)\n",
      "reference edges located one sample early (the old level)",
      TRM, "tests/test_bender.py"),
    M("metrics.segment-to-end", "bender.py",
      "        end = jumps[i + 1] if i + 1 < jumps.size else t.size\n", "        end = t.size\n",
      "overshoot searched to the end of the run instead of to the next edge",
      TRM, "tests/test_bender.py"),
    M("metrics.bound-one-sided", "bender.py",
      "np.mean(np.abs(d[ok]) > b[ok])", "np.mean(d[ok] > b[ok])",
      "bound exceedance counted only for a positive uncertain term",
      TRM, "tests/test_bender.py"),
    M("metrics.bound-counts-idle-samples", "bender.py",
      "np.mean(np.abs(d[ok]) > b[ok])", "np.sum(np.abs(d[ok]) > b[ok]) / d.size",
      "bound exceedance per sample of the run instead of per controller sample",
      TRM, "tests/test_bender.py"),
    M("metrics.window-strict", "bender.py",
      "    m = t >= t_start\n", "    m = t > t_start\n",
      "error window leaves out the sample at t_start",
      TRM, "tests/test_bender.py"),
    M("sma.reo-force-kappa", "_kernels/sma.py",
      "    f_pm = -(1.0 + kappa) * eps_t * s_e\n", "    f_pm = -2.0 * eps_t * s_e\n",
      "M+ -> M- driving force without the asymmetry (right at kappa = 1 only)",
      REO, "tests/test_sma.py"),
    M("sma.reo-critical-no-kappa", "_kernels/sma.py",
      "    fc_r = (1.0 + kappa) * reo_ratio * fc\n", "    fc_r = 2.0 * reo_ratio * fc\n",
      "reorientation critical force without the asymmetry (right at kappa = 1 only)",
      REO, "tests/test_sma.py"),
    M("sma.reo-direction", "_kernels/sma.py",
      "        switch_rate(law, f_pm, fc_r, inv_tau, gamma),\n"
      "        switch_rate(law, -f_pm, fc_r, inv_tau, gamma),\n",
      "        switch_rate(law, -f_pm, fc_r, inv_tau, gamma),\n"
      "        switch_rate(law, f_pm, fc_r, inv_tau, gamma),\n",
      "p_{+-} and p_{-+} swapped (reorientation against the stress)",
      REO, "tests/test_sma.py"),
    M("sma.gamma-at-t0", "_kernels/sma.py",
      "    gamma = volume / (BOLTZMANN * temp)\n", "    gamma = volume / (BOLTZMANN * t0)\n",
      "activation gamma = V/(k_B T) at the reference temperature instead of the current one",
      REO, "tests/test_sma.py"),
    M("sma.detwin-one-way", "_kernels/sma.py",
      "    a33 = 1.0 + h * (p_ta + p_pm + p_mp + p_at)\n", "    a33 = 1.0 + h * (p_ta + p_mp + p_at)\n",
      "twinned martensite leaves only towards M+ in its own row",
      REO, "tests/test_sma.py"),
    M("sma.nucleation-kappa", "_kernels/sma.py",
      "    d = w_p - kappa * w_m\n", "    d = w_p - w_m\n",
      "favoured-variant share without the strain ratio kappa",
      REO, "tests/test_sma.py"),
    # ---------------------------------------------------------------- distributed rod (FE mesh,
    # modal reduction, LTI recursion and its adjoint): the review's 19 mutants, killed by DIO
    M("dist.mass-factor", "plants/distributed.py",
      "[[2.0, 1.0], [1.0, 2.0]]) / 6.0", "[[2.0, 1.0], [1.0, 2.0]]) / 3.0",
      "consistent element mass rho A h/3 [[2,1],[1,2]] instead of rho A h/6 (twice the mass)",
      f"{DIO}::test_one_element_mesh_by_hand", DPL),
    M("dist.mass-lumped-wrong", "plants/distributed.py",
      "[[2.0, 1.0], [1.0, 2.0]]) / 6.0", "[[2.0, 2.0], [2.0, 2.0]]) / 6.0",
      "element mass with the off-diagonal of the diagonal (singular element mass)",
      f"{DIO}::test_two_unequal_elements_with_a_passive_segment_by_hand", DPL),
    M("dist.kv-wrong-modulus", "plants/distributed.py",
      "(self.kelvin_voigt / self.elastic_modulus) * k",
      "(self.kelvin_voigt / (self.elastic_modulus * self.area)) * k",
      "Kelvin-Voigt damping c_KV/(E A) K instead of (c_KV/E) K (area divided twice)",
      f"{DIO}::test_one_element_mesh_by_hand", DPL),
    M("dist.kv-includes-tip-spring", "plants/distributed.py",
      "        c = (self.kelvin_voigt / self.elastic_modulus) * k\n"
      "        m[n, n] += self.tip_mass\n        k[n, n] += self.tip_stiffness\n",
      "        m[n, n] += self.tip_mass\n        k[n, n] += self.tip_stiffness\n"
      "        c = (self.kelvin_voigt / self.elastic_modulus) * k\n",
      "material damping proportional to K after the tip spring k_L was added (the spring damps)",
      f"{DIO}::test_one_element_mesh_by_hand", DPL),
    M("dist.tip-dashpot-omitted", "plants/distributed.py",
      "c[n, n] += self.tip_damping", "c[n, n] += 0.0 * self.tip_damping",
      "the tip dashpot c_L left out of the damping matrix",
      f"{DIO}::test_one_element_mesh_by_hand", DPL),
    M("dist.static-corr-double-count", "plants/distributed.py",
      "d = self.static_gain - float(", "d = self.static_gain + 0.0 * float(",
      "static correction D = C K^-1 B without subtracting the retained modes' DC gain (counted twice)",
      f"{DIO}::test_frequency_response_at_zero_and_at_a_mode_vs_the_modal_formula", DPL),
    M("dist.modal-damping-diagonalised", "plants/distributed.py",
      "cn = ph.T @ c @ ph", "cn = np.diag(np.diag(ph.T @ c @ ph))",
      "modal damping Phi^T C Phi truncated to its diagonal (wrong with a tip dashpot)",
      f"{DIO}::test_frequency_response_with_the_tip_dashpot_is_not_modal_but_matches_the_mesh", DPL),
    M("dist.load-last-active-dropped", "plants/distributed.py",
      "active = x[1:] <= self.active_length * (1 + 1e-12)",
      "active = x[1:] < self.active_length * (1 - 1e-12)",
      "the element ending exactly at the active length is treated as passive",
      f"{DIO}::test_one_element_mesh_by_hand", DPL),
    M("dist.load-no-telescoping", "plants/distributed.py",
      "b[sl] += ea * np.array([-1.0, 1.0])", "b[sl] += ea * np.array([0.0, 1.0])",
      "active element load E A (-1, 1) without its left-node half (no telescoping to the tip)",
      f"{DIO}::test_two_equal_active_elements_telescope_the_load_to_the_tip", DPL),
    M("dist.active-output-length", "plants/distributed.py",
      "out[self.active_node - 1] = 1.0 / self.active_length",
      "out[self.active_node - 1] = 1.0 / self.length",
      "active-strain output divided by the rod length instead of the active length",
      f"{DIO}::test_two_unequal_elements_with_a_passive_segment_by_hand", DPL),
    M("dist.ss-input-no-minv", "plants/distributed.py",
      "g = np.concatenate([np.zeros(n), np.linalg.solve(m, b)])",
      "g = np.concatenate([np.zeros(n), b])",
      "state-space input vector B instead of M^-1 B",
      f"{DIO}::test_frequency_response_at_zero_and_at_a_mode_vs_the_modal_formula", DPL),
    M("dist.mesh-freqresp-damping-sign", "plants/distributed.py",
      "k - wi * wi * m + 1j * wi * c", "k - wi * wi * m - 1j * wi * c",
      "mesh frequency response (K - w^2 M - i w C)^-1: damping with the wrong sign",
      f"{DIO}::test_frequency_response_at_zero_and_at_a_mode_vs_the_modal_formula", DPL),
    M("lin.trap-gamma-half", "plants/linear.py",
      "return np.linalg.solve(m, np.eye(n) + 0.5 * h * f), h * np.linalg.solve(m, g)",
      "return np.linalg.solve(m, np.eye(n) + 0.5 * h * f), 0.5 * h * np.linalg.solve(m, g)",
      "trapezoidal input matrix Gamma = h (I - h F/2)^-1 G halved",
      f"{DIO}::test_scalar_trapezoidal_and_implicit_euler_steps_by_hand", LTI),
    M("lin.freqresp-no-feedthrough", "plants/linear.py",
      "self.input_vector) + self.feedthrough", "self.input_vector) + 0.0",
      "frequency response C (i w I - F)^-1 G without the feedthrough D",
      f"{DIO}::test_frequency_response_at_zero_and_at_a_mode_vs_the_modal_formula", LTI),
    M("lin.equilibrium-ignores-feedthrough", "plants/linear.py",
      "+ self.feedthrough  # D = 0: C xs", "+ 0.0  # D = 0: C xs",
      "equilibrium state solved for C x = y, ignoring D w (the pre-fix code)",
      f"{DIO}::test_reduced_equilibrium_is_the_mesh_equilibrium_projected_on_the_modes", LTI),
    M("adjoint.lti-feedthrough-sign", "_kernels/adjoint.py",
      "        ge = dt * gy\n", "        ge = -dt * gy\n",
      "adjoint of the LTI strain: the feedthrough term's gradient with the wrong sign",
      f"{DIO}::test_lti_adjoint_is_exact_against_central_differences", DCT),
    M("adjoint.lti-phi-not-transposed", "_kernels/adjoint.py",
      "acc += phi[j, i] * p[j]", "acc += phi[i, j] * p[j]",
      "adjoint recursion p <- Phi p instead of Phi^T p",
      f"{DIO}::test_lti_adjoint_is_exact_against_central_differences", DCT),
    M("adjoint.lti-forward-feedthrough-dropped", "_kernels/adjoint.py",
      "        acc = dt * e\n", "        acc = 0.0 * e\n",
      "forward LTI strain y = C x + D w without D w",
      f"{DIO}::test_lti_strain_is_the_hand_recursion_with_feedthrough", DCT),
    M("stage.trap-gamma-half", "plants/stage.py",
      "        if method == \"trapezoidal\":  # as LinearActuator.discretize, for the filter-augmented "
      "system too\n"
      "            m = np.eye(n) - 0.5 * h * f\n"
      "            return np.linalg.solve(m, np.eye(n) + 0.5 * h * f), h * np.linalg.solve(m, g)\n",
      "        if method == \"trapezoidal\":  # as LinearActuator.discretize, for the filter-augmented "
      "system too\n"
      "            m = np.eye(n) - 0.5 * h * f\n"
      "            return np.linalg.solve(m, np.eye(n) + 0.5 * h * f), 0.5 * h * np.linalg.solve(m, g)\n",
      "the stage's own copy of the trapezoidal rule (lin.trap-gamma-half mutates the actuator's): "
      "Gamma halved for the filter-augmented system",
      f"{LTI}::test_trapezoidal_rule_matches_its_closed_form_for_the_rod_and_the_filtered_stage"),
    M("stage.cg-check-loose", "plants/stage.py",
      "if abs(cg) > 1e-12 * float(", "if abs(cg) > 1e-3 * float(",
      "the loop's relative-degree check C G = 0 loosened from 1e-12 to 1e-3 (accepts C G != 0)",
      f"{DIO}::test_loop_system_refuses_a_plant_with_c_g_nonzero_and_accepts_c_g_zero", DCT),
]
# fmt: on


# -------------------------------------------------------------------------------- machinery
@dataclass
class Outcome:
    """Result of one mutant run."""

    mutant: Mutant
    status: str
    seconds: float = 0.0
    detail: str = ""
    tests: list = field(default_factory=list)


#: the tree mutants are copied from: a snapshot of ROOT taken at start (see ``main``), so a
#: long run is not affected by edits or merges in the working tree meanwhile
SOURCE = [ROOT]


def _copy_tree(dest: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".numba_cache", "*.nbi", "*.nbc")
    for name in COPY:
        src = SOURCE[0] / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=ignore)
        elif src.exists():
            shutil.copy2(src, dest / name)


#: test files left out of every selection (``--ignore``), e.g. to see what the suite without
#: the issue-22 oracle files kills
IGNORED: list[str] = []


def locate(m: Mutant, root: Path) -> tuple[str | None, str]:
    """Find the one source file holding ``m.original`` under ``root``.

    The recorded ``m.file`` wins when the snippet occurs there exactly once. When the file is
    gone or no longer holds the snippet (code moved to another module), every ``.py`` file of
    the package is searched: the snippet must occur exactly once in exactly one file. Returns
    ``(file relative to src/hemkit, note)``; ``file`` is None when the mutant is stale (the
    note then says why: absent, or ambiguous with the places it occurs).
    """
    pkg = root / PKG
    recorded = pkg / m.file
    if recorded.exists():
        n = recorded.read_text(encoding="utf-8").count(m.original)
        if n == 1:
            return m.file, ""
        if n > 1:
            return None, f"original snippet occurs {n} times in {PKG}/{m.file} (expected exactly once)"
    hits = []
    for path in sorted(pkg.rglob("*.py")):
        n = path.read_text(encoding="utf-8").count(m.original)
        if n:
            hits.append((path.relative_to(pkg).as_posix(), n))
    where = f"{PKG}/{m.file} " + ("no longer holds it" if recorded.exists() else "does not exist")
    if not hits:
        return None, f"original snippet not found anywhere in {PKG} ({where})"
    if len(hits) > 1 or hits[0][1] > 1:
        places = ", ".join(f"{f} x{n}" for f, n in hits)
        return None, f"original snippet ambiguous ({where}): occurs in {places}"
    return hits[0][0], f"moved from {m.file}"


#: where each mutant's snippet lives in the snapshot: name -> (file or None, note); filled
#: by ``main`` before anything runs, so the selection and the application agree
RESOLVED: dict[str, tuple[str | None, str]] = {}


def _file(m: Mutant) -> str:
    return RESOLVED.get(m.name, (m.file, ""))[0] or m.file


def _selection(m: Mutant, mode: str) -> list[str]:
    if mode == "all":
        return [f"--ignore={p}" for p in IGNORED]  # the default suite (pyproject deselects 'slow')
    tests = list(m.tests)
    if mode == "full" or not [t for t in tests if t.split("::")[0] not in IGNORED]:
        extra = FILE_TESTS.get(_file(m), []) or FILE_TESTS.get(m.file, [])
        tests += [t for t in extra if t not in tests]
    return [t for t in tests if t.split("::")[0] not in IGNORED]


def _apply(m: Mutant, tree: Path) -> str | None:
    """Write the mutant into ``tree``; None on success, else the reason it is stale."""
    rel, note = locate(m, tree)
    if rel is None:
        return note
    path = tree / PKG / rel
    text = path.read_text(encoding="utf-8")
    path.write_text(text.replace(m.original, m.mutated), encoding="utf-8")
    return None


def check(mutants, root: Path) -> int:
    """Locate every snippet and every named test without running anything; 1 if any is off."""
    bad = 0
    for m in mutants:
        rel, note = locate(m, root)
        missing = []
        for t in m.tests:
            path, _, func = t.partition("::")
            fp = root / path
            if not fp.exists():
                missing.append(f"{path} does not exist")
            elif func and f"def {func.split('[')[0]}(" not in fp.read_text(encoding="utf-8"):
                missing.append(f"{t} not defined")
        status = "stale" if rel is None else ("moved" if note else "ok")
        if rel is None or missing:
            bad += 1
            status = status if rel is None else "tests?"
        detail = "; ".join([x for x in [note, *missing] if x])
        print(f"{status:7s} {m.name:38s} {rel or m.file:34s} {detail}")
    print(f"\n{len(mutants)} mutants: {bad} need updating")
    return 1 if bad else 0


#: pytest options that keep each run in one process when pytest-xdist is installed
XDIST_OFF = ("-n", "0") if importlib.util.find_spec("xdist") else ()

#: process groups of the pytest runs in flight (each its own session), ended on exit
RUNNING: set[int] = set()


def _stop_running(*_) -> None:
    for pid in list(RUNNING):
        try:
            os.killpg(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    if _:  # called as a signal handler
        sys.exit(130)


def _pytest(tree: Path, tests: list[str], timeout: float) -> tuple[int | None, str, float]:
    env = dict(os.environ)
    env.update(PYTHONPATH=str(tree / "src"), NUMBA_CACHE_DIR=str(tree / ".numba_cache"),
               MPLBACKEND="Agg", PYTHONDONTWRITEBYTECODE="1")  # fmt: skip
    # -n 0: pyproject's addopts start xdist workers, and xdist reports a -x stop as an
    # interruption (exit 2, read as "error"); each mutant is one process (parallelism is -j)
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-rfE", "-p", "no:cacheprovider", *XDIST_OFF, *tests]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=tree, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)  # fmt: skip
    RUNNING.add(proc.pid)
    try:
        out, _ = proc.communicate(timeout=timeout)
        rc = proc.returncode
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the pytest process group this harness started
        out, _ = proc.communicate()
        rc = None
    finally:
        RUNNING.discard(proc.pid)
    return rc, out, time.perf_counter() - t0


def _first_failure(out: str) -> str:
    for line in out.splitlines():
        if line.startswith(("FAILED ", "ERROR ")):
            return line.split(" - ")[0].split(" ", 1)[1].replace("tests/", "")
    tail = [ln for ln in out.strip().splitlines() if ln.strip()]
    return tail[-1][:100] if tail else ""


def run_mutant(m: Mutant, mode: str, timeout: float, keep: bool) -> Outcome:
    """Apply ``m`` to a fresh temporary tree and run its tests there."""
    tests = _selection(m, mode)
    if mode != "all" and not tests:
        return Outcome(m, "error", 0.0, "no tests left to run (see --ignore)", tests)
    tree = Path(tempfile.mkdtemp(prefix="hemkit-mut-"))
    try:
        _copy_tree(tree)
        stale = _apply(m, tree)
        if stale:
            return Outcome(m, "stale", 0.0, stale, tests)
        rc, out, secs = _pytest(tree, tests, timeout)
        if rc is None:
            return Outcome(m, "timeout", secs, f"no result after {timeout:.0f} s", tests)
        if rc == 0:
            return Outcome(m, "equivalent" if m.equivalent else "survived", secs, "", tests)
        if rc in (2, 3, 4, 5):
            return Outcome(m, "error", secs, f"pytest exit {rc}: {_first_failure(out)}", tests)
        return Outcome(m, "killed", secs, _first_failure(out) or f"exit {rc} (crash)", tests)
    finally:
        if keep:
            print(f"kept {tree}", file=sys.stderr)
        else:
            shutil.rmtree(tree, ignore_errors=True)


#: the baseline's printed line of this run (recorded by ``--json``)
BASELINE: list[str] = []


def baseline(mutants, mode: str, timeout: float) -> bool:
    """Run the union of the selected tests on the unmutated copy; they must pass."""
    tests = sorted({t for m in mutants for t in _selection(m, mode)})
    tree = Path(tempfile.mkdtemp(prefix="hemkit-mut-base-"))
    try:
        _copy_tree(tree)
        rc, out, secs = _pytest(tree, tests, timeout * 3)
    finally:
        shutil.rmtree(tree, ignore_errors=True)
    ok = rc == 0
    BASELINE[:] = [f"baseline ({len(tests) or 'default suite'} selections, unmutated): "
                   f"{'pass' if ok else 'FAIL'} in {secs:.0f} s"]  # fmt: skip
    print(BASELINE[0], flush=True)
    if not ok:
        print(out[-3000:])
    return ok


def _row(o: Outcome) -> dict:
    """One outcome as the kill table prints it (the JSON record's row)."""
    return {"mutant": o.mutant.name, "file": _file(o.mutant), "status": o.status,
            "seconds": round(o.seconds), "note": o.detail or o.mutant.equivalent[:60]}  # fmt: skip


def record(outcomes, *, argv: list[str], started: str, ended: str, baseline_line: str = "") -> dict:
    """A run's results as the JSON ``--json`` writes (and ``markdown_of_record`` reads).

    ``rows``: one per mutant, the kill table's cells (seconds rounded as printed); ``run``: the
    command line, the UTC start and end, the baseline's printed line.
    """
    return {
        "generated_by": "python tools/mutate.py " + " ".join(argv),
        "run": {"argv": list(argv), "started_utc": started, "ended_utc": ended, "baseline": baseline_line},
        "rows": [_row(o) for o in outcomes],
    }


def _summary(statuses: list[str]) -> str:
    counts: dict[str, int] = {}
    for st in statuses:
        counts[st] = counts.get(st, 0) + 1
    return f"{len(statuses)} mutants: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))


def markdown_of_record(data: dict) -> str:
    """The Markdown kill table of a recorded run (exactly what ``--markdown`` printed)."""
    head = ("mutant", "file", "status", "s", "killed by / note")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in data["rows"]:
        cells = (f"`{r['mutant']}`", f"`{r['file']}`", r["status"], str(r["seconds"]), r["note"])
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", _summary([r["status"] for r in data["rows"]])]
    return "\n".join(lines)


def table(outcomes, markdown: bool) -> str:
    """The kill table as plain text or Markdown."""
    if markdown:
        return markdown_of_record({"rows": [_row(o) for o in outcomes]})
    rows = [(r["mutant"], r["file"], r["status"], str(r["seconds"]), r["note"])
            for r in map(_row, outcomes)]  # fmt: skip
    head = ("mutant", "file", "status", "s", "killed by / note")
    widths = [max(len(str(r[i])) for r in [head, *rows]) for i in range(len(head))]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    lines = [fmt.format(*head), fmt.format(*("-" * w for w in widths))]
    lines += [fmt.format(*r) for r in rows]
    lines += ["", _summary([o.status for o in outcomes])]
    return "\n".join(lines)


def main(argv=None) -> int:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument(
        "--check",
        action="store_true",
        help="locate every snippet (following moved code) and named test, run nothing",
    )
    ap.add_argument(
        "--only",
        action="append",
        default=[],
        metavar="NAME",
        help="run only these mutants (repeat or comma-separate; a trailing * matches a prefix)",
    )
    ap.add_argument("--named-only", action="store_true", help="only each mutant's named tests")
    ap.add_argument("--all-tests", action="store_true", help="the full default suite per mutant")
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds per mutant (default 900)")
    ap.add_argument("-j", "--jobs", type=int, default=1, help="mutants run in parallel (default 1)")
    ap.add_argument(
        "--ignore",
        action="append",
        default=[],
        metavar="FILE",
        help="leave this test file out of every selection (repeatable)",
    )
    ap.add_argument("--no-baseline", action="store_true", help="skip the unmutated baseline run")
    ap.add_argument("--keep", action="store_true", help="keep the temporary trees")
    ap.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    ap.add_argument("--json", metavar="PATH", help="also write the run's results as JSON (docs/_mutants/)")
    ap.add_argument(
        "--markdown-from", metavar="PATH", help="print the Markdown table of a recorded --json run and exit"
    )
    args = ap.parse_args(argv)  # fmt: skip
    if args.markdown_from:
        print(markdown_of_record(json.loads(Path(args.markdown_from).read_text(encoding="utf-8"))))
        return 0
    ARGV[:] = list(sys.argv[1:] if argv is None else argv)

    names = [n for item in args.only for n in item.split(",") if n]
    mutants = MUTANTS
    if names:

        def wanted(m):
            return any(m.name == n or (n.endswith("*") and m.name.startswith(n[:-1])) for n in names)

        mutants = [m for m in MUTANTS if wanted(m)]
        unknown = [n for n in names if not any(m.name == n or n.endswith("*") for m in MUTANTS)]
        if unknown or not mutants:
            print(f"unknown mutant(s): {', '.join(unknown or names)}; see --list", file=sys.stderr)
            return 2
    if args.check:
        return check(mutants, ROOT)
    if args.list:
        for m in mutants:
            eq = " [equivalent]" if m.equivalent else ""
            print(f"{m.name:34s} {m.file:28s} {m.reason}{eq}")
            print(f"{'':34s} tests: {', '.join(m.tests)}")
        return 0
    dup = {m.name for m in MUTANTS if sum(o.name == m.name for o in MUTANTS) > 1}
    if dup:
        print(f"duplicate mutant names: {sorted(dup)}", file=sys.stderr)
        return 2
    IGNORED.extend(args.ignore)
    signal.signal(signal.SIGTERM, _stop_running)
    snapshot = Path(tempfile.mkdtemp(prefix="hemkit-mut-snapshot-"))
    try:
        _copy_tree(snapshot)
        SOURCE[0] = snapshot
        RESOLVED.update({m.name: locate(m, snapshot) for m in mutants})
        for m in mutants:
            rel, note = RESOLVED[m.name]
            if rel is not None and note:
                print(f"{m.name}: snippet found in {rel} ({note})", flush=True)
        return _run_all(args, mutants)
    finally:
        _stop_running()
        SOURCE[0] = ROOT
        shutil.rmtree(snapshot, ignore_errors=True)


#: this run's command-line arguments (recorded by ``--json``)
ARGV: list[str] = []


def _utc_now() -> str:
    return datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")


def _run_all(args, mutants) -> int:
    mode = "all" if args.all_tests else ("named" if args.named_only else "full")
    if not args.no_baseline and not baseline(mutants, mode, args.timeout):
        print("the selected tests fail without any mutation: fix that first", file=sys.stderr)
        return 2

    def one(m):
        o = run_mutant(m, mode, args.timeout, args.keep)
        print(f"{o.status:10s} {m.name:34s} {o.seconds:6.0f} s  {o.detail}", flush=True)
        return o

    started = _utc_now()
    with ThreadPoolExecutor(max(1, args.jobs)) as pool:
        outcomes = list(pool.map(one, mutants))
    print()
    print(table(outcomes, args.markdown))
    if args.json:
        data = record(outcomes, argv=ARGV, started=started, ended=_utc_now(),
                      baseline_line=BASELINE[0] if BASELINE else "")  # fmt: skip
        Path(args.json).write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")
    bad = [o for o in outcomes if o.status in ("survived", "stale", "error")]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
