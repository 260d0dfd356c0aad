"""SMA bender parameters: heat balance, wire-on-strip geometry, experiment settings, presets.

The equations these parameters enter are in :mod:`hemkit.plants.bender` (the plant); the
shipped sets live in ``hemkit/presets/bender/*.toml`` (sources in docs/sma-bender.md).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path

import numpy as np

from .._validate import check_finite, check_positive, reject_unknown
from ..exceptions import ParameterError
from ..params import GridParams, SmaThermalParams, load_preset

__all__ = [
    "BenderGeometry",
    "ExperimentSettings",
    "HeatBalance",
    "list_bender_presets",
    "load_bender_preset",
    "wire_heat_balance",
]


# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class HeatBalance:
    """Lumped heat balance of the SMA element (seed eq. 4.26), current-driven.

    dT/dt = -h (T - T_inf) + H (dx_M+/dt + dx_M-/dt) + gamma u^2.

    Parameters
    ----------
    h : float
        Convective loss rate h = h_c P / (rho c A) [1/s], > 0.
    H : float
        Latent heat as a temperature, H = latent heat / c [K], >= 0: forming martensite
        (dx_M > 0) releases heat.
    gamma : float
        Joule heating rate gamma = R' / (rho c A) [K/(A^2 s)], > 0, R' the resistance per length.
    T_inf : float
        Ambient temperature [K], > 0.
    """

    h: float
    H: float
    gamma: float
    T_inf: float

    def __post_init__(self):
        check_positive("h [1/s]", self.h)
        check_positive("H [K]", self.H, allow_zero=True)
        check_positive("gamma [K/(A^2 s)]", self.gamma)
        check_positive("T_inf [K]", self.T_inf)

    def steady_temperature(self, current: float) -> float:
        """T_inf + gamma u^2 / h [K]: the steady state at constant current without phase change."""
        u = check_finite("current", current)
        return self.T_inf + self.gamma * u * u / self.h

    def current_for_temperature(self, temperature: float) -> float:
        """The constant current [A] whose steady state is ``temperature`` [K] (>= T_inf)."""
        t = check_finite("temperature", temperature)
        if t < self.T_inf:
            raise ParameterError(
                f"temperature {t!r} K is below T_inf = {self.T_inf!r} K: no current reaches it"
            )
        return math.sqrt(self.h * (t - self.T_inf) / self.gamma)

    @property
    def time_constant(self) -> float:
        """1/h [s], the heating and cooling time constant without phase change."""
        return 1.0 / self.h

    def advance(self, temperature, current, martensite_change, dt, extra_rate=0.0):
        """T_{k+1} from T_k [K] over ``dt`` [s] (implicit in h, latent heat H dm exact).

        T_{k+1} (1 + h dt) = T_k + dt (h T_inf + gamma u^2 + extra_rate) + H dm.
        ``extra_rate`` [K/s] carries the observer correction L (theta - theta_o) of (4.26).
        """
        return (
            temperature
            + dt * (self.h * self.T_inf + self.gamma * current * current + extra_rate)
            + self.H * martensite_change
        ) / (1.0 + self.h * dt)

    def replace(self, **changes) -> HeatBalance:
        """A copy with some of h, H, gamma, T_inf changed."""
        reject_unknown("HeatBalance.replace", changes, [f.name for f in fields(self)])
        vals = {f.name: getattr(self, f.name) for f in fields(self)}
        vals.update({k: float(v) for k, v in changes.items()})
        return HeatBalance(**vals)

    def as_array(self) -> np.ndarray:
        """(h, H, gamma)."""
        return np.array([self.h, self.H, self.gamma])

    def to_sma_thermal_params(self) -> SmaThermalParams:
        """The same heat balance as the SMA model's :class:`~hemkit.params.SmaThermalParams`."""
        return SmaThermalParams(
            convection_rate=self.h,
            joule_coefficient=self.gamma,
            ambient_temperature=self.T_inf,
            latent_heat_rise=self.H,
        )

    @classmethod
    def from_sma_thermal_params(cls, params: SmaThermalParams, latent_heat_rise: float) -> HeatBalance:
        """From the SMA model's parameters (``latent_heat_rise``: the model's default H if None)."""
        rise = params.latent_heat_rise if params.latent_heat_rise is not None else latent_heat_rise
        return cls(
            h=params.convection_rate, H=rise, gamma=params.joule_coefficient, T_inf=params.ambient_temperature
        )


