"""The solver of a fit: Levenberg-Marquardt (optimistix) under jit, with IRLS passes.

Each pass solves the whitened least squares; between passes every fit term re-estimates
its SD from its residuals (its own rule: per model point for markers, scatter about the
mean for events) and applies a robust weight (Cauchy or Huber, through square-root
reweighting). Shapes stay fixed across passes, so one compiled solver serves them all.
At the start of every pass the terms take their per-pass constants from the current laws
(at_pass_start: the stance term's eq 1 stride length, the speed slope's gear), constant within the pass.

Conditioning (FitSettings.conditioning = "fisher", the default). The residuals are
whitened, so J^T J at the start of a pass is the Gauss-Newton (Fisher) information of the
parameters. Each pass solves in the coordinates z with theta = theta_start + C z,
C = (R D)^-1, where D^-1 is the inverse column norm (Jacobi scaling) and R the Cholesky
factor of D^-1 J^T J D^-1: in z the information is the identity, one unit of z is one
standard error of the start's local fit, and no direction is favoured. Why: in the
parameters themselves the information spans many orders of magnitude and is strongly
correlated (a law's slope and intercept in T_c over a narrow range of cycle times, the
phase-drift terms and the cadence), and LM's damping lambda*I then almost freezes the
weakly determined combinations: the plain solver crept along them for 60-100 steps per
pass with the cost unchanged to 1e-6 of its value. The damping in z acts on all directions
alike. The stated stopping rule follows: the last pass ends when its last accepted step moved
every z entry by less than `step_tol_se` (standard errors) and every whitened residual by
less than that many SDs; the answers are then known far better than their intervals. The
passes before it stop at EARLY_PASS_TOL_FACTOR times that: they only supply the residuals
that set the next pass's SDs and robust weights, which a step of 0.1 SE does not change.
A pass re-whitens every REWHITEN_STEPS steps (one more Jacobian): the first pass starts far
from the optimum, where the start's information is a poor metric (on the shared runner's
30 s trials its steps fell from 54 to 28).
"none" keeps the earlier solver (LM in the raw parameters, Cauchy rtol/atol), the baseline.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import equinox as eqx
import jax
import jax.numpy as jnp
import lineax as lx
import numpy as np
import optimistix as optx

from gaitfit import _jax  # noqa: F401
from gaitfit._aot import cached_jit
from gaitfit.fit._params import laws_of
from gaitfit.fit._residuals import body_of_params, data_residuals, gearing_of, params_of, residuals
from gaitfit.fit._terms import pass_terms, reweight_terms
from gaitfit.fit._settings import FitSettings

CONDITIONINGS = ("fisher", "none")
EARLY_PASS_TOL_FACTOR = 10.0
REWHITEN_STEPS = 10
RIDGE = 1e-10      # added to the unit diagonal of the scaled information (a safeguard for rank deficiency)


def _lm(rtol: float, atol: float):
    # normal equations + Cholesky: (J^T J + lambda I) is small and positive definite; the default
    # QR of the tall augmented Jacobian costs seconds per step on a CPU
    return optx.LevenbergMarquardt(rtol=rtol, atol=atol, linear_solver=lx.Normal(lx.Cholesky()))


@cached_jit
def solve_lm(theta0, pb, *, max_steps: int, rtol: float, atol: float):
    """One Levenberg-Marquardt solve in the raw parameters; returns (theta, result code, steps)."""
    sol = optx.least_squares(residuals, _lm(rtol, atol), theta0, args=pb, max_steps=max_steps, throw=False)
    return sol.value, sol.result, sol.stats["num_steps"]


def _residuals_z(z, args):
    pb, theta_ref, coords = args
    return residuals(theta_ref + coords @ z, pb)


@cached_jit
def solve_lm_whitened(theta_ref, coords, pb, step_tol_se, *, max_steps: int):
    """One LM solve in z (theta = theta_ref + coords @ z, from z = 0); returns (theta, result, steps).
    step_tol_se is an array, so passes with different tolerances share one compiled solver."""
    z0 = jnp.zeros(coords.shape[1], dtype=theta_ref.dtype)
    sol = optx.least_squares(_residuals_z, _lm(0.0, step_tol_se), z0, args=(pb, theta_ref, coords),
                             max_steps=max_steps, throw=False)
    return theta_ref + coords @ sol.value, sol.result, sol.stats["num_steps"]


def whitening(J: np.ndarray) -> np.ndarray:
    """C = (R D)^-1 with D the column norms of J and R^T R = D^-1 J^T J D^-1 (+ RIDGE I): in
    z = C^-1 (theta - theta_ref) the Gauss-Newton information of the whitened residuals is I."""
    J = np.asarray(J, dtype=float)
    d = np.sqrt(np.einsum("ij,ij->j", J, J))
    d = np.where(d > 0, d, 1.0)
    Jn = J / d
    H = Jn.T @ Jn + RIDGE * np.eye(J.shape[1])
    R = np.linalg.cholesky(H).T
    return np.linalg.solve(R, np.eye(J.shape[1])) / d[:, None]


def solve_pass(theta, pb, settings: FitSettings, *, last: bool = True):
    """One pass with the settings' conditioning; returns (theta, result code, steps)."""
    if settings.conditioning == "none":
        return solve_lm(theta, pb, max_steps=settings.max_steps, rtol=settings.rtol, atol=settings.atol)
    from gaitfit.fit._uncertainty import jacobian_and_residuals   # the same compiled Jacobian as the intervals
    tol = jax.device_put(np.float64(settings.step_tol_se * (1.0 if last else EARLY_PASS_TOL_FACTOR)))
    steps = 0
    while True:
        J, _ = jacobian_and_residuals(theta, pb)
        coords = jax.device_put(whitening(np.asarray(J)))
        theta, result, n = solve_lm_whitened(theta, coords, pb, tol, max_steps=REWHITEN_STEPS)
        steps += int(n)
        if not bool(result == optx.RESULTS.nonlinear_max_steps_reached) or steps >= settings.max_steps:
            return theta, result, steps


