"""Low-overhead real-time stepping of table-driven models.

:meth:`HysteresisModel.step` validates, copies the state and allocates on every call
(~10-20 µs). :class:`TableStepper` keeps its state in preallocated arrays and makes one
compiled call per step (quantize, table step, output integral) for control loops at
tens to hundreds of kHz. It runs the same ``step*_table`` kernels as ``simulate``.
"""

from __future__ import annotations

import math

from .._kernels import ferro90 as _k90
from .._kernels import ferro180 as _k180
from ..exceptions import ParameterError
from .base import HemState, HysteresisModel

__all__ = ["TableStepper"]


class TableStepper:
    """Advance a table-driven model one fixed step per call, state held internally.

    Parameters
    ----------
    model : Ferroelectric180 or Ferroelectric90
        Built with ``table=...`` (and therefore a fixed ``dt``).
    initial_state : str, array or HemState, default 'poled'

    Attributes
    ----------
    n_steps : int
        Steps taken so far.
    n_clamped : int
        Inputs outside the quantized range so far (clamped to the end levels).

    Notes
    -----
    The state is explicit: :meth:`snapshot` returns a copy as a :class:`HemState` and
    :meth:`restore` loads one, so a controller can branch and roll back.

    Examples
    --------
    >>> import hemkit as hk
    >>> m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 64), dt=1e-3, table="shifted")
    >>> s = TableStepper(m, "poled")
    >>> p = s.step(1e5)  # V/m; returns P in C/m^2
    >>> s.n_steps, round(p, 4)
    (1, 0.3016)
    """

    def __init__(self, model: HysteresisModel, initial_state="poled"):
        if getattr(model, "table", None) is None:
            raise ParameterError("TableStepper needs a table-driven model (build it with table=...)")
        self.model = model
        self._state = model.initial_state(initial_state)
        q = model.table.inputs
        self._q = (q.minimum, q.inverse_step, q.n_levels)
        self._offsets = model.table.offsets
        self._coef = model.table.coefficients
        self._w = model._w
        self._bind()
        self.n_steps = 0
        self.n_clamped = 0

    def _bind(self) -> None:
        f = self._state.fractions
        self._views = (f.reshape(-1),) if f.ndim == 2 else (f[0].reshape(-1), f[1].reshape(-1))

    def step(self, u: float):
        """Apply input ``u`` [V/m] for one step; return the output(s) at the new time.

        Returns P [C/m^2] (180-degree) or (P, strain) (90-degree).
        """
        u = float(u)
        if not math.isfinite(u):
            raise ParameterError(f"u must be finite, got {u!r}")
        self.n_steps += 1
        m = self.model
        mn, inv, k = self._q
        if len(self._views) == 1:
            c = self._coef
            s, clamped = _k180.stream_step180(u, mn, inv, k, self._offsets, c[0], c[1],
                                              self._views[0], self._w, self.n_steps)  # fmt: skip
            self.n_clamped += clamped
            return m._output_values(u, s)[0]
        sd, st, clamped = _k90.stream_step90(u, mn, inv, k, self._offsets, self._coef,
                                             self._views[0], self._views[1], self._w,
                                             self.n_steps)  # fmt: skip
        self.n_clamped += clamped
        return m._output_values(u, sd, st)

    def snapshot(self) -> HemState:
        """A copy of the current state."""
        return self._state.copy()

    def restore(self, state: HemState) -> None:
        """Replace the internal state by a copy of ``state``."""
        self._state = self.model.initial_state(state)
        self._bind()
