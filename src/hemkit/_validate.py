"""Argument validation shared by the public API (never used inside kernels)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import numpy as np

from .exceptions import ParameterError

__all__ = [
    "as_finite_array",
    "as_real_scalar",
    "check_choice",
    "check_finite",
    "check_increasing",
    "check_instance",
    "check_int",
    "check_interval",
    "check_positive",
    "check_timepts",
    "reject_unknown",
]


def check_finite(name: str, value) -> float:
    """Return ``value`` as a float, raising if it is not a finite real number.

    Strings and booleans are refused even when ``float()`` would convert them (a TOML
    ``"0.3"`` is a typo, not a number).
    """
    if isinstance(value, str | bytes | bool | np.str_ | np.bool_):
        raise ParameterError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise ParameterError(f"{name} must be finite, got {v!r}")
    return v


def as_real_scalar(name: str, value, hint: str = "") -> float:
    """One real number from ``value`` (a Python or NumPy scalar, or a 0-d array), else ParameterError.

    Bools, strings and arrays with elements are refused; finiteness is the caller's check (the
    streaming kernels reject a non-finite value themselves). ``hint`` follows "one real number".
    """
    if isinstance(value, bool | str | bytes) or np.ndim(value) != 0:
        raise ParameterError(f"{name} must be one real number{hint}, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be one real number{hint}, got {value!r}") from None


def check_positive(name: str, value, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a float, raising unless it is finite and > 0 (or >= 0)."""
    v = check_finite(name, value)
    if v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"{name} must be {bound}, got {v!r}")
    return v


#: the largest integer a compiled kernel takes (int64); larger counts are refused by name
MAX_INT = 2**63 - 1


def check_interval(low_name: str, low, high_name: str, high, *, check=check_finite) -> tuple[float, float]:
    """Return ``(low, high)`` as floats if each passes ``check`` and ``low < high``.

    ``check`` validates each end (:func:`check_finite` by default; :func:`check_positive` for
    absolute temperatures).

    Raises
    ------
    ParameterError
        If an end fails ``check``, or ``low >= high``.

    Examples
    --------
    >>> check_interval("field_min", -1.0, "field_max", 2.0)
    (-1.0, 2.0)
    >>> check_interval("field_min", 2.0, "field_max", 2.0)
    Traceback (most recent call last):
    ...
    hemkit.exceptions.ParameterError: field_min must be < field_max, got 2.0 and 2.0
    """
    lo, hi = check(low_name, low), check(high_name, high)
    if not lo < hi:
        raise ParameterError(f"{low_name} must be < {high_name}, got {lo} and {hi}")
    return lo, hi


def check_int(name: str, value, *, minimum: int = 1, maximum: int = MAX_INT) -> int:
    """Return ``value`` as an int, raising unless it is an integer in [``minimum``, ``maximum``]."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise ParameterError(f"{name} must be an integer, got {value!r}")
    if value < minimum:
        raise ParameterError(f"{name} must be >= {minimum}, got {value}")
    if value > maximum:
        raise ParameterError(f"{name} must be <= {maximum}, got {value:.4g}")
    return int(value)


def as_finite_array(name: str, values, *, ndim: int | None = None) -> np.ndarray:
    """Convert to a float64 array and reject NaN/inf, naming the first bad index."""
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be an array of real numbers") from None
    if ndim is not None and arr.ndim != ndim:
        raise ParameterError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        where = "".join(f"[{', '.join(map(str, idx))}]") if idx else ""
        raise ParameterError(f"{name} must be finite; {name}{where} = {float(arr[idx])!r}")
    return arr


def check_timepts(timepts) -> np.ndarray:
    """Validate a time vector: 1-D, finite, at least two points, strictly increasing."""
    t = as_finite_array("timepts", timepts, ndim=1)
    if t.size < 2:
        raise ParameterError(f"timepts must have at least 2 points, got {t.size}")
    return check_increasing("timepts", t)


def check_increasing(name: str, values):
    """Return the 1-D sequence ``values`` if it is strictly increasing; else name the first bad pair.

    Raises
    ------
    ParameterError
        If some ``values[i + 1] <= values[i]``.

    Examples
    --------
    >>> check_increasing("r", [0.5, 1.0, 1.0])
    Traceback (most recent call last):
    ...
    hemkit.exceptions.ParameterError: r must be strictly increasing; r[2] = 1.0 <= r[1] = 1.0
    """
    steps = np.diff(values)
    if (steps <= 0).any():
        i = int(np.argmax(steps <= 0))
        raise ParameterError(
            f"{name} must be strictly increasing; {name}[{i + 1}] = {values[i + 1]!r} <= {name}[{i}] = "
            f"{values[i]!r}"
        )
    return values


def check_choice(name: str, value: str, choices: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``choices``; otherwise list the valid names."""
    choices = list(choices)
    if not isinstance(value, str) or value not in choices:
        raise ParameterError(f"unknown {name} {value!r}; valid names: {', '.join(repr(c) for c in choices)}")
    return value


