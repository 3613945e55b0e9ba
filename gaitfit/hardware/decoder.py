"""Turn HID input reports carrying a pulse counter into pulse counts (pure, no I/O).

Per report: increment d = (counter - previous) mod 2**counter_bits.
- d == 0: a repeated report, no pulse.
- 0 < d <= max_pulses_per_report: d pulses (a wrap-around is just a small d).
- larger: suspect. The report is held back: if the next report continues from the old
  count, the suspect was garbage (dropped); if it continues from the suspect, the
  counter was reset (the device restarted): counting goes on from there, and when the
  suspect value itself is small it is taken as pulses counted since the reset to 0.
- too short or a wrong report id: garbage, dropped.
After a reconnect, `rebaseline()` makes the next good report the new starting count.
With a device timestamp the pulse time is the device time, unwrapped with the help of
the arrival times of the reports where it changed (so it may be the device time of the
last pulse, unchanged while the belt stands) and mapped onto the host clock by the smallest arrival - device
offset seen so far (arrival = device time + a latency that is never negative).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from gaitfit.hardware.config import ReportLayout


@dataclass(frozen=True)
class Decoded:
    """kind: baseline | pulses | repeat | reset | suspect | garbage; pulses counted; time (s)."""

    kind: str
    pulses: int
    t_s: float
    wrapped: bool = False


@dataclass
class CounterDecoder:
    layout: ReportLayout
    counts: dict = field(default_factory=lambda: dict.fromkeys(
        ("baseline", "pulses", "repeat", "reset", "suspect", "garbage", "wrap"), 0))

    def __post_init__(self):
        self._last = self._pending = None
        self._ts_raw = self._ts_arrival = None
        self._ts_ticks = 0
        self._offset_s = None
        self._last_t = float("-inf")

    def rebaseline(self) -> None:
        """The next good report starts counting afresh (after a reconnect)."""
        self._last = self._pending = None
        self._ts_raw = self._ts_arrival = self._offset_s = None
        self._ts_ticks = 0

    def _field(self, report: bytes, offset: int, width: int, endian: str) -> int:
        return int.from_bytes(report[offset:offset + width], endian)

    def _valid(self, report: bytes) -> bool:
        lay = self.layout
        if len(report) < lay.counter_offset + lay.counter_bytes:
            return False
        if lay.timestamp_offset is not None and len(report) < lay.timestamp_offset + lay.timestamp_bytes:
            return False
        return lay.report_id < 0 or report[0] == lay.report_id

    def feed(self, report: bytes, t_arrival_s: float) -> Decoded:
        report = bytes(report)
        if not self._valid(report):
            return self._out("garbage", 0, t_arrival_s)
        lay = self.layout
        mod = lay.counter_modulus
        c = self._field(report, lay.counter_offset, lay.counter_bytes, lay.counter_endian) % mod
        if self._last is None:
            self._last, self._pending = c, None
            self._device_time(report, t_arrival_s)
            return self._out("baseline", 0, t_arrival_s)
        d = (c - self._last) % mod
        if d <= lay.max_pulses_per_report:
            if self._pending is not None:
                self.counts["garbage"] += 1
            self._pending = None
            return self._count("pulses" if d else "repeat", d, c, report, t_arrival_s)
        if self._pending is not None and (c - self._pending) % mod <= lay.max_pulses_per_report:
            since_reset = self._pending if self._pending <= lay.max_pulses_per_report else 0
            d = (c - self._pending) % mod + since_reset
            self._pending = None
            return self._count("reset", d, c, report, t_arrival_s)
        if self._pending is not None:
            self.counts["garbage"] += 1
        self._pending = c
        return self._out("suspect", 0, t_arrival_s)

    def _count(self, kind: str, d: int, c: int, report: bytes, t_arrival_s: float) -> Decoded:
        wrapped = kind == "pulses" and c < self._last
        self._last = c
        t = self._device_time(report, t_arrival_s)
        if d:
            t = max(t, self._last_t)
            self._last_t = t
        if wrapped:
            self.counts["wrap"] += 1
        return self._out(kind, d, t, wrapped)

    def _device_time(self, report: bytes, t_arrival_s: float) -> float:
        lay = self.layout
        if lay.timestamp_offset is None:
            return t_arrival_s
        raw = self._field(report, lay.timestamp_offset, lay.timestamp_bytes, lay.timestamp_endian)
        period = 2 ** (8 * lay.timestamp_bytes)
        if self._ts_raw is None:
            self._ts_ticks = raw
        elif raw == self._ts_raw:
            return self._ts_ticks * lay.timestamp_tick_s + self._offset_s
        else:
            d_raw = (raw - self._ts_raw) % period
            host_ticks = (t_arrival_s - self._ts_arrival) / lay.timestamp_tick_s
            wraps = max(0, round((host_ticks - d_raw) / period))
            self._ts_ticks += d_raw + wraps * period
        self._ts_raw, self._ts_arrival = raw, t_arrival_s
        t_dev = self._ts_ticks * lay.timestamp_tick_s
        offset = t_arrival_s - t_dev
        self._offset_s = offset if self._offset_s is None else min(self._offset_s, offset)
        return t_dev + self._offset_s

    def _out(self, kind: str, pulses: int, t_s: float, wrapped: bool = False) -> Decoded:
        self.counts[kind] += 1
        return Decoded(kind, pulses, float(t_s), wrapped)
