"""`gaitfit fit --trial` for video: a tracks CSV of `gaitfit track`, or a video tracked first.

Landmarks in plane metres (each in its own plane, see gaitfit.vision.landmarks) become
the fit's model points through the video marker set's [model] table; the offsets are
the set's stated priors, or measured on the standing trial when --static is given.
Events come from the landmark tracks (near foot always seen, far foot with gaps;
contacts touching a gap are dropped), from forces=FILE or from events=CSV. They pass the
same plausibility gates as lab events (gaitfit.checks), with the far foot's gaps
understood: the far foot hides behind the near leg during its swing in every stride, so a
stride is dropped for a gap only where the gap touches one of its own contacts (the
contact's gap flag); a contact hidden whole breaks the feet's alternation and is caught
there.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError
from gaitfit.checks import check_events
from gaitfit.checks import event_file_problems
from gaitfit.checks import gait_event_problems
from gaitfit.events import detect_events
from gaitfit.intake.belt import given_belt
from gaitfit.intake.markers import load_markerset
from gaitfit.io.video_tracks import load_video_markerset
from gaitfit.io.video_tracks import load_video_tracks
from gaitfit.model.markerset import MarkerSet
from gaitfit.model.tracks import MarkerTracks
from gaitfit.model.trial import Trial
from gaitfit.model.trial import events_from_gait_events
from gaitfit.io.forces import load_forces

DEFAULT_VIDEO_MARKERSET = "video_sagittal"
VIDEO_SUFFIXES = (".avi", ".mp4", ".mov", ".mkv", ".m4v")   # a --trial file with one of these is a video
# gaitfit.events' marker method for video. Against the force plate on the full 2.5 m/s trial
# (30 s landmark videos, near / far foot): threshold strikes +4.4 / -2.5 ms at 60 fps and
# +3.0 / -2.6 ms at 150 fps, the belt method's +14.7 / +7.4 ms and +7.0 / +0.6 ms (its
# belt-speed match needs more samples per contact than 60 fps gives). At 3.5 and 4.5 m/s the
# belt method agrees better with the lab-marker events, which are the belt method themselves.
VIDEO_EVENT_METHOD = "thresholds"


TOE_TIP = "{S}.Toe.Tip"


def _toe_extension(ms, side: str) -> float:
    k = ms.events.get("toe_extension_by_side", ms.events.get("toe_extension", 0.0))
    try:
        return float(k[side] if isinstance(k, dict) else k)
    except (KeyError, TypeError, ValueError):
        raise InputError(f"{ms.path}: [events] toe_extension and toe_extension_by_side = {{ R = k, L = k }} must be numbers, "
                         f"found {k!r}") from None


HEEL = "{S}.Heel.Event"


def foot_markers(ms, key: str, side: str) -> list[str]:
    """The [events] heel or forefoot markers of one side: a list with {S}, or a table { R = [...], L = [...] }
    (a cluster set's far foot may carry other markers than the near one, e.g. MT1 for MT5)."""
    spec = ms.events.get(key)
    if isinstance(spec, dict):
        spec = spec.get(side)
    if not spec or not isinstance(spec, list):
        raise InputError(f"{ms.path}: events from video need [events] {key} = [names with {{S}}] or "
                         f"{{ R = [...], L = [...] }}; found {ms.events.get(key)!r}")
    return [n.replace("{S}", side) for n in spec]


def event_markerset(ms):
    """The lab-style MarkerSet that gaitfit.events reads the video feet from (heel points and toe tips
    made by with_toe_tips)."""
    for side in ("R", "L"):
        foot_markers(ms, "heel", side), foot_markers(ms, "forefoot", side)
    return MarkerSet(name=ms.name, points={}, heel=(HEEL,), forefoot=(TOE_TIP,), toe_extension=0.0)


def with_toe_tips(tracks, ms):
    """Video tracks plus each side's heel point and virtual toe tip (forefoot + k (forefoot - heel), k per side)."""
    cols, names = [tracks.positions_m], list(tracks.names)
    for side in ("R", "L"):
        heel = np.mean([tracks.marker(n) for n in foot_markers(ms, "heel", side)], axis=0)
        fore = np.mean([tracks.marker(n) for n in foot_markers(ms, "forefoot", side)], axis=0)
        cols += [heel[:, None], (fore + _toe_extension(ms, side) * (fore - heel))[:, None]]
        names += [HEEL.replace("{S}", side), TOE_TIP.replace("{S}", side)]
    return MarkerTracks(times_s=tracks.times_s, positions_m=np.concatenate(cols, axis=1), names=tuple(names),
                        rate_hz=tracks.rate_hz, source=tracks.source, meta=dict(tracks.meta))


def landmark_tracks(path: str, opts: dict, ms, *, spec: str):
    """Plane-metre landmark tracks of a trial: read from a tracks CSV, or tracked from a video."""
    if Path(path).suffix.lower() in VIDEO_SUFFIXES:
        if "calibration" not in opts:
            raise InputError(f"--trial {spec!r}: a video needs calibration=CAL.toml (gaitfit calibrate, or the "
                             "renderer's VIDEO.camera.toml) to give plane metres")
        from gaitfit.io.video_tracks import track_to_tracks
        from gaitfit.io.calibration import load_calibration
        _, tracks = track_to_tracks(path, ms, load_calibration(opts["calibration"]))
        return tracks
    tracks = load_video_tracks(path)
    if not tracks.meta.get("metric", False) or not np.isfinite(tracks.positions_m).any():
        raise InputError(f"{path}: these video tracks are in pixels only (no plane metres); track the video again "
                         f"with `gaitfit track ... --calibration CAL.toml`, or pass the video itself as "
                         f"--trial VIDEO,markerset={ms.name},calibration=CAL.toml")
    missing = [n for n in ms.names if n not in tracks.names]
    if missing:
        raise InputError(f"{path}: the tracks lack the landmarks {missing} of video marker set {ms.name}; "
                         f"give markerset=NAME of the set they were tracked with")
    return tracks


def _belt(opts: dict, spec: str):
    """(speed m/s or None, pulses or None, speed for event detection): gaitfit.intake.belt's sources
    1-2 (a video's name carries no speed; landmarks are not checked against the feet)."""
    given = given_belt(speed_mps=opts.get("belt_speed"), speed_option=f"--trial {spec!r}: belt_speed=",
                       pulses_path=opts.get("pulses"))
    if given.speed_mps is None:
        raise InputError(f"--trial {spec!r}: a video trial needs pulses=LOG (or belt_speed=V m/s)")
    return (None if given.pulses is not None else given.speed_mps), given.pulses, given.speed_mps


def _events(landmarks, ms, opts: dict, speed_mps: float):
    """(events, method, plausibility problems) of a video trial."""
    if "events" in opts:
        from gaitfit.intake.simfiles import load_events_csv
        events = load_events_csv(opts["events"])
        return events, "file", event_file_problems(events, speed_mps)
    forces = None
    if "forces" in opts:
        forces = load_forces(opts["forces"])
    feet, ems = with_toe_tips(landmarks, ms), event_markerset(ms)
    ge = detect_events(feet, markerset=ems, belt_speed_mps=speed_mps, forces=forces, marker_method=VIDEO_EVENT_METHOD)
    return events_from_gait_events(ge), f"video {ge.method}", video_event_problems(feet, ems, ge)


def video_event_problems(feet, ems, ge) -> list[str]:
    """gaitfit.checks.gait_event_problems for video events: the far foot's swing-phase gaps
    (gaps_s) do not drop strides; a gap at a contact still does (GaitEvents.gap)."""

    return gait_event_problems(feet, ems, replace(ge, gaps_s=np.zeros((0, 2))))


def static_offsets(static, ms):
    """Landmark-to-joint-centre offsets measured on a lab standing trial (rbds names), else None."""
    if static is None:
        return None
    from gaitfit.vision.landmarks import offsets_from_static
    return offsets_from_static(static, ms, load_markerset("rbds"))


def load_video_trial(path: str, opts: dict, *, spec: str, static=None, allowed_problems: list | None = None):
    """(gaitfit.fit.Trial of model points, event method) from a video or its tracks. Events that
    fail the plausibility gates raise gaitfit.checks.ImplausibleEvents, unless `allowed_problems`
    is a list: then the problems are appended to it (as gaitfit.intake.trials.load_trial)."""
    from gaitfit.vision.landmarks import model_points
    ms = load_video_markerset(opts.get("markerset", DEFAULT_VIDEO_MARKERSET))
    landmarks = landmark_tracks(path, opts, ms, spec=spec)
    speed, pulses, ev_speed = _belt(opts, spec)
    events, method, problems = _events(landmarks, ms, opts, ev_speed)
    check_events(f"--trial {spec!r}", problems, allow=allowed_problems is not None)
    if allowed_problems is not None:
        allowed_problems += [f"{path}: {p}" for p in problems]
    tracks = model_points(landmarks, ms, static_offsets(static, ms))
    sources = {"markers": path, **{k: v for k, v in opts.items() if k in ("pulses", "forces", "events", "calibration")}}
    return Trial(tracks, events, belt_speed_mps=speed, pulses=pulses, name=Path(path).stem, sources=sources), method
