"""Parameter recovery from simulated runners (2 mm marker noise, 3 ms event noise, pulses)."""
from __future__ import annotations

import numpy as np

from gaitfit.model.laws import LAW_COEFFICIENTS, gait_timing


def test_two_speeds_converge_and_recover_laws(two_speed_fit):
    runner, res, _ = two_speed_fit
    assert res.status == "ok", res.message
    truth = {k: float(v) for k, v in runner.laws.coefficients().items()}
    ci = res.ci95()
    inside = [ci[k][0] <= truth[k] <= ci[k][1] for k in LAW_COEFFICIENTS]
    assert sum(inside) >= 5, (ci, truth)        # 95% intervals: one miss in six is allowed
    assert res.identifiability["not_determined"] == []


def test_two_speeds_predict_timing_at_a_third_speed(two_speed_fit):
    runner, res, _ = two_speed_fit
    p = res.predict(3.25)
    t = gait_timing(runner.laws, 3.25, runner.body)
    assert abs(p["stride_length_m"] - float(t.stride_length_m)) < 0.01
    assert abs(p["support_time_s"] - float(t.support_time_s)) < 0.004
    lo, hi = p["cycle_time_s_ci95"]
    assert lo < p["cycle_time_s"] < hi


def test_segment_lengths_within_2_mm(two_speed_fit):
    runner, res, _ = two_speed_fit
    err = np.abs(np.asarray(res.skeleton.lengths_m) - np.asarray(runner.skeleton.lengths_m))
    assert err.max() < 0.002, err
    assert abs(float(res.skeleton.heel_back_m) - float(runner.skeleton.heel_back_m)) < 0.002


def test_joint_angles_within_1_degree(two_speed_fit):
    from gaitfit.model.motion import pose_angles
    runner, res, _ = two_speed_fit
    phase = np.linspace(0, 1, 100, endpoint=False)
    d = np.rad2deg(np.asarray(pose_angles(res.profile, phase)) - np.asarray(pose_angles(runner.profile, phase)))
    assert np.sqrt(np.mean(d ** 2)) < 1.0


def test_marker_rmse_matches_the_noise(two_speed_fit):
    _, res, _ = two_speed_fit
    # 2 mm per coordinate -> a 2-D distance of about 2.8 mm
    assert all(0.002 < r < 0.0035 for r in res.marker_rmse_m.values()), res.marker_rmse_m


def test_one_speed_says_which_coefficients_are_undetermined(one_speed_fit):
    runner, res, sim = one_speed_fit
    assert res.status == "ok"
    assert {"a", "b"} <= set(res.identifiability["not_determined"])
    assert "undetermined" not in res.message and "do not determine" in res.message
    # the point on each law is still pinned down: timing at the trial's speed
    p, t = res.predict(3.0), gait_timing(runner.laws, 3.0, runner.body)
    assert abs(p["cycle_time_s"] - float(t.cycle_time_s)) < 0.003
    assert abs(p["support_time_s"] - float(t.support_time_s)) < 0.004
    # and a and b are strongly anti-correlated (one combination known)
    assert abs(res.correlation()[0, 1]) > 0.9
