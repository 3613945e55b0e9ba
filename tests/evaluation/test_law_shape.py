"""gaitfit.evaluation.law_shape on small data: the RBDS sample's per-trial means (10 s), the mean-level
joint fit, and the leave-one-speed-out line by hand."""
from __future__ import annotations

import numpy as np

from gaitfit.evaluation.law_shape import LEG_M, cycle_law, holdout, joint_fit, trial_means


def test_cycle_law_by_hand():
    v = np.array([2.0, 4.0])
    np.testing.assert_allclose(cycle_law("power", [np.log(2.0), 0.5], v), LEG_M * 2.0 * (v / LEG_M) ** 0.5 / v)


def test_holdout_of_a_straight_line_is_exact():
    x = np.array([0.8, 0.7, 0.6])
    m = {"support": np.column_stack([0.3 * x + 0.01, np.ones(3), np.ones(3)]),
         "flight": np.column_stack([0.5 * x - 0.2, np.ones(3), np.ones(3)])}
    s, f = holdout(m, x)
    np.testing.assert_allclose(s, 0, atol=1e-9)
    np.testing.assert_allclose(f, 0, atol=1e-9)


def test_means_and_joint_fit_of_the_sample(data_dir):
    m = trial_means(10.0, data_dir / "rbds_sample")
    assert set(m) == {"cycle", "support", "flight"} and all(a.shape == (3, 3) for a in m.values())
    assert np.all(np.diff(m["cycle"][:, 0]) < 0) and np.all(m["cycle"][:, 2] >= 5)   # faster, shorter strides
    c, s, f = joint_fit(m, "power", "measured T_c")
    assert np.all(np.abs(c) < 5) and np.all(np.abs(s) < 40) and np.all(np.abs(f) < 40)   # %, ms, ms
    c3, _, _ = joint_fit(m, "saturating", "measured T_c")     # three coefficients through three speeds
    assert np.max(np.abs(c3)) <= np.max(np.abs(c)) + 0.05
