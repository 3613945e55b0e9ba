"""FitResult: the immutable outcome of a fit, its summaries, and the RunnerProfile it gives."""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import jax
import numpy as np

from gaitfit._aot import cached_jit
from gaitfit.model.laws import BodySize, GaitLaws, gait_timing
from gaitfit.model.motion import JointProfiles
from gaitfit.model.skeleton import MODEL_POINTS, Skeleton
from gaitfit.fit._init import stride_points
from gaitfit.fit._params import FitParams, constrain_jacobian, law_vector, laws_of, profile_of, skeleton_of
from gaitfit.fit._problem import law_prior_sd
from gaitfit.fit._residuals import Problem, body_of_params, n_data_residuals, params_of
from gaitfit.fit._settings import FitSettings
from gaitfit.fit._solve import Pass, raw_residuals
from gaitfit.fit._status import (FitStatus, cycle_residual, events_caveat, lack_of_fit, pose_misfit, rmse_split,
                                 strike_wander)
from gaitfit.fit._terms import EVENT_TERMS
from gaitfit.fit._uncertainty import Z95, bread_rows, covariance, jacobian_and_residuals, law_identifiability, predict_with_ci


@dataclass(frozen=True)
class FitResult:
    """The outcome of a fit: status (FitStatus; the message says what to do), the fitted model,
    its uncertainty and summaries. Never a silent wrong answer."""

    status: FitStatus
    message: str
    params: FitParams            # every entry, the law forms' own coefficients via .laws
    free_names: tuple[str, ...]
    theta: np.ndarray            # [free] the free entries
    cov: np.ndarray              # [free, free]
    s2: float                    # residual variance of the whitened data residuals
    law_cov: np.ndarray          # [coef, coef] of the law coefficients (GaitLaws.coefficients order)
    identifiability: dict
    trials: tuple[dict, ...]     # per-trial summaries
    marker_rmse_m: dict          # model point -> RMSE over all trials (m)
    event_errors_s: dict
    settings: FitSettings
    passes: tuple[Pass, ...]
    solve_s: float
    problem: Problem = field(repr=False)
    side_choice: dict | None = None   # FitSettings.sides = "auto": both models' criteria (gaitfit.fit._sides)

    @property
    def ok(self) -> bool:
        return self.status == FitStatus.OK

    @cached_property
    def laws(self) -> GaitLaws:
        return laws_of(self.params)

    @property
    def skeleton(self) -> Skeleton:
        return skeleton_of(self.params)

    @property
    def profile(self) -> JointProfiles:
        """Joint profiles at the reference speed (each leg its own unless the fit was symmetric)."""
        return profile_of(self.params, self.symmetric)

    @property
    def symmetric(self) -> bool:
        """Whether both legs share one series and one set of lengths (FitSettings.sides)."""
        return self.settings.sides != "asymmetric"

    @property
    def body(self) -> BodySize:
        """The laws' normalisation body (the fitted skeleton's)."""
        return body_of_params(self.params)

    @cached_property
    def raw(self) -> list:
        """Unscaled residuals per trial: term name -> array."""
        return raw_residuals(self.theta, self.problem)

    def law_names(self) -> list[str]:
        return list(self.laws.coefficients())

    def law_values(self) -> np.ndarray:
        return law_vector(self.params)

    def se(self) -> dict:
        return dict(zip(self.law_names(), np.sqrt(np.maximum(np.diag(self.law_cov), 0.0)).tolist()))

    def ci95(self) -> dict:
        se = self.se()
        return {k: [float(v - Z95 * se[k]), float(v + Z95 * se[k])] for k, v in zip(self.law_names(), self.law_values())}

    def predict(self, speed_mps: float) -> dict:
        """Timing at any speed with 95% intervals (delta method)."""
        return predict_with_ci(self.laws, self.law_cov, speed_mps, self.body)

    def correlation(self) -> np.ndarray:
        sd = np.sqrt(np.maximum(np.diag(self.law_cov), 1e-300))
        return self.law_cov / np.outer(sd, sd)


