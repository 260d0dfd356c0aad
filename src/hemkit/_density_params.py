"""The shared behaviour of the preset ``[densities]`` dataclasses (not public).

Each HEM model's densities are a lognormal mixture over its critical value (the coercive
field F_c, the 90-degree critical driving force, the SMA's relative stress sigma_R) and a
normal mixture over its interaction value (eqs. 2.33-2.34, 3.19). The dataclasses in
:mod:`hemkit.params` and :mod:`hemkit._sma_params` keep their own field names (they are the
TOML keys) and name them in two tables; this base builds and checks both densities from the
tables once.
"""

from __future__ import annotations

from ._validate import freeze_float_tuples
from .grid import LognormalMixture, NormalMixture

__all__ = ["MixtureDensities"]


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
        return LognormalMixture(*(getattr(self, name) for name in self.critical_fields))

    def interaction_density(self) -> NormalMixture:
        """The interaction density nu_I."""
        return NormalMixture(*(getattr(self, name) for name in self.interaction_fields))
