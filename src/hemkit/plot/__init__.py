"""matplotlib figures of hemkit results (the only place matplotlib is imported).

Every function takes result objects, recomputes nothing, and returns the figure.
"""

from .figures import (
    plot_benchmark_study,
    plot_error_series,
    plot_inverse,
    plot_loop,
    plot_loop_pair,
    plot_speed_comparison,
    plot_table_memory,
    plot_timeseries,
)
from .uq import (
    plot_mc_convergence,
    plot_optimal_inputs,
    plot_relative_error,
    plot_sobol,
    plot_uncertain_tracking,
)

__all__ = [
    "plot_benchmark_study",
    "plot_error_series",
    "plot_inverse",
    "plot_loop",
    "plot_loop_pair",
    "plot_speed_comparison",
    "plot_table_memory",
    "plot_timeseries",
    "plot_mc_convergence",
    "plot_optimal_inputs",
    "plot_relative_error",
    "plot_sobol",
    "plot_uncertain_tracking",
]
