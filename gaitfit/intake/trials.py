"""Fit inputs from files: a --trial spec -> gaitfit.fit.Trial (markers, events, belt), and the
[fit] table of a settings TOML. Shared by `gaitfit fit`, the bench scripts and library users.

A spec is MARKERS[,pulses=LOG|,belt_speed=V][,forces=FILE][,events=CSV]. MARKERS: an rbds
.txt, a gaitfit markers CSV (model point names, as `gaitfit simulate` writes), or TRC/C3D.
Lab markers become model points through the marker set (default: the configured set the
marker names fit) and the standing trial. Events come from events=CSV (foot,event,t_s), else from
forces=FILE (vertical force), else from the foot markers. The belt: pulses=LOG (same clock as
the markers) or belt_speed=V (m/s; rbds file names T252/T352/T452 give it).
"""
from __future__ import annotations

import sys
import tomllib
from pathlib import Path

from gaitfit.errors import InputError
from gaitfit.intake.belt import GivenBelt, given_belt, resolve_belt_speed
from gaitfit.intake.video_trial import VIDEO_SUFFIXES
from gaitfit.checks import check_events, event_file_problems, gait_event_problems
from gaitfit.events import detect_events, event_quality
from gaitfit.intake.markers import detect_markerset, load_markerset
from gaitfit.intake.markers import load_markers
from gaitfit.io.markers_csv import load_markers_csv
from gaitfit.io.formats import is_format
from gaitfit.model.markerset import joint_centres
from gaitfit.model.trial import Trial, events_from_gait_events
from gaitfit.checks import check_belt_speed
from gaitfit.io.forces import load_forces
from gaitfit.io.text import read_text

TRIAL_KEYS = ("pulses", "belt_speed", "forces", "events", "markerset", "calibration")


def parse_trial(spec: str) -> tuple[str, dict]:
    parts = spec.split(",")
    if not parts[0].strip():
        raise InputError(f"--trial {spec!r}: expected MARKERS[,key=value...] starting with a marker file, found none")
    opts = {}
    for part in parts[1:]:
        key, sep, value = part.partition("=")
        if not sep or key not in TRIAL_KEYS:
            raise InputError(f"--trial {spec!r}: expected key=value with key one of {TRIAL_KEYS}, found {part!r}")
        if not value.strip():
            raise InputError(f"--trial {spec!r}: {key}= needs a value (a file, or m/s for belt_speed)")
        opts[key] = value
    if "pulses" in opts and "belt_speed" in opts:
        raise InputError(f"--trial {spec!r}: give pulses= or belt_speed=, not both")
    if "belt_speed" in opts:
        try:
            opts["belt_speed"] = float(opts["belt_speed"])
        except ValueError:
            raise InputError(f"--trial {spec!r}: belt_speed must be a number in m/s, found {opts['belt_speed']!r}") from None
        check_belt_speed(opts["belt_speed"], f"--trial {spec!r}: belt_speed=")
    return parts[0], opts


def _has_format(path: str, kind: str, name: str) -> bool:
    try:
        return is_format(path, kind, name)
    except InputError:          # unreadable: the marker reader names the file and what is wrong
        return False


def _is_video_trial(path: str) -> bool:
    return Path(path).suffix.lower() in VIDEO_SUFFIXES or _has_format(path, "tracks", "video-tracks")


def _load_tracks(path: str):
    if _has_format(path, "markers", "gaitfit-csv"):
        return load_markers_csv(path), "csv"
    tracks = load_markers(path)
    return tracks, tracks.meta.get("format", "")


def model_tracks(raw, markerset, static):
    """Model points of a trial (joint centres of the marker set); the hip centres stand for O."""
    from gaitfit.model.skeleton import MODEL_POINTS
    names = [n for n in markerset.points if n in MODEL_POINTS]
    if "R.hip" in names and "pelvis" in names:
        names.remove("pelvis")          # the model's root O is the hip centre, not the pelvis markers' mean
    if markerset.needs_static() and static is None:
        raise InputError(f"marker set {markerset.name} builds joint centres from a standing trial: give --static FILE")
    return joint_centres(raw, markerset, static=static, names=names)


