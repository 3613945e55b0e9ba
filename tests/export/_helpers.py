"""Helpers of the export tests: the runtime's frames, and sagittal joint angles computed back
from joint positions by hand (independent of the exporters)."""
from __future__ import annotations

import os

import numpy as np

from gaitfit.model.angles import POSE_ANGLES

FPS = 30.0
DURATION_S = 2.5
SPEED_MPS = 3.0
# BVH leaf bones whose tail is an End Site -> the end site's name (the glb has these as nodes)
ENDS = {"Head": "HeadTop_End"} | {side + b: side + e for side in ("Right", "Left")
                                  for b, e in (("Hand", "Hand_End"), ("ToeBase", "Toe_End"), ("Heel", "Heel_End"))}


def blender_env() -> dict:
    """The environment for Debian's Blender. Its embedded Python finds its prefix (and so the
    system's dist-packages, where python3-numpy lives) from the `python3` on PATH: a PATH that
    starts with another Python install (pyenv, a venv) gives it a prefix without NumPy, and the
    glTF importer then fails. So Blender gets the system's own bin folders, and no Python
    variables of ours."""
    drop = {"PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV"}
    return {**{k: v for k, v in os.environ.items() if k not in drop}, "PATH": "/usr/bin:/bin"}


def runtime_frames(profile, log, *, pin_feet=False, fps=FPS):
    from gaitfit.runtime.render import replay_frames
    stream, _ = replay_frames([profile], log, mode="lt", fps=fps, pin_feet=pin_feet)
    return [f[0] for f in stream]


def _ang(v):
    """Direction in the sagittal plane of export-frame vectors [..., 3] (X left, Y up, Z forward)."""
    return np.arctan2(v[..., 1], v[..., 2])


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def sagittal_angles(p: dict) -> np.ndarray:
    """[frame, POSE_ANGLES] from joint positions p[name] -> [frame, 3] (Mixamo names, export axes):
    the planar chain's relations (gaitfit.model.skeleton) read backwards, by hand."""
    trunk = _ang(p["Neck"] - p["Hips"])
    out = {"trunk_lean": np.pi / 2 - trunk}
    for s, S in (("r", "Right"), ("l", "Left")):
        thigh = _ang(p[f"{S}Leg"] - p[f"{S}UpLeg"])
        shank = _ang(p[f"{S}Foot"] - p[f"{S}Leg"])
        foot = _ang(p[f"{S}Toe_End"] - p[f"{S}Foot"])
        upper = _ang(p[f"{S}ForeArm"] - p[f"{S}Arm"])
        fore = _ang(p[f"{S}Hand"] - p[f"{S}ForeArm"])
        out |= {f"{s}_hip": thigh - trunk - np.pi, f"{s}_knee": thigh - shank, f"{s}_ankle": foot - shank - np.pi / 2,
                f"{s}_shoulder": upper - trunk - np.pi, f"{s}_elbow": fore - upper}
    return _wrap(np.stack([out[n] for n in POSE_ANGLES], axis=-1))


def stances(frames, foot: int):
    """[(first, last)] frame index runs where the foot is on the belt."""
    c = np.array([f.contact[foot] for f in frames] + [False])
    runs, start = [], None
    for i, down in enumerate(c):
        if down and start is None:
            start = i
        elif not down and start is not None:
            runs.append((start, i - 1))
            start = None
    return runs


def to_export(v, unit):
    """Blender (x, y, z; Z up) -> export axes (X left, Y up, Z forward), metres (the importers' axis default)."""
    v = np.asarray(v, dtype=float) / unit
    return np.stack([v[..., 0], v[..., 2], -v[..., 1]], axis=-1)


def blender_points(m, unit) -> dict:
    """name -> [frame, 3]: bone heads, and (BVH) end sites as the tails of leaf bones."""
    head, tail = to_export(m["head"], unit), to_export(m["tail"], unit)
    pts = {name: head[:, i] for i, name in enumerate(m["bones"])}
    if m["file"].endswith(".bvh"):
        pts |= {ENDS[name]: tail[:, i] for i, name in enumerate(m["bones"]) if name in ENDS}
    return pts


def foot_lowest(p: dict) -> np.ndarray:
    """[frame, foot (right, left)]: height of each foot's lowest joint or end site."""
    return np.stack([np.stack([p[f"{side}{n}"][:, 1] for n in ("Foot", "ToeBase", "Toe_End", "Heel_End")]).min(0)
                     for side in ("Right", "Left")], axis=1)
