"""Accuracy of `gaitfit track` on videos rendered from real marker trials (issue 5's table,
docs/vision.md): render 1280x720 video of the video_side marker set (gaitfit.vision.render), label
each marker where it is first visible (0.5 px clicks from the truth, as a person would) or from the
marker set's template, track (gaitfit.vision.pipeline.track_video) and compare with the true pixel
tracks (gaitfit.vision.evaluate.compare_tracks), hidden markers' filled positions included.
bench/eval_tracking.py prints this per trial and frame rate. Imports cv2: a command's edge only.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from gaitfit.io.rbds import load_rbds_markers

TRIALS = ("RBDS0041runT252", "RBDS0041runT352", "RBDS0041runT452")


def render(tracks, s, video: Path, reuse: bool = False):
    """Render the tracks' video (unless `reuse` and it exists): (truth, marker positions, seconds)."""
    from gaitfit.vision.render import render_truth
    from gaitfit.vision.scene import FramePainter
    from gaitfit.vision.video import VideoWriter
    truth, blur, caps, pos = render_truth(tracks, s)
    t0 = time.perf_counter()
    if not (reuse and video.exists()):
        painter = FramePainter(s, truth, blur, caps, pos)
        with VideoWriter(video, s.fps, (s.width_px, s.height_px)) as w:
            for k in range(len(truth.times_s)):
                w.write(painter.frame(k))
    return truth, pos, time.perf_counter() - t0


def one(marker_file: Path, fps: float, seconds: float, max_gap: int, ms: dict, out: Path, reuse: bool, auto: bool) -> dict:
    """One trial at one frame rate: the tracking statistics, filled-sample errors and speeds."""
    from gaitfit.vision.evaluate import compare_tracks, labels_from_truth
    from gaitfit.vision.pipeline import track_video
    from gaitfit.vision.render import RenderSettings
    trial = marker_file.stem
    tracks = load_rbds_markers(marker_file).select(ms["names"])
    s = RenderSettings(fps=fps, seconds=seconds, marker_diameter_m=ms["marker_diameter_m"])
    video = out / f"{trial}_{int(fps)}fps_{int(seconds)}s.avi"
    truth, pos, t_render = render(tracks, s, video, reuse)
    if auto:
        from gaitfit.vision.autolabel import labels_from_template
        labels = labels_from_template(video, ms)
    else:
        labels = labels_from_truth(truth.pixels, ms["names"])
    r = track_video(video, ms["names"], ms["groups"], labels, max_gap_frames=max_gap)
    st = compare_tracks(r.pixels, r.filled, truth.pixels, truth.hidden)
    unmasked = truth.camera.project(pos)            # where hidden markers really were
    fe = np.linalg.norm(r.pixels - unmasked, axis=2)[r.filled]
    fe = fe[np.isfinite(fe)]                         # (markers missing in the lab data have no truth)
    st["filled_rms_px"] = float(np.sqrt(np.mean(fe ** 2))) if fe.size else float("nan")
    st["filled_max_px"] = float(fe.max()) if fe.size else float("nan")
    st.update(trial=trial, fps=fps, track_fps=len(truth.times_s) / r.elapsed_s, render_fps=len(truth.times_s) / max(t_render, 1e-9),
              flagged_frames=len(r.flagged_frames), repaired=r.repaired)
    return st
