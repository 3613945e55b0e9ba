"""The fit report: figures a sports scientist looks at, and a short text summary (matplotlib, Agg).

Reads only the profile: laws, skeleton, profiles and profile.fit (intervals, per-trial
summaries and the compact cycle averages in fit["report"], see gaitfit.fit._report_data).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitfit.atomic import save_figure, write_atomic
from gaitfit.model.angles import PROFILE_JOINTS, range_excess_deg, table1_range_deg
from gaitfit.errors import InputError

FIGURES = ("markers_cycle.png", "joint_angles.png", "laws_vs_speed.png", "residuals_time.png", "marker_rmse.png",
           "sides.png")
SIDE_JOINTS = ("hip", "knee", "ankle")


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _arr(x):
    return np.asarray([np.nan if v is None else v for v in np.ravel(x)], float).reshape(np.shape(x))


def markers_figure(plt, rep):
    trials = rep["trials"]
    fig, axes = plt.subplots(len(trials), 1, figsize=(11, 3.2 * len(trials)), squeeze=False)
    for ax, t in zip(axes[:, 0], trials):
        obs, fit = np.asarray(_arr(t["observed_xy_m"])), np.asarray(_arr(t["fitted_xy_m"]))
        for i, name in enumerate(t["points"]):
            line, = ax.plot(obs[:, i, 0], obs[:, i, 1], ".", ms=3)
            ax.plot(fit[:, i, 0], fit[:, i, 1], "-", color=line.get_color(), lw=1, label=name)
        ax.set_title(f"{t['name']}: cycle-averaged points, measured (dots) vs fitted (lines)")
        ax.set_xlabel("x forward [m]"), ax.set_ylabel("y up [m]"), ax.set_aspect("equal")
        ax.legend(fontsize=6, ncol=2, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)  # off the points
    fig.tight_layout()
    return fig


def _frozen_joints(profile) -> set[str]:
    """Joints whose profile the fit kept at its start (not observed): 'angle.knee (all coefficients)' -> knee."""
    return {f.split(".")[1].split(" ")[0] for f in profile.fit.get("frozen", []) if f.startswith("angle.")}


def angles_figure(plt, profile, rep):
    from gaitfit.model.motion import fourier_basis
    phase = np.linspace(0, 1, 101)
    fitted = np.rad2deg(np.asarray(fourier_basis(phase, profile.profile.n_harmonics)) @ np.asarray(profile.profile.angle_coef_rad).T)
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.6))
    frozen = _frozen_joints(profile)
    for ax, j, col in zip(axes.ravel(), PROFILE_JOINTS, fitted.T):
        if j in frozen:
            ax.plot(phase, col, color="0.5", ls="--", lw=2, label="frozen (not observed; gaitfit's default)")
        else:
            ax.plot(phase, col, "k-", lw=2, label="fitted")
        for t in rep["trials"]:
            obs = t["observed_angle_deg"].get(j)
            if obs is not None:
                ax.plot((np.arange(t["phase_bins"]) + 0.5) / t["phase_bins"], _arr(obs), ".", ms=4, label=t["name"])
        if j != "trunk_lean":
            lo, hi = table1_range_deg(j)
            ax.axhspan(lo, hi, color="g", alpha=0.08, label="Table 1 running range")
        ax.set_title(j), ax.set_xlabel("phase (0 = right strike)"), ax.set_ylabel(f"{j} angle [deg]")
        ax.legend(fontsize=6, loc="best")
    fig.suptitle("joint angles over the stride: measured trial means (dots), fitted profile, Table 1 band")
    fig.tight_layout()
    return fig


LAW_AXES = {"stride_length_m": "stride length [m]", "cycle_time_s": "cycle time [s]",
            "support_time_s": "support time [s]", "flight_time_s": "flight time [s]"}


def laws_figure(plt, profile):
    from gaitfit.model.laws import GaitLaws, gait_timing
    fit = profile.fit
    speeds = [t["predicted"]["speed_mps"] for t in fit["trials"]]
    v = np.linspace(max(1.5, min(speeds) - 1.0), max(speeds) + 1.0, 60)
    body = profile.body
    fitted = gait_timing(profile.laws, v, body, validate=False)
    paper = gait_timing(GaitLaws(normalization=profile.laws.normalization), v, body, validate=False)
    keys = ("stride_length_m", "cycle_time_s", "support_time_s", "flight_time_s")
    nd = profile.fit.get("identifiability", {}).get("not_determined", [])
    label = "fitted" if not nd else f"fitted ({', '.join(nd)} not determined: lean on priors)"
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.2))
    for ax, k in zip(axes, keys):
        ax.plot(v, np.asarray(getattr(fitted, k)), "b-" if not nd else "b:", lw=1.5 if not nd else 2, label=label)
        ax.plot(v, np.asarray(getattr(paper, k)), "r--", label="paper's coefficients")
        for t in fit["trials"]:
            p = t["predicted"]
            ax.errorbar(p["speed_mps"], p[k], yerr=[[p[k] - p[f"{k}_ci95"][0]], [p[f"{k}_ci95"][1] - p[k]]], fmt="bo",
                        ms=4, capsize=6, elinewidth=2, label="fitted at the trial, 95% interval"
                        if t is fit["trials"][0] else None)
            m = t["measured"].get(k)
            if m is not None:
                ax.plot(p["speed_mps"], m, "ks", ms=5, label="measured (mean)" if t is fit["trials"][0] else None)
        ax.set_xlabel("speed [m/s]"), ax.set_ylabel(LAW_AXES[k]), ax.set_title(k)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"eq 1-4, normalisation {profile.laws.normalization!r}: fitted with 95% intervals at the trials"
                 + ("" if not nd else f"; one speed or too few: {', '.join(nd)} not determined by the data"))
    fig.tight_layout()
    return fig


def residuals_figure(plt, rep):
    fig, ax = plt.subplots(figsize=(10, 3.5))
    for t in rep["trials"]:
        ax.plot(_arr(t["residual_time_s"]), 1000 * _arr(t["residual_rms_m"]), label=t["name"])
    ax.set_xlabel("time [s]"), ax.set_ylabel("marker residual RMS [mm]"), ax.legend(fontsize=7)
    ax.set_title("residuals over time (0.2 s bins, all model points)")
    fig.tight_layout()
    return fig


def seen_rmse(fit: dict) -> dict:
    """Marker RMSE per point, without the points never seen (None: a video landmark not tracked)."""
    return {k: v for k, v in (fit.get("marker_rmse_m") or {}).items() if v is not None}


def rmse_figure(plt, rmse):
    names = sorted(rmse, key=rmse.get, reverse=True)
    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.bar(names, [1000 * rmse[n] for n in names])
    ax.axhline(20, color="r", ls="--", label="2 cm (lab IK level)")
    ax.set_ylabel("RMSE [mm]"), ax.set_title("per-point marker RMSE (worst first)"), ax.legend()
    ax.tick_params(axis="x", rotation=60, labelsize=7)
    fig.tight_layout()
    return fig


def side_curves(profile, speed_mps: float, n: int = 101):
    """{joint: (right, left)} in degrees over each leg's own phase (its strike at 0) at a belt speed:
    the replayed profile (the runtime's evaluation, speed slope and each leg's own series included)."""
    from gaitfit.model.skeleton import ANG
    from gaitfit.runtime.model import RuntimeModel
    m = RuntimeModel.from_profile(profile)
    phase = np.linspace(0, 1, n)
    right = np.rad2deg([m.angles_rad(float(p), speed_mps) for p in phase])
    left = np.rad2deg([m.angles_rad(float(p) + 0.5, speed_mps) for p in phase])
    return phase, {j: (right[:, ANG[f"r_{j}"]], left[:, ANG[f"l_{j}"]]) for j in SIDE_JOINTS}


def _observed_sides(axes, rep: dict, color: str):
    """Each leg's measured trial-mean angles (right dots, left crosses; the report data's bins)."""
    obs = rep.get("observed_angle_deg_by_side") or {}
    for side, marker in (("right", "."), ("left", "x")):
        for ax, j in zip(axes, SIDE_JOINTS):
            y = obs.get(side, {}).get(j)
            if y is not None:
                n = len(y)
                ax.plot((np.arange(n) + 0.5) / n, _arr(y), marker, ms=3, color=color, alpha=0.6,
                        label=f"measured {side}" if ax is axes[0] and color == "C0" else None)


def sides_figure(plt, profile):
    """Hip, knee and ankle of each leg (right solid, left dashed) at every trial's own speed, with each
    leg's measured trial means (right dots, left crosses; profiles fitted before these were stored
    have none)."""
    fig, axes = plt.subplots(1, len(SIDE_JOINTS), figsize=(14, 4.2))
    model = profile.fit.get("sides", {}).get("model", "symmetric")
    reps = {r["name"]: r for r in (profile.fit.get("report") or {}).get("trials", [])}
    for i, t in enumerate(profile.fit.get("trials", [])):
        v = t["measured"]["speed_mps"]
        phase, curves = side_curves(profile, v)
        for ax, j in zip(axes, SIDE_JOINTS):
            r, l = curves[j]
            ax.plot(phase, r, "-", color=f"C{i}", label=f"{t['name']} {v:.2f} m/s right")
            ax.plot(phase, l, "--", color=f"C{i}", label=f"{t['name']} left")
        _observed_sides(axes, reps.get(t["name"], {}), f"C{i}")
    for ax, j in zip(axes, SIDE_JOINTS):
        ax.set_title(j), ax.set_xlabel("phase of that leg (0 = its strike)"), ax.set_ylabel(f"{j} angle [deg]")
    axes[0].legend(fontsize=6)
    fig.suptitle(f"each leg at each trial's own speed ({model} model): right solid, left dashed; "
                 f"measured: right dots, left crosses")
    fig.tight_layout()
    return fig


SIDE_TABLE = (("knee_strike_deg", "knee at strike"), ("knee_stance_peak_deg", "knee stance peak"),
              ("knee_loading_mean_deg", "knee 8-22 %"), ("knee_swing_peak_deg", "knee swing peak"),
              ("ankle_stance_excursion_deg", "ankle stance excursion"), ("foot_strike_angle_deg", "foot strike angle"))


def side_lines(profile) -> list[str]:
    """Each leg's features per trial with 95 % intervals, right minus left, the strike pattern,
    and the marker RMSE split (mean cycle / stride to stride)."""
    sides = profile.fit.get("sides")
    if not sides:
        return []
    out = [f"each leg ({sides['model']} model"
           + (f"; AIC {sides['choice']['delta_aic_asymmetric']:+.1f} for the asymmetric" if "choice" in sides else "")
           + "), deg with 95 % intervals:"]
    ci = lambda e: f"{e['value']:6.1f} [{e['ci95'][0]:6.1f}, {e['ci95'][1]:6.1f}]"
    for t in sides["features"]:
        pat = t["foot_strike_pattern"]
        out.append(f"  {t['name']} {t['speed_mps']:.2f} m/s (foot strike: right {pat['right']}, left {pat['left']})")
        for k, label in SIDE_TABLE:
            out.append(f"    {label:24s} R {ci(t['right'][k])}  L {ci(t['left'][k])}  R-L {ci(t['right_minus_left'][k])}")
    for t in profile.fit.get("trials", []):
        sp = t.get("marker_rmse_split_m") or {}
        if sp.get("total_m") is not None:
            out.append(f"  {t['name']}: marker RMSE {1000 * sp['total_m']:.1f} mm = mean cycle "
                       f"{1000 * sp['mean_cycle_m']:.1f} mm + stride to stride {1000 * sp['stride_to_stride_m']:.1f} mm (in squares)")
    return out


def table1_lines(profile) -> list[str]:
    """Where the fitted profile leaves Table 1's running ranges, and by how much (priors, not clamps)."""
    from gaitfit.model.motion import fourier_basis
    phase = np.linspace(0, 1, 200, endpoint=False)
    ang = np.rad2deg(np.asarray(fourier_basis(phase, profile.profile.n_harmonics)) @ np.asarray(profile.profile.angle_coef_rad).T)
    out = ["Table 1 running ranges (gaitfit convention, deg) vs the fitted profile:"]
    for j, col in zip(PROFILE_JOINTS, ang.T):
        if j == "trunk_lean":
            continue
        lo, hi = table1_range_deg(j)
        below, above = range_excess_deg(j, float(col.min()), float(col.max()))
        note = "inside" if below == above == 0 else f"{below:.1f} below, {above:.1f} above"
        out.append(f"  {j:8s} fitted {col.min():6.1f} to {col.max():6.1f}; range {lo:.0f} to {hi:.0f}: {note}")
    return out


