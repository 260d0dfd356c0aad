"""
Calibration from an instrument-style file
=========================================

A ferroelectric tester's export of one PZT disc loop (``examples/data/pzt_disc_loop1.csv``:
columns ``Time`` [s], ``Vforce`` [V], ``Charge`` [C], settling rows, a charge offset, drift
and leakage) is read as a record in field and polarization units (disc 0.2 mm thick, 1 cm^2
electrodes), and five material parameters are fitted by least squares together with the
offset, drift and leakage terms. Athermal rates with the slow-input rule on a 16 x 16 grid
keep the fit fast; ``docs/calibration.md`` walks through the same file in detail.
"""

from pathlib import Path

from hemkit.calibrate import Nuisance, fit, read_record
from hemkit.plot import plot_fit

# the instrument files: run from the repository root, or (as the site build does) from here
data = next(p for p in (Path("examples") / "data", Path("..") / "data") if p.is_dir())

rec = read_record(
    data / "pzt_disc_loop1.csv", inputs=("Vforce",), outputs=("Charge",), time="Time",
    input_scale=1 / 2e-4, output_scale=1 / 1e-4,  # V -> V/m (thickness), C -> C/m^2 (area)
    skip="auto", initial_state="auto", nuisance=Nuisance(offset=True, drift=True, leakage=True),
)
names = ["remanence_polarization", "inverse_susceptibility", "coercive_mean", "coercive_log_std",
         "interaction_std"]
res = fit(rec, "pzt_180deg_smith2005", names, grid=16, rates="athermal", method="slow_input")
print(f"rms residual: {res.rmse_percent['polarization']:.2f} % of the loop height")
print(res.summary())

fig = plot_fit(res)
