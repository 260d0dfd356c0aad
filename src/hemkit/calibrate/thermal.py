"""Bayesian estimation of the bender's heat balance (h, H, gamma) from heating/cooling records.

Seed sec. 4.5.1: the heat balance (4.26) is fitted to thermocouple records, the latent-heat
input F = dm/dt coming from the nominal SMA model driven by the recorded temperature; the 95 %
intervals of (h, H, gamma) give the bound (4.27) of the bender's sliding-mode controller.
"""

from __future__ import annotations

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
    "heat_balance_temperature",
    "prepare_thermal_data",
    "thermal_residuals",
    "thermal_sum_of_squares",
]


# ----------------------------------------------------------------------------- estimation
# The boundary for the Bayesian estimation of (h, H, gamma) (seed sec. 4.5.1): a sum of
# squares of the heat balance against heating/cooling records. Any sampler plugs in here: the
# posterior of q = (h, H, gamma) with a flat prior and Gaussian noise of variance s^2 is
# exp(-SS(q) / (2 s^2)).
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
    """

    dt: float
    current: np.ndarray
    temperature: np.ndarray
    martensite_change: np.ndarray
    T_inf: float


def prepare_thermal_data(
    record: ThermalRecord, nominal: SmaBender, *, smooth: int = 9, oracle: bool = False
) -> ThermalData:
    """Phase changes of a record: the nominal bender driven by the measured temperature.

    The latent-heat input F = dm/dt of (4.26) is not measured; as in [8] it comes from the
    SMA model, here driven by the measured temperature smoothed by a centred moving average
    of ``smooth`` samples (so thermocouple noise does not drive spurious minor loops).
    ``oracle=True`` uses the hidden plant's m(t) instead (simulation only: with it the
    estimation model is exact, which checks the estimator's statistics).
    """
    t = as_finite_array("record.temperature", record.temperature, ndim=1)
    if oracle:
        if record.true_martensite is None:
            raise ParameterError("oracle=True needs a record with true_martensite (a simulated record)")
        dm = np.r_[0.0, np.diff(record.true_martensite)]
        return ThermalData(
            float(record.timepts[1] - record.timepts[0]),
            np.asarray(record.current, float),
            t,
            dm,
            nominal.thermal.T_inf,
        )
    w = check_int("smooth", smooth)
    ts = np.convolve(np.pad(t, (w // 2, w - 1 - w // 2), mode="edge"), np.ones(w) / w, mode="valid")
    dt = float(record.timepts[1] - record.timepts[0])
    b = nominal if abs(nominal.dt - dt) < 1e-12 else nominal.with_dt(dt)
    s = b.initial_state(temperature=float(ts[0]))
    dm = np.zeros(t.size)
    for k in range(1, t.size):
        m0 = s.martensite
        _, s = b.step_temperature(float(ts[k]), s)
        dm[k] = s.martensite - m0
    return ThermalData(dt, np.asarray(record.current, float), t, dm, nominal.thermal.T_inf)


def heat_balance_temperature(q, data: ThermalData) -> np.ndarray:
    """Model temperature [K] of the record for q = (h, H, gamma) (the plant's recursion).

    T_{k+1} = (T_k + dt (h T_inf + gamma u_{k+1}^2) + H dm_{k+1}) / (1 + h dt), T_0 = T_inf.
    """
    from scipy.signal import lfilter

    h, big_h, gamma = (float(v) for v in q)
    c = 1.0 / (1.0 + h * data.dt)
    x = c * (data.dt * (h * data.T_inf + gamma * data.current**2) + big_h * data.martensite_change)
    x[0] = 0.0
    return lfilter([1.0], [1.0, -c], x, zi=[data.T_inf])[0]


def thermal_residuals(q, data) -> np.ndarray:
    """Measured minus modelled temperature [K] over one record or a list of records."""
    items = data if isinstance(data, list | tuple) else [data]
    return np.concatenate([d.temperature - heat_balance_temperature(q, d) for d in items])


def thermal_sum_of_squares(q, data) -> float:
    """SS(q) = sum of squared temperature residuals [K^2] (the sampler's target)."""
    if np.any(np.asarray(q, dtype=float) <= 0):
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
        Central 95 % intervals.
    noise_std : float
        Estimated temperature noise [K].
    method : str
        'laplace' (Gaussian at the least-squares estimate) or the sampler's name.
    samples : ndarray or None
        Chain (n, 3) if a sampler was used.
    cov : ndarray, shape (3, 3)
    residual_autocorrelation : float
        Lag-1 autocorrelation rho of the residuals (covariance inflated by (1+rho)/(1-rho)).
    """

    names: tuple
    mean: np.ndarray
    interval: np.ndarray
    noise_std: float
    method: str
    cov: np.ndarray
    samples: np.ndarray | None = None
    residual_autocorrelation: float = 0.0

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


def estimate_heat_balance(
    data, q0, *, sampler="dram", n_samples: int = 5000, burn: float = 0.2, seed: int = 0
) -> ThermalPosterior:
    """Bayesian estimate of (h, H, gamma) from prepared heating/cooling records.

    Parameters
    ----------
    data : ThermalData or list of ThermalData
    q0 : array_like, shape (3,)
        Starting values (h, H, gamma) of the least-squares fit.
    sampler : {'dram', 'laplace'} or callable, default 'dram'
        'dram': :func:`hemkit.calibrate.dram` on SS(q) (flat prior on q > 0, noise variance
        sampled), started at the least-squares estimate with its covariance; intervals are
        the chain's 2.5/97.5 % quantiles. 'laplace': the Gaussian approximation at the
        least-squares estimate, cov = s^2 (J^T J)^-1 (exact in H and gamma, which enter
        linearly). A callable ``sampler(ss, q_start, cov_start, noise_var, n_obs) -> (n, 3)``
        is used as given.
    n_samples : int
        DRAM chain length (the first ``burn`` fraction is discarded).
    burn : float
        Burn-in fraction in [0, 1).
    seed : int
        DRAM seed.

    Notes
    -----
    Residuals are not white: F comes from the nominal HEM driven by the measured temperature,
    so model error is correlated in time. They are treated as AR(1) with the residuals' lag-1
    autocorrelation rho: the effective number of observations is n (1 - rho)/(1 + rho), so
    both the Laplace covariance and the sampled likelihood (SS and n divided by
    (1 + rho)/(1 - rho)) are widened by that factor.

    Returns
    -------
    ThermalPosterior
    """
    from scipy.optimize import least_squares
    from scipy.stats import norm

    q0 = as_finite_array("q0", q0, ndim=1)
    if q0.shape != (3,) or (q0 <= 0).any():
        raise ParameterError(f"q0 must be three positive values (h, H, gamma), got {q0!r}")
    if not (callable(sampler) or sampler in ("dram", "laplace")):
        raise ParameterError(f"unknown sampler {sampler!r}; valid: 'dram', 'laplace' or a callable")
    burn = check_finite("burn", burn)
    if not 0 <= burn < 1:
        raise ParameterError(f"burn must be in [0, 1), got {burn!r}")
    scale = q0.copy()
    fit = least_squares(lambda z: thermal_residuals(z * scale, data), np.ones(3), method="lm", x_scale="jac")
    qhat = fit.x * scale
    r = fit.fun
    n = r.size
    s2 = float(r @ r) / (n - 3)
    jac = fit.jac / scale[None, :]
    rho = min(max(float(r[1:] @ r[:-1]) / float(r @ r), 0.0), 0.99)
    inflation = (1.0 + rho) / (1.0 - rho)
    cov = inflation * s2 * np.linalg.inv(jac.T @ jac)
    names = ("h", "H", "gamma")
    if sampler == "laplace":
        sd = np.sqrt(np.diag(cov))
        z = norm.ppf(0.975)
        iv = np.column_stack([qhat - z * sd, qhat + z * sd])
        return ThermalPosterior(names, qhat, iv, math.sqrt(s2), "laplace", cov, None, rho)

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
            lower=np.zeros(3),
            seed=seed,
        )
        chain = res.samples[int(burn * n_s) :]
        method = "dram"
    else:
        chain = np.asarray(sampler(ss, qhat, cov, s2, n / inflation), dtype=float)
        method = "sampler"
    iv = np.percentile(chain, [2.5, 97.5], axis=0).T
    return ThermalPosterior(names, chain.mean(axis=0), iv, math.sqrt(s2), method, np.cov(chain.T), chain, rho)

