"""Rate-limited inverse: inputs an actuator can follow (heating and cooling rate limits).

The bisection inverse (:func:`hemkit.inverse.invert`) picks, per step, any level of the
quantized input set; for the SMA temperature inverse that commands temperature jumps of tens of
kelvin and frequent reversals where the strain is flat in T (inside the hysteresis band), which
no heater or passive cooling follows. :func:`invert_rate_limited` restricts each step's search to
the levels reachable from the previous one within the step,

    T_k in [T_{k-1} - r_cool dt_k, T_{k-1} + r_heat dt_k] (rounded down to whole levels),

evaluates every level of that window one step ahead (read-only, through the model's inverse
binding) and commits the one whose output is closest to the target (ties: the smallest move).
The dense window needs no monotonicity, so it needs no monotone range either.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from .._kernels import rate_limited as _k
from .._validate import as_finite_array, check_finite, check_positive, check_timepts
from ..exceptions import HemkitWarning, ParameterError
from ..models.base import HemState

__all__ = ["RateLimitedInverseResponse", "count_reversals", "invert_rate_limited"]


def count_reversals(inputs) -> int:
    """Number of changes of direction of a signal (steps without change are skipped).

    Examples
    --------
    >>> count_reversals([0, 1, 2, 2, 1, 0, 1])       # up, (hold), down, up
    2
    """
    d = np.diff(np.asarray(inputs, dtype=float))
    s = np.sign(d[d != 0.0])
    return int(np.count_nonzero(s[1:] != s[:-1]))


@dataclass(frozen=True)
class RateLimitedInverseResponse:
    """Result of :func:`invert_rate_limited`.

    Attributes
    ----------
    timepts, targets, inputs, outputs : ndarray, shape (n_times,)
        Times [s], desired outputs, the commanded input (sample 0: the initial input, or the
        first step's where none was given) and the model's output under it.
    levels : ndarray of int, shape (n_times,)
    forward_calls : ndarray of int, shape (n_times,)
        Levels evaluated per step (the window size).
    limited : ndarray of bool, shape (n_times,)
        The target lay outside the outputs reachable within the step (rate limit or range).
    heating_rate, cooling_rate : float
        The limits [input unit / s].
    """

    timepts: np.ndarray
    targets: np.ndarray
    inputs: np.ndarray
    outputs: np.ndarray
    levels: np.ndarray
    forward_calls: np.ndarray
    limited: np.ndarray
    heating_rate: float
    cooling_rate: float
    final_state: HemState = field(repr=False)
    output_name: str = ""
    input_name: str = ""

    @property
    def residuals(self) -> np.ndarray:
        """The output minus the target (sample 0: the initial state's output)."""
        return self.outputs - self.targets

    @property
    def rms_error(self) -> float:
        """RMS of the residuals over the inverted steps (1:)."""
        return float(np.sqrt(np.mean(self.residuals[1:] ** 2)))

    @property
    def max_abs_error(self) -> float:
        """Largest |residual| over the inverted steps."""
        return float(np.abs(self.residuals[1:]).max())

    @property
    def reversals(self) -> int:
        """Changes of direction of the commanded input (:func:`count_reversals`)."""
        return count_reversals(self.inputs)

    @property
    def max_rate(self) -> tuple[float, float]:
        """(largest rise rate, largest fall rate) of the commanded input [unit / s], both >= 0."""
        r = np.diff(self.inputs) / np.diff(self.timepts)
        return float(max(r.max(), 0.0)), float(max(-r.min(), 0.0))


def _nearest_level(q, u: float) -> int:
    return int(np.clip(np.rint((u - q.minimum) / q.step), 0, q.n_levels - 1))


def invert_rate_limited(model, timepts, targets, *, heating_rate: float, cooling_rate: float | None = None,
                        initial_state=None, initial_input: float | None = None, output: str | None = None,
                        stress=None, ytol: float | None = None) -> RateLimitedInverseResponse:  # fmt: skip
    """Track ``targets`` with inputs that rise and fall no faster than the given rates.

    Parameters
    ----------
    model : a table-driven model with an inverse binding (``ShapeMemoryAlloy(table='rates')``)
    timepts : array_like, shape (n_times,)
        Times [s].
    targets : array_like, shape (n_times,)
        Desired outputs; ``targets[0]`` is not inverted (set by the initial state).
    heating_rate : float
        Largest rise of the input per second (> 0) [K/s for the SMA temperature].
    cooling_rate : float, optional
        Largest fall per second (> 0); default ``heating_rate``. Passive cooling of an SMA wire
        is typically the slower of the two.
    initial_state : optional
        As for :meth:`~hemkit.models.base.HysteresisModel.simulate`.
    initial_input : float, optional
        The input before the first step (its nearest level); the first step is limited from
        it. Default: the first step may choose any level.
    output : str, optional
        Default the model's last output (the SMA strain).
    stress : float or array_like, optional
        SMA: the tabulated stress [Pa] (constant or one per sample).
    ytol : float, optional
        Outputs closer than this count as equal (default 1e-6 of the largest |target|). Where
        the closest candidates tie -- the output is flat in the input, as inside the SMA
        hysteresis band -- the input moves towards the target at the full rate (standing still
        cannot get closer); other ties keep the smallest move.

    Returns
    -------
    RateLimitedInverseResponse

    Raises
    ------
    ParameterError
        If the model has no (rate-limited) inverse binding, ``targets`` and ``timepts`` differ in
        length or have fewer than 2 samples, ``output`` is not one of the model's outputs, or the
        other inputs (``stress=``) are missing.

    Notes
    -----
    The commanded input is continuous, u_k in [u_{k-1} - r_cool dt_k, u_{k-1} + r_heat dt_k];
    the model sees its nearest tabulated level, so the candidates are the levels whose rounding
    cell meets the window, each commanded at the window point nearest to it (a slow ramp thus
    crosses one level every du / r seconds). ``resp.inputs`` is the commanded input and
    ``resp.levels`` the level the model saw. The cost per step is the number of candidate levels
    (``resp.forward_calls``). Steps whose target lies outside the window's outputs are
    flagged ``limited`` and warned about once.

    Examples
    --------
    >>> import numpy as np, hemkit as hk
    >>> sma = hk.ShapeMemoryAlloy.from_preset(grid=hk.GridParams(8, 8), table="rates",
    ...     input_set=hk.SmaInputParams(273.0, 420.0, 148, (1e8,)))
    >>> t = 0.5 * np.arange(61)
    >>> y = 0.03 + 0.02 * np.cos(2 * np.pi * t / t[-1])
    >>> r = invert_rate_limited(sma, t, y, heating_rate=4.0, cooling_rate=2.0,
    ...                         initial_state="martensite_plus", stress=1e8)
    >>> rise, fall = r.max_rate
    >>> bool(rise <= 4.0 + 1e-9 and fall <= 2.0 + 1e-9)
    True
    """
    t, y, up_rate, down_rate, output, fixed = _checked_arguments(
        model, timepts, targets, heating_rate, cooling_rate, output, stress
    )
    q = model.inverse_levels()
    state = model.initial_state(initial_state)
    dts = np.diff(t)
    binding = model.inverse_binding(output, state, dts, None if fixed is None else fixed[1:])
    loop = _k.RATE_LIMITED_LOOPS.get(binding.loop)
    if loop is None:
        raise ParameterError(f"no rate-limited inverse for {type(model).__name__}'s inverse binding")
    u0 = math.nan if initial_input is None else check_finite("initial_input", initial_input)
    tol = 1e-6 * float(np.abs(y).max()) if ytol is None else check_positive("ytol", ytol, allow_zero=True)
    # +1/-1: the output rises/falls with the input where it is monotone (the model says)
    direction = float(model.monotone_range(output, None if fixed is None else fixed[1:])[2])
    n = t.size - 1
    out_u, out_y = np.empty(n), np.empty(n)
    levels = np.empty(n, dtype=np.int64)
    calls = np.empty(n, dtype=np.int64)
    flags = np.empty(n, dtype=np.uint8)
    loop(*binding.slots, np.ascontiguousarray(y[1:]), u0, np.ascontiguousarray(dts), up_rate,
         down_rate, q.n_levels, q.minimum, q.step, direction, tol, binding.kc, binding.mc, out_u, out_y,
         levels, calls, flags)  # fmt: skip
    state.previous, state.previous_step = None, 0.0
    resp = _response(model, initial_state, t, y, fixed, q, u0, (out_u, out_y, levels, calls, flags),
                     (up_rate, down_rate), state, output)  # fmt: skip
    limited = resp.limited
    n_lim = int(limited.sum())
    if n_lim:
        warnings.warn(f"{n_lim} target(s) lay outside what the rate limits allow at their step; the "
                      "closest reachable output was returned (flag: resp.limited)", HemkitWarning,
                      stacklevel=2)  # fmt: skip
    return resp


def _checked_arguments(model, timepts, targets, heating_rate, cooling_rate, output, stress):
    """Validated (t, y, heating rate, cooling rate, output name, stress per sample or None)."""
    if not hasattr(model, "inverse_binding"):
        raise ParameterError(f"no inverse for {type(model).__name__}: it has no inverse_binding()")
    t = check_timepts(timepts)
    y = as_finite_array("targets", targets, ndim=1)
    if y.size != t.size:
        raise ParameterError(f"targets has {y.size} samples but timepts has {t.size}; they must match")
    if t.size < 2:
        raise ParameterError("the inverse needs at least 2 samples")
    up_rate = check_positive("heating_rate", heating_rate)
    down_rate = up_rate if cooling_rate is None else check_positive("cooling_rate", cooling_rate)
    output = output or model.output_names[-1]
    if output not in model.output_names:
        raise ParameterError(f"output must be one of {model.output_names}, got {output!r}")
    others = [n for n in model.input_names if n != model.control_input]
    if others and stress is None:
        raise ParameterError(
            f"the {model.control_input} inverse of {type(model).__name__} needs the (constant) "
            f"{', '.join(others)} (argument stress=...)"
        )
    fixed = None
    if stress is not None:
        fixed = np.broadcast_to(as_finite_array("stress", stress), t.shape).astype(float)
    return t, y, up_rate, down_rate, output, fixed


def _response(model, initial_state, t, y, fixed, q, u0, loop_out, rates, state, output):
    """The :class:`RateLimitedInverseResponse` from the kernel loop's outputs (sample 0 added)."""
    out_u, out_y, levels, calls, flags = loop_out
    up_rate, down_rate = rates
    inputs = np.concatenate([[out_u[0] if math.isnan(u0) else u0], out_u])
    x0 = model.initial_state(initial_state)
    first = model.full_inputs(inputs[:2], None if fixed is None else fixed[:2])
    y0 = model.simulate(t[:2], first, x0).output(output)[0]
    limited = np.concatenate([[False], (flags & _k.LIMITED) > 0])
    resp = RateLimitedInverseResponse(
        timepts=t, targets=y, inputs=inputs, outputs=np.concatenate([[y0], out_y]),
        levels=np.concatenate([[levels[0] if math.isnan(u0) else _nearest_level(q, u0)], levels]),
        forward_calls=np.concatenate([[0], calls]), limited=limited, heating_rate=up_rate,
        cooling_rate=down_rate, final_state=state, output_name=output, input_name=model.control_input,
    )  # fmt: skip
    return resp
