"""SMA bending actuator: the plant (current in, tip angle out) and its response.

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
:class:`~hemkit.models.ThermalShapeMemoryAlloy`: T* = (T_k + dt (h T_inf + gamma u^2)) /
(1 + h dt), then T_{k+1} = T* + H (X(T_{k+1}) - X_k) / (1 + h dt), X(T) = int (x_M+ + x_M- +
x_Mt) nu / int nu the martensite fraction after the phase step at (sigma_k, T), solved for
T_{k+1} (``hemkit._kernels.sma.evolve_sma_thermal``). The phase step thus sees the temperature
after its own latent heat, the one a thermocouple records at t_{k+1}: the HEM driven by the
recorded temperature reproduces the plant's phase change (tested), which is what the
estimation of (h, H, gamma) assumes (:mod:`hemkit.calibrate.thermal`). (Until issue 23 the phase
step saw T*, up to 0.56 K from the recorded T.) T_{k+1} (1 + h dt) = T_k + dt (h T_inf +
gamma u^2) + H (X_{k+1} - X_k) holds to round-off (tested). The rates see the stress of the
previous step; the stress and angle at t_{k+1} then follow from the new phase fractions
exactly. :class:`HeatBalance` carries the seed's symbols
(h, H, gamma, T_inf) and converts to :class:`~hemkit.params.SmaThermalParams`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validate import as_finite_array, check_finite, check_int, check_positive
from ..exceptions import ParameterError
from ..models import ShapeMemoryAlloy, SmaThermalState, ThermalShapeMemoryAlloy
from ..params import GridParams, load_preset
from .bender_params import BenderGeometry, HeatBalance, load_bender_preset

__all__ = ["BenderResponse", "BenderState", "SmaBender"]

#: the per-sample series of a run: the recorder's arrays, BenderResponse's fields of the same
#: names and its DataFrame columns, in this order
_SERIES = ("angle", "temperature", "stress", "martensite", "current")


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

    Raises
    ------
    ParameterError
        If ``model`` has no fixed time step (``dt``), ``geometry`` is not a BenderGeometry or
        ``thermal`` is not a HeatBalance.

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
        x_k = state.martensite
        model, t_k = self._thermal_model, state.temperature
        if thermal is not None or extra_rate != 0.0:
            # the observer: the same scheme with its nominal heat balance. Its correction
            # e = L (theta - theta_o) enters T* = (T_k + dt (h T_inf + gamma u^2 + e)) / (1 + h dt)
            # like a start from T_k + dt e (kept >= 1 K)
            hb = self.thermal if thermal is None else thermal
            t_k = max(t_k + self.dt * check_finite("extra_rate [K/s]", extra_rate), 1.0)
            model = ThermalShapeMemoryAlloy(self.model, hb.to_sma_thermal_params(), dt=self.dt)
        y, hem = model.step((state.stress, u), SmaThermalState(state.hem.fractions, None, 0.0, t_k))
        temp = float(y[1])
        ints = self.model.integrals(hem)
        x = float(ints.sum()) / self._mass
        sigma, theta = self._stress_angle(ints)
        return theta, BenderState(hem, temp, sigma, theta, x, (x - x_k) / self.dt)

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
        series = {name: getattr(self, name) for name in _SERIES}
        return BenderResponse(timepts=t, **series, final_state=final, **extra)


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

        cols = {name: getattr(self, name) for name in _SERIES}
        if self.reference is not None:
            cols.update(reference=self.reference, measured_angle=self.measured_angle)
        cols.update(self.info)
        return pd.DataFrame(cols, index=pd.Index(self.timepts, name="time"))
