"""The numbers README.md and docs/*.md quote equal what hemkit computes (issue 24).

``tools/docs_numbers.py`` keeps the computed values in ``docs/_numbers.json``. The default run
checks every quote against that file (to the printed precision) and recomputes the cheap
groups; the slow tests recompute the full-resolution groups.
"""

import importlib.util
import json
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
    # nothing computed that no document quotes (except catalogues such as the presets'
    # parameters, kept whole), and nothing quoted that is not computed
    assert quoted <= set(dn.NUMBERS)
    assert all(dn.GROUPS[dn.NUMBERS[k].group].keep_all for k in set(dn.NUMBERS) - quoted)
    assert any(q.file == "README.md" for q in dn.QUOTES)


@pytest.mark.parametrize("quote", dn.QUOTES, ids=lambda q: f"{q.file}:{q.template[:40]}")
def test_each_quoted_number_equals_the_computed_value(quote):
    assert dn.check_quote(quote, VALUES) == []


def _recompute(name):
    got = dn.compute([name])
    for key, value in got.items():
        rtol = max(dn.NUMBERS[key].rtol, 1e-6)
        assert value == pytest.approx(VALUES[key], rel=rtol, abs=1e-15), key


@pytest.mark.parametrize("name", [g.name for g in dn.GROUPS.values() if not g.slow and g.numbers])
def test_cheap_groups_recompute_to_the_data_file(name):
    _recompute(name)


@pytest.mark.slow  # full-resolution Chapter 4-5 runs: 10-15 min under load
@pytest.mark.parametrize("name", [g.name for g in dn.GROUPS.values() if g.slow and g.numbers])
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
        ("1", "reference"),  # "(case 1)": the seed's case label, like a figure number
        ("8.5", ""),  # the stale number the check exists for
        ("2", "reference"),  # "(case 2)"
        ("1", "list"),
        ("0.7", ""),
        ("2", "timing"),  # "2-vCPU": the machine the timings were measured on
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
    counts = {"8.5": 1, "0.7": 1, "3.1e-9": 1, "12": 1, "90": 1, "5.06e-6": 1, "79": 1}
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


_MARKUP = r"""Inline $a = 2.5 b$ and a formula over two lines $c = 3
times d$ end 11.

It costs $5 in prose, a lone dollar: 12 stays.

One $ here

and one $ in the next paragraph: 13 stays (a blank line ends the inline block).

Escaped \$14 and 15\$ are text; so is an empty pair $$ 16.

$$
x = 17
$$

$$ y = 18 $$ (eq-label)

| $19 | 20$ |
|---|---|

- an item $21
- the next item 22$ (each item is its own inline block)

Under a paragraph
    23 is a lazy continuation, not code.

    24 after a blank line is an indented code block,
  25 but a less indented line ends it.

1. a list item

   26 continues it (indented to its content);

    27 indented 4, still inside the item's content (column 3), not code;

       28 indented 3 + 4: a code block inside the item.

30 is prose again.
"""


def test_math_and_indented_code_are_masked_as_myst_parses_them(tmp_path):
    """Math (myst dollarmath, the site's parser) and indented code are not results. The
    oracle is CommonMark's and dollarmath's rules, case by case (the sample's text says which);
    the expected list was checked against markdown-it-py + mdit_py_plugins.dollarmath with
    docs/conf.py's (myst's default) options, which render exactly these numbers as text."""
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "m.md").write_text(_MARKUP, encoding="utf-8")
    got = [n.text for n in dn.find_numbers("docs/m.md", tmp_path, quotes=[])]
    assert got == ["11", "5", "12", "13", "14", "15", "16", "19", "20", "21", "22",
                   "23", "25", "1", "26", "27", "4", "3", "30"]  # fmt: skip
    # the masked text keeps every line's length (positions and line numbers are the raw ones)
    masked = dn.mask_markup(_MARKUP)
    assert [len(x) for x in masked.split("\n")] == [len(x) for x in _MARKUP.split("\n")]
    assert "2.5" not in masked and "18" not in masked and "eq-label" not in masked
    # myst would read "$5 and $6" as the math "5 and " followed by the text 6
    assert dn.mask_markup("costs $5 and $6 here").split() == ["costs", "6", "here"]


