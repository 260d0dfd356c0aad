"""Sampled-data closed loop: hysteresis model -> rod actuator, inverse compensator, controller.

Plant (seed eqs. 4.1, 4.3): the table-driven 90-degree model gives the material strain
eps_mat[E]; the rod integrates dy/dt = a y + b eps_mat over each plant step h by
y_{k+1} = Phi y_k + Gamma eps_{k+1} (implicit Euler (4.24)-(4.25) or exact ZOH, see
:mod:`hemkit.actuators`). Every ``control_every`` = N plant steps the controller computes the
desired material strain u, the inverse (its own model, step N h) returns the field E, which is
quantized to the plant's input levels and held for N steps.

Coupling at an update step k -> k+1:

- ``'implicit'`` (the seed's sec. 4.4.2): u is evaluated at t_{k+1} from y_{k+1}, which depends
  on E_{k+1} = inverse(u); y_{k+1} = g(y_{k+1}) is solved by iteration from y_k
  (``method='fixed_point'`` as the seed, or ``'secant'``) with |g(y) - y| <= xtol + rtol |y|,
  at most ``max_iter`` evaluations; non-convergence is flagged, never looped on.
- ``'explicit'``: u from the measurement at t_k (a real, causal controller; one evaluation).

Recorded per plant step: output y, material strain, applied field, held control u, inversion
error e = eps_mat - u (the seed's e, a strain; e_max bounds |b e|), surface s, iterations,
flags. :func:`simulate_closed_loop` runs hemkit's sliding-mode controllers in one compiled
call (``engine='compiled'``) and any Python controller through a Python loop
(``engine='python'``, ~100x slower; same numbers for hemkit's controllers).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._kernels import closedloop as _k
from ._kernels.cells import quantize as _quantize
from ._validate import as_finite_array, check_choice, check_finite, check_int, check_positive, check_timepts
from .actuators import DISCRETIZATIONS, RodActuator
from .exceptions import HemkitWarning, ParameterError

__all__ = [
    "COUPLINGS",
    "LAWS",
    "ClosedLoopResponse",
    "build_sliding_mode_models",
    "load_control_spec",
    "simulate_closed_loop",
    "simulate_from_spec",
]

#: Coupling forms by name.
COUPLINGS = {
    "implicit": "control at t_{k+1} from y_{k+1}, solved by iteration (seed sec. 4.4.2)",
    "explicit": "control at t_k from the measurement at t_k, held one control period",
}
_METHODS = ("fixed_point", "secant")
_ENGINES = ("auto", "compiled", "python")


@dataclass(frozen=True)
class ClosedLoopResponse:
    """Result of :func:`simulate_closed_loop` (signals of shape (n_times,)).

    Attributes
    ----------
    timepts : time [s]
    reference, reference_derivative : y_d [-] and dy_d/dt [1/s]
    outputs : actuator output strain y [-]
    material_strain : eps_mat [-] of the plant model
    field : applied field E [V/m] over the step ending at each time (``field[0]`` initial)
    control : held control u [-] (desired material strain; NaN before the first update)
    surface : sliding surface s [-] at the last update (NaN before; NaN for non-SMC laws)
    iterations : coupling evaluations at update steps (0 elsewhere)
    evaluations : forward-model table evaluations at update steps (inverse + plant)
    flags : uint8 bits (see ``_kernels.closedloop``: update, not converged, infeasible,
        non-monotone, clamped)
    actuator_gain : b [1/s]
    """

    timepts: np.ndarray
    reference: np.ndarray
    reference_derivative: np.ndarray
    outputs: np.ndarray
    material_strain: np.ndarray
    field: np.ndarray
    control: np.ndarray
    surface: np.ndarray
    iterations: np.ndarray
    evaluations: np.ndarray
    flags: np.ndarray
    actuator_gain: float
    control_every: int
    coupling: str
    method: str
    engine: str
    controller: str = ""
    final_states: dict = field(default_factory=dict, repr=False)

    # ----------------------------------------------------------------- derived signals
    @property
    def inversion_error(self) -> np.ndarray:
        """E = eps_mat - u [-] (NaN before the first update)."""
        return self.material_strain - self.control

    @property
    def tracking_error(self) -> np.ndarray:
        """Y - y_d [-]."""
        return self.outputs - self.reference

    @property
    def relative_error(self) -> np.ndarray:
        """(y - y_d)/y_d (NaN where y_d = 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.reference != 0, self.tracking_error / self.reference, np.nan)

    @property
    def update(self) -> np.ndarray:
        """Bool mask of the steps that ended a control update."""
        return (self.flags & _k.F_UPDATE) > 0

    @property
    def converged(self) -> np.ndarray:
        """Bool per update step: the coupling iteration met its tolerance."""
        return (self.flags[self.update] & _k.F_NOT_CONVERGED) == 0

    @property
    def n_not_converged(self) -> int:
        """Update steps whose iteration did not meet its tolerance (cycled or hit ``max_iter``)."""
        return int((~self.converged).sum())

    @property
    def n_cycled(self) -> int:
        """Update steps whose fixed-point iteration revisited an iterate (no fixed point exists).

        Expected for the sign law with a quantized field while sliding: g is piecewise constant
        and the implicit step has no solution (it would need the set-valued sign); the last
        iterate is kept. Counted, not warned about.
        """
        return int(((self.flags & _k.F_CYCLE) > 0).sum())

    @property
    def n_max_iter(self) -> int:
        """Update steps whose iteration hit ``max_iter`` without converging or cycling (a real failure)."""
        return self.n_not_converged - self.n_cycled

    @property
    def n_infeasible(self) -> int:
        """Update steps where the inverse saturated (target out of reach)."""
        return int(((self.flags & _k.F_INFEASIBLE) > 0).sum())

    def saturation_windows(self) -> list[tuple[float, float]]:
        """[(t_start, t_end)] [s] of the runs of consecutive plant steps held at a saturated field."""
        sat = self.saturated
        if not sat.any():
            return []
        d = np.diff(np.concatenate([[0], sat.astype(np.int8), [0]]))
        starts, ends = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0] - 1
        return [(float(self.timepts[a]), float(self.timepts[b])) for a, b in zip(starts, ends, strict=True)]

    def saturation_summary(self) -> str:
        """One plain sentence on the saturated updates ('' if none): count, windows, the bound hit."""
        n = self.n_infeasible
        if n == 0:
            return ""
        upd = self.update
        bad = upd & ((self.flags & _k.F_INFEASIBLE) > 0)
        idx = np.nonzero(bad)[0]
        # the held field and strain after each saturated update (the reachable bound that was hit)
        fields = self.field[idx]
        u = self.control[idx]
        eps = self.material_strain[idx]
        parts = []
        for lo_side in (True, False):
            sel = (u < eps) if lo_side else (u >= eps)
            if not sel.any():
                continue
            e_vals = np.unique(fields[sel])
            e_txt = ", ".join(f"{v:.4g}" for v in e_vals[:3]) + (" ..." if e_vals.size > 3 else "")
            if lo_side:
                parts.append(f"{int(sel.sum())} below the reachable minimum (held at E = {e_txt} V/m, strain "
                             f"there >= {eps[sel].min():.4g}; target down to {u[sel].min():.4g})")
            else:
                parts.append(f"{int(sel.sum())} above the reachable maximum (held at E = {e_txt} V/m, strain "
                             f"there <= {eps[sel].max():.4g}; target up to {u[sel].max():.4g})")
        win = self.saturation_windows()
        w_txt = ", ".join(f"{a:.4g}-{b:.4g} s" for a, b in win[:5]) + (" ..." if len(win) > 5 else "")
        return (f"the inverse saturated on {n} of {int(upd.sum())} updates in {len(win)} window"
                f"{'s' if len(win) != 1 else ''} ({w_txt}): the target strain was out of reach, "
                + "; ".join(parts) + f"; max |e| {self.max_abs_inversion_error:.3g} overall, " + (
                    f"{self.max_abs_inversion_error_feasible:.3g} on the unsaturated steps"
                    if n < int(upd.sum()) else "no unsaturated step"))  # fmt: skip

    @property
    def success(self) -> bool:
        """The loop did what it was asked: no saturated inverse and no iteration that hit ``max_iter``.

        Cycling fixed-point iterations (no fixed point, :attr:`n_cycled`) do not count against it.
        """
        return self.n_max_iter == 0 and self.n_infeasible == 0

    @property
    def message(self) -> str:
        """Why ``success`` is False, or 'ok'; the cycle count is appended when there are cycles."""
        parts = []
        if self.n_infeasible:
            parts.append(self.saturation_summary())
        if self.n_max_iter:
            parts.append(f"{self.n_max_iter} of {int(self.update.sum())} updates hit max_iter without "
                         "converging")  # fmt: skip
        text = "; ".join(parts) if parts else "ok"
        if self.n_cycled:
            text += (f" ({self.n_cycled} of {int(self.update.sum())} updates had no fixed point: the "
                     "iteration cycled, expected with a quantized field and the sign law)")  # fmt: skip
        return text

    @property
    def saturated(self) -> np.ndarray:
        """Bool per step: the field held over this step came from a saturated (infeasible) inverse."""
        upd = np.nonzero(self.update)[0]
        mask = np.zeros(self.timepts.size, dtype=bool)
        bad = (self.flags[upd] & _k.F_INFEASIBLE) > 0
        ends = np.append(upd[1:], self.timepts.size)
        for i0, i1, b in zip(upd, ends, bad, strict=True):
            if b:
                mask[i0:i1] = True
        return mask

    @property
    def max_abs_inversion_error_feasible(self) -> float:
        """Max |e| [-] over the steps whose field was not saturated."""
        e = np.abs(self.inversion_error)[~self.saturated]
        e = e[np.isfinite(e)]
        return float(e.max()) if e.size else float("nan")

    @property
    def max_abs_inversion_error(self) -> float:
        """Max |e| [-] over the run."""
        e = self.inversion_error
        return float(np.nanmax(np.abs(e))) if np.isfinite(e).any() else float("nan")

    @property
    def max_abs_be(self) -> float:
        """Max |b e| [1/s]: what e_max of (4.13) must bound."""
        return self.actuator_gain * self.max_abs_inversion_error

    def trajectory_surface(self, lam: float) -> np.ndarray:
        """Surface s = lam y1 + y2 along the output trajectory (y1: backward rectangle of (4.7)).

        The seed's Fig. 4.5 ("the sliding surface evaluated with the state trajectory"); ``lam``
        [1/s] as the controller's.
        """
        lam = check_positive("lam", lam)
        y2 = self.tracking_error
        y1 = np.concatenate([[0.0], np.cumsum(np.diff(self.timepts) * y2[1:])])
        return lam * y1 + y2

    def iteration_stats(self) -> dict:
        """Mean and max coupling iterations per update; not converged = cycled + hit max_iter."""
        it = self.iterations[self.update]
        return {"mean": float(it.mean()) if it.size else 0.0, "max": int(it.max()) if it.size else 0,
                "not_converged": self.n_not_converged, "cycled": self.n_cycled,
                "max_iter": self.n_max_iter}  # fmt: skip

    def chatter(self) -> dict:
        """Chatter and tracking measures.

        Returns
        -------
        dict
            ``field_total_variation`` sum |E_{k+1} - E_k| [V/m]; ``field_reversals_per_s``
            sign changes of the nonzero field increments per second; ``surface_sign_changes_per_s``
            sign changes of s between updates per second; ``rms_tracking_error`` and
            ``max_tracking_error`` [-]; ``rms_relative_error`` [-].
        """
        dur = float(self.timepts[-1] - self.timepts[0])
        de = np.diff(self.field[1:])
        de = de[de != 0]
        rev = int(np.count_nonzero(np.diff(np.sign(de)) != 0)) if de.size > 1 else 0
        s = self.surface[self.update]
        s = np.sign(s[np.isfinite(s)])
        s = s[s != 0]
        sc = int(np.count_nonzero(np.diff(s) != 0)) if s.size > 1 else 0
        err = self.tracking_error
        rel = self.relative_error
        return {
            "field_total_variation": float(np.abs(np.diff(self.field[1:])).sum()),
            "field_reversals_per_s": rev / dur,
            "surface_sign_changes_per_s": sc / dur,
            "rms_tracking_error": float(np.sqrt(np.mean(err**2))),
            "max_tracking_error": float(np.abs(err).max()),
            "rms_relative_error": float(np.sqrt(np.nanmean(rel**2))),
        }

    # ----------------------------------------------------------------- export
    def _columns(self):
        names = ["time_s", "reference", "reference_derivative_per_s", "output", "material_strain",
                 "field_V_per_m", "control", "inversion_error", "surface", "iterations", "evaluations",
                 "flags"]  # fmt: skip
        data = [self.timepts, self.reference, self.reference_derivative, self.outputs, self.material_strain,
                self.field, self.control, self.inversion_error, self.surface, self.iterations,
                self.evaluations, self.flags]  # fmt: skip
        return names, data

    def to_csv(self, path) -> Path:
        """Write every signal as CSV (header with units); return the path."""
        from .io import write_csv  # unique temporary file + atomic rename, compiled formatting

        names, data = self._columns()
        n = len(names)
        return write_csv(Path(path), names, data, int_columns=(n - 3, n - 2, n - 1))

    def to_mat(self, path) -> Path:
        """Write every signal as MATLAB variables (names as the CSV columns); return the path."""
        from scipy.io import savemat

        path = Path(path)
        names, data = self._columns()
        savemat(path, {n: np.asarray(d, dtype=float) for n, d in zip(names, data, strict=True)})
        return path

    def to_pandas(self):
        """A pandas DataFrame with one column per signal (requires pandas)."""
        import pandas as pd

        names, data = self._columns()
        return pd.DataFrame(dict(zip(names, data, strict=True)))


