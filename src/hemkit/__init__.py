"""hemkit: the Homogenized Energy Model of hysteretic smart-material actuators.

Forward models of ferroelectric (PZT) actuators with 180- and 90-degree switching
(McMahan, *Control Applications for Smart Systems Exhibiting Hysteretic
Nonlinearities*, Ch. 2), their numerics and the exact periodic benchmark.
"""

from ._warmup import warmup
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
    TableStepper,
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
    list_presets,
    load_preset,
)

__version__ = "0.1.0"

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
    "ModelContract",
]
