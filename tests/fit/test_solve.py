"""The conditioned solver: the whitening is exact, and it reaches the old solver's answer in fewer steps."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from .conftest import noisy_trial


def test_whitening_turns_the_information_into_the_identity():
    from gaitfit.fit.internal import whitening
    rng = np.random.default_rng(0)
    # columns on very different scales and two nearly collinear ones (a slope and an intercept
    # over a narrow range of the regressor): the case where LM's lambda*I damping crept
    x = 0.7 + 0.03 * rng.standard_normal(400)
    J = np.column_stack([1e4 * x, 1e4 * np.ones_like(x), 1e-2 * rng.standard_normal(400), rng.standard_normal(400)])
    C = whitening(J)
    np.testing.assert_allclose((J @ C).T @ (J @ C), np.eye(4), atol=1e-8)
    # C is (R D)^-1: upper triangular after the column scaling, so z's first entry moves only the first parameter
    assert np.allclose(np.tril(C, -1), 0.0)


def test_whitening_survives_a_zero_column():
    from gaitfit.fit.internal import whitening
    J = np.column_stack([np.arange(5.0), np.zeros(5)])
    C = whitening(J)
    assert np.all(np.isfinite(C))
    np.testing.assert_allclose(((J @ C).T @ (J @ C))[0, 0], 1.0, atol=1e-8)


@pytest.fixture(scope="module")
def both_solvers():
    from gaitfit.fit import FitSettings, fit
    from gaitfit.sim.simulate import sample_runner
    runner = sample_runner(7)
    trials = [noisy_trial(runner, v, seed=20 + i, duration_s=3.0)[0] for i, v in enumerate((2.5, 4.0))]
    s = FitSettings(outer_iterations=2, drift_per_s=1.0, trial_cadence_sd=0.05)
    return fit(trials, dataclasses.replace(s, conditioning="none")), fit(trials, s)


def test_conditioned_solver_lands_on_the_old_answer(both_solvers):
    old, new = both_solvers
    assert old.ok and new.ok
    se = np.sqrt(np.diag(old.cov))
    assert np.max(np.abs(new.theta - old.theta) / se) < 0.05
    for k, v in old.predict(3.2).items():
        assert new.predict(3.2)[k] == pytest.approx(v, rel=1e-3, abs=1e-5), k


def test_conditioned_solver_takes_no_more_steps(both_solvers):
    # this small simulated problem is well conditioned (5 + 5 steps either way); the real runner's
    # 216 -> 40 steps are in bench/bench_rbds_fit.py
    old, new = both_solvers
    assert sum(p.steps for p in new.passes) <= sum(p.steps for p in old.passes)


def test_unknown_conditioning_is_an_input_error():
    from gaitfit.errors import InputError
    from gaitfit.fit import FitSettings
    with pytest.raises(InputError, match="conditioning"):
        FitSettings(conditioning="qr")
