"""The default runner's planted joint profile: the paper's laws, a stance foot that stays on the belt.

What `gaitfit replay`, the viewer, the exports and the demo draw when no fitted profile is given
(gaitfit.model.profile.paper_default_profile). The runtime draws a profile as it is, with no pelvis shift
(unlike the simulator, gaitfit.model.planting.plant_offsets), so the profile itself must carry the stance
foot back with the belt: over a stance the lower of heel and toe moves back v t_s = L duty against the
pelvis and stays at height 0. With the paper's laws L and duty change with speed (3.15 m and 0.142 at
2.5 m/s, 4.22 m and 0.176 at 4.5 m/s for the paper's 1.75 m runner), and one profile over phase plants
the foot at one stride only (gaitfit.model.planting), so the profile has a speed slope (gaitfit.model.motion.
SpeedSlope): its hip, knee and ankle series and the pelvis (fore-aft and height) are a reference
profile plus (v - v_ref) times a slope, held at the ends of PLANTED_DEFAULT_SPEEDS_LEG_PER_S.

Speeds are in leg lengths per second and the pelvis in leg lengths: with the paper's laws in the leg
normalisation the stride in leg lengths and the duty factor depend on v / leg only, and the paper's
skeleton scales with its height, so one set of constants plants every height (the range is
2.5-4.5 m/s at the default 1.75 m, and scales with the leg: 2.29-4.11 m/s at 1.60 m).

The constants were solved offline by `bench/solve_planted_default.py` (least squares, optimistix
Levenberg-Marquardt), starting from gaitfit.model.planting's planted profile retimed to the paper's duty
factor and scaled to its stance sweep (planting.retime, planting.swing_scale), against:
- at 13 speeds over the range: the stance foot's rolling contact point (planting's pivot steps, the
  lower of heel and toe) moving with the belt and at height 0 over [0, duty];
- the swing foot at least planting.SWING_CLEARANCE_M above the belt from planting.CLEAR_AWAY_S after
  toe-off to CLEAR_AWAY_S before the strike, and never below it;
- the knee and ankle above JOINT_FLOOR_DEG (no straight knee, no plantarflexion beyond a running
  toe-off's); a pull to the starting profile's course (the pelvis's fore-aft swing held closest), and
  the slope kept small (a weak prior).
The trunk, arms (gaitfit.model.motion.DEFAULT_PROFILE_DEG, inside Table 1) and the laws stay the paper's.
Where it leaves Table 1 (hip extension, plantarflexion, knee below 30 deg) and why: docs/simulation.md.
tests/cli/test_planted_default.py replays the stored constants through the runtime and checks that
they still plant the foot (contact point, gaitfit.model.contact) and clear the belt.
"""
from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from gaitfit.model.angles import PROFILE_JOINTS
from gaitfit.model.motion import DEFAULT_HARMONICS, JointProfiles, SpeedSlope, default_profile, series_from_peaks
from gaitfit.model.planting import SWING_JOINTS

