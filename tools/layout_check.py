"""Layout checks on a source tree: module length, function length, import cycles, kind strings.

Usage: python tools/layout_check.py [SRC] [--max-module 600] [--max-function 100]

Reads the package below ``SRC`` (default: ``src/`` next to this folder) as text with
:mod:`ast`; nothing is imported or run. Four checks, each a list of findings:

``module``
    a module with more than ``--max-module`` lines. Modules in ``_kernels/`` are exempt
    (compiled code is split by equation, not by size).
``function``
    a function or method spanning more than ``--max-function`` lines (``def`` to its last
    line, decorators and docstring included), unless it lives in ``_kernels/`` or its
    docstring says why in a paragraph starting ``Long by design:``.
``cycle``
    a strongly connected component of the import graph of more than one module. Every
    ``import``/``from ... import`` counts, the function-level (deferred) ones too, and
    importing ``a.b.c`` also imports the packages ``a`` and ``a.b`` (except those that
    contain the importing module: they are imported before it, whatever it imports).
``kind``
    a comparison of something named ``kind`` with a model-kind string literal (the kinds of
    ``models/registry.py``) outside ``models/``: code outside ``models/`` asks the model
    through its contract hooks instead.

Exit status 1 when anything is found (each finding one line ``check path:line message``),
0 otherwise; the test ``tests/test_layout.py`` runs :func:`check` on ``src/``.
"""

from __future__ import annotations

import argparse
import ast
import sys
from dataclasses import dataclass
from pathlib import Path

#: the house's limits (issue 21)
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 100
#: the docstring paragraph that exempts a long function
LONG_MARKER = "Long by design:"


@dataclass(frozen=True)
class Finding:
    """One layout finding: which check, where, and what."""

    check: str
    path: str
    line: int
    message: str

    def __str__(self) -> str:
        return f"{self.check} {self.path}:{self.line} {self.message}"


