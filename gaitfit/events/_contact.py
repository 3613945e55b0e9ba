"""Contacts of a calibrated sole with the belt or floor: physical levels, no tuned thresholds (pure numpy).

Per foot, from the sole points of gaitfit.events._sole (heel sole, ball sole, tip):

1. the lowest sole point L(t) and the velocity of each point relative to the ground (the belt
   surface moves at -v along x; overground v = 0), from a 5-point least-squares line;
2. resting frames: the sole within FLAT_RAD of level and its lowest point moving with the
   ground (slower than MATCH_MPS relative to it); the trial's ground level b0 is the median
   of L over them;
3. candidate contacts: runs of L <= b0 + BAND_M lasting MIN_CONTACT_S with a resting frame
   (the second cue: the contact point moves with the ground; a foot skimming the belt in
   swing does not);
4. strike: the first frame the sole comes down to b_c + NOISE_K s, interpolated between frames
   and carried on over that last band at the sole's descent speed (at most one frame),
   where b_c is the lowest point's height in the contact's first resting frame (the ground
   before the load compresses heel pad and midsole; each contact has its own, as a belt's
   height varies along its length and as it sags) and s the marker noise: the larger of the
   static trial's jitter and the running trial's own high-frequency noise (1.4826 MAD of
   the foot markers' second difference / sqrt(6), the noise SD for white noise on a smooth path);
   for the strike, L also takes the sole under each forefoot marker on its own (its static height
   below the marker, turned by the foot's pitch: `_sole.edge_soles`), as a foot that lands rolled
   (inverted, lateral edge first: usual in forefoot strikes) touches down under the lower
   metatarsal marker before the sagittal mean of the two comes down;
5. toe-off: the markers follow the rear foot only; the toes (from the MTP joints, under the
   forefoot markers, to the tip k heel-to-forefoot lengths further on) hinge there and stay
   on the ground after heel-off, their tip fixed in the ground frame where the rigid tip was
   in the contact's last resting frame. While the tip is down the forefoot markers keep their
   distance to it (the toes are one rigid segment whatever their angle); toe-off is the first
   frame where that distance grows faster than MATCH_MPS (the same "moves with the ground"
   speed as in 2: shoe and skin deformation change it by millimetres over a stance, < 0.05 m/s).

Constants (each a physical statement, none chosen against force plates):
- FLAT_RAD 5 deg: a sole within 5 deg of level is flat (heel-to-ball rise < 2 cm);
- MATCH_MPS 0.3 m/s (resting frames, toe-off): 3x the speed noise of a 2 mm marker noise at 150 Hz through the
  5-point line (0.095 m/s), and under 10 % of running speeds;
- BAND_M 0.02 m: deeper than a shoe's midsole and heel pad compress under 3 body weights
  (10-15 mm), shallower than the foot's lowest swing clearance over a belt (> 3 cm);
- NOISE_K 3: three SDs of the marker noise (0.1 % one-sided false crossings);
- MIN_CONTACT_S 0.06 s: shorter than any running contact (sprinters: 80-100 ms);
- MERGE_FRAMES 2: dips this short inside a contact are noise, not flight.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitfit.events._belt_contact import _smooth_velocity
from gaitfit.events._markers import _frac_cross, _runs
from gaitfit.events._sole import POINTS, SoleModel, sole_points

FLAT_RAD = np.deg2rad(5.0)
MATCH_MPS = 0.3
BAND_M = 0.02
NOISE_K = 3.0
MIN_CONTACT_S = 0.06
MERGE_FRAMES = 2


@dataclass(frozen=True)
class SoleContacts:
    """One foot's contacts: fractional frames, the first sole point down, and the levels used."""

    strike_f: np.ndarray
    toe_off_f: np.ndarray
    first_point: tuple[str, ...]     # "heel", "ball" or "tip": which sole point reached the ground first
    ground_m: float
    tol_m: float
    noise_m: float


def marker_noise_m(*tracks_xy: np.ndarray) -> float:
    """High-frequency noise SD of marker heights: 1.4826 MAD of the second difference / sqrt(6)."""
    d2 = np.concatenate([np.diff(p[:, 1], 2) for p in tracks_xy])
    d2 = d2[np.isfinite(d2)]
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / np.sqrt(6.0)) if d2.size else float("nan")


def _point_velocity(points: np.ndarray, rate_hz: float, ground_speed_mps: float) -> np.ndarray:
    """[T, P, 2] velocity of each sole point relative to the ground."""
    v = np.stack([_smooth_velocity(points[:, k], rate_hz) for k in range(points.shape[1])], axis=1)
    v[..., 0] += ground_speed_mps
    return v


