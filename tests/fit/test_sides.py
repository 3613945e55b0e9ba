"""Each leg its own: per-side features by hand, recovery of an asymmetric simulated runner's legs,
and the symmetric model kept for a symmetric one (sides = "auto", AIC)."""
from __future__ import annotations

import json

import numpy as np
import pytest

from gaitfit.model.motion import JointProfiles
from gaitfit.model.pose_features import N_PHASES, SIDE_FEATURES, side_features, strike_pattern


def _series(mean_deg, amp_deg, peak, c):
    coef = np.zeros(c)
    coef[0], coef[1], coef[2] = mean_deg, amp_deg * np.cos(2 * np.pi * peak), amp_deg * np.sin(2 * np.pi * peak)
    return np.deg2rad(coef)


def test_side_features_by_hand():
    """Knee 40 + 30 cos 2 pi (phi - 0.6), ankle 10 cos 2 pi phi, trunk and hip 0: the knee's values
    at strike and its peaks, the ankle's stance range, and the foot axis change (the foot's direction
    is a constant - knee + ankle when trunk and hip are 0), each written out here; the left's series
    differs by a constant 5 deg of knee."""
    c, duty = 9, 0.35
    ang = np.zeros((6, c))
    ang[2], ang[3] = _series(40, 30, 0.6, c), _series(0, 10, 0.0, c)
    delta = np.zeros((6, c))
    delta[2, 0] = np.deg2rad(5.0)
    got = np.asarray(side_features(JointProfiles(ang, np.zeros((2, c)), delta), None, duty, 3.0))
    grid = np.arange(N_PHASES) / N_PHASES
    knee = 40 + 30 * np.cos(2 * np.pi * (grid - 0.6))
    ankle = 10 * np.cos(2 * np.pi * grid)
    st, load = grid < duty, (grid >= 0.08) & (grid <= 0.22)
    knee_mid = 40 + 30 * np.cos(2 * np.pi * (duty / 2 - 0.6))
    fsa = (ankle[0] - 10 * np.cos(np.pi * duty)) - (knee[0] - knee_mid)
    want = np.array([knee[0], knee[st].max(), knee[load].mean(), knee[~st].max(), np.ptp(ankle[st]), fsa])
    np.testing.assert_allclose(got[0], want + [2.5, 2.5, 2.5, 2.5, 0, 0], atol=0.02)   # grid interpolation of mid-stance
    np.testing.assert_allclose(got[1], want - [2.5, 2.5, 2.5, 2.5, 0, 0], atol=0.02)
    assert got[0, 3] == pytest.approx(72.5, abs=1e-9)        # the swing peak 0.6 is on the grid


@pytest.mark.parametrize("fsa, pattern", [(22.0, "rearfoot"), (8.01, "rearfoot"), (8.0, "midfoot"),
                                          (-1.6, "midfoot"), (-1.61, "forefoot")])
def test_strike_pattern_thresholds(fsa, pattern):
    assert strike_pattern(fsa) == pattern


def _truth(runner, res):
    """The runner's own features at its trial's belt speed (its profile, its laws' duty factor)."""
    from gaitfit.model.laws import gait_timing
    v = res.trials[0]["measured"]["speed_mps"]
    duty = float(gait_timing(runner.laws, v, runner.body).duty_factor)
    return np.asarray(side_features(runner.profile, None, duty, v))


def test_asymmetric_runner_chooses_the_asymmetric_model_and_recovers_each_leg(asymmetric_sides_fit):
    from gaitfit.fit._sides import side_report
    runner, res = asymmetric_sides_fit
    assert res.ok and res.side_choice["chosen"] == "asymmetric" and not res.symmetric
    assert res.side_choice["delta_aic_asymmetric"] < 0 and res.side_choice["likelihood_ratio"]["p"] < 1e-6
    truth = _truth(runner, res)
    assert truth[0, 0] - truth[1, 0] == pytest.approx(7.0, abs=1e-9)          # the runner as built
    rep = side_report(res)[0]
    for j, side in enumerate(("right", "left")):
        got = np.array([rep[side][k]["value"] for k in SIDE_FEATURES])
        np.testing.assert_allclose(got, truth[j], atol=1.0, err_msg=side)
    diff = rep["right_minus_left"]
    for n, k in enumerate(SIDE_FEATURES[:4]):                                   # the knee's differences
        assert diff[k]["value"] == pytest.approx(truth[0, n] - truth[1, n], abs=1.0), k
        lo, hi = diff[k]["ci95"]
        assert lo > 3.0 and hi - lo < 2.0, k                                     # clearly not symmetric
    thigh = np.asarray(res.skeleton.lengths_m)[[5, 8]]
    assert thigh[0] - thigh[1] == pytest.approx(0.01, abs=0.003)


