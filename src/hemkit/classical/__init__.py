"""Classical rate-independent hysteresis models: Prandtl-Ishlinskii and Preisach.

Both follow hemkit's model contract (``initial_state``, ``step``, ``simulate``,
``step_outputs``, ``affine_output``, ``invert``), so controllers and the comparison with the
HEM (``hemkit compare``) take them as the hysteresis model.
"""

from ._base import ClassicalCompensator, ClassicalModel, ClassicalState, warmup_kernels
from .identify import (
    ClassicalFit,
    default_pi_thresholds,
    fit_generalized_pi,
    fit_pi,
    fit_preisach,
    fit_preisach_forc,
    forc_inputs,
)
from .pi import Envelope, PrandtlIshlinskii, check_thresholds
from .preisach import PreisachModel, relay_thresholds

__all__ = [
    "ClassicalFit",
    "default_pi_thresholds",
    "fit_generalized_pi",
    "fit_pi",
    "fit_preisach",
    "fit_preisach_forc",
    "forc_inputs",
    "ClassicalCompensator",
    "ClassicalModel",
    "ClassicalState",
    "Envelope",
    "PrandtlIshlinskii",
    "PreisachModel",
    "check_thresholds",
    "relay_thresholds",
    "warmup_kernels",
]
