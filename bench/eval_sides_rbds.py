"""Each leg on the shared runner: the fitted profile's per-side features against the lab's way.

What it measures and how: gaitfit.evaluation.sides (the library code this script prints).

In-sample: the shared runner is the development set. Run:
    .venv/bin/python bench/eval_sides_rbds.py [--data ../shared/data/rbds] [--json out/sides_rbds.json]

"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

from gaitfit.evaluation.rbds import SPEEDS, load, settings
from gaitfit.evaluation.sides import feature_rows, figure


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=str(Path(__file__).resolve().parents[2] / "shared" / "data" / "rbds"))
    ap.add_argument("--sides", default="auto")
    ap.add_argument("--json")
    ap.add_argument("--stance-sd", type=float, help="the stance term's SD, m/s (0 = without it; default: configs/fit.toml's)")
    ap.add_argument("--profile", help="also write the fitted profile here")
    ap.add_argument("--figure", help="also draw each side's knee and ankle, fitted vs the lab's, into this PNG")
    a = ap.parse_args()
    from gaitfit.fit import fit_choosing_forms
    from gaitfit.fit import side_report
    from gaitfit.model.pose_features import SIDE_FEATURES
    loaded = load(Path(a.data))
    trials = [loaded[k][0] for k in SPEEDS]
    t0 = time.perf_counter()
    s = dataclasses.replace(settings(), sides=a.sides)
    if a.stance_sd is not None:
        s = dataclasses.replace(s, stance_sd_mps=a.stance_sd)
    res = fit_choosing_forms(trials, s)[0]
    print(f"fit {time.perf_counter() - t0:.0f} s (loaded machine), status {res.status}, model "
          f"{'symmetric' if res.symmetric else 'asymmetric'}; choice {json.dumps(res.side_choice, default=str)[:400]}")
    out = feature_rows(trials, res)
    for rep, summ in zip(side_report(res), res.trials):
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
    if a.profile or a.figure:
        from gaitfit.fit import result_to_profile
        profile = result_to_profile(res, name="RBDS0041")
        if a.profile:
            from gaitfit.io.profile_file import save_profile
            save_profile(a.profile, profile)
        if a.figure:
            figure(profile, trials, a.figure)
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps({"rows": out, "side_choice": res.side_choice,
                                            "rmse_split_m": [t["marker_rmse_split_m"] for t in res.trials]},
                                           indent=1, default=str))


if __name__ == "__main__":
    main()
