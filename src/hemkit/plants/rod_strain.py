"""The rod actuator (4.3)/(6.11) driven by the 90-degree strain HEM: the plant of seed Chapter 6.

:class:`RodStrainPlant` holds only plain parameter dataclasses (so it pickles cheaply to the
collocation workers) and runs the compiled forward model and its discrete adjoint
(``hemkit._kernels.adjoint``). The cost functions and the optimiser are in
:mod:`hemkit.controllers.optimal`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from .._kernels import adjoint as _k
from .._validate import as_finite_array, check_finite, check_positive
from ..exceptions import ParameterError
from ..grid import Grid, build_grid
from ..params import ActuatorParams, DensityParams, Ferro90Material, GridParams, Preset, load_preset
from ..rates import rate_law_90
from .linear import LinearActuator

__all__ = ["RodStrainPlant", "rod_actuator_coefficients"]


def rod_actuator_coefficients(actuator: ActuatorParams, material: Ferro90Material) -> tuple[float, float]:
    """(a, b) [1/s] of the rod (4.3)/(6.11): a = -(A + s_E L k)/(s_E L c), b = A/(s_E L c).

    The same :meth:`ActuatorParams.coefficients` that :class:`hemkit.actuators.RodActuator`
    is built from, so the adjoint's rod and the closed loop's rod cannot drift apart.

    Examples
    --------
    >>> import hemkit as hk
    >>> p = hk.load_preset("pzt_90deg_smith2005")
    >>> a, b = rod_actuator_coefficients(p.actuator, p.material)
    >>> s, r = p.material.elastic_compliance, p.actuator
    >>> bool(np.isclose(b, r.area / (s * r.length * r.damping)))
    True
    >>> bool(np.isclose(a, -(r.area + s * r.length * r.stiffness) / (s * r.length * r.damping)))
    True
    """
    return actuator.coefficients(material.elastic_compliance)


_DERIVED = {"remanence_strain_delta": "eps_Delta_R [-]; sets remanence_strain_180 = eps_R^90 + value"}


@lru_cache(maxsize=16)
def _grid(densities: DensityParams, grid: GridParams) -> Grid:
    return build_grid(
        densities.coercive_density(), densities.interaction_density(), grid.n_coercive, grid.n_interaction,
        rule=grid.rule, coercive_rule=grid.coercive_rule, interaction_rule=grid.interaction_rule,
        coercive_range=grid.coercive_range, interaction_range=grid.interaction_range,
        renormalize=grid.renormalize,
    )  # fmt: skip


@dataclass(frozen=True)
class RodStrainPlant:
    """Rod actuator with the 90-degree strain HEM, direct activation rates, x+ = 1 at t = 0.

    Parameters
    ----------
    material : Ferro90Material
        Needs ``activation_gamma`` (smooth rates (2.30)).
    densities : DensityParams
    actuator : ActuatorParams
        Rod area, length, stiffness, damping (eq. 4.3).
    grid : GridParams, default 80 x 80
    initial_strain : float, default 0
        y(0) [-]; the rod's time constant 1/|a| ~ 9 us makes it irrelevant after one step.
    linear_part : LinearActuator, optional
        Replaces the rod (6.11) by an n-state linear system dx/dt = F x + G eps_mat,
        y = C x + D eps_mat driven by the material strain, e.g. the reduced distributed rod
        (:meth:`hemkit.plants.DistributedRod.reduce`), advanced by the same implicit Euler
        step; it starts at the equilibrium with y = ``initial_strain`` (at rest for 0). Its
        matrices are fixed: the actuator parameters (``area``, ``stiffness``, ...) then do
        not enter, and :meth:`replace` rejects them.

    Raises
    ------
    ParameterError
        If the material is not a Ferro90Material or lacks ``activation_gamma`` (the adjoint needs
        the smooth activation rates).

    Notes
    -----
    Only plain parameter dataclasses live here, so a plant pickles cheaply to workers; the
    grid is rebuilt (and cached per process) from ``densities`` and ``grid``.
    """

    material: Ferro90Material
    densities: DensityParams
    actuator: ActuatorParams
    grid: GridParams = field(default_factory=GridParams)
    initial_strain: float = 0.0
    linear_part: LinearActuator | None = field(default=None, compare=False)

    def __post_init__(self):
        if not isinstance(self.material, Ferro90Material):
            raise ParameterError(f"material must be a Ferro90Material, got {type(self.material).__name__}")
        if self.material.activation_gamma is None:
            raise ParameterError(
                "the adjoint needs the smooth activation rates: set material.activation_gamma"
            )
        check_finite("initial_strain", self.initial_strain)
        if self.linear_part is not None and not isinstance(self.linear_part, LinearActuator):
            raise ParameterError(
                f"linear_part must be a LinearActuator (e.g. DistributedRod.reduce(n)), got "
                f"{type(self.linear_part).__name__}"
            )

    @classmethod
    def from_preset(cls, preset: str | Preset = "pzt_90deg_smith2005", grid: GridParams | None = None,
                    renormalize: bool = True, linear_part: LinearActuator | None = None):  # fmt: skip
        """From a 90-degree preset with an [actuator] section.

        ``renormalize`` (default True, as ``Ferroelectric90.from_preset``) divides the discrete
        density by its mass so it integrates to exactly 1; False keeps the raw quadrature mass.
        ``linear_part`` replaces the lumped rod (see the class docstring).
        """
        p = preset if isinstance(preset, Preset) else load_preset(preset)
        if not isinstance(p.material, Ferro90Material) or p.actuator is None:  # the 90-degree strain HEM
            raise ParameterError(f"preset {p.name!r} must be a ferro90 model with an [actuator] section")
        g = dataclasses.replace(grid or p.grid, renormalize=bool(renormalize))
        return cls(p.material, p.densities, p.actuator, g, linear_part=linear_part)

    @staticmethod
    def parameter_names() -> tuple[str, ...]:
        """Names :meth:`replace` accepts: material, actuator and scalar density fields."""
        mat = [f.name for f in dataclasses.fields(Ferro90Material)]
        act = [f.name for f in dataclasses.fields(ActuatorParams)]
        den = ["coercive_mean", "coercive_log_std", "interaction_std"]
        return tuple(mat + list(_DERIVED) + act + den)

    def nominal(self, name: str) -> float:
        """The current value of parameter ``name``."""
        self._check_name(name)
        if name == "remanence_strain_delta":
            return self.material.remanence_strain_delta
        for part in (self.material, self.actuator, self.densities):
            if hasattr(part, name):
                return float(getattr(part, name))
        raise AssertionError(name)  # pragma: no cover

    def _check_name(self, name):
        if name not in self.parameter_names():
            raise ParameterError(f"unknown parameter {name!r}; valid: {', '.join(self.parameter_names())}")

    def replace(self, **params: float) -> RodStrainPlant:
        """A plant with changed parameters (validated by the dataclasses).

        Same semantics as the model contract's ``Ferroelectric90.replace``: changed density
        parameters keep the grid nodes (the truncation ranges of this plant) and only change
        the density weights, so outputs depend smoothly on them.
        """
        mat, act, den = {}, {}, {}
        for name, value in params.items():
            self._check_name(name)
            value = check_finite(name, value)
            if name == "remanence_strain_delta":
                mat["remanence_strain_180"] = self.material.remanence_strain_90 + value
            elif hasattr(self.material, name):
                mat[name] = value
            elif hasattr(self.actuator, name):
                if self.linear_part is not None:
                    raise ParameterError(
                        f"{name!r} is an actuator parameter of the lumped rod; this plant's linear part "
                        "is a fixed LinearActuator (linear_part), so it does not enter: vary the material "
                        "or density parameters, or rebuild the linear part"
                    )
                act[name] = value
            else:
                den[name] = value
        grid = self.grid
        if den:  # as Ferroelectric90.replace: keep the grid nodes, recompute only the density weights
            g = self.grid
            grid = dataclasses.replace(
                g,
                coercive_range=g.coercive_range or self.densities.coercive_density().default_range(),
                interaction_range=g.interaction_range or self.densities.interaction_density().default_range(),
            )
        return RodStrainPlant(
            dataclasses.replace(self.material, **mat) if mat else self.material,
            dataclasses.replace(self.densities, **den) if den else self.densities,
            dataclasses.replace(self.actuator, **act) if act else self.actuator,
            grid,
            self.initial_strain,
            self.linear_part,
        )

    # ---------------------------------------------------------------- kernel arguments
    def _args(self):
        g = _grid(self.densities, self.grid)
        m = self.material
        ni, nc = g.shape
        xp0 = np.ones(ni * nc)
        xm0 = np.zeros(ni * nc)
        ei = np.ascontiguousarray(g.interaction_nodes, dtype=float)
        fc = np.ascontiguousarray(g.coercive_nodes, dtype=float)
        w = np.ascontiguousarray(g.weights, dtype=float).reshape(-1)
        # the smooth activation law (2.30) from the one registry: params = (d sigma0 + P_R, 1/tau, gamma)
        law = rate_law_90("activation", m)
        cell = (xp0, xm0, ei, fc, w, law.params, m.remanence_strain_delta * m.prestress)
        return cell

    def _rod(self, dt):
        a, b = rod_actuator_coefficients(self.actuator, self.material)
        alpha = 1.0 / (1.0 - dt * a)
        return alpha, dt * b * alpha

    def simulate(self, dt: float, inputs) -> dict:
        """Run the plant: field samples ``inputs`` [V/m] on the uniform step ``dt`` [s].

        Returns a dict of arrays (n_times,): 'strain' (rod y), 'material_strain'
        (eps_mat, eq. 2.27), 'sum_diff', 'sum_total' (int (x+ -/+ x-) nu).
        """
        dt = check_positive("dt", dt)
        u = np.ascontiguousarray(as_finite_array("inputs", inputs, ndim=1))
        return _simulate(self, dt, u)

    def gradient(self, dt: float, inputs, sim: dict, grad_strain) -> np.ndarray:
        """dJ/du_n [1/(V/m) x J] from the seeds ``grad_strain[n]`` = dJ/dy_n (discrete adjoint)."""
        u = np.ascontiguousarray(as_finite_array("inputs", inputs, ndim=1))
        gy = np.ascontiguousarray(as_finite_array("grad_strain", grad_strain, ndim=1))
        if gy.size != u.size:
            raise ParameterError(f"grad_strain must have {u.size} entries, got {gy.size}")
        return _gradient(self, dt, u, sim, gy)


def _linear(plant: RodStrainPlant, dt: float):
    """Kernel operands of the n-state linear part (phi, gamma, c, d, x0, y0), cached per step."""
    key = (id(plant.linear_part), dt, plant.initial_strain)
    hit = _LINEAR_CACHE.get(key)
    if hit is not None and hit[0] is plant.linear_part:
        return hit[1]
    lp = plant.linear_part
    phi, gam = lp.discretize(dt, "implicit_euler")
    y0 = plant.initial_strain
    x0 = np.zeros(lp.n_states) if y0 == 0.0 else lp.equilibrium_state(y0)
    ops = (np.ascontiguousarray(phi), np.ascontiguousarray(gam), np.ascontiguousarray(lp.output_vector),
           float(lp.feedthrough), np.ascontiguousarray(x0, dtype=float), float(y0))  # fmt: skip
    if len(_LINEAR_CACHE) > 8:
        _LINEAR_CACHE.clear()
    _LINEAR_CACHE[key] = (lp, ops)
    return ops


_LINEAR_CACHE: dict = {}


def _simulate(plant: RodStrainPlant, dt: float, u: np.ndarray) -> dict:
    n = u.size
    sd, st = np.empty(n), np.empty(n)
    _k.hem90_sums(dt, u, *plant._args(), sd, st)
    m = plant.material
    if plant.linear_part is not None:
        eps, y = np.empty(n), np.empty(n)
        c0 = m.elastic_compliance * m.prestress + m.remanence_strain_90
        lin = _linear(plant, dt)
        _k.lti_strain(u, sd, st, (c0, m.piezoelectric_constant, m.remanence_strain_delta), lin, eps, y,
                      np.empty(2 * lin[4].size))  # fmt: skip
        return {"strain": y, "material_strain": eps, "sum_diff": sd, "sum_total": st}
    alpha, beta = plant._rod(dt)
    eps, y = np.empty(n), np.empty(n)
    c0 = m.elastic_compliance * m.prestress + m.remanence_strain_90
    _k.rod_strain(u, sd, st, c0, m.piezoelectric_constant, m.remanence_strain_delta, alpha, beta,
                  plant.initial_strain, eps, y)  # fmt: skip
    return {"strain": y, "material_strain": eps, "sum_diff": sd, "sum_total": st}


def _gradient(plant: RodStrainPlant, dt: float, u: np.ndarray, sim: dict, gy: np.ndarray) -> np.ndarray:
    n = u.size
    m = plant.material
    grad_u = np.zeros(n)
    g_diff, g_total = np.empty(n), np.empty(n)
    if plant.linear_part is not None:
        lin = _linear(plant, dt)
        mat = (0.0, m.piezoelectric_constant, m.remanence_strain_delta)
        _k.lti_adjoint(u, sim["sum_diff"], mat, lin, gy, grad_u, g_diff, g_total, np.empty(2 * lin[4].size))
    else:
        alpha, beta = plant._rod(dt)
        _k.rod_adjoint(u, sim["sum_diff"], m.piezoelectric_constant, m.remanence_strain_delta, alpha, beta,
                       gy, grad_u, g_diff, g_total)  # fmt: skip
    _k.hem90_adjoint(dt, u, *plant._args(), g_diff, g_total, grad_u, np.empty(n), np.empty(n),
                     np.empty((8, n)))  # fmt: skip
    return grad_u


def _forward_task(plant: RodStrainPlant, dt: float, u: np.ndarray) -> dict:
    return _simulate(plant, dt, u)


def _adjoint_task(plant: RodStrainPlant, dt: float, u: np.ndarray, sim: dict, gy: np.ndarray) -> np.ndarray:
    return _gradient(plant, dt, u, sim, gy)


# ------------------------------------------------------------------------- collocation