def _rms(x, w):
    n = np.sum(w)
    return float(np.sqrt(np.sum(w * x ** 2) / n)) if n else float("nan")


def _event_stats(raw, pb) -> dict:
    out = {}
    for j, term in enumerate(pb.terms[0]):
        if term.name not in EVENT_TERMS:
            continue
        r = np.concatenate([np.asarray(rk[term.name]) for rk in raw])
        v = np.concatenate([np.asarray(ts[j].valid(d)) for d, ts in zip(pb.trials, pb.terms)]) > 0
        r = r[v]
        out[term.name] = {"mean_s": float(np.mean(r)) if r.size else float("nan"), "rms_s": _rms(r, np.ones_like(r)),
                     "n": int(r.size)}
    return out


def _measured(d) -> dict:
    rows = stride_points(d)
    fl = np.asarray(d.flight_s)[np.asarray(d.flight_valid) > 0]
    v = rows[:, 0]
    return {"speed_mps": float(np.mean(v)), "cycle_time_s": float(np.mean(rows[:, 1])),
            "stride_length_m": float(np.mean(v * rows[:, 1])), "support_time_s": float(np.nanmean(rows[:, 2])),
            "flight_time_s": float(np.mean(fl)) if fl.size else float("nan"), "n_strides": int(rows.shape[0])}


def _trial_summary(d, raw_k, timing, k: int) -> dict:
    """One trial's summary; `timing` holds the laws' prediction at every trial's measured speed."""
    m = np.asarray(raw_k["markers"])
    valid = np.asarray(d.valid)
    dist = np.linalg.norm(m, axis=2)
    meas = _measured(d)
    pred = {"speed_mps": meas["speed_mps"], **{f: float(np.asarray(getattr(timing, f))[k]) for f in
            ("stride_length_m", "cycle_time_s", "support_time_s", "flight_time_s", "cadence_spm")}}
    rmse = {p: _rms(dist[:, i], valid[:, i]) for i, p in enumerate(d.points)}
    return {"name": d.name, "predicted": pred, "measured": meas, "marker_rmse_m": rmse,
            "marker_rmse_all_m": _rms(dist, valid), "n_frames": int(valid.shape[0])}


@cached_jit
def _solution(theta, pb: Problem, speeds_mps):
    """The fitted parameters, their laws and body, d(coefficients)/d(unconstrained) of the laws and
    the laws' timing at `speeds_mps`: one compiled call (eagerly, about a hundred small programs
    that a new process would each trace and lower again)."""
    p = params_of(theta, pb)
    laws, body = laws_of(p), body_of_params(p)
    return p, constrain_jacobian(p.laws), laws, body, gait_timing(laws, speeds_mps, body, validate=False)


def _law_uncertainty(p: FitParams, laws, G, pb: Problem, J, cov, s2, free, settings):
    """(law_cov in the coefficients, identifiability) from the free entries' covariance;
    laws = laws_of(p), G = d(a, b, ...) / d(log a, b, ...)."""
    law_idx = [free.index(f"laws.{n}") for n in p.laws.internal_names()]
    G = np.asarray(G)
    law_cov = G @ cov[np.ix_(law_idx, law_idx)] @ G.T
    names = list(laws.coefficients())
    ident = law_identifiability(J[:n_data_residuals(pb)], law_idx, law_prior_sd(p.laws, settings), s2, names)
    return law_cov, ident


def _marker_rmse(pb: Problem, raw) -> dict:
    rmse = {}
    for pt in sorted({q for d in pb.trials for q in d.points}):
        ds = [np.linalg.norm(np.asarray(rk["markers"])[:, d.points.index(pt)], axis=1) for d, rk in zip(pb.trials, raw) if pt in d.points]
        ws = [np.asarray(d.valid)[:, d.points.index(pt)] for d in pb.trials if pt in d.points]
        rmse[pt] = _rms(np.concatenate(ds), np.concatenate(ws))
    return rmse


