"""matplotlib figures of hemkit results (the only place matplotlib is imported).

Every function takes result objects, recomputes nothing, and returns the figure.
"""

from .calibration import (
    plot_chains,
    plot_fit,
    plot_marginals,
    plot_pairs,
    plot_prediction_bands,
    plot_residuals,
)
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
    "plot_chains",
    "plot_fit",
    "plot_marginals",
    "plot_pairs",
    "plot_prediction_bands",
    "plot_residuals",
]
