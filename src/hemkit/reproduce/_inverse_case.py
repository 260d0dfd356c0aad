"""Helpers shared by the inverse-case items of Chapter 3 (ferroelectric and SMA): match counts and figures."""

from __future__ import annotations

import numpy as np

from ._common import save_figure

MATCH_RTOL = 1e-12


def _with_first_input(inv, first):
    """The inverse inputs with inputs[0] set to the input that produced the initial state.

    ``invert`` does not invert targets[0] (the initial state sets it) and repeats inputs[1]
    there; for plots and loops the known first input is the honest value.
    """
    u = inv.inputs.copy()
    u[0] = first
    return u


def _matched(inv) -> tuple[int, int]:
    scale = max(float(np.ptp(inv.targets)), 1e-300)
    err = np.abs(inv.residuals[1:])
    return int(np.count_nonzero(err <= MATCH_RTOL * scale)), err.size


def _summary(inv, unit_scale: float, unit: str) -> str:
    matched, n = _matched(inv)
    return (
        f"max |error| {np.abs(inv.residuals[1:]).max() * unit_scale:.1e} {unit}, {matched} of {n} "
        f"steps matched, affine correction applied at {int(inv.exact[1:].sum())}, "
        f"{inv.mean_forward_calls:.2f} evaluations per step (worst {int(inv.forward_calls.max())})"
    )


def _inverse_figures(out, name, figs, t, ref_inputs, ref_outputs, inv, input_name, output_name, title,
                     forward_loop=None):  # fmt: skip
    """The time-series figure and the forward/inverse loop figure of one inverse run.

    ``ref_inputs`` is the input that produced the reference, or None for a prescribed
    reference; then ``forward_loop`` = (inputs, outputs) of a forward run that shows the
    model's hysteresis band, and the inverse pair is drawn as points.
    """
    from ..plot import plot_inverse_case, plot_loops_forward_inverse

    first = inv.inputs[1] if ref_inputs is None else ref_inputs[0]
    u = _with_first_input(inv, first)
    y = inv.outputs.copy()
    if ref_inputs is not None:
        y[0] = ref_outputs[0]  # the output of the initial state at the first input
    f1 = plot_inverse_case(t, ref_outputs, y, ref_inputs, u, input_name, output_name, inv.infeasible,
                           title)  # fmt: skip
    if ref_inputs is None:
        f2 = plot_loops_forward_inverse(forward_loop, (u, y), input_name, output_name, title,
                                        ("forward model, thermal cycle", "inverse, then forward"),
                                        points=True)  # fmt: skip
    else:
        f2 = plot_loops_forward_inverse((ref_inputs, ref_outputs), (u, y), input_name, output_name, title)
    return [
        save_figure(f1, out, f"fig{figs[0]}_{name}.png"),
        save_figure(f2, out, f"fig{figs[1]}_{name}.png"),
    ]
