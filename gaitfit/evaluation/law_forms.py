"""Eq 1's forms compared on the shared runner (gaitfit.model.laws.LAW_FORMS): information criteria of
the joint three-speed fit (gaitfit.fit.information_criteria: AIC, BIC), and hold-out speeds (fit two
speeds, predict the third: 2.5 + 4.5 -> 3.5, and each outer speed from the other two).
bench/compare_law_forms.py prints these (README, "law forms").
"""
from __future__ import annotations

import dataclasses
import time

from gaitfit.evaluation.rbds import SPEEDS
from gaitfit.evaluation.rbds import load_cut as load
from gaitfit.fit import fit
from gaitfit.fit import information_criteria
from gaitfit.fit import trial_data
from gaitfit.fit.internal import measured as _measured

HOLDOUTS = ((("252", "452"), "352"), (("352", "452"), "252"), (("252", "352"), "452"))
KEYS = ("stride_length_m", "cycle_time_s", "support_time_s", "flight_time_s")
__all__ = ["HOLDOUTS", "KEYS", "SPEEDS", "compare_form", "holdout", "load", "measured"]


def measured(trial, s) -> dict:
    """The trial's measured means at the settings' fit rate (gaitfit.fit's own measurement)."""
    return _measured(trial_data(trial, fit_rate_hz=s.fit_rate_hz, pulse_speed_window_s=s.pulse_speed_window_s))


def holdout(trials, fit_on, predict, s) -> dict:
    """Fit the speeds `fit_on`, predict the trial `predict`'s measured means (error in %)."""
    res = fit([trials[k] for k in fit_on], s)
    m = measured(trials[predict], s)
    p = res.predict(m["speed_mps"])
    return {"fit_on": list(fit_on), "predict": predict, "status": str(res.status),
            **{k: {"measured": m[k], "predicted": p[k], "error_pct": 100 * (p[k] - m[k]) / m[k]} for k in KEYS}}


def compare_form(trials, name, s, holdouts=HOLDOUTS, speeds=SPEEDS) -> dict:
    """One law form: the joint fit's information criteria, laws, pooled marker RMSE and stride errors,
    and its hold-outs."""
    s = dataclasses.replace(s, law_form=name)
    t0 = time.perf_counter()
    res = fit([trials[k] for k in speeds], s)
    joint = {"status": str(res.status), **information_criteria(res), "seconds": time.perf_counter() - t0,
             "laws": {k: float(v) for k, v in res.laws.coefficients().items()},
             "marker_rmse_m": float(sum(t["marker_rmse_all_m"] ** 2 * t["n_frames"] for t in res.trials)
                                    / sum(t["n_frames"] for t in res.trials)) ** 0.5,
             "stride_error_pct": {t["name"]: 100 * (t["predicted"]["stride_length_m"] / t["measured"]["stride_length_m"] - 1)
                                  for t in res.trials}}
    return {"joint": joint, "holdout": [holdout(trials, f, p, s) for f, p in holdouts]}
