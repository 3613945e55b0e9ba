"""GaitEvents: foot strikes and toe-offs per foot, from treadmill forces or foot markers."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitfit.errors import InputError
from gaitfit.events._belt_contact import (
    SMOOTH_HALF_FRAMES,
    STRIKE_FRACTION,
    _smooth_velocity,
    belt_strikes,
    replace_strikes,
    slowest_point_speed,
)
from gaitfit.events._forces import FORCE_THRESHOLD_N, force_contacts
from gaitfit.events._markers import TOE_OFF_VY_MPS, foot_signals, marker_contacts

SIDES = ("R", "L")
GAP_MARGIN_S = 0.02     # a contact whose foot markers are missing this close to it touches a gap
STRIKE_WINDOW_S = 0.06  # a belt strike this close to a contact's first-version strike belongs to it
MARKER_METHODS = ("belt", "thresholds")
DEFAULT_MARKER_METHOD = "belt"
MIN_BELT_MPS = 1.0      # below this (walking, overground) the belt method falls back on the thresholds


@dataclass(frozen=True)
class GaitEvents:
    """Contacts in time order: contact i is foot side[i] on the belt from strike_s[i] to toe_off_s[i].

    gap:     [contact] True where the foot markers had missing samples around the contact
             (its events may be off or missing; strides touching it are dropped)
    method:  "force" (timing from vertical force, feet from markers) or "markers"
    gaps_s:  [k, 2] (start, end) times of the foot-marker gaps (either foot) in the trial;
             marker events only (force timing does not use markers between contacts)
    """

    side: np.ndarray
    strike_s: np.ndarray
    toe_off_s: np.ndarray
    gap: np.ndarray
    belt_speed_mps: float
    method: str
    source: str = ""
    meta: dict = field(default_factory=dict)
    gaps_s: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    def __post_init__(self):
        object.__setattr__(self, "gaps_s", np.asarray(self.gaps_s, dtype=float).reshape(-1, 2))
        n = len(self.side)
        for name in ("strike_s", "toe_off_s", "gap"):
            if np.shape(getattr(self, name)) != (n,):
                raise InputError(f"{self.source}: GaitEvents.{name} must have {n} entries, "
                                 f"got shape {np.shape(getattr(self, name))}")

    @property
    def n_contacts(self) -> int:
        return len(self.side)

    def of_side(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        keep = np.asarray(self.side) == side
        return np.asarray(self.strike_s)[keep], np.asarray(self.toe_off_s)[keep]


def _foot_points(tracks, markerset, side: str) -> tuple[np.ndarray, np.ndarray]:
    heel_names, fore_names = markerset.foot_markers(side)
    heel = np.mean([tracks.marker(n) for n in heel_names], axis=0)
    fore = np.mean([tracks.marker(n) for n in fore_names], axis=0)
    return heel, fore


def _gap_near(missing: np.ndarray, times_s: np.ndarray, t0: float, t1: float) -> bool:
    if not (np.isfinite(t0) and np.isfinite(t1)):
        return True
    near = (times_s >= t0 - GAP_MARGIN_S) & (times_s <= t1 + GAP_MARGIN_S)
    return bool(missing[near].any())


def foot_gaps_s(tracks, markerset) -> np.ndarray:
    """[k, 2] start and end times of the runs of frames where any foot marker is missing."""
    missing = np.zeros(tracks.n_frames, dtype=bool)
    for side in SIDES:
        for name in sum(markerset.foot_markers(side), ()):
            missing |= np.isnan(tracks.marker(name)).any(axis=1)
    d = np.diff(np.concatenate([[0], missing.astype(np.int8), [0]]))
    start, stop = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    return np.column_stack([tracks.times_s[start], tracks.times_s[stop]]) if start.size else np.zeros((0, 2))


def _sorted_events(sides, strikes, toe_offs, gaps, **kw) -> GaitEvents:
    order = np.argsort(np.where(np.isfinite(strikes), strikes, toe_offs), kind="stable")
    return GaitEvents(side=np.asarray(sides)[order], strike_s=np.asarray(strikes, float)[order],
                      toe_off_s=np.asarray(toe_offs, float)[order], gap=np.asarray(gaps, bool)[order], **kw)


def _check_belt(tracks, belt_speed_mps) -> None:
    if belt_speed_mps is None or not np.isfinite(belt_speed_mps) or belt_speed_mps < 0:
        raise InputError(f"{tracks.source}: belt speed must be a number >= 0 m/s, got {belt_speed_mps}")
    if tracks.dim != 3 and tracks.dim != 2:
        raise InputError(f"{tracks.source}: expected 2-D or 3-D tracks, got dim {tracks.dim}")


def _foot_contacts(heel, fore, *, rate_hz, belt_speed_mps, markerset, method, constants):
    """(strike frames, toe-off frames) of one foot by the chosen marker method."""
    sig = foot_signals(heel, fore, rate_hz=rate_hz, belt_speed_mps=belt_speed_mps,
                       toe_extension=markerset.toe_extension)
    if method == "thresholds":
        return marker_contacts(sig, rate_hz=rate_hz, toe_off_vy_mps=constants[1])
    toe = fore + markerset.toe_extension * (fore - heel)
    sig["toe_vy"] = _smooth_velocity(toe[:, :2], rate_hz)[:, 1]     # as the strike's speeds
    on, off = marker_contacts(sig, rate_hz=rate_hz, toe_off_vy_mps=constants[1], lead_frames=SMOOTH_HALF_FRAMES + 1)
    slow = slowest_point_speed(heel, fore, rate_hz=rate_hz, belt_speed_mps=belt_speed_mps,
                               toe_extension=markerset.toe_extension)
    belt = belt_strikes(slow, strike_fraction=constants[0])
    return replace_strikes(on, belt, window_frames=STRIKE_WINDOW_S * rate_hz), off


def marker_events(tracks, *, markerset, belt_speed_mps: float, method: str = DEFAULT_MARKER_METHOD,
                  constants: tuple[float, float] = (STRIKE_FRACTION, TOE_OFF_VY_MPS)) -> GaitEvents:
    """Foot strikes and toe-offs from the heel and forefoot markers of each foot.

    constants = (strike fraction of the belt speed, toe-off level in m/s). Contacts and
    toe-offs: gaitfit.events._markers (toe-off when the virtual toe tip rises faster than
    constants[1]; its velocity from a 5-point line for "belt", central differences for
    "thresholds"). Strikes: method "belt" (the slowest foot point drops below constants[0]
    times the belt speed relative to the belt: gaitfit.events._belt_contact) or
    "thresholds" (the first version's 1.0 m/s)."""
    _check_belt(tracks, belt_speed_mps)
    if method not in MARKER_METHODS:
        raise InputError(f"marker event method {method!r} unknown; expected one of {MARKER_METHODS}")
    if method == "belt" and belt_speed_mps < MIN_BELT_MPS:
        method = "thresholds"            # a fraction of a (near) standing belt is no threshold
    t = tracks.times_s
    sides, strikes, toe_offs, gaps = [], [], [], []
    for side in SIDES:
        heel, fore = _foot_points(tracks, markerset, side)
        missing = np.isnan(heel).any(axis=1) | np.isnan(fore).any(axis=1)
        if missing.all():
            raise InputError(f"{tracks.source}: the {side} foot markers "
                             f"{sum(markerset.foot_markers(side), ())} are missing in every frame")
        on_f, off_f = _foot_contacts(heel, fore, rate_hz=tracks.rate_hz, belt_speed_mps=belt_speed_mps,
                                     markerset=markerset, method=method, constants=constants)
        on_s, off_s = np.interp(on_f, np.arange(t.size), t), np.interp(off_f, np.arange(t.size), t)
        for a, b in zip(on_s, off_s):
            sides.append(side), strikes.append(a), toe_offs.append(b)
            gaps.append(_gap_near(missing, t, a if np.isfinite(a) else b, b if np.isfinite(b) else a))
    return _sorted_events(sides, strikes, toe_offs, gaps, belt_speed_mps=float(belt_speed_mps),
                          method="markers", source=tracks.source, gaps_s=foot_gaps_s(tracks, markerset),
                          meta={"marker_method": method})


def _assign_foot(tracks, markerset, t_mid_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The foot lower at mid-contact, and whether that foot's markers were missing then."""
    heights, missing = [], []
    for side in SIDES:
        heel, fore = _foot_points(tracks, markerset, side)
        low = np.fmin(heel[:, 1], fore[:, 1])
        heights.append(np.interp(t_mid_s, tracks.times_s, low))
        missing.append(np.isnan(heights[-1]))
    h = np.array(heights)
    side = np.where(h[1] < h[0], "L", "R")
    return side, missing[0] | missing[1]


def _plate_contacts(plates, threshold_n):
    """[(strike_s, toe_off_s, baseline_n, side or None)] of every plate someone stepped on."""
    out = []
    for plate in plates:
        try:
            on, off, baseline = force_contacts(plate, threshold_n=threshold_n)
        except InputError:
            if len(plates) == 1:
                raise
            continue                     # a belt or plate nobody stepped on
        out.append((on, off, baseline, plate.meta.get("side")))
    if not out:
        raise InputError(f"{plates[0].source}: no contact on any of the {len(plates)} plates")
    return out


def _check_sides(plates, declared: np.ndarray, lower: np.ndarray) -> None:
    """Per-foot plates must agree with the markers: most contacts on the foot the file names are
    that foot's (the lower foot at mid-contact); else the columns are swapped (or the trial not this one)."""
    named = declared != ""
    if named.sum() >= 2 and np.mean(declared[named] != lower[named]) > 0.5:
        raise InputError(f"{plates[0].source}: the force file names the foot of {int(named.sum())} contacts, "
                         f"and for {int(np.sum(declared[named] != lower[named]))} of them the other foot's "
                         f"markers are the lower ones: R and L columns swapped (or the forces of another trial)")


def force_events(tracks, forces, *, markerset, belt_speed_mps: float,
                 threshold_n: float = FORCE_THRESHOLD_N) -> GaitEvents:
    """Contacts from the vertical force; each given to the plate's foot when the file names it
    (OpenSim R_/L_ columns), else to the foot lower at mid-contact.

    forces: one TreadmillForces (one surface, both feet), or a list of them (one per belt,
    plate or foot: each plate's contacts are found on its own force, then merged)."""
    _check_belt(tracks, belt_speed_mps)
    plates = list(forces) if isinstance(forces, (list, tuple)) else [forces]
    found = _plate_contacts(plates, threshold_n)
    on = np.concatenate([f[0] for f in found])
    off = np.concatenate([f[1] for f in found])
    declared = np.concatenate([np.full(f[0].size, f[3] or "") for f in found])
    inside = (on >= tracks.times_s[0]) & (off <= tracks.times_s[-1])
    if not inside.any():
        raise InputError(f"{plates[0].source}: its {on.size} contacts ({on.min():.2f}-{off.max():.2f} s) lie outside "
                         f"the marker trial's {tracks.times_s[0]:.2f}-{tracks.times_s[-1]:.2f} s: the forces of "
                         f"another trial, or clocks that do not match")
    on, off, declared = on[inside], off[inside], declared[inside]
    side, gap = _assign_foot(tracks, markerset, 0.5 * (on + off))
    _check_sides(plates, declared, side)
    side = np.where(declared != "", declared, side)
    baselines = [f[2] for f in found]
    return _sorted_events(side, on, off, gap, belt_speed_mps=float(belt_speed_mps), method="force",
                          source=", ".join(p.source for p in plates),
                          meta={"force_baseline_n": baselines[0] if len(plates) == 1 else baselines,
                                "force_threshold_n": threshold_n})
