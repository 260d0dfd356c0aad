"""Chapter 7 (future work) of the seed: the SMC of sec. 4.4 on a distributed-parameter rod.

Items: the distributed rod's checks (frequency convergence against the tip-mass closed form,
statics against the lumped rod (4.3)), its modal reduction error, and the inverse-compensated
sliding-mode control of sec. 4.4 run on the reduced rod with the lumped design model: the same
reference as Chapter 4, a tip-mass sweep that moves the first resonance towards the reference,
and a passive (non-collocated) segment. Nothing here is in the seed; every number is computed.
Derivations: docs/distributed-plant.md.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..controllers import SlidingModeController
from ..exceptions import HemkitWarning
from ..loops.sliding_mode import simulate_closed_loop
from ..plants import DistributedRod, RodActuator
from ._common import NOT_AT_FAST, ReportItem, md_table, save_figure, write_csv
from .ch4 import AMPLITUDE, DT, FEASIBLE_OFFSET, FREQ, N_EVERY, OFFSET, SEED, _models, _reference

#: reduced-model size of the closed-loop runs (the first modes plus the static correction)
N_MODES = 4
N_ELEMENTS = 16
#: tip masses [kg] of the resonance sweep (they stand in for any softer or heavier structure:
#: the 1 cm stack is so stiff that only tonnes bring f1 near 10 Hz)
SWEEP_MASSES = (0.0, 1.0, 10.0, 100.0, 1e3, 3e3, 1e4, 3e4, 1e5)
#: What ``--fast`` changes in this chapter (the report's banner; covers ch7_control and ch7_tracking too).
FAST_CHANGES = ("frequency convergence on 4-16 instead of 4-64 elements and the reduction on a 16- instead "
                "of a 32-element mesh; the SMC runs on 16 x 16 plant and inverse grids instead of the "
                "preset's 80 x 80 (the same 5000 steps); the adaptive items on the Ch. 5 fast set-up "
                "(3000 instead of 12,000 points, h = 0.2 s, whose Nyquist frequency equals the distributed "
                "stage's second mode); the optimal-control items on an 8 x 8 grid with a 1 s horizon, 20 "
                "pieces and at most 15 iterations (5 s, 100, 200); the tracking-inverse comparison on "
                "16 x 48 instead of 40 x 40 grids, 1 instead of 8 minor-loop repetitions and 2000 instead "
                "of 20,000 strain steps")
#: RMS error [% of the amplitude] above which a run has lost the reference (the sentence's "fails")
LOST = 50.0



def _titled(fig, title: str):
    """``fig`` with a title (the plot functions leave the figure's title to the caller)."""
    fig.suptitle(title, fontsize=10)
    return fig

def _beta_roots(mu, n):
    """Beta tan(beta) = mu (fixed rod, tip mass M with rho A L / M = mu), one root per branch."""
    from scipy.optimize import brentq

    f = lambda b: b * math.sin(b) - mu * math.cos(b)  # noqa: E731
    return np.array([brentq(f, i * math.pi + 1e-12, i * math.pi + math.pi / 2 - 1e-12) for i in range(n)])


def plant_checks(out, fast):
    """Frequencies of the FE rod against beta tan beta = rho A L / M_L, and the statics."""
    base = DistributedRod.from_preset(tip_stiffness=0.0, tip_damping=0.0, n_elements=4)
    mass = 0.5 * base.density * base.area * base.length  # rho A L / M_L = 2
    exact = _beta_roots(2.0, 3) / base.length * math.sqrt(base.elastic_modulus / base.density)
    meshes = (4, 8, 16) if fast else (4, 8, 16, 32, 64)
    rows, prev = [], None
    for n in meshes:
        rod = DistributedRod.from_preset(tip_stiffness=0.0, tip_damping=0.0, tip_mass=mass, n_elements=n)
        err = rod.natural_frequencies(3) / exact - 1
        order = ["" if prev is None else f"{math.log2(p / e):.3f}" for p, e in zip(prev if prev is not None
                 else err, err, strict=True)]  # fmt: skip
        rows.append([n] + [f"{e:.3e}" for e in err] + order)
        prev = err
    header = [
        "elements",
        "rel. error f1",
        "rel. error f2",
        "rel. error f3",
        "order f1",
        "order f2",
        "order f3",
    ]
    files = [write_csv(out, "ch7_frequencies.csv", header, rows)]
    lumped = RodActuator.from_preset()
    dist = DistributedRod.from_preset(n_elements=8)
    half = DistributedRod.from_preset(n_elements=8, active_length=0.5 * dist.length)
    ea, k, ln = dist.elastic_modulus * dist.area, dist.tip_stiffness, dist.length
    f_def = DistributedRod.from_preset(n_elements=64).natural_frequencies(1)[0] / (2 * math.pi)
    sentence = (
        f"First three frequencies of the preset rod with a tip mass (rho A L / M_L = 2, no spring): closed "
        f"form {', '.join(f'{w / 2 / math.pi / 1e3:.2f}' for w in exact)} kHz; the linear-element errors "
        f"fall with observed order {rows[-1][4]}, {rows[-1][5]}, {rows[-1][6]} between the last two meshes "
        f"(O(h^2) expected). Static output per unit HEM strain: distributed {dist.static_gain:.12g}, lumped "
        f"-b/a {lumped.static_gain:.12g}, closed form EA/(EA + k L) {ea / (ea + k * ln):.12g}; with the "
        f"active segment on half the rod the tip strain gain is {half.static_gain:.6g} (closed form "
        f"{0.5 * ea / (ea + k * ln):.6g}). The preset rod itself (no tip mass) has f1 = {f_def / 1e3:.1f} "
        "kHz."
    )
    return ReportItem("ch7_plant", "Distributed rod: frequency convergence and statics", files, sentence,
                      md_table(header, rows))  # fmt: skip


def _chirp_error(rod, reduced, f_end):
    """Max |y_r - y| / max |y| on a linear chirp 0 -> f_end of the HEM strain (exact ZOH, fine step)."""
    t_end = 40.0 / f_end * 3
    h = 1.0 / (40.0 * f_end)
    t = h * np.arange(int(t_end / h) + 1)
    eps = 1e-4 * np.sin(2 * math.pi * (0.5 * f_end / t_end) * t * t)
    full = rod.state_space()
    y = full.output_vector @ full.simulate(t, eps, method="zoh")
    errs = []
    for r in reduced:
        yr = r.output_vector @ r.simulate(t, eps, method="zoh") + r.feedthrough * eps
        errs.append(float(np.max(np.abs(yr - y)) / np.max(np.abs(y))))
    return errs


def reduction(out, fast):
    """Modal truncation (+ static correction) against the full mesh: H-inf on two bands, chirp error."""
    from ..plot.distributed import plot_reduction

    ne = 16 if fast else 32
    modes = (1, 2, 4, 8)
    nyquist = 2 * math.pi / (2 * DT)  # the loop's plant step h = 0.1 ms: the band the loop can see
    rows, figs_data, hsv = [], None, {}
    for label, mass in (("preset rod, M_L = 0", 0.0), ("tip mass 200 kg", 200.0)):
        rod = DistributedRod.from_preset(tip_mass=mass, n_elements=ne)
        w1 = rod.natural_frequencies(1)[0]
        hsv[label] = rod.hankel_singular_values()
        band = np.concatenate([[0.0], np.geomspace(1e-3 * w1, 3.0 * w1, 400)])
        loop = np.concatenate([[0.0], np.geomspace(1.0, nyquist, 200)])
        full, full_l = rod.frequency_response(band), rod.frequency_response(loop)
        red = [rod.reduce(n) for n in modes]
        raw = [rod.reduce(n, static_correction=False) for n in modes]
        chirp = _chirp_error(rod, red, 3.0 * w1 / (2 * math.pi))
        for n, r, r0, c in zip(modes, red, raw, chirp, strict=True):
            cases = ((r, band, full), (r0, band, full), (r, loop, full_l), (r0, loop, full_l))
            err = [np.max(np.abs(x.frequency_response(om) - g)) / abs(g[0]) for x, om, g in cases]
            dc = abs(r.static_gain / rod.static_gain - 1)
            rows.append([label, f"{w1 / 2 / math.pi:.4g}", n] + [f"{e:.3e}" for e in err]
                        + [f"{c:.3e}", f"{dc:.1e}"])  # fmt: skip
        if figs_data is None:
            figs_data = (band, full, {f"{n} mode{'s' if n > 1 else ''}": r.frequency_response(band)
                                      for n, r in zip(modes, red, strict=True)})  # fmt: skip
    header = ["plant", "f1 [Hz]", "modes", "H-inf error on [0, 3 f1]", "same, no static correction",
              "H-inf error on [0, 5 kHz]", "same, no static correction", "chirp error 0 -> 3 f1",
              "DC gain error"]  # fmt: skip
    files = [write_csv(out, "ch7_reduction.csv", header, rows),
             save_figure(plot_reduction(*figs_data, title="preset rod (M_L = 0): full mesh vs modal "
                                        "truncation"), out, "fig7_reduction.png")]  # fmt: skip
    first = [r for r in rows if r[0].startswith("preset")]
    s0 = hsv["preset rod, M_L = 0"]
    z = DistributedRod.from_preset()
    impedance = z.area * math.sqrt(z.elastic_modulus * z.density)
    sentence = (
        "Errors are relative to the DC gain. Modal truncation with the static correction keeps the DC gain "
        f"to {max(float(r[8]) for r in rows):.0e}. On the preset rod its H-inf error on [0, 3 f1] falls only "
        f"like 1/n, from {first[0][3]} (1 mode) to {first[-1][3]} (8 modes), and the correction does not "
        f"lower it there ({first[0][4]} to {first[-1][4]} without); in the band the loop sees (up to the "
        f"5 kHz Nyquist frequency of h = 0.1 ms) it gives {first[0][5]} to {first[-1][5]} against "
        f"{first[0][6]} to {first[-1][6]} without. The slow decay is physical: the tip dashpot c = "
        f"{z.tip_damping:g} N s/m is {z.tip_damping / impedance:.2f}x the rod's wave impedance "
        f"A sqrt(E rho) = "
        f"{impedance:.0f} N s/m, so waves are nearly absorbed at the tip and the rod is no low-order system "
        f"(Hankel singular values / sigma_1 = {', '.join(f'{v / s0[0]:.3f}' for v in s0[1:5])}: no model "
        f"of order r beats sigma_(r+1)); the undamped modal basis couples through the concentrated damper. "
        f"With a 200 kg tip mass the first mode dominates and one mode gives {rows[len(modes)][3]}. The "
        f"closed-loop runs use {N_MODES} modes of a {N_ELEMENTS}-element mesh."
    )
    return ReportItem("ch7_reduction", "Distributed rod: reduced-order model error", files, sentence,
                      md_table(header, rows))  # fmt: skip


def _metrics(r, amplitude):
    """RMS and max |y - y_d| [% of the amplitude] after the first reference period, saturated updates."""
    keep = r.timepts >= min(1.0 / FREQ, 0.5 * r.timepts[-1])
    e = (r.outputs - r.reference)[keep] / amplitude * 100
    return float(np.sqrt(np.mean(e * e))), float(np.max(np.abs(e))), r.n_infeasible


def _run(fast, act, design, inverse, e_max, offset, amplitude=AMPLITUDE):
    plant = _models(fast)[0]
    t, _, _ = _reference(fast, offset)
    w = 2 * math.pi * FREQ
    yd, dyd = amplitude * np.sin(w * t) + offset, amplitude * w * np.cos(w * t)
    ctrl = SlidingModeController(design, lam=SEED["lam"], eta=SEED["eta"], e_max=e_max)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)  # saturation is counted and reported
        return simulate_closed_loop(plant, act, ctrl, t, yd, reference_derivative=dyd, inverse_model=inverse,
                                    control_every=N_EVERY)  # fmt: skip


