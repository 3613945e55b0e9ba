"""gaitfit.evaluation.planted_events on small data: one planted simulated runner, 3 s at 3 m/s, and
the matching of found events to the truth by hand."""
from __future__ import annotations

import numpy as np

from gaitfit.evaluation.planted_events import MATCH_S, _matched_errors, evaluate


def test_matching_by_hand():
    truth = np.array([1.0, 2.0, 3.0])
    found = np.array([1.004, np.nan, 2.2, 2.998])
    np.testing.assert_allclose(_matched_errors(truth, found), [0.004, -0.002])      # 2.0's nearest is 0.2 away
    assert MATCH_S == 0.05 and _matched_errors(truth, np.array([np.nan])).size == 0


def test_one_planted_runner():
    r = evaluate(3, 3.0, duration_s=3.0)
    assert r["seed"] == 3 and r["speed"] == 3.0
    assert abs(r["strike_ms"]) < 15 and abs(r["toe_off_ms"]) < 20 and abs(r["support_ms"]) < 25
    assert 0 <= r["before"] < 1 and r["stretch"] < 0.005      # planted feet; rigid segments up to noise-free mm
