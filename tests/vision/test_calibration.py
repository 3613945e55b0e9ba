"""Calibration recovers the renderer's camera (focal within 1%) and the running plane's scale (within 0.5%)."""
import numpy as np
import pytest

from gaitfit.vision.boards import Checkerboard, calibration_poses, camera_rays, render_plane
from gaitfit.vision.calibration import (calibrate_intrinsics, plane_from_board, plane_from_points,
                                        plane_from_two_points, plane_of_camera, Calibration)
from gaitfit.vision.camera import look_at_side

DIST = (-0.12, 0.06, 0.0005, -0.0003, 0.0)
TARGET = np.array([2.0, 0.6, 1.4])


@pytest.fixture(scope="module")
def camera():
    return look_at_side(TARGET, 4.0, fx_px=900.0, width_px=640, height_px=360, dist=DIST)


@pytest.fixture(scope="module")
def rays(camera):
    return camera_rays(camera)


@pytest.fixture(scope="module")
def calibrated(camera, rays):
    board = Checkerboard(9, 6, 0.04)
    tex, mpp = board.texture(40)
    frames = [render_plane(camera, tex, mpp, *pose, offset_m=(board.square_m, board.square_m), rays=rays)
              for pose in calibration_poses(camera, board, 14, seed=3)]
    return calibrate_intrinsics(frames, board, (camera.width_px, camera.height_px))


def test_intrinsics_recovered(camera, calibrated):
    c = calibrated.camera
    assert abs(c.fx_px / camera.fx_px - 1) < 0.01 and abs(c.fy_px / camera.fy_px - 1) < 0.01
    assert abs(c.cx_px - camera.cx_px) < 3 and abs(c.cy_px - camera.cy_px) < 3
    assert abs(c.dist[0] - DIST[0]) < 0.02
    assert calibrated.reprojection_rms_px < 0.3
    assert abs(c.dist[1] - DIST[1]) < 0.05


def _plane_points(n=30, seed=0):
    rng = np.random.default_rng(seed)
    return TARGET + np.stack([rng.uniform(-0.6, 0.6, n), rng.uniform(-0.5, 0.5, n), np.zeros(n)], axis=1)


def _scale_error(calib, camera):
    p = _plane_points()
    got = calib.pixels_to_plane(camera.project(p))
    d_true = np.linalg.norm(p[:, None, :2] - p[None, :, :2], axis=2)
    d_got = np.linalg.norm(got[:, None] - got[None], axis=2)
    mask = d_true > 0.3
    return np.max(np.abs(d_got[mask] / d_true[mask] - 1))


def test_plane_from_board_in_the_running_plane(camera, rays, calibrated):
    board = Checkerboard(9, 6, 0.1)
    tex, mpp = board.texture(40)
    origin = TARGET + [-0.5, 0.35, 0.0]                  # board's a axis forward (+x), b axis down (-y)
    img = render_plane(camera, tex, mpp, origin, [1.0, 0, 0], [0, -1.0, 0],
                       offset_m=(board.square_m, board.square_m), rays=rays)
    h = plane_from_board(calibrated.camera, img, board)
    err = _scale_error(Calibration(camera=calibrated.camera, plane_h=h), camera)
    assert err < 0.005


def test_plane_from_two_points_and_from_four(camera):
    p1, p2 = TARGET + [-0.5, -0.4, 0], TARGET + [0.5, -0.4, 0]
    h2 = plane_from_two_points(camera, camera.project(p1), camera.project(p2), 1.0)
    assert _scale_error(Calibration(camera=camera, plane_h=h2), camera) < 0.005
    four = TARGET + np.array([[-0.5, -0.4, 0], [0.5, -0.4, 0], [0.5, 0.4, 0], [-0.5, 0.4, 0]])
    h4 = plane_from_points(camera, camera.project(four), four[:, :2])
    calib = Calibration(camera=camera, plane_h=h4)
    assert _scale_error(calib, camera) < 1e-6
    np.testing.assert_allclose(calib.pixels_to_plane(camera.project(TARGET)), TARGET[:2], atol=1e-6)
    np.testing.assert_allclose(np.linalg.inv(plane_of_camera(camera, TARGET[2])) @ h4 / (np.linalg.inv(
        plane_of_camera(camera, TARGET[2])) @ h4)[2, 2], np.eye(3), atol=1e-6)


def test_calibration_file_roundtrip(tmp_path, calibrated, camera):
    from gaitfit.io.calibration import load_calibration, save_calibration
    h = plane_of_camera(camera, TARGET[2])
    c = Calibration(camera=calibrated.camera, reprojection_rms_px=calibrated.reprojection_rms_px,
                    n_views=calibrated.n_views, plane_h=h, plane_method="renderer")
    save_calibration(tmp_path / "cal.toml", c)
    back = load_calibration(tmp_path / "cal.toml")
    assert back.camera.fx_px == c.camera.fx_px and back.camera.dist == c.camera.dist
    np.testing.assert_array_equal(back.plane_h, h)
    assert back.plane_method == "renderer" and back.n_views == c.n_views


def test_bad_calibration_files(tmp_path):
    from gaitfit.errors import InputError
    from gaitfit.io.calibration import load_calibration
    p = tmp_path / "bad.toml"
    p.write_text("format_version = 1\n[camera]\nfx_px = 'big'\n")
    with pytest.raises(InputError, match="camera"):
        load_calibration(p)
    p.write_text("not toml [[[")
    with pytest.raises(InputError, match="TOML"):
        load_calibration(p)


def test_plane_from_charuco_board_partly_hidden(camera, rays):
    import cv2
    from gaitfit.vision.boards import Charuco
    from gaitfit.vision.calibration import plane_from_charuco
    ch = Charuco(8, 5, 0.12, 0.09)
    tex, mpp = ch.texture(60)
    origin = TARGET + [-0.48, 0.3, 0.0]
    img = render_plane(camera, tex, mpp, origin, [1.0, 0, 0], [0, -1.0, 0], rays=rays)
    cv2.rectangle(img, (0, 0), (250, 359), 90, -1)          # the left part of the board is covered
    h = plane_from_charuco(camera, img, ch)
    assert _scale_error(Calibration(camera=camera, plane_h=h), camera) < 0.005
