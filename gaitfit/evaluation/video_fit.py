"""The video-only path on the real runner: render -> track (automatic labels) -> fit from video +
pulses, against the lab-marker fit of the same seconds (docs/vision.md, README "video").

Per frame rate the three trials of RBDS0041 are rendered with the landmark set (video_sagittal,
1280x720, clutter, body occlusion), tracked with automatic labels (`render_and_track`: RMS px against
the renderer's truth, swaps, label frame, plane landmark error), and fitted jointly from the video
tracks and simulated pulse logs at the belt speeds alone (`fit_video`, configs/fit.toml); the
reference `fit_lab` fits the lab markers (force-plate events at 2.5 m/s, lab-marker events at 3.5 and
4.5 m/s). Eq 1's and eq 3-4's forms are chosen per fit from its own means
(gaitfit.fit stride_form_by_lack_of_fit, timing_form_by_lack_of_fit) unless given. `compare` and
`law_table` score the video fit; `LabSnapshot` stores what they need of the lab fit.
bench/eval_video_fit.py runs the stages and prints. Imports cv2 (tracking): a command's edge only.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from dataclasses import replace
from gaitfit.atomic import write_atomic
from gaitfit.intake.markers import load_markers
from gaitfit.io.pulselog import save_pulse_log
from gaitfit.fit import fit
from gaitfit.fit import json_safe
from gaitfit.fit import settings_from_dict
from gaitfit.fit.internal import stride_form_by_lack_of_fit, timing_form_by_lack_of_fit
from gaitfit.intake.trials import load_fit_config
from gaitfit.intake.trials import load_trial
from scipy.interpolate import interp1d

ROOT = Path(__file__).resolve().parents[2]
TRIALS = {"252": 2.5, "352": 3.5, "452": 4.5}
KEYS = ("cycle_time_s", "support_time_s", "flight_time_s", "stride_length_m")


def data_dir(seconds: float, root: Path = ROOT) -> Path:
    """The embedded 10 s cuts when they are long enough, else the shared 30 s trials."""
    return root / "data" / "rbds_sample" if seconds <= 10 else root.parent / "shared" / "data" / "rbds"


def render_video(data: Path, trial: str, fps: float, seconds: float, out: Path) -> list[str]:
    """The `gaitfit render` command line that renders one trial's landmark video to OUT/T<trial>_<fps>fps.avi
    (its truth, camera and pulse files beside it); the caller runs it (a command: one stage up)."""
    return ["render", str(data / f"RBDS0041runT{trial}.txt"), "--static", str(data / "RBDS0041static.txt"),
            "--markerset", "video_sagittal", "--out", str(out / f"T{trial}_{int(fps)}fps.avi"), "--fps", str(fps),
            "--seconds", str(seconds)]


def track_and_score(data: Path, trial: str, fps: float, seconds: float, out: Path, reuse_tracks: bool = False) -> dict:
    """Label the rendered video from the template, track it and score it against the renderer's truth
    (RMS px, swaps, label frame, plane landmark error); write its tracks and a belt pulse log."""
    from gaitfit.io.calibration import load_calibration
    from gaitfit.io.video_tracks import load_video_markerset, load_video_tracks, save_video_tracks, track_to_tracks
    from gaitfit.vision.evaluate import belt_pulse_log, compare_tracks
    stem = out / f"T{trial}_{int(fps)}fps"
    video = stem.with_suffix(".avi")
    ms = load_video_markerset("video_sagittal")
    t0 = time.perf_counter()
    from gaitfit.vision.autolabel import labels_from_template
    label_frame = min(labels_from_template(video, ms))
    if reuse_tracks and Path(f"{stem}.tracks.csv").exists():
        tracks = load_video_tracks(f"{stem}.tracks.csv")      # tracked by an earlier run
        pixels, filled = tracks.pixels, tracks.filled
    else:
        res, tracks = track_to_tracks(video, ms, load_calibration(f"{stem}.camera.toml"))
        pixels, filled = res.pixels, res.filled
        save_video_tracks(f"{stem}.tracks.csv", tracks)
    track_s = time.perf_counter() - t0
    truth = load_video_tracks(f"{stem}.truth.csv").select(ms.names)
    st = compare_tracks(pixels, filled, truth.pixels, np.isnan(truth.pixels[..., 0]))
    save_pulse_log(f"{stem}.pulses.csv", belt_pulse_log(TRIALS[trial], seconds, jitter_s=1e-4, seed=int(trial)))
    st.update(label_frame=label_frame, label_time_s=label_frame / fps, track_s=track_s,
              plane=plane_error(data, trial, tracks, ms))
    return st


def plane_error(data: Path, trial: str, tracks, ms) -> dict:
    """RMS (mm) of the tracked plane metres against the true landmark positions (x, y) per side."""

    from gaitfit.vision.landmarks import synthesise_landmarks
    lab = synthesise_landmarks(load_markers(data / f"RBDS0041runT{trial}.txt"),
                               load_markers(data / "RBDS0041static.txt"), ms).select(ms.names)
    t = lab.times_s[0] + tracks.times_s
    true = interp1d(lab.times_s, lab.positions_m[:, :, :2], axis=0, bounds_error=False)(t)
    err = np.linalg.norm(tracks.positions_m - true, axis=2)
    out = {}
    for side in ("R", "L"):
        k = [i for i, n in enumerate(ms.names) if n.startswith(side + ".")]
        e = err[:, k]
        out[side] = float(1000 * np.sqrt(np.nanmean(e ** 2))) if np.isfinite(e).any() else float("nan")
    return out


def fit_video(out: Path, fps: float, static, opts: dict):
    """The joint fit of the three tracked videos with their pulse logs."""
    trials = []
    for trial in TRIALS:
        stem = out / f"T{trial}_{int(fps)}fps"
        trials.append(load_trial(f"{stem}.tracks.csv,pulses={stem}.pulses.csv", static=static))
    res, form = fit_selected([t for t, _ in trials], opts)
    return res, [m for _, m in trials], form


def fit_selected(trials, opts: dict):
    """The fit with eq 1's form chosen from these trials' own stride times (--law-form select)."""

    s = settings()
    if opts.get("fit_rate_hz"):
        s = replace(s, fit_rate_hz=opts["fit_rate_hz"])
    form, test = opts.get("law_form", "select"), None
    if form == "select":
        form, test = stride_form_by_lack_of_fit(trials)
        print(f"  eq 1 form: {form} ({test.summary()})", flush=True)
    timing, ttest = opts.get("timing_form", "select"), None
    if timing == "select":
        timing, ttest = timing_form_by_lack_of_fit(trials)
        print(f"  eq 3-4 form: {timing} ({ttest.summary()})", flush=True)
    t0 = time.perf_counter()
    res = fit(trials, replace(s, law_form=form, timing_form=timing))
    print(f"  fit {res.status} in {time.perf_counter() - t0:.0f} s; passes: "
          + "; ".join(f"{q.steps} steps{'' if q.converged else ' (not converged)'}, {q.seconds:.0f} s"
                     for q in res.passes), flush=True)
    return res, {"form": form, "test": test.summary() if test else "given", "timing_form": timing,
                 "timing_test": ttest.summary() if ttest else "given", "fit_rate_hz": s.fit_rate_hz}


def fit_lab(data: Path, seconds: float, static, opts: dict):
    """The reference: the lab-marker fit of the same seconds (forces where present)."""

    trials = []
    for trial in TRIALS:
        spec = str(data / f"RBDS0041runT{trial}.txt")
        if (data / f"RBDS0041runT{trial}forces.txt").exists():
            spec += f",forces={data / f'RBDS0041runT{trial}forces.txt'}"
        t, m = load_trial(spec, static=static)
        t0 = t.tracks.times_s[0]
        trials.append((replace(t, tracks=t.tracks.slice_time(t0, t0 + seconds)), m))
    res, form = fit_selected([t for t, _ in trials], opts)
    return res, [m for _, m in trials], form


def settings():
    """configs/fit.toml's settings."""
    return settings_from_dict(load_fit_config(ROOT / "configs" / "fit.toml"))


