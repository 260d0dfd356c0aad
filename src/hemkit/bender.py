"""The SMA bender, re-exported from its rooms (this module only keeps old import paths working).

- :mod:`hemkit.plants.bender_params`: :class:`HeatBalance`, :func:`wire_heat_balance`,
  :class:`BenderGeometry`, :class:`ExperimentSettings`, the bender presets;
- :mod:`hemkit.plants.bender`: the plant :class:`SmaBender`, :class:`BenderState`,
  :class:`BenderResponse`;
- :mod:`hemkit.loops.bender`: the simulated laboratory :class:`BenderExperiment`
  (:func:`make_experiment`), its records, the reference signals and tracking metrics;
- :mod:`hemkit.calibrate.thermal`: the Bayesian estimation of (h, H, gamma).
"""

from __future__ import annotations

from .calibrate.thermal import (
    ThermalData,
    ThermalPosterior,
    estimate_heat_balance,
    heat_balance_temperature,
    prepare_thermal_data,
    thermal_residuals,
    thermal_sum_of_squares,
)
from .loops.bender import (
    BenderExperiment,
    StepRecord,
    ThermalRecord,
    TrackingMetrics,
    make_experiment,
    sine_reference,
    square_reference,
    tracking_metrics,
)
from .plants.bender import BenderResponse, BenderState, SmaBender
from .plants.bender_params import (
    BenderGeometry,
    ExperimentSettings,
    HeatBalance,
    _bender_dir,
    list_bender_presets,
    load_bender_preset,
    wire_heat_balance,
)

__all__ = [
    "BenderExperiment",
    "BenderGeometry",
    "BenderResponse",
    "BenderState",
    "ExperimentSettings",
    "HeatBalance",
    "SmaBender",
    "StepRecord",
    "ThermalData",
    "ThermalPosterior",
    "ThermalRecord",
    "TrackingMetrics",
    "estimate_heat_balance",
    "heat_balance_temperature",
    "list_bender_presets",
    "load_bender_preset",
    "make_experiment",
    "prepare_thermal_data",
    "sine_reference",
    "square_reference",
    "thermal_residuals",
    "thermal_sum_of_squares",
    "tracking_metrics",
    "wire_heat_balance",
]

_ = _bender_dir  # re-exported for hemkit.cli (the presets listing)
