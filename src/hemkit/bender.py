"""SMA bending actuator: wire-on-beam geometry, heat balance, plant and simulated experiment.

The seed's sec. 4.5 reproduces an experiment ([8]) on a shape-memory-alloy bender without
printing its parameters. hemkit builds the whole chain on an illustrative NiTi-wire bender
(preset ``niti_bender_illustrative``, sources in docs/sma-bender.md):

Geometry
    A wire of area A_w runs at a constant offset d from the neutral axis of an elastic strip
    (modulus E_b, second moment I, length L) pre-curved against the wire. Compatibility of the
    wire with the strip's fibre at offset d gives the curvature kappa = (eps_0 - eps)/d, so the
    tip angle is theta = kappa L = (L/d)(eps_0 - eps) [rad] (exact for the constant moment of
    a wire at constant offset), eps_0 the wire strain at theta = 0. The moment balance
    sigma A_w d = E_b I (kappa - kappa_0) gives the wire stress
    sigma = sigma_b + k (eps_0 - eps),  k = E_b I / (A_w d^2) [Pa],  sigma_b = -E_b I kappa_0/(A_w d).
Heat balance (seed eq. 4.26 without the observer term)
    dT/dt = -h (T - T_inf) + H (dx_M+/dt + dx_M-/dt + dx_Mt/dt) + gamma u^2, u the current [A].

Discretisation (step dt): the SMA model's own heat balance,
:class:`~hemkit.models.ThermalShapeMemoryAlloy` (Lie splitting): T* = (T_k + dt (h T_inf +
gamma u^2)) / (1 + h dt), the phase step at (sigma_k, T*), then T_{k+1} = T* + H (X_{k+1} - X_k)
/ (1 + h dt), X = int (x_M+ + x_M- + x_Mt) nu / int nu the martensite fraction. So
T_{k+1} (1 + h dt) = T_k + dt (h T_inf + gamma u^2) + H (X_{k+1} - X_k) holds to round-off
(tested). The rates see the stress of the previous step; the stress and angle at t_{k+1} then
follow from the new phase fractions exactly. :class:`HeatBalance` carries the seed's symbols
(h, H, gamma, T_inf) and converts to :class:`~hemkit.params.SmaThermalParams`.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path

import numpy as np

from ._validate import as_finite_array, check_finite, check_int, check_positive, reject_unknown
from .exceptions import ParameterError
from .models import ShapeMemoryAlloy, SmaThermalState, ThermalShapeMemoryAlloy
from .params import GridParams, SmaThermalParams, load_preset

__all__ = [
    "BenderExperiment",
    "BenderGeometry",
    "BenderResponse",
    "BenderState",
    "ExperimentSettings",
    "HeatBalance",
    "SmaBender",
    "StepRecord",
    "ThermalData",
    "ThermalPosterior",
    "ThermalRecord",
    "estimate_heat_balance",
    "heat_balance_temperature",
    "prepare_thermal_data",
    "thermal_residuals",
    "thermal_sum_of_squares",
    "list_bender_presets",
    "make_experiment",
    "sine_reference",
    "square_reference",
    "tracking_metrics",
    "TrackingMetrics",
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


# ----------------------------------------------------------------------------- plant
@dataclass(frozen=True)
class BenderState:
    """State of a bender at one time.

    Attributes
    ----------
    hem : HemState
        SMA phase fractions on the grid.
    temperature : float
        T [K].
    stress : float
        Wire stress sigma [Pa].
    angle : float
        Tip angle theta [deg].
    martensite : float
        X = int (x_M+ + x_M-) nu / int nu [-], the martensite fraction (1: all martensite).
    martensite_rate : float
        F = dX/dt [1/s] over the last step (0 initially), the F of eq. (4.27).
    """

    hem: object
    temperature: float
    stress: float
    angle: float
    martensite: float
    martensite_rate: float = 0.0


class SmaBender:
    """An SMA-wire bender: current u [A] in, tip angle theta [deg] out.

    Parameters
    ----------
    model : ShapeMemoryAlloy
        The wire's HEM with a fixed ``dt`` [s] (the plant's step).
    geometry : BenderGeometry
    thermal : HeatBalance

    Notes
    -----
    State update: see the module docstring. Use :meth:`from_preset` for the shipped set.

    Examples
    --------
    >>> b = SmaBender.from_preset(grid=GridParams(8, 8), dt=0.05)
    >>> s = b.initial_state()
    >>> bool(s.angle < 10.0), round(s.temperature, 1)  # oriented martensite at T_inf
    (True, 293.0)
    >>> for _ in range(200):
    ...     theta, s = b.step(0.35, s)
    >>> bool(theta > 40.0)  # heated through the reverse transformation
    True
    """

    input_names = ("current",)
    input_units = ("A",)
    output_names = ("angle",)
    output_units = ("deg",)

    def __init__(self, model: ShapeMemoryAlloy, geometry: BenderGeometry, thermal: HeatBalance):
        if model.dt is None:
            raise ParameterError("the bender's SMA model needs a fixed step: construct it with dt=...")
        if not isinstance(geometry, BenderGeometry):
            raise ParameterError(f"geometry must be a BenderGeometry, got {type(geometry).__name__}")
        if not isinstance(thermal, HeatBalance):
            raise ParameterError(f"thermal must be a HeatBalance, got {type(thermal).__name__}")
        self.model = model
        self.geometry = geometry
        self.thermal = thermal
        self.dt = float(model.dt)
        # strain = K0 . [1, S] + sigma * K1 . [1, S] at fixed fractions (the contract's coefficients)
        k0 = model.output_coefficients((0.0, thermal.T_inf))[0][0]
        self._k0 = k0
        self._k1 = model.output_coefficients((1.0, thermal.T_inf))[0][0] - k0
        self._slope = None
        self._mass = float(model.weights.sum())
        self._thermal_model = ThermalShapeMemoryAlloy(model, thermal.to_sma_thermal_params(), dt=self.dt)

    @classmethod
    def from_preset(
        cls,
        preset: str | Path = "niti_bender_illustrative",
        *,
        grid: GridParams | None = None,
        dt: float = 0.01,
        thermal: HeatBalance | None = None,
        **material_changes,
    ) -> SmaBender:
        """Build from a bender preset; ``material_changes`` override SMA material fields."""
        p = load_bender_preset(preset)
        sma = load_preset(p["sma_preset"])
        mat = dict(p["material_changes"])
        mat.update(material_changes)
        import dataclasses

        try:
            material = dataclasses.replace(sma.material, **mat)
        except TypeError as exc:
            raise ParameterError(f"unknown SMA material field: {exc}") from None
        model = ShapeMemoryAlloy(
            material,
            sma.densities,
            p["grid"] if grid is None else grid,
            rates=sma.rates or "thermal",
            dt=check_positive("dt [s]", dt),
        )
        return cls(model, p["geometry"], p["thermal"] if thermal is None else thermal)

    def with_dt(self, dt: float) -> SmaBender:
        """The same bender stepped by ``dt`` [s] (e.g. an observer at the control rate)."""
        m = self.model
        model = ShapeMemoryAlloy(m.material, m.densities, m.grid, rates=m.rates, dt=check_positive("dt", dt))
        return SmaBender(model, self.geometry, self.thermal)

    def replace(self, *, thermal: HeatBalance | None = None, **material_changes) -> SmaBender:
        """A bender with another heat balance and/or SMA material fields changed."""
        model = self.model.replace(**material_changes) if material_changes else self.model
        return SmaBender(model, self.geometry, self.thermal if thermal is None else thermal)

    # -- state ----------------------------------------------------------------------------
    def _stress_angle(self, ints):
        s = np.concatenate([[1.0], ints])
        c0, c1 = float(self._k0 @ s), float(self._k1 @ s)
        g = self.geometry
        k = g.stress_stiffness
        sigma = (g.bias_stress + k * (g.zero_angle_strain - c0)) / (1.0 + k * c1)
        strain = c0 + sigma * c1
        return sigma, float(g.angle_from_strain(strain))

    def initial_state(self, temperature: float | None = None, phase: str = "martensite_plus") -> BenderState:
        """A state at ``temperature`` [K] (default T_inf) with the named SMA phase state."""
        t = self.thermal.T_inf if temperature is None else check_positive("temperature [K]", temperature)
        hem = self.model.initial_state(phase)
        ints = self.model.integrals(hem)
        sigma, theta = self._stress_angle(ints)
        return BenderState(hem, t, sigma, theta, float(ints.sum()) / self._mass, 0.0)

    def _check_current(self, current) -> float:
        u = check_finite("current [A]", current)
        if u < 0:
            raise ParameterError(
                f"current must be >= 0 A (Joule heating only; cooling is passive), got {u!r}"
            )
        return u

    def step(
        self,
        current: float,
        state: BenderState,
        *,
        thermal: HeatBalance | None = None,
        extra_rate: float = 0.0,
    ) -> tuple[float, BenderState]:
        """Advance one step ``dt`` at constant ``current`` [A]; returns (theta [deg], new state).

        ``thermal`` overrides the heat balance for this step (the observer's nominal one) and
        ``extra_rate`` [K/s] is added to dT/dt (the observer correction of eq. 4.26).
        """
        u = self._check_current(current)
        dt = self.dt
        x_k = state.martensite
        if thermal is None and extra_rate == 0.0:
            # the plant: the SMA model's own heat balance (ThermalShapeMemoryAlloy) at the
            # present stress
            y, st = self._thermal_model.step(
                (state.stress, u), SmaThermalState(state.hem.fractions, None, 0.0, state.temperature)
            )
            hem, temp = st, float(y[1])
        else:
            # the same Lie splitting written out, with the observer's nominal heat balance and
            # its correction L (theta - theta_o) entering with the Joule term
            hb = self.thermal if thermal is None else thermal
            t_star = max(hb.advance(state.temperature, u, 0.0, dt, extra_rate), 1.0)
            _, hem = self.model.step((state.stress, t_star), state.hem)
            x = float(self.model.integrals(hem).sum()) / self._mass
            temp = t_star + hb.H * (x - x_k) / (1.0 + hb.h * dt)
        ints = self.model.integrals(hem)
        x = float(ints.sum()) / self._mass
        sigma, theta = self._stress_angle(ints)
        return theta, BenderState(hem, float(temp), sigma, theta, x, (x - x_k) / dt)

    def step_temperature(self, temperature: float, state: BenderState) -> tuple[float, BenderState]:
        """Advance one step with the temperature [K] prescribed (no heat balance)."""
        t = check_positive("temperature [K]", temperature)
        _, hem = self.model.step((state.stress, t), state.hem)
        ints = self.model.integrals(hem)
        x = float(ints.sum()) / self._mass
        sigma, theta = self._stress_angle(ints)
        return theta, BenderState(hem, t, sigma, theta, x, (x - state.martensite) / self.dt)

    def simulate(self, currents, initial_state: BenderState | None = None) -> BenderResponse:
        """Open-loop response to currents [A] held over consecutive steps of ``dt``.

        ``currents[k]`` drives the step from t_k to t_{k+1}; the response has len + 1 samples.
        """
        u = as_finite_array("currents", currents, ndim=1)
        if (u < 0).any():
            i = int(np.argmax(u < 0))
            raise ParameterError(f"currents must be >= 0 A; currents[{i}] = {u[i]!r}")
        s = self.initial_state() if initial_state is None else initial_state
        out = _Recorder(u.size + 1)
        out.put(0, s, 0.0)
        for k, uk in enumerate(u):
            _, s = self.step(uk, s)
            out.put(k + 1, s, uk)
        return out.response(self.dt * np.arange(u.size + 1), s)

    # -- inverse and limits ---------------------------------------------------------------
    def angle_range(self) -> tuple[float, float]:
        """(theta at full M+, theta at full austenite) [deg]: the reachable angles.

        Full transformation bounds the angle: no phase state gives a smaller (all oriented
        martensite) or larger (all austenite) wire shortening.
        """
        full_m = self.model.integrals(self.model.initial_state("martensite_plus"))
        full_a = self.model.integrals(self.model.initial_state("austenite"))
        return self._stress_angle(full_m)[1], self._stress_angle(full_a)[1]

    def check_reference(self, angles) -> None:
        """Raise ParameterError if any angle [deg] lies beyond full transformation."""
        a = as_finite_array("reference angles", angles)
        lo, hi = self.angle_range()
        bad = (a < lo) | (a > hi)
        if bad.any():
            i = int(np.argmax(bad.ravel()))
            raise ParameterError(
                f"reference angle {a.ravel()[i]!r} deg (sample {i}) is unreachable: this bender spans "
                f"[{lo:.4g}, {hi:.4g}] deg between full martensite and full austenite"
            )

    def temperature_for_angle(
        self,
        angle: float,
        state: BenderState,
        *,
        t_min: float | None = None,
        t_max: float | None = None,
        n: int = 12,
        passes: int = 3,
    ) -> tuple[float, bool]:
        """The temperature [K] that gives ``angle`` [deg] one step ahead of ``state``.

        The HEM inverse of the bender: at the target angle the wire's strain eps_d and stress
        sigma_d follow from the geometry, and T solves wire strain = eps_d one step ahead of the
        plant's update (``step_outputs`` at the present stress, ``passes`` passes of ``n``
        candidates with a running-minimum envelope so
        the strain is non-increasing in T). Returns (T, reached); T is clipped to
        [t_min, t_max] (default [T_inf, T_inf + 150 K]) when the angle is not reached.
        """
        g = self.geometry
        eps_d = float(g.strain_at_angle(angle))
        sig_d = float(g.stress_at_angle(angle))
        # the plant's rates see the present stress sigma_k; its new fractions then set the
        # stress sigma_d of the target angle. The HEM strain at sigma_k, eps_j, becomes the
        # wire strain at sigma_d by adding (sigma_d - sigma_k) times the compliance c1 (taken
        # at the present fractions: c1 moves between 1/E_A and 1/E_M, a <= 0.1 deg effect).
        c1 = float(self._k1 @ np.concatenate([[1.0], self.model.integrals(state.hem)]))
        shift = (sig_d - state.stress) * c1
        lo = self.thermal.T_inf if t_min is None else t_min
        hi = self.thermal.T_inf + 150.0 if t_max is None else t_max
        for _ in range(check_int("passes", passes)):
            temps = np.linspace(lo, hi, n)
            cand = np.vstack([np.full(n, state.stress), temps])
            eps = np.minimum.accumulate(self.model.step_outputs(cand, state.hem)[0]) + shift
            if eps_d >= eps[0]:
                return lo, eps_d <= eps[0] + 1e-12
            if eps_d <= eps[-1]:
                return hi, eps_d >= eps[-1] - 1e-12
            j = int(np.argmax(eps < eps_d))  # first candidate below the target
            lo, hi = temps[j - 1], temps[j]
            e_lo, e_hi = eps[j - 1], eps[j]
        f = (e_lo - eps_d) / (e_lo - e_hi) if e_lo > e_hi else 0.5
        return float(lo + f * (hi - lo)), True

    def angle_temperature_slope(self) -> float:
        """Max dtheta/dT [deg/K] along quasi-static major heating/cooling loops (cached).

        The observer's stability limit uses it (``controllers.observer``). Computed on this
        bender's grid (a coarse grid's lumps give a larger, hence conservative, slope).
        """
        if self._slope is None:
            slow = self.with_dt(1.0)
            temps = np.r_[
                np.arange(self.thermal.T_inf, self.thermal.T_inf + 110.0, 1.0),
                np.arange(self.thermal.T_inf + 110.0, self.thermal.T_inf - 1.0, -1.0),
            ]
            s = slow.initial_state()
            th = np.empty(temps.size)
            for i, t in enumerate(temps):
                th[i], s = slow.step_temperature(t, s)
            self._slope = float(np.max(np.abs(np.diff(th)) / 1.0))
        return self._slope


class _Recorder:
    def __init__(self, n):
        self.angle = np.empty(n)
        self.temperature = np.empty(n)
        self.stress = np.empty(n)
        self.martensite = np.empty(n)
        self.current = np.zeros(n)

    def put(self, k, s: BenderState, u):
        self.angle[k] = s.angle
        self.temperature[k] = s.temperature
        self.stress[k] = s.stress
        self.martensite[k] = s.martensite
        self.current[k] = u

    def response(self, t, final, **extra):
        return BenderResponse(
            timepts=t,
            angle=self.angle,
            temperature=self.temperature,
            stress=self.stress,
            martensite=self.martensite,
            current=self.current,
            final_state=final,
            **extra,
        )


@dataclass(frozen=True)
class BenderResponse:
    """A bender run (open or closed loop); arrays of shape (n_times,).

    Attributes
    ----------
    timepts : ndarray
        t [s].
    angle, temperature, stress, martensite : ndarray
        True theta [deg], T [K], sigma [Pa], m [-].
    current : ndarray
        u [A] applied over the step ending at each sample (0 at t = 0).
    measured_angle, reference : ndarray or None
        Closed loop: the noisy theta [deg] the controller saw, and theta_d [deg].
    info : dict
        Closed loop: controller diagnostics per sample (NaN where the controller did not run).
    """

    timepts: np.ndarray
    angle: np.ndarray
    temperature: np.ndarray
    stress: np.ndarray
    martensite: np.ndarray
    current: np.ndarray
    final_state: BenderState | None = None
    measured_angle: np.ndarray | None = None
    reference: np.ndarray | None = None
    info: dict = field(default_factory=dict)
    label: str = ""

    @property
    def tracking_error(self) -> np.ndarray:
        """Theta - theta_d [deg] (true angle)."""
        if self.reference is None:
            raise ParameterError("tracking_error needs a closed-loop response (no reference)")
        return self.angle - self.reference

    def to_pandas(self):
        """A DataFrame indexed by time (pandas imported lazily)."""
        import pandas as pd

        cols = {
            "angle": self.angle,
            "temperature": self.temperature,
            "stress": self.stress,
            "martensite": self.martensite,
            "current": self.current,
        }
        if self.reference is not None:
            cols.update(reference=self.reference, measured_angle=self.measured_angle)
        cols.update(self.info)
        return pd.DataFrame(cols, index=pd.Index(self.timepts, name="time"))


# ----------------------------------------------------------------------------- experiment
@dataclass(frozen=True)
class ThermalRecord:
    """A heating/cooling record for estimating (h, H, gamma).

    Attributes
    ----------
    timepts : ndarray
        t [s] at the sample rate.
    current : ndarray
        u [A] over the step ending at each sample.
    temperature : ndarray
        Measured T [K] (thermocouple noise).
    angle : ndarray
        Measured theta [deg].
    true_martensite : ndarray or None
        The hidden plant's m(t) [-] (simulation only: an oracle to check the estimator).
    """

    timepts: np.ndarray
    current: np.ndarray
    temperature: np.ndarray
    angle: np.ndarray
    true_martensite: np.ndarray | None = None


@dataclass(frozen=True)
class StepRecord:
    """An open-loop current step (for PI tuning): t [s], u [A], measured theta [deg]."""

    timepts: np.ndarray
    current: np.ndarray
    angle: np.ndarray
    step_time: float


class BenderExperiment:
    """A simulated laboratory: a hidden "true" bender, a noisy sensor, limits and a clock.

    Parameters
    ----------
    nominal : SmaBender
        The bender the user believes they have (its dt must be 1/sample_rate).
    settings : ExperimentSettings
    seed : int
        Seed of the generator drawing the true parameters and the noise.
    true_thermal : HeatBalance, optional
        Override the drawn true heat balance.

    Notes
    -----
    The true (h, H, gamma) are the nominal ones times (1 + relative_std * N(0, 1)) (clipped
    at +-3 std) and the true wire's T0 is shifted by ``reference_temperature_error``. A
    controller never sees :attr:`plant`; it gets noisy angles.
    """

    def __init__(
        self,
        nominal: SmaBender,
        settings: ExperimentSettings | None = None,
        *,
        seed: int = 0,
        true_thermal: HeatBalance | None = None,
    ):
        self.settings = ExperimentSettings() if settings is None else settings
        if abs(nominal.dt * self.settings.sample_rate - 1.0) > 1e-9:
            raise ParameterError(
                f"the nominal bender steps by {nominal.dt!r} s but the sample rate is "
                f"{self.settings.sample_rate!r} Hz; build it with dt = 1/sample_rate"
            )
        self.nominal = nominal
        self.seed = check_int("seed", seed, minimum=0)
        rng = np.random.default_rng(self.seed)
        st = self.settings
        z = np.clip(rng.standard_normal(3), -3.0, 3.0)
        hb = nominal.thermal
        drawn = hb.replace(
            h=hb.h * (1 + st.relative_std_h * z[0]),
            H=hb.H * (1 + st.relative_std_H * z[1]),
            gamma=hb.gamma * (1 + st.relative_std_gamma * z[2]),
        )
        self.true_thermal = drawn if true_thermal is None else true_thermal
        t0 = nominal.model.material.reference_temperature + st.reference_temperature_error
        self.plant = nominal.replace(thermal=self.true_thermal, reference_temperature=t0)
        self._noise_seed = int(rng.integers(2**31))

    @property
    def dt(self) -> float:
        """Sample period [s]."""
        return self.nominal.dt

    def _rng(self, stream: int):
        return np.random.default_rng([self._noise_seed, stream])

    def thermal_record(
        self, *, current: float = 0.32, heat_time: float = 15.0, cool_time: float = 15.0, stream: int = 0
    ) -> ThermalRecord:
        """Heat at constant ``current`` [A] for ``heat_time`` [s], then cool at u = 0."""
        n1 = int(round(check_positive("heat_time", heat_time) / self.dt))
        n2 = int(round(check_positive("cool_time", cool_time) / self.dt))
        u = np.r_[np.full(n1, self.plant._check_current(current)), np.zeros(n2)]
        if current > self.settings.current_max:
            raise ParameterError(
                f"current {current!r} A exceeds current_max = {self.settings.current_max!r} A"
            )
        r = self.plant.simulate(u)
        rng = self._rng(1000 + stream)
        st = self.settings
        n = r.timepts.size
        return ThermalRecord(
            r.timepts,
            r.current,
            r.temperature + st.temperature_noise_std * rng.standard_normal(n),
            r.angle + st.angle_noise_std * rng.standard_normal(n),
            r.martensite,
        )

    def step_test(
        self,
        *,
        current_before: float,
        current_after: float,
        duration: float = 20.0,
        step_time: float = 10.0,
        stream: int = 0,
    ) -> StepRecord:
        """Open-loop current step (the PI tuning experiment), measured angle."""
        n = int(round(check_positive("duration", duration) / self.dt))
        k = int(round(check_positive("step_time", step_time) / self.dt))
        for v in (current_before, current_after):
            if not 0 <= v <= self.settings.current_max:
                raise ParameterError(
                    f"step currents must lie in [0, {self.settings.current_max}] A, got {v!r}"
                )
        u = np.where(np.arange(n) < k, current_before, current_after).astype(float)
        r = self.plant.simulate(u)
        noise = self.settings.angle_noise_std * self._rng(2000 + stream).standard_normal(r.timepts.size)
        return StepRecord(r.timepts, r.current, r.angle + noise, k * self.dt)

    def run(
        self,
        controller,
        reference,
        duration: float,
        *,
        control_every: int = 1,
        stream: int = 0,
        label: str = "",
    ) -> BenderResponse:
        """Run a closed loop on the hidden plant with a noisy angle sensor.

        ``controller.step(t, (theta_d, dtheta_d/dt), theta_measured)`` is called every
        ``control_every`` samples, the current held in between (zero-order hold).

        Parameters
        ----------
        controller
            A :class:`~hemkit.controllers.Controller`; it is ``reset()`` first. Its current
            must lie in [0, current_max] (controllers saturate themselves; no silent clipping).
        reference : callable
            ``reference(t) -> (theta_d [deg], dtheta_d/dt [deg/s])`` for an array t.
        duration : float
            [s].
        control_every : int
            Controller period in samples (the seed's SMC ran ~4x slower than its PI loop).
        """
        n = int(round(check_positive("duration", duration) / self.dt)) + 1
        every = check_int("control_every", control_every)
        t = self.dt * np.arange(n)
        yd, dyd = (as_finite_array("reference(t)", v, ndim=1) for v in reference(t))
        self.nominal.check_reference(yd)
        noise = self.settings.angle_noise_std * self._rng(3000 + stream).standard_normal(n)
        controller.reset()
        s = self.plant.initial_state()
        rec = _Recorder(n)
        meas = np.empty(n)
        info: dict[str, np.ndarray] = {}
        u = 0.0
        umax = self.settings.current_max
        rec.put(0, s, 0.0)
        lag = self.dt / (self.settings.angle_lag + self.dt)
        sensed = s.angle
        for k in range(n):
            sensed += lag * (s.angle - sensed)
            meas[k] = sensed + noise[k]
            if k % every == 0:
                u, inf = controller.step(float(t[k]), (float(yd[k]), float(dyd[k])), float(meas[k]))
                if not (0.0 <= u <= umax * (1 + 1e-12)):
                    raise ParameterError(
                        f"controller returned current {u!r} A at t = {t[k]:.4g} s; the "
                        f"experiment accepts [0, {umax}] A"
                    )
                for key, v in inf.items():
                    info.setdefault(key, np.full(n, np.nan))[k] = v
                truth = self._uncertain_term(controller, u)
                if truth is not None:
                    info.setdefault("uncertain_true", np.full(n, np.nan))[k] = truth
            if k + 1 < n:
                _, s = self.plant.step(u, s)
                rec.put(k + 1, s, u)
        return rec.response(t, s, measured_angle=meas, reference=yd, info=info, label=label)

    def _uncertain_term(self, controller, u):
        """The true value of the uncertain line of (4.27) at the controller's observer state."""
        obs = getattr(controller, "observer", None)
        nom = getattr(controller, "nominal_thermal", None)
        if obs is None or nom is None:
            return None
        tr = self.true_thermal
        tt = obs.state.temperature - nom.T_inf
        return (
            -(tr.h - nom.h) * tt + (tr.H - nom.H) * obs.state.martensite_rate + (tr.gamma - nom.gamma) * u * u
        )


def make_experiment(
    preset: str | Path = "niti_bender_illustrative",
    *,
    grid: GridParams | None = None,
    seed: int = 0,
    **settings,
) -> BenderExperiment:
    """A :class:`BenderExperiment` on the preset's nominal bender (dt = 1/sample_rate)."""
    p = load_bender_preset(preset)
    import dataclasses

    st = dataclasses.replace(p["experiment"], **settings) if settings else p["experiment"]
    nominal = SmaBender.from_preset(preset, grid=grid, dt=1.0 / st.sample_rate)
    return BenderExperiment(nominal, st, seed=seed)


# ----------------------------------------------------------------------------- estimation
# The boundary for the Bayesian estimation of (h, H, gamma) (seed sec. 4.5.1): a sum of
# squares of the heat balance against heating/cooling records. Any sampler plugs in here: the
# posterior of q = (h, H, gamma) with a flat prior and Gaussian noise of variance s^2 is
# exp(-SS(q) / (2 s^2)).
@dataclass(frozen=True)
class ThermalData:
    """A heating/cooling record prepared for estimation.

    Attributes
    ----------
    dt : float
        Sample period [s].
    current : ndarray
        u [A] over the step ending at each sample.
    temperature : ndarray
        Measured T [K].
    martensite_change : ndarray
        dm over the step ending at each sample (nominal HEM driven by the smoothed measured T).
    T_inf : float
        [K].
    """

    dt: float
    current: np.ndarray
    temperature: np.ndarray
    martensite_change: np.ndarray
    T_inf: float


def prepare_thermal_data(
    record: ThermalRecord, nominal: SmaBender, *, smooth: int = 9, oracle: bool = False
) -> ThermalData:
    """Phase changes of a record: the nominal bender driven by the measured temperature.

    The latent-heat input F = dm/dt of (4.26) is not measured; as in [8] it comes from the
    SMA model, here driven by the measured temperature smoothed by a centred moving average
    of ``smooth`` samples (so thermocouple noise does not drive spurious minor loops).
    ``oracle=True`` uses the hidden plant's m(t) instead (simulation only: with it the
    estimation model is exact, which checks the estimator's statistics).
    """
    t = as_finite_array("record.temperature", record.temperature, ndim=1)
    if oracle:
        if record.true_martensite is None:
            raise ParameterError("oracle=True needs a record with true_martensite (a simulated record)")
        dm = np.r_[0.0, np.diff(record.true_martensite)]
        return ThermalData(
            float(record.timepts[1] - record.timepts[0]),
            np.asarray(record.current, float),
            t,
            dm,
            nominal.thermal.T_inf,
        )
    w = check_int("smooth", smooth)
    ts = np.convolve(np.pad(t, (w // 2, w - 1 - w // 2), mode="edge"), np.ones(w) / w, mode="valid")
    dt = float(record.timepts[1] - record.timepts[0])
    b = nominal if abs(nominal.dt - dt) < 1e-12 else nominal.with_dt(dt)
    s = b.initial_state(temperature=float(ts[0]))
    dm = np.zeros(t.size)
    for k in range(1, t.size):
        m0 = s.martensite
        _, s = b.step_temperature(float(ts[k]), s)
        dm[k] = s.martensite - m0
    return ThermalData(dt, np.asarray(record.current, float), t, dm, nominal.thermal.T_inf)


def heat_balance_temperature(q, data: ThermalData) -> np.ndarray:
    """Model temperature [K] of the record for q = (h, H, gamma) (the plant's recursion).

    T_{k+1} = (T_k + dt (h T_inf + gamma u_{k+1}^2) + H dm_{k+1}) / (1 + h dt), T_0 = T_inf.
    """
    from scipy.signal import lfilter

    h, big_h, gamma = (float(v) for v in q)
    c = 1.0 / (1.0 + h * data.dt)
    x = c * (data.dt * (h * data.T_inf + gamma * data.current**2) + big_h * data.martensite_change)
    x[0] = 0.0
    return lfilter([1.0], [1.0, -c], x, zi=[data.T_inf])[0]


def thermal_residuals(q, data) -> np.ndarray:
    """Measured minus modelled temperature [K] over one record or a list of records."""
    items = data if isinstance(data, list | tuple) else [data]
    return np.concatenate([d.temperature - heat_balance_temperature(q, d) for d in items])


def thermal_sum_of_squares(q, data) -> float:
    """SS(q) = sum of squared temperature residuals [K^2] (the sampler's target)."""
    if np.any(np.asarray(q, dtype=float) <= 0):
        return math.inf
    r = thermal_residuals(q, data)
    return float(r @ r)


@dataclass(frozen=True)
class ThermalPosterior:
    """Posterior summary of q = (h, H, gamma).

    Attributes
    ----------
    names : tuple of str
        ('h', 'H', 'gamma').
    mean : ndarray, shape (3,)
        Posterior means (h [1/s], H [K], gamma [K/(A^2 s)]).
    interval : ndarray, shape (3, 2)
        Central 95 % intervals.
    noise_std : float
        Estimated temperature noise [K].
    method : str
        'laplace' (Gaussian at the least-squares estimate) or the sampler's name.
    samples : ndarray or None
        Chain (n, 3) if a sampler was used.
    cov : ndarray, shape (3, 3)
    residual_autocorrelation : float
        Lag-1 autocorrelation rho of the residuals (covariance inflated by (1+rho)/(1-rho)).
    """

    names: tuple
    mean: np.ndarray
    interval: np.ndarray
    noise_std: float
    method: str
    cov: np.ndarray
    samples: np.ndarray | None = None
    residual_autocorrelation: float = 0.0

    @property
    def half_widths(self) -> np.ndarray:
        """(Delta h, Delta H, Delta gamma): the larger distance of mean to a 95 % end."""
        return np.max(np.abs(self.interval - self.mean[:, None]), axis=1)

    def heat_balance(self, T_inf: float) -> HeatBalance:  # noqa: N803 - the seed's symbol
        """The mean values as a :class:`HeatBalance`."""
        return HeatBalance(
            h=float(self.mean[0]), H=float(self.mean[1]), gamma=float(self.mean[2]), T_inf=T_inf
        )

    def covers(self, q) -> np.ndarray:
        """Whether each of q = (h, H, gamma) lies in its 95 % interval."""
        q = np.asarray(q, dtype=float)
        return (self.interval[:, 0] <= q) & (q <= self.interval[:, 1])


def estimate_heat_balance(
    data, q0, *, sampler="dram", n_samples: int = 5000, burn: float = 0.2, seed: int = 0
) -> ThermalPosterior:
    """Bayesian estimate of (h, H, gamma) from prepared heating/cooling records.

    Parameters
    ----------
    data : ThermalData or list of ThermalData
    q0 : array_like, shape (3,)
        Starting values (h, H, gamma) of the least-squares fit.
    sampler : {'dram', 'laplace'} or callable, default 'dram'
        'dram': :func:`hemkit.calibrate.dram` on SS(q) (flat prior on q > 0, noise variance
        sampled), started at the least-squares estimate with its covariance; intervals are
        the chain's 2.5/97.5 % quantiles. 'laplace': the Gaussian approximation at the
        least-squares estimate, cov = s^2 (J^T J)^-1 (exact in H and gamma, which enter
        linearly). A callable ``sampler(ss, q_start, cov_start, noise_var, n_obs) -> (n, 3)``
        is used as given.
    n_samples : int
        DRAM chain length (the first ``burn`` fraction is discarded).
    burn : float
        Burn-in fraction in [0, 1).
    seed : int
        DRAM seed.

    Notes
    -----
    Residuals are not white: F comes from the nominal HEM driven by the measured temperature,
    so model error is correlated in time. They are treated as AR(1) with the residuals' lag-1
    autocorrelation rho: the effective number of observations is n (1 - rho)/(1 + rho), so
    both the Laplace covariance and the sampled likelihood (SS and n divided by
    (1 + rho)/(1 - rho)) are widened by that factor.

    Returns
    -------
    ThermalPosterior
    """
    from scipy.optimize import least_squares
    from scipy.stats import norm

    q0 = as_finite_array("q0", q0, ndim=1)
    if q0.shape != (3,) or (q0 <= 0).any():
        raise ParameterError(f"q0 must be three positive values (h, H, gamma), got {q0!r}")
    if not (callable(sampler) or sampler in ("dram", "laplace")):
        raise ParameterError(f"unknown sampler {sampler!r}; valid: 'dram', 'laplace' or a callable")
    burn = check_finite("burn", burn)
    if not 0 <= burn < 1:
        raise ParameterError(f"burn must be in [0, 1), got {burn!r}")
    scale = q0.copy()
    fit = least_squares(lambda z: thermal_residuals(z * scale, data), np.ones(3), method="lm", x_scale="jac")
    qhat = fit.x * scale
    r = fit.fun
    n = r.size
    s2 = float(r @ r) / (n - 3)
    jac = fit.jac / scale[None, :]
    rho = min(max(float(r[1:] @ r[:-1]) / float(r @ r), 0.0), 0.99)
    inflation = (1.0 + rho) / (1.0 - rho)
    cov = inflation * s2 * np.linalg.inv(jac.T @ jac)
    names = ("h", "H", "gamma")
    if sampler == "laplace":
        sd = np.sqrt(np.diag(cov))
        z = norm.ppf(0.975)
        iv = np.column_stack([qhat - z * sd, qhat + z * sd])
        return ThermalPosterior(names, qhat, iv, math.sqrt(s2), "laplace", cov, None, rho)

    def ss(q):
        return thermal_sum_of_squares(q, data) / inflation

    if sampler == "dram":
        from .calibrate import dram

        n_s = check_int("n_samples", n_samples, minimum=100)
        res = dram(
            ss,
            qhat,
            cov,
            n_samples=n_s,
            kind="ss",
            n_obs=n / inflation,
            sigma2=s2,
            lower=np.zeros(3),
            seed=seed,
        )
        chain = res.samples[int(burn * n_s) :]
        method = "dram"
    else:
        chain = np.asarray(sampler(ss, qhat, cov, s2, n / inflation), dtype=float)
        method = "sampler"
    iv = np.percentile(chain, [2.5, 97.5], axis=0).T
    return ThermalPosterior(names, chain.mean(axis=0), iv, math.sqrt(s2), method, np.cov(chain.T), chain, rho)


# ----------------------------------------------------------------------------- references, metrics
def sine_reference(frequency: float, *, low: float = 10.0, high: float = 50.0):
    """theta_d(t) = mid - amp cos(2 pi f t) [deg] (starts at ``low``), with its derivative."""
    f = check_positive("frequency [Hz]", frequency)
    mid, amp = 0.5 * (low + high), 0.5 * (high - low)
    w = 2.0 * math.pi * f

    def ref(t):
        t = np.asarray(t, dtype=float)
        return mid - amp * np.cos(w * t), amp * w * np.sin(w * t)

    return ref


def square_reference(frequency: float, *, low: float = 10.0, high: float = 50.0):
    """Square wave [deg] with its derivative 0 (the edges are not differentiable).

    ``low`` for the first half period, then ``high``: for 0.1 Hz the 50 -> 10 deg edges fall
    at 10 and 20 s as in seed Fig. 4.7(c).
    """
    period = 1.0 / check_positive("frequency [Hz]", frequency)

    def ref(t):
        t = np.asarray(t, dtype=float)
        return np.where((t % period) < 0.5 * period, low, high), np.zeros_like(t)

    return ref


@dataclass(frozen=True)
class TrackingMetrics:
    """Tracking figures of one closed-loop bender run (true angle, t >= ``t_start``).

    Attributes
    ----------
    rms_error, max_error : float
        [deg].
    overshoot_down, overshoot_up : ndarray
        [deg] beyond the new level after each falling / rising reference edge (empty if none).
    bound_exceeded : float
        Fraction of controller samples where |true uncertain term of (4.27)| > the bound (NaN
        without a bound).
    current_chatter : float
        RMS of the sample-to-sample current change [A].
    """

    rms_error: float
    max_error: float
    overshoot_down: np.ndarray
    overshoot_up: np.ndarray
    bound_exceeded: float
    current_chatter: float


def tracking_metrics(resp: BenderResponse, *, t_start: float = 3.0) -> TrackingMetrics:
    """:class:`TrackingMetrics` of a closed-loop response."""
    if resp.reference is None:
        raise ParameterError("tracking_metrics needs a closed-loop response")
    t, y, r = resp.timepts, resp.angle, resp.reference
    m = t >= t_start
    e = (y - r)[m]
    jumps = np.flatnonzero(np.abs(np.diff(r)) > 1.0) + 1
    down, up = [], []
    for i, j in enumerate(jumps):
        if t[j] < t_start:
            continue
        end = jumps[i + 1] if i + 1 < jumps.size else t.size
        seg = y[j:end]
        if r[j] < r[j - 1]:
            down.append(max(float(np.max(r[j] - seg)), 0.0))
        else:
            up.append(max(float(np.max(seg - r[j])), 0.0))
    b, d = resp.info.get("bound"), resp.info.get("uncertain_true")
    if b is None or d is None:
        frac = math.nan
    else:
        ok = np.isfinite(b) & np.isfinite(d)
        frac = float(np.mean(np.abs(d[ok]) > b[ok])) if ok.any() else math.nan
    return TrackingMetrics(
        float(np.sqrt(np.mean(e * e))),
        float(np.max(np.abs(e))),
        np.array(down),
        np.array(up),
        frac,
        float(np.sqrt(np.mean(np.diff(resp.current) ** 2))),
    )
