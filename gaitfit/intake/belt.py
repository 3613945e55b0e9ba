"""The belt speed of a trial: one policy for `gaitfit events`, `gaitfit fit` and video trials.

Where the speed comes from, first found wins:
  1. a speed given by the user (--belt-speed V, or belt_speed=V in a --trial spec), range-checked;
  2. a treadmill pulse log (--pulses LOG, pulses=LOG): its mean speed (the fit also keeps the log);
  3. the file name (rbds's T252 = 2.5 m/s, or 2.5ms; gaitfit.io.rbds.belt_speed_from_name), where
     the caller's input has a name that may carry it;
  4. the stance feet (gaitfit.events.belt_speed_from_markers), only where the caller accepts an
     estimate in place of a known belt (`gaitfit events` does; the fit needs a known belt).
A given speed (1-3) is checked against the stance feet (gaitfit.events.check_belt_speed): a note
above 3 %, an InputError above 15 % unless trusted. The check is skipped where the feet show no
stance (a simulator whose stance foot does not ride the belt) or the tracks are still in the
file's axes (no forward direction to compare along).
"""
from __future__ import annotations

from dataclasses import dataclass

from gaitfit.checks import check_belt_speed as check_speed_range
from gaitfit.checks import marker_problems
from gaitfit.errors import InputError
from gaitfit.events import belt_speed_from_markers, check_belt_speed
from gaitfit.io.pulselog import load_pulse_log
from gaitfit.io.rbds import belt_speed_from_name
from gaitfit.model.tracks import FILE_AXES


@dataclass(frozen=True)
class GivenBelt:
    """A belt speed from the user's inputs (1-3 above), before the feet are asked."""

    speed_mps: float | None             # None: nothing given
    source: str                         # what gave it, for messages ("--belt-speed", "the pulse log X", ...)
    pulses: object | None = None        # the PulseLog where a log gave it
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class BeltSpeed:
    """The belt speed a trial's events and fit use, and what the stance feet said about it."""

    speed_mps: float
    source: str
    given_mps: float | None = None
    from_markers_mps: float | None = None
    sd_mps: float | None = None
    pulses: object | None = None
    notes: tuple[str, ...] = ()         # where the speed came from (the given belt's notes, the feet's)
    warning: str | None = None          # the feet disagree with the given speed by 3-15 % (or more, trusted)

    def info(self) -> dict:
        """{given, from_markers, sd} as `gaitfit events --json` reports it."""
        return {"given": self.given_mps, "from_markers": self.from_markers_mps, "sd": self.sd_mps}


def given_belt(*, speed_mps: float | None = None, speed_option: str = "--belt-speed",
               pulses_path: str | None = None, name_path: str | None = None) -> GivenBelt:
    """Sources 1-3 of the policy, first found wins; GivenBelt(None, ...) where none gives a speed."""
    if speed_mps is not None:
        return GivenBelt(check_speed_range(speed_mps, speed_option), speed_option)
    if pulses_path is not None:
        log = load_pulse_log(pulses_path)
        v = log.mean_speed_mps
        return GivenBelt(v, f"the pulse log {pulses_path}", log,
                         (f"belt speed {v:.3f} m/s from the pulse log {pulses_path}",))
    v = belt_speed_from_name(name_path) if name_path is not None else None
    if v is not None:
        return GivenBelt(v, f"the file name {name_path}", None,
                         (f"belt speed {v} m/s read from the file name (give --belt-speed to override)",))
    return GivenBelt(None, "" if name_path is None else f"the file name {name_path}")


def _from_feet(tracks, markerset):
    if tracks is None or tracks.axes == FILE_AXES:
        return None
    try:
        return belt_speed_from_markers(tracks, markerset=markerset)
    except InputError:
        return None


def resolve_belt_speed(given: GivenBelt, tracks, markerset, *, what: str | None = None, trust: bool = False,
                       feet_may_give_it: bool = False, missing: str = "no belt speed given") -> BeltSpeed:
    """The policy's answer: the given speed checked against the feet, else (where accepted) the feet's.

    `what` names the input in the check's message (default: the source); `missing` is the error
    text where nothing gives a speed."""
    if given.speed_mps is None and not feet_may_give_it:
        raise InputError(missing)
    if tracks is not None and tracks.axes != FILE_AXES:
        rate = marker_problems(tracks, what or given.source)   # a wrong time unit first: it reads as a wrong belt speed
        if rate:
            raise InputError(rate[0])
    est = _from_feet(tracks, markerset)
    if given.speed_mps is None:
        if est is None:
            raise InputError(missing)
        note = f"belt speed {est.speed_mps:.3f} ± {est.sd_mps:.3f} m/s from the stance feet (none given)"
        return BeltSpeed(est.speed_mps, "the stance feet", None, est.speed_mps, est.sd_mps, None,
                         given.notes + (note,))
    if est is None:
        return BeltSpeed(given.speed_mps, given.source, given.speed_mps, pulses=given.pulses, notes=given.notes)
    try:
        warning = check_belt_speed(given.speed_mps, est, what=what or given.source, trust=trust)
    except InputError as exc:                  # say what was assumed: units and axes give the same symptom
        raise InputError(f"{exc} (assumed: marker times in s at {float(tracks.rate_hz):g} Hz, positions in metres "
                         f"after the file's units, axes {tracks.axes}; markers in cm or swapped axes also show "
                         f"as a wrong belt speed)") from None
    return BeltSpeed(given.speed_mps, given.source, given.speed_mps, est.speed_mps, est.sd_mps, given.pulses,
                     given.notes, warning)
