"""Calibration is bit-identical across serial runs, thread pools and a dask cluster."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from hemkit.calibrate import FitProblem, Nuisance, Record, fit, sample_posterior
from hemkit.calibrate.lsq import _weights

P180 = "pzt_180deg_smith2005"
# field_shift is nonlinear and not a density parameter: the fit simulates (no stored histories),
# and P_R, 1/eta, offset and leakage are solved linearly -- the combination where the race was
NAMES = ["remanence_polarization", "inverse_susceptibility", "coercive_mean", "interaction_std"]
OPTS = dict(grid=8, rates="athermal", method="slow_input", start=dict(coercive_mean=6.6e5))
TRUTH = {
    "remanence_polarization": 0.3,
    "coercive_mean": 7.581e5,
    "inverse_susceptibility": 1.0308e7,
    "interaction_std": 1.2217e5,
    "offset[record:polarization]": 0.01,
    "leakage[record]": 1e-8,
    "field_shift[record]": 3e4,
}


@pytest.fixture(scope="module")
def records():
    s = np.linspace(0.0, 1.0, 160)
    u = 1.8e6 * np.sin(4 * np.pi * s) * np.minimum(1.0, 0.3 + s)
    rec = Record(u, np.zeros(u.size), timepts=2 * s,
                 nuisance=Nuisance(offset=True, leakage=True, field_shift=True))  # fmt: skip
    return FitProblem(rec, P180, NAMES, **OPTS).synthetic_records(TRUTH, 5e-3, seed=1)


def test_design_cache_entry_does_not_depend_on_the_callers_linear_values(records):
    """The cached (base, D) of a nonlinear point is the same whichever linear values filled it.

    Before the fix the entry was simulated with the caller's P_R and 1/eta and base = outputs -
    P_R (2I - 1) - E/eta kept their rounding; threads filling and clearing the shared cache in
    different orders then gave different multi-start optima.
    """
    prob = FitProblem(records, P180, NAMES, **OPTS)
    zn = np.array([0.1, -0.2, 0.1])
    assert prob.n_nonlinear == zn.size
    z0 = np.concatenate([zn, np.zeros(len(prob.linear))])
    b0, d0 = prob._design(z0)
    b0, d0 = b0.copy(), d0.copy()
    z1 = prob.solve_linear(zn, _weights(prob))
    assert np.all(z1[prob.n_nonlinear :] != 0.0)  # the linear part really differs
    prob._cache.clear()
    b1, d1 = prob._design(z1)
    assert np.array_equal(b0, b1) and np.array_equal(d0, d1)


def _key(res):
    return (res.cost, tuple(res.starts), res.z.tobytes())


def test_multistart_bit_identical_serial_threads_dask(records):
    kw = dict(starts=3, seed=2, max_nfev=30, **OPTS)
    serial = fit(records, P180, NAMES, executor="serial", **kw)
    assert len(set(serial.starts)) > 1  # the starts really end in different places
    for _ in range(2):
        assert _key(fit(records, P180, NAMES, **kw)) == _key(serial)  # default thread pool
    with ThreadPoolExecutor(max_workers=3) as pool:
        assert _key(fit(records, P180, NAMES, executor=pool, **kw)) == _key(serial)
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cl:
        with Client(cl) as client:
            assert _key(fit(records, P180, NAMES, executor=client, **kw)) == _key(serial)


def test_dram_chains_bit_identical_serial_threads_dask(records):
    res = fit(records, P180, NAMES, max_nfev=30, **OPTS)
    kw = dict(chains=2, seed=3)
    serial = sample_posterior(res, 300, executor="serial", **kw)
    assert not np.array_equal(serial.samples_z[0], serial.samples_z[1])
    threads = sample_posterior(res, 300, **kw)
    assert np.array_equal(threads.samples_z, serial.samples_z)
    assert np.array_equal(threads.sigma2, serial.sigma2)
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cl:
        with Client(cl) as client:
            dask = sample_posterior(res, 300, executor=client, **kw)
    assert np.array_equal(dask.samples_z, serial.samples_z)


def test_emcee_reproducible(records):
    res = fit(records, P180, NAMES, max_nfev=30, **OPTS)
    a = sample_posterior(res, 400, backend="emcee", seed=4)
    b = sample_posterior(res, 400, backend="emcee", seed=4)
    c = sample_posterior(res, 400, backend="emcee", seed=5)
    assert np.array_equal(a.samples_z, b.samples_z)
    assert not np.array_equal(a.samples_z, c.samples_z)
