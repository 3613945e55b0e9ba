"""gaitfit render: a side-view test video of a marker trial, with the true pixel tracks beside it."""
from __future__ import annotations

import sys

HELP = "render a side-view marker video from a trial (TRC, C3D, rbds text) plus its true pixel tracks"


def _size(text: str) -> tuple[int, int]:
    from gaitfit.errors import InputError
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise InputError(f"--size: expected WIDTHxHEIGHT like 1280x720, got {text!r}") from None
    if not (16 <= w <= 7680 and 16 <= h <= 4320):
        raise InputError(f"--size: expected 16..7680 x 16..4320 pixels, got {w}x{h}")
    return w, h


def add_arguments(p):
    from gaitfit.checks import number_in
    p.add_argument("trial", help="3-D marker file: rbds text, TRC, C3D or gaitfit markers CSV (e.g. simulate's markers3d.csv)")
    p.add_argument("--out", required=True, help="video to write (.avi, Motion-JPEG)")
    p.add_argument("--fps", type=number_in(0, 1000, lo_open=True, unit="frames/s"), default=60.0,
                   help="frame rate (default 60)")
    p.add_argument("--size", default="1280x720", help="WIDTHxHEIGHT (default 1280x720)")
    p.add_argument("--seconds", type=number_in(0, 3600, lo_open=True, unit="s"), default=30.0,
                   help="length (default 30 s, at most the trial's)")
    p.add_argument("--markerset", default="video_side",
                   help="video marker set whose markers are drawn, or 'all' for every marker with data")
    p.add_argument("--seed", type=number_in(0, 2**32 - 1, kind=int), default=0, help="seed of the clutter and noise")
    p.add_argument("--static", help="standing trial: landmarks the trial lacks (e.g. video_sagittal's GTR, knee, "
                                    "ankle on rbds running trials) are carried from it by their segment's cluster")


def run(args) -> int:
    from pathlib import Path

    import numpy as np

    from gaitfit.errors import InputError
    from gaitfit.io.calibration import save_calibration
    from gaitfit.intake.markers import load_markers
    from gaitfit.io.video_tracks import labels_text, load_video_markerset, save_video_tracks
    from gaitfit.atomic import write_atomic
    from gaitfit.vision.calibration import Calibration, plane_of_camera
    from gaitfit.vision.evaluate import labels_from_truth
    from gaitfit.vision.render import RenderSettings, render_truth, truth_tracks
    from gaitfit.vision.scene import FramePainter
    from gaitfit.vision.video import SUFFIX, VideoWriter

    from gaitfit.atomic import check_outputs
    check_outputs(args, out=(SUFFIX,))
    w, h = _size(args.size)
    if not (1 <= args.fps <= 1000) or not args.seconds > 0:
        raise InputError(f"--fps must be 1..1000 and --seconds > 0, got {args.fps}, {args.seconds}")
    if str(args.trial).lower().endswith(".csv"):
        from gaitfit.io.markers_csv import load_markers_csv
        trial = load_markers_csv(args.trial)
    else:
        trial = load_markers(args.trial)
    if args.markerset == "all":
        ms = {"names": trial.names, "marker_diameter_m": RenderSettings.marker_diameter_m, "synthesis": {}}
    else:
        ms = load_video_markerset(args.markerset)
    body = trial
    if ms["synthesis"]:
        from gaitfit.vision.landmarks import synthesise_landmarks
        trial = synthesise_landmarks(trial, load_markers(args.static) if args.static else None, ms)
    present = [n for n in ms["names"] if n in trial.names and not np.isnan(trial.marker(n)).all()]
    if not present:
        raise InputError(f"{args.trial}: none of the marker set's markers {list(ms['names'])} has data")
    trial = trial.select(present)
    s = RenderSettings(width_px=w, height_px=h, fps=args.fps, seconds=args.seconds,
                       marker_diameter_m=ms["marker_diameter_m"], seed=args.seed)
    truth, blur, caps, pos = render_truth(trial, s, body=body if ms["synthesis"] else None)
    painter = FramePainter(s, truth, blur, caps, pos)
    out = Path(args.out)
    n = len(truth.times_s)
    with VideoWriter(out, s.fps, (w, h)) as vw:
        for k in range(n):
            vw.write(painter.frame(k))
            if k % 100 == 0 or k == n - 1:
                sys.stderr.write(f"\rrendered {k + 1}/{n} frames")
    sys.stderr.write("\n")
    near = [k for k, n in enumerate(present) if ms.get("near_side") and n.startswith(ms["near_side"] + ".")]
    # the calibrated plane: a landmark set's near side, else where the set's stated depths are 0
    depth = np.array([float(ms.get("depth_m", {}).get(n, 0.0)) for n in present])
    z_mid = float(np.nanmedian(pos[:, near, 2])) if near else float(np.nanmedian(pos[:, :, 2] + depth))
    calib = Calibration(camera=truth.camera, plane_h=plane_of_camera(truth.camera, z_mid), plane_method="renderer",
                        meta={"pose": True})
    stem = out.with_suffix("")
    save_video_tracks(f"{stem}.truth.csv", truth_tracks(truth, trial.source))
    save_calibration(f"{stem}.camera.toml", calib)
    write_atomic(f"{stem}.labels.csv", labels_text(labels_from_truth(truth.pixels, present), present))
    print(f"{n} frames {w}x{h} at {s.fps:g} fps -> {out}; true pixel tracks {stem}.truth.csv, "
          f"camera {stem}.camera.toml, first-visible labels {stem}.labels.csv")
    return 0
