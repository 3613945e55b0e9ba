"""Which method gives a trial's gait events: the plates when given, else the foot markers by the
calibrated sole (gaitfit.events._sole_events) where the marker set has sole markers, else the
belt-speed method (gaitfit.events._gait). Kept apart from both so that neither imports the other."""
from __future__ import annotations

from gaitfit.errors import InputError
from gaitfit.events._forces import FORCE_THRESHOLD_N
from gaitfit.events._gait import DEFAULT_MARKER_METHOD, MARKER_METHODS, GaitEvents, force_events, marker_events
from gaitfit.events._sole_events import sole_events


def resolve_marker_method(method: str, markerset) -> str:
    """"auto": "sole" where the marker set's foot markers sit on the shoe ([events] sole = true), else "belt"."""
    if method == "auto":
        return "sole" if markerset.sole else DEFAULT_MARKER_METHOD
    if method not in MARKER_METHODS + ("sole",):
        raise InputError(f"marker event method {method!r} unknown; expected auto, sole or one of {MARKER_METHODS}")
    return method


def detect_events(tracks, *, markerset, belt_speed_mps: float, forces=None,
                  threshold_n: float = FORCE_THRESHOLD_N, marker_method: str = "auto", static=None) -> GaitEvents:
    """Gait events: from the vertical force when `forces` is given, else from the foot markers
    (marker_method "auto": the calibrated sole, gaitfit.events._sole_events, where the marker set
    has sole markers, placed from `static` when given; else the belt-speed method)."""
    if forces is not None:
        return force_events(tracks, forces, markerset=markerset, belt_speed_mps=belt_speed_mps,
                            threshold_n=threshold_n)
    method = resolve_marker_method(marker_method, markerset)
    if method == "sole":
        return sole_events(tracks, markerset=markerset, ground_speed_mps=belt_speed_mps, static=static)
    return marker_events(tracks, markerset=markerset, belt_speed_mps=belt_speed_mps, method=method)
