"""Simulated treadmill feet that stay planted in stance, with true contacts (for validating events).

Each foot is a rigid sole of length FOOT_LENGTH_M (heel at 0, toe tip at L along the sole)
carrying a heel marker and a forefoot (metatarsal) marker 3 cm above the sole. A contact:

1. touchdown on the heel (rearfoot strike, foot 17 deg toe-up), flat (midfoot) or on the
   forefoot (forefoot strike, 8 deg toe-down), then a roll to flat;
2. flat on the belt;
3. push-off, `push_off="rocker"` (default): the foot rolls over the curved front of the
   sole (flat to the ball, then an arc that ends at the toe tip, as a shoe's toe spring)
   until the tip leaves at 35 deg; `push_off="toe-hinge"`: two segments, the rear foot (heel
   to the ball, the metatarsal heads, carrying both markers) and the toes (ball to the shoe
   tip) hinged at the ball. First the rear foot rotates about the ball while the toes stay
   flat on the belt (the MTP joints dorsiflex), up to MTP_FLEX_RAD; then the whole foot
   rotates about the toe tip until it leaves at a rear-foot angle of 35 deg;
   `push_off="toe-roll"`: as the hinge, but once the MTP angle has reached MTP_FLEX_RAD the
   toes turn about their (belt-locked) tip faster than the rear foot: the MTP angle closes
   to MTP_END_RAD (15 deg) while the rear foot goes on to ROLL_OFF_RAD (45 deg), when the tip leaves.

Why the hinge: the markers sit on the rear foot, and runners' toes stay on the belt while
the rear foot already rises. A rigid sole lifts every marker only once its last point
leaves, while on the force trial the metatarsal marker has risen 20 mm when the force ends
and the virtual toe tip stops sinking ~13 ms before it. The hinge reproduces the first only
in part and not the second (docs/labdata.md), so it is an option the evaluation can be run
on, not the default. Why the roll: on the force trial the rear foot's centre of rotation
relative to the belt passes the virtual toe tip ~15 ms before the force ends and is 11-14
cm ahead of the metatarsal markers then, and the rear foot (heel to metatarsal markers) is
44-45 deg up (bench/eval_toe_release.py): a rear foot turning about a pinned toe tip whose
toes turn 1.5 times as fast as it (the MTP angle closes 10 deg over the last 20 deg of
rear foot) has its centre half a toe length beyond the tip, ~10 cm ahead of the ball.
The two angles were read off those marker figures of the force trial (so the variant's
shape is not independent of it); no setting was fitted to an event score.

Optionally the sole is compliant (`sole_stiffness_n_per_m`); `marker_height_m` sets the
markers' height above the sole (3 cm; the shared runner's forefoot markers stand 6 cm
above the floor in its static trial).

The contact point moves with the belt at -v (no slip). Swing is a cubic
Hermite curve from the toe-off pose and velocity to the touchdown pose (arriving with
`touchdown_rel_mps` relative to the belt), plus a lift that rises quickly after toe-off. The true
events are where the lowest sole point reaches and leaves the belt, found on a 0.25 ms
grid from the geometry, not from the planned times. Pure numpy.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np

from gaitfit.events import FORCE_THRESHOLD_N
from gaitfit.model.tracks import MarkerTracks

FOOT_LENGTH_M = 0.24
HEEL_MARKER = np.array([-0.01, 0.03])      # in the foot frame (x along the sole, y up from it)
FORE_MARKER = np.array([0.17, 0.03])
TOE_EXTENSION = float((FOOT_LENGTH_M - FORE_MARKER[0]) / (FORE_MARKER[0] - HEEL_MARKER[0]))
BALL_M = 0.17                               # rear-foot sole from the heel to the ball (MTP joints) ...
TOES_M = FOOT_LENGTH_M - BALL_M             # ... then the toes (with the shoe's toe box) to the tip
PUSH_OFF_RAD = np.deg2rad(35.0)             # rear-foot angle at toe-off
MTP_FLEX_RAD = np.deg2rad(25.0)             # toe hinge: toes flat until the rear foot is this far up
ROCKER_M = (FOOT_LENGTH_M - BALL_M) / np.sin(PUSH_OFF_RAD)   # rocker: the arc (toe spring) to the tip
ROLL_OFF_RAD = np.deg2rad(45.0)             # toe roll: rear-foot angle at toe-off ...
MTP_END_RAD = np.deg2rad(15.0)              # ... and the MTP angle left then (the toes caught up)
PUSH_OFFS = ("rocker", "toe-hinge", "toe-roll")
BODY_WEIGHT_N = 70.0 * 9.81
SOLE_STIFFNESS_N_PER_M = 2.0e5              # a compliant sole's shoe midsole + foot pad, 200 N/mm (an
                                            # assumption; docs/labdata.md also runs 100 N/mm)
STRIKES = {"rearfoot": np.deg2rad(17.0), "midfoot": np.deg2rad(0.5), "forefoot": np.deg2rad(-8.0)}
LIFT_EXPONENT = 0.9           # lift profile sin^2(pi u^p): the toe rises after toe-off about as on the shared trial
FINE_DT_S = 2.5e-4


@dataclass(frozen=True)
class FootSim:
    tracks: MarkerTracks
    truth: dict               # side -> (strike_s [n], toe_off_s [n])
    markerset_dict: dict      # a marker-set table for gaitfit.model.markerset.markerset_from_dict
    belt_speed_mps: float
    static: MarkerTracks | None = None   # 1 s standing, soles flat on the floor (y = 0), same noise


def gait_times(speed_mps: float) -> tuple[float, float]:
    """(cycle time T_c, support time t_s) of a typical runner: cadence and duty vary with speed."""
    t_c = 0.80 - 0.03 * speed_mps
    return t_c, t_c * (0.45 - 0.035 * speed_mps)


def touchdown_rel_mps(speed_mps: float) -> np.ndarray:
    """Velocity of the landing point relative to the belt just before touchdown (forward, up).

    On the shared 2.5 m/s trial the heel marker arrives 1.2-1.7 m/s slower backward than
    the belt and 0.5 m/s downward; here it scales with speed."""
    return np.array([0.5 * speed_mps, -(0.3 + 0.1 * speed_mps)])


def _rot(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def toe_angle(theta, mtp_flex_rad=MTP_FLEX_RAD):
    """Toe-segment angle while on the belt: flat until the rear foot (angle theta <= 0) is
    mtp_flex_rad up, then the foot turns about the toe tip at that MTP angle."""
    return np.minimum(0.0, theta + mtp_flex_rad)


def toe_roll_angle(theta):
    """Toe-segment angle of the toe roll: flat until the rear foot is MTP_FLEX_RAD up, then the
    toes turn about their tip faster than the rear foot (the MTP angle closes linearly from
    MTP_FLEX_RAD to MTP_END_RAD by a rear-foot angle of ROLL_OFF_RAD)."""
    up = -theta
    closing = (up - MTP_FLEX_RAD) / (ROLL_OFF_RAD - MTP_FLEX_RAD)
    mtp = np.where(up <= MTP_FLEX_RAD, up, MTP_FLEX_RAD - (MTP_FLEX_RAD - MTP_END_RAD) * closing)
    return theta + mtp


def push_off_angle(push_off: str) -> float:
    """Rear-foot angle (rad, > 0) at toe-off of a push-off model."""
    return float(ROLL_OFF_RAD if push_off == "toe-roll" else PUSH_OFF_RAD)


def _sole_from_tip(tip, theta, psi):
    """Heel-sole position from the toe tip, the toes' angle psi and the rear foot's theta."""
    ball = tip - TOES_M * np.stack([np.cos(psi), np.sin(psi)], -1)
    return ball - BALL_M * np.stack([np.cos(theta), np.sin(theta)], -1)


def _rocker_heel(theta, x_ball):
    """Heel-sole position when the foot rests on its front arc at angle theta <= 0, ball at x_ball at 0."""
    centre = np.stack([x_ball + ROCKER_M * np.abs(theta), np.full_like(theta, ROCKER_M)], -1)
    return centre - np.einsum("nij,j->ni", _rot(theta), np.array([BALL_M, ROCKER_M]))


def _stance(t, t_on, t_off, v, strike, x_heel0, push_off="rocker"):
    """Heel-sole position [n, 2], rear-foot angle [n] and toe angle [n] during one contact
    (x_heel0: flat heel at t_on)."""
    theta0 = STRIKES[strike]
    ts = t_off - t_on
    t_load, t_heel = t_on + 0.15 * ts, t_on + (0.45 if strike == "forefoot" else 0.55) * ts
    theta = np.zeros_like(t)
    load = t < t_load
    theta[load] = theta0 * 0.5 * (1 + np.cos(np.pi * (t[load] - t_on) / (t_load - t_on)))
    push = t > t_heel
    theta[push] = -push_off_angle(push_off) * ((t[push] - t_heel) / (t_off - t_heel)) ** 2
    x_heel = x_heel0 - v * (t - t_on)
    heel = np.stack([x_heel, np.zeros_like(t)], -1)
    rock = theta < 0
    if push_off == "rocker":
        heel[rock] = _rocker_heel(theta[rock], x_heel[rock] + BALL_M)
        return heel, theta, theta, (t_heel, t_off)
    toes = toe_roll_angle if push_off == "toe-roll" else toe_angle
    psi = np.where(push, toes(theta), theta)   # a forefoot landing: toes in line
    tip = np.stack([x_heel[rock] + FOOT_LENGTH_M, np.zeros(rock.sum())], -1)   # belt-locked
    heel[rock] = _sole_from_tip(tip, theta[rock], psi[rock])
    return heel, theta, psi, (t_heel, t_off)


def _hermite(u, p0, p1, m0, m1, dur):
    h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
    return h00 * p0 + h10 * dur * m0 + h01 * p1 + h11 * dur * m1


def _foot(t, strikes, ts_list, v, strike, lift_m, push_off="rocker"):
    """Heel-sole position [n, 2], rear-foot angle [n] and toe angle [n] of one foot over the trial.
    In swing the MTP angle relaxes to zero over the first half."""
    heel, theta, psi = np.full((t.size, 2), np.nan), np.full(t.size, np.nan), np.full(t.size, np.nan)
    states = []
    for t_on, ts in zip(strikes, ts_list):
        x_heel0 = -0.1 - FOOT_LENGTH_M / 2 + v * ts / 2
        inside = (t >= t_on) & (t <= t_on + ts)
        one = partial(_stance, t_on=t_on, t_off=t_on + ts, v=v, strike=strike, x_heel0=x_heel0, push_off=push_off)
        h, th, ps, (t_heel, t_off) = one(t[inside])
        heel[inside], theta[inside], psi[inside] = h, th, ps
        h_on, th_on, _, _ = one(np.array([t_on]))
        h_off, th_off, ps_off, _ = one(np.array([t_on + ts]))
        h_pre, _, _, _ = one(np.array([t_on + ts - 1e-4]))
        omega = -2 * push_off_angle(push_off) / (t_off - t_heel)
        v_off = (h_off[0] - h_pre[0]) / 1e-4
        states.append((t_on, t_on + ts, h_on[0], th_on[0], h_off[0], th_off[0], v_off, omega, th_off[0] - ps_off[0]))
    for a, b in zip(states[:-1], states[1:]):
        inside = (t > a[1]) & (t < b[0])
        dur = b[0] - a[1]
        u = ((t[inside] - a[1]) / dur)[:, None]
        v_td = np.array([-v, 0.0]) + touchdown_rel_mps(v)
        heel[inside] = _hermite(u, a[4], b[2], a[6], v_td, dur)
        heel[inside, 1] += lift_m * np.sin(np.pi * u[:, 0] ** LIFT_EXPONENT) ** 2
        theta[inside] = _hermite(u[:, 0], a[5], b[3], a[7], 0.0, dur)
        mtp = a[8] * np.cos(0.5 * np.pi * np.minimum(u[:, 0] / 0.5, 1.0)) ** 2
        psi[inside] = theta[inside] - mtp
    return heel, theta, psi


def _lowest_rocker(heel, theta):
    lam = np.linspace(0.0, FOOT_LENGTH_M, 49)
    rise = np.where(lam > BALL_M, ROCKER_M - np.sqrt(np.clip(ROCKER_M**2 - (lam - BALL_M) ** 2, 0, None)), 0.0)
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    with np.errstate(invalid="ignore"):
        low = np.min(heel[:, 1:2] + lam[None] * s + rise[None] * c, axis=1)
    on_arc = (theta <= 0) & (theta >= -PUSH_OFF_RAD - 1e-9)           # the arc's lowest point is on the sole
    centre_y = heel[:, 1] + BALL_M * s[:, 0] + ROCKER_M * c[:, 0]
    return np.where(on_arc, np.fmin(low, centre_y - ROCKER_M), low)


def _lowest_hinge(heel, theta, psi):
    ball_y = heel[:, 1] + BALL_M * np.sin(theta)
    return np.fmin(np.fmin(heel[:, 1], ball_y), ball_y + TOES_M * np.sin(psi))


def _contacts(t, heel, theta, psi, push_off):
    """True (strike, toe-off) times: where the lowest sole point reaches / leaves y = 0."""
    with np.errstate(invalid="ignore"):
        low = _lowest_rocker(heel, theta) if push_off == "rocker" else _lowest_hinge(heel, theta, psi)
        on = np.where(np.isfinite(low), low <= 1e-5, False)      # NaN before the first contact
    d = np.diff(on.astype(np.int8))
    starts, stops = t[1:][d == 1], t[:-1][d == -1]
    if on[0]:
        stops = stops[1:]
    n = min(starts.size, stops.size)
    return starts[:n], stops[:n]


def _loaded(t, on, off, t_c, stiffness_n_per_m):
    """Sole compression [n] (m) under a half-sine vertical force over each geometric contact,
    and the contacts where that force exceeds the force convention's threshold.

    Per step the force's impulse carries the body weight for half a cycle, so the peak is
    pi * BW * T_c / (4 t_s) (2.2 BW at 2.5 m/s). The markers sink by force / stiffness: they
    keep moving down after touchdown and rise while the sole unloads before it leaves."""
    comp = np.zeros_like(t)
    dur = off - on
    peak = np.pi * BODY_WEIGHT_N * t_c / (4 * dur)
    for a, b, f in zip(on, off, peak):
        inside = (t >= a) & (t <= b)
        comp[inside] = f * np.sin(np.pi * (t[inside] - a) / (b - a)) / stiffness_n_per_m
    lag = np.arcsin(np.clip(FORCE_THRESHOLD_N / peak, 0, 1)) * dur / np.pi
    return comp, on + lag, off - lag


def simulate_feet(*, speed_mps: float, strike: str = "rearfoot", duration_s: float = 8.0,
                  rate_hz: float = 150.0, noise_m: float = 0.0, seed: int = 0,
                  push_off: str = "rocker", sole_stiffness_n_per_m: float | None = None,
                  marker_height_m: float = float(HEEL_MARKER[1])) -> FootSim:
    """Heel, forefoot and pelvis markers of a treadmill runner with planted stance, and the true contacts.

    push_off: "rocker" (rigid sole over a toe-spring arc) or "toe-hinge" (toes flat while the
    rear foot rises about the MTP joints, then about the toe tip). sole_stiffness_n_per_m:
    the markers sink by the vertical force over it in stance, and the true contacts are where
    that force exceeds FORCE_THRESHOLD_N, as for a force plate; None: a rigid sole, true
    contacts where the sole touches."""
    if push_off not in PUSH_OFFS:
        raise ValueError(f"push_off {push_off!r}: expected one of {PUSH_OFFS}")
    rng = np.random.default_rng(seed)
    t_c, t_s = gait_times(speed_mps)
    t = np.arange(-1.0, duration_s + 1.0, FINE_DT_S)
    names, pos, truth = [], [], {}
    t_frames = rng.uniform(0, 1 / rate_hz) + np.arange(0.0, duration_s, 1 / rate_hz)
    for side, offset, z in (("R", 0.0, 0.09), ("L", 0.5, -0.09)):
        cycles = t_c * (1 + 0.015 * rng.standard_normal(int(duration_s / t_c) + 4))
        strikes = -0.8 + offset * t_c + np.concatenate([[0.0], np.cumsum(cycles[:-1])])
        ts_list = t_s * (1 + 0.02 * rng.standard_normal(strikes.size))
        heel, theta, psi = _foot(t, strikes, ts_list, speed_mps, strike, lift_m=0.08 + 0.02 * speed_mps,
                                 push_off=push_off)
        on, off = _contacts(t, heel, theta, psi, push_off)
        if sole_stiffness_n_per_m is not None:
            comp, on, off = _loaded(t, on, off, t_c, sole_stiffness_n_per_m)
            heel = heel - np.column_stack([np.zeros_like(comp), comp])
        keep = (on > 0.0) & (off < duration_s)
        truth[side] = (on[keep], off[keep])
        for name, m in ((f"{side}.heel", HEEL_MARKER), (f"{side}.toe", FORE_MARKER)):
            m = np.array([m[0], marker_height_m])
            p = heel + np.einsum("nij,j->ni", _rot(theta), m)
            xy = np.column_stack([np.interp(t_frames, t, p[:, k]) for k in range(2)])
            names.append(name)
            pos.append(np.column_stack([xy, np.full(t_frames.size, z)]))
    pelvis = np.column_stack([0.01 * np.sin(4 * np.pi * t_frames / t_c), 0.95 + 0.03 * np.cos(4 * np.pi * t_frames / t_c),
                              np.zeros(t_frames.size)])
    pos.append(pelvis)
    names.append("pelvis")
    arr = np.stack(pos, axis=1) + noise_m * rng.standard_normal((t_frames.size, len(names), 3))
    tracks = MarkerTracks(times_s=t_frames - t_frames[0], positions_m=arr, names=tuple(names), rate_hz=rate_hz,
                          source=f"planted feet {strike} {speed_mps} m/s noise {1e3 * noise_m:.1f} mm")
    shift = t_frames[0]
    truth = {k: (a - shift, b - shift) for k, (a, b) in truth.items()}
    ms = {"markerset": {"name": "planted-feet"}, "events": {"heel": ["{S}.heel"], "forefoot": ["{S}.toe"],
                                                            "toe_extension": TOE_EXTENSION, "sole": True},
          "points": {"pelvis": {"mean": ["pelvis"]}}}
    return FootSim(tracks, truth, ms, speed_mps, static=_standing(names, marker_height_m, rate_hz, noise_m, rng))


def _standing(names, marker_height_m, rate_hz, noise_m, rng) -> MarkerTracks:
    """1 s of standing with both soles flat on the floor y = 0 (the static trial)."""
    n = int(rate_hz)
    pos = []
    for name in names:
        side, part = name.split(".") if "." in name else ("", name)
        z = 0.09 if side == "R" else -0.09
        m = {"heel": HEEL_MARKER[0], "toe": FORE_MARKER[0]}.get(part)
        pos.append([0.0, 0.95, 0.0] if m is None else [m, marker_height_m, z])
    arr = np.broadcast_to(np.array(pos), (n, len(names), 3)) + noise_m * rng.standard_normal((n, len(names), 3))
    return MarkerTracks(times_s=np.arange(n) / rate_hz, positions_m=arr, names=tuple(names), rate_hz=rate_hz,
                        source="planted feet static")
