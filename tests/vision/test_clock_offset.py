"""Video and pulses on different clocks: the fit's clock-offset term recovers the offset (simulated runner).

The belt speed changes (a ramp up and down), so the belt distance at a frame depends on
which pulse clock reading it is matched to; at constant speed an offset would only move
the phase origin and could not be told apart from it.
"""
from dataclasses import replace

import numpy as np
import pytest

OFFSETS_S = (-0.45, 0.1, 0.4)
DURATION_S = 9.0
EDGE_S = 0.6          # tracks kept inside the shifted pulses' span


@pytest.fixture(scope="module")
def simulated():
    from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run
    runner = sample_runner(4)
    sched = SpeedSchedule((0.0, 3.0, 6.0, DURATION_S), (2.5, 4.0, 2.8, 3.6), ramp=True)
    return simulate_run(runner, sched, duration_s=DURATION_S, seed=8, marker_noise_m=0.002)


def _trial(sim, offset_s):
    from gaitfit.fit import Trial
    rng = np.random.default_rng(5)
    ev = {f: {k: np.asarray(v) + 0.003 * rng.standard_normal(len(v)) for k, v in e.items()}
          for f, e in sim.events.items()}
    pulses = replace(sim.pulses, t_s=sim.pulses.t_s - offset_s)     # the pulse clock reads offset_s less
    tracks = sim.markers.sagittal().slice_time(EDGE_S, DURATION_S - EDGE_S)
    return Trial(tracks, ev, pulses=pulses, name="clock")


def test_clock_offsets_are_recovered_within_5_ms(simulated):
    from gaitfit.commands.fit import clock_offsets
    from gaitfit.fit import FitSettings, fit
    settings = FitSettings(clock_offset=True, clock_prior_sd_s=1.0, outer_iterations=2)
    got = []
    for off in OFFSETS_S:
        res = fit([_trial(simulated, off)], settings)
        assert res.status == "ok", res.message
        # the frame at video time t is matched to the pulse distance read at t: the fit's clock term is -offset
        got.append(-float(res.params.clock_s[0]))
        c = clock_offsets(res)["clock"]                               # what `gaitfit fit` reports
        assert c["offset_s"] == got[-1] and c["ci95"][0] < off < c["ci95"][1]
        assert c["ci95"][1] - c["ci95"][0] < 0.02
    np.testing.assert_allclose(got, OFFSETS_S, atol=0.005)
