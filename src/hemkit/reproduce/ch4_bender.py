"""Sec. 4.5 of the seed: the SMA bender experiments (Figs. 4.6-4.8), simulated.

The items are appended to :data:`hemkit.reproduce.ch4.ITEMS` (each ``item(out, fast) -> ReportItem``).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..params import GridParams
from ._common import ReportItem, md_table, save_figure, write_csv

# ------------------------------------------------------------------ sec. 4.5: the SMA bender
# Simulated experiment (docs/sma-bender.md): the seed prints no bender parameters and no
# numbers in sec. 4.5, only two qualitative conclusions, which the sentences below test.
BENDER = {
    "seed": 1,  # experiment seed (true h, H, gamma and noise)
    "lam": 4.0,  # [1/s] surface (4.5) on the temperature error
    "eta": 1.0,  # [K/s] reaching condition (4.8)
    "observer_gain": 4.0,  # L [K/(s deg)] of (4.26), capped at half the stability limit
    "smc_every": 4,  # the seed's SMC ran ~4x slower than the PI loop
    "record_current": 0.35,  # [A] heating/cooling records for (h, H, gamma): through A_f
    "step_currents": (0.29, 0.32),  # [A] PI step test around mid-range
    "t_start": 3.0,  # [s] metrics skip the move from the rest angle to the reference start
    # issue 23 (not in the seed): rate-limited T_d, conditional integration, boundary layer
    # phi [K], integral of the angle error k_theta [1/s] on the inverse's target
    # (docs/sma-bender.md sec. 5; examples/bender_smc_sliding.py compares with the seed's law)
    # g_0 [deg/K] of the observer's heat-balance fallback inside the hysteresis band (sec. 3)
    "observability_slope": 0.1,
    "sliding": {"rate_limited": True, "anti_windup": True, "boundary_layer": 1.0, "angle_integral": 0.5},
}
REFERENCES = (("0.1 Hz sine", "sine", 0.1), ("0.2 Hz sine", "sine", 0.2), ("0.1 Hz square", "square", 0.1))


def _surface_sign_changes(resp) -> str:
    """Sign changes of the SMC's surface s over the run ('-' for the PI)."""
    s = resp.info.get("surface")
    if s is None:
        return "-"
    s = s[~np.isnan(s) & (s != 0)]
    return str(int(np.count_nonzero(np.sign(s[1:]) != np.sign(s[:-1]))))


@lru_cache(maxsize=2)
def _bender_campaign(fast: bool):
    """Estimation, PI tuning and the nine closed-loop runs of sec. 4.5 (cached per mode)."""
    from ..calibrate.thermal import fit_heat_balance
    from ..controllers import (
        BenderSlidingModeController,
        TemperatureObserver,
        observer_gain_limit,
        refine_pi,
        tune_pi,
    )
    from ..loops.bender import make_experiment, sine_reference, square_reference, tracking_metrics

    b = BENDER
    # fast: 8x8 grid, 50 Hz, shorter records and runs (one 50 -> 10 edge)
    ex = make_experiment(
        grid=GridParams(8, 8) if fast else None, seed=b["seed"], **({"sample_rate": 50.0} if fast else {})
    )
    heat = 6.0 if fast else 15.0
    n_rec = 1 if fast else 2
    recs = [
        ex.thermal_record(current=b["record_current"], heat_time=heat, cool_time=heat, stream=i)
        for i in range(n_rec)
    ]
    post = fit_heat_balance(
        recs, ex.nominal, ex.nominal.thermal.as_array(), n_samples=2000 if fast else 10000, seed=b["seed"]
    )
    nominal_thermal = post.heat_balance(ex.nominal.thermal.T_inf)
    duration = 11.0 if fast else 30.0
    refs = {
        name: (sine_reference(f) if kind == "sine" else square_reference(f)) for name, kind, f in REFERENCES
    }

    sr = ex.step_test(
        current_before=b["step_currents"][0],
        current_after=b["step_currents"][1],
        duration=10.0 if fast else 20.0,
        step_time=5.0 if fast else 10.0,
    )
    tu0 = tune_pi(sr.timepts, sr.current, sr.angle, sr.step_time)
    umax = ex.settings.current_max

    def evaluate(tu):  # the bench trial: 0.1 Hz sine, its own noise stream
        m = tracking_metrics(
            ex.run(tu.controller(umax), refs["0.1 Hz sine"], duration, stream=99), t_start=b["t_start"]
        )
        return m.rms_error, m.current_chatter

    tu, log = refine_pi(tu0, evaluate, factors=(1, 8, 64) if fast else (1, 2, 4, 8, 16, 32, 64))

    gains = {}

    def smc(every):
        nb = ex.nominal.with_dt(ex.dt * every)
        gains[every] = min(b["observer_gain"], 0.5 * observer_gain_limit(nb, nominal_thermal))
        obs = TemperatureObserver(
            nb, gain=gains[every], thermal=nominal_thermal, observability_slope=b["observability_slope"]
        )
        return BenderSlidingModeController(
            obs, post.half_widths, lam=b["lam"], eta=b["eta"], current_max=umax, **b["sliding"]
        )

    runs = {}
    rate = ex.settings.sample_rate
    for name, ref in refs.items():
        runs[name] = [
            ex.run(tu.controller(umax), ref, duration, label=f"PI ({rate:g} Hz)"),
            ex.run(
                smc(b["smc_every"]),
                ref,
                duration,
                control_every=b["smc_every"],
                label=f"SMC ({rate / b['smc_every']:g} Hz)",
            ),
            ex.run(smc(1), ref, duration, label=f"SMC ({rate:g} Hz)"),
        ]
    metrics = {k: [tracking_metrics(r, t_start=b["t_start"]) for r in v] for k, v in runs.items()}
    return {
        "experiment": ex,
        "posterior": post,
        "records": recs,
        "tuning0": tu0,
        "tuning": tu,
        "log": log,
        "runs": runs,
        "metrics": metrics,
        "duration": duration,
        "gains": gains,
    }


