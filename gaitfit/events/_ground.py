"""Overground or treadmill: does the body travel over a still ground, or stay over a moving belt?

On a treadmill the runner stays over the belt: the mean of all markers drifts by a few
centimetres over a trial (well under 0.1 m/s) while the stance feet move backward at the
belt speed. Overground the body travels forward at the running speed and the stance feet
stand still. So the trial is overground when the markers' centroid travels forward faster
than TRAVEL_MIN_MPS (0.5 m/s: slower than a slow walk, 1.0-1.4 m/s, and five times a
treadmill runner's drift); the ground then moves at 0 m/s under the feet (the contact cue's
"belt speed" is 0) and the running speed is the travel speed (a least-squares line of the
centroid's forward position over time). Pure numpy; tracks in gaitfit's frame (x forward).
"""
from __future__ import annotations

import warnings

import numpy as np

TRAVEL_MIN_MPS = 0.5


def body_travel_mps(tracks) -> float:
    """Forward speed (m/s) of the centroid of all markers: the slope of its x over time."""
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)      # all-NaN frames give NaN
        x = np.nanmean(tracks.positions_m[:, :, 0], axis=1)
    ok = np.isfinite(x)
    if ok.sum() < 3:
        return 0.0
    return float(np.polyfit(np.asarray(tracks.times_s)[ok], x[ok], 1)[0])


def is_overground(tracks) -> bool:
    """True when the body travels forward at least TRAVEL_MIN_MPS (see the module docstring)."""
    return abs(body_travel_mps(tracks)) >= TRAVEL_MIN_MPS
