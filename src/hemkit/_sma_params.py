"""Parameter dataclasses of the SMA model (seed ch. 3): material, densities, heat balance, inputs.

Split out of :mod:`hemkit.params`, which re-exports every name (import them from there).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ._density_params import MixtureDensities
from ._validate import (
    check_finite,
    check_int,
    check_interval,
    check_magnitudes,
    check_positive,
)
from .exceptions import ParameterError

__all__ = ["SmaDensityParams", "SmaInputParams", "SmaMaterial", "SmaThermalParams"]


@dataclass(frozen=True)
class SmaMaterial:
    """Uniaxial shape-memory-alloy parameters (seed sec. 3.4).

    Constitutive choices and the derivation of the rates: docs/sma-model.md.

    Parameters
    ----------
    austenite_modulus, martensite_modulus : float
        E_A, E_M [Pa], > 0.
    transformation_strain : float
        eps_T [-], > 0: the M+/M- wells sit at +/- eps_T.
    reference_temperature : float
        T0 [K] at which austenite and martensite have equal free energy at zero stress.
    stress_temperature_slope : float
        d sigma / d T of the transformation lines [Pa/K], > 0 (Clausius-Clapeyron).
    layer_volume : float
        V [m^3] of the thermal activation gamma = V / (k_B T).
    relaxation_time : float
        tau [s], > 0.
    reorientation_ratio : float, default 2.0
        rho > 0: a layer reorients M+ <-> M- directly at |sigma + sigma_I| = rho sigma_R
        (critical driving force 2 rho eps_T sigma_R). 2 is the lower envelope of three
        equal-curvature wells; ``inf`` removes the direct channel.
    orientation_stress : float, default 0.0
        sigma_O [Pa] >= 0: austenite transforms to M+ with share Phi((sigma + sigma_I) /
        sigma_O) and to M- with the rest (a Gaussian self-accommodation stress at nucleation);
        0 picks the favoured variant only.
    compression_strain_ratio : float, default 1.0
        kappa > 0: the M- (compression) variant's transformation strain is kappa eps_T, with the
        same latent heat, so compression transforms at stress thresholds 1/kappa times higher
        with a Clausius-Clapeyron slope s/kappa (NiTi: kappa ~ 0.6-0.8; docs/sma-model.md sec. 10).
        1 is the symmetric model.

    Raises
    ------
    ParameterError
        If a field is not finite or not of its required sign (orientation_stress >= 0 Pa,
        reorientation_ratio > 0, the positive fields > 0), or its magnitude is absurd for its unit.
    """

    austenite_modulus: float
    martensite_modulus: float
    transformation_strain: float
    reference_temperature: float
    stress_temperature_slope: float
    layer_volume: float
    relaxation_time: float
    reorientation_ratio: float = 2.0
    orientation_stress: float = 0.0
    compression_strain_ratio: float = 1.0

    def __post_init__(self):
        check_magnitudes(self)
        for f in fields(self):
            if f.name == "orientation_stress":
                v = check_finite(f.name, self.orientation_stress)
                if v < 0:
                    raise ParameterError(f"orientation_stress must be >= 0 Pa, got {v!r}")
            elif f.name == "reorientation_ratio":
                v = float(self.reorientation_ratio)
                if not v > 0:
                    raise ParameterError(f"reorientation_ratio must be > 0 (inf allowed), got {v!r}")
            else:
                check_positive(f.name, getattr(self, f.name))


@dataclass(frozen=True)
class SmaDensityParams(MixtureDensities):
    """Relative-stress (lognormal mixture) and interaction-stress (normal mixture) densities.

    Parameters
    ----------
    relative_stress_mean : float
        Median of sigma_R [Pa] (exp(mu_R)); sigma_R is the half-width of a layer's
        hysteresis in stress.
    relative_stress_log_std : float
        Standard deviation of ln sigma_R.
    interaction_stress_std : float
        sigma_I standard deviation [Pa].
    interaction_scales, interaction_weights, relative_scales, relative_weights : sequence
        Mixture components as in :class:`DensityParams` (eq. 3.19).
    """

    relative_stress_mean: float
    relative_stress_log_std: float
    interaction_stress_std: float
    interaction_scales: tuple[float, ...] = (1.0,)
    interaction_weights: tuple[float, ...] = (1.0,)
    relative_scales: tuple[float, ...] = (1.0,)
    relative_weights: tuple[float, ...] = (1.0,)

    # nu_R over the relative stress (the coercive density's role) and nu_I over the interaction
    # stress (MixtureDensities builds and checks both from these fields)
    critical_fields = ("relative_stress_mean", "relative_stress_log_std", "relative_scales",
                       "relative_weights")  # fmt: skip
    interaction_fields = ("interaction_stress_std", "interaction_scales", "interaction_weights")


@dataclass(frozen=True)
class SmaThermalParams:
    """Heat balance of a current-driven SMA element (seed Algorithm 3, line 12; SMA bender).

    T' = -h (T - T_inf) + H (x_M+ + x_M-)' + gamma u^2 with the current u [A]: convection to
    the ambient, latent heat of the phase change (forming martensite releases heat) and Joule
    heating.

    Parameters
    ----------
    convection_rate : float
        h [1/s] > 0: h_conv A / (rho c V) (a 0.25 mm NiTi wire in still air: ~0.15 1/s).
    joule_coefficient : float
        gamma [K/(s A^2)] >= 0: resistivity / (rho c A_cross^2) (0.25 mm wire: ~60).
    ambient_temperature : float
        T_inf [K] > 0.
    latent_heat_rise : float, optional
        H [K] >= 0, the adiabatic temperature rise of a complete A -> M transformation;
        default the model's latent heat T0 eps_T s / (rho c) (19 K for the NiTi preset).
    mass_density : float, default 6450
        rho [kg/m^3] (NiTi).
    specific_heat : float, default 837
        c [J/(kg K)] (NiTi).

    Raises
    ------
    ParameterError
        If convection_rate, ambient_temperature, mass_density or specific_heat is not > 0, or
        another coefficient is not finite and >= 0.
    """

    convection_rate: float
    joule_coefficient: float
    ambient_temperature: float
    latent_heat_rise: float | None = None
    mass_density: float = 6450.0
    specific_heat: float = 837.0

    def __post_init__(self):
        for name in ("convection_rate", "ambient_temperature", "mass_density", "specific_heat"):
            check_positive(name, getattr(self, name))
        for name in ("joule_coefficient", "latent_heat_rise"):
            v = getattr(self, name)
            if v is not None and not (np.isfinite(v) and v >= 0):
                raise ParameterError(f"{name} must be finite and >= 0, got {v!r}")


@dataclass(frozen=True)
class SmaInputParams:
    """Tabulated inputs of the SMA rate arrays (Algorithm 3): temperatures [K] and stresses [Pa].

    Raises
    ------
    ParameterError
        If a temperature bound is not > 0 K, temperature_min >= temperature_max, fewer than 2
        temperature levels, or stress_levels not finite, increasing and uniformly spaced.
    """

    temperature_min: float
    temperature_max: float
    n_temperature_levels: int = 200
    stress_levels: tuple[float, ...] = (0.0,)

    def __post_init__(self):
        check_interval("temperature_min", self.temperature_min, "temperature_max", self.temperature_max,
                       check=check_positive)  # fmt: skip
        check_int("n_temperature_levels", self.n_temperature_levels, minimum=2)
        s = tuple(check_finite(f"stress_levels[{i}]", v)
                  for i, v in enumerate(np.atleast_1d(self.stress_levels)))  # fmt: skip
        if (
            len(s) > 1
            and not np.allclose(np.diff(s), s[1] - s[0], rtol=1e-9)
            or (len(s) > 1 and s[1] <= s[0])
        ):
            raise ParameterError(f"stress_levels must be increasing and uniformly spaced, got {s}")
        object.__setattr__(self, "stress_levels", s)
