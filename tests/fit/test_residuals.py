"""The residual model against the simulator (an independent path: DH chain, fine time grid)."""
from __future__ import annotations

import numpy as np

from gaitfit.fit import FitSettings, Trial, trial_data
from gaitfit.fit._params import FitParams, law_vector, lengths_from_skeleton, to_internal_laws
from gaitfit.fit._problem import build_problem
from gaitfit.simulate import SpeedSchedule, sample_runner, simulate_run


def _true_params(runner, start, phi0):
    p = start
    root = np.asarray(runner.profile.root_coef_m).copy()
    off_x = root[0, 0]
    root[0, 0] = 0.0
    return FitParams(to_internal_laws([float(v) for v in runner.laws.coefficients().values()]),
                     lengths_from_skeleton(runner.skeleton), np.asarray(runner.profile.angle_coef_rad), root,
                     p.angle_slope_rad, p.root_slope_m, np.asarray([phi0]), np.asarray([[off_x, 0.0]]),
                     p.clock_s, p.drift, p.cadence_eps, p.position_drift_m)


def test_true_parameters_reproduce_noiseless_markers_and_events():
    from gaitfit.fit._residuals import data_residuals
    import equinox as eqx
    runner = sample_runner(2)
    sim = simulate_run(runner, SpeedSchedule.constant(3.2), duration_s=2.0, seed=1)
    trial = Trial(sim.markers.sagittal(), sim.events, belt_speed_mps=3.2)
    d = trial_data(trial, fit_rate_hz=50.0, pulse_speed_window_s=0.2)
    pb, start, _, _ = build_problem([d], FitSettings(), [False])
    truth = _true_params(runner, start, 0.0)
    pb = eqx.tree_at(lambda q: q.body, pb, runner.body)
    m, st, to, fl, cy = data_residuals(truth, pb)[0]
    assert np.max(np.abs(np.asarray(m))) < 1e-4       # simulator integrates phase on a 0.2 ms grid
    valid = np.asarray(d.strike_valid) > 0
    assert np.max(np.abs(np.asarray(st)[valid])) < 1e-3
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
