"""
Composite adaptive control of unknown hysteresis
================================================

Chapter 5: a nanopositioning stage driven by a PZT actuator whose hysteresis is unknown.
The controller represents it by a mixture basis (9 weights) and adapts the weights online
while tracking a slow sinusoid; the composite law also feeds the prediction error back into
the adaptation. The stage and basis are those of the seed's sec. 5.4.1; the run is shorter
(24 pi instead of 192 pi) and on 2,000 points, and the grid is 16 x 32, so the weights are
still converging at its end: in this first eighth of the seed's run the composite law has
pulled the output onto the reference and the non-composite one has not yet
(``hemkit reproduce ch5`` runs the full case).
"""

import numpy as np

import hemkit as hk
from hemkit.controllers.adaptive import AdaptiveController, MixtureBasis, build_adaptive_model
from hemkit.loops.adaptive import SineReference, simulate_adaptive
from hemkit.plants import NanopositioningStage
from hemkit.plot import plot_adaptive_tracking, plot_weight_error

stage = NanopositioningStage(-8.1 / 1.5, -1.8 / 1.5, 1.0, 1.031e7, 1.0)  # a1, a2, b, ... (sec. 5.4.1)
basis = MixtureBasis(1.222e5, 0.4789, 7.581e5)
model = build_adaptive_model(stage, basis, grid=hk.GridParams(n_coercive=32, n_interaction=16))
alpha = beta = np.array([0.1, 0.1, 1.0])
true_w = basis.weights(alpha, beta)  # the "unknown" hysteresis
start_w = basis.weights(1.5 * alpha, 1.5 * beta)  # the controller's first guess
t = np.linspace(0.0, 24.0 * np.pi, 2000)  # s
ref = SineReference((0.05,), (0.1,))

runs = {}
for label, ctrl in [
    ("non-composite", AdaptiveController.noncomposite(0.1)),
    ("composite", AdaptiveController.composite(0.05, 0.05, 0.1)),
]:
    runs[label] = simulate_adaptive(ctrl, stage, model, basis, true_w, start_w, t, ref)
    err = runs[label].weight_error_norm
    print(f"{label}: weight error {err[0]:.3g} -> {err[-1]:.3g}")

fig1 = plot_adaptive_tracking(runs)
fig2 = plot_weight_error(runs)
