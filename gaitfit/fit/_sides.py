"""Each leg its own: choosing the symmetric or the asymmetric model, and the per-side features
with 95 % intervals.

The asymmetric model (FitSettings.sides = "asymmetric") gives each leg its own joint series,
speed slope and thigh, shank and foot lengths: right = shared + Δ/2, left = shared - Δ/2
(gaitfit.fit._params). The symmetric model is Δ = 0, so the two are nested. With sides =
"auto" both are fitted and the one with the lower AIC (gaitfit.fit._select.information_criteria,
the data terms' Gaussian likelihood with one variance per residual group) is kept, as eq 1's
form is chosen. Beside it the likelihood-ratio statistic 2 (log L_asym - log L_sym) on
k_asym - k_sym degrees of freedom and its chi-square p are reported; AIC asks for a gain of
more than one unit of log-likelihood per added coefficient, a test at a level that shrinks with
the number of coefficients (p = 0.16 for one, ~1e-3 for 40).

The features (gaitfit.model.pose_features.SIDE_FEATURES) at every trial's own speed, each side
and their right-minus-left difference, with delta-method 95 % intervals from the fit's
covariance of its free parameters (the max over a phase grid differentiates as its argmax's value).
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from gaitfit.model.laws import gait_timing
from gaitfit.model.pose_features import SIDE_FEATURES, SIDE_NAMES, side_features, strike_pattern
from gaitfit.fit._params import laws_of, profile_of
from gaitfit.fit._residuals import body_of_params, params_of, speed_slope_of
from gaitfit.fit._uncertainty import Z95

SIDE_MODELS = ("symmetric", "asymmetric")


def fit_choosing_sides(trials, settings, fit_one, information_criteria):
    """(FitResult of the model AIC keeps, with side_choice: the comparison); fit_one(trials, settings)
    fits one model, information_criteria(result) gives its loglik, aic, k (gaitfit.fit._select's)."""
    from scipy.stats import chi2
    results = {m: fit_one(trials, dataclasses.replace(settings, sides=m)) for m in SIDE_MODELS}
    table = {m: {"status": str(r.status), **information_criteria(r)} for m, r in results.items()}
    ok = [m for m in SIDE_MODELS if results[m].ok] or list(SIDE_MODELS)
    chosen = min(ok, key=lambda m: table[m]["aic"])
    dof = table["asymmetric"]["k"] - table["symmetric"]["k"]
    lr = 2.0 * (table["asymmetric"]["loglik"] - table["symmetric"]["loglik"])
    choice = {"criterion": "aic", "chosen": chosen, "models": table,
              "delta_aic_asymmetric": table["asymmetric"]["aic"] - table["symmetric"]["aic"],
              "likelihood_ratio": {"statistic": lr, "dof": dof, "p": float(chi2.sf(max(lr, 0.0), max(dof, 1)))}}
    return dataclasses.replace(results[chosen], side_choice=choice)


def _trial_speeds(result) -> np.ndarray:
    return np.asarray([t["measured"]["speed_mps"] for t in result.trials], dtype=float)


def _features_of(theta, pb, speeds):
    """[speed, side, feature] degrees at parameters theta (traceable)."""
    p = params_of(theta, pb)
    laws, body, prof, slope = laws_of(p), body_of_params(p), profile_of(p), speed_slope_of(p, pb)
    duty = gait_timing(laws, speeds, body, validate=False).duty_factor
    return jnp.stack([side_features(prof, slope, duty[i], speeds[i]) for i in range(len(speeds))])


def _entry(value, sd) -> dict:
    return {"value": float(value), "ci95": [float(value - Z95 * sd), float(value + Z95 * sd)]}


def side_report(result) -> list[dict]:
    """Per trial: its speed, each side's SIDE_FEATURES and right - left, value and 95 % interval,
    and each side's foot strike pattern."""
    speeds = _trial_speeds(result)
    theta = jnp.asarray(result.theta)
    f = lambda th: _features_of(th, result.problem, jnp.asarray(speeds))
    value, jac = np.asarray(f(theta)), np.asarray(jax.jacfwd(f)(theta))   # [s, 2, F], [s, 2, F, n]
    cov = np.asarray(result.cov)
    sd = lambda J: np.sqrt(np.maximum(np.einsum("...i,ij,...j->...", J, cov, J), 0.0))
    side_sd, diff_sd = sd(jac), sd(jac[:, 0] - jac[:, 1])
    out = []
    for i, t in enumerate(result.trials):
        sides = {s: {k: _entry(value[i, j, n], side_sd[i, j, n]) for n, k in enumerate(SIDE_FEATURES)}
                 for j, s in enumerate(SIDE_NAMES)}
        diff = {k: _entry(value[i, 0, n] - value[i, 1, n], diff_sd[i, n]) for n, k in enumerate(SIDE_FEATURES)}
        pattern = {s: strike_pattern(value[i, j, -1]) for j, s in enumerate(SIDE_NAMES)}
        out.append({"name": t["name"], "speed_mps": float(speeds[i]), **sides, "right_minus_left": diff,
                    "foot_strike_pattern": pattern})
    return out
