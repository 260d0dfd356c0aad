"""Controllers for hemkit's closed loops (seed Chapters 4-6).

Optimal (open-loop) control under uncertainty lives in :mod:`hemkit.controllers.optimal`.

Control laws only (issue 21 rooms): plants are in :mod:`hemkit.plants`, loops in
:mod:`hemkit.loops`; a controller never imports a loop. The old names ``AdaptiveStage``,
``AdaptiveResponse``, ``SineReference``, ``simulate_adaptive`` and ``RodStrainPlant`` still
resolve here, on first use.

Every controller follows :class:`~hemkit.controllers.base.Controller`: ``reset()`` and
``step(t, reference, measurement) -> (u, info)``.
"""

from .._lazy import moved
from .adaptive import AdaptiveController, MixtureBasis
from .base import Controller, ControllerBase
from .bender_sliding_mode import BenderSlidingModeController
from .feasibility import (
    FeasibilityResult,
    Inequality,
    ReferenceCheck,
    check_reference,
    reachable_strain_range,
    sinusoid_feasibility,
    strain_bounds,
)
from .observer import TemperatureObserver, observer_gain_limit
from .optimal import ControlParameterization, TrackingProblem, solve_tracking
from .pi import PIController, PITuning, refine_pi, tune_pi
from .sliding_mode import (
    BoundaryLayerController,
    EmaxResult,
    SlidingModeController,
    SuperTwistingController,
    estimate_e_max,
)

__all__ = [
    "AdaptiveController",
    "AdaptiveResponse",
    "AdaptiveStage",
    "MixtureBasis",
    "SineReference",
    "simulate_adaptive",
    "BoundaryLayerController",
    "ControlParameterization",
    "RodStrainPlant",
    "TrackingProblem",
    "solve_tracking",
    "Controller",
    "ControllerBase",
    "EmaxResult",
    "FeasibilityResult",
    "Inequality",
    "ReferenceCheck",
    "SlidingModeController",
    "SuperTwistingController",
    "check_reference",
    "estimate_e_max",
    "reachable_strain_range",
    "sinusoid_feasibility",
    "strain_bounds",
    "BenderSlidingModeController",
    "PIController",
    "PITuning",
    "TemperatureObserver",
    "observer_gain_limit",
    "refine_pi",
    "tune_pi",
]

#: names that moved to plants/ and loops/ in issue 21 (resolved lazily: no import of a loop here)
_MOVED = {
    "AdaptiveStage": "hemkit.plants.stage",
    "RodStrainPlant": "hemkit.plants.rod_strain",
    "AdaptiveResponse": "hemkit.loops.adaptive",
    "SineReference": "hemkit.loops.adaptive",
    "simulate_adaptive": "hemkit.loops.adaptive",
}

__getattr__ = moved(__name__, _MOVED)
