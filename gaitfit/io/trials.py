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

from pathlib import Path

from gaitfit.errors import InputError
from gaitfit.io.video_trial import VIDEO_SUFFIXES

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
        from gaitfit.checks import check_belt_speed
        check_belt_speed(opts["belt_speed"], f"--trial {spec!r}: belt_speed=")
    return parts[0], opts


def _is_video_trial(path: str) -> bool:
    from gaitfit.io.video_tracks import MAGIC
    if Path(path).suffix.lower() in VIDEO_SUFFIXES:
        return True
    try:
        with open(path, "rb") as f:
            return f.read(len(MAGIC)).decode("utf-8", "replace") == MAGIC
    except OSError:
        return False


def _load_tracks(path: str):
    from gaitfit.io.markers_csv import MAGIC, load_markers_csv
    with open(path, "rb") as f:
        head = f.read(len(MAGIC))
    if head.decode("utf-8", "replace") == MAGIC:
        return load_markers_csv(path), "csv"
    from gaitfit.io.markers import load_markers
    tracks = load_markers(path)
    return tracks, tracks.meta.get("format", "")


def model_tracks(raw, markerset, static):
    """Model points of a trial (joint centres of the marker set); the hip centres stand for O."""
    from gaitfit.markerset import joint_centres
    from gaitfit.skeleton import MODEL_POINTS
    names = [n for n in markerset.points if n in MODEL_POINTS]
    if "R.hip" in names and "pelvis" in names:
        names.remove("pelvis")          # the model's root O is the hip centre, not the pelvis markers' mean
    if markerset.needs_static() and static is None:
        raise InputError(f"marker set {markerset.name} builds joint centres from a standing trial: give --static FILE")
    return joint_centres(raw, markerset, static=static, names=names)


def check_given_speed(raw, ms, speed_mps: float, what: str, *, trust: bool = False) -> None:
    """A given belt speed checked against the stance feet (gaitfit.events.check_belt_speed): a
    note on stderr above 3 %, an InputError above 15 % unless trust. Skipped where the feet show
    no stance (e.g. a simulator whose stance foot does not ride the belt) or the axes are the file's."""
    import sys

    from gaitfit.events import belt_speed_from_markers, check_belt_speed
    from gaitfit.tracks import FILE_AXES
    if raw.axes == FILE_AXES:
        return
    from gaitfit.checks import marker_problems
    rate = marker_problems(raw, what)          # a wrong time unit first: it would read as a wrong belt speed
    if rate:
        raise InputError(rate[0])
    try:
        est = belt_speed_from_markers(raw, markerset=ms)
    except InputError:
        return
    try:
        warning = check_belt_speed(speed_mps, est, what=what, trust=trust)
    except InputError as exc:                  # say what was assumed: units and axes give the same symptom
        raise InputError(f"{exc} (assumed: marker times in s at {float(raw.rate_hz):g} Hz, positions in metres "
                         f"after the file's units, axes {raw.axes}; markers in cm or swapped axes also show "
                         f"as a wrong belt speed)") from None
    if warning:
        print(f"note: {warning}", file=sys.stderr)


def load_trial(spec: str, *, markerset_name=None, static=None, trust_belt_speed: bool = False,
               allowed_problems: list | None = None):
    """A gaitfit.fit.Trial from a --trial spec (all file reading happens here).

    Events that fail the plausibility gates (gaitfit.checks) raise, unless `allowed_problems`
    is a list: then the problems are appended to it and the trial is loaded anyway."""
    from gaitfit.checks import check_events, event_file_problems, gait_event_problems
    from gaitfit.events import detect_events
    from gaitfit.fit import Trial, events_from_gait_events
    from gaitfit.io.markers import detect_markerset, load_markerset
    path, opts = parse_trial(spec)
    if _is_video_trial(path):
        from gaitfit.io.video_trial import load_video_trial
        return load_video_trial(path, opts, spec=spec, static=static, allowed_problems=allowed_problems)
    raw, fmt = _load_tracks(path)
    ms = load_markerset(markerset_name) if markerset_name else detect_markerset(raw)[0]
    speed = opts.get("belt_speed")
    pulses = None
    if "pulses" in opts:
        from gaitfit.io.pulselog import load_pulse_log
        pulses = load_pulse_log(opts["pulses"])
    elif speed is None:
        from gaitfit.io.rbds import belt_speed_from_name
        speed = belt_speed_from_name(path)
        if speed is None:
            raise InputError(f"--trial {spec!r}: no belt speed: add belt_speed=V (m/s) or pulses=LOG")
    ev_speed = speed if speed is not None else pulses.mean_speed_mps
    check_given_speed(raw, ms, ev_speed, f"--trial {spec!r}", trust=trust_belt_speed)
    sources = {"markers": path, **{k: v for k, v in opts.items() if k in ("pulses", "forces", "events")}}
    if "events" in opts:
        from gaitfit.io.simfiles import load_events_csv
        events, method = load_events_csv(opts["events"]), "file"
        problems = event_file_problems(events, ev_speed)
    else:
        forces = None
        if "forces" in opts:
            from gaitfit.io.forces import load_forces
            forces = load_forces(opts["forces"])
        ge = detect_events(raw, markerset=ms, belt_speed_mps=ev_speed, forces=forces)
        events, method = events_from_gait_events(ge), ge.method
        problems = gait_event_problems(raw, ms, ge)
    check_events(f"--trial {spec!r}", problems, allow=allowed_problems is not None)
    if allowed_problems is not None:
        allowed_problems += [f"{path}: {p}" for p in problems]
    tracks = model_tracks(raw, ms, static) if fmt != "csv" or ms.name != "model" else raw
    name = Path(path).stem
    return Trial(tracks, events, belt_speed_mps=None if pulses is not None else speed, pulses=pulses, name=name,
                 sources=sources), method


def load_fit_config(path) -> dict:
    """The [fit] table of a settings TOML ({} without a file: the FitSettings defaults)."""
    import tomllib
    if not path:
        return {}
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such fit settings file")
    try:
        from gaitfit.io.text import read_text
        table = tomllib.loads(read_text(p)).get("fit", {})
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: not valid TOML: {exc}") from None
    if not isinstance(table, dict):
        raise InputError(f"{p}: 'fit' should be a table ([fit] with FitSettings keys), found {type(table).__name__}")
    return dict(table)
