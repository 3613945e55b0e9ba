"""`gaitfit track VIDEO --markerless`: BlazePose landmark tracks (no markers) in the video tracks format."""
from __future__ import annotations

import sys

from gaitfit.errors import InputError

MARKERSET = "video_markerless"


def parse_box(text: str) -> tuple[float, float, float, float]:
    """'X,Y,W,H' pixels -> a box; W, H > 0."""
    parts = text.split(",")
    try:
        x, y, w, h = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"--roi {text!r}: expected X,Y,W,H in pixels, e.g. --roi 400,80,300,600") from None
    if not (w > 0 and h > 0):
        raise InputError(f"--roi {text!r}: width and height must be > 0")
    return x, y, w, h


def _progress(n_total):
    def show(frame, fps, lost):
        sys.stderr.write(f"\rframes {frame}/{n_total or '?'}  {fps:5.1f} fps  frames without a pose {lost}   ")
        sys.stderr.flush()
    return show


def _check_box(box, size, video):
    x, y, w, h = box
    if x + w <= 0 or y + h <= 0 or x >= size[0] or y >= size[1]:
        raise InputError(f"--roi {x:g},{y:g},{w:g},{h:g}: the box lies outside the {size[0]}x{size[1]} frames of {video}")


def _print_gait(res, events_path=None) -> None:
    """Cadence, stride and support time from the label-free heel envelope (running clips); the events file."""
    from gaitfit.atomic import write_atomic
    from gaitfit.vision.markerless.events import events_csv_text, markerless_gait
    legs = res.legs.legs_px
    g = markerless_gait(legs[:, :, 3, 1], legs[:, :, 4, 1], res.fps, res.legs.body_scale_px)
    if g is None:
        print("gait: fewer than 4 steps with a clear heel contact (a running clip is needed for events)"
              + ("; no events file written" if events_path else ""))
        return
    if events_path:
        write_atomic(events_path, events_csv_text(g))
        print(f"events -> {events_path}")
    print(f"gait: {g.strikes_s.size} strikes; cadence {g.cadence_spm:.1f} steps/min (95 % {g.cadence_ci_spm[0]:.1f}-"
          f"{g.cadence_ci_spm[1]:.1f}); stride {g.stride_s:.3f} s; feet alternate at {100 * g.alternating_share:.0f} % "
          f"of strikes; support {1e3 * g.support_s:.0f} ± {1e3 * g.support_sd_s:.0f} ms: {g.reason}")


def run(args) -> int:
    import numpy as np

    from gaitfit.io.calibration import load_calibration
    from gaitfit.io.video_tracks import load_video_markerset, save_video_tracks
    from gaitfit.vision.markerless.pipeline import markerless_tracks, track_markerless
    from gaitfit.vision.video import VideoReader

    ms = load_video_markerset(args.markerset or MARKERSET)
    calib = load_calibration(args.calibration) if args.calibration else None
    box = parse_box(args.roi) if args.roi else None
    with VideoReader(args.video) as r:
        n_total, size = r.frame_count, (r.width_px, r.height_px)
    if box is not None:
        _check_box(box, size, args.video)
    res = track_markerless(args.video, model=args.model, roi_box=box, progress=_progress(n_total))
    tracks = markerless_tracks(res, calib, ms.depths())
    if args.frame_times:
        from dataclasses import replace

        from gaitfit.vision.capture import load_frame_times
        t = load_frame_times(args.frame_times)
        if t.size < tracks.n_frames:
            raise InputError(f"{args.frame_times}: {t.size} frame times for {tracks.n_frames} frames of {args.video}")
        tracks = replace(tracks, times_s=t[:tracks.n_frames])
    save_video_tracks(args.out, tracks)
    sys.stderr.write("\n")
    n = res.pixels.shape[0]
    print(f"tracked {n} frames with BlazePose {res.model} at {n / res.elapsed_s:.1f} fps -> {args.out}")
    for note in res.notes:
        print(f"note: {note}")
    legs = res.legs
    print(f"legs: {int(legs.swapped.sum())} frames relabelled (BlazePose swapped left and right), "
          f"{int(legs.gaps.sum())} frames left as gaps (both labellings jump)")
    _print_gait(res, args.events)
    for name, frac in zip(tracks.names, np.isnan(tracks.pixels[..., 0]).mean(axis=0)):
        if frac > 0:
            print(f"  {name}: {100 * frac:.1f}% of frames not seen")
    if calib is None:
        print("no --calibration: pixel tracks only (metric columns empty)")
    if args.overlay:
        from gaitfit.vision.overlay import write_overlay
        write_overlay(args.video, args.overlay, tracks, ms["links"])
        print(f"overlay -> {args.overlay}")
    return 0
