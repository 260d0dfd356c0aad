"""The normalized Bouc-Wen hysteresis model (the piezo-actuator control literature's model).

Ikhouane and Rodellar's normalized form (*Systems with Hysteresis*, Wiley 2007, ch. 2): the
output is y = offset + kappa_x u + kappa_w w with the hysteretic state w in [-1, 1],

    dw/dt = rho (du/dt - sigma |du/dt| |w|^(n-1) w + (sigma - 1) du/dt |w|^n),

rho > 0 (the inverse input scale of the transition), sigma >= 1/2 (the loop's shape), n >= 1
(its sharpness). Unlike the original A, beta, gamma parameterization, these parameters are
identifiable from an input-output record (the original one is over-parameterized: scaling
w by c and (A, beta, gamma) accordingly leaves y unchanged). The model is rate independent;
the kernel integrates dw/du over each input increment (``hemkit._kernels.classical``).
"""

from __future__ import annotations

import numpy as np

from .._kernels import classical as _k
from .._validate import as_finite_array, check_choice, check_finite, check_positive
from ..exceptions import ParameterError
from ._base import ClassicalModel, ClassicalState, signal_keywords

__all__ = ["BoucWen", "fit_bouc_wen"]


class BoucWen(ClassicalModel):
    """Normalized Bouc-Wen model under hemkit's model contract.

    Parameters
    ----------
    rho : float
        rho > 0 [1 / input unit]: the inverse width of the transition (w saturates after an
        input change of a few 1/rho).
    sigma : float
        sigma >= 1/2 [-]: loop shape (sigma = 1/2 makes dw/du = rho on the approach branch).
    n : float
        n >= 1 [-]: sharpness of the transition.
    kappa_w : float
        Hysteretic gain [output unit]. w lags the input like an elasto-plastic spring force
        (its loop against u is clockwise), so the counter-clockwise loops of piezoelectric
        actuators and P-E data have kappa_w < 0 with kappa_x > 0 (y = d u - h in the piezo
        literature); the output is increasing in u if kappa_x + min(kappa_w, 0) 2 sigma rho >= 0
        (dw/du <= 2 sigma rho).
    kappa_x : float, default 0
        Linear gain [output unit / input unit].
    offset : float, default 0
        Output offset [output unit].
    input_range : (float, float)
        Inputs the model was identified on (needed finite by :meth:`invert`).
    dt, input_name, input_unit, output_name, output_unit
        As for :class:`~hemkit.classical.PrandtlIshlinskii`.

    Raises
    ------
    ParameterError
        If ``sigma < 1/2``, ``n < 1`` or ``input_range`` is not an increasing pair.

    Notes
    -----
    Initial states: ``'demagnetized'`` (w = 0 at u = 0, or at the centre of a range without
    0), ``'positive'`` (w = 1 at the top of the range), ``'negative'`` (w = -1 at its bottom),
    or a number w in [-1, 1] at the first input (which then only sets the reference). With
    an infinite range the saturated states also start at the first input.

    Examples
    --------
    >>> bw = BoucWen(rho=2.0, sigma=1.0, n=1.0, kappa_w=1.0, input_range=(-3, 3))
    >>> y = bw.simulate(np.arange(3.0), [0.0, 1.0, 3.0]).outputs[0]
    >>> np.allclose(y, 1 - np.exp(-2 * np.array([0.0, 1.0, 3.0])))  # w = 1 - exp(-rho x), n = 1
    True
    """

    integral_names = ("hysteretic_state",)
    _initial_states = ("demagnetized", "positive", "negative")

    @signal_keywords
    def __init__(
        self,
        rho: float,
        sigma: float,
        n: float,
        kappa_w: float,
        *,
        kappa_x: float = 0.0,
        offset: float = 0.0,
        input_range=(-np.inf, np.inf),
        **signals,
    ):
        self.rho = check_positive("rho", rho)
        self.sigma = check_finite("sigma", sigma)
        if not self.sigma >= 0.5:
            raise ParameterError(f"sigma must be >= 1/2 (a bounded, passive loop), got {sigma!r}")
        self.n = check_finite("n", n)
        if not self.n >= 1.0:
            raise ParameterError(f"n must be >= 1, got {n!r}")
        self.kappa_w = check_finite("kappa_w", kappa_w)
        self.linear_weight = check_finite("kappa_x", kappa_x)
        self.offset = check_finite("offset", offset)
        self.input_range = self._increasing_range(input_range)
        self._set_signals(signals, rho=self.rho, sigma=self.sigma, n=self.n, kappa_w=self.kappa_w,
                          kappa_x=self.linear_weight, offset=self.offset,
                          input_range=self.input_range)  # fmt: skip

    @property
    def kappa_x(self) -> float:
        """The linear gain (the contract's ``linear_weight``)."""
        return self.linear_weight

    @property
    def weights(self) -> np.ndarray:
        """Contract weights: [[kappa_w]] (the output's hysteretic part is kappa_w w)."""
        w = np.array([[self.kappa_w]])
        w.flags.writeable = False
        return w

    def _integrands(self, state) -> np.ndarray:
        return state.values.reshape(1, 1, 1)

    @property
    def state_shape(self) -> tuple[int, ...]:
        """Shape of the state's values: (1,) (the hysteretic variable w)."""
        return (1,)

    @property
    def n_parameters(self) -> int:
        """rho, sigma, n, kappa_w, kappa_x and the offset."""
        return 6

    def __repr__(self) -> str:
        return (
            f"BoucWen(rho={self.rho:.4g}, sigma={self.sigma:.4g}, n={self.n:.4g}, "
            f"kappa_w={self.kappa_w:.4g}, kappa_x={self.linear_weight:.4g}, offset={self.offset:.4g})"
        )

    def _named_or_array_state(self, kind) -> ClassicalState:
        if isinstance(kind, str):
            check_choice("initial state", kind, self._initial_states)
            lo, hi = self.input_range
            if kind == "demagnetized":  # as the PI's virgin state: at u = 0 (or the range's centre)
                u0 = 0.0 if lo <= 0.0 <= hi or not np.isfinite(lo + hi) else 0.5 * (lo + hi)
                return ClassicalState(np.array([0.0]), u0, 1)
            u0 = hi if kind == "positive" else lo  # saturated at the end of the range
            w = 1.0 if kind == "positive" else -1.0
            return ClassicalState(np.array([w]), u0 if np.isfinite(u0) else float("nan"), 1)
        w = float(check_finite("initial state", kind))
        if not -1.0 <= w <= 1.0:
            raise ParameterError(f"a Bouc-Wen state w must lie in [-1, 1], got {w}")
        return ClassicalState(np.array([w]), float("nan"), 1)

    def _state_pair(self, state: ClassicalState) -> np.ndarray:
        return np.array([state.values[0], state.last_input])

    def _run(self, u, state):
        pair = self._state_pair(state)
        w = np.empty(u.size)
        _k.bw_run(u, pair, self.rho, self.sigma, self.n, w)
        state.values[0], state.last_input = pair[0], float(pair[1])
        return self.kappa_w * w

    def hysteretic_states(self, inputs, initial_state=None) -> np.ndarray:
        """The hysteretic state w along ``inputs`` (n_times,), from ``initial_state``."""
        u = np.ascontiguousarray(as_finite_array("inputs", inputs, ndim=1))
        pair = self._state_pair(self.initial_state(initial_state))
        w = np.empty(u.size)
        _k.bw_run(u, pair, self.rho, self.sigma, self.n, w)
        return w

    def _eval_candidates(self, c, state):
        w0, last = float(state.values[0]), state.last_input
        w = np.array([_k.bw_advance(w0, v - last, self.rho, self.sigma, self.n) for v in c])
        return self._linear(c) + self.kappa_w * w

    def _invert_kernel(self, targets, levels, state, tol, out_u, out_y, calls, flags):
        st, sf = self._search_arrays()
        pair = self._state_pair(state)
        if not np.isfinite(pair[1]):  # a named state sits at the input invert() starts from
            pair[1] = 0.5 * (levels[0] + levels[-1])
        _k.bw_invert(targets, levels, self.rho, self.sigma, self.n, self.linear_weight, self.kappa_w,
                     self.offset, pair, tol, st, sf, out_u, out_y, calls, flags)  # fmt: skip
        state.values[0], state.last_input = pair[0], float(pair[1])

    def _check_monotone(self) -> None:
        # 0 <= dw/du <= rho (1 + (2 sigma - 1)) = 2 sigma rho on |w| <= 1 (sigma >= 1/2)
        worst = self.linear_weight + min(self.kappa_w, 0.0) * 2.0 * self.sigma * self.rho
        if self.linear_weight < 0 or worst < 0:
            raise ParameterError(
                "the bisection inverse needs an output increasing in the input: kappa_x >= 0 and "
                f"kappa_x + min(kappa_w, 0) 2 sigma rho >= 0, got {worst:.6g}"
            )


