"""tools/mutate.py finds a mutant's snippet after its code moved (issue 22).

Oracle: tiny package trees built here, where the answer is known: the snippet in the recorded
file, moved to another module (with a re-export shim left behind), copied into two modules,
removed, or repeated within the recorded file.
"""

import importlib.util
import sys
from pathlib import Path

import pytest

TOOLS = Path(__file__).resolve().parents[1] / "tools" / "mutate.py"


@pytest.fixture(scope="module")
def mutate():
    spec = importlib.util.spec_from_file_location("hemkit_mutate_tool", TOOLS)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up while the class is built
    spec.loader.exec_module(mod)
    return mod


SNIPPET = "    return a * b + c\n"


def tree(tmp_path, files):
    for rel, text in files.items():
        p = tmp_path / "src" / "hemkit" / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
    return tmp_path


def mutant(mutate, file="bender.py"):
    return mutate.M("x.demo", file, SNIPPET, "    return a * b - c\n", "demo", "tests/test_x.py")


def test_snippet_in_the_recorded_file(mutate, tmp_path):
    root = tree(tmp_path, {"bender.py": "def f(a, b, c):\n" + SNIPPET, "other.py": "x = 1\n"})
    assert mutate.locate(mutant(mutate), root) == ("bender.py", "")


def test_snippet_moved_to_another_module_behind_a_shim(mutate, tmp_path):
    root = tree(tmp_path, {"bender.py": "from .plants.bender import *  # noqa\n",
                           "plants/bender.py": "def f(a, b, c):\n" + SNIPPET})  # fmt: skip
    rel, note = mutate.locate(mutant(mutate), root)
    assert rel == "plants/bender.py" and "moved from bender.py" in note
    assert mutate._apply(mutant(mutate), root) is None
    text = (root / "src/hemkit/plants/bender.py").read_text()
    assert "a * b - c" in text and SNIPPET not in text


def test_recorded_file_deleted_and_snippet_moved(mutate, tmp_path):
    root = tree(tmp_path, {"calibrate/thermal.py": "def f(a, b, c):\n" + SNIPPET})
    assert mutate.locate(mutant(mutate), root)[0] == "calibrate/thermal.py"


@pytest.mark.parametrize(
    "files, words",
    [
        ({"bender.py": "x = 0\n", "a.py": SNIPPET, "b.py": SNIPPET}, ["ambiguous", "a.py x1", "b.py x1"]),
        ({"a.py": SNIPPET + SNIPPET}, ["ambiguous", "a.py x2"]),
        ({"bender.py": "x = 0\n", "a.py": "y = 1\n"}, ["not found", "no longer holds it"]),
        ({"a.py": "y = 1\n"}, ["not found", "does not exist"]),
        ({"bender.py": SNIPPET + SNIPPET, "a.py": SNIPPET}, ["occurs 2 times in src/hemkit/bender.py"]),
    ],
)
def test_absent_or_ambiguous_snippets_are_stale_with_the_reason(mutate, tmp_path, files, words):
    root = tree(tmp_path, files)
    rel, note = mutate.locate(mutant(mutate), root)
    assert rel is None
    for w in words:
        assert w in note
    assert mutate._apply(mutant(mutate), root) == note


def test_every_mutant_of_the_project_is_found_in_the_current_source(mutate, capsys):
    """The real table: a refactor that rewrites a mutated line must re-point its mutant
    (``tools/mutate.py --check``), or the mutant silently stops testing anything."""
    root = TOOLS.parents[1]
    assert len(mutate.MUTANTS) > 100
    code = mutate.check(mutate.MUTANTS, root)
    stale = [line for line in capsys.readouterr().out.splitlines() if line.startswith(("stale", "tests?"))]
    assert code == 0 and not stale, "\n".join(stale)
