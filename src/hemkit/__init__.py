"""hemkit: the Homogenized Energy Model of hysteretic smart-material actuators.

Forward models of ferroelectric (PZT) actuators with 180- and 90-degree switching
(McMahan, *Control Applications for Smart Systems Exhibiting Hysteretic
Nonlinearities*, Ch. 2), their numerics and the exact periodic benchmark.
"""

from . import calibrate  # noqa: E402  (hemkit.calibrate: fits, DRAM, prediction bands)
from ._warmup import warmup
from .classical import PrandtlIshlinskii, PreisachModel  # noqa: E402
from .controllers.optimal import ControlParameterization, RodStrainPlant, TrackingProblem, solve_tracking
from .exceptions import HemkitError, HemkitWarning, InversionError, ParameterError
from .grid import Grid, LognormalMixture, NormalMixture, TabulatedDensity, build_grid, quadrature
from .inverse import InverseCompensator, InverseResponse, invert, worst_case_forward_calls  # noqa: E402
from .models import (
    METHODS,
    Ferroelectric90,
    Ferroelectric180,
    HemState,
    HysteresisModel,
    HysteresisResponse,
    ModelContract,
    ShapeMemoryAlloy,
    SlowInputFerroelectric180,
    SmaThermalState,
    TableStepper,
    ThermalShapeMemoryAlloy,
    ThresholdState,
)
from .params import (
    ActuatorParams,
    DensityParams,
    Ferro90Material,
    Ferro180Material,
    GridParams,
    InputParams,
    Preset,
    SmaDensityParams,
    SmaInputParams,
    SmaMaterial,
    SmaThermalParams,
    list_presets,
    load_preset,
)

__version__ = "0.2.0"

# Chapter 4 control: actuators, the closed loop, sliding-mode controllers
from .actuators import LinearActuator, NanopositioningStage, RodActuator  # noqa: E402

# Sec. 4.5: the SMA bender, its observer, PI and sliding mode control
from .bender import BenderExperiment, HeatBalance, SmaBender, make_experiment  # noqa: E402
from .controllers import (  # noqa: E402  # noqa: E402
    BenderSlidingModeController,
    BoundaryLayerController,
    PIController,
    SlidingModeController,
    SuperTwistingController,
    TemperatureObserver,
    estimate_e_max,
    sinusoid_feasibility,
    tune_pi,
)
from .loop import ClosedLoopResponse, simulate_closed_loop  # noqa: E402

__all__ = [
    "METHODS",
    "ActuatorParams",
    "DensityParams",
    "Ferro90Material",
    "Ferro180Material",
    "Ferroelectric90",
    "Ferroelectric180",
    "Grid",
    "GridParams",
    "HemState",
    "HemkitError",
    "HemkitWarning",
    "HysteresisModel",
    "HysteresisResponse",
    "InputParams",
    "InverseCompensator",
    "InverseResponse",
    "InversionError",
    "LognormalMixture",
    "NormalMixture",
    "ParameterError",
    "ShapeMemoryAlloy",
    "SlowInputFerroelectric180",
    "SmaDensityParams",
    "SmaInputParams",
    "SmaMaterial",
    "Preset",
    "TableStepper",
    "TabulatedDensity",
    "ThresholdState",
    "__version__",
    "build_grid",
    "invert",
    "list_presets",
    "load_preset",
    "quadrature",
    "warmup",
    "worst_case_forward_calls",
    "SmaThermalParams",
    "SmaThermalState",
    "ThermalShapeMemoryAlloy",
    "LinearActuator",
    "NanopositioningStage",
    "RodActuator",
    "BoundaryLayerController",
    "SlidingModeController",
    "SuperTwistingController",
    "estimate_e_max",
    "sinusoid_feasibility",
    "ClosedLoopResponse",
    "simulate_closed_loop",
    "PrandtlIshlinskii",
    "PreisachModel",
    "ControlParameterization",
    "RodStrainPlant",
    "TrackingProblem",
    "solve_tracking",
    "calibrate",
    "BenderExperiment",
    "HeatBalance",
    "SmaBender",
    "make_experiment",
    "BenderSlidingModeController",
    "PIController",
    "TemperatureObserver",
    "tune_pi",
    "ModelContract",
]
