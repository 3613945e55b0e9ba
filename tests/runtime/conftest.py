"""Shared pieces of the runtime tests: simulated runners and logs, and the true phase."""
from __future__ import annotations

import jax.numpy as jnp
import numpy as np
import pytest

from gaitfit.model.laws import gait_timing
from gaitfit.model.profile import RunnerProfile
from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run


def true_profile(seed: int) -> RunnerProfile:
    r = sample_runner(seed)
    return RunnerProfile(r.laws, r.skeleton, r.profile, name=f"simulated runner {seed}")


def true_phase(profile: RunnerProfile, schedule: SpeedSchedule, t_s, dt_s: float = 1e-4) -> np.ndarray:
    """phi(t) = integral of v / L_c(v) dt from 0 (phi = 0 at t = 0), written here from eq 1-2."""
    grid = np.arange(0.0, float(np.max(t_s)) + 2 * dt_s, dt_s)
    v = schedule.speed_at(grid)
    stride = np.asarray(gait_timing(profile.laws, jnp.asarray(v), profile.body).stride_length_m)
    f = v / stride
    phase = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * dt_s)])
    return np.interp(t_s, grid, phase)


def simulate(profile: RunnerProfile, schedule: SpeedSchedule, duration_s: float, **kw):
    from gaitfit.sim.simulate import Runner
    return simulate_run(Runner(profile.laws, profile.skeleton, profile.profile), schedule,
                        duration_s=duration_s, seed=kw.pop("seed", 0), marker_rate_hz=kw.pop("marker_rate_hz", 10.0), **kw)


@pytest.fixture(scope="session")
def runner3() -> RunnerProfile:
    return true_profile(3)


@pytest.fixture(scope="session")
def steady_log(runner3):
    """4 s at 3 m/s, the simulator's default pulse jitter."""
    return simulate(runner3, SpeedSchedule.constant(3.0), 4.0).pulses


class _Helpers:
    simulate = staticmethod(simulate)
    true_phase = staticmethod(true_phase)
    true_profile = staticmethod(true_profile)


@pytest.fixture(scope="session")
def sim():
    """simulate(profile, schedule, duration_s, **kw), true_phase(profile, schedule, t), true_profile(seed)."""
    return _Helpers
