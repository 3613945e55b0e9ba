"""The test's own encoder of FTMS Treadmill Data (0x2ACD), written from the FTMS v1.0 field table
(org.bluetooth.characteristic.treadmill_data), not from gaitfit's code; and capture files.

Table rows: (flag bit, [(field, struct format, resolution)]); bit 0 is "More Data": the
Instantaneous Speed is present when it is CLEAR. "u24" is a 3-byte little-endian unsigned.
"""
from __future__ import annotations

import math
import struct

SPEC = (
    (0, (("instantaneous_speed_kmh", "<H", 0.01),)),
    (1, (("average_speed_kmh", "<H", 0.01),)),
    (2, (("total_distance_m", "u24", 1.0),)),
    (3, (("inclination_pct", "<h", 0.1), ("ramp_angle_deg", "<h", 0.1))),
    (4, (("positive_elevation_gain_m", "<H", 0.1), ("negative_elevation_gain_m", "<H", 0.1))),
    (5, (("instantaneous_pace_km_per_min", "<B", 0.1),)),
    (6, (("average_pace_km_per_min", "<B", 0.1),)),
    (7, (("total_energy_kcal", "<H", 1.0), ("energy_per_hour_kcal", "<H", 1.0), ("energy_per_minute_kcal", "<B", 1.0))),
    (8, (("heart_rate_bpm", "<B", 1.0),)),
    (9, (("metabolic_equivalent", "<B", 0.1),)),
    (10, (("elapsed_time_s", "<H", 1.0),)),
    (11, (("remaining_time_s", "<H", 1.0),)),
    (12, (("force_on_belt_n", "<h", 1.0), ("power_output_w", "<h", 1.0))),
)
RANGES = {"<H": (0, 0xFFFF), "<h": (-0x8000, 0x7FFF), "<B": (0, 0xFF), "u24": (0, 0xFFFFFF)}
TREADMILL_DATA = "00002acd-0000-1000-8000-00805f9b34fb"
SPEED_RANGE = "00002ad4-0000-1000-8000-00805f9b34fb"


def fields_for(flags: int):
    """(field, format, resolution) present for these flags, in wire order."""
    out = []
    for bit, group in SPEC:
        on = not (flags & 1) if bit == 0 else bool(flags >> bit & 1)
        if on:
            out += list(group)
    return out


def _pack(fmt: str, raw: int) -> bytes:
    return raw.to_bytes(3, "little") if fmt == "u24" else struct.pack(fmt, raw)


def encode(flags: int, raw: dict) -> bytes:
    """Flags then the raw integer of every field the flags announce."""
    return struct.pack("<H", flags) + b"".join(_pack(fmt, raw[name]) for name, fmt, _ in fields_for(flags))


def speed_distance_packet(speed_kmh: float, distance_m: float | None = None) -> bytes:
    """What a treadmill sends each second: speed (0.01 km/h) and, when it has one, its odometer (m)."""
    flags = 0x0004 if distance_m is not None else 0x0000
    raw = {"instantaneous_speed_kmh": int(round(speed_kmh * 100))}
    if distance_m is not None:
        raw["total_distance_m"] = int(math.floor(distance_m))
    return encode(flags, raw)


def capture_text(rows, *, name="TEST TREADMILL", address="AA:BB:CC:DD:EE:01", characteristics=None,
                 speed_range=(100, 2000, 10)) -> str:
    """A capture CSV: rows are (time_s, uuid, payload bytes) or (time_s, 'disconnected'/'connected')."""
    head = [f'# name = "{name}"', f'# address = "{address}"', "# rssi = -58"]
    if characteristics is not None:
        head.append("# characteristics = [" + ", ".join(f'"{c}"' for c in characteristics) + "]")
    body = ["time_s,uuid,payload_hex"]
    if speed_range is not None:
        body.append(f"0.000000,{SPEED_RANGE},{struct.pack('<HHH', *speed_range).hex()}")
    for r in rows:
        body.append(f"{r[0]:.6f},{r[1]},{r[2].hex() if len(r) > 2 else ''}")
    return "\n".join(head + body) + "\n"


def schedule(steps):
    """A piecewise-constant belt: steps [(t_from_s, km/h), ...] from t = 0 -> (speed_kmh(t), distance_m(t)),
    the distance the exact integral (the truth the tests compare with)."""
    def speed_kmh(t):
        return [v for t0, v in steps if t0 <= t][-1]

    def distance_m(t):
        edges = [t0 for t0, _ in steps[1:]] + [math.inf]
        return sum(v / 3.6 * max(0.0, min(t, t1) - t0) for (t0, v), t1 in zip(steps, edges))
    return speed_kmh, distance_m


def schedule_rows(t_s, steps, *, distance=True, speed_scale=1.0):
    """Notifications at times t_s: the speed at that time (times speed_scale: a miscalibrated
    display) and, with distance, the odometer (the floor of the true distance)."""
    speed_kmh, distance_m = schedule(steps)
    return [(float(t), TREADMILL_DATA, speed_distance_packet(speed_kmh(t) * speed_scale,
                                                             distance_m(t) if distance else None)) for t in t_s]
