"""Controllers for HEM-driven plants (seed Chs. 4-6)."""

from .adaptive import (  # noqa: F401
    AdaptiveController,
    AdaptiveResponse,
    AdaptiveStage,
    MixtureBasis,
    SineReference,
    simulate_adaptive,
)
