"""Throughput of `gaitfit track --markerless` at 1280x720 (decoding included), lite and full, beside decode-only.

Makes (or reuses) out/bench/walk_1280x720.avi: the shipped real clip (data/sports2d_walk/walk.mp4)
resized to 1280x720 and played forward and back (MJPG, 30 fps), then in the same run times:
- decode only (VideoReader loop, BGR);
- the whole pipeline (track_markerless: motion box, search, per-frame crop + landmark model +
  decode + region, leg identity) with lite and with full;
and prints frames per second (wall clock), CPU seconds per frame (process time: on a shared
machine the wall clock also counts other people's work) and the machine. Run from the repo root:

    .venv/bin/python bench/bench_markerless.py [--loops 2] [--repeat 2] [--threads 2]
"""
from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

from gaitfit.vision.markerless.pipeline import track_markerless
from gaitfit.vision.video import VideoReader, VideoWriter

ROOT = Path(__file__).resolve().parents[1]
SIZE = (1280, 720)


def make_clip(loops: int) -> Path:
    import cv2
    out = ROOT / "out" / "bench" / f"walk_1280x720_x{loops}.avi"
    if out.exists():
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    with VideoReader(ROOT / "data" / "sports2d_walk" / "walk.mp4") as r:
        frames = [cv2.resize(f, SIZE, interpolation=cv2.INTER_AREA) for f in r]
    seq = (frames + frames[::-1]) * loops
    with VideoWriter(out, 30.0, SIZE) as w:
        for f in seq:
            w.write(f)
    return out


def timed(fn) -> tuple[float, float, object]:
    w0, c0 = time.perf_counter(), time.process_time()
    res = fn()
    return time.perf_counter() - w0, time.process_time() - c0, res


def decode_only(path) -> int:
    n = 0
    with VideoReader(path) as r:
        for _ in r:
            n += 1
    return n


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--loops", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2, help="cv2.setNumThreads (the target is a 2-core machine)")
    a = ap.parse_args()
    import cv2
    cv2.setNumThreads(a.threads)
    clip = make_clip(a.loops)
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cores visible, "
          f"load average {os.getloadavg()[0]:.1f}; OpenCV {cv2.__version__}, {a.threads} threads; clip {clip.name}")
    rows = {}
    for _ in range(a.repeat):
        wall, cpu, n = timed(lambda: decode_only(clip))
        rows.setdefault("decode only", []).append((n / wall, cpu / n * 1e3))
        for model in ("lite", "full"):
            wall, cpu, res = timed(lambda: track_markerless(clip, model=model))
            n = res.pixels.shape[0]
            rows.setdefault(f"pipeline {model}", []).append((n / wall, cpu / n * 1e3))
    print(f"{'what':<16} {'fps (median)':>12} {'best':>8} {'CPU ms/frame':>13}")
    for k, v in rows.items():
        fps, cpu = np.array(v).T
        print(f"{k:<16} {np.median(fps):12.1f} {fps.max():8.1f} {np.median(cpu):13.1f}")


if __name__ == "__main__":
    main()
