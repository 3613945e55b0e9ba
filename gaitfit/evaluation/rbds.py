"""Real data: the joint fit of one runner's three belt speeds (the RBDS layout: RBDS0041runT252.txt
with its forces, T352, T452 and a static trial), and speed hold-out predictions.

`table` puts, per speed, the fitted laws' cycle, support and flight times and stride length next to
the measured means (forces where the trial has them, foot markers otherwise), the paper's
coefficients' errors on the same strides (gaitfit.model.laws, eq 1-4) and per-point marker RMSE;
`holdout` fits some speeds and predicts another's. bench/eval_rbds.py prints these (docs/fit.md).
"""
from __future__ import annotations

from pathlib import Path
from gaitfit.intake.markers import load_markers
import dataclasses
from gaitfit.fit import fit, trial_data
from gaitfit.fit import settings_from_dict
from gaitfit.fit.internal import measured as _measured
from gaitfit.intake.trials import load_fit_config
from gaitfit.intake.trials import load_trial
from gaitfit.model.laws import GaitLaws, gait_timing

SPEEDS = ("252", "352", "452")
KEYS = ("cycle_time_s", "support_time_s", "flight_time_s", "stride_length_m")
FIT_CONFIG = Path(__file__).resolve().parents[2] / "configs" / "fit.toml"


def load(data: Path, speeds=SPEEDS) -> dict:
    """Speed code -> (Trial, event method) for RBDS0041runT<code>.txt, forces attached where present."""
    static = load_markers(data / "RBDS0041static.txt")
    out = {}
    for s in speeds:
        spec = str(data / f"RBDS0041runT{s}.txt")
        if (data / f"RBDS0041runT{s}forces.txt").exists():
            spec += f",forces={data / f'RBDS0041runT{s}forces.txt'}"
        out[s] = load_trial(spec, static=static)
    return out


def settings(config: Path = FIT_CONFIG, **overrides):
    """The lab-trial fit settings (configs/fit.toml), with keyword overrides."""
    return settings_from_dict({**load_fit_config(config), **overrides})


def table(res, methods) -> list[dict]:
    """Per fitted trial: measured means, the fit's and the paper's predictions and errors, marker RMSE."""
    rows = []
    for t, method in zip(res.trials, methods):
        v, m = t["measured"]["speed_mps"], t["measured"]
        p = res.predict(v)
        paper = gait_timing(GaitLaws(normalization=res.laws.normalization), v, res.body, validate=False)
        row = {"trial": t["name"], "speed_mps": v, "events": method, "marker_rmse_m": t["marker_rmse_all_m"],
               "marker_rmse_per_point_m": t["marker_rmse_m"]}
        for k in KEYS:
            row[k] = {"measured": m[k], "fit": p[k], "fit_ci95": p[f"{k}_ci95"], "fit_error": p[k] - m[k],
                      "paper": float(getattr(paper, k)), "paper_error": float(getattr(paper, k)) - m[k]}
        rows.append(row)
    return rows


def holdout(loaded, fit_on, predict, s) -> dict:
    """Fit the speeds `fit_on`, predict the trial `predict`'s measured means (error in %)."""
    res = fit([loaded[k][0] for k in fit_on], s)
    d = trial_data(loaded[predict][0], fit_rate_hz=s.fit_rate_hz, pulse_speed_window_s=s.pulse_speed_window_s)
    m = _measured(d)
    p = res.predict(m["speed_mps"])
    return {"fit_on": fit_on, "predict": predict, "status": res.status, "speed_mps": m["speed_mps"],
            **{k: {"measured": m[k], "predicted": p[k], "ci95": p[f"{k}_ci95"],
                   "error_pct": 100 * (p[k] - m[k]) / m[k]} for k in KEYS}}


def load_cut(data: Path, seconds: float | None) -> dict:
    """`load`'s trials without their event methods, optionally cut to the first S seconds."""
    out = {}
    for s, (trial, _) in load(data).items():
        if seconds:
            t0 = float(trial.tracks.times_s[0])
            trial = dataclasses.replace(trial, tracks=trial.tracks.slice_time(t0, t0 + seconds))
        out[s] = trial
    return out
