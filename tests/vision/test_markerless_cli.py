"""End to end: `gaitfit track VIDEO --markerless` on cuts of the shipped real clip, and bad input.

Clips are cut from data/sports2d_walk/walk.mp4 (two people walking in side view, real light)
into a temporary folder: the first frames as they are, a portrait crop around the walker in
front, a clip where the walker is replaced by an empty background (leaving the frame), one of
grey noise (no person).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gaitfit.cli import main
from gaitfit.io.video_tracks import load_video_tracks

ROOT = Path(__file__).resolve().parents[2]
CLIP = ROOT / "data" / "sports2d_walk" / "walk.mp4"
N = 12


def _frames(n=N):
    import cv2
    cap = cv2.VideoCapture(str(CLIP))
    out = [cap.read()[1] for _ in range(n)]
    cap.release()
    return out


def _write(path, frames, fps=30.0):
    from gaitfit.vision.video import VideoWriter
    h, w = frames[0].shape[:2]
    with VideoWriter(path, fps, (w, h)) as wr:
        for f in frames:
            wr.write(f)
    return path


@pytest.fixture(scope="module")
def cut(tmp_path_factory):
    return _write(tmp_path_factory.mktemp("ml") / "walk.avi", _frames())


def test_track_markerless_writes_the_landmark_set(cut, tmp_path, capsys):
    out = tmp_path / "t.csv"
    assert main(["track", str(cut), "--markerless", "--model", "lite", "--out", str(out)]) == 0
    tr = load_video_tracks(out)
    assert tr.names[:4] == ("L.Shoulder", "R.Shoulder", "L.Hip", "R.Hip") and len(tr.names) == 12
    assert tr.n_frames == N and not tr.meta["metric"]
    heel = tr.pixels[:, tr.names.index("R.Heel")]
    hip = tr.pixels[:, tr.names.index("R.Hip")]
    seen = np.isfinite(heel[:, 1]) & np.isfinite(hip[:, 1])
    assert seen.sum() >= N // 2
    # the walker in front: heels below the hips by about a leg length (~300 px in this clip), and never
    # the other person (on the box, hips near v = 300 px): one person followed throughout
    assert np.all(heel[seen, 1] - hip[seen, 1] > 150)
    assert np.all((hip[seen, 0] > 1000) & (hip[seen, 1] > 600))
    text = capsys.readouterr().out
    assert "BlazePose lite" in text and "legs:" in text


def test_user_box_starts_the_tracker(cut, tmp_path):
    out = tmp_path / "t.csv"
    assert main(["track", str(cut), "--markerless", "--model", "lite", "--roi", "1000,450,450,500",
                 "--out", str(out)]) == 0
    tr = load_video_tracks(out)
    hip = tr.pixels[:, tr.names.index("R.Hip")]
    assert np.isfinite(hip[0]).all() and 1000 < hip[0, 0] < 1450


@pytest.mark.parametrize("roi, msg", [("10,20,30", "X,Y,W,H"), ("0,0,-5,10", "must be > 0"),
                                      ("5000,5000,100,100", "outside")])
def test_bad_box_is_a_clear_error(cut, tmp_path, capsys, roi, msg):
    assert main(["track", str(cut), "--markerless", "--roi", roi, "--out", str(tmp_path / "t.csv")]) == 2
    assert msg in capsys.readouterr().err


def test_no_person_is_a_clear_error(tmp_path, capsys):
    rng = np.random.default_rng(5)
    frames = [np.clip(120 + rng.normal(0, 3, (360, 640, 3)), 0, 255).astype(np.uint8) for _ in range(8)]
    video = _write(tmp_path / "empty.avi", frames)
    out = tmp_path / "t.csv"
    assert main(["track", str(video), "--markerless", "--model", "lite", "--out", str(out)]) == 2
    assert "no person found" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.filterwarnings("ignore:Mean of empty slice")
def test_walker_leaving_the_frame_gives_gaps_not_a_track(tmp_path, capsys):
    frames = _frames()
    empty = frames[0].copy()
    empty[380:994, 950:1768] = empty[380:994, 950:951]          # the walker's area smeared into background
    video = _write(tmp_path / "leave.avi", frames[:8] + [empty] * 5)
    out = tmp_path / "t.csv"
    assert main(["track", str(video), "--markerless", "--model", "lite", "--out", str(out)]) == 0
    tr = load_video_tracks(out)
    hip = np.nanmean(tr.pixels[:, [tr.names.index("L.Hip"), tr.names.index("R.Hip")], 0], axis=1)
    assert np.isfinite(hip[:6]).sum() >= 4 and 1000 < np.nanmedian(hip[:6]) < 1500     # the walker
    assert np.isnan(tr.pixels[10:]).all()       # not the other person on the box, not a guess
    assert "gaps" in capsys.readouterr().out


def test_portrait_clip(tmp_path, capsys):
    frames = [np.ascontiguousarray(f[:, 950:1560]) for f in _frames(8)]     # 610 x 994, the walker in front
    video = _write(tmp_path / "portrait.avi", frames)
    out = tmp_path / "t.csv"
    assert main(["track", str(video), "--markerless", "--model", "lite", "--out", str(out)]) == 0
    assert "portrait video" in capsys.readouterr().out
    tr = load_video_tracks(out)
    assert np.isfinite(tr.pixels[:, tr.names.index("R.Knee"), 0]).sum() >= 4


def test_variable_frame_rate_uses_the_file_timestamps():
    from gaitfit.vision.markerless.pipeline import frame_times
    regular = np.arange(10) * 1000 / 30
    t, vfr = frame_times(regular, 30.0)
    assert not vfr and np.allclose(t, np.arange(10) / 30)
    irregular = np.cumsum([0, 33, 33, 50, 33, 20, 33, 33, 66, 33]).astype(float)
    t, vfr = frame_times(irregular, 30.0)
    assert vfr and np.allclose(t, irregular / 1000)


def _reports(path, duration_s=1.0, v=3.0):
    """A fake treadmill's HID reports for `gaitfit record --replay-reports` (as tests/vision/test_record_camera.py)."""
    from gaitfit.hardware.config import load_treadmill_config
    from gaitfit.hardware.fake import counter_script, format_report_script
    from gaitfit.hardware.transport import DeviceInfo
    cfg = load_treadmill_config("generic")
    pulses = np.arange(1, int(v * duration_s / cfg.delta_s_m) + 1) * cfg.delta_s_m / v
    info = DeviceInfo(cfg.vendor_id, cfg.product_id, serial_number="FAKE-CAM")
    path.write_text(format_report_script(counter_script(pulses, layout=cfg.report, info=info)))
    return path


