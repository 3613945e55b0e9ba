"""The display clock never runs backwards and never jumps: speed steps, dropouts, jitter,
late and early pulses, a belt that stops, an unplugged treadmill."""
import math

import numpy as np
import pytest

from gaitfit.model.pulses import PulseGap, PulseLog
from gaitfit.runtime.phase import PhaseIntegrator, PhaseSettings
from gaitfit.runtime.render import replay_frames
from gaitfit.sim.simulate import SpeedSchedule

FPS = 120.0
MAX_SPEED_MPS = 6.0
LT_CATCH_UP = 1.5


def _frames(profile, log, mode):
    stream, metrics = replay_frames([profile], log, mode=mode, fps=FPS)
    return [f[0] for f in stream], metrics[0]


def _assert_smooth(frames, runtime):
    """Phase and distance non-decreasing; per-tick steps bounded by the fastest plausible rate."""
    phase = np.array([f.phase for f in frames])
    dist = np.array([f.distance_m for f in frames])
    rate = np.array([f.speed_mps for f in frames])
    assert np.all(np.diff(phase) >= 0), np.diff(phase).min()
    assert np.all(np.diff(dist) >= 0), np.diff(dist).min()
    stride_min = runtime.model.stride_length_m(0.05)
    cap = PhaseSettings().max_rate_factor * MAX_SPEED_MPS + PhaseSettings().max_rate_extra_mps
    assert np.diff(dist).max() <= cap / FPS
    # L-theta may run up to LT_CATCH_UP faster than the clock for one keyframe interval (an early pulse)
    slack = LT_CATCH_UP if runtime.mode == "lt" else 1.01
    assert np.diff(phase).max() <= max(cap / runtime.model.stride_length_m(cap), 0.05 / stride_min) / FPS * slack
    # after the start (at the first known speed) the display speed has no steps: a first-order lag
    started = int(np.argmax(rate > 0))
    assert np.abs(np.diff(rate[started:])).max() <= cap * (1 - math.exp(-1 / (FPS * PhaseSettings().tau_rate_s))) + 1e-9
    return phase, dist, rate


def _edit(log: PulseLog, keep=None, t=None, gaps=()) -> PulseLog:
    keep = np.ones(log.seq.size, bool) if keep is None else keep
    t = log.t_s if t is None else t
    return PulseLog(log.seq[keep], t[keep], log.delta_s_m, gaps=gaps)


@pytest.mark.parametrize("mode", ["lt", "exact"])
def test_speed_steps(sim, runner3, mode):
    log = sim.simulate(runner3, SpeedSchedule((0.0, 1.0, 2.0, 3.0), (2.0, 5.0, 2.5, 4.0)), 4.0).pulses
    frames, m = _frames(runner3, log, mode)
    phase, dist, rate = _assert_smooth(frames, m.runtime)
    assert abs(dist[-1] - log.seq[-1] * log.delta_s_m) < 0.15     # the display keeps up with the belt


@pytest.mark.parametrize("mode", ["lt", "exact"])
def test_dropouts_and_heavy_jitter(sim, runner3, mode):
    log = sim.simulate(runner3, SpeedSchedule.constant(3.5), 3.0).pulses
    rng = np.random.default_rng(1)
    keep = rng.random(log.seq.size) > 0.2                     # 20 % of the pulses lost
    keep[0] = True
    dt = np.min(np.diff(log.t_s))
    t = np.maximum.accumulate(log.t_s + rng.uniform(-0.45, 0.45, log.t_s.size) * dt)   # late and early
    frames, m = _frames(runner3, _edit(log, keep, t), mode)
    _assert_smooth(frames, m.runtime)


@pytest.mark.parametrize("mode", ["lt", "exact"])
def test_belt_stops_smoothly_and_starts_again(sim, runner3, mode):
    log = sim.simulate(runner3, SpeedSchedule.constant(3.0), 3.0).pulses
    keep = (log.t_s < 1.0) | (log.t_s > 2.0)                    # the belt stands from 1 s to 2 s
    shifted = np.where(log.t_s > 2.0, log.t_s, log.t_s)
    frames, m = _frames(runner3, _edit(log, keep, shifted), mode)
    phase, dist, rate = _assert_smooth(frames, m.runtime)
    t = np.array([f.t_s for f in frames])
    assert rate[(t > 0.6) & (t < 1.0)].min() > 2.5
    assert rate[(t > 1.6) & (t < 2.0)].max() < 0.05           # stopped
    assert np.ptp(phase[(t > 1.7) & (t < 2.0)]) < 0.01
    assert rate[t > 2.7].min() > 2.5                           # and running again
    # the glide past the last pulse: about v * tau_rate
    assert dist[(t > 1.0) & (t < 2.0)].max() - log.delta_s_m * (np.sum(log.t_s < 1.0) - 1) < 3.0 * 0.1


@pytest.mark.parametrize("mode", ["lt", "exact"])
def test_unplugged_treadmill_glides_to_a_stop(sim, runner3, mode):
    log = sim.simulate(runner3, SpeedSchedule.constant(3.0), 3.0).pulses
    keep = (log.t_s < 1.0) | (log.t_s > 2.0)
    last = int(log.seq[keep][np.searchsorted(log.t_s[keep], 1.0) - 1])
    gap = PulseGap(after_seq=last, t_start_s=1.0, t_end_s=2.0, reason="unplugged")
    frames, m = _frames(runner3, _edit(log, keep, gaps=(gap,)), mode)
    phase, dist, rate = _assert_smooth(frames, m.runtime)
    t = np.array([f.t_s for f in frames])
    assert rate[(t > 1.6) & (t < 2.0)].max() < 0.05
    assert rate[t > 2.7].min() > 2.5


def test_integrator_holds_a_steady_belt_exactly():
    """Constant speed, target on the line: distance and phase exact to rounding (hand case)."""
    clock = PhaseIntegrator(lambda v: 2.0)
    clock.start(0.0, 0.0, 3.0)
    for n in range(1, 241):
        st = clock.advance(n / 120, 3.0 * n / 120, 3.0)
    assert st.distance_m == pytest.approx(6.0, abs=1e-9)
    assert st.phase == pytest.approx(3.0, abs=1e-9)
    assert st.rate_mps == pytest.approx(3.0, abs=1e-9)


def test_distance_jump_is_absorbed_not_chased():
    clock = PhaseIntegrator(lambda v: 2.0)
    clock.start(0.0, 0.0, 3.0)
    st = clock.advance(1 / 120, 3.0 / 120 + 5.0, 3.0)          # 5 m counted at once
    assert st.distance_m == pytest.approx(3.0 / 120, abs=1e-9)
    assert clock.offset_m == pytest.approx(-5.0, abs=1e-9)
