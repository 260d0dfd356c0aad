"""Controllers for HEM-driven plants (seed Chs. 4-6)."""

from .adaptive import AdaptiveController, AdaptiveResponse, AdaptiveStage, MixtureBasis, SineReference, simulate_adaptive  # noqa: F401
