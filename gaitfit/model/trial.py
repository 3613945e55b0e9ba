"""Trial: one recording of one runner as the fit takes it in (host data, built by gaitfit.intake).

Sagittal tracks of model points (gaitfit.model.skeleton.MODEL_POINTS names), the belt (a constant
speed or a pulse log on the tracks' clock) and measured gait events {"R"/"L": {strike_s, toe_off_s}}.
gaitfit.fit turns it into fixed-shape device arrays (gaitfit.fit.trial_data).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitfit.errors import InputError


@dataclass(frozen=True)
class Trial:
    """One recording: tracks (model points), belt speed or pulses, events {"R"/"L": {strike_s, toe_off_s}}."""

    tracks: object                      # MarkerTracks with model-point names, 2-D or 3-D
    events: dict
    belt_speed_mps: float | None = None
    pulses: object | None = None        # PulseLog on the tracks' clock
    name: str = "trial"
    sources: dict = field(default_factory=dict)   # role -> file path, for provenance
    event_quality: dict | None = None   # gaitfit.events.EventQuality.as_dict() of detected events; None: given

    def __post_init__(self):
        if (self.belt_speed_mps is None) == (self.pulses is None):
            raise InputError(f"{self.name}: give exactly one of belt_speed_mps or pulses")


def events_from_gait_events(ev) -> dict:
    """gaitfit.events.GaitEvents -> {"R"/"L": {"strike_s", "toe_off_s"}}, contacts touching gaps dropped."""
    out = {}
    for side in ("R", "L"):
        keep = (np.asarray(ev.side) == side) & ~np.asarray(ev.gap, bool)
        out[side] = {"strike_s": np.asarray(ev.strike_s)[keep], "toe_off_s": np.asarray(ev.toe_off_s)[keep]}
    return out
