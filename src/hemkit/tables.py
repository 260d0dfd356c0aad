"""Quantized inputs and look-up tables of the implicit-Euler coefficients (seed sec. 2.2.1).

A table stores, for every quantized input level u_l and grid cell, the coefficients of the
implicit-Euler update x_new = [I - A dt]^{-1} x + [I - A dt]^{-1} dt B (eq. 2.36): the
scalars (g, d) for the 180-degree model and the 2x2 matrix plus 2-vector
(n00, n01, n10, n11, d0, d1) for the 90-degree model. Three layouts:

``naive``
    One N_I x N_c block per level: K N_I N_c entries per coefficient. Any E_I grid.
``shifted``
    The rates depend on E_e = E_I + u only; on a uniform E_I grid whose spacing equals the
    input step, level l is rows l .. l + N_I - 1 of one (N_I + K - 1) x N_c table.
``interleaved``
    Input step L times finer than the E_I spacing: L shifted sub-tables of
    (N_I + J - 1) x N_c entries, J = ceil(K / L).

With the E_I-major cell order every level is one contiguous block of N_I N_c entries, so
all layouts run the same kernel with different block offsets.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, replace

import numpy as np

from ._memory import aligned_empty, padded_length
from ._validate import as_finite_array, check_choice, check_int, check_interval, check_positive
from .exceptions import HemkitWarning, ParameterError
from .params import GridParams, InputParams

__all__ = [
    "BAND_MAX_ACTIVE",
    "BAND_MODES",
    "ROUNDING_RULES",
    "TABLE_LAYOUTS",
    "LookupTable",
    "QuantizedInputs",
    "build_table",
    "seed_table_bytes",
    "table_grid_params",
]

TABLE_LAYOUTS = ("naive", "shifted", "interleaved")

#: ``band`` options of :func:`build_table`: 'auto' uses the active-band kernel when it can pay
#: (mean active fraction <= BAND_MAX_ACTIVE), 'on' whenever the model has one, 'off' never;
#: 'settle' is 'on' plus the state-based skip of the batch forward loop (cells a held level
#: leaves unchanged bit for bit are skipped; for held or slowly varying inputs, see
#: docs/performance-notes.md).
BAND_MODES = ("auto", "on", "off", "settle")

#: 'auto' steps through the band when its estimated cost, (mean active cells per level +
#: BAND_ROW_COST x N_I) / (N_I N_c), is <= BAND_MAX_ACTIVE. A row of the band costs a loop set-up
#: and a partial-sum reduction (~16 cells' worth, measured at 40x40 and 80x80 in
#: benchmarks/bench_tables.py); the 90-degree tables are 100% active (no identity entries).
#: 0.75, not 0.9: the thermal preset's 80x80 tables (estimated 0.83) ran 1.20-1.31x slower
#: through the band on the naive layout and no faster on the shifted one in the same-run A/B of
#: benchmarks/bench_ab.md (2-core AVX2 EPYC), so 'auto' keeps them on the dense step.
BAND_MAX_ACTIVE = 0.75
BAND_ROW_COST = 16

#: band edges are rounded outwards to multiples of this many cells (whole vectors, no scalar
#: remainder loop); the extra cells hold identity entries, so the update stays exact
BAND_ALIGN = 8

#: identity update per plane count: 180-degree (g, d); 90-degree (n00, n01, n10, n11, d0, d1)
_IDENTITY = {2: (1.0, 0.0), 6: (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)}

#: plane counts that have an active-band kernel (the 180-degree step)
_BAND_KERNELS = (2,)


#: Tie rules of the quantizer: name -> kernel code (``hemkit._kernels.cells``).
ROUNDING_RULES = {"half_even": 0, "half_away": 1}


@dataclass(frozen=True)
class QuantizedInputs:
    """The quantized input set u_l = minimum + l * step, l = 0 .. n_levels - 1 [V/m].

    Quantization rounds to the nearest level. An input exactly half-way between two levels
    goes to the even level with ``rounding='half_even'`` (default, ``numpy.rint``) or to the
    upper one with ``'half_away'`` (away from zero in the level index, as MATLAB's ``round``
    in hemtool). Inputs outside [minimum, maximum] are clamped to the end levels;
    :meth:`quantize` counts them, and model results report the count and warn.

    Raises
    ------
    ParameterError
        If ``minimum`` or ``maximum`` is not a finite real number or ``minimum >= maximum``,
        ``n_levels`` is not an integer >= 2, or ``rounding`` is not a key of ROUNDING_RULES.

    Examples
    --------
    >>> QuantizedInputs(0.0, 8.0, 9).quantize([2.5, 3.5])[0]
    array([2, 4])
    >>> QuantizedInputs(0.0, 8.0, 9, rounding="half_away").quantize([2.5, 3.5])[0]
    array([3, 4])
    """

    minimum: float
    maximum: float
    n_levels: int
    rounding: str = "half_even"

    def __post_init__(self):
        check_interval("input minimum", self.minimum, "input maximum", self.maximum)
        check_int("n_levels", self.n_levels, minimum=2)
        check_choice("rounding", self.rounding, ROUNDING_RULES)

    @property
    def rounding_code(self) -> int:
        """The kernel code of :attr:`rounding`."""
        return ROUNDING_RULES[self.rounding]

    @classmethod
    def from_params(cls, params: InputParams, rounding: str = "half_even") -> QuantizedInputs:
        """From a preset's ``[input]`` section."""
        return cls(params.field_min, params.field_max, params.n_levels, rounding)

    @property
    def step(self) -> float:
        """Delta u [V/m]."""
        return (self.maximum - self.minimum) / (self.n_levels - 1)

    @property
    def levels(self) -> np.ndarray:
        """All levels u_l, shape (n_levels,)."""
        return self.minimum + self.step * np.arange(self.n_levels)

    @property
    def inverse_step(self) -> float:
        """1 / Delta u [m/V], the factor the compiled quantizer multiplies by."""
        return 1.0 / self.step

    def quantize(self, values) -> tuple[np.ndarray, int]:
        """Nearest level indices (int64) of ``values`` and the number of clamped samples."""
        from ._kernels.cells import quantize_array

        u = np.ascontiguousarray(as_finite_array("values", values).ravel())
        levels = np.empty(u.size, dtype=np.int64)
        clamped = quantize_array(
            u, self.minimum, self.inverse_step, self.n_levels, levels, self.rounding_code
        )
        return levels.reshape(np.shape(values)), int(clamped)


