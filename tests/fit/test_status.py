"""How a fit's end is named: the solver's own step-limit code must read as max_steps, not failed."""
import jax.numpy as jnp
import numpy as np
import optimistix as optx
import pytest

from gaitfit.fit.internal import Pass
from gaitfit.fit import FitStatus
from gaitfit.fit.internal import status_of


def _rosenbrock(y, _args):
    return jnp.stack([10.0 * (y[1] - y[0] ** 2), 1.0 - y[0]])


def _pass_with(max_steps):
    sol = optx.least_squares(_rosenbrock, optx.LevenbergMarquardt(1e-10, 1e-10), jnp.array([-1.2, 1.0]),
                             max_steps=max_steps, throw=False)
    return Pass(sol.result, int(sol.stats["num_steps"]), 0.0), sol.value


def test_a_solve_stopped_by_its_step_limit_is_max_steps():
    p, theta = _pass_with(2)
    status, message = status_of([p], theta)
    assert status is FitStatus.MAX_STEPS
    assert "max_steps" in message


def test_a_converged_solve_is_ok_and_non_finite_is_failed():
    p, theta = _pass_with(200)
    assert status_of([p], theta)[0] is FitStatus.OK
    assert status_of([p], np.array([np.nan, 1.0]))[0] is FitStatus.FAILED


# --- lack of fit: a converged fit whose strikes wander from its phase, or whose trials' poses differ ---

def _strikes(n=27, cycle_s=0.74):
    """Strike times of n alternating strikes (right at phase n, left at n + 1/2) and their foot offsets."""
    return np.arange(n) * cycle_s / 2, np.arange(n) % 2 * 0.5


def test_independent_strike_errors_pass_at_the_stated_rate():
    """Exchangeable residuals: the permutation p is uniform, so p < 0.05 in about 5 % of trials
    (200 trials: 10 expected; 3-20 is the binomial 99.9 % range), and the slow part is small."""
    from gaitfit.fit.internal import strike_wander
    rng = np.random.default_rng(3)
    t, foot = _strikes()
    got = [strike_wander(t, foot, 0.003 * rng.standard_normal(t.size)) for _ in range(200)]
    assert 3 <= sum(g["p"] < 0.05 for g in got) <= 20
    assert np.median([g["slow_s"] for g in got]) < 0.002
    assert np.median([g["scatter_s"] for g in got]) == pytest.approx(0.003, rel=0.15)


def test_a_wandering_cadence_is_a_significant_slow_part():
    """A random walk of 8 ms per step (a cadence that wanders) under 3 ms event noise, 20 draws: p at
    the permutation test's floor in most, the slow part about the walk's own SD, the scatter near the
    walk's step and the noise (sqrt(8^2 / 2 + 3^2) = 6.4 ms)."""
    from gaitfit.fit.internal import WANDER_PERMUTATIONS, strike_wander
    rng = np.random.default_rng(4)
    t, foot = _strikes()
    got, walks = [], []
    for _ in range(20):
        walk = np.cumsum(0.008 * rng.standard_normal(t.size))
        walks.append(np.std(walk))
        got.append(strike_wander(t[::-1], foot[::-1], (walk + 0.003 * rng.standard_normal(t.size))[::-1]))  # any order
    assert sum(g["p"] < 1e-3 for g in got) >= 16 and min(g["p"] for g in got) == 1 / (1 + WANDER_PERMUTATIONS)
    assert np.median([g["slow_s"] / w for g, w in zip(got, walks)]) == pytest.approx(1.0, abs=0.2)
    assert np.median([g["scatter_s"] for g in got]) == pytest.approx(0.0064, rel=0.25)


def test_a_left_right_asymmetry_is_not_a_wander():
    """A left strike 10 ms later in every stride is a constant per foot, removed before the test."""
    from gaitfit.fit.internal import strike_wander
    rng = np.random.default_rng(5)
    t, foot = _strikes()
    got = strike_wander(t, foot, 0.01 * (foot > 0) + 0.003 * rng.standard_normal(t.size))
    assert got["p"] > 0.01 and got["slow_s"] < 0.002


