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
    "RATE_LAWS",
    "RATE_LAWS_90",
    "RATE_LAWS_180",
    "RateLaw",
    "RateLawSpec",
    "bind_rate_law",
    "rate_law_180",
    "rate_law_90",
    "rate_laws_for",
    "rates_180",
    "rates_90",
    "register_rate_law",
    "switch_rate",
    "thermal_constants",
]


@dataclass(frozen=True)
class RateLaw:
    """A rate law bound to parameters: kernel code, driving scale and two constants.

    The rate of a transition with driving variable f at critical value F_c is
    ``switch_rate(code, f, F_c, c1, c2)``; ``scale`` maps the effective field to f. Kernels
    receive ``code`` and the packed :attr:`params`.
    """

    name: str
    code: int
    scale: float
    c1: float
    c2: float

    @property
    def params(self) -> np.ndarray:
        """The packed constants (scale, c1, c2) every kernel takes as one argument."""
        return np.array([self.scale, self.c1, self.c2], dtype=np.float64)


@dataclass(frozen=True)
class RateLawSpec:
    """A registered rate law: name, kernel code, equations and one binder per model kind.

    ``binders[kind](material)`` returns the :class:`RateLaw` for a model of that kind
    ('ferro180', 'ferro90', 'sma').
    """

    name: str
    code: int
    equations: str
    binders: dict


#: The one registry of transition-rate laws, by name (see :func:`register_rate_law`).
RATE_LAWS: dict[str, RateLawSpec] = {}


def register_rate_law(name: str, code: int, equations: str, **binders) -> RateLawSpec:
    """Register a rate law: ``binders`` maps model kinds to ``material -> RateLaw``.

    Adding a law is this call plus its branch in ``hemkit._kernels.rates.switch_rate``;
    models, tables, the inverse and the CLI choices pick it up from :data:`RATE_LAWS`.
    """
    spec = RateLawSpec(name, int(code), equations, dict(binders))
    RATE_LAWS[name] = spec
    return spec


def rate_laws_for(kind: str) -> tuple[str, ...]:
    """Names of the registered laws a model kind ('ferro180', 'ferro90', 'sma') accepts.

    Examples
    --------
    >>> rate_laws_for("ferro90")
    ('activation', 'athermal', 'activation_quadratic')
    >>> material = load_preset("pzt_90deg_smith2005").material
    >>> bind_rate_law("activation", material, "ferro90").code == RATE_LAWS["activation"].code
    True
    """
    return tuple(n for n, spec in RATE_LAWS.items() if kind in spec.binders)


