"""The paced (real-time) loop gives the same frames as the offline one; sources in order."""
import math

import numpy as np

from gaitfit.pulses import PulseGap, PulseLog
from gaitfit.runtime.sources import LiveReader, PacedLog, log_events
from gaitfit.runtime.render import replay_frames


def test_paced_replay_equals_offline(runner3, steady_log):
    log = PulseLog(steady_log.seq[:450], steady_log.t_s[:450], steady_log.delta_s_m)
    off, _ = replay_frames([runner3], log, mode="lt", fps=30.0)
    paced, metrics = replay_frames([runner3], log, mode="lt", fps=30.0, speedup=100.0)
    a, b = [f[0] for f in off], [f[0] for f in paced]
    assert len(a) == len(b) and metrics[0].summary()["tick_lateness"]["n"] == len(b)
    for fa, fb in zip(a, b):
        assert fa.t_s == fb.t_s
        np.testing.assert_allclose(fa.points_m, fb.points_m, atol=1e-12)


def test_log_events_put_a_gap_after_its_row():
    log = PulseLog([0, 1, 2, 5], [0.0, 0.1, 0.2, 1.0], 0.01, gaps=(PulseGap(2, 0.25, 0.9, "unplugged"),))
    ev = log_events(log)
    assert [e[0] for e in ev] == ["pulse", "pulse", "pulse", "gap", "pulse"]
    paced = PacedLog(log)
    assert len(paced.poll(0.2)) == 3 and paced.poll(0.3) == [("gap", 0.25, 0.9)] and not paced.finished
    assert paced.poll(2.0) == [("pulse", 5, 1.0)] and paced.finished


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
    from gaitfit.profile import paper_default_profile
    from gaitfit.runtime.sources import simulated_log

    paper = paper_default_profile()
    log = simulated_log(paper, speed_mps=2.5, duration_s=2.0, seed=4, marker_rate_hz=1.0)
    stream, metrics = replay_frames([paper], log, mode="exact", fps=30.0)
    frames = [f[0] for f in stream]
    assert abs(frames[-1].speed_mps - 2.5) < 0.05
    assert abs(frames[-1].stride_length_m - metrics[0].runtime.model.stride_length_m(2.5)) < 0.02
