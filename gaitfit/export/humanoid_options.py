"""Options of the humanoid animation export, and the bone names of each naming convention.

Kept free of NumPy so that the command line's parser can read the choices and defaults
(gaitfit.export.humanoid poses the skeleton).
"""
from __future__ import annotations

from dataclasses import dataclass

from gaitfit.errors import InputError

A_POSE_DROP_DEG = 45.0            # A-pose arms below horizontal
REST_POSES = ("T", "A")
UNITS = {"m": 1.0, "cm": 100.0}
ROOT_MOTIONS = ("track", "treadmill")

_SIDE_NAMES = {"shoulder": "Shoulder", "upper_arm": "Arm", "forearm": "ForeArm", "hand": "Hand",
               "upper_leg": "UpLeg", "lower_leg": "Leg", "foot": "Foot", "toe": "ToeBase", "heel": "Heel"}
_END_NAMES = {"head": "HeadTop_End", "hand": "Hand_End", "toe": "Toe_End", "heel": "Heel_End"}


def _names(spine: tuple) -> dict:
    out = dict(zip(("hips", "spine", "chest", "upper_chest", "neck", "head"), ("Hips",) + spine + ("Neck", "Head")))
    for s, side in (("r", "Right"), ("l", "Left")):
        out |= {f"{s}_{role}": side + name for role, name in _SIDE_NAMES.items()}
        out |= {f"{s}_{role}/end": side + name for role, name in _END_NAMES.items() if role != "head"}
    return out | {"head/end": "HeadTop_End"}


# Mixamo's names (without the "mixamorig:" prefix) and the CMU database's (as in its BVH conversion).
# Heels are gaitfit's addition in both. CMU's LHipJoint/RHipJoint, Neck1 and finger bones are not made.
NAMINGS = {"mixamo": _names(("Spine", "Spine1", "Spine2")), "cmu": _names(("LowerBack", "Spine", "Spine1"))}
DEFAULT_NAMING = "mixamo"
DEFAULT_REST_POSE = "T"
DEFAULT_UNITS = "m"
DEFAULT_ROOT_MOTION = "track"


@dataclass(frozen=True)
class HumanoidOptions:
    """naming: 'mixamo' | 'cmu'; rest_pose: 'T' | 'A'; units: 'm' | 'cm';
    root_motion: 'track' (moves forward at belt speed) | 'treadmill' (stays over the belt);
    floor_contact: shift the body vertically so the stance foot touches the floor (gaitfit.export.floor)."""

    naming: str = DEFAULT_NAMING
    rest_pose: str = DEFAULT_REST_POSE
    units: str = DEFAULT_UNITS
    root_motion: str = DEFAULT_ROOT_MOTION
    floor_contact: bool = True

    def __post_init__(self):
        for field, allowed in (("naming", tuple(NAMINGS)), ("rest_pose", REST_POSES), ("units", tuple(UNITS)),
                               ("root_motion", ROOT_MOTIONS)):
            if getattr(self, field) not in allowed:
                raise InputError(f"{field} = {getattr(self, field)!r}; expected one of {allowed}")

    @property
    def scale(self) -> float:
        return UNITS[self.units]
