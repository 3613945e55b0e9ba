"""Camera model: same numbers as cv2.projectPoints; undistortion inverts distortion; side-view axes."""
import numpy as np
import pytest

from gaitfit.vision.camera import Camera, look_at_side

DIST = (-0.12, 0.06, 0.0005, -0.0003, 0.01)


def test_projection_matches_cv2():
    cv2 = pytest.importorskip("cv2")
    cam = look_at_side([2.0, 0.6, 1.4], 4.0, fx_px=1800, width_px=1280, height_px=720, dist=DIST)
    rng = np.random.default_rng(1)
    pts = np.array([2.0, 0.6, 1.4]) + rng.uniform(-0.8, 0.8, (200, 3))
    rvec, _ = cv2.Rodrigues(cam.rotation)
    ref, _ = cv2.projectPoints(pts, rvec, cam.translation_m, cam.matrix, np.array(cam.dist))
    np.testing.assert_allclose(cam.project(pts), ref.reshape(-1, 2), atol=1e-6)


def test_undistort_inverts_distort():
    cam = Camera(fx_px=900, fy_px=905, cx_px=320, cy_px=180, width_px=640, height_px=360, dist=DIST)
    rng = np.random.default_rng(2)
    xy = rng.uniform(-0.35, 0.35, (500, 2))
    np.testing.assert_allclose(cam.undistort_pixels(cam.distort_normalised(xy)), xy, atol=1e-9)


def test_side_view_axes_forward_is_right_and_up_is_up():
    cam = look_at_side([0, 1, 0], 3.0, fx_px=1000, width_px=640, height_px=480)
    c = cam.project(np.array([0.0, 1.0, 0.0]))
    np.testing.assert_allclose(c, [319.5, 239.5])
    fwd = cam.project(np.array([0.1, 1.0, 0.0]))
    up = cam.project(np.array([0.0, 1.1, 0.0]))
    assert fwd[0] - c[0] == pytest.approx(1000 * 0.1 / 3.0)     # hand-computed: f * dx / depth
    assert up[1] - c[1] == pytest.approx(-1000 * 0.1 / 3.0)
    np.testing.assert_allclose(cam.centre_m, [0, 1, 3.0])


def test_behind_camera_is_nan():
    cam = look_at_side([0, 1, 0], 3.0, fx_px=1000, width_px=640, height_px=480)
    assert np.isnan(cam.project(np.array([0.0, 1.0, 5.0]))).all()


def test_bad_rotation_is_rejected():
    from gaitfit.errors import InputError
    with pytest.raises(InputError, match="rotation"):
        Camera(1, 1, 0, 0, 10, 10, rotation=np.ones((3, 3)))
