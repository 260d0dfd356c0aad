"""Former home of the HEM-vs-classical baselines study; it now lives in :mod:`hemkit.reproduce.baselines`.

A study that fits models and writes figures is not library code, so it moved to
``reproduce/``. This module re-exports its public names, so ``hemkit.classical.compare``
imports keep working; new code imports :mod:`hemkit.reproduce.baselines`.
"""

from ..reproduce.baselines import (  # noqa: F401 - re-exported
    MODELS,
    WORLDS,
    Comparison,
    ComparisonRecord,
    HemFit,
    compare,
    fit_hem,
    make_records,
    write_report,
)

__all__ = ["MODELS", "WORLDS", "Comparison", "HemFit", "compare", "fit_hem", "make_records", "write_report"]