def test_a_scaled_placeholder_quotes_a_value_printed_in_other_units(tmp_path):
    text = "a prestress of \u221210.6 MPa, 10.6 MPa compressive\n"
    (tmp_path / "doc.md").write_text(text, encoding="utf-8")
    values = {"p_x_prestress": -10.6e6}
    signed = dn.Quote("doc.md", "a prestress of {p_x_prestress*1e-6} MPa")
    magnitude = dn.Quote("doc.md", ", {p_x_prestress*-1e-6} MPa compressive")
    assert signed.placeholders() == [("p_x_prestress", 1e-6)]
    assert dn.check_quote(signed, values, root=tmp_path) == []
    assert dn.check_quote(magnitude, values, root=tmp_path) == []
    assert dn.check_quote(signed, {"p_x_prestress": -10.66e6}, root=tmp_path) != []  # 10.66 is not "10.6"
    unscaled = dn.Quote("doc.md", ", {p_x_prestress} MPa compressive")
    assert dn.check_quote(unscaled, values, root=tmp_path) != []  # 10.6 is not -1.06e7


def _flat(prefix, table, out):
    for k, v in table.items():
        if isinstance(v, list):
            out.update({f"{prefix}_{k}_{i}": float(x) for i, x in enumerate(v)})
        elif isinstance(v, int | float) and not isinstance(v, bool):
            out[f"{prefix}_{k}"] = float(v)


def test_the_params_catalogue_holds_every_number_of_the_shipped_preset_files():
    """Oracle: the TOML files themselves, read with tomllib (not through hemkit.params)."""
    import tomllib

    presets = ROOT / "src" / "hemkit" / "presets"
    expected = {}
    for path in sorted(presets.glob("*.toml")):
        data = tomllib.loads(path.read_text(encoding="utf-8"))
        for sec in ("material", "densities", "grid", "input", "actuator"):
            _flat(f"p_{path.stem}", data.get(sec, {}), expected)
    for path in sorted((presets / "bender").glob("*.toml")):
        data = tomllib.loads(path.read_text(encoding="utf-8"))
        for sec in ("geometry", "experiment", "wire", "bender"):
            _flat(f"p_{path.stem}", data.get(sec, {}), expected)
    assert len(expected) > 80
    assert {k: VALUES.get(k) for k in expected} == expected
    # derived values, by hand from the 90-degree preset's TOML: eps_R^+ - eps_R^90, and the rod's
    # a = -(A + s_E L k)/(s_E L c), b = A/(s_E L c) (eq. 4.3; the file's comment: -1.1372e5, 1.1237e5)
    p90 = "p_pzt_90deg_smith2005"
    assert VALUES[f"{p90}_remanence_strain_delta"] == pytest.approx(4.638e-4 + 2.0e-4, rel=1e-12)
    s_l_c = 1.88e-11 * 1.0e-2 * 2.0e3
    a = -(4.225e-5 + 1.88e-11 * 1.0e-2 * 2.7e6) / s_l_c
    assert VALUES[f"{p90}_actuator_a"] == pytest.approx(a, rel=1e-12)
    assert VALUES[f"{p90}_actuator_b"] == pytest.approx(4.225e-5 / s_l_c, rel=1e-12)
    assert VALUES[f"{p90}_actuator_a"] == pytest.approx(-1.1372e5, rel=1e-4)
    # defaults the TOML leaves out are what the model uses (GridParams' renormalize = False)
    assert VALUES["p_pzt_180deg_smith2005_n_coercive"] == 80.0


_RULES = """# Sources and set-ups

E_A = 67 GPa (Brinson 1993, J. Intell. Mater. Syst. Struct. 4:229); Liu et al. 1998: 100–170 MPa.
From 2000 samples the fit gives 31 K; a 3:1 split; 120 MPa (handbook modulus 190–210 GPa).
L = 15.9 J/g (measured for NiTi: 15–25 J/g), measured here: 17 J/g.
The rod (16 elements, 4 modes), control every 10 steps; a run of 5000 steps.
It converged in 7 steps; 499 steps were saturated, 7 evaluations per step; case 2 failed in 3 cases.
The AR(1) noise (see secs. 3, 10) has rho = 0.4.

## Speed

Machine: 2-core Xeon, `benchmarks/bench_x.py`: the band step ran at 0.59× the dense step, 2.1× faster;
its error is 4× smaller.
"""


