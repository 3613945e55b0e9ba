"""Coordinate-based gait-event methods from the literature, for comparison (evaluation only).

- Zeni et al. 2008 (Gait Posture 27:710): strike at the maximum of heel x minus sacrum x,
  toe-off at the minimum of forefoot x minus sacrum x (x forward).
- Alvim et al. 2015 (J Appl Biomech 31:383) recommend, for treadmill running, combining
  horizontal and vertical position. Our reading (definitions taken from the abstract, not
  checked against the full text): strike at the first vertical minimum of the heel or
  forefoot marker (whichever comes first) after the foot's most forward position;
  toe-off at the forefoot marker's most backward position (lab x, no sacrum).
Extrema are located to a fraction of a frame by a parabola through three samples.
"""
from __future__ import annotations

import numpy as np
from scipy.signal import find_peaks

from gaitfit.events import GaitEvents
from gaitfit.events.internal import foot_points as _foot_points, sorted_events as _sorted_events


def _parabolic(y: np.ndarray, k: np.ndarray) -> np.ndarray:
    k = k[(k > 0) & (k < y.size - 1)]
    a, b, c = y[k - 1], y[k], y[k + 1]
    den = a - 2 * b + c
    with np.errstate(invalid="ignore", divide="ignore"):
        off = np.where(den != 0, 0.5 * (a - c) / den, 0.0)
    return k + np.clip(off, -0.5, 0.5)


def _peaks(y: np.ndarray, rate_hz: float) -> np.ndarray:
    """Fractional frames of the maxima of y, at least 0.4 s apart and 5 cm prominent."""
    filled = np.interp(np.arange(y.size), np.flatnonzero(np.isfinite(y)), y[np.isfinite(y)])
    k, _ = find_peaks(filled, distance=max(1, int(0.4 * rate_hz)), prominence=0.05)
    return _parabolic(filled, k)


def _pair(on_f: np.ndarray, off_f: np.ndarray) -> tuple[list, list]:
    """Each strike with the first toe-off after it and before the next strike."""
    strikes, toes = [], []
    for i, a in enumerate(on_f):
        nxt = on_f[i + 1] if i + 1 < on_f.size else np.inf
        later = off_f[(off_f > a) & (off_f < nxt)]
        if later.size:
            strikes.append(a), toes.append(later[0])
    return strikes, toes


def _events(tracks, side_frames: dict, belt: float, name: str) -> GaitEvents:
    t = tracks.times_s
    sides, on, off = [], [], []
    for side, (a, b) in side_frames.items():
        s, e = _pair(np.asarray(a), np.asarray(b))
        sides += [side] * len(s)
        on += list(np.interp(s, np.arange(t.size), t))
        off += list(np.interp(e, np.arange(t.size), t))
    return _sorted_events(sides, on, off, np.zeros(len(on), bool), belt_speed_mps=belt, method=name,
                          source=tracks.source)


def zeni_events(tracks, markerset, *, sacrum: np.ndarray, belt_speed_mps: float) -> GaitEvents:
    frames = {}
    for side in ("R", "L"):
        heel, fore = _foot_points(tracks, markerset, side)
        frames[side] = (_peaks(heel[:, 0] - sacrum[:, 0], tracks.rate_hz),
                        _peaks(-(fore[:, 0] - sacrum[:, 0]), tracks.rate_hz))
    return _events(tracks, frames, belt_speed_mps, "zeni2008")


def alvim_events(tracks, markerset, *, belt_speed_mps: float) -> GaitEvents:
    frames = {}
    for side in ("R", "L"):
        heel, fore = _foot_points(tracks, markerset, side)
        fwd = _peaks(heel[:, 0], tracks.rate_hz)
        strikes = []
        for k in fwd.astype(int):
            first = []
            for p in (heel, fore):
                y = p[k:k + int(0.3 * tracks.rate_hz), 1]
                d = np.diff(y)
                m = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))
                if m.size:
                    first.append(_parabolic(np.asarray(p[:, 1]), np.array([k + m[0] + 1]))[0])
            if first:
                strikes.append(min(first))
        frames[side] = (np.array(strikes), _peaks(-fore[:, 0], tracks.rate_hz))
    return _events(tracks, frames, belt_speed_mps, "alvim2015")