def build_sliding_mode_models(preset="pzt_90deg_smith2005", *, grid=None, dt: float = 1e-4,
                              control_every: int = 10, inverse_error: float = 0.0,
                              log_mean_error: bool = False, table: str = "naive"):  # fmt: skip
    """(plant, inverse_model, rod) for the seed's sec. 4.4 set-up.

    Parameters
    ----------
    preset : str or Preset
        A 90-degree preset with an ``[actuator]`` section.
    grid : GridParams, optional
        Default the preset's (80 x 80).
    dt : float
        Plant step h [s].
    control_every : int
        N; the inverse's model steps N h.
    inverse_error : float
        Relative error of the inverse's mu_c, sigma_c and sigma_I (0.05 for the seed's case 2).
    log_mean_error : bool, default False
        Apply the error to mu_c = ln(F_c_bar) (the seed's eq. 2.33 notation) instead of to the
        median F_c_bar (the seed's Ch. 5 usage, mu_c = 7.581e5); see docs/control.md.
    table : str, default 'naive'
        Table layout of both models. ``'naive'`` keeps the preset's grid (80 x 80 Gauss, E_I over
        +-0.99 MV/m): the plant is the preset's model (equal to the untabled model to 5e-18 on the
        seed's run; a 79 MB table at 80 x 80). ``'shifted'`` (1.3 MB) needs a uniform E_I grid
        spaced by the field step, which truncates E_I to +-617 kV/m: its strain differs from the
        preset's model by up to 1.95e-6 on the seed's run, a third of a field level (docs/control.md).
    """
    import dataclasses

    from .models import Ferroelectric90
    from .params import Preset, load_preset

    p = preset if isinstance(preset, Preset) else load_preset(preset)
    if p.actuator is None:
        raise ParameterError(f"preset {p.name!r} has no [actuator] section")
    n = check_int("control_every", control_every)
    err = check_finite("inverse_error", inverse_error)
    if err <= -1:
        raise ParameterError(f"inverse_error must be > -1, got {err!r}")
    opts = {"dt": dt, "table": table}
    if grid is not None:
        opts["grid"] = grid
    plant = Ferroelectric90.from_preset(p, **opts)
    d = p.densities
    fc = np.exp((1 + err) * np.log(d.coercive_mean)) if log_mean_error else (1 + err) * d.coercive_mean
    dens = dataclasses.replace(d, coercive_mean=float(fc), coercive_log_std=(1 + err) * d.coercive_log_std,
                               interaction_std=(1 + err) * d.interaction_std)  # fmt: skip
    p_inv = dataclasses.replace(p, densities=dens)
    opts_i = dict(opts, dt=n * dt)
    if grid is None:
        opts_i["grid"] = p.grid
    # same E_I/F_c grid rule; the nodes move with the perturbed densities (a model of its own)
    inverse_model = Ferroelectric90.from_preset(p_inv, **opts_i)
    rod = RodActuator.from_params(p.actuator, p.material.elastic_compliance)
    return plant, inverse_model, rod


