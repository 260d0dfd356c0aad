"""Feasibility of a reference trajectory for the rod actuator (seed sec. 4.3.2), re-derived.

Perfect tracking y = y_d of dy/dt = a y + b eps_mat (4.3) needs the material strain (4.15)

    eps_req(t) = (dy_d/dt - a y_d)/b.

For y_d = A sin(w t) + K (4.14): eps_req = r sin(w t + phi) - a K/b with r = A sqrt(w^2 + a^2)/b
and phi = atan2(w, -a) (the seed's tan^-1(w/a) is in the wrong quadrant for a < 0).

Strain bounds over 0 <= E <= E_max with fractions in [0, 1] and x+ + x- <= 1 (eq. 4.16):
eps_max = s_E sigma0 + eps90_R + d E_max + eps_Delta_R (reached at saturation) and the
re-derived lower bound eps_min = s_E sigma0 + eps90_R + min(0, eps_Delta_R - d E_max).

Rate bounds (4.19)-(4.23). From (2.22) with only 90-degree switching,
d(x+ - x-)/dt = -(p+90 + p90+ - p90-) x+ + (p-90 + p90- - p90+) x- + p90+ - p90- (the seed's
(4.20) prints a minus on the x- term) and d(x+ + x-)/dt = -(p+90 x+ + p-90 x-) + (p90+ + p90-) x90.
With 0 <= p <= 1/tau: |d(x+ - x-)/dt| <= 1/tau and -1/tau <= d(x+ + x-)/dt <= 2/tau per cell (the
seed's -3/tau <= . <= 2/tau is looser but valid). Hence, for 0 <= E <= E_max, |dE/dt| <= dE_max:

    upper: d deps/dt <= d dE_max + (d E_max + 2 eps_Delta_R)/tau
    lower: d deps/dt >= -(d dE_max + (d E_max + eps_Delta_R)/tau)

A sinusoid needs |d eps_req/dt| to reach r w in both directions, so r w must not exceed either
side. The seed's (4.23) is r w <= d dE_max + (2/tau)(d E_max + eps_Delta_R): the upper side
with its looser per-cell bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validate import as_finite_array, check_finite, check_positive, check_timepts
from ..actuators import RodActuator
from ..exceptions import ParameterError

__all__ = [
    "FeasibilityResult",
    "Inequality",
    "check_reference",
    "reachable_strain_range",
    "sinusoid_feasibility",
    "strain_bounds",
]


@dataclass(frozen=True)
class Inequality:
    """One inequality lhs <= rhs (or lhs >= rhs for ``sense='>='``)."""

    name: str
    lhs: float
    rhs: float
    sense: str = "<="

    @property
    def holds(self) -> bool:
        """Whether the inequality holds."""
        return self.lhs <= self.rhs if self.sense == "<=" else self.lhs >= self.rhs

    def __str__(self) -> str:
        return (
            f"{self.name}: {self.lhs:.5g} {self.sense} {self.rhs:.5g} -> {'holds' if self.holds else 'FAILS'}"
        )


@dataclass(frozen=True)
class FeasibilityResult:
    """Both sides of each feasibility inequality of a sinusoidal reference.

    Attributes
    ----------
    inequalities : tuple of Inequality
        ``'max_strain (4.17)'``, ``'min_strain'`` (re-derived), ``'rate (4.23, seed)'``,
        ``'rate upper (re-derived)'``, ``'rate lower (re-derived)'``.
    r : float
        Amplitude A sqrt(w^2 + a^2)/b of eps_req [-].
    phase : float
        phi [rad] of eps_req = r sin(w t + phi) - a K/b.
    offset : float
        -a K/b [-].
    """

    inequalities: tuple
    r: float
    phase: float
    offset: float
    extra: dict = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        """All necessary conditions hold (not sufficient: the bounds are crude)."""
        return all(i.holds for i in self.inequalities)

    def __getitem__(self, name: str) -> Inequality:
        for i in self.inequalities:
            if i.name == name:
                return i
        raise KeyError(name)


def strain_bounds(material, field_max: float) -> tuple[float, float]:
    """(eps_min, eps_max) [-] of the 90-degree strain (2.27) over 0 <= E <= ``field_max``.

    Examples
    --------
    >>> import hemkit as hk
    >>> lo, hi = strain_bounds(hk.load_preset("pzt_90deg_smith2005").material, 1e6)
    >>> bool(lo < 0.0 < hi)
    True
    """
    e_max = check_positive("field_max", field_max)
    base = material.elastic_compliance * material.prestress + material.remanence_strain_90
    d = material.piezoelectric_constant
    de = material.remanence_strain_delta
    return base + min(0.0, de - d * e_max), base + d * e_max + de


def reachable_strain_range(model, *, duration: float, field_max: float | None = None,
                           initial_state="poled") -> tuple[float, float]:  # fmt: skip
    """(eps_lo, eps_hi) [-]: the strain range a 90-degree model reaches from ``initial_state``.

    The bounds of :func:`strain_bounds` hold over all states (fractions anywhere in [0, 1]); from a
    given state with 0 <= E <= E_max the material reaches much less. Here eps_lo is the lowest
    strain of E = 0 held for ``duration`` (the remanent strain, relaxing) and eps_hi the highest
    of E = ``field_max`` held. For the macroscopic strain (2.27) a field E >= 0 adds d E S1 >= 0
    on a poled state and moves 90-degree cells into the 180-degree states, so no admissible field
    history goes below the E = 0 hold: checked against random field histories in
    tests/test_feasibility.py (an empirical check, not a proof). A reference whose required strain
    (4.15) falls below eps_lo is unreachable at those times, whatever the controller.

    Parameters
    ----------
    model : Ferroelectric90
    duration : float
        How long [s] the field is held (the reference's length), > 0.
    field_max : float, optional
        E_max [V/m]; default the model's input maximum (its table's, if table-driven).
    initial_state
        As for ``model.simulate`` (default 'poled').

    Raises
    ------
    ParameterError
        If the model has no table and ``field_max`` is not given.
    """
    dur = check_positive("duration", duration)
    if field_max is None:
        table = getattr(model, "table", None)
        if table is None:
            raise ParameterError("field_max is required for a model without a table")
        field_max = float(table.inputs.maximum)
    e_max = check_positive("field_max", field_max)
    n = max(2, int(math.ceil(dur / model.dt)) + 1)
    t = model.dt * np.arange(n)
    lo = model.simulate(t, np.zeros(n), initial_state).strain
    hi = model.simulate(t, np.full(n, e_max), initial_state).strain
    return float(lo[1:].min()), float(hi[1:].max())


def sinusoid_feasibility(material, actuator: RodActuator, *, amplitude: float, frequency: float,
                         offset: float, field_max: float, field_rate_max: float,
                         reachable: tuple[float, float] | None = None) -> FeasibilityResult:  # fmt: skip
    """Evaluate the bounds (4.17) and (4.23) (and their re-derived forms) for y_d = A sin(w t) + K.

    Parameters
    ----------
    material : Ferro90Material
    actuator : RodActuator
    amplitude : float
        A [-] (half the peak-to-peak strain), >= 0.
    frequency : float
        w [rad/s], > 0.
    offset : float
        K [-].
    field_max : float
        E_max [V/m] (assumed to saturate the material).
    field_rate_max : float
        dE_max [V/m/s], a bound on |dE/dt| (E_max / control period for a sampled control).
    reachable : (eps_lo, eps_hi), optional
        The strain range reachable from the actual initial state (:func:`reachable_strain_range`);
        adds ``'min_strain (reachable)'`` and ``'max_strain (reachable)'``. The seed's bounds and
        ``'min_strain'`` hold over all states and miss an unreachable trough.

    Raises
    ------
    ParameterError
        If ``actuator`` is not a RodActuator, eps_Delta_R < 0 (seed assumption 4), or ``reachable``
        is not an ordered pair.

    Examples
    --------
    >>> import hemkit as hk
    >>> p = hk.load_preset("pzt_90deg_smith2005")
    >>> rod = RodActuator.from_preset(p)
    >>> res = sinusoid_feasibility(p.material, rod, amplitude=1e-4, frequency=20 * np.pi,
    ...                            offset=3e-4, field_max=2e6, field_rate_max=2e9)
    >>> round(res["max_strain (4.17)"].rhs, 7), res.feasible
    (0.0010125, True)
    """
    if not isinstance(actuator, RodActuator):
        raise ParameterError(f"actuator must be a RodActuator, got {type(actuator).__name__}")
    amp = check_positive("amplitude", amplitude, allow_zero=True)
    w = check_positive("frequency", frequency)
    k_off = check_finite("offset", offset)
    e_max = check_positive("field_max", field_max)
    de_max = check_positive("field_rate_max", field_rate_max)
    a, b = actuator.a, actuator.b
    r = amp * math.hypot(w, a) / b
    phase = math.atan2(w, -a)
    off = -a * k_off / b
    eps_min, eps_max = strain_bounds(material, e_max)
    d = material.piezoelectric_constant
    de = material.remanence_strain_delta
    tau = material.relaxation_time
    if de < 0:
        raise ParameterError("the bounds assume eps_Delta_R >= 0 (seed assumption 4)")
    seed_rate = d * de_max + 2.0 / tau * (d * e_max + de)
    upper = d * de_max + (d * e_max + 2.0 * de) / tau
    lower = d * de_max + (d * e_max + de) / tau
    ineq = (
        Inequality("max_strain (4.17)", r + off, eps_max),
        Inequality("min_strain", off - r, eps_min, ">="),
        Inequality("rate (4.23, seed)", r * w, seed_rate),
        Inequality("rate upper (re-derived)", r * w, upper),
        Inequality("rate lower (re-derived)", r * w, lower),
    )
    if reachable is not None:
        lo, hi = (check_finite("reachable", v) for v in reachable)
        if lo > hi:
            raise ParameterError(f"reachable must be (eps_lo, eps_hi) with eps_lo <= eps_hi, got "
                                 f"{reachable!r}")
        ineq = ineq + (Inequality("min_strain (reachable)", off - r, lo, ">="),
                       Inequality("max_strain (reachable)", r + off, hi))  # fmt: skip
    return FeasibilityResult(ineq, r, phase, off)


@dataclass(frozen=True)
class ReferenceCheck:
    """Result of :func:`check_reference`.

    Attributes
    ----------
    timepts, required_strain : the eps_req of (4.15) at each time [-]
    inverse : InverseResponse of the model on ``required_strain``
    max_residual : max |achieved - required| [-] (after the first sample)
    n_infeasible : steps the inverse could not reach
    """

    timepts: np.ndarray
    required_strain: np.ndarray
    inverse: object = field(repr=False)
    max_residual: float = 0.0
    n_infeasible: int = 0
    tolerance: float = 0.0

    @property
    def feasible(self) -> bool:
        """No infeasible step and the residual within the tolerance."""
        return self.n_infeasible == 0 and self.max_residual <= self.tolerance


def check_reference(model, actuator: RodActuator, timepts, reference, *, reference_derivative=None,
                    initial_state="poled", tolerance: float | None = None) -> ReferenceCheck:  # fmt: skip
    """General feasibility: eps_req of (4.15) for any reference, then whether the inverse reaches it.

    Parameters
    ----------
    model : Ferroelectric90
        Table-driven with ``dt`` equal to the step of ``timepts``.
    actuator : RodActuator
    timepts, reference : array_like
        Reference y_d [-] at uniform times [s].
    reference_derivative : array_like, optional
        dy_d/dt [1/s]; default ``numpy.gradient``.
    tolerance : float, optional
        Accepted max residual [-]; default half the field quantization step times d (the strain
        one level of the d E term spans).

    Raises
    ------
    ParameterError
        If ``actuator`` is not a RodActuator or the reference (or its derivative) does not match
        ``timepts`` in length.
    """
    import warnings

    from ..exceptions import HemkitWarning
    from ..inverse import invert

    if not isinstance(actuator, RodActuator):
        raise ParameterError(f"actuator must be a RodActuator, got {type(actuator).__name__}")
    t = check_timepts(timepts)
    yd = as_finite_array("reference", reference, ndim=1)
    if yd.size != t.size:
        raise ParameterError(f"reference has {yd.size} samples but timepts has {t.size}")
    dyd = np.gradient(yd, t) if reference_derivative is None else as_finite_array(
        "reference_derivative", reference_derivative, ndim=1)  # fmt: skip
    if dyd.size != t.size:
        raise ParameterError(f"reference_derivative has {dyd.size} samples but timepts has {t.size}")
    req = (dyd - actuator.a * yd) / actuator.b
    if tolerance is None:
        tolerance = 0.5 * model.table.inputs.step * model.material.piezoelectric_constant
    tol = check_positive("tolerance", tolerance, allow_zero=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)  # infeasible steps are counted below
        inv = invert(model, t, req, initial_state=initial_state, output="strain")
    res = np.abs(inv.residuals[1:])
    return ReferenceCheck(t, req, inv, float(res.max()) if res.size else 0.0, int(inv.infeasible.sum()), tol)
