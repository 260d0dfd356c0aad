"""Old import path of the linear plants; they live in :mod:`hemkit.plants` (issue 21).

Kept so ``from hemkit.actuators import RodActuator`` and the other engineers' code keep working.
"""

from .plants.linear import DISCRETIZATIONS, LinearActuator, RodActuator
from .plants.stage import NanopositioningStage

__all__ = ["DISCRETIZATIONS", "LinearActuator", "NanopositioningStage", "RodActuator"]