def test_citations_literature_values_run_counts_and_time_ratios_are_not_results(tmp_path):
    """The rules requested on the board (nsma, nctl, nperf), each with a result that must stay."""
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "r.md").write_text(_RULES, encoding="utf-8")
    got = [(n.text, n.kind) for n in dn.find_numbers("docs/r.md", tmp_path, quotes=[])]
    assert got == [
        ("67", ""),  # the value the citation supports is the document's own input/result
        ("1993", "reference"),
        ("4", "reference"),  # volume:page after a cited year
        ("229", "reference"),
        ("1998", "reference"),
        ("100", "literature"),  # "Author YEAR: value", a range
        ("170", "literature"),
        ("2000", ""),  # not a year: a word follows
        ("31", ""),
        ("3", ""),  # a ratio, not volume:page
        ("1", ""),
        ("120", ""),
        ("190", "literature"),
        ("210", "literature"),
        ("15.9", ""),
        ("15", "literature"),
        ("25", "literature"),
        ("17", ""),  # "measured here" is not another source
        ("16", "input"),
        ("4", "input"),
        ("10", "input"),
        ("5000", "input"),
        ("7", ""),  # a result, though a count of steps
        ("499", ""),
        ("7", ""),
        ("2", "reference"),  # the seed's case label
        ("3", ""),  # a count of cases is a result
        ("1", "reference"),  # a model's name
        ("3", "reference"),
        ("10", "reference"),
        ("0.4", ""),
        ("2", "timing"),  # the machine
        ("0.59", "timing"),  # a time ratio where timings are allowed
        ("2.1", "timing"),
        ("4", ""),  # a ratio of errors in the same section is a result
    ]


_TIMED = """## Cost

Machine: the 2-core Xeon (`benchmarks/bench_y.py`), at load average 9 on the 2 shared cores
(load ~3–6 before): the run takes 0.04-0.05 s after compilation (1.3 s under that load),
0.06–0.21 s on a larger grid. A period T = 5 s, h = 0.2 s, a 5 s run; the error is 0.5 %.

## Suite

On the 2-core machine, `python -m pytest -q --durations=0`: 848 passed in 418 s wall.

| tests | wall | load avg |
|---|---|---|
| 848 passed | 418 s | 6 |

## Elsewhere

On 2 cores it takes 0.3 s after compilation (no script named).
"""


def test_machine_conditions_and_timed_ranges_count_as_timings_where_timings_are_allowed(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "t.md").write_text(_TIMED, encoding="utf-8")
    got = [(n.text, n.kind) for n in dn.find_numbers("docs/t.md", tmp_path, quotes=[])]
    assert got == [
        ("2", "timing"),  # the machine
        ("9", "timing"),
        ("2", "timing"),
        ("3", "timing"),
        ("6", "timing"),  # the range's second number goes with the first
        ("0.04", "timing"),  # "0.04-0.05 s": the range's unit (0.05 is not a token after '-')
        ("1.3", "timing"),
        ("0.06", "timing"),
        ("0.21", "timing"),
        ("5", ""),  # stated durations are set-up or results, not timings
        ("0.2", ""),
        ("5", ""),
        ("0.5", ""),
        ("2", "timing"),  # the test suite's run time, measured by pytest --durations on this machine
        ("848", ""),  # a count of tests is a result
        ("418", "timing"),
        ("848", ""),
        ("418", "timing"),  # a wall-time column
        ("6", "timing"),  # the machine's load, a column of the timing's conditions
        ("2", ""),  # outside a section naming the machine and a benchmarks/ script
        ("0.3", ""),
    ]


def test_generated_blocks_of_the_documents_equal_their_generators_output():
    assert dn.check_generated() == []
    blocks = [b for f in dn.documents() for b in dn.generated_blocks(f)]
    assert {b[2] for b in blocks} >= {"mutants"}


