"""gaitfit track: labelled marker tracks from a side-view video."""
from __future__ import annotations

import sys

HELP = "track labelled markers in a side-view video (-> CSV or TRC tracks, optional overlay video)"


def add_arguments(p):
    from gaitfit.checks import number_in
    p.add_argument("video", help="video file (any format OpenCV/FFmpeg reads)")
    p.add_argument("--markerset", help="video marker set name (configs/markersets/NAME.toml) or path "
                                        "(required without --markerless)")
    p.add_argument("--calibration", help="calibration TOML (gaitfit calibrate): gives metric sagittal coordinates")
    p.add_argument("--labels", help="label CSV marker,frame,x_px,y_px (default: labels from the marker set template)")
    p.add_argument("--out", required=True, help="output tracks: .csv (pixels, metres, filled flags) or .trc")
    p.add_argument("--max-gap-frames", type=number_in(0, 100000, kind=int), default=0,
                   help="fill gaps up to this many frames (flagged as filled); default 0 = no filling")
    p.add_argument("--overlay", help="also write an overlay video (.avi) with markers, labels and skeleton")
    p.add_argument("--progress", action="store_true",
                   help="show the progress line (frames, speed, ETA) on stderr even when it is not a terminal")
    p.add_argument("--frame-times", help="frame-time CSV of `gaitfit record --camera` (frames.csv): each frame's "
                                         "capture time on the pulses' clock, instead of frame / fps")
    p.add_argument("--markerless", action="store_true",
                   help="no markers: BlazePose joint-centre landmarks (landmark set video_markerless)")
    from gaitfit.vision.markerless.blazepose import DEFAULT_MODEL, MODEL_FILES
    p.add_argument("--model", choices=tuple(MODEL_FILES), default=DEFAULT_MODEL,
                   help=f"--markerless: BlazePose model, {DEFAULT_MODEL} (default) or lite (faster)")
    p.add_argument("--events", metavar="EVENTS.csv", help="--markerless: also write the gait events (heel envelope) "
                                                          "for `gaitfit fit --trial TRACKS,...,events=EVENTS.csv`")
    p.add_argument("--roi", metavar="X,Y,W,H", help="--markerless: a box around the runner in the first frame "
                                                   "(pixels); default: found from motion and the model's pose flag")


def _progress(n_total, asked: bool):
    """The progress callback: a line on stderr with frames, speed and ETA, when stderr is a terminal or asked."""
    if not (asked or sys.stderr.isatty()):
        return None

    def show(frame, fps, lost):
        eta = f"ETA {max(n_total - frame, 0) / fps:5.0f} s" if n_total and fps > 0 else ""
        sys.stderr.write(f"\rframes {frame}/{n_total or '?'}  {fps:6.0f} fps  {eta}  markers lost {lost}   ")
        sys.stderr.flush()
    return show


def run(args) -> int:
    import numpy as np

    from gaitfit.io.calibration import load_calibration
    from gaitfit.io.video_tracks import load_video_markerset, save_video_tracks, track_to_tracks
    from gaitfit.vision.video import VideoReader

    from gaitfit.atomic import check_outputs
    from gaitfit.vision.video import SUFFIX
    check_outputs(args, out=(".csv", ".trc"), overlay=(SUFFIX,), events=(".csv",))
    if args.markerless:
        from gaitfit.commands._track_markerless import run as run_markerless
        return run_markerless(args)
    from gaitfit.errors import InputError
    if not args.markerset:
        raise InputError("gaitfit track: give --markerset NAME (marker tracks) or --markerless (no markers)")
    if args.roi or args.events:
        raise InputError("gaitfit track: --roi and --events belong to --markerless; marker tracking takes --labels")
    ms = load_video_markerset(args.markerset)
    calib = load_calibration(args.calibration) if args.calibration else None
    with VideoReader(args.video) as r:
        n_total = r.frame_count
    res, tracks = track_to_tracks(args.video, ms, calib, labels_path=args.labels,
                                  max_gap_frames=args.max_gap_frames, progress=_progress(n_total, args.progress),
                                  frame_times=args.frame_times)
    save_video_tracks(args.out, tracks)
    lost = np.isnan(res.pixels[..., 0]).mean(axis=0)
    if args.progress or sys.stderr.isatty():
        sys.stderr.write("\n")
    print(f"tracked {res.pixels.shape[0]} frames at {res.pixels.shape[0] / res.elapsed_s:.0f} fps -> {args.out}")
    if res.truncated:
        print(f"warning: {args.video} decoded to {res.pixels.shape[0]} frames but its header says "
              f"{res.frames_in_header}: the file looks truncated")
    print(f"flagged frames (group check failed, doubtful markers dropped): {len(res.flagged_frames)}; "
          f"swaps repaired: {res.repaired}; filled samples: {int(res.filled.sum())}")
    never = [n for n, frac in zip(ms["names"], lost) if frac == 1]
    for name, frac in zip(ms["names"], lost):
        if 0 < frac < 1:
            print(f"  {name}: {100 * frac:.1f}% of frames not seen")
    if never:
        print(f"  never seen (not labelled, or hidden behind the near side the whole time; left empty): "
              f"{', '.join(never)}")
    if calib is None:
        print("no --calibration: pixel tracks only (metric columns empty)")
    if args.overlay:
        from gaitfit.vision.overlay import write_overlay
        write_overlay(args.video, args.overlay, tracks, ms["links"])
        print(f"overlay -> {args.overlay}")
    return 0
