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
import warnings
from pathlib import Path

from gaitfit.evaluation.law_forms import HOLDOUTS, compare_form, holdout, load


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
