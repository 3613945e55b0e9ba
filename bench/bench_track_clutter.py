"""Tracking a cluttered render (blur, noise, distortion, textured background, distractors) next to decode-only.

In one run, alternating so that both see the same machine load: decode only (VideoReader,
luma plane, the tracker's own input), automatic labelling, and decode + detect + track
(track_video, decoding in its own thread). Then accuracy against the render's truth
(RMS, swaps, markers visible but never tracked) and, with --long-seconds, the peak memory
and speed of `gaitfit track` in a child process on a long clip made by playing the render
forward and backward (a ping-pong loop keeps the motion continuous) into out/vision/.
The load average is printed with every figure (the machine may be shared).

    .venv/bin/python bench/bench_track_clutter.py [--repeat 3] [--long-seconds 30]
"""
from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from gaitfit.io.video_tracks import load_video_markerset
from gaitfit.vision.autolabel import labels_from_template
from gaitfit.vision.autolabel_body import far_pelvis_anchors
from gaitfit.vision.detect import DetectSettings
from gaitfit.vision.evaluate import compare_tracks
from gaitfit.vision.pipeline import track_video
from gaitfit.vision.video import VideoReader, VideoWriter

ROOT = Path(__file__).resolve().parents[1]
CLIP = ROOT.parent / "shared" / "data" / "video" / "rbds002_t25_150fps"


def load() -> str:
    return "load %.1f %.1f %.1f" % os.getloadavg()


def decode_only(path) -> float:
    t0 = time.perf_counter()
    n = 0
    with VideoReader(path, gray=True) as r:
        for _ in r:
            n += 1
    return n / (time.perf_counter() - t0)


def load_truth(path, names) -> tuple[np.ndarray, np.ndarray]:
    """truth [frame, marker, 2] (NaN where hidden or not rendered) and hidden [frame, marker]."""
    rows = list(csv.DictReader(open(path)))
    truth = np.full((len(rows), len(names), 2), np.nan)
    for f, r in enumerate(rows):
        for m, n in enumerate(names):
            if f"{n}_x_px" in r and r[f"{n}_visible"] == "1":
                truth[f, m] = float(r[f"{n}_x_px"]), float(r[f"{n}_y_px"])
    return truth, np.isnan(truth[..., 0])


def ping_pong(src: Path, dst: Path, seconds: float) -> Path:
    if dst.exists():
        return dst
    with VideoReader(src) as r:       # the bench holds the 4 s render (1.6 GB); gaitfit track never does
        frames, fps = [f for f in r], r.fps
    order = list(range(len(frames))) + list(range(len(frames) - 2, 0, -1))
    n = int(seconds * fps)
    with VideoWriter(dst, fps, frames[0].shape[1::-1]) as w:
        for k in range(n):
            w.write(frames[order[k % len(order)]])
    return dst


# The child's own peak (VmHWM of its address space after exec): ru_maxrss would also count the
# bench's pages, shared with the child between fork and exec.
CHILD = ("import sys\nfrom gaitfit.cli import main\nrc = main(sys.argv[1:])\n"
         "hwm = [x for x in open('/proc/self/status') if x.startswith('VmHWM')][0].split()[1]\n"
         "print(f'peak_rss_kb {hwm}')\nsys.exit(rc)")


def long_run(video: Path, out: Path) -> tuple[float, float, float]:
    """(fps, peak RSS MB, wall s) of `gaitfit track` on a long clip, in a child process that reports its own peak."""
    cmd = [sys.executable, "-c", CHILD, "track", str(video), "--markerset", "video_sagittal", "--out", str(out)]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    wall = time.perf_counter() - t0
    if p.returncode:
        raise SystemExit(f"gaitfit track failed ({p.returncode}): {p.stderr[-2000:]}")
    line = next(x for x in p.stdout.splitlines() if x.startswith("tracked"))
    fps = float(line.split(" at ")[1].split()[0])
    peak = next(x for x in p.stdout.splitlines() if x.startswith("peak_rss_kb"))
    return fps, float(peak.split()[1]) / 1024, wall


def with_distractors(frames, truth, k: int, seed: int):
    """The frames with k marker-like discs (10 px, grey 240) each, at random places > 20 px from every marker."""
    import cv2
    rng = np.random.default_rng(seed)
    out = []
    for f, frame in enumerate(frames):
        img = frame.copy()
        xy = rng.uniform((20, 20), (img.shape[1] - 20, img.shape[0] - 20), size=(3 * k + 10, 2))
        tr = truth[f][~np.isnan(truth[f, :, 0])]
        far = np.linalg.norm(xy[:, None] - tr[None], axis=2).min(axis=1) > 20 if len(tr) else np.ones(len(xy), bool)
        for x, y in xy[far][:k]:
            cv2.circle(img, (int(x), int(y)), 5, 240, -1, lineType=cv2.LINE_AA)
        out.append(img)
    return out


