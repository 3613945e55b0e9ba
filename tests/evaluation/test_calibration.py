"""gaitfit.evaluation.calibration on small data: the camera `gaitfit render` uses for the RBDS sample,
calibrated from 6 rendered checkerboard views, and the three ways to the running plane scored."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("cv2")


def test_scale_error_is_zero_through_the_true_plane():
    from gaitfit.evaluation.calibration import scale_error

    class Cam:                                      # a plane z = 1 seen as pixels = 100 x its (x, y)
        def project(self, p):
            return 100 * p[:, :2]

    class Calib:
        def __init__(self, k):
            self.k = k

        def pixels_to_plane(self, px):
            return self.k * px / 100
    assert scale_error(Calib(1.0), Cam(), 1.0, (0.0, 0.0)) < 1e-12
    assert np.isclose(scale_error(Calib(1.02), Cam(), 1.0, (0.0, 0.0)), 0.02)


def test_calibration_and_planes_on_the_sample(data_dir):
    from gaitfit.evaluation.calibration import intrinsics, plane_errors
    from gaitfit.io.rbds import load_rbds_markers
    from gaitfit.io.video_tracks import load_video_markerset
    from gaitfit.vision.render import RenderSettings, default_camera
    ms = load_video_markerset("video_side")
    tracks = load_rbds_markers(data_dir / "rbds_sample" / "RBDS0041runT352.txt").select(ms["names"])
    cam = default_camera(tracks, RenderSettings())
    cal = intrinsics(cam, 6)
    assert cal.n_views >= 4 and cal.reprojection_rms_px < 1.0
    assert abs(cal.camera.fx_px / cam.fx_px - 1) < 0.02
    err = plane_errors(cal.camera, cam, tracks)
    assert set(err) == {"board", "charuco", "two_points"} and all(0 <= e < 0.02 for e in err.values())
