"""Where the shoe's sole is, in every frame, from the foot markers and a static trial (pure numpy).

A rigid foot in the sagittal plane (x forward, y up): its frame has the origin at the heel
point H (mean of the marker set's heel markers) and the axis u along F - H (F: mean of the
forefoot markers). In the static trial the runner stands with the soles flat on the floor,
so three sole points lie on the floor (y = floor) under the markers:

    heel sole  (H_x, floor),   ball sole  (F_x, floor),   tip  (F_x + k (F_x - H_x), floor)

(k: the marker set's toe_extension, the shoe tip beyond the metatarsal heads). Expressed in
the foot frame, c_i = R(-theta_s) (S_i - H_s), they are carried into every running frame,
S_i(t) = H(t) + R(theta(t)) c_i, and the sole's lowest point is min_i S_i,y(t); as the sole
between these points is straight, a rigid foot's lowest point is always one of them.

The static floor is the lab's y = 0 (a lab's frame has its origin on the floor); where the
static foot markers do not stand 5-150 mm above y = 0 it is not, and the floor is taken
ASSUMED_MARKER_HEIGHT_M below the lowest foot marker instead (stated in `SoleModel.basis`).
Without a static trial the foot's flattest stance pose stands in for it (`sole_from_stance`):
the sole is assumed parallel to the ground then, ASSUMED_MARKER_HEIGHT_M below the markers.
That height only matters when the foot is tilted: an error d in it moves the lowest point
by d (1 - cos theta), 0.6 mm for d = 15 mm at a 17 deg heel strike.

Marker jitter: the SD of the foot markers' height over the static trial (`noise_m`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitfit.errors import InputError

ASSUMED_MARKER_HEIGHT_M = 0.035    # a 14 mm marker on a shoe's heel counter or upper: 25-50 mm above the sole
FLOOR_MARKER_RANGE_M = (0.005, 0.15)   # static foot markers this high above y = 0: the floor is y = 0
POINTS = ("heel", "ball", "tip")


@dataclass(frozen=True)
class SoleModel:
    """One foot's sole points in its marker frame.

    points_m: [3, 2] heel sole, ball sole and tip in the foot frame (u along heel->forefoot, v up)
    noise_m:  SD of the foot markers' height while standing (static trial), or NaN without one
    basis:    how the sole was placed ("static trial, floor y = 0", ...)"""

    side: str
    points_m: np.ndarray
    noise_m: float
    basis: str
    floor_m: float = float("nan")     # the static floor's height (lab frame), NaN without a static trial


def foot_axes(heel: np.ndarray, fore: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(origin [T, 2], pitch angle [T]) of the foot frame from heel and forefoot points [T, >=2]."""
    d = fore[:, :2] - heel[:, :2]
    return heel[:, :2], np.arctan2(d[:, 1], d[:, 0])


def _rot(theta: np.ndarray) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def _model(side: str, heel: np.ndarray, fore: np.ndarray, floor_y: float, k: float, noise: float,
           basis: str) -> SoleModel:
    """Sole points under a standing foot (heel, fore: [2] positions; floor at floor_y)."""
    tip_x = fore[0] + k * (fore[0] - heel[0])
    lab = np.array([[heel[0], floor_y], [fore[0], floor_y], [tip_x, floor_y]])
    theta = np.arctan2(fore[1] - heel[1], fore[0] - heel[0])
    local = (lab - heel[None]) @ _rot(np.array(theta))          # R^T (S - H), row-vector form
    return SoleModel(side, local, noise, basis, floor_y)


def sole_from_static(static_heel: np.ndarray, static_fore: np.ndarray, *, side: str, toe_extension: float,
                     source: str = "static trial") -> SoleModel:
    """The sole model of one foot from its static-trial heel and forefoot points [T, >=2] (x fwd, y up)."""
    with np.errstate(all="ignore"):
        h, f = np.nanmedian(static_heel[:, :2], axis=0), np.nanmedian(static_fore[:, :2], axis=0)
        noise = float(np.nanmean([np.nanstd(static_heel[:, 1]), np.nanstd(static_fore[:, 1])]))
    if not (np.all(np.isfinite(h)) and np.all(np.isfinite(f))):
        raise InputError(f"{source}: the {side} foot markers are missing in every frame; the sole cannot be placed")
    lo, hi = FLOOR_MARKER_RANGE_M
    low = min(h[1], f[1])
    if lo <= low and max(h[1], f[1]) <= hi:
        return _model(side, h, f, 0.0, toe_extension, noise, f"{source}, floor at y = 0")
    return _model(side, h, f, low - ASSUMED_MARKER_HEIGHT_M, toe_extension, noise,
                  f"{source}, floor assumed {1e3 * ASSUMED_MARKER_HEIGHT_M:.0f} mm below the lowest foot marker "
                  f"(the markers stand {1e3 * low:.0f} mm above y = 0)")


def sole_from_stance(heel: np.ndarray, fore: np.ndarray, *, side: str, toe_extension: float,
                     flat_frames: np.ndarray) -> SoleModel:
    """No static trial: the median pose over `flat_frames` (boolean [T]) as the standing pose,
    the sole ASSUMED_MARKER_HEIGHT_M below the lower marker, parallel to the ground."""
    if not flat_frames.any():
        raise InputError(f"the {side} foot never rests on the ground in this trial; its sole cannot be placed")
    h, f = np.nanmedian(heel[flat_frames, :2], axis=0), np.nanmedian(fore[flat_frames, :2], axis=0)
    level = min(h[1], f[1])
    return _model(side, h, f, level - ASSUMED_MARKER_HEIGHT_M, toe_extension, float("nan"),
                  f"no static trial: flattest stance pose, sole assumed {1e3 * ASSUMED_MARKER_HEIGHT_M:.0f} mm "
                  f"below the markers and parallel to the ground")


def sole_points(model: SoleModel, heel: np.ndarray, fore: np.ndarray) -> np.ndarray:
    """[T, 3, 2] heel sole, ball sole and tip in every frame (NaN where a marker is missing)."""
    origin, theta = foot_axes(heel, fore)
    return origin[:, None, :] + np.einsum("tij,pj->tpi", _rot(theta), model.points_m)


def edge_heights_m(model: SoleModel, static_markers: list[np.ndarray]) -> np.ndarray:
    """[M] heights above the static floor of each forefoot marker [T, >=2] of the static trial (NaN without one)."""
    return np.array([np.nanmedian(m[:, 1]) - model.floor_m for m in static_markers])


def edge_soles(heights_m: np.ndarray, markers: list[np.ndarray], heel: np.ndarray, fore: np.ndarray) -> np.ndarray:
    """[T, M] height of the sole under each forefoot marker: y_m(t) - h_m cos(theta(t)), theta the foot's pitch
    (the point h_m below the marker in the standing foot, carried by the pitch; the marker's own height
    carries the foot's roll, which the sagittal mean of the forefoot markers averages away)."""
    _, theta = foot_axes(heel, fore)
    return np.stack([m[:, 1] - h * np.cos(theta) for m, h in zip(markers, heights_m)], axis=1)
