"""Population defaults: an empirical-Bayes (linear mixed) model of eq 1-4 given body size and sex.

Each runner i has law coefficients theta_i = (log a, b, c1, c0, d1, d0) and, per trial j,
measured mean durations at speed v_ij. In every normalisation eq 1-4 are linear in theta
given the measured cycle time (tau = the normalisation's time unit, V_R = relative speed):

    log(T_c / tau) + log V_R = log a + b log V_R          (eq 1-2)
    t_s / tau = c1 (T_c / tau) + c0                        (eq 3)
    t_f / tau = d1 (T_c / tau) + d0                        (eq 4)

Population:  theta_i ~ N(B z_i, Omega),  z_i = (1, (height - REF_HEIGHT_M) / HEIGHT_UNIT_M, female - share)
(sex unknown: female = share). Data: y_ij ~ N(x_ij theta_i, s^2). B, Omega (per pair of
coefficients) and s are estimated by EM, with a weak N(0, SLOPE_PRIOR_SD^2) prior on the
height and sex effects (a few runners must not turn one tall or one female runner into a
population trend; with a hundred runners the data dominate); each runner's laws are its posterior mean
(shrinkage: a runner with one speed keeps what its data say and borrows the rest).
A new runner's default laws are B z from body size alone. Leg length, where the
normalisation needs it and it is not known, is height times the cohort's median ratio.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitfit.laws import LAW_COEFFICIENTS

REF_HEIGHT_M = 1.72
HEIGHT_UNIT_M = 0.10
BLOCKS = ((0, 1), (2, 3), (4, 5))          # (log a, b), (c1, c0), (d1, d0)
EM_ITERATIONS = 300
MIN_S = 1e-4
MIN_OMEGA_SD = 1e-4
# prior SD of the height (per HEIGHT_UNIT_M) and sex effects on log a, b, c1, c0, d1, d0
SLOPE_PRIOR_SD = (0.05, 0.05, 0.03, 0.01, 0.03, 0.01)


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
    female_share: float
    leg_ratio: float                   # median leg length / height
    B: np.ndarray                      # [6, 3] theta = B z
    omega: np.ndarray                  # [6, 6] block-diagonal between-runner covariance
    s: np.ndarray                      # [3] SD of a trial's data per block
    n_runners: int

    def covariates(self, height_m: float, sex: str | None) -> np.ndarray:
        f = {"F": 1.0, "M": 0.0}.get(sex or "", self.female_share)
        return np.array([1.0, (height_m - REF_HEIGHT_M) / HEIGHT_UNIT_M, f - self.female_share])

    def theta(self, height_m: float, sex: str | None = None) -> np.ndarray:
        return self.B @ self.covariates(height_m, sex)

    def to_dict(self) -> dict:
        return {"normalization": self.normalization, "female_share": self.female_share, "leg_ratio": self.leg_ratio,
                "theta": ["log_a", *LAW_COEFFICIENTS[1:]], "covariates": ["1", f"(height_m - {REF_HEIGHT_M}) / "
                f"{HEIGHT_UNIT_M}", "female - female_share"], "B": self.B.tolist(), "omega": self.omega.tolist(),
                "trial_sd": self.s.tolist(), "n_runners": self.n_runners}

    @classmethod
    def from_dict(cls, d: dict) -> "PopulationModel":
        return cls(d["normalization"], d["female_share"], d["leg_ratio"], np.asarray(d["B"]), np.asarray(d["omega"]),
                   np.asarray(d["trial_sd"]), d["n_runners"])


def _units(normalization: str, leg_m, height_m):
    from gaitfit.laws import BodySize, normalization_units
    L, tau = normalization_units(normalization, BodySize(leg_m, height_m))
    return np.asarray(L, float), np.asarray(tau, float)


def leg_of(r: RunnerData, leg_ratio: float) -> float:
    return r.leg_length_m if r.leg_length_m else leg_ratio * r.height_m


def design(r: RunnerData, normalization: str, leg_ratio: float):
    """Per block: X [trials, 2], y [trials] (module docstring)."""
    L, tau = _units(normalization, leg_of(r, leg_ratio), r.height_m)
    log_vr = np.log(r.speed_mps * tau / L)
    tc = r.cycle_s / tau
    one = np.ones_like(tc)
    return [(np.stack([one, log_vr], 1), np.log(tc) + log_vr), (np.stack([tc, one], 1), r.support_s / tau),
            (np.stack([tc, one], 1), r.flight_s / tau)]


def _stack(runners, normalization, leg_ratio, block):
    n_t = max(r.speed_mps.size for r in runners)
    X, y, w = np.zeros((len(runners), n_t, 2)), np.zeros((len(runners), n_t)), np.zeros((len(runners), n_t))
    for i, r in enumerate(runners):
        Xi, yi = design(r, normalization, leg_ratio)[block]
        ok = np.isfinite(yi) & np.isfinite(Xi).all(1)
        k = int(ok.sum())
        X[i, :k], y[i, :k], w[i, :k] = Xi[ok], yi[ok], 1.0
    return X, y, w


def posterior(X, y, w, prior_mean, omega, s2):
    """Posterior mean [N, 2] and covariance [N, 2, 2] of each runner's block."""
    oinv = np.linalg.inv(omega)
    P = oinv + np.einsum("nti,ntj,nt->nij", X, X, w) / s2
    V = np.linalg.inv(P)
    rhs = prior_mean @ oinv.T + np.einsum("nti,nt->ni", X, w * y) / s2
    return np.einsum("nij,nj->ni", V, rhs), V


