"""Sphinx configuration of the hemkit documentation site.

Build (warnings are errors, as in CI)::

    python -m pip install ".[docs]"
    python -m sphinx -W --keep-going -b html docs docs/_build/html

The guide pages are the Markdown files of ``docs/`` (myst-parser); the API reference is
generated at build time from ``__all__`` of ``hemkit`` and of each public subpackage and
module (autosummary + numpydoc), so a name added to an ``__all__`` is documented without
editing this file; the gallery runs ``examples/gallery/plot_*.py`` (sphinx-gallery).
"""

from __future__ import annotations

import importlib
import inspect
import os
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(HERE / "_ext"))  # hemkit_gallery: the scraper of hemkit.plot figures
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))

import hemkit  # noqa: E402

project = "hemkit"
author = "hemkit developers"
copyright = "hemkit developers"  # noqa: A001 (Sphinx's configuration name)
release = version = hemkit.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "**.ipynb_checkpoints", "auto_examples/*.py", "auto_examples/*.ipynb"]
templates_path = ["_templates"]
html_theme = "pydata_sphinx_theme"
html_title = f"hemkit {release}"
html_theme_options = {"navigation_with_keys": False, "show_toc_level": 2}

# Markdown guides: heading anchors so "[x](guide.md#errors)" links resolve; $...$ maths
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

# API reference: autosummary writes one page per object; numpydoc renders the sections
autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "none"  # the numpydoc Parameters section carries types and units
autodoc_member_order = "bysource"
numpydoc_show_class_members = False  # the class template lists the members itself
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# Gallery: each example runs at build time on a small grid and draws its figure
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples" / "gallery"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "abort_on_example_error": True,
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    # ours first: it skips the pyplot figures, which are still open then
    "image_scrapers": ("hemkit_gallery.scrape_figures", "matplotlib"),
}

#: the API reference's pages, in the order an object is documented: an object exported by
#: several modules (``hemkit.Ferroelectric180`` is ``hemkit.models.Ferroelectric180``) gets
#: its page under the first one and a link from the others
API_MODULES = [
    ("hemkit.models", "Models and the model contract"),
    ("hemkit.grid", "Quadrature grids and densities"),
    ("hemkit.rates", "Transition-rate laws"),
    ("hemkit.tables", "Look-up tables"),
    ("hemkit.exact", "The exact periodic benchmark"),
    ("hemkit.inverse", "Inversion and compensators"),
    ("hemkit.plants", "Plants"),
    ("hemkit.controllers", "Controllers"),
    ("hemkit.loops", "Closed loops"),
    ("hemkit.uq", "Uncertainty quantification"),
    ("hemkit.calibrate", "Calibration"),
    ("hemkit.classical", "Classical baselines"),
    ("hemkit.params", "Parameters and presets"),
    ("hemkit.signals", "Input signals"),
    ("hemkit.io", "Reading and writing data"),
    ("hemkit.testing", "Contract checks for models"),
    ("hemkit.exceptions", "Exceptions and warnings"),
    ("hemkit.interop", "Interoperability"),
    ("hemkit.codegen", "Generated C"),
    ("hemkit.plot", "Plots"),
    ("hemkit.reproduce", "Reproducing the dissertation"),
    ("hemkit.cli", "Command line"),
    ("hemkit.bender", "SMA bender (compatibility module)"),
    ("hemkit.actuators", "Actuators (compatibility module)"),
    ("hemkit.loop", "Closed loop (compatibility module)"),
]


def _public_names(modname: str) -> list[str]:
    mod = importlib.import_module(modname)
    return sorted(getattr(mod, "__all__", ()), key=str.lower)


def _write_api_pages() -> None:
    """Write docs/api/<module>.rst from each module's ``__all__`` (generated, not committed)."""
    api = HERE / "api"
    api.mkdir(exist_ok=True)
    canonical: dict[int, str] = {}
    toc = []
    for modname, title in [*API_MODULES, ("hemkit", "The top-level namespace")]:
        mod = importlib.import_module(modname)
        own, linked, other = [], [], []
        for name in _public_names(modname):
            obj = getattr(mod, name)
            if inspect.ismodule(obj):
                other.append(f"- :doc:`{obj.__name__} <{obj.__name__}>`" if obj.__name__ in dict(
                    API_MODULES) else f"- ``{obj.__name__}``")
            elif inspect.isclass(obj) or callable(obj):
                if id(obj) in canonical:
                    linked.append(canonical[id(obj)])
                else:
                    canonical[id(obj)] = f"{modname}.{name}"
                    own.append(name)
            else:
                other.append(f"- ``{modname}.{name}`` ({type(obj).__name__})")
        lines = [f"``{modname}``: {title}", "=" * (len(modname) + len(title) + 6), "",
                 f".. automodule:: {modname}", "   :no-members:", "", f".. currentmodule:: {modname}", ""]
        if own:
            lines += [".. autosummary::", "   :toctree: generated", ""]
            lines += [f"   {n}" for n in own] + [""]
        if linked:
            lines += ["Also exported here (documented with their first module):", "",
                      ".. autosummary::", ""]
            # relative to the current module (Sphinx >= 7.4 warns on items that repeat it)
            lines += [f"   ~{n.removeprefix(modname + '.')}" for n in linked] + [""]
        if other:
            lines += ["Other public names:", "", *other, ""]
        text = "\n".join(lines)
        path = api / f"{modname}.rst"
        if not path.exists() or path.read_text() != text:  # unchanged pages are not rebuilt
            path.write_text(text)
        toc.append(modname)
    index = "\n".join([
        "API reference", "=============", "",
        "Every public name: the ``__all__`` of ``hemkit`` and of each public subpackage and module.",
        "An object exported by several modules is documented once, under the first module below.",
        "", ".. toctree::", "   :maxdepth: 1", "", *(f"   {m}" for m in toc), ""])
    path = api / "index.rst"
    if not path.exists() or path.read_text() != index:
        path.write_text(index)


_write_api_pages()

# hemkit's docstrings are plain-text maths in numpydoc layout: |x| is an absolute value and
# p_- a rate, which reStructuredText would read as a substitution and a link target, and
# (n, *shape) a shape, not emphasis. Escape just those constructs outside ``literals`` and
# doctest lines, before numpydoc parses.
_BAR = re.compile(r"(?<![\\\w`])\|(?=\S)")
_TRAILING_UNDERSCORE = re.compile(r"(?<=[A-Za-z0-9])_(?=[\s\-+,.;:)\]}/]|$)")
_LITERAL = re.compile(r"(``.+?``|`[^`]+`_?)")


#: a star-unpacked shape, "(n_basis, *weights.shape)", that no closing star follows
_UNPACK_STAR = re.compile(r"(?:(?<=\()|(?<=, ))\*(?=[A-Za-z_][^*]*$)")


def _escape_plain_maths(line: str) -> str:
    if line.lstrip().startswith((">>>", "...")):
        return line
    parts = _LITERAL.split(line)
    for i in range(0, len(parts), 2):  # even parts lie outside literals and roles
        text = _TRAILING_UNDERSCORE.sub(r"\\_", _BAR.sub(r"\\|", parts[i]))
        parts[i] = _UNPACK_STAR.sub(r"\\*", text)
    return "".join(parts)


def _process_docstring(app, what, name, obj, options, lines):
    lines[:] = [_escape_plain_maths(line) for line in lines]


def setup(app):
    """Register the docstring pre-processing ahead of numpydoc (priority < 500)."""
    app.connect("autodoc-process-docstring", _process_docstring, priority=100)
