"""Pulse log files: one text file per recording, appended and flushed as pulses arrive.

    # gaitfit pulse log
    # format_version = 1
    # delta_s_m = 0.01
    # device = {"vendor_id": 5824, "product_id": 1503, "serial": "A1"}
    # clock = "monotonic"
    # start_wall_time = "2026-12-13T12:00:00+00:00"
    seq,t_s
    0,0.000000000
    1,0.003333412
    # gap = {"after_seq": 1, "t_start_s": 0.01, "t_end_s": 2.5, "reason": "unplugged"}
    9,2.512000000
    # end = {"reason": "stopped"}

Header lines are `# key = <JSON value>`; `format_version` and `delta_s_m` are required.
Rows are `seq,t_s`: seq increases (a jump = pulses counted but not individually timed),
t_s never decreases. `# gap = {...}` marks a stretch without data after pulse
`after_seq`; `# end = {...}` is written on a clean stop. A last line without its newline
(a crash or kill during the write) is dropped with a note; anything else malformed is
an InputError naming the line.
"""
from __future__ import annotations

import os
import time
import json
import math
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError, where
from gaitfit.atomic import write_atomic
from gaitfit.model.pulses import PULSE_LOG_FORMAT_VERSION, PulseGap, PulseLog

MAGIC = "# gaitfit pulse log"
COLUMNS = "seq,t_s"
GAP_KEYS = ("after_seq", "t_start_s", "t_end_s", "reason")


def format_header(delta_s_m: float, meta: dict) -> str:
    lines = [MAGIC, f"# format_version = {PULSE_LOG_FORMAT_VERSION}", f"# delta_s_m = {float(delta_s_m)!r}"]
    for key, value in meta.items():
        if key not in ("format_version", "delta_s_m", "end"):
            lines.append(f"# {key} = {json.dumps(value)}")
    return "\n".join(lines) + f"\n{COLUMNS}\n"


def format_rows(seq, t_s) -> str:
    return "".join(f"{s},{t:.9f}\n" for s, t in zip(np.asarray(seq).tolist(), np.asarray(t_s).tolist()))


def format_gap(gap: PulseGap) -> str:
    record = {"after_seq": int(gap.after_seq), "t_start_s": float(gap.t_start_s),
              "t_end_s": float(gap.t_end_s), "reason": str(gap.reason)}
    return f"# gap = {json.dumps(record)}\n"


def save_pulse_log(path, log: PulseLog) -> Path:
    """Write a whole log atomically (gap records placed after their `after_seq` row)."""
    parts, start = [format_header(log.delta_s_m, log.meta)], 0
    for gap in sorted(log.gaps, key=lambda g: (g.after_seq, g.t_start_s)):
        stop = int(np.searchsorted(log.seq, gap.after_seq, side="right"))
        parts += [format_rows(log.seq[start:stop], log.t_s[start:stop]), format_gap(gap)]
        start = stop
    parts.append(format_rows(log.seq[start:], log.t_s[start:]))
    parts.append(f"# end = {json.dumps(log.meta.get('end', {'reason': 'saved'}))}\n")
    return write_atomic(path, "".join(parts))


def _read_lines(path: Path) -> tuple[list[str], list[str]]:
    data = path.read_bytes()
    notes = []
    raw = data.split(b"\n")
    if raw[-1] == b"":
        raw.pop()
    elif len(raw) > 1 or raw[0]:
        notes.append(f"{where(path, len(raw))}: truncated last line dropped (no newline): {raw[-1][:40]!r}")
        raw.pop()
    lines = []
    for i, line in enumerate(raw):
        try:
            lines.append(line.decode("utf-8").rstrip("\r"))
        except UnicodeDecodeError as exc:
            raise InputError(f"{where(path, i + 1)}: expected UTF-8 text, found bytes {line[:40]!r} ({exc.reason})") from None
    return lines, notes


def _parse_record(path: Path, lineno: int, line: str) -> tuple[str, object]:
    key, sep, value = line[1:].partition("=")
    if not sep or not key.strip():
        raise InputError(f"{where(path, lineno)}: expected '# key = <JSON value>', found {line[:60]!r}")
    try:
        return key.strip(), json.loads(value.strip())
    except json.JSONDecodeError as exc:
        raise InputError(f"{where(path, lineno)}: value of {key.strip()!r} is not JSON ({exc.msg}): {value.strip()[:60]!r}") from None


