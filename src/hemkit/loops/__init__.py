"""Loops: a plant, its hysteresis model and a controller run together over time.

What lives here
---------------
- :mod:`~hemkit.loops.sliding_mode`: the sampled-data loop of seed Chapter 4
  (:func:`simulate_closed_loop`; the rod, the table-driven 90-degree plant, the inverse
  compensator and a sliding-mode law) and :func:`build_sliding_mode_models`, which builds the
  plant/inverse/rod triple from any 90-degree preset (it stays here, not in ``reproduce``,
  because the control spec and ``hemkit control`` use it for every preset, not only the seed's).
- :mod:`~hemkit.loops.response`: :class:`ClosedLoopResponse`, the loop's result;
  ``loops._python_engine``: the same loop step by step in Python (``engine='python'``).
- :mod:`~hemkit.loops.spec`: the loop from a TOML specification (``hemkit control``).
- :mod:`~hemkit.loops.adaptive`: the Chapter 5 adaptive loop (:func:`simulate_adaptive`).
- :mod:`~hemkit.loops.bender`: the simulated SMA-bender laboratory of seed sec. 4.5
  (:class:`BenderExperiment`, :func:`make_experiment`), its reference signals and metrics.

What it may import
------------------
Plants (``hemkit.plants``), models, inverses, controllers and kernels. Nothing below imports
a loop: plants and controllers never do, and ``reproduce`` sits above the loops. The seed's own
set-ups are in ``hemkit.reproduce`` (e.g. ``reproduce.ch5.seed_ch5_setup``).

Names are loaded on first use (``import hemkit.loops`` compiles nothing).
"""

from __future__ import annotations

from .._lazy import attach

_EXPORTS = {
    "sliding_mode": ("COUPLINGS", "KernelPlan", "build_sliding_mode_models", "simulate_closed_loop"),
    "response": ("ClosedLoopResponse",),
    "spec": ("LAWS", "load_control_spec", "simulate_from_spec"),
    "adaptive": ("AdaptiveResponse", "SineReference", "regressor_gram", "simulate_adaptive"),
    "bender": ("BenderExperiment", "make_experiment", "tracking_metrics"),
}

__all__ = sorted(name for names in _EXPORTS.values() for name in names)

__getattr__, __dir__ = attach(__name__, _EXPORTS)
