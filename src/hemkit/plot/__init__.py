"""matplotlib figures of hemkit results (the only place matplotlib is imported).

Every function takes result objects, recomputes nothing, and returns a
``matplotlib.figure.Figure`` built without pyplot, so importing this package never changes
the user's matplotlib backend. Axis labels come from the result's input/output names and
units.
"""

from .figures import (
    plot_benchmark_study,
    plot_error_series,
    plot_inverse,
    plot_loop,
    plot_loop_pair,
    plot_loops,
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
    "plot_loops",
    "plot_speed_comparison",
    "plot_table_memory",
    "plot_timeseries",
]