def test_a_generated_block_is_regenerated_from_its_artifact_and_its_numbers_are_quoted(tmp_path):
    (tmp_path / "docs").mkdir()
    art = tmp_path / "docs" / "run.json"
    rows = [
        {"mutant": "a.x", "file": "f.py", "status": "killed", "seconds": 27, "note": "t.py::t[0.5]"},
        {"mutant": "b.y", "file": "g.py", "status": "equivalent", "seconds": 3, "note": "same numbers"},
    ]
    art.write_text(json.dumps({"rows": rows}), encoding="utf-8")
    table = (  # what tools/mutate.py --markdown prints, written out by hand
        "| mutant | file | status | s | killed by / note |\n|---|---|---|---|---|\n"
        "| `a.x` | `f.py` | killed | 27 | t.py::t[0.5] |\n"
        "| `b.y` | `g.py` | equivalent | 3 | same numbers |\n"
        "\n2 mutants: 1 equivalent, 1 killed\n"
    )
    doc = tmp_path / "docs" / "g.md"
    block = f"<!-- generated: mutants docs/run.json -->\n{table}<!-- end generated -->"
    doc.write_text(f"Run of 12 mutants.\n\n{block}")
    assert dn.check_generated(tmp_path) == []
    kinds = [(n.text, n.kind) for n in dn.find_numbers("docs/g.md", tmp_path, quotes=[])]
    assert kinds == [("12", ""), ("27", "quoted"), ("0.5", "quoted"), ("3", "quoted"), ("2", "quoted"),
                     ("1", "quoted"), ("1", "quoted")]  # fmt: skip
    # a changed cell no longer matches: reported, and its numbers are unchecked results again
    doc.write_text(doc.read_text().replace("| 27 |", "| 28 |"))
    problems = dn.check_generated(tmp_path)
    assert len(problems) == 1 and "docs/g.md:6: generated block mutants docs/run.json differs" in problems[0]
    assert "'| `a.x` | `f.py` | killed | 28 |" in problems[0] and "killed | 27 |" in problems[0]
    assert ("28", "") in [(n.text, n.kind) for n in dn.find_numbers("docs/g.md", tmp_path, quotes=[])]
    doc.write_text("<!-- generated: nosuch docs/run.json -->\nx\n<!-- end generated -->\n")
    assert "no generator 'nosuch'" in dn.check_generated(tmp_path)[0]


def test_mutate_prints_the_same_markdown_live_and_from_its_json_record():
    mut = dn._tool("mutate")
    m = mut.MUTANTS[0]
    outs = [mut.Outcome(m, "killed", 26.6, "t.py::t"), mut.Outcome(m, "survived", 3.4)]
    live = mut.table(outs, markdown=True)
    rec = mut.record(outs, argv=["--named-only"], started="s", ended="e", baseline_line="b")
    assert mut.markdown_of_record(rec) == live
    assert live.split("\n")[2] == f"| `{m.name}` | `{mut._file(m)}` | killed | 27 | t.py::t |"
    assert live.split("\n")[-1] == "2 mutants: 1 killed, 1 survived"
    assert rec["run"] == {"argv": ["--named-only"], "started_utc": "s", "ended_utc": "e", "baseline": "b"}


_RATIOS = """## Band

Machine: the 2-core EPYC, `benchmarks/bench_z.py` (medians of 3 alternating rounds, pinned to core 0,
best of 30 runs of 2000 calls). At 80x80 it ran 0.59× the dense step on the sine
(0.39× C) but 1.11× on the held input. The C step is 1.0–1.3× numba's. Dense 0.99×, band
1.08× C. Its error is 4× smaller; a 90° step moves 2.2× the bytes of a 180° one. One of 8 runs
diverged. The fit is 3× better.

| M | N_c | evaluations | ratio | band ns |
|---:|---:|---:|---:|---:|
| 129 | 40 | 6.10 | 0.85× | 640 |

| M | evaluations |
|---:|---:|
| 257 | 7.02 |

| evaluations | M | band ns |
|---:|---:|---:|
| 8.95 | 1025 | 700 |
"""


