"""FitStatus: how a fit ended, with what to do about it (the result never hides a failure)."""
from __future__ import annotations

import enum

import numpy as np
import optimistix as optx


class FitStatus(enum.StrEnum):
    """The outcome of a fit. A str enum: it prints and serialises as its value."""

    OK = "ok"
    MAX_STEPS = "max_steps"
    FAILED = "failed"


MAX_STEPS_ADVICE = ("the last pass stopped at max_steps before converging: raise max_steps or check the start "
                    "(events, speeds); intervals are unreliable")
# optimistix's least_squares reports its own step limit as nonlinear_max_steps_reached; the
# plain max_steps_reached is the inner (linear) solvers' code. Both mean "raise max_steps".
STEP_LIMITS = (optx.RESULTS.nonlinear_max_steps_reached, optx.RESULTS.max_steps_reached)
NON_FINITE_ADVICE = "the solver produced non-finite parameters: check the inputs (units, marker names, events)"


def status_of(passes, theta) -> tuple[FitStatus, str]:
    """(status, message) from the solver's result code of the last pass and the parameters."""
    last = passes[-1].result
    if not np.all(np.isfinite(np.asarray(theta))):
        return FitStatus.FAILED, NON_FINITE_ADVICE
    if last == optx.RESULTS.successful:
        steps = sum(p.steps for p in passes)
        return FitStatus.OK, f"converged in {steps} Levenberg-Marquardt steps over {len(passes)} passes"
    if last in STEP_LIMITS:
        return FitStatus.MAX_STEPS, MAX_STEPS_ADVICE
    return FitStatus.FAILED, f"the solver stopped: {optx.RESULTS[last]!s}"
