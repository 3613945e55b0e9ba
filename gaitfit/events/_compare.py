"""Agreement of two event sets (e.g. marker-based against force-based), contact by contact."""
from __future__ import annotations

import numpy as np

from gaitfit.events._gait import GaitEvents

MATCH_WINDOW_S = 0.06     # contacts further apart than this are not the same contact
AGREEMENT_TOL_S = 0.015
WITHIN_MS = (5, 10, 15)   # shares of contacts reported within these bounds


def _stats(d: np.ndarray, tol_s: float) -> dict:
    """bias (mean), SD, max and 95th percentile of |d|, and the shares within tol and WITHIN_MS."""
    d = d[np.isfinite(d)]
    shares = {f"within_{ms}ms": float(np.mean(np.abs(d) <= ms * 1e-3 + 1e-12)) if d.size else float("nan")
              for ms in WITHIN_MS}
    if d.size == 0:
        return {"n": 0, "mean_ms": float("nan"), "sd_ms": float("nan"), "max_abs_ms": float("nan"),
                "p95_abs_ms": float("nan"), "within_tol": float("nan"), **shares}
    return {"n": int(d.size), "mean_ms": float(1e3 * d.mean()), "sd_ms": float(1e3 * d.std()),
            "max_abs_ms": float(1e3 * np.abs(d).max()), "p95_abs_ms": float(1e3 * np.percentile(np.abs(d), 95)),
            "within_tol": float(np.mean(np.abs(d) <= tol_s + 1e-12)), **shares}


def _matched_diffs(test: GaitEvents, reference: GaitEvents) -> tuple[np.ndarray, np.ndarray]:
    d_on = np.full(reference.n_contacts, np.nan)
    d_off = np.full(reference.n_contacts, np.nan)
    for i in range(reference.n_contacts):
        on_t, off_t = test.of_side(reference.side[i])
        if on_t.size == 0 or not np.isfinite(on_t).any() or not np.isfinite(reference.strike_s[i]):
            continue            # nothing to match (a reference contact without a strike: unmatched)
        j = int(np.nanargmin(np.abs(on_t - reference.strike_s[i])))
        if abs(on_t[j] - reference.strike_s[i]) <= MATCH_WINDOW_S:
            d_on[i] = on_t[j] - reference.strike_s[i]
            d_off[i] = off_t[j] - reference.toe_off_s[i]
    return d_on, d_off


def compare_events(test: GaitEvents, reference: GaitEvents, *, tol_s: float = AGREEMENT_TOL_S) -> dict:
    """Each reference contact matched to the same foot's nearest test strike.

    Returns strike and toe_off {n, mean_ms (bias), sd_ms, max_abs_ms, p95_abs_ms, within_tol,
    within_5ms, within_10ms, within_15ms} (differences test - reference), the number of
    reference contacts, the unmatched ones (counted as disagreeing), `agree` = share of
    reference contacts whose strike and toe-off both lie within tol_s, `agree_10ms`
    likewise within 10 ms, `feet` {R, L: {n_reference, strike, toe_off, agree_10ms}}, and `support_time` {diff_mean_ms, diff_sd_ms, test_mean_s,
    reference_mean_s} over the matched contacts.
    """
    d_on, d_off = _matched_diffs(test, reference)
    both = (np.abs(d_on) <= tol_s + 1e-12) & (np.abs(d_off) <= tol_s + 1e-12)
    both10 = (np.abs(d_on) <= 0.010 + 1e-12) & (np.abs(d_off) <= 0.010 + 1e-12)
    d_sup = d_off - d_on
    ok = np.isfinite(d_sup)
    ref_sup = (np.asarray(reference.toe_off_s) - np.asarray(reference.strike_s))[ok]
    support = {"diff_mean_ms": float(1e3 * d_sup[ok].mean()) if ok.any() else float("nan"),
               "diff_sd_ms": float(1e3 * d_sup[ok].std()) if ok.any() else float("nan"),
               "reference_mean_s": float(ref_sup.mean()) if ok.any() else float("nan"),
               "test_mean_s": float((ref_sup + d_sup[ok]).mean()) if ok.any() else float("nan")}
    sides = np.asarray(reference.side)
    feet = {side: {"n_reference": int(np.sum(sides == side)), "strike": _stats(d_on[sides == side], tol_s),
                   "toe_off": _stats(d_off[sides == side], tol_s),
                   "agree_10ms": float(both10[sides == side].mean()) if np.any(sides == side) else float("nan")}
            for side in ("R", "L")}
    return {"n_reference": int(reference.n_contacts), "unmatched": int(np.isnan(d_on).sum()), "feet": feet,
            "tol_ms": 1e3 * tol_s, "strike": _stats(d_on, tol_s), "toe_off": _stats(d_off, tol_s),
            "agree": float(both.mean()) if both.size else float("nan"),
            "agree_10ms": float(both10.mean()) if both10.size else float("nan"), "support_time": support,
            "strike_diff_s": d_on, "toe_off_diff_s": d_off}
