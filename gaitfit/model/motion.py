"""Motion over the gait cycle: phase, periodic joint-angle profiles, root motion, contacts.

Phase phi in [0, 1) over one stride, phi = 0 at right foot strike. Phase advances with
belt distance over stride length: d(phi) = ds / L_c(v). Each profiled joint is a
Fourier series over phase; the left side runs half a cycle after the right.
Each leg may have its own series (JointProfiles.side_delta_rad, Δ = right - left): the right
side's coefficients are shared + Δ/2, the left's shared - Δ/2, each in its own phase (its strike
at 0); Δ = None is the symmetric model, both sides one series (the nested special case).
Coefficient layout of a series with H harmonics: [c0, a1, b1, ..., aH, bH] for
c0 + sum_k a_k cos(2 pi k phi) + b_k sin(2 pi k phi).
"""
from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, ArrayLike, Float

from gaitfit import _jax  # noqa: F401
from gaitfit.model.angles import POSE_ANGLES, PROFILE_JOINTS
from gaitfit.checks import check_positive
from gaitfit.model.laws import MIN_LAW_SPEED_MPS, BodySize, GaitLaws, gait_timing
from gaitfit.model.skeleton import AnyArray, Skeleton, planar_points
from gaitfit.model.dh import dh_points

DEFAULT_HARMONICS = 4
# Default running profile (degrees; right side; phi from right foot strike), inside
# Table 1's running ranges: (mean, [(harmonic, amplitude_deg, peak_phase), ...]).
DEFAULT_PROFILE_DEG = {
    "trunk_lean": (8.0, [(2, 2.0, 0.10)]),
    "hip": (25.0, [(1, 21.0, 0.85), (2, 3.0, 0.05)]),
    "knee": (68.0, [(1, 32.0, 0.62), (2, 8.0, 0.15)]),
    "ankle": (15.0, [(1, 9.0, 0.15), (2, 4.0, 0.20)]),
    "shoulder": (0.0, [(1, 30.0, 0.35)]),
    "elbow": (105.0, [(1, 10.0, 0.35)]),
}
# Pelvis height over the stride: mean = fraction of leg length + ankle height; a dip at each mid-stance.
DEFAULT_ROOT_HEIGHT_LEG = 0.97
DEFAULT_ROOT_BOUNCE_M = 0.035
DEFAULT_ROOT_LOW_PHASE = 0.15


def fourier_basis(phase: ArrayLike, n_harmonics: int, *, xp=jnp) -> Float[AnyArray, "*phase coef"]:
    """[1, cos 2 pi phi, sin 2 pi phi, ..., cos 2 pi H phi, sin 2 pi H phi].

    xp: the array namespace (jax.numpy for the core; numpy for the runtime's per-frame path,
    the same definition without JAX dispatch)."""
    w, shift = _basis_terms(n_harmonics)
    return xp.cos(w * xp.asarray(phase, dtype=xp.float64)[..., None] - shift)


def _basis_terms(n_harmonics: int):
    """(angular frequency, phase shift) per coefficient: entry j is cos(w_j phi - shift_j), with
    sin x = cos(x - pi/2), so one cosine gives [1, cos, sin, cos 2, sin 2, ...]."""
    k = np.repeat(np.arange(n_harmonics + 1), 2)[1:]
    return 2 * np.pi * k, np.concatenate([[0.0], np.tile([0.0, np.pi / 2], n_harmonics)])


def fourier_basis_slope(phase: ArrayLike, n_harmonics: int) -> Float[Array, "*phase coef"]:
    """d fourier_basis / d phase."""
    w, shift = _basis_terms(n_harmonics)
    return -w * jnp.sin(w * jnp.asarray(phase, dtype=jnp.float64)[..., None] - shift)


