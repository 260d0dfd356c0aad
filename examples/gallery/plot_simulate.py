"""
Simulate a PZT actuator
=======================

The 180-degree ferroelectric model of Chapter 2 (thermal transition rates) on a
16 x 16 grid, driven by a decaying sinusoidal field from a depoled start: the
polarization traces the major loop and then nested minor loops.
"""

import matplotlib.pyplot as plt
import numpy as np

import hemkit as hk

model = hk.Ferroelectric180.from_preset("pzt_180deg_smith2005", grid=hk.GridParams(16, 16))
t = np.arange(0.0, 3.0, 2e-3)  # s
field = 2e6 * np.exp(-t / 1.5) * np.sin(2 * np.pi * 2 * t)  # V/m
resp = model.simulate(t, field, initial_state="depoled")

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.5), layout="constrained")
ax1.plot(t, resp.polarization)
ax1.set(xlabel="time [s]", ylabel="polarization P [C/m$^2$]", title="time series")
ax2.plot(field / 1e6, resp.polarization)
ax2.set(xlabel="field E [MV/m]", ylabel="P [C/m$^2$]", title="hysteresis loops")
print(f"largest |P| = {np.abs(resp.polarization).max():.3f} C/m^2")
