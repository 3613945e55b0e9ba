"""The Denavit-Hartenberg chain (eq 7-8) of the skeleton, in 3D.

A_i(theta, d, a, twist) = Rot_z(theta) Trans_z(d) Trans_x(a) Rot_x(twist); T_n = A_1 ... A_n.
All joint axes are the body's lateral axis (+z, the runner's right), so every twist is 0
and the sagittal (x, y) of each point equals the planar chain (gaitfit.model.skeleton); the
hips and shoulders sit at +-half-width along z through the first link's offset d.
This module is written independently of the planar chain so that each checks the other.
"""
from __future__ import annotations

import jax.numpy as jnp

from gaitfit import _jax  # noqa: F401
from gaitfit.model.skeleton import ANG, MODEL_POINTS, Skeleton


def dh_transform(theta, d, a, twist=0.0):
    """Eq 7: the 4x4 homogeneous transform of one link."""
    ct, st = jnp.cos(theta), jnp.sin(theta)
    ca, sa = jnp.cos(twist), jnp.sin(twist)
    zero, one = jnp.zeros_like(ct), jnp.ones_like(ct)
    return jnp.stack([
        jnp.stack([ct, -st * ca, st * sa, a * ct]),
        jnp.stack([st, ct * ca, -ct * sa, a * st]),
        jnp.stack([zero, sa * one, ca * one, d * one]),
        jnp.stack([zero, zero, zero, one]),
    ])


def _origin(T):
    return T[:3, 3]


def _translation(xyz):
    return jnp.eye(4).at[:3, 3].set(xyz)


def _limb(T_base, links):
    """Eq 8 along one limb: returns the frame after each link."""
    frames, T = [], T_base
    for theta, d, a in links:
        T = T @ dh_transform(theta, d, a)
        frames.append(T)
    return frames


def dh_points(skeleton: Skeleton, angles_rad, root_xyz_m) -> jnp.ndarray:
    """3D position of every MODEL_POINTS entry (x forward, y up, z right), root O at root_xyz_m."""
    a, L = angles_rad, skeleton.length
    base = _translation(jnp.asarray(root_xyz_m, dtype=jnp.float64))
    trunk_dir = base @ dh_transform(jnp.pi / 2 - a[ANG["trunk_lean"]], 0.0, 0.0)
    (neck_f,) = _limb(trunk_dir, [(0.0, 0.0, L("trunk"))])
    (head_f,) = _limb(neck_f, [(0.0, 0.0, L("head"))])
    pts = {"pelvis": _origin(base), "neck": _origin(neck_f), "head": _origin(head_f)}
    for side, s, sign in (("r", "R", 1.0), ("l", "L", -1.0)):
        w_hip, w_sh = sign * skeleton.hip_half_width_m, sign * skeleton.shoulder_half_width_m
        knee_f, ankle_f, toe_f = _limb(trunk_dir, [
            (jnp.pi + a[ANG[f"{side}_hip"]], w_hip, L(f"{side}_thigh")),
            (-a[ANG[f"{side}_knee"]], 0.0, L(f"{side}_shank")),
            (jnp.pi / 2 + a[ANG[f"{side}_ankle"]], 0.0, L(f"{side}_foot"))])
        foot_frame = ankle_f @ dh_transform(jnp.pi / 2 + a[ANG[f"{side}_ankle"]], 0.0, 0.0)
        heel = foot_frame @ jnp.stack([-skeleton.heel_back_m, -skeleton.heel_down_m, 0.0, 1.0])
        elbow_f, wrist_f = _limb(neck_f, [
            (jnp.pi + a[ANG[f"{side}_shoulder"]], w_sh, L(f"{side}_upper_arm")),
            (a[ANG[f"{side}_elbow"]], 0.0, L(f"{side}_forearm"))])
        pts |= {f"{s}.knee": _origin(knee_f), f"{s}.ankle": _origin(ankle_f), f"{s}.toe": _origin(toe_f),
                f"{s}.heel": heel[:3], f"{s}.elbow": _origin(elbow_f), f"{s}.wrist": _origin(wrist_f),
                f"{s}.hip": _origin(trunk_dir) + jnp.array([0.0, 0.0, 1.0]) * w_hip,
                f"{s}.shoulder": _origin(neck_f) + jnp.array([0.0, 0.0, 1.0]) * w_sh}
    return jnp.stack([pts[name] for name in MODEL_POINTS])
