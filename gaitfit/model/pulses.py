"""PulseLog: the container for treadmill pulses (one per belt travel of delta_s_m)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitfit.errors import InputError

PULSE_LOG_FORMAT_VERSION = 1


@dataclass(frozen=True)
class PulseGap:
    """A stretch with no data (device unplugged, reader stalled): pulses there are unknown.

    after_seq: sequence number of the last pulse before the gap
    t_start_s: when the data stopped (same clock as the pulses)
    t_end_s:   when data came back (t_end_s >= t_start_s)
    reason:    a short word or phrase, e.g. "unplugged"
    """

    after_seq: int
    t_start_s: float
    t_end_s: float
    reason: str

    def __post_init__(self):
        if not (self.t_end_s >= self.t_start_s):
            raise InputError(f"gap after seq {self.after_seq}: t_end_s {self.t_end_s} < t_start_s {self.t_start_s}")

    @property
    def duration_s(self) -> float:
        return float(self.t_end_s - self.t_start_s)


@dataclass(frozen=True)
class PulseLog:
    """Pulses from a treadmill belt sensor.

    seq:       [pulse] sequence numbers, increasing (a jump means pulses counted but not timed,
               e.g. one HID report carrying several counter increments)
    t_s:       [pulse] monotonic timestamps in seconds, non-decreasing
    delta_s_m: belt travel per pulse, metres
    meta:      device identity, clock, start wall time, format version, ...
    gaps:      marked gaps (unplug/replug) in the recording, in time order
    source:    where the log came from (file name), for messages
    notes:     what the reader repaired or dropped (truncated last line, duplicate rows)
    """

    seq: np.ndarray
    t_s: np.ndarray
    delta_s_m: float
    meta: dict = field(default_factory=dict)
    gaps: tuple[PulseGap, ...] = ()
    source: str = ""
    notes: tuple[str, ...] = ()

    def __post_init__(self):
        seq = np.asarray(self.seq, dtype=np.int64)
        t = np.asarray(self.t_s, dtype=float)
        object.__setattr__(self, "seq", seq)
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "gaps", tuple(self.gaps))
        object.__setattr__(self, "notes", tuple(self.notes))
        if seq.shape != t.shape or t.ndim != 1:
            raise InputError(f"{self.source}: seq {seq.shape} and t_s {t.shape} must be equal 1-D arrays")
        if not (self.delta_s_m > 0):
            raise InputError(f"{self.source}: delta_s_m must be > 0 m, got {self.delta_s_m}")

    @property
    def n_pulses(self) -> int:
        """Pulses counted (including ones counted by the device but not individually timed)."""
        return int(self.seq[-1] - self.seq[0] + 1) if self.seq.size else 0

    @property
    def distance_m(self) -> float:
        """Belt distance covered between the first and the last pulse (counted pulses only;
        see gaitfit.model.speed for dropout-corrected distance)."""
        return max(self.n_pulses - 1, 0) * self.delta_s_m

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1] - self.t_s[0]) if self.t_s.size else 0.0

    @property
    def mean_speed_mps(self) -> float:
        """Mean belt speed between the first and the last pulse (distance_m / duration_s)."""
        return float(self.distance_m / max(self.duration_s, 1e-9))