class KernelPlan:
    """What the compiled loop reads from a table-driven 90-degree strain model (model contract).

    ``kc``, ``mc``: the strain row of :meth:`output_coefficients` padded to [1, S1, S2, S3] as the
    inverse loop takes it (strain = kc [1, S] + E mc [1, S]); ``weights``: the flat, aligned
    :attr:`weights`; ``lev0``, ``m``: the first level with E >= 0 and the number of levels searched
    (the monotone range of :meth:`monotone_range`: the 90-degree strain is monotone in E only for
    E >= 0, seed Remark 6); ``u_min``, ``step``, ``n_full``, ``rounding``: the quantized input set
    and its tie rule (kernel code).
    """

    def __init__(self, model):
        from ._memory import aligned_copy

        if getattr(model, "table", None) is None:
            raise ParameterError("the closed loop needs table-driven models (build them with table=...)")
        if "strain" not in model.output_names or len(model.integral_names) != 2:
            raise ParameterError(
                "the closed loop drives a 90-degree strain model with the macroscopic strain (2.27) "
                f"(two integrals); got {type(model).__name__} with outputs {model.output_names} and "
                f"integrals {model.integral_names}"
            )
        from .models.base import pad_coefficients

        k, m = model.output_coefficients()
        i = model.output_names.index("strain")
        kc, mc = pad_coefficients(k[i : i + 1], m[i : i + 1])
        self.kc, self.mc = kc[0], mc[0]
        self.weights = aligned_copy(np.asarray(model.weights, dtype=np.float64)).reshape(-1)
        q = model.table.inputs
        idx = np.nonzero(q.levels >= -1e-9 * q.step)[0]
        if idx.size < 2:
            raise ParameterError("the inverse needs at least 2 input levels with E >= 0")
        self.lev0, self.m = int(idx[0]), int(idx.size)
        self.u_min, self.step, self.n_full = float(q.minimum), float(q.step), int(q.n_levels)
        self.rounding = int(q.rounding_code)
        self.offsets, self.coefficients = model.table.offsets, model.table.coefficients


