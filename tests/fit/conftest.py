"""Simulated runners fitted once per session (compiles are the expensive part)."""
from __future__ import annotations

import numpy as np
import pytest

EVENT_SD_S = 0.003
DURATION_S = 4.0


def noisy_trial(runner, speed_mps, seed, *, duration_s=DURATION_S, noise_m=0.002, pulses=False):
    from gaitfit.fit import Trial
    from gaitfit.sim.simulate import SpeedSchedule, simulate_run
    sim = simulate_run(runner, SpeedSchedule.constant(speed_mps), duration_s=duration_s, seed=seed,
                       marker_noise_m=noise_m)
    rng = np.random.default_rng([seed, 99])
    ev = {f: {k: np.asarray(v) + EVENT_SD_S * rng.standard_normal(len(v)) for k, v in e.items()}
          for f, e in sim.events.items()}
    if pulses:
        return Trial(sim.markers.sagittal(), ev, pulses=sim.pulses, name=f"v{speed_mps}"), sim
    return Trial(sim.markers.sagittal(), ev, belt_speed_mps=speed_mps, name=f"v{speed_mps}"), sim


@pytest.fixture(scope="session")
def two_speed_fit():
    from gaitfit.fit import FitSettings, fit
    from gaitfit.sim.simulate import sample_runner
    runner = sample_runner(5)
    trials = [noisy_trial(runner, v, seed=10 + i, pulses=(i == 1))[0] for i, v in enumerate((2.5, 4.0))]
    return runner, fit(trials, FitSettings(outer_iterations=2)), trials


@pytest.fixture(scope="session")
def one_speed_fit():
    from gaitfit.fit import FitSettings, fit
    from gaitfit.sim.simulate import sample_runner
    runner = sample_runner(6)
    trial, sim = noisy_trial(runner, 3.0, seed=3)
    return runner, fit([trial], FitSettings(outer_iterations=2)), sim


SIDES_SPEED_MPS = 3.2


def _sides_fit(runner, seed):
    from gaitfit.fit import FitSettings, fit_choosing_forms
    trial, _ = noisy_trial(runner, SIDES_SPEED_MPS, seed=seed, duration_s=3.0)
    return runner, fit_choosing_forms([trial], FitSettings(outer_iterations=2, sides="auto"))[0]


@pytest.fixture(scope="session")
def asymmetric_sides_fit():
    """A runner whose legs differ (gaitfit.sim.simulate.asymmetric_runner), both models fitted (sides = auto)."""
    from gaitfit.sim.simulate import asymmetric_runner
    return _sides_fit(asymmetric_runner(41), seed=43)


@pytest.fixture(scope="session")
def symmetric_sides_fit():
    """A symmetric runner, both models fitted (sides = auto): the same shapes, so the compiles are shared."""
    from gaitfit.sim.simulate import sample_runner
    return _sides_fit(sample_runner(42), seed=43)