def _em_start(X, y, w, n_z):
    pooled = np.linalg.lstsq(X[w > 0], y[w > 0], rcond=None)[0]
    B = np.zeros((2, n_z))
    B[:, 0] = pooled
    return B, np.diag(np.maximum(np.abs(pooled) * 0.1, 1e-2) ** 2), max(np.var(y[w > 0]) * 0.1, MIN_S ** 2)


def _m_step_B(Z, m, omega, slope_sd):
    """MAP of B given the runners' posterior means, each coefficient with its slope prior."""
    B = np.zeros((m.shape[1], Z.shape[1]))
    for j in range(m.shape[1]):
        ridge = omega[j, j] * np.diag([0.0] + [slope_sd[j] ** -2] * (Z.shape[1] - 1))
        B[j] = np.linalg.lstsq(Z.T @ Z + ridge, Z.T @ m[:, j], rcond=None)[0]
    return B


def em_block(X, y, w, Z, iterations=EM_ITERATIONS, start=None, slope_sd=(np.inf, np.inf)):
    """EM for one pair of coefficients: (B [2, 3], Omega [2, 2], s^2), from `start` or a pooled fit."""
    B, omega, s2 = start if start is not None else _em_start(X, y, w, Z.shape[1])
    for _ in range(iterations):
        m, V = posterior(X, y, w, Z @ B.T, omega, s2)
        B = _m_step_B(Z, m, omega, slope_sd)
        d = m - Z @ B.T
        omega = (d.T @ d + V.sum(0)) / len(m) + MIN_OMEGA_SD ** 2 * np.eye(2)
        r = w * (y - np.einsum("nti,ni->nt", X, m))
        s2 = max((np.sum(r ** 2) + np.einsum("nti,nij,ntj,nt->", X, V, X, w)) / w.sum(), MIN_S ** 2)
    return B, omega, s2


def fit_population(runners: list[RunnerData], normalization: str = "leg", *, start: PopulationModel | None = None,
                   iterations: int = EM_ITERATIONS) -> PopulationModel:
    """EM estimate of the population; `start` (e.g. the model of a larger cohort) warm-starts it."""
    if not runners:
        raise ValueError("the population model needs at least one runner")
    legs = [r.leg_length_m / r.height_m for r in runners if r.leg_length_m]
    leg_ratio = float(np.median(legs)) if legs else 0.53
    known = [r.sex for r in runners if r.sex in ("F", "M")]
    share = float(np.mean([s == "F" for s in known])) if known else 0.5
    model = PopulationModel(normalization, share, leg_ratio, np.zeros((6, 3)), np.eye(6), np.ones(3), len(runners))
    Z = np.stack([model.covariates(r.height_m, r.sex) for r in runners])
    B, omega, s = np.zeros((6, 3)), np.zeros((6, 6)), np.zeros(3)
    for k, idx in enumerate(BLOCKS):
        init = None if start is None else (start.B[list(idx)], start.omega[np.ix_(idx, idx)], start.s[k] ** 2)
        Bk, Ok, s2 = em_block(*_stack(runners, normalization, leg_ratio, k), Z, iterations, init,
                              [SLOPE_PRIOR_SD[i] for i in idx])
        B[list(idx)], omega[np.ix_(idx, idx)], s[k] = Bk, Ok, np.sqrt(s2)
    return PopulationModel(normalization, share, leg_ratio, B, omega, s, len(runners))


def shrunken_theta(model: PopulationModel, r: RunnerData) -> np.ndarray:
    """A runner's posterior-mean laws: its own trials combined with the population at its body size."""
    out = np.zeros(6)
    prior = model.theta(r.height_m, r.sex)
    for k, idx in enumerate(BLOCKS):
        X, y, w = _stack([r], model.normalization, model.leg_ratio, k)
        m, _ = posterior(X, y, w, prior[list(idx)][None], model.omega[np.ix_(idx, idx)], model.s[k] ** 2)
        out[list(idx)] = m[0]
    return out