def flatness(video, ms, labels, truth, counts, n_frames: int) -> None:
    """Per-frame detection and tracking cost, and swaps, as distractor blobs are added to each frame."""
    from gaitfit.vision.detect import detect_markers
    from gaitfit.vision.pipeline import EXTRAPOLATE_S
    from gaitfit.vision.track import Tracker
    with VideoReader(video, gray=True) as r:
        frames = [f for _, f in zip(range(n_frames), r)]
        max_extra = max(1, int(round(EXTRAPOLATE_S * r.fps)))
    detect = DetectSettings(**ms["detection"])
    for k in counts:
        imgs = with_distractors(frames, truth, k, seed=k)
        t0 = time.perf_counter()
        dets = [detect_markers(f, detect) for f in imgs]
        t1 = time.perf_counter()
        tracker = Tracker(ms["names"], ms["groups"], labels, anchors=far_pelvis_anchors(ms, labels))
        px = np.array([tracker.step(d, max_extra) for d in dets])
        t2 = time.perf_counter()
        from gaitfit.vision.evaluate import compare_tracks
        st = compare_tracks(px, np.zeros(px.shape[:2], bool), truth[:n_frames], np.isnan(truth[:n_frames, :, 0]))
        print(f"{k:5d} distractors a frame ({np.mean([len(d) for d in dets]):6.1f} blobs): detect "
              f"{1e3 * (t1 - t0) / n_frames:5.2f} ms, track {1e3 * (t2 - t1) / n_frames:5.2f} ms a frame; "
              f"RMS {st['rms_px']:.3f} px, coverage {100 * st['coverage']:.1f} %, swapped samples "
              f"{st['swapped_samples']} ({load()})")


def accuracy(res, truth, hidden, names) -> None:
    n = min(len(truth), res.pixels.shape[0])
    st = compare_tracks(res.pixels[:n], res.filled[:n], truth[:n], hidden[:n])
    visible = (~hidden[:n]).any(axis=0)
    tracked = (~np.isnan(res.pixels[:n, :, 0])).any(axis=0)
    missed = [names[m] for m in range(len(names)) if visible[m] and not tracked[m]]
    print(f"accuracy: RMS {st['rms_px']:.3f} px, p99 {st['p99_px']:.2f} px, coverage {100 * st['coverage']:.1f} %, "
          f"swapped samples {st['swapped_samples']} ({st['swap_events']} events), invented {st['invented_samples']}; "
          f"visible but never tracked: {', '.join(missed) or 'none'}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--long-seconds", type=float, default=0.0, help="also a long ping-pong clip (0 = skip)")
    ap.add_argument("--distractors", default="", help="comma-separated blob counts to add per frame, e.g. 0,30,100,300")
    a = ap.parse_args()
    import cv2
    ms = load_video_markerset("video_sagittal")
    video = CLIP / "video.mp4"
    print(f"{os.cpu_count()} cores, OpenCV {cv2.__version__}, video {video.parent.name}/{video.name}")
    t0 = time.perf_counter()
    labels = labels_from_template(video, ms)
    print(f"automatic labels: {time.perf_counter() - t0:.2f} s ({load()})")
    detect = DetectSettings(**ms["detection"])
    anchors = far_pelvis_anchors(ms, labels)        # as `gaitfit track` does for a landmark set
    runs = []
    for k in range(a.repeat):
        dec = decode_only(video)
        res = track_video(video, ms["names"], ms["groups"], labels, detect=detect, anchors=anchors)
        trk = res.pixels.shape[0] / res.elapsed_s
        runs.append((dec, trk))
        print(f"run {k + 1}: decode only {dec:6.1f} fps | decode + detect + track {trk:6.1f} fps | "
              f"ratio {trk / dec:.2f} ({load()})")
    dec, trk = np.median(np.array(runs), axis=0)
    print(f"median of {a.repeat}: decode only {dec:.1f} fps, tracking {trk:.1f} fps, ratio {trk / dec:.2f}; "
          f"targets >= 200 fps and >= 0.50")
    truth, hidden = load_truth(CLIP / "truth_px.csv", ms["names"])
    accuracy(res, truth, hidden, ms["names"])
    if a.distractors:
        flatness(video, ms, labels, truth, [int(k) for k in a.distractors.split(",")], n_frames=150)
    if a.long_seconds:
        clip = ping_pong(video, ROOT / "out" / "vision" / f"clutter_pingpong_{int(a.long_seconds)}s.avi",
                         a.long_seconds)
        dec = decode_only(clip)
        fps, rss, wall = long_run(clip, ROOT / "out" / "vision" / "clutter_long_tracks.csv")
        print(f"long clip {a.long_seconds:g} s: decode only {dec:.1f} fps | gaitfit track {fps:.1f} fps "
              f"(ratio {fps / dec:.2f}), whole command {wall:.1f} s, peak memory {rss:.0f} MB ({load()}); "
              f"target < 500 MB")


if __name__ == "__main__":
    main()
