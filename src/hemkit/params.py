"""Parameter dataclasses, validated at construction, and TOML preset loading.

Units are SI throughout. Each dataclass validates its values when it is created, so an
invalid set can never reach a kernel. Presets are TOML files with the sections
``[model]``, ``[material]``, ``[densities]``, ``[grid]``, ``[input]`` and (90-degree)
``[actuator]``; unknown sections or keys are rejected by name.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path
from typing import Any

from . import _EXPORTS
from ._density_params import MixtureDensities
from ._sma_params import (  # noqa: F401 - re-exported: hemkit.params is their public home
    SmaDensityParams,
    SmaInputParams,
    SmaMaterial,
    SmaThermalParams,
)
from ._validate import (
    MAX_MAGNITUDE,  # noqa: F401 - re-exported
    MIN_MAGNITUDE,  # noqa: F401 - re-exported
    check_choice,
    check_finite,
    check_int,
    check_interval,
    check_magnitudes,
    check_positive,
    check_size,
    reject_unknown,
)
from .exceptions import ParameterError

#: the package's lazy-export table is the one list of this module's public names
__all__ = list(_EXPORTS["params"])


def _check_material(material, signed: tuple[str, ...] = ()) -> None:
    """Validate a material dataclass field by field, in field order.

    Every field must be a finite real number of a sane magnitude (:func:`check_magnitudes`) and
    > 0, except the ``signed`` ones (any sign); an optional field (default None) may be None.
    The one list of which parameters are positive is thus the dataclass's fields minus
    ``signed``.

    Raises
    ------
    ParameterError
        On the first field (in field order) that breaks its rule.
    """
    check_magnitudes(material)
    for f in fields(material):
        value = getattr(material, f.name)
        if value is None and f.default is None:
            continue
        (check_finite if f.name in signed else check_positive)(f.name, value)


@dataclass(frozen=True)
class Ferro180Material:
    """Material parameters of the 180-degree polarization model (seed sec. 2.1.1).

    Parameters
    ----------
    remanence_polarization : float
        P_R [C/m^2], > 0.
    inverse_susceptibility : float
        eta [m/F], > 0.
    relaxation_time : float
        tau [s], > 0 (the attempt frequency is 1/tau).
    thermal_beta : float, optional
        beta = sqrt(kT/(eta V)) [C/m^2] of the thermally activated rates (2.8)-(2.9);
        required for ``rates='thermal'``.
    activation_gamma : float, optional
        gamma = V/(kT) [m^3/J] of the activation-energy rates (2.12)-(2.13); required for
        ``rates='activation'``.

    Raises
    ------
    ParameterError
        If a field is not finite or not > 0 (the optional ones may be None), or a magnitude is
        absurd for its unit.
    """

    remanence_polarization: float
    inverse_susceptibility: float
    relaxation_time: float
    thermal_beta: float | None = None
    activation_gamma: float | None = None

    def __post_init__(self):
        _check_material(self)


@dataclass(frozen=True)
class Ferro90Material:
    """Material parameters of the 90-degree polarization-and-strain model (sec. 2.1.2).

    Parameters
    ----------
    remanence_polarization : float
        P_R [C/m^2], > 0.
    remanence_strain_180 : float
        eps_R^+ = eps_R^- [-], remanence strain of the +/- orientations.
    remanence_strain_90 : float
        eps_R^90 [-], remanence strain of the 90-degree orientation.
    susceptibility : float
        chi_sigma [F/m], > 0.
    piezoelectric_constant : float
        d [m/V].
    elastic_compliance : float
        s_E [1/Pa], > 0.
    prestress : float
        Constant stress sigma_0 [Pa] (compression < 0).
    relaxation_time : float
        tau [s], > 0.
    activation_gamma : float, optional
        gamma = V/(kT) [m^3/J]; required for ``rates='activation'``.

    Raises
    ------
    ParameterError
        If a field is not finite, a positive field (remanence_polarization, susceptibility,
        elastic_compliance, relaxation_time, activation_gamma) is not > 0, or a magnitude is absurd
        for its unit.
    """

    remanence_polarization: float
    remanence_strain_180: float
    remanence_strain_90: float
    susceptibility: float
    piezoelectric_constant: float
    elastic_compliance: float
    prestress: float
    relaxation_time: float
    activation_gamma: float | None = None

    def __post_init__(self):
        _check_material(self, signed=("remanence_strain_180", "remanence_strain_90",
                                      "piezoelectric_constant", "prestress"))  # fmt: skip
        if self.piezoelectric_constant * self.prestress + self.remanence_polarization <= 0:
            raise ParameterError(
                "d*prestress + remanence_polarization must be > 0 (the field coupling of "
                f"the driving forces 2.28-2.29), got {self.field_coupling!r}"
            )

    @property
    def remanence_strain_delta(self) -> float:
        """eps_Delta_R = eps_R^+ - eps_R^90 [-]."""
        return self.remanence_strain_180 - self.remanence_strain_90

    @property
    def field_coupling(self) -> float:
        """D sigma_0 + P_R [C/m^2], the factor of E_e in the driving forces (2.28)-(2.29)."""
        return self.piezoelectric_constant * self.prestress + self.remanence_polarization


@dataclass(frozen=True)
class DensityParams(MixtureDensities):
    """Parameters of the lognormal-mixture nu_c and normal-mixture nu_I (eq. 2.33).

    Parameters
    ----------
    coercive_mean : float
        F̄_c = exp(mu_c), the median of the lognormal critical-value density (V/m for
        the 180-degree coercive field, J/m^3 for the 90-degree critical driving force).
    coercive_log_std : float
        sigma_c, standard deviation of ln F_c.
    interaction_std : float
        sigma_I [V/m].
    interaction_scales, interaction_weights, coercive_scales, coercive_weights : sequence
        Mixture components: standard deviation ``scale * base`` with weight ``weight``
        (weights are normalized, eq. 2.34).
    """

    coercive_mean: float
    coercive_log_std: float
    interaction_std: float
    interaction_scales: tuple[float, ...] = (1.0,)
    interaction_weights: tuple[float, ...] = (1.0,)
    coercive_scales: tuple[float, ...] = (1.0,)
    coercive_weights: tuple[float, ...] = (1.0,)

    # the fields of nu_c and nu_I (MixtureDensities builds and checks both from them)
    critical_fields = ("coercive_mean", "coercive_log_std", "coercive_scales", "coercive_weights")
    interaction_fields = ("interaction_std", "interaction_scales", "interaction_weights")


#: nodes per grid axis beyond which a grid is refused outright (10^6 x 10^6 cells would need
#: ~40 TB; the memory check refuses far smaller grids, this bound keeps absurd sizes such as
#: 1e308 from reaching the quadrature rules and the compiled kernels)
MAX_GRID_NODES = 10**6


@dataclass(frozen=True)
class GridParams:
    """How to discretize the densities (see :func:`hemkit.grid.build_grid`).

    Raises
    ------
    ParameterError
        If a node count is not an integer of at most 10^6, a quadrature rule is unknown, or a
        range is not finite with lo < hi.
    """

    n_coercive: int = 80
    n_interaction: int = 80
    rule: str = "gauss4"
    coercive_rule: str | None = None
    interaction_rule: str | None = None
    coercive_range: tuple[float, float] | None = None
    interaction_range: tuple[float, float] | None = None
    renormalize: bool = False

    def __post_init__(self):
        from .grid import QUADRATURE_RULES

        for name in ("n_coercive", "n_interaction"):  # (a float like 1e308 would overflow the kernels)
            object.__setattr__(self, name, check_int(name, getattr(self, name), maximum=MAX_GRID_NODES))
        for name in ("rule", "coercive_rule", "interaction_rule"):
            value = getattr(self, name)
            if value is not None:
                check_choice(f"quadrature rule ({name})", value, QUADRATURE_RULES)
        for name in ("coercive_range", "interaction_range"):
            value = getattr(self, name)
            if value is not None:
                lo, hi = (check_finite(f"{name}[{i}]", v) for i, v in enumerate(value))
                if not lo < hi:
                    raise ParameterError(f"{name} must satisfy lo < hi, got {value}")
                object.__setattr__(self, name, (lo, hi))


@dataclass(frozen=True)
class InputParams:
    """Quantized input set: ``n_levels`` equally spaced fields on [field_min, field_max] [V/m].

    Raises
    ------
    ParameterError
        If field_min or field_max is not finite, field_min >= field_max, or n_levels < 2.
    """

    field_min: float
    field_max: float
    n_levels: int = 257

    def __post_init__(self):
        check_interval("field_min", self.field_min, "field_max", self.field_max)
        check_int("n_levels", self.n_levels, minimum=2)


@dataclass(frozen=True)
class ActuatorParams:
    """Lumped rod actuator (seed eq. 4.3): area [m^2], length [m], k [N/m], c [N s/m]."""

    area: float
    length: float
    stiffness: float
    damping: float

    def __post_init__(self):
        for f in fields(self):
            check_positive(f.name, getattr(self, f.name))

    def coefficients(self, elastic_compliance: float) -> tuple[float, float]:
        """(a, b) of dy/dt = a y + b eps_mat: a = -(A + s_E L k)/(s_E L c), b = A/(s_E L c)."""
        s = check_positive("elastic_compliance", elastic_compliance)
        den = s * self.length * self.damping
        return -(self.area + s * self.length * self.stiffness) / den, self.area / den


@dataclass(frozen=True)
class Preset:
    """A complete parameter set: model kind, material, densities, grid, inputs."""

    name: str
    kind: str
    material: Ferro180Material | Ferro90Material | SmaMaterial
    densities: DensityParams | SmaDensityParams
    grid: GridParams = field(default_factory=GridParams)
    input: InputParams | SmaInputParams | None = None
    actuator: ActuatorParams | None = None
    rates: str | None = None
    source: str = ""
    method: str | None = None  # integration rule of a fitted preset (calibrate writes it)
    initial_state: str | None = None  # named start state of a fitted preset

    def replace(self, **changes: Any) -> Preset:
        """A copy with some fields replaced (validated again)."""
        return dataclasses.replace(self, **changes)


_TOML_TYPES = {bool: "boolean", int: "integer", float: "float", str: "string", list: "array", dict: "table"}


def _toml_type(v) -> str:
    return _TOML_TYPES.get(type(v), type(v).__name__)


def _check_value(section: str, key: str, annotation: str, value):
    """Check a TOML value against a dataclass field annotation; return it converted."""
    where = f"[{section}] {key}"
    optional = "None" in annotation
    base = annotation.replace(" | None", "").strip()
    if value is None and optional:
        return None
    if base == "str":
        if not isinstance(value, str):
            raise ParameterError(f"{where} must be a string, got {_toml_type(value)} {value!r}")
        return value
    if base == "bool":
        if not isinstance(value, bool):
            raise ParameterError(f"{where} must be true or false, got {_toml_type(value)} {value!r}")
        return value
    if base in ("float", "int"):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(f"{where} must be a number, got {_toml_type(value)} {value!r}")
        if base == "int" and not (isinstance(value, int) or float(value).is_integer()):
            raise ParameterError(f"{where} must be an integer, got {value!r}")
        if base == "float":
            check_size(where, value)
        return int(value) if base == "int" else value
    if base.startswith("tuple["):
        if not isinstance(value, list | tuple):
            raise ParameterError(f"{where} must be an array of numbers, got {_toml_type(value)} {value!r}")
        pair = base == "tuple[float, float]"
        if pair and len(value) != 2:
            raise ParameterError(
                f"{where} must be an array of 2 numbers [lo, hi], got {len(value)}: {value!r}"
            )
        if not value:
            raise ParameterError(f"{where} must not be empty")
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ParameterError(
                    f"{where}[{i}] must be a number, got {_toml_type(v)} {v!r} (a flat array)"
                )
            check_size(f"{where}[{i}]", v)
        return tuple(value)
    return value  # pragma: no cover - every preset field has one of the annotations above


def _section(data: dict, name: str, *, required: bool = False) -> dict | None:
    """The TOML table ``[name]`` (None if absent and not required)."""
    if name not in data:
        if required:
            raise ParameterError(f"preset: a [{name}] section is required")
        return None
    value = data[name]
    if not isinstance(value, dict):
        raise ParameterError(
            f"preset: {name} must be a [{name}] section (a TOML table), got {_toml_type(value)} {value!r}"
        )
    return value


def _build(cls, section: str, values: dict):
    names = [f.name for f in fields(cls)]
    reject_unknown(f"[{section}]", values, names)
    types = {f.name: str(f.type) for f in fields(cls)}
    values = {k: _check_value(section, k, types[k], v) for k, v in values.items()}
    missing = [f.name for f in fields(cls) if f.name not in values
               and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]  # fmt: skip
    if missing:
        raise ParameterError(f"[{section}]: missing key(s) {', '.join(map(repr, missing))}")
    try:
        return cls(**values)
    except TypeError as exc:  # wrong value types
        raise ParameterError(f"[{section}]: {exc}") from None


def _preset_dir():
    return resources.files("hemkit") / "presets"


def list_presets() -> list[str]:
    """Names of the shipped presets."""
    return _shipped(_preset_dir())


def _shipped(folder) -> list[str]:
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def read_toml(name_or_path: str | Path, folder, what: str = "preset") -> tuple[dict, str]:
    """The TOML of a shipped ``folder/<name>.toml`` or of a file: ``(data, name)``.

    ``name`` is the shipped name, or the file's stem. A file may start with a UTF-8 byte-order
    mark. Every preset loader reads through here (:func:`load_preset`, the bender's).

    Raises
    ------
    ParameterError
        If there is no shipped ``what`` or file of that name (the message lists the shipped
        ones), the file is not UTF-8, or it is malformed TOML.
    """
    name = str(name_or_path)
    shipped = _shipped(folder)
    if name in shipped:
        text = (folder / f"{name}.toml").read_text(encoding="utf-8")
    else:
        path = Path(name)
        if not path.is_file():
            raise ParameterError(f"no {what} or file named {name!r}; shipped {what}s: {', '.join(shipped)}")
        try:
            text = path.read_bytes().decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise ParameterError(
                f"{name_or_path}: not a UTF-8 TOML file ({exc.reason} at byte {exc.start})"
            ) from None
        name = path.stem
    try:
        return tomllib.loads(text), name
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{name_or_path}: malformed TOML: {exc}") from None


def load_preset(name_or_path: str | Path) -> Preset:
    """Load a shipped preset by name, or any TOML parameter file by path.

    Parameters
    ----------
    name_or_path : str or path
        A name from :func:`list_presets` (e.g. ``'pzt_180deg_smith2005'``) or a path.

    Raises
    ------
    ParameterError
        If no shipped preset or file has that name, the file is not UTF-8 or is malformed TOML, or
        its sections and values are invalid (unknown keys, out-of-range numbers).

    Examples
    --------
    >>> p = load_preset("pzt_90deg_smith2005")
    >>> p.kind, p.material.remanence_polarization
    ('ferro90', 0.1773)
    """
    data, name = read_toml(name_or_path, _preset_dir())
    return preset_from_dict(data, name=name)


def preset_from_dict(data: dict, *, name: str = "custom") -> Preset:
    """Build a :class:`Preset` from a TOML-like dict (see :func:`load_preset`)."""
    reject_unknown("preset", data, ["model", "material", "densities", "grid", "input", "actuator"])
    model = dict(_section(data, "model") or {})
    reject_unknown("[model]", model, ["kind", "rates", "source", "method", "initial_state"])
    for key in model:
        _check_value("model", key, "str", model[key])
    material = _section(data, "material", required=True)
    kind = model.get("kind")
    if kind is None:  # infer from the material keys
        if "transformation_strain" in material:
            kind = "sma"
        else:
            kind = "ferro90" if "piezoelectric_constant" in material else "ferro180"
    from .models.registry import model_class  # the model names its preset sections' types

    cls = model_class(kind)
    densities = _section(data, "densities", required=True)
    grid = _section(data, "grid") or {}
    inputs = _section(data, "input")
    actuator = _section(data, "actuator")
    return Preset(
        name=name,
        kind=kind,
        material=_build(cls.material_type, "material", material),
        densities=_build(cls.densities_type, "densities", densities),
        grid=_build(GridParams, "grid", grid),
        input=_build(cls.input_type, "input", inputs) if inputs is not None else None,
        actuator=_build(ActuatorParams, "actuator", actuator) if actuator is not None else None,
        rates=model.get("rates"),
        source=model.get("source", ""),
        method=model.get("method"),
        initial_state=model.get("initial_state"),
    )