def test_pose_misfit_by_hand():
    """Two trials whose repeating residuals are +-A sin(2 pi phase): each differs from their mean by
    A sin, RMS A / sqrt 2 per coordinate; a copy with 1 mm noise differs by far less."""
    from gaitfit.fit.internal import cycle_residual, pose_misfit
    t = np.arange(0.0, 10.0, 0.04)
    strikes = np.arange(0.1, 10.0, 0.75)
    phase = np.interp(t, strikes, np.arange(strikes.size))
    r = 0.02 * np.sin(2 * np.pi * phase)[:, None, None] * np.ones((1, 3, 2))
    valid = np.ones((t.size, 3))
    plus, minus = cycle_residual(t, r, valid, strikes), cycle_residual(t, -r, valid, strikes)
    assert pose_misfit([plus, minus]) == pytest.approx([0.02 / np.sqrt(2)] * 2, rel=0.01)
    noisy = cycle_residual(t, r + 0.001 * np.random.default_rng(6).standard_normal(r.shape), valid, strikes)
    assert max(pose_misfit([plus, noisy])) < 0.0005
    assert pose_misfit([plus]) == [0.0]
    # a trial with fewer than two strikes has no cycle residual: it is left out, the others still compared
    blank = cycle_residual(t, r, valid, strikes[:1])
    assert pose_misfit([plus, blank, minus]) == pytest.approx([0.02 / np.sqrt(2), 0.0, 0.02 / np.sqrt(2)], rel=0.01)


def _checks(slow_s=0.0, p=0.5, pose_m=0.0):
    w = {"n": 27, "scatter_s": 0.003, "slow_s": slow_s, "p": p}
    return {"strike_wander": [w, {**w, "slow_s": 0.0, "p": 0.5}], "pose_misfit_m": [pose_m, 0.0],
            "marker_rmse_m": [0.09, 0.02]}


def test_lack_of_fit_turns_a_converged_fit_into_a_failed_status_with_the_setting_to_use():
    from gaitfit.fit import FitSettings
    from gaitfit.fit.internal import lack_of_fit
    names, s = ["T252", "T352"], FitSettings()
    status, msg = lack_of_fit(FitStatus.OK, "converged", names, _checks(slow_s=0.01, p=5e-5), s)
    assert status is FitStatus.LACK_OF_FIT and "T252: 10.0 ms" in msg and "T352" not in msg
    assert "drift_per_s and trial_cadence_sd > 0" in msg and "configs/fit.toml" in msg and "marker RMSE 90 mm" in msg
    with_drift = FitSettings(drift_per_s=1.0)
    msg = lack_of_fit(FitStatus.OK, "converged", names, _checks(slow_s=0.01, p=5e-5), with_drift)[1]
    assert "(trial_cadence_sd > 0" in msg and "drift_per_s" not in msg
    msg = lack_of_fit(FitStatus.OK, "converged", names, _checks(slow_s=0.01, p=5e-5),
                      FitSettings(drift_per_s=1.0, trial_cadence_sd=0.05))[1]
    assert "raise drift_per_s (now 1 terms per second)" in msg
    status, msg = lack_of_fit(FitStatus.OK, "converged", names, _checks(pose_m=0.05), s)
    assert status is FitStatus.LACK_OF_FIT and "T252: 50 mm against a misfit of 64 mm per coordinate" in msg
    assert "speed_dependent_profile" in msg
    # a pose misfit above marker_sd_m that is not most of the misfit (noisy markers): still ok
    assert lack_of_fit(FitStatus.OK, "converged", names, {**_checks(pose_m=0.05), "marker_rmse_m": [0.15, 0.15]},
                       s)[0] is FitStatus.OK
    # significant but smaller than an event's stated SD, or large but chance: still ok
    assert lack_of_fit(FitStatus.OK, "converged", names, _checks(slow_s=0.003, p=5e-5), s)[0] is FitStatus.OK
    assert lack_of_fit(FitStatus.OK, "converged", names, _checks(slow_s=0.01, p=0.01), s)[0] is FitStatus.OK
    # a fit that already failed keeps its own status and advice
    assert lack_of_fit(FitStatus.MAX_STEPS, "max", names, _checks(slow_s=0.01, p=5e-5), s) == (FitStatus.MAX_STEPS, "max")