def summary_text(profile) -> str:
    fit = profile.fit
    rmse = seen_rmse(fit)
    worst = sorted(rmse, key=rmse.get, reverse=True)[:3]
    lines = [f"gaitfit fit report: {profile.name}", f"status: {fit.get('status')} ({fit.get('message')})",
             f"normalisation: {profile.laws.normalization}", "laws (95% intervals):"]
    for k, (lo, hi) in fit.get("ci95", {}).items():
        lines.append(f"  {k:3s} = {float(profile.laws.coefficients()[k]):.4f}  [{lo:.4f}, {hi:.4f}]")
    nd = fit.get("identifiability", {}).get("not_determined", [])
    lines.append("not determined by the data: " + (", ".join(nd) if nd else "none"))
    f3 = lambda x: "n/a" if x is None else f"{x:.3f}"
    for t in fit.get("trials", []):
        p, m = t["predicted"], t["measured"]
        lines.append(f"  {t['name']}: {p['speed_mps']:.2f} m/s  cycle {f3(p['cycle_time_s'])} s (measured "
                     f"{f3(m['cycle_time_s'])}), support {f3(p['support_time_s'])} s ({f3(m['support_time_s'])}), "
                     f"flight {f3(p['flight_time_s'])} s ({f3(m['flight_time_s'])}), "
                     f"marker RMSE {1000 * t['marker_rmse_m']:.1f} mm")
    lines.append("worst points: " + ", ".join(f"{n} {1000 * rmse[n]:.1f} mm" for n in worst))
    lines.append(f"frozen (not observed): {', '.join(fit.get('frozen', [])) or 'none'}")
    lines += table1_lines(profile)
    lines += side_lines(profile)
    return "\n".join(lines) + "\n"


def report_figures(plt, profile, rep):
    """The report's figures in FIGURES order (matplotlib Figure objects, not yet saved)."""
    yield markers_figure(plt, rep)
    yield angles_figure(plt, profile, rep)
    yield laws_figure(plt, profile)
    yield residuals_figure(plt, rep)
    yield rmse_figure(plt, seen_rmse(profile.fit))
    yield sides_figure(plt, profile)


def write_report(profile, out_dir) -> Path:
    """All figures and summary.txt into out_dir; returns the folder."""
    plt = _plt()
    out = Path(out_dir)
    out.mkdir(exist_ok=True)
    rep = profile.fit.get("report")
    if not rep:
        raise InputError(f"profile {profile.name!r} has no fit report data (fit['report']); refit with gaitfit fit")
    for name, fig in zip(FIGURES, report_figures(plt, profile, rep)):
        save_figure(fig, out / name, dpi=110, bbox_inches="tight")
        plt.close(fig)
    write_atomic(out / "summary.txt", summary_text(profile))
    return out
