"""Classical rate-independent hysteresis models: Prandtl-Ishlinskii, Preisach and Bouc-Wen.

Both follow hemkit's model contract (``initial_state``, ``step``, ``simulate``,
``step_outputs``, ``affine_output``, ``invert``), so controllers and the comparison with the
HEM (``hemkit compare``) take them as the hysteresis model.
"""

import numpy as _np

from . import identify as _identify
from ._base import ClassicalCompensator, ClassicalModel, ClassicalState
from .bouc_wen import BoucWen, fit_bouc_wen
from .identify import (  # noqa: F401 - re-exported through identify.__all__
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
    "BoucWen",
    "fit_bouc_wen",
    *_identify.__all__,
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


def warmup_kernels() -> None:
    """Compile (or load) every classical-model kernel on a tiny problem (see :func:`hemkit.warmup`)."""
    t = _np.arange(3.0)
    u = _np.array([0.0, 1.0, -1.0])
    env = Envelope(2.0, 0.5)
    for m in (
        PrandtlIshlinskii([0.5], [1.0], linear_weight=1.0, input_range=(-1, 1)),
        PrandtlIshlinskii(
            [0.5], [1.0], linear_weight=1.0, input_range=(-1, 1), loading_envelope=env, unloading_envelope=env
        ),
        PreisachModel(_np.tril(_np.ones((2, 2))), (-1, 1), linear_weight=1.0),
        BoucWen(1.0, 1.0, 1.5, 1.0, kappa_x=0.1, input_range=(-1, 1)),
    ):
        y = m.simulate(t, u).outputs[0]
        m.invert(t, y, n_levels=5)
        m.step_outputs(u, m.initial_state())
    PrandtlIshlinskii([0.5], [1.0], input_range=(-1, 1)).play_outputs(u)
    PreisachModel(_np.tril(_np.ones((2, 2))), (-1, 1)).relay_states(u)
