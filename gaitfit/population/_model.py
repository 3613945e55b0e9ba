"""Population defaults: an empirical-Bayes (linear mixed) model of eq 1-4 given body size and sex.

Each runner i has law coefficients theta_i (its forms' coefficients in their unconstrained
coordinates, gaitfit.population._theta: (log a, b, c1, c0, d1, d0) for the paper's forms)
and, per trial j, measured mean durations at speed v_ij. Given the measured cycle time each
role's law is linear in that role's coefficients (gaitfit.population._design reads the
design off the forms; for the paper's forms, tau = the normalisation's time unit, V_R =
relative speed):

    log(T_c / tau) + log V_R = log a + b log V_R          (eq 1-2)
    t_s / tau = c1 (T_c / tau) + c0                        (eq 3)
    t_f / tau = d1 (T_c / tau) + d0                        (eq 4)

Population:  theta_i ~ N(B z_i, Omega),  z_i = (1, (height - REF_HEIGHT_M) / HEIGHT_UNIT_M, female - share)
(sex unknown: female = share). Data: y_ij ~ N(x_ij theta_i, s^2). B, Omega (per role's block
of coefficients) and s (per role) are estimated by EM, with a weak N(0, sd^2) prior on the
height and sex effects, sd = SLOPE_PRIOR_SHARE x the coefficient's own prior SD in its form
(a few runners must not turn one tall or one female runner into a population trend; with a
hundred runners the data dominate); each runner's laws are its posterior mean (shrinkage: a
runner with one speed keeps what its data say and borrows the rest). A new runner's default
laws are B z from body size alone. Leg length, where the normalisation needs it and it is
not known, is height times the cohort's median ratio.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitfit.population._design import check_linear_forms, stack_blocks
from gaitfit.population._theta import form_names, law_forms, prior_theta, role_slices, theta_names

REF_HEIGHT_M = 1.72
HEIGHT_UNIT_M = 0.10
EM_ITERATIONS = 300
MIN_S = 1e-4
MIN_OMEGA_SD = 1e-4
# prior SD of the height (per HEIGHT_UNIT_M) and sex effects on a coefficient, as a share of
# that coefficient's own prior SD (its form's prior_sd in theta's coordinates)
SLOPE_PRIOR_SHARE = 0.1


@dataclass(frozen=True)
class RunnerData:
    """One runner for the population model: body, and per-trial mean durations (SI units)."""

    name: str
    height_m: float
    leg_length_m: float | None
    sex: str | None
    speed_mps: np.ndarray
    cycle_s: np.ndarray
    support_s: np.ndarray
    flight_s: np.ndarray

    @classmethod
    def from_durations(cls, name, height_m, leg_length_m, sex, trials) -> "RunnerData":
        """From the runner's TrialDurations (one per trial): each trial's mean durations."""
        m = [t.means() for t in trials]
        col = lambda k: np.array([x[k] for x in m])
        return cls(name, height_m, leg_length_m, sex, col("speed_mps"), col("cycle_time_s"), col("support_time_s"),
                   col("flight_time_s"))

    def only_trials(self, idx) -> "RunnerData":
        pick = lambda a: np.asarray(a)[list(idx)]
        return RunnerData(self.name, self.height_m, self.leg_length_m, self.sex, pick(self.speed_mps),
                          pick(self.cycle_s), pick(self.support_s), pick(self.flight_s))


@dataclass(frozen=True)
class PopulationModel:
    normalization: str
    forms: dict                        # role -> law form name (gaitfit.model.laws.LAW_FORMS)
    female_share: float
    leg_ratio: float                   # median leg length / height
    B: np.ndarray                      # [P, 3] theta = B z
    omega: np.ndarray                  # [P, P] block-diagonal between-runner covariance
    s: dict                            # role -> SD of a trial's data (roles with coefficients)
    n_runners: int

    def covariates(self, height_m: float, sex: str | None) -> np.ndarray:
        f = {"F": 1.0, "M": 0.0}.get(sex or "", self.female_share)
        return np.array([1.0, (height_m - REF_HEIGHT_M) / HEIGHT_UNIT_M, f - self.female_share])

    def theta(self, height_m: float, sex: str | None = None) -> np.ndarray:
        return self.B @ self.covariates(height_m, sex)

    def laws(self, theta):
        """GaitLaws of the model's forms from a theta (e.g. self.theta(height, sex))."""
        from gaitfit.population._theta import theta_to_laws
        return theta_to_laws(np.asarray(theta, float), self.normalization, self.forms)

    def to_dict(self) -> dict:
        return {"normalization": self.normalization, "forms": dict(self.forms), "female_share": self.female_share,
                "leg_ratio": self.leg_ratio, "theta": theta_names(self.forms),
                "covariates": ["1", f"(height_m - {REF_HEIGHT_M}) / {HEIGHT_UNIT_M}", "female - female_share"],
                "B": self.B.tolist(), "omega": self.omega.tolist(), "trial_sd": dict(self.s),
                "n_runners": self.n_runners}

    @classmethod
    def from_dict(cls, d: dict) -> "PopulationModel":
        """From to_dict's output; a model written before forms were stored is the paper's forms'."""
        forms = form_names(d.get("forms"))
        sd = d["trial_sd"]
        if not isinstance(sd, dict):           # a list, one per role, from the paper's forms' model
            sd = dict(zip([r for r, sl in role_slices(forms).items() if sl.stop > sl.start], sd))
        return cls(d["normalization"], forms, d["female_share"], d["leg_ratio"], np.asarray(d["B"]),
                   np.asarray(d["omega"]), {k: float(v) for k, v in sd.items()}, d["n_runners"])


