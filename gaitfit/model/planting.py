"""A planted stance foot for the simulated runner.

On a treadmill the stance foot moves back with the belt: over a stance of t_s at speed v
its contact point travels v t_s = L duty, and the leg joints must sweep the foot that far
behind the hip. With one joint-angle profile over phase, the foot moves back at a fixed
distance per phase, so only one stride length L plants it; real runners lengthen the
stride by larger joint excursions. The simulator therefore scales the leg joints'
excursions (hip, knee, ankle; `scale_stride`: a longer stride keeps the knee angle and the
foot's pitch at toe-off) at each speed until the stance sweep equals the belt's travel
(`swing_scale`), starting from a profile designed
to plant the foot (`planted_profile`). `plant_offsets` removes what is left: during each
stance the pelvis is shifted so the lower of heel and toe stays on the belt at y = 0 and
moves with it (rolling from heel to toe, no sliding); through each flight the pelvis flies a
parabola (`_flight_shift`). `place_feet` then moves each foot, as part of a rigid leg, where a
smooth joint profile cannot follow a real foot (the shared force trial's): the toe leaves the
belt rising at 0.3 m/s, the landing foot slows into the strike and stops on the belt there (a
velocity jump), never moving with the belt before it touches, and the swing foot stays above
the belt. See docs/simulation.md.
"""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from gaitfit.model.angles import PROFILE_JOINTS
from gaitfit.model.motion import DEFAULT_HARMONICS, JointProfiles, default_profile, fourier_basis, pose_points_2d, \
    series_from_peaks
from gaitfit.model.skeleton import MODEL_POINTS

# Leg profile solved for (docs/simulation.md) so that the typical runner (TYPICAL_RUNNER_LAWS at
# 3 m/s, the paper's proportions) keeps its stance foot on the belt: the lower of heel and toe stays
# within 6 mm of the belt and moves with it to 0.3 mm over a stance, the swing foot clears the belt
# by 3 cm, and the angles follow running's usual course (hip 30 deg at strike, -12 at toe-off; knee
# 20/42/18 at strike/mid-stance/toe-off, ~110 in swing; ankle about -18 at toe-off). It leaves
# Table 1's running ranges, which have no hip extension, no plantarflexion and no knee below 30 deg:
# with those the foot cannot travel back the ~0.75 m a 3 m/s stance needs (motion.default_profile,
# inside Table 1, slides 13 cm per stance and lifts the foot 18 cm). Same form as DEFAULT_PROFILE_DEG.
PLANTED_PROFILE_DEG = {
    "hip": (27.79, [(1, 27.92, 0.820), (2, 13.37, 0.122)]),
    "knee": (48.01, [(1, 36.31, 0.598), (2, 31.00, 0.107)]),
    "ankle": (-14.21, [(1, 22.33, 0.134), (2, 8.64, 0.134)]),
}
PLANTED_ROOT_HEIGHT_LEG = 0.9356
PLANTED_ROOT_BOUNCE_M = 0.0087
PLANTED_ROOT_LOW_PHASE = 0.0605
SWING_JOINTS = ("hip", "knee", "ankle")
GRAVITY_MPS2 = 9.81
_IDX = {n: i for i, n in enumerate(MODEL_POINTS)}
_ROWS = np.array([PROFILE_JOINTS.index(j) for j in SWING_JOINTS])


def planted_profile(skeleton, n_harmonics: int = DEFAULT_HARMONICS) -> JointProfiles:
    """default_profile with the leg joints and pelvis height of PLANTED_PROFILE_DEG."""
    base = default_profile(skeleton, n_harmonics)
    ang = np.rad2deg(np.asarray(base.angle_coef_rad))
    for j, (mean, peaks) in PLANTED_PROFILE_DEG.items():
        ang[PROFILE_JOINTS.index(j)] = series_from_peaks(mean, peaks, n_harmonics)
    root_y = series_from_peaks(PLANTED_ROOT_HEIGHT_LEG * float(skeleton.leg_length_m) + float(skeleton.heel_down_m),
                               [(2, -PLANTED_ROOT_BOUNCE_M, PLANTED_ROOT_LOW_PHASE)], n_harmonics)
    root = np.asarray(base.root_coef_m).copy()
    root[1] = root_y
    return JointProfiles(jnp.deg2rad(jnp.asarray(ang)), jnp.asarray(root))


