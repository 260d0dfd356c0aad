"""The documentation runs: numpydoc ``Examples`` as doctests, and every ```python block of
README.md and docs/guide.md.

The blocks of one file run in order in one namespace (a later block may use names an
earlier one defined), in a temporary folder. A block that is illustrative only is marked
by a ``<!-- no-test -->`` line right before its opening fence.
"""

import doctest
import importlib
import os
import re
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]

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


FENCE = re.compile(r"^(?P<mark><!--\s*no-test\s*-->\s*\n)?```python[^\n]*\n(?P<code>.*?)^```", re.M | re.S)


def python_blocks(text: str):
    """(line number, code, skipped) of each ```python block of a Markdown text."""
    for m in FENCE.finditer(text):
        line = text.count("\n", 0, m.start("code")) + 1
        yield line, m.group("code"), m.group("mark") is not None


def test_block_finder_sees_marks():
    text = "a\n```python\nx = 1\n```\n<!-- no-test -->\n```python\nraise SystemExit\n```\n"
    assert [(n, s) for n, _, s in python_blocks(text)] == [(3, False), (7, True)]


@pytest.mark.parametrize("doc", ["README.md", "docs/guide.md", "docs/calibration.md"])
def test_markdown_python_blocks_run(doc, tmp_path, monkeypatch):
    text = (ROOT / doc).read_text(encoding="utf-8")
    blocks = list(python_blocks(text))
    assert blocks, f"{doc} has no python blocks"
    monkeypatch.chdir(tmp_path)
    # the docs run their examples from the repository root (examples/data/...), as a user would
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    namespace = {"__name__": "__docs__"}
    ran = 0
    for line, code, skipped in blocks:
        if skipped:
            continue
        try:
            exec(compile(code, f"{doc}:{line}", "exec"), namespace)
        except Exception as exc:  # report which block failed, with its line
            pytest.fail(f"{doc}, python block at line {line} failed: {type(exc).__name__}: {exc}")
        ran += 1
    assert ran >= 1
    import matplotlib.pyplot as plt

    plt.close("all")
    os.chdir(ROOT)
