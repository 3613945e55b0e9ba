"""The project's simulator as the pulse source: the issue's accuracy targets on its logs."""
from __future__ import annotations

import numpy as np
import pytest

from gaitfit.io.pulselog import load_pulse_log, save_pulse_log
from gaitfit.model.speed import SpeedSettings, analyse_log

simulate = pytest.importorskip("gaitfit.sim.simulate")


def simulated_log(tmp_path, schedule, duration_s=10.0, seed=1):
    sim = simulate.simulate_run(simulate.sample_runner(seed), schedule, duration_s=duration_s, seed=seed)
    return load_pulse_log(save_pulse_log(tmp_path / "sim.csv", sim.pulses))   # through the file format


def test_constant_speed_log_within_0p2_percent_distance_exact(tmp_path):
    log = simulated_log(tmp_path, simulate.SpeedSchedule.constant(3.0))
    a = analyse_log(log)
    assert a.distance_m == (log.seq[-1] - log.seq[0]) * log.delta_s_m and a.dropouts == 0 and a.bounces == 0
    q = log.t_s[log.t_s > 1.0]
    assert np.abs(a.speed_at(q) / 3.0 - 1).max() < 0.002


def test_speed_step_log_settles_within_the_stated_lag(tmp_path):
    v1, v2, t_step = 2.5, 3.5, 5.0
    log = simulated_log(tmp_path, simulate.SpeedSchedule((0.0, t_step), (v1, v2)))
    w = SpeedSettings().window_s
    a = analyse_log(log)
    after = log.t_s[log.t_s >= t_step + w + log.delta_s_m / v2]
    before = log.t_s[(log.t_s > 1.0) & (log.t_s <= t_step)]
    assert np.abs(a.speed_at(after) / v2 - 1).max() < 0.002
    assert np.abs(a.speed_at(before) / v1 - 1).max() < 0.002
