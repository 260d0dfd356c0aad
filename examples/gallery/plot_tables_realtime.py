"""
Look-up tables and the real-time stepper
========================================

For kHz-MHz loops the model quantizes its input to M levels and reads the per-cell
switching from a look-up table (Chapter 3). :class:`hemkit.TableStepper` then advances the
state one sample at a time through one compiled call, as a controller would. Here the
stepper follows a sinusoid sample by sample, and the result is compared with the batch
``simulate`` of the same table model (they share one kernel).
"""

import matplotlib.pyplot as plt
import numpy as np

import hemkit as hk

# 65 levels on [-2, 2] MV/m: 16 interaction nodes at the table step span +-4 sigma_I
levels = hk.InputParams(-2e6, 2e6, 65)
model = hk.Ferroelectric180.from_preset(
    "pzt_180deg_smith2005", grid=hk.GridParams(16, 16), dt=1e-3, table="shifted", input_set=levels
)
t = 1e-3 * np.arange(1000)  # s, one step per sample
field = 1.8e6 * np.sin(2 * np.pi * 2 * t)  # V/m

stepper = hk.TableStepper(model, "poled")
streamed = np.array([stepper.step(e) for e in field[1:]])  # one call per sample
batch = model.simulate(t, field, initial_state="poled").polarization

diff = np.abs(streamed - batch[1:]).max()  # C/m^2

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.5), layout="constrained")
ax1.plot(field / 1e6, batch, label="simulate (batch)")
ax1.plot(field[1:] / 1e6, streamed, "--", label="TableStepper.step")
ax1.set(xlabel="field E [MV/m]", ylabel="P [C/m$^2$]", title="table model, 16 x 16 grid")
ax1.legend(loc="upper left")
ax2.plot(t, batch, label="simulate (batch)")
ax2.plot(t[1:], streamed, "--", label="TableStepper.step")
ax2.set(xlabel="time [s]", ylabel="P [C/m$^2$]", title=f"max |stream - batch| = {diff:.1e} C/m$^2$")
print(f"largest difference stream - batch: {diff:.1e} C/m^2")
