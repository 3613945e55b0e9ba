"""FTMS captures: raw Bluetooth notifications as CSV, written live and replayed with their timing.

    # gaitfit ftms capture 1                       <- optional header lines `# key = <JSON>`:
    # name = "KICKR RUN"                              name, address, rssi, characteristics, t0s
    # address = "F0:12:34:56:78:9A"
    # t0_monotonic_s = 8812.5                      <- the clock time that time_s = 0 stands for
    time_s,uuid,payload_hex                        <- required column line
    0.000000,00002ad4-0000-1000-8000-00805f9b34fb,2c01b0040a00     <- a read (0x2AD4)
    0.981204,00002acd-0000-1000-8000-00805f9b34fb,0400380403000000 <- a notification
    12.400000,disconnected,                        <- the link dropped here ...
    14.100000,connected,                           <- ... and could be made again from here

time_s is seconds from the start, never decreasing; uuid the characteristic (4 hex digits
or 128-bit), or `disconnected` / `connected`; payload_hex the bytes (may be empty).
`CaptureBus` replays a capture through the BLE transport interface (gaitfit.hardware.ble)
against a clock (real time by default, a VirtualClock in tests): notifications sent while
nobody is connected are lost, a `disconnected` row makes the link raise ConnectionError,
the end raises EOFError. The device offers the characteristics named in the header, or
else every characteristic that appears in the rows.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError, where
from gaitfit.hardware.ble import BleDeviceInfo, full_uuid
from gaitfit.hardware.ftms_decode import FTMS_SERVICE_UUID

MAGIC = "# gaitfit ftms capture 1"
COLUMNS = "time_s,uuid,payload_hex"
EVENTS = ("disconnected", "connected")
EPS_S = 1e-7


@dataclass(frozen=True)
class Capture:
    info: BleDeviceInfo
    rows: tuple[tuple[float, str, bytes], ...]
    characteristics: frozenset[str]
    source: str = ""

    def down_at(self, t_s: float) -> bool:
        """Is the device unreachable at t_s (after a `disconnected` row, before the next `connected`)?"""
        down = False
        for t, u, _ in self.rows:
            if t > t_s:
                break
            if u in EVENTS:
                down = u == "disconnected"
        return down


def _row(source, lineno: int, line: str) -> tuple[float, str, bytes]:
    parts = line.split(",")
    try:
        if len(parts) != 3:
            raise ValueError
        t = float(parts[0])
        if not t >= 0 or t == float("inf"):
            raise ValueError
        u = parts[1].strip().lower()
        u = u if u in EVENTS else full_uuid(u)
        return t, u, bytes.fromhex(parts[2].strip())
    except (ValueError, InputError):
        raise InputError(f"{where(source, lineno)}: expected 'time_s,uuid,payload_hex' (seconds >= 0, a "
                         f"characteristic UUID or {'/'.join(EVENTS)}, hex bytes), found {line[:80]!r}") from None


def _header(source, lines) -> tuple[dict, int]:
    meta, i = {}, 0
    while i < len(lines) and lines[i].startswith("#"):
        key, sep, value = lines[i][1:].partition("=")
        if sep:
            try:
                meta[key.strip()] = json.loads(value.strip())
            except json.JSONDecodeError:
                raise InputError(f"{where(source, i + 1)}: value of {key.strip()!r} is not JSON: {value.strip()[:60]!r}") from None
        i += 1
    if i >= len(lines) or lines[i].strip() != COLUMNS:
        found = repr(lines[i][:60]) if i < len(lines) else "the end of the file"
        raise InputError(f"{where(source, i + 1)}: expected the column line {COLUMNS!r}, found {found}")
    return meta, i + 1


def parse_capture(text: str, source: str = "<capture>") -> Capture:
    lines = text.split("\n")
    meta, first = _header(source, lines)
    rows, last = [], 0.0
    for i in range(first, len(lines)):
        if not lines[i].strip() or lines[i].startswith("#"):
            continue
        row = _row(source, i + 1, lines[i].rstrip("\r"))
        if row[0] < last:
            raise InputError(f"{where(source, i + 1)}: time {row[0]} before the previous row's {last}: times must not decrease")
        last = row[0]
        rows.append(row)
    chars = meta.get("characteristics")
    chars = {full_uuid(u) for u in chars} if isinstance(chars, list) else {u for _, u, _ in rows if u not in EVENTS}
    info = BleDeviceInfo(str(meta.get("address", "00:00:00:00:00:00")), str(meta.get("name", "capture replay")),
                         meta.get("rssi"), (FTMS_SERVICE_UUID,))
    return Capture(info, tuple(rows), frozenset(chars), source)


def load_capture(path) -> Capture:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: capture file not found") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not UTF-8 text (expected a gaitfit FTMS capture CSV)") from None
    return parse_capture(text, str(path))


class CaptureWriter:
    """Append notifications to a capture as they arrive (flushed per row: a crash keeps them)."""

    def __init__(self, path, info: BleDeviceInfo, t0_s: float, characteristics=(), recording_t0_s=None):
        self.path, self.t0, self.last_s = Path(path), float(t0_s), 0.0
        self._f = open(self.path, "w", encoding="utf-8", newline="\n")
        head = [MAGIC, f"# name = {json.dumps(info.name)}", f"# address = {json.dumps(info.address)}",
                f"# rssi = {json.dumps(info.rssi)}", f"# t0_monotonic_s = {self.t0!r}"]
        if recording_t0_s is not None:
            head.append(f"# pulse_log_t0_monotonic_s = {float(recording_t0_s)!r}")
        if characteristics:
            head.append(f"# characteristics = {json.dumps(sorted(characteristics))}")
        self._f.write("\n".join(head + [COLUMNS]) + "\n")
        self._f.flush()

    def row(self, t_s: float, uuid: str, payload: bytes = b"") -> None:
        self.last_s = max(self.last_s, round(t_s - self.t0, 6))
        self._f.write(f"{self.last_s:.6f},{uuid},{bytes(payload).hex()}\n")
        self._f.flush()

    def close(self) -> None:
        self._f.close()


@dataclass
class CaptureBus:
    """Replays a Capture through the BLE bus interface against a clock."""

    capture: Capture
    clock: object = time.perf_counter
    sleep: object = time.sleep
    t0: float | None = None
    cursor: int = field(default=0, init=False)

    def __post_init__(self):
        if self.t0 is None:
            self.t0 = self.clock()

    def now(self) -> float:
        return self.clock() - self.t0

    def scan(self, service_uuid: str, timeout_s: float) -> list[BleDeviceInfo]:
        if self.capture.down_at(self.now()):
            self.sleep(timeout_s)
            return []
        return [self.capture.info] if full_uuid(service_uuid) in self.capture.info.service_uuids else []

    def connect(self, info: BleDeviceInfo, timeout_s: float) -> "CaptureLink":
        tau = self.now()
        if info.address != self.capture.info.address or self.capture.down_at(tau):
            raise ConnectionError(f"{info.label()}: not reachable now (capture replay)")
        rows = self.capture.rows
        while self.cursor < len(rows) and rows[self.cursor][0] < tau:
            self.cursor += 1                      # sent while nobody listened: lost
        return CaptureLink(self)


class CaptureLink:
    def __init__(self, bus: CaptureBus):
        self.bus, self.dead, self.subscribed = bus, False, set()

    def characteristics(self) -> set[str]:
        return set(self.bus.capture.characteristics)

    def read(self, uuid: str) -> bytes:
        u = full_uuid(uuid)
        values = [p for _, r, p in self.bus.capture.rows if r == u]
        if u not in self.bus.capture.characteristics or not values:
            raise ConnectionError(f"characteristic {u} not readable (capture replay)")
        return values[0]

    def subscribe(self, uuid: str) -> None:
        self.subscribed.add(full_uuid(uuid))

    def next_notification(self, timeout_s: float):
        bus, rows = self.bus, self.bus.capture.rows
        deadline = bus.now() + timeout_s
        while True:
            if self.dead:
                raise ConnectionError("the Bluetooth connection dropped (capture replay)")
            if bus.cursor >= len(rows):
                raise EOFError("capture replay finished")
            t, u, payload = rows[bus.cursor]
            now = bus.now()
            if t <= now + EPS_S:
                bus.cursor += 1
                if u == "disconnected":
                    self.dead = True
                    continue
                if u in self.subscribed:
                    return bus.clock(), u, payload
                continue                              # reads and events without a listener
            if t > deadline:
                bus.sleep(max(0.0, deadline - now))
                return None
            bus.sleep(max(EPS_S, t - now))

    def disconnect(self) -> None:
        self.dead = True


NOTIFICATION_COLUMNS = "t_s,speed_mps,distance_m,last_seq"


def notifications_path(pulse_log) -> Path:
    """The sidecar beside a pulse log from an FTMS treadmill: run.csv -> run.notifications.csv."""
    p = Path(pulse_log)
    return p.with_name(p.stem + ".notifications.csv")


class NotificationLogWriter:
    """The notification times beside the pulses: one row per whole Treadmill Data record, on the
    pulse log's clock (t_s), with the speed, the odometer (empty when not sent) and the seq of
    the last pulse placed up to it. Appended and flushed per row."""

    def __init__(self, path, t0_s: float):
        self.path, self.t0 = Path(path), float(t0_s)
        self._f = open(self.path, "w", encoding="utf-8", newline="\n")
        self._f.write(NOTIFICATION_COLUMNS + "\n")
        self._f.flush()

    def row(self, t_s: float, speed_mps: float, distance_m, last_seq: int) -> None:
        d = "" if distance_m is None else f"{distance_m:g}"
        self._f.write(f"{t_s - self.t0:.6f},{speed_mps:.6f},{d},{int(last_seq)}\n")
        self._f.flush()

    def close(self) -> None:
        self._f.close()


def load_notification_log(path):
    """(t_s, speed_mps, distance_m with NaN where not sent, last_seq) arrays of a sidecar."""
    path = Path(path)
    lines = path.read_text(encoding="utf-8").splitlines()
    if not lines or lines[0].strip() != NOTIFICATION_COLUMNS:
        raise InputError(f"{where(path, 1)}: expected {NOTIFICATION_COLUMNS!r}, found {lines[0][:60] if lines else 'nothing'!r}")
    rows = []
    for i, line in enumerate(lines[1:], start=2):
        parts = line.split(",")
        try:
            rows.append((float(parts[0]), float(parts[1]), float(parts[2]) if parts[2] else float("nan"), int(parts[3])))
        except (ValueError, IndexError):
            raise InputError(f"{where(path, i)}: expected a row {NOTIFICATION_COLUMNS!r}, found {line[:60]!r}") from None
    cols = list(zip(*rows)) if rows else [(), (), (), ()]
    return tuple(np.array(c, dtype=dt) for c, dt in zip(cols, (float, float, float, np.int64)))