def _resonance_sweep(fast, rod, inv, add):
    """Case 1 at the reachable offset with a tip mass moving f1 down: three switching gains."""
    ratios, rms_l, rms_half, rms_4, zetas = [], [], [], [], []
    for mass in SWEEP_MASSES:
        d = DistributedRod.from_preset(tip_mass=mass, n_elements=N_ELEMENTS)
        f1 = d.natural_frequencies(1)[0] / (2 * math.pi)
        red = d.reduce(N_MODES)
        ratios.append(f1 / FREQ)
        lam = np.linalg.eigvals(red.state_matrix)
        lam = lam[lam.imag > 1e-9 * np.abs(lam)]
        zeta = -lam[np.argmin(np.abs(lam))].real / np.abs(lam).min() if lam.size else math.nan
        zetas.append(zeta)
        label = f"distributed, M_L = {mass:g} kg (zeta1 = {zeta:.2g})"
        rms_l.append(add(label, "lumped", 1, FEASIBLE_OFFSET, f1,
                         _run(fast, red, rod, inv, SEED["e_max"][0], FEASIBLE_OFFSET))[0])  # fmt: skip
        rms_half.append(add(label, "lumped, e_max/2", 1, FEASIBLE_OFFSET, f1,
                            _run(fast, red, rod, inv, 0.5 * SEED["e_max"][0],
                                 FEASIBLE_OFFSET))[0])  # fmt: skip
        rms_4.append(add(label, "lumped, 4 e_max", 1, FEASIBLE_OFFSET, f1,
                         _run(fast, red, rod, inv, 4 * SEED["e_max"][0], FEASIBLE_OFFSET))[0])  # fmt: skip
    return ratios, rms_l, rms_half, rms_4, zetas


