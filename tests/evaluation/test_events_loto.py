"""gaitfit.evaluation.events_loto on small data: two short simulated runners (3 s, one speed), every
method scored leave-one-trial-out, through the functions bench/eval_events.py prints."""
from __future__ import annotations

import numpy as np

from gaitfit.evaluation.events_loto import STRIKE_GRID, TOE_GRID, evaluate, summary, trials


def test_leave_one_trial_out_on_two_simulated_runners(tmp_path):
    ts = trials(True, rbds=tmp_path, duration_s=3.0, strikes=("rearfoot", "forefoot"), speeds=(3.0,))
    assert [t["name"] for t in ts] == ["sim rocker rearfoot 3 m/s 1 mm", "sim rocker rearfoot 3 m/s 2 mm",
                                       "sim rocker forefoot 3 m/s 1 mm", "sim rocker forefoot 3 m/s 2 mm"]
    res = evaluate(ts)
    assert len(res["chosen"]) == len(ts)
    assert all(a in STRIKE_GRID and b in TOE_GRID for a, b in res["chosen"])
    for m in ("belt (leave-one-trial-out)", "thresholds (present)", "toe pivot (tried)", "Zeni 2008",
              "Alvim 2015 (our reading)"):
        r = summary(res[m])
        assert r["contacts"] == sum(len(d["on"]) for d in res[m]) > 0
        assert 0.0 <= r["both_within_10ms"] <= 1.0
    belt = summary(res["belt (leave-one-trial-out)"])
    assert abs(belt["strike"]["bias_ms"]) < 10 and belt["both_within_10ms"] > 0.5   # the belt method works here


def test_summary_by_hand():
    d = {"on": np.array([0.002, -0.004, np.nan]), "off": np.array([0.0, 0.02, 0.001]), "support_ms": -3.0}
    r = summary([d])
    assert r["contacts"] == 3 and r["unmatched"] == 1 and np.isclose(r["both_within_10ms"], 1 / 3)
    assert np.isclose(r["strike"]["bias_ms"], -1.0) and r["worst_trial_support_ms"] == 3.0
