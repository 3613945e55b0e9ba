"""Pulses from FTMS notifications, through the FTMS reader and the capture replay (virtual clock):
the done-when numbers (60 s at 10.8 km/h; 8 -> 12 -> 10 km/h), the odometer reconciled, a
speed-only treadmill, distance going backwards, disconnect and reconnect, malformed packets."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitfit.hardware.config import load_treadmill_config
from gaitfit.hardware.fake import VirtualClock
from gaitfit.hardware.ftms_capture import CaptureBus, parse_capture
from gaitfit.hardware.ftms_pulses import PulsePlacer
from gaitfit.hardware.ftms_reader import FtmsReaderSpec, run_ftms_reader
from gaitfit.model.pulses import PulseGap, PulseLog

from ._ftms_spec import TREADMILL_DATA, capture_text, schedule, schedule_rows

CONFIG = load_treadmill_config("ftms")
PERIOD_S = 1.0


def replay(text: str, **spec_kw):
    """The messages of the FTMS reader over a capture, and the pulse log they make."""
    clock = VirtualClock(100.0)
    bus = CaptureBus(parse_capture(text), clock=clock, sleep=clock.sleep)
    msgs = []
    run_ftms_reader(bus, FtmsReaderSpec(CONFIG, backoff_initial_s=0.1, **spec_kw), msgs.append, lambda: False,
                    clock=clock, sleep=clock.sleep)
    rows = [p for m in msgs if m[0] == "pulses" for p in m[1]]
    gaps = [PulseGap(-1, m[1] - 100.0, m[2] - 100.0, m[3]) for m in msgs if m[0] == "gap"]
    seq, t = (np.array(c) for c in zip(*rows)) if rows else (np.zeros(0, int), np.zeros(0))
    return msgs, PulseLog(seq, t - 100.0, CONFIG.delta_s_m, {}, gaps)


def notification_times(rng, n: int, jitter_s: float = 0.03, t0: float = 0.3):
    """1 Hz notifications with Bluetooth jitter (fresh seed each run)."""
    return t0 + np.arange(n) * PERIOD_S + rng.uniform(-jitter_s, jitter_s, n)


def events(msgs) -> dict:
    return [m[1] for m in msgs if m[0] == "events"][-1]


def test_constant_10_8_kmh_for_60_s_gives_distance_and_mean_speed_within_half_a_percent():
    rng = np.random.default_rng()
    t = notification_times(rng, 61)
    msgs, log = replay(capture_text(schedule_rows(t, [(0.0, 10.8)])))
    assert msgs[0][0] == "connected" and msgs[-1] == ("end", "replay finished")
    truth_m = 3.0 * (t[-1] - t[0])
    assert log.distance_m == pytest.approx(truth_m, rel=0.005)
    mean_mps = log.distance_m / (log.t_s[-1] - log.t_s[0])
    assert mean_mps == pytest.approx(3.0, rel=0.005)
    assert np.all(np.diff(log.seq) == 1) and np.all(np.diff(log.t_s) >= 0)
    assert log.t_s[0] >= t[0] and log.t_s[-1] <= t[-1] + 1e-9          # pulses only between notifications


def _crossing(t_mid, v, level, after_s):
    k = np.argmax((t_mid > after_s) & (np.sign(v - level) != np.sign(v[np.searchsorted(t_mid, after_s)] - level)))
    return float(t_mid[k])


def test_speed_steps_8_12_10_kmh_are_located_within_one_notification_period():
    rng = np.random.default_rng()
    up_s, down_s = rng.uniform(18.0, 22.0), rng.uniform(38.0, 42.0)
    steps = [(0.0, 8.0), (up_s, 12.0), (down_s, 10.0)]
    t = notification_times(rng, 61)
    msgs, log = replay(capture_text(schedule_rows(t, steps)))
    _, distance_m = schedule(steps)
    assert log.distance_m == pytest.approx(distance_m(t[-1]) - distance_m(t[0]), rel=0.005)
    v = CONFIG.delta_s_m / np.diff(log.t_s)                     # the speed each pulse interval says
    t_mid = 0.5 * (log.t_s[1:] + log.t_s[:-1])
    assert abs(_crossing(t_mid, v, 10.0 / 3.6, 5.0) - up_s) <= PERIOD_S
    assert abs(_crossing(t_mid, v, 11.0 / 3.6, up_s + 2.0) - down_s) <= PERIOD_S
    assert np.max(np.abs(np.diff(v))) < 0.02                     # ramps, never a jump of the speed
    for lo, hi, kmh in ((2.0, up_s - 1.5, 8.0), (up_s + 1.5, down_s - 1.5, 12.0), (down_s + 1.5, 59.0, 10.0)):
        inside = (t_mid > lo) & (t_mid < hi)
        assert np.allclose(v[inside], kmh / 3.6, rtol=0.005)


def test_pulses_follow_the_odometer_when_the_speed_display_is_off():
    t = notification_times(np.random.default_rng(), 61)
    rows = schedule_rows(t, [(0.0, 10.8)], speed_scale=0.97)      # speed reads 3 % low, the odometer is true
    msgs, log = replay(capture_text(rows))
    truth_m = 3.0 * (t[-1] - t[0])
    odometer_m = 1.0                                                  # its whole metres: the last reading's floor
    assert abs(log.distance_m - truth_m) <= CONFIG.distance_tolerance_m + odometer_m + 0.3   # 0.3: the settled excess
    assert events(msgs)["distance_corrections"] > 10
    _, speed_only = replay(capture_text(schedule_rows(t, [(0.0, 10.8)], speed_scale=0.97, distance=False)))
    assert speed_only.distance_m == pytest.approx(0.97 * truth_m, rel=1e-3)      # without it: the 3 % stays


def test_a_speed_only_treadmill_gives_the_integral_of_its_speed():
    t = notification_times(np.random.default_rng(), 31)
    steps = [(0.0, 9.0), (12.5, 11.0)]
    msgs, log = replay(capture_text(schedule_rows(t, steps, distance=False)))
    speed_kmh, _ = schedule(steps)
    v = np.array([speed_kmh(x) for x in t]) / 3.6
    trapezoid_m = float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(t)))          # linear between notifications
    assert log.distance_m == pytest.approx(trapezoid_m, abs=2 * CONFIG.delta_s_m)   # first pulse at delta_s
    assert events(msgs)["distance_corrections"] == 0


def test_distance_going_backwards_is_named_and_not_followed():
    t = notification_times(np.random.default_rng(), 41)
    rows = schedule_rows(t, [(0.0, 10.8)])
    d = lambda k: int.from_bytes(rows[k][2][4:7], "little")             # noqa: E731
    reset = [(tt, u, p[:4] + max(0, d(k) - d(20)).to_bytes(3, "little")) if k >= 20 else (tt, u, p)
             for k, (tt, u, p) in enumerate(rows)]                      # the odometer restarts from 0 at k = 20
    msgs, log = replay(capture_text(reset))
    ev = events(msgs)
    assert ev["distance_backwards"] == 1 and "went backwards" in ev["last_distance_event"]
    assert log.distance_m == pytest.approx(3.0 * (t[-1] - t[0]), rel=0.005)   # nothing lost, nothing invented
    assert np.max(CONFIG.delta_s_m / np.diff(log.t_s)) < 3.0 * 1.01


def test_disconnect_and_reconnect_keep_every_pulse_placed_before():
    t = notification_times(np.random.default_rng(), 41)
    rows = schedule_rows(t, [(0.0, 10.8)])
    cut_s, back_s = t[15] + 0.5, t[19] + 0.5
    dropped = [r for r in rows if not cut_s < r[0] < back_s]
    dropped.insert(16, (cut_s, "disconnected"))
    dropped.insert(17, (back_s - 0.4, "connected"))
    msgs, log = replay(capture_text(dropped))
    _, whole = replay(capture_text(rows))
    before = log.t_s <= t[15] + 1e-9
    n = int(before.sum())
    assert n > 0 and np.array_equal(log.seq[:n], whole.seq[:n]) and np.allclose(log.t_s[:n], whole.t_s[:n])
    assert [m[0] for m in msgs].count("unplugged") == 1 and len(log.gaps) == 1
    gap = log.gaps[0]
    assert gap.t_start_s == pytest.approx(t[15]) and gap.t_end_s == pytest.approx(t[20])
    assert "odometer advanced" in gap.reason
    assert not np.any((log.t_s > t[15] + 1e-9) & (log.t_s < t[20] + 1e-9))   # nothing invented in the gap
    assert np.all(np.diff(log.seq) == 1) and log.t_s[-1] == pytest.approx(t[-1], abs=0.02)


def test_malformed_packets_are_dropped_counted_and_named():
    t = notification_times(np.random.default_rng(), 11)
    rows = schedule_rows(t, [(0.0, 10.8)])
    rows[4] = (rows[4][0], TREADMILL_DATA, rows[4][2][:5])               # cut inside Total Distance
    rows[6] = (rows[6][0], TREADMILL_DATA, b"\x00\x20" + rows[6][2][2:])  # reserved bit 13
    msgs, log = replay(capture_text(rows))
    ev = events(msgs)
    assert ev["malformed"] == 2 and "reserved bit(s) [13]" in ev["last_error"]
    assert log.distance_m == pytest.approx(3.0 * (t[-1] - t[0]), rel=0.005)


def test_a_device_without_treadmill_data_is_not_a_treadmill():
    text = capture_text([(1.0, "00002ad2-0000-1000-8000-00805f9b34fb", b"\x00\x00\x10\x00")],
                        characteristics=["2ad2", "2ad4"])
    msgs, log = replay(text)
    assert msgs == [("fatal", msgs[0][1])] and "is not a treadmill" in msgs[0][1] and "0x2acd" in msgs[0][1]


def test_the_speed_range_goes_into_the_identity():
    msgs, _ = replay(capture_text(schedule_rows([1.0, 2.0], [(0.0, 10.8)]), speed_range=(50, 1800, 10)))
    ident = msgs[0][2]
    assert ident["speed_range"] == {"min_kmh": 0.5, "max_kmh": 18.0, "increment_kmh": 0.1}
    assert ident["name"] == "TEST TREADMILL" and ident["transport"] == "ftms"


def test_records_split_across_notifications_give_the_same_pulses():
    t = notification_times(np.random.default_rng(), 21)
    rows = schedule_rows(t, [(0.0, 10.8)])
    split = []
    for tt, u, p in rows:                    # part 1: More Data + Total Distance; part 2: the speed alone
        split += [(tt - 0.01, u, (0x0005).to_bytes(2, "little") + p[4:7]), (tt, u, b"\x00\x00" + p[2:4])]
    msgs, log = replay(capture_text(split))
    _, whole = replay(capture_text(rows))
    assert np.array_equal(log.seq, whole.seq) and np.allclose(log.t_s, whole.t_s)
    assert events(msgs)["parts"] == 21 and events(msgs)["records"] == 21


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(0.2, 2.0), st.integers(0, 2500)), min_size=2, max_size=12))
def test_placed_pulses_are_ordered_inside_their_segments_and_count_the_speed_integral(notes):
    """Speed-only: any speeds (0-25 km/h) at any spacing -> consecutive seq, times inside the
    notifications' span, never decreasing, and floor(trapezoid / delta_s) pulses."""
    placer = PulsePlacer(CONFIG.delta_s_m)
    t = np.cumsum([dt for dt, _ in notes])
    v = np.array([raw * 0.01 for _, raw in notes]) / 3.6
    out = [p for ti, vi in zip(t, v) for p in placer.feed(float(ti), float(vi))]
    seq = np.array([s for s, _ in out], dtype=int)
    ts = np.array([x for _, x in out])
    assert np.array_equal(seq, np.arange(seq.size))
    assert np.all(np.diff(ts) >= 0) and (ts.size == 0 or (ts[0] >= t[0] and ts[-1] <= t[-1]))
    total_m = float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(t)))
    assert seq.size == int(np.floor(total_m / CONFIG.delta_s_m + 1e-9))
    k = np.searchsorted(t, ts, side="left")                   # each pulse inside a segment whose speed is not all 0
    assert np.all((v[np.maximum(k - 1, 0)] + v[np.minimum(k, len(v) - 1)]) > 0)
