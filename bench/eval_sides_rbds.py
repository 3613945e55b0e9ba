"""Each leg on the shared runner: the fitted profile's per-side features against the lab's way.

Fits the three speeds with configs/fit.toml and sides = "auto" (both models, AIC), then per
side and speed compares the replayed profile's features (gaitfit.model.pose_features at the
trial's speed, the runtime's pose) with the same features computed the lab's way from the
markers themselves: joint centres as the marker set gives them (hip by Harrington et al. 2007,
knee and ankle at the epicondyle and malleolus midpoints, carried by the segment clusters),
knee flexion as the 3D angle of the thigh (hip-knee) and shank (knee-ankle) long axes, ankle
as the angle of the shank and the foot's heel-toe axis, foot strike angle as the heel-toe
axis's sagittal angle at strike against mid-stance (Altman & Davis 2012); each stride of a
foot from its strike to its next, on its own cycle, and the strides' mean curve.
In-sample: the shared runner is the development set. Run:
    .venv/bin/python bench/eval_sides_rbds.py [--data ../shared/data/rbds] [--json out/sides_rbds.json]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import eval_rbds  # noqa: E402

N = 100          # phase samples per stride


def _angle(u, v):
    cos = np.sum(u * v, axis=-1) / (np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1))
    return np.rad2deg(np.arccos(np.clip(cos, -1, 1)))


def _lab_curves(trial, side: str):
    """(phase, knee, ankle, foot axis deg [stride, N], duty per stride) of one foot's strides."""
    tr = trial.tracks
    t = np.asarray(tr.times_s)
    P = lambda n: np.asarray(tr.positions_m)[:, tr.index(f"{side}.{n}")]
    hip, knee, ankle, heel, toe = (P(n) for n in ("hip", "knee", "ankle", "heel", "toe"))
    k = _angle(knee - hip, ankle - knee)
    a = _angle(knee - ankle, toe - heel)
    f = np.rad2deg(np.arctan2((toe - heel)[:, 1], (toe - heel)[:, 0]))
    ev = trial.events[side]
    s, o = np.asarray(ev["strike_s"]), np.asarray(ev["toe_off_s"])
    rows, duty = [], []
    for i in range(s.size - 1):
        if not (t[0] <= s[i] and s[i + 1] <= t[-1]):
            continue
        off = o[(o > s[i]) & (o < s[i + 1])]
        if off.size != 1:
            continue
        tt = s[i] + (s[i + 1] - s[i]) * np.arange(N) / N
        rows.append([np.interp(tt, t, x) for x in (k, a, f)])
        duty.append((off[0] - s[i]) / (s[i + 1] - s[i]))
    return np.asarray(rows), np.asarray(duty)


def lab_features(trial, side: str) -> dict:
    """The features of the strides' mean curves, the lab's way (module docstring)."""
    rows, duty = _lab_curves(trial, side)
    knee, ankle, foot = (np.nanmean(rows[:, j], axis=0) for j in range(3))
    d = float(np.mean(duty))
    ph = np.arange(N) / N
    st, load = ph < d, (ph >= 0.08) & (ph <= 0.22)
    return {"knee_strike_deg": knee[0], "knee_stance_peak_deg": knee[st].max(),
            "knee_loading_mean_deg": knee[load].mean(), "knee_swing_peak_deg": knee[~st].max(),
            "ankle_stance_excursion_deg": float(np.ptp(ankle[st])),
            "foot_strike_angle_deg": foot[0] - float(np.interp(d / 2, ph, foot)), "strides": len(rows)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=str(Path(__file__).resolve().parents[2] / "shared" / "data" / "rbds"))
    ap.add_argument("--sides", default="auto")
    ap.add_argument("--json")
    a = ap.parse_args()
    from gaitfit.fit import fit_choosing_forms
    from gaitfit.fit import side_report
    from gaitfit.model.pose_features import SIDE_FEATURES
    loaded = eval_rbds.load(Path(a.data))
    trials = [loaded[k][0] for k in eval_rbds.SPEEDS]
    t0 = time.perf_counter()
    res = fit_choosing_forms(trials, dataclasses.replace(eval_rbds.settings(), sides=a.sides))[0]
    print(f"fit {time.perf_counter() - t0:.0f} s (loaded machine), status {res.status}, model "
          f"{'symmetric' if res.symmetric else 'asymmetric'}; choice {json.dumps(res.side_choice, default=str)[:400]}")
    out = []
    for trial, rep, summ in zip(trials, side_report(res), res.trials):
        for side, S in (("right", "R"), ("left", "L")):
            lab = lab_features(trial, S)
            row = {"trial": rep["name"], "speed_mps": rep["speed_mps"], "side": side, "strides": lab["strides"],
                   **{k: {"fit": rep[side][k]["value"], "fit_ci95": rep[side][k]["ci95"], "lab": float(lab[k]),
                          "error": rep[side][k]["value"] - float(lab[k])} for k in SIDE_FEATURES}}
            out.append(row)
        sp = summ["marker_rmse_split_m"]
        print(f"{rep['name']}: marker RMSE {1000 * sp['total_m']:.1f} mm = mean cycle {1000 * sp['mean_cycle_m']:.1f}"
              f" + stride to stride {1000 * sp['stride_to_stride_m']:.1f} mm (in squares)")
    print(f"{'trial':16s} {'side':5s} " + " ".join(f"{k[:-4]:>22s}" for k in SIDE_FEATURES) + "   (fit / lab / error, deg)")
    for r in out:
        print(f"{r['trial']:16s} {r['side']:5s} " + " ".join(
            f"{r[k]['fit']:6.1f}/{r[k]['lab']:6.1f}/{r[k]['error']:+5.1f}" for k in SIDE_FEATURES))
    for i in range(0, len(out), 2):
        r, l = out[i], out[i + 1]
        print(f"{r['trial']:16s} R-L  " + " ".join(
            f"{r[k]['fit'] - l[k]['fit']:6.1f}/{r[k]['lab'] - l[k]['lab']:6.1f}/"
            f"{(r[k]['fit'] - l[k]['fit']) - (r[k]['lab'] - l[k]['lab']):+5.1f}" for k in SIDE_FEATURES))
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps({"rows": out, "side_choice": res.side_choice,
                                            "rmse_split_m": [t["marker_rmse_split_m"] for t in res.trials]},
                                           indent=1, default=str))


if __name__ == "__main__":
    main()
