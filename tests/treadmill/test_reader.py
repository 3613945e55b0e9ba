"""The reader loop against the fake bus: unplug/replug, garbage, silences, the spawned process."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from gaitfit.errors import InputError
from gaitfit.hardware.config import load_treadmill_config
from gaitfit.hardware.fake import (FakeBus, ReportScript, VirtualClock, counter_script, format_report_script,
                                   parse_report_script)
from gaitfit.hardware.reader import ReaderProcess, ReaderSpec, run_reader
from gaitfit.hardware.transport import DeviceInfo
from gaitfit.io.pulselog import PulseLogWriter, load_pulse_log
from gaitfit.model.speed import SpeedSettings, analyse_log

CONFIG = load_treadmill_config("generic")
INFO = DeviceInfo(CONFIG.vendor_id, CONFIG.product_id, serial_number="FAKE-1", product="fake counter")
V, DS = 3.0, CONFIG.delta_s_m


def pulses_at(v=V, duration_s=6.0):
    return np.arange(1, int(v * duration_s / DS) + 1) * DS / v


def replay(script, spec=None):
    clock = VirtualClock(1000.0)
    bus = FakeBus(script, clock=clock, sleep=clock.sleep)
    msgs = []
    why = run_reader(bus, spec or ReaderSpec(CONFIG), msgs.append, lambda: False, clock=clock, sleep=clock.sleep)
    return why, msgs, bus.t0


def counter_values(script):
    return np.array([int.from_bytes(r[1:5], "little") for _, r in script.reports if r[0] == 1])


def to_log(msgs, path, t0):
    """What `gaitfit record` does with the messages (independent of its terminal code)."""
    w = PulseLogWriter(path, delta_s_m=DS)
    for m in msgs:
        if m[0] == "pulses":
            w.write([s for s, _ in m[1]], [t - t0 for _, t in m[1]])
        elif m[0] == "gap":
            w.mark_gap(m[1] - t0, m[2] - t0, m[3])
    w.close()
    return load_pulse_log(path)


def test_unplug_and_replug_mid_session_marks_the_gap_and_loses_no_seen_pulse(tmp_path):
    unplug_s, dur_s = 2.0, 1.3
    script = counter_script(pulses_at(), layout=CONFIG.report, info=INFO, unplugs=[(unplug_s, dur_s)],
                            garbage_at_s=[0.505, 3.905], counter_start=2 ** 32 - 300)       # wraps early on
    why, msgs, t0 = replay(script)
    assert why == "replay finished"
    gaps = [m for m in msgs if m[0] == "gap"]
    assert len(gaps) == 1 and [m[0] for m in msgs].count("connected") == 2
    t_times = np.array([t for t, _ in script.reports])
    c = counter_values(script)
    good = np.array([r[0] == 1 for _, r in script.reports])
    t_good = t_times[good]
    before = t_good < unplug_s
    g_start, g_end = gaps[0][1] - t0, gaps[0][2] - t0
    assert g_start == pytest.approx(t_good[before][-1])                 # the last report decoded
    assert unplug_s + dur_s <= g_end <= unplug_s + dur_s + ReaderSpec(CONFIG).backoff_max_s
    after = t_good >= g_end - 1e-9
    expected = (c[before][-1] - c[before][0]) % 2 ** 32 + (c[after][-1] - c[after][0])
    log = to_log(msgs, tmp_path / "u.csv", t0)
    assert log.seq[-1] + 1 == expected                                   # every pulse the reader saw
    assert log.gaps[0].t_start_s == pytest.approx(g_start) and log.gaps[0].reason == "unplugged"
    a = analyse_log(log, settings=SpeedSettings(debounce_s=0.0, infer_dropouts=False))
    assert a.distance_m == pytest.approx((log.seq[-1] - log.seq[0]) * DS)
    assert np.isnan(a.speed_at(g_start + 0.1)[0])
    ok = log.t_s[(log.t_s > 1.0) & (log.t_s < g_start)]
    one_pulse_per_window = DS / (V * SpeedSettings().window_s)          # a counter quantises by whole pulses
    assert np.abs(a.speed_at(ok) / V - 1).max() <= one_pulse_per_window + 1e-9
    events = [m for m in msgs if m[0] == "events"][-1][1]
    assert events["garbage"] == 2 and events["wrap"] == 1


def test_repeated_unplugs_and_a_silence_keep_one_growing_sequence(tmp_path):
    pt = pulses_at(duration_s=8.0)
    pt = pt[(pt < 3.0) | (pt > 4.5)]                                     # the belt stands for 1.5 s
    script = counter_script(pt, layout=CONFIG.report, info=INFO, unplugs=[(1.0, 0.4), (5.0, 0.2), (6.0, 0.7)])
    why, msgs, t0 = replay(script)
    log = to_log(msgs, tmp_path / "r.csv", t0)
    assert len(log.gaps) == 3 and np.all(np.diff(log.seq) > 0) and np.all(np.diff(log.t_s) >= 0)
    assert [g.after_seq for g in log.gaps] == sorted(g.after_seq for g in log.gaps)


def test_no_matching_device_is_a_fatal_message():
    other = ReportScript(DeviceInfo(0x1234, 0x5678), ((0.0, b"\x01\x00\x00\x00\x00"),))
    why, msgs, _ = replay(other)
    assert msgs == [("fatal", why)] and "no HID device matches treadmill 'generic'" in why


def test_reports_file_round_trip_and_errors():
    script = counter_script(pulses_at(duration_s=0.5), layout=CONFIG.report, info=INFO, unplugs=[(0.2, 0.1)])
    back = parse_report_script(format_report_script(script))
    assert back.info == INFO and back.reports == script.reports and back.unplugs == script.unplugs
    with pytest.raises(InputError, match="line 1: expected '# gaitfit reports 1'"):
        parse_report_script("0.1 01 02\n")


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 20), st.sampled_from(["0.1 1 02", "x 01", "0.5 unplug", "0.5 unplug -1", "-1 01", "0.1 zz",
                                            "0.0 01 02"]))
def test_a_bad_reports_line_is_named(at, junk):
    assume(not (junk == "0.0 01 02" and at == 0))            # a time going backwards needs a line before it
    lines = ["# gaitfit reports 1", "# vendor_id = 1", "# product_id = 2"]
    body = [f"{0.1 + 0.01 * i:.6f} 01 {i:02x}" for i in range(20)]
    body.insert(at, junk)
    with pytest.raises(InputError, match=f"line {at + 4}:"):
        parse_report_script("\n".join(lines + body) + "\n")


def test_reader_runs_in_a_spawned_process(tmp_path):
    path = tmp_path / "s.reports"
    path.write_text(format_report_script(counter_script(pulses_at(duration_s=0.4), layout=CONFIG.report, info=INFO)))
    proc = ReaderProcess(ReaderSpec(CONFIG, replay_path=str(path)))
    assert proc.process._start_method == "spawn"
    proc.start()
    msgs = []
    while not msgs or msgs[-1][0] not in ("end", "fatal"):
        m = proc.get(30.0)
        assert m is not None, "reader process sent nothing for 30 s"
        msgs.append(m)
    proc.stop()
    assert msgs[0][0] == "connected" and msgs[-1] == ("end", "replay finished")
    seqs = [s for m in msgs if m[0] == "pulses" for s, _ in m[1]]
    assert seqs == sorted(seqs) and seqs[-1] >= 100


class _SecondTreadmillAppears:
    """A fake bus on which a second treadmill of the same model shows up (listed first) after a while."""

    def __init__(self, bus, after_s):
        self.bus, self.after_s = bus, after_s
        self.other = DeviceInfo(INFO.vendor_id, INFO.product_id, serial_number="OTHER")

    def enumerate(self):
        extra = [self.other] if self.bus.now() >= self.after_s else []
        return extra + self.bus.enumerate()

    def open(self, info):
        assert info != self.other, "reconnected to another treadmill"
        return self.bus.open(info)


def test_reconnect_comes_back_to_the_same_serial_number():
    script = counter_script(pulses_at(duration_s=3.0), layout=CONFIG.report, info=INFO, unplugs=[(1.0, 0.5)])
    clock = VirtualClock(0.0)
    bus = _SecondTreadmillAppears(FakeBus(script, clock=clock, sleep=clock.sleep), after_s=0.5)
    msgs = []
    run_reader(bus, ReaderSpec(CONFIG), msgs.append, lambda: False, clock=clock, sleep=clock.sleep)
    connected = [m[2]["serial_number"] for m in msgs if m[0] == "connected"]
    assert connected == ["FAKE-1", "FAKE-1"] and msgs[-1] == ("end", "replay finished")


def test_unplugged_message_and_gap_agree_on_when_data_stopped():
    script = counter_script(pulses_at(duration_s=2.0), layout=CONFIG.report, info=INFO, unplugs=[(1.0, 0.3)])
    _, msgs, _ = replay(script)
    (unplugged,) = [m for m in msgs if m[0] == "unplugged"]
    (gap,) = [m for m in msgs if m[0] == "gap"]
    assert unplugged[1] == gap[1] and gap[2] > gap[1]
