"""Choosing eq 1's and eq 3-4's forms from the measured event times alone: lack-of-fit tests.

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

Eq 3-4 the same way (timing_lack_of_fit): the paper's support and flight times linear in
the cycle time are fitted, by weighted least squares with each trial mean's standard
error, to the trials' mean support and flight times against their mean cycle times (a
three-coefficient eq 1 passes through those at three speeds, so this is what the joint
fit must reconcile); chi2 of both lines together on 2 (k - 2) degrees of freedom. The
paper's form is kept unless the means reject it at 5 %; then the speed form
t = k / v + t0 (gaitfit.model.laws.InverseSpeed, a line in 1 / v in any normalisation) is used
where it fits the same means better, else the paper's form stays.

Eq 4 may then be the stride's closure t_f = T_c / 2 - t_s (gaitfit.model.laws.StepClosure, no
coefficients): where the speed form is chosen, each trial's closure residual
c_i = 2 (t_s + t_f) - T_c of its mean times, with the standard error
se_i = sqrt(4 se_s^2 + 4 se_f^2 + se_T^2) (the three means' own SEs, taken as independent),
gives chi2 = sum (c_i / se_i)^2 on k degrees of freedom (no coefficient is fitted). Unless
the means reject the closure at 5 % (events missing on one side make supports and flights
from different strides), flight is the closure (timing form "inverse_speed+step_closure"),
else the free flight line stays.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitfit.model.laws import accepts, forms_for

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
    return trial.pulses.mean_speed_mps


def _trial_means(trial):
    """(speed m/s, mean stride time s, SE of the log mean) of the strides inside the tracks' span."""
    m = _kind_mean(trial, "strides")
    return None if m is None else (_trial_speed(trial), m[0], m[1] / m[0])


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


PAPER_TIMING_FORM = "linear_in_cycle"      # the paper's eq 3-4: kept unless rejected
CLOSURE_FORM = "step_closure"              # eq 4 as T_c / 2 - t_s (gaitfit.model.laws.StepClosure)


def timing_forms() -> dict:
    """The eq 3-4 forms the test compares, the paper's first: every registered form of both roles
    that is a line in some variable (its `line_regressor`), so a new one joins `auto` as written."""
    both = {k: c for k, c in forms_for("support").items() if accepts("flight", c)
            and c.line_regressor(1.0, 1.0) is not None}
    return {PAPER_TIMING_FORM: both.pop(PAPER_TIMING_FORM), **both}


TIMING_FORMS = tuple(timing_forms())        # at import: the built-in forms (timing_forms() sees later ones)


@dataclass(frozen=True)
class TimingLackOfFit:
    """Each eq 3-4 form's weighted line through the trial mean support and flight times:
    chi2 (support and flight together) on dof, p, and residuals (ms) per form."""

    chi2: dict                 # form name -> chi2
    dof: int
    p: dict                    # form name -> p
    speeds_mps: tuple
    residual_ms: dict          # form name -> {"support": (...), "flight": (...)}, law - measured mean
    closure_chi2: float = 0.0  # sum over trials of (2 (t_s + t_f) - T_c)^2 / se^2 (module doc)
    closure_dof: int = 0       # trials in the closure test (0: no test)
    closure_p: float = 1.0
    closure_ms: tuple = ()     # 2 (t_s + t_f) - T_c of each trial's means, ms

    @property
    def closure_holds(self) -> bool:
        return self.closure_dof > 0 and self.closure_p >= REJECT_P

    @property
    def rejects_paper(self) -> bool:
        return self.dof > 0 and self.p[PAPER_TIMING_FORM] < REJECT_P

    @property
    def form(self) -> str:
        """The paper's form unless the means reject it and the speed form fits them better."""
        paper = PAPER_TIMING_FORM
        alt = min((k for k in self.chi2 if k != paper), key=lambda k: self.chi2[k], default=paper)
        if not (self.rejects_paper and self.chi2[alt] < self.chi2[paper]):
            return paper
        return f"{alt}+{CLOSURE_FORM}" if self.closure_holds else alt

    def summary(self) -> str:
        if self.dof == 0:
            return "fewer than 3 speeds: no test, eq 3-4 linear in the cycle time"
        parts = []
        for name in self.chi2:
            r = self.residual_ms[name]
            res = "; ".join(f"{k} " + "/".join(f"{x:+.1f}" for x in r[k]) + " ms" for k in ("support", "flight"))
            parts.append(f"{name} chi2 = {self.chi2[name]:.1f}, p = {self.p[name]:.2g} ({res})")
        closure = "/".join(f"{x:+.2f}" for x in self.closure_ms)
        parts.append(f"closure 2 (t_s + t_f) - T_c = {closure} ms, chi2 = {self.closure_chi2:.2f} on "
                     f"{self.closure_dof} dof, p = {self.closure_p:.2g}")
        return f"eq 3-4 lack of fit on {self.dof} dof: " + ", ".join(parts) + f"; chosen {self.form}"

    def to_dict(self) -> dict:
        return {"chi2": self.chi2, "dof": self.dof, "p": self.p, "speeds_mps": list(self.speeds_mps),
                "residual_ms": {k: {r: list(v) for r, v in d.items()} for k, d in self.residual_ms.items()},
                "closure": {"chi2": self.closure_chi2, "dof": self.closure_dof, "p": self.closure_p,
                            "residual_ms": list(self.closure_ms)},
                "chosen": self.form}


