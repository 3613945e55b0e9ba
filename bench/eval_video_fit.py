"""The video-only path on the real runner: render -> track (automatic labels) -> fit from video + pulses.

For each frame rate: the three trials of RBDS0041 are rendered with the landmark set
(video_sagittal, 1280x720, clutter, body occlusion; GTR/knee/ankle carried from the
static trial), tracked with automatic labels, and fitted jointly from the video tracks
and simulated pulse logs at the belt speeds alone (configs/fit.toml settings). The
reference is the lab-marker fit of the same seconds (rbds marker set + static trial,
force-plate events at 2.5 m/s, lab-marker events at 3.5 and 4.5 m/s). Printed per
trial: tracking (RMS px against the renderer's truth, swaps, label frame), plane
landmark error (tracked plane metres vs the true landmark positions), and cycle,
support, flight and stride of the video fit against the measured events; then each
law coefficient of the video fit against the lab fit's 95 % interval. Run from the repo
root (CPU heavy; nice it):

    .venv/bin/python bench/eval_video_fit.py [--seconds 30] [--fps 60 150] [--out out/video_fit]
                                             [--law-form select|power|saturating] [--fit-rate HZ]
                                             [--timing-form select|linear_in_cycle|inverse_speed[+step_closure]]
                                             [--stage all|videos|lab|video] [--reuse]
                                             [--lab-from out/video_fit/lab_fit.json]

--stage lab fits the lab markers alone (-> OUT/lab_fit.json); --stage video renders, tracks
and fits the videos against that file (--lab-from), so the two can run one after the other.

Eq 1's form (--law-form select, the default) is chosen for each fit from that fit's own
measured stride times (gaitfit.fit.stride_form_by_lack_of_fit: the paper's power law
unless the trial means reject it), so the video fit's choice sees the video events only.
Eq 3-4's form (--timing-form select, the default) the same way from the fit's own mean
support and flight times (gaitfit.fit._lack_of_fit.timing_form_by_lack_of_fit: linear in
the cycle time, the paper's, unless the means reject it; then t = k / v + t0, with flight
as the closure T_c / 2 - t_s unless the means reject 2 (t_s + t_f) = T_c).
"""
from __future__ import annotations

import argparse
import json
import platform
import time
import warnings
from pathlib import Path

import numpy as np

from gaitfit.evaluation.video_fit import (TRIALS, LabSnapshot, compare, data_dir, fit_lab, fit_video, law_table,
                                          render_video, track_and_score)

ROOT = Path(__file__).resolve().parents[1]


def render_and_track(data: Path, trial: str, fps: float, seconds: float, out: Path, reuse: bool = False,
                     reuse_tracks: bool = False) -> dict:
    from gaitfit.cli import main
    video = out / f"T{trial}_{int(fps)}fps.avi"
    if not (reuse and video.exists()) and main(render_video(data, trial, fps, seconds, out)):
        raise RuntimeError("render failed")
    return track_and_score(data, trial, fps, seconds, out, reuse_tracks)


def print_rows(fps, tracking, rows, laws):
    print(f"\n{fps:g} fps")
    for trial, st in tracking.items():
        print(f"  T{trial}: track RMS {st['rms_px']:.3f} px, max {st['max_px']:.2f} px, swaps {st['swap_events']}, "
              f"coverage {st['coverage']:.4f}, labelled at {st['label_time_s']:.2f} s; plane error near "
              f"{st['plane']['R']:.1f} mm, far {st['plane']['L']:.1f} mm")
    for r in rows:
        c = r["cycle_time_s"]
        s, f, L = r["support_time_s"], r["flight_time_s"], r["stride_length_m"]
        print(f"  {r['trial']}: cycle {c['video_fit']:.3f} vs {c['measured']:.3f} s ({100 * c['error'] / c['measured']:+.2f}%), "
              f"support {1000 * s['error']:+.1f} ms, flight {1000 * f['error']:+.1f} ms, stride "
              f"{L['video_fit']:.3f} vs {L['measured']:.3f} m ({100 * L['error'] / L['measured']:+.2f}%), lab law cycle "
              f"{100 * c.get('lab_fit_error', float('nan')) / c['measured']:+.2f}%, the fit's own trial cycle "
              f"{100 * r['trial_cycle_s']['error'] / c['measured']:+.2f}%, "
              f"marker RMSE video {r['video_marker_rmse_mm']:.1f} mm / lab {r['lab_marker_rmse_mm']:.1f} mm")
    for k, v in laws.items():
        print(f"  {k}: video {v['video']:.4f} [{v['video_ci95'][0]:.4f}, {v['video_ci95'][1]:.4f}], lab {v['lab']:.4f} "
              f"[{v['lab_ci95'][0]:.4f}, {v['lab_ci95'][1]:.4f}] {'inside' if v['inside'] else 'OUTSIDE'}")


