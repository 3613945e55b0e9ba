"""Accuracy of `gaitfit track` on videos rendered from the real trials (issue 5's table).

For each trial of ../shared/data/rbds and each frame rate: render 1280x720 video of the
video_side marker set (MJPG .avi under out/vision/), label each marker where it is first
visible (0.5 px clicks from the truth, as a person would), track, and compare with the
true pixel tracks. Run from the repo root:

    .venv/bin/python bench/eval_tracking.py [--seconds 30] [--fps 150 60] [--max-gap-frames 5] [--reuse]
                                            [--auto-labels]
"""
from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

from gaitfit.io.rbds import load_rbds_markers
from gaitfit.io.video_tracks import load_video_markerset
from gaitfit.vision.evaluate import compare_tracks, labels_from_truth
from gaitfit.vision.pipeline import track_video
from gaitfit.vision.render import RenderSettings, render_truth
from gaitfit.vision.scene import FramePainter
from gaitfit.vision.video import VideoWriter

ROOT = Path(__file__).resolve().parents[1]
TRIALS = ("RBDS0041runT252", "RBDS0041runT352", "RBDS0041runT452")


def one(trial: str, fps: float, seconds: float, max_gap: int, ms: dict, out: Path, reuse: bool, auto: bool) -> dict:
    tracks = load_rbds_markers(ROOT.parent / "shared" / "data" / "rbds" / f"{trial}.txt").select(ms["names"])
    s = RenderSettings(fps=fps, seconds=seconds, marker_diameter_m=ms["marker_diameter_m"])
    truth, blur, caps, pos = render_truth(tracks, s)
    video = out / f"{trial}_{int(fps)}fps_{int(seconds)}s.avi"
    t0 = time.perf_counter()
    if not (reuse and video.exists()):
        painter = FramePainter(s, truth, blur, caps, pos)
        with VideoWriter(video, fps, (s.width_px, s.height_px)) as w:
            for k in range(len(truth.times_s)):
                w.write(painter.frame(k))
    t_render = time.perf_counter() - t0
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--fps", type=float, nargs="+", default=[150.0, 60.0])
    ap.add_argument("--max-gap-frames", type=int, default=5)
    ap.add_argument("--trials", nargs="+", default=list(TRIALS))
    ap.add_argument("--reuse", action="store_true", help="reuse videos already rendered under out/vision/")
    ap.add_argument("--auto-labels", action="store_true",
                    help="label from the marker set's template (as `gaitfit track` without --labels)")
    a = ap.parse_args()
    ms = load_video_markerset("video_side")
    out = ROOT / "out" / "vision"
    out.mkdir(parents=True, exist_ok=True)
    import os
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}; "
          f"labels: {'template (automatic)' if a.auto_labels else 'first-visible clicks from the truth (0.5 px)'}; "
          f"gap filling up to {a.max_gap_frames} frames")
    print("| trial | fps | frames | RMS px | p99 px | max px | swaps | hidden | hidden reported unflagged | "
          "filled | filled RMS / max px | coverage | flagged frames | track fps |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    rows = []
    for trial in a.trials:
        for fps in a.fps:
            st = one(trial, fps, a.seconds, a.max_gap_frames, ms, out, a.reuse, a.auto_labels)
            rows.append(st)
            print(f"| {trial} | {fps:g} | {st['frames']} | {st['rms_px']:.3f} | {st['p99_px']:.3f} | {st['max_px']:.3f} | "
                  f"{st['swap_events']} | {st['hidden_samples']} | {st['hidden_reported_unflagged']} | "
                  f"{st['filled_samples']} | {st['filled_rms_px']:.2f} / {st['filled_max_px']:.1f} | {st['coverage']:.4f} | {st['flagged_frames']} | {st['track_fps']:.0f} |",
                  flush=True)
    (out / "eval_tracking.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
