"""Discrete Preisach model: relays on a triangular grid, Everett form, turning-point memory.

Relays R(alpha_i, beta_j), 0 <= j <= i < n, have thresholds on the cell centres of a uniform
grid of n cells over ``input_range``: alpha_i = u_min + (i + 1/2) h, beta_j = u_min +
(j + 1/2) h, h = (u_max - u_min)/n; a relay switches to +1 when u >= alpha and to -1 when
u < beta (a diagonal relay alpha = beta is then a plain step). The output is
y = offset + p0 u + sum_ij mu_ij gamma_ij.

Everett form (Mayergoyz 1991, eqs. 1.88-1.91 in discrete form): with the discrete Everett
function E(a, b) = sum of mu over relays with b < beta <= alpha <= a, the relay sum after
the dominant extrema M_1 > M_2 > ... and m_1 < m_2 < ... is

    sum mu gamma = -E(+inf, -inf) + 2 sum_p [E(M_p, m_{p-1}) - E(M_p, m_p)]

(m_0 = -inf; a running maximum pairs with m = +inf). Only the extrema are stored, so a step
costs O(memory length), not O(relays). The wiping-out property (a new extremum erases all
smaller earlier ones) and congruency (minor loops between the same two inputs are congruent)
follow from this form and are tested as properties.
"""

from __future__ import annotations

import numpy as np

from .._kernels import classical as _k
from .._validate import as_finite_array, check_choice, check_finite, check_int
from ..exceptions import ParameterError
from ._base import ClassicalModel, ClassicalState, signal_keywords

__all__ = ["PreisachModel", "relay_thresholds"]


def relay_thresholds(n_cells: int, input_range) -> tuple[np.ndarray, np.ndarray]:
    """(alpha, beta) of the n (n + 1) / 2 relays, ordered row by row (i, then j <= i).

    Raises
    ------
    ParameterError
        If ``input_range`` is not increasing.

    Examples
    --------
    Two cells on [-1, 1]: three relays (alpha_i >= beta_j) at the cell centres:

    >>> alpha, beta = relay_thresholds(2, (-1.0, 1.0))
    >>> alpha, beta
    (array([-0.5,  0.5,  0.5]), array([-0.5, -0.5,  0.5]))
    """
    n = check_int("n_cells", n_cells, minimum=1)
    lo, hi = (check_finite("input_range", v) for v in input_range)
    if not hi > lo:
        raise ParameterError(f"input_range must be increasing, got {tuple(input_range)!r}")
    h = (hi - lo) / n
    i, j = np.tril_indices(n)
    return lo + (i + 0.5) * h, lo + (j + 0.5) * h