# Solved by bench/solve_planted_default.py; (mean, [(harmonic, amplitude, peak phase), ...]) as DEFAULT_PROFILE_DEG.
# Leg joints at the reference speed (degrees) and their change per leg length per second (degrees per leg/s).
PLANTED_DEFAULT_DEG = {
    "hip": (17.0213, [(1, 26.6307, 0.81302), (2, 10.5545, 0.46714), (3, 4.3502, 0.13969), (4, 3.9268, 0.03121)]),
    "knee": (55.6894, [(1, 37.3646, 0.59774), (2, 9.4822, 0.24996), (3, 19.0302, 0.06851), (4, 6.4451, 0.00745)]),
    "ankle": (-22.4986, [(1, 11.8884, 0.98759), (2, 8.7208, 0.03629), (3, 7.21, 0.11187), (4, 5.7218, 0.12593)]),
}
PLANTED_DEFAULT_SLOPE_DEG = {
    "hip": (0.213, [(1, 1.6079, 0.79343), (2, 1.4152, 0.42732), (3, 1.2245, 0.05339), (4, 0.354, 0.17404)]),
    "knee": (-0.5774, [(1, 0.174, 0.52554), (2, 0.6937, 0.10425), (3, 0.7926, 0.08839), (4, 1.0543, 0.00965)]),
    "ankle": (0.6841, [(1, 0.7621, 0.877), (2, 0.9295, 0.44285), (3, 0.3641, 0.05733), (4, 1.4413, 0.16124)]),
}
# Pelvis fore-aft ("x") and height ("y"), in leg lengths, and their change per leg/s (even harmonics only:
# one pelvis for both legs, whose steps are half a stride apart).
PLANTED_DEFAULT_PELVIS_LEG = {
    "x": (0.0, [(2, 0.001702, 0.47603), (4, 0.002509, 0.16637)]),
    "y": (0.993662, [(2, 0.016757, 0.11382), (4, 0.00147, 0.12246)]),
}
PLANTED_DEFAULT_PELVIS_SLOPE_LEG = {
    "x": (0.0, [(2, 0.007241, 0.468), (4, 0.003071, 0.01336)]),
    "y": (-0.019377, [(2, 0.021179, 0.04222), (4, 0.004835, 0.15082)]),
}
PLANTED_DEFAULT_REF_SPEED_LEG_PER_S = 4.0
PLANTED_DEFAULT_SPEEDS_LEG_PER_S = (2.85, 5.15)
# Joint floors of the solve (degrees): the knee not straight, the ankle not beyond a running toe-off's
# plantarflexion (-30 deg from the sole flat on a vertical shank, which is ankle -17.8 deg in gaitfit's angles).
JOINT_FLOOR_DEG = {"knee": 3.0, "ankle": -48.0}



def pelvis_harmonics(n_harmonics: int = DEFAULT_HARMONICS) -> list[int]:
    """Indices of the pelvis series' free coefficients: the mean and the even harmonics."""
    return [0] + [i for k in range(2, n_harmonics + 1, 2) for i in (2 * k - 1, 2 * k)]


def planted_default(skeleton, n_harmonics: int = DEFAULT_HARMONICS) -> tuple[JointProfiles, SpeedSlope]:
    """(profile at the reference speed, its SpeedSlope) of the planted default for a skeleton:
    trunk and arms as gaitfit.model.motion.default_profile, leg joints and pelvis from the constants above."""
    leg = float(skeleton.leg_length_m)
    ang = np.asarray(default_profile(skeleton, n_harmonics).angle_coef_rad).copy()
    slope = np.zeros_like(ang)
    for j in SWING_JOINTS:
        ang[PROFILE_JOINTS.index(j)] = np.deg2rad(series_from_peaks(*PLANTED_DEFAULT_DEG[j], n_harmonics))
        slope[PROFILE_JOINTS.index(j)] = np.deg2rad(series_from_peaks(*PLANTED_DEFAULT_SLOPE_DEG[j], n_harmonics)) / leg
    root = np.stack([series_from_peaks(*PLANTED_DEFAULT_PELVIS_LEG[a], n_harmonics) for a in "xy"]) * leg
    root_slope = np.stack([series_from_peaks(*PLANTED_DEFAULT_PELVIS_SLOPE_LEG[a], n_harmonics) for a in "xy"])
    lo, hi = (leg * u for u in PLANTED_DEFAULT_SPEEDS_LEG_PER_S)
    return (JointProfiles(jnp.asarray(ang), jnp.asarray(root)),
            SpeedSlope(JointProfiles(jnp.asarray(slope), jnp.asarray(root_slope)),
                       leg * PLANTED_DEFAULT_REF_SPEED_LEG_PER_S, lo, hi))


def peaks_from_series(coef, digits: int = 4) -> tuple[float, list]:
    """series_from_peaks' inverse: (mean, [(harmonic, amplitude, peak phase), ...]), rounded; harmonics
    of amplitude 0 left out."""
    coef = np.asarray(coef, float)
    peaks = []
    for k in range(1, (coef.size - 1) // 2 + 1):
        a, b = coef[2 * k - 1], coef[2 * k]
        if np.hypot(a, b) > 0:
            peaks.append((k, round(float(np.hypot(a, b)), digits), round(float(np.arctan2(b, a) / (2 * np.pi * k)) % (1 / k), 5)))
    return round(float(coef[0]), digits) + 0.0, peaks
