#!/usr/bin/env python
"""Side by side: the implicit coupling's first iterate y_k (hemkit's) against y_free + cb eps_k.

docs/control.md ("Tried and dropped") says that starting the seed's fixed-point iteration
y <- g(y) of an update at the extrapolated output y_free + cb eps_k (the next output if the
material strain stayed at its last value eps_k) instead of at the last output y_k saves no
iterations and changes the run. This script measures it on the seed's case (80 x 80 preset
grid, 5000 steps of 0.1 ms, sign law (4.13) with the seed's case 1 gains, control every 10
steps) in the Python engine, where the first iterate is one line of ``_update``: the variant
runs the same engine with ``out["y"][k]`` replaced by y_free + cb eps_k for the duration of the
update (restored afterwards, so the recorded output is the loop's own).

Prints, and returns from :func:`main`, the mean iterations per update of both, the compiled
loop's (the same as the Python engine's y_k start), and the largest output difference.

Run: PYTHONPATH=src python tools/smc_first_iterate.py [--steps 5000]
"""

from __future__ import annotations

import argparse
import contextlib
import warnings

import numpy as np


@contextlib.contextmanager
def first_iterate_extrapolated():
    """Patch the Python engine so an update's iteration starts at y_free + cb eps_k."""
    from hemkit.loops import _python_engine as eng

    original = eng._update

    def update(k, y_free, cb, out, *args):
        y_k = out["y"][k]
        out["y"][k] = y_free + cb * out["eps"][k]
        try:
            return original(k, y_free, cb, out, *args)
        finally:
            out["y"][k] = y_k

    eng._update = update
    try:
        yield
    finally:
        eng._update = original


def main(steps: int = 5000) -> dict[str, float]:
    """Run the seed's case three ways; return the iteration counts and the output difference."""
    import hemkit as hk
    from hemkit.loops.sliding_mode import build_sliding_mode_models, simulate_closed_loop
    from hemkit.reproduce import ch4

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        plant, inv, rod = build_sliding_mode_models(dt=ch4.DT, control_every=ch4.N_EVERY)
    t, yd, dyd = ch4._reference(False, n_steps=steps)

    def run(engine):
        ctrl = hk.SlidingModeController(
            rod, lam=ch4.SEED["lam"], eta=ch4.SEED["eta"], e_max=ch4.SEED["e_max"][0]
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", hk.HemkitWarning)  # the seed's troughs saturate
            return simulate_closed_loop(plant, rod, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv,
                                        control_every=ch4.N_EVERY, engine=engine)  # fmt: skip

    compiled = run("auto")
    python = run("python")
    with first_iterate_extrapolated():
        variant = run("python")
    out = {
        "iterations_compiled": compiled.iteration_stats()["mean"],
        "iterations_python": python.iteration_stats()["mean"],
        "iterations_extrapolated": variant.iteration_stats()["mean"],
        "max_abs_dy_python_vs_compiled": float(np.abs(python.outputs - compiled.outputs).max()),
        "max_abs_dy_extrapolated": float(np.abs(variant.outputs - python.outputs).max()),
        "cycled_extrapolated": float(variant.n_cycled),
    }
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000)
    for key, value in main(ap.parse_args().steps).items():
        print(f"{key}: {value:.6g}")
