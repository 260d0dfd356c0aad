"""Identification of PI and Preisach models: weights by bounded linear least squares.

The PI weights (p0, w_i) and the Preisach relay weights mu_ij enter the output linearly, so
for a fixed threshold grid the fit is a linear least-squares problem with bounds
(weights >= 0, the offset free), solved by :func:`scipy.optimize.nnls` (Lawson-Hanson,
exact; a free offset is split into a positive and a negative part). Columns are scaled to
unit norm first (the input column is in V/m, the others in output units). A record is an
input series and the measured output series; an output offset (a sensor zero, a nuisance
term) is fitted with the weights unless ``offset=False``.

Default grids (documented, data-driven):

- PI thresholds: r_i = i (u_max - u_min) / (2 (n + 1)), i = 1..n, n = 12 (a play wider
  than half the input span never moves after the first sweep);
- Preisach: n = 16 cells over the record's input range [u_min, u_max] (n (n + 1) / 2 = 136
  relays with thresholds on the cell centres).

``skip`` drops the first samples from the fit: before the input has visited its extremes
the model state depends on the unknown initial state, afterwards it does not.

Each fit takes either plain arrays ``(inputs, outputs)`` or one
:class:`hemkit.calibrate.Record` (the calibration data interface) as ``inputs`` with
``outputs`` omitted: its single input and output rows are fitted and its
``Nuisance(offset=True)`` switches on the free output offset (``offset`` then defaults to
the record's nuisance). The other nuisance terms (drift, leakage, field shift) have no
counterpart in these linear fits and raise.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .._validate import as_finite_array, check_finite, check_int
from ..exceptions import ParameterError
from ._base import ClassicalModel
from .pi import Envelope, PrandtlIshlinskii, check_thresholds
from .preisach import PreisachModel

__all__ = [
    "ClassicalFit",
    "default_pi_thresholds",
    "fit_generalized_pi",
    "fit_pi",
    "fit_preisach",
    "fit_preisach_forc",
    "forc_inputs",
]

DEFAULT_N_THRESHOLDS = 12
DEFAULT_N_CELLS = 16


@dataclass(frozen=True)
class ClassicalFit:
    """Result of an identification.

    Attributes
    ----------
    model : PrandtlIshlinskii or PreisachModel
        The identified model (its ``input_range`` is the identified range).
    rms : float
        Root-mean-square residual on the fitted samples (output units).
    rms_percent : float
        ``rms`` as a percentage of the measured loop height max(y) - min(y).
    n_samples : int
        Samples used in the fit.
    success : bool
    message : str
        The solver's status message.
    """

    model: ClassicalModel
    rms: float
    rms_percent: float
    n_samples: int
    success: bool
    message: str


#: largest regressor matrix (bytes) the fits build before refusing with a clear message
MAX_REGRESSOR_BYTES = 2e9


def _check_size(n_rows: int, n_cols: int) -> None:
    need = 8.0 * n_rows * n_cols
    if need > MAX_REGRESSOR_BYTES:
        raise ParameterError(
            f"the fit would build a {n_rows} x {n_cols} regressor matrix ({need / 1e9:.1f} GB > "
            f"{MAX_REGRESSOR_BYTES / 1e9:.0f} GB): decimate the record or use fewer cells/thresholds"
        )


#: the model options every fit passes on to the fitted model
MODEL_OPTIONS = ("dt", "input_name", "input_unit", "output_name", "output_unit")


def _fit_record(where, model_options, inputs, outputs, offset, skip, input_range):
    """What every fit starts with: known model options, the record, its skip and input range.

    Returns ``(u, y, skip, offset, input_range)``.
    """
    unknown = sorted(set(model_options) - set(MODEL_OPTIONS))
    if unknown:
        raise ParameterError(f"{where}: unknown keyword(s) {unknown}; valid: {sorted(MODEL_OPTIONS)}")
    inputs, outputs, offset = _unpack(inputs, outputs, offset)
    u, y, skip = _record(inputs, outputs, skip)
    return u, y, skip, offset, _range(u, input_range)


def _unpack(inputs, outputs, offset):
    """(inputs, outputs, offset) from arrays or a :class:`hemkit.calibrate.Record`."""
    from ..calibrate.data import Record

    if not isinstance(inputs, Record):
        if outputs is None:
            raise ParameterError("give the outputs with the inputs, or a hemkit.calibrate.Record")
        return inputs, outputs, True if offset is None else bool(offset)
    rec = inputs
    if outputs is not None:
        raise ParameterError("give either a Record or (inputs, outputs), not both")
    if rec.inputs.shape[0] != 1 or rec.outputs.shape[0] != 1:
        raise ParameterError(
            f"record {rec.name!r} has {rec.inputs.shape[0]} input and {rec.outputs.shape[0]} output "
            "row(s); the classical fits take one of each"
        )
    other = [n for n in rec.nuisance.names if n != "offset"]
    if other:
        raise ParameterError(
            f"record {rec.name!r}: nuisance term(s) {', '.join(other)} are not supported by the classical "
            "fits (only offset)"
        )
    return rec.inputs[0], rec.outputs[0], rec.nuisance.offset if offset is None else bool(offset)


def _record(inputs, outputs, skip):
    u = np.ascontiguousarray(as_finite_array("inputs", inputs, ndim=1))
    y = as_finite_array("outputs", outputs, ndim=1)
    if u.size != y.size:
        raise ParameterError(f"inputs has {u.size} samples but outputs has {y.size}; they must match")
    skip = check_int("skip", skip, minimum=0)
    if u.size - skip < 3:
        raise ParameterError(f"the record needs at least 3 samples after skip={skip}, got {u.size}")
    return u, y, skip


def _range(u, input_range):
    lo, hi = float(u.min()), float(u.max())
    if input_range is None:
        if not hi > lo:
            raise ParameterError("the input record is constant: nothing to identify")
        return lo, hi
    a, b = (check_finite("input_range", v) for v in input_range)
    if not b > a:
        raise ParameterError(f"input_range must be increasing, got ({a!r}, {b!r})")
    tol = 1e-9 * (b - a)
    if lo < a - tol or hi > b + tol:
        i = int(np.argmax((u < a - tol) | (u > b + tol)))
        raise ParameterError(
            f"the data leave the identification range [{a:.6g}, {b:.6g}]: inputs[{i}] = {u[i]!r}; "
            "widen input_range or trim the record"
        )
    return a, b


def _solve(columns, y, lower, penalty=None):
    """Least squares with coefficients >= 0 (``lower`` 0) or free (``lower`` -inf).

    Solved by :func:`scipy.optimize.nnls` on unit-norm columns, a free coefficient split into
    a positive and a negative part. Returns (coefficients, result) with ``result.success``,
    ``result.message``.
    """
    from types import SimpleNamespace

    from scipy.optimize import nnls

    a = np.column_stack(columns)
    norms = np.linalg.norm(a, axis=0)
    norms[norms == 0] = 1.0
    a = a / norms
    rhs = y
    if penalty is not None:
        a = np.vstack([a, penalty / norms])
        rhs = np.concatenate([y, np.zeros(penalty.shape[0])])
    free = np.nonzero(~np.isfinite(np.asarray(lower, float)))[0]
    x, _ = nnls(np.hstack([a, -a[:, free]]), rhs, maxiter=50 * a.shape[1])
    coef = x[: a.shape[1]].copy()
    coef[free] -= x[a.shape[1] :]
    return coef / norms, SimpleNamespace(success=True, message="nnls (Lawson-Hanson) converged")


def default_pi_thresholds(inputs, n_thresholds: int = DEFAULT_N_THRESHOLDS) -> np.ndarray:
    """r_i = i (u_max - u_min) / (2 (n + 1)), i = 1..n (input units).

    Raises
    ------
    ParameterError
        If the input record is constant.

    Examples
    --------
    >>> default_pi_thresholds([-1.0, 1.0], n_thresholds=3)   # i (u_max - u_min) / 8
    array([0.25, 0.5 , 0.75])
    """
    u = as_finite_array("inputs", inputs, ndim=1)
    n = check_int("n_thresholds", n_thresholds, minimum=1)
    span = float(np.ptp(u))
    if span <= 0:
        raise ParameterError("the input record is constant: no threshold grid")
    return np.arange(1, n + 1) * span / (2 * (n + 1))


def fit_pi(
    inputs,
    outputs=None,
    *,
    thresholds=None,
    n_thresholds: int = DEFAULT_N_THRESHOLDS,
    offset: bool | None = None,
    input_range=None,
    initial_state="virgin",
    skip: int = 0,
    loading_envelope: Envelope | None = None,
    unloading_envelope: Envelope | None = None,
    **model_options,
) -> ClassicalFit:
    """Identify p0, the play weights and the offset of a PI operator by NNLS.

    Parameters
    ----------
    inputs, outputs : array_like, shape (n_times,)
        The record (input units, output units); or a :class:`hemkit.calibrate.Record` as
        ``inputs`` and no ``outputs`` (see the module docstring).
    thresholds : array_like, optional
        Play half-widths r_i > 0, strictly increasing; default :func:`default_pi_thresholds`.
    n_thresholds : int, default 12
        Size of the default grid.
    offset : bool, optional
        Fit an output offset (default True for arrays, the record's ``Nuisance.offset`` for
        a Record).
    input_range : (float, float), optional
        The identification range (default the data's range); data outside raise.
    initial_state : str, default 'virgin'
        State of the plays at the first sample.
    skip : int, default 0
        Leading samples left out of the fit (they are still simulated).
    loading_envelope, unloading_envelope : Envelope, optional
        Fit the generalised PI operator with these (fixed) envelope functions.
    **model_options
        ``dt``, ``input_name``, ``input_unit``, ``output_name``, ``output_unit``.

    Returns
    -------
    ClassicalFit
        ``model`` is a :class:`PrandtlIshlinskii` (a generalised one when envelopes are given).

    Raises
    ------
    ParameterError
        If a keyword is unknown (the message lists the valid ones), or the thresholds or the record
        are invalid.

    Examples
    --------
    >>> u = 2.0 * np.sin(np.linspace(0, 6 * np.pi, 600)) * np.linspace(1, 0.3, 600)
    >>> true = PrandtlIshlinskii([0.3, 0.8, 1.4], [0.5, 0.3, 0.2], linear_weight=0.4, input_range=(-2, 2))
    >>> y = true.simulate(np.arange(600.0), u).outputs[0]
    >>> fit = fit_pi(u, y, thresholds=[0.3, 0.8, 1.4])
    >>> np.round(fit.model.play_weights, 6).tolist(), round(fit.model.linear_weight, 6)
    ([0.5, 0.3, 0.2], 0.4)
    """
    u, y, skip, offset, rng = _fit_record("fit_pi", model_options, inputs, outputs, offset, skip,
                                          input_range)  # fmt: skip
    r = (
        default_pi_thresholds(u, n_thresholds)
        if thresholds is None
        else check_thresholds("thresholds", thresholds)
    )
    return _fit_pi_weights(u, y, r, offset, rng, initial_state, skip, loading_envelope, unloading_envelope,
                           model_options)  # fmt: skip


def _fit_pi_weights(u, y, r, offset, rng, initial_state, skip, loading, unloading, model_options):
    """NNLS of p0, the play weights on thresholds ``r`` and the offset: the core of :func:`fit_pi`.

    Takes a record already prepared by :func:`_fit_record` and valid thresholds; it checks only that
    the record has more samples than unknowns.
    """
    kw = {"input_range": rng, "loading_envelope": loading, "unloading_envelope": unloading}
    unit = PrandtlIshlinskii(r, np.ones(r.size), **kw)
    _check_size(u.size, r.size + 2)
    z = unit.play_outputs(u, initial_state)
    cols = [u[skip:]] + list(z[:, skip:])
    lower = [0.0] * (1 + r.size)
    if offset:
        cols.append(np.ones(u.size - skip))
        lower.append(-np.inf)
    coef, res = _solve(cols, y[skip:], lower)
    model = PrandtlIshlinskii(
        r,
        coef[1 : 1 + r.size],
        linear_weight=coef[0],
        offset=coef[-1] if offset else 0.0,
        **kw,
        **model_options,
    )
    return _fit_result_state(model, u, y, skip, res, initial_state)


def _fit_result_state(model, u, y, skip, res, initial_state):
    pred = model.simulate(np.arange(u.size, dtype=float), u, initial_state=initial_state).outputs[0]
    return _classical_fit(model, pred[skip:], y[skip:], res)


def _classical_fit(model, pred, target, res):
    """The :class:`ClassicalFit` of ``model`` from its predictions of the fitted samples ``target``."""
    rms = float(np.sqrt(np.mean((pred - target) ** 2)))
    height = float(np.ptp(target))
    return ClassicalFit(
        model,
        rms,
        100.0 * rms / height if height > 0 else np.inf,
        int(target.size),
        bool(res.success),
        str(res.message),
    )


def fit_generalized_pi(
    inputs,
    outputs=None,
    *,
    n_thresholds: int = DEFAULT_N_THRESHOLDS,
    offset: bool | None = None,
    input_range=None,
    initial_state="virgin",
    skip: int = 0,
    max_nfev: int = 60,
    **model_options,
) -> ClassicalFit:
    """Fit a generalised PI operator with a common saturating envelope.

    gamma(u) = tanh(a (u - c)) / a (unit slope at c, saturating at c +- 1/a) on both branches;
    a > 0 and c are fitted by :func:`scipy.optimize.least_squares` around the NNLS of
    :func:`fit_pi` (variable projection: the weights are re-solved at every trial envelope).
    Thresholds: the default grid over the span of gamma(u) on the record. ``inputs`` may be a
    :class:`hemkit.calibrate.Record` (``outputs`` omitted), as for :func:`fit_pi`.
    """
    from scipy.optimize import least_squares

    u, y, skip, offset, rng = _fit_record("fit_generalized_pi", model_options, inputs, outputs, offset,
                                          skip, input_range)  # fmt: skip
    half = 0.5 * (rng[1] - rng[0])
    mid = 0.5 * (rng[1] + rng[0])

    def build(x):
        a = np.exp(x[0]) / half
        env = Envelope(1.0 / a, a, mid + x[1] * half)
        r = default_pi_thresholds(env.evaluate(u), n_thresholds)
        return _fit_pi_weights(u, y, r, offset, rng, initial_state, skip, env, env, model_options)

    def residual(x):
        m = build(x).model
        return (m.simulate(np.arange(u.size, dtype=float), u, initial_state=initial_state).outputs[0] - y)[
            skip:
        ]

    starts = [np.array([np.log(v), 0.0]) for v in (0.3, 1.0, 2.0)]
    x0 = min(starts, key=lambda x: build(x).rms)
    res = least_squares(
        residual, x0, bounds=([np.log(1e-3), -0.5], [np.log(20.0), 0.5]), max_nfev=max_nfev, diff_step=1e-4
    )
    fit = build(res.x)
    return dataclasses.replace(fit, success=bool(res.success) and fit.success, message=str(res.message))


def _difference_matrix(n: int) -> np.ndarray:
    """First differences between neighbouring relays of the triangle (rows i+1/j, i/j+1)."""
    index = -np.ones((n, n), dtype=int)
    ii, jj = np.tril_indices(n)
    index[ii, jj] = np.arange(ii.size)
    rows = []
    for i, j in zip(ii, jj, strict=True):
        for a, b in ((i + 1, j), (i, j + 1)):
            if a < n and b <= a and index[a, b] >= 0:
                d = np.zeros(ii.size)
                d[index[i, j]], d[index[a, b]] = -1.0, 1.0
                rows.append(d)
    return np.array(rows).reshape(-1, ii.size)


def _fit_preisach_weights(u, y, sel, n_cells, rng, initial_state, lam, linear, offset, model_options):
    """NNLS of the relay weights (and p0, offset) on the samples ``sel`` (a slice or indices).

    The core of :func:`fit_preisach` and :func:`fit_preisach_forc`: the relays are simulated over the
    whole record from ``initial_state`` and fitted on ``sel``; ``lam`` >= 0 weighs the smoothness
    penalty lambda ||D mu||^2 against the mean squared residual. Validates nothing but the record's
    size. Returns (model, solver result).
    """
    unit = PreisachModel(np.tril(np.ones((n_cells, n_cells))), rng)
    _check_size(u.size, unit.alpha.size + 2)
    gam = unit.relay_states(u, initial_state)[:, sel]
    t = gam.shape[1]
    cols = list(gam)
    lower = [0.0] * gam.shape[0]
    if linear:
        cols.append(u[sel])
        lower.append(0.0)
    if offset:
        cols.append(np.ones(t))
        lower.append(-np.inf)
    penalty = None
    if lam > 0:
        d = _difference_matrix(n_cells)
        penalty = np.hstack([d, np.zeros((d.shape[0], len(cols) - gam.shape[0]))]) * np.sqrt(lam * t)
    coef, res = _solve(cols, y[sel], lower, penalty)
    k = gam.shape[0]
    model = PreisachModel(
        coef[:k],
        rng,
        linear_weight=coef[k] if linear else 0.0,
        offset=coef[-1] if offset else 0.0,
        **model_options,
    )
    return model, res


def fit_preisach(
    inputs,
    outputs=None,
    *,
    n_cells: int = DEFAULT_N_CELLS,
    input_range=None,
    smoothness: float = 0.0,
    linear: bool = True,
    offset: bool | None = None,
    initial_state: str = "negative",
    skip: int = 0,
    **model_options,
) -> ClassicalFit:
    """Identify the relay weights (and p0, offset) of a discrete Preisach model by NNLS.

    Parameters
    ----------
    inputs, outputs : array_like, shape (n_times,), or a Record as ``inputs``
        As for :func:`fit_pi`.
    n_cells : int, default 16
        Cells n of the relay grid over ``input_range`` (n (n + 1) / 2 relays).
    input_range : (float, float), optional
        The relay grid's range (default the data's range); data outside raise.
    smoothness : float, default 0
        lambda >= 0 of the penalty lambda ||D mu||^2 added to the mean squared residual
        (1/T) ||A mu - y||^2; D holds first differences between neighbouring relays, so
        lambda is dimensionless. Useful with few or noisy data.
    linear : bool, default True
        Fit the reversible term p0 u (p0 >= 0).
    offset : bool, optional
        As for :func:`fit_pi`.
    initial_state : {'negative', 'positive', 'demagnetized'}
        Relay states at the first sample (``'demagnetized'``: after an AC demagnetization,
        the start of a measured virgin loop).
    skip : int, default 0
        Leading samples left out of the fit.
    **model_options
        As for :func:`fit_pi`.

    Returns
    -------
    ClassicalFit
        ``model`` is a :class:`PreisachModel` on the relay grid over ``input_range``.

    Raises
    ------
    ParameterError
        If a keyword is unknown (the message lists the valid ones) or ``smoothness < 0``.
    """
    u, y, skip, offset, rng = _fit_record("fit_preisach", model_options, inputs, outputs, offset, skip,
                                          input_range)  # fmt: skip
    lam = check_finite("smoothness", smoothness)
    if lam < 0:
        raise ParameterError(f"smoothness must be >= 0, got {lam!r}")
    model, res = _fit_preisach_weights(u, y, slice(skip, None), n_cells, rng, initial_state, lam, linear,
                                       offset, model_options)  # fmt: skip
    return _fit_result_state(model, u, y, skip, res, initial_state)  # the state fitted from


def forc_inputs(reversals, input_range, points_per_curve: int = 50):
    """The input record of a FORC experiment and the sample indices of the measured curves.

    Each curve starts at positive saturation u_max, descends to its reversal input u_r
    (``reversals``, in input units, inside ``input_range``) and ascends back to u_max;
    the ascending samples are the first-order reversal curve.

    Returns
    -------
    inputs : ndarray, shape (n_times,)
    curves : list of ndarray of int
        Indices into ``inputs`` of each measured curve.

    Raises
    ------
    ParameterError
        If a reversal lies outside [u_min, u_max).

    Examples
    --------
    Two curves from u_max = 1, reversing at 0 and at -0.5:

    >>> u, curves = forc_inputs([0.0, -0.5], (-1.0, 1.0), points_per_curve=4)
    >>> [u[c].round(3).tolist() for c in curves]              # the ascending branches
    [[0.333, 0.667, 1.0], [0.0, 0.5, 1.0]]
    """
    lo, hi = (check_finite("input_range", v) for v in input_range)
    ur = as_finite_array("reversals", reversals, ndim=1)
    if (ur < lo).any() or (ur >= hi).any():
        raise ParameterError(f"reversals must lie in [{lo!r}, {hi!r})")
    k = check_int("points_per_curve", points_per_curve, minimum=2)
    parts, curves, n = [], [], 0
    for v in ur:
        down = np.linspace(hi, v, k)
        up = np.linspace(v, hi, k)[1:]
        parts += [down, up]
        curves.append(np.arange(n + k, n + k + up.size))
        n += down.size + up.size
    return np.concatenate(parts), curves


def fit_preisach_forc(
    inputs,
    outputs,
    curves,
    *,
    n_cells: int = DEFAULT_N_CELLS,
    input_range=None,
    smoothness: float = 0.0,
    linear: bool = True,
    offset: bool = True,
    **model_options,
) -> ClassicalFit:
    """Identify a Preisach model from first-order reversal curves (FORC).

    The FORC record (from :func:`forc_inputs` or measured the same way: each curve starts from
    positive saturation) is simulated relay by relay from positive saturation; only the
    samples of the measured ascending curves (``curves``: index arrays) enter the NNLS fit.
    This is the least-squares form of the classical FORC identification
    mu ~ (1/2) d^2 y / (d u d u_r) (Mayergoyz 1991): it needs no differentiation of noisy data.

    Raises
    ------
    ParameterError
        If inputs and outputs differ in length, ``curves`` holds fewer than 3 valid indices, or
        ``smoothness < 0``.
    """
    u = np.ascontiguousarray(as_finite_array("inputs", inputs, ndim=1))
    y = as_finite_array("outputs", outputs, ndim=1)
    if u.size != y.size:
        raise ParameterError(f"inputs has {u.size} samples but outputs has {y.size}; they must match")
    idx = np.concatenate([np.asarray(c, dtype=int) for c in curves]) if len(curves) else np.array([], int)
    if idx.size < 3 or idx.min() < 0 or idx.max() >= u.size:
        raise ParameterError("curves must hold at least 3 valid sample indices into the record")
    rng = _range(u, input_range)
    lam = check_finite("smoothness", smoothness)
    if lam < 0:
        raise ParameterError(f"smoothness must be >= 0, got {lam!r}")
    model, res = _fit_preisach_weights(u, y, idx, n_cells, rng, "positive", lam, linear, offset,
                                       model_options)  # fmt: skip
    pred = model.simulate(np.arange(u.size, dtype=float), u, initial_state="positive").outputs[0]
    return _classical_fit(model, pred[idx], y[idx], res)
