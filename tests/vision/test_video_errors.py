"""Bad video input: clear errors or reported gaps, never a crash or invented positions."""
import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.vision.evaluate import labels_from_truth
from gaitfit.vision.pipeline import track_video
from gaitfit.vision.video import VideoReader, VideoWriter


def test_empty_file(tmp_path):
    p = tmp_path / "empty.avi"
    p.write_bytes(b"")
    with pytest.raises(InputError, match="empty"):
        VideoReader(p)


def test_not_a_video(tmp_path):
    p = tmp_path / "notes.avi"
    p.write_text("this is not a video\n" * 50)
    with pytest.raises(InputError, match="not a readable video"):
        VideoReader(p)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        VideoReader(tmp_path / "nope.avi")


def test_truncated_video_keeps_the_frames_it_has(tmp_path, clip452, markerset):
    truth, video = clip452
    data = video.read_bytes()
    cut = tmp_path / "cut.avi"
    cut.write_bytes(data[: len(data) // 2])
    names = markerset["names"]
    try:
        r = track_video(cut, names, markerset["groups"], labels_from_truth(truth.pixels, names))
    except InputError as exc:                 # acceptable: a clear message naming the file
        assert "cut.avi" in str(exc)
        return
    n = r.pixels.shape[0]
    assert 0 < n < truth.pixels.shape[0]
    assert r.truncated
    ok = ~np.isnan(r.pixels[..., 0])
    err = np.linalg.norm(r.pixels - truth.pixels[:n], axis=2)
    assert (err[ok & ~truth.hidden[:n]] < 1.0).all() and not (ok & truth.hidden[:n]).any()


def test_frames_without_markers_are_reported_gaps(tmp_path):
    p = tmp_path / "dark.avi"
    with VideoWriter(p, 30, (160, 120)) as w:
        for k in range(20):
            f = np.full((120, 160, 3), 30, np.uint8)
            if k < 10:
                import cv2
                cv2.circle(f, (40 + k, 60), 4, (240, 240, 240), -1)
            w.write(f)
    r = track_video(p, ["A"], [], {0: {0: (40.0, 60.0)}})
    assert r.pixels.shape == (20, 1, 2)
    assert not np.isnan(r.pixels[:10]).any() and np.isnan(r.pixels[10:]).all()
    assert (r.n_detections[10:] == 0).all()


def test_labels_past_the_end_are_an_error(tmp_path):
    p = tmp_path / "short.avi"
    with VideoWriter(p, 30, (64, 48)) as w:
        for _ in range(3):
            w.write(np.zeros((48, 64, 3), np.uint8))
    with pytest.raises(InputError, match="frame 10"):
        track_video(p, ["A"], [], {10: {0: (1.0, 1.0)}})
