"""The docstring examples of the inverse (and of the contract's new helpers) run as doctests."""

import doctest
import importlib

import pytest

MODULES = ["hemkit.inverse.bisection", "hemkit.rates", "hemkit.models.contract"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    hk = importlib.import_module("hemkit")
    result = doctest.testmod(
        mod,
        extraglobs={"np": importlib.import_module("numpy"), "hk": hk, "load_preset": hk.load_preset},
        optionflags=doctest.NORMALIZE_WHITESPACE,
    )
    assert result.attempted > 0
    assert result.failed == 0