def fig_4_6_densities(out, fast):
    """Fig. 4.6: posterior densities of gamma, h, H from generated heating/cooling records."""
    from ..plot import plot_parameter_densities

    c = _bender_campaign(fast)
    post, ex = c["posterior"], c["experiment"]
    truth = ex.true_thermal.as_array()
    files = [save_figure(plot_parameter_densities(post, truth), out, "fig4_6_densities.png")]
    nom = ex.nominal.thermal.as_array()
    cov = post.covers(truth)
    rows = [
        [
            n,
            f"{nom[i]:.5g}",
            f"{truth[i]:.5g}",
            f"{post.mean[i]:.5g}",
            f"{post.interval[i, 0]:.5g}",
            f"{post.interval[i, 1]:.5g}",
            f"{post.half_widths[i]:.3g}",
            "yes" if cov[i] else "NO",
        ]
        for i, n in enumerate(post.names)
    ]
    header = [
        "parameter",
        "datasheet value",
        "true (simulated)",
        "posterior mean",
        "95% low",
        "95% high",
        "Delta",
        "covers truth",
    ]
    files.append(write_csv(out, "ch4_bender_posterior.csv", header, rows))
    n_cov = int(cov.sum())
    sentence = (
        f"{len(c['records'])} heating/cooling record(s) at {BENDER['record_current']} A, "
        f"{c['records'][0].timepts[-1]:.0f} s each, temperature noise "
        f"{ex.settings.temperature_noise_std} K; posterior by {post.method} "
        f"(residual noise {post.noise_std:.3g} K, lag-1 autocorrelation "
        f"{post.residual_autocorrelation:.2f} -> likelihood widened x"
        f"{post.likelihood_inflation:.2f}). The 95% "
        "intervals "
        f"cover {n_cov} of 3 true values ("
        + ", ".join(f"{n} {'in' if cov[i] else 'OUT'}" for i, n in enumerate(post.names))
        + ")"
        + f". F comes from the nominal HEM with a fitted offset of the temperature driving it "
        f"(errors in F; the true wire's T0 is {ex.settings.reference_temperature_error:g} K off): "
        f"delta = {post.temperature_offset[0]:+.2f} K [{post.temperature_offset[1]:+.2f}, "
        f"{post.temperature_offset[2]:+.2f}]. The seed prints no densities' numbers to compare."
    )
    return ReportItem(
        "ch4_bender_densities",
        "Fig. 4.6 - densities of gamma, h, H (simulated bender)",
        files,
        sentence,
        md_table(header, rows),
    )


def _fmt_os(a):
    return "-" if a.size == 0 else f"{a.mean():.2f}"