def scale_swing(profile: JointProfiles, k) -> JointProfiles:
    """The leg joints' excursions about their means (hip, knee, ankle) scaled by k: a longer or shorter stride."""
    scale = jnp.ones(profile.angle_coef_rad.shape).at[_ROWS, 1:].set(k)
    return JointProfiles(profile.angle_coef_rad * scale, profile.root_coef_m)


def scale_stride(profile: JointProfiles, k, toe_off_rad) -> JointProfiles:
    """The leg joints' excursions scaled by k (scale_swing), with the push-off of a longer stride (k > 1) kept:
    the knee's excursion scaled about its toe-off angle instead of its mean (the knee at toe-off kept), and
    the ankle's about its toe-off angle less the hip's extra extension there (the foot's pitch at toe-off
    kept). toe_off_rad: (hip, knee, ankle) of `profile` at toe-off (`_toe_off_angles`). A shorter stride
    (k <= 1) is scale_swing's."""
    ang = scale_swing(profile, k).angle_coef_rad
    hip, knee, ankle = (PROFILE_JOINTS.index(j) for j in SWING_JOINTS)
    mean = profile.angle_coef_rad[:, 0]
    longer = jnp.maximum(k, 1.0) - 1.0
    extra_ext = longer * (toe_off_rad[0] - mean[hip])
    ang = ang.at[knee, 0].add(longer * (mean[knee] - toe_off_rad[1]))
    ang = ang.at[ankle, 0].add(longer * (mean[ankle] - toe_off_rad[2]) - extra_ext)
    return JointProfiles(ang, profile.root_coef_m)


# The duty factor PLANTED_PROFILE_DEG was solved at (the typical runner at 3 m/s): its foot leaves the belt there.
DESIGN_DUTY_FACTOR = 0.345
_RETIME_SAMPLES = 256


_MAX_WARP = 0.15   # |e| of one warp step: w' = 1 + 2 pi e cos(2 pi phi) stays above 0.05 (no phase runs back)


def retime(profile: JointProfiles, duty: float, from_duty: float = DESIGN_DUTY_FACTOR) -> JointProfiles:
    """The profile with its toe-off moved from `from_duty` to `duty`: a smooth phase warp
    w(phi) = phi + e sin(2 pi phi) with w(duty) = from_duty, projected back on the Fourier basis; a move
    that needs |e| > _MAX_WARP (the warp would fold back) is made in equal steps of duty that each do not."""
    e = (from_duty - duty) / np.sin(2 * np.pi * duty)
    if abs(e) > _MAX_WARP:
        ends = np.linspace(from_duty, duty, int(np.ceil(abs(e) / _MAX_WARP)) + 1)
        for a, b in zip(ends[:-1], ends[1:]):
            profile = retime(profile, b, a)
        return profile
    phi = np.arange(_RETIME_SAMPLES) / _RETIME_SAMPLES
    basis = np.asarray(fourier_basis(phi, profile.n_harmonics))
    warped = np.asarray(fourier_basis(phi + e * np.sin(2 * np.pi * phi), profile.n_harmonics))
    coef = lambda c: np.linalg.lstsq(basis, warped @ np.asarray(c).T, rcond=None)[0].T
    return JointProfiles(jnp.asarray(coef(profile.angle_coef_rad)), jnp.asarray(coef(profile.root_coef_m)))


def planted_at(skeleton, profile, stride_length_m: float, duty: float) -> tuple[JointProfiles, float]:
    """The runner's profile at one speed: retimed to its duty factor, leg excursions scaled (scale_stride) so
    the stance sweep equals the belt's travel; returns (profile, scale)."""
    timed = retime(profile, duty)
    k = swing_scale(skeleton, timed, stride_length_m, duty, stride=True)
    return scale_stride(timed, k, _toe_off_angles(timed, duty)), k


def _toe_off_angles(profile: JointProfiles, duty: float):
    """The profile's (hip, knee, ankle) angles (rad) at its toe-off, phase duty."""
    return fourier_basis(jnp.asarray(duty), profile.n_harmonics) @ profile.angle_coef_rad[_ROWS].T


