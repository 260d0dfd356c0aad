"""PI vs SMC on the bender, tuned by the same procedure on a training reference (issue 23 item 3).

- plant: 48x48 grid (one 0.1 K step moves the angle <= 0.50 deg, 1.18 deg on 16x16; measured
  by quasi-static heating in 0.1 K steps); the controllers' nominal model stays 16x16
  (a model coarser than reality);
- sensor: 0.2 deg white noise behind a first-order lag of 50 ms (``angle_lag``);
- both controllers run at 25 Hz on the 100 Hz plant (zero-order hold);
- same procedure for both: a base design (PI: SIMC from an open-loop step; SMC: lambda 4 1/s,
  eta 1 K/s, k_theta 0.5 1/s, phi 1 K, observer L at half its limit), then one gain multiplier
  (PI: k_p and k_i; SMC: lambda and k_theta) from the same grid, the one with the least RMS error
  on the training reference (0.15 Hz sine 15-45 deg, 20 s, its own noise stream);
- test: the held-out references of the campaign (0.1/0.2 Hz sine and 0.1 Hz square 10-50 deg,
  30 s), metrics from t = 3 s.

    PYTHONPATH=src python examples/bender_fair_comparison.py
"""

from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np

from hemkit import GridParams
from hemkit.bender import (
    SmaBender,
    estimate_heat_balance,
    make_experiment,
    prepare_thermal_data,
    sine_reference,
    square_reference,
    tracking_metrics,
)
from hemkit.controllers import BenderSlidingModeController, TemperatureObserver, observer_gain_limit, tune_pi

FACTORS = (0.25, 1.0, 4.0, 16.0, 64.0, 256.0)
EVERY = 4


def main():
    t0 = time.time()
    ex = make_experiment(grid=GridParams(48, 48), seed=1, angle_noise_std=0.2, angle_lag=0.05)
    nominal16 = SmaBender.from_preset(grid=GridParams(16, 16), dt=ex.dt)
    recs = [ex.thermal_record(current=0.35, heat_time=15.0, cool_time=15.0, stream=i) for i in range(2)]
    post = estimate_heat_balance([prepare_thermal_data(r, nominal16) for r in recs],
                                 nominal16.thermal.as_array(), sampler="laplace")  # fmt: skip
    nom = post.heat_balance(nominal16.thermal.T_inf)
    umax = ex.settings.current_max
    sr = ex.step_test(current_before=0.29, current_after=0.32, duration=20.0, step_time=10.0)
    tu0 = tune_pi(sr.timepts, sr.current, sr.angle, sr.step_time)
    print(f"setup {time.time() - t0:.0f} s; SIMC K {tu0.gain:.4g} deg/A tau {tu0.time_constant:.3g} s "
          f"D {tu0.delay:.3g} s k_p {tu0.kp:.3g} k_i {tu0.ki:.3g}")  # fmt: skip
    nb = nominal16.with_dt(ex.dt * EVERY)
    gain = min(4.0, 0.5 * observer_gain_limit(nb, nom))

    def pi(f):
        return dataclasses.replace(tu0, kp=tu0.kp * f, ki=tu0.ki * f).controller(umax)

    def smc(f):
        obs = TemperatureObserver(nb, gain=gain, thermal=nom, observability_slope=0.1)
        return BenderSlidingModeController(obs, post.half_widths, lam=4.0 * f, eta=1.0, current_max=umax,
                                           rate_limited=True, anti_windup=True, boundary_layer=1.0,
                                           angle_integral=0.5 * f)  # fmt: skip

    train = sine_reference(0.15, low=15.0, high=45.0)
    best, out = {}, {"train": {}, "test": {}}
    for name, make in (("PI", pi), ("SMC", smc)):
        errs = out["train"][name] = []
        for f in FACTORS:
            m = tracking_metrics(ex.run(make(f), train, 20.0, control_every=EVERY, stream=7), t_start=3.0)
            errs.append(m.rms_error)
            print(f"train {name} x{f:g}: RMS {m.rms_error:.3f} deg, chatter {m.current_chatter:.4f} A")
            sys.stdout.flush()
        best[name] = FACTORS[int(np.argmin(errs))]
    print(f"chosen: PI x{best['PI']:g}, SMC x{best['SMC']:g}")
    tests = {"0.1 Hz sine": sine_reference(0.1), "0.2 Hz sine": sine_reference(0.2),
             "0.1 Hz square": square_reference(0.1)}  # fmt: skip
    print("| reference | controller | RMS err [deg] | max err [deg] | overshoot 50->10 [deg] | chatter [A] |")
    print("|---|---|---|---|---|---|")
    for rname, ref in tests.items():
        for name, make in (("PI", pi), ("SMC", smc)):
            m = tracking_metrics(ex.run(make(best[name]), ref, 30.0, control_every=EVERY), t_start=3.0)
            os_ = f"{m.overshoot_down.mean():.2f}" if m.overshoot_down.size else "-"
            out["test"][rname, name] = m
            print(f"| {rname} | {name} x{best[name]:g} | {m.rms_error:.3f} | {m.max_error:.2f} | {os_} | "
                  f"{m.current_chatter:.4f} |")  # fmt: skip
            sys.stdout.flush()
    print(f"total {time.time() - t0:.0f} s")
    out["best"] = best
    return out  # training RMS errors per factor, the chosen factors, the held-out TrackingMetrics


if __name__ == "__main__":
    main()
