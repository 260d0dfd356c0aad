"""Run the numpydoc ``Examples`` of the public modules as doctests."""

import doctest
import importlib

import pytest

MODULES = [
    "hemkit.grid",
    "hemkit.params",
    "hemkit.models.ferro180",
    "hemkit.models.ferro90",
    "hemkit.tables",
    "hemkit.models.realtime",
    "hemkit.models.sma",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    result = doctest.testmod(
        mod, extraglobs={"np": importlib.import_module("numpy")}, optionflags=doctest.NORMALIZE_WHITESPACE
    )
    assert result.attempted > 0
    assert result.failed == 0
