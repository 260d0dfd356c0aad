"""Lazily loaded package namespaces (PEP 562), written once for every subpackage.

``__getattr__, __dir__ = attach(__name__, {"module": ("Name", ...)})`` in a package's
``__init__`` imports ``package.module`` only when one of its names is first accessed, and caches
the value in the package namespace so later look-ups cost nothing (scipy's pattern).
"""

from __future__ import annotations

import importlib
import sys


def attach(package: str, exports: dict[str, tuple[str, ...]], submodules=frozenset()):
    """PEP 562 ``__getattr__`` and ``__dir__`` for ``package`` from ``module -> names``.

    ``submodules`` names subpackages/modules reachable as attributes (imported on access).
    """
    where = {name: module for module, names in exports.items() for name in names}

    def __getattr__(name: str):
        module = where.get(name)
        if module is not None:
            value = getattr(importlib.import_module(f"{package}.{module}"), name)
        elif name in submodules:
            value = importlib.import_module(f"{package}.{name}")
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        setattr(sys.modules[package], name, value)  # later look-ups skip __getattr__
        return value

    def __dir__():
        return sorted(set(vars(sys.modules[package])) | set(where) | set(submodules))

    return __getattr__, __dir__


def moved(package: str, homes: dict[str, str]):
    """PEP 562 ``__getattr__`` for names that moved out of ``package``: ``name -> new module``.

    ``from package import name`` keeps working; the new module is imported on first access
    only (so the old home imports nothing of the new one, and no cycle appears).
    """

    def __getattr__(name: str):
        home = homes.get(name)
        if home is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(home), name)

    return __getattr__
