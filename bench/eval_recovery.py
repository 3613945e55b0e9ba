"""Parameter recovery on simulated runners: coverage of the 95% intervals, joint-angle and length errors.

Per seed: sample_runner(seed), trials at 2.5, 3.5 and 4.5 m/s (pulse logs with the simulator's
jitter, 2 mm marker noise, events with 3 ms noise), one joint fit. Prints a table and the
done-when checks. Run: .venv/bin/python bench/eval_recovery.py [--seeds 20] [--duration 8]
With --runner R --draws N: one runner (sample_runner(R)) refitted under N fresh noise draws;
prints each coefficient's error SD over its mean reported SE (1 when the intervals are right).
"""
from __future__ import annotations

import argparse
import json
import time

from gaitfit.evaluation.recovery import EVENT_SD_S, SPEEDS, calibration, calibration_rows, coverage, evaluate, worst


def print_calibration(runner_seed, draws, duration_s, noise_m, settings, belt=False):
    err, se = calibration(runner_seed, draws, duration_s, noise_m, settings, belt)
    print(f"runner {runner_seed}, {draws} noise draws:")
    for k, c in calibration_rows(err, se).items():
        print(f"  {k}: mean error {c['mean_error']:+.2e}, error SD {c['error_sd']:.2e}, mean SE "
              f"{c['mean_se']:.2e}, SD / SE {c['sd_over_se']:.2f}")


def main():
    from gaitfit.fit import FitSettings
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--duration", type=float, default=8.0)
    ap.add_argument("--noise-mm", type=float, default=2.0)
    ap.add_argument("--json", help="write the per-seed rows here")
    ap.add_argument("--belt", action="store_true", help="constant belt speeds instead of pulse logs")
    ap.add_argument("--loss", default=None, help="robust loss (cauchy, huber, none); default: FitSettings'")
    ap.add_argument("--runner", type=int, help="Monte Carlo calibration of one runner's intervals instead")
    ap.add_argument("--draws", type=int, default=30)
    args = ap.parse_args()
    settings = FitSettings() if args.loss is None else FitSettings(robust_loss=args.loss)
    if args.runner is not None:
        print_calibration(args.runner, args.draws, args.duration, args.noise_mm / 1000, settings, args.belt)
        return
    rows = []
    t0 = time.perf_counter()
    for seed in range(1, args.seeds + 1):
        r = evaluate(seed, args.duration, args.noise_mm / 1000, settings, args.belt)
        rows.append(r)
        print(f"seed {seed:2d} {r['status']:9s} inside {sum(r['inside'].values())}/6  angle RMSE {r['angle_rmse_deg']:.3f} deg  "
              f"max segment error {r['max_segment_error_mm']:.2f} mm  z " +
              " ".join(f"{k}={v:+.1f}" for k, v in r["z"].items()) + f"  ({r['solve_s']:.1f} s)", flush=True)
    cover = coverage(rows)
    print(f"\n{len(rows)} seeds, {SPEEDS} m/s x {args.duration:g} s, {args.noise_mm:g} mm marker noise, "
          f"{1000 * EVENT_SD_S:g} ms event noise, {'constant belt speeds' if args.belt else 'pulse logs'} "
          f"({time.perf_counter() - t0:.0f} s)")
    print("95% interval coverage: " + ", ".join(f"{k} {100 * v:.0f}%" for k, v in cover.items()))
    w = worst(rows)
    print(f"joint-angle RMSE: max {w['angle_rmse_deg']:.3f} deg; "
          f"segment lengths: max error {w['max_segment_error_mm']:.2f} mm; "
          f"status ok: {w['n_ok']}/{w['n']}")
    if args.json:
        from gaitfit.atomic import write_atomic
        write_atomic(args.json, json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
