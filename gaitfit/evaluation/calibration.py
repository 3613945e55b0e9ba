"""Calibration accuracy against the renderer's known camera (issue 5's calibration numbers,
docs/vision.md): with the camera `gaitfit render` uses for a trial (1280x720), a rendered
checkerboard calibration video (boards 1.2-2.2 m away, tilted up to 35 degrees) calibrates the
intrinsics (gaitfit.vision.calibration.calibrate_intrinsics); boards held in the running plane (a
9x6 checkerboard, an 8x5 ChArUco) and two points 1 m apart give the plane, each scored by the worst
relative error of distances between 40 plane points. bench/eval_calibration.py prints these.
Imports cv2: a command's edge only.
"""
from __future__ import annotations

import numpy as np


def scale_error(calib, camera, z_m: float, centre) -> float:
    """Largest relative error of distances (> 0.3 m) between 40 plane points, measured through calib."""
    rng = np.random.default_rng(0)
    p = np.stack([centre[0] + rng.uniform(-0.9, 0.9, 40), centre[1] + rng.uniform(-0.5, 0.5, 40),
                  np.full(40, z_m)], axis=1)
    got = calib.pixels_to_plane(camera.project(p))
    d_true = np.linalg.norm(p[:, None, :2] - p[None, :, :2], axis=2)
    d_got = np.linalg.norm(got[:, None] - got[None], axis=2)
    mask = d_true > 0.3
    return float(np.max(np.abs(d_got[mask] / d_true[mask] - 1)))


def intrinsics(cam, views: int, rays=None):
    """Calibrate from `views` rendered checkerboard views (9x6, 5 cm squares, poses seed 1)."""
    from gaitfit.vision.boards import Checkerboard, calibration_poses, camera_rays, render_plane
    from gaitfit.vision.calibration import calibrate_intrinsics
    rays = camera_rays(cam) if rays is None else rays
    board = Checkerboard(9, 6, 0.05)
    tex, mpp = board.texture(60)
    frames = [render_plane(cam, tex, mpp, *pose, offset_m=(board.square_m,) * 2, rays=rays)
              for pose in calibration_poses(cam, board, views, seed=1)]
    return calibrate_intrinsics(frames, board, (cam.width_px, cam.height_px))


def plane_errors(c, cam, tracks, rays=None) -> dict:
    """The worst distance error of each way to the running plane, through calibrated camera c."""
    from gaitfit.vision.boards import Charuco, Checkerboard, camera_rays, render_plane
    from gaitfit.vision.calibration import Calibration, plane_from_board, plane_from_charuco, plane_from_two_points
    rays = camera_rays(cam) if rays is None else rays
    z = float(np.nanmedian(tracks.positions_m[:, :, 2]))
    centre = cam.centre_m[:2]
    big = Checkerboard(9, 6, 0.1)
    tex, mpp = big.texture(40)
    origin = np.array([centre[0] - 0.5, centre[1] + 0.35, z])
    img = render_plane(cam, tex, mpp, origin, [1.0, 0, 0], [0, -1.0, 0], offset_m=(big.square_m,) * 2, rays=rays)
    out = {"board": scale_error(Calibration(camera=c, plane_h=plane_from_board(c, img, big)), cam, z, centre)}
    ch = Charuco(8, 5, 0.12, 0.09)
    tex, mpp = ch.texture(60)
    img = render_plane(cam, tex, mpp, origin, [1.0, 0, 0], [0, -1.0, 0], rays=rays)
    out["charuco"] = scale_error(Calibration(camera=c, plane_h=plane_from_charuco(c, img, ch)), cam, z, centre)
    p1, p2 = np.array([centre[0] - 0.5, 0.05, z]), np.array([centre[0] + 0.5, 0.05, z])
    h_two = plane_from_two_points(c, cam.project(p1), cam.project(p2), 1.0)
    out["two_points"] = scale_error(Calibration(camera=c, plane_h=h_two), cam, z, centre)
    return out
