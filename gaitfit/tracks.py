"""MarkerTracks: the one container for marker trajectories (lab files, video, simulator).

Frame convention (used everywhere in gaitfit, see README "Coordinate frames"):
x = running direction (forward; the belt surface moves toward -x), y = up,
z = the runner's right. Lengths are metres, times seconds, the time axis first.
Missing samples are NaN; samples filled by gap-filling are flagged in `filled`.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from gaitfit.errors import InputError

FRAME_AXES = ("x forward", "y up", "z right")


@dataclass(frozen=True)
class MarkerTracks:
    """Marker positions over time.

    times_s:     [time] seconds, strictly increasing
    positions_m: [time, marker, dim] metres, dim 3 (x, y, z) or 2 (sagittal x, y); NaN = missing
    names:       one name per marker
    rate_hz:     nominal sampling rate
    source:      where the data came from (file path or description)
    filled:      [time, marker] True where a sample was filled by gap filling (not measured)
    pixels:      optional [time, marker, 2] image coordinates (video tracks)
    source_units: length unit found in the source file ("mm", "m", ...)
    """

    times_s: np.ndarray
    positions_m: np.ndarray
    names: tuple[str, ...]
    rate_hz: float
    source: str = ""
    filled: np.ndarray | None = None
    pixels: np.ndarray | None = None
    source_units: str = "m"
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        t = np.asarray(self.times_s, dtype=float)
        p = np.asarray(self.positions_m, dtype=float)
        object.__setattr__(self, "times_s", t)
        object.__setattr__(self, "positions_m", p)
        object.__setattr__(self, "names", tuple(self.names))
        if t.ndim != 1:
            raise InputError(f"{self.source}: times_s must be 1-D, got shape {t.shape}")
        if p.ndim != 3 or p.shape[0] != t.shape[0] or p.shape[2] not in (2, 3):
            raise InputError(
                f"{self.source}: positions_m must be [time={t.shape[0]}, marker, 2 or 3], got {p.shape}")
        if p.shape[1] != len(self.names):
            raise InputError(f"{self.source}: {p.shape[1]} marker columns but {len(self.names)} names")
        if len(set(self.names)) != len(self.names):
            raise InputError(f"{self.source}: duplicated marker names {sorted(self.names)}")
        if t.size > 1 and not np.all(np.diff(t) > 0):
            k = int(np.argmin(np.diff(t) > 0)) + 1
            raise InputError(f"{self.source}: times must increase; frame {k} has t={t[k]} after {t[k-1]}")
        if not (self.rate_hz > 0):
            raise InputError(f"{self.source}: rate_hz must be > 0, got {self.rate_hz}")
        if self.filled is None:
            object.__setattr__(self, "filled", np.zeros(p.shape[:2], dtype=bool))
        elif np.shape(self.filled) != p.shape[:2]:
            raise InputError(f"{self.source}: filled must be {p.shape[:2]}, got {np.shape(self.filled)}")

    @property
    def n_frames(self) -> int:
        return self.times_s.shape[0]

    @property
    def dim(self) -> int:
        return self.positions_m.shape[2]

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise InputError(f"{self.source}: no marker named {name!r}; markers are {list(self.names)}") from None

    def marker(self, name: str) -> np.ndarray:
        """[time, dim] trajectory of one marker."""
        return self.positions_m[:, self.index(name), :]

    def select(self, names) -> "MarkerTracks":
        idx = [self.index(n) for n in names]
        pix = None if self.pixels is None else self.pixels[:, idx]
        return replace(self, positions_m=self.positions_m[:, idx], names=tuple(names),
                       filled=self.filled[:, idx], pixels=pix)

    def slice_time(self, t0_s: float, t1_s: float) -> "MarkerTracks":
        keep = (self.times_s >= t0_s) & (self.times_s < t1_s)
        pix = None if self.pixels is None else self.pixels[keep]
        return replace(self, times_s=self.times_s[keep], positions_m=self.positions_m[keep],
                       filled=self.filled[keep], pixels=pix)

    def sagittal(self) -> "MarkerTracks":
        """Projection onto the sagittal plane (x forward, y up): drops z."""
        if self.dim == 2:
            return self
        return replace(self, positions_m=self.positions_m[:, :, :2].copy())

    def missing_fraction(self) -> dict[str, float]:
        miss = np.isnan(self.positions_m).any(axis=2).mean(axis=0)
        return dict(zip(self.names, map(float, miss)))