_plan = KernelPlan


def _reference(t, reference, reference_derivative):
    if callable(reference):
        yd = as_finite_array("reference(timepts)", reference(t), ndim=1)
    else:
        yd = as_finite_array("reference", reference, ndim=1)
    if yd.size != t.size:
        raise ParameterError(f"reference has {yd.size} samples but timepts has {t.size}; they must match")
    if reference_derivative is None:
        dyd = np.gradient(yd, t)
    elif callable(reference_derivative):
        dyd = as_finite_array("reference_derivative(timepts)", reference_derivative(t), ndim=1)
    else:
        dyd = as_finite_array("reference_derivative", reference_derivative, ndim=1)
    if dyd.size != t.size:
        raise ParameterError(f"reference_derivative has {dyd.size} samples; timepts has {t.size}")
    return np.ascontiguousarray(yd), np.ascontiguousarray(dyd)


def simulate_closed_loop(plant, actuator: RodActuator, controller, timepts, reference, *,
                         reference_derivative=None, inverse_model=None, control_every: int = 10,
                         control_period: float | None = None, coupling: str = "implicit",
                         method: str = "fixed_point", xtol: float = 0.0, rtol: float = 1e-12,
                         max_iter: int = 100, discretization: str = "implicit_euler",
                         quantize_field: bool = True, exact: bool = True, noise_std: float = 0.0,
                         noise=None, seed=None, delay: int = 0, initial_state="poled",
                         initial_output: float | None = None, initial_field: float = 0.0,
                         engine: str = "auto") -> ClosedLoopResponse:  # fmt: skip
    """Run the sampled-data closed loop (see the module docstring).

    Parameters
    ----------
    plant : Ferroelectric90
        Table-driven (``table=...``) with step ``plant.dt`` = h [s].
    actuator : RodActuator
        The rod (4.3) the plant drives.
    controller : Controller
        hemkit's sliding-mode controllers run compiled; any object with ``reset()``,
        ``step(t, (y_d, dy_d), y) -> (u, info)`` (and ``snapshot()``/``restore()`` for the
        implicit coupling) runs in the Python loop. The controller is ``reset()`` first.
    timepts : array_like, shape (n_times,)
        Uniform times [s] with step ``plant.dt``.
    reference : array_like or callable
        y_d at ``timepts`` [-] (or a function of the time array).
    reference_derivative : array_like or callable, optional
        dy_d/dt [1/s]; default ``numpy.gradient`` of ``reference``.
    inverse_model : Ferroelectric90, optional
        The inverse's model (may differ from the plant), table-driven with dt = N h; default the
        plant when N = 1.
    control_every : int, default 10
        N: plant steps per control update.
    control_period : float, optional
        Alternatively the control period [s]; must be a multiple of ``plant.dt``.
    coupling : {'implicit', 'explicit'}
    method : {'fixed_point', 'secant'}
        Iteration of the implicit coupling.
    xtol, rtol : float
        Stop when |g(y) - y| <= xtol + rtol |g(y)|.
    max_iter : int
        Cap on evaluations per update (non-convergence is flagged).
    discretization : {'implicit_euler', 'zoh'}
        Of the rod over one plant step.
    quantize_field : bool, default True
        Apply the field as its quantized level (a DAC); else the inverse's unquantized input.
    exact : bool
        The inverse's exact affine correction (see :func:`hemkit.invert`).
    noise_std : float
        Standard deviation of white measurement noise [-] (``seed`` for the generator), or
        pass ``noise`` (array of n_times samples).
    delay : int
        Measurement delay in plant steps (>= 0; with delay > 0 the implicit coupling needs no
        iteration, the measurement being known).
    initial_state
        Plant and inverse initial HEM state (default 'poled').
    initial_output : float, optional
        y(t_0); default y_d(t_0) (the seed matches the reference's initial condition).
    initial_field : float
        E before the first update [V/m].
    engine : {'auto', 'compiled', 'python'}

    Returns
    -------
    ClosedLoopResponse
    """
    from .controllers.sliding_mode import SlidingModeController

    if not isinstance(actuator, RodActuator):
        raise ParameterError(f"actuator must be a RodActuator, got {type(actuator).__name__}")
    for name in ("reset", "step"):
        if not callable(getattr(controller, name, None)):
            raise ParameterError(f"controller needs a {name}() method (see hemkit.controllers.base)")
    check_choice("coupling", coupling, COUPLINGS)
    check_choice("method", method, _METHODS)
    check_choice("discretization", discretization, DISCRETIZATIONS)
    check_choice("engine", engine, _ENGINES)
    p_plan = _plan(plant)
    h = plant.dt
    if control_period is not None:
        cp = check_positive("control_period", control_period)
        ratio = cp / h
        if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
            raise ParameterError(
                f"control_period {cp!r} s is not a multiple of the plant step {h!r} s (ratio {ratio!r})"
            )
        control_every = int(round(ratio))
    n_every = check_int("control_every", control_every)
    if inverse_model is None:
        if n_every != 1:
            raise ParameterError(
                "pass inverse_model (a table-driven model with dt = control_every * plant.dt); "
                "hemkit.loop.build_sliding_mode_models builds one"
            )
        inverse_model = plant
    i_plan = _plan(inverse_model)
    if abs(inverse_model.dt - n_every * h) > 1e-9 * n_every * h:
        raise ParameterError(
            f"inverse_model.dt = {inverse_model.dt!r} s must equal control_every * plant.dt = "
            f"{n_every * h!r} s"
        )
    t = check_timepts(timepts)
    steps = np.diff(t)
    if np.abs(steps - h).max() > 1e-9 * h:
        raise ParameterError(f"timepts must be uniform with step plant.dt = {h!r} s")
    yd, dyd = _reference(t, reference, reference_derivative)
    xtol = check_positive("xtol", xtol, allow_zero=True)
    rtol = check_positive("rtol", rtol, allow_zero=True)
    max_iter = check_int("max_iter", max_iter)
    delay = check_int("delay", delay, minimum=0)
    if noise is not None:
        nz = as_finite_array("noise", noise, ndim=1)
        if nz.size != t.size:
            raise ParameterError(f"noise has {nz.size} samples but timepts has {t.size}")
    else:
        sd = check_positive("noise_std", noise_std, allow_zero=True)
        nz = np.random.default_rng(seed).normal(0.0, sd, t.size) if sd > 0 else np.zeros(t.size)
    nz = np.ascontiguousarray(nz, dtype=np.float64)
    # the inverse only searches E >= 0 (Remark 6): a reference needing more strain than the
    # model's maximum, or less than its E = 0 strain at saturation, is flagged by the inverse.
    q = plant.table.inputs
    _check_reference_range(plant, actuator, yd, q.maximum)
    e0 = check_finite("initial_field", initial_field)
    if not q.minimum <= e0 <= q.maximum:
        raise ParameterError(
            f"initial_field {e0!r} V/m is outside the input range [{q.minimum}, {q.maximum}]"
        )
    y0 = float(yd[0]) if initial_output is None else check_finite("initial_output", initial_output)
    phi, gam = actuator.discretize(h, discretization)
    # a subclass that overrides the law's Python methods must run in the Python loop
    compiled_ok = (isinstance(controller, SlidingModeController)
                   and type(controller).step is SlidingModeController.step
                   and type(controller).evaluate is SlidingModeController.evaluate)  # fmt: skip
    if engine == "compiled" and not compiled_ok:
        raise ParameterError(
            f"engine='compiled' runs hemkit's sliding-mode controllers only; {type(controller).__name__} "
            "needs engine='python'"
        )
    use_compiled = compiled_ok and engine != "python"
    controller.reset()
    xs_p = plant.initial_state(initial_state)
    xs_i = inverse_model.initial_state(initial_state)
    args = dict(t=t, yd=yd, dyd=dyd, nz=nz, every=n_every, implicit=coupling == "implicit", delay=delay,
                secant=method == "secant", xtol=xtol, rtol=rtol, max_iter=max_iter,
                quantize_field=bool(quantize_field), phi=float(phi[0, 0]), gam=float(gam[0]), y0=y0, e0=e0,
                exact=bool(exact))  # fmt: skip
    if use_compiled:
        out = _run_compiled(plant, p_plan, xs_p, inverse_model, i_plan, xs_i, controller, args)
    else:
        out = _run_python(plant, xs_p, inverse_model, xs_i, controller, args)
    resp = ClosedLoopResponse(
        timepts=t, reference=yd, reference_derivative=dyd, outputs=out["y"], material_strain=out["eps"],
        field=out["field"], control=out["u"], surface=out["s"], iterations=out["iter"],
        evaluations=out["evals"], flags=out["flags"], actuator_gain=actuator.b, control_every=n_every,
        coupling=coupling, method=method, engine="compiled" if use_compiled else "python",
        controller=repr(controller), final_states={"plant": xs_p, "inverse": xs_i},
    )  # fmt: skip
    if resp.n_infeasible:
        warnings.warn(f"closed loop: {resp.saturation_summary()}", HemkitWarning, stacklevel=2)
    if resp.n_max_iter:
        warnings.warn(f"closed loop: {resp.n_max_iter} of {int(resp.update.sum())} updates hit max_iter="
                      f"{max_iter} without converging (raise max_iter or use method='secant')",
                      HemkitWarning, stacklevel=2)  # fmt: skip
    return resp


