"""The RBDS sample (data/rbds_sample, 10 s per speed) fitted once per session at small settings
(3 harmonics at 10 Hz, one pass): the rbds, law-form and per-side smoke tests share its compiles."""
from __future__ import annotations

import pytest

FIT_ON = ("252", "452")


@pytest.fixture(scope="session")
def sample(data_dir):
    from gaitfit.evaluation.rbds import load
    return load(data_dir / "rbds_sample")


@pytest.fixture(scope="session")
def small_settings():
    from gaitfit.evaluation.rbds import settings
    return settings(n_harmonics=3, max_steps=15, outer_iterations=1, fit_rate_hz=10.0, drift_per_s=0.0)


@pytest.fixture(scope="session")
def sample_fit(sample, small_settings):
    from gaitfit.fit import fit
    return fit([sample[k][0] for k in FIT_ON], small_settings)
