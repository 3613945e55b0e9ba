"""Calibration accuracy against the renderer's known camera (issue 5's calibration numbers).

Renders, with the camera `gaitfit render` uses for a trial (1280x720), a checkerboard
calibration video (boards 1.2-2.2 m away, tilted up to 35 degrees) and a checkerboard
held in the running plane; calibrates with `gaitfit calibrate`'s functions; compares
focal length, principal point, distortion and the plane's scale with the truth. Run:

    .venv/bin/python bench/eval_calibration.py [--views 15] [--trial RBDS0041runT352]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from gaitfit.io.rbds import load_rbds_markers
from gaitfit.io.video_tracks import load_video_markerset
from gaitfit.vision.boards import Checkerboard, calibration_poses, camera_rays, render_plane
from gaitfit.vision.calibration import Calibration, calibrate_intrinsics, plane_from_board, plane_from_two_points
from gaitfit.vision.render import RenderSettings, default_camera

ROOT = Path(__file__).resolve().parents[1]


def scale_error(calib: Calibration, camera, z_m: float, centre) -> float:
    """Largest relative error of distances (> 0.3 m) between 40 plane points, measured through calib."""
    rng = np.random.default_rng(0)
    p = np.stack([centre[0] + rng.uniform(-0.9, 0.9, 40), centre[1] + rng.uniform(-0.5, 0.5, 40),
                  np.full(40, z_m)], axis=1)
    got = calib.pixels_to_plane(camera.project(p))
    d_true = np.linalg.norm(p[:, None, :2] - p[None, :, :2], axis=2)
    d_got = np.linalg.norm(got[:, None] - got[None], axis=2)
    mask = d_true > 0.3
    return float(np.max(np.abs(d_got[mask] / d_true[mask] - 1)))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--views", type=int, default=15)
    ap.add_argument("--trial", default="RBDS0041runT352")
    a = ap.parse_args()
    ms = load_video_markerset("video_side")
    tracks = load_rbds_markers(ROOT.parent / "shared" / "data" / "rbds" / f"{a.trial}.txt").select(ms["names"])
    cam = default_camera(tracks, RenderSettings())
    rays = camera_rays(cam)
    board = Checkerboard(9, 6, 0.05)
    tex, mpp = board.texture(60)
    frames = [render_plane(cam, tex, mpp, *pose, offset_m=(board.square_m,) * 2, rays=rays)
              for pose in calibration_poses(cam, board, a.views, seed=1)]
    cal = calibrate_intrinsics(frames, board, (cam.width_px, cam.height_px))
    c = cal.camera
    print(f"true camera: fx {cam.fx_px:.1f} px, centre ({cam.cx_px:.1f}, {cam.cy_px:.1f}), dist {cam.dist}")
    print(f"calibrated from {cal.n_views} views: fx {c.fx_px:.1f} ({100 * (c.fx_px / cam.fx_px - 1):+.3f}%), "
          f"fy {c.fy_px:.1f} ({100 * (c.fy_px / cam.fy_px - 1):+.3f}%), centre ({c.cx_px:.1f}, {c.cy_px:.1f}), "
          f"dist {tuple(round(x, 4) for x in c.dist)}, reprojection RMS {cal.reprojection_rms_px:.3f} px")
    z = float(np.nanmedian(tracks.positions_m[:, :, 2]))
    centre = cam.centre_m[:2]
    big = Checkerboard(9, 6, 0.1)
    tex, mpp = big.texture(40)
    origin = np.array([centre[0] - 0.5, centre[1] + 0.35, z])
    img = render_plane(cam, tex, mpp, origin, [1.0, 0, 0], [0, -1.0, 0], offset_m=(big.square_m,) * 2, rays=rays)
    h_board = plane_from_board(c, img, big)
    print(f"plane from a 9x6 board (0.1 m squares) in the running plane: worst distance error "
          f"{100 * scale_error(Calibration(camera=c, plane_h=h_board), cam, z, centre):.3f}%")
    from gaitfit.vision.boards import Charuco
    from gaitfit.vision.calibration import plane_from_charuco
    ch = Charuco(8, 5, 0.12, 0.09)
    tex, mpp = ch.texture(60)
    img = render_plane(cam, tex, mpp, origin, [1.0, 0, 0], [0, -1.0, 0], rays=rays)
    h_ch = plane_from_charuco(c, img, ch)
    print(f"plane from an 8x5 ChArUco board (0.12 m squares) in the running plane: worst distance error "
          f"{100 * scale_error(Calibration(camera=c, plane_h=h_ch), cam, z, centre):.3f}%")
    p1, p2 = np.array([centre[0] - 0.5, 0.05, z]), np.array([centre[0] + 0.5, 0.05, z])
    h_two = plane_from_two_points(c, cam.project(p1), cam.project(p2), 1.0)
    print(f"plane from two points 1.0 m apart on the belt line: worst distance error "
          f"{100 * scale_error(Calibration(camera=c, plane_h=h_two), cam, z, centre):.3f}%")


if __name__ == "__main__":
    main()
