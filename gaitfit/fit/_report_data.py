"""Compact per-trial data the report needs beyond the profile (stored in profile.fit["report"]):
cycle averages of observed and fitted points and joint angles over phase bins, residual RMS
over time, and the measured strides."""
from __future__ import annotations

import warnings

import numpy as np

from gaitfit.fit._init import observed_angles, stride_points
from gaitfit.fit._residuals import predict_points, trial_phase

N_BINS = 40
TIME_STEP_S = 0.2


def _binned(phase, values):
    """[bin, ...] mean of values (NaN ignored) per phase bin of frac(phase)."""
    b = np.floor(np.mod(phase, 1.0) * N_BINS).astype(int)
    out = np.full((N_BINS,) + values.shape[1:], np.nan)
    for k in range(N_BINS):
        sel = values[b == k]
        if sel.size:   # a point never seen in this bin (a hidden far-side landmark) stays NaN, written as null
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                out[k] = np.nanmean(sel, axis=0)
    return out


def _clean(x):
    return np.where(np.isfinite(x), np.round(x, 6), None).tolist()


def _observed_binned(d, phase, sides=("R", "L")) -> dict:
    """joint -> [bin] mean observed angle (deg) over the phase of the right-side profile (a left
    sample at phase + 1/2: on its own leg's phase when only the left is asked)."""
    return {j: _binned(np.mod(ph, 1.0), np.rad2deg(np.angle(np.exp(1j * a))))
            for j, (ph, a) in observed_angles(d, phase, sides).items()}


def trial_report(result, k: int) -> dict:
    pb, p = result.problem, result.params
    d = pb.trials[k]
    phase, _ = trial_phase(p, k, d, pb)
    phase = np.asarray(phase)
    pred = np.asarray(predict_points(p, k, d, pb, phase))
    obs = np.where(np.asarray(d.valid)[..., None] > 0, np.asarray(d.obs_m), np.nan)
    angles = _observed_binned(d, phase)
    by_side = {name: _observed_binned(d, phase, (side,)) for name, side in (("right", "R"), ("left", "L"))}
    t = np.asarray(d.t_s)
    err = np.linalg.norm(np.asarray(result.raw[k]["markers"]), axis=2)
    err = np.where(np.asarray(d.valid) > 0, err, np.nan)
    step = max(1, int(round(TIME_STEP_S / float(np.median(np.diff(t))))))
    n = (t.size // step) * step
    with np.errstate(all="ignore"):
        rms_t = np.sqrt(np.nanmean(err[:n].reshape(-1, step, err.shape[1]) ** 2, axis=(1, 2)))
    rows = stride_points(d)
    return {"name": d.name, "points": list(d.points), "phase_bins": N_BINS,
            "observed_xy_m": _clean(_binned(phase, obs)), "fitted_xy_m": _clean(_binned(phase, pred)),
            "observed_angle_deg": {j: _clean(v) for j, v in angles.items()},
            "observed_angle_deg_by_side": {s: {j: _clean(v) for j, v in a.items() if j != "trunk_lean"}
                                           for s, a in by_side.items()},   # each leg on its own phase
            "residual_time_s": _clean(t[:n:step] + 0.5 * step * float(np.median(np.diff(t)))),
            "residual_rms_m": _clean(rms_t),
            "strides": {"speed_mps": _clean(rows[:, 0]), "cycle_time_s": _clean(rows[:, 1]),
                        "support_time_s": _clean(rows[:, 2])}}


def report_data(result) -> dict:
    return {"trials": [trial_report(result, k) for k in range(len(result.problem.trials))]}
