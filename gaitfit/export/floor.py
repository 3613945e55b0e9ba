"""Floor contact for exported animation: the stance foot's heel or toe on the floor.

The runtime's pelvis height comes from the fitted (or default) pelvis profile, so a stance
foot need not touch the belt: a simulated runner's lowest foot point stays 2-19 cm above it.
An animation file is judged by its feet, so the exports shift the whole body vertically:

  stance frames (Frame.contact): shift = -(lowest of heel and toe of the stance foot), so that
    point is exactly at floor height (y = 0); with both feet down (double support: walking
    speeds, and the runtime's first frame, before the speed is known) the lower of the two;
  other frames: linear in time between the last stance frame's shift and the next one's,
    raised where needed so that no foot point goes below the floor.

The stance foot wins: where a profile has the swing foot lower than the stance foot (seen
near toe-off in simulated runners, whose contact times and joint profiles are not made
consistent), that swing foot goes below the floor by the difference; swing_below_floor_m
says where and how far. The shift is continuous wherever the contact flags change through
a flight phase (running) and moves the body, not the joint angles: the commands print its size.
"""
from __future__ import annotations

import numpy as np

from gaitfit.model.skeleton import MODEL_POINTS

_FOOT_POINTS = {foot: [MODEL_POINTS.index(f"{foot}.{p}") for p in ("heel", "toe")] for foot in "RL"}


def lowest_foot_points_m(frames) -> np.ndarray:
    """[frame, foot (R, L)]: height of each foot's lowest model point (heel or toe) above the belt."""
    return np.array([[min(float(f.points_m[i, 1]) for i in _FOOT_POINTS[foot]) for foot in "RL"] for f in frames])


def swing_below_floor_m(frames, shift_m) -> np.ndarray:
    """[frame] how far the lowest foot point is below the floor after the shift (0 where none is)."""
    return np.maximum(-(lowest_foot_points_m(frames).min(axis=1) + shift_m), 0.0)


def floor_shift_m(frames) -> np.ndarray:
    """[frame] vertical shift of the body (metres) that puts the stance foot on the floor."""
    low = lowest_foot_points_m(frames)
    contact = np.array([f.contact for f in frames], dtype=bool)
    stance = contact.any(axis=1)
    if not stance.any():
        return -low.min(axis=1)
    on_floor = np.where(contact, low, np.inf).min(axis=1)
    t = np.array([f.t_s for f in frames])
    shift = np.maximum(np.interp(t, t[stance], -on_floor[stance]), -low.min(axis=1))
    shift[stance] = -on_floor[stance]
    return shift