def main():
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--fps", type=float, nargs="+", default=[60.0, 150.0])
    ap.add_argument("--out", default=str(ROOT / "out" / "video_fit"))
    ap.add_argument("--reuse", action="store_true", help="reuse rendered videos already in --out")
    ap.add_argument("--reuse-tracks", action="store_true", help="reuse the tracks of an earlier run too")
    ap.add_argument("--stage", choices=("all", "videos", "lab", "video"), default="all",
                    help="videos: render and track only; lab: the lab-marker fit only (-> OUT/lab_fit.json); "
                         "video: render, track and the video fits, the lab fit read from --lab-from")
    ap.add_argument("--lab-from", help="the lab-marker fit of an earlier --stage lab (its lab_fit.json)")
    ap.add_argument("--law-form", default="select", help="eq 1's form: select (lack-of-fit test), power, saturating")
    ap.add_argument("--timing-form", default="select",
                    help="eq 3-4's form: select (lack-of-fit test), linear_in_cycle, inverse_speed, "
                         "inverse_speed+step_closure")
    ap.add_argument("--fit-rate", type=float, help="marker frames per second in the fits (default: configs/fit.toml)")
    args = ap.parse_args()
    from gaitfit.intake.markers import load_markers
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    data = data_dir(args.seconds)
    static = load_markers(data / "RBDS0041static.txt")
    opts = {"law_form": args.law_form, "timing_form": args.timing_form, "fit_rate_hz": args.fit_rate}
    print(f"machine: {platform.machine()}, python {platform.python_version()}; data {data.name}, {args.seconds:g} s per trial; "
          f"stage {args.stage}", flush=True)
    t0 = time.perf_counter()
    if args.stage in ("all", "lab") or (args.stage == "video" and not args.lab_from):
        lab_res, _, lab_form = fit_lab(data, args.seconds, static, opts)
        lab = LabSnapshot.of(lab_res, lab_form)
        lab.save(out / "lab_fit.json")
        print(f"lab-marker fit: {lab.status} ({time.perf_counter() - t0:.0f} s) -> {out / 'lab_fit.json'}", flush=True)
        if args.stage == "lab":
            return
    else:
        lab = None         # read when the first video fit is done (a --stage lab run may still be writing it)
    t0 = time.perf_counter()
    tracking = {fps: {trial: render_and_track(data, trial, fps, args.seconds, out, args.reuse, args.reuse_tracks)
                      for trial in TRIALS}
                for fps in args.fps}
    print(f"rendered and tracked ({time.perf_counter() - t0:.0f} s)", flush=True)
    if args.stage == "videos":
        return
    result = {}
    for fps in args.fps:
        t0 = time.perf_counter()
        video, methods, form = fit_video(out, fps, static, opts)
        snap = LabSnapshot.of(video, form)          # the video fit's numbers, kept before any comparison
        snap.d.update(cadence_eps=np.asarray(video.params.cadence_eps).tolist(), tracking=tracking[fps], events=methods)
        snap.save(out / f"video_fit_{int(fps)}fps.json")
        lab = lab or wait_for_lab(Path(args.lab_from))
        rows, laws = compare(video, lab), law_table(video, lab)
        print(f"video fit at {fps:g} fps: {video.status} ({time.perf_counter() - t0:.0f} s); events {methods}")
        print_rows(fps, tracking[fps], rows, laws)
        result[str(fps)] = {"tracking": tracking[fps], "rows": rows, "laws": laws, "status": str(video.status),
                            "form": form, "lab_form": lab.d["form"], "seconds": args.seconds}
        save(out, result, "eval_video_fit.json" if len(args.fps) > 1 else f"eval_video_fit_{int(args.fps[0])}fps.json")


def wait_for_lab(path: Path) -> LabSnapshot:
    while not path.exists():
        print(f"waiting for {path}", flush=True)
        time.sleep(30)
    lab = LabSnapshot.load(path)
    print(f"lab-marker fit: from {path} ({lab.d['form']})", flush=True)
    return lab


def save(out: Path, result: dict, name: str) -> None:
    from gaitfit.fit import json_safe
    from gaitfit.atomic import write_atomic
    write_atomic(out / name, json.dumps(json_safe(result), indent=1) + "\n")


if __name__ == "__main__":
    main()