def _check_reference_range(plant, actuator, yd, e_max):
    """Reject a reference outside the static output range the plant can reach with 0 <= E <= E_max."""
    from .controllers.feasibility import strain_bounds

    lo, hi = strain_bounds(plant.material, e_max)
    g = actuator.static_gain
    lo, hi = sorted((g * lo, g * hi))
    i_hi, i_lo = int(np.argmax(yd)), int(np.argmin(yd))
    if yd[i_hi] > hi or yd[i_lo] < lo:
        i = i_hi if yd[i_hi] > hi else i_lo
        raise ParameterError(
            f"reference[{i}] = {yd[i]!r} is outside the output range [{lo:.6g}, {hi:.6g}] the plant can "
            f"reach with 0 <= E <= {e_max:g} V/m (static gain -b/a times the strain bounds, eq. 4.16)"
        )


def _arrays(n):
    return {"y": np.empty(n), "eps": np.empty(n), "field": np.empty(n), "u": np.empty(n), "s": np.empty(n),
            "iter": np.zeros(n, dtype=np.int64), "flags": np.zeros(n, dtype=np.uint8),
            "evals": np.zeros(n, dtype=np.int64)}  # fmt: skip


def _run_compiled(plant, pp, xs_p, inv, ip, xs_i, controller, a):
    out = _arrays(a["t"].size)
    fp = xs_p.fractions
    fi = xs_i.fractions
    cs = controller.snapshot()
    _k.closed_loop90(
        a["t"], a["yd"], a["dyd"], a["nz"], a["every"], a["implicit"], a["delay"], a["secant"], a["xtol"],
        a["rtol"], a["max_iter"], a["quantize_field"], a["phi"], a["gam"], a["y0"], a["e0"],
        pp.offsets, pp.coefficients, fp[0].reshape(-1), fp[1].reshape(-1), pp.weights,
        pp.kc, pp.mc, pp.u_min, pp.step, pp.n_full, pp.rounding,
        ip.offsets, ip.coefficients, fi[0].reshape(-1), fi[1].reshape(-1), ip.weights,
        ip.kc, ip.mc, ip.u_min, ip.step, ip.n_full, ip.rounding, ip.lev0, ip.m, a["exact"],
        controller.law, controller.parameters(), cs,
        out["y"], out["eps"], out["field"], out["u"], out["s"], out["iter"], out["flags"], out["evals"],
    )  # fmt: skip
    controller.restore(cs)
    return out


