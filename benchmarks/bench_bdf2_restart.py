"""Cost and accuracy of the switching-aware BDF2 against BDF2 and implicit Euler.

Prints, per method, the time per step of the direct-rate 180-degree loop on the shipped
80 x 80 PZT grid (athermal and thermal rates) and the mean relative error on the seed's exact
benchmark (10 Hz, h = 2T/1000). Run: ``python benchmarks/bench_bdf2_restart.py``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import hemkit as hk  # noqa: E402
from hemkit import exact as ex  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine  # noqa: E402

METHODS = ("implicit_euler", "bdf2", "bdf2_restart")


def per_step(method: str, rates: str, n: int = 2000, repeats: int = 5) -> float:
    p = hk.load_preset("pzt_180deg_smith2005")
    m = hk.Ferroelectric180.from_preset(p, rates=rates, method=method)
    t = 1e-4 * np.arange(n + 1)
    u = 1.8e6 * np.sin(2 * np.pi * 10 * t)
    m.simulate(t[:3], u[:3])
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        m.simulate(t, u, "poled")
        best = min(best, time.perf_counter() - t0)
    return best / n


def benchmark_error(method: str) -> float:
    grid = ex.benchmark_grid(201)
    m = hk.Ferroelectric180(hk.Ferro180Material(1.0, 1.0, 0.05), None, grid, rates="athermal", method=method)
    t = np.linspace(0.0, 0.3, 3001)
    xe = ex.exact_periodic_fraction(t, grid.interaction_nodes, 5.0, 10.0, 0.1, 0.05)
    exact = grid.interaction_weights @ xe
    num = m.simulate(t, ex.triangle_wave(t, 10.0, 0.1), initial_state=xe[:, 0][:, None]).integrals[0]
    return float(np.mean(np.abs(num - exact)[1:] / np.abs(exact[1:])))


def main() -> None:
    print(machine())
    head = f"{'method':<16} {'athermal us/step':>17} {'thermal us/step':>16}"
    print(head + f" {'benchmark mean rel. error':>26}")
    for meth in METHODS:
        a = per_step(meth, "athermal") * 1e6
        th = per_step(meth, "thermal") * 1e6
        print(f"{meth:<16} {a:>17.1f} {th:>16.1f} {benchmark_error(meth):>26.3e}")


if __name__ == "__main__":
    main()