def _parse_header(path: Path, lines: list[str]) -> tuple[dict, int]:
    if not lines:
        raise InputError(f"{where(path, 1)}: expected {MAGIC!r}, found an empty file")
    if lines[0].strip() != MAGIC:
        raise InputError(f"{where(path, 1)}: expected {MAGIC!r}, found {lines[0][:60]!r}")
    meta, i = {}, 1
    while i < len(lines) and lines[i].startswith("#"):
        key, value = _parse_record(path, i + 1, lines[i])
        meta[key] = value
        i += 1
    if i >= len(lines) or lines[i].strip() != COLUMNS:
        found = repr(lines[i][:60]) if i < len(lines) else "the end of the file (header incomplete)"
        raise InputError(f"{where(path, i + 1)}: expected column header {COLUMNS!r}, found {found}")
    version = meta.get("format_version")
    if not isinstance(version, int) or not 1 <= version <= PULSE_LOG_FORMAT_VERSION:
        raise InputError(f"{path}: header 'format_version' must be an integer 1..{PULSE_LOG_FORMAT_VERSION}, found {version!r}")
    delta = meta.get("delta_s_m")
    if isinstance(delta, bool) or not isinstance(delta, (int, float)) or not (delta > 0) or not math.isfinite(delta):
        raise InputError(f"{path}: header 'delta_s_m' must be a number > 0 (metres per pulse), found {delta!r}")
    return meta, i + 1


def _parse_gap(path: Path, lineno: int, value) -> PulseGap:
    if not isinstance(value, dict) or set(value) != set(GAP_KEYS):
        raise InputError(f"{where(path, lineno)}: gap record must have keys {list(GAP_KEYS)}, found {value!r}")
    try:
        return PulseGap(int(value["after_seq"]), float(value["t_start_s"]), float(value["t_end_s"]), str(value["reason"]))
    except (TypeError, ValueError) as exc:
        raise InputError(f"{where(path, lineno)}: bad gap record {value!r}: {exc}") from None


def _parse_row(path: Path, lineno: int, line: str) -> tuple[int, float]:
    s, sep, t = line.partition(",")
    try:
        if not sep or "," in t:
            raise ValueError
        seq, t_s = int(s), float(t)
    except ValueError:
        raise InputError(f"{where(path, lineno)}: expected a row 'seq,t_s' (integer,seconds), found {line[:60]!r}") from None
    if not math.isfinite(t_s):
        raise InputError(f"{where(path, lineno)}: timestamp must be finite, found {t:.60}")
    return seq, t_s


class _Body:
    """Rows and records of a log body, checked for order as they are read."""

    def __init__(self, path: Path):
        self.path, self.seq, self.t, self.gaps, self.notes, self.end = path, [], [], [], [], None
        self.last_line, self.duplicates = 0, 0

    def add_row(self, lineno: int, seq: int, t_s: float) -> None:
        if self.seq and seq <= self.seq[-1]:
            if seq == self.seq[-1]:
                self.duplicates += 1          # a repeated row: keep the first
                return
            raise InputError(f"{where(self.path, lineno)}: seq {seq} after seq {self.seq[-1]} on line "
                             f"{self.last_line}: sequence numbers must increase (two recordings mixed?)")
        if self.t and t_s < self.t[-1]:
            raise InputError(f"{where(self.path, lineno)}: non-monotonic timestamp: t_s {t_s!r} after "
                             f"{self.t[-1]!r} on line {self.last_line}; timestamps must not decrease")
        self.seq.append(seq)
        self.t.append(t_s)
        self.last_line = lineno

    def add_record(self, lineno: int, key: str, value) -> None:
        if self.end is not None:
            raise InputError(f"{where(self.path, lineno)}: nothing may follow the '# end' record")
        if key == "gap":
            gap = _parse_gap(self.path, lineno, value)
            if self.seq and gap.after_seq != self.seq[-1]:
                raise InputError(f"{where(self.path, lineno)}: gap after_seq {gap.after_seq} does not match the "
                                 f"last row's seq {self.seq[-1]}")
            self.gaps.append(gap)
        elif key == "end":
            self.end = value
        else:
            self.notes.append(f"{where(self.path, lineno)}: unknown record {key!r} ignored")