def slope_prior_sd(forms) -> np.ndarray:
    """Prior SD of each coefficient's height and sex effects (SLOPE_PRIOR_SHARE of its own prior SD)."""
    return SLOPE_PRIOR_SHARE * prior_theta(forms)[1]


def posterior(X, y, w, prior_mean, omega, s2):
    """Posterior mean [N, n] and covariance [N, n, n] of each runner's block."""
    oinv = np.linalg.inv(omega)
    P = oinv + np.einsum("nti,ntj,nt->nij", X, X, w) / s2
    V = np.linalg.inv(P)
    rhs = prior_mean @ oinv.T + np.einsum("nti,nt->ni", X, w * y) / s2
    return np.einsum("nij,nj->ni", V, rhs), V


def _em_start(X, y, w, n_z):
    pooled = np.linalg.lstsq(X[w > 0], y[w > 0], rcond=None)[0]
    B = np.zeros((X.shape[-1], n_z))
    B[:, 0] = pooled
    return B, np.diag(np.maximum(np.abs(pooled) * 0.1, 1e-2) ** 2), max(np.var(y[w > 0]) * 0.1, MIN_S ** 2)


def _m_step_B(Z, m, omega, slope_sd):
    """MAP of B given the runners' posterior means, each coefficient with its slope prior."""
    B = np.zeros((m.shape[1], Z.shape[1]))
    for j in range(m.shape[1]):
        ridge = omega[j, j] * np.diag([0.0] + [slope_sd[j] ** -2] * (Z.shape[1] - 1))
        B[j] = np.linalg.lstsq(Z.T @ Z + ridge, Z.T @ m[:, j], rcond=None)[0]
    return B


def em_block(X, y, w, Z, iterations=EM_ITERATIONS, start=None, slope_sd=None):
    """EM for one role's block of n coefficients: (B [n, 3], Omega [n, n], s^2), from `start` or a pooled fit."""
    n = X.shape[-1]
    slope_sd = np.full(n, np.inf) if slope_sd is None else slope_sd
    B, omega, s2 = start if start is not None else _em_start(X, y, w, Z.shape[1])
    for _ in range(iterations):
        m, V = posterior(X, y, w, Z @ B.T, omega, s2)
        B = _m_step_B(Z, m, omega, slope_sd)
        d = m - Z @ B.T
        omega = (d.T @ d + V.sum(0)) / len(m) + MIN_OMEGA_SD ** 2 * np.eye(n)
        r = w * (y - np.einsum("nti,ni->nt", X, m))
        s2 = max((np.sum(r ** 2) + np.einsum("nti,nij,ntj,nt->", X, V, X, w)) / w.sum(), MIN_S ** 2)
    return B, omega, s2


def fit_population(runners: list[RunnerData], normalization: str = "leg", *, forms=None,
                   start: PopulationModel | None = None, iterations: int = EM_ITERATIONS) -> PopulationModel:
    """EM estimate of the population in the given law forms (role -> class or name; default the
    paper's); `start` (e.g. the model of a larger cohort, same forms) warm-starts it."""
    if not runners:
        raise ValueError("the population model needs at least one runner")
    forms = law_forms(forms)
    check_linear_forms(forms)
    if start is not None and start.forms != form_names(forms):
        raise ValueError(f"start model's forms {start.forms} differ from {form_names(forms)}")
    legs = [r.leg_length_m / r.height_m for r in runners if r.leg_length_m]
    leg_ratio = float(np.median(legs)) if legs else 0.53
    known = [r.sex for r in runners if r.sex in ("F", "M")]
    share = float(np.mean([s == "F" for s in known])) if known else 0.5
    n = len(theta_names(forms))
    model = PopulationModel(normalization, form_names(forms), share, leg_ratio, np.zeros((n, 3)), np.eye(n), {},
                            len(runners))
    Z = np.stack([model.covariates(r.height_m, r.sex) for r in runners])
    B, omega, s, slope_sd = np.zeros((n, 3)), np.zeros((n, n)), {}, slope_prior_sd(forms)
    for role, (X, y, w) in stack_blocks(runners, forms, normalization, leg_ratio).items():
        idx = list(range(n))[role_slices(forms)[role]]
        init = None if start is None else (start.B[idx], start.omega[np.ix_(idx, idx)], start.s[role] ** 2)
        Bk, Ok, s2 = em_block(X, y, w, Z, iterations, init, slope_sd[idx])
        B[idx], omega[np.ix_(idx, idx)], s[role] = Bk, Ok, float(np.sqrt(s2))
    return PopulationModel(normalization, form_names(forms), share, leg_ratio, B, omega, s, len(runners))


def shrunken_theta(model: PopulationModel, r: RunnerData) -> np.ndarray:
    """A runner's posterior-mean laws: its own trials combined with the population at its body size."""
    prior = model.theta(r.height_m, r.sex)
    out = prior.copy()
    n = prior.size
    for role, (X, y, w) in stack_blocks([r], model.forms, model.normalization, model.leg_ratio).items():
        idx = list(range(n))[role_slices(model.forms)[role]]
        m, _ = posterior(X, y, w, prior[idx][None], model.omega[np.ix_(idx, idx)], model.s[role] ** 2)
        out[idx] = m[0]
    return out
