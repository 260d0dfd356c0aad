"""The closed loop from a TOML specification (``hemkit control``; see docs/control.md)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from .._validate import as_finite_array, check_choice, check_finite, check_int, check_positive
from ..exceptions import HemkitWarning, ParameterError
from .response import ClosedLoopResponse
from .sliding_mode import build_sliding_mode_models, simulate_closed_loop

__all__ = ["DESIGNS", "LAWS", "PLANT_KINDS", "load_control_spec", "simulate_from_spec"]


# ---------------------------------------------------------------------------- TOML specification
_SPEC_KEYS = {
    "plant": {"model", "preset", "grid", "dt", "initial_state", "table", "kind", "n_elements", "n_modes",
              "active_length", "tip_mass", "density", "kelvin_voigt", "output"},  # fmt: skip
    "inverse": {"parameter_error", "log_mean_error"},
    "controller": {"law", "lam", "eta", "e_max", "phi", "alpha", "beta", "rate_bound", "anti_windup",
                   "design"},  # fmt: skip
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
#: plant kinds of a TOML spec ([plant] kind)
PLANT_KINDS = {
    "lumped": "the rod (4.3), dy/dt = a y + b eps_mat (the seed's plant)",
    "distributed": "the rod as a linear-FE continuum, modally reduced (docs/distributed-plant.md)",
}
#: [plant] keys of the distributed rod (DistributedRod fields, plus n_modes of its reduction)
_DISTRIBUTED_KEYS = ("n_elements", "n_modes", "active_length", "tip_mass", "density", "kelvin_voigt",
                     "output")  # fmt: skip
#: [controller] design models: the lumped rod's (a, b), or b scaled to the plant's DC gain
DESIGNS = ("lumped", "dc_matched")


def _actuator(plant_s: dict, preset):
    """The distributed rod's reduced model from [plant] (None for kind = 'lumped'), validated."""
    from ..plants.distributed import DistributedRod

    kind = plant_s.get("kind", "lumped")
    check_choice("[plant] kind", kind, PLANT_KINDS)
    given = [k for k in _DISTRIBUTED_KEYS if k in plant_s]
    if kind == "lumped":
        if given:
            raise ParameterError(f"[plant] {', '.join(given)} need kind = 'distributed'")
        return None
    opts = {k: plant_s[k] for k in given if k != "n_modes"}
    for k in ("n_elements",):
        if k in opts:
            opts[k] = check_int(f"[plant] {k}", opts[k])
    for k in ("active_length", "tip_mass", "density", "kelvin_voigt"):
        if k in opts:
            opts[k] = check_finite(f"[plant] {k}", opts[k])
    try:
        rod_d = DistributedRod.from_preset(preset, **opts)
        n_modes = check_int("n_modes", plant_s.get("n_modes", 4), maximum=rod_d.n_elements)
    except ParameterError as exc:
        raise ParameterError(f"[plant] kind = 'distributed': {exc}") from None
    return rod_d.reduce(n_modes)


def load_control_spec(path) -> dict:
    """Read and check a closed-loop TOML specification (see docs/control.md); unknown keys are errors.

    Raises
    ------
    ParameterError
        If the file is missing or not valid TOML, a section is not a table, or [plant] names the
        model twice.
    """
    import tomllib

    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"control spec {str(path)!r} not found")
    try:
        spec = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML ({exc})") from None
    from .._validate import reject_unknown

    reject_unknown(f"{path}", spec, _SPEC_KEYS)
    for sec, keys in _SPEC_KEYS.items():
        if sec in spec:
            if not isinstance(spec[sec], dict):
                raise ParameterError(f"{path}: [{sec}] must be a table")
            reject_unknown(f"{path} [{sec}]", spec[sec], keys)
    plant = spec.get("plant", {})
    if "model" in plant and "preset" in plant:  # one name per concept: `model`, `preset` its alias
        raise ParameterError(f"{path} [plant]: give the model once (model = ...; preset is its old name)")
    return spec


def _controller(ctrl_s: dict, rod):
    """The controller a [controller] section describes, on the design model ``rod``."""
    from ..controllers import BoundaryLayerController, SlidingModeController, SuperTwistingController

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
    return ctrl


def simulate_from_spec(spec: dict, reference=None) -> ClosedLoopResponse:
    """Run the closed loop a specification describes.

    Parameters
    ----------
    spec : dict
        As returned by :func:`load_control_spec`: sections ``[plant]``, ``[inverse]``,
        ``[controller]``, ``[loop]``, ``[reference]`` (all optional; defaults are the seed's
        sec. 4.4 case 1). ``[plant] kind = "distributed"`` (see :data:`PLANT_KINDS`) runs the
        modally reduced :class:`~hemkit.plants.DistributedRod` with the keys ``n_elements``,
        ``n_modes`` (default 4), ``active_length``, ``tip_mass``, ``density``, ``kelvin_voigt``,
        ``output``; the controller keeps the lumped design model unless ``[controller] design =
        "dc_matched"`` (b = -a G_dc, the plant's DC gain G_dc).
    reference : (timepts, y_d), optional
        Overrides ``[reference]`` (e.g. read from a CSV with columns t,y); the times must be
        uniform with the plant step.

    Raises
    ------
    ParameterError
        If the [reference] is malformed (kind 'csv' without a path, fewer than 2 samples) or
        the [controller] section is (the message names the key).
    """
    from ..params import GridParams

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
    preset = plant_s.get("model", plant_s.get("preset", "pzt_90deg_smith2005"))
    actuator = _actuator(plant_s, preset)  # before the tables are built: bad options fail fast
    design = ctrl_s.pop("design", "lumped")
    check_choice("[controller] design", design, DESIGNS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)  # small grids: stated in the docs
        plant, inv, rod = build_sliding_mode_models(
            preset,
            grid=grid, dt=dt, control_every=n_every,
            inverse_error=inv_s.get("parameter_error", 0.0),
            log_mean_error=bool(inv_s.get("log_mean_error", False)),
            table=plant_s.get("table", "naive"),
        )  # fmt: skip
    actuator = rod if actuator is None else actuator
    if design == "dc_matched":  # same time constant 1/|a|, b = -a G_dc so that -b/a is the plant's DC gain
        from ..plants.linear import RodActuator

        rod = RodActuator(rod.a, -rod.a * actuator.static_gain)
    ctrl = _controller(ctrl_s, rod)
    dyd = None
    if reference is not None:
        t, yd = (as_finite_array("reference times", reference[0], ndim=1),
                 as_finite_array("reference", reference[1], ndim=1))  # fmt: skip
    else:
        kind = ref_s.get("kind", "sine")
        check_choice("[reference] kind", kind, ("sine", "csv"))
        if kind == "csv":
            from ..io import read_signal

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
    return simulate_closed_loop(plant, actuator, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv,
                                control_every=n_every, initial_state=plant_s.get("initial_state", "poled"),
                                **loop_kw)  # fmt: skip