def _as_quantized(input_set) -> QuantizedInputs:
    if isinstance(input_set, QuantizedInputs):
        return input_set
    if isinstance(input_set, InputParams):
        return QuantizedInputs.from_params(input_set)
    raise ParameterError(
        "input_set must be a QuantizedInputs or InputParams (the quantized input range), "
        f"got {type(input_set).__name__}"
    )


def table_grid_params(grid: GridParams, input_set, interleave: int = 1) -> GridParams:
    """``grid`` with the uniform E_I rule the shifted/interleaved layouts need.

    The E_I nodes become ``grid.n_interaction`` trapezoid points with spacing
    ``interleave * input_set.step``, centred on 0. The coercive rule is unchanged.

    Examples
    --------
    16 trapezoid E_I nodes at the 62.5 kV/m step of 65 levels on [-2, 2] MV/m, centred on 0:

    >>> import hemkit as hk
    >>> g = table_grid_params(hk.GridParams(16, 16), QuantizedInputs(-2e6, 2e6, 65))
    >>> g.interaction_rule, g.interaction_range                # +-7.5 steps
    ('trapezoid', (-468750.0, 468750.0))
    """
    q = _as_quantized(input_set)
    lmul = check_int("interleave", interleave)
    half = 0.5 * (grid.n_interaction - 1) * lmul * q.step
    return GridParams(grid.n_coercive, grid.n_interaction, rule=grid.rule,
                      coercive_rule=grid.coercive_rule or grid.rule, interaction_rule="trapezoid",
                      coercive_range=grid.coercive_range, interaction_range=(-half, half),
                      renormalize=grid.renormalize)  # fmt: skip


