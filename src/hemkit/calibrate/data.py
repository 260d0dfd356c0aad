"""Measured records for calibration: arrays, CSV or ``.mat``, with documented nuisance terms.

A :class:`Record` holds the model inputs (field E [V/m]; or stress [Pa] and temperature [K])
and one or more measured outputs named as the model names them (``polarization`` [C/m^2],
``strain`` [-]). A record may have no time base (a quasi-static sweep): the fit then uses
the athermal slow-input rule or a nominal sweep rate (see :meth:`Record.time_base`).

Nuisance terms (:class:`Nuisance`) model what real measurements add to the material
response; each is switched on explicitly and fitted with the parameters:

- ``offset``: a constant added to each measured output (charge offset, strain zero);
- ``drift``: a term linear in time, ``c (t - t_0)`` (slow charge or strain drift);
- ``leakage``: ``g int_0^t E dt'`` added to the polarization, the charge a leakage
  conductivity g [S/m] lets through (current density J = g E), which opens the loop;
- ``field_shift``: an imprint E_b [V/m]: the material sees ``E - E_b`` (a shifted loop).

The first three enter the output linearly and are solved for exactly inside each fit
iteration; the field shift is a nonlinear parameter.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validate import as_finite_array, check_positive
from ..exceptions import ParameterError

__all__ = ["Nuisance", "Record", "detect_settling", "read_record", "record_from_charge"]

#: the fewest samples a record may have (a loop needs more; this only catches empty files)
MIN_SAMPLES = 8


@dataclass(frozen=True)
class Nuisance:
    """Which nuisance terms a record's fit includes (see the module docstring).

    Parameters
    ----------
    offset : bool
        Constant per measured output [output unit].
    drift : bool
        Linear-in-time term per measured output [output unit / s] (needs a time base; for a
        record without one, "time" is the nominal time of :meth:`Record.time_base`).
    leakage : bool
        Leakage conductivity g [S/m]: ``g int E dt`` added to the polarization.
    field_shift : bool
        Imprint E_b [V/m] subtracted from the field before the model sees it.

    Examples
    --------
    >>> Nuisance(offset=True, leakage=True)
    Nuisance(offset=True, drift=False, leakage=True, field_shift=False)
    """

    offset: bool = False
    drift: bool = False
    leakage: bool = False
    field_shift: bool = False

    @classmethod
    def parse(cls, text: str | None) -> Nuisance:
        """From a comma list such as ``'offset,drift'`` (``''``, ``'none'`` or None: none)."""
        names = [n.strip() for n in (text or "").split(",") if n.strip() and n.strip() != "none"]
        valid = [f for f in cls.__dataclass_fields__]
        bad = [n for n in names if n not in valid]
        if bad:
            raise ParameterError(f"unknown nuisance term(s) {', '.join(bad)}; valid: {', '.join(valid)}")
        return cls(**{n: True for n in names})

    @property
    def names(self) -> tuple[str, ...]:
        """The switched-on terms."""
        return tuple(n for n in self.__dataclass_fields__ if getattr(self, n))


@dataclass(frozen=True)
class Record:
    """One measured experiment: inputs, measured outputs, optional time base.

    Parameters
    ----------
    inputs : array_like, shape (n_times,) or (n_inputs, n_times)
        Model inputs (field E [V/m]; SMA: stress [Pa] and temperature [K] rows).
    outputs : array_like, shape (n_times,) or (n_measured, n_times)
        Measured outputs, one row per name in ``output_names``.
    output_names : sequence of str
        Model output names of the rows (e.g. ``('polarization',)``, ``('strain',)``).
    timepts : array_like, shape (n_times,), optional
        Strictly increasing times [s]; None for a quasi-static sweep.
    name : str
        Label used in reports and parameter names (``offset[name:polarization]``).
    sigma : sequence of float, optional
        Known measurement standard deviation per output row (same units); default
        estimated from the residuals.
    initial_state : str, optional
        Named model state at the first sample (default the model's first, 'poled');
        ``'auto'``: :func:`~hemkit.calibrate.fit` tries each named state of the model and
        keeps the best (stated in the result).

    Raises
    ------
    ParameterError
        If inputs or outputs are not 1- or 2-D, their sample counts differ, the record has fewer
        than 8 samples, ``timepts`` does not match or does not increase strictly, ``sigma`` does not
        give one value per output, or ``nuisance`` is not a :class:`Nuisance`.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 9)
    >>> rec = Record(2e6 * np.sin(2 * np.pi * t), 0.1 * np.sin(2 * np.pi * t), ("polarization",), timepts=t)
    >>> rec.output_names, rec.inputs.shape          # stored as (n_inputs, n_times)
    (('polarization',), (1, 9))
    """

    inputs: np.ndarray
    outputs: np.ndarray
    output_names: tuple[str, ...] = ("polarization",)
    timepts: np.ndarray | None = None
    name: str = "record"
    sigma: tuple[float, ...] | None = None
    initial_state: str | None = None
    nuisance: Nuisance = field(default_factory=Nuisance)

    def __post_init__(self):
        u = as_finite_array(f"record {self.name!r} inputs", self.inputs)
        y = as_finite_array(f"record {self.name!r} outputs", self.outputs)
        u = u[None, :] if u.ndim == 1 else u
        y = y[None, :] if y.ndim == 1 else y
        if u.ndim != 2 or y.ndim != 2:
            raise ParameterError(f"record {self.name!r}: inputs and outputs must be 1-D or 2-D arrays")
        names = (self.output_names,) if isinstance(self.output_names, str) else tuple(self.output_names)
        if len(names) != y.shape[0]:
            raise ParameterError(
                f"record {self.name!r}: {y.shape[0]} output row(s) but output_names={names}; give one "
                "name per row"
            )
        n = u.shape[1]
        if y.shape[1] != n:
            raise ParameterError(f"record {self.name!r}: inputs have {n} samples, outputs {y.shape[1]}")
        if n < MIN_SAMPLES:
            raise ParameterError(
                f"record {self.name!r} has {n} samples; a fit needs at least {MIN_SAMPLES} (and more "
                "samples than fitted parameters)"
            )
        if self.timepts is not None:
            t = as_finite_array(f"record {self.name!r} timepts", self.timepts, ndim=1)
            if t.size != n:
                raise ParameterError(f"record {self.name!r}: timepts has {t.size} samples, inputs {n}")
            if (np.diff(t) <= 0).any():
                i = int(np.argmax(np.diff(t) <= 0))
                raise ParameterError(
                    f"record {self.name!r}: timepts must increase strictly (at index {i + 1})"
                )
            object.__setattr__(self, "timepts", t)
        if self.sigma is not None:
            s = tuple(check_positive(f"record {self.name!r} sigma", v) for v in np.atleast_1d(self.sigma))
            if len(s) != len(names):
                raise ParameterError(f"record {self.name!r}: give one sigma per output row ({len(names)})")
            object.__setattr__(self, "sigma", s)
        if not isinstance(self.nuisance, Nuisance):
            raise ParameterError(f"record {self.name!r}: nuisance must be a Nuisance")
        object.__setattr__(self, "inputs", u)
        object.__setattr__(self, "outputs", y)
        object.__setattr__(self, "output_names", names)

    @property
    def n_times(self) -> int:
        """Number of samples."""
        return self.inputs.shape[1]

    def skip(self, n: int) -> Record:
        """The record without its first ``n`` samples (settling rows; times keep their origin)."""
        n = int(n)
        if not 0 <= n <= self.n_times - MIN_SAMPLES:
            raise ParameterError(
                f"record {self.name!r}: cannot skip {n} of {self.n_times} samples (keep >= {MIN_SAMPLES})"
            )
        if n == 0:
            return self
        t = None if self.timepts is None else self.timepts[n:]
        return self.replace(inputs=self.inputs[:, n:], outputs=self.outputs[:, n:], timepts=t)

    def time_base(self, nominal_rate: float | None = None) -> np.ndarray:
        """Times [s] for the simulation: ``timepts``, or a nominal one for a quasi-static sweep.

        Without a time base the sweep is assumed to run at the constant rate
        ``|dE/dt| = nominal_rate`` [input unit / s]: t_k = sum_{i<=k} max(|u_i - u_{i-1}|, d) / rate
        with d = 1e-6 of the input range (held inputs still take a little time). Without a
        rate, unit steps (only meaningful for the athermal slow-input rule, which ignores time).
        """
        if self.timepts is not None:
            return self.timepts
        if nominal_rate is None:
            return np.arange(self.n_times, dtype=float)
        rate = check_positive("nominal_rate", nominal_rate)
        u = self.inputs[0] if self.inputs.shape[0] == 1 else self.inputs[-1]
        du = np.abs(np.diff(u))
        floor = 1e-6 * max(float(np.ptp(u)), 1e-300)
        return np.concatenate([[0.0], np.cumsum(np.maximum(du, floor) / rate)])

    def replace(self, **changes) -> Record:
        """A copy with some fields replaced (validated again)."""
        from dataclasses import replace

        return replace(self, **changes)


def detect_settling(inputs, tol: float = 0.02) -> int:
    """Number of leading settling rows: samples held near the start before the sweep begins.

    Instrument files often start with rows at (nearly) constant input while the tester
    settles. The sweep has clearly begun at the first sample whose input differs from the
    first one by more than ``tol`` times the input's peak-to-peak range; from there the
    detection steps back while the input moves monotonically away from the start, to the
    sweep's own starting point. The rows before it are settling rows (0 if the sweep starts
    at once).

    Examples
    --------
    >>> u = np.concatenate([np.zeros(5), np.sin(np.linspace(0, 6.3, 50))])
    >>> detect_settling(u)
    5
    """
    u = np.asarray(inputs, dtype=float)
    u = u[0] if u.ndim == 2 else u
    span = float(np.ptp(u))
    if span == 0:
        return 0
    dev = np.abs(u - u[0])
    moved = np.flatnonzero(dev > tol * span)
    if not moved.size:
        return 0
    # back from the first clear departure along the sweep's monotone start (a slow start
    # stays inside the tolerance band for a few samples); the settling noise ends it
    k = int(moved[0])
    direction = np.sign(u[k] - u[k - 1])
    while k > 0 and np.sign(u[k] - u[k - 1]) == direction and dev[k - 1] < dev[k]:
        k -= 1
    return k


def record_from_charge(
    voltage,
    charge,
    *,
    thickness: float,
    area: float,
    timepts=None,
    name: str = "record",
    nuisance: Nuisance | None = None,
    **kw,
) -> Record:
    """A polarization record from a charge-voltage measurement.

    E = V / thickness [V/m] and P = Q / area [C/m^2] (a parallel-plate sample with electrode
    ``area`` [m^2] and ``thickness`` [m]).
    """
    h = check_positive("thickness", thickness)
    a = check_positive("area", area)
    v = as_finite_array("voltage", voltage, ndim=1)
    q = as_finite_array("charge", charge, ndim=1)
    return Record(v / h, q / a, ("polarization",), timepts, name, nuisance=nuisance or Nuisance(), **kw)


def read_record(
    path,
    *,
    inputs: tuple[str, ...] = ("u",),
    outputs: tuple[str, ...] = ("y",),
    output_names: tuple[str, ...] = ("polarization",),
    time: str | None = "t",
    input_scale: float = 1.0,
    output_scale: float = 1.0,
    skip: int | str = 0,
    **kw,
) -> Record:
    """Read a record from CSV (header names the columns) or ``.mat`` (variables).

    Parameters
    ----------
    path : path
        File. CSV rows: numbers; NaN or missing values are an error naming the line.
    inputs, outputs : tuple of str
        Column (variable) names of the input rows and of the measured output rows.
    output_names : tuple of str
        The model output each ``outputs`` column measures.
    time : str or None
        Time column [s]; None (or absent from the file) for a quasi-static sweep.
    input_scale, output_scale : float
        Factors to SI (e.g. ``input_scale=1/thickness`` for volts, ``output_scale=1/area``
        for coulombs).
    skip : int or 'auto', default 0
        Leading rows to drop (settling rows before the sweep); ``'auto'``: as found by
        :func:`detect_settling`.

    Raises
    ------
    ParameterError
        If ``skip`` is neither a row count nor ``'auto'``, or the file or its columns are invalid
        (the messages of :func:`hemkit.io.read_signal` and :class:`Record`).
    """
    from ..io import read_signal

    path = Path(path)
    cols = tuple(inputs) + tuple(outputs)
    if time is not None:
        try:
            d = read_signal(path, (time, *cols))
        except ParameterError as exc:
            if f"missing column(s) {time}" not in str(exc) and f"variable {time!r}" not in str(exc):
                raise
            d, time = read_signal(path, cols), None
    else:
        d = read_signal(path, cols)
    u = np.vstack([d[c] for c in inputs]) * input_scale
    y = np.vstack([d[c] for c in outputs]) * output_scale
    t = d[time] if time is not None else None
    kw.setdefault("name", path.stem)
    if isinstance(skip, str):
        if skip != "auto":
            raise ParameterError(f"skip must be a number of rows or 'auto', got {skip!r}")
        skip = detect_settling(u[0])
    return Record(u, y, tuple(output_names), t, **kw).skip(skip)
