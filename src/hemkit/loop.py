"""Old import path of the sampled-data sliding-mode loop; it lives in :mod:`hemkit.loops` (issue 21).

Kept so ``from hemkit.loop import simulate_closed_loop`` and the other engineers' code keep
working; ``hemkit control`` also resolves :func:`simulate_from_spec` through this module.
"""

from .loops.response import ClosedLoopResponse
from .loops.sliding_mode import (
    _ENGINES,
    _METHODS,
    COUPLINGS,
    KernelPlan,
    build_sliding_mode_models,
    simulate_closed_loop,
    warmup_closed_loop,
)
from .loops.spec import _SPEC_KEYS, LAWS, load_control_spec, simulate_from_spec

__all__ = [
    "COUPLINGS",
    "LAWS",
    "ClosedLoopResponse",
    "build_sliding_mode_models",
    "load_control_spec",
    "simulate_closed_loop",
    "simulate_from_spec",
]
_PRIVATE = (_ENGINES, _METHODS, _SPEC_KEYS, KernelPlan, warmup_closed_loop)  # re-exported on purpose
