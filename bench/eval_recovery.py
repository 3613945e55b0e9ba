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

import numpy as np

EVENT_SD_S = 0.003
SPEEDS = (2.5, 3.5, 4.5)


def trials_for(runner, seed, duration_s, noise_m, belt=False):
    from gaitfit.fit import Trial
    from gaitfit.sim.simulate import SpeedSchedule, simulate_run
    out = []
    for i, v in enumerate(SPEEDS):
        sim = simulate_run(runner, SpeedSchedule.constant(v), duration_s=duration_s, seed=100 * seed + i,
                           marker_noise_m=noise_m)
        rng = np.random.default_rng([seed, i, 5])
        ev = {f: {k: np.asarray(x) + EVENT_SD_S * rng.standard_normal(len(x)) for k, x in e.items()}
              for f, e in sim.events.items()}
        if belt:
            out.append(Trial(sim.markers.sagittal(), ev, belt_speed_mps=v, name=f"v{v}"))
        else:
            out.append(Trial(sim.markers.sagittal(), ev, pulses=sim.pulses, name=f"v{v}"))
    return out


def evaluate(seed, duration_s, noise_m, settings, belt=False):
    from gaitfit.fit import fit
    from gaitfit.model.laws import LAW_COEFFICIENTS
    from gaitfit.model.motion import pose_angles
    from gaitfit.sim.simulate import sample_runner
    runner = sample_runner(seed)
    res = fit(trials_for(runner, seed, duration_s, noise_m, belt), settings)
    truth = {k: float(v) for k, v in runner.laws.coefficients().items()}
    ci = res.ci95()
    phase = np.linspace(0, 1, 200, endpoint=False)
    d = np.rad2deg(np.asarray(pose_angles(res.profile, phase)) - np.asarray(pose_angles(runner.profile, phase)))
    seg = np.abs(np.asarray(res.skeleton.lengths_m) - np.asarray(runner.skeleton.lengths_m))
    return {"seed": seed, "status": res.status, "inside": {k: bool(ci[k][0] <= truth[k] <= ci[k][1]) for k in LAW_COEFFICIENTS},
            "z": {k: (float(v) - truth[k]) / max(res.se()[k], 1e-300) for k, v in zip(LAW_COEFFICIENTS, res.law_values())},
            "angle_rmse_deg": float(np.sqrt(np.mean(d ** 2))), "max_segment_error_mm": float(1000 * seg.max()),
            "solve_s": res.solve_s}


def calibration(runner_seed, draws, duration_s, noise_m, settings, belt=False):
    """Error SD / mean SE per law coefficient for one runner under fresh noise (Monte Carlo)."""
    from gaitfit.fit import fit
    from gaitfit.model.laws import LAW_COEFFICIENTS
    from gaitfit.sim.simulate import sample_runner
    runner = sample_runner(runner_seed)
    truth = np.array([float(v) for v in runner.laws.coefficients().values()])
    err, se = [], []
    for k in range(draws):
        res = fit(trials_for(runner, 1000 + k, duration_s, noise_m, belt), settings)
        err.append(res.law_values() - truth)
        se.append(list(res.se().values()))
    err, se = np.array(err), np.array(se)
    print(f"runner {runner_seed}, {draws} noise draws:")
    for i, k in enumerate(LAW_COEFFICIENTS):
        print(f"  {k}: mean error {err[:, i].mean():+.2e}, error SD {err[:, i].std(ddof=1):.2e}, mean SE "
              f"{se[:, i].mean():.2e}, SD / SE {err[:, i].std(ddof=1) / se[:, i].mean():.2f}")


def main():
    from gaitfit.fit import FitSettings
    from gaitfit.model.laws import LAW_COEFFICIENTS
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
        calibration(args.runner, args.draws, args.duration, args.noise_mm / 1000, settings, args.belt)
        return
    rows = []
    t0 = time.perf_counter()
    for seed in range(1, args.seeds + 1):
        r = evaluate(seed, args.duration, args.noise_mm / 1000, settings, args.belt)
        rows.append(r)
        print(f"seed {seed:2d} {r['status']:9s} inside {sum(r['inside'].values())}/6  angle RMSE {r['angle_rmse_deg']:.3f} deg  "
              f"max segment error {r['max_segment_error_mm']:.2f} mm  z " +
              " ".join(f"{k}={v:+.1f}" for k, v in r["z"].items()) + f"  ({r['solve_s']:.1f} s)", flush=True)
    cover = {k: float(np.mean([r["inside"][k] for r in rows])) for k in LAW_COEFFICIENTS}
    print(f"\n{len(rows)} seeds, {SPEEDS} m/s x {args.duration:g} s, {args.noise_mm:g} mm marker noise, "
          f"{1000 * EVENT_SD_S:g} ms event noise, {'constant belt speeds' if args.belt else 'pulse logs'} "
          f"({time.perf_counter() - t0:.0f} s)")
    print("95% interval coverage: " + ", ".join(f"{k} {100 * v:.0f}%" for k, v in cover.items()))
    print(f"joint-angle RMSE: max {max(r['angle_rmse_deg'] for r in rows):.3f} deg; "
          f"segment lengths: max error {max(r['max_segment_error_mm'] for r in rows):.2f} mm; "
          f"status ok: {sum(r['status'] == 'ok' for r in rows)}/{len(rows)}")
    if args.json:
        from gaitfit.atomic import write_atomic
        write_atomic(args.json, json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
