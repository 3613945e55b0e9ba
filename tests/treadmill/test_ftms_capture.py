"""FTMS capture files: what CaptureWriter writes parses back to the same rows (hypothesis), a bad
line anywhere is named by its number, the replay bus loses what was sent while disconnected."""
from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitfit.errors import InputError
from gaitfit.hardware.ble import BleDeviceInfo, full_uuid
from gaitfit.hardware.fake import VirtualClock
from gaitfit.hardware.ftms_capture import CaptureBus, CaptureWriter, load_capture, parse_capture

from ._ftms_spec import TREADMILL_DATA, capture_text

UUIDS = st.sampled_from(["2acd", "2ad4", "2ada", "00002acd-0000-1000-8000-00805f9b34fb"])
ROW = st.one_of(st.tuples(UUIDS, st.binary(max_size=20)), st.tuples(st.sampled_from(["disconnected", "connected"]),
                                                                      st.just(b"")))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 5, allow_nan=False), ROW), max_size=30))
def test_written_captures_parse_back(tmp_path_factory, events):
    path = tmp_path_factory.mktemp("cap") / "c.csv"
    info = BleDeviceInfo("AA:BB:CC:DD:EE:FF", 'Tread "X", mill', -61)
    w = CaptureWriter(path, info, t0_s=10.0)
    t, want = 10.0, []
    for dt, (u, payload) in events:
        t += dt
        w.row(t, u if u in ("disconnected", "connected") else full_uuid(u), payload)
        want.append((u if u in ("disconnected", "connected") else full_uuid(u), payload))
    w.close()
    cap = load_capture(path)
    assert [(u, p) for _, u, p in cap.rows] == want
    assert cap.info.address == info.address and cap.info.name == info.name and cap.info.rssi == -61
    times = [r[0] for r in cap.rows]
    assert times == sorted(times) and all(abs(a - b) < 2e-6 for a, b in zip(times, [sum(e[0] for e in events[:i + 1])
                                                                                       for i in range(len(events))]))


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 4), st.sampled_from(["x,2acd,00", "1.0,2acd", "1.0,2ac,00", "1.0,2acd,0g", "-1,2acd,00",
                                          "1.0,2acd,00,00", "nan,2acd,00"]))
def test_a_bad_line_anywhere_is_named(where, bad):
    rows = [(0.5 + k, TREADMILL_DATA, b"\x00\x00\x38\x04") for k in range(5)]
    lines = capture_text(rows, speed_range=None).splitlines()
    first = lines.index("time_s,uuid,payload_hex") + 1
    lines.insert(first + where, bad)
    with pytest.raises(InputError, match=rf"<capture>, line {first + where + 1}: expected 'time_s,uuid,payload_hex'"):
        parse_capture("\n".join(lines))


def test_times_going_back_and_a_missing_column_line_are_named():
    with pytest.raises(InputError, match="line 3: time 1.0 before the previous row's 2.0"):
        parse_capture("time_s,uuid,payload_hex\n2.0,2acd,0000\n1.0,2acd,0000\n")
    with pytest.raises(InputError, match="line 2: expected the column line"):
        parse_capture('# name = "x"\n1.0,2acd,0000\n')


def test_notifications_sent_while_disconnected_are_lost():
    text = capture_text([(1.0, TREADMILL_DATA, b"\x00\x00\x01\x00"), (2.0, "disconnected"),
                         (2.5, TREADMILL_DATA, b"\x00\x00\x02\x00"), (3.0, "connected"),
                         (4.0, TREADMILL_DATA, b"\x00\x00\x03\x00")])
    clock = VirtualClock()
    bus = CaptureBus(parse_capture(text), clock=clock, sleep=clock.sleep)
    info = bus.scan("1826", 1.0)[0]
    link = bus.connect(info, 1.0)
    link.subscribe("2acd")
    assert link.read("2ad4") == bytes.fromhex("6400d0070a00")
    assert link.next_notification(5.0)[2] == b"\x00\x00\x01\x00"
    with pytest.raises(ConnectionError):
        link.next_notification(5.0)
    with pytest.raises(ConnectionError):
        bus.connect(info, 1.0)                       # down from 2.0 to 3.0
    assert bus.scan("1826", 0.6) == [] and clock() >= 2.6
    clock.sleep(3.2 - clock())
    link = bus.connect(info, 1.0)
    link.subscribe("2acd")
    assert link.next_notification(5.0)[2] == b"\x00\x00\x03\x00"
    with pytest.raises(EOFError):
        link.next_notification(5.0)
