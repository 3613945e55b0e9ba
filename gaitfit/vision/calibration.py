"""Camera calibration with cv2: intrinsics + distortion from checkerboard views, and the running plane.

The running plane maps undistorted normalised image coordinates (x, y, 1) to plane
metres (x forward, y up) by a 3x3 homography H. It comes from a checkerboard held in
the plane, from four or more points of known plane position, or from two points a
known distance apart on a horizontal line (camera assumed perpendicular to the plane).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitfit.errors import InputError
from gaitfit.vision.boards import Checkerboard
from gaitfit.vision.camera import Camera


@dataclass(frozen=True)
class Calibration:
    camera: Camera                                   # intrinsics + distortion (pose unused)
    reprojection_rms_px: float = float("nan")
    n_views: int = 0
    plane_h: np.ndarray | None = None                # 3x3: normalised undistorted -> plane metres
    plane_method: str = ""
    meta: dict = field(default_factory=dict)

    def pixels_to_plane(self, pixels: np.ndarray) -> np.ndarray:
        """[..., 2] distorted pixels -> [..., 2] metres in the running plane (NaN stays NaN)."""
        if self.plane_h is None:
            raise InputError("calibration has no running plane: run `gaitfit calibrate plane` first")
        xy = self.camera.undistort_pixels(np.asarray(pixels, float))
        hom = np.concatenate([xy, np.ones(xy.shape[:-1] + (1,))], axis=-1) @ self.plane_h.T
        return hom[..., :2] / hom[..., 2:3]


def find_checkerboard(gray: np.ndarray, board: Checkerboard) -> np.ndarray | None:
    """[rows*cols, 2] sub-pixel inner corners, or None when the whole board is not found."""
    import cv2
    ok, corners = cv2.findChessboardCornersSB(gray, (board.cols, board.rows), flags=cv2.CALIB_CB_ACCURACY)
    if not ok:
        return None
    return corners.reshape(-1, 2).astype(np.float64)


def _orient(corners: np.ndarray, board: Checkerboard) -> np.ndarray:
    """OpenCV may return the grid from either end; order it so that row 0 starts top-left."""
    first, last = corners[0], corners[-1]
    if first[0] + first[1] > last[0] + last[1]:
        return corners[::-1].copy()
    return corners


def calibrate_intrinsics(frames, board: Checkerboard, size_px: tuple[int, int], *, fix_k3: bool = True) -> Calibration:
    """Calibrate from an iterable of grey frames; frames without a whole board are skipped.

    fix_k3 keeps the sixth-order radial term at 0 (OpenCV's advice for ordinary lenses:
    without wide-angle views it is not identifiable and trades off against k2).
    """
    import cv2
    obj = np.concatenate([board.corners_m(), np.zeros((board.rows * board.cols, 1))], axis=1).astype(np.float32)
    objs, imgs = [], []
    for gray in frames:
        c = find_checkerboard(gray, board)
        if c is not None:
            objs.append(obj)
            imgs.append(c.astype(np.float32).reshape(-1, 1, 2))
    if len(imgs) < 4:
        raise InputError(f"calibration: found the {board.cols}x{board.rows} board in {len(imgs)} frames, "
                         "need at least 4 views at different angles")
    flags = cv2.CALIB_FIX_K3 if fix_k3 else 0
    rms, k, dist, _, _ = cv2.calibrateCamera(objs, imgs, size_px, None, None, flags=flags)
    d = dist.ravel()[:5]
    cam = Camera(fx_px=k[0, 0], fy_px=k[1, 1], cx_px=k[0, 2], cy_px=k[1, 2], width_px=size_px[0],
                 height_px=size_px[1], dist=tuple(float(x) for x in d))
    return Calibration(camera=cam, reprojection_rms_px=float(rms), n_views=len(imgs))


def plane_from_points(camera: Camera, pixels: np.ndarray, plane_m: np.ndarray) -> np.ndarray:
    """Homography from >= 4 image points (pixels) with known plane positions (metres)."""
    import cv2
    pixels, plane_m = np.asarray(pixels, float).reshape(-1, 2), np.asarray(plane_m, float).reshape(-1, 2)
    if len(pixels) < 4 or len(pixels) != len(plane_m):
        raise InputError(f"plane calibration: need >= 4 image points with plane positions, got "
                         f"{len(pixels)} and {len(plane_m)}")
    h, _ = cv2.findHomography(camera.undistort_pixels(pixels), plane_m, 0)
    if h is None:
        raise InputError("plane calibration: the points are degenerate (collinear or repeated)")
    return h


def plane_from_two_points(camera: Camera, p1_px, p2_px, distance_m: float) -> np.ndarray:
    """Similarity homography: p1 -> origin, p1->p2 along +x forward, y up, scale from the distance."""
    if not distance_m > 0:
        raise InputError(f"plane calibration: distance must be > 0 m, got {distance_m}")
    a, b = camera.undistort_pixels(np.array([p1_px, p2_px], float))
    length = float(np.linalg.norm(b - a))
    if length <= 0:
        raise InputError("plane calibration: the two points coincide")
    s = distance_m / length
    ex = (b - a) / length
    ey = np.array([ex[1], -ex[0]])          # image y points down: plane up is its rotated opposite
    rot = np.array([ex, ey]) * s
    h = np.eye(3)
    h[:2, :2] = rot
    h[:2, 2] = -rot @ a
    return h


def plane_from_board(camera: Camera, gray: np.ndarray, board: Checkerboard, origin_m=(0.0, 0.0)) -> np.ndarray:
    """Homography from a checkerboard held in the running plane (its a axis forward, b axis down)."""
    c = find_checkerboard(gray, board)
    if c is None:
        raise InputError(f"plane calibration: no {board.cols}x{board.rows} checkerboard found in the frame")
    c = _orient(c, board)
    ab = board.corners_m()
    plane = np.stack([ab[:, 0] + origin_m[0], -ab[:, 1] + origin_m[1]], axis=1)
    return plane_from_points(camera, c, plane)


def plane_of_camera(camera: Camera, z_m: float) -> np.ndarray:
    """Exact homography of the world plane z = z_m (x forward, y up) for a camera with known pose."""
    r, t = camera.rotation, camera.translation_m
    to_norm = np.stack([r[:, 0], r[:, 1], r[:, 2] * z_m + t], axis=1)
    return np.linalg.inv(to_norm)


def plane_from_charuco(camera: Camera, gray: np.ndarray, charuco, origin_m=(0.0, 0.0),
                       min_corners: int = 6) -> np.ndarray:
    """Homography from a ChArUco board held in the running plane (its x axis forward, y axis down).

    Works with part of the board hidden: every detected inner corner is used.
    """
    import cv2
    board = charuco.board()
    corners, ids, _, _ = cv2.aruco.CharucoDetector(board).detectBoard(gray)
    n = 0 if ids is None else len(ids)
    if n < min_corners:
        raise InputError(f"plane calibration: found {n} ChArUco corners of a {charuco.squares_x}x"
                         f"{charuco.squares_y} {charuco.dictionary} board, need at least {min_corners}")
    obj = board.getChessboardCorners()[ids.ravel(), :2]
    plane = np.stack([obj[:, 0] + origin_m[0], -obj[:, 1] + origin_m[1]], axis=1)
    return plane_from_points(camera, corners.reshape(-1, 2), plane)
