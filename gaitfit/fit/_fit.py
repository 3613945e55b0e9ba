"""fit(trials, settings) -> FitResult: build the problem, run the solver's passes, analyse the result."""
from __future__ import annotations

import time

import jax
import numpy as np

from gaitfit.fit._data import trial_data
from gaitfit.fit._problem import build_problem
from gaitfit.fit._result import FitResult, make_result
from gaitfit.fit._settings import FitSettings
from gaitfit.fit._solve import run_passes
from gaitfit.fit._status import status_of


def fit(trials, settings: FitSettings = FitSettings()) -> FitResult:
    """Fit one runner to one or more trials (gaitfit.fit.Trial); returns a FitResult. sides =
    "auto": the symmetric and the asymmetric model both, the one AIC keeps (gaitfit.fit._sides)."""
    if settings.sides == "auto":
        import dataclasses
        from gaitfit.fit._sides import fit_choosing_sides
        result, choice = fit_choosing_sides(trials, settings, fit)
        return dataclasses.replace(result, side_choice=choice)
    data = [trial_data(t, fit_rate_hz=settings.fit_rate_hz, pulse_speed_window_s=settings.pulse_speed_window_s)
            for t in trials]
    pb, start, free, names = build_problem(data, settings, [t.pulses is not None for t in trials])
    theta0 = jax.device_put(np.asarray(pb.base)[np.asarray(pb.free_idx)])   # NumPy: no program to trace
    t0 = time.perf_counter()
    pb, theta, passes, bread = run_passes(pb, theta0, settings)
    status, message = status_of(passes, theta)
    return make_result(pb, theta, names, settings, status, message, passes, time.perf_counter() - t0, bread)
