"""Plants: the physical systems a hysteresis model drives, without any control law.

What lives here
---------------
- :mod:`~hemkit.plants.linear`: :class:`LinearActuator` (dx/dt = F x + G w, y = C x), its
  discretisations and :class:`RodActuator`, the rod of seed eq. (4.3) (Chapter 4's plant).
- :mod:`~hemkit.plants.stage`: :class:`NanopositioningStage`, the stage of eq. (5.2), also
  discretised with the adaptive loop's prediction filter (Chapter 5's plant).
- :mod:`~hemkit.plants.distributed`: :class:`DistributedRod`, the rod as a longitudinal elastic
  continuum (linear finite elements, tip mass/spring/dashpot, HEM eigenstrain on [0, L_p]) and
  its modal reduction (seed Ch. 7 future work; docs/distributed-plant.md).
- :mod:`~hemkit.plants.rod_strain`: :class:`RodStrainPlant`, the rod with the 90-degree strain
  HEM and its discrete adjoint (Chapter 6's plant).
- :mod:`~hemkit.plants.bender`: :class:`SmaBender`, the SMA-wire bender of seed sec. 4.5
  (current in, tip angle out), with its parameters in :mod:`~hemkit.plants.bender_params`
  (heat balance, geometry, presets). ``hemkit.bender`` re-exports the whole bender area.

What it may import
------------------
Parameters, validation, grids, rate laws, models and kernels. A plant never imports a
controller, a loop (``hemkit.loops``), ``uq`` or ``reproduce``; loops import plants.

Names are loaded on first use, so ``import hemkit.plants`` does not compile the adjoint.
"""

from __future__ import annotations

from .._lazy import attach

_EXPORTS = {
    "linear": ("DISCRETIZATIONS", "LinearActuator", "RodActuator", "zoh"),
    "stage": ("AdaptiveStage", "NanopositioningStage", "STAGE_DISCRETIZATIONS", "stage_zoh_matrices"),
    "rod_strain": ("RodStrainPlant", "rod_actuator_coefficients"),
    "distributed": ("DistributedRod",),
    "bender": ("BenderResponse", "BenderState", "SmaBender"),
    "bender_params": ("BenderGeometry", "HeatBalance", "load_bender_preset", "wire_heat_balance"),
}

__all__ = sorted(name for names in _EXPORTS.values() for name in names)

__getattr__, __dir__ = attach(__name__, _EXPORTS)
