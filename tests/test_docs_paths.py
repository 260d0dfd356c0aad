"""The docs and the package cite nothing outside the repository.

A fresh clone has no ``shared/`` folder beside it: the dissertation is cited by its title
(J. A. McMahan, *Control Applications for Smart Systems Exhibiting Hysteretic
Nonlinearities*), its input sequences live in ``hemkit.signals``, its parameter sets in
``src/hemkit/presets`` and the C reference kernel in ``benchmarks/refkernel/``.
"""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: paths of the workspace the project was developed in, which a clone does not have
OUTSIDE = re.compile(r"shared/(?:seed|params|bench)\b|/work/|\binputs\.md\b|\.\./shared\b")
GENERATED = ("docs/_build", "docs/api", "docs/auto_examples")


def _files():
    for pattern in ("docs/**/*.md", "docs/**/*.py", "docs/**/*.rst", "src/**/*.py", "src/**/*.toml",
                    "src/**/*.md", "src/**/*.in", "examples/**/*.py", "benchmarks/**/*.py",
                    "benchmarks/**/*.md", "benchmarks/**/*.sh", "README.md", "CHANGELOG.md"):
        for path in ROOT.glob(pattern):
            rel = path.relative_to(ROOT).as_posix()
            if not rel.startswith(GENERATED):
                yield rel, path


def test_pattern_catches_each_kind_of_outside_path():
    for text in ("see `shared/seed/`", "(shared/params/inputs.md)", "shared/bench/refkernel",
                 "/work/shared/params/README.md", "# Copied from ../shared/params/x.toml", "(inputs.md)"):
        assert OUTSIDE.search(text), text
    for text in ("benchmarks/refkernel/", "src/hemkit/presets/pzt_90deg_smith2005.toml", "shared nodes",
                 "the seed's input set", "shared/ memory of the pool"):
        assert not OUTSIDE.search(text), text


def test_no_reference_to_files_outside_the_repository():
    hits = []
    files = list(_files())
    assert len(files) > 100  # the globs found the package, the guides and the examples
    for rel, path in files:
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if OUTSIDE.search(line):
                hits.append(f"{rel}:{n}: {line.strip()[:100]}")
    assert not hits, "references to files outside the repository:\n" + "\n".join(hits)
