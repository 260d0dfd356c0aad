"""Exact periodic benchmark of the athermal 180-degree model (seed sec. 2.2.4).

For the triangle input (2.46) u(t) = -a + k t on [0, T], 3a - k t on [T, 2T] (k = 2a/T)
and athermal rates (2.16), each cell obeys the switched linear ODE (2.47). Its periodic
solution is known in closed form (2.48); this module evaluates it (with the corrected
constants, see Notes) and runs the seed's implicit-Euler/BDF2 accuracy study (Fig. 2.3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import as_finite_array, check_int, check_positive
from .grid import Grid, quadrature
from .params import Ferro180Material

__all__ = [
    "BenchmarkStudy",
    "benchmark_grid",
    "exact_periodic_fraction",
    "run_benchmark_study",
    "triangle_wave",
]


def triangle_wave(timepts, amplitude: float, period: float) -> np.ndarray:
    """The periodic triangle input (2.46): -a at t = 0, +a at t = period/2.

    Parameters
    ----------
    timepts : array_like
        Times [s].
    amplitude : float
        a (input units, e.g. V/m).
    period : float
        2T [s].

    Examples
    --------
    >>> triangle_wave([0.0, 0.25, 0.5, 1.0], amplitude=2.0, period=1.0)
    array([-2.,  0.,  2., -2.])
    """
    a = check_positive("amplitude", amplitude)
    p = check_positive("period", period)
    s = np.mod(np.asarray(timepts, dtype=float), p) / (0.5 * p)  # in [0, 2)
    return np.where(s <= 1.0, -a + 2.0 * a * s, 3.0 * a - 2.0 * a * s)


def exact_periodic_fraction(
    timepts,
    interaction_fields,
    coercive_field: float,
    amplitude: float,
    period: float,
    relaxation_time: float,
    *,
    static_fraction: float = np.nan,
) -> np.ndarray:
    """Periodic x+(t, E_I, F_c) of the athermal model under the triangle input.

    Parameters
    ----------
    timepts : array_like, shape (n_times,)
        Times [s].
    interaction_fields : array_like, shape (n_fields,)
        E_I values (input units).
    coercive_field : float
        F_c > 0.
    amplitude, period : float
        a and 2T of :func:`triangle_wave`.
    relaxation_time : float
        tau [s].
    static_fraction : float, default nan
        Value for cells that never switch (|E_I| < F_c - a, case 6), where the periodic
        state is the arbitrary initial one.

    Returns
    -------
    ndarray, shape (n_fields, n_times)

    Notes
    -----
    With t1 = (a - E_I - F_c)/k, t2 = (a - E_I + F_c)/k, t3 = (3a + E_I - F_c)/k and
    t4 = (3a + E_I + F_c)/k, the cell decreases on [t4, 2T) and [0, t1), is static on
    [t1, t2) and [t3, t4) and increases on [t2, t3). The seed prints
    t0_D = (2a - E_I - F_c)/k and t1_D = (2a + E_I - F_c)/k; the times spent decreasing and
    increasing are t0_D = t1 + (2T - t4) = 2(a - E_I - F_c)/k and
    t1_D = t3 - t2 = 2(a + E_I - F_c)/k. Matching x1 = (x0 - 1) e^{-t1_D/tau} + 1 with
    x0 = x1 e^{-t0_D/tau} gives x1 = (1 - e^{-t1_D/tau}) / (1 - e^{-(t0_D + t1_D)/tau}) and
    x0 = (1 - e^{t1_D/tau}) / (1 - e^{(t0_D + t1_D)/tau}) (the seed prints 1 + e^{t1_D/tau}
    in x0's numerator). The last branch of (2.48) holds on t4 <= t <= 2T (printed: T).
    See docs/seed-errata.md, E6-E8.
    """
    t = as_finite_array("timepts", timepts, ndim=1)
    ei = as_finite_array("interaction_fields", interaction_fields, ndim=1)[:, None]
    fc = check_positive("coercive_field", coercive_field)
    a = check_positive("amplitude", amplitude)
    period = check_positive("period", period)
    tau = check_positive("relaxation_time", relaxation_time)
    k = 4.0 * a / period  # 2a/T with T = period/2
    s = np.mod(t, period)[None, :]
    out = np.empty((ei.shape[0], t.size))

    up = ei >= np.maximum(a - fc, fc - a)  # cases 2-3: only ever increasing or static
    down = ei <= np.minimum(fc - a, a - fc)  # cases 4-5
    case1 = (ei > fc - a) & (ei < a - fc)
    out[:] = static_fraction  # case 6
    out[np.broadcast_to(up, out.shape)] = 1.0
    out[np.broadcast_to(down & ~up, out.shape)] = 0.0

    t1 = (a - ei - fc) / k
    t2 = (a - ei + fc) / k
    t3 = (3 * a + ei - fc) / k
    t4 = (3 * a + ei + fc) / k
    t0d = 2.0 * t1
    t1d = t3 - t2
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        x1 = -np.expm1(-t1d / tau) / -np.expm1(-(t0d + t1d) / tau)
        x0 = x1 * np.exp(-t0d / tau)
        val = np.select(
            [s < t1, s < t2, s < t3, s < t4],
            [
                x1 * np.exp(-(s + 0.5 * t0d) / tau),
                np.broadcast_to(x0, s.shape if x0.shape == () else np.broadcast_shapes(x0.shape, s.shape)),
                (x0 - 1.0) * np.exp(-(s - t2) / tau) + 1.0,
                np.broadcast_to(x1, np.broadcast_shapes(x1.shape, s.shape)),
            ],
            default=x1 * np.exp(-(s - t4) / tau),
        )
    mask = np.broadcast_to(case1, out.shape)
    out[mask] = val[mask]
    return out


def benchmark_grid(n_interaction: int = 201, coercive_field: float = 5.0, field_range: float = 5.0) -> Grid:
    """The seed's benchmark grid: one F_c, trapezoid in E_I on [-5, 5], nu_I standard normal.

    Examples
    --------
    >>> g = benchmark_grid(11)
    >>> g.coercive_nodes, g.interaction_nodes.shape
    (array([5.]), (11,))
    """
    n = check_int("n_interaction", n_interaction, minimum=2)
    ei, w = quadrature("trapezoid", n, -field_range, field_range)
    nu = np.exp(-0.5 * ei**2) / np.sqrt(2 * np.pi)
    return Grid.from_nodes([coercive_field], [1.0], ei, w * nu)


@dataclass(frozen=True)
class BenchmarkStudy:
    """Relative errors of the numerical methods against the exact periodic solution.

    ``max_error[m][i, j]`` / ``mean_error[m][i, j]``: method ``m``, period ``periods[i]``,
    step ``periods[i] / steps_per_period[j]``; errors in int x+ nu_I dE_I over
    ``n_cycles`` periods started from the exact periodic state.
    """

    periods: tuple[float, ...]
    steps_per_period: tuple[int, ...]
    methods: tuple[str, ...]
    max_error: dict
    mean_error: dict
    n_cycles: int

    def observed_order(self, method: str, which: str = "max") -> np.ndarray:
        """log10 of the error ratio per tenfold refinement, shape (n_periods, n_steps - 1)."""
        e = (self.max_error if which == "max" else self.mean_error)[method]
        ratio = np.log10(self.steps_per_period[1] / self.steps_per_period[0])
        return np.log10(e[:, :-1] / e[:, 1:]) / ratio

    def to_markdown(self) -> str:
        """The study as a Markdown table."""
        lines = ["| method | period 2T [s] | h | max rel. error | mean rel. error |",
                 "|---|---:|---:|---:|---:|"]  # fmt: skip
        for m in self.methods:
            for i, p in enumerate(self.periods):
                for j, n in enumerate(self.steps_per_period):
                    lines.append(
                        f"| {m} | {p:g} | 2T/{n} | {self.max_error[m][i, j]:.3e} | "
                        f"{self.mean_error[m][i, j]:.3e} |"
                    )
        return "\n".join(lines)


def run_benchmark_study(
    periods=(1.0, 0.1, 0.01),
    steps_per_period=(10, 100, 1000),
    methods=("implicit_euler", "bdf2"),
    *,
    n_cycles: int = 3,
    amplitude: float = 10.0,
    coercive_field: float = 5.0,
    relaxation_time: float = 0.05,
    n_interaction: int = 201,
) -> BenchmarkStudy:
    """Reproduce the seed's Fig. 2.3 study (defaults are the seed's settings).

    Each run starts from the exact periodic state at t = 0 and is compared with the exact
    solution at every time step over ``n_cycles`` periods.
    """
    from .models import Ferroelectric180

    grid = benchmark_grid(n_interaction, coercive_field)
    material = Ferro180Material(1.0, 1.0, relaxation_time)
    ei = grid.interaction_nodes
    w = grid.interaction_weights
    max_err = {m: np.empty((len(periods), len(steps_per_period))) for m in methods}
    mean_err = {m: np.empty_like(max_err[m]) for m in methods}
    for i, period in enumerate(periods):
        for j, n in enumerate(steps_per_period):
            t = np.linspace(0.0, n_cycles * period, n_cycles * n + 1)
            u = triangle_wave(t, amplitude, period)
            exact_x = exact_periodic_fraction(t, ei, coercive_field, amplitude, period,
                                              relaxation_time)  # fmt: skip
            exact = w @ exact_x
            for m in methods:
                model = Ferroelectric180(material, None, grid, rates="athermal", method=m)
                resp = model.simulate(t, u, initial_state=exact_x[:, 0][:, None])
                rel = np.abs(resp.integrals[0] - exact) / np.abs(exact)
                max_err[m][i, j] = rel[1:].max()
                mean_err[m][i, j] = rel[1:].mean()
    return BenchmarkStudy(tuple(periods), tuple(steps_per_period), tuple(methods),
                          max_err, mean_err, n_cycles)  # fmt: skip