def check_given_speed(raw, ms, speed_mps: float, what: str, *, trust: bool = False) -> None:
    """A given belt speed checked against the stance feet (gaitfit.intake.belt's policy): a note on
    stderr above 3 %, an InputError above 15 % unless trust."""
    _print_warning(resolve_belt_speed(GivenBelt(speed_mps, what), raw, ms, what=what, trust=trust))


def _print_warning(belt) -> None:
    if belt.warning:
        print(f"note: {belt.warning}", file=sys.stderr)


# The fit's marker events: the belt method until a marker method meets the validation bar on
# runners it has not seen (docs/labdata.md: neither does; `gaitfit events` defaults to the sole
# method where the marker set has sole markers). Either way the fit flags its timing as not vouched for.
FIT_MARKER_METHOD = "belt"


def load_trial(spec: str, *, markerset_name=None, static=None, trust_belt_speed: bool = False,
               allowed_problems: list | None = None):
    """A gaitfit.fit.Trial from a --trial spec (all file reading happens here).

    Events that fail the plausibility gates (gaitfit.checks) raise, unless `allowed_problems`
    is a list: then the problems are appended to it and the trial is loaded anyway."""
    path, opts = parse_trial(spec)
    if _is_video_trial(path):
        from gaitfit.intake.video_trial import load_video_trial
        return load_video_trial(path, opts, spec=spec, static=static, allowed_problems=allowed_problems)
    raw, fmt = _load_tracks(path)
    ms = load_markerset(markerset_name) if markerset_name else detect_markerset(raw)[0]
    given = given_belt(speed_mps=opts.get("belt_speed"), speed_option=f"--trial {spec!r}: belt_speed=",
                       pulses_path=opts.get("pulses"), name_path=path)
    belt = resolve_belt_speed(given, raw, ms, what=f"--trial {spec!r}", trust=trust_belt_speed,
                              missing=f"--trial {spec!r}: no belt speed: add belt_speed=V (m/s) or pulses=LOG")
    _print_warning(belt)
    pulses, ev_speed = belt.pulses, belt.speed_mps
    speed = None if pulses is not None else ev_speed
    sources = {"markers": path, **{k: v for k, v in opts.items() if k in ("pulses", "forces", "events")}}
    if "events" in opts:
        from gaitfit.intake.simfiles import load_events_csv
        events, method, quality = load_events_csv(opts["events"]), "file", None
        problems = event_file_problems(events, ev_speed)
    else:
        forces = None
        if "forces" in opts:
            forces = load_forces(opts["forces"])
        ge = detect_events(raw, markerset=ms, belt_speed_mps=ev_speed, forces=forces, static=static,
                           marker_method=FIT_MARKER_METHOD)
        events, method = events_from_gait_events(ge), ge.method
        quality = event_quality(ge, markerset=ms).as_dict()
        problems = gait_event_problems(raw, ms, ge)
    check_events(f"--trial {spec!r}", problems, allow=allowed_problems is not None)
    if allowed_problems is not None:
        allowed_problems += [f"{path}: {p}" for p in problems]
    tracks = model_tracks(raw, ms, static) if fmt != "csv" or ms.name != "model" else raw
    name = Path(path).stem
    return Trial(tracks, events, belt_speed_mps=None if pulses is not None else speed, pulses=pulses, name=name,
                 sources=sources, event_quality=quality), method


def load_fit_config(path) -> dict:
    """The [fit] table of a settings TOML ({} without a file: the FitSettings defaults)."""
    if not path:
        return {}
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such fit settings file")
    try:
        table = tomllib.loads(read_text(p)).get("fit", {})
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: not valid TOML: {exc}") from None
    if not isinstance(table, dict):
        raise InputError(f"{p}: 'fit' should be a table ([fit] with FitSettings keys), found {type(table).__name__}")
    return dict(table)
