"""Shared helpers of the benchmark scripts: machine description and the C reference run."""

from __future__ import annotations

import os
import platform
import re
import subprocess
from pathlib import Path

# The benchmarks keep the 512-bit vector preference of the measured ratios (hemkit makes it
# opt-in); set before any benchmark imports hemkit (they import this module first).
os.environ.setdefault("HEMKIT_PREFER_512", "1")


def _find_refkernel() -> Path:
    """The C reference's run.sh: $HEMKIT_REFKERNEL, else the copy shipped in benchmarks/refkernel."""
    env = os.environ.get("HEMKIT_REFKERNEL")
    if env:
        return Path(env)
    return Path(__file__).resolve().parent / "refkernel" / "run.sh"


REFKERNEL = _find_refkernel()


def machine() -> str:
    """One line: CPU model, cores, Python, numpy, numba versions."""
    import numba
    import numpy

    cpu = platform.processor() or "unknown CPU"
    try:
        text = Path("/proc/cpuinfo").read_text()
        m = re.search(r"model name\s*:\s*(.+)", text)
        cpu = m.group(1).strip() if m else cpu
        flags = "avx512f" in text
    except OSError:
        flags = False
    return (
        f"{cpu}, {os.cpu_count()} cores{' (AVX-512)' if flags else ''}, Python "
        f"{platform.python_version()}, NumPy {numpy.__version__}, numba {numba.__version__}"
    )


def clock_mhz() -> float | None:
    """The core clock /proc/cpuinfo reports [MHz] (None where it is not available)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("cpu mhz"):
                    return float(line.split(":")[1])
    except (OSError, ValueError):
        pass
    return None


def best_of(fn, repeats=5) -> float:
    """The shortest wall time [s] of ``repeats`` calls of ``fn``."""
    import time

    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def c_reference(grids, kernels=None, seconds=0.3, repeats=3) -> dict:
    """Run the shared C reference kernel; return {(ni, nc, kernel): ns_per_step}.

    Empty if the reference (or gcc) is not available on this machine.
    """
    if not REFKERNEL.exists():
        return {}
    args = ["bash", str(REFKERNEL), "-t", str(seconds), "-r", str(repeats)]
    for ni, nc in grids:
        args += ["-g", f"{ni},{nc}"]
    out = {}
    for k in kernels or [None]:
        try:
            res = subprocess.run(
                args + (["-k", k] if k else []), capture_output=True, text=True, timeout=600, check=True
            )
        except (OSError, subprocess.SubprocessError):
            return {}
        for line in res.stdout.splitlines():
            parts = line.split()
            if len(parts) >= 4 and not line.startswith("#") and "x" in parts[0]:
                ni, nc = (int(v) for v in parts[0].split("x"))
                out[(ni, nc, parts[1])] = float(parts[3])
    return out


def closed_loop_run_setup(doc: str):
    """Shared start of the closed-loop benchmarks: ``--grid``/``--repeats``, one core, warm kernels.

    Parses the arguments, pins the process to core 0 where the OS allows it, prints the machine
    and the warm-up time, and returns the parsed arguments.
    """
    import argparse
    import os
    import time

    import hemkit as hk

    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--grid", type=int, default=80)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    print(f"# machine: {machine()}")
    t0 = time.perf_counter()
    hk.warmup()
    print(f"# warmup (compile or cache load of every kernel): {time.perf_counter() - t0:.2f} s")
    return args
