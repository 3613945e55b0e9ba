"""Pinhole camera with lens distortion, in OpenCV's conventions.

Intrinsics K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] in pixels; distortion
(k1, k2, p1, p2, k3) as in cv2.projectPoints; pixel (0, 0) is the centre of the
top-left pixel. Extrinsics map world points X to camera points R @ X + t (camera
x right, y down, z along the optical axis). The projection is plain NumPy, so the
renderer does not need cv2; a test compares it with cv2.projectPoints.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from gaitfit.errors import InputError


@dataclass(frozen=True)
class Camera:
    fx_px: float
    fy_px: float
    cx_px: float
    cy_px: float
    width_px: int
    height_px: int
    dist: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    translation_m: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        d = tuple(float(v) for v in self.dist) + (0.0,) * max(0, 5 - len(self.dist))
        if len(d) != 5:
            raise InputError(f"camera: distortion must be (k1, k2, p1, p2, k3), got {len(self.dist)} values")
        object.__setattr__(self, "dist", d)
        r = np.asarray(self.rotation, dtype=float)
        t = np.asarray(self.translation_m, dtype=float).reshape(3)
        if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-6):
            raise InputError(f"camera: rotation must be a 3x3 rotation matrix, got {r.tolist()}")
        object.__setattr__(self, "rotation", r)
        object.__setattr__(self, "translation_m", t)

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx_px, 0.0, self.cx_px], [0.0, self.fy_px, self.cy_px], [0.0, 0.0, 1.0]])

    @property
    def centre_m(self) -> np.ndarray:
        """Camera centre in world coordinates."""
        return -self.rotation.T @ self.translation_m

    def to_camera(self, points_m: np.ndarray) -> np.ndarray:
        return np.asarray(points_m, dtype=float) @ self.rotation.T + self.translation_m

    def project(self, points_m: np.ndarray) -> np.ndarray:
        """[..., 3] world points -> [..., 2] distorted pixels (NaN in, NaN out; behind camera -> NaN)."""
        pc = self.to_camera(points_m)
        z = pc[..., 2]
        with np.errstate(invalid="ignore", divide="ignore"):
            xy = pc[..., :2] / np.where(z > 0, z, np.nan)[..., None]
        return self.distort_normalised(xy)

    def distort_normalised(self, xy: np.ndarray) -> np.ndarray:
        """Normalised undistorted image coordinates [..., 2] -> distorted pixels [..., 2]."""
        k1, k2, p1, p2, k3 = self.dist
        x, y = xy[..., 0], xy[..., 1]
        r2 = x * x + y * y
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        return np.stack([self.fx_px * xd + self.cx_px, self.fy_px * yd + self.cy_px], axis=-1)

    def undistort_pixels(self, pixels: np.ndarray, iterations: int = 20) -> np.ndarray:
        """Distorted pixels [..., 2] -> normalised undistorted coordinates [..., 2] (fixed-point iteration)."""
        p = np.asarray(pixels, dtype=float)
        xd = (p[..., 0] - self.cx_px) / self.fx_px
        yd = (p[..., 1] - self.cy_px) / self.fy_px
        k1, k2, p1, p2, k3 = self.dist
        x, y = xd.copy(), yd.copy()
        for _ in range(iterations):
            r2 = x * x + y * y
            radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
            dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
            dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
            x = (xd - dx) / radial
            y = (yd - dy) / radial
        return np.stack([x, y], axis=-1)

    def with_pose(self, rotation, translation_m) -> "Camera":
        return replace(self, rotation=np.asarray(rotation, float), translation_m=np.asarray(translation_m, float))


def side_view_rotation(forward_right: bool = True) -> np.ndarray:
    """World -> camera rotation of a camera on the runner's right (+z) looking toward -z.

    Image x points forward (+x world) when forward_right, image y points down (-y world).
    """
    sx = 1.0 if forward_right else -1.0
    return np.array([[sx, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -sx]])


def look_at_side(target_m, distance_m: float, *, fx_px: float, width_px: int, height_px: int,
                 dist=(0.0, 0.0, 0.0, 0.0, 0.0), forward_right: bool = True) -> Camera:
    """A side-view camera `distance_m` from `target_m` along +z, aimed at it, principal point centred."""
    r = side_view_rotation(forward_right)
    centre = np.asarray(target_m, float) + np.array([0.0, 0.0, distance_m if forward_right else -distance_m])
    return Camera(fx_px=fx_px, fy_px=fx_px, cx_px=(width_px - 1) / 2, cy_px=(height_px - 1) / 2,
                  width_px=width_px, height_px=height_px, dist=dist, rotation=r, translation_m=-r @ centre)
