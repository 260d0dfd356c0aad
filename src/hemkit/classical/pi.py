"""Prandtl-Ishlinskii (PI) operators: play operators, generalised envelopes, exact inverse.

The classical PI operator is y = offset + p0 u + sum_i w_i F_{r_i}[u] with play operators
F_r (backlash with half-width r > 0): z_k = max(u_k - r, min(u_k + r, z_{k-1})). The
generalised form (Al Janaideh, Rakheja and Su 2009) replaces u by monotone envelope
functions in the play: z_k = max(gamma_l(u_k) - r, min(gamma_u(u_k) + r, z_{k-1})), which
gives asymmetric and saturating loops.

The inverse of a classical PI operator with p0 > 0 is again a PI operator (Krejci and Kuhnen
2001): with w_0 = p0, r_0 = 0 and W_j = sum_{i<=j} w_i,

    r'_j = sum_{i<=j} w_i (r_j - r_i),   p0' = 1/p0,   w'_j = -w_j / (W_j W_{j-1}),

and the plays of the inverse start from z'_j = W_j z_j + sum_{i>j} w_i z_i
(z_0 = the current input). Why: on a monotone segment every play either is stuck or follows
u - r_i; the output is then the piecewise-linear initial loading curve
phi(r) = sum_i w_i (r - r_i)^+ of the distance travelled, whose inverse is again
piecewise linear with break points phi(r_j) and slopes 1/W_j, i.e. a PI operator with the
weights above (the slopes telescope: sum_{i<=j} w'_i = 1/W_j).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._kernels import classical as _k
from .._validate import as_finite_array, check_choice, check_finite, check_positive
from ..exceptions import ParameterError
from ._base import ClassicalModel, ClassicalState, signal_keywords

__all__ = ["Envelope", "PrandtlIshlinskii", "check_thresholds"]


def check_thresholds(name: str, thresholds, *, allow_zero: bool = False) -> np.ndarray:
    """Validate a threshold grid: 1-D, finite, > 0 (or >= 0), strictly increasing.

    Raises
    ------
    ParameterError
        If ``thresholds`` is empty, not > 0 (>= 0 with ``allow_zero``), or not strictly increasing.

    Examples
    --------
    >>> check_thresholds("thresholds", [0.1, 0.2])
    array([0.1, 0.2])
    >>> check_thresholds("thresholds", [0.2, 0.1])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    hemkit.exceptions.ParameterError: thresholds must be strictly increasing; thresholds[1] = ...
    """
    r = as_finite_array(name, thresholds, ndim=1)
    if r.size == 0:
        raise ParameterError(f"{name} must hold at least one threshold")
    bad = np.nonzero(r < 0 if allow_zero else r <= 0)[0]
    if bad.size:
        i = int(bad[0])
        bound = ">= 0" if allow_zero else "> 0 (r = 0 is the linear term linear_weight)"
        raise ParameterError(f"{name} must be {bound}; {name}[{i}] = {r[i]!r}")
    steps = np.diff(r)
    if (steps <= 0).any():
        i = int(np.argmax(steps <= 0))
        raise ParameterError(
            f"{name} must be strictly increasing; {name}[{i + 1}] = {r[i + 1]!r} <= {name}[{i}] = {r[i]!r}"
        )
    return r


@dataclass(frozen=True)
class Envelope:
    """Monotone envelope gamma(u) = offset + scale * tanh(rate * (u - center)).

    Parameters
    ----------
    scale : float
        Output half-span (input units of the play, e.g. V/m), > 0.
    rate : float
        Steepness [1/input unit], > 0.
    center : float
        Input at the inflection point (input units).
    offset : float
        gamma at the centre.
    """

    scale: float
    rate: float
    center: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        check_positive("envelope scale", self.scale)
        check_positive("envelope rate", self.rate)
        check_finite("envelope center", self.center)
        check_finite("envelope offset", self.offset)

    def evaluate(self, u):
        """gamma(u) on floats or arrays."""
        return self.offset + self.scale * np.tanh(self.rate * (np.asarray(u, dtype=float) - self.center))

    def invert(self, g):
        """gamma^-1(g) for g strictly inside (offset - scale, offset + scale)."""
        return self.center + np.arctanh((np.asarray(g, dtype=float) - self.offset) / self.scale) / self.rate


class PrandtlIshlinskii(ClassicalModel):
    """Classical or generalised Prandtl-Ishlinskii hysteresis operator.

    Parameters
    ----------
    thresholds : array_like, shape (n,)
        Play half-widths r_i > 0, strictly increasing (input units, e.g. V/m; for the
        generalised form the units of the envelope values).
    weights : array_like, shape (n,)
        Play weights w_i (output units per input unit). NNLS fits give w_i >= 0; the exact
        inverse has negative weights.
    linear_weight : float, default 0
        p0, the weight of the identity (r = 0) term; > 0 for an exact inverse.
    offset : float, default 0
        Constant output offset (output units).
    input_range : (float, float)
        Inputs the model was identified on; inputs outside are counted and warned about.
    loading_envelope, unloading_envelope : Envelope, optional
        gamma_l (ascending branch) and gamma_u (descending branch) of the generalised play;
        both or neither. Default: the classical play (gamma(u) = u).
    dt : float, optional
        Sample time [s] of the streaming API (the operator is rate-independent).
    input_name, input_unit, output_name, output_unit : str
        Signal names for the contract (default field [V/m] -> polarization [C/m^2]).

    Raises
    ------
    ParameterError
        If the weights do not match the thresholds in shape, ``input_range`` is not increasing, only
        one envelope is given, an envelope is not an :class:`Envelope`, a generalised operator has
        no finite ``input_range``, or the envelopes' gap exceeds 2 r_1.

    Examples
    --------
    >>> pi = PrandtlIshlinskii([0.5, 1.0], [0.4, 0.2], linear_weight=1.0, input_range=(-2, 2))
    >>> resp = pi.simulate(np.arange(4.0), [0.0, 2.0, 0.0, -2.0])
    >>> np.round(resp.outputs[0], 3).tolist()
    [0.0, 2.8, 0.4, -2.8]
    >>> inv = pi.inverse()
    >>> s0 = pi.inverse_state(pi.initial_state())
    >>> back = inv.simulate(np.arange(4.0), resp.outputs[0], initial_state=s0)
    >>> np.allclose(back.outputs[0], [0.0, 2.0, 0.0, -2.0])
    True
    """

    integral_names = ("play_sum",)
    _initial_states = ("virgin", "positive", "negative")

    @signal_keywords
    def __init__(
        self,
        thresholds,
        weights,
        *,
        linear_weight: float = 0.0,
        offset: float = 0.0,
        input_range=(-np.inf, np.inf),
        loading_envelope: Envelope | None = None,
        unloading_envelope: Envelope | None = None,
        **signals,
    ):
        self.thresholds = check_thresholds("thresholds", thresholds)
        w = as_finite_array("weights", weights, ndim=1)
        if w.shape != self.thresholds.shape:
            raise ParameterError(
                f"weights must have shape {self.thresholds.shape} like thresholds, got {w.shape}"
            )
        self.play_weights = np.ascontiguousarray(w)
        self.linear_weight = check_finite("linear_weight", linear_weight)
        self.offset = check_finite("offset", offset)
        self.input_range = lo, hi = self._increasing_range(input_range)
        if (loading_envelope is None) != (unloading_envelope is None):
            raise ParameterError("give both loading_envelope and unloading_envelope, or neither")
        for label, env in (
            ("loading_envelope", loading_envelope),
            ("unloading_envelope", unloading_envelope),
        ):
            if env is not None and not isinstance(env, Envelope):
                raise ParameterError(f"{label} must be an Envelope, got {type(env).__name__}")
        self.loading_envelope, self.unloading_envelope = loading_envelope, unloading_envelope
        if loading_envelope is not None:
            if not (np.isfinite(lo) and np.isfinite(hi)):
                raise ParameterError("a generalised PI operator needs a finite input_range")
            grid = np.linspace(lo, hi, 1001)
            gap = loading_envelope.evaluate(grid) - unloading_envelope.evaluate(grid)
            if gap.max() > 2 * self.thresholds[0]:
                raise ParameterError(
                    f"gamma_l(u) - gamma_u(u) reaches {gap.max():.6g} > 2 r_1 = {2 * self.thresholds[0]:.6g} "
                    "on input_range: the generalised play is then not a play; widen thresholds[0]"
                )
        self._set_signals(
            signals,
            thresholds=self.thresholds,
            weights=self.play_weights,
            linear_weight=self.linear_weight,
            offset=self.offset,
            input_range=self.input_range,
            loading_envelope=loading_envelope,
            unloading_envelope=unloading_envelope,
        )

    @property
    def weights(self) -> np.ndarray:
        """Contract weights: the play weights as shape (1, n_thresholds) (read-only view)."""
        w = self.play_weights.reshape(1, -1)
        w.flags.writeable = False
        return w

    def _integrands(self, state) -> np.ndarray:
        return state.values.reshape(1, 1, -1)

    # ------------------------------------------------------------------ properties
    @property
    def generalized(self) -> bool:
        """True for the form with envelope functions."""
        return self.loading_envelope is not None

    @property
    def state_shape(self) -> tuple[int, ...]:
        """Shape of the state's play outputs: (n_thresholds,)."""
        return self.thresholds.shape

    @property
    def n_parameters(self) -> int:
        """Fitted numbers: weights, p0, offset and the envelope parameters; thresholds are a fixed grid.

        A common envelope (the same object on both branches) counts its 4 numbers once.
        """
        env = 0 if not self.generalized else (4 if self.loading_envelope == self.unloading_envelope else 8)
        return self.play_weights.size + 2 + env

    @property
    def has_exact_inverse(self) -> bool:
        """Classical form with p0 > 0 and every partial slope W_j = p0 + w_1 + ... + w_j > 0."""
        if self.generalized or self.linear_weight <= 0:
            return False
        return bool((self.linear_weight + np.cumsum(self.play_weights) > 0).all())

    def __repr__(self) -> str:
        kind = "generalised" if self.generalized else "classical"
        return (
            f"PrandtlIshlinskii({kind}, {self.play_weights.size} plays, r in [{self.thresholds[0]:.4g}, "
            f"{self.thresholds[-1]:.4g}], p0={self.linear_weight:.4g}, offset={self.offset:.4g})"
        )

    # ------------------------------------------------------------------ envelopes
    def _envelopes(self, u: np.ndarray):
        if self.loading_envelope is None:
            return u, u
        return (
            np.ascontiguousarray(self.loading_envelope.evaluate(u)),
            np.ascontiguousarray(self.unloading_envelope.evaluate(u)),
        )

    # ------------------------------------------------------------------ state
    def _named_or_array_state(self, kind) -> ClassicalState:
        r = self.thresholds
        if isinstance(kind, str):
            check_choice("initial state", kind, self._initial_states)
            lo, hi = self.input_range
            if kind == "virgin":
                u0 = 0.0 if lo <= 0.0 <= hi or not np.isfinite(lo + hi) else 0.5 * (lo + hi)
                gl, gr = self._envelopes(np.array([u0]))
                z = np.clip(np.zeros_like(r), gl[0] - r, gr[0] + r)
                return ClassicalState(z, u0, r.size)
            if not (np.isfinite(lo) and np.isfinite(hi)):
                raise ParameterError(f"initial state {kind!r} needs a finite input_range")
            u0 = hi if kind == "positive" else lo
            gl, gr = self._envelopes(np.array([u0]))
            z = gl[0] - r if kind == "positive" else gr[0] + r
            return ClassicalState(np.ascontiguousarray(z), u0, r.size)
        z = as_finite_array("initial state", kind)
        if z.shape != self.state_shape:
            raise ParameterError(
                f"initial state array must have shape {self.state_shape} (one value per play)"
            )
        return ClassicalState(np.ascontiguousarray(z.copy()), float("nan"), r.size)

    # ------------------------------------------------------------------ running
    def _run(self, u, state):
        gl, gr = self._envelopes(u)
        out = np.empty(u.size)
        _k.play_run(gl, gr, self.thresholds, self.play_weights, state.values, out)
        if u.size:
            state.last_input = float(u[-1])
        return out

    def play_outputs(self, inputs, initial_state=None) -> np.ndarray:
        """Every play output F_{r_i}[u](t_k), shape (n_thresholds, n_times) (regressors).

        Parameters
        ----------
        inputs : array_like, shape (n_times,)
        initial_state : optional
            As for :meth:`simulate` (default 'virgin').
        """
        u = np.ascontiguousarray(as_finite_array("inputs", inputs, ndim=1))
        state = self.initial_state(initial_state)
        gl, gr = self._envelopes(u)
        out = np.empty((self.thresholds.size, u.size))
        _k.play_history(gl, gr, self.thresholds, state.values, out)
        return out

    def _eval_candidates(self, c, state):
        gl, gr = self._envelopes(c)
        r = self.thresholds
        z = np.maximum(gl[:, None] - r, np.minimum(gr[:, None] + r, state.values[None, :]))
        return self._linear(c) + z @ self.play_weights

    def initial_loading_curve(self, inputs) -> np.ndarray:
        """Outputs along the initial loading curve (from the 'virgin' state) at ``inputs``.

        For the classical form phi(u) = offset + p0 u + sum_i w_i sign(u) max(|u| - r_i, 0):
        a monotone path from the virgin input 0 to u ends where one step does.
        """
        u = as_finite_array("inputs", inputs).reshape(-1)
        return self._eval_candidates(u, self.initial_state("virgin"))

    def _invert_kernel(self, targets, levels, state, tol, out_u, out_y, calls, flags):
        gl, gr = self._envelopes(levels)
        st, sf = self._search_arrays()
        _k.pi_invert(
            targets,
            levels,
            np.ascontiguousarray(gl),
            np.ascontiguousarray(gr),
            self.thresholds,
            self.play_weights,
            self.linear_weight,
            self.offset,
            state.values,
            tol,
            st,
            sf,
            out_u,
            out_y,
            calls,
            flags,
        )
        if targets.size:
            state.last_input = float(out_u[-1])

    def _check_monotone(self) -> None:
        if self.linear_weight < 0 or (self.play_weights < 0).any():
            raise ParameterError(
                "the bisection inverse needs an output monotone in the input: linear_weight >= 0 and "
                "weights >= 0 (an exact inverse PI operator is inverted through inverse())"
            )

    # ------------------------------------------------------------------ exact inverse
    def inverse(self) -> PrandtlIshlinskii:
        """The exact inverse operator (output -> input) as a PI operator.

        Thresholds r'_j = sum_{i<=j} w_i (r_j - r_i), weights w'_j = -w_j/(W_j W_{j-1}),
        p0' = 1/p0 and offset' = -offset/W_n (the offset enters as a shift of the inverse's
        input). Start its plays from :meth:`inverse_state`.
        """
        if not self.has_exact_inverse:
            raise ParameterError(
                "an exact PI inverse needs the classical form, linear_weight > 0 and every partial "
                "slope p0 + w_1 + ... + w_j > 0; use invert() (bisection) otherwise"
            )
        w_all = np.concatenate([[self.linear_weight], self.play_weights])
        r_all = np.concatenate([[0.0], self.thresholds])
        cum = np.cumsum(w_all)  # W_0 .. W_n
        r_inv = np.array([np.sum(w_all[: j + 1] * (r_all[j] - r_all[: j + 1])) for j in range(1, r_all.size)])
        w_inv = -self.play_weights / (cum[1:] * cum[:-1])
        lo, hi = self.input_range
        if np.isfinite(lo) and np.isfinite(hi):
            y_lo = self.step(lo, self.initial_state("negative"))[0]
            y_hi = self.step(hi, self.initial_state("positive"))[0]
            rng = (min(y_lo, y_hi), max(y_lo, y_hi))
        else:
            rng = (-np.inf, np.inf)
        return PrandtlIshlinskii(
            r_inv,
            w_inv,
            linear_weight=1.0 / self.linear_weight,
            offset=-self.offset / cum[-1],
            input_range=rng,
            dt=self.dt,
            input_name=self.output_names[0],
            input_unit=self.output_units[0],
            output_name=self.input_names[0],
            output_unit=self.input_units[0],
        )

    def inverse_state(self, state: ClassicalState) -> ClassicalState:
        """The state of :meth:`inverse` matching ``state`` of this operator.

        z'_j = W_j z_j + sum_{i>j} w_i z_i + offset (z_0 = the last input, w_0 = p0);
        the state must have seen an input (``last_input`` finite).
        """
        self._check_state(state)
        if not self.has_exact_inverse:
            raise ParameterError("inverse_state needs an operator with an exact inverse (see inverse())")
        if not np.isfinite(state.last_input):
            raise ParameterError("inverse_state needs the last input (state.last_input is NaN)")
        z_all = np.concatenate([[state.last_input], state.values])
        w_all = np.concatenate([[self.linear_weight], self.play_weights])
        n = self.play_weights.size
        zi = np.empty(n)
        for j in range(1, n + 1):
            zi[j - 1] = w_all[: j + 1].sum() * z_all[j] + np.dot(w_all[j + 1 :], z_all[j + 1 :])
        y = self._linear(state.last_input) + float(self.play_weights @ state.values)
        return ClassicalState(zi + self.offset, y, n)
