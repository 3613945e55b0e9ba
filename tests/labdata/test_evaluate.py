"""gaitfit.evaluation.events: the plate reference on hand-computed forces, the pass rule, and a smoke
run of the simulated-runner evaluation (fresh seeds)."""
from __future__ import annotations

import numpy as np
import pytest

from gaitfit.events import sole_events
from gaitfit.evaluation.events import evaluate_simulated, passes, plate_reference, summary_row
from gaitfit.model.markerset import markerset_from_dict


def test_plate_reference_hand_computed_crossings():
    """Flat-topped contacts with 40 ms linear ramps from a 15 N flight offset to 1015 N: a level 500 N
    above the flight is crossed half-way up each ramp, 20 ms in; a zero-lag 50 Hz low-pass leaves the
    middle of a linear ramp where it is (its corners, 20 ms away, it rounds)."""
    t = np.arange(0, 3.0, 1 / 1000)
    f = np.full(t.size, 15.0)
    on = np.array([0.3, 1.1, 1.9])
    for a in on:
        up = (t - a) / 0.04
        f += 1000 * np.clip(np.minimum(up, (a + 0.3 - t) / 0.04), 0, 1)
    s, o = plate_reference(t, f, threshold_n=500.0)
    np.testing.assert_allclose(s, on + 0.020, atol=2e-4)
    np.testing.assert_allclose(o, on + 0.300 - 0.020, atol=2e-4)
    s20, o20 = plate_reference(t, f)                 # 20 N: early in the ramp, inside the rounded corner
    assert np.all((s20 > on - 0.004) & (s20 < s)) and np.all((o20 < on + 0.304) & (o20 > o))


def _c(bs, bo, agree):
    return {"strike": {"mean_ms": bs}, "toe_off": {"mean_ms": bo}, "agree_10ms": agree}


@pytest.mark.parametrize("c,ok", [(_c(2.9, -2.9, 0.95), True), (_c(3.1, 0, 1.0), False),
                                  (_c(0, -3.1, 1.0), False), (_c(0, 0, 0.94), False)])
def test_pass_rule(c, ok):
    assert passes(c) is ok


def test_simulated_evaluation_smoke():
    def det(sim):
        return sole_events(sim.tracks, markerset=markerset_from_dict(sim.markerset_dict),
                           ground_speed_mps=sim.belt_speed_mps, static=sim.static)
    rows = evaluate_simulated(det, strikes=("rearfoot", "forefoot"), speeds_mps=(3.0,), seeds=(0,),
                              seed_offset=7300, duration_s=3.0)
    assert [(r["strike"], r["seed"]) for r in rows] == [("rearfoot", 7300), ("forefoot", 7300)]
    for r in rows:
        c = r["comparison"]
        assert c["n_reference"] >= 5 and set(c["feet"]) == {"R", "L"} and isinstance(c["passes"], bool)
        assert sum(c["feet"][f]["n_reference"] for f in "RL") == c["n_reference"]
        assert "strike" in summary_row("x", c)
