"""FitResult: the immutable outcome of a fit, its summaries, and the RunnerProfile it gives."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitfit.laws import LAW_COEFFICIENTS, gait_timing
from gaitfit.fit._params import law_vector, laws_of, profile_of, skeleton_of
from gaitfit.fit._residuals import n_data_residuals, params_of
from gaitfit.fit._uncertainty import Z95, bread_rows, covariance, jacobian_and_residuals, law_identifiability, predict_with_ci


@dataclass(frozen=True)
class FitResult:
    """status: "ok", "max_steps" or "failed" (message says what to do); never a silent wrong answer."""

    status: str
    message: str
    laws: object                 # GaitLaws
    skeleton: object             # Skeleton
    profile: object              # JointProfiles (at the reference speed)
    params: object               # FitParams (all entries)
    free_names: tuple
    theta: np.ndarray
    cov: np.ndarray              # [free, free]
    s2: float
    law_cov: np.ndarray          # [6, 6]
    identifiability: dict
    trials: tuple                # per-trial summary dicts
    marker_rmse_m: dict          # model point -> RMSE over all trials (m)
    event_errors_s: dict
    body: object                 # BodySize of the laws' normalisation
    settings: object
    passes: tuple
    solve_s: float
    problem: object = field(repr=False, default=None)
    raw: object = field(repr=False, default=None)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def law_values(self) -> np.ndarray:
        return law_vector(self.params)

    def se(self) -> dict:
        return dict(zip(LAW_COEFFICIENTS, np.sqrt(np.maximum(np.diag(self.law_cov), 0.0)).tolist()))

    def ci95(self) -> dict:
        se = self.se()
        return {k: [float(v - Z95 * se[k]), float(v + Z95 * se[k])] for k, v in zip(LAW_COEFFICIENTS, self.law_values())}

    def predict(self, speed_mps: float) -> dict:
        """Timing at any speed with 95% intervals (delta method)."""
        return predict_with_ci(self.law_values(), self.law_cov, speed_mps, self.body, self.laws.normalization)

    def correlation(self) -> np.ndarray:
        sd = np.sqrt(np.maximum(np.diag(self.law_cov), 1e-300))
        return self.law_cov / np.outer(sd, sd)


def _rms(x, w):
    n = np.sum(w)
    return float(np.sqrt(np.sum(w * x ** 2) / n)) if n else float("nan")


def _event_stats(raw, pb) -> dict:
    out = {}
    for j, (kind, vk) in enumerate((("strike", "strike_valid"), ("support", "support_valid"), ("flight", "flight_valid"),
                                       ("cycle", "cycle_valid"))):
        r = np.concatenate([np.asarray(t[1 + j]) for t in raw])
        v = np.concatenate([np.asarray(getattr(d, vk)) for d in pb.trials]) > 0
        r = r[v]
        out[kind] = {"mean_s": float(np.mean(r)) if r.size else float("nan"), "rms_s": _rms(r, np.ones_like(r)),
                     "n": int(r.size)}
    return out


def _measured(d) -> dict:
    from gaitfit.fit._init import stride_points
    rows = stride_points(d)
    fl = np.asarray(d.flight_s)[np.asarray(d.flight_valid) > 0]
    v = rows[:, 0]
    return {"speed_mps": float(np.mean(v)), "cycle_time_s": float(np.mean(rows[:, 1])),
            "stride_length_m": float(np.mean(v * rows[:, 1])), "support_time_s": float(np.nanmean(rows[:, 2])),
            "flight_time_s": float(np.mean(fl)) if fl.size else float("nan"), "n_strides": int(rows.shape[0])}


def _trial_summary(d, raw_k, laws, body) -> dict:
    m = np.asarray(raw_k[0])
    valid = np.asarray(d.valid)
    dist = np.linalg.norm(m, axis=2)
    meas = _measured(d)
    t = gait_timing(laws, meas["speed_mps"], body, validate=False)
    pred = {"speed_mps": meas["speed_mps"], "stride_length_m": float(t.stride_length_m),
            "cycle_time_s": float(t.cycle_time_s), "support_time_s": float(t.support_time_s),
            "flight_time_s": float(t.flight_time_s), "cadence_spm": float(t.cadence_spm)}
    rmse = {p: _rms(dist[:, i], valid[:, i]) for i, p in enumerate(d.points)}
    return {"name": d.name, "predicted": pred, "measured": meas, "marker_rmse_m": rmse,
            "marker_rmse_all_m": _rms(dist, valid), "n_frames": int(valid.shape[0])}


def make_result(pb, theta, names, trials, settings, status, message, passes, solve_s, bread=None) -> FitResult:
    from gaitfit.fit._solve import raw_residuals
    p = params_of(theta, pb)
    J, r = (np.asarray(x) for x in jacobian_and_residuals(theta, pb))
    cov, s2, _ = covariance(J, r, n_data_residuals(pb), bread_rows(bread, pb))
    free = [names[i] for i in np.asarray(pb.free_idx)]
    law_idx = [free.index(n) for n in ["laws.log_a"] + [f"laws.{k}" for k in LAW_COEFFICIENTS[1:]]]
    G = np.diag([float(np.exp(p.laws[0]))] + [1.0] * 5)          # d(a, b, ...) / d(log a, b, ...)
    law_cov = G @ cov[np.ix_(law_idx, law_idx)] @ G
    from gaitfit.fit._problem import internal_prior_sd
    prior_sd = internal_prior_sd(settings)
    ident = law_identifiability(J[:n_data_residuals(pb)], law_idx, prior_sd, s2)
    raw = raw_residuals(theta, pb)
    laws = laws_of(p, settings.normalization)
    from gaitfit.fit._residuals import body_of_params
    body = body_of_params(p)
    summaries = tuple(_trial_summary(d, rk, laws, body) for d, rk in zip(pb.trials, raw))
    rmse = {}
    for pt in sorted({q for d in pb.trials for q in d.points}):
        ds = [np.linalg.norm(np.asarray(rk[0])[:, d.points.index(pt)], axis=1) for d, rk in zip(pb.trials, raw) if pt in d.points]
        ws = [np.asarray(d.valid)[:, d.points.index(pt)] for d in pb.trials if pt in d.points]
        rmse[pt] = _rms(np.concatenate(ds), np.concatenate(ws))
    if status == "ok" and ident["not_determined"]:
        message += ("; the data do not determine " + ", ".join(ident["not_determined"]) +
                    " individually (their values lean on the priors; fit trials at several speeds)")
    return FitResult(status, message, laws, skeleton_of(p), profile_of(p), p, tuple(free), np.asarray(theta), cov, s2,
                     law_cov, ident, summaries, rmse, _event_stats(raw, pb), body, settings,
                     tuple({k: v for k, v in q.items() if k != "result"} for q in passes), solve_s, pb, raw)
