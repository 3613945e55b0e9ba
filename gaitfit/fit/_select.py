"""Choosing eq 1's form: information criteria of fitted results, and a fit per form picking the best.

The criterion is the Gaussian log-likelihood of the data terms with one variance per
residual group (per trial: each model point's coordinates, each event kind), each at its
maximum-likelihood value RSS_g / n_g:

    log L = -1/2 sum_g n_g (log(2 pi RSS_g / n_g) + 1)
    AIC = -2 log L + 2 k,   BIC = -2 log L + k log n

with k the free parameters plus the variance groups, n the residuals. The raw (unweighted)
residuals enter, so forms are compared on one scale whatever weights their own fits found.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from gaitfit.fit._settings import FitSettings, stride_forms

CRITERIA = ("aic", "bic")
AUTO_FORM = "auto"                       # law_form / timing_form chosen from the data
AUTO_FORM_KEYS = ("law_form", "timing_form")
MIN_GROUP_VARIANCE = 1e-12     # a group fitted exactly does not give an infinite likelihood


def _groups(result):
    """(sum of squares, count) per residual group of the data terms."""
    pb = result.problem
    out = []
    for d, terms, raw in zip(pb.trials, pb.terms, result.raw):
        for t in terms:
            if not t.data_term:               # a constraint (the stance term), not a measurement
                continue
            r = np.asarray(raw[t.name])
            on = (np.asarray(t.valid(d)) > 0) & (np.asarray(type(t).start(d, result.settings).scale) != 0)
            if t.name == "markers":           # one group per model point, both coordinates
                for i in range(on.shape[1]):
                    out.append((float(np.sum(r[on[:, i], i] ** 2)), 2 * int(on[:, i].sum())))
            else:
                out.append((float(np.sum(r[on] ** 2)), int(on.sum())))
    return [(ss, n) for ss, n in out if n > 0]


def information_criteria(result) -> dict:
    """log L, AIC, BIC, n and k of a FitResult (see the module docstring)."""
    groups = _groups(result)
    n = sum(c for _, c in groups)
    loglik = -0.5 * sum(c * (np.log(2 * np.pi * max(ss / c, MIN_GROUP_VARIANCE)) + 1) for ss, c in groups)
    k = int(result.theta.size) + len(groups)
    return {"loglik": float(loglik), "aic": float(-2 * loglik + 2 * k), "bic": float(-2 * loglik + k * np.log(n)),
            "n": n, "k": k}


def fit_one(trials, settings: FitSettings):
    """gaitfit.fit.fit, or with sides = "auto" both side models and the one AIC keeps (gaitfit.fit._sides)."""
    from gaitfit.fit._fit import fit
    if settings.sides != "auto":
        return fit(trials, settings)
    from gaitfit.fit._sides import fit_choosing_sides
    return fit_choosing_sides(trials, settings, fit, information_criteria)


def fit_law_forms(trials, settings: FitSettings, names=None, *, criterion: str = "aic"):
    """Fit every eq-1 form in `names` (default all registered) and pick the lowest criterion
    among the converged fits; returns (best FitResult, {name: criteria and status})."""
    if criterion not in CRITERIA:
        raise ValueError(f"criterion = {criterion!r}; expected one of {CRITERIA}")
    names = list(names or stride_forms())
    results, table = {}, {}
    for name in names:
        res = fit_one(trials, dataclasses.replace(settings, law_form=name))
        results[name] = res
        table[name] = {"status": str(res.status), **information_criteria(res)}
    ok = [k for k in names if results[k].ok] or names
    best = min(ok, key=lambda k: table[k][criterion])
    for k in names:
        table[k]["delta_" + criterion] = table[k][criterion] - table[best][criterion]
    return results[best], {"criterion": criterion, "chosen": best, "forms": table}


def fit_choosing_forms(trials, settings: FitSettings, auto=()):
    """(FitResult, eq 1's form comparison or None, eq 3-4's lack-of-fit test or None) with the
    AUTO_FORM_KEYS in `auto` chosen from the data: eq 3-4's form by the lack-of-fit test of the
    trials' means (gaitfit.fit._lack_of_fit), then eq 1's by fit_law_forms; with settings.sides =
    "auto" each fit is both side models, the one AIC keeps (fit_one). What `gaitfit fit
    --law-form/--timing-form auto` and a manifest's "auto" options do."""
    timing_test = None
    if "timing_form" in auto:
        from gaitfit.fit._lack_of_fit import timing_form_by_lack_of_fit
        form, timing_test = timing_form_by_lack_of_fit(trials)
        settings = dataclasses.replace(settings, timing_form=form)
    if "law_form" not in auto:
        return fit_one(trials, settings), None, timing_test
    result, comparison = fit_law_forms(trials, settings)
    return result, comparison, timing_test
