"""gaitfit.evaluation.toe_release on small data: the RBDS sample's 10 s force trial and a 2 s simulated
rocker push-off, through the functions bench/eval_toe_release.py prints."""
from __future__ import annotations

import numpy as np

from gaitfit.evaluation.toe_release import LAGS_MS, at_lags, force_trial, lag_rows, rear_foot_angle_deg, simulated
from gaitfit.sim.footsim import HEEL_MARKER, TOE_EXTENSION


def test_at_lags_by_hand():
    t = np.arange(0, 2, 0.001)
    got = at_lags(2.0 * t, t, [0.5, 1.0])           # a line: the median of 2 (e + lag) over e = 0.5, 1.0
    np.testing.assert_allclose(got, 2 * (0.75 + LAGS_MS / 1e3), atol=1e-9)


def test_force_trial_of_the_sample(data_dir):
    tr, st, ms, ref, sole = force_trial(data_dir / "rbds_sample")
    assert 0.01 < sole < 0.10                       # forefoot markers a few cm above the floor
    rows = lag_rows(tr, ms, {s: ref.of_side(s) for s in ("R", "L")}, v=2.5, sole_m=sole, toe_ext=ms.toe_extension)
    assert set(rows) == {"R", "L"} and all(len(v) == LAGS_MS.size for r in rows.values() for v in r.values())
    ang = rear_foot_angle_deg(tr, st, ms, ref)
    assert all(10 < a < 60 for a in ang.values())   # the heel is up at toe-off


def test_simulated_rocker_keeps_the_ball_on_its_circle_until_toe_off():
    tracks, ms, contacts = simulated("rocker", duration_s=2.0)
    (rows,) = lag_rows(tracks, ms, contacts, v=3.0, sole_m=float(HEEL_MARKER[1]), toe_ext=TOE_EXTENSION).values()
    before = LAGS_MS < -10
    assert np.all(np.isfinite(rows["tip vy m/s"])) and np.all(np.abs(rows["ball r - L mm"][before]) < 20)
