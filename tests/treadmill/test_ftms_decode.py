"""FTMS Treadmill Data decoder against the test's own encoder (hypothesis over every flag
combination), split packets, malformed packets named, the speed range characteristic."""
from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitfit.errors import InputError
from gaitfit.hardware.ftms_decode import (
    TreadmillDataAssembler,
    decode_speed_range,
    decode_treadmill_data,
)

from ._ftms_spec import RANGES, SPEC, encode, fields_for

NOT_AVAILABLE = {"total_energy_kcal": 0xFFFF, "energy_per_hour_kcal": 0xFFFF, "energy_per_minute_kcal": 0xFF}
ALL_FIELDS = [f for _, group in SPEC for f in group]


@st.composite
def packets(draw, flags=st.integers(0, 2 ** 13 - 1)):
    f = draw(flags)
    raw = {name: draw(st.integers(*RANGES[fmt])) for name, fmt, _ in ALL_FIELDS}
    return f, raw


def expected(flags: int, raw: dict) -> dict:
    out = {}
    for name, _fmt, res in fields_for(flags):
        out[name] = None if NOT_AVAILABLE.get(name) == raw[name] else raw[name] * res
    return out


@settings(max_examples=400, deadline=None)
@given(packets())
def test_every_flag_combination_decodes_to_the_values_written(packet):
    flags, raw = packet
    rec = decode_treadmill_data(encode(flags, raw))
    want = expected(flags, raw)
    assert rec.flags == flags
    for name, _fmt, _res in ALL_FIELDS:
        got = getattr(rec, name)
        if name in want and want[name] is not None:
            assert got == pytest.approx(want[name], rel=1e-12, abs=1e-12), name
        else:
            assert got is None, name
    assert (rec.speed_mps is None) == bool(flags & 1)


def test_a_hand_written_packet():
    # flags 0x0404: speed present (bit 0 clear), total distance (bit 2), elapsed time (bit 10)
    payload = bytes.fromhex("0404" "3804" "e80300" "7800")       # 10.80 km/h, 1000 m, 120 s
    rec = decode_treadmill_data(payload)
    assert rec.instantaneous_speed_kmh == pytest.approx(10.80) and rec.speed_mps == pytest.approx(3.0)
    assert rec.total_distance_m == 1000 and rec.elapsed_time_s == 120 and rec.average_speed_kmh is None
    rec = decode_treadmill_data(bytes.fromhex("0910" "9cff" "0000" "38ff" "fa00"))   # More Data, incline, force/power
    assert rec.instantaneous_speed_kmh is None and rec.inclination_pct == pytest.approx(-10.0)
    assert rec.force_on_belt_n == -200 and rec.power_output_w == 250


@settings(max_examples=200, deadline=None)
@given(packets(), st.data())
def test_a_record_split_across_notifications_is_reassembled(packet, data):
    flags, raw = packet
    flags &= ~1                                                    # the whole record carries the speed
    optional = [b for b in range(1, 13) if flags >> b & 1]
    first = data.draw(st.lists(st.sampled_from(optional), unique=True) if optional else st.just([]))
    part1 = 1 | sum(1 << b for b in first)                         # "More Data": no speed, more to come
    part2 = flags & ~sum(1 << b for b in first)
    asm = TreadmillDataAssembler()
    assert asm.feed(encode(part1, raw)) is None
    rec = asm.feed(encode(part2, raw))
    whole = decode_treadmill_data(encode(flags, raw))
    assert rec == whole and asm.counts == {"records": 1, "parts": 1, "overlaps": 0}


@settings(max_examples=200, deadline=None)
@given(packets(), st.integers(13, 15))
def test_reserved_flags_are_refused_by_name(packet, bit):
    flags, raw = packet
    with pytest.raises(InputError, match=rf"reserved bit\(s\) \[.*{bit}.*\]"):
        decode_treadmill_data((flags | 1 << bit).to_bytes(2, "little") + encode(flags, raw)[2:])


@settings(max_examples=200, deadline=None)
@given(packets(), st.data())
def test_truncated_and_padded_packets_are_named(packet, data):
    flags, raw = packet
    payload = encode(flags, raw)
    if len(payload) > 2:
        cut = data.draw(st.integers(2, len(payload) - 1))
        with pytest.raises(InputError, match=r"Treadmill Data \(0x2ACD\): flags 0x[0-9a-f]{4} announce \w+ \((u8|u16|u24|s16)\)"):
            decode_treadmill_data(payload[:cut])
    with pytest.raises(InputError, match=r"1 byte\(s\) left over"):
        decode_treadmill_data(payload + b"\x00")


def test_short_packets_are_named():
    for payload in (b"", b"\x00"):
        with pytest.raises(InputError, match=r"expected at least 2 \(the flags\)"):
            decode_treadmill_data(payload)


def test_speed_range():
    r = decode_speed_range(bytes.fromhex("6400" "d007" "0a00"))
    assert (r.min_kmh, r.max_kmh, r.increment_kmh) == (1.0, 20.0, 0.1)
    with pytest.raises(InputError, match="expected 6 bytes"):
        decode_speed_range(b"\x01\x02")
    with pytest.raises(InputError, match="above maximum"):
        decode_speed_range(bytes.fromhex("d007" "6400" "0a00"))
