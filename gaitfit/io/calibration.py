"""Calibration files (TOML): camera intrinsics and distortion, optional pose, the running plane.

    format_version = 1
    [camera]
    width_px = 1280
    height_px = 720
    fx_px = 1800.0
    fy_px = 1800.0
    cx_px = 639.5
    cy_px = 359.5
    dist = [k1, k2, p1, p2, k3]          # OpenCV order
    reprojection_rms_px = 0.03           # from the checkerboard views (absent when not calibrated)
    n_views = 12
    [pose]                               # optional: world -> camera (renderer's cameras)
    rotation = [[...], [...], [...]]
    translation_m = [tx, ty, tz]
    [plane]                              # optional: running plane
    method = "board" | "points" | "two-points" | "renderer"
    homography = [[...], [...], [...]]   # normalised undistorted (x, y, 1) -> plane metres (x fwd, y up)
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError
from gaitfit.io.text import read_text
from gaitfit.atomic import write_atomic
from gaitfit.vision.calibration import Calibration
from gaitfit.vision.camera import Camera

FORMAT_VERSION = 1


def calibration_dict(calib) -> dict:
    cam = calib.camera
    d = {"format_version": FORMAT_VERSION,
         "camera": {"width_px": int(cam.width_px), "height_px": int(cam.height_px), "fx_px": float(cam.fx_px),
                    "fy_px": float(cam.fy_px), "cx_px": float(cam.cx_px), "cy_px": float(cam.cy_px),
                    "dist": [float(x) for x in cam.dist]}}
    if np.isfinite(calib.reprojection_rms_px):
        d["camera"]["reprojection_rms_px"] = float(calib.reprojection_rms_px)
        d["camera"]["n_views"] = int(calib.n_views)
    if calib.meta.get("pose"):
        d["pose"] = {"rotation": np.asarray(cam.rotation).tolist(), "translation_m": np.asarray(cam.translation_m).tolist()}
    if calib.plane_h is not None:
        d["plane"] = {"method": calib.plane_method, "homography": np.asarray(calib.plane_h, float).tolist()}
    return d


def save_calibration(path, calib) -> Path:
    import tomli_w
    return write_atomic(path, tomli_w.dumps(calibration_dict(calib)))


def _matrix(path, table: dict, key: str, shape) -> np.ndarray:
    try:
        a = np.array(table[key], dtype=float)
    except (KeyError, ValueError, TypeError):
        raise InputError(f"{path}: expected {key} = a {shape} array of numbers, found {table.get(key)!r}") from None
    if a.shape != shape or not np.isfinite(a).all():
        raise InputError(f"{path}: expected {key} of shape {shape} with finite numbers, found shape {a.shape}")
    return a


def load_calibration(path):
    """Read a calibration TOML into gaitfit.vision.calibration.Calibration."""
    path = Path(path)
    try:
        data = tomllib.loads(read_text(path))
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text (TOML) file") from None
    if data.get("format_version") != FORMAT_VERSION:
        raise InputError(f"{path}: expected format_version = {FORMAT_VERSION}, found {data.get('format_version')!r}")
    c = data.get("camera")
    keys = ("width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px")
    if not isinstance(c, dict) or any(not isinstance(c.get(k), (int, float)) for k in keys):
        raise InputError(f"{path}: [camera] needs numbers {list(keys)}, found {c!r}")
    dist = _matrix(path, c, "dist", (5,))
    pose = data.get("pose")
    rot = _matrix(path, pose, "rotation", (3, 3)) if pose else np.eye(3)
    trans = _matrix(path, pose, "translation_m", (3,)) if pose else np.zeros(3)
    cam = Camera(fx_px=float(c["fx_px"]), fy_px=float(c["fy_px"]), cx_px=float(c["cx_px"]), cy_px=float(c["cy_px"]),
                 width_px=int(c["width_px"]), height_px=int(c["height_px"]), dist=tuple(dist),
                 rotation=rot, translation_m=trans)
    plane = data.get("plane")
    h = _matrix(path, plane, "homography", (3, 3)) if plane else None
    return Calibration(camera=cam, reprojection_rms_px=float(c.get("reprojection_rms_px", float("nan"))),
                       n_views=int(c.get("n_views", 0)), plane_h=h,
                       plane_method=str(plane.get("method", "")) if plane else "", meta={"pose": bool(pose)})
