"""End to end: gaitfit render -> gaitfit track (label file, calibration) -> tracks file; gaitfit calibrate."""
import numpy as np
import pytest

from gaitfit.cli import main


def test_render_then_track(tmp_path, rbds_dir, capsys):
    video = tmp_path / "run.avi"
    assert main(["render", str(rbds_dir / "RBDS0041runT352.txt"), "--out", str(video), "--fps", "60",
                 "--size", "640x360", "--seconds", "1"]) == 0
    for suffix in (".truth.csv", ".camera.toml", ".labels.csv"):
        assert (tmp_path / f"run{suffix}").exists()
    out = tmp_path / "tracks.csv"
    assert main(["track", str(video), "--markerset", "video_side", "--labels", str(tmp_path / "run.labels.csv"),
                 "--calibration", str(tmp_path / "run.camera.toml"), "--out", str(out),
                 "--overlay", str(tmp_path / "overlay.avi")]) == 0
    from gaitfit.io.video_tracks import load_video_tracks
    got, truth = load_video_tracks(out), load_video_tracks(tmp_path / "run.truth.csv")
    both = ~np.isnan(got.pixels[..., 0]) & ~np.isnan(truth.pixels[..., 0])
    assert both.mean() > 0.9
    err = np.linalg.norm(got.pixels - truth.pixels, axis=2)[both]
    assert np.sqrt(np.mean(err ** 2)) < 0.5
    # metric: the pelvis markers sit about 1 m above the belt in the running plane
    assert 0.8 < np.nanmedian(got.positions_m[:, got.names.index("R.ASIS"), 1]) < 1.3
    assert (tmp_path / "overlay.avi").stat().st_size > 0
    first = capsys.readouterr()
    assert "fps" in first.out
    assert "ETA" not in first.err                     # stderr is no terminal here: no progress line
    assert main(["track", str(video), "--markerset", "video_side", "--labels", str(tmp_path / "run.labels.csv"),
                 "--out", str(tmp_path / "again.csv"), "--progress"]) == 0
    err = capsys.readouterr().err
    assert "frames 1/60" in err and "ETA" in err      # asked for: frames of the header's total, time left


def test_track_errors_are_clean(tmp_path, capsys):
    bad = tmp_path / "x.avi"
    bad.write_text("no video here")
    assert main(["track", str(bad), "--markerset", "video_side", "--labels", "none.csv", "--out",
                 str(tmp_path / "t.csv")]) == 2
    assert "not a readable video" in capsys.readouterr().err
    assert main(["render", "whatever.txt", "--out", str(tmp_path / "v.avi"), "--size", "big"]) == 2


def test_calibrate_from_a_rendered_checkerboard_video(tmp_path, capsys):
    from gaitfit.vision.boards import Checkerboard, calibration_poses, camera_rays, render_plane
    from gaitfit.vision.camera import look_at_side
    from gaitfit.vision.video import VideoWriter
    cam = look_at_side([0, 1, 0], 4.0, fx_px=800.0, width_px=480, height_px=320, dist=(-0.1, 0.04, 0, 0, 0))
    board = Checkerboard(7, 5, 0.04)
    tex, mpp = board.texture(30)
    rays = camera_rays(cam)
    video = tmp_path / "cal.avi"
    import cv2
    with VideoWriter(video, 10, (480, 320)) as w:
        for pose in calibration_poses(cam, board, 12, seed=5):
            w.write(cv2.cvtColor(render_plane(cam, tex, mpp, *pose, offset_m=(0.04, 0.04), rays=rays),
                                 cv2.COLOR_GRAY2BGR))
    cal = tmp_path / "cal.toml"
    assert main(["calibrate", "intrinsics", str(video), "--board", "7x5", "--square-m", "0.04", "--every", "1",
                 "--out", str(cal)]) == 0
    from gaitfit.io.calibration import load_calibration
    c = load_calibration(cal)
    assert abs(c.camera.fx_px / 800.0 - 1) < 0.01
    p1, p2 = cam.project(np.array([[-0.3, 0.8, 0], [0.3, 0.8, 0]]))
    assert main(["calibrate", "plane", str(cal), "--two-points", f"{p1[0]},{p1[1]}", f"{p2[0]},{p2[1]}",
                 "--distance-m", "0.6"]) == 0
    c = load_calibration(cal)
    q = c.pixels_to_plane(cam.project(np.array([[-0.3, 0.8, 0], [0.3, 1.2, 0]])))
    assert np.linalg.norm(q[1] - q[0]) == pytest.approx(np.hypot(0.6, 0.4), rel=0.01)


def test_render_a_simulated_trial(tmp_path):
    assert main(["simulate", "--speed", "3.0", "--duration", "1", "--out", str(tmp_path / "sim")]) == 0
    video = tmp_path / "sim.avi"
    assert main(["render", str(tmp_path / "sim" / "markers3d.csv"), "--markerset", "all", "--out", str(video),
                 "--seconds", "0.5", "--size", "320x240", "--fps", "30"]) == 0
    from gaitfit.io.video_tracks import load_video_tracks
    truth = load_video_tracks(tmp_path / "sim.truth.csv")
    assert truth.n_frames == 15 and np.isfinite(truth.pixels).any()
