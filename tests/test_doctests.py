"""Every ``Examples`` section of the public modules runs as a doctest.

The modules are found, not listed: each public (not underscore-prefixed) module of hemkit
whose docstrings contain a ``>>>`` example (those of ``tests/test_docs.py`` run there). So
an example added anywhere is run without editing this file, and a module that loses all its
examples drops out instead of failing.
"""

import doctest
import importlib
import pkgutil

import numpy as np
import pytest

import hemkit

from .test_docs import MODULES as DOCS_MODULES


def _modules_with_examples() -> list[str]:
    names = []
    for info in pkgutil.walk_packages(hemkit.__path__, "hemkit."):
        parts = info.name.split(".")[1:]
        if any(p.startswith("_") for p in parts) or parts[0] in ("cli", "reproduce"):
            continue  # private modules; the CLI and the studies are tested by their own suites
        if info.name in DOCS_MODULES:
            continue
        mod = importlib.import_module(info.name)
        if any(t.examples for t in doctest.DocTestFinder().find(mod)):
            names.append(info.name)
    return names


MODULES = ["hemkit", *_modules_with_examples()]
#: modules whose examples take seconds (a rate-limited SMA inverse: ~4 s CPU): run with -m slow
SLOW = {"hemkit.inverse.rate_limited"}


def test_examples_are_found():
    # the doctest-bearing modules of this suite and of test_docs.py: at least these
    for name in ("hemkit.uq.distributions", "hemkit.rates", "hemkit.inverse.bisection", "hemkit.exact"):
        assert name in MODULES


@pytest.mark.parametrize(
    "name", [pytest.param(m, marks=pytest.mark.slow) if m in SLOW else m for m in MODULES]
)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    result = doctest.testmod(
        mod,
        extraglobs={"np": np, "hk": hemkit, "load_preset": hemkit.load_preset},
        optionflags=doctest.NORMALIZE_WHITESPACE,
    )
    if name != "hemkit":
        assert result.attempted > 0
    assert result.failed == 0
