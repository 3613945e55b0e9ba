"""Bluetooth FTMS Treadmill Data (0x2ACD) and Supported Speed Range (0x2AD4), decoded (pure, no I/O).

Written from the Bluetooth SIG Fitness Machine Service v1.0 (2017) and its characteristic
definition org.bluetooth.characteristic.treadmill_data. All fields little-endian; the
flags (uint16) say which follow, in this order:

    bit  field(s)                                   format            unit
    0    Instantaneous Speed  (present when bit 0 = 0: "More Data" inverts it)
                                                     uint16            0.01 km/h
    1    Average Speed                               uint16            0.01 km/h
    2    Total Distance                              uint24            1 m
    3    Inclination, Ramp Angle Setting             sint16, sint16    0.1 %, 0.1 deg
    4    Positive, Negative Elevation Gain           uint16, uint16    0.1 m
    5    Instantaneous Pace                          uint8             0.1 km/min
    6    Average Pace                                uint8             0.1 km/min
    7    Total Energy, Energy/Hour, Energy/Minute    uint16, uint16, uint8   kcal
    8    Heart Rate                                  uint8             1 /min
    9    Metabolic Equivalent                        uint8             0.1
    10   Elapsed Time                                uint16            1 s
    11   Remaining Time                              uint16            1 s
    12   Force on Belt, Power Output                 sint16, sint16    1 N, 1 W
    13-15  reserved for future use: refused by name

Pace: v1.0 gives the pace fields as uint8 in km/min with a resolution of 0.1 (a speed
unit under a pace name); the later GATT Specification Supplement redefines them. We
follow v1.0. A device using another width shifts every later field, which the length
check below catches (named, never silently misread). Energy fields at their
"not available" value (0xFFFF, 0xFFFF, 0xFF) decode to None.

Split packets: a server that cannot fit every field in one notification sends parts
with "More Data" = 1 (no speed) and ends with a part with "More Data" = 0 that carries
the speed; `TreadmillDataAssembler` merges the parts into one record.
"""
from __future__ import annotations

from dataclasses import dataclass, fields, replace

from gaitfit.errors import InputError

TREADMILL_DATA_UUID = "00002acd-0000-1000-8000-00805f9b34fb"
SPEED_RANGE_UUID = "00002ad4-0000-1000-8000-00805f9b34fb"
FTMS_SERVICE_UUID = "00001826-0000-1000-8000-00805f9b34fb"
KMH_TO_MPS = 1.0 / 3.6
MORE_DATA = 0x0001
RESERVED_BITS = (13, 14, 15)
_WIDTH = {"u8": 1, "u16": 2, "u24": 3, "s16": 2}
_NOT_AVAILABLE = {"total_energy_kcal": 0xFFFF, "energy_per_hour_kcal": 0xFFFF, "energy_per_minute_kcal": 0xFF}

SPEED_FIELD = ("instantaneous_speed_kmh", "u16", 0.01)
# (flag bit, name in messages, ((field, format, scale), ...)) in the order they follow the flags
FLAG_FIELDS = (
    (1, "Average Speed", (("average_speed_kmh", "u16", 0.01),)),
    (2, "Total Distance", (("total_distance_m", "u24", 1),)),
    (3, "Inclination and Ramp Angle", (("inclination_pct", "s16", 0.1), ("ramp_angle_deg", "s16", 0.1))),
    (4, "Elevation Gain", (("positive_elevation_gain_m", "u16", 0.1), ("negative_elevation_gain_m", "u16", 0.1))),
    (5, "Instantaneous Pace", (("instantaneous_pace_km_per_min", "u8", 0.1),)),
    (6, "Average Pace", (("average_pace_km_per_min", "u8", 0.1),)),
    (7, "Expended Energy", (("total_energy_kcal", "u16", 1), ("energy_per_hour_kcal", "u16", 1),
                            ("energy_per_minute_kcal", "u8", 1))),
    (8, "Heart Rate", (("heart_rate_bpm", "u8", 1),)),
    (9, "Metabolic Equivalent", (("metabolic_equivalent", "u8", 0.1),)),
    (10, "Elapsed Time", (("elapsed_time_s", "u16", 1),)),
    (11, "Remaining Time", (("remaining_time_s", "u16", 1),)),
    (12, "Force on Belt and Power Output", (("force_on_belt_n", "s16", 1), ("power_output_w", "s16", 1))),
)


