"""matplotlib figures of hemkit results (the only place matplotlib is imported).

Every function takes result objects, recomputes nothing, and returns a
``matplotlib.figure.Figure`` built without pyplot, so importing this package never changes
the user's matplotlib backend. Axis labels come from the result's input/output names and
units. Names load on first access (PEP 562): ``import hemkit.plot`` imports no matplotlib.
"""

from __future__ import annotations

from .._lazy import attach

#: module -> the figures it defines (imported, with matplotlib, on first access)
_EXPORTS = {
    "adaptive": (
        "plot_adaptive_loops", "plot_adaptive_tracking", "plot_tracking_errors", "plot_weight_error",
    ),
    "baselines": ("plot_compare_creep", "plot_compare_errors", "plot_compare_inverse", "plot_compare_loops"),
    "bender": (
        "plot_bender_errors", "plot_bender_tracking", "plot_parameter_densities", "plot_uncertainty_bound",
    ),
    "calibration": (
        "plot_chains", "plot_fit", "plot_marginals", "plot_pairs", "plot_prediction_bands", "plot_residuals",
    ),
    "control": (
        "plot_chatter_comparison", "plot_closed_loop_field", "plot_closed_loop_hysteresis",
        "plot_inversion_error", "plot_sliding_surface", "plot_tracking",
    ),
    "figures": (
        "plot_benchmark_study", "plot_error_series", "plot_inverse", "plot_loop", "plot_loop_pair",
        "plot_loops", "plot_speed_comparison", "plot_table_memory", "plot_timeseries",
    ),
    "reproduction": (
        "plot_benchmark_time", "plot_error_grid", "plot_exact_loops", "plot_inverse_case",
        "plot_loops_forward_inverse", "plot_sma_isobaric", "plot_sma_isothermal",
    ),
    "uq": (
        "plot_mc_convergence", "plot_optimal_inputs", "plot_relative_error", "plot_sobol",
        "plot_uncertain_tracking",
    ),
}
#: the modules, reachable as attributes too (``hemkit.plot.control``)
_SUBMODULES = frozenset(_EXPORTS) | {"distributed"}

__all__ = sorted(name for names in _EXPORTS.values() for name in names)  # one list: _EXPORTS

__getattr__, __dir__ = attach(__name__, _EXPORTS, _SUBMODULES)
