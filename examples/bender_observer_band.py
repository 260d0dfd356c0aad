"""The observer inside the hysteresis band: settled offsets with and without the heat-balance fallback.

Same experiment as ``hemkit reproduce ch4`` (seed 1, 16x16 grid, 100 Hz, posterior means from
the Laplace approximation as nominal heat balance, observer at 25 Hz with the campaign's L).
Open loop: ``u_hi`` for 20 s (into the transformation), then ``u_lo`` for 25 s. After the
current drop the wire cools inside its reversal band, where the angle does not depend on T
(g = 0): the plain observer (4.26) settles at T_ss + L dtheta/h_bar, the weighted one
(``observability_slope`` g_0) follows the heat balance. Prints the settled (last 5 s) mean
observer-minus-true angle and temperature and the local slope g, for both (``main`` returns them).

    PYTHONPATH=src python examples/bender_observer_band.py [g_0 [deg/K], default 0.1]
"""

from __future__ import annotations

import sys

import numpy as np

from hemkit.bender import estimate_heat_balance, make_experiment, prepare_thermal_data
from hemkit.controllers import TemperatureObserver, observer_gain_limit


class OpenLoopWithObservers:
    """Applies a current schedule and runs observers on the measured angle (no feedback)."""

    def __init__(self, schedule, observers):
        self.schedule, self.observers = schedule, observers
        self.reset()

    def reset(self):
        for o in self.observers.values():
            o.reset()
        self._u, self._started = 0.0, False

    def step(self, t, reference, measurement):
        info = {}
        for name, o in self.observers.items():
            if self._started:
                o.update(self._u, measurement)
            info[f"T_{name}"], info[f"theta_{name}"] = o.state.temperature, o.state.angle
        self._u, self._started = self.schedule(t), True
        return self._u, info


def main(g0: float = 0.1, u_hi: float = 0.32, u_lo: float = 0.30):
    ex = make_experiment(seed=1)
    recs = [ex.thermal_record(current=0.35, heat_time=15.0, cool_time=15.0, stream=i) for i in range(2)]
    post = estimate_heat_balance([prepare_thermal_data(r, ex.nominal) for r in recs],
                                 ex.nominal.thermal.as_array(), sampler="laplace")  # fmt: skip
    nom = post.heat_balance(ex.nominal.thermal.T_inf)
    every = 4
    nb = ex.nominal.with_dt(ex.dt * every)
    gain = min(4.0, 0.5 * observer_gain_limit(nb, nom))
    obs = {"plain": TemperatureObserver(nb, gain=gain, thermal=nom),
           "weighted": TemperatureObserver(nb, gain=gain, thermal=nom, observability_slope=g0)}  # fmt: skip
    c = OpenLoopWithObservers(lambda t: u_hi if t < 20.0 else u_lo, obs)
    ref = lambda t: (np.full(np.shape(t), 30.0), np.zeros(np.shape(t)))  # noqa: E731 - unused by the loop
    r = ex.run(c, ref, 45.0, control_every=every)
    last = (r.timepts >= 40.0) & ~np.isnan(r.info["T_plain"])
    print(f"L = {gain:.3g} K/(s deg), g_0 = {g0:g} deg/K, u {u_hi:g} -> {u_lo:g} A; true angle "
          f"{r.angle[last].mean():.2f} deg (moved {np.ptp(r.angle[r.timepts >= 25.0]):.3f} deg after 25 s), "
          f"true T {r.temperature[last].mean():.2f} K")  # fmt: skip
    out = {"gain": float(gain)}  # the observer's L [K/(s deg)] and, per observer, the settled offsets
    for name in obs:
        dth = np.mean(r.info[f"theta_{name}"][last] - r.angle[last])
        dT = np.mean(r.info[f"T_{name}"][last] - r.temperature[last])
        print(f"{name:9s}: observer - true: angle {dth:+.3f} deg, temperature {dT:+.3f} K; "
              f"L dtheta/h_bar = {gain * -dth / nom.h:+.3f} K")
        out[name] = {"angle": float(dth), "temperature": float(dT),
                     "l_dtheta_over_h": float(gain * -dth / nom.h)}  # fmt: skip
    true = ex.true_thermal
    out["hb_offset"] = float(nom.gamma * u_lo**2 / nom.h - true.gamma * u_lo**2 / true.h)
    print(f"heat-balance offset gamma_bar u^2/h_bar - gamma u^2/h = {out['hb_offset']:+.3f} K")
    return out


if __name__ == "__main__":
    main(*(float(a) for a in sys.argv[1:]))