def _run_python(plant, xs_p, inv, xs_i, controller, a):
    """The same loop step by step in Python, for any controller (slower)."""
    from .inverse import InverseCompensator
    from .models import TableStepper

    t, yd, dyd, nz = a["t"], a["yd"], a["dyd"], a["nz"]
    n = t.size
    out = _arrays(n)
    implicit, delay = a["implicit"], a["delay"]
    if implicit and delay == 0 and not (hasattr(controller, "snapshot") and hasattr(controller, "restore")):
        raise ParameterError(
            "the implicit coupling evaluates the controller at trial outputs: it needs snapshot() and "
            "restore() (derive from hemkit.controllers.ControllerBase) or use coupling='explicit'"
        )
    stepper = TableStepper(plant, xs_p)
    comp = InverseCompensator(inv, initial_state=xs_i, output="strain", exact=a["exact"])
    q = plant.table.inputs
    phi, gam = a["phi"], a["gam"]
    every = a["every"]
    e_held = a["e0"]
    lev, clamp_held = _quantize(e_held, q.minimum, q.inverse_step, q.n_levels, q.rounding_code)
    i_strain = plant.output_names.index("strain")
    a0, b0 = plant.affine_output(stepper.snapshot())
    eps0 = float(a0[i_strain] + b0[i_strain] * e_held)
    out["y"][0] = a["y0"]
    out["eps"][0] = eps0
    out["field"][0] = e_held
    out["u"][0] = out["s"][0] = np.nan
    u_held = s_held = np.nan
    for k in range(n - 1):
        flags = 0
        iters = evals = 0
        yk = out["y"][k]
        if k % every == 0:
            flags |= _k.F_UPDATE
            kc = k + 1 if implicit else k
            snaps = (stepper.snapshot(), comp.snapshot(), controller.snapshot() if implicit else None)
            aw = bool(getattr(controller, "anti_windup", False)) and hasattr(controller, "snapshot")
            pre = controller.snapshot() if aw else None
            yj, y_prev, r_prev, converged = yk, 0.0, 0.0, False
            ring = []
            for it in range(a["max_iter"]):
                if it > 0:
                    stepper.restore(snaps[0])
                    comp.restore(snaps[1])
                    controller.restore(snaps[2])
                if delay == 0 and implicit:
                    meas = yj + nz[kc]
                else:
                    meas = out["y"][max(kc - delay, 0)] + nz[kc]
                u, info = controller.step(float(t[kc]), np.array([yd[kc], dyd[kc]]), float(meas))
                e_i = comp.step(u)
                last = comp.last
                evals += last["forward_calls"] + 1
                lev_p, clamp = _quantize(e_i, q.minimum, q.inverse_step, q.n_levels, q.rounding_code)
                e_app = q.minimum + lev_p * q.step if a["quantize_field"] else e_i
                # trial plant step from the committed state (restored above on retries)
                st_snap = stepper.snapshot()
                eps = float(stepper.step(e_app)[1])
                stepper.restore(st_snap)
                y_new = phi * yk + gam * eps
                iters = it + 1
                chosen = (u, info.get("surface", np.nan), e_app, lev_p, clamp, last)
                if not implicit or delay > 0:
                    converged = True
                    break
                r = y_new - yj
                if abs(r) <= a["xtol"] + a["rtol"] * abs(y_new):
                    converged = True
                    break
                ring = ([yj] + ring)[: _k.N_RING]
                if not a["secant"] and y_new in ring:
                    flags |= _k.F_CYCLE
                    break
                y_next = (
                    yj - r * (yj - y_prev) / (r - r_prev) if a["secant"] and it > 0 and r != r_prev else y_new
                )
                y_prev, r_prev, yj = yj, r, y_next
            if not converged:
                flags |= _k.F_NOT_CONVERGED
            u_held, s_held, e_held, lev, clamp_held, last = chosen
            if last["infeasible"]:
                flags |= _k.F_INFEASIBLE
                if aw:  # conditional integration, as the kernel: y1 and v keep their previous values
                    st_c = controller.snapshot()
                    st_c[:2] = pre[:2]
                    controller.restore(st_c)
            if last["nonmonotone"]:
                flags |= _k.F_NONMONOTONE
        eps = float(stepper.step(e_held)[1])
        if clamp_held:
            flags |= _k.F_CLAMPED
        out["eps"][k + 1] = eps
        out["y"][k + 1] = phi * yk + gam * eps
        out["field"][k + 1] = e_held
        out["u"][k + 1] = u_held
        out["s"][k + 1] = s_held
        out["iter"][k + 1] = iters
        out["flags"][k + 1] = flags
        out["evals"][k + 1] = evals
    fin_p = stepper.snapshot()
    xs_p.fractions[...] = fin_p.fractions
    xs_i.fractions[...] = comp.snapshot()[0].fractions
    return out


