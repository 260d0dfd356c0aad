"""Inverse compensation: the one inversion entry point for every contract model (seed Ch. 3).

:func:`invert` and the streaming :class:`InverseCompensator` take any model that keeps the
contract (``hemkit.models.base``): table-driven HEM models through their compiled binding
(``bisection.py``), models with an inverse of their own (the classical Prandtl-Ishlinskii and
Preisach models) through it, and any other model through a bisection on its read-only
look-ahead ``step_outputs`` (``contract.py``). :func:`invert_tracking` treats the inversion
as a tracking-control problem on the same compiled model step (``tracking.py``). This package
may import ``hemkit.models`` and ``hemkit._kernels``, never plants, loops or controllers.
Names load on first access.
"""

from __future__ import annotations

from .._lazy import attach

#: module -> the public names it defines (imported on first access)
_EXPORTS = {
    "bisection": (
        "ContractCompensator",
        "InverseCompensator",
        "InverseResponse",
        "invert",
        "worst_case_forward_calls",
    ),
    "rate_limited": ("RateLimitedInverseResponse", "count_reversals", "invert_rate_limited"),
    "tracking": ("TrackingResponse", "invert_tracking"),
}

__all__ = sorted(name for names in _EXPORTS.values() for name in names)  # one list: _EXPORTS

__getattr__, __dir__ = attach(__name__, _EXPORTS)