def test_symmetric_runner_keeps_the_symmetric_model_and_writes_no_side_series(symmetric_sides_fit, tmp_path):
    from gaitfit.fit._profile import result_to_profile
    from gaitfit.io.profile_file import save_profile
    runner, res = symmetric_sides_fit
    assert res.ok and res.side_choice["chosen"] == "symmetric" and res.symmetric
    assert res.side_choice["delta_aic_asymmetric"] > 0
    p = result_to_profile(res)
    assert p.profile.symmetric
    save_profile(tmp_path / "p.json", p)
    d = json.loads((tmp_path / "p.json").read_text())
    assert "angle_delta_deg" not in d["profile"] and d["fit"]["sides"]["choice"]["chosen"] == "symmetric"
    feats = d["fit"]["sides"]["features"][0]
    truth = _truth(runner, res)
    for j, side in enumerate(("right", "left")):
        np.testing.assert_allclose([feats[side][k]["value"] for k in SIDE_FEATURES], truth[j], atol=1.0)
    # one series for both legs: their joint angles agree; the foot's axis against the floor also has
    # the trunk's lean, whose once-per-stride part differs between the two strikes
    assert all(abs(feats["right_minus_left"][k]["value"]) < 1e-9 for k in SIDE_FEATURES[:5])
    # the RMSE split in the fit's JSON: the parts add up in squares, the total near the trial's own
    from gaitfit.fit._profile import fit_json
    t = fit_json(res)["trials"][0]
    sp = t["marker_rmse_split_m"]
    assert sp["total_m"] ** 2 == pytest.approx(sp["mean_cycle_m"] ** 2 + sp["stride_to_stride_m"] ** 2, rel=1e-9)
    assert sp["total_m"] == pytest.approx(t["marker_rmse_m"], rel=0.1)
    assert sp["stride_to_stride_m"] > sp["mean_cycle_m"]      # white 2 mm noise: no repeating misfit left


def test_rmse_split_into_mean_cycle_and_stride_to_stride_parts():
    """A residual that repeats every stride (a 4 mm sine in x over the phase) plus
    independent scatter: the mean-cycle part is the repeating one's RMS, the rest the scatter's,
    and the squares add up to the total over the same frames."""
    from gaitfit.fit._status import rmse_split
    rng = np.random.default_rng(2030)
    strikes = np.arange(0.0, 30.0, 0.7)
    t = np.arange(0.0, 29.4, 0.01)
    phase = np.mod(t / 0.7, 1.0)
    periodic = np.stack([0.004 * np.sin(2 * np.pi * phase), np.zeros_like(t)], axis=-1)[:, None, :]
    scatter = 0.003 * rng.standard_normal((t.size, 1, 2))
    r = periodic + scatter
    got = rmse_split(t, r, np.ones((t.size, 1)), strikes, bins=20)
    assert got["mean_cycle_m"] == pytest.approx(0.004 / np.sqrt(2), rel=0.03)       # RMS of a sine (binned)
    assert got["stride_to_stride_m"] == pytest.approx(0.003 * np.sqrt(2), rel=0.03)   # 2D distance of the scatter
    inside = (t >= strikes[0]) & (t <= strikes[-1])
    total = np.sqrt(np.mean(np.sum(r[inside] ** 2, axis=-1)))
    assert got["total_m"] == pytest.approx(total, rel=1e-12)
    assert got["total_m"] ** 2 == pytest.approx(got["mean_cycle_m"] ** 2 + got["stride_to_stride_m"] ** 2, rel=1e-12)
    assert np.isnan(rmse_split(t, r, np.ones((t.size, 1)), strikes[:1])["total_m"])


def test_one_fit_refuses_auto_and_names_where_it_is_chosen():
    from gaitfit.errors import InputError
    from gaitfit.fit import FitSettings, fit
    with pytest.raises(InputError, match="sides = 'auto' fits the symmetric and the asymmetric model; use gaitfit.fit.fit_choosing_forms"):
        fit([], FitSettings(sides="auto"))
    with pytest.raises(InputError, match=r"sides = 'left'; expected one of \('symmetric', 'asymmetric', 'auto'\)"):
        FitSettings(sides="left")
