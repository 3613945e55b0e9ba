"""Foot sliding of a fitted profile replayed from pulses (not a test).

A stance foot should not slide on the belt. This replays profiles from constant-speed pulse
logs (delta_s 1 cm) at 2.5, 3.5 and 4.5 m/s without pinning and prints, per stance, in "lt" and
"exact" modes, mean and max of two measures (gaitfit.runtime.metrics.FootSlide), both in the
belt frame:
  contact  the point on the belt (gaitfit.model.contact.contact_point_slide_m: the heel carried down to
           the sole, then the toe, each while it is the lower one): the measure the sliding target
           is judged by. A real foot rolls over its heel and then its forefoot; rolling moves the
           contact point from one to the other without sliding.
  midpoint the range of the sole midpoint's x: it counts that roll as sliding (the runner's own
           lab markers "slide" 6.9-7.3 cm per contact by it), kept for comparison with older figures.
--lab prints both measures on the shared runner's own heel and toe markers inside its measured
contacts: the reference a real, non-sliding foot gives.

The runtime replays a profile's speed slope (RunnerProfile.speed_slope, gaitfit.model.motion.speed_pose),
as the fit defines it. --fit-rbds fits the shared runner first (configs/fit.toml; the first S
seconds of each trial; --fit-rate, --stance-sd and --harmonics replace the config's keys) and
prints the fit's marker RMSE with the sliding; --save keeps that profile.
Run: .venv/bin/python bench/bench_sliding.py PROFILE.json [...]
     .venv/bin/python bench/bench_sliding.py --fit-rbds --seconds 8 --fit-rate 25 [--stance-sd 0.03 --harmonics 6]
         [--gearing speed] [--fit-on 252,452] [--save P.json]
     .venv/bin/python bench/bench_sliding.py --lab [--seconds 8]
     .venv/bin/python bench/bench_sliding.py P.json --replay-speeds 3,4   (between the fitted speeds)
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path


from gaitfit.evaluation.sliding import DURATION_S, MEASURES, SPEEDS_MPS, cycle_error, rbds_settings
from gaitfit.evaluation.sliding import fit_rbds as _fit
from gaitfit.evaluation.sliding import lab_sliding as _lab_sliding
from gaitfit.evaluation.sliding import sliding

RBDS = Path(__file__).resolve().parents[2] / "shared" / "data" / "rbds"


def _print_measures(indent, per_speed):
    for m in MEASURES:
        print(f"{indent}{m:8s} " + "; ".join(f"{v} m/s: mean {100 * r[m]['mean_m']:5.2f} cm, max {100 * r[m]['max_m']:5.2f} cm "
                                           f"({r[m]['stances']})" for v, r in per_speed.items()))


def lab_sliding(seconds) -> dict:
    return _lab_sliding(RBDS, seconds)


def print_sliding(label, profile, speeds=SPEEDS_MPS):
    rmse = profile.fit.get("marker_rmse_all_m")
    head = f"{label:34s}" + (f" marker RMSE {1000 * rmse:5.2f} mm" if rmse is not None else "")
    print(head)
    for mode in ("lt", "exact"):
        print(f"  {mode}:")
        _print_measures("    ", sliding(profile, mode, speeds))


def fit_rbds(seconds, fit_rate_hz, stance_sd_mps, n_harmonics=None, fit_on=None, gearing=None):
    """The shared runner's joint three-speed fit as a profile (and the fit's step counts)."""
    import warnings
    from gaitfit.fit import result_to_profile
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    s = rbds_settings(fit_rate_hz, stance_sd_mps, n_harmonics, gearing)   # configs/fit.toml; an argument replaces its key
    res = _fit(RBDS, seconds, s, fit_on)
    print(f"fit ({s.n_harmonics} harmonics, stance_sd_mps {s.stance_sd_mps:g}, {s.fit_rate_hz:g} Hz): {res.status}, "
          f"{[q.summary()['steps'] for q in res.passes]} LM steps per pass, "
          f"marker RMSE per trial {[round(1000 * t['marker_rmse_all_m'], 2) for t in res.trials]} mm")
    print("eq 1-2 cycle time error (fit - measured mean) per trial: " + ", ".join(
        f"{t['measured']['speed_mps']:.2f} m/s {100 * cycle_error(res, t):+.2f} %" for t in res.trials))
    return result_to_profile(res, name="shared runner")


def main():
    from gaitfit.model.motion import SLOPE_GEARINGS
    ap = argparse.ArgumentParser()
    ap.add_argument("profiles", nargs="*")
    ap.add_argument("--fit-rbds", action="store_true", help="fit the shared runner first")
    ap.add_argument("--seconds", type=float, default=0.0, help="with --fit-rbds: the first S s of each trial (0: all)")
    ap.add_argument("--fit-rate", type=float, help="with --fit-rbds: marker frames at this rate (Hz; default "
                    "configs/fit.toml's)")
    ap.add_argument("--stance-sd", type=float, help="with --fit-rbds: stance_sd_mps (0: no stance term; default "
                    "configs/fit.toml's)")
    ap.add_argument("--harmonics", type=int, default=0, help="with --fit-rbds: n_harmonics (0: configs/fit.toml's)")
    ap.add_argument("--gearing", choices=SLOPE_GEARINGS,
                    help="with --fit-rbds: speed_slope_gearing (default configs/fit.toml's)")
    ap.add_argument("--save", help="with --fit-rbds: write the fitted profile here")
    ap.add_argument("--fit-on", help="with --fit-rbds: the trials to fit, e.g. 252,452 (the replay at 3.5 m/s is then "
                                     "out of sample); default all three")
    ap.add_argument("--lab", action="store_true", help="both measures on the shared runner's own markers")
    ap.add_argument("--replay-speeds", help="replay at these belt speeds (m/s, e.g. 3,4: between the fitted ones); "
                                            "default 2.5,3.5,4.5")
    args = ap.parse_args()
    speeds = tuple(float(v) for v in args.replay_speeds.split(",")) if args.replay_speeds else SPEEDS_MPS
    from gaitfit.io.profile_file import load_profile, save_profile
    if args.lab:
        span = f"first {args.seconds:g} s" if args.seconds else "whole trials"
        print(f"the shared runner's own heel and toe markers, per measured contact ({span}):")
        _print_measures("    ", lab_sliding(args.seconds))
    print(f"slide per stance, belt frame, no pinning, {DURATION_S:g} s at each speed, 120 fps:")
    if args.fit_rbds:
        fit_on = args.fit_on.split(",") if args.fit_on else None
        prof = fit_rbds(args.seconds, args.fit_rate, args.stance_sd, args.harmonics, fit_on, args.gearing)
        if args.save:
            save_profile(args.save, prof)
        label = "shared runner, configs/fit.toml" + (f", stance SD {args.stance_sd:g}" if args.stance_sd is not None else "") + \
            (f", {args.harmonics} harmonics" if args.harmonics else "") + (f", {args.fit_rate:g} Hz" if args.fit_rate else "") + \
            (f", geared by {args.gearing}" if args.gearing else "")
        print_sliding(label + (f", fit on {args.fit_on}" if args.fit_on else ""), prof, speeds)
    for path in map(Path, args.profiles):
        print_sliding(path.name, load_profile(path), speeds)
        print(json.dumps({"profile": str(path)}))


if __name__ == "__main__":
    main()
