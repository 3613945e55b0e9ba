"""The paper's skeleton (Fig. 3) and its forward kinematics: planar (eq 10-12) and DH (eq 7-8).

Root O is the pelvis. Segments (paper proportions): OA trunk 100; AB, AD upper arms 50;
BC, DE forearms 40; OF, OI thighs 70; FG, IJ shanks 60; GH, JK feet 20; AL head 20.
B, C, F, G, H are on the right, D, E, I, J, K on the left. gaitfit adds a heel point on
each foot and lateral half-widths for hips and shoulders, which only the 3D chain uses.

Rotation-angle chain: each segment's direction is its parent's plus a relative angle
alpha (see gaitfit.model.angles for how alpha relates to joint angles):

    trunk    alpha = pi/2 - trunk_lean          (from the +x axis)
    thigh    alpha = pi + hip                   (from the trunk)
    shank    alpha = -knee                      (from the thigh)
    foot     alpha = pi/2 + ankle               (from the shank)
    upper arm alpha = pi + shoulder             (from the trunk)
    forearm  alpha = elbow                      (from the upper arm)
    head     alpha = 0                          (from the trunk)
"""
from __future__ import annotations

import math

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from gaitfit import _jax  # noqa: F401
from gaitfit.model.angles import POSE_ANGLES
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
AnyArray = Array | np.ndarray     # what the core's containers accept (stored as JAX arrays)
ANG = {name: i for i, name in enumerate(POSE_ANGLES)}
PT = {name: i for i, name in enumerate(MODEL_POINTS)}


class Skeleton(eqx.Module):
    """Segment lengths of one runner (metres), in SEGMENTS order, plus gaitfit's extras."""

    lengths_m: Float[AnyArray, " segment"] = eqx.field(converter=jnp.asarray)
    hip_half_width_m: Float[AnyArray, ""] = eqx.field(converter=jnp.asarray)
    shoulder_half_width_m: Float[AnyArray, ""] = eqx.field(converter=jnp.asarray)
    heel_back_m: Float[AnyArray, ""] = eqx.field(converter=jnp.asarray)
    heel_down_m: Float[AnyArray, ""] = eqx.field(converter=jnp.asarray)

    def length(self, segment: str):
        return self.lengths_m[SEG[segment]]

    @property
    def leg_length_m(self):
        """Thigh + shank (hip centre to ankle), the mean of the two legs (each leg may have its own)."""
        right, left = self.length("r_thigh") + self.length("r_shank"), self.length("l_thigh") + self.length("l_shank")
        return 0.5 * (right + left)      # exactly either leg's where they are equal

    @property
    def height_m(self):
        """Standing height: head + trunk + thigh + shank (the legs' mean) + ankle height above the sole."""
        return self.length("head") + self.length("trunk") + self.leg_length_m + self.heel_down_m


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


def _links():
    """The chain as data. Each link: (name, parent link, constant rad, pose angle, sign, length key):
    direction = parent's + constant + sign * angle (the alphas above, from +x for the trunk);
    the heel's two offsets from the ankle are links along the foot (backwards) and across it."""
    rows = [("trunk", None, math.pi / 2, "trunk_lean", -1.0, "trunk"), ("head", "trunk", 0.0, None, 0.0, "head")]
    for s in ("r", "l"):
        rows += [(f"{s}_thigh", "trunk", math.pi, f"{s}_hip", 1.0, f"{s}_thigh"),
                 (f"{s}_shank", f"{s}_thigh", 0.0, f"{s}_knee", -1.0, f"{s}_shank"),
                 (f"{s}_foot", f"{s}_shank", math.pi / 2, f"{s}_ankle", 1.0, f"{s}_foot"),
                 (f"{s}_heel_back", f"{s}_foot", math.pi, None, 0.0, "heel_back"),
                 (f"{s}_heel_down", f"{s}_foot", -math.pi / 2, None, 0.0, "heel_down"),
                 (f"{s}_upper_arm", "trunk", math.pi, f"{s}_shoulder", 1.0, f"{s}_upper_arm"),
                 (f"{s}_forearm", f"{s}_upper_arm", 0.0, f"{s}_elbow", 1.0, f"{s}_forearm")]
    return rows


