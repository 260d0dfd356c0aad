"""Contract checks any hemkit model must pass (as scikit-learn's ``check_estimator``).

:func:`check_model` runs every check of :data:`CHECKS` on a model instance and raises an
``AssertionError`` naming the first check that fails; the project's own contract tests
(tests/test_contract.py) run it on every shipped model. The checks use only the contract
(``hemkit.models.contract``): names and units, ``initial_state``, ``step``, ``simulate``,
``step_outputs``, ``affine_output``, ``output_coefficients``, ``weights``, ``integrals``,
``replace``, ``linear_parameters`` and the registry entry of the model's ``kind``.

Examples
--------
>>> import numpy as np
>>> import hemkit as hk
>>> from hemkit.testing import check_model
>>> m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8), dt=1e-3)
>>> report = check_model(m, inputs=[3e5, -4e5, 1.2e6, 0.0, 8e5, -1e6])
>>> report["step_outputs_read_only"]
'passed'
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from .exceptions import ParameterError

__all__ = ["CHECKS", "ModelCheckContext", "check_model"]

#: agreement of two evaluations by the same kernel (step vs simulate), relative to max(1, |y|)
SAME_KERNEL = 1e-14
#: agreement of algebraically equal forms (affine output, sums of integrals)
ALGEBRAIC = 1e-12
#: a linear parameter's column against two simulations
LINEAR = 1e-9


class Skip(Exception):  # noqa: N818 - a control-flow signal, not an error
    """Raised by a check that does not apply to the model (the reason is the message)."""


@dataclasses.dataclass
class ModelCheckContext:
    """What the checks share: the model, its probe inputs and time step.

    Attributes
    ----------
    model : contract model
    inputs : ndarray, shape (n_inputs, n)
        Probe inputs (each column one sample of every input).
    dt : float
        Step [s] of the probe series (``model.dt`` if set).
    initial_state : str, array or None
        Passed to ``initial_state``.
    change : dict
        ``{name: value}`` for the ``replace`` checks.
    """

    model: object
    inputs: np.ndarray
    dt: float
    initial_state: object = None
    change: dict | None = None

    @property
    def n_inputs(self) -> int:
        """Number of model inputs."""
        return len(self.model.input_names)

    def column(self, k: int):
        """Sample k in the form ``step`` takes (a float for one input)."""
        return float(self.inputs[0, k]) if self.n_inputs == 1 else self.inputs[:, k].copy()

    def series(self, a: int = 0, b: int | None = None):
        """Samples a..b in the form ``simulate`` takes."""
        u = self.inputs[:, a:b]
        return u[0] if self.n_inputs == 1 else u

    def timepts(self, n: int) -> np.ndarray:
        """The first n sample times, uniform with step ``dt``."""
        return self.dt * np.arange(n)

    def state(self):
        """A fresh initial state."""
        m = self.model
        return m.initial_state() if self.initial_state is None else m.initial_state(self.initial_state)

    def state_after(self, k: int):
        """The state after the first k samples (by ``simulate``)."""
        if k <= 1:
            return self.state()
        return self.model.simulate(self.timepts(k), self.series(0, k), initial_state=self.state()).final_state


def _close(a, b, rel: float, what: str) -> None:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise AssertionError(f"{what}: shapes {a.shape} and {b.shape} differ")
    scale = max(1.0, float(np.max(np.abs(b), initial=0.0)))
    err = float(np.max(np.abs(a - b), initial=0.0))
    if not err <= rel * scale:
        raise AssertionError(f"{what}: max |difference| {err:.3g} exceeds {rel:g} x {scale:.3g}")


def _state_arrays(state) -> list:
    """Every array and number of a state object (for read-only checks)."""
    if dataclasses.is_dataclass(state):
        vals = [getattr(state, f.name) for f in dataclasses.fields(state)]
    else:
        vals = list(vars(state).values())
    return [np.array(v, copy=True) if isinstance(v, np.ndarray) else v for v in vals]


def _same_state(a: list, b: list) -> bool:
    for x, y in zip(a, b, strict=True):
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            if not (
                isinstance(x, np.ndarray)
                and isinstance(y, np.ndarray)
                and np.array_equal(x, y, equal_nan=True)
            ):
                return False
        elif not (
            x == y or (isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y))
        ):
            return False
    return True


def _require_step(ctx: ModelCheckContext) -> None:
    """Skip a step-based check if the model cannot step (e.g. no fixed dt)."""
    try:
        ctx.model.step(ctx.column(0), ctx.state())
    except ParameterError as exc:
        raise Skip(f"step() is unavailable: {exc}") from None


# ---------------------------------------------------------------------------- checks
def check_names_and_units(ctx: ModelCheckContext) -> None:
    """Names and units are tuples of str of matching lengths; the control input is an input."""
    m = ctx.model
    for names, units in (("input_names", "input_units"), ("output_names", "output_units")):
        n, u = getattr(m, names), getattr(m, units)
        assert isinstance(n, tuple) and all(isinstance(v, str) and v for v in n), (
            f"{names} must be a tuple of str"
        )
        assert isinstance(u, tuple) and all(isinstance(v, str) for v in u), f"{units} must be a tuple of str"
        assert len(n) == len(u), f"{names} and {units} differ in length"
        assert len(set(n)) == len(n), f"{names} has duplicates"
    assert m.output_names, "a model has at least one output"
    assert isinstance(m.integral_names, tuple), "integral_names must be a tuple of str"
    assert m.control_input in m.input_names, f"control_input {m.control_input!r} is not in input_names"
    assert isinstance(m.n_components, int) and m.n_components >= 1, "n_components must be an int >= 1"
    for hook in ("affine_output", "step_outputs", "integrals", "replace", "step", "simulate", "initial_state",
                 "output_coefficients", "linear_parameters", "control_range", "initial_state_names",
                 "describe"):  # fmt: skip
        assert callable(getattr(m, hook, None)), f"the contract hook {hook}() is missing"
    assert isinstance(m.describe(), str) and m.describe(), "describe() must return a non-empty str"
    names = m.initial_state_names()
    assert isinstance(names, tuple) and all(isinstance(v, str) for v in names), "initial_state_names()"
    for name in names:
        m.initial_state(name)  # every listed name is accepted


def check_registry(ctx: ModelCheckContext) -> None:
    """A model with a ``kind`` is the registered class of that kind, with its preset section types."""
    from .models.registry import model_class

    m = ctx.model
    if not m.kind:
        raise Skip("the model has no kind (not registered)")
    cls = model_class(m.kind)
    assert isinstance(m, cls), f"kind {m.kind!r} is registered to {cls.__name__}, not {type(m).__name__}"
    material = getattr(m, "material", None)
    if material is not None and cls.material_type is not None:
        assert isinstance(material, cls.material_type), "model.material is not of the class's material_type"
    densities = getattr(m, "densities", None)
    if densities is not None and cls.densities_type is not None:
        assert isinstance(densities, cls.densities_type), (
            "model.densities is not of the class's densities_type"
        )


def check_simulate_shapes(ctx: ModelCheckContext) -> None:
    """The response has named outputs (n_outputs, n) and integrals (n_integrals, n), finite."""
    m = ctx.model
    n = ctx.inputs.shape[1]
    resp = m.simulate(ctx.timepts(n), ctx.series(), initial_state=ctx.state())
    assert resp.outputs.shape == (len(m.output_names), n), f"outputs have shape {resp.outputs.shape}"
    assert resp.integrals.shape == (len(m.integral_names), n), f"integrals have shape {resp.integrals.shape}"
    assert tuple(resp.output_names) == m.output_names, "response output_names differ from the model's"
    assert np.isfinite(resp.outputs).all(), "simulate returned non-finite outputs"
    assert np.ptp(resp.outputs, axis=1).max() > 0, "the probe inputs leave every output constant"


def check_simulate_leaves_initial_state(ctx: ModelCheckContext) -> None:
    """A state object passed as ``initial_state`` is copied, never modified."""
    m = ctx.model
    s = ctx.state_after(2)
    before = _state_arrays(s)
    n = ctx.inputs.shape[1]
    m.simulate(ctx.timepts(n), ctx.series(), initial_state=s)
    assert _same_state(before, _state_arrays(s)), "simulate() modified the initial_state passed to it"


def check_continuation(ctx: ModelCheckContext) -> None:
    """Running in two parts (the second from the first's final_state) equals one run."""
    m = ctx.model
    n = ctx.inputs.shape[1]
    k = n // 2
    t = ctx.timepts(n)
    full = m.simulate(t, ctx.series(), initial_state=ctx.state())
    first = m.simulate(t[:k], ctx.series(0, k), initial_state=ctx.state())
    second = m.simulate(t[k - 1 :], ctx.series(k - 1), initial_state=first.final_state)
    _close(second.outputs, full.outputs[:, k - 1 :], SAME_KERNEL, "continued run vs one run")


def check_step_equals_simulate(ctx: ModelCheckContext) -> None:
    """Stepping sample by sample gives the simulate outputs to 1e-14 (one kernel, two paths).

    The steps start from the state after the first two samples (the ``final_state`` of a
    two-sample run), so the check holds whether a model's ``simulate`` applies its first
    sample to the state (rate-independent classical models) or only outputs it (HEM).
    """
    m = ctx.model
    _require_step(ctx)
    n = ctx.inputs.shape[1]
    t = ctx.timepts(n)
    resp = m.simulate(t, ctx.series(), initial_state=ctx.state())
    s = m.simulate(t[:2], ctx.series(0, 2), initial_state=ctx.state()).final_state
    got = np.empty((len(m.output_names), n - 2))
    for k in range(2, n):
        y, s = m.step(ctx.column(k), s)
        got[:, k - 2] = np.atleast_1d(y)
    _close(got, resp.outputs[:, 2:], SAME_KERNEL, "step() outputs vs simulate() outputs")


def check_step_outputs_read_only(ctx: ModelCheckContext) -> None:
    """step_outputs evaluates every candidate from the same state, equals step(), stores nothing."""
    m = ctx.model
    _require_step(ctx)
    s = ctx.state_after(3)
    before = _state_arrays(s)
    cand = ctx.inputs[:, ::-1]
    got = m.step_outputs(cand[0] if ctx.n_inputs == 1 else cand, s)
    assert got.shape == (len(m.output_names), cand.shape[1]), f"step_outputs returned shape {got.shape}"
    assert _same_state(before, _state_arrays(s)), "step_outputs() modified the state"
    for i in range(cand.shape[1]):
        y, _ = m.step(float(cand[0, i]) if ctx.n_inputs == 1 else cand[:, i].copy(), s)
        _close(got[:, i], np.atleast_1d(y), SAME_KERNEL, f"step_outputs column {i} vs step()")
    assert _same_state(before, _state_arrays(s)), "step() modified the state passed to it"


def check_affine_output(ctx: ModelCheckContext) -> None:
    """At the state a step produced, outputs = A + B u in the controlled input."""
    m = ctx.model
    _require_step(ctx)
    control = np.abs(ctx.inputs[m.input_names.index(m.control_input)])
    k = 2 + int(np.argmax(control[2:]))  # B u must matter: the largest controlled input
    s = ctx.state_after(k)
    u = ctx.column(k)
    y, s1 = m.step(u, s)
    a, b = m.affine_output(s1, np.atleast_1d(u))
    n_out = len(m.output_names)
    assert np.shape(a) == np.shape(b) == (n_out,), "affine_output must return two arrays (n_outputs,)"
    uc = u if ctx.n_inputs == 1 else u[m.input_names.index(m.control_input)]
    _close(a + b * uc, np.atleast_1d(y), ALGEBRAIC, "A + B u vs the step output")


def check_output_coefficients(ctx: ModelCheckContext) -> None:
    """output_coefficients has the shape (n_outputs, 1 + n_integrals) twice."""
    m = ctx.model
    k, mm = m.output_coefficients(ctx.inputs[:, 0])
    shape = (len(m.output_names), 1 + len(m.integral_names))
    assert np.shape(k) == shape and np.shape(mm) == shape, f"(K, M) must have shape {shape}"


def check_integrals(ctx: ModelCheckContext) -> None:
    """integrals(state) equals the simulated integrals and is linear in the weights."""
    m = ctx.model
    n = ctx.inputs.shape[1]
    resp = m.simulate(ctx.timepts(n), ctx.series(), initial_state=ctx.state())
    own = m.integrals(resp.final_state)
    assert own.shape == (len(m.integral_names),), f"integrals(state) has shape {own.shape}"
    _close(own, resp.integrals[:, -1], ALGEBRAIC, "integrals(final_state) vs the simulated integrals")
    w = np.asarray(m.weights)
    _close(
        m.integrals(resp.final_state, weights=w), own, SAME_KERNEL, "integrals with the model's own weights"
    )
    split = np.random.default_rng(20261218).uniform(0.0, 1.0, w.shape)
    basis = np.stack([w * split, w * (1.0 - split), 2.0 * w])
    got = m.integrals(resp.final_state, weights=basis)
    assert got.shape == (len(m.integral_names), 3), f"per-basis integrals have shape {got.shape}"
    _close(got[:, 0] + got[:, 1], own, ALGEBRAIC, "per-basis integrals of a split of the weights")
    _close(got[:, 2], 2.0 * own, ALGEBRAIC, "per-basis integrals of twice the weights")
    try:
        m.integrals(resp.final_state, weights=np.ones((2, 3, 5, 7)))
    except ParameterError:
        pass
    else:
        raise AssertionError("integrals() accepted weights of a wrong shape")


def _change(ctx: ModelCheckContext) -> dict:
    if ctx.change:
        return dict(ctx.change)
    dens = getattr(ctx.model, "densities", None)
    if dens is None or not dataclasses.is_dataclass(dens):
        raise Skip("no densities to change: pass change={name: value}")
    for f in dataclasses.fields(dens):
        v = getattr(dens, f.name)
        if isinstance(v, float) and not isinstance(v, bool) and v > 0 and "std" in f.name:
            return {f.name: 1.15 * v}
    raise Skip("no positive density standard deviation to change: pass change={name: value}")


def check_replace(ctx: ModelCheckContext) -> None:
    """replace() changes the outputs and round-trips exactly; unknown names are ParameterErrors."""
    m = ctx.model
    change = _change(ctx)
    n = ctx.inputs.shape[1]
    t = ctx.timepts(n)

    def run(model):
        return model.simulate(t, ctx.series(), initial_state=ctx.state()).outputs

    old = {}
    for name in change:
        for section in ("material", "densities"):
            obj = getattr(m, section, None)
            if dataclasses.is_dataclass(obj) and name in {f.name for f in dataclasses.fields(obj)}:
                old[name] = getattr(obj, name)
        if name not in old and hasattr(m, name):  # a constructor argument kept as an attribute
            old[name] = getattr(m, name)
    assert set(old) == set(change), (
        f"replace() names {sorted(set(change) - set(old))} are not model parameters"
    )
    new = m.replace(**change)
    assert not np.array_equal(run(new), run(m)), f"replace({change}) left the outputs unchanged"
    np.testing.assert_array_equal(run(new.replace(**old)), run(m), err_msg="replace() does not round-trip")
    try:
        m.replace(no_such_parameter=1.0)
    except ParameterError as exc:
        assert "no_such_parameter" in str(exc), "the replace() error does not name the unknown parameter"
    else:
        raise AssertionError("replace() accepted an unknown parameter name")


def check_linear_parameters(ctx: ModelCheckContext) -> None:
    """Each linear parameter's column predicts the output change exactly; other outputs stay."""
    m = ctx.model
    params = type(m).linear_parameters(getattr(m, "rates", None) or None)
    if not params:
        raise Skip("the model declares no linear parameters")
    n = ctx.inputs.shape[1]
    t = ctx.timepts(n)
    base = m.simulate(t, ctx.series(), initial_state=ctx.state())
    control = ctx.inputs[m.input_names.index(m.control_input)]
    for lp in params:
        value = getattr(m.material, lp.name)
        new_value = 1.3 * value if value else 0.1
        resp = m.replace(**{lp.name: new_value}).simulate(t, ctx.series(), initial_state=ctx.state())
        row = m.output_names.index(lp.output)
        dc = lp.coefficient(new_value) - lp.coefficient(value)
        col = lp.column(control, base.integrals)
        _close(resp.outputs[row] - base.outputs[row], dc * col, LINEAR, f"linear parameter {lp.name}")
        for j, other in enumerate(m.output_names):
            if other != lp.output:
                _close(resp.outputs[j], base.outputs[j], SAME_KERNEL, f"{other} does not depend on {lp.name}")


#: name -> check, in the order :func:`check_model` runs them
CHECKS: dict[str, Callable[[ModelCheckContext], None]] = {
    "names_and_units": check_names_and_units,
    "registry": check_registry,
    "simulate_shapes": check_simulate_shapes,
    "simulate_leaves_initial_state": check_simulate_leaves_initial_state,
    "continuation": check_continuation,
    "step_equals_simulate": check_step_equals_simulate,
    "step_outputs_read_only": check_step_outputs_read_only,
    "affine_output": check_affine_output,
    "output_coefficients": check_output_coefficients,
    "integrals": check_integrals,
    "replace": check_replace,
    "linear_parameters": check_linear_parameters,
}


def _probe_inputs(model, inputs) -> np.ndarray:
    k = len(model.input_names)
    if inputs is None:
        rng = getattr(model, "input_range", None)
        table = getattr(model, "table", None)
        if rng is None and table is not None and hasattr(table, "inputs"):
            rng = (table.inputs.minimum, table.inputs.maximum)
        if k != 1 or rng is None or not all(math.isfinite(v) for v in rng):
            raise ParameterError("check_model needs probe inputs for this model: pass inputs=...")
        lo, hi = rng
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        inputs = mid + half * np.array([0.3, -0.4, 0.9, 0.1, -0.8, 0.6, -0.2, 0.95])
    u = np.atleast_2d(np.asarray(inputs, dtype=float))
    if u.shape[0] != k:
        raise ParameterError(
            f"inputs must have shape (n,) or ({k}, n) ({', '.join(model.input_names)}), got {u.shape}"
        )
    if u.shape[1] < 6:
        raise ParameterError(f"check_model needs at least 6 probe samples, got {u.shape[1]}")
    if not np.isfinite(u).all():
        raise ParameterError("probe inputs must be finite")
    return np.ascontiguousarray(u)


def check_model(model, *, inputs=None, dt: float | None = None, initial_state=None,
                change: dict | None = None, checks=None) -> dict[str, str]:  # fmt: skip
    """Run the contract checks on ``model``; raise AssertionError on the first failure.

    Parameters
    ----------
    model : contract model
        An instance (with ``dt`` set, or the step-based checks are skipped).
    inputs : array_like, shape (n,) or (n_inputs, n), optional
        Probe inputs, n >= 6, that move every output (for a single-input model default: eight
        values spread over its ``input_range`` or its table's range).
    dt : float, optional
        Step [s] of the probe series; default ``model.dt`` (or 1 s).
    initial_state : optional
        Start of every run (default the model's first named state).
    change : dict, optional
        ``{name: value}`` used by the ``replace`` check (default: a density standard
        deviation scaled by 1.15).
    checks : iterable of str, optional
        Names from :data:`CHECKS` to run (default all).

    Returns
    -------
    dict
        Check name -> ``'passed'`` or ``'skipped: <reason>'``.

    Raises
    ------
    AssertionError
        ``"check <name> failed for <Model>: <what>"``.
    """
    step = dt if dt is not None else (model.dt if getattr(model, "dt", None) is not None else 1.0)
    ctx = ModelCheckContext(model, _probe_inputs(model, inputs), float(step), initial_state, change)
    names = list(CHECKS) if checks is None else list(checks)
    unknown = [n for n in names if n not in CHECKS]
    if unknown:
        raise ParameterError(f"unknown check(s) {unknown}; valid names: {', '.join(CHECKS)}")
    report = {}
    for name in names:
        try:
            CHECKS[name](ctx)
        except Skip as why:
            report[name] = f"skipped: {why}"
        except AssertionError as exc:
            raise AssertionError(f"check {name} failed for {type(model).__name__}: {exc}") from None
        else:
            report[name] = "passed"
    return report
