"""Count the public functions and classes whose docstrings have Examples and Raises sections.

Public means: a function or class defined in hemkit and named in the ``__all__`` of
``hemkit`` or of a public (not underscore-prefixed) module or subpackage, counted once however
many modules re-export it (the same set the API reference documents). A function "raises" when
its body (for a class: ``__init__``, ``__post_init__``, ``__new__`` or a classmethod
constructor) contains a ``raise`` statement of its own.

Usage (from the repository root)::

    PYTHONPATH=src python tools/docstring_stats.py            # the fractions
    PYTHONPATH=src python tools/docstring_stats.py --missing  # also list what lacks a section
"""

from __future__ import annotations

import argparse
import ast
import importlib
import inspect
import pkgutil
import textwrap

import hemkit


def public_objects() -> dict[str, object]:
    """Qualified name -> object of every public function and class (deduplicated)."""
    names = ["hemkit"] + [
        m.name
        for m in pkgutil.walk_packages(hemkit.__path__, "hemkit.")
        if not any(part.startswith("_") for part in m.name.split(".")[1:])
    ]
    found: dict[int, tuple[str, object]] = {}
    for modname in names:
        mod = importlib.import_module(modname)
        for name in getattr(mod, "__all__", ()):
            obj = getattr(mod, name, None)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            if not getattr(obj, "__module__", "").startswith("hemkit"):
                continue
            found.setdefault(id(obj), (f"{obj.__module__}.{obj.__qualname__}", obj))
    return dict(sorted(found.values()))


def has_section(obj, title: str) -> bool:
    """True if the numpydoc docstring of ``obj`` has the section ``title``."""
    doc = inspect.getdoc(obj) or ""
    return f"\n{title}\n{'-' * len(title)}" in f"\n{doc}"


def _raises_in(func) -> bool:
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    except (OSError, TypeError, SyntaxError):
        return False
    body = tree.body[0]
    stack = list(ast.iter_child_nodes(body))
    while stack:
        node = stack.pop()
        if isinstance(node, ast.Raise):
            return True
        if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef | ast.Lambda):
            stack.extend(ast.iter_child_nodes(node))
    return False


def raises(obj) -> bool:
    """True if the function (or the class's constructor) has a ``raise`` statement."""
    if inspect.isfunction(obj):
        return _raises_in(obj)
    for name in ("__init__", "__post_init__", "__new__"):
        f = vars(obj).get(name)
        if inspect.isfunction(f) and _raises_in(f):
            return True
    return False


def main(argv=None) -> None:
    """Print the counts (and, with ``--missing``, the names lacking each section)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--missing", action="store_true", help="list the objects lacking a section")
    args = parser.parse_args(argv)
    objs = public_objects()
    with_examples = [n for n, o in objs.items() if has_section(o, "Examples")]
    raising = [n for n, o in objs.items() if raises(o)]
    with_raises = [n for n in raising if has_section(objs[n], "Raises")]
    n = len(objs)
    print(f"public functions and classes: {n}")
    print(f"with an Examples section: {len(with_examples)} ({100 * len(with_examples) / n:.1f} %)")
    print(f"that raise: {len(raising)}; with a Raises section: {len(with_raises)} "
          f"({100 * len(with_raises) / max(len(raising), 1):.1f} %)")
    print(f"Raises sections in all: {sum(has_section(o, 'Raises') for o in objs.values())}")
    if args.missing:
        print("\nwithout Examples:", *[m for m in objs if m not in with_examples], sep="\n  ")
        print("\nraising without Raises:", *[m for m in raising if m not in with_raises], sep="\n  ")


if __name__ == "__main__":
    main()
