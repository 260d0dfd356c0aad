"""A user's own numba-compiled control loop calling hemkit's compiled compensator and model.

The compensator turns a desired polarization into a field (one call of ``stream_invert`` per
sample); a second table-driven model stands in for the actuator (``stream_step``). Both work
on flat float64 buffers built and validated by hemkit once, so the loop runs with no Python
in between. Run: python examples/realtime_numba_loop.py
"""

import time

import numba
import numpy as np

import hemkit as hk
from hemkit.models.realtime import stream_invert, stream_step


@numba.njit(cache=True)
def open_loop_compensation(targets, comp_buf, plant_buf, fields, achieved):
    """For each sample: field = inverse(target); apply it to the plant model."""
    for k in range(targets.shape[0]):
        u = stream_invert(targets[k], comp_buf)
        fields[k] = u
        achieved[k] = stream_step(u, plant_buf)


def main() -> None:
    model = hk.Ferroelectric180.from_preset(grid=hk.GridParams(40, 40), dt=1e-4, table="shifted")
    comp = hk.InverseCompensator(model, initial_state="poled", warm_start=True)
    plant = hk.TableStepper(model, "poled")  # the same model as a stand-in for the actuator
    n = 20_000
    targets = 0.25 * np.sin(2 * np.pi * np.arange(n) / 1000)
    fields = np.empty(n)
    achieved = np.empty(n)
    open_loop_compensation(targets[:2], comp.buffer, hk.TableStepper(model, "poled").buffer,
                           fields[:2], achieved[:2])  # compile (or load from the cache)
    comp = hk.InverseCompensator(model, initial_state="poled", warm_start=True)
    t0 = time.perf_counter()
    open_loop_compensation(targets, comp.buffer, plant.buffer, fields, achieved)
    dt = time.perf_counter() - t0
    err = np.abs(achieved - targets)
    print(f"{n} samples in {dt * 1e3:.1f} ms ({n / dt:,.0f} samples/s, inverse + plant step each)")
    print(f"max |P - P_target| = {err.max():.3g} C/m^2 (quantized input, 257 levels)")


if __name__ == "__main__":
    main()
