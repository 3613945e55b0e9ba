"""Shared checks of the core tests."""
from __future__ import annotations

import pytest

from gaitfit.model.laws import GaitLaws, gait_timing

RUNTIME_SPEEDS_MPS = (1.5, 2.5, 3.7, 5.2, 8.0)


@pytest.fixture
def runtime_timing_as_core():
    """check(profile, normalization): the runtime's eq 1-4 equal the core's at RUNTIME_SPEEDS_MPS
    (the profile's laws taken to `normalization`); returns the runtime model."""
    from gaitfit.model.profile import RunnerProfile
    from gaitfit.runtime.model import RuntimeModel

    def check(p, normalization):
        p = RunnerProfile(GaitLaws(**p.laws.forms(), normalization=normalization), p.skeleton, p.profile)
        m = RuntimeModel.from_profile(p)
        for v in RUNTIME_SPEEDS_MPS:
            t = gait_timing(p.laws, v, p.body, validate=False)
            want = tuple(float(x) for x in (t.stride_length_m, t.cycle_time_s, t.support_time_s, t.flight_time_s))
            assert m.timing(v) == pytest.approx(want, rel=1e-12, abs=1e-15)
            assert m.duty_factor(v) == pytest.approx(min(max(want[2] / want[1], 0.0), 1.0), rel=1e-12)
        return m
    return check
