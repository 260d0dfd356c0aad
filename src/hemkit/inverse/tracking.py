"""Inversion as a tracking-control problem (seed Ch. 7's future work).

The HEM is taken as the control system (2.1)-(2.2): the table-driven HEM step
y_{k+1} = g(x_k, u_k) is the plant and the input is chosen to track y*_{k+1}. A one-step-ahead
controller (a safeguarded secant/Newton search from the previous input, the monotone bracket
only as the safeguard, an optional input-rate penalty rho (u_k - u_{k-1})^2) and a
short-horizon predictive variant (horizon N >= 2, the first move chosen among the levels near
the one-step solution by the cost over the horizon with the one-step controller as the
rollout). The kernels (``hemkit._kernels.tracking``) call the model's compiled evaluate/commit
pair, the same one :func:`hemkit.invert` uses. See docs/tracking-inverse.md for the derivation
and the comparison with the bisection inverse.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from .._kernels import inverse as _ki
from .._kernels import tracking as _kt
from .._validate import as_finite_array, check_int, check_timepts
from ..exceptions import HemkitWarning, ParameterError
from ..models.base import HysteresisModel
from .bisection import InverseResponse, _bind, _Plan

__all__ = ["TrackingResponse", "invert_tracking"]

#: the bisection loop of a binding -> (tracking loop, its state slots)
_LOOPS = {
    _ki.invert180: (_kt.track180, _kt.STATE_SLOTS_180),
    _ki.invert180_band: (_kt.track180_band, _kt.STATE_SLOTS_180_BAND),
    _ki.invert90: (_kt.track90, _kt.STATE_SLOTS_90),
    _ki.invert90_ei: (_kt.track90_ei, _kt.STATE_SLOTS_90),
    _ki.invert_sma: (_kt.track_sma, _kt.STATE_SLOTS_SMA),
}


@dataclass(frozen=True)
class TrackingResponse(InverseResponse):
    """Result of :func:`invert_tracking`: the fields of :class:`InverseResponse`, plus the settings.

    ``forward_calls`` counts every full pass over the cells per step except the final commit
    (read-only evaluations, and for ``horizon >= 2`` the rollout's commits), so it compares
    with :func:`hemkit.invert`'s evaluations; ``worst_case_calls`` is the bisection's bound
    ceil(log2(M + 1)) for reference, not a bound of this search.
    """

    rate_penalty: float = 0.0
    horizon: int = 1
    window: int = 0

    @property
    def input_rate_rms(self) -> float:
        """Root mean square of the input increments u_k - u_{k-1} over the inverted steps."""
        du = np.diff(self.inputs[1:])
        return float(np.sqrt(np.mean(du * du))) if du.size else 0.0


def invert_tracking(model: HysteresisModel, timepts, targets, *, initial_state=None,
                    output: str | None = None, input_range=None, exact: bool = True, ytol: float = 0.0,
                    rate_penalty: float = 0.0, horizon: int = 1, window: int = 2,
                    initial_input: float | None = None,
                    stress=None) -> TrackingResponse:  # fmt: skip
    """Track ``targets`` with a one-step-ahead (or short-horizon predictive) controller on the HEM.

    At step k the input minimises J = (y_{k+1} - y*_{k+1})^2 + rho (u_k - u_{k-1})^2 over the
    model's quantized levels (with the in-level correction of the output's affine term); with
    ``horizon`` N >= 2 the sum of J over the next N steps, the first move taken among the
    2 ``window`` + 1 levels around the one-step solution and the later ones from the one-step
    controller. With rho = 0 and N = 1 the result is the exact inverse of :func:`hemkit.invert`
    (the same level on a monotone output), found with fewer evaluations when the input moves
    slowly.

    Parameters
    ----------
    model : table-driven HEM model
        Ferroelectric180, Ferroelectric90 (table-driven) or ShapeMemoryAlloy (table='rates'),
        as for :func:`hemkit.invert`.
    timepts, targets, initial_state, output, input_range, exact, ytol, stress
        As for :func:`hemkit.invert` (``timepts`` [s], ``targets`` in the output's unit).
    rate_penalty : float, default 0
        rho >= 0 [(output unit / input unit)^2, e.g. (C/m^2 / (V/m))^2]: the weight of the
        squared input increment against the squared tracking error. Compare it with s^2, s the
        output's slope dy/du: rho = s^2 halves a step's increment on a linear plant.
    horizon : int, default 1
        N >= 1 steps of the predicted cost (1: one-step-ahead).
    window : int, default 2
        Horizon >= 2 only: first moves considered, the levels within ``window`` of the
        one-step solution.
    initial_input : float, optional
        u_{-1} for the rate penalty of the first step [input unit]; default none (the first
        step is not penalised).

    Returns
    -------
    TrackingResponse

    Raises
    ------
    ParameterError
        A model without a table-driven inverse, mismatched or non-finite targets, rho < 0 or
        not finite, horizon < 1, window < 0, a non-finite ``initial_input``, and the
        conditions of :func:`hemkit.invert`.

    Examples
    --------
    >>> import numpy as np, hemkit as hk
    >>> from hemkit.tables import QuantizedInputs
    >>> from hemkit.inverse.tracking import invert_tracking
    >>> m = hk.Ferroelectric180.from_preset(dt=0.05, table="shifted",
    ...                                     input_set=QuantizedInputs(-2e6, 2e6, 65))
    >>> t = 0.05 * np.arange(40)
    >>> ref = m.simulate(t, 1.5e6 * np.sin(t), "poled").polarization
    >>> r = invert_tracking(m, t, ref, initial_state="poled")
    >>> bool(np.abs(r.residuals[1:]).max() < 1e-3), bool(r.infeasible.any())
    (True, False)
    """
    if not hasattr(model, "inverse_binding"):
        raise ParameterError(f"no tracking inverse for {type(model).__name__}: it has no table-driven "
                             "inverse_binding(); use hemkit.invert")  # fmt: skip
    t = check_timepts(timepts)
    y = as_finite_array("targets", targets, ndim=1)
    if y.size != t.size:
        raise ParameterError(f"targets has {y.size} samples but timepts has {t.size}; they must match")
    if not (isinstance(ytol, (int, float)) and math.isfinite(ytol) and ytol >= 0):
        raise ParameterError(f"ytol must be a finite number >= 0, got {ytol!r}")
    if not (isinstance(rate_penalty, (int, float)) and math.isfinite(rate_penalty) and rate_penalty >= 0):
        raise ParameterError(f"rate_penalty must be a finite number >= 0, got {rate_penalty!r}")
    horizon = check_int("horizon", horizon, minimum=1)
    window = check_int("window", window, minimum=0)
    if initial_input is not None and not (
        isinstance(initial_input, (int, float)) and math.isfinite(initial_input)
    ):
        raise ParameterError(f"initial_input must be a finite number, got {initial_input!r}")
    plan = _Plan(model, output, input_range, exact, ytol, False, 2)
    plan.check_fixed(stress)
    state = model.initial_state(initial_state)
    fixed = (
        None if stress is None else np.broadcast_to(as_finite_array("stress", stress), t.shape).astype(float)
    )
    b = _bind(plan, state, np.diff(t), None if fixed is None else fixed[1:])
    try:
        loop, state_slots = _LOOPS[b.loop]
    except KeyError:
        raise ParameterError(f"no tracking inverse for the binding of {type(model).__name__}") from None
    slots = b.slots
    scratch = np.empty(sum(slots[i].size for i in state_slots) if horizon >= 2 else 0)
    q = plan.levels
    targets_k = np.ascontiguousarray(y[1:])
    n = targets_k.size
    ints = np.zeros(_kt.TI_SIZE, dtype=np.int64)
    ints[[_kt.TI_N_LEVELS, _kt.TI_ROUNDING, _kt.TI_LEV0, _kt.TI_M, _kt.TI_EXACT, _kt.TI_QUANTIZED,
          _kt.TI_HORIZON, _kt.TI_WINDOW, _kt.TI_HAS_U0]] = [
        q.n_levels, q.rounding_code, plan.lev0, plan.m, plan.exact and not b.quantized, b.quantized,
        horizon, window, initial_input is not None]  # fmt: skip
    flts = np.zeros(_kt.TF_SIZE)
    flts[[_kt.TF_U_MIN, _kt.TF_STEP, _kt.TF_DIRECTION, _kt.TF_TOL, _kt.TF_RHO, _kt.TF_U0]] = [
        q.minimum, q.step, plan.direction, plan.tol, float(rate_penalty),
        0.0 if initial_input is None else float(initial_input)]  # fmt: skip
    hist = np.full(2, -1, dtype=np.int64)
    u = np.empty(n)
    yo = np.empty(n)
    calls = np.empty(n, dtype=np.int64)
    flags = np.empty(n, dtype=np.uint8)
    levels = np.empty(n, dtype=np.int64)
    loop(*slots, targets_k, ints, flts, b.kc, b.mc, hist, scratch, u, yo, calls, flags, levels)
    state.previous, state.previous_step = None, 0.0
    inputs = np.concatenate([[u[0] if n else q.minimum], u])
    x0 = model.initial_state(initial_state)
    first = model.full_inputs(inputs[:2], None if fixed is None else fixed[:2])
    y0 = model.simulate(t[:2], first, x0).output(plan.output)[0]
    fl = np.concatenate([[0], flags])
    resp = TrackingResponse(
        timepts=t, targets=y, inputs=inputs, outputs=np.concatenate([[y0], yo]),
        forward_calls=np.concatenate([[0], calls]), infeasible=(fl & _ki.INFEASIBLE) > 0,
        nonmonotone=(fl & _ki.NONMONOTONE) > 0, exact=(fl & _ki.EXACT) > 0,
        levels=np.concatenate([[levels[0] if n else 0], levels]), final_state=state,
        output_name=plan.output, input_name=plan.input_name, worst_case_calls=plan.worst,
        rate_penalty=float(rate_penalty), horizon=horizon, window=window if horizon >= 2 else 0,
    )  # fmt: skip
    n_bad = int(resp.infeasible.sum())
    if n_bad:
        warnings.warn(f"{n_bad} target(s) were infeasible at their step; the saturating input was "
                      "returned (flag: resp.infeasible)", HemkitWarning, stacklevel=2)  # fmt: skip
    if resp.nonmonotone.any():
        warnings.warn(f"{int(resp.nonmonotone.sum())} step(s) met a non-monotone bracket; the best "
                      "input evaluated was returned (flag: resp.nonmonotone)", HemkitWarning,
                      stacklevel=2)  # fmt: skip
    return resp
