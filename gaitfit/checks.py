"""Range checks that work outside jit (a ValueError at once) and under jit/vmap/grad, and
the plausibility gates between stages (gait events before they are reported or fitted).

Outside jit the message names the offending value. Under jit the check runs as a host
callback when the value is known, so the error raised by the compiled function also
quotes the value; the range and the name are always in the message. This module imports
jax only if the caller already has (a traced value can only come from there), so the
event gates cost nothing in `gaitfit events`.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

from gaitfit.errors import InputError


def _num(x) -> str:
    """A bound as written: whole numbers in full (4294967295, not 4.29497e+09), others with :g."""
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e16 else f"{x:g}"


def _describe(lo, hi, lo_open, hi_open, unit):
    left = "(" if lo_open or lo is None else "["
    right = ")" if hi_open or hi is None else "]"
    lo_s = "-inf" if lo is None else _num(lo)
    hi_s = "inf" if hi is None else _num(hi)
    return f"{left}{lo_s}, {hi_s}{right}{' ' + unit if unit else ''}"


def _bad_mask(x, lo, hi, lo_open, hi_open):
    bad = ~np.isfinite(x)
    if lo is not None:
        bad |= (x <= lo) if lo_open else (x < lo)
    if hi is not None:
        bad |= (x >= hi) if hi_open else (x > hi)
    return bad


def _raise_if_bad(x, *, name, lo, hi, lo_open, hi_open, unit):
    x = np.asarray(x, dtype=float)
    bad = _bad_mask(x, lo, hi, lo_open, hi_open)
    if np.any(bad):
        value = x[bad].ravel()[0]
        raise ValueError(f"{name} = {value:g} is outside the allowed range "
                         f"{_describe(lo, hi, lo_open, hi_open, unit)}")


def check_range(x, name: str, *, lo=None, hi=None, lo_open=False, hi_open=False, unit: str = ""):
    """Raise ValueError naming `name`, the value and the range if any element of x is outside it.

    Returns x unchanged so it can be used inline. Works eagerly and under jit/vmap/grad.
    """
    kw = dict(name=name, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, unit=unit)
    jax = sys.modules.get("jax")
    if jax is not None and isinstance(x, jax.core.Tracer):
        jax.debug.callback(lambda v: _raise_if_bad(v, **kw), jax.lax.stop_gradient(x))
        return x
    _raise_if_bad(np.asarray(x), **kw)
    return x


def check_positive(x, name: str, unit: str = ""):
    return check_range(x, name, lo=0.0, lo_open=True, unit=unit)


# --- the table of plausible ranges -----------------------------------------------------
# One table for every check of a result that leaves the program (profiles read or written, pulse
# logs, marker files): name -> (low, high, unit, source). Ranges are physical, not fitted on data.
PLAUSIBLE = {
    # duty factor (support / cycle) of running: ~0.2 sprinting to ~0.45 jogging (Cavanagh & Kram 1989;
    # Novacheck 1998, Gait & Posture 7:77); above 0.6 is walking. Events measured on a trial: 0.15-0.75
    # (a margin each way, RUNNING_DUTY_FACTOR). A profile's laws: up to 0.6, and down to 0.1, because
    # the paper's own laws (its Table 1, the default runner) give 0.13 at 2 m/s: their cycle time is
    # not 2 x (support + flight), so that identity is not a gate for profiles
    "duty_factor_events": (0.15, 0.75, "", "running vs walking: Novacheck 1998; Cavanagh & Kram 1989"),
    "duty_factor": (0.10, 0.6, "", "running: Novacheck 1998; Cavanagh & Kram 1989; the paper's Table 1"),
    # joint excursion over a cycle, degrees: at most the joint's anatomical range of motion
    # (AAOS normal ranges, Greene & Heckman 1994; Roaas & Andersson 1982)
    "rom_deg_trunk_lean": (0.0, 105.0, "deg", "spine flexion 80 + extension 25 (AAOS)"),
    "rom_deg_hip": (0.0, 150.0, "deg", "hip flexion 120 + extension 30 (AAOS)"),
    "rom_deg_knee": (0.0, 160.0, "deg", "knee flexion 150 + hyperextension 10 (AAOS)"),
    "rom_deg_ankle": (0.0, 90.0, "deg", "ankle dorsiflexion 20 + plantarflexion 50, + 20 for the foot (AAOS)"),
    "rom_deg_shoulder": (0.0, 240.0, "deg", "shoulder flexion 180 + extension 60 (AAOS)"),
    "rom_deg_elbow": (0.0, 160.0, "deg", "elbow flexion 150 + hyperextension 10 (AAOS)"),
    "joint_angle_deg": (-180.0, 180.0, "deg", "an angle between two segments"),
    # segment length / stature (Winter, Biomechanics and Motor Control of Human Movement, 4th ed.,
    # fig. 4.1: thigh 0.245 H, shank 0.246 H, upper arm 0.186 H, forearm 0.146 H, foot 0.152 H), within
    # +-25 % of the model's proportions (the spread of adult proportions and of marker placement)
    "segment_proportion_slack": (0.0, 0.25, "", "Winter 2009, fig. 4.1"),
    # |right - left| / mean of a paired segment: healthy adults differ by a few per cent
    # (Auerbach & Ruff 2006, Am J Phys Anthropol 131:76); 15 % allows for marker placement
    "left_right_asymmetry": (0.0, 0.15, "", "Auerbach & Ruff 2006"),
    # a treadmill log's speed while the belt moves: walking starts ~0.5 m/s, running tops ~12.4 m/s
    "belt_speed_mps": (0.5, 12.5, "m/s", "human locomotion speeds; Weyand et al. 2000"),
    # a treadmill session: at most a day (record/live --duration's limit); longer is a time unit or a gap
    "session_duration_s": (0.0, 86400.0, "s", "record/live --duration's limit"),
    # marker sampling: video 25 Hz to lab systems at 2 kHz (10 kHz for high-speed cameras)
    "marker_rate_hz": (10.0, 10000.0, "Hz", "camera and motion-capture frame rates"),
}


def plausible(name: str) -> tuple[float, float]:
    """(low, high) of a PLAUSIBLE range."""
    lo, hi, _, _ = PLAUSIBLE[name]
    return lo, hi


def outside(name: str, value: float, what: str, cause: str = "") -> str | None:
    """A problem line when `value` lies outside PLAUSIBLE[name] (with the range, its source and the
    likely cause), else None."""
    lo, hi, unit, source = PLAUSIBLE[name]
    if np_isfinite(value) and lo <= value <= hi:
        return None
    u = f" {unit}" if unit else ""
    return f"{what} = {value:.4g}{u} is outside [{lo:g}, {hi:g}]{u} ({source})" + (f"; {cause}" if cause else "")


def np_isfinite(x) -> bool:
    return x == x and x not in (float("inf"), float("-inf"))


PULSES_PER_WINDOW = 50      # the implied speed is measured over windows of this many pulses


def pulse_log_problems(log, where: str) -> list[str]:
    """Why a pulse log's numbers are not a treadmill runner's ([] when they are): the belt speed its
    Δs and times imply while the belt moves (median over windows of PULSES_PER_WINDOW pulses; the
    belt's standing parts have no pulses), and the session's length. Each says what it assumed."""
    t, seq = np.asarray(log.t_s, float), np.asarray(log.seq, float)
    out = []
    if t.size > 1:
        line = outside("session_duration_s", float(t[-1] - t[0]), f"{where}: the log's span",
                       "are the times in seconds (assumed), or is there a gap of that length?")
        out += [line] if line else []
    k = min(PULSES_PER_WINDOW, t.size - 1)
    if k >= 2:
        dt = t[k:] - t[:-k]
        v = float(np.median(log.delta_s_m * (seq[k:] - seq[:-k])[dt > 0] / dt[dt > 0])) if (dt > 0).any() else 0.0
        line = outside("belt_speed_mps", v, f"{where}: the belt speed its delta_s_m = {log.delta_s_m:g} m per pulse "
                       f"and its t_s (read as seconds) imply while the belt moves",
                       "is delta_s_m right (10x off?) and are the times in seconds (ms read as s is 1000x slow)?")
        out += [line] if line else []
    return out


def marker_problems(tracks, where: str) -> list[str]:
    """Why a marker file's clock is not a camera's ([] when it is): its sampling rate, from its time
    column read as seconds (milliseconds read as seconds give a rate 1000x low)."""
    rate = float(getattr(tracks, "rate_hz", float("nan")) or float("nan"))
    line = outside("marker_rate_hz", rate, f"{where}: the marker rate its time column implies (read as seconds)",
                   "are the marker times in seconds (ms read as s is 1000x slow)?")
    return [line] if line else []


def check_pulse_log(log, where: str):
    """The log unchanged, or InputError with every pulse_log_problems line."""
    problems = pulse_log_problems(log, where)
    if problems:
        raise InputError("not a plausible treadmill log:\n" + "\n".join(f"  * {p}" for p in problems))
    return log


# --- plausibility gates between stages -------------------------------------------------
# Running on a treadmill: a duty factor (support / cycle) outside this range is not running
# (walking has > 0.5 and reaches ~0.75 at its slowest; sprinting reaches ~0.2; 0.15 leaves a margin).
MAX_SPEED_MPS = 12.5  # fastest human running speeds are ~12.4 m/s (gaitfit.model.laws re-exports it)
RUNNING_DUTY_FACTOR = plausible("duty_factor_events")
MIN_STRIDES = 3
# Steady treadmill running varies its stride time by 1-3 %; 10 % means missed or doubled events.
MAX_CYCLE_TIME_CV = 0.10
# Contacts that could not form a stride because the feet did not alternate or an event is
# missing: a few happen at gaps; more than a quarter means the detector is not seeing steps.
MAX_BAD_CONTACT_FRACTION = 0.25
BAD_CONTACT_REASONS = ("feet do not alternate", "event not found")
# Force contacts against marker contacts of the same trial: same count, same timing.
FORCE_COUNT_RATIO = (0.8, 1.25)
MIN_FORCE_MATCHED = 0.6
MAX_FORCE_MEDIAN_DIFF_S = 0.04

EVENT_HINTS = ("is it a running trial (a standing or walking trial has no flight phase)?",
               "is the belt speed right (--belt-speed / belt_speed=; marker events look for a foot "
               "moving with the belt)?",
               "are the axes right (--axes FWD,UP, or 'detect')?",
               "do both feet's markers have data (see the marker set's foot markers)?",
               "events from forces (--forces / forces=) or a file (events=CSV) avoid marker detection")


class ImplausibleEvents(ValueError):
    """Gait events that fail the plausibility gates; `problems` lists why, one line each."""

    def __init__(self, source: str, problems: list[str]):
        self.source, self.problems = source, list(problems)
        hints = "".join(f"\n  - {h}" for h in EVENT_HINTS)
        super().__init__(f"{source}: implausible gait events:\n" + "\n".join(f"  * {p}" for p in problems)
                         + f"\nthings to check:{hints}\n(--allow-implausible goes on anyway, and says so)")


def _dropped_text(dropped: dict) -> str:
    return ", ".join(f"{k} {v}" for k, v in dropped.items()) or "none"


def stride_problems(rows, dropped: dict) -> list[str]:
    """Why a stride table (rows with foot, cycle_time_s, support_time_s; dropped: reason -> count)
    is not running gait; [] when it passes every gate."""
    n = len(rows)
    if n < MIN_STRIDES:
        return [f"{n} strides kept (dropped: {_dropped_text(dropped)}); at least {MIN_STRIDES} are needed"]
    problems = []
    bad = sum(dropped.get(k, 0) for k in BAD_CONTACT_REASONS)
    if bad > MAX_BAD_CONTACT_FRACTION * (bad + n):
        problems.append(f"{bad} of {bad + n} contacts form no stride (dropped: {_dropped_text(dropped)}); "
                        f"more than {MAX_BAD_CONTACT_FRACTION:.0%} means steps are missed or doubled")
    cycle = np.array([r["cycle_time_s"] for r in rows], float)
    duty = np.array([r["support_time_s"] for r in rows], float) / cycle
    lo, hi = RUNNING_DUTY_FACTOR
    if not lo <= float(np.median(duty)) <= hi:
        problems.append(f"duty factor {np.median(duty):.2f} (support {np.median(duty * cycle):.3f} s of a "
                        f"{np.median(cycle):.3f} s cycle) is outside {lo}-{hi}, the range of running")
    cv = float(np.std(cycle) / np.mean(cycle))
    if cv > MAX_CYCLE_TIME_CV:
        problems.append(f"cycle times scatter by {cv:.0%} (sd/mean); steady running varies by a few %, "
                        f"more than {MAX_CYCLE_TIME_CV:.0%} means events are missed or doubled")
    feet = [r["foot"] for r in rows]
    n_r, n_l = feet.count("R"), feet.count("L")
    if min(n_r, n_l) < 0.5 * max(n_r, n_l):
        problems.append(f"the feet do not alternate: {n_r} right and {n_l} left strides")
    return problems


def force_marker_problems(marker_events, force_events) -> list[str]:
    """Why a force file does not belong to the marker trial (contact count and timing); [] if it does."""
    from gaitfit.events import compare_events
    n_m, n_f = marker_events.n_contacts, force_events.n_contacts
    if n_f == 0:
        return ["the force file has no contacts during the marker trial"]
    if n_m == 0:
        return [f"the force file has {n_f} contacts but the foot markers show none to check them against"]
    lo, hi = FORCE_COUNT_RATIO
    problems = []
    if not lo <= n_f / n_m <= hi:
        problems.append(f"the force file has {n_f} contacts, the foot markers {n_m}: not the same trial?")
    c = compare_events(marker_events, force_events)
    matched = 1 - c["unmatched"] / c["n_reference"]
    med = [float(np.nanmedian(np.abs(c[f"{k}_diff_s"]))) if np.isfinite(c[f"{k}_diff_s"]).any() else np.inf
           for k in ("strike", "toe_off")]
    if matched < MIN_FORCE_MATCHED or max(med) > MAX_FORCE_MEDIAN_DIFF_S:
        problems.append(f"force contacts and foot-marker contacts disagree: {matched:.0%} of force contacts have a "
                        f"marker contact of the same foot, median |difference| strike {1e3 * med[0]:.0f} ms, "
                        f"toe-off {1e3 * med[1]:.0f} ms (expected >= {MIN_FORCE_MATCHED:.0%} and <= "
                        f"{1e3 * MAX_FORCE_MEDIAN_DIFF_S:.0f} ms): is it this trial's force file?")
    return problems


def foot_marker_problems(tracks, markerset) -> list[str]:
    """Feet whose heel or forefoot markers never all have data (that foot's events cannot be found)."""
    out = []
    for side in ("R", "L"):
        for group in markerset.foot_markers(side):
            absent = [n for n in group if n not in tracks.names]
            seen = not absent and np.isfinite(np.stack([tracks.marker(n) for n in group])).all(axis=(0, 2)).any()
            if group and not seen:
                out.append(f"the {side} foot's markers {list(group)} have no data"
                           + (f" ({absent} not in the file)" if absent else ""))
                break
    return out


def check_events(source: str, problems: list[str], *, allow: bool = False) -> list[str]:
    """Raise ImplausibleEvents unless `allow`; returns the problems (to record when allowed)."""
    if problems and not allow:
        raise ImplausibleEvents(source, problems)
    return problems


def check_belt_speed(v: float, option: str) -> float:
    """A belt speed given on the command line: (0, fastest human running] m/s, naming the option."""
    if not (np.isfinite(v) and 0 < v <= MAX_SPEED_MPS):
        raise ValueError(f"{option} {v:g}: belt speed must be in (0, {MAX_SPEED_MPS:g}] m/s")
    return v


def gait_event_problems(tracks, markerset, events) -> list[str]:
    """Every gate for events detected on `tracks` (GaitEvents from markers or forces)."""
    from gaitfit.events import marker_events, stride_table
    problems = foot_marker_problems(tracks, markerset)
    if events.method == "force" and not problems:
        problems += force_marker_problems(marker_events(tracks, markerset=markerset,
                                                        belt_speed_mps=events.belt_speed_mps), events)
    table = stride_table(events)
    return problems + stride_problems(table.rows, table.dropped)


def event_file_problems(events: dict, belt_speed_mps: float) -> list[str]:
    """The stride gates for events read from a file: {foot: {"strike_s": [...], "toe_off_s": [...]}}."""
    from gaitfit.events import GaitEvents, stride_table
    sides, strikes, toe_offs = [], [], []
    for foot, ev in events.items():
        on, off = np.sort(np.asarray(ev.get("strike_s", []), float)), np.sort(np.asarray(ev.get("toe_off_s", []), float))
        for k, t in enumerate(on):
            nxt = on[k + 1] if k + 1 < on.size else np.inf
            after = off[(off > t) & (off < nxt)]
            sides.append(foot), strikes.append(t), toe_offs.append(after[0] if after.size else np.nan)
    order = np.argsort(strikes)
    ge = GaitEvents(side=np.asarray(sides)[order], strike_s=np.asarray(strikes)[order],
                    toe_off_s=np.asarray(toe_offs)[order], gap=np.zeros(order.size, bool),
                    belt_speed_mps=float(belt_speed_mps), method="file")
    table = stride_table(ge)
    return stride_problems(table.rows, table.dropped)


def number_in(lo=None, hi=None, *, lo_open: bool = False, hi_open: bool = False, unit: str = "", kind=float):
    """An argparse `type=` for a number in a range: a bad value is refused by argparse, which names
    the option, with the range in the message (exit 2 before any work)."""

    def parse(text: str):
        try:
            x = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {'an integer' if kind is int else 'a number'}, "
                                             f"got {text!r}") from None
        if np.any(_bad_mask(np.asarray(x, float), lo, hi, lo_open, hi_open)):
            raise argparse.ArgumentTypeError(f"{text} is outside the allowed range "
                                             f"{_describe(lo, hi, lo_open, hi_open, unit)}")
        return x
    parse.__name__ = kind.__name__
    return parse
