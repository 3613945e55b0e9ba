"""Where a stance foot touches the belt, from its heel and toe points (sagittal, x forward, y up).

A heel marker sits behind and above the rounded heel that lands on the belt (the shared runner's:
3-4 cm up); as the foot rolls down about that heel the marker swings by its height times the
angle (1-2 cm forward on the belt) while the heel does not move. The heel's contact point is the point of the belt
straight below the heel point in the frame where the foot is lowest (heel + toe height least:
the sole flat), carried with the foot: a fixed offset along and across the heel-toe line
(`heel_sole_offset`, `carry_heel`). At push-off the rear foot rotates about the ball of the
foot while the forefoot stays flat, so a toe marker on the forefoot stays put: the toe's contact
point is the toe point itself, its height taken above its height in that flat frame.

Of the two, the lower is on the belt. A foot that rolls from heel to toe moves its contact point
from one to the other; it slides only where the point on the belt moves against the belt
(`contact_point_slide_m`). The fit's stance term (gaitfit.fit._terms.StanceTerm) holds these
same points to the belt, and the runtime's sliding measure (gaitfit.runtime.metrics) uses them.
"""
from __future__ import annotations

import numpy as np


def _axes(heel, toe, xp=np):
    """(unit heel-toe direction, its upward normal) per frame."""
    d = toe - heel
    u = d / xp.sqrt(xp.sum(d * d, axis=-1, keepdims=True))
    return u, xp.stack([-u[..., 1], u[..., 0]], axis=-1)


def flat_frame(heel_m, toe_m) -> int | None:
    """Index of the frame where heel + toe height is least (the sole flat on the belt); None if none."""
    h = np.asarray(heel_m, float)[:, 1] + np.asarray(toe_m, float)[:, 1]
    if not np.isfinite(h).any():
        return None
    return int(np.nanargmin(h))


def heel_sole_offset(heel_m, toe_m) -> np.ndarray:
    """(along, across) the heel-toe line, from the heel point to the belt straight below it in the
    flat frame (flat_frame) of one stance; NaN where there is none."""
    heel, toe = np.asarray(heel_m, float), np.asarray(toe_m, float)
    j = flat_frame(heel, toe)
    if j is None or np.allclose(heel[j], toe[j]):
        return np.full(2, np.nan)
    with np.errstate(invalid="ignore"):
        u, up = _axes(heel[j], toe[j])
    down = np.array([0.0, -heel[j, 1]])
    return np.array([down @ u, down @ up])


def carry_heel(heel_m, toe_m, offset, xp=np):
    """The heel's contact point: the heel point moved by `offset` (along, across the heel-toe line)
    in every frame; xp: the array namespace (jax.numpy in the fit)."""
    u, up = _axes(heel_m, toe_m, xp)
    return heel_m + offset[..., 0, None] * u + offset[..., 1, None] * up


def contact_points_m(heel_m, toe_m):
    """(heel, toe) contact points [frame, 2] of one stance, heights above the belt (module docstring).
    No flat frame: the points themselves."""
    heel, toe = np.asarray(heel_m, float), np.asarray(toe_m, float)
    off = heel_sole_offset(heel, toe)
    if not np.isfinite(off).all():
        return heel, toe
    with np.errstate(invalid="ignore", divide="ignore"):
        heel_c = carry_heel(heel, toe, off)
    return heel_c, toe - np.array([0.0, toe[flat_frame(heel, toe), 1]])


def heel_down(heel_m, toe_m) -> np.ndarray:
    """[frame] True where the heel's contact point is the lower of the two (False: the toe's)."""
    heel_c, toe_c = contact_points_m(heel_m, toe_m)
    return heel_c[:, 1] <= toe_c[:, 1]


def contact_point_slide_m(heel_m, toe_m, belt_m) -> float:
    """How far a stance foot's contact point slides on the belt (m): heel_m and toe_m [frame, 2]
    (treadmill frame) over one stance, belt_m [frame] belt travel (belt-frame x = x + travel).
    For each of the heel's and the toe's contact points, the range of its belt-frame x over the
    frames where it is the lower of the two; the larger of the two. Frames with a missing (NaN)
    point are skipped; 0 with fewer than two frames of a point."""
    heel, toe, belt = np.asarray(heel_m, float), np.asarray(toe_m, float), np.asarray(belt_m, float)
    ok = np.isfinite(heel).all(axis=1) & np.isfinite(toe).all(axis=1) & np.isfinite(belt)
    heel, toe = contact_points_m(np.where(ok[:, None], heel, np.nan), np.where(ok[:, None], toe, np.nan))
    low = heel[:, 1] <= toe[:, 1]
    out = 0.0
    for point, pick in ((heel, low & ok), (toe, ~low & ok)):
        if pick.sum() > 1:
            out = max(out, float(np.ptp(point[pick, 0] + belt[pick])))
    return out
