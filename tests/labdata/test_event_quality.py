"""Events carry their method and validated uncertainty into the fit: EventQuality per method, the
event terms' SD floor, and the flag of a fit whose timing the events cannot vouch for."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from gaitfit.events import GaitEvents, event_quality
from gaitfit.events._quality import VALIDATED
from gaitfit.fit._data import Trial, _quality_fields
from gaitfit.fit._settings import FitSettings
from gaitfit.fit._status import events_caveat
from gaitfit.fit._terms import StrikeTerm, SupportTerm
from gaitfit.model.markerset import markerset_from_dict


def _ev(method, **meta):
    return GaitEvents(side=np.array(["R"]), strike_s=np.array([0.1]), toe_off_s=np.array([0.3]),
                      gap=np.array([False]), belt_speed_mps=3.0, method=method, meta=meta)


def test_force_vouched_markers_not():
    assert event_quality(_ev("force")).vouched
    q = event_quality(_ev("markers", marker_method="sole", static=True, feet={"R": {"first_point": ["heel"] * 5}}))
    assert q.method == "sole" and not q.vouched and "rearfoot" in q.reason
    assert q.sd_s == VALIDATED["sole"][0] and q.systematic_s == VALIDATED["sole"][1]
    no_sole = markerset_from_dict({"points": {"pelvis": {"mean": ["p"]}}, "events": {"sole": False}})
    q = event_quality(_ev("markers", marker_method="belt"), markerset=no_sole)
    assert not q.vouched and "has no sole point" in q.reason
    q = event_quality(_ev("markers", marker_method="thresholds"))
    assert not q.vouched and np.isnan(q.sd_s) and "never validated" in q.reason


def test_fit_terms_no_tighter_than_the_validated_sd():
    s = FitSettings()
    d = SimpleNamespace(strike_valid=np.ones(4), support_valid=np.ones(4), event_sd_floor_s=0.0)
    assert np.allclose(StrikeTerm.start(d, s).scale, 1 / s.event_sd_s)
    d.event_sd_floor_s = 0.010          # events validated to 10 ms: durations weigh that, not the 4 ms setting
    assert np.allclose(SupportTerm.start(d, s).scale, 1 / (np.sqrt(2) * 0.010))
    assert np.allclose(StrikeTerm.start(d, s).scale, 1 / s.event_sd_s)        # the phase keeps its scatter


def test_unvouched_events_flag_the_fit():
    q = event_quality(_ev("markers", marker_method="belt")).as_dict()
    trial = Trial(tracks=None, events={}, belt_speed_mps=3.0, name="t1", event_quality=q)
    fields = _quality_fields(trial)
    assert fields["event_sd_floor_s"] == VALIDATED["belt"][0] and "belt events" in fields["events_caveat"]
    text = events_caveat(["t0", "t1"], ["", fields["events_caveat"]])
    assert text.startswith("; timing not vouched for") and "t1: belt events" in text and "t0" not in text
    assert events_caveat(["t0"], [""]) == ""
    forced = Trial(tracks=None, events={}, belt_speed_mps=3.0, event_quality=event_quality(_ev("force")).as_dict())
    assert _quality_fields(forced)["events_caveat"] == ""