def test_record_camera_then_track_markerless(tmp_path):
    """`gaitfit record --camera` (a cut of the real clip standing in for the camera, the fake HID transport
    for the treadmill), then `gaitfit track --markerless` on the recorded file with its frame times."""
    import subprocess
    import sys

    from gaitfit.vision.capture import load_frame_times
    cam = _write(tmp_path / "cam.avi", [np.ascontiguousarray(f[::2, ::2]) for f in _frames(N)])
    rec = tmp_path / "rec"
    res = subprocess.run([sys.executable, "-m", "gaitfit", "record", "--replay-reports",
                          str(_reports(tmp_path / "s.reports", duration_s=3.0)), "--camera", str(cam),
                          "--out", str(rec)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    out = tmp_path / "t.csv"
    assert main(["track", str(rec / "video.avi"), "--markerless", "--model", "lite",
                 "--frame-times", str(rec / "frames.csv"), "--out", str(out)]) == 0
    tr = load_video_tracks(out)
    times = load_frame_times(rec / "frames.csv")
    np.testing.assert_allclose(tr.times_s, times[:tr.n_frames], atol=1e-6)
    assert tr.n_frames >= 3 and np.isfinite(tr.pixels[:, tr.names.index("R.Hip"), 0]).mean() >= 0.5


def test_calibration_gives_plane_metres(cut, tmp_path, capsys):
    """With a plane calibration the tracks carry metres: the walker's hips sit 0.6-1.2 m above her heels
    (the plane scale set so that 200 px = 1 m at her distance: she is about 330 px tall)."""
    from gaitfit.io.calibration import save_calibration
    from gaitfit.vision.calibration import Calibration, plane_from_two_points
    from gaitfit.vision.camera import Camera
    cam = Camera(fx_px=1500.0, fy_px=1500.0, cx_px=884.0, cy_px=497.0, width_px=1768, height_px=994)
    cal = Calibration(cam, plane_h=plane_from_two_points(cam, (800.0, 900.0), (1000.0, 900.0), 1.0),
                      plane_method="two-points")
    save_calibration(tmp_path / "cal.toml", cal)
    out = tmp_path / "t.csv"
    assert main(["track", str(cut), "--markerless", "--model", "lite", "--calibration", str(tmp_path / "cal.toml"),
                 "--events", str(tmp_path / "ev.csv"), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "fewer than 4 steps" in text and not (tmp_path / "ev.csv").exists()    # walking, 12 frames: no events
    tr = load_video_tracks(out)
    assert tr.meta["metric"]
    hip, heel = tr.marker("R.Hip")[:, 1], tr.marker("R.Heel")[:, 1]
    ok = np.isfinite(hip) & np.isfinite(heel)
    assert ok.sum() >= 4 and np.all((hip[ok] - heel[ok] > 0.6) & (hip[ok] - heel[ok] < 1.2))


def test_markerless_options_without_markerless_are_refused(cut, tmp_path, capsys):
    assert main(["track", str(cut), "--out", str(tmp_path / "t.csv")]) == 2
    assert "--markerless" in capsys.readouterr().err
    assert main(["track", str(cut), "--markerset", "video_side", "--roi", "1,2,3,4", "--out", str(tmp_path / "t.csv")]) == 2
    assert "belong to --markerless" in capsys.readouterr().err


def test_motion_box_finds_what_moves(tmp_path):
    from gaitfit.vision.markerless.pipeline import motion_box
    frames = []
    for k in range(30):
        img = np.full((360, 640, 3), 90, np.uint8)
        img[100:260, 300 + 2 * k:340 + 2 * k] = 200                 # a 40x160 block moving 2 px a frame
        frames.append(img)
    x, y, w, h = motion_box(_write(tmp_path / "m.avi", frames))
    assert x <= 300 and x + w >= 340 + 58 and y <= 100 and y + h >= 260     # holds the whole path
    assert w < 300 and h < 300                                         # and not the whole frame
    still = _write(tmp_path / "s.avi", [np.full((360, 640, 3), 90, np.uint8)] * 10)
    assert motion_box(still) is None


def test_one_person_per_clip():
    from gaitfit.vision.markerless.pipeline import identities
    size = (1000, 1000)
    roi_a, roi_b = np.array([0.3, 0.5, 0.3, 0.3, 0.0]), np.array([0.8, 0.2, 0.15, 0.15, 0.0])
    found = np.array([1, 1, 1, 0, 1, 1, 0, 1, 1, 1], bool)
    rois = np.array([roi_a, roi_a, roi_a, roi_a, roi_b, roi_b, roi_b, roi_a, roi_a, roi_a])
    np.testing.assert_array_equal(identities(found, rois, size), [0, 0, 0, -1, 1, 1, -1, 0, 0, 0])
