"""Every shipped preset's parameters as numbers of tools/docs_numbers.py (inputs, true by construction).

Loaded by ``tools/docs_numbers.py`` (its plug-in hook); values in ``docs/_numbers_params.json``.
A document that prints a preset's input value (a material constant, a grid size, a density
parameter) quotes it from here instead of leaving it unchecked: when the preset changes, the
cheap group's recompute (tests/test_docs_numbers.py) and the quote both fail until the text
follows.

Key scheme (all values in the preset's own SI units, as the public API returns them):

- ``p_<preset>_<field>``: a scalar field of the preset's ``material``, ``densities``, ``grid``,
  ``input`` or ``actuator`` section, read with :func:`hemkit.params.load_preset`, e.g.
  ``p_pzt_90deg_smith2005_prestress`` (-1.06e7 Pa), ``p_pzt_180deg_smith2005_n_coercive`` (80);
  field names are unique across a preset's sections. Defaults the TOML leaves out are included
  (they are what the model uses); fields that are None or not numbers (rule names) are not;
- ``p_<preset>_<field>_<i>``: element ``i`` (from 0) of an array field, e.g.
  ``p_pzt_90deg_smith2005_coercive_weights_0`` (0.1);
- ``p_<preset>_<property>``: a derived value the section's class exposes as a property, e.g.
  ``p_pzt_90deg_smith2005_remanence_strain_delta`` (eps_R^+ - eps_R^90 = 6.638e-4);
- ``p_<preset>_actuator_a`` and ``p_<preset>_actuator_b``: the lumped rod's coefficients of
  eq. (4.3), :meth:`hemkit.params.ActuatorParams.coefficients` with the preset's s_E [1/s];
- bender presets (:func:`hemkit.plants.bender_params.load_bender_preset`):
  ``p_<bender>_<field>`` for ``[geometry]``, ``[experiment]``, ``[wire]`` (the TOML's inputs),
  the ``[bender]`` material changes and ``grid`` (``p_<bender>_grid_0``, ``_1``), and
  ``p_<bender>_thermal_<field>`` for the heat balance it derives (``h``, ``H``, ``gamma``,
  ``T_inf``; case kept, so ``relative_std_h`` and ``relative_std_H`` stay distinct).

A value printed in other units is quoted with a scale: ``{p_pzt_90deg_smith2005_prestress*1e-6}
MPa`` matches "-10.6 MPa". List the keys and values::

    PYTHONPATH=src python tools/numbers_params.py            # key = value, one a line
    PYTHONPATH=src python tools/numbers_params.py prestress  # only keys containing a word
"""

from __future__ import annotations

import dataclasses
import sys

from docs_numbers import group, number

SECTIONS = ("material", "densities", "grid", "input", "actuator")
BENDER_SECTIONS = ("geometry", "experiment")


def _is_number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _fields(prefix: str, obj, where: str, out: dict[str, tuple[float, str]]) -> None:
    """The numeric fields, array elements and numeric properties of dataclass ``obj``."""
    items = [(f.name, getattr(obj, f.name), "") for f in dataclasses.fields(obj)]
    items += [
        (name, getattr(obj, name), " (derived property)")
        for name, attr in vars(type(obj)).items()
        if isinstance(attr, property)
    ]
    for name, v, note in items:
        _put(prefix, name, v, f"{where} {name}{note}", out)


def _put(prefix: str, name: str, v, what: str, out: dict[str, tuple[float, str]]) -> None:
    """Add a scalar (or each element of a numeric array) under ``prefix_name``."""
    if _is_number(v):
        _add(out, f"{prefix}_{name}", float(v), what)
    elif isinstance(v, tuple | list) and v and all(_is_number(x) for x in v):
        for i, x in enumerate(v):
            _add(out, f"{prefix}_{name}_{i}", float(x), f"{what}[{i}]")


def _add(out: dict[str, tuple[float, str]], key: str, value: float, what: str) -> None:
    if key in out:
        raise RuntimeError(f"numbers_params: key {key!r} twice ({out[key][1]}; {what})")
    out[key] = (value, what)


def catalogue() -> dict[str, tuple[float, str]]:
    """Key -> (value, what it is) for every shipped preset (see the module docstring)."""
    from hemkit.params import list_presets, load_preset
    from hemkit.plants.bender_params import list_bender_presets, load_bender_preset

    out: dict[str, tuple[float, str]] = {}
    for name in list_presets():
        p = load_preset(name)
        for sec in SECTIONS:
            obj = getattr(p, sec)
            if obj is not None:
                _fields(f"p_{name}", obj, f"preset {name} [{sec}]", out)
        if p.actuator is not None:
            a, b = p.actuator.coefficients(p.material.elastic_compliance)
            _add(out, f"p_{name}_actuator_a", float(a), f"preset {name}: rod coefficient a of (4.3) [1/s]")
            _add(out, f"p_{name}_actuator_b", float(b), f"preset {name}: rod coefficient b of (4.3) [1/s]")
    for name in list_bender_presets():
        d = load_bender_preset(name)
        for sec in BENDER_SECTIONS:
            _fields(f"p_{name}", d[sec], f"bender preset {name} [{sec}]", out)
        for key, v in d["raw"]["wire"].items():
            _put(f"p_{name}", key, v, f"bender preset {name} [wire] {key}", out)
        for key, v in d["material_changes"].items():
            _put(f"p_{name}", key, v, f"bender preset {name} [bender] {key} (SMA material change)", out)
        _put(f"p_{name}", "grid", list(d["raw"]["bender"].get("grid", [])), f"bender preset {name} grid", out)
        _fields(f"p_{name}_thermal", d["thermal"], f"bender preset {name}: derived heat balance", out)
    return out


_HOW = "hemkit.params.load_preset / load_bender_preset of every shipped preset (inputs, SI units)"


def params() -> dict[str, float]:
    """Every shipped preset's numeric parameters (see the module docstring)."""
    return {k: v for k, (v, _) in catalogue().items()}


if __name__ == "__main__":  # the key list (docs_numbers has imported this file as its plug-in)
    words = sys.argv[1:]
    for _key, (_v, _what) in catalogue().items():
        if all(w in _key for w in words):
            print(f"{_key} = {_v!r}    # {_what}")
else:
    group("params", slow=False, how=_HOW, keep_all=True)(params)
    for _key, (_, _what) in catalogue().items():
        number(_key, "params", _what)
