"""The paper's skeleton (Fig. 3) and its forward kinematics: planar (eq 10-12) and DH (eq 7-8).

Root O is the pelvis. Segments (paper proportions): OA trunk 100; AB, AD upper arms 50;
BC, DE forearms 40; OF, OI thighs 70; FG, IJ shanks 60; GH, JK feet 20; AL head 20.
B, C, F, G, H are on the right, D, E, I, J, K on the left. gaitfit adds a heel point on
each foot and lateral half-widths for hips and shoulders, which only the 3D chain uses.

Rotation-angle chain: each segment's direction is its parent's plus a relative angle
alpha (see gaitfit.angles for how alpha relates to joint angles):

    trunk    alpha = pi/2 - trunk_lean          (from the +x axis)
    thigh    alpha = pi + hip                   (from the trunk)
    shank    alpha = -knee                      (from the thigh)
    foot     alpha = pi/2 + ankle               (from the shank)
    upper arm alpha = pi + shoulder             (from the trunk)
    forearm  alpha = elbow                      (from the upper arm)
    head     alpha = 0                          (from the trunk)
"""
from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from gaitfit import _jax  # noqa: F401
from gaitfit.angles import POSE_ANGLES
from gaitfit.checks import check_positive

SEGMENTS = ("trunk", "r_upper_arm", "r_forearm", "l_upper_arm", "l_forearm", "r_thigh",
            "r_shank", "r_foot", "l_thigh", "l_shank", "l_foot", "head")
PAPER_LENGTHS = (100.0, 50.0, 40.0, 50.0, 40.0, 70.0, 60.0, 20.0, 70.0, 60.0, 20.0, 20.0)
# gaitfit's additions, in the same proportion units
PAPER_EXTRAS = dict(hip_half_width=12.0, shoulder_half_width=18.0, heel_back=8.0, heel_down=9.0)
STANDING_HEIGHT_UNITS = 259.0  # head + trunk + thigh + shank + ankle height (heel_down)

MODEL_POINTS = ("pelvis", "neck", "head", "R.elbow", "R.wrist", "L.elbow", "L.wrist",
                "R.knee", "R.ankle", "R.toe", "L.knee", "L.ankle", "L.toe", "R.heel", "L.heel",
                "R.hip", "L.hip", "R.shoulder", "L.shoulder")
# paper letters of the model points (the heels and lateral points have none)
PAPER_POINT_LETTERS = dict(pelvis="O", neck="A", head="L", **{
    "R.elbow": "B", "R.wrist": "C", "L.elbow": "D", "L.wrist": "E", "R.knee": "F",
    "R.ankle": "G", "R.toe": "H", "L.knee": "I", "L.ankle": "J", "L.toe": "K"})
SEG = {name: i for i, name in enumerate(SEGMENTS)}
ANG = {name: i for i, name in enumerate(POSE_ANGLES)}
PT = {name: i for i, name in enumerate(MODEL_POINTS)}


class Skeleton(eqx.Module):
    """Segment lengths of one runner (metres), in SEGMENTS order, plus gaitfit's extras."""

    lengths_m: Float[Array, "segment"]
    hip_half_width_m: Float[Array, ""]
    shoulder_half_width_m: Float[Array, ""]
    heel_back_m: Float[Array, ""]
    heel_down_m: Float[Array, ""]

    def length(self, segment: str):
        return self.lengths_m[SEG[segment]]

    @property
    def leg_length_m(self):
        """Right thigh + shank (hip centre to ankle)."""
        return self.length("r_thigh") + self.length("r_shank")

    @property
    def height_m(self):
        """Standing height: head + trunk + thigh + shank + ankle height above the sole."""
        return (self.length("head") + self.length("trunk") + self.length("r_thigh")
                + self.length("r_shank") + self.heel_down_m)


