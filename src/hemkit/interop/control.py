"""python-control adapter: a hemkit plant (hysteresis model + rod) as a ``NonlinearIOSystem``.

Requires the optional extra ``hemkit[control]`` (python-control >= 0.10), imported only when
:func:`to_control_system` is called.

The system is discrete-time with ``dt = model.dt``. Its state vector is
``[y, E_last, x+ (n_cells), x- (n_cells)]``: the rod output, the last applied field (the
strain's d E term needs it) and the 90-degree phase fractions flattened in the model's
(n_interaction, n_coercive) order. Input: the field E [V/m]. Outputs: ``y`` (rod strain) and
``material_strain`` (eps_mat). Convention: python-control's ``u[k]`` drives the step
t_k -> t_{k+1}, which is hemkit's ``inputs[k + 1]`` (hemkit applies the new input over the
step ending at a sample).

Limits: python-control calls ``outfcn`` (and may call ``updfcn``) more than once per step;
both functions here are pure (they build new arrays and never touch the model or a shared
state). Each update is one validated ``model.step`` plus python-control's per-step overhead,
at the Python interpreter's speed: for convenience and composition, not for speed; use
:func:`hemkit.loop.simulate_closed_loop` for long runs (``benchmarks/bench_control.py`` times a
Python-level loop against it).
"""

from __future__ import annotations

import numpy as np

from ..actuators import RodActuator
from ..exceptions import ParameterError

__all__ = ["initial_vector", "to_control_system"]


def initial_vector(model, actuator: RodActuator, initial_state="poled", initial_output: float = 0.0,
                   initial_field: float = 0.0) -> np.ndarray:  # fmt: skip
    """The adapter's state vector for a HEM initial state, y(0) and E before the first step."""
    f = model.initial_state(initial_state).fractions
    return np.concatenate([[float(initial_output), float(initial_field)], f.reshape(-1)])


def to_control_system(model, actuator: RodActuator, *, discretization: str = "implicit_euler",
                      name: str = "hem_rod"):  # fmt: skip
    """A discrete-time ``control.NonlinearIOSystem`` of the 90-degree model driving the rod.

    Parameters
    ----------
    model : Ferroelectric90
        With a fixed ``dt`` (table-driven or not).
    actuator : RodActuator
    discretization : {'implicit_euler', 'zoh'}
        Of the rod over one step (as :func:`hemkit.loop.simulate_closed_loop`).
    name : str

    Returns
    -------
    control.NonlinearIOSystem
        States ``n = 2 + 2 n_cells``, input ``E``, outputs ``y``, ``material_strain``.

    Raises
    ------
    ParameterError
        If ``actuator`` is not a RodActuator, the model has no fixed ``dt`` or is not a 90-degree
        strain model, or python-control is not installed.
    """
    try:
        import control
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ParameterError("to_control_system needs python-control: pip install 'hemkit[control]'") from exc
    if not isinstance(actuator, RodActuator):
        raise ParameterError(f"actuator must be a RodActuator, got {type(actuator).__name__}")
    if model.dt is None:
        raise ParameterError("the model needs a fixed dt (construct it with dt=...)")
    if "strain" not in model.output_names or model.n_components != 2:
        raise ParameterError(f"the adapter drives a 90-degree strain model, got {type(model).__name__}")
    phi, gam = actuator.discretize(model.dt, discretization)
    phi, gam = float(phi[0, 0]), float(gam[0])
    shape = model.state_shape
    n_cells = int(np.prod(model.grid.shape))
    i_strain = model.output_names.index("strain")

    def _state(x):
        return model.initial_state(np.asarray(x[2:], dtype=float).reshape(shape))

    def updfcn(t, x, u, params):
        e = float(np.atleast_1d(u)[0])
        y_out, new = model.step(e, _state(x))
        eps = float(y_out[i_strain])
        return np.concatenate([[phi * float(x[0]) + gam * eps, e], new.fractions.reshape(-1)])

    def outfcn(t, x, u, params):
        a_coef, b_coef = model.affine_output(_state(x))  # outputs = A + B E at this state
        return np.array([float(x[0]), float(a_coef[i_strain] + b_coef[i_strain] * float(x[1]))])

    states = ["y", "E_last"] + [f"x{c}_{i}" for c in ("p", "m") for i in range(n_cells)]
    return control.NonlinearIOSystem(updfcn, outfcn, inputs=["E"], outputs=["y", "material_strain"],
                                     states=states, dt=model.dt, name=name)  # fmt: skip
