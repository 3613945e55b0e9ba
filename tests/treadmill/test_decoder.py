"""The HID report decoder: counter increments, wrap-around, repeats, resets, garbage, device time."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from gaitfit.hardware.config import ReportLayout
from gaitfit.hardware.decoder import CounterDecoder


def report(layout: ReportLayout, counter: int, ts_ticks: int | None = None, report_id: int | None = None) -> bytes:
    """Build a report by hand, independently of the decoder."""
    buf = bytearray(layout.length)
    if layout.report_id >= 0:
        buf[0] = layout.report_id if report_id is None else report_id
    c = (counter % 2 ** layout.counter_bits).to_bytes(layout.counter_bytes, layout.counter_endian)
    buf[layout.counter_offset:layout.counter_offset + layout.counter_bytes] = c
    if ts_ticks is not None:
        t = (ts_ticks % 2 ** (8 * layout.timestamp_bytes)).to_bytes(layout.timestamp_bytes, layout.timestamp_endian)
        buf[layout.timestamp_offset:layout.timestamp_offset + layout.timestamp_bytes] = t
    return bytes(buf)


@st.composite
def layouts(draw, min_bits=1):
    nbytes = draw(st.integers(1, 4))
    bits = draw(st.integers(max(min_bits, 3), 8 * nbytes))
    rid = draw(st.sampled_from([-1, 1, 7]))
    offset = draw(st.integers(1 if rid >= 0 else 0, 3))
    return ReportLayout(length=offset + nbytes + draw(st.integers(0, 3)), counter_offset=offset, counter_bytes=nbytes,
                        report_id=rid, counter_endian=draw(st.sampled_from(["little", "big"])), counter_bits=bits,
                        max_pulses_per_report=min(64, 2 ** bits // 2 - 1))


def feed_all(layout, reports):
    dec = CounterDecoder(layout)
    out = [dec.feed(r, 0.01 * i) for i, r in enumerate(reports)]
    return dec, out


@settings(max_examples=200, deadline=None)
@given(layouts(), st.data())
def test_pulse_count_is_the_sum_of_increments_across_wraps(layout, data):
    mod, top = 2 ** layout.counter_bits, layout.max_pulses_per_report
    start = data.draw(st.integers(0, mod - 1))
    inc = data.draw(st.lists(st.integers(0, top), min_size=1, max_size=200))
    true = start + np.concatenate([[0], np.cumsum(inc)])
    dec, out = feed_all(layout, [report(layout, int(c)) for c in true])
    assert sum(d.pulses for d in out) == sum(inc)
    assert dec.counts["repeat"] == inc.count(0)
    assert dec.counts["wrap"] == int(np.sum(np.diff(true // mod) > 0))
    assert out[0].kind == "baseline" and dec.counts["garbage"] == 0


@settings(max_examples=150, deadline=None)
@given(layouts(), st.data())
def test_garbage_reports_are_dropped_and_counted(layout, data):
    top = layout.max_pulses_per_report
    inc = data.draw(st.lists(st.integers(0, top), min_size=2, max_size=80))
    true = np.concatenate([[0], np.cumsum(inc)])
    reports = [report(layout, int(c)) for c in true]
    junk_kinds = ["short", "empty"] + (["bad_id"] if layout.report_id >= 0 else [])
    junk = data.draw(st.lists(st.tuples(st.integers(1, len(reports)), st.sampled_from(junk_kinds)), max_size=10))
    for pos, kind in sorted(junk, reverse=True):
        bad = {"short": reports[0][:layout.counter_offset + layout.counter_bytes - 1], "empty": b"",
               "bad_id": report(layout, 12345, report_id=(layout.report_id + 1) % 256)}[kind]
        reports.insert(pos, bad)
    dec, out = feed_all(layout, reports)
    assert sum(d.pulses for d in out) == sum(inc) and dec.counts["garbage"] == len(junk)


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_a_corrupt_counter_value_is_held_back_and_then_dropped(data):
    layout = ReportLayout(length=8, counter_offset=1, counter_bytes=4, report_id=1)
    mod, top = layout.counter_modulus, layout.max_pulses_per_report
    inc = data.draw(st.lists(st.integers(0, top), min_size=3, max_size=60))
    true = [int(c) for c in 1000 + np.concatenate([[0], np.cumsum(inc)])]
    pos = data.draw(st.integers(1, len(true) - 1))
    bad = data.draw(st.integers(0, mod - 1))
    assume((bad - true[pos - 1]) % mod > top and (true[pos] - bad) % mod > top)
    reports = [report(layout, c) for c in true]
    reports.insert(pos, report(layout, bad))
    dec, out = feed_all(layout, reports)
    assert sum(d.pulses for d in out) == sum(inc)
    assert dec.counts["suspect"] == 1 and dec.counts["garbage"] == 1 and dec.counts["reset"] == 0


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_a_counter_reset_continues_counting_from_zero(data):
    layout = ReportLayout(length=5, counter_offset=1, counter_bytes=2, report_id=3)
    top = layout.max_pulses_per_report
    before = data.draw(st.lists(st.integers(0, top), min_size=1, max_size=30))
    after = data.draw(st.lists(st.integers(0, top), min_size=1, max_size=30))
    first = data.draw(st.integers(0, top))                    # pulses counted between the reset and its first report
    c_before = 20000 + np.concatenate([[0], np.cumsum(before)])
    assume((first - int(c_before[-1])) % layout.counter_modulus > top)
    c_after = first + np.concatenate([[0], np.cumsum(after)])
    dec, out = feed_all(layout, [report(layout, int(c)) for c in np.concatenate([c_before, c_after])])
    assert sum(d.pulses for d in out) == sum(before) + first + sum(after)
    assert dec.counts["reset"] == 1 and dec.counts["garbage"] == 0


def test_rebaseline_after_reconnect_counts_nothing_for_the_unseen_stretch():
    layout = ReportLayout(length=5, counter_offset=1, counter_bytes=4, report_id=1)
    dec = CounterDecoder(layout)
    got = [dec.feed(report(layout, c), 0.0).pulses for c in (10, 13, 15)]
    dec.rebaseline()
    got += [dec.feed(report(layout, c), 1.0).pulses for c in (900, 903)]      # unplugged meanwhile
    assert got == [0, 3, 2, 0, 3] and dec.counts["baseline"] == 2


def test_device_timestamps_give_device_intervals_on_the_host_clock_across_wraps():
    layout = ReportLayout(length=8, counter_offset=1, counter_bytes=4, report_id=1, timestamp_offset=5,
                          timestamp_bytes=2, timestamp_tick_s=0.001)
    rng = np.random.default_rng(1)
    dev_ms = np.concatenate([np.arange(0, 3000, 7), 3000 + 70000 + np.arange(0, 3000, 7)])   # a 70 s stop: > one wrap
    offset_s, latency = 100.0, np.concatenate([[0.0005], rng.uniform(0.0005, 0.004, dev_ms.size - 1)])
    dec = CounterDecoder(layout)
    times = []
    for k, ms in enumerate(dev_ms):
        arrival = ms / 1000 + offset_s + latency[k]
        d = dec.feed(report(layout, k, int(ms)), arrival)
        if d.pulses:
            times.append(d.t_s)
        if k + 1 < dev_ms.size and dev_ms[k + 1] - ms > 1000:       # while the belt stands: repeats
            for extra in np.arange(ms + 500, dev_ms[k + 1], 500):
                dec.feed(report(layout, k, int(ms)), extra / 1000 + offset_s + 0.001)
    expected = dev_ms[1:] / 1000 + offset_s + 0.0005
    np.testing.assert_allclose(times, expected, atol=1e-9)


@pytest.mark.parametrize("kwargs, message", [
    (dict(length=4, counter_offset=2, counter_bytes=4), "inside length"),
    (dict(length=8, counter_offset=0, counter_bytes=4, report_id=1), "counter_offset >= 1"),
    (dict(length=8, counter_offset=1, counter_bytes=1, counter_bits=9), "counter_bits"),
    (dict(length=8, counter_offset=1, counter_bytes=1, max_pulses_per_report=200), "max_pulses_per_report"),
    (dict(length=8, counter_offset=1, counter_bytes=2, counter_endian="middle"), "counter_endian"),
])
def test_impossible_layouts_are_rejected(kwargs, message):
    from gaitfit.errors import InputError

    with pytest.raises(InputError, match=message):
        ReportLayout(**kwargs)
