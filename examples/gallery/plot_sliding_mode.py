"""
Sliding mode control of a PZT rod
=================================

Chapter 4's sampled-data loop: a 90-degree PZT rod (the plant, with its own HEM material
model) is driven through an inverse compensator by a sliding-mode controller that updates
every 10 plant steps. The strain follows a 10 Hz sinusoidal reference; the closed loop
reports the tracking error and the inversion error it incurred. A 16 x 16 grid keeps the
example fast; the seed's case uses the preset's 80 x 80 grid (``hemkit reproduce ch4``).
"""

import numpy as np

import hemkit as hk
from hemkit.loops import build_sliding_mode_models, simulate_closed_loop
from hemkit.plot import plot_tracking

plant, inverse_model, rod = build_sliding_mode_models(dt=1e-4, control_every=10, grid=hk.GridParams(16, 16))
t = 1e-4 * np.arange(1000)  # s: 0.1 s of the seed's 10 Hz case
yd = 1e-4 * np.sin(20 * np.pi * t) + 4e-4  # strain reference (0.04 % offset)
ctrl = hk.SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.56184)
loop = simulate_closed_loop(
    plant, rod, ctrl, t, yd, inverse_model=inverse_model, coupling="explicit",
    reference_derivative=1e-4 * 20 * np.pi * np.cos(20 * np.pi * t),
)

fig = plot_tracking([("sliding mode, 10 Hz", loop)])
rms = loop.chatter()["rms_tracking_error"]
print(f"rms tracking error {rms:.2e}, max inversion error {loop.max_abs_inversion_error:.2e} (strain)")