def _strike_wander(d, raw_k) -> dict:
    v = np.asarray(d.strike_valid) > 0
    return strike_wander(np.asarray(d.strike_t_s)[v], np.asarray(d.strike_offset)[v], np.asarray(raw_k["strike"])[v])


def _cycle_residual(d, raw_k) -> np.ndarray:
    """[bin, MODEL_POINTS, 2] the trial's repeating marker residual (NaN for points it does not have)."""
    right = (np.asarray(d.strike_valid) > 0) & (np.asarray(d.strike_offset) == 0)
    c = cycle_residual(np.asarray(d.t_s), np.asarray(raw_k["markers"]), d.valid, np.asarray(d.strike_t_s)[right])
    out = np.full((c.shape[0], len(MODEL_POINTS), 2), np.nan)
    out[:, np.asarray(d.point_idx)] = c
    return out


def _rmse_split(d, raw_k) -> dict:
    """The trial's marker RMSE split into its mean-cycle and stride-to-stride parts (gaitfit.fit._status.rmse_split)."""
    right = (np.asarray(d.strike_valid) > 0) & (np.asarray(d.strike_offset) == 0)
    return rmse_split(np.asarray(d.t_s), np.asarray(raw_k["markers"]), d.valid, np.asarray(d.strike_t_s)[right])


def _checked(summaries, pb, raw, status, message, settings):
    """The summaries with each trial's lack-of-fit measures, and the status and message they give."""
    pose = pose_misfit([_cycle_residual(d, rk) for d, rk in zip(pb.trials, raw)])
    summaries = tuple({**t, "strike_wander": _strike_wander(d, rk), "pose_misfit_m": x, "marker_rmse_split_m": _rmse_split(d, rk)}
                      for t, d, rk, x in zip(summaries, pb.trials, raw, pose))
    checks = {k: [t[k] for t in summaries] for k in ("strike_wander", "pose_misfit_m", "marker_rmse_all_m")}
    checks["marker_rmse_m"] = checks.pop("marker_rmse_all_m")
    summaries = tuple({**t, "events_vouched": not d.events_caveat, "events_caveat": d.events_caveat}
                      for t, d in zip(summaries, pb.trials))
    status, message = lack_of_fit(status, message, [t["name"] for t in summaries], checks, settings)
    return summaries, status, message + events_caveat([t["name"] for t in summaries],
                                                      [d.events_caveat for d in pb.trials])


def make_result(pb, theta, names, settings, status, message, passes, solve_s, bread=None) -> FitResult:
    speeds = jax.device_put(np.asarray([_measured(d)["speed_mps"] for d in pb.trials]))
    p, G, laws, _, timing = _solution(theta, pb, speeds)
    J, r = (np.asarray(x) for x in jacobian_and_residuals(theta, pb))
    cov, s2, _ = covariance(J, r, n_data_residuals(pb), bread_rows(bread, pb))
    free = [names[i] for i in np.asarray(pb.free_idx)]
    law_cov, ident = _law_uncertainty(p, laws, G, pb, J, cov, s2, free, settings)
    raw = raw_residuals(theta, pb)
    summaries = tuple(_trial_summary(d, rk, timing, k) for k, (d, rk) in enumerate(zip(pb.trials, raw)))
    summaries, status, message = _checked(summaries, pb, raw, status, message, settings)
    if status == FitStatus.OK and ident["not_determined"]:
        message += ("; the data do not determine " + ", ".join(ident["not_determined"]) +
                    " individually (their values lean on the priors; fit trials at several speeds)")
    return FitResult(status, message, p, tuple(free), np.asarray(theta), cov, s2, law_cov, ident, summaries,
                     _marker_rmse(pb, raw), _event_stats(raw, pb), settings, tuple(passes), solve_s, pb)
