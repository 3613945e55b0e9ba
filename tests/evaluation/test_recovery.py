"""gaitfit.evaluation.recovery on small data: one seed at one speed (3 s), and a two-draw interval
calibration, through the same functions bench/eval_recovery.py prints."""
from __future__ import annotations

import numpy as np

from gaitfit.evaluation.recovery import calibration, calibration_rows, coverage, evaluate, trials_for, worst
from gaitfit.fit import FitSettings
from gaitfit.model.laws import LAW_COEFFICIENTS

SETTINGS = FitSettings(outer_iterations=2)


def test_trials_carry_event_noise_and_pulses():
    from gaitfit.sim.simulate import sample_runner
    a, b = (trials_for(sample_runner(3), 3, 2.0, 0.002, speeds_mps=(3.0,))[0] for _ in range(2))
    assert a.name == "v3.0" and a.pulses is not None and a.belt_speed_mps is None
    belt = trials_for(sample_runner(3), 3, 2.0, 0.002, belt=True, speeds_mps=(3.0,))[0]
    assert belt.belt_speed_mps == 3.0 and belt.pulses is None
    np.testing.assert_array_equal(a.events["R"]["strike_s"], b.events["R"]["strike_s"])   # seeded


def test_one_seed_recovers_and_summarises():
    row = evaluate(7, 3.0, 0.002, SETTINGS, speeds_mps=(3.0,))
    assert set(row["inside"]) == set(row["z"]) == set(LAW_COEFFICIENTS)
    assert row["angle_rmse_deg"] < 3.0 and row["max_segment_error_mm"] < 30.0   # a fit, not a guess
    cov = coverage([row, dict(row, inside={k: False for k in LAW_COEFFICIENTS})])
    assert cov == {k: 0.5 * row["inside"][k] for k in LAW_COEFFICIENTS}
    w = worst([row, dict(row, angle_rmse_deg=row["angle_rmse_deg"] + 1, status="failed")])
    assert w["angle_rmse_deg"] == row["angle_rmse_deg"] + 1 and w["n"] == 2 and w["n_ok"] <= 1


def test_calibration_rows_match_numpy():
    err, se = calibration(7, 2, 3.0, 0.002, SETTINGS, speeds_mps=(3.0,))
    assert err.shape == se.shape == (2, len(LAW_COEFFICIENTS)) and np.all(se > 0)
    rows = calibration_rows(err, se)
    k = LAW_COEFFICIENTS[0]
    assert rows[k]["sd_over_se"] == np.std(err[:, 0], ddof=1) / np.mean(se[:, 0])