def seed_table_bytes(layout: str, n_interaction: int, n_coercive: int, n_levels: int,
                     interleave: int = 1, n_coefficients: int = 2, itemsize: int = 8) -> int:  # fmt: skip
    """Table size in bytes by the seed's formulas (sec. 2.2.1, Table 2.2).

    naive: c K N_I N_c; shifted: c (N_I + K - 1) N_c; interleaved: c (N_I + J - 1) N_c L with
    J = ceil(K / L); c = itemsize x coefficients per cell (16 B for 180-degree, 48 B for
    90-degree in double precision).

    Examples
    --------
    Table 2.2's 180-degree layouts at N_I = N_c = 80 and K = 257 levels (16 B per cell):

    >>> seed_table_bytes("naive", 80, 80, 257)        # 16 K N_I N_c
    26316800
    >>> seed_table_bytes("shifted", 80, 80, 257)      # 16 (N_I + K - 1) N_c
    430080
    """
    check_choice("table layout", layout, TABLE_LAYOUTS)
    c = itemsize * n_coefficients
    if layout == "naive":
        return c * n_levels * n_interaction * n_coercive
    lmul = 1 if layout == "shifted" else interleave
    j = math.ceil(n_levels / lmul)
    return c * (n_interaction + j - 1) * n_coercive * lmul


@dataclass(frozen=True)
class LookupTable:
    """Implicit-Euler coefficients for every quantized level (see the module docstring).

    Attributes
    ----------
    layout : str
        'naive', 'shifted' or 'interleaved'.
    inputs : QuantizedInputs
    interleave : int
        L (1 for naive and shifted).
    dt : float
        The time step [s] the coefficients belong to.
    coefficients : ndarray, shape (n_planes, n_padded)
        2 planes (g, d) for 180-degree, 6 for 90-degree; each plane starts on a 64-byte
        boundary (``n_entries`` values, padded to whole cache lines).
    n_entries : int
        Table entries per plane, (rows) x N_c.
    offsets : ndarray of int64, shape (n_levels,)
        Start of level l's contiguous block of N_I N_c entries.
    build_seconds : float
        Wall time spent filling the table.
    band_lo, band_hi : ndarray of int64, shape (n_rows,), or None
        Per table row (effective field), the range of coercive nodes holding every entry that
        is not the identity update; cells outside it are left unchanged bit for bit.
    level_active : ndarray, shape (n_levels,), or None
        Fraction of the N_I N_c cells inside the band, per level.
    band : {'auto', 'on', 'off', 'settle'}
        Whether the models step through the band (see :attr:`uses_band`).
    """

    layout: str
    inputs: QuantizedInputs
    interleave: int
    dt: float
    coefficients: np.ndarray
    offsets: np.ndarray
    build_seconds: float
    n_entries: int = 0
    band_lo: np.ndarray | None = None
    band_hi: np.ndarray | None = None
    level_active: np.ndarray | None = None
    band: str = "auto"

    @property
    def active_fraction(self) -> float:
        """Mean over levels of the fraction of cells a step can change (1.0 if unknown)."""
        return 1.0 if self.level_active is None else float(self.level_active.mean())

    @property
    def band_cost(self) -> float:
        """Estimated band-step cost relative to the dense step (see ``BAND_ROW_COST``)."""
        if self.band_lo is None or self.band_lo.size == 0:
            return math.inf
        n_c = self.n_entries // self.band_lo.size
        return self.active_fraction + BAND_ROW_COST / n_c

    @property
    def uses_band(self) -> bool:
        """True if the table-driven models step only the active band (exact, see ``band``)."""
        if self.band_lo is None or self.coefficients.shape[0] not in _BAND_KERNELS or self.band == "off":
            return False
        return self.band in ("on", "settle") or self.band_cost <= BAND_MAX_ACTIVE

    @property
    def uses_settle(self) -> bool:
        """True if the batch forward loop also skips the cells a held level leaves unchanged."""
        return self.band == "settle" and self.uses_band

    def with_band(self, band: str) -> LookupTable:
        """The same table with another ``band`` mode ('auto', 'on', 'off' or 'settle')."""
        check_choice("band", band, BAND_MODES)
        return replace(self, band=band)

    @property
    def nbytes(self) -> int:
        """Bytes of table data (n_planes x n_entries x 8), the quantity of the seed's formulas."""
        return int(self.coefficients.shape[0] * self.n_entries * self.coefficients.itemsize)

    @property
    def allocated_bytes(self) -> int:
        """Bytes allocated, including the < 64 B per plane of alignment padding."""
        return int(self.coefficients.nbytes)


