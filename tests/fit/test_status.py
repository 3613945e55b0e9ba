"""How a fit's end is named: the solver's own step-limit code must read as max_steps, not failed."""
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from gaitfit.fit._solve import Pass
from gaitfit.fit._status import FitStatus, status_of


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
