"""FitResult -> RunnerProfile (fit quality, intervals, report data in .fit) and the --json dict."""
from __future__ import annotations

import numpy as np

from gaitfit import __version__
from gaitfit.model.motion import SpeedSlope
from gaitfit.model.profile import RunnerProfile
from gaitfit.fit._params import slope_of
from gaitfit.io.profile_checks import FIT_FORMAT_VERSION
from gaitfit.fit._residuals import gearing_of
from gaitfit.fit._compare import compare_normalizations
from gaitfit.fit._report_data import report_data
from gaitfit.fit._select import information_criteria
from gaitfit.fit._sides import side_report



def _laws_json(result) -> dict:
    ci = result.ci95()
    out = dict(zip(result.law_names(), result.law_values().tolist()))
    out["normalization"] = result.laws.normalization
    out["forms"] = result.laws.form_names()
    out["ci95"] = ci
    out |= {f"{k}_ci95": ci[k] for k in result.law_names()}
    return out


def fit_json(result) -> dict:
    """What `gaitfit fit --json` prints."""
    trials = []
    for t in result.trials:
        trials.append({"name": t["name"], "predicted": result.predict(t["predicted"]["speed_mps"]),
                       "measured": t["measured"], "marker_rmse_m": t["marker_rmse_all_m"],
                       "marker_rmse_split_m": t.get("marker_rmse_split_m"),
                       "marker_rmse_per_point_m": t["marker_rmse_m"], "strike_wander": t["strike_wander"],
                       "pose_misfit_m": t["pose_misfit_m"], "events_vouched": t.get("events_vouched", True),
                       "events_caveat": t.get("events_caveat", "")})
    allr = [t["marker_rmse_all_m"] ** 2 * t["n_frames"] for t in result.trials]
    return json_safe({"status": str(result.status), "message": result.message,
            "timing_vouched": all(t["events_vouched"] for t in trials), "laws": _laws_json(result),
            "identifiability": {"not_determined": result.identifiability["not_determined"],
                                "determined": result.identifiability["determined"]},
            "trials": trials,
            "marker_rmse_m": float(np.sqrt(sum(allr) / sum(t["n_frames"] for t in result.trials))),
            "marker_rmse_per_point_m": result.marker_rmse_m, "event_errors_s": result.event_errors_s,
            "solve_s": result.solve_s})


def frozen_parameters(result) -> list[str]:
    from gaitfit.fit._params import param_names
    all_names = param_names(result.params, [d.name for d in result.problem.trials])
    free = set(result.free_names)
    skip = ("angle_slope", "root_slope", ".clock", ".drift", "cadence_eps", "position_drift",
            "angle_delta", "delta_slope", "length_delta")     # frozen by the settings (sides), not unobserved
    out = []
    for n in all_names:
        if n in free or any(s in n for s in skip):
            continue
        g = ".".join(n.split(".")[:2]) + " (all coefficients)" if n.startswith("angle.") else n
        if g not in out:
            out.append(g)
    return out


def json_safe(obj):
    """Plain JSON types with NaN/inf as None (profile files are strict JSON)."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    return obj


def result_to_profile(result, *, name="runner", inputs=(), event_methods=(), law_form_comparison=None,
                      timing_form_choice=None) -> RunnerProfile:
    """The profile file's content: laws, skeleton, profile at the reference speed, fit, provenance.
    law_form_comparison, timing_form_choice: what gaitfit.fit.fit_choosing_forms returned beside the
    result (stored in fit when given)."""
    j = fit_json(result)
    s = result.settings
    p = result.params
    fit = {"fit_format_version": FIT_FORMAT_VERSION, "status": str(result.status), "message": result.message,
           "timing_vouched": j["timing_vouched"],
           "normalization": result.laws.normalization, "ci95": result.ci95(), "se": result.se(),
           "correlation": result.correlation().tolist(), "identifiability": result.identifiability,
           "marker_rmse_m": result.marker_rmse_m, "marker_rmse_all_m": j["marker_rmse_m"],
           "event_errors_s": result.event_errors_s, "trials": j["trials"],
           "body": {"leg_length_m": float(result.body.leg_length_m), "height_m": float(result.body.height_m)},
           "reference_speed_mps": float(result.problem.v_ref_mps),
           "frozen": frozen_parameters(result), "event_methods": list(event_methods),
           "residual_sd": float(np.sqrt(result.s2)), "solve_s": result.solve_s,
           "passes": [q.summary() for q in result.passes], "report": report_data(result),
           "normalization_comparison": compare_normalizations(result),
           "law_forms": result.laws.form_names(), "information_criteria": information_criteria(result)}
    fit["sides"] = {"model": "symmetric" if result.symmetric else "asymmetric", "features": side_report(result)}
    if result.side_choice is not None:
        fit["sides"]["choice"] = result.side_choice
    if law_form_comparison is not None:
        fit["law_form_comparison"] = law_form_comparison
    if timing_form_choice is not None:
        fit["timing_form_choice"] = timing_form_choice.to_dict()
    if s.speed_dependent_profile:
        fit["profile_slope_per_mps"] = {"angle_coef_deg": np.rad2deg(np.asarray(p.angle_slope_rad)).tolist(),
                                        "root_coef_m": np.asarray(p.root_slope_m).tolist()}
        if not result.symmetric:
            fit["profile_slope_per_mps"]["side_delta_deg"] = np.rad2deg(np.asarray(p.delta_slope_rad)).tolist()
    prov = {"gaitfit_version": __version__, "inputs": list(inputs), "settings": s.to_dict(),
            "solver": "optimistix.LevenbergMarquardt (normal equations, Cholesky), float64"}
    speeds = [t["measured"]["speed_mps"] for t in result.trials]
    gearing = gearing_of(p) if result.problem.slope_gearing == "stride_length" else None   # the profile's own eq 1
    slope = SpeedSlope(slope_of(p, result.symmetric), float(result.problem.v_ref_mps), min(speeds), max(speeds), gearing) \
        if s.speed_dependent_profile else None
    return RunnerProfile(result.laws, result.skeleton, result.profile, name=name, fit=json_safe(fit),
                         provenance=json_safe(prov), speed_slope=slope)
