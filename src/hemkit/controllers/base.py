"""The controller protocol of hemkit's closed loops.

A controller is any object with

- ``reset()``: back to the initial internal state (a run after ``reset()`` repeats exactly);
- ``step(t, reference, measurement) -> (u, info)``: the control at time ``t`` [s] from the
  reference ``(y_d, dy_d/dt)`` and the measured output; ``info`` is a dict of named floats
  (at least ``'surface'`` for sliding-mode laws). ``step`` commits the internal state.

For the implicit coupling of :func:`hemkit.loop.simulate_closed_loop` (the control at t_{k+1}
depends on y_{k+1}) a controller must also offer ``snapshot()`` and ``restore(snap)`` so the
fixed-point iteration can evaluate the law at trial outputs without committing;
:class:`ControllerBase` provides both from an internal state array.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Controller", "ControllerBase"]


@runtime_checkable
class Controller(Protocol):
    """Structural type of a closed-loop controller (see the module docstring).

    Raises
    ------
    TypeError
        If instantiated: a Protocol only describes the methods; implement them (any class
        with ``reset`` and ``step`` is a Controller) or subclass :class:`ControllerBase`.
    """

    def reset(self) -> None:
        """Return to the initial internal state."""

    def step(self, t: float, reference, measurement: float) -> tuple[float, dict]:
        """Control at ``t`` from ``reference = (y_d, dy_d/dt)`` and the measured output."""


class ControllerBase:
    """A controller whose internal state is one float array ``self._state``.

    Subclasses set ``self._initial`` (the state after :meth:`reset`) and implement
    :meth:`step`; :meth:`snapshot`/:meth:`restore` copy the array.
    """

    _initial: np.ndarray = np.zeros(0)

    def reset(self) -> None:
        """Return to the initial internal state."""
        self._state = self._initial.copy()

    def snapshot(self) -> np.ndarray:
        """A copy of the internal state."""
        return self._state.copy()

    def restore(self, snap) -> None:
        """Load a :meth:`snapshot`."""
        self._state = np.array(snap, dtype=np.float64).copy()

    def step(self, t: float, reference, measurement: float) -> tuple[float, dict]:  # pragma: no cover
        """Control at ``t``; subclasses implement it."""
        raise NotImplementedError
