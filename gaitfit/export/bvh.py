"""BVH motion files of the avatar: the humanoid skeleton of gaitfit.export.humanoid.

Axes X the runner's left, Y up, Z forward; units metres or centimetres; frame time =
1 / render rate; rest pose (all rotation channels 0) T- or A-pose. The root (Hips) has
position + rotation channels, every other joint three rotation channels. Each joint's
channel order is chosen per file among the six Euler orders so that its middle angle stays
farthest from +-90 degrees (gimbal lock): e.g. a knee is a rotation about X and gets X
first or last, a T-pose elbow one about Y. End Sites: top of head, hand tips, toe tips
and heels (the heel is a joint at the ankle whose End Site is the model's heel point).
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError
from gaitfit.atomic import write_atomic
from gaitfit.export.humanoid import HumanoidAnimation

EULER_ORDERS = ("ZXY", "ZYX", "XYZ", "XZY", "YXZ", "YZX")   # preference order among equally safe ones
ROOT_POSITION = "Xposition Yposition Zposition"


def euler_channels_deg(R: np.ndarray) -> tuple[str, np.ndarray]:
    """[frame, 3, 3] rotations -> (order, [frame, 3] degrees, unwrapped), R = R_a R_b R_c for order 'abc'."""
    from scipy.spatial.transform import Rotation

    rot = Rotation.from_matrix(R)
    best, best_margin, best_angles = None, -1.0, None
    for order in EULER_ORDERS:
        with warnings.catch_warnings():            # an order at gimbal lock is only a candidate, and loses
            warnings.simplefilter("ignore", UserWarning)
            angles = rot.as_euler(order)           # intrinsic: R = R_order[0] R_order[1] R_order[2]
        margin = float(np.round(np.pi / 2 - np.abs(angles[:, 1]).max(), 9))
        if margin > best_margin:
            best, best_margin, best_angles = order, margin, angles
    return best, np.rad2deg(np.unwrap(best_angles, axis=0))


def _channels(order: str) -> str:
    return " ".join(f"{a}rotation" for a in order)


def _off(xyz) -> str:
    return "OFFSET " + " ".join(f"{v:.6f}" for v in xyz)


def format_hierarchy(anim: HumanoidAnimation, orders: list[str]) -> tuple[str, list[int]]:
    """The HIERARCHY text and the joints in the order it lists them (the MOTION columns' order)."""
    children = {j: [k for k, p in enumerate(anim.parents) if p == j] for j in range(len(anim.names))}

    listed = []

    def joint(j, depth):
        listed.append(j)
        pad = "\t" * depth
        head = f"ROOT {anim.names[j]}" if depth == 0 else f"JOINT {anim.names[j]}"
        n = f"CHANNELS 6 {ROOT_POSITION} " if depth == 0 else "CHANNELS 3 "
        lines = [pad + head, pad + "{", f"{pad}\t{_off(anim.offsets[j])}", f"{pad}\t{n}{_channels(orders[j])}"]
        for k in children[j]:
            lines += joint(k, depth + 1)
        if j in anim.end_offsets:
            lines += [f"{pad}\tEnd Site", f"{pad}\t{{", f"{pad}\t\t{_off(anim.end_offsets[j][1])}", f"{pad}\t}}"]
        return lines + [pad + "}"]

    return "\n".join(["HIERARCHY"] + joint(0, 0)) + "\n", listed


def format_bvh(anim: HumanoidAnimation) -> str:
    """The whole BVH text: hierarchy (joints depth-first in anim order) and one MOTION line per frame."""
    orders, columns = [], []
    for j in range(len(anim.names)):
        order, deg = euler_channels_deg(anim.local_rotation[:, j])
        orders.append(order)
        columns.append(deg)
    hierarchy, listed = format_hierarchy(anim, orders)
    values = np.concatenate([anim.root_position] + [columns[j] for j in listed], axis=1)
    rows = "\n".join(" ".join(f"{v:.6f}" for v in row) for row in values)
    return (hierarchy
            + f"MOTION\nFrames: {anim.n_frames}\nFrame Time: {1.0 / anim.fps:.9f}\n{rows}\n")


def save_bvh(path, anim: HumanoidAnimation) -> Path:
    """Write a humanoid animation as BVH, atomically."""
    if anim.n_frames < 1:
        raise InputError(f"{path}: no frames to write (is the pulse log empty?)")
    return write_atomic(path, format_bvh(anim))