def _smc_sentence(v: dict) -> tuple[str, dict]:
    """The computed sentence and verdicts of :func:`smc_on_distributed` (``v``: its locals)."""
    names = ("r_half rod col res zetas ratios rms_l rms_half rms_4 kv fm w1x lumped_half half nc_l nc_m nc_c "
             "nc_cm f10").split()  # fmt: skip
    (r_half, rod, col, res, zetas, ratios, rms_l, rms_half, rms_4, kv, fm, w1x, lumped_half, half, nc_l,
     nc_m, nc_c, nc_cm, f10) = (v[k] for k in names)  # fmt: skip
    keep = (
        r_half.timepts >= 1.0 / FREQ
        if r_half.timepts[-1] > 2.0 / FREQ
        else r_half.timepts >= 0.5 * r_half.timepts[-1]
    )
    stall = float(np.ptp(r_half.outputs[keep])) / (2 * AMPLITUDE) * 100
    # what a DC-gain error costs the switching budget: the law's -a y/b term is a static feedback
    # of gain -a/b = 1/G_design, so a plant gain G shifts u by y (1/G_design - 1/G); times b
    budget = abs(rod.b * (1.0 / rod.static_gain - 1.0 / col.static_gain)) * (FEASIBLE_OFFSET + AMPLITUDE)
    (l1, d1), (l4, d4) = res[(1, OFFSET)], res[(1, FEASIBLE_OFFSET)]
    worst = int(np.argmax(rms_l))
    gain = SEED["eta"] + SEED["e_max"][0]
    thr = math.sqrt(AMPLITUDE * rod.b / gain)
    thr4 = math.sqrt(AMPLITUDE * rod.b / (SEED["eta"] + 4 * SEED["e_max"][0]))
    fail = next((i for i, e in enumerate(rms_l) if e > 2 * l4[0]), len(rms_l) - 1)
    ok = [i for i, e in enumerate(rms_l) if e <= 2 * l4[0]]
    lowest_ok = min(ratios[i] for i in ok) if ok else math.nan
    # where four times e_max still loses the reference (RMS > LOST % of the amplitude) although the
    # estimate says it should track (f1/f_ref >= thr4); the highest such ratio first
    bad4 = sorted((i for i, r in enumerate(ratios) if r >= thr4 and rms_4[i] > LOST),
                  key=lambda i: -ratios[i])  # fmt: skip
    conclusions = {
        "preset rod vs lumped": "same" if abs(d4[0] / l4[0] - 1) < 0.1 else "differs",
        # the 16 x 16 fast grids put M_L = 1000 kg at 2.2x the lumped error, right at the 2x line
        "resonance limit sqrt(A b/K) bracketed": NOT_AT_FAST if v["fast"]
        else ("yes" if ratios[fail] < thr <= ratios[fail - 1] else "no"),
        "4 e_max limit estimate": "contradicted" if bad4 else "holds",
        "non-collocated, lumped design": "loses the reference" if nc_l[0] > LOST else "tracks",
        "non-collocated, DC-matched design": "tracks" if nc_m[0] <= 2 * l4[0] else "fails",
    }
    return (
        f"On the preset geometry (f1 = {f10 / 1e3:.1f} kHz, {f10 / FREQ:.0f}x the {FREQ:g} Hz reference and "
        f"{f10 * N_EVERY * DT:.0f}x the {1 / (N_EVERY * DT):g} Hz control rate) the "
        "reduced distributed rod tracks like the lumped rod with the lumped design model: RMS error "
        f"{d4[0]:.3g}% vs {l4[0]:.3g}% of the amplitude at the reachable offset 0.04% (case 1), "
        f"{d1[0]:.3g}% vs "
        f"{l1[0]:.3g}% on the seed's offset 0.03% whose troughs saturate ({d1[2]} vs {l1[2]} saturated "
        "updates). "
        f"A tip mass that lowers f1 (the lowest pole pair's damping ratio falls from {zetas[1]:.2g} at "
        f"M_L = {SWEEP_MASSES[1]:g} kg to {zetas[-1]:.2g} at {SWEEP_MASSES[-1]:g} kg: the tip dashpot "
        f"cannot damp a heavy mass) keeps the error within 2x the lumped value down to f1/f_ref = "
        f"{lowest_ok:.3g}; the worst case is f1/f_ref = {ratios[worst]:.3g} with {rms_l[worst]:.3g}%"
        f". Why: the law's -a y/b term sets u ~ y/G_design at every update and the switching term moves u "
        f"at most K/b = {gain / rod.b:.2g} ({gain / rod.b / AMPLITUDE * 100:.0f}% of the amplitude) away "
        f"from it, while below its resonance a mass-loaded rod needs the command to lead its static output "
        f"by about A (f_ref/f1)^2; so tracking fails once f1/f_ref < sqrt(A b/K) = {thr:.2g} (observed "
        f"between {ratios[fail]:.3g} and {ratios[fail - 1]:.3g}). By the same estimate four times e_max "
        f"would move that limit to {thr4:.2g}: at f1/f_ref = {ratios[fail]:.3g} the error falls from "
        f"{rms_l[fail]:.3g}% to {rms_4[fail]:.3g}%, at the price of chatter ({rms_4[0]:.3g}% instead of "
        f"{rms_l[0]:.3g}% at M_L = 0)"
        + (f", but the estimate is only a rough bound: at f1/f_ref = {ratios[bad4[0]]:.3g}, above "
           f"{thr4:.2g}, it still loses the reference ({rms_4[bad4[0]]:.3g}%)" if bad4
           else ", and the sweep agrees")
        + f"; neither Kelvin-Voigt damping (zeta1 ~ 0.2: {kv[0]:.3g}%) nor a first-mode design model "
        f"(a = -omega1, b = omega1 G_dc: {fm[0]:.3g}%) "
        + ("brings the error back within 2x the lumped value"
           if min(kv[0], fm[0]) > 2 * l4[0] else "fully cures it (see the table)")
        + f" at f1/f_ref = {w1x / 2 / math.pi / FREQ:.3g}. "
        f"Halving e_max stalls the loop on every plant ({rms_half[0]:.3g}% at M_L = 0, "
        f"{lumped_half[0]:.3g}% on the lumped rod, whose output then spans only {stall:.3g}% of the "
        "reference's range after the first period). "
        f"Non-collocated (HEM strain on the first half, tip strain measured): the lumped design model "
        f"overstates the DC gain by a factor {rod.static_gain / half.static_gain:.3g} ({rod.static_gain:.4g} "
        f"vs {half.static_gain:.3g}), so the loop saturates ({nc_l[2]} saturated "
        "updates, "
        f"RMS {nc_l[0]:.3g}%); the lumped law with b scaled to the rod's DC gain (b = -a G_dc, a change the "
        f"distributed model supplies) recovers {nc_m[0]:.3g}% ({nc_m[2]} saturated). Measuring the active "
        f"segment's strain instead (collocated, DC gain {col.static_gain:.4g} vs the lumped "
        f"{rod.static_gain:.4g}) gives {nc_c[0]:.3g}% with the lumped design and {nc_cm[0]:.3g}% "
        "DC-matched: the "
        "law's -a y/b term is a static feedback, so this "
        f"{abs(col.static_gain / rod.static_gain - 1) * 100:.2g}% "
        f"gain error shifts u by b |1/G_design - 1/G| y <= {budget:.3g} [1/s], a large part of the switching "
        f"budget e_max = {SEED['e_max'][0]:g}: the design model's DC gain must match the measured "
        "output's."
    ), conclusions


