"""BVH motion files of the avatar: the runner's own segment lengths as OFFSETs (metres),
the render rate as frame time, every joint rotation about z (the runner's right).

Frame: x forward, y up, z right. Rest pose (all channels 0): trunk and head up, legs and
arms straight down, feet pointing forward. The root (pelvis) carries the position and
Zrotation = -trunk_lean; hip, ankle, shoulder, elbow rotations are the flexion angles,
knee rotation is -knee flexion (degrees). The root x is the travel along the virtual
track (belt distance + pelvis fore-aft) when travel=True, the treadmill-frame x otherwise.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitfit.angles import POSE_ANGLES
from gaitfit.errors import InputError
from gaitfit.io.atomic import write_atomic

ROT = "CHANNELS 3 Zrotation Xrotation Yrotation"
# joint -> (pose angle, sign) for the Zrotation channel
JOINT_ANGLES = {"Hips": ("trunk_lean", -1.0), "RightHip": ("r_hip", 1.0), "RightKnee": ("r_knee", -1.0),
                "RightAnkle": ("r_ankle", 1.0), "LeftHip": ("l_hip", 1.0), "LeftKnee": ("l_knee", -1.0),
                "LeftAnkle": ("l_ankle", 1.0), "Neck": (None, 0.0), "Head": (None, 0.0),
                "RightShoulder": ("r_shoulder", 1.0), "RightElbow": ("r_elbow", 1.0),
                "LeftShoulder": ("l_shoulder", 1.0), "LeftElbow": ("l_elbow", 1.0)}
JOINT_ORDER = ("Hips", "RightHip", "RightKnee", "RightAnkle", "LeftHip", "LeftKnee", "LeftAnkle", "Neck", "Head",
               "RightShoulder", "RightElbow", "LeftShoulder", "LeftElbow")


def bvh_offsets(model) -> dict:
    """joint (or 'joint/end') -> OFFSET (x, y, z) in metres, from a RuntimeModel's lengths."""
    L, hw, sw = model.lengths_m, model.hip_half_width_m, model.shoulder_half_width_m
    out = {"Hips": (0.0, 0.0, 0.0), "Neck": (0.0, L["trunk"], 0.0), "Head": (0.0, 0.0, 0.0),
           "Head/end": (0.0, L["head"], 0.0)}
    for side, S, z in (("r", "Right", 1.0), ("l", "Left", -1.0)):
        out |= {f"{S}Hip": (0.0, 0.0, z * hw), f"{S}Knee": (0.0, -L[f"{side}_thigh"], 0.0),
                f"{S}Ankle": (0.0, -L[f"{side}_shank"], 0.0), f"{S}Ankle/end": (L[f"{side}_foot"], 0.0, 0.0),
                f"{S}Shoulder": (0.0, 0.0, z * sw), f"{S}Elbow": (0.0, -L[f"{side}_upper_arm"], 0.0),
                f"{S}Elbow/end": (0.0, -L[f"{side}_forearm"], 0.0)}
    return out


def _off(xyz) -> str:
    return "OFFSET " + " ".join(f"{v:.6f}" for v in xyz)


def _chain(names, off, depth) -> list[str]:
    """A chain of joints, each the only child of the one before, ending in an End Site."""
    pad, name = "\t" * depth, names[0]
    lines = [f"{pad}JOINT {name}", f"{pad}{{", f"{pad}\t{_off(off[name])}", f"{pad}\t{ROT}"]
    if len(names) > 1:
        lines += _chain(names[1:], off, depth + 1)
    else:
        lines += [f"{pad}\tEnd Site", f"{pad}\t{{", f"{pad}\t\t{_off(off[name + '/end'])}", f"{pad}\t}}"]
    return lines + [f"{pad}}}"]


def format_hierarchy(model) -> str:
    off = bvh_offsets(model)
    lines = ["HIERARCHY", "ROOT Hips", "{", f"\t{_off(off['Hips'])}",
             "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"]
    lines += _chain(["RightHip", "RightKnee", "RightAnkle"], off, 1)
    lines += _chain(["LeftHip", "LeftKnee", "LeftAnkle"], off, 1)
    lines += ["\tJOINT Neck", "\t{", f"\t\t{_off(off['Neck'])}", f"\t\t{ROT}"]
    for chain in (["Head"], ["RightShoulder", "RightElbow"], ["LeftShoulder", "LeftElbow"]):
        lines += _chain(chain, off, 2)
    return "\n".join(lines + ["\t}", "}"]) + "\n"


def frame_channels(frame, *, travel: bool = True) -> list[float]:
    """One MOTION line's values, in the hierarchy's channel order."""
    a = np.rad2deg(np.asarray(frame.angles_rad))
    root = frame.points_m[0]
    x = float(root[0]) + (frame.distance_m if travel else 0.0)
    vals = [x, float(root[1]), 0.0]
    for joint in JOINT_ORDER:
        name, sign = JOINT_ANGLES[joint]
        vals += [0.0 if name is None else sign * float(a[POSE_ANGLES.index(name)]), 0.0, 0.0]
    return vals


def save_bvh(path, frames, model, *, fps: float, travel: bool = True) -> Path:
    """Write a BVH of an iterable of runtime Frames (one per render tick), atomically."""
    if not fps > 0:
        raise InputError(f"{path}: fps must be > 0, got {fps}")
    rows = [" ".join(f"{v:.6f}" for v in frame_channels(f, travel=travel)) for f in frames]
    if not rows:
        raise InputError(f"{path}: no frames to write (is the pulse log empty?)")
    text = format_hierarchy(model) + f"MOTION\nFrames: {len(rows)}\nFrame Time: {1.0 / fps:.9f}\n" + "\n".join(rows) + "\n"
    return write_atomic(path, text)
