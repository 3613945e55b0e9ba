"""The residual model against the simulator (an independent path: DH chain, fine time grid)."""
from __future__ import annotations

import numpy as np

from gaitfit.fit import FitSettings, Trial, trial_data
from gaitfit.fit.internal import FitParams, law_vector, lengths_from_skeleton
from gaitfit.fit.internal import build_problem
from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run


def _true_params(runner, start, phi0):
    p = start
    root = np.asarray(runner.profile.root_coef_m).copy()
    off_x = root[0, 0]
    root[0, 0] = 0.0
    return FitParams(laws=runner.laws.unconstrain(), lengths_m=lengths_from_skeleton(runner.skeleton),
                     angle_coef_rad=np.asarray(runner.profile.angle_coef_rad), root_coef_m=root,
                     angle_slope_rad=p.angle_slope_rad, root_slope_m=p.root_slope_m, phi0=np.asarray([phi0]),
                     offset_m=np.asarray([[off_x, 0.0]]), clock_s=p.clock_s, drift=p.drift, cadence_eps=p.cadence_eps,
                     position_drift_m=p.position_drift_m, angle_delta_rad=p.angle_delta_rad,
                     delta_slope_rad=p.delta_slope_rad, length_delta_m=p.length_delta_m)


def test_true_parameters_reproduce_noiseless_markers_and_events():
    from gaitfit.fit.internal import data_residuals
    import equinox as eqx
    runner = sample_runner(2)
    sim = simulate_run(runner, SpeedSchedule.constant(3.2), duration_s=2.0, seed=1)
    trial = Trial(sim.markers.sagittal(), sim.events, belt_speed_mps=3.2)
    d = trial_data(trial, fit_rate_hz=50.0, pulse_speed_window_s=0.2)
    pb, start, _, _ = build_problem([d], FitSettings(), [False])
    truth = _true_params(runner, start, 0.0)
    pb = eqx.tree_at(lambda q: q.body, pb, runner.body)
    r = data_residuals(truth, pb)[0]
    m, st, su, fl, cy = (r[k] for k in ("markers", "strike", "support", "flight", "cycle"))
    assert np.max(np.abs(np.asarray(m))) < 1e-4       # simulator integrates phase on a 0.2 ms grid
    valid = np.asarray(d.strike_valid) > 0
    assert np.max(np.abs(np.asarray(st)[valid])) < 1e-3
    assert np.sum(np.asarray(d.support_valid)) >= 4     # every contact inside the tracks is a support duration
    assert np.max(np.abs(np.asarray(su)[np.asarray(d.support_valid) > 0])) < 1e-3
    assert np.max(np.abs(np.asarray(fl)[np.asarray(d.flight_valid) > 0])) < 1e-3
    assert np.max(np.abs(np.asarray(cy)[np.asarray(d.cycle_valid) > 0])) < 1e-3


def test_start_values_are_close_to_the_truth():
    runner = sample_runner(4)
    sims = [simulate_run(runner, SpeedSchedule.constant(v), duration_s=3.0, seed=2) for v in (2.5, 4.5)]
    data = [trial_data(Trial(s.markers.sagittal(), s.events, belt_speed_mps=v), fit_rate_hz=50.0,
                       pulse_speed_window_s=0.2) for s, v in zip(sims, (2.5, 4.5))]
    _, start, _, _ = build_problem(data, FitSettings(), [False, False])
    truth = np.asarray([float(v) for v in runner.laws.coefficients().values()])
    assert np.allclose(law_vector(start)[:2], truth[:2], rtol=0.03)      # a, b by regression
    assert np.allclose(np.asarray(start.lengths_m)[3:5], lengths_from_skeleton(runner.skeleton)[3:5], atol=1e-3)


def test_support_durations_pair_each_strike_with_its_own_toe_off():
    from gaitfit.fit import supports
    ev = {"R": {"strike_s": np.array([0.0, 0.8, np.nan]), "toe_off_s": np.array([0.25, 1.06, 1.9])},
          "L": {"strike_s": np.array([0.4]), "toe_off_s": np.array([0.63])}}
    mids, durs = supports(ev)
    np.testing.assert_allclose(durs, [0.25, 0.23, 0.26])
    np.testing.assert_allclose(mids, [0.125, 0.515, 0.93])


def test_covariance_is_s2_inverse_for_least_squares_and_the_m_sandwich_with_weights():
    from gaitfit.fit.internal import covariance
    rng = np.random.default_rng(3)
    X = np.column_stack([np.ones(400), rng.standard_normal(400)])
    r = rng.standard_normal(400) * 0.7
    prior = np.diag([0.1, 0.2])                               # two pseudo-observation rows
    J = np.vstack([X, prior])
    rr = np.concatenate([r, [0.3, -0.1]])
    cov, s2, dof = covariance(J, rr, 400)
    assert dof == 398 and np.isclose(s2, r @ r / 398)
    # the sandwich with unit bread: A^-1 (X' diag(r^2) X n/dof + P) A^-1, written out by hand
    A = X.T @ X + prior.T @ prior
    B = (X * r[:, None] ** 2).T @ X * 400 / 398 + prior.T @ prior
    np.testing.assert_allclose(cov, np.linalg.inv(A) @ B @ np.linalg.inv(A), rtol=1e-10)
    # with equal residual sizes it is s^2 (X'X)^-1 when the priors vanish
    flat = np.sign(r) * 0.7
    cov0, s20, _ = covariance(np.vstack([X, 0 * prior]), np.concatenate([flat, [0, 0]]), 400)
    np.testing.assert_allclose(cov0, s20 * np.linalg.inv(X.T @ X), rtol=1e-10)
    # bread factors enter A only
    a = np.where(np.arange(400) % 4 == 0, 0.0, 1.0)
    cov_a, _, _ = covariance(J, rr, 400, a)
    Aa = (X * a[:, None]).T @ X + prior.T @ prior
    np.testing.assert_allclose(cov_a, np.linalg.inv(Aa) @ B @ np.linalg.inv(Aa), rtol=1e-10)


def test_cauchy_bread_factor_is_psi_prime_over_weight():
    from gaitfit.fit.internal import bread_factor, robust_weight
    z, c, h = np.array([0.0, 0.5, 1.7, 2.9]), 3.0, 1e-6
    psi = lambda x: x * robust_weight(x, "cauchy", c)
    dpsi = (psi(z + h) - psi(z - h)) / (2 * h)
    np.testing.assert_allclose(bread_factor(z, "cauchy", c), dpsi / robust_weight(z, "cauchy", c), rtol=1e-6)
    assert bread_factor(np.array([4.0]), "cauchy", c)[0] == 0.0          # negative psi' clamped
    np.testing.assert_array_equal(bread_factor(np.array([1.0, 3.5]), "huber", 3.0), [1.0, 0.0])
