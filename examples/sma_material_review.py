"""The NiTi preset's material numbers, as a materials-physics review measures them.

Run: ``python examples/sma_material_review.py [n_grid]`` (default 40 x 40, quasi-static dt).
Prints the stress-free transformation temperatures, Clausius-Clapeyron slopes, detwinning
stresses, shape-memory residual and recovery, pseudoelastic closure and the largest strain
rise on isobaric heating. docs/sma-model.md quotes these numbers; ``main`` also returns them
(tools/numbers_sma.py, group ``sma_material``, checks the quotes).
"""

import sys

import numpy as np

import hemkit as hk

#: martensite fractions [-] that define the start and end of a transformation (M_s, M_f, A_f,
#: A_s, the shape-memory recovery), its midpoint (hysteresis, Clausius-Clapeyron slopes) and the
#: pseudoelastic plateau's ends; docs/sma-model.md quotes them (tools/numbers_sma.py)
LEVEL_START, LEVEL_END, LEVEL_MID = 0.01, 0.99, 0.5
PLATEAU_LEVELS = (0.1, 0.9)
#: steps [s]: the default, the isobaric runs', the stress-free thermal runs' (all >> tau)
DT, DT_ISOBARIC, DT_THERMAL = 0.5, 0.2, 0.1
#: temperature [K] of the shape-memory load (below M_f)
SME_TEMPERATURE = 250.0


def crossing(x, y, level):
    above = y >= level
    i = int(np.argmax(above != above[0]))
    return x[i - 1] + (level - y[i - 1]) * (x[i] - x[i - 1]) / (y[i] - y[i - 1])


