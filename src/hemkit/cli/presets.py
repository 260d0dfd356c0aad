"""``hemkit presets``: list the shipped presets, or show one with its units."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .options import command

if TYPE_CHECKING:
    pass


# ---------------------------------------------------------------------------- presets
#: units of the preset fields `hemkit presets NAME` shows ("-": dimensionless)
UNITS = {
    "remanence_polarization": "C/m^2", "inverse_susceptibility": "m/F", "relaxation_time": "s",
    "thermal_beta": "C/m^2", "activation_gamma": "m^3/J", "coercive_mean": "V/m", "coercive_log_std": "-",
    "interaction_std": "V/m", "field_min": "V/m", "field_max": "V/m", "remanence_strain_180": "-",
    "remanence_strain_90": "-", "susceptibility": "F/m", "piezoelectric_constant": "m/V",
    "elastic_compliance": "1/Pa", "prestress": "Pa", "austenite_modulus": "Pa", "martensite_modulus": "Pa",
    "transformation_strain": "-", "reference_temperature": "K", "stress_temperature_slope": "Pa/K",
    "layer_volume": "m^3", "reorientation_ratio": "-", "orientation_stress": "Pa",
    "relative_stress_mean": "Pa", "relative_stress_log_std": "-", "interaction_stress_std": "Pa",
    "temperature_min": "K", "temperature_max": "K", "stress_levels": "Pa", "coercive_range": "V/m",
    "interaction_range": "V/m", "area": "m^2", "length": "m", "stiffness": "N/m", "damping": "N s/m",
}  # fmt: skip
#: the prefix under which `hemkit presets` lists the bender presets (hemkit.bender)
BENDER_PREFIX = "bender/"


def _plain(v) -> str:
    """A value as a user writes it in TOML (no Python reprs)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(float(v))
    if isinstance(v, tuple | list):
        return "[" + ", ".join(_plain(x) for x in v) + "]"
    if v is None:
        return "(none)"
    return str(v)


def _show_fields(section: str, value) -> None:
    import dataclasses

    print(f"  [{section}]")
    for f in dataclasses.fields(value):
        v = getattr(value, f.name)
        note = ""
        if section == "grid" and f.name == "renormalize":
            v, note = True, "  (models renormalize by default; from_preset(renormalize=False) turns it off)"
        unit = UNITS.get(f.name, "")
        print(f"    {f.name} = {_plain(v)}{f' [{unit}]' if unit else ''}{note}")


def _show_bender(name: str) -> None:
    import re

    from ..bender import _bender_dir

    text = (_bender_dir() / f"{name}.toml").read_text(encoding="utf-8")
    print(f"{BENDER_PREFIX}{name}: SMA bender (hemkit.bender; docs/sma-bender.md)")
    for line in text.splitlines():  # the file's own values and the units its comments give
        head = line.split("#", 1)[0].strip()
        if head.startswith("["):
            print(f"  {head}")
        elif "=" in head:
            unit = re.search(r"\[([^\]]+)\]", line.split("#", 1)[1]) if "#" in line else None
            key, _, value = (x.strip() for x in head.partition("="))
            print(f"    {key} = {value}{f' [{unit.group(1)}]' if unit else ''}")


def _presets(args) -> int:
    from ..bender import list_bender_presets
    from ..params import list_presets, load_preset

    benders = list_bender_presets()
    if args.name:
        name = args.name.removeprefix(BENDER_PREFIX)
        if name in benders and (args.name.startswith(BENDER_PREFIX) or name not in list_presets()):
            _show_bender(name)
            return 0
        p = load_preset(args.name)
        print(f"{p.name}: {p.kind}, rates {p.rates}; source: {p.source}")
        for section in ("material", "densities", "grid", "input", "actuator"):
            value = getattr(p, section)
            if value is not None:
                _show_fields(section, value)
    else:
        for n in list_presets():
            p = load_preset(n)
            print(f"{n}\t{p.kind}\t{p.source}")
        for n in benders:
            print(f"{BENDER_PREFIX}{n}\tbender\tSMA bender (hemkit.bender, docs/sma-bender.md)")
    return 0


def _parser_presets(sub) -> None:
    # writes nothing: no --overwrite/--no-memory-check, only a bare --quiet
    with command(sub, "presets", _presets, help="list shipped presets, or show one", run_flags=False) as p:
        p.add_argument("name", nargs="?", help="preset to show")
        p.add_argument("--quiet", action="store_true")
