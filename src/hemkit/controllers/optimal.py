"""Optimal tracking control of the rod actuator, deterministic and uncertain (seed ch. 6).

The field is parameterised (eq. 6.12-6.13) as piecewise-constant or piecewise-linear on n
pieces of the horizon [0, T]; the plant is the rod (6.11) dy/dt = a y + b eps_mat[E] with
the 90-degree strain model, direct activation-energy rates, all dipoles initially positive
(x+ = 1), advanced by implicit Euler on a uniform step. The discrete cost is minimised by
``scipy.optimize.minimize`` with the exact gradient of that discrete cost (the discrete
adjoint in ``hemkit._kernels.adjoint``, one adjoint per collocation point).

Costs. With the discrete norm ||v||^2 = tracking_weight h sum_{n>=1} v_n^2 +
final_weight v_N^2 (the rectangle rule of (6.14) on the implicit-Euler times, plus the
final-position error the seed's sec. 7.2 proposes), the tracking error ytilde = y - y_D, and
over the collocation rule (nodes z_q, weights w_q):

* ytilde_avg,n = sum_q w_q ytilde_n(z_q)                     (6.20)
* ytilde_var,n = sum_q w_q (ytilde_n(z_q) - ytilde_avg,n)^2  (6.21)
* J_avg = ||ytilde_avg||                                    (6.22)
* J_var = c1 ||ytilde_avg|| + c2 ||ytilde_var||             (6.23), seed c1 = 1, c2 = 10
* J_std = c1 ||ytilde_avg|| + c2 ||sqrt(ytilde_var)||       (not in the seed): the standard
  deviation is a strain like the tracking error, so c2 weighs like against like; (6.23) adds a
  strain to a strain^2 (~1e-8 here), which is why it needs c2 ~ 1e6 to matter

plus an optional control effort effort_weight sqrt(h sum u_n^2) with u in MV/m. Without
random parameters the rule is one node of weight 1 and J_avg is the deterministic (6.14).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .._lazy import moved
from .._validate import as_finite_array, check_choice, check_finite, check_int, check_positive
from ..exceptions import ParameterError
from ..plants.rod_strain import RodStrainPlant, _adjoint_task, _forward_task, rod_actuator_coefficients
from ..uq.distributions import as_distribution
from ..uq.executors import map_tasks
from ..uq.quadrature import QuadratureRule, rule_1d, smolyak_grid, tensor_grid

__all__ = [
    "FIELD_SCALE",
    "ControlParameterization",
    "ObjectiveValue",
    "OptimalControlResult",
    "RodStrainPlant",
    "TrackingProblem",
    "collocation_rule",
    "rod_actuator_coefficients",
    "solve_tracking",
]

#: Field unit of the optimisation variables and of the effort term [V/m] (1 MV/m).
FIELD_SCALE = 1.0e6

BASES = {"constant": "piecewise constant on each piece", "linear": "piecewise linear, continuous"}
OBJECTIVES = {"avg": "J_avg (6.22)", "var": "J_var (6.23)", "std": "c1 ||avg|| + c2 ||standard deviation||"}


# ------------------------------------------------------------------------ parameterisation
@dataclass(frozen=True)
class ControlParameterization:
    """The field as a finite combination of basis functions on [0, horizon] (eq. 6.12).

    Parameters
    ----------
    horizon : float
        T [s].
    n_pieces : int, default 100
        Number of pieces (the seed uses 100).
    dt : float, optional
        Simulation step [s]; each piece must hold a whole number of steps. Default T/(5 n)
        (0.01 s for the seed's 5 s and 100 pieces).
    basis : {'constant', 'linear'}
        'constant': n parameters, E(t) = E_k on piece k (t in (t_k, t_{k+1}], t = 0 in
        piece 0); 'linear': n + 1 nodal values at t_k = k T/n, linear in between.

    Raises
    ------
    ParameterError
        If the horizon is not a whole number of pieces of whole steps ``dt``.

    Examples
    --------
    >>> ctrl = ControlParameterization(1.0, 4, dt=0.25)  # 4 constant pieces of one step each
    >>> ctrl.n_params, ctrl.timepts
    (4, array([0.  , 0.25, 0.5 , 0.75, 1.  ]))
    """

    horizon: float
    n_pieces: int = 100
    dt: float | None = None
    basis: str = "constant"
    steps_per_piece: int = field(init=False)

    def __post_init__(self):
        T = check_positive("horizon", self.horizon)
        n = check_int("n_pieces", self.n_pieces)
        check_choice("control basis", self.basis, BASES)
        dt = T / (5 * n) if self.dt is None else check_positive("dt", self.dt)
        steps = round(T / (n * dt))
        if steps < 1 or abs(steps * n * dt - T) > 1e-9 * T:
            raise ParameterError(
                f"horizon {T} s is not divisible into n_pieces={n} pieces of whole steps dt={dt} s "
                f"(T/(n dt) = {T / (n * dt):.6g}); choose dt = T/(n k) for an integer k"
            )
        object.__setattr__(self, "horizon", T)
        object.__setattr__(self, "n_pieces", n)
        object.__setattr__(self, "dt", T / (n * steps))
        object.__setattr__(self, "steps_per_piece", steps)

    @property
    def n_times(self) -> int:
        """Number of simulation times including t = 0."""
        return self.n_pieces * self.steps_per_piece + 1

    @property
    def timepts(self) -> np.ndarray:
        """Simulation times [s], shape (n_times,)."""
        return self.dt * np.arange(self.n_times)

    @property
    def n_params(self) -> int:
        """Number of control parameters."""
        return self.n_pieces + (self.basis == "linear")

    @property
    def knots(self) -> np.ndarray:
        """Piece boundaries t_k [s], shape (n_pieces + 1,)."""
        return np.linspace(0.0, self.horizon, self.n_pieces + 1)

    def matrix(self) -> np.ndarray:
        """Basis matrix Phi, shape (n_times, n_params): inputs = Phi @ params."""
        s, n = self.steps_per_piece, self.n_pieces
        phi = np.zeros((self.n_times, self.n_params))
        idx = np.arange(self.n_times)
        if self.basis == "constant":
            piece = np.clip((idx - 1) // s, 0, n - 1)
            phi[idx, piece] = 1.0
        else:
            k = np.minimum(idx // s, n - 1)
            frac = (idx - k * s) / s
            phi[idx, k] = 1.0 - frac
            phi[idx, k + 1] += frac
        return phi

    def field(self, params) -> np.ndarray:
        """Field samples [V/m] from parameters [V/m], shape (n_times,)."""
        p = as_finite_array("control parameters", params, ndim=1)
        if p.size != self.n_params:
            raise ParameterError(f"expected {self.n_params} control parameters, got {p.size}")
        return self.matrix() @ p

    def project(self, inputs) -> np.ndarray:
        """Least-squares parameters of a sampled field ``inputs`` (n_times,) [V/m]."""
        u = as_finite_array("inputs", inputs, ndim=1)
        if u.size != self.n_times:
            raise ParameterError(f"inputs must have {self.n_times} samples, got {u.size}")
        return np.linalg.lstsq(self.matrix()[1:], u[1:], rcond=None)[0]

    def rate_matrix(self) -> np.ndarray:
        """D with (D p)_k = rate of the field between parameters k and k+1 [V/m/s]."""
        m = self.n_params
        step = self.horizon / self.n_pieces
        return (np.eye(m, k=1) - np.eye(m))[: m - 1] / step


def collocation_rule(distributions: dict, order: int = 4, *, sparse_level: int | None = None,
                     nested: bool = False) -> QuadratureRule:  # fmt: skip
    """Collocation rule over the standard variables of ``distributions`` (name -> dist).

    Default: the tensor product of ``order``-point Gauss rules (Gauss-Hermite for normal,
    Gauss-Legendre for uniform; the seed uses 4 points, eq. 6.30). ``sparse_level`` gives a
    Smolyak grid instead, on Genz-Keister (nested) rules for normal parameters if ``nested``.
    """
    dists = [as_distribution(d, k) for k, d in distributions.items()]
    if not dists:
        return QuadratureRule(np.zeros((0, 1)), np.ones(1), "deterministic")
    if sparse_level is not None:
        fams = [("genz_keister" if nested and d.quadrature_family == "gauss_hermite" else d.quadrature_family)
                for d in dists]  # fmt: skip
        return smolyak_grid(fams, sparse_level)
    order = check_int("collocation order", order)
    return tensor_grid([rule_1d(d.quadrature_family, order) for d in dists])


# ---------------------------------------------------------------------------- problem
@dataclass(frozen=True)
class ObjectiveValue:
    """The cost at one control: value, gradient and the statistics behind it.

    Attributes
    ----------
    value : float
        J (units: strain sqrt(s) for the tracking norm).
    gradient : ndarray or None, shape (n_params,)
        dJ/dparams [1/(V/m)].
    mean_error, variance_error : ndarray, shape (n_times,)
        ytilde_avg (6.20) and ytilde_var (6.21).
    strains : ndarray, shape (n_nodes, n_times)
        Rod strain at each collocation node.
    norm_mean, norm_variance : float
        ||ytilde_avg|| and ||ytilde_var||.
    """

    value: float
    gradient: np.ndarray | None
    mean_error: np.ndarray
    variance_error: np.ndarray
    strains: np.ndarray
    norm_mean: float
    norm_variance: float


@dataclass(frozen=True)
class OptimalControlResult:
    """Result of :func:`solve_tracking`.

    Attributes
    ----------
    params : ndarray
        Optimal control parameters [V/m].
    timepts, inputs : ndarray, shape (n_times,)
        Times [s] and the optimal field [V/m].
    objective : ObjectiveValue
        At the optimum.
    initial_value : float
        J at the start.
    success : bool
    message : str
    n_iterations, n_evaluations : int
    seconds : float
    """

    params: np.ndarray
    timepts: np.ndarray
    inputs: np.ndarray
    reference: np.ndarray
    objective: ObjectiveValue
    initial_value: float
    success: bool
    message: str
    n_iterations: int
    n_evaluations: int
    seconds: float

    @property
    def value(self) -> float:
        """J at the optimum."""
        return self.objective.value

    def to_csv(self, path):
        """Write time, optimal field, reference, mean and standard deviation of the strain."""
        import csv
        from pathlib import Path

        path = Path(path)
        o = self.objective
        cols = [self.timepts, self.inputs, self.reference, self.reference + o.mean_error,
                np.sqrt(np.maximum(o.variance_error, 0.0))]  # fmt: skip
        with path.open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(["time_s", "field_V_per_m", "reference_strain", "mean_strain", "std_strain"])
            for row in zip(*cols, strict=True):
                w.writerow([repr(float(v)) for v in row])
        return path

    def summary(self) -> dict:
        """Scalars of the solution (JSON-ready)."""
        return {
            "value": self.value,
            "initial_value": self.initial_value,
            "norm_mean_error": self.objective.norm_mean,
            "norm_variance_error": self.objective.norm_variance,
            "success": self.success,
            "message": self.message,
            "n_iterations": self.n_iterations,
            "n_evaluations": self.n_evaluations,
            "seconds": self.seconds,
            "params_V_per_m": [float(v) for v in self.params],
        }


@dataclass(frozen=True)
class TrackingProblem:
    """Optimal tracking of ``reference`` by the rod strain, possibly with random parameters.

    Parameters
    ----------
    plant : RodStrainPlant
    control : ControlParameterization
    reference : array_like, shape (control.n_times,)
        y_D [-] at ``control.timepts``.
    uncertain : dict of name -> Normal / Uniform, optional
        Random parameters (names from :meth:`RodStrainPlant.parameter_names`).
    objective : {'avg', 'var', 'std'}, default 'avg'
        'std' replaces the variance of (6.23) by the standard deviation (same units as the error).
    c1, c2 : float, default 1, 10
        Weights of J_var (6.23) (or J_std).
    tracking_weight, final_weight, effort_weight : float, default 1, 0, 0
        Weights of the L2 tracking term, the final-position error and the control effort.
    field_bounds : (float, float), default (-2e6, 2e6)
        Bounds on every control parameter [V/m].
    rate_bound : float, optional
        Bound on |E_{k+1} - E_k| / (T/n) [V/m/s] (linear inequality constraints).
    order : int, default 4
        Gauss points per random parameter; ``sparse_level``/``nested`` select a Smolyak grid.
    executor : optional
        Where the collocation runs go (:func:`hemkit.uq.map_tasks`).

    Raises
    ------
    ParameterError
        If the reference does not have ``control.n_times`` samples, ``tracking_weight`` and
        ``final_weight`` are both 0, ``field_bounds`` is not ordered, or a collocation node lies
        outside a parameter's support.
    """

    plant: RodStrainPlant
    control: ControlParameterization
    reference: np.ndarray
    uncertain: dict = field(default_factory=dict)
    objective: str = "avg"
    c1: float = 1.0
    c2: float = 10.0
    tracking_weight: float = 1.0
    final_weight: float = 0.0
    effort_weight: float = 0.0
    field_bounds: tuple[float, float] = (-2.0e6, 2.0e6)
    rate_bound: float | None = None
    order: int = 4
    sparse_level: int | None = None
    nested: bool = False
    executor: object = None

    def __post_init__(self):
        ref = as_finite_array("reference", self.reference, ndim=1)
        if ref.size != self.control.n_times:
            raise ParameterError(
                f"reference must have control.n_times = {self.control.n_times} samples, got {ref.size}"
            )
        object.__setattr__(self, "reference", ref)
        check_choice("objective", self.objective, OBJECTIVES)
        for name in ("c1", "c2", "tracking_weight", "final_weight", "effort_weight"):
            check_positive(name, getattr(self, name), allow_zero=True)
        if self.tracking_weight == 0 and self.final_weight == 0:
            raise ParameterError("tracking_weight and final_weight cannot both be 0 (no error to minimise)")
        lo, hi = (check_finite(f"field_bounds[{i}]", v) for i, v in enumerate(self.field_bounds))
        if not lo < hi:
            raise ParameterError(f"field_bounds must satisfy lower < upper, got {self.field_bounds}")
        object.__setattr__(self, "field_bounds", (lo, hi))
        if self.rate_bound is not None:
            check_positive("rate_bound", self.rate_bound)
        dists = {k: as_distribution(v, k) for k, v in self.uncertain.items()}
        for k in dists:
            self.plant._check_name(k)
        object.__setattr__(self, "uncertain", dists)
        rule = collocation_rule(dists, self.order, sparse_level=self.sparse_level, nested=self.nested)
        object.__setattr__(self, "_rule", rule)
        plants = []
        for q, p in enumerate(self.node_parameters()):  # validates every node
            try:
                plants.append(self.plant.replace(**p))
            except ParameterError as exc:
                bad = ", ".join(f"{k} = {v:.4g} (z = {rule.nodes[i, q]:.4g} of {self.uncertain[k]!r})"
                                for i, (k, v) in enumerate(p.items()))  # fmt: skip
                raise ParameterError(
                    f"collocation node {q + 1} of {rule.n_nodes} ({rule.name}) is outside a parameter's "
                    f"support: {bad} is a quadrature node of the given distribution, and {exc}. For a "
                    "positive parameter use hemkit.uq.LogNormal or TruncatedNormal (every node inside "
                    "the support), or a smaller std"
                ) from None
        object.__setattr__(self, "_plants", plants)

    @property
    def rule(self) -> QuadratureRule:
        """The collocation rule (one node of weight 1 when deterministic)."""
        return self._rule

    def node_parameters(self) -> list[dict]:
        """Physical parameter values at each collocation node."""
        names = list(self.uncertain)
        rule = self._rule
        return [{k: float(self.uncertain[k].from_standard(rule.nodes[i, q])) for i, k in enumerate(names)}
                for q in range(rule.n_nodes)]  # fmt: skip

    # -------------------------------------------------------------------- cost pieces
    def _norm(self, v):
        """||v|| and d||v||/dv (weights of the module docstring)."""
        h = self.control.dt
        wt = np.full(v.size, self.tracking_weight * h)
        wt[0] = 0.0
        wt[-1] += self.final_weight
        s = float(np.dot(wt, v * v))
        nrm = math.sqrt(s)
        return nrm, (wt * v / nrm if nrm > 0 else np.zeros_like(v))

    def evaluate(self, params, *, gradient: bool = True) -> ObjectiveValue:
        """J and (optionally) its exact gradient at control parameters ``params`` [V/m]."""
        ctrl = self.control
        u = np.ascontiguousarray(ctrl.field(params))
        dt = ctrl.dt
        sims = map_tasks(_forward_task, [(p, dt, u) for p in self._plants], self.executor)
        w = self._rule.weights
        err = np.array([s["strain"] for s in sims]) - self.reference
        avg = w @ err
        dev = err - avg
        var = w @ (dev * dev)
        na, ga = self._norm(avg)
        nv, gv = self._norm(var)
        if self.objective == "avg":
            value = na
            seeds = np.outer(w, ga)
        elif self.objective == "var":
            value = self.c1 * na + self.c2 * nv
            # d var_n / d err_qn = 2 w_q (err_qn - avg_n) since sum_q w_q dev_qn = 0
            seeds = self.c1 * np.outer(w, ga) + self.c2 * 2.0 * w[:, None] * dev * gv
        else:
            sd = np.sqrt(np.maximum(var, 0.0))
            ns, gs = self._norm(sd)
            value = self.c1 * na + self.c2 * ns
            # d sd_n / d err_qn = w_q dev_qn / sd_n (0 where sd_n = 0: no spread, no direction)
            with np.errstate(divide="ignore", invalid="ignore"):
                dsd = np.where(sd > 0, dev / sd, 0.0)
            seeds = self.c1 * np.outer(w, ga) + self.c2 * w[:, None] * dsd * gs
        effort_grad = 0.0
        if self.effort_weight > 0:
            us = u / FIELD_SCALE
            eff = math.sqrt(dt * float(np.dot(us[1:], us[1:])))
            value += self.effort_weight * eff
            if gradient and eff > 0:
                effort_grad = np.zeros_like(u)
                effort_grad[1:] = self.effort_weight * dt * us[1:] / eff / FIELD_SCALE
        grad = None
        if gradient:
            args = [
                (p, dt, u, s, np.ascontiguousarray(g))
                for p, s, g in zip(self._plants, sims, seeds, strict=True)
            ]
            grads = map_tasks(_adjoint_task, args, self.executor)
            grad_u = np.sum(grads, axis=0) + effort_grad
            grad = ctrl.matrix().T @ grad_u
        return ObjectiveValue(value, grad, avg, var, err + self.reference, na, nv)

    def simulate(self, params) -> ObjectiveValue:
        """Statistics at ``params`` without the gradient."""
        return self.evaluate(params, gradient=False)


def _on_iteration(problem, cache, callback, progress):
    """SciPy's per-iteration callback: ``progress(k, J)`` (J at the iterate, SI) then ``callback(z)``."""
    iteration = [0]

    def on_iteration(z):
        iteration[0] += 1
        if progress is not None:
            key = z.tobytes()  # the solver's last evaluation is normally the new iterate
            r = cache[key] if key in cache else problem.evaluate(z * FIELD_SCALE, gradient=False)
            progress(iteration[0], float(r.value))
        if callback is not None:
            callback(z)

    return on_iteration


def solve_tracking(
    problem: TrackingProblem,
    start=None,
    *,
    method: str | None = None,
    maxiter: int = 200,
    ftol: float = 1e-10,
    gtol: float = 1e-8,
    callback=None,
    progress=None,
) -> OptimalControlResult:
    """Minimise the problem's cost with ``scipy.optimize.minimize`` and the exact gradient.

    Parameters
    ----------
    problem : TrackingProblem
    start : array_like, optional
        Initial parameters [V/m]; default the midpoint of
        ``field_bounds`` (a constant field). Must lie inside the bounds.
    method : str, optional
        'L-BFGS-B' (default; bounds only) or 'SLSQP' (default when ``rate_bound`` is set:
        the rate limits become linear inequality constraints).
    maxiter, ftol, gtol : SciPy options.
    callback : callable, optional
        SciPy's ``callback(xk)`` with the scaled variables (MV/m), once per iteration.
    progress : callable, optional
        ``progress(iteration, cost)`` once per solver iteration: the iteration number (1, 2,
        ...) and J at the new iterate (SI units, as :attr:`OptimalControlResult.value`), e.g.
        for a progress display (``hemkit optimize`` on a terminal).

    Raises
    ------
    ParameterError
        If ``start`` has the wrong size, lies outside ``field_bounds`` or violates ``rate_bound``.

    Notes
    -----
    The variables are scaled to MV/m and the cost by its value at the start, so the solver
    sees O(1) numbers; the returned values are in SI units.
    """
    from scipy.optimize import LinearConstraint, minimize

    ctrl = problem.control
    lo, hi = problem.field_bounds
    if start is None:
        start = np.full(ctrl.n_params, 0.5 * (lo + hi))
    x0 = as_finite_array("start", start, ndim=1)
    if x0.size != ctrl.n_params:
        raise ParameterError(f"start must have {ctrl.n_params} parameters, got {x0.size}")
    bad = np.flatnonzero((x0 < lo) | (x0 > hi))
    if bad.size:
        i = int(bad[0])
        raise ParameterError(
            f"start[{i}] = {x0[i]:.6g} V/m lies outside field_bounds [{lo:.6g}, {hi:.6g}] V/m; "
            "choose a start inside the bounds"
        )
    constraints = ()
    if problem.rate_bound is not None:
        D = ctrl.rate_matrix() * FIELD_SCALE
        rb = problem.rate_bound
        if np.any(np.abs(D @ (x0 / FIELD_SCALE)) > rb * (1 + 1e-12)):
            raise ParameterError(f"start violates rate_bound = {rb:.6g} V/m/s; choose a smoother start")
        constraints = (LinearConstraint(D, -rb, rb),)
        method = method or "SLSQP"
    method = method or "L-BFGS-B"
    t0 = time.perf_counter()
    first = problem.evaluate(x0)
    scale = first.value if first.value > 0 else 1.0
    cache = {}
    n_eval = [1]

    def fun(z):
        key = z.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = problem.evaluate(z * FIELD_SCALE)
            n_eval[0] += 1
        r = cache[key]
        return r.value / scale, r.gradient * (FIELD_SCALE / scale)

    options = {"maxiter": maxiter}
    if method == "L-BFGS-B":
        options.update(ftol=ftol, gtol=gtol)
    elif method == "SLSQP":
        options.update(ftol=ftol)
    res = minimize(fun, x0 / FIELD_SCALE, jac=True, method=method,
                   bounds=[(lo / FIELD_SCALE, hi / FIELD_SCALE)] * ctrl.n_params,
                   constraints=constraints, options=options,
                   callback=_on_iteration(problem, cache, callback, progress))  # fmt: skip
    params = np.clip(res.x * FIELD_SCALE, lo, hi)
    final = problem.evaluate(params)
    return OptimalControlResult(
        params, ctrl.timepts, ctrl.field(params), problem.reference, final, first.value,
        bool(res.success), str(res.message), int(getattr(res, "nit", 0)), n_eval[0],
        time.perf_counter() - t0,
    )  # fmt: skip


# ---------------------------------------------------------------------------- TOML spec
#: ``problem_from_spec`` lives in :mod:`hemkit.controllers.optimal_spec` (this module stays
#: under the house's 600 lines); resolved on first use, so there is no import cycle.
_MOVED = {"problem_from_spec": "hemkit.controllers.optimal_spec"}

__getattr__ = moved(__name__, _MOVED)
