"""The Chapter 5 adaptive loop: the stage (5.2) with the HEM plant under the adaptive law.

:func:`simulate_adaptive` runs :class:`hemkit.controllers.adaptive.AdaptiveController` on a
:class:`hemkit.plants.NanopositioningStage` (discretised with the law's prediction filter by
the stage itself) driven by a 180-degree HEM, in one compiled kernel
(``hemkit._kernels.adaptive.run_adaptive``); :class:`AdaptiveResponse` holds the result.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._kernels import adaptive as _k
from .._validate import as_finite_array, check_choice, check_timepts
from ..controllers.adaptive import (
    _INTEGRATORS,
    _SOLVER_CODES,
    IMPLICIT_SOLVERS,
    AdaptiveController,
    MixtureBasis,
    _check_weights,
    _plant_arrays,
    build_adaptive_model,
)
from ..exceptions import ParameterError
from ..params import GridParams
from ..plants.linear import LinearActuator
from ..plants.stage import NanopositioningStage

__all__ = ["AdaptiveResponse", "SineReference", "regressor_gram", "simulate_adaptive", "warmup_adaptive"]


@dataclass(frozen=True)
class SineReference:
    """y_d(t) = sum_i A_i sin(omega_i t + phase_i) [m], with its first two derivatives.

    Raises
    ------
    ParameterError
        If amplitudes, angular frequencies and phases are empty or differ in length.

    Examples
    --------
    >>> SineReference((0.05,), (0.1,)).evaluate([0.0])[:, 0]
    array([0.   , 0.005, 0.   ])
    """

    amplitudes: tuple[float, ...] = (0.05,)
    angular_frequencies: tuple[float, ...] = (0.1,)
    phases: tuple[float, ...] | None = None

    def __post_init__(self):
        a = as_finite_array("amplitudes", self.amplitudes, ndim=1)
        w = as_finite_array("angular_frequencies", self.angular_frequencies, ndim=1)
        p = np.zeros(a.size) if self.phases is None else as_finite_array("phases", self.phases, ndim=1)
        if not a.size == w.size == p.size or a.size == 0:
            raise ParameterError("amplitudes, angular_frequencies and phases need the same non-zero length")
        object.__setattr__(self, "amplitudes", tuple(a))
        object.__setattr__(self, "angular_frequencies", tuple(w))
        object.__setattr__(self, "phases", tuple(p))

    def evaluate(self, timepts) -> np.ndarray:
        """(y_d, y_d', y_d'') at ``timepts``, shape (3, n)."""
        t = np.asarray(timepts, dtype=float)
        out = np.zeros((3, t.size))
        for a, w, p in zip(self.amplitudes, self.angular_frequencies, self.phases, strict=True):
            ph = w * t + p
            out[0] += a * np.sin(ph)
            out[1] += a * w * np.cos(ph)
            out[2] -= a * w * w * np.sin(ph)
        return out


# ----------------------------------------------------------------------------- the result
@dataclass(frozen=True)
class AdaptiveResponse:
    """Result of :func:`simulate_adaptive`; signals are (n_signals, n_times), time last.

    Attributes
    ----------
    timepts : ndarray (n,)
        Times [s].
    inputs : ndarray (1, n)
        The field u [V/m] applied over [t_n, t_{n+1}).
    outputs : ndarray (2, n)
        y1 [m] and y2 [m/s] (the plant's measured displacement and velocity).
    reference : ndarray (3, n)
        y_d, y_d', y_d''.
    states : ndarray (n_states, n)
        The plant's state at t_n ((y1, y2) for the stage; modal coordinates for a reduced
        distributed plant, whose true output is ``plant.output_vector @ states``).
    weights : ndarray (n_basis, n)
        Estimated xi at t_n (before the update of step n).
    true_weights : ndarray (n_basis,)
    regressors : ndarray (n_basis, n)
        W_k after applying u_n.
    prediction_errors : ndarray (n,)
        e (5.11) (composite: drives the adaptation; computed for both laws).
    filtered_known : ndarray (n,)
        K of y2 = K + V xi.
    hysteresis_force, estimated_force : ndarray (n,)
        P_B and P_B_hat after applying u_n.
    residuals : ndarray (n,)
        k1 - P_B_hat[u] - (b/eta) u reversed in sign: the control-law mismatch (force units).
    evaluations : ndarray (n,)
        Forward evaluations of the implicit solve per step.
    plant : LinearActuator
        The plant the loop ran on (the stage unless ``simulate_adaptive(plant=...)``).
    success, message : bool, str
        False (with a :class:`~hemkit.exceptions.HemkitWarning`) if the loop diverged to
        non-finite values, e.g. the explicit composite step beyond h G |V|^2 = 2, or to a
        tracking error above 1e3 times the reference's peak.
    """

    timepts: np.ndarray
    inputs: np.ndarray
    outputs: np.ndarray
    reference: np.ndarray
    states: np.ndarray
    weights: np.ndarray
    true_weights: np.ndarray
    regressors: np.ndarray
    prediction_errors: np.ndarray
    filtered_known: np.ndarray
    hysteresis_force: np.ndarray
    estimated_force: np.ndarray
    residuals: np.ndarray
    evaluations: np.ndarray
    controller: AdaptiveController = field(repr=False)
    stage: NanopositioningStage = field(repr=False)
    final_state: np.ndarray = field(repr=False)
    plant: LinearActuator | None = field(default=None, repr=False)
    output_names: tuple[str, ...] = ("displacement", "velocity")
    output_units: tuple[str, ...] = ("m", "m/s")
    success: bool = True
    message: str = ""

    @property
    def tracking_error(self) -> np.ndarray:
        """(z1, z2) of (5.6), shape (2, n) (the name ClosedLoopResponse uses for its error)."""
        c1 = self.controller.tracking_gains[0]
        z1 = self.outputs[0] - self.reference[0]
        return np.vstack([z1, self.outputs[1] - self.reference[1] + c1 * z1])

    @property
    def tracking_errors(self) -> np.ndarray:
        """Deprecated alias of :attr:`tracking_error` (one word per concept)."""
        import warnings

        warnings.warn("AdaptiveResponse.tracking_errors is deprecated; use tracking_error",
                      DeprecationWarning, stacklevel=2)  # fmt: skip
        return self.tracking_error

    @property
    def state_errors(self) -> np.ndarray:
        """(y1 - y_d, y2 - y_d') (Fig. 5.2), shape (2, n)."""
        return self.outputs - self.reference[:2]

    @property
    def weight_errors(self) -> np.ndarray:
        """xi_hat - xi, shape (n_basis, n)."""
        return self.weights - self.true_weights[:, None]

    @property
    def weight_error_norm(self) -> np.ndarray:
        """l2 norm of xi_hat - xi over time (Fig. 5.3), shape (n,)."""
        return np.linalg.norm(self.weight_errors, axis=0)

    @property
    def unbiased_polarization(self) -> np.ndarray:
        """(b/eta) u - b P_R + P_B: the stage force, i.e. b times the polarization (Fig. 5.4)."""
        s = self.stage
        return (
            self.inputs[0] * s.input_gain / s.inverse_susceptibility
            - (s.input_gain * s.remanence_polarization)
            + self.hysteresis_force
        )

    def lyapunov(self) -> np.ndarray:
        """L = (z1^2 + z2^2)/2 + |xi - xi_hat|^2 / (2 gamma) (5.8, finite-dimensional form)."""
        z = self.tracking_error
        return 0.5 * (z**2).sum(axis=0) + 0.5 / self.controller.adaptation_gain * (self.weight_errors**2).sum(
            axis=0
        )

    def lyapunov_rate_bound(self) -> np.ndarray:
        """The analytic L' of (5.9)/(5.14): -c1 z1^2 - c2 z2^2 [- (G/gamma) e^2], shape (n,)."""
        c = self.controller
        z = self.tracking_error
        rate = -c.tracking_gains[0] * z[0] ** 2 - c.tracking_gains[1] * z[1] ** 2
        if c.adaptation == "composite":
            rate = rate - c.prediction_gain / c.adaptation_gain * self.prediction_errors**2
        return rate

    def time_to_fraction(self, fraction: float = 0.5) -> float:
        """First time [s] the weight-error norm falls to ``fraction`` of its initial value (nan if never)."""
        e = self.weight_error_norm
        hit = np.nonzero(e <= fraction * e[0])[0]
        return float(self.timepts[hit[0]]) if hit.size else float("nan")


def regressor_gram(resp: AdaptiveResponse, signal: str = "regressors", start: float = 0.0) -> np.ndarray:
    """Excitation Gram matrix int_{start}^{T} s s^T dt of the regressors W (or the filtered V).

    Its small eigenvalues are the weight directions the run carries no information about:
    the non-composite update moves xi only along W, the composite one also along V.
    """
    check_choice("signal", signal, ("regressors", "filtered"))
    t = resp.timepts
    s = resp.regressors
    if signal == "filtered":
        lam = resp.controller.filter_pole
        h = t[1] - t[0]
        decay = np.exp(-lam * h)
        v = np.zeros_like(s)
        for n in range(1, s.shape[1]):
            v[:, n] = decay * v[:, n - 1] + (1 - decay) / lam * s[:, n - 1]
        s = v
    sel = t >= start
    dt = np.gradient(t)[sel]
    ss = s[:, sel]
    return (ss * dt) @ ss.T


# ------------------------------------------------------------------------- running a loop
def simulate_adaptive(
    controller: AdaptiveController,
    stage: NanopositioningStage,
    model,
    basis: MixtureBasis,
    true_weights,
    initial_weights,
    timepts,
    reference=None,
    *,
    initial_state="depoled",
    integrator: str = "zoh",
    plant: LinearActuator | None = None,
) -> AdaptiveResponse:
    """Run the adaptive closed loop (5.2), (5.4)-(5.7) or (5.13) on uniform ``timepts``.

    Parameters
    ----------
    controller : AdaptiveController
    stage : AdaptiveStage
    model : Ferroelectric180
        The HEM (method 'slow_input' with athermal rates, or 'implicit_euler'); its grid and
        densities define the quadrature of the basis (see :func:`basis_weights`).
    basis : MixtureBasis
    true_weights, initial_weights : array_like (n_basis,)
        xi of the plant and the estimate at t = 0.
    timepts : array_like (n,)
        Uniform times [s] from 0 (the seed: 12,000 points on [0, 192 pi]).
    reference : SineReference or array (3, n), optional
        y_d and two derivatives; default the seed's 0.05 sin(0.1 t).
    initial_state : str or array
        HEM state at t = 0 (``model.initial_state``); the stage starts at rest.
    integrator : {'zoh', 'euler'}
        'zoh' (default): exact zero-order hold of the stage and the filters (exact for the
        slow-input rule, where P_B is constant while u is held) and a linearly implicit step
        of the composite term; 'euler': the seed's explicit Euler for the same sampled loop
        (its composite step is stable only while h G |V|^2 < 2; |V|^2 reaches ~700 here, so
        h G |V|^2 ~ 1.8 at the seed's step).
    plant : LinearActuator, optional
        The plant the loop runs on, dx/dt = F x + G w driven by the force
        w = (b/eta) u - b P_R + P_B with displacement output y1 = c x (relative degree >= 2,
        velocity y2 = c F x), e.g. a distributed actuator's reduced form. Default: ``stage``.
        The controller keeps ``stage`` as its design model either way (its a1, a2 in (5.5)
        and in the filter of K); the plant starts at rest.

    Returns
    -------
    AdaptiveResponse

    Raises
    ------
    ParameterError
        If ``controller`` is not an AdaptiveController, ``stage`` not a NanopositioningStage,
        ``timepts`` not uniform, or the reference not of shape (3, n_times).

    Notes
    -----
    The seed's (5.10)-(5.11) filter y2' = k + w xi with H = 1/(s + lambda) and write
    y = K + V xi with "K, V the filtered k, w". Since H[y2'] = y2 - lambda H[y2] (zero
    initial conditions), the identity holds with K = H[k + lambda y2], which is what is
    integrated here; with K = H[k] the prediction error would not vanish at xi_hat = xi.
    The control u_n is computed from the sampled state at t_n and held; the HEM state
    is updated at u_n, then the stage (and K, V) advance over the step, then xi (explicit
    Euler).
    """
    t, h = _check_loop(controller, stage, integrator, timepts)
    nb = basis.n_basis
    xi_true = _check_weights("true_weights", true_weights, nb)
    xi0 = _check_weights("initial_weights", initial_weights, nb)
    ref = _reference_array(reference, t)
    pl = _plant_arrays(model, basis, initial_state)
    c = controller
    loop_t = _loop_tuple(c, stage, plant, h, integrator, nb)
    ns = loop_t[15].shape[0]  # (n + 1) states: the plant's and K
    n = t.size
    out_s, out_xi, out_w = np.empty((ns + 2, n)), np.empty((nb, n)), np.empty((nb, n))
    out_u, out_e, out_pb, out_pbhat, out_res, out_eval = (np.empty(n) for _ in range(6))
    reference_t = tuple(np.ascontiguousarray(ref[i]) for i in range(3))
    plant_t, solve_t, work = _kernel_tuples(pl, c, basis, ns)
    outputs = (out_s, out_u, out_xi, out_w, out_e, out_pb, out_pbhat, out_res, out_eval)
    _k.run_adaptive(reference_t, loop_t, plant_t, solve_t, (xi_true, xi0.copy()), work, outputs)
    message = _divergence(t, ref, out_s, out_xi, plant)
    return _response(message, t, ref, outputs, (xi_true, c, stage, plant), pl)


def _response(message, t, ref, outputs, setup, pl) -> AdaptiveResponse:
    """The :class:`AdaptiveResponse` of one :func:`simulate_adaptive` run from its output arrays."""
    out_s, out_u, out_xi, out_w, out_e, out_pb, out_pbhat, out_res, out_eval = outputs
    xi_true, c, stage, plant = setup
    return AdaptiveResponse(
        success=not message,
        message=message,
        timepts=t,
        inputs=out_u[None, :],
        outputs=out_s[:2].copy(),
        states=out_s[2:-1].copy(),
        reference=ref,
        weights=out_xi,
        true_weights=xi_true,
        regressors=out_w,
        prediction_errors=out_e,
        filtered_known=out_s[-1].copy(),
        hysteresis_force=out_pb,
        estimated_force=out_pbhat,
        residuals=out_res,
        evaluations=out_eval.astype(np.int64),
        controller=c,
        stage=stage,
        final_state=pl.x.reshape(pl.shape),
        plant=stage if plant is None else plant,
    )


def _check_loop(controller, stage, integrator, timepts):
    """Validated (timepts, step) of :func:`simulate_adaptive` (uniform times)."""
    if not isinstance(controller, AdaptiveController):
        raise ParameterError(f"controller must be an AdaptiveController, got {type(controller).__name__}")
    if not isinstance(stage, NanopositioningStage):
        raise ParameterError(
            f"stage must be a NanopositioningStage (hemkit.plants), got {type(stage).__name__}"
        )
    check_choice("integrator", integrator, _INTEGRATORS)
    t = check_timepts(timepts)
    h = float(t[1] - t[0])
    if np.abs(np.diff(t) - h).max() > 1e-9 * max(h, abs(t[-1])):
        raise ParameterError("timepts must be uniformly spaced (the loop uses one exact ZOH step)")
    return t, h


def _kernel_tuples(pl, c: AdaptiveController, basis: MixtureBasis, ns: int):
    """The kernel's ``plant``, ``solve`` and ``work`` tuples (``ns`` = plant states + 1)."""
    nb = basis.n_basis
    plant_t = (pl.x, pl.ei, pl.fc, pl.bi, pl.bc, pl.rule, pl.law.code, pl.law.params, pl.g_lo, pl.inv_h,
               pl.tables)  # fmt: skip
    solve_t = (_SOLVER_CODES[c.solver], c.xtol, c.max_eval, c.newton_tol, c.newton_fd, c.newton_iter)
    work = (np.zeros(ns), np.zeros(nb), np.empty(max(pl.ei.size, basis.n_alpha) * pl.fc.size),
            np.empty((basis.n_alpha, pl.fc.size)), np.empty(max(basis.n_alpha, basis.n_beta)), np.empty(nb),
            np.empty(2), np.empty(ns))  # fmt: skip
    return plant_t, solve_t, work


def _reference_array(reference, t) -> np.ndarray:
    """(y_d, y_d', y_d'') at ``t``, shape (3, n): a SineReference (default the seed's) or an array."""
    if reference is None:
        reference = SineReference()
    ref = (
        reference.evaluate(t)
        if isinstance(reference, SineReference)
        else as_finite_array("reference", reference)
    )
    if ref.shape != (3, t.size):
        raise ParameterError(f"reference must have shape (3, {t.size}) (y_d, y_d', y_d''), got {ref.shape}")
    return ref


def _loop_tuple(c: AdaptiveController, stage, plant, h, integrator, nb) -> tuple:
    """The kernel's ``loop`` tuple: the law's constants and the plant's step with the filter K."""
    lam = c.filter_pole
    # the plant (default: the stage itself) with the design stage's prediction filter state K
    _, _, c_out = stage.loop_system(lam, plant)
    if integrator == "zoh":
        ad, bd = stage.discretize(h, "zoh", filter_pole=lam, plant=plant)
        f_decay = float(np.exp(-lam * h))
        f_gain = float(-np.expm1(-lam * h) / lam)
    else:
        ad, bd = stage.discretize(h, "explicit_euler", filter_pole=lam, plant=plant)
        f_decay, f_gain = 1.0 - h * lam, h
    lo, hi = (float(v) for v in c.weight_bounds)
    composite = c.adaptation == "composite"
    return (h, stage.a1, stage.a2, stage.b, stage.eta, stage.remanence_polarization,
            c.tracking_gains[0], c.tracking_gains[1], c.adaptation_gain,
            c.prediction_gain if composite else 0.0, composite, integrator == "zoh", c.projection,
            np.full(nb, lo), np.full(nb, hi), np.ascontiguousarray(ad), np.ascontiguousarray(bd),
            np.ascontiguousarray(c_out), f_decay, f_gain)  # fmt: skip


def _divergence(t, ref, out_s, out_xi, plant) -> str:
    """The divergence message ('' if none), warned as a HemkitWarning with a hint."""
    finite = np.isfinite(out_s).all(axis=0) & np.isfinite(out_xi).all(axis=0)
    # finite but unbounded (e.g. spillover on a non-collocated plant): an error 1e3 times the
    # reference's peak is no tracking at all
    bound = 1e3 * max(float(np.abs(ref[0]).max()), np.finfo(float).tiny)
    runaway = finite & ~(np.abs(out_s[0] - ref[0]) <= bound)
    message, hint = "", "; reduce the step or use integrator='zoh'"
    if not finite.all():
        message = f"the closed loop diverged (non-finite state from t = {t[np.argmin(finite)]:.6g} s)"
    elif runaway.any():
        message = (f"the closed loop diverged (|y1 - y_d| > 1e3 x the reference's peak from "
                   f"t = {t[np.argmax(runaway)]:.6g} s)")  # fmt: skip
        hint = "" if plant is None else "; with a non-collocated output, measure the design model's mode"
    if message:
        import warnings

        from ..exceptions import HemkitWarning

        warnings.warn(message + hint, HemkitWarning, stacklevel=3)
    return message


def warmup_adaptive() -> None:
    """Compile the adaptive-loop kernels (every plant rule, both solvers) on a tiny problem."""
    import dataclasses

    # a tiny stand-alone set-up (not the seed's, which lives in reproduce/): a loop module
    # imports plants, models and controllers only
    stage = NanopositioningStage(-5.4, -1.2)
    basis = MixtureBasis(1.222e5, 0.4789, 7.581e5)
    xi = basis.weights(np.array([0.1, 0.1, 1.0]), np.array([0.1, 0.1, 1.0]))
    laws = {"noncomposite": AdaptiveController.noncomposite(0.1),
            "composite": AdaptiveController.composite(0.05, 0.05, 0.1)}  # fmt: skip
    ref = SineReference((0.05,), (0.1,))
    s = {"stage": stage, "basis": basis, "true_weights": xi, "initial_weights": 1.5 * xi,
         "timepts": np.linspace(0.0, 1.0, 5), "reference": ref, **laws}  # fmt: skip
    for method in ("slow_input_threshold", "slow_input", "implicit_euler"):
        model = build_adaptive_model(stage, basis, grid=GridParams(4, 4), method=method)
        for law in ("noncomposite", "composite"):
            for solver in IMPLICIT_SOLVERS:
                c = dataclasses.replace(s[law], solver=solver)
                simulate_adaptive(
                    c,
                    s["stage"],
                    model,
                    s["basis"],
                    s["true_weights"],
                    s["initial_weights"],
                    s["timepts"],
                    s["reference"],
                )
