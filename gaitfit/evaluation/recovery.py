"""Parameter recovery on simulated runners: coverage of the 95% intervals, joint-angle and length errors.

Per seed: sample_runner(seed), trials at 2.5, 3.5 and 4.5 m/s (pulse logs with the simulator's
jitter, 2 mm marker noise, events with 3 ms noise), one joint fit (gaitfit.fit). `evaluate` scores
one seed; `calibration` refits one runner under fresh noise draws, whose error SD over the mean
reported SE is 1 where the intervals are right; `coverage` and `worst` summarise the seeds.
bench/eval_recovery.py prints these (docs/fit.md, "Recovery on simulated runners").
"""
from __future__ import annotations

import numpy as np
from gaitfit.fit import Trial
from gaitfit.fit import fit
from gaitfit.model.laws import LAW_COEFFICIENTS
from gaitfit.model.motion import pose_angles
from gaitfit.sim.simulate import SpeedSchedule, simulate_run
from gaitfit.sim.simulate import sample_runner

EVENT_SD_S = 0.003
SPEEDS = (2.5, 3.5, 4.5)


def trials_for(runner, seed, duration_s, noise_m, belt=False, speeds_mps=SPEEDS):
    """The runner's noisy trials, one per speed: markers, events with EVENT_SD_S noise, pulses or a belt."""
    out = []
    for i, v in enumerate(speeds_mps):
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


def evaluate(seed, duration_s, noise_m, settings, belt=False, speeds_mps=SPEEDS) -> dict:
    """One seed's row: status, which true law coefficients lie inside their 95% intervals, z-scores,
    the joint-angle RMSE over a cycle (deg), the largest segment-length error (mm), the solve time."""
    runner = sample_runner(seed)
    res = fit(trials_for(runner, seed, duration_s, noise_m, belt, speeds_mps), settings)
    truth = {k: float(v) for k, v in runner.laws.coefficients().items()}
    ci = res.ci95()
    phase = np.linspace(0, 1, 200, endpoint=False)
    d = np.rad2deg(np.asarray(pose_angles(res.profile, phase)) - np.asarray(pose_angles(runner.profile, phase)))
    seg = np.abs(np.asarray(res.skeleton.lengths_m) - np.asarray(runner.skeleton.lengths_m))
    return {"seed": seed, "status": res.status, "inside": {k: bool(ci[k][0] <= truth[k] <= ci[k][1]) for k in LAW_COEFFICIENTS},
            "z": {k: (float(v) - truth[k]) / max(res.se()[k], 1e-300) for k, v in zip(LAW_COEFFICIENTS, res.law_values())},
            "angle_rmse_deg": float(np.sqrt(np.mean(d ** 2))), "max_segment_error_mm": float(1000 * seg.max()),
            "solve_s": res.solve_s}


def calibration(runner_seed, draws, duration_s, noise_m, settings, belt=False, speeds_mps=SPEEDS):
    """One runner under `draws` fresh noise draws (Monte Carlo): (errors, SEs), each (draws, 6)
    in LAW_COEFFICIENTS order."""
    runner = sample_runner(runner_seed)
    truth = np.array([float(v) for v in runner.laws.coefficients().values()])
    err, se = [], []
    for k in range(draws):
        res = fit(trials_for(runner, 1000 + k, duration_s, noise_m, belt, speeds_mps), settings)
        err.append(res.law_values() - truth)
        se.append(list(res.se().values()))
    return np.array(err), np.array(se)


def calibration_rows(err, se) -> dict:
    """Per law coefficient: mean error, error SD, mean SE and SD / SE (1 where the intervals are right)."""
    return {k: {"mean_error": float(err[:, i].mean()), "error_sd": float(err[:, i].std(ddof=1)),
                "mean_se": float(se[:, i].mean()),
                "sd_over_se": float(err[:, i].std(ddof=1) / se[:, i].mean())}
            for i, k in enumerate(LAW_COEFFICIENTS)}


def coverage(rows) -> dict:
    """The share of seeds whose 95% interval holds the true value, per law coefficient."""
    return {k: float(np.mean([r["inside"][k] for r in rows])) for k in LAW_COEFFICIENTS}


def worst(rows) -> dict:
    """The worst joint-angle RMSE, the worst segment error and how many fits ended ok."""
    return {"angle_rmse_deg": max(r["angle_rmse_deg"] for r in rows),
            "max_segment_error_mm": max(r["max_segment_error_mm"] for r in rows),
            "n_ok": sum(r["status"] == "ok" for r in rows), "n": len(rows)}
