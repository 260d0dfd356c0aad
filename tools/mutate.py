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
``stale``       the original snippet no longer occurs exactly once in the file (the code
                moved on): update the entry, it is never skipped silently;
``error``       the tests could not run (collection error, no tests selected).

Usage (from the repository root; never part of the default test run)::

    python tools/mutate.py --list
    python tools/mutate.py --only cells.quantize-upper-clamp
    python tools/mutate.py                      # all mutants: named tests + the files' tests
    python tools/mutate.py --named-only -j 2    # only each mutant's named tests, 2 at a time
    python tools/mutate.py --all-tests          # the full default suite per mutant (slow)
    python tools/mutate.py --markdown           # table as Markdown (docs/testing.md)

Exit status: 0 when every mutant is killed or documented as equivalent, 1 otherwise.
"""

from __future__ import annotations

import argparse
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

G = "tests/test_mutation_gaps.py"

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
      f"{G}::test_quantizer_clamps_just_beyond_each_end", "tests/test_tables.py"),
    M("cells.quantize-lower-clamp", "_kernels/cells.py",
      "    if r < 0.0:\n        return 0, True\n", "    if r < -1.0:\n        return 0, True\n",
      "clamp one level too late at the bottom: level -1 wraps to the last table block",
      f"{G}::test_quantizer_clamps_just_beyond_each_end", "tests/test_tables.py"),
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
      f"{G}::test_90_kernel_matches_naive_with_tensile_prestress", "tests/test_ferro90.py"),
    M("cells.ie90-m01-wrong-rate", "_kernels/cells.py",
      "    m01 = hb * p_9p\n", "    m01 = hb * p_9m\n",
      "coupling entry of I - hA with the 90 -> - rate instead of 90 -> +",
      "tests/test_ferro90.py", f"{G}::test_90_kernel_matches_naive_with_tensile_prestress"),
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
      f"{G}::test_athermal_rates_at_a_tie_match_naive"),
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
      f"{G}::test_slow_input_tie_keeps_the_state_exactly_as_naive"),
    M("ferro180.slow-down-tie", "_kernels/ferro180.py",
      "            elif ee < -fc[k]:\n", "            elif ee <= -fc[k]:\n",
      "slow-input rule (2.18) switching down at a tie E + E_I = -F_c",
      f"{G}::test_slow_input_tie_keeps_the_state_exactly_as_naive"),
    M("ferro180.table-odd-tail", "_kernels/ferro180.py",
      "        xn = g[i] * x[i] + d[i]\n        x[i] = xn\n        acc0 += w[i] * xn\n",
      "        xn = g[i] * x[i] + d[i]\n        x[i] = xn\n",
      "the unrolled table step forgets the last cell's weight when N_I N_c is odd",
      f"{G}::test_table_step_with_an_odd_cell_count"),
    M("ferro180.eval-mixed-index", "_kernels/ferro180.py",
      "        acc1 += w[j] * (g[j] * x[j] + d[j])\n    for i in range(2 * half, n):\n"
      "        acc0 += w[i] * (g[i] * x[i] + d[i])\n",
      "        acc1 += w[j] * (g[j] * x[j] + d[i])\n    for i in range(2 * half, n):\n"
      "        acc0 += w[i] * (g[i] * x[i] + d[i])\n",
      "read-only evaluation (inverse candidates) reading d of the wrong cell in the second half",
      "tests/test_inverse.py", "tests/test_contract.py"),
    # ---------------------------------------------------------------- 90-degree loops
    M("ferro90.eval-wrong-plane", "_kernels/ferro90.py",
      "        mn = c[i] * p + e[i] * m + g[i]\n        sd += w[i] * (pn - mn)\n"
      "        st += w[i] * (pn + mn)\n    return sd, st\n\n\n@jit(inline=\"always\")\ndef eval90_table_ei",
      "        mn = c[i] * p + b[i] * m + g[i]\n        sd += w[i] * (pn - mn)\n"
      "        st += w[i] * (pn + mn)\n    return sd, st\n\n\n@jit(inline=\"always\")\ndef eval90_table_ei",
      "read-only 90-degree evaluation using n01 where n11 belongs",
      "tests/test_inverse.py", "tests/test_contract.py"),
    M("ferro90.bdf2-history-swap", "_kernels/ferro90.py",
      "            r1 = a * xm[i] - b * xm_prev[i]\n",
      "            r1 = a * xm[i] - b * xp_prev[i]\n",
      "BDF2 history of x- taken from x+",
      "tests/test_ferro90.py"),
    # ---------------------------------------------------------------- SMA
    M("sma.det-sign", "_kernels/sma.py",
      "    inv_det = 1.0 / (a11 * a22 - a12 * a21)\n", "    inv_det = 1.0 / (a11 * a22 + a12 * a21)\n",
      "Cramer determinant of (3.22) with + (the seed's Algorithm 3 has several such slips)",
      "tests/test_sma.py"),
    M("sma.force-q-sign", "_kernels/sma.py",
      "    f_ma = chem + eps_t * s_e - q\n", "    f_ma = chem + eps_t * s_e + q\n",
      "complementary energy q enters F_{-A} with the wrong sign",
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
      f"{G}::test_threshold_one_step_clip_at_a_fixed_input", "tests/test_threshold.py"),
    M("threshold.clip-top-sign", "_kernels/threshold.py",
      "            top = fc[k] - u  # cells above F_c - u have switched up\n",
      "            top = fc[k] + u  # cells above F_c - u have switched up\n",
      "sign slip in the upper clip bound F_c - u",
      f"{G}::test_threshold_one_step_clip_at_a_fixed_input", "tests/test_threshold.py"),
    M("threshold.clip-tie", "_kernels/threshold.py",
      "            if fk > top:\n", "            if fk >= top:\n",
      "non-strict comparison in the clip",
      f"{G}::test_threshold_one_step_clip_at_a_fixed_input",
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
      f"{G}::test_bisection_picks_the_closer_level_180", "tests/test_inverse.py"),
    M("search.choose-always-upper", "_kernels/search.py",
      "    if abs(sf[Y_LO] - target) <= abs(sf[Y_HI] - target):\n        return a, False\n",
      "    if False:\n        return a, False\n",
      "the bracket's upper level is returned even when the lower one is closer",
      f"{G}::test_bisection_picks_the_closer_level_180", "tests/test_inverse.py"),
    M("search.no-infeasible-below", "_kernels/search.py",
      "        return b, abs(sf[Y_HI] - target) > ROUNDING * (abs(target) + abs(sf[Y_HI]))\n",
      "        return b, False\n",
      "a target below the lowest level's output is not flagged infeasible",
      f"{G}::test_inverse_beyond_reach_ends_on_the_end_levels", "tests/test_inverse.py"),
    M("search.monotone-check-sign", "_kernels/search.py",
      "    if st[LO] >= 0 and direction * (y - sf[Y_LO]) < 0.0:\n",
      "    if st[LO] >= 0 and direction * (y - sf[Y_LO]) > 0.0:\n",
      "monotonicity check inverted: every regular bracket is flagged non-monotone",
      "tests/test_inverse.py"),
    M("search.linear-probe", "_kernels/search.py",
      "    return (a + b) // 2\n", "    return a + 1\n",
      "linear scan instead of bisection: right answers, worst case M instead of ceil(log2(M + 1))",
      "tests/test_inverse.py"),
    M("search.ceil-log2", "_kernels/search.py",
      "    while p < v:\n", "    while p <= v:\n",
      "off-by-one worst-case bound at powers of two (the warm-start window uses it too)",
      "tests/test_inverse.py", f"{G}::test_worst_case_calls_at_powers_of_two"),
    # ---------------------------------------------------------------- inverse kernels
    M("inverse.exact-accepts-clamped", "_kernels/inverse.py",
      "    return (lev == level) and not clamped, u\n", "    return (lev == level), u\n",
      "Algorithm 1's exact correction accepted for an input outside the table range",
      f"{G}::test_exact_correction_never_leaves_the_range", "tests/test_inverse.py"),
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
      "tests/test_tables.py", f"{G}::test_interleaved_size_when_levels_do_not_divide"),
    M("tables.rows-floor", "tables.py",
      "    j = math.ceil(k / lmul)\n    n_rows = ei.size + j - 1\n",
      "    j = k // lmul\n    n_rows = ei.size + j - 1\n",
      "interleaved sub-tables one row short when L does not divide K (last level reads the next one)",
      f"{G}::test_interleaved_size_when_levels_do_not_divide", "tests/test_tables.py"),
    M("ferro180.output-coefficients", "models/ferro180.py",
      "        return np.array([[-pr, 2.0 * pr]]), np.array([[1.0 / m.inverse_susceptibility, 0.0]])\n",
      "        return np.array([[-pr, 2.0 * pr]]), np.array([[m.inverse_susceptibility, 0.0]])\n",
      "affine output coefficients the inverse uses: eta instead of 1/eta (eq. 2.7)",
      "tests/test_inverse.py", "tests/test_contract.py"),
    M("base.to_csv-drop-last", "models/base.py",
      "        return write_csv(Path(path), names, data)\n",
      "        return write_csv(Path(path), names, np.asarray(data)[:, :-1])\n",
      "HysteresisResponse.to_csv loses its last row",
      f"{G}::test_to_csv_writes_every_row"),
    M("bisection.to_csv-drop-last", "inverse/bisection.py",
      "        return write_csv(Path(path), cols, data, int_columns=(4, 5, 6, 7))\n",
      "        return write_csv(Path(path), cols, data[:, :-1], int_columns=(4, 5, 6, 7))\n",
      "InverseResponse.to_csv loses its last row",
      f"{G}::test_to_csv_writes_every_row"),
    M("io.write_csv-block-edge", "io.py",
      "            fh.write(format_rows(data[:, a : a + WRITE_BLOCK].T, tuple(int_columns)))\n",
      "            fh.write(format_rows(data[:, a : a + WRITE_BLOCK - 1].T, tuple(int_columns)))\n",
      "the blocked CSV writer drops the last row of every (65536-row) block",
      f"{G}::test_write_csv_across_block_boundaries", "tests/test_io.py"),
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
      "            for row in zip(*data, strict=True):\n",
      "            for row in list(zip(*data, strict=True))[:-1]:\n",
      "ClosedLoopResponse.to_csv loses its last row",
      f"{G}::test_cli_demo_and_control_csv_row_counts"),
    M("reproduce.write_csv-drop-last", "reproduce/_common.py",
      "        w.writerows(rows)\n", "        w.writerows(rows[:-1])\n",
      "the reproduction's CSV tables lose their last row",
      f"{G}::test_reproduce_csv_tables_have_every_row"),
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
      "    return p, p * 0.5 * c2 * r\n", "    return p, p * 0.25 * c2 * r\n",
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
      f"{G}::test_adaptive_plant_rule_at_a_tie", "tests/test_adaptive.py"),
    M("adaptive.eval-slow-tie", "_kernels/adaptive.py",
      "                xn = 1.0 if ee > fc[k] else (0.0 if ee < -fc[k] else xo)\n",
      "                xn = 1.0 if ee > fc[k] else (0.0 if ee <= -fc[k] else xo)\n",
      "read-only evaluation of the loop's plant switching down at a tie (commit does not)",
      f"{G}::test_adaptive_plant_rule_at_a_tie", "tests/test_adaptive.py"),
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
      f"{G}::test_lsq_jacobian_matches_central_differences_for_every_parameter", "tests/test_calibrate.py"),
    M("lsq.inverse-amplitude-sign", "calibrate/lsq.py",
      "            dc_dx = -1.0 / x**2 if term.kind", "            dc_dx = 1.0 / x**2 if term.kind",
      "d(1/x)/dx with the wrong sign: standard deviations unchanged, correlations flip",
      f"{G}::test_lsq_jacobian_matches_central_differences_for_every_parameter",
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
      f"{G}::test_pi_back_calculation_reduces_the_integral_while_saturated", "tests/test_bender.py"),
    M("observer.correction-sign", "controllers/observer.py",
      "        corr = self.gain * (th - self.state.angle)\n",
      "        corr = self.gain * (self.state.angle - th)\n",
      "temperature observer corrected away from the measured angle",
      f"{G}::test_temperature_observer_corrects_towards_the_measured_angle", "tests/test_bender.py"),
    M("bender_smc.cooling-current", "controllers/bender_sliding_mode.py",
      "        u = math.sqrt(min(max(v, 0.0), self.current_max**2))\n",
      "        u = math.sqrt(min(abs(v), self.current_max**2))\n",
      "a negative heating command drives current (Joule heating cannot cool: v < 0 must give 0)",
      f"{G}::test_bender_smc_never_drives_current_to_cool", "tests/test_bender.py"),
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
      f"{G}::test_boundary_layer_saturates_on_both_sides", "tests/test_sliding_mode.py",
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
#: tests/test_mutation_gaps.py kills
IGNORED: list[str] = []


def _selection(m: Mutant, mode: str) -> list[str]:
    if mode == "all":
        return [f"--ignore={p}" for p in IGNORED]  # the default suite (pyproject deselects 'slow')
    tests = list(m.tests)
    if mode == "full" or not [t for t in tests if t.split("::")[0] not in IGNORED]:
        tests += [t for t in FILE_TESTS.get(m.file, []) if t not in tests]
    return [t for t in tests if t.split("::")[0] not in IGNORED]


def _apply(m: Mutant, tree: Path) -> str | None:
    """Write the mutant into ``tree``; None on success, else the reason it is stale."""
    path = tree / PKG / m.file
    if not path.exists():
        return f"{PKG}/{m.file} does not exist"
    text = path.read_text(encoding="utf-8")
    n = text.count(m.original)
    if n != 1:
        return f"original snippet occurs {n} times in {PKG}/{m.file} (expected exactly once)"
    path.write_text(text.replace(m.original, m.mutated), encoding="utf-8")
    return None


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
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-rfE", "-p", "no:cacheprovider", *tests]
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
    print(f"baseline ({len(tests) or 'default suite'} selections, unmutated): "
          f"{'pass' if ok else 'FAIL'} in {secs:.0f} s", flush=True)  # fmt: skip
    if not ok:
        print(out[-3000:])
    return ok


def table(outcomes, markdown: bool) -> str:
    """The kill table as plain text or Markdown."""
    rows = [(o.mutant.name, o.mutant.file, o.status, f"{o.seconds:.0f}", o.detail or o.mutant.equivalent[:60])
            for o in outcomes]  # fmt: skip
    head = ("mutant", "file", "status", "s", "killed by / note")
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(f"`{c}`" if i < 2 else c for i, c in enumerate(r)) + " |" for r in rows]
    else:
        widths = [max(len(str(r[i])) for r in [head, *rows]) for i in range(len(head))]
        fmt = "  ".join(f"{{:<{w}}}" for w in widths)
        lines = [fmt.format(*head), fmt.format(*("-" * w for w in widths))]
        lines += [fmt.format(*r) for r in rows]
    counts = {}
    for o in outcomes:
        counts[o.status] = counts.get(o.status, 0) + 1
    summary = ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
    lines.append("")
    lines.append(f"{len(outcomes)} mutants: {summary}")
    return "\n".join(lines)


def main(argv=None) -> int:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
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
    args = ap.parse_args(argv)  # fmt: skip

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
        return _run_all(args, mutants)
    finally:
        _stop_running()
        SOURCE[0] = ROOT
        shutil.rmtree(snapshot, ignore_errors=True)


def _run_all(args, mutants) -> int:
    mode = "all" if args.all_tests else ("named" if args.named_only else "full")
    if not args.no_baseline and not baseline(mutants, mode, args.timeout):
        print("the selected tests fail without any mutation: fix that first", file=sys.stderr)
        return 2

    def one(m):
        o = run_mutant(m, mode, args.timeout, args.keep)
        print(f"{o.status:10s} {m.name:34s} {o.seconds:6.0f} s  {o.detail}", flush=True)
        return o

    with ThreadPoolExecutor(max(1, args.jobs)) as pool:
        outcomes = list(pool.map(one, mutants))
    print()
    print(table(outcomes, args.markdown))
    bad = [o for o in outcomes if o.status in ("survived", "stale", "error")]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
