"""PulseLog: the container for treadmill pulses (one per belt travel of delta_s_m)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitfit.errors import InputError

PULSE_LOG_FORMAT_VERSION = 1


@dataclass(frozen=True)
class PulseGap:
    """A stretch with no data (device unplugged, reader stalled): pulses there are unknown."""

    after_seq: int
    t_start_s: float
    t_end_s: float
    reason: str


@dataclass(frozen=True)
class PulseLog:
    """Pulses from a treadmill belt sensor.

    seq:       [pulse] sequence numbers (0, 1, 2, ...; a jump means pulses counted but not timed)
    t_s:       [pulse] monotonic timestamps in seconds, non-decreasing
    delta_s_m: belt travel per pulse, metres
    meta:      device identity, clock, start wall time, format version, ...
    gaps:      marked gaps (unplug/replug) in the recording
    """

    seq: np.ndarray
    t_s: np.ndarray
    delta_s_m: float
    meta: dict = field(default_factory=dict)
    gaps: tuple[PulseGap, ...] = ()
    source: str = ""

    def __post_init__(self):
        seq = np.asarray(self.seq, dtype=np.int64)
        t = np.asarray(self.t_s, dtype=float)
        object.__setattr__(self, "seq", seq)
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "gaps", tuple(self.gaps))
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
        """Belt distance covered between the first and the last pulse."""
        return max(self.n_pulses - 1, 0) * self.delta_s_m
