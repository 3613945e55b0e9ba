"""MarkerTracks: the one container for marker trajectories (lab files, video, simulator).

Frame convention (used everywhere in gaitfit, see README "Coordinate frames"):
x = running direction (forward; the belt surface moves toward -x), y = up,
z = the runner's right. Lengths are metres, times seconds, the time axis first.
Missing samples are NaN; samples filled by gap-filling are flagged in `filled`.
"""
from __future__ import annotations

import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field, replace

import numpy as np

from gaitfit.errors import InputError

FRAME_AXES = ("x forward", "y up", "z right")
GAITFIT_AXES = "x forward, y up, z right"
FILE_AXES = "file"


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
    axes:        the frame of positions_m: GAITFIT_AXES (x forward, y up, z right) or, for a
                 file read as recorded and not yet rotated (to_gaitfit_frame), "file"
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
    axes: str = "x forward, y up, z right"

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


# ---- axis conventions -----------------------------------------------------------------
# A file's axes are declared as the file axis that points forward (running direction)
# and the one that points up, e.g. forward="+x", up="+y" (gaitfit's own frame) or
# forward="-y", up="+z" (a lab with z up running toward -y). Right = forward x up.

_AXES = {"x": 0, "y": 1, "z": 2}


@contextmanager
def _quiet():
    """nan-reductions over all-NaN markers (absent in a trial) are expected: no warnings."""
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def parse_axis(text: str) -> np.ndarray:
    """'+x', '-z', 'y' -> unit vector in file coordinates."""
    t = text.strip().lower()
    sign = -1.0 if t.startswith("-") else 1.0
    key = t.lstrip("+-")
    if key not in _AXES:
        raise InputError(f"axis {text!r}: expected one of +x, -x, +y, -y, +z, -z")
    v = np.zeros(3)
    v[_AXES[key]] = sign
    return v


def _axis_name(v: np.ndarray) -> str:
    k = int(np.argmax(np.abs(v)))
    return ("+" if v[k] > 0 else "-") + "xyz"[k]


def rotation_to_gaitfit(*, forward: str, up: str) -> np.ndarray:
    """R [3, 3] with p_gaitfit = R @ p_file (rows: forward, up, right = forward x up)."""
    f, u = parse_axis(forward), parse_axis(up)
    if abs(f @ u) > 0:
        raise InputError(f"forward {forward!r} and up {up!r} must be different axes")
    return np.stack([f, u, np.cross(f, u)])


def to_gaitfit_frame(tracks: MarkerTracks, *, forward: str = "+x", up: str = "+y") -> MarkerTracks:
    """Tracks rotated from the file's axes into gaitfit's (x forward, y up, z right)."""
    if tracks.dim != 3:
        raise InputError(f"{tracks.source}: axis conversion needs 3-D tracks, got dim {tracks.dim}")
    rot = rotation_to_gaitfit(forward=forward, up=up)
    pos = np.einsum("ij,tmj->tmi", rot, tracks.positions_m)
    right = _axis_name(rot[2])
    meta = dict(tracks.meta, axes=f"from file axes forward {forward}, up {up}, right {right}")
    return replace(tracks, positions_m=pos, meta=meta, axes=GAITFIT_AXES)


def _moving_markers(pos: np.ndarray) -> np.ndarray:
    """Indices of the quarter of markers that move most over time (the feet, on a treadmill)."""
    with _quiet():
        rng = np.nanpercentile(pos, 95, axis=0) - np.nanpercentile(pos, 5, axis=0)   # [marker, 3]
    motion = np.nan_to_num(np.linalg.norm(rng, axis=1), nan=-1.0)
    return np.argsort(motion)[::-1][:max(1, pos.shape[1] // 4)]


def detect_axes(tracks: MarkerTracks) -> dict:
    """Guess forward/up/right of a treadmill runner's 3-D tracks; returns the axes and the evidence.

    up: the axis along which the markers' median positions spread most (a runner is
    tall), pointing from the most-moving markers (feet) to the rest; forward: of the
    other two, the axis of the largest foot excursion, signed so that a low foot moves
    backwards (it rides the belt), or, where the markers' mean travels along it at 0.5 m/s
    or more (overground, gaitfit.events._ground), so that the body moves forward;
    right = forward x up. With R./L. names, the right markers must lie to the right; a
    contradiction is reported as `mirrored`.
    """
    if tracks.dim != 3 or tracks.positions_m.shape[1] < 4:
        raise InputError(f"{tracks.source}: axis detection needs 3-D tracks of at least 4 markers")
    pos = tracks.positions_m
    with _quiet():
        med = np.nanmedian(pos, axis=0)                                 # [marker, 3]
    moving = _moving_markers(pos)
    spread = np.nanmax(med, axis=0) - np.nanmin(med, axis=0)
    k_up = int(np.nanargmax(spread))
    rest = np.setdiff1d(np.arange(med.shape[0]), moving)
    up_sign = 1.0 if np.nanmean(med[rest, k_up]) > np.nanmean(med[moving, k_up]) else -1.0
    others = [k for k in range(3) if k != k_up]
    feet = pos[:, moving]
    with _quiet():
        excursion = [float(np.nanmean(np.nanpercentile(feet[..., k], 95, axis=0)
                                      - np.nanpercentile(feet[..., k], 5, axis=0))) for k in others]
    k_fwd = others[int(np.argmax(excursion))]
    vel = np.gradient(feet[..., k_fwd], axis=0) * tracks.rate_hz
    height = up_sign * feet[..., k_up]
    with _quiet():
        low = height < np.nanpercentile(height, 30, axis=0)
    fwd_sign = -1.0 if np.nanmean(vel[low]) > 0 else 1.0
    travel = _travel_mps(pos[..., k_fwd], tracks.times_s)
    if abs(travel) >= 0.5:            # overground: the body travels forward (gaitfit.events._ground)
        fwd_sign = 1.0 if travel > 0 else -1.0
    f, u = np.zeros(3), np.zeros(3)
    f[k_fwd], u[k_up] = fwd_sign, up_sign
    r = np.cross(f, u)
    out = {"forward": _axis_name(f), "up": _axis_name(u), "right": _axis_name(r),
           "evidence": {"median_spread_m": spread.round(3).tolist(), "foot_excursion_m": dict(
               zip(["xyz"[k] for k in others], np.round(excursion, 3).tolist())),
               "low_foot_velocity_mps": float(np.nanmean(vel[low]))}}
    out["mirrored"] = _mirrored(tracks.names, med, r)
    return out


def _travel_mps(x: np.ndarray, times_s: np.ndarray) -> float:
    """Slope (m/s) of the markers' mean position along one axis over time."""
    with _quiet():
        c = np.nanmean(x, axis=1)
    ok = np.isfinite(c)
    return float(np.polyfit(np.asarray(times_s)[ok], c[ok], 1)[0]) if ok.sum() >= 3 else 0.0


def _mirrored(names, med: np.ndarray, right: np.ndarray) -> bool | None:
    """True if markers named R.* lie left of L.* ones along `right`; None without such names."""
    rr = [i for i, n in enumerate(names) if n.upper().startswith(("R.", "R_", "RIGHT"))]
    ll = [i for i, n in enumerate(names) if n.upper().startswith(("L.", "L_", "LEFT"))]
    if not rr or not ll:
        return None
    return bool(np.nanmean(med[rr] @ right) < np.nanmean(med[ll] @ right))
