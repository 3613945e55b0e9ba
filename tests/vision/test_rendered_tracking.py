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


def test_template_labels_match_the_truth(clip452, markerset):
    from gaitfit.vision.autolabel import labels_from_template
    truth, video = clip452
    labels = labels_from_template(video, markerset)
    (frame, lab), = labels.items()
    assert len(lab) == len(markerset["names"])
    for m, xy in lab.items():
        assert np.linalg.norm(np.array(xy) - truth.pixels[frame, m]) < 0.5


def test_template_labelling_refuses_a_frame_with_a_missing_marker(clip452, markerset):
    from gaitfit.vision.autolabel import label_frame
    truth, video = clip452
    with VideoReader(video) as r:
        frames = [f for _, f in zip(range(40), r)]
    for k, f in enumerate(frames):
        det = detect_markers(f)
        if label_frame(det, markerset) is not None:
            # drop the detection of one marker: the frame must not be labelled wrongly
            m = markerset["names"].index("R.Thigh.Top.Lateral")
            keep = np.linalg.norm(det[:, :2] - truth.pixels[k, m], axis=1) > 1
            lab = label_frame(det[keep], markerset)
            assert lab is None or all(np.linalg.norm(np.array(xy) - truth.pixels[k, i]) < 0.5
                                      for i, xy in lab.items())
            return
    raise AssertionError("no frame of the clip could be labelled from the template")