def bind_rate_law(name: str, material, kind: str) -> RateLaw:
    """The law ``name`` bound to ``material`` for a model of ``kind``."""
    check_choice(f"rate law ({kind} model)", name, rate_laws_for(kind))
    return RATE_LAWS[name].binders[kind](material)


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

    Examples
    --------
    >>> g1, g2 = thermal_constants(1e-3, 2.0, 0.5)   # tau [s], eta [m/F], beta [C/m^2]
    >>> round(g1, 4), round(g2, 6)                   # sqrt(2/pi)/(beta tau), 1/(sqrt(2) beta eta)
    (1595.7691, 0.707107)
    """
    g1 = math.sqrt(2.0 / math.pi) / (beta * relaxation_time)
    g2 = 1.0 / (math.sqrt(2.0) * beta * inverse_susceptibility)
    return g1, g2


def _needs(material, attr: str, name: str, what: str):
    value = getattr(material, attr)
    if value is None:
        raise ParameterError(f"rates={name!r} needs material.{attr} ({what})")
    return value


def _thermal180(m: Ferro180Material) -> RateLaw:
    g1, g2 = thermal_constants(m.relaxation_time, m.inverse_susceptibility,
                               _needs(m, "thermal_beta", "thermal", "beta, C/m^2"))  # fmt: skip
    return RateLaw("thermal", _k.THERMAL, 1.0, g1, g2)


def _activation180(name: str, code: int):
    # driving force F = 2 E_e P_R against the energy 2 P_R E_c: c2 = 2 P_R gamma on the E_c grid
    def bind(m: Ferro180Material) -> RateLaw:
        gamma = _needs(m, "activation_gamma", name, "m^3/J")
        return RateLaw(name, code, 1.0, 1.0 / m.relaxation_time, 2.0 * m.remanence_polarization * gamma)

    return bind


def _activation90(name: str, code: int):
    def bind(m: Ferro90Material) -> RateLaw:
        gamma = _needs(m, "activation_gamma", name, "m^3/J")
        return RateLaw(name, code, m.field_coupling, 1.0 / m.relaxation_time, gamma)

    return bind


def _sma(name: str, code: int):
    # the SMA kernels form gamma = V/(k_B T) per cell and step from the material (docs/sma-model.md)
    def bind(m) -> RateLaw:
        return RateLaw(name, code, 1.0, 0.0 if m is None else 1.0 / m.relaxation_time, 0.0)

    return bind


register_rate_law("thermal", _k.THERMAL, "(2.8)-(2.9), gamma_2 corrected (E2)", ferro180=_thermal180,
                  sma=_sma("thermal", _k.ACTIVATION))  # fmt: skip
register_rate_law("activation", _k.ACTIVATION, "(2.10)-(2.13), (2.30); capped below -F_c",
                  ferro180=_activation180("activation", _k.ACTIVATION),
                  ferro90=_activation90("activation", _k.ACTIVATION))  # fmt: skip
register_rate_law("athermal", _k.ATHERMAL, "(2.16), (2.32)",
                  ferro180=lambda m: RateLaw("athermal", _k.ATHERMAL, 1.0, 1.0 / m.relaxation_time, 0.0),
                  ferro90=lambda m: RateLaw("athermal", _k.ATHERMAL, m.field_coupling,
                                            1.0 / m.relaxation_time, 0.0),
                  sma=_sma("athermal", _k.ATHERMAL))  # fmt: skip

register_rate_law(
    "activation_quadratic",
    _k.ACTIVATION_QUADRATIC,
    "(2.12)/(2.30) with the quadratic barrier kept below -F_c (hemtool)",
    ferro180=_activation180("activation_quadratic", _k.ACTIVATION_QUADRATIC),
    ferro90=_activation90("activation_quadratic", _k.ACTIVATION_QUADRATIC),
)
#: Compatibility views of the registry: name -> kernel code per model kind.
RATE_LAWS_180 = {n: RATE_LAWS[n].code for n in rate_laws_for("ferro180")}
RATE_LAWS_90 = {n: RATE_LAWS[n].code for n in rate_laws_for("ferro90")}


def rate_law_180(name: str, material: Ferro180Material) -> RateLaw:
    """Bind a 180-degree rate law to ``material``.

    Parameters
    ----------
    name : {'thermal', 'activation', 'activation_quadratic', 'athermal'}
        Thermally activated (2.8)-(2.9, needs ``thermal_beta``), activation energy
        (2.10)-(2.13, needs ``activation_gamma``; capped at e^{-gamma F_c}/tau below -F_c as
        in the seed, or keeping the quadratic barrier there as hemtool does) or athermal
        (2.16).
    material : Ferro180Material

    Notes
    -----
    Driving variables: p_- (minus to plus) uses f = E_e and p_+ uses f = -E_e, compared
    with the coercive field F_c. For the activation-energy law the seed's driving force is
    F_- = 2 E_e P_R against an energy F_c; with F_c = 2 P_R E_c the ratio F/F_c = E_e/E_c
    and gamma F_c = (2 P_R gamma) E_c, so c2 = 2 P_R gamma and the same E_c grid is used.

    Examples
    --------
    >>> import hemkit as hk
    >>> law = rate_law_180("athermal", hk.load_preset("pzt_180deg_smith2005").material)
    >>> law.name, round(law.c1, 6)                      # 1/tau with tau = 0.07 s
    ('athermal', 14.285714)
    """
    return bind_rate_law(name, material, "ferro180")


def rate_law_90(name: str, material: Ferro90Material) -> RateLaw:
    """Bind a 90-degree rate law (2.30 activation energy, 2.32 athermal) to ``material``.

    ``scale`` is d sigma_0 + P_R, the factor of E_e in the driving forces (2.28)-(2.29).
    """
    return bind_rate_law(name, material, "ferro90")


def switch_rate(law: RateLaw, driving, critical) -> np.ndarray:
    """Evaluate ``law`` at driving variable(s) ``driving`` and critical value(s) ``critical``.

    Examples
    --------
    >>> import hemkit as hk
    >>> law = rate_law_180("athermal", hk.load_preset("pzt_180deg_smith2005").material)
    >>> switch_rate(law, np.array([0.5e6, 1.5e6]), 1e6)   # 0 below F_c, 1/tau above
    array([ 0.        , 14.28571429])
    """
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

    Examples
    --------
    Athermal rates (eq. 2.16) switch at 1/tau once |E_e| exceeds F_c, and not at all below:

    >>> import hemkit as hk
    >>> law = rate_law_180("athermal", hk.load_preset("pzt_180deg_smith2005").material)
    >>> p_plus, p_minus = rates_180(law, np.array([0.0, 2e6, -2e6]), 1e6)   # tau = 0.07 s
    >>> p_plus, p_minus
    (array([ 0.        ,  0.        , 14.28571429]), array([ 0.        , 14.28571429,  0.        ]))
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
