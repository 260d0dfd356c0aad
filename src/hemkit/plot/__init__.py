"""matplotlib figures of hemkit results (the only place matplotlib is imported).

Every function takes result objects, recomputes nothing, and returns the figure.
"""

from .adaptive import plot_adaptive_loops, plot_adaptive_tracking, plot_tracking_errors, plot_weight_error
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

__all__ = [
    "plot_benchmark_study",
    "plot_error_series",
    "plot_inverse",
    "plot_loop",
    "plot_loop_pair",
    "plot_speed_comparison",
    "plot_table_memory",
    "plot_timeseries",
    "plot_adaptive_loops",
    "plot_adaptive_tracking",
    "plot_tracking_errors",
    "plot_weight_error",
]
