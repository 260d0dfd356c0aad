"""Coverage of the 95 % heat-balance intervals over repeated generated bender experiments.

Issue 23 item 3: the intervals of (h, H, gamma) feed the bound (4.27) of the bender's SMC, so
they must cover the truth in about 95 % of experiments. For each seed this draws a true
plant (h, H, gamma and a 1 K T0 error, ``make_experiment``), records one 12 s heating /
12 s cooling run at 0.35 A (16x16 grid, 100 Hz, 0.3 K thermocouple noise) and estimates
(h, H, gamma) twice:

- ``two``: F from the nominal HEM, with the fitted offset delta of the temperature that
  drives it, in two passes (``fit_heat_balance``: smoothed record, then the first fit's
  model temperature plus delta), AR(1) likelihood widening, the first pass's uncertainty
  propagated into the intervals (``propagate=True``, the default);
- ``naive`` (only with a fifth argument ``naive``): the same two passes with
  ``propagate=False`` (the second pass's intervals as if its F were exact);
- ``one``: the first pass only (F from the smoothed record);
- ``oracle``: the plant's own F (the estimation model is exact).

Usage: ``python examples/bender_coverage_study.py [n_experiments] [sampler] [csv] [first_seed] [naive]``
(defaults 50, laplace, no CSV, seeds from 100). Prints one line per experiment, the coverage with a
Wilson 95 % interval and the standard deviation of the z-scores (estimate - truth) / (half-width / 1.96)
of each variant. docs/sma-bender.md sec. 4 quotes its output.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from hemkit.calibrate.thermal import estimate_heat_balance, fit_heat_balance, prepare_thermal_data
from hemkit.loops.bender import make_experiment


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score 95 % interval of a binomial proportion k/n."""
    p, z2 = k / n, z * z
    mid = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * np.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return round(float(mid - half), 3), round(float(mid + half), 3)


def main(n: int = 50, sampler: str = "laplace", csv: str | None = None, first_seed: int = 100,
         naive: bool = False) -> dict:  # fmt: skip
    rows = []
    cover = {key: [] for key in ("two", "naive", "one", "oracle") if naive or key != "naive"}
    zs = {key: [] for key in cover}
    deltas = []
    for seed in range(first_seed, first_seed + n):
        t0 = time.time()
        ex = make_experiment(seed=seed)
        rec = ex.thermal_record(current=0.35, heat_time=12.0, cool_time=12.0)
        q0, truth = ex.nominal.thermal.as_array(), ex.true_thermal.as_array()
        kw = {"sampler": sampler, "n_samples": 5000, "seed": seed}
        d1 = prepare_thermal_data(rec, ex.nominal)
        one = estimate_heat_balance(d1, q0, **kw)
        post = fit_heat_balance(rec, ex.nominal, q0, first=one, **kw)
        fits = {"two": post, "one": one}
        if naive:
            fits["naive"] = fit_heat_balance(rec, ex.nominal, q0, first=one, propagate=False, **kw)
        fits["oracle"] = estimate_heat_balance(prepare_thermal_data(rec, ex.nominal, oracle=True), q0, **kw)
        for key in cover:
            p = fits[key]
            cover[key].append(p.covers(truth))
            zs[key].append((p.mean - truth) / (p.half_widths / 1.96))
        z = zs["two"][-1]
        deltas.append(float(post.temperature_offset[0]))
        rows.append([seed, *(c for key in cover for c in cover[key][-1]), *z, post.temperature_offset[0]])
        print(
            f"seed {seed}: " + ", ".join(f"{key} {cover[key][-1].astype(int)}" for key in cover)
            + f", z {np.round(z, 2)}, delta {post.temperature_offset[0]:+.2f} K, {time.time() - t0:.0f} s",
            flush=True,
        )
    out = {"z_sd": {key: np.std(z, axis=0) for key, z in zs.items()}}
    # per experiment (for docs_numbers): seeds, covered (n, 3) and z-scores (n, 3) per variant, delta [K]
    out["per_seed"] = {"seeds": list(range(first_seed, first_seed + n)), "delta": deltas,
                       "cover": {k: np.array(c) for k, c in cover.items()},
                       "z": {k: np.array(z) for k, z in zs.items()}}  # fmt: skip
    for key, cov in cover.items():
        k = np.array(cov).sum(axis=0)
        out[key] = k / n
        names = ("h", "H", "gamma")
        cis = ", ".join(f"{p} {kk}/{n} {wilson(int(kk), n)}" for p, kk in zip(names, k, strict=True))
        print(f"{key}: {cis}; z-score SD {np.round(np.std(zs[key], axis=0), 2)}")
    if csv:
        head = ",".join(["seed"] + [f"{p}_{key}" for key in cover for p in ("h", "H", "gamma")]
                        + ["z_h", "z_H", "z_gamma", "delta_K"])  # fmt: skip
        np.savetxt(csv, np.array(rows, dtype=float), delimiter=",", header=head, comments="", fmt="%.6g")
    return out


if __name__ == "__main__":
    a = sys.argv[1:]
    main(int(a[0]) if a else 50, a[1] if len(a) > 1 else "laplace", a[2] if len(a) > 2 else None,
         int(a[3]) if len(a) > 3 else 100, len(a) > 4 and a[4] == "naive")  # fmt: skip
