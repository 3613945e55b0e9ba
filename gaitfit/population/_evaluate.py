"""How good are population defaults? Leave-one-runner-out, and one-trial runners at unseen speeds.

Errors are relative errors of the mean cycle (stride) time of a trial, |predicted / measured - 1|;
a runner's error is the mean over its trials; tables give the median (and 90th percentile) over runners.
"""
from __future__ import annotations

import numpy as np

from gaitfit.model.laws import PAPER_COEFFICIENTS, BodySize, GaitLaws, gait_timing
from gaitfit.population._design import leg_of
from gaitfit.population._model import RunnerData, fit_population, shrunken_theta

LOO_ITERATIONS = 60      # EM steps of each leave-one-out model, warm-started from the whole cohort's


def _without(runners, i, full):
    return fit_population(runners[:i] + runners[i + 1:], full.normalization, forms=full.forms, start=full,
                          iterations=LOO_ITERATIONS)


def predict_timing(theta, normalization: str, speed_mps, leg_length_m: float, height_m: float, forms=None) -> dict:
    """Cycle, support and flight time of the laws theta (of `forms`, default the paper's) at speed_mps."""
    from gaitfit.population._theta import theta_to_laws
    laws = theta_to_laws(np.asarray(theta, float), normalization, forms)
    t = gait_timing(laws, np.asarray(speed_mps, float), BodySize(leg_length_m, height_m), validate=False)
    return {k: np.asarray(getattr(t, k)) for k in ("cycle_time_s", "support_time_s", "flight_time_s")}


def paper_laws_cycle(r: RunnerData, leg_m: float, normalization: str = "leg") -> np.ndarray:
    """The shipped default: the paper's coefficients (in gaitfit's default normalisation)."""
    laws = GaitLaws.from_coefficients(PAPER_COEFFICIENTS, normalization=normalization)
    return np.asarray(gait_timing(laws, r.speed_mps, BodySize(leg_m, r.height_m), validate=False).cycle_time_s)


def rel_error(pred, meas) -> float:
    return float(np.mean(np.abs(np.asarray(pred) / np.asarray(meas) - 1.0)))


def summary(errors) -> dict:
    e = np.asarray(errors, float)
    return {"median": float(np.median(e)), "p90": float(np.percentile(e, 90)), "mean": float(np.mean(e)), "n": int(e.size)}


def leave_one_out(runners: list[RunnerData], normalization: str = "leg", forms=None) -> dict:
    """Body size (and sex) alone: each runner predicted by the model of all the others (in `forms`,
    default the paper's), and by the paper's laws."""
    rows, full = [], fit_population(runners, normalization, forms=forms)
    for i, r in enumerate(runners):
        model = _without(runners, i, full)
        leg = model.leg_ratio * r.height_m          # body size alone: height (leg length from the cohort's ratio)
        pred = predict_timing(model.theta(r.height_m, r.sex), normalization, r.speed_mps, leg, r.height_m, model.forms)
        rows.append({"runner": r.name, "defaults": rel_error(pred["cycle_time_s"], r.cycle_s),
                     "paper": rel_error(paper_laws_cycle(r, leg), r.cycle_s)})
    d, p = summary([x["defaults"] for x in rows]), summary([x["paper"] for x in rows])
    return {"runners": rows, "defaults": d, "paper": p, "paper_over_defaults": p["median"] / max(d["median"], 1e-12)}


def one_trial(runners: list[RunnerData], own_theta: dict, normalization: str = "leg", forms=None) -> dict:
    """Runners with 2+ trials keep only their first: shrunken laws (model of the others + that trial)
    against the runner's own one-trial fit (`own_theta[name]`, the same forms), both at the runner's other speeds."""
    rows, full = [], fit_population(runners, normalization, forms=forms)
    for i, r in enumerate(runners):
        if r.speed_mps.size < 2 or r.name not in own_theta:
            continue
        model = _without(runners, i, full)
        seen, unseen = r.only_trials([0]), r.only_trials(range(1, r.speed_mps.size))
        leg = leg_of(r, model.leg_ratio)
        pred = lambda th: predict_timing(th, normalization, unseen.speed_mps, leg, r.height_m, model.forms)["cycle_time_s"]
        rows.append({"runner": r.name, "shrunken": rel_error(pred(shrunken_theta(model, seen)), unseen.cycle_s),
                     "own_fit": rel_error(pred(own_theta[r.name]), unseen.cycle_s),
                     "body_only": rel_error(pred(model.theta(r.height_m, r.sex)), unseen.cycle_s)})
    out = {k: summary([x[k] for x in rows]) for k in ("shrunken", "own_fit", "body_only")}
    out["runners"] = rows
    out["shrunken_better_share"] = float(np.mean([x["shrunken"] < x["own_fit"] for x in rows])) if rows else float("nan")
    return out