def smc_on_distributed(out, fast):
    """Sec. 4.4's SMC on the reduced distributed rod vs the lumped rod; resonance and non-collocation."""
    from ..plot.control import plot_tracking
    from ..plot.distributed import plot_resonance_sweep

    _, inv1, inv2, rod = _models(fast)
    header = ["plant", "design model", "case", "offset", "f1 [Hz]", "RMS error [% of A]",
              "max error [% of A]", "saturated updates"]  # fmt: skip
    rows = []

    def add(plant_label, design_label, case, offset, f1, r, amplitude=AMPLITUDE):
        rms, mx, sat = _metrics(r, amplitude)
        rows.append(
            [plant_label, design_label, case, f"{offset:g}", f"{f1:.4g}", f"{rms:.3g}", f"{mx:.3g}", sat]
        )
        return rms, mx, sat

    dist0 = DistributedRod.from_preset(n_elements=N_ELEMENTS)
    red0 = dist0.reduce(N_MODES)
    f10 = dist0.natural_frequencies(1)[0] / (2 * math.pi)
    res = {}
    for case, inv, e_max in ((1, inv1, SEED["e_max"][0]), (2, inv2, SEED["e_max"][1])):
        for offset in (OFFSET, FEASIBLE_OFFSET):
            rl = _run(fast, rod, rod, inv, e_max, offset)
            rd = _run(fast, red0, rod, inv, e_max, offset)
            res[(case, offset)] = (add("lumped (4.3)", "lumped", case, offset, math.inf, rl),
                                   add("distributed, M_L = 0", "lumped", case, offset, f10, rd))  # fmt: skip
            if case == 1 and offset == FEASIBLE_OFFSET:
                fig_cases = [("lumped rod (4.3)", rl), (f"distributed rod ({N_MODES} modes)", rd)]
    ratios, rms_l, rms_half, rms_4, zetas = _resonance_sweep(fast, rod, inv1, add)
    # two changes that do not help at f1/f_ref ~ 4.4: internal damping, a first-mode design model
    m_x = 3e3
    d_x = DistributedRod.from_preset(tip_mass=m_x, n_elements=N_ELEMENTS)
    w1x = d_x.natural_frequencies(1)[0]
    d_kv = DistributedRod.from_preset(tip_mass=m_x, n_elements=N_ELEMENTS,
                                      kelvin_voigt=2 * 0.2 * d_x.elastic_modulus / w1x)  # zeta1 ~ 0.2
    kv = add(f"distributed, M_L = {m_x:g} kg, Kelvin-Voigt zeta1 ~ 0.2", "lumped", 1, FEASIBLE_OFFSET,
             w1x / (2 * math.pi), _run(fast, d_kv.reduce(N_MODES), rod, inv1, SEED["e_max"][0],
                                       FEASIBLE_OFFSET))  # fmt: skip
    first_mode = RodActuator(-w1x, w1x * d_x.static_gain)  # time constant 1/omega_1, the rod's DC gain
    fm = add(f"distributed, M_L = {m_x:g} kg", "first-mode a = -omega1", 1, FEASIBLE_OFFSET,
             w1x / (2 * math.pi), _run(fast, d_x.reduce(N_MODES), first_mode, inv1, SEED["e_max"][0],
                                       FEASIBLE_OFFSET))  # fmt: skip
    # non-collocated: the HEM strain on the first half, the tip strain measured
    half = DistributedRod.from_preset(n_elements=N_ELEMENTS, active_length=0.5 * dist0.length)
    red_h = half.reduce(N_MODES)
    matched = RodActuator(rod.a, -rod.a * half.static_gain)  # same time constant, the rod's DC gain
    f1h = half.natural_frequencies(1)[0] / (2 * math.pi)
    nc_l = add("passive half, tip output", "lumped", 1, FEASIBLE_OFFSET, f1h,
               _run(fast, red_h, rod, inv1, SEED["e_max"][0], FEASIBLE_OFFSET))  # fmt: skip
    nc_m = add("passive half, tip output", "DC-matched b", 1, FEASIBLE_OFFSET, f1h,
               _run(fast, red_h, matched, inv1, SEED["e_max"][0], FEASIBLE_OFFSET))  # fmt: skip
    col = DistributedRod.from_preset(n_elements=N_ELEMENTS, active_length=0.5 * dist0.length, output="active")
    nc_c = add("passive half, active-segment output", "lumped", 1, FEASIBLE_OFFSET, f1h,
               _run(fast, col.reduce(N_MODES), rod, inv1, SEED["e_max"][0], FEASIBLE_OFFSET))  # fmt: skip
    matched_c = RodActuator(rod.a, -rod.a * col.static_gain)
    nc_cm = add("passive half, active-segment output", "DC-matched b", 1, FEASIBLE_OFFSET, f1h,
                _run(fast, col.reduce(N_MODES), matched_c, inv1, SEED["e_max"][0],
                     FEASIBLE_OFFSET))  # fmt: skip
    r_half = _run(fast, rod, rod, inv1, 0.5 * SEED["e_max"][0], FEASIBLE_OFFSET)
    lumped_half = add("lumped (4.3)", "lumped, e_max/2", 1, FEASIBLE_OFFSET, math.inf, r_half)
    files = [write_csv(out, "ch7_smc.csv", header, rows),
             save_figure(plot_tracking(fig_cases), out, "fig7_smc_tracking.png"),
             save_figure(_titled(plot_resonance_sweep(ratios, {"lumped design model (seed's e_max)": rms_l,
                                                               "same, e_max / 2": rms_half,
                                                               "same, 4 e_max": rms_4},
                                                      FREQ, 1.0 / (N_EVERY * DT)),
                                 "Ch. 7: SMC tracking error against the rod's first resonance"),
                         out, "fig7_resonance_sweep.png")]  # fmt: skip
    sentence, conclusions = _smc_sentence(locals())
    title = "Sec. 4.4's SMC on the distributed rod (lumped design model)"
    return ReportItem("ch7_smc", title, files, sentence, md_table(header, rows), conclusions=conclusions)


ITEMS = [plant_checks, reduction, smc_on_distributed]
