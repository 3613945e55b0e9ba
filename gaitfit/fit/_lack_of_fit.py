"""Choosing eq 1's form from the measured stride times alone: a lack-of-fit test of the power law.

Eq 1-2 predict each trial's mean cycle time T = L(v) / v. The paper's power law L = a V^b
has two coefficients, so with k >= 3 distinct speeds its fit to the k trial means leaves
k - 2 degrees of freedom. Under the power law the weighted residual sum of squares

    chi2 = sum_i (log(v_i T_i) - log a - b log v_i)^2 / var_i,   var_i = (sd_i / T_i)^2 / n_i

(log mean stride length, with the standard error of each trial's mean stride time) is
chi-square with k - 2 degrees of freedom. When it is beyond the 5 % tail, the trial means
reject the power law and the saturating form (which nests it: v_sat -> infinity) is used;
otherwise the power law is kept (one parameter fewer). The stride times are the fit's own
(gaitfit.fit._data.strides inside the tracks' span), so a video fit chooses from video
events only. Stride-to-stride correlation makes sd / sqrt(n) optimistic; the test is for
misfits far beyond it (several standard errors), not a tuned threshold.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

REJECT_P = 0.05
SPEED_TOLERANCE_MPS = 0.05     # trials closer in speed than this count as one speed


@dataclass(frozen=True)
class LackOfFit:
    """The power law's fit to the trial mean stride lengths: chi2 on dof, p, residuals in %."""

    chi2: float
    dof: int
    p: float
    speeds_mps: tuple
    residual_pct: tuple        # power-law prediction - measured mean cycle time, % of measured

    @property
    def rejects_power(self) -> bool:
        return self.dof > 0 and self.p < REJECT_P

    def summary(self) -> str:
        if self.dof == 0:
            return "fewer than 3 speeds: no test, the power law"
        res = ", ".join(f"{v:g} m/s {r:+.2f} %" for v, r in zip(self.speeds_mps, self.residual_pct))
        return f"power-law lack of fit chi2 = {self.chi2:.1f} on {self.dof} dof, p = {self.p:.2g}; power law: {res}"


def _trial_speed(trial) -> float:
    if trial.belt_speed_mps is not None:
        return float(trial.belt_speed_mps)
    p = trial.pulses
    return float(p.distance_m / max(float(p.t_s[-1] - p.t_s[0]), 1e-9))


def _trial_means(trial):
    """(speed m/s, mean stride time s, SE of the log mean) of the strides inside the tracks' span."""
    from gaitfit.fit._data import strides
    mids, dur = strides(trial.events)
    t = trial.tracks.times_s
    dur = dur[(mids >= t[0]) & (mids <= t[-1])]
    if dur.size < 2:
        return None
    return _trial_speed(trial), float(np.mean(dur)), float(np.std(dur, ddof=1) / np.mean(dur) / np.sqrt(dur.size))


def power_law_lack_of_fit(trials) -> LackOfFit:
    """The lack-of-fit test of eq 1's power law on the trials' mean stride times (see the module)."""
    from scipy.stats import chi2 as chi2_dist
    rows = [m for m in map(_trial_means, trials) if m is not None]
    v, T, se = (np.array(c) for c in zip(*rows)) if rows else (np.zeros(0),) * 3
    distinct = np.unique(np.round(v / SPEED_TOLERANCE_MPS)).size
    if distinct < 3:
        return LackOfFit(0.0, 0, 1.0, tuple(v), tuple(np.zeros_like(v)))
    w = 1.0 / np.maximum(se, 1e-6) ** 2
    A = np.c_[np.ones_like(v), np.log(v)]
    y = np.log(v * T)
    beta = np.linalg.solve(A.T @ (w[:, None] * A), A.T @ (w * y))
    r = A @ beta - y
    c2 = float(np.sum(w * r ** 2))
    dof = distinct - 2
    return LackOfFit(c2, dof, float(chi2_dist.sf(c2, dof)), tuple(float(x) for x in v),
                     tuple(float(x) for x in 100 * np.expm1(r)))


def stride_form_by_lack_of_fit(trials) -> tuple[str, LackOfFit]:
    """(eq 1's form name, the test): "saturating" where the trial means reject the power law, else "power"."""
    test = power_law_lack_of_fit(trials)
    return ("saturating" if test.rejects_power else "power"), test
