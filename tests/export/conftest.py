"""Fixtures of the export tests: a simulated runner, a short pulse log and the runtime's frames."""
from __future__ import annotations

import pytest

from ._helpers import DURATION_S, SPEED_MPS, runtime_frames


@pytest.fixture(scope="session")
def runner():
    from gaitfit.model.profile import RunnerProfile
    from gaitfit.sim.simulate import sample_runner
    r = sample_runner(3)
    return RunnerProfile(r.laws, r.skeleton, r.profile, name="simulated runner 3")


@pytest.fixture(scope="session")
def pulse_log(runner):
    from gaitfit.sim.simulate import Runner, SpeedSchedule, simulate_run
    sim = simulate_run(Runner(runner.laws, runner.skeleton, runner.profile), SpeedSchedule.constant(SPEED_MPS),
                       duration_s=DURATION_S, seed=0, marker_rate_hz=10.0)
    return sim.pulses


@pytest.fixture(scope="session")
def frames(runner, pulse_log):
    return runtime_frames(runner, pulse_log)
