"""
The SMA bender under sliding mode control
=========================================

Section 4.5's experiment on an illustrative NiTi-wire bender: a simulated "true" plant with a
noisy 100 Hz angle sensor. The heat balance is estimated from a heating/cooling record, a
temperature observer reconstructs the wire temperature, and a sliding-mode controller with
the estimated uncertainty bounds drives the tip angle along a slow sinusoid. A 12 x 12 grid
and a 10 s run keep the example short; on this coarse grid the angle moves in visible steps.
"""

import numpy as np

import hemkit as hk
from hemkit.calibrate.thermal import estimate_heat_balance, prepare_thermal_data
from hemkit.controllers import BenderSlidingModeController, TemperatureObserver
from hemkit.loops.bender import make_experiment, sine_reference
from hemkit.plot import plot_bender_tracking

ex = make_experiment(seed=1, grid=hk.GridParams(12, 12))  # hidden plant + noisy sensor
rec = ex.thermal_record(current=0.32)  # heat 15 s, cool 15 s, thermocouple noise
post = estimate_heat_balance(prepare_thermal_data(rec, ex.nominal), ex.nominal.thermal.as_array())
obs = TemperatureObserver(ex.nominal.with_dt(0.04), gain=3.0, thermal=post.heat_balance(293.0))
smc = BenderSlidingModeController(obs, post.half_widths, lam=4.0, eta=1.0, current_max=0.45)
resp = ex.run(smc, sine_reference(0.1), 10.0, control_every=4)

fig = plot_bender_tracking([("sliding mode, 0.1 Hz sine", [resp])])
err = resp.tracking_error[resp.timepts >= 2.0]  # deg, true angle, after the start-up
print(f"rms tracking error after the first 2 s: {np.sqrt(np.mean(err**2)):.3f} deg")