# ---------------------------------------------------------------------------- TOML specification
_SPEC_KEYS = {
    "plant": {"preset", "grid", "dt", "initial_state", "table"},
    "inverse": {"parameter_error", "log_mean_error"},
    "controller": {"law", "lam", "eta", "e_max", "phi", "alpha", "beta", "rate_bound", "anti_windup"},
    "loop": {
        "control_every",
        "coupling",
        "method",
        "xtol",
        "rtol",
        "max_iter",
        "discretization",
        "quantize_field",
        "noise_std",
        "seed",
        "delay",
        "engine",
    },  # fmt: skip
    "reference": {"kind", "amplitude", "frequency", "offset", "duration", "path"},
}
#: controller laws of a TOML spec
LAWS = ("sign", "saturation", "super_twisting")


def load_control_spec(path) -> dict:
    """Read and check a closed-loop TOML specification (see docs/control.md); unknown keys are errors."""
    import tomllib

    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"control spec {str(path)!r} not found")
    try:
        spec = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML ({exc})") from None
    from ._validate import reject_unknown

    reject_unknown(f"{path}", spec, _SPEC_KEYS)
    for sec, keys in _SPEC_KEYS.items():
        if sec in spec:
            if not isinstance(spec[sec], dict):
                raise ParameterError(f"{path}: [{sec}] must be a table")
            reject_unknown(f"{path} [{sec}]", spec[sec], keys)
    return spec