def _link_matrices():
    """(names, C, A, PATH, length keys): directions = C + A @ angles; points = root + PATH @ (L u)."""
    rows = _links()
    names = [r[0] for r in rows]
    C, A = np.zeros(len(rows)), np.zeros((len(rows), len(POSE_ANGLES)))
    for i, (_, parent, const, angle, sign, _) in enumerate(rows):
        if parent is not None:
            j = names.index(parent)
            C[i], A[i] = C[j], A[j]
        C[i] += const
        if angle is not None:
            A[i, ANG[angle]] += sign
    ends = {"neck": ["trunk"], "head": ["trunk", "head"]}
    for s, S in (("r", "R"), ("l", "L")):
        ends |= {f"{S}.shoulder": ["trunk"], f"{S}.knee": [f"{s}_thigh"], f"{S}.ankle": [f"{s}_thigh", f"{s}_shank"],
                 f"{S}.toe": [f"{s}_thigh", f"{s}_shank", f"{s}_foot"],
                 f"{S}.heel": [f"{s}_thigh", f"{s}_shank", f"{s}_heel_back", f"{s}_heel_down"],
                 f"{S}.elbow": ["trunk", f"{s}_upper_arm"], f"{S}.wrist": ["trunk", f"{s}_upper_arm", f"{s}_forearm"]}
    path = np.zeros((len(MODEL_POINTS), len(rows)))
    for k, point in enumerate(MODEL_POINTS):
        for link in ends.get(point, []):       # pelvis and hips: the root itself
            path[k, names.index(link)] = 1.0
    return tuple(names), C, A, path, tuple(r[5] for r in rows)


LINKS, LINK_CONST_RAD, LINK_ANGLES, POINT_PATHS, LINK_LENGTH_KEYS = _link_matrices()


def link_lengths(skeleton: Skeleton) -> Float[Array, " link"]:
    """Length of every link (LINKS order), metres."""
    extra = {"heel_back": skeleton.heel_back_m, "heel_down": skeleton.heel_down_m}
    return jnp.stack([extra[k] if k in extra else skeleton.lengths_m[SEG[k]] for k in LINK_LENGTH_KEYS])


def segment_directions(angles_rad: Float[Array, "*pose pose_angle"]) -> dict:
    """Absolute direction (radians from +x, counter-clockwise) of every link."""
    d = LINK_CONST_RAD + jnp.asarray(angles_rad) @ LINK_ANGLES.T
    return {name: d[..., i] for i, name in enumerate(LINKS)}


def planar_points(skeleton: Skeleton, angles_rad: Float[Array, "*pose pose_angle"],
                  root_xy_m: Float[Array, "*pose 2"]) -> Float[Array, "*pose point 2"]:
    """Eq 10-12: sagittal (x, y) of every MODEL_POINTS entry, root O at root_xy_m."""
    return chain_points(link_lengths(skeleton), angles_rad, root_xy_m)


def chain_points(link_lengths_m, angles_rad, root_xy_m, *, xp=jnp):
    """The rotation-angle chain itself, as three array operations: link directions linear in the
    angles, unit vectors, and each point the root plus the links on its path. xp: jax.numpy in the
    core; numpy in the runtime's per-frame path (one definition, two backends)."""
    d = LINK_CONST_RAD + angles_rad @ LINK_ANGLES.T                        # [..., link]
    steps = link_lengths_m[..., None] * xp.stack([xp.cos(d), xp.sin(d)], axis=-1)   # [..., link, 2]
    return xp.asarray(root_xy_m, dtype=xp.float64)[..., None, :] + POINT_PATHS @ steps
