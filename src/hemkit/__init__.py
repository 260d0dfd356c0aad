"""hemkit: the Homogenized Energy Model (HEM) of hysteretic smart-material actuators.

After J. A. McMahan, *Control Applications for Smart Systems Exhibiting Hysteretic
Nonlinearities* (the seed dissertation), chapter by chapter:

- Ch. 2, the models: ferroelectric (PZT) 180- and 90-degree switching and the SMA model
  (:class:`Ferroelectric180`, :class:`Ferroelectric90`, :class:`ShapeMemoryAlloy`), their
  rate laws, quadrature grids and integrators, the O(N_c) slow-input threshold model and the
  exact periodic benchmark (``hemkit.exact``); every model keeps one contract
  (``hemkit.models.contract``, checked by :func:`hemkit.testing.check_model`) and is registered by
  kind (``hemkit.models.registry``); classical Prandtl-Ishlinskii and Preisach baselines.
- Ch. 3, inversion: look-up tables (``hemkit.tables``), the bounded bisection inverse
  :func:`invert` and the streaming :class:`InverseCompensator` for every contract model.
- Ch. 4, control: rod and linear actuators, the sampled-data sliding-mode loop
  (:func:`simulate_closed_loop`), trajectory feasibility bounds, and the SMA bender with its
  temperature observer, PI and sliding-mode controllers.
- Ch. 5, adaptive control with a mixture basis of the hysteresis (``hemkit.controllers``).
- Ch. 6, optimal control under parameter uncertainty: polynomial chaos and Monte Carlo
  (``hemkit.uq``), tracking problems and their solver (:func:`solve_tracking`).
- Around the chapters: calibration to measured data (``hemkit.calibrate``), plots
  (``hemkit.plot``, matplotlib only there), the dissertation's figures (``hemkit.reproduce``)
  and the ``hemkit`` command line (``python -m hemkit``).

Importing the package is cheap: names and subpackages load on first use (PEP 562), so
``import hemkit`` pulls in neither numba nor scipy. Call :func:`warmup` to compile every
kernel ahead of timing-sensitive work. hemkit leaves numba's configuration alone unless
``HEMKIT_PREFER_512=1`` opts in to 512-bit vectors (``hemkit._kernels``).
"""

from __future__ import annotations

from ._lazy import attach

# re-exported: the "as" form tells linters so, as __all__ is computed below
from .exceptions import HemkitError as HemkitError
from .exceptions import HemkitWarning as HemkitWarning
from .exceptions import InversionError as InversionError
from .exceptions import ParameterError as ParameterError

__version__ = "0.2.0"

#: module -> the public names it defines (imported on first access)
_EXPORTS = {
    "_warmup": ("warmup",),
    "actuators": (
        "LinearActuator",
        "NanopositioningStage",
        "RodActuator",
    ),
    "bender": (
        "BenderExperiment",
        "HeatBalance",
        "SmaBender",
        "make_experiment",
    ),
    "classical": (
        "PrandtlIshlinskii",
        "PreisachModel",
    ),
    "controllers": (
        "BenderSlidingModeController",
        "BoundaryLayerController",
        "PIController",
        "SlidingModeController",
        "SuperTwistingController",
        "TemperatureObserver",
        "estimate_e_max",
        "sinusoid_feasibility",
        "tune_pi",
    ),
    "controllers.optimal": (
        "ControlParameterization",
        "RodStrainPlant",
        "TrackingProblem",
        "solve_tracking",
    ),
    "grid": (
        "Grid",
        "LognormalMixture",
        "NormalMixture",
        "TabulatedDensity",
        "build_grid",
        "quadrature",
    ),
    "inverse": (
        "InverseCompensator",
        "InverseResponse",
        "TrackingResponse",
        "invert",
        "invert_tracking",
        "worst_case_forward_calls",
    ),
    "loop": (
        "ClosedLoopResponse",
        "simulate_closed_loop",
    ),
    "models": (
        "METHODS",
        "Ferroelectric90",
        "Ferroelectric180",
        "HemState",
        "HysteresisModel",
        "HysteresisResponse",
        "ModelContract",
        "ShapeMemoryAlloy",
        "SlowInputFerroelectric180",
        "SmaThermalState",
        "TableStepper",
        "ThermalShapeMemoryAlloy",
        "ThresholdState",
    ),
    "models.registry": (
        "model_class",
        "register_model",
    ),
    "params": (
        "ActuatorParams",
        "DensityParams",
        "Ferro90Material",
        "Ferro180Material",
        "GridParams",
        "InputParams",
        "Preset",
        "SmaDensityParams",
        "SmaInputParams",
        "SmaMaterial",
        "SmaThermalParams",
        "list_presets",
        "load_preset",
    ),
    "plants.distributed": ("DistributedRod",),
}
#: subpackages and modules reachable as attributes (``hemkit.calibrate``, ``hemkit.rates``, ...)
_SUBMODULES = frozenset(
    {
        "actuators",
        "bender",
        "calibrate",
        "classical",
        "cli",
        "controllers",
        "exact",
        "exceptions",
        "grid",
        "interop",
        "inverse",
        "io",
        "loop",
        "models",
        "params",
        "plot",
        "rates",
        "reproduce",
        "signals",
        "tables",
        "testing",
        "uq",
    }
)

#: the lazily loaded names, the exceptions (imported above), the version and ``hemkit.calibrate``
__all__ = sorted(
    [name for names in _EXPORTS.values() for name in names]
    + ["HemkitError", "HemkitWarning", "InversionError", "ParameterError", "__version__", "calibrate"]
)

__getattr__, __dir__ = attach(__name__, _EXPORTS, _SUBMODULES)
