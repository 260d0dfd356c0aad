"""Calibration speed and interval coverage.

1. Five-parameter least-squares fit (P_R, eta, F_c, sigma_c, sigma_I) of a 1000-sample
   quasi-static P-E loop on a 32x32 grid (athermal slow-input rule), target < 2 s; the same
   with the thermal rates and a time base (P_R, beta, F_c, sigma_I, tau) for comparison.
2. A 20,000-sample DRAM chain on the first problem, target < 30 s.
3. ``--coverage N``: N repeated synthetic experiments (new noise each) on a 16x16, 400-sample
   version of problem 1; the fraction of DRAM 95% intervals (and of the least-squares
   intervals) that contain the truth, per parameter.
4. Issue 29 targets: one fit of the 1000-sample loop on 48x48 with four starts (< 10 s), and
   the 20,000-sample DRAM chain (< 30 s, item 2).
5. ``--validation N``: 95% prediction intervals on held-out data from a *different* model:
   each experiment's data come from the thermal-rate model on a 64x64 grid with moving nodes
   (random P_R, F_c, sigma_c around the preset), plus offset, drift, leakage and noise; the
   athermal slow-input model on 24x24 is fitted to the first 60% of the record and predicts the
   rest; the interval is prediction +- 1.96 sqrt(parameter variance + sigma_hat^2). Reports
   the fraction of held-out samples inside, per noise model (white / AR(1)).

Run: python benchmarks/bench_calibrate.py [--coverage N] [--samples S] [--validation N] [--only-validation]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import machine  # noqa: E402

import hemkit as hk  # noqa: E402
from hemkit.calibrate import FitProblem, Record, fit, sample_posterior  # noqa: E402

P180 = "pzt_180deg_smith2005"
TRUTH = dict(
    remanence_polarization=0.3,
    inverse_susceptibility=1.0308e7,
    coercive_mean=7.581e5,
    coercive_log_std=0.3387,
    interaction_std=1.2217e5,
)
START = dict(
    remanence_polarization=0.26,
    inverse_susceptibility=1.25e7,
    coercive_mean=6.6e5,
    coercive_log_std=0.39,
    interaction_std=1.45e5,
)


def loop(n: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, n)
    return 1.8e6 * np.sin(4 * np.pi * s) * np.minimum(1.0, 0.3 + s)


def athermal_problem(n=1000, grid=32, noise=2e-3, seed=1):
    u = loop(n)
    prob0 = FitProblem(
        Record(u, np.zeros(n)),
        P180,
        list(TRUTH),
        start=START,
        grid=grid,
        rates="athermal",
        method="slow_input",
    )
    return prob0.with_records(prob0.synthetic_records(TRUTH, noise, seed=seed))


def thermal_problem(n=1000, grid=32, noise=2e-3, seed=1):
    t = np.linspace(0.0, 2.0, n)
    truth = dict(
        remanence_polarization=0.3,
        thermal_beta=3.75e-3,
        coercive_mean=7.581e5,
        interaction_std=1.2217e5,
        relaxation_time=0.07,
    )
    start = dict(
        remanence_polarization=0.27,
        thermal_beta=4.5e-3,
        coercive_mean=7.0e5,
        interaction_std=1.4e5,
        relaxation_time=0.05,
    )
    rec = Record(1.8e6 * np.sin(2 * np.pi * t), np.zeros(n), timepts=t)
    prob0 = FitProblem(rec, P180, list(truth), start=start, grid=grid)
    return prob0.with_records(prob0.synthetic_records(truth, noise, seed=seed)), truth


def report_fit(label, res, truth, target=None):
    ok = (
        "" if target is None else f" (target < {target:.0f} s: {'met' if res.elapsed < target else 'MISSED'})"
    )
    print(
        f"{label}: {res.elapsed:.3f} s, {res.nfev} simulations, {res.problem.n_nonlinear} nonlinear + "
        f"{len(res.problem.linear)} linear parameters{ok}"
    )
    for n, v in truth.items():
        print(
            f"    {n:24s} true {v:11.5g}  fit {res.values[n]:11.5g}  sd {res.std[n]:9.3g}  "
            f"(fit - true)/sd = {(res.values[n] - v) / res.std[n]:+.2f}"
        )


def realistic_pv_fits() -> tuple[list, dict]:
    """Sawyer-Tower-like P-V data: a 64x64 model's loop plus offset, leakage, drift, imprint, noise.

    Fitted with a 16x16 model, without and with the nuisance terms: the nuisance terms must
    absorb the measurement artefacts; what remains is noise plus the 16x16 discretization
    error. Returns ``[(label, FitResult), ...]`` and the true values of the fitted names
    (tools/numbers_err.py quotes the same fits in docs/calibration.md).
    """
    from hemkit.calibrate import Nuisance, record_from_charge

    p = hk.load_preset(P180)
    t = np.linspace(0.0, 2.0, 800)
    h, area = 2e-4, 1e-4
    volts = 360.0 * np.sin(2 * np.pi * t)
    true = hk.Ferroelectric180.from_preset(p, grid=hk.GridParams(64, 64))
    shift, offset, drift, leak, noise = 4e4, 0.02, 5e-3, 3e-9, 1.5e-3
    e = volts / h
    pol = true.simulate(t, e - shift).polarization
    q_leak = leak * np.concatenate([[0.0], np.cumsum(0.5 * (e[1:] + e[:-1]) * np.diff(t))])
    rng = np.random.default_rng(7)
    charge = (pol + offset + drift * t + q_leak + noise * rng.standard_normal(t.size)) * area
    names = ["remanence_polarization", "coercive_mean", "coercive_log_std", "interaction_std"]
    start = dict(
        remanence_polarization=0.27, coercive_mean=7.0e5, coercive_log_std=0.3, interaction_std=1.4e5
    )
    rows = []
    for label, nz in (
        ("none", Nuisance()),
        ("offset, drift, leakage, field_shift", Nuisance(True, True, True, True)),
    ):
        rec = record_from_charge(volts, charge, thickness=h, area=area, timepts=t, nuisance=nz, name="pv")
        res = fit(rec, P180, names, start=start, grid=16)
        rows.append((label, res))
    truth = {
        "offset[pv:polarization]": offset,
        "drift[pv:polarization]": drift,
        "leakage[pv]": leak,
        "field_shift[pv]": shift,
        "remanence_polarization": p.material.remanence_polarization,
        "coercive_mean": p.densities.coercive_mean,
        "interaction_std": p.densities.interaction_std,
        "noise_std": noise,
    }
    return rows, truth


def realistic_pv_loop() -> None:
    """Print :func:`realistic_pv_fits`: the rms of each fit and the nuisance fit against the truth."""
    rows, truth = realistic_pv_fits()
    print(
        "\n3. realistic P-V loop (64x64 truth + offset 0.02 C/m^2, drift 5e-3 C/m^2/s, leakage 3e-9 S/m, "
        "imprint 4e4 V/m, noise 1.5e-3 C/m^2), 16x16 fit:"
    )
    for label, res in rows:
        print(f"   nuisance {label:36s} rmse {res.rmse['polarization']:.2e} C/m^2, {res.elapsed:.1f} s")
    res = rows[-1][1]
    for n, v in truth.items():
        if n == "noise_std":  # not a fitted parameter: the estimated noise sigma
            print(f"    {'noise sigma':24s} true {v:10.4g}  fit {res.sigma['polarization']:10.4g}")
            continue
        print(f"    {n:24s} true {v:10.4g}  fit {res.values[n]:10.4g} +- {res.std[n]:.2g}")


def coverage(n_rep: int, samples: int) -> None:
    names = list(TRUTH)
    hits_b = np.zeros(len(names))
    hits_l = np.zeros(len(names))
    t0 = time.perf_counter()
    prob = athermal_problem(400, 16, 3e-3, seed=0)
    for k in range(n_rep):
        p = prob.with_records(prob.synthetic_records(TRUTH, 3e-3, seed=1000 + k))
        res = fit(p)
        s = sample_posterior(res, samples, seed=k).summary()
        hits_b += [s[n]["lower"] <= TRUTH[n] <= s[n]["upper"] for n in names]
        hits_l += [res.intervals[n][0] <= TRUTH[n] <= res.intervals[n][1] for n in names]
    el = time.perf_counter() - t0
    print(
        f"\ncoverage of 95% intervals over {n_rep} synthetic experiments (16x16 grid, 400 samples, "
        f"DRAM {samples} samples, {el:.0f} s):"
    )
    se = np.sqrt(0.95 * 0.05 / n_rep)
    for n, b, ell in zip(names, hits_b, hits_l, strict=True):
        print(f"    {n:24s} DRAM {b / n_rep:.3f}   least squares {ell / n_rep:.3f}   (0.95 +- {2 * se:.3f})")
    print(
        f"    all parameters           DRAM {hits_b.sum() / hits_b.size / n_rep:.3f}   least squares "
        f"{hits_l.sum() / hits_l.size / n_rep:.3f}"
    )


def target_fit_48(prob) -> None:
    """Issue 29: a 1000-sample loop on 48x48 with four starts, < 10 s."""
    t0, c0 = time.perf_counter(), time.process_time()
    res = fit(prob.records, P180, list(TRUTH), start=START, grid=48, rates="athermal", method="slow_input",
              starts=4, seed=0)  # fmt: skip
    el, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(
        f"4. athermal slow-input, 1000 samples, 48x48, 4 starts: {el:.2f} s (CPU {cpu:.2f} s, "
        f"{res.nfev} simulations; target < 10 s: {'met' if el < 10 else 'MISSED'}); final costs "
        + ", ".join(f"{c:.6g}" for c in res.starts)
    )


#: noise of the validation world's records [C/m^2] (docs/calibration.md quotes it)
VALIDATION_NOISE = 5e-4


def _validation_world(rng, n=1000):
    """One "measured" record from the thermal 64x64 model with nuisance terms and (small) noise."""
    import dataclasses

    from hemkit.calibrate import Nuisance

    p = hk.load_preset(P180)
    mat = dataclasses.replace(p.material, remanence_polarization=0.3 * rng.uniform(0.85, 1.15))
    dens = dataclasses.replace(p.densities, coercive_mean=7.581e5 * rng.uniform(0.9, 1.1),
                               coercive_log_std=0.3387 * rng.uniform(0.85, 1.2))  # fmt: skip
    world = hk.Ferroelectric180.from_preset(dataclasses.replace(p, material=mat, densities=dens),
                                            grid=hk.GridParams(64, 64))  # fmt: skip
    t = np.linspace(0.0, 4.0, n)  # two periods at 0.5 Hz
    e = 1.8e6 * np.sin(np.pi * t) * np.minimum(1.0, 0.4 + t / 2)
    pol = world.simulate(t, e, initial_state="depoled").polarization
    q = np.concatenate([[0.0], np.cumsum(0.5 * (e[1:] + e[:-1]) * np.diff(t))])
    y = pol + rng.normal(0, 0.01) + 2e-3 * t + 3e-9 * q + VALIDATION_NOISE * rng.standard_normal(n)
    return Record(e, y, timepts=t, name="pv", initial_state="depoled",
                  nuisance=Nuisance(offset=True, drift=True, leakage=True))  # fmt: skip


def validation(n_rep: int) -> None:
    """Prediction-interval coverage on held-out data from a different (thermal 64x64) model."""
    from hemkit.calibrate.lsq import jacobian

    names = ["remanence_polarization", "inverse_susceptibility", "coercive_mean", "coercive_log_std",
             "interaction_std"]  # fmt: skip
    opts = dict(grid=24, rates="athermal", method="slow_input")
    cover = {"white": [], "ar1": []}
    rho = []
    t0 = time.perf_counter()
    rng = np.random.default_rng(29)
    for _ in range(n_rep):
        full_rec = _validation_world(rng)
        m = int(0.6 * full_rec.n_times)
        cal = full_rec.replace(inputs=full_rec.inputs[:, :m], outputs=full_rec.outputs[:, :m],
                               timepts=full_rec.timepts[:m])  # fmt: skip
        for noise in ("white", "ar1"):
            res = fit(cal, P180, names, noise=noise, **opts)
            full = FitProblem(full_rec, P180, names, **opts)
            full = full.with_options(grid=res.problem.grid)  # the fit's fixed nodes
            z = full.z_of(res.values)
            # scaled covariance of the fit -> the full problem's scaling (same names, same order)
            d = np.array([s_fit.dx_dz(zf) / s_full.dx_dz(zz) for s_fit, s_full, zf, zz
                          in zip(res.problem.specs, full.specs, res.z, z, strict=True)])  # fmt: skip
            cov = res.covariance_z * np.outer(d, d)
            jac = -jacobian(full, z, np.ones(full_rec.n_times))  # d prediction / dz
            var = np.einsum("ij,jk,ik->i", jac, cov, jac)
            pred = full.predict(z)
            half = 1.959964 * np.sqrt(var + res.sigma["polarization"] ** 2)
            y = full_rec.outputs[0]
            inside = np.abs(y[m:] - pred[m:]) <= half[m:]
            cover[noise].append(float(inside.mean()))
            if noise == "ar1":
                rho.append(res.autocorrelation["polarization"])
    el = time.perf_counter() - t0
    print(
        f"\n5. 95% prediction intervals on held-out data, {n_rep} experiments ({el:.0f} s): data from the "
        "thermal 64x64 model + offset, drift, leakage, noise 5e-4; athermal slow-input 24x24 fit on the "
        f"first 60%; residual lag-1 autocorrelation {np.mean(rho):.3f} (mean)"
    )
    for noise, c in cover.items():
        c = np.array(c)
        print(f"    noise model {noise:5s}: held-out coverage mean {c.mean():.3f}, min {c.min():.3f}, "
              f"median {np.median(c):.3f}")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--coverage", type=int, default=0, help="repeated experiments for the coverage study")
    ap.add_argument("--samples", type=int, default=20000, help="DRAM chain length")
    ap.add_argument("--validation", type=int, default=0, help="experiments of the held-out study")
    ap.add_argument("--only-validation", action="store_true", help="run only the held-out study")
    args = ap.parse_args()
    print(machine())
    if args.only_validation:
        validation(args.validation or 10)
        return
    t0 = time.perf_counter()
    hk.warmup()
    print(f"kernel warm-up (compile or cache load): {time.perf_counter() - t0:.2f} s")
    prob = athermal_problem()
    fit(athermal_problem(200, 8))  # first-call overheads (imports, scipy) outside the timing
    # from the records: includes building the problem and recording the cell histories
    c0 = time.process_time()
    res = fit(prob.records, P180, list(TRUTH), start=START, grid=32, rates="athermal", method="slow_input")
    print(f"   (fit CPU time {time.process_time() - c0:.3f} s)")
    report_fit("1. athermal slow-input, 1000 samples, 32x32, 5 parameters", res, TRUTH, target=2.0)
    target_fit_48(prob)
    tprob, ttruth = thermal_problem()
    tres = fit(tprob)
    report_fit("   thermal rates, 1000 samples at 0.5 kHz, 32x32, 5 parameters", tres, ttruth)
    # thermal rates, density-only: one recorded history, then weights only (dense 1000 x 1024)
    from hemkit.calibrate import Nuisance

    t = np.linspace(0.0, 2.0, 1000)
    rec = Record(1.8e6 * np.sin(2 * np.pi * t), np.zeros(t.size), timepts=t, nuisance=Nuisance(offset=True))
    dtruth = {
        "remanence_polarization": 0.3,
        "coercive_mean": 7.581e5,
        "coercive_log_std": 0.3387,
        "interaction_std": 1.2217e5,
        "offset[record:polarization]": 0.01,
    }
    dstart = dict(
        remanence_polarization=0.27, coercive_mean=7.0e5, coercive_log_std=0.3, interaction_std=1.4e5
    )
    dprob0 = FitProblem(rec, P180, list(dtruth)[:4], start=dstart, grid=32)
    drecs = dprob0.synthetic_records(dtruth, 2e-3, seed=1)
    c0 = time.process_time()
    dres = fit(drecs, P180, list(dtruth)[:4], start=dstart, grid=32)
    report_fit(
        f"   thermal rates, density-only + offset, 1000 samples, 32x32, 5 parameters (CPU "
        f"{time.process_time() - c0:.2f} s)",
        dres,
        dtruth,
        target=2.0,
    )
    t1, c1 = time.perf_counter(), time.process_time()
    dpost = sample_posterior(dres, args.samples, chains=1, seed=0)
    print(
        f"   DRAM chain of {args.samples} samples on it: {time.perf_counter() - t1:.2f} s (CPU "
        f"{time.process_time() - c1:.2f} s, {dpost.chains[0].n_evaluations} evaluations)"
    )
    t1, c1 = time.perf_counter(), time.process_time()
    post = sample_posterior(res, args.samples, chains=1, seed=0)
    el, cpu = time.perf_counter() - t1, time.process_time() - c1
    ch = post.chains[0]
    ok = "met" if el < 30 else "MISSED"
    print(
        f"2. DRAM chain of {args.samples} samples on problem 1: {el:.2f} s ({ch.n_evaluations} model "
        f"evaluations, {1e3 * el / ch.n_evaluations:.3f} ms each; CPU time {cpu:.2f} s; load average "
        f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; target < 30 s: {ok})"
    )
    print("   " + post.report().replace("\n", "\n   "))
    realistic_pv_loop()
    if args.coverage:
        coverage(args.coverage, 4000)
    if args.validation:
        validation(args.validation)


if __name__ == "__main__":
    main()
