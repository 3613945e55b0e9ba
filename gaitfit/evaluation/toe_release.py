"""What the foot markers show around toe-off: the shared force trial against the simulated push-offs.

Prints, as medians over contacts at lags from the true toe-off (force 20 N for the shared
2.5 m/s trial; the sole geometry for the planted-foot simulator at 3 m/s, rearfoot,
noise-free):
- the virtual toe tip's vertical velocity (5-point line; docs/labdata.md: where a toe-off
  level on it lands);
- the rear foot's instantaneous centre of rotation relative to the belt, from the heel and
  forefoot velocities: its height above the belt level (the forefoot markers' stance
  level less their static height above the floor) and how far ahead of the virtual tip;
- the ball's distance from the tip point it would be pinned to (the ball's flat-foot
  position plus the toe length, on the belt), minus the toe length.
Also the real runner's rear-foot angle at force toe-off (heel to forefoot markers, less
its static angle), from which the simulator's toe-roll angles were set.

bench/eval_toe_release.py prints these.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitfit.events import force_events
from gaitfit.events.internal import foot_points as _foot_points
from gaitfit.events.internal import smooth_velocity as _smooth_velocity
from gaitfit.model.markerset import markerset_from_dict
from gaitfit.sim.footsim import simulate_feet
from gaitfit.intake.markers import load_markers, load_markerset
from gaitfit.io.rbds import load_rbds_forces

LAGS_MS = np.arange(-40, 31, 5)


def signals(heel, fore, *, v, rate_hz, sole_m, toe_ext):
    """Per frame: virtual tip vy, centre-of-rotation height and lead over the tip, ball positions (belt frame)."""
    u_h, u_f = _smooth_velocity(heel, rate_hz), _smooth_velocity(fore, rate_hz)
    u_h[:, 0] += v
    u_f[:, 0] += v
    r, du = fore - heel, u_f - u_h
    w = (r[:, 0] * du[:, 1] - r[:, 1] * du[:, 0]) / np.sum(r**2, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        centre = heel + np.column_stack([-u_h[:, 1] / w, u_h[:, 0] / w])
    tip = fore + toe_ext * r
    belt_y = np.nanpercentile(fore[:, 1], 2) - sole_m
    e = r / np.linalg.norm(r, axis=1)[:, None]
    ball = fore + sole_m * np.column_stack([e[:, 1], -e[:, 0]])
    t = np.arange(heel.shape[0]) / rate_hz
    ball_belt = np.column_stack([ball[:, 0] + v * t, ball[:, 1] - belt_y])
    return {"tip_vy": _smooth_velocity(tip, rate_hz)[:, 1], "centre_h": centre[:, 1] - belt_y,
            "centre_ahead": centre[:, 0] - tip[:, 0]}, ball_belt


def pinned_radius(ball_belt, times_s, strike_s, toe_off_s, toe_m):
    """Ball's distance from its pinned tip point minus the toe length [time], for one contact."""
    mid = (times_s > strike_s + 0.3 * (toe_off_s - strike_s)) & (times_s < strike_s + 0.5 * (toe_off_s - strike_s))
    x_tip = np.nanmedian(ball_belt[mid, 0]) + toe_m
    return np.hypot(ball_belt[:, 0] - x_tip, ball_belt[:, 1]) - toe_m


def at_lags(series, times_s, events_s):
    """The series' median over events at each of LAGS_MS from them."""
    return np.nanmedian([np.interp(e + LAGS_MS / 1e3, times_s, series) for e in events_s], axis=0)


def lag_rows(tracks, ms, contacts, *, v, sole_m, toe_ext) -> dict:
    """Side -> signal -> its medians over contacts at LAGS_MS from the true toe-offs.
    contacts: side -> (strikes, toe-offs) (the truth)."""
    t = tracks.times_s
    out = {}
    for side, (on, off) in contacts.items():
        heel, fore = (p[:, :2] for p in _foot_points(tracks, ms, side))
        sig, ball = signals(heel, fore, v=v, rate_hz=tracks.rate_hz, sole_m=sole_m, toe_ext=toe_ext)
        toe_m = toe_ext * float(np.nanmedian(np.linalg.norm(fore - heel, axis=1)))
        radial = np.nanmedian([np.interp(b + LAGS_MS / 1e3, t, pinned_radius(ball, t, a, b, toe_m))
                               for a, b in zip(on, off)], axis=0)
        rows = {"tip vy m/s": at_lags(sig["tip_vy"], t, off), "centre height mm": 1e3 * at_lags(sig["centre_h"], t, off),
                "centre ahead of tip mm": 1e3 * at_lags(sig["centre_ahead"], t, off), "ball r - L mm": 1e3 * radial}
        out[side] = rows
    return out


def rear_foot_angle_deg(tracks, static, ms, ref) -> dict:
    """Per side: the heel-to-forefoot angle at force toe-off less its static angle (deg)."""
    out = {}
    for side in ("R", "L"):
        (h, f), (hs, fs) = _foot_points(tracks, ms, side), _foot_points(static, ms, side)
        ang = np.degrees(np.arctan2(h[:, 1] - f[:, 1], f[:, 0] - h[:, 0]))
        flat = float(np.nanmedian(np.degrees(np.arctan2(hs[:, 1] - fs[:, 1], fs[:, 0] - hs[:, 0]))))
        out[side] = float(np.nanmedian(np.interp(ref.of_side(side)[1], tracks.times_s, ang))) - flat
    return out


def force_trial(rbds: Path):
    """(tracks, static, markerset, force events, forefoot markers' static height m) of the 2.5 m/s trial."""
    tr, st, ms = load_markers(rbds / "RBDS0041runT252.txt"), load_markers(rbds / "RBDS0041static.txt"), load_markerset("rbds")
    ref = force_events(tr, load_rbds_forces(rbds / "RBDS0041runT252forces.txt"), markerset=ms, belt_speed_mps=2.5)
    sole = float(np.nanmedian([st.marker(n)[:, 1] for s in ("R", "L") for n in ms.foot_markers(s)[1]]))
    return tr, st, ms, ref, sole


def simulated(push_off: str, duration_s: float = 4.0):
    """The planted-foot simulator at 3 m/s, rearfoot, noise-free: (tracks, markerset, right contacts)."""
    sim = simulate_feet(speed_mps=3.0, strike="rearfoot", duration_s=duration_s, seed=1, push_off=push_off)
    return sim.tracks, markerset_from_dict(sim.markerset_dict), {"R": sim.truth["R"]}
