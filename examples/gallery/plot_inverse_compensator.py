"""
Inverse compensation
====================

Chapter 3's inverse: for each sample, the bounded bisection over the quantized inputs finds
the field whose one-step-ahead polarization is closest to the target, with at most
ceil(log2(M + 1)) model evaluations per step. :func:`hemkit.invert` inverts a whole target
series; :class:`hemkit.InverseCompensator` does the same one sample at a time. Feeding the
computed field back through the model reproduces the target to the quantization bound.
"""

import matplotlib.pyplot as plt
import numpy as np

import hemkit as hk

# 65 levels on [-2, 2] MV/m: 16 interaction nodes at the table step span +-4 sigma_I
levels = hk.InputParams(-2e6, 2e6, 65)
model = hk.Ferroelectric180.from_preset(
    "pzt_180deg_smith2005", grid=hk.GridParams(16, 16), dt=1e-4, table="shifted", input_set=levels
)
t = 1e-4 * np.arange(500)  # s, steps equal to model.dt
# a reachable target: the model's own response to a biased sinusoid
target = model.simulate(t, 0.4e6 + 1.2e6 * np.sin(2 * np.pi * 40 * t), initial_state="poled").polarization

resp = hk.invert(model, t, target, initial_state="poled")
field = resp.inputs  # V/m, shape (n_times,)
achieved = model.simulate(t, field, initial_state="poled").polarization

fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True, layout="constrained")
ax1.plot(t * 1e3, field / 1e6)
ax1.set(ylabel="computed field [MV/m]", title="inverse of a biased minor-loop target")
ax2.plot(t * 1e3, target, label="target")
ax2.plot(t * 1e3, achieved, "--", label="model(inverse(target))")
ax2.set(xlabel="time [ms]", ylabel="P [C/m$^2$]")
ax2.legend(loc="lower left")
print(f"max |P(inverse) - target| = {np.abs(achieved - target).max():.2e} C/m^2")
