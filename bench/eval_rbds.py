"""Real data: joint fit of the shared dataset's three speeds, and speed hold-out predictions.

Prints, per speed, the fitted laws' cycle, support and flight times and stride length next
to the measured means (forces at 2.5 m/s, foot markers at 3.5 and 4.5 m/s), the paper's
coefficients' errors on the same strides, and per-point marker RMSE; then fits 2.5 + 4.5
and predicts 3.5, and fits two speeds to extrapolate to the third.
Run: .venv/bin/python bench/eval_rbds.py [--data ../shared/data/rbds] [--json out/rbds_eval.json]
"""
from __future__ import annotations

import argparse
import json
import time
import warnings
from pathlib import Path


SPEEDS = ("252", "352", "452")
KEYS = ("cycle_time_s", "support_time_s", "flight_time_s", "stride_length_m")


def load(data: Path):
    from gaitfit.intake.trials import load_trial
    from gaitfit.intake.markers import load_markers
    static = load_markers(data / "RBDS0041static.txt")
    out = {}
    for s in SPEEDS:
        spec = str(data / f"RBDS0041runT{s}.txt")
        if (data / f"RBDS0041runT{s}forces.txt").exists():
            spec += f",forces={data / f'RBDS0041runT{s}forces.txt'}"
        out[s] = load_trial(spec, static=static)
    return out


def settings():
    from gaitfit.intake.trials import load_fit_config
    from gaitfit.fit import settings_from_dict
    return settings_from_dict(load_fit_config(Path(__file__).resolve().parents[1] / "configs" / "fit.toml"))


def table(res, methods):
    from gaitfit.model.laws import GaitLaws, gait_timing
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


def print_table(rows):
    print(f"{'trial':18s} {'v':>4s} {'events':7s} | " + " | ".join(f"{k:>30s}" for k in KEYS) + " | marker RMSE")
    for r in rows:
        cells = []
        for k in KEYS:
            c = r[k]
            unit = 1000 if k != "cycle_time_s" and k != "stride_length_m" else 100 / c["measured"]
            lab = "ms" if unit == 1000 else "%"
            cells.append(f"meas {c['measured']:.3f} fit {c['fit_error'] * unit:+6.1f}{lab} paper {c['paper_error'] * unit:+7.1f}{lab}")
        print(f"{r['trial']:18s} {r['speed_mps']:4.1f} {r['events']:7s} | " + " | ".join(cells) + f" | {1000 * r['marker_rmse_m']:.1f} mm")


def holdout(loaded, fit_on, predict, s):
    from gaitfit.fit import fit
    res = fit([loaded[k][0] for k in fit_on], s)
    from gaitfit.fit import trial_data
    from gaitfit.fit.internal import measured as _measured
    d = trial_data(loaded[predict][0], fit_rate_hz=s.fit_rate_hz, pulse_speed_window_s=s.pulse_speed_window_s)
    m = _measured(d)
    p = res.predict(m["speed_mps"])
    return {"fit_on": fit_on, "predict": predict, "status": res.status, "speed_mps": m["speed_mps"],
            **{k: {"measured": m[k], "predicted": p[k], "ci95": p[f"{k}_ci95"],
                   "error_pct": 100 * (p[k] - m[k]) / m[k]} for k in KEYS}}


def main():
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=str(Path(__file__).resolve().parents[2] / "shared" / "data" / "rbds"))
    ap.add_argument("--json")
    ap.add_argument("--skip-holdout", action="store_true")
    args = ap.parse_args()
    from gaitfit.fit import fit
    s = settings()
    loaded = load(Path(args.data))
    t0 = time.perf_counter()
    res = fit([loaded[k][0] for k in SPEEDS], s)
    print(f"joint fit of {len(SPEEDS)} speeds: {res.status} ({res.message}); {time.perf_counter() - t0:.0f} s; "
          f"normalisation {res.laws.normalization}")
    print("laws: " + ", ".join(f"{k} {v:.4f} [{res.ci95()[k][0]:.4f}, {res.ci95()[k][1]:.4f}]"
                               for k, v in zip(res.ci95(), res.law_values())))
    rows = table(res, [loaded[k][1] for k in SPEEDS])
    print_table(rows)
    print("per-point RMSE (mm): " + ", ".join(f"{k} {1000 * v:.1f}" for k, v in sorted(res.marker_rmse_m.items(), key=lambda kv: -kv[1])))
    out = {"joint": {"status": res.status, "message": res.message, "rows": rows,
                     "laws": dict(zip(res.ci95(), res.law_values().tolist())), "ci95": res.ci95()}}
    if not args.skip_holdout:
        out["holdout"] = []
        for fit_on, pred in ((("252", "452"), "352"), (("252", "352"), "452")):
            h = holdout(loaded, fit_on, pred, s)
            out["holdout"].append(h)
            print(f"fit {'+'.join(fit_on)} -> predict {pred}: " + ", ".join(
                f"{k} {h[k]['predicted']:.3f} vs {h[k]['measured']:.3f} ({h[k]['error_pct']:+.1f}%)" for k in KEYS))
    if args.json:
        from gaitfit.fit import json_safe
        from gaitfit.atomic import write_atomic
        write_atomic(args.json, json.dumps(json_safe(out), indent=1) + "\n")


if __name__ == "__main__":
    main()