def main(n=40) -> dict[str, float]:
    out = {}
    m = hk.ShapeMemoryAlloy.from_preset(grid=hk.GridParams(n, n))
    mass = m.grid.weights.sum()

    def run(temps, stress, init, dt=DT):
        temps = np.atleast_1d(np.asarray(temps, float))
        stress = np.atleast_1d(np.asarray(stress, float))
        k = max(temps.size, stress.size)
        u = np.vstack([np.broadcast_to(stress, (k,)), np.broadcast_to(temps, (k,))])
        return m.simulate(dt * np.arange(k), u, init)

    def mart(r):
        return r.integrals.sum(axis=0) / mass

    cool = np.linspace(400.0, 250.0, 1501)
    c = run(cool, 0.0, "austenite", DT_THERMAL)
    h = run(cool[::-1], 0.0, c.final_state, DT_THERMAL)
    xc, xh = mart(c), mart(h)
    ms, mf = crossing(cool, xc, LEVEL_START), crossing(cool, xc, LEVEL_END)
    as_, af = crossing(cool[::-1], xh, LEVEL_END), crossing(cool[::-1], xh, LEVEL_START)
    hyst = crossing(cool[::-1], xh, LEVEL_MID) - crossing(cool, xc, LEVEL_MID)
    print(f"stress-free M_s {ms:.1f} K, M_f {mf:.1f} K, A_s {as_:.1f} K, A_f {af:.1f} K; "
          f"hysteresis {hyst:.1f} K")
    out.update(sma_ms=ms, sma_mf=mf, sma_as=as_, sma_af=af, sma_hysteresis=hyst)

    temps = np.linspace(470.0, 250.0, 881)
    fwd, rev, rises = [], [], {}
    for sigma in (2.5e7, 5e7, 1e8, 1.5e8, 2e8, 3e8):
        c = run(temps, sigma, "austenite", DT_ISOBARIC)
        h = run(temps[::-1], sigma, c.final_state, DT_ISOBARIC)
        rises[sigma] = (float(h.strain.max() - h.strain[0]), float(c.strain[-1] - c.strain[0]))
        if sigma >= 1.5e8:
            fwd.append(crossing(temps, mart(c), LEVEL_MID))
            rev.append(crossing(temps[::-1], mart(h), LEVEL_MID))
    for s, (rise, gain) in rises.items():
        out[f"sma_rise_{s / 1e6:.0f}"], out[f"sma_gain_{s / 1e6:.0f}"] = 100 * rise, 100 * gain
        print(f"isobaric {s / 1e6:5.0f} MPa: strain gained on cooling {100 * gain:.2f} %, "
              f"largest rise on heating {100 * rise:+.4f} %")
    st = np.array([1.5e8, 2e8, 3e8])
    for name, v in (("fwd", np.diff(st) / np.diff(fwd)), ("rev", np.diff(st) / np.diff(rev))):
        out[f"sma_cc_{name}_low"], out[f"sma_cc_{name}_high"] = v / 1e6
    print("Clausius-Clapeyron slopes (150-200, 200-300 MPa) forward",
          ", ".join(f"{v / 1e6:.2f}" for v in np.diff(st) / np.diff(fwd)), "reverse",
          ", ".join(f"{v / 1e6:.2f}" for v in np.diff(st) / np.diff(rev)), "MPa/K")
    lat = m.latent_heat
    mat = m.material
    out["sma_latent_j_per_g"] = lat / 6450 / 1e3
    out["sma_cc_from_latent"] = lat / (mat.reference_temperature * mat.transformation_strain) / 1e6
    print(f"latent heat {lat / 6450 / 1e3:.1f} J/g -> s = L/(T0 eps_T) = "
          f"{lat / (mat.reference_temperature * mat.transformation_strain) / 1e6:.2f} MPa/K")

    cooled = run(np.linspace(400.0, 240.0, 161), 0.0, "austenite").final_state
    load = np.linspace(0.0, 3e8, 1201)
    for temp in (240.0, 260.0, 280.0):
        r = run(temp, load, cooled)
        for e in (0.01, 0.025, 0.04):
            out[f"sma_detwin_{temp:.0f}_{1000 * e:.0f}"] = crossing(load, r.strain, e) / 1e6
        print(f"detwinning at {temp:.0f} K: " + ", ".join(
            f"{100 * e:g} % at {crossing(load, r.strain, e) / 1e6:.0f} MPa" for e in (0.01, 0.025, 0.04)))

    c250 = run(np.linspace(400.0, SME_TEMPERATURE, 151), 0.0, "austenite").final_state
    for peak in (2e8, 6e8):
        ld = np.concatenate([np.linspace(0.0, peak, 401), np.linspace(peak, 0.0, 401)])
        r = run(SME_TEMPERATURE, ld, c250)
        heat = np.linspace(SME_TEMPERATURE, 400.0, 1501)
        hr = run(heat, 0.0, r.final_state, DT_THERMAL)
        f = hr.strain / r.strain[-1]
        out[f"sma_residual_{peak / 1e6:.0f}"] = 100 * r.strain[-1]
        t_start, t_end = crossing(heat, f, LEVEL_END), crossing(heat, f, LEVEL_START)
        out[f"sma_recovery_start_{peak / 1e6:.0f}"] = t_start
        out[f"sma_recovery_end_{peak / 1e6:.0f}"] = t_end
        print(f"load to {peak / 1e6:.0f} MPa at {SME_TEMPERATURE:.0f} K: residual "
              f"{100 * r.strain[-1]:.2f} %, recovered between {t_start:.1f} and {t_end:.1f} K")

    for temp in (350.0, 370.0):
        path = np.linspace(400.0, temp, 101)
        st0 = run(path, 0.0, "austenite").final_state
        ld = np.concatenate([np.linspace(0.0, 6e8, 1201), np.linspace(6e8, 0.0, 1201)])
        r = run(temp, ld, st0)
        x = mart(r)
        up, dn = slice(0, 1201), slice(1200, None)
        p_lo, p_hi = PLATEAU_LEVELS
        for name, sl, lo, hi in (("upper", up, p_lo, p_hi), ("lower", dn, p_hi, p_lo)):
            out[f"sma_pe_{temp:.0f}_{name}_start"] = crossing(ld[sl], x[sl], lo) / 1e6
            out[f"sma_pe_{temp:.0f}_{name}_end"] = crossing(ld[sl], x[sl], hi) / 1e6
        pe = [out[f"sma_pe_{temp:.0f}_{b}_{e}"] for b in ("upper", "lower") for e in ("start", "end")]
        print(f"pseudoelastic {temp:.0f} K: upper plateau {pe[0]:.0f}-{pe[1]:.0f} MPa, lower "
              f"{pe[2]:.0f}-{pe[3]:.0f} MPa, residual {100 * r.strain[-1]:.2e} %")
    return {k: float(v) for k, v in out.items()}


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 40)
