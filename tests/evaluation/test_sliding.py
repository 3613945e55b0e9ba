"""gaitfit.evaluation.sliding on small data: the paper's default (planted) profile replayed 3 s at one
speed, the shared runner's own markers in the 10 s sample, the planted simulated trials, and the
cycle-time error against a hand-made result."""
from __future__ import annotations

import numpy as np

from gaitfit.evaluation.sliding import (DELTA_S_M, MEASURES, constant_log, cycle_error, lab_sliding,
                                        planted_settings, planted_trials, sliding, stats)


def test_constant_log_spacing():
    log = constant_log(2.5, duration_s=2.0)
    t = np.asarray(log.t_s)
    assert len(t) == int(2.0 * 2.5 / DELTA_S_M)
    np.testing.assert_allclose(np.diff(t), DELTA_S_M / 2.5)


def test_stats_by_hand():
    assert stats([0.01, 0.03]) == {"stances": 2, "mean_m": 0.02, "max_m": 0.03}


def test_replay_of_the_planted_default_slides_little():
    from gaitfit.model.profile import paper_default_profile
    out = sliding(paper_default_profile(), "lt", speeds=(3.0,), duration_s=3.0)
    r = out[3.0]
    assert set(r) == set(MEASURES) and r["contact"]["stances"] >= 3
    assert 0 <= r["contact"]["mean_m"] <= r["contact"]["max_m"] < 0.05


def test_lab_sliding_on_the_sample(data_dir):
    out = lab_sliding(data_dir / "rbds_sample", 5.0)
    assert sorted(round(v, 1) for v in out) == [2.5, 3.5, 4.5]
    for r in out.values():
        assert r["contact"]["stances"] >= 4 and r["contact"]["mean_m"] < r["midpoint"]["mean_m"]   # rolling is no slide


def test_planted_trials_and_settings():
    trials = planted_trials(2, speeds=(3.0,), duration_s=2.0)
    assert [t.name for t in trials] == ["sim3.0"] and trials[0].belt_speed_mps == 3.0
    s = planted_settings({"stance_sd_mps": 0.0})
    assert s.drift_per_s == 0.0 and s.trial_cadence_sd == 0.0 and s.stance_sd_mps == 0.0


def test_cycle_error_by_hand():
    class Res:
        def predict(self, v):
            return {"cycle_time_s": 0.7 + 0.0 * v}
    assert np.isclose(cycle_error(Res(), {"measured": {"speed_mps": 3.0, "cycle_time_s": 0.68}}), 0.02 / 0.68)
