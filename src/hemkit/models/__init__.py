"""HEM models: ferroelectric 180-degree and 90-degree, SMA; the model contract (base.py)."""

from .base import METHODS, HemState, HysteresisModel, HysteresisResponse, ModelContract
from .ferro90 import Ferroelectric90
from .ferro180 import Ferroelectric180
from .realtime import TableStepper
from .sma import ShapeMemoryAlloy, SmaThermalState, ThermalShapeMemoryAlloy
from .threshold import SlowInputFerroelectric180, ThresholdState

__all__ = [
    "METHODS",
    "Ferroelectric90",
    "Ferroelectric180",
    "HemState",
    "HysteresisModel",
    "HysteresisResponse",
    "ModelContract",
    "ShapeMemoryAlloy",
    "SlowInputFerroelectric180",
    "TableStepper",
    "ThresholdState",
    "SmaThermalState",
    "ThermalShapeMemoryAlloy",
]
