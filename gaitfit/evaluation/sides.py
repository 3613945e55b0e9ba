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
In-sample: the shared runner is the development set. bench/eval_sides_rbds.py fits and prints.
"""
from __future__ import annotations

import numpy as np
from gaitfit.atomic import save_figure
from gaitfit.plots.report import side_curves
from gaitfit.fit import side_report
from gaitfit.model.pose_features import SIDE_FEATURES

N = 100          # phase samples per stride


def _angle(u, v):
    cos = np.sum(u * v, axis=-1) / (np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1))
    return np.rad2deg(np.arccos(np.clip(cos, -1, 1)))


def lab_curves(trial, side: str):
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
    rows, duty = lab_curves(trial, side)
    knee, ankle, foot = (np.nanmean(rows[:, j], axis=0) for j in range(3))
    d = float(np.mean(duty))
    ph = np.arange(N) / N
    st, load = ph < d, (ph >= 0.08) & (ph <= 0.22)
    return {"knee_strike_deg": knee[0], "knee_stance_peak_deg": knee[st].max(),
            "knee_loading_mean_deg": knee[load].mean(), "knee_swing_peak_deg": knee[~st].max(),
            "ankle_stance_excursion_deg": float(np.ptp(ankle[st])),
            "foot_strike_angle_deg": foot[0] - float(np.interp(d / 2, ph, foot)), "strides": len(rows)}


def figure(profile, trials, path):
    """Knee and ankle per side and speed: the replayed profile (lines) and the lab's strides' mean (dots)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for i, (trial, t) in enumerate(zip(trials, profile.fit["trials"])):
        v = t["measured"]["speed_mps"]
        phase, curves = side_curves(profile, v)
        for c, (side, S) in enumerate((("right", "R"), ("left", "L"))):
            rows, _ = lab_curves(trial, S)
            lab = np.nanmean(rows, axis=0)
            for r, (j, k) in enumerate((("knee", 0), ("ankle", 1))):
                ax = axes[r, c]
                fitted = curves[j][c]
                ax.plot(phase, fitted, "-", color=f"C{i}", label=f"{v:.1f} m/s fitted")
                # ankle: the lab's shank-foot angle falls as the ankle dorsiflexes (gaitfit's rises); its
                # excursion only (the heel-toe axis is not the model's ankle-toe link)
                y = lab[k] if j == "knee" else np.mean(fitted[:-1]) + np.mean(lab[k]) - lab[k]
                ax.plot(np.arange(N) / N, y, ".", ms=3, color=f"C{i}", label=f"{v:.1f} m/s lab")
                ax.set_title(f"{side} {j}" + (" (lab curve shifted to the fit's mean)" if j == "ankle" else ""))
                ax.set_ylabel(f"{j} [deg]")
    for ax in axes[1]:
        ax.set_xlabel("phase of that leg (0 = its strike)")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)


def feature_rows(trials, res) -> list[dict]:
    """Per trial and side: the fitted profile's features (gaitfit.fit.side_report) with intervals,
    the lab's from the markers, and their difference."""
    out = []
    for trial, rep in zip(trials, side_report(res)):
        for side, S in (("right", "R"), ("left", "L")):
            lab = lab_features(trial, S)
            out.append({"trial": rep["name"], "speed_mps": rep["speed_mps"], "side": side, "strides": lab["strides"],
                        **{k: {"fit": rep[side][k]["value"], "fit_ci95": rep[side][k]["ci95"], "lab": float(lab[k]),
                               "error": rep[side][k]["value"] - float(lab[k])} for k in SIDE_FEATURES}})
    return out