def _uniform_rows(ei: np.ndarray, q: QuantizedInputs, lmul: int):
    """Rows (effective fields) and level offsets of the shifted/interleaved layouts."""
    spacing = lmul * q.step
    if ei.size > 1 and not np.allclose(np.diff(ei), spacing, rtol=1e-9, atol=0.0):
        raise ParameterError(
            "the shifted/interleaved tables need a uniform E_I grid with spacing "
            f"interleave * input step = {spacing:.6g} V/m; this grid's spacing is "
            f"{np.diff(ei).min():.6g}..{np.diff(ei).max():.6g} V/m. Build the grid with "
            "hemkit.tables.table_grid_params(...) or use layout='naive'"
        )
    k = q.n_levels
    j = math.ceil(k / lmul)
    n_rows = ei.size + j - 1
    s = np.arange(n_rows)
    # sub-table r, row s: E_e = E_I[0] + u_min + r du + s L du
    rows = np.concatenate([ei[0] + q.minimum + r * q.step + s * spacing for r in range(lmul)])
    lev = np.arange(k)
    offsets = (lev % lmul) * n_rows + lev // lmul  # in rows; times n_c below
    return rows, offsets


def build_table(model, input_set, layout: str = "shifted", *, interleave: int = 1,
                dt: float | None = None, band: str = "auto") -> LookupTable:  # fmt: skip
    """Tabulate a model's implicit-Euler coefficients over a quantized input set.

    Parameters
    ----------
    model : HysteresisModel
        A model with ``table_planes`` > 0 (Ferroelectric180: 2, Ferroelectric90: 6); it
        supplies the grid and fills the coefficient planes (``model.fill_table``).
    input_set : QuantizedInputs or InputParams
        The quantized inputs [V/m].
    layout : {'naive', 'shifted', 'interleaved'}
    interleave : int, default 1
        L for 'interleaved' (>= 2); the E_I spacing must be L times the input step.
    dt : float, optional
        Time step [s]; default ``model.dt``.
    band : {'auto', 'on', 'off', 'settle'}, default 'auto'
        Step only the cells a level can change (the active band; bit-identical states).
        'auto' does so when the mean active fraction is <= ``BAND_MAX_ACTIVE`` and the model
        has a band kernel (180-degree); 'off' keeps the dense step.

    Raises
    ------
    ParameterError
        If the model has no implicit-Euler coefficient table, no time step is known, or
        ``interleave`` does not fit the layout (>= 2 for 'interleaved' only).

    Examples
    --------
    >>> import hemkit as hk
    >>> q = QuantizedInputs(-2e6, 2e6, 257)
    >>> grid = table_grid_params(hk.GridParams(8, 8), q)
    >>> m = hk.Ferroelectric180.from_preset(grid=grid, dt=1e-3)
    >>> t = build_table(m, q, "shifted")
    >>> t.nbytes == seed_table_bytes("shifted", 8, 8, 257)
    True
    """
    check_choice("table layout", layout, TABLE_LAYOUTS)
    check_choice("band", band, BAND_MODES)
    planes = getattr(model, "table_planes", 0)
    if not planes:
        raise ParameterError(f"{type(model).__name__} has no implicit-Euler coefficient table")
    q = _as_quantized(input_set)
    dt = model.dt if dt is None else dt
    if dt is None:
        raise ParameterError("look-up tables need the time step: pass dt or build the model with dt=...")
    dt = check_positive("dt", dt)
    lmul = check_int("interleave", interleave)
    if layout == "interleaved" and lmul < 2:
        raise ParameterError("layout='interleaved' needs interleave >= 2 (use 'shifted' for L = 1)")
    if layout != "interleaved" and lmul != 1:
        raise ParameterError(f"interleave={lmul} only applies to layout='interleaved'")
    ei = np.ascontiguousarray(model.grid.interaction_nodes, dtype=float)
    fc = np.ascontiguousarray(model.grid.coercive_nodes, dtype=float)
    ni, nc = ei.size, fc.size
    from ._memory import check_memory, table_bytes  # refuse before allocating the rows and planes

    check_memory({f"{layout} table of {q.n_levels} levels": table_bytes(layout, ni, nc, q.n_levels,
                                                                        model.n_components)},
                 hint="use fewer input levels (n_levels) or a smaller grid")  # fmt: skip
    if layout == "naive":
        rows = (q.levels[:, None] + ei[None, :]).ravel()
        row_offsets = np.arange(q.n_levels) * ni
    else:
        rows, row_offsets = _uniform_rows(ei, q, lmul)
    offsets = (row_offsets * nc).astype(np.int64)
    t0 = time.perf_counter()
    n_entries = rows.size * nc
    coef = aligned_empty((planes, padded_length(n_entries)))
    coef[:, n_entries:] = 0.0
    model.fill_table(rows, dt, coef)
    elapsed = time.perf_counter() - t0
    band_lo = band_hi = level_active = None
    if planes in _IDENTITY:
        band_lo, band_hi, level_active = _table_band(coef, n_entries, nc, ni, offsets, _IDENTITY[planes])
    # Not flagged read-only: numba compiles read-only arrays to measurably slower code
    # (40x40 shifted step ~370 ns vs ~245 ns); the frozen LookupTable is the guard.
    return LookupTable(layout, q, lmul, dt, coef, offsets, elapsed, n_entries, band_lo, band_hi,
                       level_active, band)  # fmt: skip