def _lowest(points: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lowest height [T], index of the lowest point [T], resting mask [T])."""
    y = points[..., 1]
    finite = np.isfinite(y).all(axis=1)
    low_k = np.argmin(np.where(np.isfinite(y), y, np.inf), axis=1)
    low = np.where(finite, np.take_along_axis(y, low_k[:, None], 1)[:, 0], np.nan)
    d = points[:, 2] - points[:, 0]
    speed = np.linalg.norm(np.take_along_axis(v, low_k[:, None, None], 1)[:, 0], axis=1)
    with np.errstate(invalid="ignore"):
        rest = finite & (np.abs(np.arctan2(d[:, 1], d[:, 0])) < FLAT_RAD) & (speed < MATCH_MPS)
    return low, low_k, rest


def _first_point(low: np.ndarray, first_low: np.ndarray, low_k: np.ndarray, s: float) -> str:
    """Which sole point is down at the strike s: heel, ball or tip, "ball" where an edge under a
    forefoot marker is lower than all three; "" without a strike."""
    if not np.isfinite(s):
        return ""
    k = min(int(np.ceil(s)), low.size - 1)
    return "ball" if first_low[k] < low[k] else POINTS[int(low_k[k])]


def _merge(runs, gap: int):
    out: list[list[int]] = []
    for a, b in runs:
        if out and a - out[-1][1] <= gap:
            out[-1][1] = b
        else:
            out.append([a, b])
    return out


def _strike(low: np.ndarray, a: int, level: float, tol: float) -> float:
    """Fractional frame where L reaches the ground: its first crossing of `level` (the ground + tol,
    searched from the run's start a), carried on over the last tol at the sole's descent speed
    then (at most one frame: the step only bridges the noise band)."""
    k = a
    while k < low.size and low[k] > level:
        k += 1
    if k == 0 or k >= low.size or not np.isfinite(low[k - 1]):
        return np.nan
    descent = (low[k - 1] - low[k])          # m per frame, > 0 while coming down
    return _frac_cross(low, k - 1, level) + (min(1.0, tol / descent) if descent > 0 else 0.0)


def _toe_off(tip_point: np.ndarray, hinge: np.ndarray, r: int, b: int, *, level: float,
             ground_speed_mps: float, rate_hz: float) -> float:
    """Fractional frame the toes leave: the hinge (the forefoot markers, over the MTP joints) moves
    away from the ground-fixed toe tip faster than MATCH_MPS (the tip placed where the rigid tip
    was at the last resting frame r, on the ground; 3-D where the tracks are); searched from r up
    to the run's end b plus half the run."""
    tip = np.array(tip_point[r], dtype=float)
    tip[1] = level
    stop = min(hinge.shape[0] - 1, b + (b - r))
    k = np.arange(r, stop + 1)
    if k.size < 3:
        return np.nan
    tips = np.repeat(tip[None], k.size, axis=0)
    tips[:, 0] -= ground_speed_mps * (k - r) / rate_hz
    d = np.linalg.norm(hinge[k] - tips, axis=1)
    rate = _smooth_velocity(d[:, None], rate_hz)[:, 0]
    for i in range(1, k.size):
        if not np.isfinite(rate[i]):
            return np.nan
        if rate[i - 1] <= MATCH_MPS < rate[i]:
            return float(k[i - 1] + (MATCH_MPS - rate[i - 1]) / (rate[i] - rate[i - 1]))
    return np.nan


def _with_edges(low: np.ndarray, edges: np.ndarray | None) -> np.ndarray:
    """The lowest of L and the edge soles [T, M] (module docstring, 4), NaN where L is."""
    if edges is None or edges.size == 0:
        return low
    return np.where(np.isfinite(low), np.fmin(low, np.fmin.reduce(edges, axis=1)), np.nan)


def sole_contacts(model: SoleModel, heel: np.ndarray, fore: np.ndarray, *, rate_hz: float,
                  ground_speed_mps: float, edges: np.ndarray | None = None) -> SoleContacts:
    """Contacts of one foot (see the module docstring); heel, fore: [T, >=2] points in gaitfit's frame;
    edges: [T, M] heights of the sole under each forefoot marker (gaitfit.events._sole.edge_soles) or None."""
    pts = sole_points(model, heel, fore)
    low, low_k, rest = _lowest(pts, _point_velocity(pts, rate_hz, ground_speed_mps))
    first_low = _with_edges(low, edges)
    if rest.sum() < 3:        # never flat on a ground moving at this speed: no contact (the stride gates say so)
        return SoleContacts(np.zeros(0), np.zeros(0), (), float("nan"), float("nan"), float("nan"))
    ground = float(np.median(low[rest]))
    noise = np.nanmax([marker_noise_m(heel, fore), model.noise_m])
    tol = NOISE_K * noise
    toe_k = float((model.points_m[2, 0] - model.points_m[1, 0]) / max(model.points_m[1, 0] - model.points_m[0, 0], 1e-9))
    with np.errstate(invalid="ignore"):
        down = low <= ground + BAND_M
    runs = [r for r in _merge(_runs(down), MERGE_FRAMES)
            if r[1] - r[0] >= MIN_CONTACT_S * rate_hz and rest[r[0]:r[1]].any()]
    on, off, first = [], [], []
    for a, b in runs:
        resting = a + np.flatnonzero(rest[a:b])
        level = float(first_low[resting[0]]) + tol         # the ground before the load compresses the sole
        s = _strike(first_low, a, level, tol)
        on.append(s if a > 0 else np.nan)
        first.append(_first_point(low, first_low, low_k, s))
        off.append(_toe_off(fore + toe_k * (fore - heel), fore, int(resting[-1]), b, level=float(low[resting[0]]),
                            ground_speed_mps=ground_speed_mps, rate_hz=rate_hz))
    return SoleContacts(np.array(on), np.array(off), tuple(first), ground, tol, float(noise))
