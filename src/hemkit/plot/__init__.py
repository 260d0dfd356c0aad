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
from .reproduction import (
    plot_benchmark_time,
    plot_error_grid,
    plot_exact_loops,
    plot_inverse_case,
    plot_loops_forward_inverse,
    plot_sma_isobaric,
    plot_sma_isothermal,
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
    "plot_benchmark_time",
    "plot_error_grid",
    "plot_exact_loops",
    "plot_inverse_case",
    "plot_loops_forward_inverse",
    "plot_sma_isobaric",
    "plot_sma_isothermal",
]