def test_time_ratios_protocol_and_key_columns_where_timings_are_allowed(tmp_path):
    """nrest's rules: a ratio in a sentence about time (or to a named implementation) is a
    timing, as is the measurement protocol; a timing table's leading symbol columns are inputs.
    Ratios of other quantities, counts of results and a non-timing table's columns stay results."""
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "q.md").write_text(_RATIOS, encoding="utf-8")
    got = [(n.text, n.kind) for n in dn.find_numbers("docs/q.md", tmp_path, quotes=[])]
    assert got == [
        ("2", "timing"),  # the machine
        ("3", "timing"),  # protocol: medians of 3 rounds
        ("0", "timing"),  # the core the run was pinned to
        ("30", "timing"),  # best of 30 runs
        ("2000", "timing"),  # ... of 2000 calls
        ("0.59", "timing"),  # the sentence says "ran"
        ("0.39", "timing"),
        ("1.11", "timing"),
        ("1.0", "timing"),  # a range's first number, ratio to numba's (no time word)
        ("1.3", "timing"),
        ("0.99", "timing"),  # same sentence as a ratio to C
        ("1.08", "timing"),
        ("4", ""),  # a ratio of errors stays a result
        ("90", "reference"),
        ("2.2", ""),  # a ratio of bytes stays a result
        ("180", "reference"),
        ("8", ""),  # a count over runs is a result, not the protocol
        ("3", ""),  # no time word, no named implementation
        ("129", "input"),  # leading symbol columns of a timing table
        ("40", "input"),
        ("6.10", ""),
        ("0.85", "timing"),
        ("640", "timing"),
        ("257", ""),  # a table without timing columns: M stays a result
        ("7.02", ""),
        ("8.95", ""),
        ("1025", ""),  # a symbol column right of a result column is not a key
        ("700", "timing"),
    ]


_UNITS = """## Rates

Machine: the 2-core EPYC (32 kB L1D, 2445 MHz, 512-bit vectors), `benchmarks/bench_z.py`, core 1:
440 kHz from Python, 0.84 cycles per cell; 2.33 / 1.86 µs and 236, 300, 804 and 1400 ns (±30% run to run).
The error is ±0.5%. A 3 / 4 split of 16 cells.

## Elsewhere

It ran at 440 kHz.
"""


def test_rates_cycles_shared_units_spread_and_hardware_are_timings_where_allowed(tmp_path):
    """A rate (1/time), clock cycles, the numbers of a list sharing a time unit, the run-to-run
    spread and the hardware (cache, clock, vector width, core) are timings where timings are
    allowed; an error's ± and a list without a unit stay results, as does a rate elsewhere."""
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "u.md").write_text(_UNITS, encoding="utf-8")
    got = [(n.text, n.kind) for n in dn.find_numbers("docs/u.md", tmp_path, quotes=[])]
    assert got == [
        ("2", "timing"),
        ("32", "timing"),  # cache size
        ("2445", "timing"),  # clock
        ("512", "timing"),  # vector width
        ("1", "timing"),  # the core the run used
        ("440", "timing"),  # a rate of steps
        ("0.84", "timing"),  # cycles
        ("2.33", "timing"),  # a list sharing one unit
        ("1.86", "timing"),
        ("236", "timing"),  # its separating comma is no thousands comma (nperf's report)
        ("300", "timing"),
        ("804", "timing"),
        ("1400", "timing"),
        ("30", "timing"),  # the run-to-run spread
        ("0.5", ""),  # an error's tolerance is no timing
        ("3", ""),
        ("4", ""),
        ("16", ""),
        ("440", ""),  # no machine or script named here
    ]


_ISSUE = """## Numbers

The issue measured 3.2° there; the issue's 0.84° dip. Our run measured 0.5° (issue 23).

| issue's number | before (issue) | after |
|---|---|---|
| dip | 0.84° | 0.000° |
"""


def test_values_an_issue_printed_are_cited_like_literature(tmp_path):
    """nsma's request: a value the issue printed, cited for comparison, in prose or in a column
    headed "(issue)", is literature; our own values beside it and the issue's number stay."""
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "i.md").write_text(_ISSUE, encoding="utf-8")
    got = [(n.text, n.kind) for n in dn.find_numbers("docs/i.md", tmp_path, quotes=[])]
    assert got == [
        ("3.2", "literature"),
        ("0.84", "literature"),
        ("0.5", ""),  # this revision's value is a result
        ("23", "reference"),
        ("0.84", "literature"),
        ("0.000", ""),  # the "after" column is a result
    ]


