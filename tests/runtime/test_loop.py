"""The paced (real-time) loop gives the same frames as the offline one and takes each pulse
in when it arrives (fake clock); sources in order."""
import math

import numpy as np
import pytest

from gaitfit.model.pulses import PulseGap, PulseLog
from gaitfit.runtime.sources import LiveReader, PacedLog, log_events
from gaitfit.runtime.render import replay_frames


def _assert_same_as_offline(profile, log, mode, fps, frames):
    off, _ = replay_frames([profile], log, mode=mode, fps=fps)
    off = [f[0] for f in off]
    assert len(off) == len(frames)
    for fa, fb in zip(off, frames):
        assert fa.t_s == fb.t_s
        np.testing.assert_allclose(fa.points_m, fb.points_m, atol=1e-12)


def test_paced_replay_equals_offline(runner3, steady_log):
    log = PulseLog(steady_log.seq[:450], steady_log.t_s[:450], steady_log.delta_s_m)
    paced, metrics = replay_frames([runner3], log, mode="lt", fps=30.0, speedup=100.0)
    frames = [f[0] for f in paced]
    assert metrics[0].summary()["tick_lateness"]["n"] == len(frames)
    _assert_same_as_offline(runner3, log, "lt", 30.0, frames)


def test_log_events_put_a_gap_after_its_row():
    log = PulseLog([0, 1, 2, 5], [0.0, 0.1, 0.2, 1.0], 0.01, gaps=(PulseGap(2, 0.25, 0.9, "unplugged"),))
    ev = log_events(log)
    assert [e[0] for e in ev] == ["pulse", "pulse", "pulse", "gap", "pulse"]
    paced = PacedLog(log)
    assert paced.next_time_s() == 0.0
    assert len(paced.poll(0.2)) == 3 and paced.next_time_s() == 0.25
    assert paced.poll(0.3) == [("gap", 0.25, 0.9)] and not paced.finished and paced.next_time_s() == 1.0
    assert paced.poll(2.0) == [("pulse", 5, 1.0)] and paced.finished and paced.next_time_s() == math.inf


def test_live_reader_converts_messages_and_holds_future_events():
    msgs = [("connected", 10.0, {}), ("pulses", [(0, 10.1), (3, 10.2)]), ("unplugged", 10.3, "gone"),
            ("gap", 10.3, 11.0, "unplugged"), ("pulses", [(4, 11.1)]), ("end", "replay finished")]

    class Q:
        def get(self, timeout_s):
            return msgs.pop(0) if msgs else None

    src = LiveReader(Q(), 10.0)
    assert [e[:2] for e in src.poll(0.15)] == [("pulse", 0)]
    rest = src.poll(math.inf)
    assert rest[0][:2] == ("pulse", 3) and rest[1][0] == "gap" and rest[1][2] == math.inf and rest[2][:2] == ("pulse", 4)
    assert src.unplugs == 1 and src.reconnects == 1 and src.finished and src.why.startswith("end")


def test_simulator_source_drives_the_paper_runner_at_its_speed():
    from gaitfit.model.profile import paper_default_profile
    from gaitfit.runtime.sources import simulated_log

    paper = paper_default_profile()
    log = simulated_log(paper, speed_mps=2.5, duration_s=2.0, seed=4, marker_rate_hz=1.0)
    stream, metrics = replay_frames([paper], log, mode="exact", fps=30.0)
    frames = [f[0] for f in stream]
    assert abs(frames[-1].speed_mps - 2.5) < 0.05
    assert abs(frames[-1].stride_length_m - metrics[0].runtime.model.stride_length_m(2.5)) < 0.02


class FakeClock:
    """Wall time that moves only when slept (or when a fake cost is charged)."""

    def __init__(self, t0=100.0, overshoot_every=0, overshoot_s=0.0):
        self.now, self.sleeps, self.every, self.overshoot = t0, 0, overshoot_every, overshoot_s

    def __call__(self):
        return self.now

    def sleep(self, dt):
        self.sleeps += 1
        late = self.overshoot if self.every and self.sleeps % self.every == 0 else 0.0
        self.now += max(dt, 0.0) + late


PUSH_COST_S = 2e-4
FPS = 120.0


def _instrument(rt, clock):
    """Record when each pulse is pushed (wall, log time) and, at each frame, which pulses it saw;
    each push costs PUSH_COST_S of fake wall time."""
    pushes, seen = [], []
    push, frame = rt.push, rt.frame

    def timed_push(seq, t_s):
        pushes.append((clock(), t_s))
        push(seq, t_s)
        clock.now += PUSH_COST_S

    def recorded_frame(t_s):
        seen.append((t_s, len(pushes)))
        return frame(t_s)

    rt.push, rt.frame = timed_push, recorded_frame
    return pushes, seen


def _realtime(runner3, log, mode, clock, source=None):
    """render_realtime on the fake clock from its current time (t0), spin off."""
    from gaitfit.runtime.loop import render_realtime
    from gaitfit.runtime.metrics import RunMetrics
    from gaitfit.runtime.render import make_runtimes

    rt = make_runtimes([runner3], log.delta_s_m, mode=mode)[0]
    pushes, seen = _instrument(rt, clock)
    m = RunMetrics(rt, clock="fake")
    src = PacedLog(log) if source is None else source
    frames = [f[0] for f in render_realtime([rt], src, fps=FPS, metrics=[m], clock=clock, sleep=clock.sleep,
                                             t0_wall_s=clock.now, spin_s=0.0, duration_s=float(log.t_s[-1]))]
    return frames, pushes, seen, m


