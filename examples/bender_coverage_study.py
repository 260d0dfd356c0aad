"""Coverage of the 95 % heat-balance intervals over repeated generated bender experiments.

Issue 23 item 3: the intervals of (h, H, gamma) feed the bound (4.27) of the bender's SMC, so
they must cover the truth in about 95 % of experiments. For each seed this draws a true
plant (h, H, gamma and a 1 K T0 error, ``make_experiment``), records one 12 s heating /
12 s cooling run at 0.35 A (16x16 grid, 100 Hz, 0.3 K thermocouple noise) and estimates
(h, H, gamma) twice:

- ``model``: F from the nominal HEM driven by the measured temperature, with the fitted
  offset delta of that temperature (``prepare_thermal_data``'s sensitivity replays);
- ``oracle``: the plant's own F (the estimation model is exact).

Usage: ``python examples/bender_coverage_study.py [n_experiments] [sampler] [csv]``
(defaults 50, laplace, no CSV). Prints one line per experiment and the coverage with a
Clopper-Pearson 95 % interval. docs/sma-bender.md sec. 4 quotes its output.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy.stats import beta

from hemkit.calibrate.thermal import estimate_heat_balance, prepare_thermal_data
from hemkit.loops.bender import make_experiment


def clopper_pearson(k: int, n: int) -> tuple[float, float]:
    """Exact two-sided 95 % interval of a binomial proportion k/n."""
    lo = beta.ppf(0.025, k, n - k + 1) if k > 0 else 0.0
    hi = beta.ppf(0.975, k + 1, n - k) if k < n else 1.0
    return float(lo), float(hi)


def main(n: int = 50, sampler: str = "laplace", csv: str | None = None) -> dict:
    rows, model, oracle = [], [], []
    for seed in range(100, 100 + n):
        t0 = time.time()
        ex = make_experiment(seed=seed)
        rec = ex.thermal_record(current=0.35, heat_time=12.0, cool_time=12.0)
        q0, truth = ex.nominal.thermal.as_array(), ex.true_thermal.as_array()
        kw = {"sampler": sampler, "n_samples": 5000, "seed": seed}
        post = estimate_heat_balance(prepare_thermal_data(rec, ex.nominal), q0, **kw)
        orc = estimate_heat_balance(prepare_thermal_data(rec, ex.nominal, oracle=True), q0, **kw)
        model.append(post.covers(truth))
        oracle.append(orc.covers(truth))
        z = (post.mean - truth) / (post.half_widths / 1.96)
        rows.append([seed, *post.covers(truth), *orc.covers(truth), *z, post.temperature_offset[0]])
        print(
            f"seed {seed}: covers {post.covers(truth).astype(int)} (oracle {orc.covers(truth).astype(int)}), "
            f"z {np.round(z, 2)}, delta {post.temperature_offset[0]:+.2f} K, {time.time() - t0:.0f} s",
            flush=True,
        )
    out = {}
    for name, cov in (("model", np.array(model)), ("oracle", np.array(oracle))):
        k = cov.sum(axis=0)
        out[name] = k / n
        names = ("h", "H", "gamma")
        cis = ", ".join(f"{p} {kk}/{n} {clopper_pearson(int(kk), n)}" for p, kk in zip(names, k, strict=True))
        print(f"{name}: {cis}")
    if csv:
        head = "seed,h,H,gamma,h_oracle,H_oracle,gamma_oracle,z_h,z_H,z_gamma,delta_K"
        np.savetxt(csv, np.array(rows, dtype=float), delimiter=",", header=head, comments="", fmt="%.6g")
    return out


if __name__ == "__main__":
    a = sys.argv[1:]
    main(int(a[0]) if a else 50, a[1] if len(a) > 1 else "laplace", a[2] if len(a) > 2 else None)
