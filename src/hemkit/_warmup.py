"""Compile (or load from cache) every kernel on a tiny grid, so timings exclude compilation."""

from __future__ import annotations

import time

import numpy as np


def warmup() -> float:
    """Compile every hemkit kernel on a tiny problem; return the seconds it took.

    With numba's on-disk cache (``NUMBA_CACHE_DIR``) a second process only loads the
    compiled code, which is much faster than the first compilation.
    """
    from .exact import benchmark_grid
    from .models import Ferroelectric90, Ferroelectric180
    from .params import DensityParams, Ferro90Material, Ferro180Material, GridParams

    t0 = time.perf_counter()
    t = np.array([0.0, 1e-3, 2e-3])
    u = np.array([0.0, 1e6, -1e6])
    dens = DensityParams(7.5e5, 0.3, 1.2e5)
    mat = Ferro180Material(0.3, 1e7, 0.07, thermal_beta=3.75e-3, activation_gamma=1e-4)
    for rates in ("thermal", "activation", "athermal"):
        for method in ("implicit_euler", "bdf2"):
            m = Ferroelectric180(mat, dens, GridParams(4, 4), rates=rates, method=method, dt=1e-3)
            m.step_outputs(u, m.simulate(t, u).final_state)
    for rates in ("thermal", "athermal"):  # switching-aware BDF2 (simulate only)
        Ferroelectric180(mat, dens, GridParams(4, 4), rates=rates, method="bdf2_restart").simulate(t, u)
    m = Ferroelectric180(mat, None, benchmark_grid(5), rates="athermal", method="slow_input", dt=1e-3)
    m.step_outputs(u, m.simulate(t, u).final_state)
    mat90 = Ferro90Material(0.18, 4.6e-4, -2e-4, 5e-8, 3.7e-10, 1.9e-11, -1e7, 0.07, 6e-4)
    for rates in ("activation", "athermal"):
        for method in ("implicit_euler", "bdf2"):
            m = Ferroelectric90(mat90, DensityParams(1.2e5, 0.25, 2.5e5), GridParams(4, 4),
                                rates=rates, method=method, dt=1e-3)  # fmt: skip
            m.step_outputs(u, m.simulate(t, u).final_state)
    from .models import SlowInputFerroelectric180, TableStepper
    from .tables import QuantizedInputs, table_grid_params

    q = QuantizedInputs(-1e6, 1e6, 9)
    for cls, m_ in ((Ferroelectric180, mat), (Ferroelectric90, mat90)):
        for layout in ("naive", "shifted"):
            d = dens if cls is Ferroelectric180 else DensityParams(1.2e5, 0.25, 2.5e5)
            mod = cls(m_, d, table_grid_params(GridParams(4, 4), q), dt=1e-3, table=layout, input_set=q)
            mod.step_outputs(u, mod.simulate(t, u).final_state)
            TableStepper(mod).step(0.0)
    for mode in ("erfc", "tabulated"):
        m = SlowInputFerroelectric180(mat, dens, n_coercive=4, interaction_integral=mode, n_tabulation=9)
        m.step_outputs(u, m.simulate(t, u).final_state)
    from .models import ShapeMemoryAlloy
    from .params import SmaDensityParams, SmaInputParams, SmaMaterial

    smat = SmaMaterial(35e9, 25e9, 0.045, 293.0, 7e6, 5e-23, 1e-2)
    sden = SmaDensityParams(7e7, 0.3, 2e7)
    su = np.vstack([np.full(3, 2e8), [300.0, 350.0, 320.0]])
    for rates in ("thermal", "athermal"):
        m = ShapeMemoryAlloy(smat, sden, GridParams(4, 4), rates=rates, dt=1e-3)
        m.step_outputs(su, m.simulate(t, su).final_state)
        sma = ShapeMemoryAlloy(smat, sden, GridParams(4, 4), rates=rates, table="rates", dt=1e-3,
                               input_set=SmaInputParams(280.0, 400.0, 5, (2e8, 3e8)))  # fmt: skip
        sma.step_outputs(su, sma.simulate(t, su).final_state)
    from .models import ThermalShapeMemoryAlloy
    from .params import SmaThermalParams

    th = ThermalShapeMemoryAlloy(m, SmaThermalParams(0.15, 60.0, 295.0))
    th.simulate(t, np.vstack([np.full(3, 2e8), [0.0, 0.5, 0.2]]), "martensite_plus")
    import warnings

    from .exceptions import HemkitWarning
    from .inverse import InverseCompensator, invert

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HemkitWarning)
        for cls, m_ in ((Ferroelectric180, mat), (Ferroelectric90, mat90)):
            d = dens if cls is Ferroelectric180 else DensityParams(1.2e5, 0.25, 2.5e5)
            mod = cls(m_, d, table_grid_params(GridParams(4, 4), q), dt=1e-3, table="shifted", input_set=q)
            invert(mod, t, mod.simulate(t, u).outputs[-1])
            InverseCompensator(mod).step(0.0)  # compiles stream_invert (the per-call path)
        g4 = table_grid_params(GridParams(4, 4), q)
        mod = Ferroelectric90(mat90, DensityParams(1.2e5, 0.25, 2.5e5), g4, dt=1e-3, table="shifted",
                              input_set=q, strain="mesoscopic")  # fmt: skip
        invert(mod, t, mod.simulate(t, np.abs(u)).strain)  # the E_I-weighted inverse loop
        TableStepper(mod).step(0.0)
        invert(sma, t, sma.simulate(t, su).strain, stress=2e8)
    from .loop import warmup_closed_loop

    warmup_closed_loop()
    from .classical import warmup_kernels

    warmup_kernels()
    from ._kernels import search as _s  # called from Python by the contract inverse

    st, sf = np.zeros(_s.ST_SIZE, dtype=np.int64), np.zeros(_s.SF_SIZE)
    _s.search_init(st, sf, 3, -1, False, 1)
    _s.search_record(st, sf, int(_s.search_next(st)), 0.0, 0.0, 1.0)
    _s.search_choose(st, sf, 0.0)
    from .controllers.optimal import ControlParameterization, RodStrainPlant, TrackingProblem

    ctrl = ControlParameterization(0.02, 2, dt=0.01)  # the adjoint kernels of the optimal control
    plant = RodStrainPlant(mat90, DensityParams(1.2e5, 0.25, 2.5e5), load_preset_actuator(), GridParams(4, 4))
    TrackingProblem(plant, ctrl, np.zeros(3), executor="serial").evaluate(np.array([1e6, -1e6]))
    from .controllers.adaptive import warmup_adaptive

    warmup_adaptive()
    return time.perf_counter() - t0


def load_preset_actuator():
    """The rod of the shipped 90-degree preset (for the warm-up problem)."""
    from .params import load_preset

    return load_preset("pzt_90deg_smith2005").actuator