def test_run_labels_are_references_but_run_counts_and_quantities_stay_results(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "r.md").write_text(
        "Run 1 (09:15) killed 31; run 2 killed 48 (runs 1 and 2). In 3 runs the run 5 s longer\n"
        "and a run 4× slower; Run 7 survived.\n",
        encoding="utf-8",
    )
    got = [(n.text, n.kind) for n in dn.find_numbers("docs/r.md", tmp_path, quotes=[])]
    assert got == [
        ("1", "reference"), ("09", "input"), ("15", "input"), ("31", ""), ("2", "reference"), ("48", ""),
        ("1", "reference"), ("2", "reference"),
        ("3", ""),  # a count of runs
        ("5", ""),  # a quantity after the word (no machine named here: an unchecked result)
        ("4", ""),
        ("7", "reference"),
    ]  # fmt: skip


def _write_run(path: Path, rows: list[tuple], **extra) -> None:
    keys = ("mutant", "file", "status", "seconds", "note")
    data = {"rows": [dict(zip(keys, r, strict=True), **extra) for r in rows]}
    path.write_text(json.dumps(data), encoding="utf-8")


def test_the_run_history_generators_print_the_records_as_the_tables_were_written(tmp_path):
    """tools/numbers_infra.py's generators of docs/testing.md's hand-kept run tables, against tables
    written out by hand from tiny records: a before/after pair, kills per group, one file's kills."""
    (tmp_path / "d").mkdir()
    _write_run(tmp_path / "d" / "one.json", [("a.x", "f.py", "killed", None, "t_f.py::t1"),
                                              ("a.y", "f.py", "survived", None, ""),
                                              ("b.z", "g.py", "survived", None, "")])  # fmt: skip
    _write_run(tmp_path / "d" / "two.json", [("a.y", "f.py", "killed", None, "t_o.py::t2"),
                                              ("b.z", "g.py", "survived", None, "")])  # fmt: skip
    got = dn.GENERATORS["mutants_before_after"](tmp_path, "d/one.json", "d/two.json")
    assert got == (
        "| mutant | file | pre-existing tests | with the oracle files | killed by |\n|---|---|---|---|---|\n"
        "| `a.x` | `f.py` | killed | killed | `t_f.py::t1` |\n"
        "| `a.y` | `f.py` | survived | killed | `t_o.py::t2` |\n"
        "| `b.z` | `g.py` | survived | survived | `` |\n\n"
        "3 mutants: 1 killed by the tests that existed before (run 1), 2 killed with the oracle files "
        "(run 2); 1 survived, 0 equivalent."
    )
    rows = [("a.x", "f.py", "killed", None, ""), ("a.y", "f.py", "survived", None, ""),
            ("b.z", "g.py", "equivalent", None, "")]  # fmt: skip
    _write_run(tmp_path / "d" / "g.json", rows, tests="t_f.py")
    assert dn.GENERATORS["mutant_groups"](tmp_path, "d/g.json") == (
        "| group | module test file | killed | survived |\n|---|---|---|---|\n"
        "| `a.*` | t_f.py | 1 | `a.y` |\n| `b.*` | t_f.py | 0 | - |"
    )
    _write_run(tmp_path / "d" / "k.json", [("a.x", "f.py", "killed", None, "t_o.py::t1"),
                                            ("b.z", "g.py", "timeout", None, "t_o.py::t3")])  # fmt: skip
    assert dn.GENERATORS["mutant_kills"](tmp_path, "d/k.json") == (
        "| mutant | file | killed by (t_o.py alone) |\n|---|---|---|\n"
        "| `a.x` | `f.py` | t1 |\n| `b.z` | `g.py` | t3 |"
    )
    _write_run(tmp_path / "d" / "k.json", [("a.x", "f.py", "survived", None, "t_o.py::")])
    with pytest.raises(ValueError, match="not every mutant was killed"):
        dn.GENERATORS["mutant_kills"](tmp_path, "d/k.json")


def test_a_processors_cpuid_and_microarchitecture_are_names_not_results(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "c.md").write_text(
        "An AMD EPYC (family 25 model 1, Zen 3) and a family 6, model 85, stepping 7 Xeon.\n"
        "A family of 3 models; model 2 fits 4 points; Zen 12 is no name.\n",
        encoding="utf-8",
    )
    got = [(n.text, n.kind) for n in dn.find_numbers("docs/c.md", tmp_path, quotes=[])]
    names = [("25", "reference"), ("1", "reference"), ("3", "reference"), ("6", "reference"),
             ("85", "reference"), ("7", "reference")]  # fmt: skip
    assert got == [*names, ("3", ""), ("2", ""), ("4", ""), ("12", "")]
