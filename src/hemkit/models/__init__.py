"""HEM models: ferroelectric 180-degree and 90-degree."""

from .base import METHODS, HemState, HysteresisModel, HysteresisResponse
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
    "ShapeMemoryAlloy",
    "SlowInputFerroelectric180",
    "TableStepper",
    "ThresholdState",
    "SmaThermalState",
    "ThermalShapeMemoryAlloy",
]
