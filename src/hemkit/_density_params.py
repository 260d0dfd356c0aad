"""The shared behaviour of the preset ``[densities]`` dataclasses (not public).

Each HEM model's densities are a lognormal mixture over its critical value (the coercive
field F_c, the 90-degree critical driving force, the SMA's relative stress sigma_R) and a
normal mixture over its interaction value (eqs. 2.33-2.34, 3.19). The dataclasses in
:mod:`hemkit.params` and :mod:`hemkit._sma_params` keep their own field names (they are the
TOML keys) and name them in two tables; this base builds and checks both densities from the
tables once.
"""

from __future__ import annotations

import re

from ._validate import freeze_float_tuples
from .exceptions import ParameterError
from .grid import LognormalMixture, NormalMixture

__all__ = ["MixtureDensities"]

#: the names the mixture classes give their arguments in error messages, in field-table order
_CRITICAL_NAMES = ("coercive_mean", "coercive_log_std", "coercive_scales", "coercive_weights")
_INTERACTION_NAMES = ("interaction_std", "interaction_scales", "interaction_weights")


def _build(cls, obj, fields, generic):
    """``cls`` built from ``obj``'s ``fields``; an error names the field, not the mixture's argument."""
    try:
        return cls(*(getattr(obj, name) for name in fields))
    except ParameterError as err:
        msg = str(err)
        for g, f in zip(generic, fields, strict=True):
            msg = re.sub(rf"\b{g}\b", f, msg)
        raise ParameterError(msg) from None


class MixtureDensities:
    """Base of a frozen dataclass holding a critical-value and an interaction mixture density.

    A subclass names its fields in two class attributes (not dataclass fields):

    ``critical_fields``
        (median, log standard deviation, scales, weights) of the lognormal mixture
        (:class:`~hemkit.grid.LognormalMixture`), in that order.
    ``interaction_fields``
        (standard deviation, scales, weights) of the normal mixture
        (:class:`~hemkit.grid.NormalMixture`), in that order.

    Raises
    ------
    ParameterError
        From the constructor, as the two mixtures raise: a median, standard deviation or scale
        not > 0, scales and weights of unequal lengths, or a negative weight or weights whose
        sum is not > 0.
    """

    critical_fields: tuple[str, str, str, str]
    interaction_fields: tuple[str, str, str]

    def __post_init__(self):
        freeze_float_tuples(self, *self.interaction_fields[1:], *self.critical_fields[2:])
        # The density classes validate values and the mixture lengths.
        self.coercive_density()
        self.interaction_density()

    def coercive_density(self) -> LognormalMixture:
        """The critical-value density (nu_c; the SMA's nu_R over the relative stress)."""
        return _build(LognormalMixture, self, self.critical_fields, _CRITICAL_NAMES)

    def interaction_density(self) -> NormalMixture:
        """The interaction density nu_I."""
        return _build(NormalMixture, self, self.interaction_fields, _INTERACTION_NAMES)
