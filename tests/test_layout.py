"""tools/layout_check.py: the package layout rules, checked on src/ and on small synthetic trees."""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("layout_check", ROOT / "tools" / "layout_check.py")
layout = importlib.util.module_from_spec(_spec)
sys.modules["layout_check"] = layout
_spec.loader.exec_module(layout)

#: findings in modules other engineers are splitting this round (owner in the comment); a new
#: finding anywhere else fails. Keyed by (check, path, function or '' for a module).
KNOWN = {
    ("function", "hemkit/inverse/rate_limited.py", "invert_rate_limited"),  # sma
    ("function", "hemkit/reproduce/ch3_sma.py", "fig_3_14_17"),  # sma
    ("function", "hemkit/reproduce/ch4.py", "figs_4_1_to_4_5"),  # repro
}


def _key(f):
    name = f.message.split()[1] if f.check == "function" else ""
    return (f.check, f.path, name)


def test_src_keeps_the_layout_rules():
    """No module over 600 lines, no function over 100 (unless argued), no cycle, no kind string."""
    findings = layout.check(ROOT / "src")
    new = [str(f) for f in findings if _key(f) not in KNOWN]
    assert new == [], "\n".join(new)
    assert not [f for f in findings if f.check in ("cycle", "kind")]


def _write(root: Path, rel: str, text: str) -> None:
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def _function(name: str, n_lines: int, doc: str = "") -> str:
    """A function spanning exactly ``n_lines`` lines (def, docstring line, body)."""
    body = [f"def {name}():", f'    """{doc or "x"}"""'] + ["    a = 1"] * (n_lines - 3) + ["    return a"]
    return "\n".join(body) + "\n"


def test_checker_counts_lines_at_both_sides_of_the_limits(tmp_path):
    _write(tmp_path, "pkg/__init__.py", "")
    _write(tmp_path, "pkg/ok.py", "\n".join(["x = 1"] * 10) + "\n")
    _write(tmp_path, "pkg/long.py", "\n".join(["x = 1"] * 11) + "\n")
    _write(tmp_path, "pkg/funcs.py", _function("fits", 8) + "\n\n" + _function("too_long", 9))
    _write(tmp_path, "pkg/argued.py", _function("argued", 9, "Long by design: one loop."))
    _write(tmp_path, "pkg/_kernels/k.py", "\n".join(["x = 1"] * 30) + "\n" + _function("kern", 20))
    found = {(f.check, f.path, f.message) for f in layout.check(tmp_path, max_module=10, max_function=8)}
    assert found == {
        ("module", "pkg/long.py", "11 lines (> 10)"),
        ("module", "pkg/funcs.py", "19 lines (> 10)"),  # 8 + 2 blank + 9
        ("function", "pkg/funcs.py", "function too_long has 9 lines (> 8)"),
    }


def test_checker_finds_cycles_but_not_a_package_importing_its_own_modules(tmp_path):
    _write(tmp_path, "pkg/__init__.py", "from .a import f\n")
    _write(tmp_path, "pkg/a.py", "from . import b\n\ndef f():\n    from .b import g\n")
    _write(tmp_path, "pkg/b.py", "def g():\n    from .c import h\n")
    _write(tmp_path, "pkg/c.py", "import pkg.a\n")  # a -> b -> c -> a: a cycle through deferred imports
    _write(tmp_path, "pkg/d.py", "from .a import f\n")  # d -> a (and pkg, its own ancestor): no cycle
    cycles = [f.message for f in layout.check(tmp_path) if f.check == "cycle"]
    assert cycles == ["import cycle: pkg.a -> pkg.b -> pkg.c"]
    _write(tmp_path, "pkg/c.py", "def h():\n    pass\n")
    assert [f for f in layout.check(tmp_path) if f.check == "cycle"] == []


def test_checker_finds_model_kind_comparisons_outside_models(tmp_path):
    _write(tmp_path, "pkg/models/registry.py", '_MODELS = {"ferro180": "m:A", "sma": "m:B"}\n')
    _write(tmp_path, "pkg/models/ferro.py", 'ok = preset.kind == "sma"\n')  # inside models/: allowed
    lines = ['a = p.kind == "sma"', 'b = kind in ("ferro180", "x")', 'c = term.kind == "offset"',
             'd = name == "sma"']  # fmt: skip
    _write(tmp_path, "pkg/cli.py", "\n".join(lines) + "\n")  # only a and b compare a kind with a model kind
    found = sorted((f.path, f.line) for f in layout.check(tmp_path) if f.check == "kind")
    assert found == [("pkg/cli.py", 1), ("pkg/cli.py", 2)]


def test_rooms_import_only_what_the_house_rules_allow():
    """Models ask nothing of plants, loops, controllers, the inverse or calibration; plants no
    controller or loop; plot only matplotlib (and exceptions, _lazy); kernels nothing of hemkit."""
    deps = layout.rooms(ROOT / "src")
    assert not deps["models"] & {"plants", "loops", "controllers", "inverse", "calibrate", "cli"}
    assert not deps["plants"] & {"controllers", "loops", "cli"}
    assert deps["plot"] <= {"exceptions", "_lazy"}  # _lazy: the lazy namespace every room may use
    assert deps["_kernels"] == set()
    assert "cli" not in set().union(*(d for r, d in deps.items() if r not in ("cli", "__main__")))


def test_rooms_sees_deferred_imports_between_rooms(tmp_path):
    _write(tmp_path, "pkg/__init__.py", "")
    _write(tmp_path, "pkg/a/__init__.py", "from . import x\n")
    _write(tmp_path, "pkg/a/x.py", "def f():\n    from ..b.y import g\n")
    _write(tmp_path, "pkg/b/__init__.py", "")
    _write(tmp_path, "pkg/b/y.py", "from ..c import h\n")
    _write(tmp_path, "pkg/c.py", "")
    assert layout.rooms(tmp_path) == {"a": {"b"}, "b": {"c"}, "c": set()}


def test_moved_names_resolve_to_their_new_home_and_unknown_names_still_fail():
    """hemkit._lazy.moved: the old import paths of names moved in issue 21 give the new objects."""
    import pytest

    import hemkit.controllers as controllers
    import hemkit.controllers.adaptive as adaptive
    from hemkit.loops import adaptive as loop
    from hemkit.plants import stage

    assert controllers.simulate_adaptive is loop.simulate_adaptive
    assert adaptive.AdaptiveStage is stage.AdaptiveStage
    assert adaptive.regressor_gram is loop.regressor_gram
    with pytest.raises(AttributeError, match="'hemkit.controllers.adaptive' has no attribute 'nothing'"):
        adaptive.nothing  # noqa: B018
