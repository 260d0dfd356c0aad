"""TOML specs of the optimal tracking problem (``hemkit optimize``): :func:`problem_from_spec`.

Split from :mod:`hemkit.controllers.optimal` (which re-exports the name) to keep that module
under the house's 600 lines; the spec format is documented in docs/optimal-control.md.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .._validate import check_choice, check_positive
from ..exceptions import ParameterError
from ..params import load_preset
from ..plants.rod_strain import RodStrainPlant
from .optimal import ControlParameterization, TrackingProblem

__all__ = ["problem_from_spec"]

_SPEC_SECTIONS = (
    "model", "preset", "grid", "control", "reference", "cost", "uncertain", "collocation", "solver",
)  # fmt: skip


def _section(spec, name, keys):
    sec = spec.get(name, {})
    if not isinstance(sec, dict):
        raise ParameterError(f"[{name}] must be a table, got {sec!r}")
    unknown = sorted(set(sec) - set(keys))
    if unknown:
        raise ParameterError(f"[{name}]: unknown key(s) {unknown}; valid: {', '.join(keys)}")
    return sec


def problem_from_spec(spec: dict, *, executor=None) -> tuple[TrackingProblem, dict]:
    """A :class:`TrackingProblem` and solver options from a TOML-like dict.

    Sections (all optional except [control].horizon)::

        model = "pzt_90deg_smith2005"   (``preset`` is accepted as its old name)
        [grid]        n_coercive, n_interaction
        [control]     horizon [s], n_pieces, dt [s], basis, field_bounds [V/m], rate_bound [V/m/s]
        [reference]   kind = "field_sinusoid" (nominal rod strain for the field
                      offset + amplitude sin(2 pi frequency t), V/m) or "strain_sinusoid" (strain
                      directly); offset, amplitude, frequency [Hz]
        [cost]        objective ("avg"/"var"/"std"), c1, c2, tracking_weight, final_weight, effort_weight
        [uncertain]   name = {normal = [mean, std]} or {uniform = [lower, upper]}
        [collocation] order, sparse_level, nested
        [solver]      method, maxiter, ftol, gtol

    Returns
    -------
    problem : TrackingProblem
    options : dict
        Keyword arguments of :func:`solve_tracking`.

    Raises
    ------
    ParameterError
        If the spec has unknown sections or keys, a section that is not a table, the model named
        twice, no horizon, or a malformed [uncertain], field_bounds or [reference] entry.
    """
    unknown = sorted(set(spec) - set(_SPEC_SECTIONS))
    if unknown:
        raise ParameterError(f"spec: unknown section(s) {unknown}; valid: {', '.join(_SPEC_SECTIONS)}")
    g = _section(spec, "grid", ("n_coercive", "n_interaction"))
    if "model" in spec and "preset" in spec:  # one name per concept: `model`, `preset` its alias
        raise ParameterError("spec: give the model once (model = ...; preset is its old name)")
    preset = load_preset(spec.get("model", spec.get("preset", "pzt_90deg_smith2005")))
    grid = dataclasses.replace(preset.grid, **g) if g else None
    plant = RodStrainPlant.from_preset(preset, grid=grid)
    c = _section(spec, "control", ("horizon", "n_pieces", "dt", "basis", "field_bounds", "rate_bound"))
    if "horizon" not in c:
        raise ParameterError("[control]: 'horizon' (seconds) is required")
    ctrl = ControlParameterization(
        c["horizon"], c.get("n_pieces", 100), c.get("dt"), c.get("basis", "constant")
    )
    r = _section(spec, "reference", ("kind", "offset", "amplitude", "frequency"))
    kind = r.get("kind", "field_sinusoid")
    check_choice("reference kind", kind, ("field_sinusoid", "strain_sinusoid"))
    freq = check_positive("reference frequency", r.get("frequency", 1.0))
    t = ctrl.timepts
    if kind == "field_sinusoid":
        wave = r.get("offset", 0.5e6) + r.get("amplitude", 0.25e6) * np.sin(2 * np.pi * freq * t)
        reference = plant.simulate(ctrl.dt, wave)["strain"]
    else:
        if "offset" not in r or "amplitude" not in r:
            raise ParameterError("[reference]: a strain_sinusoid needs 'offset' and 'amplitude' (strain, -)")
        reference = r["offset"] + r["amplitude"] * np.sin(2 * np.pi * freq * t)
    cost = _section(
        spec, "cost", ("objective", "c1", "c2", "tracking_weight", "final_weight", "effort_weight")
    )
    col = _section(spec, "collocation", ("order", "sparse_level", "nested"))
    unc = spec.get("uncertain", {})
    if not isinstance(unc, dict):
        raise ParameterError("[uncertain] must be a table of name = {normal = [mean, std]} entries")
    bounds = tuple(c.get("field_bounds", (preset.input.field_min, preset.input.field_max) if preset.input
                         else (-2e6, 2e6)))  # fmt: skip
    if len(bounds) != 2:
        raise ParameterError(f"[control]: field_bounds must be [lower, upper], got {bounds}")
    problem = TrackingProblem(plant, ctrl, reference, uncertain=dict(unc), field_bounds=bounds,
                              rate_bound=c.get("rate_bound"), executor=executor, **cost, **col)  # fmt: skip
    options = dict(_section(spec, "solver", ("method", "maxiter", "ftol", "gtol")))
    return problem, options
