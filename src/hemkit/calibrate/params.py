"""Fit-parameter specifications: names, bounds, transforms and order-one scaling.

The optimizer and the sampler work on scaled variables z of order one. A positive scale
(P_R, eta, tau, sigma_c, ...) uses the log transform z = ln(x / x_ref), so that parameters
spanning 1e-10 to 1e7 all move by O(1) per e-fold; a signed parameter (d, prestress, a
field shift) uses z = (x - x_ref) / s with s = |x_ref| (or the bound width / 4 if x_ref = 0).
Bounds are given in physical units and mapped to z.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, fields

import numpy as np

from .._validate import check_choice, check_finite
from ..exceptions import ParameterError
from ..params import Preset

__all__ = ["FitParameter", "apply_values", "model_parameter_names", "preset_to_toml", "preset_value"]

TRANSFORMS = ("log", "linear")

# mixture weight vectors enter the outputs linearly (solved exactly, see lsq.py)
WEIGHT_FIELDS = ("interaction_weights", "coercive_weights", "relative_weights")
_SIGNED = {"remanence_strain_180", "remanence_strain_90", "piezoelectric_constant", "prestress"}
_INDEXED = re.compile(r"^([a-z_0-9]+)\[(\d+)\]$")


def _sections(preset: Preset):
    return (("material", preset.material), ("densities", preset.densities))


def model_parameter_names(preset: Preset) -> list[str]:
    """Names of the preset's fittable material and density parameters.

    Scalars by field name; mixture scales by element (``'coercive_scales[1]'``); mixture
    weight vectors whole (``'coercive_weights'``, fitted linearly).

    Examples
    --------
    >>> import hemkit as hk
    >>> names = model_parameter_names(hk.load_preset("pzt_180deg_smith2005"))
    >>> names[:3]
    ['remanence_polarization', 'inverse_susceptibility', 'relaxation_time']
    """
    out = []
    for _, obj in _sections(preset):
        for f in fields(obj):
            v = getattr(obj, f.name)
            if v is None:
                continue
            if isinstance(v, tuple):
                if f.name in WEIGHT_FIELDS:
                    if len(v) > 1:
                        out.append(f.name)
                else:
                    out.extend(f"{f.name}[{k}]" for k in range(len(v)) if len(v) > 1)
            else:
                out.append(f.name)
    return out


def _locate(preset: Preset, name: str):
    m = _INDEXED.match(name)
    base, index = (m.group(1), int(m.group(2))) if m else (name, None)
    for section, obj in _sections(preset):
        if base in {f.name for f in fields(obj)}:
            return section, base, index
    valid = ", ".join(model_parameter_names(preset))
    raise ParameterError(f"the {preset.kind} model has no parameter {name!r}; valid names: {valid}")


def preset_value(preset: Preset, name: str):
    """The preset's current value of ``name`` (a float, or a tuple for weight vectors).

    Raises
    ------
    ParameterError
        If the preset does not set ``name`` (unused by its rates) or an element index is out of
        range.

    Examples
    --------
    >>> import hemkit as hk
    >>> preset_value(hk.load_preset("pzt_180deg_smith2005"), "coercive_log_std")
    0.3386563
    """
    section, base, index = _locate(preset, name)
    v = getattr(getattr(preset, section), base)
    if v is None:
        raise ParameterError(f"preset {preset.name!r} does not set {name!r} (it is unused by its rates)")
    if index is not None:
        if not isinstance(v, tuple) or index >= len(v):
            raise ParameterError(f"{name!r}: index out of range for {base} of length {len(np.atleast_1d(v))}")
        return float(v[index])
    return v


def apply_values(preset: Preset, values: dict) -> Preset:
    """A copy of ``preset`` with the named parameter values set (validated again)."""
    changes: dict[str, dict] = {"material": {}, "densities": {}}
    for name, value in values.items():
        section, base, index = _locate(preset, name)
        obj = getattr(preset, section)
        if index is None:
            changes[section][base] = tuple(value) if base in WEIGHT_FIELDS else float(value)
        else:
            cur = list(changes[section].get(base, getattr(obj, base)))
            cur[index] = float(value)
            changes[section][base] = tuple(cur)
    new = {s: dataclasses.replace(getattr(preset, s), **c) for s, c in changes.items() if c}
    return dataclasses.replace(preset, **new)


@dataclass(frozen=True)
class FitParameter:
    """One scalar fitted parameter with bounds, a transform and an order-one scale.

    Parameters
    ----------
    name : str
        Model parameter name (see :func:`model_parameter_names`) or a nuisance name.
    initial : float
        Start value [physical units].
    lower, upper : float
        Bounds [physical units]; ``lower < initial < upper`` (strictly inside, since a
        start on a bound stalls the trust-region solver).
    transform : {'log', 'linear'}
        ``'log'`` needs ``lower > 0``.
    scale : float, optional
        s of the linear transform; default ``|initial|``, or ``(upper - lower) / 4``.

    Raises
    ------
    ParameterError
        If ``lower >= upper``, the bounds exclude ``initial``, or a log transform has ``lower <=
        0``.

    Examples
    --------
    The log transform measures a parameter in e-folds from its start:

    >>> p = FitParameter("coercive_mean", 1e6, 1e5, 1e7)   # V/m
    >>> float(p.to_z(1e6)), float(p.from_z(p.to_z(2e6)))
    (0.0, 2000000.0)
    >>> np.round(p.z_bounds, 6)                             # -+ ln 10
    array([-2.302585,  2.302585])
    """

    name: str
    initial: float
    lower: float
    upper: float
    transform: str = "log"
    scale: float | None = None

    def __post_init__(self):
        check_choice(f"transform of {self.name!r}", self.transform, TRANSFORMS)
        x0 = check_finite(f"{self.name} start", self.initial)
        lo, hi = float(self.lower), float(self.upper)
        if math.isnan(lo) or math.isnan(hi) or not lo < hi:
            raise ParameterError(f"bounds of {self.name!r} must satisfy lower < upper, got [{lo}, {hi}]")
        if not lo < x0 < hi:
            raise ParameterError(
                f"bounds [{lo:.6g}, {hi:.6g}] of {self.name!r} exclude the start {x0:.6g}; widen the "
                "bounds or change the start"
            )
        if self.transform == "log" and lo <= 0:
            raise ParameterError(
                f"{self.name!r} has a log transform, so its lower bound must be > 0, got {lo}"
            )
        if self.transform == "linear":
            s = self.scale
            if s is None:
                s = abs(x0) if x0 != 0 else ((hi - lo) / 4 if math.isfinite(hi - lo) else 1.0)
            object.__setattr__(self, "scale", float(s))

    @classmethod
    def default(cls, name: str, value: float, bounds=None, transform: str | None = None) -> FitParameter:
        """Spec with default bounds: a factor 10 around a positive value, +-10 |x| otherwise."""
        positive = name not in _SIGNED and not name.startswith("field_shift") and value > 0
        tr = transform or ("log" if positive else "linear")
        if bounds is None:
            if tr == "log":
                bounds = (value / 10.0, value * 10.0)
            else:
                w = 10.0 * abs(value) if value != 0 else 1.0
                bounds = (value - w, value + w)
        return cls(name, float(value), float(bounds[0]), float(bounds[1]), tr)

    def to_z(self, x):
        """Physical value(s) -> scaled variable(s)."""
        x = np.asarray(x, dtype=float)
        if self.transform == "log":
            return np.log(x / self.initial)
        return (x - self.initial) / self.scale

    def from_z(self, z):
        """Scaled variable(s) -> physical value(s)."""
        z = np.asarray(z, dtype=float)
        if self.transform == "log":
            return self.initial * np.exp(z)
        return self.initial + self.scale * z

    def dx_dz(self, z) -> float:
        """Derivative of the physical value with respect to z (for the covariance)."""
        return float(self.from_z(z)) if self.transform == "log" else float(self.scale)

    @property
    def z_bounds(self) -> tuple[float, float]:
        """Bounds in z."""
        return float(self.to_z(self.lower)), float(self.to_z(self.upper))


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | np.integer):
        return str(int(v))
    if isinstance(v, float | np.floating):
        return repr(float(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, tuple | list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise ParameterError(f"cannot write {v!r} to TOML")


def preset_to_toml(preset: Preset, header: str = "") -> str:
    """TOML text of ``preset`` that :func:`hemkit.load_preset` reads back unchanged."""
    lines = [f"# {h}" for h in header.splitlines()] if header else []
    lines += ["[model]", f"kind = {_toml_value(preset.kind)}"]
    if preset.rates:
        lines.append(f"rates = {_toml_value(preset.rates)}")
    for key in ("method", "initial_state"):
        if getattr(preset, key, None):
            lines.append(f"{key} = {_toml_value(getattr(preset, key))}")
    if preset.source:
        lines.append(f"source = {_toml_value(preset.source)}")
    for section in ("material", "densities", "grid", "input", "actuator"):
        obj = getattr(preset, section)
        if obj is None:
            continue
        lines += ["", f"[{section}]"]
        for f in fields(obj):
            v = getattr(obj, f.name)
            if v is not None:
                lines.append(f"{f.name} = {_toml_value(v)}")
    return "\n".join(lines) + "\n"
