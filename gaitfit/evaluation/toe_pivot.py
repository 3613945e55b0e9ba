"""Toe-off from a pinned toe (evaluation only, a tried method): the toe tip is a belt point while
the foot rolls over it, so the ball B (the sole point under the forefoot marker, d below it:
d = the marker's height above the floor in the static trial) moves relative to the belt at
right angles to (B - tip). With the tip on the belt (B's own stance level), each frame's
velocity of B gives the tip's belt-frame position x_P = B_x + v t + h_B u_y / u_x; it stays
put while the toe is pinned, and toe-off is where it starts moving forward faster than
STRIKE_FRACTION * v (the strike's constant, "moves with the belt", not a new one).
The search runs from 60 ms before to 60 ms after the belt method's toe-off, where the
forefoot moves forward relative to the belt.
"""
from __future__ import annotations

import numpy as np

from gaitfit.events import GaitEvents, marker_events
from gaitfit.events.internal import STRIKE_FRACTION, smooth_velocity as _smooth_velocity
from gaitfit.events.internal import foot_points as _foot_points
from gaitfit.events.internal import HOLD_FRAMES, frac_cross as _frac_cross

WINDOW_S = 0.06


def pivot_speed(heel: np.ndarray, fore: np.ndarray, *, sole_m: float, belt_speed_mps: float, rate_hz: float):
    """(d x_P / dt [time], forward velocity of B relative to the belt [time])."""
    e = (fore - heel) / np.linalg.norm(fore - heel, axis=1)[:, None]
    ball = fore + sole_m * np.column_stack([e[:, 1], -e[:, 0]])       # down the sole normal
    h = ball[:, 1] - np.nanpercentile(ball[:, 1], 2)
    u = _smooth_velocity(ball, rate_hz)
    u[:, 0] += belt_speed_mps
    t = np.arange(ball.shape[0]) / rate_hz
    with np.errstate(invalid="ignore", divide="ignore"):
        x_p = ball[:, 0] + belt_speed_mps * t + h * u[:, 1] / u[:, 0]
    return _smooth_velocity(np.column_stack([x_p, x_p]), rate_hz)[:, 0], u[:, 0]


def _first_rise(speed: np.ndarray, ux: np.ndarray, k: int, stop: int, level: float) -> float:
    while k < stop:
        if speed[k] <= level and np.all(speed[k + 1:k + 1 + HOLD_FRAMES] > level) and ux[k] > 0:
            return _frac_cross(speed, k, level)
        k += 1
    return np.nan


def toe_pivot_events(tracks, *, markerset, belt_speed_mps: float, sole_m: float) -> GaitEvents:
    """The belt method's strikes; toe-offs where the pinned-toe pivot starts moving."""
    ev = marker_events(tracks, markerset=markerset, belt_speed_mps=belt_speed_mps)
    frames, rate = np.arange(tracks.n_frames), tracks.rate_hz
    toe = ev.toe_off_s.copy()
    for side in ("R", "L"):
        heel, fore = _foot_points(tracks, markerset, side)
        speed, ux = pivot_speed(heel[:, :2], fore[:, :2], sole_m=sole_m, belt_speed_mps=belt_speed_mps, rate_hz=rate)
        keep = np.flatnonzero(ev.side == side)
        for i, f in zip(keep, np.interp(ev.toe_off_s[keep], tracks.times_s, frames)):
            if not np.isfinite(f):
                continue
            k, stop = int(max(0, f - WINDOW_S * rate)), int(min(speed.size - HOLD_FRAMES - 1, f + WINDOW_S * rate))
            toe[i] = np.interp(_first_rise(speed, ux, k, stop, STRIKE_FRACTION * belt_speed_mps), frames, tracks.times_s)
    return GaitEvents(side=ev.side, strike_s=ev.strike_s, toe_off_s=toe, gap=ev.gap,
                      belt_speed_mps=ev.belt_speed_mps, method="markers")


def forefoot_departure_events(tracks, *, markerset, belt_speed_mps: float) -> GaitEvents:
    """The belt method's strikes; toe-off where the forefoot markers (the most distal ones)
    stop moving with the belt: their speed relative to it rises above STRIKE_FRACTION * v
    (the strike's rule mirrored) and stays there HOLD_FRAMES, searched from mid-contact."""
    ev = marker_events(tracks, markerset=markerset, belt_speed_mps=belt_speed_mps)
    frames, rate = np.arange(tracks.n_frames), tracks.rate_hz
    toe = ev.toe_off_s.copy()
    for side in ("R", "L"):
        _, fore = _foot_points(tracks, markerset, side)
        u = _smooth_velocity(fore[:, :2], rate)
        u[:, 0] += belt_speed_mps
        speed = np.linalg.norm(u, axis=1)
        ones = np.ones_like(speed)
        keep = np.flatnonzero(ev.side == side)
        mids = 0.5 * (ev.strike_s[keep] + ev.toe_off_s[keep])
        for i, f, g in zip(keep, np.interp(mids, tracks.times_s, frames), np.interp(ev.toe_off_s[keep], tracks.times_s, frames)):
            if not (np.isfinite(f) and np.isfinite(g)):
                continue
            stop = int(min(speed.size - HOLD_FRAMES - 1, g + WINDOW_S * rate))
            got = _first_rise(speed, ones, int(f), stop, STRIKE_FRACTION * belt_speed_mps)
            toe[i] = np.interp(got, frames, tracks.times_s)
    return GaitEvents(side=ev.side, strike_s=ev.strike_s, toe_off_s=toe, gap=ev.gap,
                      belt_speed_mps=ev.belt_speed_mps, method="markers")