def check_instance(name: str, value, cls: type):
    """Return ``value`` if it is a ``cls``; otherwise say what was received.

    Raises
    ------
    ParameterError
        If ``value`` is not an instance of ``cls``.

    Examples
    --------
    >>> check_instance("options", {}, dict)
    {}
    >>> check_instance("options", None, dict)
    Traceback (most recent call last):
    ...
    hemkit.exceptions.ParameterError: options must be a dict, got NoneType
    """
    if not isinstance(value, cls):
        raise ParameterError(f"{name} must be a {cls.__name__}, got {type(value).__name__}")
    return value


def reject_unknown(where: str, given: Mapping, allowed: Iterable[str]) -> None:
    """Raise naming every key of ``given`` that is not in ``allowed``."""
    allowed = set(allowed)
    unknown = sorted(k for k in given if k not in allowed)
    if unknown:
        raise ParameterError(
            f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; "
            f"valid keys: {', '.join(sorted(map(repr, allowed)))}"
        )


#: parameters beyond this magnitude make the outputs overflow (products of a few of them
#: exceed the float64 range ~1.8e308); no physical HEM parameter comes near it in SI units
MAX_MAGNITUDE = 1e100
#: nonzero parameters below this magnitude overflow the outputs when divided by (an
#: inverse_susceptibility of 1e-300 divided by zero, 1e-200 gave P ~ 1e204 C/m^2); the smallest
#: physical HEM parameter in SI units is a layer volume ~1e-23 m^3
MIN_MAGNITUDE = 1e-100


def check_magnitudes(params) -> None:
    """Refuse finite parameters so large, or nonzero ones so small, that the outputs would overflow."""
    from dataclasses import fields

    for f in fields(params):
        v = getattr(params, f.name)
        if isinstance(v, int | float) and not isinstance(v, bool):
            check_size(f.name, v)


def check_size(where: str, v) -> None:
    """Refuse a finite ``v`` beyond +-MAX_MAGNITUDE or a nonzero one below MIN_MAGNITUDE."""
    if MAX_MAGNITUDE < abs(v) < np.inf:
        raise ParameterError(
            f"{where} = {v!r} is beyond +-{MAX_MAGNITUDE:g}: outputs would overflow (check the units)"
        )
    if 0 < abs(v) < MIN_MAGNITUDE:
        raise ParameterError(
            f"{where} = {v!r} is below {MIN_MAGNITUDE:g} in magnitude: dividing by it overflows the "
            "outputs (check the units; 0 where zero is meant)"
        )


def freeze_float_tuples(obj, *names: str) -> None:
    """Set each field ``names`` of the frozen dataclass ``obj`` to a tuple of floats (mixture vectors)."""
    for name in names:
        object.__setattr__(obj, name, tuple(float(v) for v in np.atleast_1d(getattr(obj, name))))
