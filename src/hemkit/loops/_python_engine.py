"""The sampled-data loop of :mod:`hemkit.loops.sliding_mode` step by step in Python (any controller).

``engine='python'`` of :func:`~hemkit.loops.sliding_mode.simulate_closed_loop`: the same loop
as the compiled ``_kernels.closedloop.closed_loop90`` (same order of operations, same flags),
with the plant a :class:`~hemkit.models.TableStepper`, the inverse an
:class:`~hemkit.inverse.InverseCompensator` (cold bisection) and the controller any object
with ``reset``/``step`` (and ``snapshot``/``restore`` for the implicit coupling).
"""

from __future__ import annotations

import numpy as np

from .._kernels import closedloop as _k
from .._kernels.cells import quantize as _quantize
from ..exceptions import ParameterError


def arrays(n):
    """The loop's per-step outputs, by the names ``simulate_closed_loop`` reads."""
    return {"y": np.empty(n), "eps": np.empty(n), "field": np.empty(n), "u": np.empty(n), "s": np.empty(n),
            "iter": np.zeros(n, dtype=np.int64), "flags": np.zeros(n, dtype=np.uint8),
            "evals": np.zeros(n, dtype=np.int64)}  # fmt: skip


def run_python(plant, xs_p, inv, xs_i, controller, a):
    """The loop over ``a['t']``; ``xs_p``/``xs_i`` end in the final plant/inverse states."""
    from ..inverse import InverseCompensator
    from ..models import TableStepper

    n = a["t"].size
    out = arrays(n)
    needs_snapshots = a["implicit"] and a["delay"] == 0
    if needs_snapshots and not (hasattr(controller, "snapshot") and hasattr(controller, "restore")):
        raise ParameterError(
            "the implicit coupling evaluates the controller at trial outputs: it needs snapshot() and "
            "restore() (derive from hemkit.controllers.ControllerBase) or use coupling='explicit'"
        )
    stepper = TableStepper(plant, xs_p)
    comp = InverseCompensator(inv, initial_state=xs_i, output="strain", exact=a["exact"])
    q = plant.table.inputs
    phi, gam, c_out, cb, x = a["lti"]
    x = x.copy()
    e_held = a["e0"]
    lev, clamp_held = _quantize(e_held, q.minimum, q.inverse_step, q.n_levels, q.rounding_code)
    i_strain = plant.output_names.index("strain")
    a0, b0 = plant.affine_output(stepper.snapshot())
    out["y"][0] = a["y0"]
    out["eps"][0] = float(a0[i_strain] + b0[i_strain] * e_held)
    out["field"][0] = e_held
    out["u"][0] = out["s"][0] = np.nan
    held = (np.nan, np.nan, e_held, lev, clamp_held)
    for k in range(n - 1):
        flags = iters = evals = 0
        ax = phi @ x
        y_free = float(c_out @ ax)  # y_{k+1} = C Phi x_k + cb eps_{k+1}, as the kernel
        if k % a["every"] == 0:
            held, flags, iters, evals = _update(k, y_free, cb, out, stepper, comp, controller, q, a)
        u_held, s_held, e_held, lev, clamp_held = held
        eps = float(stepper.step(e_held)[1])
        if clamp_held:
            flags |= _k.F_CLAMPED
        out["eps"][k + 1] = eps
        out["y"][k + 1] = y_free + cb * eps
        x = ax + gam * eps
        out["field"][k + 1] = e_held
        out["u"][k + 1] = u_held
        out["s"][k + 1] = s_held
        out["iter"][k + 1] = iters
        out["flags"][k + 1] = flags
        out["evals"][k + 1] = evals
    xs_p.fractions[...] = stepper.snapshot().fractions
    xs_i.fractions[...] = comp.snapshot()[0].fractions
    out["x"] = x
    return out


def _update(k, y_free, cb, out, stepper, comp, controller, q, a):
    """One control update at step k -> k+1: ((u, s, E, level, clamped), flags, iterations, evaluations).

    Explicit: one evaluation of the controller, the inverse and a trial plant step. Implicit:
    the fixed-point (or secant) iteration on y_{k+1} from y_k, each trial from the committed
    plant, inverse and controller states (restored between trials), stopped at convergence, at
    a cycle (fixed point only) or at ``max_iter``; the last trial is kept.
    """
    t, yd, dyd, nz = a["t"], a["yd"], a["dyd"], a["nz"]
    implicit, delay = a["implicit"], a["delay"]
    flags = _k.F_UPDATE
    iters = evals = 0
    kc = k + 1 if implicit else k
    snaps = (stepper.snapshot(), comp.snapshot(), controller.snapshot() if implicit else None)
    aw = bool(getattr(controller, "anti_windup", False)) and hasattr(controller, "snapshot")
    pre = controller.snapshot() if aw else None
    yj, y_prev, r_prev, converged = out["y"][k], 0.0, 0.0, False
    ring = []
    for it in range(a["max_iter"]):
        if it > 0:
            stepper.restore(snaps[0])
            comp.restore(snaps[1])
            controller.restore(snaps[2])
        meas = yj + nz[kc] if delay == 0 and implicit else out["y"][max(kc - delay, 0)] + nz[kc]
        u, info = controller.step(float(t[kc]), np.array([yd[kc], dyd[kc]]), float(meas))
        e_i = comp.step(u)
        last = comp.last
        evals += last["forward_calls"] + (1 if implicit and delay == 0 else 0)
        lev_p, clamp = _quantize(e_i, q.minimum, q.inverse_step, q.n_levels, q.rounding_code)
        e_app = q.minimum + lev_p * q.step if a["quantize_field"] else e_i
        iters = it + 1
        chosen = (u, info.get("surface", np.nan), e_app, lev_p, clamp)
        if not implicit or delay > 0:  # one input, no trial output needed (as the kernel)
            converged = True
            break
        # trial plant step from the committed state (restored above on retries)
        st_snap = stepper.snapshot()
        eps = float(stepper.step(e_app)[1])
        stepper.restore(st_snap)
        y_new = y_free + cb * eps
        r = y_new - yj
        if abs(r) <= a["xtol"] + a["rtol"] * abs(y_new):
            converged = True
            break
        ring = ([yj] + ring)[: _k.N_RING]
        if not a["secant"] and y_new in ring:
            flags |= _k.F_CYCLE
            break
        y_next = yj - r * (yj - y_prev) / (r - r_prev) if a["secant"] and it > 0 and r != r_prev else y_new
        y_prev, r_prev, yj = yj, r, y_next
    if not converged:
        flags |= _k.F_NOT_CONVERGED
    if last["infeasible"]:
        flags |= _k.F_INFEASIBLE
        if aw:  # conditional integration, as the kernel: y1 and v keep their previous values
            st_c = controller.snapshot()
            st_c[:2] = pre[:2]
            controller.restore(st_c)
    if last["nonmonotone"]:
        flags |= _k.F_NONMONOTONE
    return chosen, flags, iters, evals
