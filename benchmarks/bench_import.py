"""Start-up cost of ``import hemkit`` and ``hemkit --version`` over Python's own start-up.

Usage: python benchmarks/bench_import.py [--repeats 15]

Each command runs in a fresh interpreter (``sys.executable``), the three commands
interleaved so a change in machine load hits them alike; the reported figure is the
median wall time minus the median of ``python -c pass``. The script also lists which heavy
modules (numba, scipy, matplotlib, hemkit.calibrate, hemkit.uq) each command leaves in
``sys.modules``: none should be there until used.

The package is taken from ``src/`` next to this script, or from ``--src PATH`` (e.g. an
exported older tree, to compare before/after in one run); PYTHONPATH is set for the children.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine  # noqa: E402

SRC = Path(__file__).resolve().parents[1] / "src"
HEAVY = ("numba", "scipy", "matplotlib", "hemkit.calibrate", "hemkit.uq")
#: the issue's budget over ``python -c pass`` [s]
BUDGET = 0.3

COMMANDS = {
    "python -c pass": ["-c", "pass"],
    "import hemkit": ["-c", "import hemkit"],
    "hemkit --version": ["-m", "hemkit", "--version"],
}

PROBE = (
    "import sys, json, runpy\n"
    "mods = {heavy!r}\n"
    "if {cli!r}:\n"
    "    sys.argv = ['hemkit', '--version']\n"
    "    try:\n"
    "        runpy.run_module('hemkit', run_name='__main__')\n"
    "    except SystemExit:\n"
    "        pass\n"
    "else:\n"
    "    import hemkit  # noqa: F401\n"
    "print(json.dumps([m for m in mods if m in sys.modules]))\n"
)


def _env(src: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(src)  # only this tree: not a hemkit from the caller's PYTHONPATH
    env.pop("PYTHONSTARTUP", None)
    env.pop("HEMKIT_PREFER_512", None)  # _common opts the kernel benchmarks in; time the user's default
    return env


def _time(args: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *args], env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def heavy_modules(cli: bool, env: dict) -> list[str]:
    """Heavy modules present after ``import hemkit`` (or ``hemkit --version``)."""
    code = PROBE.format(heavy=HEAVY, cli=cli)
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    """Run the benchmark and print a table; exit 1 if a budget is exceeded."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15, help="runs per command (median reported)")
    ap.add_argument("--src", type=Path, default=SRC, help="the src/ folder holding the hemkit to time")
    args = ap.parse_args(argv)
    env = _env(args.src.resolve())
    for cmd in COMMANDS.values():  # warm the file-system cache and the .pyc files
        _time(cmd, env)
    runs: dict[str, list[float]] = {k: [] for k in COMMANDS}
    for _ in range(args.repeats):
        for name, cmd in COMMANDS.items():
            runs[name].append(_time(cmd, env))
    med = {k: statistics.median(v) for k, v in runs.items()}
    base = med["python -c pass"]
    print(f"machine: {machine()}")
    print(f"hemkit from {args.src.resolve()}")
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}; {args.repeats} runs each")
    print(f"{'command':<20} {'median [s]':>11} {'over pass [s]':>14}  heavy modules imported")
    failed = False
    for name, t in med.items():
        over = t - base
        heavy = ""
        if name != "python -c pass":
            heavy = ", ".join(heavy_modules(name != "import hemkit", env)) or "none"
        flag = ""
        if name != "python -c pass" and over >= BUDGET:
            flag, failed = f"  (over the {BUDGET} s budget)", True
        print(f"{name:<20} {t:>11.3f} {over:>14.3f}  {heavy}{flag}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
