"""Transition-rate laws of the ferroelectric HEM, vectorised (seed secs. 2.1.1-2.1.2).

The per-cell formulas are compiled once in ``hemkit._kernels.rates`` and used both here
and inside the time loops, so there is one source of truth per equation. This module maps
a model's physical parameters to the law's constants (``RateLaw``) and evaluates rates on
arrays for inspection, plotting and table building.

Coercive-variable units: in the 180-degree model F_c is the coercive *field* [V/m] for
every law (the activation-energy law (2.12) then uses the energy 2 P_R F_c, see
:func:`rate_law_180`); in the 90-degree model F_c is a critical driving force [J/m^3].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._kernels import rates as _k
from ._validate import check_choice
from .exceptions import ParameterError
from .params import Ferro90Material, Ferro180Material

__all__ = [
    "RATE_LAWS_180",
    "RATE_LAWS_90",
    "RateLaw",
    "rate_law_180",
    "rate_law_90",
    "rates_180",
    "rates_90",
    "switch_rate",
    "thermal_constants",
]

RATE_LAWS_180 = {"thermal": _k.THERMAL, "activation": _k.ACTIVATION, "athermal": _k.ATHERMAL}
RATE_LAWS_90 = {"activation": _k.ACTIVATION, "athermal": _k.ATHERMAL}


@dataclass(frozen=True)
class RateLaw:
    """A rate law bound to parameters: kernel code, driving scale and two constants.

    The rate of a transition with driving variable f at critical value F_c is
    ``switch_rate(code, f, F_c, c1, c2)``; ``scale`` maps the effective field to f.
    """

    name: str
    code: int
    scale: float
    c1: float
    c2: float


def thermal_constants(relaxation_time: float, inverse_susceptibility: float, beta: float):
    """gamma_1, gamma_2 of the thermally activated rates (eq. 2.9, corrected).

    gamma_1 = sqrt(2/pi) / (beta tau) and gamma_2 = 1 / (sqrt(2) beta eta).

    Notes
    -----
    The seed prints gamma_2 = sqrt(2)/(beta eta). Deriving (2.8) from the Boltzmann
    likelihood of crossing the inflection point, exp(-V G(P_I)/kT) / int_{P_I}^inf
    exp(-V G(P)/kT) dP with G = eta/2 (P - P_0)^2, gives 1/erfcx(z0/sqrt 2) with
    z0 = (P_I - P_0)/beta and P_0 - P_I = (E + E_c)/eta, i.e. the argument
    (E + E_c)/(sqrt(2) beta eta): gamma_2 = 1/(sqrt(2) beta eta), a factor 2 smaller.
    The published beta (3.75e-3 C/m^2, Smith 2005) was fitted with this form
    (docs/seed-errata.md, E2).
    """
    g1 = math.sqrt(2.0 / math.pi) / (beta * relaxation_time)
    g2 = 1.0 / (math.sqrt(2.0) * beta * inverse_susceptibility)
    return g1, g2


def rate_law_180(name: str, material: Ferro180Material) -> RateLaw:
    """Bind a 180-degree rate law to ``material``.

    Parameters
    ----------
    name : {'thermal', 'activation', 'athermal'}
        Thermally activated (2.8)-(2.9, needs ``thermal_beta``), activation energy
        (2.10)-(2.13, needs ``activation_gamma``) or athermal (2.16).
    material : Ferro180Material

    Notes
    -----
    Driving variables: p_- (minus to plus) uses f = E_e and p_+ uses f = -E_e, compared
    with the coercive field F_c. For the activation-energy law the seed's driving force is
    F_- = 2 E_e P_R against an energy F_c; with F_c = 2 P_R E_c the ratio F/F_c = E_e/E_c
    and gamma F_c = (2 P_R gamma) E_c, so c2 = 2 P_R gamma and the same E_c grid is used.
    """
    check_choice("rate law", name, RATE_LAWS_180)
    tau = material.relaxation_time
    if name == "thermal":
        if material.thermal_beta is None:
            raise ParameterError("rates='thermal' needs material.thermal_beta (beta, C/m^2)")
        g1, g2 = thermal_constants(tau, material.inverse_susceptibility, material.thermal_beta)
        return RateLaw(name, _k.THERMAL, 1.0, g1, g2)
    if name == "activation":
        if material.activation_gamma is None:
            raise ParameterError("rates='activation' needs material.activation_gamma (m^3/J)")
        c2 = 2.0 * material.remanence_polarization * material.activation_gamma
        return RateLaw(name, _k.ACTIVATION, 1.0, 1.0 / tau, c2)
    return RateLaw(name, _k.ATHERMAL, 1.0, 1.0 / tau, 0.0)


def rate_law_90(name: str, material: Ferro90Material) -> RateLaw:
    """Bind a 90-degree rate law (2.30 activation energy, 2.32 athermal) to ``material``.

    ``scale`` is d sigma_0 + P_R, the factor of E_e in the driving forces (2.28)-(2.29).
    """
    check_choice("rate law (90-degree model)", name, RATE_LAWS_90)
    tau = material.relaxation_time
    if name == "activation":
        if material.activation_gamma is None:
            raise ParameterError("rates='activation' needs material.activation_gamma (m^3/J)")
        return RateLaw(name, _k.ACTIVATION, material.field_coupling, 1.0 / tau,
                       material.activation_gamma)  # fmt: skip
    return RateLaw(name, _k.ATHERMAL, material.field_coupling, 1.0 / tau, 0.0)


def switch_rate(law: RateLaw, driving, critical) -> np.ndarray:
    """Evaluate ``law`` at driving variable(s) ``driving`` and critical value(s) ``critical``."""
    f, fc = np.broadcast_arrays(np.asarray(driving, float), np.asarray(critical, float))
    shape = f.shape
    f = np.ascontiguousarray(f).ravel()
    fc = np.ascontiguousarray(fc).ravel()
    out = np.empty_like(f)
    _k.rate_array(law.code, f, fc, law.c1, law.c2, out)
    return out.reshape(shape)


def rates_180(law: RateLaw, effective_field, coercive_field) -> tuple[np.ndarray, np.ndarray]:
    """(p_+, p_-) [1/s] of the 180-degree model at E_e [V/m] and F_c (eqs. 2.8, 2.12, 2.16).

    p_+ is the plus-to-minus rate, p_- the minus-to-plus rate.
    """
    f = law.scale * np.asarray(effective_field, float)
    return switch_rate(law, -f, coercive_field), switch_rate(law, f, coercive_field)


def rates_90(law: RateLaw, effective_field, critical_force, prestress_strain: float) -> dict:
    """The four 90-degree rates [1/s] at E_e [V/m] and F_c [J/m^3] (eqs. 2.28-2.30).

    ``prestress_strain`` is eps_Delta_R sigma_0 [J/m^3]. Keys: 'p+90', 'p90+', 'p-90', 'p90-'.
    """
    qe = law.scale * np.asarray(effective_field, float)
    f_p9 = -qe - prestress_strain
    f_m9 = qe - prestress_strain
    return {
        "p+90": switch_rate(law, f_p9, critical_force),
        "p90+": switch_rate(law, -f_p9, critical_force),
        "p-90": switch_rate(law, f_m9, critical_force),
        "p90-": switch_rate(law, -f_m9, critical_force),
    }
