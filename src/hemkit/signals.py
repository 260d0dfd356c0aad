"""Input signals behind the seed's figures (its fixed input sequences of Chapters 2-3)."""

from __future__ import annotations

import numpy as np

__all__ = ["BIASED_MINOR_LOOP_SEGMENTS", "biased_minor_loops", "creep_signal", "triangle_wave"]

from .exact import triangle_wave

#: (from, to) in MV/m and samples per segment (seed Figs. 3.8(a)-(c), 3.9(a)-(b), Table 3.2)
BIASED_MINOR_LOOP_SEGMENTS = (
    (0, 0.5, 26), (0.5, -0.5, 51), (-0.5, 2, 126), (2, -2, 201), (-2, 0.4, 121), (0.4, -2, 121),
    (-2, 0.6, 131), (0.6, -0.3, 46), (-0.3, 2, 116), (2, -0.7, 136), (-0.7, 1, 86), (1, -0.5, 76),
    (-0.5, 0.5, 51), (0.5, -1.2, 86), (-1.2, -0.6, 31), (-0.6, -2, 71),
)  # fmt: skip


def biased_minor_loops(dt: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """The piecewise-linear biased-minor-loop field: (timepts [s], field [V/m]), 1461 samples.

    Each segment's last sample is dropped except for the final segment (the seed's sequence).

    Examples
    --------
    >>> t, field = biased_minor_loops()
    >>> t.shape, float(field.min()), float(field.max())   # V/m
    ((1461,), -2000000.0, 2000000.0)
    """
    parts = []
    last = len(BIASED_MINOR_LOOP_SEGMENTS) - 1
    for i, (a, b, n) in enumerate(BIASED_MINOR_LOOP_SEGMENTS):
        seg = np.linspace(a, b, n)
        parts.append(seg if i == last else seg[:-1])
    e = 1e6 * np.concatenate(parts)
    return dt * np.arange(e.size), e


def creep_signal(relaxation_time: float, dt: float, amplitude: float = 1.5e6,
                 hold: float = 0.3e6, n_cycles: int = 2) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Ramps of tau/2 between +-amplitude with 10-tau holds at ``hold`` [V/m] (the seed's creep input).

    The ramps are fast against tau, so the phase fractions lag and keep relaxing during the
    holds: the polarization creeps at constant field.

    Examples
    --------
    >>> t, field = creep_signal(relaxation_time=0.01, dt=1e-3)
    >>> float(field.max()), float(field.min())         # V/m, +-amplitude
    (1500000.0, -1500000.0)
    """
    ramp = max(int(round(0.5 * relaxation_time / dt)), 2)  # fast against tau: the state lags
    hold_n = max(int(round(10 * relaxation_time / dt)), 2)
    pieces = []
    for _ in range(n_cycles):
        pieces += [np.linspace(-amplitude, amplitude, ramp), np.linspace(amplitude, hold, ramp),
                   np.full(hold_n, hold), np.linspace(hold, -amplitude, ramp)]  # fmt: skip
    e = np.concatenate(pieces)
    return dt * np.arange(e.size), e
