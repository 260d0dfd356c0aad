"""The numbers README.md and docs/*.md quote equal what hemkit computes (issue 24).

``tools/docs_numbers.py`` keeps the computed values in ``docs/_numbers.json``. The default run
checks every quote against that file (to the printed precision) and recomputes the cheap
groups; the slow tests recompute the full-resolution groups.
"""

import importlib.util
import math
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("docs_numbers", ROOT / "tools" / "docs_numbers.py")
dn = importlib.util.module_from_spec(_spec)
sys.modules["docs_numbers"] = dn  # its dataclasses look their module up
_spec.loader.exec_module(dn)

DATA = dn.load_data()
VALUES = dn.values_of(DATA)


def test_parse_reads_the_printed_precision():
    assert dn.parse("2.414e-4") == (2.414e-4, pytest.approx(0.5e-7))
    assert dn.parse("1,840") == (1840.0, 0.5)
    assert dn.parse("\u22125.5") == (-5.5, pytest.approx(0.05))
    assert dn.parse("0.0129") == (0.0129, pytest.approx(0.00005))


def test_a_stale_quote_is_reported(tmp_path):
    (tmp_path / "doc.md").write_text("the rms is 10.1 % here and 8.5 % there\n", encoding="utf-8")
    values = {"rms_rel_case1_pct": 10.06}
    ok = dn.Quote("doc.md", "the rms is {rms_rel_case1_pct} % here")
    stale = dn.Quote("doc.md", "and {rms_rel_case1_pct} % there")
    assert dn.check_quote(ok, values, root=tmp_path) == []
    # 10.06 prints as 10.1 (within 0.05); 8.5 is 1.56 off
    assert dn.check_quote(stale, values, root=tmp_path) == [
        "doc.md: rms_rel_case1_pct printed 8.5, computed 10.06 (tolerance 0.05)"
    ]
    # just outside half a unit in the last digit: 10.16 is not "10.1"
    assert dn.check_quote(ok, {"rms_rel_case1_pct": 10.1501}, root=tmp_path) != []
    missing = dn.Quote("doc.md", "nowhere {rms_rel_case1_pct}")
    assert "found 0 times" in dn.check_quote(missing, values, root=tmp_path)[0]


def test_every_number_is_in_the_data_file_with_how_it_was_computed():
    assert set(DATA["numbers"]) == set(dn.NUMBERS)
    for key, entry in DATA["numbers"].items():
        assert entry["computed_by"] and entry["what"], key
        assert math.isfinite(entry["value"]), key
    quoted = {k for q in dn.QUOTES for k in q.regex()[1]}
    assert quoted == set(dn.NUMBERS)  # nothing computed that no document quotes, and vice versa
    assert any(q.file == "README.md" for q in dn.QUOTES)


@pytest.mark.parametrize("quote", dn.QUOTES, ids=lambda q: f"{q.file}:{q.template[:40]}")
def test_each_quoted_number_equals_the_computed_value(quote):
    assert dn.check_quote(quote, VALUES) == []


def _recompute(name):
    got = dn.compute([name])
    for key, value in got.items():
        rtol = max(dn.NUMBERS[key].rtol, 1e-6)
        assert value == pytest.approx(VALUES[key], rel=rtol, abs=1e-15), key


@pytest.mark.parametrize("name", [g.name for g in dn.GROUPS.values() if not g.slow])
def test_cheap_groups_recompute_to_the_data_file(name):
    _recompute(name)


@pytest.mark.slow  # full-resolution Chapter 4-5 runs: 10-15 min under load
@pytest.mark.parametrize("name", [g.name for g in dn.GROUPS.values() if g.slow])
def test_slow_groups_recompute_to_the_data_file(name):
    _recompute(name)


