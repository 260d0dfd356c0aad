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
        Lag-1 autocorrelation rho of the residuals (covariance inflated by (1+rho)/(1-rho)).
    temperature_offset : ndarray or None
        (mean, 2.5 %, 97.5 %) [K] of the fitted offset delta of the temperature driving the
        nominal HEM (None when F was taken as exact).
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


def _hac_covariance(r, jac, items, h):
    """Newey-West (Bartlett) sandwich covariance of the least-squares estimate, per record.

    cov = A^-1 Omega A^-1, A = J^T J, Omega = sum over lags |l| <= L of (1 - |l|/(L+1)) times
    sum_k (J_k r_k)(J_{k+l} r_{k+l})^T, within each record (records are independent), with
    L = ceil(1 / (h dt)) samples: an error in F reaches the residual through the heat balance,
    a first-order filter of time constant 1/h, so that is the residuals' correlation time.
    With white residuals of variance s^2, Omega -> s^2 A and cov -> s^2 A^-1.
    """
    a_inv = np.linalg.inv(jac.T @ jac)
    omega = np.zeros_like(a_inv)
    start = 0
    for d in items:
        n = d.temperature.size
        sc = jac[start : start + n] * r[start : start + n, None]  # scores J_k r_k
        start += n
        lags = min(math.ceil(1.0 / (h * d.dt)), n - 1)
        omega += sc.T @ sc
        for lag in range(1, lags + 1):
            g = sc[:-lag].T @ sc[lag:]
            omega += (1.0 - lag / (lags + 1.0)) * (g + g.T)
    return a_inv @ omega @ a_inv


def _covariance(r, jac, items, qhat, n_par, covariance):
    """(s^2, rho, likelihood inflation, covariance) of the least-squares estimate."""
    s2 = float(r @ r) / (r.size - n_par)
    rho = min(max(float(r[1:] @ r[:-1]) / float(r @ r), 0.0), 0.99)
    white = s2 * np.linalg.inv(jac.T @ jac)
    if covariance == "ar1":
        inflation = (1.0 + rho) / (1.0 - rho)
        return s2, rho, inflation, inflation * white
    if covariance != "hac":
        raise ParameterError(f"unknown covariance {covariance!r}; valid: 'ar1', 'hac'")
    cov = _hac_covariance(r, jac, items, float(qhat[0]))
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
        How correlated residuals widen the likelihood: 'ar1' by (1 + rho)/(1 - rho) from
        the lag-1 autocorrelation rho; 'hac' the Newey-West sandwich covariance over one
        thermal time constant 1/h (Laplace: that covariance; DRAM: SS and n divided by the
        largest ratio of its variances to the white-noise ones, at least 1).

    Returns
    -------
    ThermalPosterior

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
    from scipy.stats import norm

    q0 = as_finite_array("q0", q0, ndim=1)
    if q0.shape != (3,) or (q0 <= 0).any():
        raise ParameterError(f"q0 must be three positive values (h, H, gamma), got {q0!r}")
    if not (callable(sampler) or sampler in ("dram", "laplace")):
        raise ParameterError(f"unknown sampler {sampler!r}; valid: 'dram', 'laplace' or a callable")
    burn = check_finite("burn", burn)
    if not 0 <= burn < 1:
        raise ParameterError(f"burn must be in [0, 1), got {burn!r}")
    items = data if isinstance(data, list | tuple) else [data]
    n_par = 4 if all(d.martensite_sensitivity is not None for d in items) else 3
    qhat, r, jac = _least_squares_fit(data, q0, n_par)
    n = r.size
    s2, rho, inflation, cov = _covariance(r, jac, items, qhat, n_par, covariance)
    names = ("h", "H", "gamma")
    if sampler == "laplace":
        sd = np.sqrt(np.diag(cov))
        z = norm.ppf(0.975)
        mean, iv, c3, off = _summary(qhat, np.column_stack([qhat - z * sd, qhat + z * sd]), cov, n_par)
        return ThermalPosterior(names, mean, iv, math.sqrt(s2), "laplace", c3, None, rho, off)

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
    return ThermalPosterior(names, mean, iv, math.sqrt(s2), method, c3, chain[:, :3], rho, off)


def fit_heat_balance(
    records, nominal: SmaBender, q0, *, smooth: int = 9, first: ThermalPosterior | None = None, **estimate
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
    **estimate
        Passed to :func:`estimate_heat_balance` (``sampler``, ``n_samples``, ``burn``, ``seed``).

    Returns
    -------
    ThermalPosterior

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
    """
    items = list(records) if isinstance(records, list | tuple) else [records]
    prepared = [prepare_thermal_data(r, nominal, smooth=smooth) for r in items]
    post = estimate_heat_balance(prepared, q0, **estimate) if first is None else first
    if post.temperature_offset is None:
        raise ParameterError("the first pass must fit the temperature offset (sensitivity=True)")
    offset = float(post.temperature_offset[0])
    q = np.r_[post.mean, offset]
    second = [
        prepare_thermal_data(r, nominal, driving_temperature=heat_balance_temperature(q, d) + offset)
        for r, d in zip(items, prepared, strict=True)
    ]
    final = estimate_heat_balance(second, q0, **estimate)
    return dataclasses.replace(final, temperature_offset=final.temperature_offset + offset)
