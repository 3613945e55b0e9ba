"""The running-biomechanics numbers of a profile, per leg: the knee at strike, at its stance peak,
over loading response and at its swing peak, the ankle's stance excursion and the foot strike angle.

Each leg in its own phase (its strike at 0, its toe-off at the duty factor, eq 3 / eq 2):
    knee_strike_deg             knee flexion at strike
    knee_stance_peak_deg        its maximum over stance [0, duty)
    knee_loading_mean_deg       its mean over 8-22 % of the cycle (loading response)
    knee_swing_peak_deg         its maximum over swing [duty, 1)
    ankle_stance_excursion_deg  max - min of the ankle angle over stance
    foot_strike_angle_deg       the foot's sagittal axis at strike against the same axis at
                                mid-stance (duty / 2), positive toe up (Altman & Davis 2012,
                                "Gait Posture" 35: 298-300, against standing; mid-stance is
                                the flat foot a treadmill trial has without a standing trial)
The foot axis is the foot link (ankle to toe): the heel-to-toe line differs from it by a
constant angle of the skeleton, which the difference cancels.
Foot strike pattern by Altman & Davis's thresholds: rearfoot above 8.0 deg, forefoot below
-1.6 deg, midfoot between.
Pure JAX, differentiable in the profile's coefficients (the fit's delta method uses it).
"""
from __future__ import annotations

import jax.numpy as jnp

from gaitfit import _jax  # noqa: F401
from gaitfit.model.motion import JointProfiles, SpeedSlope, speed_pose
from gaitfit.model.skeleton import ANG, segment_directions

SIDE_FEATURES = ("knee_strike_deg", "knee_stance_peak_deg", "knee_loading_mean_deg", "knee_swing_peak_deg",
                 "ankle_stance_excursion_deg", "foot_strike_angle_deg")
SIDE_NAMES = ("right", "left")
LOADING_PHASES = (0.08, 0.22)          # of the cycle: loading response
REARFOOT_MIN_DEG = 8.0                 # Altman & Davis 2012
FOREFOOT_MAX_DEG = -1.6
N_PHASES = 400                         # grid of each leg's own phase for the peaks


def strike_pattern(foot_strike_angle_deg: float) -> str:
    """rearfoot / midfoot / forefoot from the foot strike angle (Altman & Davis 2012)."""
    if foot_strike_angle_deg > REARFOOT_MIN_DEG:
        return "rearfoot"
    return "forefoot" if foot_strike_angle_deg < FOREFOOT_MAX_DEG else "midfoot"


def _one_side(angles, side: str, grid, duty):
    """SIDE_FEATURES (radians) of one leg from POSE_ANGLES over its own phase grid."""
    knee, ankle = angles[:, ANG[f"{side}_knee"]], angles[:, ANG[f"{side}_ankle"]]
    foot = segment_directions(angles)[f"{side}_foot"]
    stance = grid < duty
    loading = (grid >= LOADING_PHASES[0]) & (grid <= LOADING_PHASES[1])
    masked = lambda x, m, fill: jnp.where(m, x, fill)
    mid_foot = jnp.interp(0.5 * duty, grid, foot)
    fsa = jnp.mod(foot[0] - mid_foot + jnp.pi, 2 * jnp.pi) - jnp.pi
    return jnp.stack([knee[0], jnp.max(masked(knee, stance, -jnp.inf)),
                      jnp.sum(masked(knee, loading, 0.0)) / jnp.sum(loading.astype(knee.dtype)),
                      jnp.max(masked(knee, ~stance, -jnp.inf)),
                      jnp.max(masked(ankle, stance, -jnp.inf)) - jnp.min(masked(ankle, stance, jnp.inf)), fsa])


def side_features(profile: JointProfiles, slope: SpeedSlope | None, duty_factor, speed_mps):
    """[side (SIDE_NAMES), SIDE_FEATURES] in degrees at one belt speed and duty factor."""
    grid = jnp.arange(N_PHASES, dtype=jnp.float64) / N_PHASES
    right, _ = speed_pose(profile, slope, grid, speed_mps)
    left, _ = speed_pose(profile, slope, grid + 0.5, speed_mps)      # the left strikes at phi = 1/2
    return jnp.rad2deg(jnp.stack([_one_side(right, "r", grid, duty_factor), _one_side(left, "l", grid, duty_factor)]))
