"""fit(trials, settings) -> FitResult: build the problem, run the solver's passes, analyse the result."""
from __future__ import annotations

import time

import jax
import numpy as np

from gaitfit.errors import InputError
from gaitfit.fit._data import trial_data
from gaitfit.fit._problem import build_problem
from gaitfit.fit._result import FitResult, make_result
from gaitfit.fit._settings import FitSettings
from gaitfit.fit._solve import run_passes
from gaitfit.fit._status import status_of


def fit(trials, settings: FitSettings = FitSettings()) -> FitResult:
    """Fit one runner to one or more trials (gaitfit.fit.Trial); returns a FitResult. One model:
    sides = "auto" (two fits, the one AIC keeps) is gaitfit.fit.fit_choosing_forms's."""
    if settings.sides == "auto":
        raise InputError("fit settings: sides = 'auto' fits the symmetric and the asymmetric model; "
                         "use gaitfit.fit.fit_choosing_forms (what gaitfit fit does)")
    data = [trial_data(t, fit_rate_hz=settings.fit_rate_hz, pulse_speed_window_s=settings.pulse_speed_window_s)
            for t in trials]
    pb, start, free, names = build_problem(data, settings, [t.pulses is not None for t in trials])
    theta0 = jax.device_put(np.asarray(pb.base)[np.asarray(pb.free_idx)])   # NumPy: no program to trace
    t0 = time.perf_counter()
    pb, theta, passes, bread = run_passes(pb, theta0, settings)
    status, message = status_of(passes, theta)
    return make_result(pb, theta, names, settings, status, message, passes, time.perf_counter() - t0, bread)