class PreisachModel(ClassicalModel):
    """Discrete Preisach hysteresis model with turning-point memory.

    Parameters
    ----------
    weights : array_like, shape (n, n) lower-triangular, or (n (n + 1) / 2,)
        Relay weights mu_ij (output units), alpha index i (rows) >= beta index j; the
        strictly upper triangle must be zero. NNLS fits give mu >= 0.
    input_range : (float, float)
        (u_min, u_max) of the relay grid (input units); the model is identified there.
    linear_weight : float, default 0
        p0 of the reversible term p0 u (output units per input unit).
    offset : float, default 0
        Constant output offset.
    dt, input_name, input_unit, output_name, output_unit
        As for :class:`~hemkit.classical.PrandtlIshlinskii`.

    Raises
    ------
    ParameterError
        If ``weights`` is neither a square (n, n) array with zeros above the diagonal nor a flat
        triangle of n (n + 1) / 2 values.

    Examples
    --------
    >>> mu = np.tril(np.full((4, 4), 0.1))
    >>> pre = PreisachModel(mu, (-1.0, 1.0))
    >>> resp = pre.simulate(np.arange(4.0), [1.0, -0.1, 0.6, -1.0])
    >>> np.round(resp.outputs[0], 2).tolist()
    [1.0, 0.4, 0.6, -1.0]
    """

    integral_names = ("relay_sum",)
    _initial_states = ("negative", "positive", "demagnetized")

    @signal_keywords
    def __init__(
        self,
        weights,
        input_range,
        *,
        linear_weight: float = 0.0,
        offset: float = 0.0,
        **signals,
    ):
        mu = as_finite_array("weights", weights)
        if mu.ndim == 1:
            n = int(round((np.sqrt(8 * mu.size + 1) - 1) / 2))
            if n * (n + 1) // 2 != mu.size or n < 1:
                raise ParameterError(f"a flat weights vector must hold n (n + 1) / 2 values, got {mu.size}")
            full = np.zeros((n, n))
            full[np.tril_indices(n)] = mu
            mu = full
        if mu.ndim != 2 or mu.shape[0] != mu.shape[1]:
            raise ParameterError(f"weights must be a square (n, n) array or a flat triangle, got {mu.shape}")
        if np.any(np.triu(mu, 1) != 0):
            raise ParameterError(
                "weights above the diagonal (beta > alpha) must be zero: relays need alpha >= beta"
            )
        self.n_cells = mu.shape[0]
        self.relay_weights = mu
        self.alpha, self.beta = relay_thresholds(self.n_cells, input_range)
        lo, hi = (float(v) for v in input_range)
        self.input_range = (lo, hi)
        self.cell_width = (hi - lo) / self.n_cells
        self.linear_weight = check_finite("linear_weight", linear_weight)
        self.offset = check_finite("offset", offset)
        n1 = self.n_cells + 1
        cum = np.zeros((n1, n1))
        cum[1:, 1:] = mu.cumsum(axis=0).cumsum(axis=1)  # cum[a, b] = sum over i < a, j < b
        self._cum = np.ascontiguousarray(cum.reshape(-1))
        self._inv_h = 1.0 / self.cell_width
        self._thr = np.ascontiguousarray(lo + (np.arange(self.n_cells) + 0.5) * self.cell_width)
        i, j = np.tril_indices(self.n_cells)
        self.alpha, self.beta = self._thr[i], self._thr[j]  # the very numbers the memory kernel compares
        self._set_signals(
            signals,
            weights=mu,
            input_range=self.input_range,
            linear_weight=self.linear_weight,
            offset=self.offset,
        )

    @property
    def weights(self) -> np.ndarray:
        """Contract weights: the relay weights mu_ij, shape (n, n), zero above the diagonal."""
        w = self.relay_weights.view()
        w.flags.writeable = False
        return w

    @property
    def weight_vector(self) -> np.ndarray:
        """The relay weights as a flat triangle (row i, then j <= i), shape (n (n + 1) / 2,)."""
        return self.relay_weights[np.tril_indices(self.n_cells)]

    def _integrands(self, state) -> np.ndarray:
        """Relay states gamma_ij in {-1, +1} of the memory, shape (1, n, n) (0 above the diagonal)."""
        n, lo = self.n_cells, self.input_range[0]
        gamma = -np.ones((n, n))
        mem, length = state.values, state.length
        b_prev = 0
        for p in range(0, length, 2):
            a = _k.threshold_count(mem[p], self._thr, lo, self._inv_h, n)
            b = _k.threshold_count(mem[p + 1], self._thr, lo, self._inv_h, n) if p + 1 < length else n
            gamma[:a, b_prev:b] = 1.0
            b_prev = b
        return np.tril(gamma)[None]

    @property
    def state_shape(self) -> tuple[int, ...]:
        """Capacity of the extremum memory: (2 n + 2,)."""
        return (2 * self.n_cells + 2,)

    @property
    def n_parameters(self) -> int:
        """Relay weights + p0 + offset."""
        return self.n_cells * (self.n_cells + 1) // 2 + 2

    def __repr__(self) -> str:
        lo, hi = self.input_range
        return (
            f"PreisachModel({self.n_cells} cells, {self.n_parameters - 2} relays on [{lo:.4g}, {hi:.4g}], "
            f"p0={self.linear_weight:.4g}, offset={self.offset:.4g})"
        )

    # ------------------------------------------------------------------ Everett form
    def everett(self, alpha, beta):
        """Discrete Everett function E(alpha, beta) = sum of mu with beta < beta_j <= alpha_i <= alpha.

        Vectorised over ``alpha`` and ``beta`` (input units); zero where alpha < beta.
        """
        a = np.asarray(alpha, dtype=float)
        b = np.asarray(beta, dtype=float)
        n, n1 = self.n_cells, self.n_cells + 1
        ia = np.searchsorted(self._thr, a, side="right")  # alpha_i <= a
        jb = np.searchsorted(self._thr, b, side="right")  # beta_j <= b: relays j >= jb have beta_j > b
        cum = self._cum.reshape(n1, n1)
        e = cum[ia, n] - cum[ia, jb]
        return np.where(a >= b, e, 0.0)

    # ------------------------------------------------------------------ state
    def _named_or_array_state(self, kind) -> ClassicalState:
        mem = np.zeros(self.state_shape)
        if isinstance(kind, str):
            check_choice("initial state", kind, self._initial_states)
            if kind == "negative":
                return ClassicalState(mem, float("nan"), 0)
            if kind == "positive":
                mem[0] = np.inf
                return ClassicalState(mem, float("nan"), 1)
            state = ClassicalState(mem, float("nan"), 0)
            self._run(self._demagnetizing_inputs(), state)
            return state
        raise ParameterError(
            f"initial state must be one of {', '.join(map(repr, self._initial_states))} or a ClassicalState"
        )

    def _demagnetizing_inputs(self) -> np.ndarray:
        """AC demagnetization from positive saturation: extrema shrinking by a cell onto the centre."""
        lo, hi = self.input_range
        c, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        amps = half * (1.0 - np.arange(self.n_cells + 1) / (self.n_cells + 1))
        seq = np.ravel(np.column_stack([c + amps, c - amps]))
        return np.ascontiguousarray(np.concatenate([[np.inf], seq, [c]]))

    # ------------------------------------------------------------------ running
    def _run(self, u, state):
        out = np.empty(u.size)
        st = np.array([state.length], dtype=np.int64)
        _k.preisach_run(
            u, state.values, st, self._cum, self._thr, self.input_range[0], self._inv_h, self.n_cells, out
        )
        state.length = int(st[0])
        if u.size:
            state.last_input = float(u[-1])
        return out

    def _eval_candidates(self, c, state):
        out = np.empty(c.size)
        lo, n = self.input_range[0], self.n_cells
        for q, v in enumerate(c):
            j = _k.preisach_top(state.values, state.length, v, self._thr, lo, self._inv_h, n)
            out[q] = _k.preisach_sum(state.values, j, v, self._cum, self._thr, lo, self._inv_h, n)
        return self._linear(c) + out

    def relay_states(self, inputs, initial_state=None) -> np.ndarray:
        """Every relay output gamma_ij(t_k) in {-1, +1}, shape (n_relays, n_times) (regressors).

        The relay-by-relay O(relays) reference of the memory algorithm; ``initial_state``
        'negative' (default), 'positive' or 'demagnetized' (the relays run through the AC
        demagnetizing sequence of :meth:`initial_state` first).
        """
        u = np.ascontiguousarray(as_finite_array("inputs", inputs, ndim=1))
        kind = "negative" if initial_state is None else initial_state
        if kind not in ("negative", "positive", "demagnetized"):
            raise ParameterError(
                f"relay_states starts from 'negative', 'positive' or 'demagnetized', got {kind!r}"
            )
        gamma = np.full(self.alpha.size, 1.0 if kind == "positive" else -1.0)
        if kind == "demagnetized":
            pre = self._demagnetizing_inputs()
            _k.preisach_relays(pre, self.alpha, self.beta, gamma, np.empty((self.alpha.size, pre.size)))
        out = np.empty((self.alpha.size, u.size))
        _k.preisach_relays(u, self.alpha, self.beta, gamma, out)
        return out

    def _invert_kernel(self, targets, levels, state, tol, out_u, out_y, calls, flags):
        st = np.array([state.length], dtype=np.int64)
        sst, ssf = self._search_arrays()
        _k.preisach_invert(
            targets,
            levels,
            self.linear_weight,
            self.offset,
            state.values,
            st,
            self._cum,
            self._thr,
            self.input_range[0],
            self._inv_h,
            self.n_cells,
            tol,
            sst,
            ssf,
            out_u,
            out_y,
            calls,
            flags,
        )
        state.length = int(st[0])
        if targets.size:
            state.last_input = float(out_u[-1])

    def _check_monotone(self) -> None:
        if self.linear_weight < 0 or (self.relay_weights < 0).any():
            raise ParameterError("the bisection inverse needs relay weights >= 0 and linear_weight >= 0")
