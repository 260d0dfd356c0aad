import os

import numpy as np
import pytest

os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(os.path.dirname(__file__), "..", ".numba_cache"))

import hemkit as hk  # noqa: E402


@pytest.fixture(scope="session")
def preset180():
    return hk.load_preset("pzt_180deg_smith2005")


@pytest.fixture(scope="session")
def preset90():
    return hk.load_preset("pzt_90deg_smith2005")


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