_pose_2d = jax.jit(jax.vmap(lambda sk, pr, k, p: pose_points_2d(sk, scale_swing(pr, k), p), in_axes=(None, None, 0, 0)))
_pose_2d_stride = jax.jit(jax.vmap(lambda sk, pr, k, p, q: pose_points_2d(sk, scale_stride(pr, k, q), p),
                                   in_axes=(None, None, 0, 0, None)))
_pose_2d_each = jax.jit(jax.vmap(lambda sk, a, r, p: pose_points_2d(sk, JointProfiles(a, r), p),
                                 in_axes=(None, 0, 0, 0)))


def pivot_steps(heel: np.ndarray, toe: np.ndarray, xp=np):
    """Per step k -> k+1: (contact-point x change, contact-point height at k); the contact point
    is the lower of heel and toe at k, the same point at both ends of the step. xp: the array
    namespace (jax.numpy where the planted default is solved)."""
    use_heel = heel[:-1, 1] < toe[:-1, 1]
    dx = xp.where(use_heel, heel[1:, 0] - heel[:-1, 0], toe[1:, 0] - toe[:-1, 0])
    return dx, xp.minimum(heel[:, 1], toe[:, 1])


def stance_sweep_m(skeleton, profile, duty: float, k: float = 1.0, n: int = 100, stride: bool = False) -> float:
    """How far back the right foot's contact point moves relative to the pelvis over phases [0, duty], the
    excursions scaled by k (scale_stride's way where stride, else scale_swing's)."""
    ks, phase = jnp.full(n, k), jnp.linspace(0.0, duty, n)
    pts = np.asarray(_pose_2d_stride(skeleton, profile, ks, phase, _toe_off_angles(profile, duty)) if stride
                     else _pose_2d(skeleton, profile, ks, phase))
    dx, _ = pivot_steps(pts[:, _IDX["R.heel"]], pts[:, _IDX["R.toe"]])
    return float(-dx.sum())


def stance_slip_m(skeleton, profile, stride_length_m: float, duty: float, n: int = 100) -> tuple[float, float]:
    """How far a profile's right stance foot is from planted when drawn over a belt without any
    pelvis shift (as the runtime and the stride figure do): (the fore-aft range of the rolling contact
    point against the belt, the range of its height), over phases [0, duty] at `stride_length_m`."""
    phase = np.linspace(0.0, duty, n)
    pts = np.asarray(_pose_2d(skeleton, profile, jnp.ones(n), jnp.asarray(phase)))
    dx, height = pivot_steps(pts[:, _IDX["R.heel"]], pts[:, _IDX["R.toe"]])
    against_belt = np.concatenate([[0.0], np.cumsum(dx + np.diff(phase) * stride_length_m)])
    return float(np.ptp(against_belt)), float(np.ptp(height))


def swing_scale(skeleton, profile, stride_length_m: float, duty: float, stride: bool = False) -> float:
    """The k of scale_swing (scale_stride where stride) whose stance sweep equals the belt's travel,
    stride_length x duty (bisection)."""
    lo, hi = 0.3, 2.5
    target = stride_length_m * duty
    for _ in range(25):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stance_sweep_m(skeleton, profile, duty, mid, stride=stride) < target else (lo, mid)
    return 0.5 * (lo + hi)


