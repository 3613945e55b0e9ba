"""A fake HID bus that replays recorded reports with their timing: no hardware needed.

Reports file (`gaitfit record --replay-reports FILE`), text, one event a line:

    # gaitfit reports 1
    # vendor_id = 5824
    # product_id = 1503
    # serial_number = "FAKE-0001"
    0.010000 01 05 00 00 00 00 00 00      <- time (s from the start) and report bytes in hex
    1.500000 unplug 2.0                   <- the device disappears for 2.0 s
    1.700000 timeout                      <- optional comment-like marker: nothing is sent

Reports scheduled while the device is unplugged (or not opened) are lost, as on a real
bus; reads on a handle opened before an unplug raise OSError; the end of the script
raises EOFError. Timeouts are simply stretches without reports; garbage reports are
lines with odd bytes.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from gaitfit.errors import InputError, where
from gaitfit.hardware.transport import DeviceInfo

MAGIC = "# gaitfit reports 1"
EPS_S = 1e-7
INFO_KEYS = ("vendor_id", "product_id", "serial_number", "manufacturer", "product", "interface_number",
             "usage_page", "usage")


@dataclass(frozen=True)
class ReportScript:
    info: DeviceInfo
    reports: tuple[tuple[float, bytes], ...] = ()
    unplugs: tuple[tuple[float, float], ...] = ()   # (start_s, duration_s)
    source: str = ""

    def unplugged_at(self, t: float) -> bool:
        return any(u <= t < u + d for u, d in self.unplugs)


def _parse_event(path, lineno: int, line: str):
    parts = line.split()
    try:
        t = float(parts[0])
        if not t >= 0:
            raise ValueError
        if parts[1:2] == ["unplug"] and len(parts) == 3:
            dur = float(parts[2])
            if not dur > 0:
                raise ValueError
            return "unplug", t, dur
        if parts[1:] == ["timeout"]:
            return "timeout", t, None
        if len(parts) < 2 or any(len(p) != 2 for p in parts[1:]):
            raise ValueError
        return "report", t, bytes(int(p, 16) for p in parts[1:])
    except (ValueError, IndexError):
        raise InputError(f"{where(path, lineno)}: expected 'T_S HH HH ...', 'T_S unplug DURATION_S' or "
                         f"'T_S timeout' (times >= 0, increasing), found {line[:60]!r}") from None


def parse_report_script(text: str, source: str = "<reports>") -> ReportScript:
    import json

    lines = text.split("\n")
    if lines[0].strip() != MAGIC:
        raise InputError(f"{where(source, 1)}: expected {MAGIC!r}, found {lines[0][:60]!r}")
    info, reports, unplugs, last_t = {}, [], [], 0.0
    for i, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        if line.startswith("#"):
            key, sep, value = line[1:].partition("=")
            if sep and key.strip() in INFO_KEYS:
                try:
                    info[key.strip()] = json.loads(value.strip())
                except json.JSONDecodeError:
                    raise InputError(f"{where(source, i)}: value of {key.strip()!r} is not JSON: {value.strip()!r}") from None
            continue
        kind, t, value = _parse_event(source, i, line)
        if t < last_t:
            raise InputError(f"{where(source, i)}: time {t} before the previous event's {last_t}: times must not decrease")
        last_t = t
        if kind == "report":
            reports.append((t, value))
        elif kind == "unplug":
            unplugs.append((t, value))
    try:
        device = DeviceInfo(**info)
    except TypeError as exc:
        raise InputError(f"{source}: device header incomplete ({exc}); need at least vendor_id and product_id") from None
    return ReportScript(device, tuple(reports), tuple(unplugs), source)


def load_report_script(path) -> ReportScript:
    path = Path(path)
    return parse_report_script(path.read_text(encoding="utf-8"), str(path))


def format_report_script(script: ReportScript) -> str:
    import json

    head = [MAGIC] + [f"# {k} = {json.dumps(getattr(script.info, k))}" for k in INFO_KEYS]
    events = [(t, 0, f"{t:.6f} " + " ".join(f"{b:02x}" for b in r)) for t, r in script.reports]
    events += [(t, 1, f"{t:.6f} unplug {d!r}") for t, d in script.unplugs]
    return "\n".join(head + [e[2] for e in sorted(events)]) + "\n"


class ReportScriptWriter:
    """Append raw reports to a reports file as they arrive (`gaitfit record --save-reports`).
    Times are seconds since t0_s, kept non-decreasing."""

    def __init__(self, path, info: DeviceInfo, t0_s: float):
        self.path, self.t0, self.last_s = Path(path), float(t0_s), 0.0
        self._f = open(self.path, "w", encoding="utf-8", newline="\n")
        self._f.write(format_report_script(ReportScript(info)))
        self._f.flush()

    def _time(self, t_s: float) -> float:
        self.last_s = max(self.last_s, round(t_s - self.t0, 6))
        return self.last_s

    def report(self, t_s: float, data: bytes) -> None:
        self._f.write(f"{self._time(t_s):.6f} " + " ".join(f"{b:02x}" for b in data) + "\n")
        self._f.flush()

    def unplug(self, t_start_s: float, t_end_s: float) -> None:
        """The reader sends a gap before the first report after it, so times stay in order."""
        start = self._time(t_start_s) + 1e-6                      # after the last report before the gap
        dur = round(t_end_s - self.t0, 6) - start - 1e-6          # before the first report after it
        if dur > 0:
            self._f.write(f"{start:.6f} unplug {dur:.6f}\n")
            self._f.flush()

    def close(self) -> None:
        self._f.close()


def counter_script(pulse_t_s, *, layout, info: DeviceInfo, report_interval_s: float = 0.01,
                   counter_start: int = 0, unplugs=(), garbage_at_s=(), duration_s: float | None = None) -> ReportScript:
    """Reports a counter device would send for true pulse times: every report_interval_s
    the count of pulses so far (wrapping), plus garbage reports (wrong report id) at the
    given times. The independent route from known pulses to reports, for tests and demos."""
    import numpy as np

    pulses = np.sort(np.asarray(pulse_t_s, dtype=float))
    end = float(duration_s if duration_s is not None else (pulses[-1] if pulses.size else 0.0) + report_interval_s)
    t_rep = np.arange(1, int(np.floor(end / report_interval_s)) + 1) * report_interval_s
    counts = counter_start + np.searchsorted(pulses, t_rep, side="right")
    reports = []
    for t, c in zip(t_rep.tolist(), counts.tolist()):
        buf = bytearray(layout.length)
        if layout.report_id >= 0:
            buf[0] = layout.report_id
        value = (int(c) % layout.counter_modulus).to_bytes(layout.counter_bytes, layout.counter_endian)
        buf[layout.counter_offset:layout.counter_offset + layout.counter_bytes] = value
        reports.append((round(t, 6), bytes(buf)))
    bad_id = (layout.report_id + 1) % 256 if layout.report_id >= 0 else None
    for t in garbage_at_s:
        reports.append((round(float(t), 6), bytes([bad_id]) + b"\xff" * (layout.length - 1) if bad_id is not None else b"\x00"))
    reports.sort(key=lambda r: r[0])
    return ReportScript(info, tuple(reports), tuple(unplugs))


class VirtualClock:
    """A clock whose sleep() advances time at once: deterministic, instant replays in tests."""

    def __init__(self, t0: float = 0.0):
        self.t = float(t0)

    def __call__(self) -> float:
        return self.t

    def sleep(self, dt: float) -> None:
        self.t += max(0.0, float(dt))


@dataclass
class FakeBus:
    """Replays a ReportScript against a clock (real by default; VirtualClock in tests)."""

    script: ReportScript
    clock: object = time.perf_counter
    sleep: object = time.sleep
    t0: float | None = None
    _cursor: int = field(default=0, init=False)

    def __post_init__(self):
        if self.t0 is None:
            self.t0 = self.clock()

    def now(self) -> float:
        return self.clock() - self.t0

    def enumerate(self) -> list[DeviceInfo]:
        return [] if self.script.unplugged_at(self.now()) else [self.script.info]

    def open(self, info: DeviceInfo) -> "FakeTransport":
        tau = self.now()
        if info != self.script.info or self.script.unplugged_at(tau):
            raise OSError("open failed (fake bus: no such device now)")
        reps = self.script.reports
        while self._cursor < len(reps) and reps[self._cursor][0] < tau:
            self._cursor += 1                       # sent while nobody listened: lost
        return FakeTransport(self, tau)


class FakeTransport:
    def __init__(self, bus: FakeBus, opened_s: float):
        self.bus, self.opened_s, self.dead = bus, opened_s, False
        later = [u for u, _ in bus.script.unplugs if u >= opened_s]
        self.unplug_s = min(later) if later else float("inf")

    def read(self, max_len: int, timeout_ms: int) -> bytes:
        """Events in time order: reports sent before the unplug are still read, then OSError."""
        bus, reps = self.bus, self.bus.script.reports
        deadline = bus.now() + timeout_ms / 1000.0
        while True:
            now = bus.now()
            tau = now + EPS_S                        # a sleep may land a rounding error short
            if self.dead:
                raise OSError("read error (fake bus: device unplugged)")
            r_t = reps[bus._cursor][0] if bus._cursor < len(reps) else float("inf")
            if r_t <= tau and r_t < self.unplug_s:
                bus._cursor += 1
                return reps[bus._cursor - 1][1][:max_len]
            if tau >= self.unplug_s:
                self.dead = True
                raise OSError("read error (fake bus: device unplugged)")
            nxt = min(r_t, self.unplug_s)
            if nxt == float("inf"):
                raise EOFError("replay finished")
            if nxt > deadline:
                bus.sleep(max(0.0, deadline - now))
                return b""
            bus.sleep(max(EPS_S, nxt - now))

    def close(self) -> None:
        self.dead = True
