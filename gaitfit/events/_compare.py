"""Agreement of two event sets (e.g. marker-based against force-based), contact by contact."""
from __future__ import annotations

import numpy as np

from gaitfit.events._gait import GaitEvents

MATCH_WINDOW_S = 0.06     # contacts further apart than this are not the same contact
AGREEMENT_TOL_S = 0.015


def _stats(d: np.ndarray, tol_s: float) -> dict:
    d = d[np.isfinite(d)]
    if d.size == 0:
        return {"n": 0, "mean_ms": float("nan"), "sd_ms": float("nan"), "max_abs_ms": float("nan"),
                "within_tol": float("nan")}
    return {"n": int(d.size), "mean_ms": float(1e3 * d.mean()), "sd_ms": float(1e3 * d.std()),
            "max_abs_ms": float(1e3 * np.abs(d).max()),
            "within_tol": float(np.mean(np.abs(d) <= tol_s + 1e-12))}


def compare_events(test: GaitEvents, reference: GaitEvents, *, tol_s: float = AGREEMENT_TOL_S) -> dict:
    """Each reference contact matched to the same foot's nearest test strike.

    Returns strike and toe_off {n, mean_ms, sd_ms, max_abs_ms, within_tol} (differences
    test - reference), the number of reference contacts, the unmatched ones (counted as
    disagreeing), and `agree` = fraction of reference contacts whose strike and toe-off
    both lie within tol_s.
    """
    d_on = np.full(reference.n_contacts, np.nan)
    d_off = np.full(reference.n_contacts, np.nan)
    for i in range(reference.n_contacts):
        on_t, off_t = test.of_side(reference.side[i])
        if on_t.size == 0 or not np.isfinite(on_t).any():
            continue
        j = int(np.nanargmin(np.abs(on_t - reference.strike_s[i])))
        if abs(on_t[j] - reference.strike_s[i]) <= MATCH_WINDOW_S:
            d_on[i] = on_t[j] - reference.strike_s[i]
            d_off[i] = off_t[j] - reference.toe_off_s[i]
    both = (np.abs(d_on) <= tol_s + 1e-12) & (np.abs(d_off) <= tol_s + 1e-12)
    return {"n_reference": int(reference.n_contacts), "unmatched": int(np.isnan(d_on).sum()),
            "tol_ms": 1e3 * tol_s, "strike": _stats(d_on, tol_s), "toe_off": _stats(d_off, tol_s),
            "agree": float(both.mean()) if both.size else float("nan"),
            "strike_diff_s": d_on, "toe_off_diff_s": d_off}