def plant_offsets(skeleton, angle_coef, root_coef, t_s: np.ndarray, phase: np.ndarray, belt_m: np.ndarray,
                  events: dict):
    """Pelvis shift (dx, dy) [time] that keeps each stance foot's contact point on the belt and, in
    each flight, lifts the pelvis on a parabola (`_flight_shift`); `place_feet` then moves the feet.

    t_s, phase, belt_m, angle_coef, root_coef: a fine time grid with the phase, the belt distance
    and the profile coefficients at each time; events: {foot: {"strike_s": [...], "toe_off_s": [...]}}
    (the true contacts).
    """
    pts = np.asarray(_pose_2d_each(skeleton, jnp.asarray(angle_coef), jnp.asarray(root_coef), jnp.asarray(phase)))
    dx, dy = np.zeros(t_s.size), np.zeros(t_s.size)
    stance = np.zeros(t_s.size, bool)
    leaves = {}                 # first sample after a stance -> the departing toe [time, (x, y)]
    for foot, ev in events.items():
        heel, toe = pts[:, _IDX[f"{foot}.heel"]], pts[:, _IDX[f"{foot}.toe"]]
        step_dx, height = pivot_steps(heel, toe)
        for on, off in zip(ev["strike_s"], ev["toe_off_s"]):
            k0, k1 = np.searchsorted(t_s, [on, off])
            if k1 - k0 < 2:
                continue
            drift = -np.diff(belt_m[k0:k1]) - step_dx[k0:k1 - 1]     # belt minus the foot's own motion
            dx[k0:k1] = np.concatenate([[0.0], np.cumsum(drift)])
            dy[k0:k1] = -height[k0:k1]
            stance[k0:k1] = True
            leaves[k1] = toe
    if stance.any() and not stance.all():
        dx[~stance] = np.interp(t_s[~stance], t_s[stance], dx[stance])
        dy[~stance] = np.interp(t_s[~stance], t_s[stance], dy[stance])
        for a, b in _runs(~stance):
            if a in leaves and b < t_s.size:
                k = slice(a - 1, b + 1)
                dy[a:b] += _flight_shift(t_s[k], pts[k, _IDX["pelvis"], 1], leaves[a][k, 1] + dy[k])
    return dx, dy


# How fast a real toe rises as it leaves the belt (the shared force trial: `toe_rise_m` below).
LIFT_OFF_VY_MPS = 0.3


def _flight_shift(t_s, pelvis_y, toe_y) -> np.ndarray:
    """What one flight adds to the straight-line pelvis height [sample], from the last stance sample to
    the next stance's first (both ends excluded from the result).

    pelvis_y: the profile's own pelvis height; toe_y: the departing toe's height with the straight-line
    shift. The pelvis's own bounce is removed and it flies a parabola, c (t - t0)(t1 - t) above the chord
    (falling at 2c), with the c that lifts the departing toe at LIFT_OFF_VY_MPS as it leaves the belt,
    held between 0 (never pulled up in flight) and g (falling at most at 2 g). Fore-aft the pelvis keeps
    the straight line (no force moves it in flight); the feet are placed by `place_feet`."""
    t0, t1 = t_s[0], t_s[-1]
    own = pelvis_y - np.interp(t_s, [t0, t1], [pelvis_y[0], pelvis_y[-1]])
    lift_vy = (toe_y[2] - own[2] - toe_y[0] + own[0]) / (t_s[2] - t_s[0])
    c = np.clip((LIFT_OFF_VY_MPS - lift_vy) / (t1 - t0), 0.0, GRAVITY_MPS2)
    return (c * (t_s - t0) * (t1 - t_s) - own)[1:-1]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index pairs of the True runs of a boolean array."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


# How long the departing toe rises at LIFT_OFF_VY_MPS after toe-off (then blending into the profile's own
# motion over BLEND_S; the real toe rises at 0.29-0.30 m/s until 20 ms after toe-off, 0.38 at 30 ms).
TAKE_OFF_S = 0.02
BLEND_S = 0.03
TOE_FLOOR_S = 0.1


def place_feet(pts: np.ndarray, t_s: np.ndarray, speed_mps: np.ndarray, events: dict) -> np.ndarray:
    """The planted runner's points [time, point, 3] with each foot leaving and meeting the belt as a real one
    and never passing through it: in swing the foot keeps SWING_CLEARANCE_M above the belt (`_clear_belt`),
    after each toe-off the toe rises as the real toe (`_lift_toe`), before each strike the landing point slows
    into the strike and meets the belt at LANDING_VX_BELT of the belt speed (`_land`). Each foot is turned
    about the ankle or moved with the knee re-solved (`_knee`): every segment keeps its length."""
    out = np.array(pts, dtype=float)
    for foot, ev in events.items():
        _clear_belt(out, foot, t_s, ev)
        for t0 in ev["toe_off_s"]:
            _lift_toe(out, foot, t_s, float(t0))
        for t1 in ev["strike_s"]:
            _land(out, foot, t_s, float(t1), float(np.interp(t1, t_s, speed_mps)))
    return out


SWING_CLEARANCE_M = 0.01
CLEAR_AWAY_S = 0.06         # the clearance holds this far from the foot's strikes and toe-offs


