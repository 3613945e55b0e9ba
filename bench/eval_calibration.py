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

from gaitfit.evaluation.calibration import intrinsics, plane_errors
from gaitfit.io.rbds import load_rbds_markers
from gaitfit.io.video_tracks import load_video_markerset
from gaitfit.vision.boards import camera_rays
from gaitfit.vision.render import RenderSettings, default_camera

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--views", type=int, default=15)
    ap.add_argument("--trial", default="RBDS0041runT352")
    a = ap.parse_args()
    ms = load_video_markerset("video_side")
    tracks = load_rbds_markers(ROOT.parent / "shared" / "data" / "rbds" / f"{a.trial}.txt").select(ms["names"])
    cam = default_camera(tracks, RenderSettings())
    rays = camera_rays(cam)
    cal = intrinsics(cam, a.views, rays)
    c = cal.camera
    print(f"true camera: fx {cam.fx_px:.1f} px, centre ({cam.cx_px:.1f}, {cam.cy_px:.1f}), dist {cam.dist}")
    print(f"calibrated from {cal.n_views} views: fx {c.fx_px:.1f} ({100 * (c.fx_px / cam.fx_px - 1):+.3f}%), "
          f"fy {c.fy_px:.1f} ({100 * (c.fy_px / cam.fy_px - 1):+.3f}%), centre ({c.cx_px:.1f}, {c.cy_px:.1f}), "
          f"dist {tuple(round(x, 4) for x in c.dist)}, reprojection RMS {cal.reprojection_rms_px:.3f} px")
    err = plane_errors(c, cam, tracks, rays)
    print(f"plane from a 9x6 board (0.1 m squares) in the running plane: worst distance error "
          f"{100 * err['board']:.3f}%")
    print(f"plane from an 8x5 ChArUco board (0.12 m squares) in the running plane: worst distance error "
          f"{100 * err['charuco']:.3f}%")
    print(f"plane from two points 1.0 m apart on the belt line: worst distance error "
          f"{100 * err['two_points']:.3f}%")


if __name__ == "__main__":
    main()
