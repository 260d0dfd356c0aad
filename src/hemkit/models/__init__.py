"""HEM models: ferroelectric 180- and 90-degree, SMA, the slow-input threshold model.

What lives here: the model contract every model keeps (``contract.py``), the grid-based HEM machinery
(``base.py``), the kind -> class
registry (``registry.py``) and one module per model; the real-time table stepper
(``realtime.py``). Models may import ``hemkit.params``, ``hemkit.grid``, ``hemkit.rates``,
``hemkit.tables`` and ``hemkit._kernels``, never plants, loops, controllers, the inverse or
calibration. Names load on first access (PEP 562), so ``hemkit.models.registry`` is cheap.
"""

from __future__ import annotations

from .._lazy import attach

#: module -> the public names it defines (imported on first access)
_EXPORTS = {
    "base": ("METHODS", "HysteresisModel"),
    "contract": ("HemState", "HysteresisResponse", "LinearParameter", "ModelContract"),
    "ferro90": ("Ferroelectric90",),
    "ferro180": ("Ferroelectric180",),
    "realtime": ("TableStepper",),
    "registry": ("model_class", "model_kinds", "register_model", "unregister_model"),
    "sma": ("ShapeMemoryAlloy", "SmaThermalState", "ThermalShapeMemoryAlloy"),
    "threshold": ("SlowInputFerroelectric180", "ThresholdState"),
}

__all__ = sorted(name for names in _EXPORTS.values() for name in names)  # one list: _EXPORTS

__getattr__, __dir__ = attach(__name__, _EXPORTS)