def _clear_belt(pts, foot, t_s, ev):
    """Lifts the swing foot (the leg moves the ankle) where its lower of heel and toe would pass below
    SWING_CLEARANCE_M, at least CLEAR_AWAY_S from its contacts, tapering to nothing over BLEND_S."""
    near = np.full(t_s.size, np.inf)
    for e in np.concatenate([ev["strike_s"], ev["toe_off_s"]]):
        near = np.minimum(near, np.abs(t_s - e))
    swing = np.ones(t_s.size, bool)
    for on, off in zip(ev["strike_s"], ev["toe_off_s"]):
        swing &= (t_s < on) | (t_s > off)
    low = np.minimum(pts[:, _IDX[f"{foot}.heel"], 1], pts[:, _IDX[f"{foot}.toe"], 1])
    need = np.where(swing, np.clip(SWING_CLEARANCE_M - low, 0.0, None), 0.0)
    half = max(1, int(round(BLEND_S / np.median(np.diff(t_s)))))
    need = np.array([need[max(0, i - half):i + half + 1].max() for i in range(need.size)])     # hold
    lift = need * _taper(near)
    k = np.flatnonzero(lift > 0)
    if k.size:
        _move_foot(pts, foot, k, np.stack([np.zeros(k.size), lift[k]], axis=-1))


def _taper(near_s):
    """0 within CLEAR_AWAY_S - BLEND_S of a contact event, a smooth step up to 1 at CLEAR_AWAY_S."""
    u = np.clip((near_s - (CLEAR_AWAY_S - BLEND_S)) / BLEND_S, 0.0, 1.0)
    return u * u * (3 - 2 * u)


def _weight(dt: np.ndarray, hold_s: float) -> np.ndarray:
    """1 within hold_s of the event, a smooth step down to 0 at hold_s + BLEND_S."""
    u = np.clip((dt - hold_s) / BLEND_S, 0.0, 1.0)
    return 1.0 - u * u * (3 - 2 * u)


def _lift_toe(pts, foot, t_s, t0):
    """The departing toe's height as the real toe's (`toe_rise_m`) from TOE_LEAD_S before the toe-off to
    TAKE_OFF_S after it, then blending into the profile's path over BLEND_S, never below the real toe's
    path until TOE_FLOOR_S (a toe does not sink back to the belt): the foot turns about the ankle (at most
    MAX_EXTRA_PLANTAR_RAD more than the profile's), and the leg moves the ankle for the rest."""
    k = np.flatnonzero((t_s > t0 - TOE_LEAD_S) & (t_s < t0 + TOE_FLOOR_S))
    if not k.size:
        return
    ankle, toe = pts[k, _IDX[f"{foot}.ankle"], :2], pts[k, _IDX[f"{foot}.toe"], :2]
    w = _weight(t_s[k] - t0, TAKE_OFF_S)
    rise = toe_rise_m(t_s[k] - t0)
    want_y = w * rise + (1 - w) * np.maximum(toe[:, 1], rise)
    r = toe - ankle
    theta = np.arctan2(r[:, 1], r[:, 0])
    s = np.clip((want_y - ankle[:, 1]) / np.linalg.norm(r, axis=1), -1.0, 1.0)
    new = np.where(np.cos(theta) >= 0, np.arcsin(s), np.pi - np.arcsin(s))
    turn = np.clip(np.angle(np.exp(1j * (new - theta))), -MAX_EXTRA_PLANTAR_RAD, MAX_EXTRA_PLANTAR_RAD)
    for p in ("toe", "heel"):
        _rotate(pts, k, _IDX[f"{foot}.{p}"], ankle, turn)
    rest = want_y - pts[k, _IDX[f"{foot}.toe"], 1]
    _move_foot(pts, foot, k, np.stack([np.zeros(k.size), rest], axis=-1))


# The real toe's rise, from the shared force trial (2.5 m/s, 78 contacts, median 5-point velocity of the virtual
# toe tip at 150 Hz: +0.05, 0.14, 0.20, 0.25, 0.28, 0.29, 0.30 m/s at -10, -5, 0, 5, 10, 15, 20 ms from the force's
# toe-off): through the same velocity estimate, a tip rising at LIFT_OFF_VY_MPS from TOE_LEAD_S before the
# toe-off gives +0.06, 0.13, 0.19, 0.25, 0.28, 0.29, 0.29 (the sole unloads while the last 20 N go).
TOE_LEAD_S = 0.0035