def fit_bouc_wen(
    inputs,
    outputs=None,
    *,
    offset: bool | None = None,
    input_range=None,
    initial_state="demagnetized",
    skip: int = 0,
    starts=None,
    **model_options,
):
    """Identify a normalized Bouc-Wen model: rho, sigma, n by least squares, the gains linearly.

    For fixed (rho, sigma, n) the output offset + kappa_x u + kappa_w w is linear in the gains,
    which are solved exactly (kappa_x >= 0, kappa_w of either sign) inside every outer iteration
    (variable projection); the outer problem runs in log variables rho = e^a,
    sigma = 1/2 + e^b, n = 1 + e^c from a few starts.

    Parameters
    ----------
    inputs, outputs : array_like, shape (n_times,), or a Record as ``inputs``
        As for :func:`~hemkit.classical.fit_pi`.
    offset : bool, optional
        Fit an output offset (default True for arrays, the record's ``Nuisance.offset``).
    input_range : (float, float), optional
        Default the data's range.
    initial_state : str or float, default 'demagnetized'
        w at the first sample (see :class:`BoucWen`).
    skip : int, default 0
        Leading samples left out of the residual.
    starts : sequence of (rho, sigma, n), optional
        Start values; default rho in {3, 10, 30} / (input range), sigma in {0.75, 2}, n = 1.5.

    Returns
    -------
    ClassicalFit
        ``model`` is a :class:`BoucWen`; ``success``, ``message``: the best start's outer solve.

    Raises
    ------
    ParameterError
        If a keyword is unknown (the message lists the valid ones) or the start values violate rho >
        0, sigma > 1/2, n > 1.
    """
    from scipy.optimize import least_squares

    from .identify import _fit_record, _fit_result_state, _solve

    u, y, skip, offset, rng = _fit_record("fit_bouc_wen", model_options, inputs, outputs, offset, skip,
                                          input_range)  # fmt: skip
    span = rng[1] - rng[0]
    unit = BoucWen(1.0, 1.0, 1.0, 1.0, input_range=rng)
    unit.initial_state(initial_state)  # validate once

    def params(theta):
        return float(np.exp(theta[0])), 0.5 + float(np.exp(theta[1])), 1.0 + float(np.exp(theta[2]))

    def linear(theta):
        rho, sigma, n = params(theta)
        w = BoucWen(rho, sigma, n, 1.0, input_range=rng).hysteretic_states(u, initial_state)
        cols = [w[skip:], u[skip:]] + ([np.ones(u.size - skip)] if offset else [])
        lower = [-np.inf, 0.0] + ([-np.inf] if offset else [])
        coef, _ = _solve(cols, y[skip:], lower)
        return coef, np.column_stack(cols) @ coef - y[skip:]

    if starts is None:
        starts = [(r / span, s, 1.5) for r in (3.0, 10.0, 30.0) for s in (0.75, 2.0)]
    best = None
    for rho0, sigma0, n0 in starts:
        if not (rho0 > 0 and sigma0 > 0.5 and n0 > 1.0):
            raise ParameterError(f"starts need rho > 0, sigma > 1/2, n > 1, got {(rho0, sigma0, n0)}")
        theta0 = np.log([rho0, sigma0 - 0.5, n0 - 1.0])
        sol = least_squares(lambda th: linear(th)[1], theta0, method="trf", x_scale=1.0,
                            bounds=(theta0 - 8.0, theta0 + 8.0), diff_step=1e-6)  # fmt: skip
        if best is None or sol.cost < best.cost:
            best = sol
    rho, sigma, n = params(best.x)
    coef, _ = linear(best.x)
    model = BoucWen(rho, sigma, n, coef[0], kappa_x=coef[1], offset=coef[2] if offset else 0.0,
                    input_range=rng, **model_options)  # fmt: skip
    return _fit_result_state(model, u, y, skip, best, initial_state)