@cached_jit
def raw_residuals(theta, pb):
    return data_residuals(params_of(theta, pb), pb)


def reweight(pb, raw, settings: FitSettings):
    """New terms from the residuals of the last pass (each term's SD rule and robust weights),
    and the bread factors of the uncertainty's sandwich (per trial and term)."""
    return reweight_terms(pb.trials, pb.terms, raw, settings)


def at_pass_start(pb, theta):
    """The problem with its per-pass constants taken from theta's laws (the stance term's eq 1
    stride length: gaitfit.fit._terms.StanceTerm; the speed slope's gear:
    gaitfit.fit._residuals.speed_slope_of), fixed for the pass that starts at theta."""
    p = params_of(theta, pb)
    pb = eqx.tree_at(lambda q: q.terms, pb, pass_terms(pb.trials, pb.terms, laws_of(p), body_of_params(p)))
    if pb.slope_gearing != "stride_length":
        return pb
    return eqx.tree_at(lambda q: q.gearing, pb, gearing_of(p), is_leaf=lambda x: x is None)


@dataclass(frozen=True)
class Pass:
    """One IRLS pass: the solver's result code, whether it converged, its steps and seconds."""

    result: optx.RESULTS
    steps: int
    seconds: float

    @property
    def converged(self) -> bool:
        return bool(self.result == optx.RESULTS.successful)

    def summary(self) -> dict:
        return {"converged": self.converged, "steps": self.steps, "seconds": self.seconds}


def run_passes(pb, theta, settings: FitSettings):
    """All IRLS passes, each warm-started from the last; returns (problem with final scales, theta,
    [Pass], bread factors or None)."""
    passes, bread = [], None
    for k in range(settings.outer_iterations):
        t0 = time.perf_counter()
        pb = at_pass_start(pb, theta)
        theta, result, steps = solve_pass(theta, pb, settings, last=k + 1 == settings.outer_iterations)
        theta = jax.block_until_ready(theta)
        passes.append(Pass(result, int(steps), time.perf_counter() - t0))
        if k + 1 < settings.outer_iterations:
            raw = raw_residuals(theta, pb)
            terms, bread = reweight(pb, raw, settings)
            pb = eqx.tree_at(lambda q: q.terms, pb, terms)
    return pb, theta, passes, bread


__all__ = ["solve_lm", "solve_lm_whitened", "solve_pass", "whitening", "raw_residuals", "reweight", "run_passes", "at_pass_start",
           "Pass", "CONDITIONINGS"]