def _table_band(coef, n_entries, nc, ni, offsets, identity):
    """(band_lo, band_hi, level_active) of a filled table (``_kernels.band``)."""
    from ._kernels.band import level_fractions, table_band

    n_rows = n_entries // nc
    lo = np.empty(n_rows, dtype=np.int64)
    hi = np.empty(n_rows, dtype=np.int64)
    table_band(coef, n_entries, nc, np.array(identity), lo, hi)
    nonempty = hi > lo
    lo[:] = np.where(nonempty, lo // BAND_ALIGN * BAND_ALIGN, 0)
    hi[:] = np.where(nonempty, np.minimum(nc, -(-hi // BAND_ALIGN) * BAND_ALIGN), 0)
    frac = np.empty(offsets.size)
    level_fractions(offsets, nc, ni, lo, hi, frac)
    return lo, hi, frac


def warn_clamped(table: LookupTable, clamped: int) -> None:
    """Warn (HemkitWarning) that ``clamped`` samples fell outside the table's input range."""
    q = table.inputs
    warn_clamped_range(clamped, f"[{q.minimum:.6g}, {q.maximum:.6g}] V/m")


def warn_clamped_range(clamped: int, description: str) -> None:
    """Warn that ``clamped`` samples outside ``description`` were clamped to the end levels."""
    if clamped:
        warnings.warn(
            f"{clamped} input sample(s) outside the tabulated range {description} were clamped "
            "to the end levels (count on the result: n_clamped)",
            HemkitWarning,
            stacklevel=5,
        )
