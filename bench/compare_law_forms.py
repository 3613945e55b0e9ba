"""Eq 1's forms compared on the shared runner: information criteria of the joint three-speed fit,
and hold-out speeds (fit two speeds, predict the third: 2.5 + 4.5 -> 3.5, and each outer
speed from the other two).

The trials can be shortened (--seconds, the first S seconds of each) and subsampled
(--fit-rate) to keep the eight fits short on a small machine; the defaults are the full
trials at the fit settings' rate (configs/fit.toml).
Run: .venv/bin/python bench/compare_law_forms.py [--seconds 12 --fit-rate 25] [--json out/law_forms.json]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time
import warnings
from pathlib import Path

SPEEDS = ("252", "352", "452")
HOLDOUTS = ((("252", "452"), "352"), (("352", "452"), "252"), (("252", "352"), "452"))
KEYS = ("stride_length_m", "cycle_time_s", "support_time_s", "flight_time_s")


def load(data: Path, seconds: float | None):
    """eval_rbds's trials (one loader for the shared runner), optionally cut to the first S seconds."""
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from eval_rbds import load as load_rbds
    out = {}
    for s, (trial, _) in load_rbds(data).items():
        if seconds:
            t0 = float(trial.tracks.times_s[0])
            trial = dataclasses.replace(trial, tracks=trial.tracks.slice_time(t0, t0 + seconds))
        out[s] = trial
    return out


def measured(trial, s):
    from gaitfit.fit import trial_data
    from gaitfit.fit.internal import measured as _measured
    return _measured(trial_data(trial, fit_rate_hz=s.fit_rate_hz, pulse_speed_window_s=s.pulse_speed_window_s))


def holdout(trials, fit_on, predict, s) -> dict:
    from gaitfit.fit import fit
    res = fit([trials[k] for k in fit_on], s)
    m = measured(trials[predict], s)
    p = res.predict(m["speed_mps"])
    return {"fit_on": list(fit_on), "predict": predict, "status": str(res.status),
            **{k: {"measured": m[k], "predicted": p[k], "error_pct": 100 * (p[k] - m[k]) / m[k]} for k in KEYS}}


def compare_form(trials, name, s, holdouts=HOLDOUTS) -> dict:
    from gaitfit.fit import fit, information_criteria
    s = dataclasses.replace(s, law_form=name)
    t0 = time.perf_counter()
    res = fit([trials[k] for k in SPEEDS], s)
    joint = {"status": str(res.status), **information_criteria(res), "seconds": time.perf_counter() - t0,
             "laws": {k: float(v) for k, v in res.laws.coefficients().items()},
             "marker_rmse_m": float(sum(t["marker_rmse_all_m"] ** 2 * t["n_frames"] for t in res.trials)
                                    / sum(t["n_frames"] for t in res.trials)) ** 0.5,
             "stride_error_pct": {t["name"]: 100 * (t["predicted"]["stride_length_m"] / t["measured"]["stride_length_m"] - 1)
                                  for t in res.trials}}
    return {"joint": joint, "holdout": [holdout(trials, f, p, s) for f, p in holdouts]}


def print_rows(out):
    best = min(v["joint"]["aic"] for v in out.values())
    print(f"{'form':12s} {'dAIC':>8s} {'dBIC':>8s} {'k':>4s} {'RMSE mm':>8s} | hold-out stride / cycle error %")
    bbest = min(v["joint"]["bic"] for v in out.values())
    for name, v in out.items():
        j = v["joint"]
        hs = "; ".join(f"{'+'.join(h['fit_on'])}->{h['predict']}: {h['stride_length_m']['error_pct']:+.1f} / "
                       f"{h['cycle_time_s']['error_pct']:+.1f}" for h in v["holdout"])
        print(f"{name:12s} {j['aic'] - best:8.1f} {j['bic'] - bbest:8.1f} {j['k']:4d} {1000 * j['marker_rmse_m']:8.2f} | {hs}")


def main():
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=str(Path(__file__).resolve().parents[2] / "shared" / "data" / "rbds"))
    ap.add_argument("--seconds", type=float, help="use the first S seconds of each trial")
    ap.add_argument("--fit-rate", type=float, help="marker frames subsampled to this rate (Hz)")
    ap.add_argument("--forms", default="power,saturating")
    ap.add_argument("--holdouts", choices=("all", "central", "outer"), default="all",
                    help="central: only 2.5 + 4.5 -> 3.5 m/s; outer: only the outer speeds, and no joint fit "
                         "(each hold-out fit compiles anew)")
    ap.add_argument("--json")
    args = ap.parse_args()
    from gaitfit.fit import settings_from_dict
    from gaitfit.intake.trials import load_fit_config
    s = settings_from_dict(load_fit_config(Path(__file__).resolve().parents[1] / "configs" / "fit.toml"))
    if args.fit_rate:
        s = dataclasses.replace(s, fit_rate_hz=args.fit_rate)
    trials = load(Path(args.data), args.seconds)
    out = {}
    for name in args.forms.split(","):
        if args.holdouts == "outer":
            out[name] = {"holdout": [holdout(trials, f, p, dataclasses.replace(s, law_form=name)) for f, p in HOLDOUTS[1:]]}
            print(name, json.dumps(out[name]["holdout"]), flush=True)
            continue
        out[name] = compare_form(trials, name, s, HOLDOUTS if args.holdouts == "all" else HOLDOUTS[:1])
        print(name, json.dumps(out[name]["joint"]), flush=True)
    if args.holdouts != "outer":
        print_rows(out)
    if args.json:
        from gaitfit.fit import json_safe
        from gaitfit.atomic import write_atomic
        write_atomic(args.json, json.dumps(json_safe({"settings": {"seconds": args.seconds, "fit_rate_hz": s.fit_rate_hz},
                                                      "forms": out}), indent=1) + "\n")


if __name__ == "__main__":
    main()