def skeleton_from_lengths(lengths_m, *, hip_half_width_m, shoulder_half_width_m,
                          heel_back_m, heel_down_m) -> Skeleton:
    """A skeleton from measured lengths (metres, SEGMENTS order); rejects non-positive ones."""
    lengths = jnp.asarray(lengths_m, dtype=jnp.float64)
    if lengths.shape[-1] != len(SEGMENTS):
        raise ValueError(f"lengths_m must have {len(SEGMENTS)} entries {SEGMENTS}, got shape {lengths.shape}")
    for i, name in enumerate(SEGMENTS):
        check_positive(lengths[..., i], f"{name} length_m", "m")
    extras = dict(hip_half_width_m=hip_half_width_m, shoulder_half_width_m=shoulder_half_width_m,
                  heel_back_m=heel_back_m, heel_down_m=heel_down_m)
    for name, value in extras.items():
        check_positive(value, name, "m")
    return Skeleton(lengths, **{k: jnp.asarray(v, dtype=jnp.float64) for k, v in extras.items()})


def skeleton_from_height(height_m) -> Skeleton:
    """The paper's proportions scaled so that head + trunk + thigh + shank + ankle height = height."""
    check_positive(height_m, "height_m", "m")
    scale = jnp.asarray(height_m, dtype=jnp.float64) / STANDING_HEIGHT_UNITS
    extras = {f"{k}_m": scale * v for k, v in PAPER_EXTRAS.items()}
    return skeleton_from_lengths(scale * jnp.asarray(PAPER_LENGTHS), **extras)


def segment_directions(angles_rad: Float[Array, "11"]) -> dict:
    """Absolute direction (radians from +x, counter-clockwise) of every segment."""
    a = angles_rad
    trunk = jnp.pi / 2 - a[ANG["trunk_lean"]]
    out = {"trunk": trunk, "head": trunk}
    for side in ("r", "l"):
        thigh = trunk + jnp.pi + a[ANG[f"{side}_hip"]]
        shank = thigh - a[ANG[f"{side}_knee"]]
        upper = trunk + jnp.pi + a[ANG[f"{side}_shoulder"]]
        out |= {f"{side}_thigh": thigh, f"{side}_shank": shank,
                f"{side}_foot": shank + jnp.pi / 2 + a[ANG[f"{side}_ankle"]],
                f"{side}_upper_arm": upper, f"{side}_forearm": upper + a[ANG[f"{side}_elbow"]]}
    return out


def _unit(theta):
    return jnp.stack([jnp.cos(theta), jnp.sin(theta)], axis=-1)


def planar_points(skeleton: Skeleton, angles_rad, root_xy_m) -> Float[Array, "point 2"]:
    """Eq 10-12: sagittal (x, y) of every MODEL_POINTS entry, root O at root_xy_m."""
    d = segment_directions(angles_rad)
    L = skeleton.length
    o = jnp.asarray(root_xy_m, dtype=jnp.float64)
    neck = o + L("trunk") * _unit(d["trunk"])
    pts = {"pelvis": o, "neck": neck, "head": neck + L("head") * _unit(d["head"]),
           "R.hip": o, "L.hip": o, "R.shoulder": neck, "L.shoulder": neck}
    for side, s in (("r", "R"), ("l", "L")):
        elbow = neck + L(f"{side}_upper_arm") * _unit(d[f"{side}_upper_arm"])
        knee = o + L(f"{side}_thigh") * _unit(d[f"{side}_thigh"])
        ankle = knee + L(f"{side}_shank") * _unit(d[f"{side}_shank"])
        foot = d[f"{side}_foot"]
        heel = ankle - skeleton.heel_back_m * _unit(foot) - skeleton.heel_down_m * _unit(foot + jnp.pi / 2)
        pts |= {f"{s}.elbow": elbow,
                f"{s}.wrist": elbow + L(f"{side}_forearm") * _unit(d[f"{side}_forearm"]),
                f"{s}.knee": knee, f"{s}.ankle": ankle, f"{s}.heel": heel,
                f"{s}.toe": ankle + L(f"{side}_foot") * _unit(foot)}
    return jnp.stack([pts[name] for name in MODEL_POINTS])