def toe_rise_m(dt_s):
    """The toe's height above the belt dt_s after its toe-off (0 before TOE_LEAD_S ahead of it)."""
    return LIFT_OFF_VY_MPS * np.clip(np.asarray(dt_s) + TOE_LEAD_S, 0.0, None)


MAX_EXTRA_PLANTAR_RAD = np.deg2rad(20.0)


def _move_foot(pts, foot, k, shift):
    """Moves the foot (ankle, heel, toe) of frames k by shift [n, 2], as far as the leg reaches (the
    shift shortened where the straight leg would have to stretch), and re-solves the knee (`_knee`)."""
    hip, knee, ankle = (pts[k, _IDX[f"{foot}.{p}"], :2] for p in ("hip", "knee", "ankle"))
    reach = np.linalg.norm(knee - hip, axis=1) + np.linalg.norm(ankle - knee, axis=1) - 1e-6
    shift = shift * _reachable(ankle - hip, shift, reach)[:, None]
    pts[k, _IDX[f"{foot}.knee"], :2] = _knee(hip, knee, ankle, ankle + shift)
    for p in ("ankle", "toe", "heel"):
        pts[k, _IDX[f"{foot}.{p}"], :2] += shift


def _reachable(d, shift, reach):
    """The largest lam in [0, 1] per row with |d + lam shift| <= reach (d within reach)."""
    a = np.sum(shift * shift, axis=1)
    b = 2 * np.sum(d * shift, axis=1)
    c = np.sum(d * d, axis=1) - reach ** 2
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = (-b + np.sqrt(np.clip(b * b - 4 * a * c, 0.0, None))) / (2 * a)
    return np.where(np.sum((d + shift) ** 2, axis=1) <= reach ** 2, 1.0, np.clip(np.nan_to_num(lam), 0.0, 1.0))


def _rotate(pts, k, i, centre, angle):
    d = pts[k, i, :2] - centre
    c, s = np.cos(angle), np.sin(angle)
    pts[k, i, :2] = centre + np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]], axis=-1)


# The real heel's approach, from the shared force trial (2.5 m/s, 78 contacts, median 5-point velocity against
# the belt at 150 Hz, in units of the belt speed: 1.58, 1.27, 0.95, 0.67, 0.38 at -40, -30, -20, -10, 0 ms from
# the force's strike): through the same estimate, a heel slowing linearly, LANDING_VX_BELT + LANDING_SLOWING_PER_S
# x (time to the strike), that stops on the belt at the strike gives 1.55, 1.27, 0.99, 0.67, 0.30.
LANDING_VX_BELT = 0.43
LANDING_SLOWING_PER_S = 28.1
LANDING_RAMP_S = 0.04
LANDING_DESCENT_MPS = 0.31    # the real heel at the strike: -0.31 m/s (median, same trial and estimate)
LANDING_MAX_S = 0.25
MIN_APPROACH_VX_BELT = 0.6     # the real heel: above 0.67 belt speeds until 10 ms before the strike