def figs_4_7_4_8_tracking(out, fast):
    """Figs. 4.7-4.8: SMC vs PI on the three references; the seed's two conclusions, computed."""
    from ..plot import plot_bender_errors, plot_bender_tracking, plot_uncertainty_bound

    c = _bender_campaign(fast)
    runs, met = c["runs"], c["metrics"]
    cols = list(runs.items())
    files = [
        save_figure(plot_bender_tracking(cols), out, "fig4_7_bender_tracking.png"),
        save_figure(plot_bender_errors(cols), out, "fig4_8_bender_errors.png"),
        save_figure(plot_uncertainty_bound(runs["0.1 Hz sine"][1]), out, "ch4_bender_bound.png"),
    ]
    rows = []
    for name, rs in runs.items():
        for r, m in zip(rs, met[name], strict=True):
            rows.append(
                [
                    name,
                    r.label,
                    f"{m.rms_error:.3f}",
                    f"{m.max_error:.2f}",
                    _fmt_os(m.overshoot_down),
                    _fmt_os(m.overshoot_up),
                    "-" if math.isnan(m.bound_exceeded) else f"{m.bound_exceeded * 100:.1f}",
                    f"{m.current_chatter:.4f}",
                    _surface_sign_changes(r),
                ]
            )
    header = [
        "reference",
        "controller",
        "rms error [deg]",
        "max error [deg]",
        "overshoot 50->10 [deg]",
        "overshoot 10->50 [deg]",
        "bound exceeded [% samples]",
        "current chatter [A]",
        "sign changes of s",
    ]
    files.append(write_csv(out, "ch4_bender_tracking.csv", header, rows))
    sq = met["0.1 Hz square"]
    pi_os, smc_os = sq[0].overshoot_down, sq[1].overshoot_down
    s1 = "n/a (no 50->10 edge in the run)"
    if pi_os.size and smc_os.size:
        a, b_ = smc_os.mean(), pi_os.mean()
        verdict = "yes" if a < b_ - 0.01 else ("NO (equal within 0.01 deg)" if abs(a - b_) <= 0.01 else "NO")
        s1 = (
            f"{verdict}: at the 50->10 deg edges the SMC (4x slower) goes "
            f"{smc_os.mean():.2f} deg below 10 deg on average, the PI {pi_os.mean():.2f} deg "
            f"(SMC at the PI rate: {sq[2].overshoot_down.mean():.2f} deg)"
        )
    r1, r2 = met["0.1 Hz sine"], met["0.2 Hz sine"]
    ratio = [r2[i].rms_error / r1[i].rms_error for i in range(3)]
    inc = [r2[i].rms_error - r1[i].rms_error for i in range(3)]
    by_ratio, by_abs = ratio[1] < ratio[0], inc[1] < inc[0]
    verdict = "yes" if by_ratio and by_abs else ("NO" if not (by_ratio or by_abs) else "mixed")
    verdict += (
        f" (relative growth: {'less' if by_ratio else 'more'}; absolute: {'less' if by_abs else 'more'})"
    )
    s2 = (
        f"{verdict}: from 0.1 to 0.2 Hz the RMS error grows x{ratio[1]:.2f} "
        f"(+{inc[1]:.2f} deg) for the SMC (4x slower) and x{ratio[0]:.2f} (+{inc[0]:.2f} deg) for the PI "
        f"(SMC at the PI rate x{ratio[2]:.2f}, +{inc[2]:.2f} deg)"
    )
    better = [n for n in runs if met[n][1].rms_error < met[n][0].rms_error]
    exc = [m[1].bound_exceeded for m in met.values()]
    tu0, tu = c["tuning0"], c["tuning"]
    sentence = (
        f"Seed: 'the SMC has less overshoot at non-smooth points' -> {s1}. Seed: 'the SMC deteriorates less "
        f"from 0.1 to 0.2 Hz' -> {s2}. The slower SMC has the lower RMS error on "
        f"{len(better)} of 3 references ({', '.join(better) if better else 'none'}). The true uncertain line "
        f"of (4.27) exceeded the 95% bound in {min(exc) * 100:.1f}-{max(exc) * 100:.1f}% of the "
        f"SMC (4x slower) samples. PI: SIMC from a {tu0.gain:.4g} deg/A, tau {tu0.time_constant:.3g} s, "
        f"D {tu0.delay:.3g} s "
        f"step fit (k_p {tu0.kp:.3g} A/deg), raised x{tu.kp / tu0.kp:g} on the bench (0.1 Hz sine, RMS error "
        f"per factor: "
        + ", ".join(f"x{f:g} {e:.2f}" for f, e, _ in c["log"])
        + f") to k_p {tu.kp:.3g} A/deg, "
        f"k_i {tu.ki:.3g} A/(deg s). Runs of {c['duration']:g} s at "
        f"{c['experiment'].settings.sample_rate:g} Hz, metrics from t = {BENDER['t_start']:g} s; SMC lambda "
        f"{BENDER['lam']:g} 1/s, eta {BENDER['eta']:g} K/s, "
        "observer L " + ", ".join(f"{v:.3g}" for v in c["gains"].values()) + " K/(s deg)."
    )
    return ReportItem(
        "ch4_bender_tracking",
        "Figs. 4.7-4.8 - SMC vs PI on the simulated SMA bender",
        files,
        sentence,
        md_table(header, rows),
    )