def _short_log(steady_log, n=200):
    t = steady_log.t_s[:n] - steady_log.t_s[0]
    return PulseLog(steady_log.seq[:n], t, steady_log.delta_s_m)


def _assert_frames_see_exactly_their_pulses(log, seen):
    """Frame at t saw every pulse with log time <= t and none later."""
    for t, n_pushed in seen:
        assert n_pushed == int(np.sum(log.t_s <= t)), t


@pytest.mark.parametrize("mode", ["lt", "exact"])
def test_realtime_loop_takes_each_pulse_in_when_it_arrives(runner3, steady_log, mode):
    """Between ticks a pulse is applied at its arrival (not at the next tick); frames are the
    offline ones; keyframe latency = the push's cost, and every pulse is in the next frame."""
    log = _short_log(steady_log)
    clock = FakeClock()
    t0 = clock.now
    frames, pushes, seen, m = _realtime(runner3, log, mode, clock)
    shown = log.t_s[log.t_s <= frames[-1].t_s]          # pulses after the last frame are not taken in
    wall, s = np.array([w for w, _ in pushes]), m.summary()
    assert len(pushes) == shown.size > 150
    np.testing.assert_allclose(wall, t0 + shown, rtol=0, atol=1e-9)     # pushed when it arrived
    _assert_frames_see_exactly_their_pulses(log, seen)
    _assert_same_as_offline(runner3, log, mode, FPS, frames)
    assert s["frames_of_delay"] == {"n": shown.size, "max": 0, "counts": {"0": shown.size}}
    frame_lat, wait = s["pulse_to_frame_latency"], s["display_wait"]
    assert frame_lat["n"] == wait["n"] == shown.size and wait["max_ms"] < 1e3 / FPS
    # frame latency = the wait for the tick + the tick's lateness (a push running across it)
    extra = np.array(m.frame_latency_s) - np.array(m.display_wait_s)
    assert extra.min() > -1e-9 and extra.max() < PUSH_COST_S + 1e-9
    if mode == "lt":
        key = s["pulse_to_keyframe_latency"]
        assert key["n"] == shown.size
        assert key["max_ms"] == pytest.approx(PUSH_COST_S * 1e3) and key["p50_ms"] == pytest.approx(PUSH_COST_S * 1e3)
        assert s["pulse_to_pose_latency"] == key | {"measures": "pulse_to_keyframe_latency"}
    else:
        assert s["pulse_to_keyframe_latency"] is None
        assert s["pulse_to_pose_latency"] == frame_lat | {"measures": "pulse_to_frame_latency"}


def test_late_ticks_never_show_a_pulse_before_its_time(runner3, steady_log):
    """The loop oversleeps by 2.4 frames every 5th sleep: ticks run late, pulses that arrived
    meanwhile wait for their own tick, and the frames are still the offline ones."""
    log = _short_log(steady_log)
    clock = FakeClock(overshoot_every=5, overshoot_s=0.02)
    t0 = clock.now
    frames, pushes, seen, m = _realtime(runner3, log, "lt", clock)
    s = m.summary()
    assert all(w >= t0 + t - 1e-9 for w, t in pushes)
    _assert_frames_see_exactly_their_pulses(log, seen)
    _assert_same_as_offline(runner3, log, "lt", FPS, frames)
    assert s["tick_lateness"]["max_ms"] > 10 and s["frames_of_delay"]["max"] == 0
    assert s["pulse_to_keyframe_latency"]["max_ms"] > 10       # a pulse that came during an oversleep


def test_live_reader_pulses_are_taken_in_on_arrival_and_late_ones_show_frames_of_delay(runner3, steady_log):
    """The live reader blocks (wait) until the next message. Pulses come 1 ms after their
    timestamp, except that the reader stalls 12 ms once (the pulses behind it queue up):
    those that miss the tick after their stamp are in a later frame, which frames_of_delay shows."""
    log = _short_log(steady_log, 120)
    clock = FakeClock()
    t0 = clock.now
    transit = np.full(log.t_s.size, 1e-3)
    transit[60] = 12e-3
    arrive = np.maximum.accumulate(t0 + log.t_s + transit)      # one queue: nothing overtakes
    msgs = [(a, ("pulses", [(int(q), float(t0 + t))])) for a, q, t in zip(arrive, log.seq, log.t_s)]
    msgs.append((arrive[-1] + 0.05, ("end", "replay finished")))

    class Reader:
        def get(self, timeout_s):
            if msgs and msgs[0][0] <= clock.now + timeout_s:
                clock.now = max(clock.now, msgs[0][0])
                return msgs.pop(0)[1]
            clock.now += timeout_s
            return None

    frames, pushes, seen, m = _realtime(runner3, log, "lt", clock, source=LiveReader(Reader(), t0))
    wall, s = np.array([w for w, _ in pushes]), m.summary()
    shown = log.t_s <= frames[-1].t_s
    assert len(pushes) == int(shown.sum())
    assert np.all(wall >= arrive[shown] - 1e-9) and np.all(wall <= arrive[shown] + 4 * PUSH_COST_S)   # on arrival
    for t, n_pushed in seen:                           # never a pulse from after the frame's time
        assert all(p <= t for _, p in pushes[:n_pushed])
    ticks = np.array([f.t_s for f in frames])
    missed = [int(np.sum((ticks >= t) & (t0 + ticks < a))) for t, a in zip(log.t_s[shown], arrive[shown])]
    d = s["frames_of_delay"]
    assert max(missed) >= 1 and d["max"] == max(missed)
    assert d["counts"] == {str(k): missed.count(k) for k in sorted(set(missed))}
