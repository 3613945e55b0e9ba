"""Keyframes per belt pulse and the paper's L-theta interpolation (eq 13-14).

A keyframe holds the key node's horizontal displacement L (the pelvis travel along the
virtual track, metres), the pelvis height (a gaitfit addition, interpolated the same
way) and every limb rotation theta (radians, POSE_ANGLES order). Between keyframes
k0 and k1, T seconds apart, for 0 <= t <= T:

    L(t)     = L0 + (L_T - L0) * t / T          (eq 13)
    theta(t) = theta0 + (theta_T - theta0) * t / T   (eq 14)
"""
from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, ArrayLike, Float

from gaitfit import _jax  # noqa: F401
from gaitfit.checks import check_positive, check_range
from gaitfit.model.motion import JointProfiles, SpeedSlope, speed_pose


class Keyframe(eqx.Module):
    """One keyframe (fields may carry a leading keyframe axis)."""

    t_s: Float[Array, "*keyframe"]
    L_m: Float[Array, "*keyframe"]
    height_m: Float[Array, "*keyframe"]
    theta_rad: Float[Array, "*keyframe pose_angle"]
    phase: Float[Array, "*keyframe"]


def keyframe_at(profile: JointProfiles, phase: ArrayLike, distance_m: ArrayLike, t_s: ArrayLike,
                slope: SpeedSlope | None = None, speed_mps: ArrayLike = 0.0) -> Keyframe:
    """The keyframe at a phase after `distance_m` of belt travel, at time t_s (and belt speed,
    with the profile's speed slope: gaitfit.model.motion.speed_pose)."""
    theta, root = speed_pose(profile, slope, phase, speed_mps)
    return Keyframe(t_s=jnp.asarray(t_s, dtype=jnp.float64),
                    L_m=jnp.asarray(distance_m, dtype=jnp.float64) + root[..., 0],
                    height_m=root[..., 1], theta_rad=theta,
                    phase=jnp.asarray(phase, dtype=jnp.float64))


def keyframes_from_pulses(profile: JointProfiles, pulse_t_s: Float[ArrayLike, " pulse"], phase: Float[ArrayLike, " pulse"],
                          delta_s_m: ArrayLike, slope: SpeedSlope | None = None,
                          speed_mps: Float[ArrayLike, " pulse"] | None = None) -> Keyframe:
    """One keyframe per pulse: pulse k is at belt distance k * delta_s and phase phase[k] (and at
    belt speed speed_mps[k], for a profile with a speed slope)."""
    check_positive(delta_s_m, "delta_s_m", "m")
    n = jnp.asarray(pulse_t_s).shape[0]
    distance = jnp.arange(n, dtype=jnp.float64) * delta_s_m
    if slope is not None and speed_mps is None:
        raise ValueError("keyframes_from_pulses: a speed slope needs the belt speed at each pulse (speed_mps)")
    v = jnp.zeros(n) if speed_mps is None else jnp.asarray(speed_mps, dtype=jnp.float64)
    return jax.vmap(lambda p, s, t, u: keyframe_at(profile, p, s, t, slope, u))(phase, distance, pulse_t_s, v)


def lt_interpolate(k0: Keyframe, k1: Keyframe, t_s: ArrayLike) -> Keyframe:
    """Eq 13-14 at time t_s with 0 <= t_s - k0.t_s <= T = k1.t_s - k0.t_s."""
    T = k1.t_s - k0.t_s
    check_positive(T, "keyframe interval T_s", "s")
    u = (jnp.asarray(t_s) - k0.t_s) / T
    check_range(u, "t/T (time inside the keyframe interval)", lo=0.0, hi=1.0)
    return _lerp(k0, k1, u, t_s)


def lt_lerp(x0, x1, u):
    """Eq 13-14 for one quantity: x(t) = x0 + (x_T - x0) * t / T with u = t / T (any array library)."""
    return x0 + (x1 - x0) * u


def _lerp(k0: Keyframe, k1: Keyframe, u, t_s) -> Keyframe:
    return Keyframe(t_s=jnp.asarray(t_s, dtype=jnp.float64), L_m=lt_lerp(k0.L_m, k1.L_m, u),
                    height_m=lt_lerp(k0.height_m, k1.height_m, u),
                    theta_rad=lt_lerp(k0.theta_rad, k1.theta_rad, u[..., None]), phase=lt_lerp(k0.phase, k1.phase, u))


def keyframes_per_stride_delta_s(stride_length_m, keyframes_per_stride: int):
    """The paper's choice of delta_s: one stride's distance over the keyframes in it."""
    check_positive(stride_length_m, "stride_length_m", "m")
    if keyframes_per_stride < 1:
        raise ValueError(f"keyframes_per_stride = {keyframes_per_stride}; expected an integer >= 1")
    return stride_length_m / keyframes_per_stride