def wire_heat_balance(
    *,
    diameter: float,
    density: float,
    specific_heat: float,
    latent_heat: float,
    resistivity: float,
    film_coefficient: float,
    ambient_temperature: float,
) -> HeatBalance:
    """(h, H, gamma, T_inf) of a round wire from its physical properties.

    Parameters
    ----------
    diameter : float
        D [m].
    density : float
        rho [kg/m^3].
    specific_heat : float
        c [J/(kg K)].
    latent_heat : float
        Transformation enthalpy [J/kg].
    resistivity : float
        rho_e [Ohm m].
    film_coefficient : float
        h_c [W/(m^2 K)], convection (+ linearised radiation) per surface area.
    ambient_temperature : float
        T_inf [K].

    Notes
    -----
    Per unit length the wire stores rho c A dT/dt = -h_c pi D (T - T_inf) + rho L dx_M/dt + R' u^2
    with A = pi D^2/4 and R' = rho_e / A, so h = 4 h_c/(rho c D), H = L/c and
    gamma = rho_e/(rho c A^2).

    Examples
    --------
    >>> hb = wire_heat_balance(diameter=1.5e-4, density=6450.0, specific_heat=837.0, latent_heat=24.2e3,
    ...                        resistivity=8e-7, film_coefficient=150.0, ambient_temperature=293.0)
    >>> round(hb.h, 3), round(hb.H, 1), round(hb.gamma)
    (0.741, 28.9, 475)
    """
    d = check_positive("diameter [m]", diameter)
    rho = check_positive("density [kg/m^3]", density)
    c = check_positive("specific_heat [J/(kg K)]", specific_heat)
    area = math.pi * d * d / 4.0
    return HeatBalance(
        h=4.0 * check_positive("film_coefficient [W/(m^2 K)]", film_coefficient) / (rho * c * d),
        H=check_positive("latent_heat [J/kg]", latent_heat, allow_zero=True) / c,
        gamma=check_positive("resistivity [Ohm m]", resistivity) / (rho * c * area * area),
        T_inf=check_positive("ambient_temperature [K]", ambient_temperature),
    )


@dataclass(frozen=True)
class BenderGeometry:
    """Wire-on-strip bender geometry (see the module docstring for the equations).

    Parameters
    ----------
    beam_modulus : float
        E_b [Pa] of the elastic strip.
    beam_width, beam_thickness, beam_length : float
        b, t, L [m]; I = b t^3 / 12.
    wire_diameter : float
        D [m] of the SMA wire.
    wire_offset : float
        d [m], the wire's distance from the strip's neutral axis.
    bias_stress : float
        sigma_b [Pa], the wire stress at theta = 0 (strip pre-curvature).
    zero_angle_strain : float
        eps_0 [-], the wire strain at theta = 0.
    """

    beam_modulus: float
    beam_width: float
    beam_thickness: float
    beam_length: float
    wire_diameter: float
    wire_offset: float
    bias_stress: float
    zero_angle_strain: float

    def __post_init__(self):
        for f in fields(self):
            check_positive(f.name, getattr(self, f.name), allow_zero=f.name == "bias_stress")

    @property
    def wire_area(self) -> float:
        """A_w = pi D^2 / 4 [m^2]."""
        return math.pi * self.wire_diameter**2 / 4.0

    @property
    def bending_stiffness(self) -> float:
        """E_b I [N m^2], I = b t^3 / 12."""
        return self.beam_modulus * self.beam_width * self.beam_thickness**3 / 12.0

    @property
    def stress_stiffness(self) -> float:
        """K = E_b I / (A_w d^2) [Pa]: wire stress per unit wire shortening."""
        return self.bending_stiffness / (self.wire_area * self.wire_offset**2)

    @property
    def lever(self) -> float:
        """L / d [-]: radians of tip angle per unit wire shortening."""
        return self.beam_length / self.wire_offset

    def angle_from_strain(self, strain):
        """Theta [deg] = (L/d)(eps_0 - eps) in degrees."""
        return np.degrees(self.lever * (self.zero_angle_strain - np.asarray(strain, dtype=float)))

    def strain_at_angle(self, angle):
        """Wire strain eps [-] at tip angle ``angle`` [deg]."""
        return self.zero_angle_strain - np.radians(np.asarray(angle, dtype=float)) / self.lever

    def stress_at_angle(self, angle):
        """Wire stress sigma [Pa] at tip angle ``angle`` [deg] (moment balance)."""
        return (
            self.bias_stress + self.stress_stiffness * np.radians(np.asarray(angle, dtype=float)) / self.lever
        )


