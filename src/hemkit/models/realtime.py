"""Low-overhead real-time stepping of table-driven models.

:meth:`HysteresisModel.step` validates, copies the state and allocates on every call
(~10-20 µs). :class:`TableStepper` keeps its state in preallocated arrays and makes one
compiled call per step (quantize, table step, output integral) for control loops at
tens to hundreds of kHz. It runs the same ``step*_table`` kernels as ``simulate``.
"""

from __future__ import annotations

import math

import numpy as np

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
    (1, 0.3097)
    """

    def __init__(self, model: HysteresisModel, initial_state="poled"):
        if getattr(model, "table", None) is None or not hasattr(model, "table_stepper"):
            raise ParameterError("TableStepper needs a table-driven model (build it with table=...)")
        self.model = model
        self._state = model.initial_state(initial_state)
        self._bind()
        self.n_steps = 0
        self.n_clamped = 0

    def _bind(self) -> None:
        self._advance = self.model.table_stepper(self._state)

    def step(self, u: float):
        """Apply input ``u`` [V/m] for one step; return the output(s) at the new time.

        Returns P [C/m^2] (180-degree) or (P, strain) (90-degree).
        """
        if not isinstance(u, float):  # float and np.float64 pass without a call
            u = _as_float(u)
        if not math.isfinite(u):
            raise ParameterError(f"u must be finite, got {u!r}")
        self.n_steps += 1
        clamped, y = self._advance(u, self.n_steps)
        self.n_clamped += clamped
        return y

    def snapshot(self) -> HemState:
        """A copy of the current state."""
        return self._state.copy()

    def restore(self, state: HemState) -> None:
        """Replace the internal state by a copy of ``state``."""
        self._state = self.model.initial_state(state)
        self._bind()


def _as_float(u) -> float:
    """One real number from ``u`` (a Python or NumPy scalar, or a 0-d array), else ParameterError."""
    if isinstance(u, bool | str | bytes) or np.ndim(u) != 0:
        raise ParameterError(f"u must be one real number (the input [V/m]), got {u!r}")
    try:
        return float(u)
    except (TypeError, ValueError):
        raise ParameterError(f"u must be one real number (the input [V/m]), got {u!r}") from None
