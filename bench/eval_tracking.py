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
from pathlib import Path

from gaitfit.evaluation.tracking import TRIALS
from gaitfit.evaluation.tracking import one as _one
from gaitfit.io.video_tracks import load_video_markerset

ROOT = Path(__file__).resolve().parents[1]


def one(trial: str, fps: float, seconds: float, max_gap: int, ms: dict, out: Path, reuse: bool, auto: bool) -> dict:
    return _one(ROOT.parent / "shared" / "data" / "rbds" / f"{trial}.txt", fps, seconds, max_gap, ms, out, reuse, auto)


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
