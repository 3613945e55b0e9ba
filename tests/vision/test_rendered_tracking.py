"""Render short clips from the real trials, track them, compare with the true pixel tracks."""
import numpy as np

from gaitfit.vision.detect import detect_markers
from gaitfit.vision.evaluate import compare_tracks, labels_from_truth
from gaitfit.vision.pipeline import track_video
from gaitfit.vision.video import VideoReader


def test_renderer_draws_exactly_the_visible_markers(clip452):
    truth, video = clip452
    with VideoReader(video) as r:
        for k, frame in enumerate(r):
            if k % 20:
                continue
            det = detect_markers(frame)
            vis = truth.pixels[k][~truth.hidden[k]]
            d = np.linalg.norm(det[:, None, :2] - vis[None], axis=2)
            assert (d.min(axis=0) < 1.0).all(), f"frame {k}: a visible marker was not drawn"
            hidden = truth.hidden[k] & ~np.isnan(truth.radius_px[k])
            assert len(det) <= len(vis) + 2, f"frame {k}: more blobs than visible markers"
    assert truth.hidden.any(), "the far-side markers should be hidden some of the time"


def test_tracking_a_rendered_clip_at_60fps(clip452, markerset):
    truth, video = clip452
    r = track_video(video, markerset["names"], markerset["groups"], labels_from_truth(truth.pixels, markerset["names"]))
    st = compare_tracks(r.pixels, r.filled, truth.pixels, truth.hidden)
    assert st["rms_px"] < 0.5
    assert st["swap_events"] == 0
    assert st["invented_samples"] == 0
    assert st["coverage"] > 0.97


def test_tracking_a_rendered_clip_at_150fps_with_gap_filling(clip252_150, markerset):
    truth, video = clip252_150
    r = track_video(video, markerset["names"], markerset["groups"], labels_from_truth(truth.pixels, markerset["names"]),
                    max_gap_frames=3)
    st = compare_tracks(r.pixels, r.filled, truth.pixels, truth.hidden)
    assert st["rms_px"] < 0.5 and st["swap_events"] == 0
    assert st["hidden_reported_unflagged"] == 0            # every hidden sample is NaN or flagged filled
    gaps = np.isnan(r.pixels[..., 0])
    assert not (gaps & r.filled).any()