def simulate_from_spec(spec: dict, reference=None) -> ClosedLoopResponse:
    """Run the closed loop a specification describes.

    Parameters
    ----------
    spec : dict
        As returned by :func:`load_control_spec`: sections ``[plant]``, ``[inverse]``,
        ``[controller]``, ``[loop]``, ``[reference]`` (all optional; defaults are the seed's
        sec. 4.4 case 1).
    reference : (timepts, y_d), optional
        Overrides ``[reference]`` (e.g. read from a CSV with columns t,y); the times must be
        uniform with the plant step.
    """
    from .controllers import BoundaryLayerController, SlidingModeController, SuperTwistingController
    from .params import GridParams

    plant_s = dict(spec.get("plant", {}))
    inv_s = dict(spec.get("inverse", {}))
    ctrl_s = dict(spec.get("controller", {}))
    loop_s = dict(spec.get("loop", {}))
    ref_s = dict(spec.get("reference", {}))
    dt = check_positive("[plant] dt", plant_s.get("dt", 1e-4))
    n_every = check_int("[loop] control_every", loop_s.pop("control_every", 10))
    grid = plant_s.get("grid")
    grid = (
        None if grid is None else GridParams(check_int("[plant] grid", grid), check_int("[plant] grid", grid))
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)  # small grids: stated in the docs
        plant, inv, rod = build_sliding_mode_models(
            plant_s.get("preset", "pzt_90deg_smith2005"), grid=grid, dt=dt, control_every=n_every,
            inverse_error=inv_s.get("parameter_error", 0.0),
            log_mean_error=bool(inv_s.get("log_mean_error", False)),
            table=plant_s.get("table", "naive"),
        )  # fmt: skip
    law = ctrl_s.pop("law", "sign")
    check_choice("[controller] law", law, LAWS)
    lam = ctrl_s.get("lam", 10.0)
    aw = ctrl_s.get("anti_windup", False)
    if not isinstance(aw, bool):
        raise ParameterError(f"[controller] anti_windup must be true or false, got {aw!r}")
    if law == "super_twisting":
        if "rate_bound" in ctrl_s:
            ctrl = SuperTwistingController.from_bound(rod, lam=lam, rate_bound=ctrl_s["rate_bound"],
                                                      anti_windup=aw)  # fmt: skip
        else:
            if "alpha" not in ctrl_s or "beta" not in ctrl_s:
                raise ParameterError(
                    "[controller] law = 'super_twisting' needs alpha and beta, or rate_bound"
                )
            ctrl = SuperTwistingController(rod, lam=lam, alpha=ctrl_s["alpha"], beta=ctrl_s["beta"],
                                           anti_windup=aw)  # fmt: skip
    else:
        kw = {"lam": lam, "eta": ctrl_s.get("eta", 1e-3), "e_max": ctrl_s.get("e_max", 0.56184),
              "anti_windup": aw}  # fmt: skip
        if law == "saturation":
            if "phi" not in ctrl_s:
                raise ParameterError("[controller] law = 'saturation' needs phi (boundary-layer width)")
            ctrl = BoundaryLayerController(rod, phi=ctrl_s["phi"], **kw)
        else:
            ctrl = SlidingModeController(rod, **kw)
    dyd = None
    if reference is not None:
        t, yd = (as_finite_array("reference times", reference[0], ndim=1),
                 as_finite_array("reference", reference[1], ndim=1))  # fmt: skip
    else:
        kind = ref_s.get("kind", "sine")
        check_choice("[reference] kind", kind, ("sine", "csv"))
        if kind == "csv":
            from .io import read_signal

            if "path" not in ref_s:
                raise ParameterError("[reference] kind = 'csv' needs path (columns t,y)")
            d = read_signal(ref_s["path"], ("t", "y"))
            t, yd = d["t"], d["y"]
        else:
            amp = check_positive("[reference] amplitude", ref_s.get("amplitude", 1e-4), allow_zero=True)
            f = check_positive("[reference] frequency", ref_s.get("frequency", 10.0))
            off = check_finite("[reference] offset", ref_s.get("offset", 3e-4))
            dur = check_positive("[reference] duration", ref_s.get("duration", 0.5))
            t = dt * np.arange(int(round(dur / dt)))
            w = 2 * np.pi * f
            yd = amp * np.sin(w * t) + off
            dyd = amp * w * np.cos(w * t)
    if t.size < 2:
        raise ParameterError("the reference needs at least 2 samples")
    loop_kw = {k: loop_s[k] for k in loop_s}
    return simulate_closed_loop(plant, rod, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv,
                                control_every=n_every, initial_state=plant_s.get("initial_state", "poled"),
                                **loop_kw)  # fmt: skip


def warmup_closed_loop() -> None:
    """Compile the closed-loop kernels on a tiny problem (called by :func:`hemkit.warmup`)."""
    from .controllers import SlidingModeController
    from .params import GridParams

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)
        plant, inv, rod = build_sliding_mode_models(grid=GridParams(4, 4), dt=1e-4, control_every=2)
        t = 1e-4 * np.arange(6)
        yd = np.full(6, rod.static_gain * plant.simulate(t[:2], np.zeros(2)).strain[-1])
        ctrl = SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.1)
        simulate_closed_loop(plant, rod, ctrl, t, yd, inverse_model=inv, control_every=2)
        ctrl.step(0.0, (yd[0], 0.0), yd[0])
