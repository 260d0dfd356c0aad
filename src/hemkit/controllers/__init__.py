"""Controllers for hemkit's closed loops (seed Chapters 4-6).

Optimal (open-loop) control under uncertainty lives in :mod:`hemkit.controllers.optimal`.

Every controller follows :class:`~hemkit.controllers.base.Controller`: ``reset()`` and
``step(t, reference, measurement) -> (u, info)``.
"""

from .adaptive import (
    AdaptiveController,
    AdaptiveResponse,
    AdaptiveStage,
    MixtureBasis,
    SineReference,
    simulate_adaptive,
)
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
from .optimal import ControlParameterization, RodStrainPlant, TrackingProblem, solve_tracking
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