def load_pulse_log(path) -> PulseLog:
    """Read a pulse log; see the module docstring for the format and what is tolerated."""
    path = Path(path)
    lines, notes = _read_lines(path)
    meta, first = _parse_header(path, lines)
    body = _Body(path)
    for i in range(first, len(lines)):
        line = lines[i]
        if line.startswith("#"):
            body.add_record(i + 1, *_parse_record(path, i + 1, line))
        elif body.end is not None:
            raise InputError(f"{where(path, i + 1)}: row after the '# end' record")
        else:
            body.add_row(i + 1, *_parse_row(path, i + 1, line))
    if body.duplicates:
        notes.append(f"{path}: {body.duplicates} duplicated row(s) (repeated seq) dropped")
    if body.end is None:
        notes.append(f"{path}: no '# end' record: the recording did not stop cleanly")
    else:
        meta["end"] = body.end
    notes += body.notes
    meta.pop("format_version")
    return PulseLog(seq=np.array(body.seq, dtype=np.int64), t_s=np.array(body.t, dtype=float),
                    delta_s_m=float(meta.pop("delta_s_m")), meta=meta, gaps=tuple(body.gaps),
                    source=str(path), notes=tuple(notes))


class PulseLogWriter:
    """Append pulses to a log as they arrive; every write() is flushed before it returns.

    A pulse is *acknowledged* once write() has returned: it is then in the operating
    system's file cache and survives a crash or SIGKILL of this process (fsync, every
    `fsync_interval_s` and on close, also covers a power loss).
    """

    def __init__(self, path, *, delta_s_m: float, meta: dict | None = None, overwrite: bool = False,
                 fsync_interval_s: float = 1.0, clock=None):

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.delta_s_m = float(delta_s_m)
        if not self.delta_s_m > 0:
            raise InputError(f"{self.path}: delta_s_m must be > 0 m, got {delta_s_m}")
        self._clock = clock or time.monotonic
        self._fsync_interval_s, self._last_fsync = fsync_interval_s, self._clock()
        try:
            self._f = open(self.path, "w" if overwrite else "x", encoding="utf-8", newline="\n")
        except FileExistsError:
            raise InputError(f"{self.path}: exists already; choose another name or allow overwriting") from None
        self.last_seq, self.last_t_s, self.rows = None, None, 0
        self._put(format_header(self.delta_s_m, dict(meta or {})), sync=True)

    def _put(self, text: str, sync: bool = False) -> None:
        self._f.write(text)
        self._f.flush()
        now = self._clock()
        if sync or now - self._last_fsync >= self._fsync_interval_s:
            os.fsync(self._f.fileno())
            self._last_fsync = now

    def write(self, seq, t_s) -> int:
        """Append rows (checked: seq increasing, t_s non-decreasing); returns rows acknowledged so far."""
        seq, t_s = np.atleast_1d(np.asarray(seq, dtype=np.int64)), np.atleast_1d(np.asarray(t_s, dtype=float))
        if seq.size == 0:
            return self.rows
        prev_s = seq[0] - 1 if self.last_seq is None else self.last_seq
        prev_t = t_s[0] if self.last_t_s is None else self.last_t_s
        if seq.shape != t_s.shape or np.any(np.diff(seq, prepend=prev_s) <= 0) or np.any(np.diff(t_s, prepend=prev_t) < 0) \
                or not np.all(np.isfinite(t_s)):
            raise InputError(f"{self.path}: refusing to write rows out of order after seq {self.last_seq}, "
                             f"t_s {self.last_t_s}: seq {seq[:5].tolist()}, t_s {t_s[:5].tolist()}")
        self._put(format_rows(seq, t_s))
        self.last_seq, self.last_t_s, self.rows = int(seq[-1]), float(t_s[-1]), self.rows + int(seq.size)
        return self.rows

    def mark_gap(self, t_start_s: float, t_end_s: float, reason: str) -> PulseGap:
        """Record a stretch without data after the last written pulse (before any pulse: after_seq -1)."""
        gap = PulseGap(-1 if self.last_seq is None else self.last_seq, float(t_start_s), float(t_end_s), reason)
        self._put(format_gap(gap), sync=True)
        return gap

    def close(self, reason: str = "stopped", **summary) -> None:
        if self._f.closed:
            return
        self._put(f"# end = {json.dumps({'reason': reason, **summary})}\n", sync=True)
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close("error" if exc_type else "stopped")
