"""The one angle convention of gaitfit, and the mapping to the paper's Table 1 numbers.

gaitfit uses ordinary joint angles in degrees at the edges and radians in the core,
in the sagittal plane seen from the runner's right (x forward to the right, y up,
positive = counter-clockwise about +z, the runner's right):

    trunk_lean  forward lean of the trunk from vertical (positive = leaning forward)
    hip         flexion (thigh forward of the trunk line)
    knee        flexion (shank rotated back from the thigh line; 0 = straight)
    ankle       dorsiflexion (toes up; 0 = foot at 90 degrees to the shank)
    shoulder    flexion (upper arm forward of the trunk line)
    elbow       flexion (forearm forward from the upper-arm line; 0 = straight)

The paper's numbers (Table 1) for hip, knee, ankle and elbow are the angle from the
proximal segment to the distal segment, both drawn away from the joint, measured
counter-clockwise in [0, 360). That is exactly the rotation-angle chain's relative
angle alpha_i minus 180 degrees, and gives

    paper hip   = 180 + hip flexion        paper knee  = 180 - knee flexion
    paper ankle = 270 + ankle dorsiflexion paper elbow = 180 + elbow flexion
    paper shoulder = shoulder flexion      (signed, from the trunk line downward)

Table 1's ranges are priors a measured runner may exceed, never clamps.
"""
from __future__ import annotations

import math

# (offset_deg, sign): paper = offset + sign * gaitfit_angle
PAPER_MAPPING = {
    "hip": (180.0, 1.0),
    "knee": (180.0, -1.0),
    "ankle": (270.0, 1.0),
    "shoulder": (0.0, 1.0),
    "elbow": (180.0, 1.0),
}

# Table 1 as printed (paper numbers, degrees): (anatomical range, range while running)
TABLE1_PAPER_DEG = {
    "hip": ((345.0, 175.0), (315.0, 180.0)),
    "knee": ((15.0, 180.0), (45.0, 150.0)),
    "ankle": ((180.0, 345.0), (315.0, 270.0)),
    "shoulder": ((-90.0, 90.0), (-45.0, 45.0)),
    "elbow": ((180.0, 345.0), (270.0, 315.0)),
}

# Angles of one pose, in this order everywhere (core arrays are [..., len(POSE_ANGLES)]).
POSE_ANGLES = ("trunk_lean", "r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle",
               "r_shoulder", "r_elbow", "l_shoulder", "l_elbow")
# Joints with a periodic profile (right side; the left side runs half a cycle later).
PROFILE_JOINTS = ("trunk_lean", "hip", "knee", "ankle", "shoulder", "elbow")


def to_paper_deg(joint: str, angle_deg: float) -> float:
    """gaitfit angle (degrees) -> the paper's Table 1 number."""
    offset, sign = _mapping(joint)
    return offset + sign * angle_deg


def from_paper_deg(joint: str, paper_deg: float) -> float:
    """The paper's Table 1 number -> gaitfit angle (degrees)."""
    offset, sign = _mapping(joint)
    return (paper_deg - offset) / sign


def _mapping(joint: str):
    joint = joint.removeprefix("r_").removeprefix("l_")
    if joint not in PAPER_MAPPING:
        raise ValueError(f"joint = {joint!r}; Table 1 covers {sorted(PAPER_MAPPING)}")
    return PAPER_MAPPING[joint]


def table1_range_deg(joint: str, *, running: bool = True) -> tuple[float, float]:
    """Table 1's range for a joint in gaitfit's convention, as (low, high) degrees."""
    base = joint.removeprefix("r_").removeprefix("l_")
    if base not in TABLE1_PAPER_DEG:
        raise ValueError(f"joint = {joint!r}; Table 1 covers {sorted(TABLE1_PAPER_DEG)}")
    paper = TABLE1_PAPER_DEG[base][1 if running else 0]
    lo, hi = sorted(from_paper_deg(base, p) for p in paper)
    return lo, hi


def range_excess_deg(joint: str, min_deg: float, max_deg: float, *, running: bool = True):
    """How far an observed [min, max] goes beyond Table 1: (below_deg, above_deg), >= 0."""
    lo, hi = table1_range_deg(joint, running=running)
    return max(lo - min_deg, 0.0), max(max_deg - hi, 0.0)


def deg(x_rad):
    return x_rad * (180.0 / math.pi)


def rad(x_deg):
    return x_deg * (math.pi / 180.0)
