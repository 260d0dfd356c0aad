"""Compiled rate-limited inverse loops: the closest output among the inputs a heater can reach.

The commanded input is a continuous signal whose rise and fall per step are bounded,
u_k in [u_{k-1} - r_down dt_k, u_{k-1} + r_up dt_k]; the table-driven model sees the nearest
quantized level of u_k. The candidates at step k are therefore the levels whose rounding cell
meets that window, each commanded as the point of the window closest to the level's value.
Every candidate is evaluated read-only from the committed state (a dense search: no
monotonicity assumed, so the choice is the closest feasible output even where the output is
not monotone in the input). Where candidates tie (within ``ytol``: the output is flat in the
input, as inside the SMA hysteresis band), the loop moves towards the target as far as the
window allows, because standing still cannot get closer; otherwise ties go to the smallest move.
The accepted level is then applied to the state once, as in :mod:`hemkit._kernels.inverse`,
whose model ``evaluate``/``commit`` pairs this loop reuses.

flags: bit 0 "limited": the target lies outside the outputs of the window (the rate limit
or the reachable range binds).
"""

from __future__ import annotations

import math

import numpy as np

from . import jit
from .cells import FLUSH_EVERY
from .inverse import (
    commit90,
    commit180,
    commit_sma,
    evaluate90,
    evaluate90_ei,
    evaluate180,
    evaluate_sma,
    invert90,
    invert90_ei,
    invert180,
    invert_sma,
)

LIMITED = 1
#: commanded inputs keep this fraction of a level step from a rounding boundary
SHRINK = 1e-6


def make_rate_limited_loop(evaluate, commit):
    """Compile the rate-limited loop for a model's ``evaluate``/``commit`` pair.

    ``loop(a0, ..., a10, targets, u_prev, dts, up_rate, down_rate, n_levels, u_min, step,
    direction, ytol, kc, mc, out_u, out_y, out_level, out_calls, out_flags)``: ``u_prev`` the
    input before the first step (NaN: the first step may take any level), ``direction`` +1/-1
    if the output rises/falls with the input (0: unknown), ``ytol`` the output difference
    below which two candidates count as tied, ``kc``/``mc`` the output rows (one, or one
    per step) giving y = A + B u at the level's input u = u_min + level step. ``out_u`` gets
    the commanded (continuous) input, ``out_level`` the level the model sees. Returns the
    last commanded input.
    """

    @jit
    def loop(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, targets, u_prev, dts, up_rate, down_rate,
             n_levels, u_min, step, direction, ytol, kc, mc, out_u, out_y, out_level, out_calls,
             out_flags):  # fmt: skip
        per_step = kc.shape[0] > 1
        inv_step = 1.0 / step
        ys = np.empty(n_levels)
        for k in range(targets.shape[0]):
            kk = k if per_step else 0
            first = math.isnan(u_prev)
            if first:
                w_lo = u_min
                w_hi = u_min + (n_levels - 1) * step
            else:
                w_lo = u_prev - down_rate * dts[k]
                w_hi = u_prev + up_rate * dts[k]
            # the levels whose rounding cell, shrunk by SHRINK steps, meets the window
            lo = max(int(math.ceil((w_lo - u_min) * inv_step - 0.5 + SHRINK)), 0)
            hi = min(int(math.floor((w_hi - u_min) * inv_step + 0.5 - SHRINK)), n_levels - 1)
            if hi < lo:  # the window lies beyond the table: its nearest end
                lo = hi = min(max(lo, 0), n_levels - 1)
            target = targets[k]
            best_err = math.inf
            y_min = math.inf
            y_max = -math.inf
            for lev in range(lo, hi + 1):
                s1, s2, s3 = evaluate(k, lev, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)
                u_lev = u_min + lev * step
                y = (kc[kk, 0] + kc[kk, 1] * s1 + kc[kk, 2] * s2 + kc[kk, 3] * s3
                     + (mc[kk, 0] + mc[kk, 1] * s1 + mc[kk, 2] * s2 + mc[kk, 3] * s3) * u_lev)  # fmt: skip
                ys[lev] = y
                best_err = min(best_err, abs(y - target))
                y_min = min(y_min, y)
                y_max = max(y_max, y)
            # among the (near-)closest levels: where the output is flat in the input (inside the
            # hysteresis band) move on towards the target as far as the window allows, since
            # standing still cannot get closer; with no previous input, the tied level next to
            # one that is not tied (the edge of the flat range)
            pref = 0.0
            cur = -1
            if not first:
                cur = int(math.floor((u_prev - u_min) * inv_step + 0.5))
                cur = min(max(cur, lo), hi)
                gap = target - ys[cur]
                if abs(gap) > ytol:
                    pref = direction * (1.0 if gap > 0.0 else -1.0)
            best = -1
            n_tied = 0
            for lev in range(lo, hi + 1):
                if abs(ys[lev] - target) > best_err + ytol:
                    continue
                n_tied += 1
                if best < 0:
                    best = lev
                elif pref > 0.0:
                    best = lev  # the highest tied level
                elif pref < 0.0:
                    pass  # keep the lowest
                elif first:
                    edge_b = (best > lo and abs(ys[best - 1] - target) > best_err + ytol) or (
                        best < hi and abs(ys[best + 1] - target) > best_err + ytol)  # fmt: skip
                    if not edge_b:
                        best = lev
                elif abs(lev - cur) < abs(best - cur):
                    best = lev
            # the commanded input: a point of the window inside the level's rounding cell (shrunk
            # by a hair so that the model rounds it to this level); on a flat stretch the far end
            # in the preferred direction (a ramp at the full rate), else the smallest move
            u_lev = u_min + best * step
            c_lo = max(u_lev - (0.5 - SHRINK) * step, w_lo)
            c_hi = min(u_lev + (0.5 - SHRINK) * step, w_hi)
            if c_hi < c_lo:  # the window is outside the table: its nearest point
                c_lo = c_hi = min(max(u_lev, w_lo), w_hi)
            if first:
                best_u = u_lev
            elif pref != 0.0 and (n_tied > 1 or best == cur):
                best_u = c_hi if pref > 0.0 else c_lo
            else:
                best_u = min(max(u_prev, c_lo), c_hi)
            commit(k, best, (k + 1) % FLUSH_EVERY == 0, a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10)
            out_u[k] = best_u
            out_y[k] = ys[best]
            out_level[k] = best
            out_calls[k] = hi - lo + 1
            out_flags[k] = LIMITED if (target < y_min or target > y_max) else 0
            u_prev = best_u
        return u_prev

    return loop


rate_limited180 = make_rate_limited_loop(evaluate180, commit180)
rate_limited90 = make_rate_limited_loop(evaluate90, commit90)
rate_limited90_ei = make_rate_limited_loop(evaluate90_ei, commit90)
rate_limited_sma = make_rate_limited_loop(evaluate_sma, commit_sma)

#: the rate-limited loop for each model binding's bisection loop
RATE_LIMITED_LOOPS = {
    invert180: rate_limited180,
    invert90: rate_limited90,
    invert90_ei: rate_limited90_ei,
    invert_sma: rate_limited_sma,
}
