"""The normalisation choice of eq 1, compared on the same data.

For ONE runner the four normalisations are the same model: with fixed body sizes,
L_c = l a (v tau / l)^b is a power law in v whatever the units l, tau, so any fit in one
normalisation maps exactly onto the others (a' = a (l/l') (tau l' / (l tau'))^b,
c0' = c0 tau / tau', d0' likewise; b, c1, d1 unchanged). Residuals, AIC and BIC are
therefore equal, and this module shows it (largest timing difference after the exact
mapping). What differs is how far the paper's coefficients, read in each normalisation,
are from this runner's strides: that error is reported per normalisation.
"""
from __future__ import annotations

import numpy as np

from gaitfit.model.laws import NORMALIZATIONS, GaitLaws, gait_timing, normalization_units

TIMING_KEYS = ("stride_length_m", "cycle_time_s", "support_time_s", "flight_time_s")


def convert_laws(laws: GaitLaws, normalization: str, body) -> GaitLaws:
    """The same laws (same predictions at every speed) in another normalisation."""
    l1, t1 = (float(x) for x in normalization_units(laws.normalization, body))
    l2, t2 = (float(x) for x in normalization_units(normalization, body))
    return GaitLaws(laws.stride.rescaled(l1 / l2, t1 * l2 / (l1 * t2)), laws.support.rescaled(t1 / t2, l1 / l2),
                    laws.flight.rescaled(t1 / t2, l1 / l2), normalization=normalization)


def information_criteria(rss: float, n: int, p: int) -> dict:
    """Gaussian AIC and BIC from the whitened residual sum of squares."""
    return {"aic": float(n * np.log(rss / n) + 2 * p), "bic": float(n * np.log(rss / n) + p * np.log(n))}


def compare_normalizations(result) -> dict:
    """Per normalisation: the converted coefficients, the largest timing change (should be ~0),
    the fit's AIC/BIC (equal), and the paper's coefficients' errors on the measured strides."""
    from gaitfit.fit._residuals import residuals
    body = result.body
    r = np.asarray(residuals(result.theta, result.problem))
    n, p = int(np.count_nonzero(r)), int(result.theta.size)
    ic = information_criteria(float(r @ r), n, p)
    speeds = [t["measured"]["speed_mps"] for t in result.trials]
    ref = gait_timing(result.laws, np.asarray(speeds), body, validate=False)
    out = {}
    for norm in NORMALIZATIONS:
        try:
            conv = convert_laws(result.laws, norm, body)
        except NotImplementedError as exc:
            out[norm] = {"error": str(exc)}
            continue
        t = gait_timing(conv, np.asarray(speeds), body, validate=False)
        change = max(float(np.max(np.abs(np.asarray(getattr(t, k)) - np.asarray(getattr(ref, k))))) for k in TIMING_KEYS)
        paper = gait_timing(GaitLaws(normalization=norm), np.asarray(speeds), body, validate=False)
        errs = {k: [float(np.asarray(getattr(paper, k))[i] - tr["measured"][k]) for i, tr in enumerate(result.trials)]
                for k in TIMING_KEYS}
        out[norm] = {"coefficients": {k: float(v) for k, v in conv.coefficients().items()},
                     "max_timing_change": change, **ic, "paper_error_at_trials": errs}
    return {"by_normalization": out, "n_residuals": n, "n_parameters": p,
            "note": "one runner: the normalisations are reparameterisations of one model; residuals and "
                    "information criteria are equal, the paper's coefficients are not"}
