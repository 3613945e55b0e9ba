"""How good a trial's events are: their method and its validated uncertainty (EventQuality).

The numbers come from the leave-one-runner-out evaluation (gaitfit.evaluation.events,
bench/eval_sole_events.py, docs/labdata.md): the marker methods' events against the force
plates of the shared runners (RBDS0041 at 2.5 m/s, a rearfoot striker; RBDS002 at 2.5 and
4.5 m/s, midfoot and forefoot) and the OpenSim overground run. Per method:

- sd_s: the SD of one event time about its trial's bias (the largest per-trial SD seen);
- systematic_s: the largest |bias| of a support or flight duration seen on a runner (toe-off
  bias minus strike bias): what averaging many strides does not remove;
- vouched: the method met the issue's bar on every validation runner (|bias| <= 3 ms for
  strike and toe-off, >= 95 % of contacts with both events within 10 ms). Force plates are the
  reference, so they vouch for themselves; no marker method met the bar (the numbers miss on
  every runner), so fits on marker events say so.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

# method -> (sd_s, systematic_s, vouched, basis)
VALIDATED = {
    "force": (0.001, 0.0, True, "force plates: the reference itself (20 N above the flight baseline)"),
    "sole": (0.004, 0.0113, False, "sole method with a static trial: strike bias -1.5 to +9.8 ms, toe-off -2.2 to "
                                   "+13.3 ms on the shared runners' plates; support bias up to 11.3 ms"),
    "sole-no-static": (0.007, 0.0274, False, "sole method without a static trial: strike bias up to +26.5 ms, "
                                             "support bias up to 27.4 ms on the shared runners' plates"),
    "belt": (0.006, 0.015, False, "belt method: toe-off bias -2.3 to -12.4 ms, support bias up to 15 ms on the "
                                  "shared runners' plates (tuned on RBDS0041 at 2.5 m/s)"),
}
VALIDATED_PATTERNS = {"sole": ("rearfoot", "midfoot", "forefoot")}   # strike patterns in the validation set


@dataclass(frozen=True)
class EventQuality:
    """method ("force", "sole", "sole-no-static", "belt", "thresholds", "file"), validated sd_s and
    systematic_s (s; NaN where never validated), vouched, and the reason in words."""

    method: str
    sd_s: float
    systematic_s: float
    vouched: bool
    reason: str

    def as_dict(self) -> dict:
        return asdict(self)


def strike_pattern(first_points) -> str:
    """"rearfoot" when most contacts land on the heel sole, "forefoot" on the tip, else "midfoot"."""
    pts = list(first_points)
    if not pts:
        return "unknown"
    share = {p: pts.count(p) / len(pts) for p in set(pts)}
    return "rearfoot" if share.get("heel", 0) > 0.5 else "forefoot" if share.get("tip", 0) > 0.5 else "midfoot"


def event_quality(events, *, markerset=None) -> EventQuality:
    """The EventQuality of a GaitEvents (its method and, for marker events, how the sole was placed)."""
    if events.method == "force":
        return EventQuality("force", *VALIDATED["force"])
    mm = events.meta.get("marker_method", "")
    if mm == "sole":
        key = "sole" if events.meta.get("static") else "sole-no-static"
        sd, sys_s, vouched, basis = VALIDATED[key]
        pats = [strike_pattern(f["first_point"]) for f in events.meta.get("feet", {}).values()]
        extra = f"; strike pattern {'/'.join(pats)}"
        if any(p not in VALIDATED_PATTERNS["sole"] for p in pats):
            vouched, extra = False, extra + " (outside the validated patterns)"
        return EventQuality(key, sd, sys_s, vouched, basis + extra)
    if mm in VALIDATED:
        sd, sys_s, vouched, basis = VALIDATED[mm]
        why = "" if markerset is None or markerset.sole else f"; marker set {markerset.name} has no sole point"
        return EventQuality(mm, sd, sys_s, vouched, basis + why)
    return EventQuality(mm or events.method, float("nan"), float("nan"), False,
                        f"{mm or events.method} events were never validated against force plates")


def quality_floor_s(q: EventQuality | None) -> float:
    """The SD floor a fit gives one event time of these events (0 where unknown or given)."""
    return 0.0 if q is None or not np.isfinite(q.sd_s) else float(q.sd_s)
