"""A planted stance foot for the simulated runner.

On a treadmill the stance foot moves back with the belt: over a stance of t_s at speed v
its contact point travels v t_s = L duty, and the leg joints must sweep the foot that far
behind the hip. With one joint-angle profile over phase, the foot moves back at a fixed
distance per phase, so only one stride length L plants it; real runners lengthen the
stride by larger joint excursions. The simulator therefore scales the leg joints'
excursions (hip, knee, ankle about their means; `scale_swing`) at each speed until the
stance sweep equals the belt's travel (`swing_scale`), starting from a profile designed
to plant the foot (`planted_profile`). `plant_offsets` removes what is left: during each
stance the pelvis is shifted so the lower of heel and toe stays on the belt at y = 0 and
moves with it (rolling from heel to toe, no sliding). Through each flight the shift lifts the
departing toe off the belt as a real toe leaves it and brings the landing foot onto the belt
moving against it as a real heel does (`_flight_shift`). See docs/simulation.md.
"""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from gaitfit.angles import PROFILE_JOINTS
from gaitfit.motion import DEFAULT_HARMONICS, JointProfiles, default_profile, fourier_basis, pose_points_2d, \
    series_from_peaks
from gaitfit.skeleton import MODEL_POINTS

# Leg profile solved for (docs/simulation.md) so that the typical runner (TYPICAL_RUNNER_LAWS at
# 3 m/s, the paper's proportions) keeps its stance foot on the belt: the lower of heel and toe stays
# within 6 mm of the belt and moves with it to 0.3 mm over a stance, the swing foot clears the belt
# by 3 cm, and the angles follow running's usual course (hip 30 deg at strike, -12 at toe-off; knee
# 20/42/18 at strike/mid-stance/toe-off, ~110 in swing; ankle about -18 at toe-off). It leaves
# Table 1's running ranges, which have no hip extension, no plantarflexion and no knee below 30 deg:
# with those the foot cannot travel back the ~0.75 m a 3 m/s stance needs (the default profile,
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


# The duty factor PLANTED_PROFILE_DEG was solved at (the typical runner at 3 m/s): its foot leaves the belt there.
DESIGN_DUTY_FACTOR = 0.345
_RETIME_SAMPLES = 256


def retime(profile: JointProfiles, duty: float) -> JointProfiles:
    """The profile with its toe-off moved from DESIGN_DUTY_FACTOR to `duty`: a smooth phase warp
    w(phi) = phi + e sin(2 pi phi) with w(duty) = DESIGN_DUTY_FACTOR, projected back on the Fourier basis."""
    e = (DESIGN_DUTY_FACTOR - duty) / np.sin(2 * np.pi * duty)
    phi = np.arange(_RETIME_SAMPLES) / _RETIME_SAMPLES
    basis = np.asarray(fourier_basis(phi, profile.n_harmonics))
    warped = np.asarray(fourier_basis(phi + e * np.sin(2 * np.pi * phi), profile.n_harmonics))
    coef = lambda c: np.linalg.lstsq(basis, warped @ np.asarray(c).T, rcond=None)[0].T
    return JointProfiles(jnp.asarray(coef(profile.angle_coef_rad)), jnp.asarray(coef(profile.root_coef_m)))


def planted_at(skeleton, profile, stride_length_m: float, duty: float) -> tuple[JointProfiles, float]:
    """The runner's profile at one speed: retimed to its duty factor, leg excursions scaled so the
    stance sweep equals the belt's travel; returns (profile, scale)."""
    timed = retime(profile, duty)
    k = swing_scale(skeleton, timed, stride_length_m, duty)
    return scale_swing(timed, k), k


_pose_2d = jax.jit(jax.vmap(lambda sk, pr, k, p: pose_points_2d(sk, scale_swing(pr, k), p), in_axes=(None, None, 0, 0)))
_pose_2d_each = jax.jit(jax.vmap(lambda sk, a, r, p: pose_points_2d(sk, JointProfiles(a, r), p),
                                 in_axes=(None, 0, 0, 0)))


def _pivot_steps(heel: np.ndarray, toe: np.ndarray):
    """Per step k -> k+1: (contact-point x change, contact-point height at k); the contact point
    is the lower of heel and toe at k, the same point at both ends of the step."""
    use_heel = heel[:-1, 1] < toe[:-1, 1]
    dx = np.where(use_heel, heel[1:, 0] - heel[:-1, 0], toe[1:, 0] - toe[:-1, 0])
    return dx, np.minimum(heel[:, 1], toe[:, 1])


def stance_sweep_m(skeleton, profile, duty: float, k: float = 1.0, n: int = 100) -> float:
    """How far back the right foot's contact point moves relative to the pelvis over phases [0, duty]."""
    pts = np.asarray(_pose_2d(skeleton, profile, jnp.full(n, k), jnp.linspace(0.0, duty, n)))
    dx, _ = _pivot_steps(pts[:, _IDX["R.heel"]], pts[:, _IDX["R.toe"]])
    return float(-dx.sum())


def stance_slip_m(skeleton, profile, stride_length_m: float, duty: float, n: int = 100) -> tuple[float, float]:
    """How far a profile's right stance foot is from planted when drawn over a belt without any
    pelvis shift (as the runtime and the stride figure do): (the fore-aft range of the rolling contact
    point against the belt, the range of its height), over phases [0, duty] at `stride_length_m`."""
    phase = np.linspace(0.0, duty, n)
    pts = np.asarray(_pose_2d(skeleton, profile, jnp.ones(n), jnp.asarray(phase)))
    dx, height = _pivot_steps(pts[:, _IDX["R.heel"]], pts[:, _IDX["R.toe"]])
    against_belt = np.concatenate([[0.0], np.cumsum(dx + np.diff(phase) * stride_length_m)])
    return float(np.ptp(against_belt)), float(np.ptp(height))