@jax.custom_jvp
def fourier_series(phase: ArrayLike, coef: Float[Array, "series coef"]) -> Float[Array, "*phase series"]:
    """fourier_basis(phase) @ coef.T for coef [series, 2H+1].

    Its JVP is written out (the series is linear in coef): with many tangents at once, as in
    a Jacobian, it costs a few matrix products instead of the trigonometry per tangent."""
    return fourier_basis(phase, (coef.shape[-1] - 1) // 2) @ coef.T


@fourier_series.defjvp
def _fourier_series_jvp(primals, tangents):
    phase, coef = primals
    dphase, dcoef = tangents
    h = (coef.shape[-1] - 1) // 2
    out = fourier_basis(phase, h) @ coef.T
    slope = fourier_basis_slope(phase, h) @ coef.T
    return out, slope * jnp.asarray(dphase)[..., None] + fourier_basis(phase, h) @ jnp.swapaxes(dcoef, -1, -2)


def series_from_peaks(mean, peaks, n_harmonics: int) -> np.ndarray:
    """Coefficients of mean + sum A cos(2 pi k (phi - peak)), a readable way to write a series."""
    coef = np.zeros(2 * n_harmonics + 1)
    coef[0] = mean
    for k, amp, peak in peaks:
        coef[2 * k - 1] += amp * np.cos(2 * np.pi * k * peak)
        coef[2 * k] += amp * np.sin(2 * np.pi * k * peak)
    return coef


def _optional_array(x):
    return None if x is None else jnp.asarray(x)


class JointProfiles(eqx.Module):
    """Periodic joint angles (radians) and pelvis motion (metres) over the gait phase.

    angle_coef_rad: [joint, 2H+1], joints in PROFILE_JOINTS order, both sides' mean series
    root_coef_m:    [2, 2H+1], pelvis x (fore-aft, about 0) and y (height above the belt)
    side_delta_rad: [joint, 2H+1] right minus left series (each in its own phase), or None: a
                    symmetric runner (right = left = angle_coef_rad)
    """

    angle_coef_rad: Float[AnyArray, "joint coef"] = eqx.field(converter=jnp.asarray)
    root_coef_m: Float[AnyArray, "2 coef"] = eqx.field(converter=jnp.asarray)
    side_delta_rad: Float[AnyArray, "joint coef"] | None = eqx.field(default=None, converter=_optional_array)

    @property
    def n_harmonics(self) -> int:
        return (self.angle_coef_rad.shape[-1] - 1) // 2

    @property
    def symmetric(self) -> bool:
        return self.side_delta_rad is None

    def side_coefs(self):
        """(right, left) angle coefficients [joint, 2H+1]: shared + Δ/2 and shared - Δ/2."""
        return side_coefs(self.angle_coef_rad, self.side_delta_rad)


def side_coefs(shared, delta):
    """(right, left) = (shared + delta / 2, shared - delta / 2); delta None: both the shared (any
    array library: the runtime calls it on NumPy arrays)."""
    if delta is None:
        return shared, shared
    return shared + 0.5 * delta, shared - 0.5 * delta


SLOPE_GEARINGS = ("stride_length", "speed")   # what a speed slope's offset follows (SpeedSlope)


class StrideGearing(eqx.Module):
    """Gears a speed slope by eq 1's stride length (the profile's own laws and body)."""

    laws: GaitLaws
    body: BodySize

    def stride_length_m(self, speed_mps: ArrayLike) -> Float[Array, "*speed"]:
        """Eq 1 in metres at MIN_LAW_SPEED_MPS or faster (as the runtime evaluates it)."""
        v = jnp.maximum(jnp.asarray(speed_mps, dtype=jnp.float64), MIN_LAW_SPEED_MPS)
        return gait_timing(self.laws, v, self.body, validate=False).stride_length_m


class SpeedSlope(eqx.Module):
    """The profiles' change per m/s of belt speed about a reference speed: at speed v the joint
    angles and pelvis are those of `profile` plus an offset dv(v) times those of `slope`
    (the fit's speed-dependent profile; the runtime and keyframes replay it the same way).

    The offset (speed_offset_mps):
      gearing None:          dv = v - v_ref
      gearing StrideGearing: dv = (L_c(v) - L_c(v_ref)) / L_c(v_ref) * v_ref, eq 1's stride length
                             at v against the reference's, in m/s at the reference cadence.
    A stance foot sweeps one stride length L_c(v) back per cycle of phase, so the pose that plants
    it changes with L_c, not with v: eq 1 is not linear in v (the shared runner's local exponent
    0.89, then 0.72), and a slope geared by v that plants a foot at two speeds leaves it sliding
    between them. Both offsets agree to first order at v_ref.
    Outside [speed_min_mps, speed_max_mps] (a fitted profile: the speeds it was fitted at) the
    pose is held at the nearest end: a line fitted over 2.5-4.5 m/s says nothing about 0 m/s,
    where a stopping avatar would otherwise extrapolate it."""

    slope: JointProfiles                          # coefficients per m/s of dv (angles rad, pelvis m)
    reference_speed_mps: Float[AnyArray, ""] = eqx.field(converter=jnp.asarray)
    speed_min_mps: Float[AnyArray, ""] = eqx.field(default=-np.inf, converter=jnp.asarray)
    speed_max_mps: Float[AnyArray, ""] = eqx.field(default=np.inf, converter=jnp.asarray)
    gearing: StrideGearing | None = None

    @property
    def gearing_name(self) -> str:
        return "speed" if self.gearing is None else "stride_length"


def speed_offset_mps(slope: SpeedSlope | None, speed_mps: ArrayLike):
    """dv(v) (SpeedSlope), at v clipped to the slope's speed range (0 without a slope): the factor
    of the slope's profile at speed v."""
    if slope is None:
        return jnp.zeros_like(jnp.asarray(speed_mps, dtype=jnp.float64))
    v = jnp.clip(jnp.asarray(speed_mps, dtype=jnp.float64), slope.speed_min_mps, slope.speed_max_mps)
    v_ref = jnp.asarray(slope.reference_speed_mps, dtype=jnp.float64)
    return v - v_ref if slope.gearing is None else stride_geared_offset(v, v_ref, slope.gearing.stride_length_m)


def stride_geared_offset(speed_mps, reference_speed_mps, stride_length_m):
    """(L_c(v) - L_c(v_ref)) / L_c(v_ref) * v_ref: a stride-geared slope's offset in m/s, with
    stride_length_m(v) eq 1 in metres (any array library: the runtime calls it on floats)."""
    l_ref = stride_length_m(reference_speed_mps)
    return (stride_length_m(speed_mps) - l_ref) / l_ref * reference_speed_mps


def speed_pose(profile: JointProfiles, slope: SpeedSlope | None, phase: ArrayLike, speed_mps: ArrayLike):
    """(POSE_ANGLES [*phase, angle] rad, pelvis [*phase, 2] m) at phase phi and belt speed v (one
    speed per phase, or one for all): the profile plus (v - v_ref) x the slope's profile. The one
    definition of the speed-dependent pose (the series are linear in their coefficients)."""
    angles, root = pose_angles(profile, phase), root_position(profile, phase)
    if slope is None:
        return angles, root
    dv = jnp.broadcast_to(speed_offset_mps(slope, speed_mps), jnp.shape(phase))[..., None]
    return angles + dv * pose_angles(slope.slope, phase), root + dv * root_position(slope.slope, phase)


def default_profile(skeleton: Skeleton, n_harmonics: int = DEFAULT_HARMONICS) -> JointProfiles:
    """The default running profile for a skeleton (pelvis height from its leg and ankle height)."""
    angles = np.stack([series_from_peaks(*DEFAULT_PROFILE_DEG[j], n_harmonics) for j in PROFILE_JOINTS])
    low = DEFAULT_ROOT_LOW_PHASE
    root_y = series_from_peaks(0.0, [(2, -DEFAULT_ROOT_BOUNCE_M, low)], n_harmonics)
    root = jnp.stack([jnp.zeros(2 * n_harmonics + 1),
                      jnp.asarray(root_y).at[0].set(
        DEFAULT_ROOT_HEIGHT_LEG * skeleton.leg_length_m + skeleton.heel_down_m)])
    return JointProfiles(jnp.deg2rad(jnp.asarray(angles)), root)


def _pose_sources():
    """(side, profile joint) index of every POSE_ANGLES entry: side 0 = right series, 1 = left."""
    side, joint = [], []
    for name in POSE_ANGLES:
        s, _, j = ("r", "", name) if name == "trunk_lean" else name.partition("_")
        side.append(0 if s == "r" else 1), joint.append(PROFILE_JOINTS.index(j))
    return np.asarray(side), np.asarray(joint)


POSE_SIDE, POSE_JOINT = _pose_sources()


def angles_from_series(right: Float[AnyArray, "*phase joint"], left: Float[AnyArray, "*phase joint"], *,
                       xp=jnp) -> Float[AnyArray, "*phase pose_angle"]:
    """POSE_ANGLES from the profile series at phi (right side) and phi + 1/2 (left side)."""
    return xp.stack([right, left], axis=-2)[..., POSE_SIDE, POSE_JOINT]


def pose_angles(profile: JointProfiles, phase: ArrayLike) -> Float[Array, "*phase pose_angle"]:
    """All POSE_ANGLES (radians) at phase phi; the left side is its own series at phi + 1/2
    (the right's own, for a symmetric profile)."""
    coef_r, coef_l = profile.side_coefs()
    right = fourier_series(phase, coef_r)
    left = fourier_series(jnp.asarray(phase, dtype=jnp.float64) + 0.5, coef_l)
    return angles_from_series(right, left)


def root_position(profile: JointProfiles, phase: ArrayLike) -> Float[Array, "*phase 2"]:
    """Pelvis (x, y) in metres at phase phi, relative to the body's mean fore-aft position."""
    return fourier_series(phase, profile.root_coef_m)


def pose_points_2d(skeleton: Skeleton, profile: JointProfiles, phase: ArrayLike,
                   root_x_m: ArrayLike = 0.0) -> Float[Array, "*phase point 2"]:
    """Sagittal (x, y) of every model point at one phase (planar chain)."""
    root = root_position(profile, phase) + jnp.stack([jnp.asarray(root_x_m, dtype=jnp.float64), 0.0])
    return planar_points(skeleton, pose_angles(profile, phase), root)


def pose_points_3d(skeleton: Skeleton, profile: JointProfiles, phase: ArrayLike,
                   root_x_m: ArrayLike = 0.0) -> Float[Array, "point 3"]:
    """3D (x, y, z) of every model point at one phase (DH chain)."""
    root = root_position(profile, phase) + jnp.stack([jnp.asarray(root_x_m, dtype=jnp.float64), 0.0])
    return dh_points(skeleton, pose_angles(profile, phase), jnp.concatenate([root, jnp.zeros(1)]))


def phase_from_distance(distance_m: ArrayLike, stride_length_m: ArrayLike, phase0: ArrayLike = 0.0) -> Float[Array, "*distance"]:
    """Phase after `distance_m` of belt travel at a constant stride length (not wrapped)."""
    check_positive(stride_length_m, "stride_length_m", "m")
    return phase0 + jnp.asarray(distance_m) / stride_length_m


def phase_from_pulses(delta_s_m: ArrayLike, stride_length_m: Float[ArrayLike, " pulse"],
                      phase0: ArrayLike = 0.0) -> Float[Array, " pulse"]:
    """Phase at each pulse: phi_k = phi_0 + sum_{i<=k} delta_s / L_c(v_i); stride length per pulse."""
    check_positive(delta_s_m, "delta_s_m", "m")
    inc = delta_s_m / jnp.asarray(stride_length_m)
    return phase0 + jnp.concatenate([jnp.zeros(1), jnp.cumsum(inc[1:])])


def foot_contact(phase, duty_factor):
    """(right_on_belt, left_on_belt): the right foot is down for frac(phi) < duty, the left half a cycle later."""
    frac_r = jnp.mod(phase, 1.0)
    frac_l = jnp.mod(jnp.asarray(phase) - 0.5, 1.0)
    return frac_r < duty_factor, frac_l < duty_factor
