"""Bayesian estimation of the bender's heat balance (h, H, gamma) from heating/cooling records.

Seed sec. 4.5.1: the heat balance (4.26) is fitted to thermocouple records, the latent-heat
input F = dm/dt coming from the nominal SMA model driven by the recorded temperature; the 95 %
intervals of (h, H, gamma) give the bound (4.27) of the bender's sliding-mode controller.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._validate import as_finite_array, check_finite, check_int
from ..exceptions import ParameterError
from ..plants.bender import SmaBender
from ..plants.bender_params import HeatBalance

if TYPE_CHECKING:  # the record type only; calibrate does not import the loops at run time
    from ..loops.bender import ThermalRecord

__all__ = [
    "ThermalData",
    "ThermalPosterior",
    "estimate_heat_balance",
    "fit_heat_balance",
    "heat_balance_temperature",
    "prepare_thermal_data",
    "thermal_residuals",
    "thermal_sum_of_squares",
]


# ----------------------------------------------------------------------------- estimation
# The boundary for the Bayesian estimation of (h, H, gamma) (seed sec. 4.5.1): a sum of
# squares of the heat balance against heating/cooling records. Any sampler plugs in here: the
# posterior of q = (h, H, gamma[, delta]) with a flat prior and Gaussian noise of variance s^2
# is exp(-SS(q) / (2 s^2)).
#: [K] half-step of the central difference dm/dT of prepare_thermal_data (the size of the
#: offsets it linearises: the 1 K T0 error of the generated experiments)
SENSITIVITY_STEP = 1.0


@dataclass(frozen=True)
class ThermalData:
    """A heating/cooling record prepared for estimation.

    Attributes
    ----------
    dt : float
        Sample period [s].
    current : ndarray
        u [A] over the step ending at each sample.
    temperature : ndarray
        Measured T [K].
    martensite_change : ndarray
        dm over the step ending at each sample (nominal HEM driven by the smoothed measured T).
    T_inf : float
        [K].
    martensite_sensitivity : ndarray or None
        d(dm)/d(delta) [1/K] per step: how dm changes when the temperature driving the nominal
        HEM is offset by delta (central difference over +-``SENSITIVITY_STEP``). None: F is
        taken as exact (no offset fitted).
    martensite_curvature : ndarray or None
        d^2(dm)/d(delta)^2 / 2 [1/K^2] per step (the same three replays), so
        dm(delta) = dm + delta sensitivity + delta^2 curvature is exact at delta = 0 and
        +-``SENSITIVITY_STEP``.
    """

    dt: float
    current: np.ndarray
    temperature: np.ndarray
    martensite_change: np.ndarray
    T_inf: float
    martensite_sensitivity: np.ndarray | None = None
    martensite_curvature: np.ndarray | None = None


def _replay_martensite(bender: SmaBender, temps: np.ndarray) -> np.ndarray:
    """Martensite fraction m_k of the nominal bender driven by the temperatures [K] ``temps``."""
    s = bender.initial_state(temperature=float(temps[0]))
    m = np.empty(temps.size)
    m[0] = s.martensite
    for k in range(1, temps.size):
        _, s = bender.step_temperature(float(temps[k]), s)
        m[k] = s.martensite
    return m


def prepare_thermal_data(
    record: ThermalRecord,
    nominal: SmaBender,
    *,
    smooth: int = 9,
    oracle: bool = False,
    sensitivity: bool = True,
    driving_temperature=None,
) -> ThermalData:
    """Phase changes of a record: the nominal bender driven by the measured temperature.

    The latent-heat input F = dm/dt of (4.26) is not measured; as in [8] it comes from the
    SMA model, here driven by the measured temperature smoothed by a centred moving average
    of ``smooth`` samples (so thermocouple noise does not drive spurious minor loops).
    The plant's phase step sees the temperature after its own latent heat (the temperature
    the thermocouple records; ``hemkit._kernels.sma.evolve_sma_thermal``), so with the true
    material and the noise-free record this replay gives the plant's m(t) exactly (tested).
    ``sensitivity=True`` also replays at the smoothed temperature +- ``SENSITIVITY_STEP`` K
    and stores the quadratic in delta through the three replays, so the estimator can fit an
    offset delta of the temperature that drives the nominal HEM (errors in F: a T0 error of
    the wire, the smoothing).
    ``driving_temperature`` [K] (one per sample) drives the nominal HEM instead of the
    smoothed record: :func:`fit_heat_balance` passes the fitted model temperature, which
    carries no thermocouple noise. ``oracle=True`` uses the hidden plant's m(t) instead
    (simulation only: with it the estimation model is exact, which checks the estimator's
    statistics).

    Raises
    ------
    ParameterError
        ``oracle=True`` on a record without ``true_martensite``; a non-finite temperature.
    """
    t = as_finite_array("record.temperature", record.temperature, ndim=1)
    dt = float(record.timepts[1] - record.timepts[0])
    current = np.asarray(record.current, float)
    if oracle:
        if record.true_martensite is None:
            raise ParameterError("oracle=True needs a record with true_martensite (a simulated record)")
        dm = np.r_[0.0, np.diff(record.true_martensite)]
        return ThermalData(dt, current, t, dm, nominal.thermal.T_inf)
    if driving_temperature is None:
        w = check_int("smooth", smooth)
        ts = np.convolve(np.pad(t, (w // 2, w - 1 - w // 2), mode="edge"), np.ones(w) / w, mode="valid")
    else:
        ts = as_finite_array("driving_temperature", driving_temperature, ndim=1)
        if ts.shape != t.shape:
            raise ParameterError(f"driving_temperature must have shape {t.shape}, got {ts.shape}")
    b = nominal if abs(nominal.dt - dt) < 1e-12 else nominal.with_dt(dt)
    dm = np.r_[0.0, np.diff(_replay_martensite(b, ts))]
    sens = curv = None
    if sensitivity:
        d = SENSITIVITY_STEP
        up, down = _replay_martensite(b, ts + d), _replay_martensite(b, ts - d)
        sens = np.r_[0.0, np.diff(up - down)] / (2.0 * d)
        curv = np.r_[0.0, np.diff(up + down)] / (2.0 * d * d) - dm / (d * d)
    return ThermalData(dt, current, t, dm, nominal.thermal.T_inf, sens, curv)


def heat_balance_temperature(q, data: ThermalData) -> np.ndarray:
    """Model temperature [K] of the record for q = (h, H, gamma[, delta]) (the plant's recursion).

    T_{k+1} = (T_k + dt (h T_inf + gamma u_{k+1}^2) + H dm_{k+1}) / (1 + h dt), T_0 = T_inf,
    with dm = dm_nominal + delta sensitivity + delta^2 curvature when a fourth value delta [K]
    is given (the offset of the temperature driving the nominal HEM, interpolated between the
    replays at 0 and +-``SENSITIVITY_STEP``; needs ``data.martensite_sensitivity``).

    Raises
    ------
    ParameterError
        If a temperature offset is given but the data were prepared without ``sensitivity=True``.
    """
    from scipy.signal import lfilter

    h, big_h, gamma = (float(v) for v in q[:3])
    dm = data.martensite_change
    if len(q) > 3:
        if data.martensite_sensitivity is None:
            raise ParameterError("a temperature offset needs data prepared with sensitivity=True")
        off = float(q[3])
        dm = dm + off * data.martensite_sensitivity
        if data.martensite_curvature is not None:
            dm = dm + off * off * data.martensite_curvature
    c = 1.0 / (1.0 + h * data.dt)
    x = c * (data.dt * (h * data.T_inf + gamma * data.current**2) + big_h * dm)
    x[0] = 0.0
    return lfilter([1.0], [1.0, -c], x, zi=[data.T_inf])[0]


def thermal_residuals(q, data) -> np.ndarray:
    """Measured minus modelled temperature [K] over one record or a list of records."""
    items = data if isinstance(data, list | tuple) else [data]
    return np.concatenate([d.temperature - heat_balance_temperature(q, d) for d in items])


def thermal_sum_of_squares(q, data) -> float:
    """SS(q) = sum of squared temperature residuals [K^2] (the sampler's target).

    q = (h, H, gamma) or (h, H, gamma, delta); h, H, gamma must be > 0 (else SS = inf).
    """
    if np.any(np.asarray(q, dtype=float)[:3] <= 0):
        return math.inf
    r = thermal_residuals(q, data)
    return float(r @ r)


@dataclass(frozen=True)
class ThermalPosterior:
    """Posterior summary of q = (h, H, gamma).

    Attributes
    ----------
    names : tuple of str
        ('h', 'H', 'gamma').
    mean : ndarray, shape (3,)
        Posterior means (h [1/s], H [K], gamma [K/(A^2 s)]).
    interval : ndarray, shape (3, 2)
        Central 95 % intervals (marginal over the offset delta when it was fitted).
    noise_std : float
        Estimated temperature noise [K].
    method : str
        'laplace' (Gaussian at the least-squares estimate) or the sampler's name.
    samples : ndarray or None
        Chain (n, 3) of (h, H, gamma) if a sampler was used.
    cov : ndarray, shape (3, 3)
    residual_autocorrelation : float
        Lag-1 autocorrelation rho of the residuals, pooled within each record (records are
        independent): sum r_t r_{t-1} / sum r_t^2, as measured (it may be negative). The AR(1)
        widening uses rho_+ = min(max(rho, 0), 0.99): a negative estimate does not narrow the
        intervals below the white-noise ones.
    temperature_offset : ndarray or None
        (mean, 2.5 %, 97.5 %) [K] of the fitted offset delta of the temperature driving the
        nominal HEM (None when F was taken as exact).
    likelihood_inflation : float
        Factor by which the correlated residuals widen the likelihood (a sampler's SS and n
        are divided by it): (1 + rho_+)/(1 - rho_+) for covariance='ar1' on one least-squares
        pass; otherwise (two-pass influence, 'hac') the largest ratio of the covariance's
        variances of (h, H, gamma) to the white-noise least-squares ones, at least 1.
    """

    names: tuple
    mean: np.ndarray
    interval: np.ndarray
    noise_std: float
    method: str
    cov: np.ndarray
    samples: np.ndarray | None = None
    residual_autocorrelation: float = 0.0
    temperature_offset: np.ndarray | None = None
    likelihood_inflation: float = 1.0

    @property
    def half_widths(self) -> np.ndarray:
        """(Delta h, Delta H, Delta gamma): the larger distance of mean to a 95 % end."""
        return np.max(np.abs(self.interval - self.mean[:, None]), axis=1)

    def heat_balance(self, T_inf: float) -> HeatBalance:  # noqa: N803 - the seed's symbol
        """The mean values as a :class:`HeatBalance`."""
        return HeatBalance(
            h=float(self.mean[0]), H=float(self.mean[1]), gamma=float(self.mean[2]), T_inf=T_inf
        )

    def covers(self, q) -> np.ndarray:
        """Whether each of q = (h, H, gamma) lies in its 95 % interval."""
        q = np.asarray(q, dtype=float)
        return (self.interval[:, 0] <= q) & (q <= self.interval[:, 1])


def _least_squares_fit(data, q0, n_par):
    """Least-squares (h, H, gamma[, delta]), residuals and Jacobian in the natural units."""
    from scipy.optimize import least_squares

    scale = np.r_[q0, 1.0][:n_par]  # h, H, gamma relative to q0; delta [K] as is
    start = np.r_[np.ones(3), 0.0][:n_par]
    fit = least_squares(lambda z: thermal_residuals(z * scale, data), start, method="lm", x_scale="jac")
    return fit.x * scale, fit.fun, fit.jac / scale[None, :]


def _influence(jac) -> np.ndarray:
    """(p, n) influence matrix d(theta)/d(y) of a least-squares estimate, residual r = y - model.

    From J^T r = 0 at the estimate and dr = dy + J dtheta: dtheta = -(J^T J)^-1 J^T dy.
    """
    return np.linalg.solve(jac.T @ jac, -jac.T)


def _hac_covariance(r, influence, items, h):
    """Newey-West (Bartlett) covariance of an estimate with (p, n) ``influence`` d(theta)/d(y).

    cov = sum over lags |l| <= L of (1 - |l|/(L+1)) sum_k (b_k r_k)(b_{k+l} r_{k+l})^T, b_k the
    influence column of sample k, within each record (records are independent), with
    L = ceil(1 / (h dt)) samples: an error in F reaches the residual through the heat balance,
    a first-order filter of time constant 1/h, so that is the residuals' correlation time.
    For least squares, b_k = -(J^T J)^-1 J_k and this is the sandwich A^-1 Omega A^-1,
    A = J^T J, Omega the scores' long-run covariance; with white residuals of variance s^2,
    cov -> s^2 A^-1.
    """
    p = influence.shape[0]
    cov = np.zeros((p, p))
    start = 0
    for d in items:
        n = d.temperature.size
        sc = influence[:, start : start + n].T * r[start : start + n, None]  # b_k r_k
        start += n
        lags = min(math.ceil(1.0 / (h * d.dt)), n - 1)
        cov += sc.T @ sc
        for lag in range(1, lags + 1):
            g = sc[:-lag].T @ sc[lag:]
            cov += (1.0 - lag / (lags + 1.0)) * (g + g.T)
    return cov


def _record_blocks(items) -> list[slice]:
    """Each record's samples in the residuals laid end to end (records are independent)."""
    ends = np.cumsum([d.temperature.size for d in items])
    return [slice(int(a), int(b)) for a, b in zip(np.r_[0, ends[:-1]], ends, strict=True)]


def _covariance(r, jac, items, qhat, n_par, covariance, influence=None):
    """(s^2, rho, likelihood inflation, covariance) of the estimate.

    rho is the residuals' lag-1 autocorrelation within the records, as measured; the AR(1)
    factor uses max(rho, 0) (at most 0.99).

    ``influence`` (p, n): d(theta)/d(y) of the whole estimator when it is not the plain least
    squares on these residuals (the two-pass fit, :func:`_two_pass_influence`); the inflation
    (which widens a sampler's likelihood) is then the largest ratio of the covariance's
    variances of (h, H, gamma) to the white-noise least-squares ones, at least 1.
    """
    s2 = float(r @ r) / (r.size - n_par)
    from .lsq import _lag1  # the pooled lag-1 of the least-squares fits, one formula

    rho = _lag1(r, _record_blocks(items))  # as measured, pairs within records (reported)
    rho_plus = min(max(rho, 0.0), 0.99)  # a negative estimate does not narrow the intervals
    white = s2 * np.linalg.inv(jac.T @ jac)
    if covariance not in ("ar1", "hac"):
        raise ParameterError(f"unknown covariance {covariance!r}; valid: 'ar1', 'hac'")
    if covariance == "ar1":
        inflation = (1.0 + rho_plus) / (1.0 - rho_plus)
        if influence is None:
            return s2, rho, inflation, inflation * white
        cov = inflation * s2 * (influence @ influence.T)
    else:
        cov = _hac_covariance(r, _influence(jac) if influence is None else influence, items, float(qhat[0]))
    return s2, rho, max(float(np.max(np.diag(cov)[:3] / np.diag(white)[:3])), 1.0), cov


def _summary(chain_or_mean, interval, cov, n_par):
    """Split (h, H, gamma) from the offset delta (4th parameter) if there is one."""
    offset = np.r_[chain_or_mean[3], interval[3]] if n_par == 4 else None
    return chain_or_mean[:3], interval[:3], cov[:3, :3], offset


def estimate_heat_balance(
    data,
    q0,
    *,
    sampler="dram",
    n_samples: int = 5000,
    burn: float = 0.2,
    seed: int = 0,
    covariance: str = "ar1",
) -> ThermalPosterior:
    """Bayesian estimate of (h, H, gamma) from prepared heating/cooling records.

    Parameters
    ----------
    data : ThermalData or list of ThermalData
    q0 : array_like, shape (3,)
        Starting values (h, H, gamma) of the least-squares fit.
    sampler : {'dram', 'laplace'} or callable, default 'dram'
        'dram': :func:`hemkit.calibrate.dram` on SS(q) (flat prior on h, H, gamma > 0 and on
        delta, noise variance sampled), started at the least-squares estimate with its
        covariance; intervals are the chain's 2.5/97.5 % quantiles. 'laplace': the Gaussian
        approximation at the least-squares estimate, cov = s^2 (J^T J)^-1. A callable
        ``sampler(ss, q_start, cov_start, noise_var, n_obs) -> (n, p)`` (p = 3, or 4 with
        delta) is used as given.
    n_samples, burn, seed : int, float, int
        DRAM chain length, burn-in fraction in [0, 1) discarded, seed.
    covariance : {'ar1', 'hac'}
        How correlated residuals widen the likelihood: 'ar1' by (1 + rho_+)/(1 - rho_+) from
        the residuals' lag-1 autocorrelation rho within each record, rho_+ = min(max(rho, 0),
        0.99) (a negative rho does not narrow the intervals); 'hac' the Newey-West sandwich
        covariance over one thermal time constant 1/h (Laplace: that covariance; DRAM: SS and n divided by the
        largest ratio of its variances to the white-noise ones, at least 1).

    Returns
    -------
    ThermalPosterior
        ``temperature_offset`` is set when the data were prepared with ``sensitivity=True``.

    Raises
    ------
    ParameterError
        Non-positive ``q0``, an unknown sampler or covariance, ``burn`` outside [0, 1).

    Notes
    -----
    Errors in F (F comes from the nominal HEM, not the plant). A T0 error d of the wire
    shifts the nominal transformation, m_true(t) = m_nominal(T(t) + delta), delta = -d to first
    order: with ``martensite_sensitivity`` on every record the estimate is of (h, H, gamma,
    delta) (errors-in-variables: the input error is a likelihood parameter; the intervals of
    (h, H, gamma) are marginal over it). The remaining model error is correlated in time
    (``covariance``). :func:`fit_heat_balance` also removes the noise from F's temperature.
    """
    q0, items, n_par = _check_estimate(data, q0, sampler, burn)
    fit = _least_squares_fit(data, q0, n_par)
    return _posterior(
        data, items, fit, n_par, sampler=sampler, n_samples=n_samples, burn=burn, seed=seed,
        covariance=covariance,
    )  # fmt: skip


def _check_estimate(data, q0, sampler, burn):
    """Validated (q0, list of records, number of parameters: 4 when every record can fit delta)."""
    q0 = as_finite_array("q0", q0, ndim=1)
    if q0.shape != (3,) or (q0 <= 0).any():
        raise ParameterError(f"q0 must be three positive values (h, H, gamma), got {q0!r}")
    if not (callable(sampler) or sampler in ("dram", "laplace")):
        raise ParameterError(f"unknown sampler {sampler!r}; valid: 'dram', 'laplace' or a callable")
    burn = check_finite("burn", burn)
    if not 0 <= burn < 1:
        raise ParameterError(f"burn must be in [0, 1), got {burn!r}")
    items = list(data) if isinstance(data, list | tuple) else [data]
    n_par = 4 if all(d.martensite_sensitivity is not None for d in items) else 3
    return q0, items, n_par


def _posterior(data, items, fit, n_par, *, sampler, n_samples, burn, seed, covariance, influence=None):
    """The posterior of (h, H, gamma[, delta]) from a least-squares ``fit`` (qhat, r, jac).

    Laplace: the Gaussian at qhat with the covariance of :func:`_covariance` (``influence``:
    the whole estimator's d(theta)/d(y), see there). A sampler: the chain on SS / inflation.
    """
    from scipy.stats import norm

    qhat, r, jac = fit
    n = r.size
    s2, rho, inflation, cov = _covariance(r, jac, items, qhat, n_par, covariance, influence)
    names = ("h", "H", "gamma")
    if sampler == "laplace":
        sd = np.sqrt(np.diag(cov))
        z = norm.ppf(0.975)
        mean, iv, c3, off = _summary(qhat, np.column_stack([qhat - z * sd, qhat + z * sd]), cov, n_par)
        return ThermalPosterior(names, mean, iv, math.sqrt(s2), "laplace", c3, None, rho, off, inflation)

    def ss(q):
        return thermal_sum_of_squares(q, data) / inflation

    if sampler == "dram":
        from .. import calibrate

        n_s = check_int("n_samples", n_samples, minimum=100)
        res = calibrate.dram(
            ss,
            qhat,
            cov,
            n_samples=n_s,
            kind="ss",
            n_obs=n / inflation,
            sigma2=s2,
            lower=np.r_[np.zeros(3), -np.inf][:n_par],
            seed=seed,
        )
        chain = res.samples[int(burn * n_s) :]
        method = "dram"
    else:
        chain = np.asarray(sampler(ss, qhat, cov, s2, n / inflation), dtype=float)
        method = "sampler"
    iv = np.percentile(chain, [2.5, 97.5], axis=0).T
    mean, iv, c3, off = _summary(chain.mean(axis=0), iv, np.atleast_2d(np.cov(chain.T)), n_par)
    return ThermalPosterior(names, mean, iv, math.sqrt(s2), method, c3, chain[:, :3], rho, off, inflation)


def fit_heat_balance(
    records,
    nominal: SmaBender,
    q0,
    *,
    smooth: int = 9,
    first: ThermalPosterior | None = None,
    propagate: bool = True,
    **estimate,
) -> ThermalPosterior:
    """Estimate (h, H, gamma) from records, F from the nominal HEM driven by the fitted temperature.

    Two passes: F from the HEM driven by the smoothed records (:func:`prepare_thermal_data`),
    a fit (:func:`estimate_heat_balance` with ``estimate``) of (h, H, gamma) and the offset
    delta; then F again, from the HEM driven by that fit's model temperature plus delta (the
    sensitivity replays re-centred there), and the final fit, whose offset is reported
    relative to the nominal HEM (first delta + the correction).

    Parameters
    ----------
    records : ThermalRecord or list of ThermalRecord
    nominal : SmaBender
        The bender the controller believes in (its material drives F).
    q0 : array_like, shape (3,)
        Starting (h, H, gamma).
    smooth : int
        Moving-average width [samples] of the first pass.
    first : ThermalPosterior, optional
        The first pass's estimate if already computed (from these records prepared with
        ``smooth``); it is not recomputed.
    propagate : bool, default True
        Widen the final intervals by the first pass's uncertainty, which moves the second
        pass's F (Notes). False: the second pass's own intervals, as if F were exact.
    **estimate
        Passed to :func:`estimate_heat_balance` (``sampler``, ``n_samples``, ``burn``, ``seed``,
        ``covariance``).

    Returns
    -------
    ThermalPosterior
        The second pass; ``temperature_offset`` relative to the nominal HEM.

    Raises
    ------
    ParameterError
        If the first pass did not fit the temperature offset (data prepared without
        ``sensitivity=True``).

    Notes
    -----
    Errors in variables. F is a regressor of the heat balance computed from a noisy
    temperature: the smoothed thermocouple noise (0.3 K / sqrt(9) = 0.1 K here) moves the
    replayed transformation, and least squares with an error in the regressor attenuates its
    coefficient H (regression dilution; in the generated experiments of
    examples/bender_coverage_study.py H came out about one standard deviation low with the
    smoothed record). The model temperature of the first fit estimates the true temperature
    without that noise (its error is the fit's, a smooth O(0.05 K)), so the second pass's F
    carries no thermocouple noise. Re-centring the replays at delta makes dm exact there,
    whatever the offset (the first pass's quadratic in delta is exact only at 0 and
    +-``SENSITIVITY_STEP``).

    A generated regressor. The second pass's F is a function of the first estimate theta_1
    = (h, H, gamma, delta), itself a function of the record y, so the final estimate is
    theta_2(y, theta_1(y)) and, to first order, d(theta_2)/dy = B_2 + D B_1 with B_i =
    -(J_i^T J_i)^-1 J_i^T the influence of y on pass i's least squares (J_i its residuals'
    Jacobian) and D = d(theta_2)/d(theta_1), here by one-sided differences along the principal
    axes of theta_1's covariance (re-centring and refitting four times). ``propagate``
    uses the covariance of that whole map, s^2 B B^T with B = B_2 + D B_1 (times the AR(1)
    factor, or the Newey-West sum over B's columns), instead of the second pass's s^2 (J_2^T
    J_2)^-1, which treats F as known (the Murphy-Topel correction of two-step estimators).
    The first pass pulls the second (a first estimate off along the data's correlated
    directions gives a driving temperature that moves the second the same way), so ignoring
    D makes the intervals too narrow. The first pass's own error in F (the smoothed noise in
    its driving temperature) is not propagated.
    """
    items = list(records) if isinstance(records, list | tuple) else [records]
    opts = _estimate_options(estimate)
    prepared = [prepare_thermal_data(r, nominal, smooth=smooth) for r in items]
    q0, _, _ = _check_estimate(prepared, q0, opts["sampler"], opts["burn"])
    post = estimate_heat_balance(prepared, q0, **opts) if first is None else first
    if post.temperature_offset is None:
        raise ParameterError("the first pass must fit the temperature offset (sensitivity=True)")
    offset = float(post.temperature_offset[0])
    theta1 = np.r_[post.mean, offset]
    second = _recentred(items, prepared, nominal, theta1)
    fit = _least_squares_fit(second, q0, 4)
    influence = _two_pass_influence(items, prepared, nominal, q0, theta1, fit) if propagate else None
    final = _posterior(second, second, fit, 4, **opts, influence=influence)
    return dataclasses.replace(final, temperature_offset=final.temperature_offset + offset)


def _estimate_options(estimate: dict) -> dict:
    """:func:`estimate_heat_balance`'s keyword defaults, updated by ``estimate``."""
    opts = {"sampler": "dram", "n_samples": 5000, "burn": 0.2, "seed": 0, "covariance": "ar1"}
    unknown = set(estimate) - set(opts)
    if unknown:
        raise TypeError(f"unexpected keyword argument(s) {sorted(unknown)}")
    return {**opts, **estimate}


def _recentred(items, prepared, nominal, theta) -> list[ThermalData]:
    """The records prepared with the HEM driven by the model temperature of theta plus delta."""
    return [
        prepare_thermal_data(r, nominal, driving_temperature=heat_balance_temperature(theta, d) + theta[3])
        for r, d in zip(items, prepared, strict=True)
    ]


def _two_pass_influence(items, prepared, nominal, q0, theta1, fit) -> np.ndarray:
    """(4, n) influence d(theta_2)/d(y) = B_2 + D B_1 of the two-pass fit (fit_heat_balance Notes).

    D by one-sided differences along the principal axes of the first pass's covariance V_1
    (theta_1 + P e_j, P P^T = V_1: each a one-standard-deviation move the data allow; the
    coordinate axes would move h alone, far outside the thin, strongly correlated (h, gamma)
    ellipse, where the re-centred F is not linear in theta_1), D = [dtheta_2] P^-1 (each
    perturbed pass replays its own delta sensitivity: reusing the unperturbed one moved the
    prediction of delta by 0.2 standard deviations). theta_2's offset is the total one (the
    re-centring's delta plus the correction).
    """
    _, r1, jac1 = _least_squares_fit(prepared, q0, 4)
    v1 = float(r1 @ r1) / (r1.size - 4) * np.linalg.inv(jac1.T @ jac1)
    w, u = np.linalg.eigh(v1)
    axes = u * np.sqrt(np.maximum(w, 0.0))

    def total(theta, f):
        return f[0] + np.r_[0.0, 0.0, 0.0, theta[3]]

    base = total(theta1, fit)
    moved = np.empty((4, 4))
    for j in range(4):
        th = theta1 + axes[:, j]
        refit = _least_squares_fit(_recentred(items, prepared, nominal, th), q0, 4)
        moved[:, j] = total(th, refit) - base
    return _influence(fit[2]) + moved @ np.linalg.solve(axes, _influence(jac1))