@dataclass(frozen=True)
class TreadmillData:
    """One Treadmill Data record (or one part of a split one): None = not sent."""

    flags: int
    instantaneous_speed_kmh: float | None = None
    average_speed_kmh: float | None = None
    total_distance_m: float | None = None
    inclination_pct: float | None = None
    ramp_angle_deg: float | None = None
    positive_elevation_gain_m: float | None = None
    negative_elevation_gain_m: float | None = None
    instantaneous_pace_km_per_min: float | None = None
    average_pace_km_per_min: float | None = None
    total_energy_kcal: float | None = None
    energy_per_hour_kcal: float | None = None
    energy_per_minute_kcal: float | None = None
    heart_rate_bpm: float | None = None
    metabolic_equivalent: float | None = None
    elapsed_time_s: float | None = None
    remaining_time_s: float | None = None
    force_on_belt_n: float | None = None
    power_output_w: float | None = None

    @property
    def more_data(self) -> bool:
        return bool(self.flags & MORE_DATA)

    @property
    def speed_mps(self) -> float | None:
        v = self.instantaneous_speed_kmh
        return None if v is None else v * KMH_TO_MPS

    def present(self) -> dict:
        """The fields sent (flags excluded)."""
        return {f.name: getattr(self, f.name) for f in fields(self)[1:] if getattr(self, f.name) is not None}


def _bad(what: str) -> InputError:
    return InputError(f"Treadmill Data (0x2ACD): {what}")


def _read(payload: bytes, at: int, fmt: str, field: str, flags: int) -> int:
    width = _WIDTH[fmt]
    if at + width > len(payload):
        raise _bad(f"flags 0x{flags:04x} announce {field} ({fmt}) at byte {at}, but the packet has "
                   f"{len(payload)} byte(s) ({at + width} needed): {payload.hex()}")
    return int.from_bytes(payload[at:at + width], "little", signed=fmt.startswith("s"))


def _layout(flags: int):
    """(field, format, scale, group name) in wire order for these flags."""
    out = [(*SPEED_FIELD, "Instantaneous Speed")] if not flags & MORE_DATA else []
    for bit, name, group in FLAG_FIELDS:
        if flags >> bit & 1:
            out += [(*f, name) for f in group]
    return out


def decode_treadmill_data(payload: bytes) -> TreadmillData:
    """One notification of 0x2ACD -> TreadmillData; InputError naming what is wrong."""
    payload = bytes(payload)
    if len(payload) < 2:
        raise _bad(f"{len(payload)} byte(s), expected at least 2 (the flags): {payload.hex() or 'empty'}")
    flags = int.from_bytes(payload[:2], "little")
    reserved = [b for b in RESERVED_BITS if flags >> b & 1]
    if reserved:
        raise _bad(f"flags 0x{flags:04x} set reserved bit(s) {reserved} (FTMS v1.0 defines bits 0-12 only; "
                   f"some vendors put Steps in bit 13): refused rather than misread")
    values, at = {}, 2
    for field, fmt, scale, _name in _layout(flags):
        raw = _read(payload, at, fmt, field, flags)
        at += _WIDTH[fmt]
        values[field] = None if _NOT_AVAILABLE.get(field) == raw else raw * scale
    if at != len(payload):
        raise _bad(f"{len(payload) - at} byte(s) left over after the fields flags 0x{flags:04x} announce "
                   f"({at} bytes expected, {len(payload)} arrived): {payload.hex()}")
    return TreadmillData(flags=flags, **values)


@dataclass(frozen=True)
class SpeedRange:
    """Supported Speed Range (0x2AD4): three uint16 in 0.01 km/h."""

    min_kmh: float
    max_kmh: float
    increment_kmh: float

    def identity(self) -> dict:
        return {"min_kmh": self.min_kmh, "max_kmh": self.max_kmh, "increment_kmh": self.increment_kmh}


def decode_speed_range(payload: bytes) -> SpeedRange:
    payload = bytes(payload)
    if len(payload) != 6:
        raise InputError(f"Supported Speed Range (0x2AD4): expected 6 bytes (3 x uint16), found "
                         f"{len(payload)}: {payload.hex() or 'empty'}")
    lo, hi, inc = (int.from_bytes(payload[i:i + 2], "little") * 0.01 for i in (0, 2, 4))
    if not lo <= hi:
        raise InputError(f"Supported Speed Range (0x2AD4): minimum {lo:.2f} km/h above maximum {hi:.2f} km/h")
    return SpeedRange(round(lo, 2), round(hi, 2), round(inc, 2))


class TreadmillDataAssembler:
    """Merges the parts of split Treadmill Data notifications into whole records.

    feed(payload) -> a whole record once a part with "More Data" = 0 arrives (the parts
    before it merged in, the later part winning a field sent twice), else None.
    counts: records, parts (held "More Data" parts), overlaps (a field sent twice).
    """

    def __init__(self):
        self._pending: TreadmillData | None = None
        self.counts = {"records": 0, "parts": 0, "overlaps": 0}

    def reset(self) -> None:
        """Drop a half-received record (after a disconnect)."""
        self._pending = None

    def feed(self, payload: bytes) -> TreadmillData | None:
        part = decode_treadmill_data(payload)
        if self._pending is not None:
            self.counts["overlaps"] += len(set(part.present()) & set(self._pending.present()))
            part = replace(self._pending, **part.present(),
                           flags=(self._pending.flags | part.flags) & ~MORE_DATA | part.flags & MORE_DATA)
        if part.more_data:
            self._pending = part
            self.counts["parts"] += 1
            return None
        self._pending = None
        self.counts["records"] += 1
        return part