def swing_scale(skeleton, profile, stride_length_m: float, duty: float) -> float:
    """The k of scale_swing whose stance sweep equals the belt's travel, stride_length x duty (bisection)."""
    lo, hi = 0.3, 2.5
    target = stride_length_m * duty
    for _ in range(25):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stance_sweep_m(skeleton, profile, duty, mid) < target else (lo, mid)
    return 0.5 * (lo + hi)


def plant_offsets(skeleton, angle_coef, root_coef, t_s: np.ndarray, phase: np.ndarray, belt_m: np.ndarray,
                  events: dict):
    """Pelvis shift (dx, dy) [time] that keeps each stance foot's contact point on the belt, lifts it
    off at toe-off and lands the next foot as a real runner's (`_flight_shift`).

    t_s, phase, belt_m, angle_coef, root_coef: a fine time grid with the phase, the belt distance
    and the profile coefficients at each time; events: {foot: {"strike_s": [...], "toe_off_s": [...]}}
    (the true contacts).
    """
    pts = np.asarray(_pose_2d_each(skeleton, jnp.asarray(angle_coef), jnp.asarray(root_coef), jnp.asarray(phase)))
    dx, dy = np.zeros(t_s.size), np.zeros(t_s.size)
    stance = np.zeros(t_s.size, bool)
    leaves, lands = {}, {}      # first sample after / of a stance -> the departing toe / landing point [time, (x, y)]
    for foot, ev in events.items():
        heel, toe = pts[:, _IDX[f"{foot}.heel"]], pts[:, _IDX[f"{foot}.toe"]]
        step_dx, height = _pivot_steps(heel, toe)
        for on, off in zip(ev["strike_s"], ev["toe_off_s"]):
            k0, k1 = np.searchsorted(t_s, [on, off])
            if k1 - k0 < 2:
                continue
            drift = -np.diff(belt_m[k0:k1]) - step_dx[k0:k1 - 1]     # belt minus the foot's own motion
            dx[k0:k1] = np.concatenate([[0.0], np.cumsum(drift)])
            dy[k0:k1] = -height[k0:k1]
            stance[k0:k1] = True
            leaves[k1] = toe
            lands[k0] = heel if heel[k0, 1] < toe[k0, 1] else toe
    if stance.any() and not stance.all():
        dx[~stance] = np.interp(t_s[~stance], t_s[stance], dx[stance])
        dy[~stance] = np.interp(t_s[~stance], t_s[stance], dy[stance])
        for a, b in _runs(~stance):
            if a in leaves and b in lands:
                k = slice(a - 1, b + 1)
                shift = np.stack([dx[k], dy[k]], axis=-1)
                add = _flight_shift(t_s[k], belt_m[k], pts[k, _IDX["pelvis"], 1], leaves[a][k] + shift,
                                    lands[b][k] + shift)
                dx[a:b] += add[:, 0]
                dy[a:b] += add[:, 1]
    return dx, dy


# How a real foot leaves and meets the belt, from the shared force trial (2.5 m/s; median of 78
# contacts against the vertical force, 20 N): the virtual toe tip rises at 0.21 m/s at toe-off and
# 0.29 m/s 10-20 ms after it; at the strike the heel still moves forward against the belt at 0.95 m/s,
# 0.38 of the belt speed.
LIFT_OFF_VY_MPS = 0.3
LANDING_VX_BELT = 0.38


def _flight_shift(t_s, belt_m, pelvis_y, toe, contact) -> np.ndarray:
    """What one flight adds to the straight-line pelvis shift [sample, (x, y)], from the last stance
    sample to the next stance's first (both ends excluded from the result).

    pelvis_y: the profile's own pelvis height; toe: the departing toe and contact: the landing foot's
    contact point [sample, (x, y)] with the straight-line shift. Height: the pelvis's own bounce is
    removed and it flies a parabola, c (t - t0)(t1 - t) above the chord (falling at 2c), with the c
    that lifts the departing toe at LIFT_OFF_VY_MPS as it leaves the belt, held between 0 (never
    pulled up in flight) and g (falling at most at 2 g). Fore-aft: a cubic (t - t0)^2 (t1 - t), which
    leaves the take-off alone, brings the landing point onto the belt moving forward against it at
    LANDING_VX_BELT times the belt speed."""
    t0, t1 = t_s[0], t_s[-1]
    fall = (t_s - t0) ** 2 * (t1 - t_s) / (t1 - t0) ** 2
    own = pelvis_y - np.interp(t_s, [t0, t1], [pelvis_y[0], pelvis_y[-1]])
    slope = lambda y, i, j: (y[j] - y[i]) / (t_s[j] - t_s[i])
    belt_mps = slope(belt_m, -3, -1)
    lift_vy = slope(toe[:, 1] - own, 0, 2)
    land_vx = slope(contact[:, 0], -3, -1) + belt_mps
    c = np.clip((LIFT_OFF_VY_MPS - lift_vy) / (t1 - t0), 0.0, GRAVITY_MPS2)
    y = c * (t_s - t0) * (t1 - t_s) - own
    x = (land_vx - LANDING_VX_BELT * belt_mps) * fall
    return np.stack([x, y], axis=-1)[1:-1]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index pairs of the True runs of a boolean array."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))
