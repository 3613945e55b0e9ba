"""A humanoid skeleton for animation files (BVH, glTF), posed from the runtime's frames.

Hierarchy (roles; the bone names come from a naming convention, NAMINGS):

    hips ─ spine ─ chest ─ upper_chest ─ neck ─ head                     (end: top of head)
                                    └─ shoulder ─ upper_arm ─ forearm ─ hand   (end: hand tip), both sides
         └─ upper_leg ─ lower_leg ─ foot ─ toe   (end: toe tip)                both sides
                                       └─ heel  (end: heel)

Export axes (glTF's convention, also Mixamo's): X the runner's left, Y up, Z forward
(the running direction); right-handed. The runtime's sagittal frame (x forward, y up,
z right) maps to it by EXPORT_FROM_MODEL. Rest pose: T-pose (arms out sideways) or
A-pose (arms 45 degrees below horizontal), legs straight down, feet forward.

Where the model has a point the skeleton puts the joint there: hips at the pelvis O,
thighs at O +- hip half-width, neck at the shoulder line A (the trunk's end), the top of
the head at A + head length, shoulders (upper-arm joints) at A +- shoulder half-width,
elbow, wrist, knee, ankle, toe and heel where the planar chain has them. The model's trunk
and head are rigid and have no toe or wrist joint, so spine, chest, neck, head, toe, heel
and hand bones only split rigid segments (fractions below) and never bend.

Every frame's pose is read from the runtime's own points (segment directions of
Frame.points_m), so the chain is the runtime's, not a copy of it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitfit.errors import InputError
from gaitfit.export.humanoid_options import (
    A_POSE_DROP_DEG,
    DEFAULT_REST_POSE,
    NAMINGS,
    HumanoidOptions,
)

# Where the rigid segments are split (anthropometric placements, for the animator's eye only).
SPINE_JOINT_FRACTIONS = {"spine": 0.10, "chest": 0.35, "upper_chest": 0.65}   # of trunk length, from the pelvis
HEAD_JOINT_FRACTION = 0.35        # of the model's head segment (shoulder line to top of head): the neck
HAND_TO_FOREARM = 0.74            # hand / forearm length, Drillis & Contini proportions (0.108 H / 0.146 H)
BALL_OF_FOOT_FRACTION = 0.72      # toe joint on the heel-to-toe line, from the heel (metatarsal heads)
# runtime sagittal frame (x forward, y up, z right) -> export frame (X left, Y up, Z forward)
EXPORT_FROM_MODEL = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])

# (role, parent role); depth-first, parents first
ROLES = (("hips", None), ("spine", "hips"), ("chest", "spine"), ("upper_chest", "chest"),
         ("neck", "upper_chest"), ("head", "neck")) + tuple(
    (f"{s}_{r}", p if p == "upper_chest" else f"{s}_{p}") for s in ("r", "l") for r, p in (
        ("shoulder", "upper_chest"), ("upper_arm", "shoulder"), ("forearm", "upper_arm"), ("hand", "forearm"))) + tuple(
    (f"{s}_{r}", p if p == "hips" else f"{s}_{p}") for s in ("r", "l") for r, p in (
        ("upper_leg", "hips"), ("lower_leg", "upper_leg"), ("foot", "lower_leg"), ("toe", "foot"), ("heel", "foot")))
END_ROLES = ("head", "r_hand", "l_hand", "r_toe", "l_toe", "r_heel", "l_heel")   # roles with an end site


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def _rz(a):
    """Rotations about the model's z axis (the runner's right), one per entry of a: [n, 3, 3]."""
    a = np.asarray(a, dtype=float)
    c, s, z, o = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def arm_rest_rotation(side: str, rest_pose: str) -> np.ndarray:
    """Model-frame rotation taking an arm hanging straight down to its rest direction."""
    lift = np.deg2rad(90.0 if rest_pose == "T" else 90.0 - A_POSE_DROP_DEG)
    return _rx(-lift if side == "r" else lift)


def _up(d: float) -> np.ndarray:
    return np.array([0.0, d, 0.0])


def rest_offsets(model, rest_pose: str = DEFAULT_REST_POSE) -> dict:
    """role (or 'role/end') -> offset from the parent joint, model frame, metres (a RuntimeModel's lengths)."""
    L, f, hf = model.lengths_m, SPINE_JOINT_FRACTIONS, HEAD_JOINT_FRACTION
    out = {"hips": _up(0.0), "spine": _up(f["spine"] * L["trunk"]), "chest": _up((f["chest"] - f["spine"]) * L["trunk"]),
           "upper_chest": _up((f["upper_chest"] - f["chest"]) * L["trunk"]),
           "neck": _up((1.0 - f["upper_chest"]) * L["trunk"]), "head": _up(hf * L["head"]),
           "head/end": _up((1.0 - hf) * L["head"])}
    heel = np.array([-model.heel_back_m, -model.heel_down_m, 0.0])
    for s, z in (("r", 1.0), ("l", -1.0)):
        arm = arm_rest_rotation(s, rest_pose) @ np.array([0.0, -1.0, 0.0])
        toe = np.array([L[f"{s}_foot"], 0.0, 0.0])
        ball = heel + BALL_OF_FOOT_FRACTION * (toe - heel)
        out |= {f"{s}_shoulder": out["neck"], f"{s}_upper_arm": np.array([0.0, 0.0, z * model.shoulder_half_width_m]),
                f"{s}_forearm": L[f"{s}_upper_arm"] * arm, f"{s}_hand": L[f"{s}_forearm"] * arm,
                f"{s}_hand/end": HAND_TO_FOREARM * L[f"{s}_forearm"] * arm,
                f"{s}_upper_leg": np.array([0.0, 0.0, z * model.hip_half_width_m]), f"{s}_lower_leg": _up(-L[f"{s}_thigh"]),
                f"{s}_foot": _up(-L[f"{s}_shank"]), f"{s}_toe": ball, f"{s}_toe/end": toe - ball,
                f"{s}_heel": _up(0.0), f"{s}_heel/end": heel}
    return out


def _pt(name: str) -> int:
    from gaitfit.model.skeleton import (
        MODEL_POINTS,  # not at import: the command line's parser reads this module
    )

    return MODEL_POINTS.index(name)


def _angle(frames_pts, a: str, b: str) -> np.ndarray:
    d = frames_pts[:, _pt(b)] - frames_pts[:, _pt(a)]
    return np.arctan2(d[:, 1], d[:, 0])


def world_rotations(points_m: np.ndarray, rest_pose: str = DEFAULT_REST_POSE) -> dict:
    """role -> [frame, 3, 3] rotation from the rest pose (model frame), from the runtime's points [frame, point, 2]."""
    p = points_m
    trunk = _rz(_angle(p, "pelvis", "neck") - np.pi / 2)
    out = {r: trunk for r in ("hips", "spine", "chest", "upper_chest", "neck", "r_shoulder", "l_shoulder")}
    out["head"] = _rz(_angle(p, "neck", "head") - np.pi / 2)
    for s, S in (("r", "R"), ("l", "L")):
        down_from_rest = arm_rest_rotation(s, rest_pose).T
        foot = _rz(_angle(p, f"{S}.ankle", f"{S}.toe"))
        out |= {f"{s}_upper_arm": _rz(_angle(p, f"{S}.shoulder", f"{S}.elbow") + np.pi / 2) @ down_from_rest,
                f"{s}_forearm": _rz(_angle(p, f"{S}.elbow", f"{S}.wrist") + np.pi / 2) @ down_from_rest,
                f"{s}_upper_leg": _rz(_angle(p, f"{S}.hip", f"{S}.knee") + np.pi / 2),
                f"{s}_lower_leg": _rz(_angle(p, f"{S}.knee", f"{S}.ankle") + np.pi / 2),
                f"{s}_foot": foot, f"{s}_toe": foot, f"{s}_heel": foot}
        out[f"{s}_hand"] = out[f"{s}_forearm"]
    return out


@dataclass(frozen=True)
class HumanoidAnimation:
    """A posed humanoid in the export frame: joints in ROLES order, units per options.

    offsets[j]: rest offset from the parent; end_offsets: joint index -> end-site offset;
    root_position [frame, 3]; local_rotation [frame, joint, 3, 3] (rotation of each joint
    relative to its parent, rest pose = identity); floor_shift_m [frame]: the vertical
    shift floor contact added to the pelvis (metres, whatever the units)."""

    names: tuple
    parents: tuple
    offsets: np.ndarray
    end_offsets: dict
    root_position: np.ndarray
    local_rotation: np.ndarray
    fps: float
    floor_shift_m: np.ndarray
    foot_below_floor_m: np.ndarray
    options: HumanoidOptions

    @property
    def n_frames(self) -> int:
        return self.root_position.shape[0]


def pose_humanoid(frames, model, *, fps: float, options: HumanoidOptions | None = None) -> HumanoidAnimation:
    """The humanoid posed at every runtime Frame (a list), with floor contact if options say so
    (options: HumanoidOptions, default HumanoidOptions())."""
    from gaitfit.export.floor import floor_shift_m, swing_below_floor_m

    options = options or HumanoidOptions()
    frames = list(frames)
    if not frames:
        raise InputError("no frames to export (is the pulse log empty?)")
    if not fps > 0:
        raise InputError(f"fps must be > 0, got {fps}")
    pts = np.stack([np.asarray(f.points_m, dtype=float) for f in frames])
    shift = floor_shift_m(frames) if options.floor_contact else np.zeros(len(frames))
    W = world_rotations(pts, options.rest_pose)
    roles = [r for r, _ in ROLES]
    local = np.stack([W[r] if p is None else np.swapaxes(W[p], -1, -2) @ W[r] for r, p in ROLES], axis=1)
    M, k = EXPORT_FROM_MODEL, options.scale
    travel = np.array([f.distance_m for f in frames]) if options.root_motion == "track" else 0.0
    pelvis = pts[:, _pt("pelvis")]
    root = np.stack([pelvis[:, 0] + travel, pelvis[:, 1] + shift, np.zeros(len(frames))], -1)
    off = rest_offsets(model, options.rest_pose)
    names = NAMINGS[options.naming]
    return HumanoidAnimation(
        names=tuple(names[r] for r in roles), parents=tuple(None if p is None else roles.index(p) for _, p in ROLES),
        offsets=k * np.stack([M @ off[r] for r in roles]),
        end_offsets={roles.index(r): (names[f"{r}/end"], k * (M @ off[f"{r}/end"])) for r in END_ROLES},
        root_position=k * root @ M.T, local_rotation=M @ local @ M.T, fps=float(fps), floor_shift_m=shift,
        foot_below_floor_m=swing_below_floor_m(frames, shift), options=options)


def world_positions(anim: HumanoidAnimation) -> dict:
    """name -> [frame, 3] joint (and end-site) positions by forward kinematics of the animation itself."""
    n, J = anim.n_frames, len(anim.names)
    R, P = [None] * J, [None] * J
    for j, p in enumerate(anim.parents):
        if p is None:
            R[j], P[j] = anim.local_rotation[:, j], anim.root_position + anim.offsets[j]
        else:
            R[j], P[j] = R[p] @ anim.local_rotation[:, j], P[p] + R[p] @ anim.offsets[j]
    out = {anim.names[j]: P[j] for j in range(J)}
    for j, (name, off) in anim.end_offsets.items():
        out[name] = P[j] + R[j] @ off
    assert all(v.shape == (n, 3) for v in out.values())
    return out