def _kind_mean(trial, kind):
    """(mean s, SE of the mean s) of one duration kind inside the tracks' span, None under 2 values."""
    from gaitfit.fit import _data
    mids, dur = getattr(_data, kind)(trial.events)
    t = trial.tracks.times_s
    dur = dur[(mids >= t[0]) & (mids <= t[-1])]
    return None if dur.size < 2 else (float(np.mean(dur)), float(np.std(dur, ddof=1) / np.sqrt(dur.size)))


def _timing_rows(trials) -> np.ndarray:
    """[trial, (speed, cycle, support, SE, flight, SE, cycle SE)] of the trials with all three kinds."""
    rows = []
    for tr in trials:
        m = [_kind_mean(tr, k) for k in ("strides", "supports", "flights")]
        if all(x is not None for x in m):
            rows.append((_trial_speed(tr), m[0][0], *m[1], *m[2], m[0][1]))
    return np.array(rows).reshape(-1, 7)


def _closure(rows):
    """(chi2, dof, p, residuals ms) of 2 (t_s + t_f) = T_c on the trial means (module doc)."""
    from scipy.stats import chi2 as chi2_dist
    c = 2 * (rows[:, 2] + rows[:, 4]) - rows[:, 1]
    se = np.maximum(np.sqrt(4 * rows[:, 3] ** 2 + 4 * rows[:, 5] ** 2 + rows[:, 6] ** 2), 1e-6)
    chi2 = float(np.sum((c / se) ** 2))
    return chi2, int(c.size), float(chi2_dist.sf(chi2, c.size)), tuple(float(x) for x in 1000 * c)


def _weighted_line(x, y, se):
    """(chi2, residuals) of the weighted least-squares line y ~ x."""
    w = 1.0 / np.maximum(se, 1e-6) ** 2
    A = np.c_[np.ones_like(x), x]
    r = A @ np.linalg.solve(A.T @ (w[:, None] * A), A.T @ (w * y)) - y
    return float(np.sum(w * r ** 2)), r


def timing_lack_of_fit(trials) -> TimingLackOfFit:
    """The lack-of-fit test of eq 3-4's forms on the trials' mean support and flight times (see the module)."""
    from scipy.stats import chi2 as chi2_dist
    rows = _timing_rows(trials)
    v, T = rows[:, 0], rows[:, 1]
    dof = 2 * (np.unique(np.round(v / SPEED_TOLERANCE_MPS)).size - 2)
    forms = timing_forms()
    if dof <= 0:
        zero = {k: 0.0 for k in forms}
        return TimingLackOfFit(zero, 0, {k: 1.0 for k in forms}, tuple(v),
                               {k: {"support": (), "flight": ()} for k in forms})
    chi2, p, res = {}, {}, {}
    for name, cls in forms.items():
        x = np.asarray(cls.line_regressor(v, T), dtype=float)
        (cs, rs), (cf, rf) = _weighted_line(x, rows[:, 2], rows[:, 3]), _weighted_line(x, rows[:, 4], rows[:, 5])
        chi2[name], res[name] = cs + cf, {"support": tuple(1000 * rs), "flight": tuple(1000 * rf)}
        p[name] = float(chi2_dist.sf(chi2[name], dof))
    return TimingLackOfFit(chi2, dof, p, tuple(float(x) for x in v), res, *_closure(rows))


def timing_form_by_lack_of_fit(trials) -> tuple[str, TimingLackOfFit]:
    """(eq 3-4's form name, the test): see the module."""
    test = timing_lack_of_fit(trials)
    return test.form, test
