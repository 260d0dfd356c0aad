"""Generate instrument-style P-V loop files for the calibration walk-through (docs/calibration.md).

Two loops of one PZT disc (thickness 0.2 mm, electrode area 1 cm^2) as a ferroelectric tester
exports them: columns ``Time`` [s], ``Vforce`` [V], ``Charge`` [C]; 100 settling rows near 0 V
before the sweep; a charge offset, a linear drift and a leakage conductivity that keep the loop
from closing; measurement noise. The material response comes from the *thermal*-rate HEM on a
fine 64 x 64 grid with moving nodes -- a different model than the athermal slow-input fit of
the walk-through, so the residual is model error, as on real data. The second loop is the same
device after cycling: lower P_R, a wider coercive distribution and an imprint.

Run ``python examples/make_instrument_csv.py [OUTDIR]`` (default examples/data); the script is
deterministic (numpy.random.default_rng(2026)).
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

from hemkit import load_preset
from hemkit.models import Ferroelectric180
from hemkit.params import GridParams

THICKNESS = 2e-4  # [m]
AREA = 1e-4  # [m^2]
N_SETTLE = 100
N_LOOP = 800  # samples of the two-period sweep
FREQ = 0.5  # [Hz]
V_PEAK = 380.0  # [V] -> 1.9 MV/m


def _loop(material_changes, density_changes, imprint, seed, offset, drift, leakage):
    p = load_preset("pzt_180deg_smith2005")
    p = dataclasses.replace(
        p,
        material=dataclasses.replace(p.material, **material_changes),
        densities=dataclasses.replace(p.densities, **density_changes),
    )
    model = Ferroelectric180.from_preset(p, grid=GridParams(64, 64))
    rng = np.random.default_rng(seed)
    dt = 1.0 / (FREQ * N_LOOP / 2)
    t_settle = dt * np.arange(N_SETTLE)
    t_loop = t_settle[-1] + dt + dt * np.arange(N_LOOP)
    volts = np.concatenate([1e-3 * rng.standard_normal(N_SETTLE),
                            V_PEAK * np.sin(2 * np.pi * FREQ * (t_loop - t_loop[0]))])  # fmt: skip
    t = np.concatenate([t_settle, t_loop])
    field = volts / THICKNESS
    resp = model.simulate(t, field - imprint, initial_state="depoled")
    pol = resp.outputs[0]
    e_int = np.concatenate([[0.0], np.cumsum(0.5 * (field[1:] + field[:-1]) * np.diff(t))])
    pol = pol + offset + drift * t + leakage * e_int + 2e-3 * rng.standard_normal(t.size)
    return t, volts, pol * AREA


def write(outdir: Path) -> list[Path]:
    outdir.mkdir(parents=True, exist_ok=True)
    loops = {
        "pzt_disc_loop1.csv": _loop({"remanence_polarization": 0.28}, {"coercive_mean": 8.0e5},
                                    0.0, 1, 4e-3, 2e-3, 3e-9),  # fmt: skip
        "pzt_disc_loop2.csv": _loop({"remanence_polarization": 0.24},
                                    {"coercive_mean": 8.6e5, "coercive_log_std": 0.42},
                                    6e4, 2, -2e-3, 3e-3, 5e-9),  # fmt: skip
    }
    paths = []
    for name, (t, v, q) in loops.items():
        path = outdir / name
        with open(path, "w", encoding="utf-8") as fh:
            fh.write("Time,Vforce,Charge\n")
            for row in zip(t, v, q, strict=True):
                fh.write(f"{row[0]:.6f},{row[1]:.6f},{row[2]:.6e}\n")
        paths.append(path)
    return paths


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "data"
    for p in write(out):
        print(p)
