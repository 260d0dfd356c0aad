"""Controllers: the feedback and open-loop laws acting on a plant."""

from .optimal import ControlParameterization, RodStrainPlant, TrackingProblem, solve_tracking  # noqa: F401
