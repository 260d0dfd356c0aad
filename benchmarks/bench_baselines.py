"""Classical baselines (PI, GPI, Preisach) against the HEM and the C reference kernel.

Prints, for the machine it runs on, ns per forward step (``simulate``) and per inverse step
of the PI operator (exact inverse PI and bisection), the generalised PI (bisection) and the
discrete Preisach model (O(memory) Everett form; bisection inverse), next to hemkit's
table-driven 180-degree HEM at 40x40 and the shared C reference kernel (``fwd180_shift``,
``inv180_shift`` at 40x40, measured in this run) as the speed limit of one HEM step.
Input: a decaying 1000-steps-per-period sine on [-2, 2] MV/m, as the C kernel's.

Run: python benchmarks/bench_baselines.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_of, c_reference, machine  # noqa: E402

import hemkit as hk  # noqa: E402
from hemkit.classical import Envelope, PrandtlIshlinskii, PreisachModel  # noqa: E402
from hemkit.tables import QuantizedInputs  # noqa: E402

E = 2e6


def signal(steps):
    k = np.arange(steps + 1)
    u = E * np.sin(2 * np.pi * k / 1000) * (1 - 0.7 * k / steps)
    return 1e-4 * k, u


def pi_model(n, generalized=False):
    r = np.arange(1, n + 1) * 2 * E / (2 * (n + 1))
    w = 1e-7 * np.exp(-(((r - 0.75e6) / 0.35e6) ** 2))
    env = Envelope(1.2 * E, 1 / (1.2 * E)) if generalized else None
    return PrandtlIshlinskii(
        r, w, linear_weight=5e-8, input_range=(-E, E), loading_envelope=env, unloading_envelope=env
    )


def preisach_model(n):
    mu = PreisachModel(np.tril(np.ones((n, n))), (-E, E))
    a, b = mu.alpha, mu.beta
    dens = np.exp(-0.5 * (((a - b) / 2 - 0.75e6) / 0.25e6) ** 2 - 0.5 * (((a + b) / 2) / 0.3e6) ** 2)
    return PreisachModel(0.4 * dens / dens.sum(), (-E, E), linear_weight=5e-8)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})  # the C reference pins itself to core 0 (run.sh)
    warnings.filterwarnings("ignore", category=hk.HemkitWarning)
    print(f"# machine: {machine()}; pinned to core 0 like the C reference")
    print(f"# warmup (compile or load every hemkit kernel): {hk.warmup():.2f} s")
    steps = 20_000 if args.quick else 100_000
    t, u = signal(steps)
    ref = c_reference([(40, 40)], ["fwd180_shift", "inv180_shift"], seconds=0.3, repeats=3)

    rows = []
    for label, m in (
        ("PI, 12 plays", pi_model(12)),
        ("PI, 50 plays", pi_model(50)),
        ("GPI (tanh envelope), 12 plays", pi_model(12, True)),
        ("Preisach, 16 cells (136 relays)", preisach_model(16)),
        ("Preisach, 64 cells (2080 relays)", preisach_model(64)),
    ):
        m.simulate(t[:3], u[:3])
        fwd = best_of(lambda m=m: m.simulate(t, u), 5) / steps * 1e9
        y = m.simulate(t, u).outputs[0]
        ni = min(steps, 20_000)
        m.invert(t[:3], y[:3], n_levels=257)
        inv = best_of(lambda m=m, y=y, ni=ni: m.invert(t[:ni], y[:ni], n_levels=257), 3) / ni * 1e9
        extra = ""
        if isinstance(m, PrandtlIshlinskii) and m.has_exact_inverse:
            im, s0 = m.inverse(), m.inverse_state(m.step(0.0, m.initial_state())[1])
            im.simulate(t[:3], y[:3], initial_state=s0)
            exact = best_of(lambda im=im, s0=s0, y=y: im.simulate(t, y, initial_state=s0), 5) / steps * 1e9
            extra = f"{exact:.0f}"
        mem = ""
        if isinstance(m, PreisachModel):
            mem = str(m.simulate(t, u).final_state.length)
        s = m.initial_state()
        m.step(0.0, s)
        k = 2000

        def stream(m=m, s=s, k=k):
            st = s
            for v in u[1 : k + 1]:
                _, st = m.step(v, st)

        per_call = best_of(stream, 3) / k * 1e6
        rows.append((label, m.n_parameters, fwd, inv, extra, mem, per_call))

    q = QuantizedInputs(-E, E, 257)
    hem = hk.Ferroelectric180.from_preset(grid=hk.GridParams(40, 40), dt=1e-4, table="shifted", input_set=q)
    hem.simulate(t[:3], u[:3])
    hfwd = best_of(lambda: hem.simulate(t, u), 5) / steps * 1e9
    yh = hem.simulate(t, u).outputs[0]
    ni = min(steps, 20_000)
    hinv = best_of(lambda: hk.invert(hem, t[:ni], yh[:ni]), 3) / ni * 1e9

    print(f"\n## ns per step ({steps} forward steps; inverse over 257 levels on {min(steps, 20_000)} steps)")
    print(
        "| model | fitted numbers | forward ns/step | bisection inverse ns/step | exact inverse ns/step "
        "| memory length | model.step µs/call |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|")
    for label, npar, fwd, inv, extra, mem, per_call in rows:
        print(
            f"| {label} | {npar} | {fwd:.0f} | {inv:.0f} | {extra or '—'} | {mem or '—'} | {per_call:.1f} |"
        )
    cf, ci = ref.get((40, 40, "fwd180_shift")), ref.get((40, 40, "inv180_shift"))
    # the classical rows' n_parameters count their output offset; the HEM's 7 material and density
    # numbers (hemkit calibrate's default fit) do not, so the offset is named
    print(f"| HEM 180° 40x40, shifted table (hemkit) | 7 + offset | {hfwd:.0f} | {hinv:.0f} | — | — | — |")
    if cf:
        print(f"| HEM 180° 40x40, C reference kernel | — | {cf:.0f} | {ci:.0f} | — | — | — |")
        print(
            "\nRatios to the C reference HEM step (the limit of a HEM step on this machine): "
            + ", ".join(
                f"{label} {fwd / cf:.3f}x forward, {inv / ci:.3f}x inverse" for label, _, fwd, inv, *_ in rows
            )
            + "."
        )
    else:
        print("\n(C reference not available on this machine: no ratios)")


if __name__ == "__main__":
    main()