@dataclass(frozen=True)
class ExperimentSettings:
    """What the simulated laboratory measures and allows.

    Parameters
    ----------
    sample_rate : float
        Plant/PI loop rate [Hz] (the plant is stepped at 1/sample_rate).
    angle_noise_std : float
        Standard deviation [deg] of the white noise on the measured angle.
    temperature_noise_std : float
        Standard deviation [K] of the thermocouple in heating/cooling records.
    current_max : float
        u_max [A]; commands must lie in [0, u_max].
    relative_std_h, relative_std_H, relative_std_gamma : float
        Relative spread of the true plant's h, H, gamma about the nominal ones.
    reference_temperature_error : float
        [K] added to the true wire's T0 (the controller's model does not know it).
    angle_lag : float
        Time constant [s] >= 0 of a first-order angle sensor (0: none): the sensor reads
        a_k = a_{k-1} + dt/(tau + dt) (theta_k - a_{k-1}) (implicit Euler of tau da/dt = theta - a,
        a_0 = theta_0), plus the white noise.
    """

    sample_rate: float = 100.0
    angle_noise_std: float = 0.1
    temperature_noise_std: float = 0.3
    current_max: float = 0.45
    relative_std_h: float = 0.10
    relative_std_H: float = 0.15
    relative_std_gamma: float = 0.05
    reference_temperature_error: float = 1.0
    angle_lag: float = 0.0

    def __post_init__(self):
        check_positive("sample_rate [Hz]", self.sample_rate)
        check_positive("angle_lag [s]", self.angle_lag, allow_zero=True)
        check_positive("current_max [A]", self.current_max)
        for name in (
            "angle_noise_std",
            "temperature_noise_std",
            "relative_std_h",
            "relative_std_H",
            "relative_std_gamma",
        ):
            check_positive(name, getattr(self, name), allow_zero=True)
        check_finite("reference_temperature_error", self.reference_temperature_error)


# ----------------------------------------------------------------------------- presets
def _bender_dir():
    return resources.files("hemkit") / "presets" / "bender"


def list_bender_presets() -> list[str]:
    """Names of the shipped bender presets."""
    return sorted(p.name[:-5] for p in _bender_dir().iterdir() if p.name.endswith(".toml"))


def load_bender_preset(name_or_path: str | Path = "niti_bender_illustrative") -> dict:
    """Read a bender preset: ``{'bender', 'geometry', 'wire', 'experiment'}`` sections.

    Returns
    -------
    dict
        ``geometry`` -> :class:`BenderGeometry`, ``thermal`` -> :class:`HeatBalance` (from
        ``[wire]``, the wire diameter and the SMA material's latent heat T0 eps_T s / density),
        ``experiment`` -> :class:`ExperimentSettings`,
        ``sma_preset``, ``material_changes`` (dict), ``grid`` (GridParams), ``raw`` (the TOML).

    Raises
    ------
    ParameterError
        If no shipped bender preset or file has that name, the TOML is malformed, a required
        section ([bender], [geometry], [wire], [experiment]) is missing, a key is unknown, or
        ``[wire] latent_heat`` is given (the bender takes it from its SMA material).
    """
    name = str(name_or_path)
    if name in list_bender_presets():
        text = (_bender_dir() / f"{name}.toml").read_text(encoding="utf-8")
    else:
        path = Path(name)
        if not path.is_file():
            raise ParameterError(
                f"no bender preset or file named {name!r}; shipped: {', '.join(list_bender_presets())}"
            )
        text = path.read_text(encoding="utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{name_or_path}: malformed TOML: {exc}") from None
    reject_unknown("bender preset", data, ["bender", "geometry", "wire", "experiment"])
    for sec in ("bender", "geometry", "wire"):
        if sec not in data:
            raise ParameterError(f"bender preset {name!r}: a [{sec}] section is required")
    b = dict(data["bender"])
    reject_unknown(
        "[bender]",
        b,
        ["sma_preset", "grid"]
        + [f.name for f in fields(load_preset(b.get("sma_preset", "sma_niti_illustrative")).material)],
    )
    sma = b.pop("sma_preset", "sma_niti_illustrative")
    grid = b.pop("grid", [16, 16])
    try:
        geometry = BenderGeometry(**data["geometry"])
        wire = dict(data["wire"])
        if "latent_heat" in wire:
            raise ParameterError(
                f"bender preset {name!r}: [wire] latent_heat is not an input; the bender uses its SMA "
                "material's own latent heat T0 eps_T s / density (one latent heat per material)"
            )
        # one latent heat per material: the SMA model's T0 eps_T s [J/m^3] (docs/sma-model.md
        # sec. 1) per unit mass; a data-sheet value would imply another Clausius-Clapeyron slope
        mat = dataclasses.replace(load_preset(sma).material, **b)
        volumetric = mat.reference_temperature * mat.transformation_strain * mat.stress_temperature_slope
        wire["latent_heat"] = volumetric / check_positive("[wire] density [kg/m^3]", wire.get("density", 0.0))
        thermal = wire_heat_balance(diameter=geometry.wire_diameter, **wire)
        experiment = ExperimentSettings(**data.get("experiment", {}))
    except TypeError as exc:
        raise ParameterError(f"bender preset {name!r}: {exc}") from None
    return {
        "sma_preset": sma,
        "material_changes": b,
        "grid": GridParams(int(grid[0]), int(grid[1])),
        "geometry": geometry,
        "thermal": thermal,
        "experiment": experiment,
        "raw": data,
    }

