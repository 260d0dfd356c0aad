"""Sampled-data closed loop: hysteresis model -> rod actuator, inverse compensator, controller.

Plant (seed eqs. 4.1, 4.3): the table-driven 90-degree model gives the material strain
eps_mat[E]; the rod integrates dy/dt = a y + b eps_mat over each plant step h by
y_{k+1} = Phi y_k + Gamma eps_{k+1} (implicit Euler (4.24)-(4.25) or exact ZOH, see
:mod:`hemkit.plants.linear`). Every ``control_every`` = N plant steps the controller computes the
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

import numpy as np

from .._kernels import closedloop as _k
from .._validate import as_finite_array, check_choice, check_finite, check_int, check_positive, check_timepts
from ..exceptions import HemkitWarning, ParameterError
from ..plants.linear import DISCRETIZATIONS, LinearActuator, RodActuator
from ._python_engine import arrays, run_python
from .response import ClosedLoopResponse

__all__ = [
    "COUPLINGS",
    "KernelPlan",
    "build_sliding_mode_models",
    "simulate_closed_loop",
    "warmup_closed_loop",
]

#: Coupling forms by name.
COUPLINGS = {
    "implicit": "control at t_{k+1} from y_{k+1}, solved by iteration (seed sec. 4.4.2)",
    "explicit": "control at t_k from the measurement at t_k, held one control period",
}
_METHODS = ("fixed_point", "secant")
_ENGINES = ("auto", "compiled", "python")
#: the compiled inverse's warm-start modes (``_kernels.closedloop.WARM_*``)
_WARM = {"secant": _k.WARM_SECANT, "centre": _k.WARM_CENTRE, "window": _k.WARM_WINDOW, "off": _k.WARM_OFF}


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
        preset's model by up to 1.99e-6 on the seed's run, a third of a field level (docs/control.md).

    Raises
    ------
    ParameterError
        If the preset has no [actuator] section or ``inverse_error <= -1``.
    """
    import dataclasses

    from ..models import Ferroelectric90
    from ..params import Preset, load_preset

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

    Raises
    ------
    ParameterError
        If a model has no look-up table, the plant model is not a 90-degree strain model with the
        macroscopic strain (2.27), or the inverse has fewer than 2 input levels with E >= 0.
    """

    def __init__(self, model):
        from .._memory import aligned_copy

        if getattr(model, "table", None) is None:
            raise ParameterError("the closed loop needs table-driven models (build them with table=...)")
        if "strain" not in model.output_names or len(model.integral_names) != 2:
            raise ParameterError(
                "the closed loop drives a 90-degree strain model with the macroscopic strain (2.27) "
                f"(two integrals); got {type(model).__name__} with outputs {model.output_names} and "
                f"integrals {model.integral_names}"
            )
        from ..models.base import pad_coefficients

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


def _signal(name, value, t):
    """``value`` (an array, or a function of the time array ``t``) as a finite 1-D array."""
    if callable(value):
        return as_finite_array(f"{name}(timepts)", value(t), ndim=1)
    return as_finite_array(name, value, ndim=1)


def _reference(t, reference, reference_derivative):
    yd = _signal("reference", reference, t)
    if yd.size != t.size:
        raise ParameterError(f"reference has {yd.size} samples but timepts has {t.size}; they must match")
    if reference_derivative is None:
        dyd = np.gradient(yd, t)
    else:
        dyd = _signal("reference_derivative", reference_derivative, t)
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
                         engine: str = "auto", warm_start: str = "secant") -> ClosedLoopResponse:  # fmt: skip
    """Run the sampled-data closed loop (see the module docstring).

    Parameters
    ----------
    plant : Ferroelectric90
        Table-driven (``table=...``) with step ``plant.dt`` = h [s].
    actuator : RodActuator or LinearActuator
        What the material strain drives: the rod (4.3) or any n-state dx/dt = F x + G eps,
        y = C x + D eps (e.g. :meth:`hemkit.plants.DistributedRod.reduce`), started in the
        equilibrium with C x = y(t_0); the controller keeps its own design model.
    controller : Controller
        hemkit's sliding-mode laws run compiled; any object with ``reset()`` (called first),
        ``step(t, (y_d, dy_d), y) -> (u, info)`` (and ``snapshot()``/``restore()`` for the
        implicit coupling) runs in the Python loop.
    timepts : array_like, shape (n_times,)
        Uniform times [s] with step ``plant.dt``.
    reference : array_like or callable
        y_d at ``timepts`` [-] (or a function of the time array).
    reference_derivative : array_like or callable, optional
        dy_d/dt [1/s]; default ``numpy.gradient`` of ``reference``.
    inverse_model : Ferroelectric90, optional
        The inverse's own table-driven model with dt = N h; default the plant when N = 1.
    control_every : int, default 10
        N: plant steps per control update.
    control_period : float, optional
        Alternatively the control period [s]; must be a multiple of ``plant.dt``.
    coupling : {'implicit', 'explicit'}
    method : {'fixed_point', 'secant'}
        The implicit coupling's iteration.
    xtol, rtol, max_iter : float, float, int
        Stop when |g(y) - y| <= xtol + rtol |g(y)|, or (flagged) after max_iter evaluations.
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
        Measurement delay in plant steps (>= 0; > 0 needs no iteration: the measurement is known).
    initial_state
        Plant and inverse initial HEM state (default 'poled').
    initial_output : float, optional
        y(t_0); default y_d(t_0) (the seed matches the reference's initial condition).
    initial_field : float
        E before the first update [V/m].
    engine : {'auto', 'compiled', 'python'}
    warm_start : {'secant', 'centre', 'window', 'off'}, default 'secant'
        The compiled inverse's first probes: the extrapolated previous level c, then secant steps
        with the remembered slope dy/dl ('secant'), c's neighbour and bisection ('centre'), c - 1
        and c + 1 ('window', as ``InverseCompensator(warm_start=True)``), or a cold bisection
        ('off'). Only the work differs: the level is the cold search's where the output is
        monotone and one level at most admits an exact hit (``_kernels.closedloop._inverse90``).

    Returns
    -------
    ClosedLoopResponse

    Raises
    ------
    ParameterError
        If ``actuator`` is not a RodActuator; ``inverse_model`` is missing or its ``dt`` is not
        ``control_every * plant.dt``; ``timepts`` is not uniform with step ``plant.dt``;
        ``control_period`` is not a multiple of it; ``initial_field`` is outside the input range;
        ``noise`` does not match ``timepts``; or the controller lacks a method the loop calls (or
        needs ``engine='python'``).
    """
    _check_parts(actuator, controller, coupling, method, discretization, engine, warm_start)
    p_plan = _plan(plant)
    n_every = _control_every(plant.dt, control_every, control_period)
    inverse_model, i_plan = _inverse_for(plant, inverse_model, n_every)
    t, yd, dyd = _signals(plant.dt, timepts, reference, reference_derivative)
    tols = _tolerances(xtol, rtol, max_iter, delay)
    nz = _noise(t, noise, noise_std, seed)
    y0, e0 = _initial_values(plant, actuator, yd, initial_output, initial_field)
    use_compiled = _use_compiled(controller, engine)
    controller.reset()
    xs_p = plant.initial_state(initial_state)
    xs_i = inverse_model.initial_state(initial_state)
    args = dict(t=t, yd=yd, dyd=dyd, nz=nz, every=n_every, implicit=coupling == "implicit",
                secant=method == "secant", quantize_field=bool(quantize_field), y0=y0, e0=e0,
                lti=_lti(actuator, plant.dt, discretization, y0), exact=bool(exact), warm=_WARM[warm_start],
                **tols)  # fmt: skip
    if use_compiled:
        out = _run_compiled(plant, p_plan, xs_p, inverse_model, i_plan, xs_i, controller, args)
    else:
        out = run_python(plant, xs_p, inverse_model, xs_i, controller, args)
    return _response(out, args, coupling, method, use_compiled, controller, actuator, xs_p, xs_i)


def _response(out, a, coupling, method, use_compiled, controller, actuator, xs_p, xs_i):
    """The ClosedLoopResponse; HemkitWarning for saturated updates and for updates at ``max_iter``."""
    resp = ClosedLoopResponse(
        timepts=a["t"], reference=a["yd"], reference_derivative=a["dyd"], outputs=out["y"],
        material_strain=out["eps"], field=out["field"], control=out["u"], surface=out["s"],
        iterations=out["iter"], evaluations=out["evals"], flags=out["flags"],
        actuator_gain=_design_gain(controller, actuator), control_every=a["every"],
        coupling=coupling, method=method, engine="compiled" if use_compiled else "python",
        controller=repr(controller), final_states={"plant": xs_p, "inverse": xs_i, "actuator": out["x"]},
    )  # fmt: skip
    max_iter = a["max_iter"]
    if resp.n_infeasible:
        warnings.warn(f"closed loop: {resp.saturation_summary()}", HemkitWarning, stacklevel=3)
    if resp.n_max_iter:
        warnings.warn(f"closed loop: {resp.n_max_iter} of {int(resp.update.sum())} updates hit max_iter="
                      f"{max_iter} without converging (raise max_iter or use method='secant')",
                      HemkitWarning, stacklevel=3)  # fmt: skip
    return resp


def _tolerances(xtol, rtol, max_iter, delay):
    """The implicit coupling's stopping rule and the measurement delay, checked."""
    xtol = check_positive("xtol", xtol, allow_zero=True)
    rtol = check_positive("rtol", rtol, allow_zero=True)
    return dict(xtol=xtol, rtol=rtol, max_iter=check_int("max_iter", max_iter),
                delay=check_int("delay", delay, minimum=0))  # fmt: skip


def _signals(h, timepts, reference, reference_derivative):
    """(t, y_d, dy_d/dt): uniform times with step ``h`` and the reference at them."""
    t = check_timepts(timepts)
    if np.abs(np.diff(t) - h).max() > 1e-9 * h:
        raise ParameterError(f"timepts must be uniform with step plant.dt = {h!r} s")
    return (t, *_reference(t, reference, reference_derivative))


def _check_parts(actuator, controller, coupling, method, discretization, engine, warm_start):
    """The actuator's type, the controller's methods and the choice arguments (ParameterError)."""
    if not isinstance(actuator, LinearActuator):
        raise ParameterError(
            f"actuator must be a RodActuator or a LinearActuator (e.g. DistributedRod.reduce(n)), got "
            f"{type(actuator).__name__}"
        )
    for name in ("reset", "step"):
        if not callable(getattr(controller, name, None)):
            raise ParameterError(f"controller needs a {name}() method (see hemkit.controllers.base)")
    check_choice("coupling", coupling, COUPLINGS)
    check_choice("method", method, _METHODS)
    check_choice("discretization", discretization, DISCRETIZATIONS)
    check_choice("engine", engine, _ENGINES)
    check_choice("warm_start", warm_start, tuple(_WARM))


def _control_every(h, control_every, control_period):
    """N, the plant steps per control update, from ``control_every`` or ``control_period`` [s]."""
    if control_period is not None:
        cp = check_positive("control_period", control_period)
        ratio = cp / h
        if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
            raise ParameterError(
                f"control_period {cp!r} s is not a multiple of the plant step {h!r} s (ratio {ratio!r})"
            )
        control_every = int(round(ratio))
    return check_int("control_every", control_every)


def _inverse_for(plant, inverse_model, n_every):
    """(inverse model, its KernelPlan): the plant itself when N = 1; its dt must be N h."""
    if inverse_model is None:
        if n_every != 1:
            raise ParameterError(
                "pass inverse_model (a table-driven model with dt = control_every * plant.dt); "
                "hemkit.loop.build_sliding_mode_models builds one"
            )
        inverse_model = plant
    i_plan = _plan(inverse_model)
    h = plant.dt
    if abs(inverse_model.dt - n_every * h) > 1e-9 * n_every * h:
        raise ParameterError(
            f"inverse_model.dt = {inverse_model.dt!r} s must equal control_every * plant.dt = "
            f"{n_every * h!r} s"
        )
    return inverse_model, i_plan


def _noise(t, noise, noise_std, seed):
    """The measurement noise per sample: ``noise`` as given, else white with ``noise_std``."""
    if noise is not None:
        nz = as_finite_array("noise", noise, ndim=1)
        if nz.size != t.size:
            raise ParameterError(f"noise has {nz.size} samples but timepts has {t.size}")
    else:
        sd = check_positive("noise_std", noise_std, allow_zero=True)
        nz = np.random.default_rng(seed).normal(0.0, sd, t.size) if sd > 0 else np.zeros(t.size)
    return np.ascontiguousarray(nz, dtype=np.float64)


def _initial_values(plant, actuator, yd, initial_output, initial_field):
    """(y0, E0) after checking the reference's range and the initial field's."""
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
    return y0, e0


def _lti(actuator, h, discretization, y0):
    """(Phi, Gam, C, cb = C Gam + D, x0) of the actuator over one plant step, from equilibrium at y0."""
    phi, gam = actuator.discretize(h, discretization)
    x0 = actuator.equilibrium_state(y0)
    c = actuator.output_vector
    return (np.ascontiguousarray(phi), np.ascontiguousarray(gam), np.ascontiguousarray(c),
            float(c @ gam + actuator.feedthrough), np.ascontiguousarray(x0, dtype=float))


def _use_compiled(controller, engine):
    """Whether the compiled loop runs ``controller`` (hemkit's sliding-mode laws, not overridden)."""
    from ..controllers.sliding_mode import SlidingModeController

    # a subclass that overrides the law's Python methods must run in the Python loop
    compiled_ok = (isinstance(controller, SlidingModeController)
                   and type(controller).step is SlidingModeController.step
                   and type(controller).evaluate is SlidingModeController.evaluate)  # fmt: skip
    if engine == "compiled" and not compiled_ok:
        raise ParameterError(
            f"engine='compiled' runs hemkit's sliding-mode controllers only; {type(controller).__name__} "
            "needs engine='python'"
        )
    return compiled_ok and engine != "python"


def _design_gain(controller, actuator) -> float:
    """The design model's b [1/s]: the controller's rod (4.3), else the plant's if it is one."""
    design = getattr(controller, "actuator", None)
    if isinstance(design, RodActuator):
        return design.b
    return actuator.b if isinstance(actuator, RodActuator) else float("nan")


#: a reference beyond this multiple of the reachable output range gets a unit hint in its error
REFERENCE_UNIT_SLIP = 10.0


def _check_reference_range(plant, actuator, yd, e_max):
    """Reject a reference outside the static output range the plant can reach with 0 <= E <= E_max."""
    from ..controllers.feasibility import strain_bounds

    lo, hi = strain_bounds(plant.material, e_max)
    g = actuator.static_gain
    lo, hi = sorted((g * lo, g * hi))
    i_hi, i_lo = int(np.argmax(yd)), int(np.argmin(yd))
    if yd[i_hi] > hi or yd[i_lo] < lo:
        i = i_hi if yd[i_hi] > hi else i_lo
        # far beyond the range (x10): the likely cause is a strain in % or microstrain given as a fraction
        slip = abs(yd[i]) > REFERENCE_UNIT_SLIP * max(abs(lo), abs(hi))
        raise ParameterError(
            f"reference[{i}] = {float(yd[i])!r} is outside the output range [{lo:.6g}, {hi:.6g}] the plant "
            f"can reach with 0 <= E <= {e_max:g} V/m (the plant's static gain, -b/a for the rod, times the "
            "strain bounds, eq. 4.16)"
            + ("; a strain in % or microstrain given as a fraction? (strains are dimensionless: "
               "0.03 % = 3e-4, 300 microstrain = 3e-4)" if slip else "")
        )  # fmt: skip


def _run_compiled(plant, pp, xs_p, inv, ip, xs_i, controller, a):
    out = arrays(a["t"].size)
    fp = xs_p.fractions
    fi = xs_i.fractions
    cs = controller.snapshot()
    signals = (a["t"], a["yd"], a["dyd"], a["nz"])
    phi, gam, c, cb, x0 = a["lti"]
    lti = (phi, gam, c, cb, x0.copy())
    settings = (a["every"], a["implicit"], a["delay"], a["secant"], a["xtol"], a["rtol"], a["max_iter"],
                a["quantize_field"], lti, a["y0"], a["e0"], a["exact"], a["warm"])  # fmt: skip
    plant_t = (pp.offsets, pp.coefficients, fp[0].reshape(-1), fp[1].reshape(-1), pp.weights,
               pp.kc, pp.mc, pp.u_min, pp.step, pp.n_full, pp.rounding)  # fmt: skip
    inverse_t = (ip.offsets, ip.coefficients, fi[0].reshape(-1), fi[1].reshape(-1), ip.weights,
                 ip.kc, ip.mc, ip.u_min, ip.step, ip.n_full, ip.rounding, ip.lev0, ip.m)  # fmt: skip
    outputs = tuple(out[k] for k in ("y", "eps", "field", "u", "s", "iter", "flags", "evals"))
    _k.closed_loop90(signals, settings, plant_t, inverse_t, (controller.law, controller.parameters(), cs),
                     outputs)  # fmt: skip
    controller.restore(cs)
    out["x"] = lti[4]
    return out


def warmup_closed_loop() -> None:
    """Compile the closed-loop kernels on a tiny problem (called by :func:`hemkit.warmup`)."""
    from ..controllers import SlidingModeController
    from ..params import GridParams

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)
        plant, inv, rod = build_sliding_mode_models(grid=GridParams(4, 4), dt=1e-4, control_every=2)
        t = 1e-4 * np.arange(6)
        yd = np.full(6, rod.static_gain * plant.simulate(t[:2], np.zeros(2)).strain[-1])
        ctrl = SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.1)
        simulate_closed_loop(plant, rod, ctrl, t, yd, inverse_model=inv, control_every=2)
        ctrl.step(0.0, (yd[0], 0.0), yd[0])
