"""Small closed-loop set-ups and tolerances shared by the control tests (tiny grids)."""

from __future__ import annotations

import warnings
from functools import lru_cache

import numpy as np

import hemkit as hk
from hemkit.loops.sliding_mode import build_sliding_mode_models

#: the compiled loop vs. the Python loop with the same controller (same kernels, same order)
ENGINE_AGREEMENT = dict(rtol=1e-12, atol=1e-18)
#: the same with an unquantized field: the coupling iteration stops at rtol = 1e-12 (atol in
#: strain, for s near zero; outputs are ~1e-5)
ITERATION_AGREEMENT = dict(rtol=1e-9, atol=1e-15)
#: python-control adapter vs. hemkit's open-loop simulation (the issue's requirement)
INTEROP = dict(rtol=0.0, atol=1e-12)
#: ZOH step vs. an independent matrix exponential
ZOH_VS_EXPM = dict(rtol=1e-12, atol=1e-14)

DT = 1e-4


@lru_cache(maxsize=4)
def models(n=16, control_every=10, inverse_error=0.0):
    """(plant, inverse_model, rod) on an n x n grid."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)  # small table grids truncate nu_I
        return build_sliding_mode_models(grid=hk.GridParams(n, n), dt=DT, control_every=control_every,
                                         inverse_error=inverse_error)  # fmt: skip


def reference(plant, rod, n_steps=400, freq=50.0):
    """A sinusoid inside the small plant's reachable output range; (t, y_d, dy_d)."""
    t = DT * np.arange(n_steps)
    hold = DT * np.arange(30)
    lo = plant.simulate(hold, np.full(30, 0.8e6), "poled").strain[-1]
    hi = plant.simulate(hold, np.full(30, 1.2e6), "poled").strain[-1]
    g = rod.static_gain
    mid, amp = g * 0.5 * (lo + hi), g * 0.25 * (hi - lo)
    w = 2 * np.pi * freq
    return t, mid + amp * np.sin(w * t), amp * w * np.cos(w * t)
