"""Does the bender SMC slide? Sign changes of s and steady-state error, seed vs sliding options.

Same experiment as ``hemkit reproduce ch4`` (seed 1, 16x16 grid, 100 Hz), the heat-balance
posterior from the Laplace approximation (fast; the campaign uses DRAM), constant references
and the campaign's three references, SMC at 25 Hz. Prints one row per (reference, variant):
sign changes of s over the run, steady-state error = mean(theta - theta_d) over the last 5 s
(constant references) or the RMS error for t >= 3 s. ``main`` returns them by (reference, variant).

    PYTHONPATH=src python examples/bender_smc_sliding.py [--fast]
"""

from __future__ import annotations

import sys

import numpy as np

from hemkit import GridParams
from hemkit.bender import (
    estimate_heat_balance,
    make_experiment,
    prepare_thermal_data,
    sine_reference,
    square_reference,
    tracking_metrics,
)
from hemkit.controllers import BenderSlidingModeController, TemperatureObserver, observer_gain_limit

SLIDING = {"rate_limited": True, "anti_windup": True, "boundary_layer": 1.0, "angle_integral": 0.5}
VARIANTS = {  # name: (controller options, observer options)
    "seed SMC": ({}, {}),
    "sliding": (SLIDING, {}),
    "sliding+g0": (SLIDING, {"observability_slope": 0.1}),  # the ch4 campaign's setting
}


def constant(angle):
    return lambda t: (np.full(np.shape(t), angle), np.zeros(np.shape(t)))


def main(fast: bool = False):
    ex = make_experiment(grid=GridParams(8, 8) if fast else None, seed=1)
    recs = [ex.thermal_record(current=0.35, heat_time=15.0, cool_time=15.0, stream=i) for i in range(2)]
    post = estimate_heat_balance([prepare_thermal_data(r, ex.nominal) for r in recs],
                                 ex.nominal.thermal.as_array(), sampler="laplace")  # fmt: skip
    nom = post.heat_balance(ex.nominal.thermal.T_inf)
    every = 4
    nb = ex.nominal.with_dt(ex.dt * every)
    gain = min(4.0, 0.5 * observer_gain_limit(nb, nom))
    refs = {f"{a:g} deg": constant(a) for a in (15.0, 30.0, 45.0)}
    refs.update({"0.1 Hz sine": sine_reference(0.1), "0.2 Hz sine": sine_reference(0.2),
                 "0.1 Hz square": square_reference(0.1)})  # fmt: skip
    print(f"{'reference':14s} {'variant':10s} {'s sign changes':>15s} {'samples':>8s} "
          f"{'err [deg]':>10s} {'max dT_d [K]':>13s}")
    out = {}  # (reference, variant) -> (sign changes, samples, err [deg], max |dT_d| [K])
    for name, ref in refs.items():
        for vname, (opts, oopts) in VARIANTS.items():
            c = BenderSlidingModeController(TemperatureObserver(nb, gain=gain, thermal=nom, **oopts),
                                            post.half_widths, lam=4.0, eta=1.0,
                                            current_max=ex.settings.current_max, **opts)  # fmt: skip
            r = ex.run(c, ref, 30.0, control_every=every)
            s = r.info["surface"][~np.isnan(r.info["surface"])]
            sg = np.sign(s[s != 0])
            changes = int(np.count_nonzero(sg[1:] != sg[:-1]))
            td = r.info["desired_temperature"][~np.isnan(r.info["desired_temperature"])]
            if name.endswith("deg"):
                last = r.timepts >= r.timepts[-1] - 5.0
                err = float(np.mean(r.angle[last] - r.reference[last]))
            else:
                err = tracking_metrics(r, t_start=3.0).rms_error
            jump = np.max(np.abs(np.diff(td)))
            print(f"{name:14s} {vname:10s} {changes:15d} {s.size:8d} {err:10.3f} {jump:13.2f}")
            sys.stdout.flush()
            out[name, vname] = (changes, int(s.size), float(err), float(jump))
    return out


if __name__ == "__main__":
    main("--fast" in sys.argv)