def _modules(src: Path) -> dict[str, Path]:
    """Dotted module name -> file, for every ``*.py`` below ``src`` (packages as ``a.b``)."""
    out = {}
    for path in sorted(src.rglob("*.py")):
        parts = list(path.relative_to(src).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if parts:
            out[".".join(parts)] = path
    return out


def _is_kernel(name: str) -> bool:
    return "._kernels" in f".{name}" or name.split(".")[-1] == "_kernels"


def _long_functions(tree: ast.AST, max_lines: int):
    for node in ast.walk(tree):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        start = min([node.lineno] + [d.lineno for d in node.decorator_list])
        n = node.end_lineno - start + 1
        if n > max_lines and LONG_MARKER not in (ast.get_docstring(node) or ""):
            yield node.lineno, f"function {node.name} has {n} lines (> {max_lines})"


def _imports(name: str, is_package: bool, tree: ast.AST, known: set[str]) -> set[str]:
    """The known modules ``name`` imports (with their parent packages)."""
    package = name if is_package else name.rpartition(".")[0]
    targets: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            targets.add(mod)
            targets.update(f"{mod}.{a.name}" for a in node.names)  # ``from pkg import submodule``
    own = name.split(".")
    ancestors = {".".join(own[:i]) for i in range(1, len(own))}  # imported before ``name`` itself
    out = set()
    for t in targets:
        parts = t.split(".")
        out.update(".".join(parts[:i]) for i in range(1, len(parts) + 1))
    out &= known
    out -= ancestors
    out.discard(name)
    return out


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    comps: list[list[str]] = []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        comps.append(sorted(comp))
    return comps


def _model_kinds(modules: dict[str, Path]) -> set[str]:
    """The kind strings registered in ``models/registry.py`` (the keys of ``_MODELS``)."""
    path = next((p for n, p in modules.items() if n.endswith("models.registry")), None)
    if path is None:
        return set()
    for node in ast.walk(ast.parse(path.read_text())):
        target = getattr(node, "target", None) or (getattr(node, "targets", None) or [None])[0]
        if isinstance(target, ast.Name) and target.id == "_MODELS" and isinstance(node.value, ast.Dict):
            return {k.value for k in node.value.keys if isinstance(k, ast.Constant)}
    return set()


def _names_kind(node: ast.AST) -> bool:
    return any(
        (isinstance(n, ast.Name) and "kind" in n.id) or (isinstance(n, ast.Attribute) and "kind" in n.attr)
        for n in ast.walk(node)
    )


def _strings(node: ast.AST) -> set[str]:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return {node.value}
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return {e.value for e in node.elts if isinstance(e, ast.Constant) and isinstance(e.value, str)}
    return set()


def _kind_comparisons(tree: ast.AST, kinds: set[str]):
    for node in ast.walk(tree):
        if not isinstance(node, ast.Compare):
            continue
        sides = [node.left, *node.comparators]
        found = set().union(*(_strings(s) for s in sides)) & kinds
        if found and any(_names_kind(s) for s in sides):
            yield node.lineno, f"compares a kind with {sorted(found)} outside models/"


def check(
    src: Path | str, *, max_module: int = MAX_MODULE_LINES, max_function: int = MAX_FUNCTION_LINES
) -> list[Finding]:
    """Run the four layout checks on the package tree below ``src``.

    Parameters
    ----------
    src : path
        The folder holding the top-level package(s), e.g. ``src``.
    max_module, max_function : int
        Line limits for a module and for a function.

    Returns
    -------
    list of Finding
        Empty when the layout keeps the rules.
    """
    src = Path(src)
    modules = _modules(src)
    trees = {name: ast.parse(path.read_text(), str(path)) for name, path in modules.items()}
    kinds = _model_kinds(modules)
    findings: list[Finding] = []
    graph = {}
    for name, path in modules.items():
        rel = str(path.relative_to(src))
        tree = trees[name]
        graph[name] = _imports(name, path.name == "__init__.py", tree, set(modules))
        if _is_kernel(name):
            continue
        n_lines = len(path.read_text().splitlines())
        if n_lines > max_module:
            findings.append(Finding("module", rel, 1, f"{n_lines} lines (> {max_module})"))
        findings += [Finding("function", rel, ln, msg) for ln, msg in _long_functions(tree, max_function)]
        if ".models" not in f".{name}":
            findings += [Finding("kind", rel, ln, msg) for ln, msg in _kind_comparisons(tree, kinds)]
    for comp in _cycles(graph):
        first = modules[comp[0]].relative_to(src)
        findings.append(Finding("cycle", str(first), 1, "import cycle: " + " -> ".join(comp)))
    return findings


def rooms(src: Path | str) -> dict[str, set[str]]:
    """Which other top-level rooms (subpackages and modules of the package) each room imports.

    Counts every import, deferred ones included; used to keep the package tree of
    docs/guide.md true (``python tools/layout_check.py --rooms``).
    """
    src = Path(src)
    modules = _modules(src)
    out: dict[str, set[str]] = {}
    for name, path in modules.items():
        if "." not in name:
            continue
        imports = _imports(name, path.name == "__init__.py", ast.parse(path.read_text()), set(modules))
        room = name.split(".")[1]
        out.setdefault(room, set()).update(
            i.split(".")[1] for i in imports if "." in i and i.split(".")[1] != room
        )
    return out


def main(argv=None) -> int:
    """Command line: print the findings, one a line; exit status 1 if there are any."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src", nargs="?", default=str(Path(__file__).resolve().parents[1] / "src"))
    ap.add_argument("--max-module", type=int, default=MAX_MODULE_LINES)
    ap.add_argument("--max-function", type=int, default=MAX_FUNCTION_LINES)
    ap.add_argument("--rooms", action="store_true", help="print which rooms each room imports, and exit")
    args = ap.parse_args(argv)
    if args.rooms:
        for room, deps in sorted(rooms(args.src).items()):
            print(f"{room:14s} {', '.join(sorted(deps)) or '-'}")
        return 0
    findings = check(args.src, max_module=args.max_module, max_function=args.max_function)
    for f in findings:
        print(f)
    print(f"{len(findings)} finding(s)")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
