"""
Classical baselines: Prandtl-Ishlinskii and Preisach
====================================================

The classical phenomenological models fitted to the same data as the HEM: here the data are
the 180-degree HEM's own polarization under a decaying field, and a Prandtl-Ishlinskii
operator (play operators, non-negative least squares on 12 thresholds) and a Preisach model
(16 cells) are identified from it. The PI operator is symmetric, so it cannot follow the
HEM's asymmetric minor loops as closely as the Preisach model.
"""

import matplotlib.pyplot as plt
import numpy as np

import hemkit as hk
from hemkit.classical import fit_pi, fit_preisach

hem = hk.Ferroelectric180.from_preset("pzt_180deg_smith2005", grid=hk.GridParams(16, 16))
t = np.linspace(0.0, 3.0, 1501)  # s
u = 2e6 * np.exp(-t / 2.0) * np.sin(2 * np.pi * 2 * t)  # V/m
y = hem.simulate(t, u, initial_state="depoled").polarization  # C/m^2

pi_fit = fit_pi(u, y, initial_state="virgin")
pre_fit = fit_preisach(u, y, n_cells=16, smoothness=1e-4, initial_state="negative")

fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
ax.plot(u / 1e6, y, "k", lw=2, label="HEM (data)")
for label, f, start in [("Prandtl-Ishlinskii", pi_fit, "virgin"), ("Preisach", pre_fit, "negative")]:
    y_fit = f.model.simulate(t, u, initial_state=start).outputs[0]  # the fit's start state
    ax.plot(u / 1e6, y_fit, "--", label=f"{label}: rms {f.rms_percent:.1f} %")
    print(f"{label}: rms error {f.rms_percent:.2f} % of the output range")
ax.set(xlabel="field E [MV/m]", ylabel="P [C/m$^2$]", title="classical fits to HEM data")
ax.legend(loc="upper left")