def _land(pts, foot, t_s, t1, speed):
    """The landing point's fore-aft path against the belt before the strike: the real heel's linear slowing
    over the last LANDING_RAMP_S, joined to the profile's own path by a cubic (`_hermite`) from the latest
    moment (LANDING_RAMP_S + BLEND_S to LANDING_MAX_S before the strike) from which the cubic stays faster than
    MIN_APPROACH_VX_BELT belt speeds, and the foot's other end faster than LANDING_VX_BELT (`_approach_margin`;
    else the one nearest to both): the foot never
    moves with the belt before it touches, and leaves the profile's path as late as it can. Within
    CLEAR_AWAY_S of the strike it comes down onto the belt no slower than LANDING_DESCENT_MPS (never from
    below it)."""
    k1 = int(np.searchsorted(t_s, t1))
    if k1 >= t_s.size or k1 < 3:
        return
    heel, toe = pts[:, _IDX[f"{foot}.heel"], :2], pts[:, _IDX[f"{foot}.toe"], :2]
    point = heel if heel[k1, 1] < toe[k1, 1] else toe
    x_belt = point[:, 0] + speed * t_s                       # against the belt (constant speed near the strike)
    v_belt = np.gradient(x_belt, t_s)
    ramp = lambda tau: x_belt[k1] - speed * (LANDING_VX_BELT * tau + 0.5 * LANDING_SLOWING_PER_S * tau ** 2)
    x_r, u_r = ramp(LANDING_RAMP_S), speed * (LANDING_VX_BELT + LANDING_SLOWING_PER_S * LANDING_RAMP_S)
    first = np.searchsorted(t_s, t1 - LANDING_MAX_S)
    last = np.searchsorted(t_s, t1 - LANDING_RAMP_S - BLEND_S)
    if last <= first:
        return
    s = np.linspace(0.0, 1.0, 21)
    other = toe if point is heel else heel
    turn_v = np.gradient(other[:, 0] - point[:, 0], t_s)      # the other end of the foot against the point
    margin = [(_approach_margin(x_belt[i], v_belt[i], x_r, u_r, t_s[i], t1 - LANDING_RAMP_S - t_s[i], s, t_s, turn_v,
                                speed), i) for i in range(first, last)]
    fast = [i for m, i in margin if m >= 0.0]
    ka = max(fast) if fast else max(margin)[1]
    w = t1 - LANDING_RAMP_S - t_s[ka]
    k = np.arange(ka + 1, k1)
    tau = t1 - t_s[k]
    early = _hermite(x_belt[ka], v_belt[ka], x_r, u_r, w, np.clip((t_s[k] - t_s[ka]) / w, 0.0, 1.0))[0]
    want = np.where(tau <= LANDING_RAMP_S, ramp(tau), early)
    up = np.where(tau <= CLEAR_AWAY_S, np.clip(LANDING_DESCENT_MPS * tau - point[k, 1], 0.0, None), 0.0)
    _move_foot(pts, foot, k, np.stack([want - x_belt[k], up], axis=-1))


def _approach_margin(x0, v0, x1, v1, t0, w, s, t_s, turn_v, speed):
    """How far the cubic from (x0, v0) at t0 to (x1, v1) w later stays above the approach's slowest: the landing
    point above MIN_APPROACH_VX_BELT belt speeds, and the foot's other end (moved with it as one piece, adding
    its own motion against the point, turn_v) above LANDING_VX_BELT, the speed it meets the belt at (a foot
    slowing into the strike is never slower before it); m/s, >= 0 where both hold."""
    v = _hermite(x0, v0, x1, v1, w, s)[1]
    other = v + np.interp(t0 + s * w, t_s, turn_v)
    return min(v.min() - MIN_APPROACH_VX_BELT * speed, other.min() - LANDING_VX_BELT * speed)


def _hermite(x0, v0, x1, v1, w, s):
    """(position, velocity) at s in [0, 1] of the cubic from (x0, v0) to (x1, v1) over w seconds."""
    p = (2 * s**3 - 3 * s**2 + 1) * x0 + (s**3 - 2 * s**2 + s) * w * v0 + (3 * s**2 - 2 * s**3) * x1 \
        + (s**3 - s**2) * w * v1
    v = ((6 * s**2 - 6 * s) * (x0 - x1)) / w + (3 * s**2 - 4 * s + 1) * v0 + (3 * s**2 - 2 * s) * v1
    return p, v


def _knee(hip, knee, ankle, moved):
    """The knee [n, 2] that keeps the thigh and shank lengths between the hip and the moved ankle, on the
    same side of the hip-ankle line as it was (the leg held straight where the ankle is out of reach)."""
    thigh = np.linalg.norm(knee - hip, axis=1)
    shank = np.linalg.norm(ankle - knee, axis=1)
    d_vec = moved - hip
    d = np.linalg.norm(d_vec, axis=1)
    e = d_vec / d[:, None]
    n = np.stack([-e[:, 1], e[:, 0]], axis=-1)
    was = ankle - hip
    side = np.sign(was[:, 0] * (knee - hip)[:, 1] - was[:, 1] * (knee - hip)[:, 0])
    a = (thigh ** 2 - shank ** 2 + d ** 2) / (2 * d)
    h = np.sqrt(np.clip(thigh ** 2 - a ** 2, 0.0, None))
    return hip + a[:, None] * e + (side * h)[:, None] * n
