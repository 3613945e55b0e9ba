"""Foot sliding of a fitted profile replayed from pulses (not a test).

A stance foot should move with the belt: in the world frame its sole midpoint stays put
from strike to toe-off. This replays profiles from constant-speed pulse logs (delta_s 1 cm)
at 2.5, 3.5 and 4.5 m/s without pinning and prints the range of the sole midpoint's world x
per stance (gaitfit.runtime.metrics.FootSlide), mean and max, in "lt" and "exact" modes.

The runtime replays a profile's speed slope (RunnerProfile.speed_slope, gaitfit.motion.speed_pose),
as the fit defines it. --fit-rbds fits the shared runner first (configs/fit.toml; the first S
seconds of each trial at a fit rate; optionally with the stance term) and prints the fit's
marker RMSE with the sliding; --save keeps that profile.
Run: .venv/bin/python bench/bench_sliding.py PROFILE.json [...]
     .venv/bin/python bench/bench_sliding.py --fit-rbds --seconds 8 --fit-rate 25 [--stance-sd 0.05] [--save P.json]
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

SPEEDS_MPS = (2.5, 3.5, 4.5)
DELTA_S_M = 0.01
DURATION_S = 8.0


def constant_log(speed_mps: float):
    from gaitfit.pulses import PulseLog
    n = int(DURATION_S * speed_mps / DELTA_S_M)
    return PulseLog(np.arange(n), np.arange(n) * DELTA_S_M / speed_mps, DELTA_S_M, source=f"constant {speed_mps} m/s")


def sliding(profile, mode: str) -> dict:
    """Per speed: stances, mean and max sole-midpoint slide (m), first second excluded."""
    from gaitfit.runtime.render import replay_frames
    out = {}
    for v in SPEEDS_MPS:
        stream, metrics = replay_frames([profile], constant_log(v), mode=mode, fps=120.0, pin_feet=False)
        for _ in stream:
            pass
        st = [s["slide_raw_m"] for s in metrics[0].slide.stances if s["t_start_s"] > 1.0]
        out[v] = {"stances": len(st), "mean_m": float(np.mean(st)), "max_m": float(np.max(st))}
    return out


def print_sliding(label, profile):
    rmse = profile.fit.get("marker_rmse_all_m")
    head = f"{label:34s}" + (f" marker RMSE {1000 * rmse:5.2f} mm" if rmse is not None else "")
    print(head)
    for mode in ("lt", "exact"):
        s = sliding(profile, mode)
        print(f"    {mode:5s} " + "; ".join(f"{v} m/s: mean {100 * r['mean_m']:5.2f} cm, max {100 * r['max_m']:5.2f} cm "
                                            f"({r['stances']} stances)" for v, r in s.items()))


def fit_rbds(seconds, fit_rate_hz, stance_sd_mps):
    """The shared runner's joint three-speed fit as a profile (and the fit's step counts)."""
    import dataclasses
    import sys
    import warnings
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from compare_law_forms import SPEEDS, load
    from eval_rbds import settings
    from gaitfit.fit import fit
    from gaitfit.fit._profile import result_to_profile
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    s = dataclasses.replace(settings(), fit_rate_hz=fit_rate_hz, stance_sd_mps=stance_sd_mps)
    trials = load(Path(__file__).resolve().parents[2] / "shared" / "data" / "rbds", seconds or None)
    res = fit([trials[k] for k in SPEEDS], s)
    print(f"fit: {res.status}, {[q.summary()['steps'] for q in res.passes]} LM steps per pass, "
          f"marker RMSE per trial {[round(1000 * t['marker_rmse_all_m'], 2) for t in res.trials]} mm")
    return result_to_profile(res, name="shared runner")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("profiles", nargs="*")
    ap.add_argument("--fit-rbds", action="store_true", help="fit the shared runner first")
    ap.add_argument("--seconds", type=float, default=0.0, help="with --fit-rbds: the first S s of each trial (0: all)")
    ap.add_argument("--fit-rate", type=float, default=50.0, help="with --fit-rbds: marker frames at this rate (Hz)")
    ap.add_argument("--stance-sd", type=float, default=0.0, help="with --fit-rbds: stance_sd_mps (0: no stance term)")
    ap.add_argument("--save", help="with --fit-rbds: write the fitted profile here")
    args = ap.parse_args()
    from gaitfit.io.profile_file import load_profile, save_profile
    print(f"sole-midpoint slide per stance, world frame, no pinning, {DURATION_S:g} s at each speed, 120 fps:")
    if args.fit_rbds:
        prof = fit_rbds(args.seconds, args.fit_rate, args.stance_sd)
        if args.save:
            save_profile(args.save, prof)
        print_sliding(f"shared runner, stance SD {args.stance_sd:g}", prof)
    for path in map(Path, args.profiles):
        print_sliding(path.name, load_profile(path))
        print(json.dumps({"profile": str(path)}))


if __name__ == "__main__":
    main()