def test_a_plugin_module_adds_its_groups_numbers_and_quotes(tmp_path):
    (tmp_path / "doc.md").write_text("the demo gives 2.50 here\n", encoding="utf-8")
    (tmp_path / "numbers_zz_demo.py").write_text(
        "from docs_numbers import group, number, quote\n"
        "@group('zz_demo', slow=False, how='a constant')\n"
        "def zz_demo():\n"
        "    return {'zz_demo_x': 2.5, 'zz_demo_unquoted': 1.0}\n"
        "number('zz_demo_x', 'zz_demo', 'x [-]')\n"
        "quote('doc.md', 'the demo gives {zz_demo_x} here')\n",
        encoding="utf-8",
    )
    (tmp_path / "other.py").write_text("raise RuntimeError('not a plug-in: never imported')\n")
    n_quotes, plugins = len(dn.QUOTES), list(dn.PLUGINS)
    try:
        dn._load_plugins(tmp_path)
        assert dn.PLUGINS[len(plugins) :] == ["numbers_zz_demo.py"]
        q = dn.QUOTES[-1]
        assert len(dn.QUOTES) == n_quotes + 1 and q.file == "doc.md"
        assert [n.key for n in dn.GROUPS["zz_demo"].numbers] == ["zz_demo_x"]
        assert dn.GROUPS["zz_demo"].data == tmp_path.parent / "docs" / "_numbers_zz_demo.json"
        dn.NUMBERS["zz_demo_x"] = dn.GROUPS["zz_demo"].numbers[0]
        assert dn.compute(["zz_demo"]) == {"zz_demo_x": 2.5}
        assert dn.check_quote(q, {"zz_demo_x": 2.5}, root=tmp_path) == []
        assert dn.check_quote(q, {"zz_demo_x": 2.6}, root=tmp_path) != []
        # a second plug-in declaring the same group is refused
        (tmp_path / "numbers_zz_demo2.py").write_text(
            (tmp_path / "numbers_zz_demo.py").read_text().replace("quote(", "0 and quote(")
        )
        (tmp_path / "numbers_zz_demo.py").unlink()
        with pytest.raises(RuntimeError, match="declared twice"):
            dn._load_plugins(tmp_path)
    finally:
        del dn.QUOTES[n_quotes:]
        dn.PLUGINS[:] = plugins
        dn.GROUPS.pop("zz_demo", None)
        dn.NUMBERS.pop("zz_demo_x", None)


_SAMPLE = """# Results (Chapter 4)

Fig. 3.8 and Figs. 3.12–3.13 show it; eq. (4.15) and (2.44)-(2.45) hold on an 80 x 80 grid.
The rms error is 10.27 % (case 1) and 8.5 % (case 2), `code 42` aside; see [x](a/1.md).
1. a list item at 0.7 Hz

## Speed

Machine: 2-vCPU Xeon, `benchmarks/bench_x.py`: one step takes 275 ns.

| grid | ns/step | error |
|---|---:|---:|
| 40×40 | 1599 | 3.1e-9 |

## Other

This step takes 12 µs (no machine, no script named here).
The 90° model's rates (2.8–2.9) and 90 cells.
Max |e| 5.06e-6 (seed bound 5e-6), the seed's e_max 0.56184, the seed's run (79 MB).
"""


def test_the_coverage_check_finds_every_printed_number_and_why_it_needs_no_quote(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "a.md").write_text(_SAMPLE, encoding="utf-8")
    q = dn.Quote("docs/a.md", "The rms error is {rms_rel_case1_pct} % (case 1)")
    got = [(n.text, n.kind) for n in dn.find_numbers("docs/a.md", tmp_path, quotes=[q])]
    assert got == [
        ("4", "heading"),
        ("3.8", "reference"),
        ("3.12", "reference"),
        ("3.13", "reference"),
        ("4.15", "reference"),
        ("2.44", "reference"),
        ("2.45", "reference"),
        ("80", "input"),
        ("80", "input"),
        ("10.27", "quoted"),
        ("1", ""),  # "(case 1)" after the quote: a label, but not one the check can tell from a result
        ("8.5", ""),  # the stale number the check exists for
        ("2", ""),
        ("1", "list"),
        ("0.7", ""),
        ("2", ""),  # "2-vCPU": the machine, not a time (so it needs the pending list)
        ("275", "timing"),  # in a section naming the machine and a benchmark script
        ("40", "input"),
        ("40", "input"),
        ("1599", "timing"),  # its table column is ns/step
        ("3.1e-9", ""),  # the error column is a result, not a timing
        ("12", ""),  # a timing with neither machine nor script: not allowed
        ("90", "reference"),  # a model's name
        ("2.8", "reference"),
        ("2.9", "reference"),
        ("90", ""),  # a count, not a name
        ("5.06e-6", ""),
        ("5e-6", "seed"),  # the seed's value, cited for comparison
        ("0.56184", "seed"),
        ("79", ""),  # a result about the seed's run, not a value the seed prints
    ]
    assert dn.new_uncovered(tmp_path, quotes=[q], pending={}) != []
    counts = {"1": 1, "8.5": 1, "2": 2, "0.7": 1, "3.1e-9": 1, "12": 1, "90": 1, "5.06e-6": 1, "79": 1}
    pending = {"docs/a.md": counts}
    assert dn.new_uncovered(tmp_path, quotes=[q], pending=pending) == []  # README.md is absent: nothing there
    pending["docs/a.md"]["8.5"] = 0
    assert dn.new_uncovered(tmp_path, quotes=[q], pending=pending) == [
        "docs/a.md:4: 8.5 is not quoted: The rms error is 10.27 % (case 1) and 8.5 % (case 2), `code 42` "
        "aside; see [x](a/1.md)."
    ]


def test_no_document_prints_a_number_beyond_the_pending_list():
    """Every number in README.md and docs/*.md is quoted (checked above), not a result (a
    reference, an input, a timing with its machine and script) or on docs/_numbers_pending.json."""
    assert dn.new_uncovered() == []