class LabSnapshot:
    """What the comparison needs of the lab-marker fit, stored as lab_fit.json (--stage lab) and read
    back (--lab-from): per trial the measured means, the marker RMSE and the law's prediction."""

    def __init__(self, d: dict):
        self.d = d
        self.trials = d["trials"]
        self.status = d["status"]

    @classmethod
    def of(cls, res, form: dict) -> "LabSnapshot":
        trials = [{"name": t["name"], "marker_rmse_all_m": t["marker_rmse_all_m"], "measured": t["measured"],
                   "predicted": {k: float(v) for k, v in res.predict(t["measured"]["speed_mps"]).items() if k in KEYS}}
                  for t in res.trials]
        return cls({"trials": trials, "ci95": res.ci95(), "values": dict(zip(res.ci95(), map(float, res.law_values()))),
                    "status": str(res.status), "form": form, "passes": [q.summary() for q in res.passes]})

    @classmethod
    def load(cls, path) -> "LabSnapshot":
        return cls(json.loads(Path(path).read_text()))

    def save(self, path) -> None:
        write_atomic(path, json.dumps(json_safe(self.d), indent=1) + "\n")

    def ci95(self):
        return self.d["ci95"]

    def law_values(self):
        return list(self.d["values"].values())

    def predicted(self, i: int) -> dict:
        return self.trials[i]["predicted"]


def compare(video, lab) -> list[dict]:
    """Per trial: the video fit's cycle, support, flight and stride against the measured, the lab fit's errors."""
    rows = []
    for i, (tv, tl) in enumerate(zip(video.trials, lab.trials)):
        m = tl["measured"]
        p = video.predict(tv["measured"]["speed_mps"])
        row = {"trial": tl["name"], "speed_mps": m["speed_mps"], "video_marker_rmse_mm": 1000 * tv["marker_rmse_all_m"],
               "lab_marker_rmse_mm": 1000 * tl["marker_rmse_all_m"]}
        pl = lab.predicted(i)
        eps = float(np.asarray(video.params.cadence_eps)[i])       # trial cadence / law cadence - 1
        row["trial_cycle_s"] = {"measured": m["cycle_time_s"], "video_fit": p["cycle_time_s"] / (1 + eps),
                                "error": p["cycle_time_s"] / (1 + eps) - m["cycle_time_s"]}
        for k in KEYS:
            row[k] = {"measured": m[k], "video_fit": p[k], "error": p[k] - m[k]}
            if k in pl:
                row[k]["lab_fit_error"] = pl[k] - m[k]
        rows.append(row)
    return rows


def law_table(video, lab) -> dict:
    """Each coefficient of the video fit against the lab fit's 95 % interval (coefficients of a form the
    lab fit did not choose are named in a warning and left out)."""
    ci, lab_v = lab.ci95(), dict(zip(lab.ci95(), lab.law_values()))
    other = [k for k in video.ci95() if k not in ci]
    if other:
        print(f"  warning: the lab fit has no coefficient {', '.join(other)} (its law forms differ)", flush=True)
    return {k: {"video": float(v), "lab": float(lab_v[k]), "lab_ci95": ci[k], "video_ci95": video.ci95()[k],
                "inside": bool(ci[k][0] <= v <= ci[k][1])}
            for k, v in zip(video.ci95(), video.law_values()) if k in ci}
