"""The 90-degree 2x2 implicit solve with tensile prestress (both 90 -> +- rates active)."""

import dataclasses

import numpy as np

import hemkit as hk

from . import naive
from .tolerances import KERNEL_VS_NAIVE

# ------------------------------------------------------------------ 90-degree 2x2 solve


def test_90_kernel_matches_naive_with_tensile_prestress(preset90):
    """Tensile prestress: the athermal 90 -> + and 90 -> - rates are both non-zero somewhere.

    With the preset's compressive prestress they never are, so a dropped off-diagonal term of
    the 2x2 determinant (m01 m10) goes unseen. Kills cells.ie90-det-drop-offdiag.
    """
    mat = dataclasses.replace(preset90.material, prestress=6.0e8)
    m = hk.Ferroelectric90(mat, preset90.densities, hk.GridParams(8, 8), rates="athermal")
    t = 2e-3 * np.arange(30)
    u = 2e5 * np.sin(2 * np.pi * 8 * t)
    both = [
        (r["90+"] > 0 and r["90-"] > 0)
        for fc in m.grid.coercive_nodes
        for ei in m.grid.interaction_nodes
        for r in [naive.rate_90("athermal", u[3] + ei, fc, mat)]
    ]
    assert any(both)
    x0 = m.initial_state("poled").fractions
    sd, st, (xp, xm) = naive.simulate_90(m, t, u, x0, "athermal")
    resp = m.simulate(t, u, initial_state="poled")
    np.testing.assert_allclose(resp.integrals[0], sd, **KERNEL_VS_NAIVE)
    np.testing.assert_allclose(resp.integrals[1], st, **KERNEL_VS_NAIVE)
    np.testing.assert_allclose(resp.final_state.fractions[0], xp, **KERNEL_VS_NAIVE)
    np.testing.assert_allclose(resp.final_state.fractions[1], xm, **KERNEL_VS_NAIVE)