def bender_bound_coverage(out, fast):
    """Repeated generated experiments: interval coverage and how often the bound is exceeded."""
    from ..calibrate.thermal import estimate_heat_balance, fit_heat_balance, prepare_thermal_data
    from ..controllers import BenderSlidingModeController, TemperatureObserver, observer_gain_limit
    from ..loops.bender import make_experiment, sine_reference
    from ..loops.bender import tracking_metrics as metrics

    n_exp = 2 if fast else 10
    extra = {"sample_rate": 50.0} if fast else {}
    heat, run_s = (6.0, 4.0) if fast else (12.0, 12.0)
    rows, cover_model, cover_oracle, exceed = [], [], [], []
    for seed in range(100, 100 + n_exp):
        ex = make_experiment(grid=GridParams(8, 8) if fast else None, seed=seed, **extra)
        rec = ex.thermal_record(current=BENDER["record_current"], heat_time=heat, cool_time=heat)
        q0, truth = ex.nominal.thermal.as_array(), ex.true_thermal.as_array()
        kw = {"n_samples": 2000 if fast else 5000, "seed": seed}
        post = fit_heat_balance(rec, ex.nominal, q0, **kw)
        orc = estimate_heat_balance(prepare_thermal_data(rec, ex.nominal, oracle=True), q0, **kw)
        cover_model.append(post.covers(truth))
        cover_oracle.append(orc.covers(truth))
        every = BENDER["smc_every"]
        nb = ex.nominal.with_dt(ex.dt * every)
        hb = post.heat_balance(ex.nominal.thermal.T_inf)
        obs = TemperatureObserver(
            nb, gain=min(BENDER["observer_gain"], 0.5 * observer_gain_limit(nb, hb)), thermal=hb,
            observability_slope=BENDER["observability_slope"],
        )
        smc = BenderSlidingModeController(
            obs, post.half_widths, lam=BENDER["lam"], eta=BENDER["eta"], current_max=ex.settings.current_max,
            **BENDER["sliding"],
        )
        m = metrics(ex.run(smc, sine_reference(0.1), run_s, control_every=every), t_start=0.0)
        exceed.append(m.bound_exceeded)
        rows.append(
            [seed]
            + ["yes" if c else "NO" for c in post.covers(truth)]
            + ["yes" if c else "NO" for c in orc.covers(truth)]
            + [f"{m.bound_exceeded * 100:.1f}"]
        )
    header = [
        "experiment seed",
        "h covered",
        "H covered",
        "gamma covered",
        "h covered (oracle F)",
        "H covered (oracle F)",
        "gamma covered (oracle F)",
        "bound exceeded [% SMC samples]",
    ]
    files = [write_csv(out, "ch4_bender_coverage.csv", header, rows)]
    cm, co = np.mean(cover_model, axis=0), np.mean(cover_oracle, axis=0)
    ex_arr = np.array(exceed)
    sentence = (
        f"{n_exp} generated experiments (seeds 100-{99 + n_exp}): the 95% intervals covered the true "
        f"(h, H, gamma) in {cm[0] * 100:.0f}%, {cm[1] * 100:.0f}%, {cm[2] * 100:.0f}% of them with F "
        f"from the nominal HEM, and {co[0] * 100:.0f}%, {co[1] * 100:.0f}%, {co[2] * 100:.0f}% with the "
        "plant's own F (oracle; the estimation model is then exact). In one 0.1 Hz sine SMC run per "
        "experiment the true uncertain line of (4.27) never exceeded the bound in "
        f"{np.mean(ex_arr == 0) * 100:.0f}% of the runs; it exceeded it in a median "
        f"{np.median(ex_arr) * 100:.1f}% and at most "
        f"{ex_arr.max() * 100:.1f}% of the samples."
    )
    return ReportItem(
        "ch4_bender_coverage",
        "Sec. 4.5.1 - coverage of the 95% bounds (repeated experiments)",
        files,
        sentence,
        md_table(header, rows),
    )


ITEMS = [fig_4_6_densities, figs_4_7_4_8_tracking, bender_bound_coverage]
