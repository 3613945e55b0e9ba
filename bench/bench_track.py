"""Throughput of `gaitfit track` at 1280x720 (decoding included) next to decode-only of the same file.

Renders (or reuses) a 1280x720 150 fps video of the 3.5 m/s trial under out/vision/, then in
the same run times: decode only (VideoReader loop), and decode + detect + track (track_video,
decoding in its own thread). Run from the repo root:

    .venv/bin/python bench/bench_track.py [--seconds 10] [--repeat 3]
"""
from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

from gaitfit.io.rbds import load_rbds_markers
from gaitfit.io.video_tracks import load_video_markerset
from gaitfit.vision.evaluate import labels_from_truth
from gaitfit.vision.pipeline import track_video
from gaitfit.vision.render import RenderSettings, render_truth
from gaitfit.vision.scene import FramePainter
from gaitfit.vision.video import VideoReader, VideoWriter

ROOT = Path(__file__).resolve().parents[1]


def decode_only(path, gray: bool) -> tuple[int, float]:
    t0 = time.perf_counter()
    n = 0
    with VideoReader(path, gray=gray) as r:
        for _ in r:
            n += 1
    return n, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    import cv2
    ms = load_video_markerset("video_side")
    tracks = load_rbds_markers(ROOT.parent / "shared" / "data" / "rbds" / "RBDS0041runT352.txt").select(ms["names"])
    s = RenderSettings(fps=150.0, seconds=a.seconds)
    truth, blur, caps, pos = render_truth(tracks, s)
    video = ROOT / "out" / "vision" / f"bench_T352_150fps_{int(a.seconds)}s.avi"
    if not video.exists():
        painter = FramePainter(s, truth, blur, caps, pos)
        with VideoWriter(video, s.fps, (s.width_px, s.height_px)) as w:
            for k in range(len(truth.times_s)):
                w.write(painter.frame(k))
    labels = labels_from_truth(truth.pixels, ms["names"])
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores visible, affinity "
          f"{len(os.sched_getaffinity(0))} cores, python {platform.python_version()}, OpenCV {cv2.__version__}, "
          f"cv2 threads {cv2.getNumThreads()}")
    print(f"video: {video.name}, 1280x720, {len(truth.times_s)} frames, MJPG")
    best = {"bgr": 0.0, "luma": 0.0, "track": 0.0}
    runs = []
    for k in range(a.repeat):
        n, t_bgr = decode_only(video, gray=False)
        _, t_luma = decode_only(video, gray=True)
        r = track_video(video, ms["names"], ms["groups"], labels)
        fps = {"bgr": n / t_bgr, "luma": n / t_luma, "track": r.pixels.shape[0] / r.elapsed_s}
        best = {key: max(best[key], fps[key]) for key in best}
        runs.append(fps)
        print(f"run {k + 1}: decode only BGR {fps['bgr']:6.1f} fps, luma {fps['luma']:6.1f} fps | "
              f"decode + detect + track {fps['track']:6.1f} fps | ratio to BGR decode {fps['track'] / fps['bgr']:.2f}, "
              f"to luma decode {fps['track'] / fps['luma']:.2f}")
    print(f"best of {a.repeat}: decode only BGR {best['bgr']:.1f} fps, luma {best['luma']:.1f} fps; tracking "
          f"{best['track']:.1f} fps; ratio {best['track'] / best['bgr']:.2f} (BGR), {best['track'] / best['luma']:.2f} "
          f"(luma); targets >= 300 fps and >= 0.70")
    med = {key: float(np.median([r[key] for r in runs])) for key in best}
    print(f"median of {a.repeat}: decode only BGR {med['bgr']:.1f} fps, luma {med['luma']:.1f} fps; tracking "
          f"{med['track']:.1f} fps; ratio {med['track'] / med['bgr']:.2f} (BGR), {med['track'] / med['luma']:.2f} (luma)")


if __name__ == "__main__":
    main()
