"""Treadmill speed/distance: accuracy on simulated belts and throughput. Never run as a test.

    .venv/bin/python bench/bench_speed.py            # prints the tables of docs/treadmill.md

Pulse logs come from the project's simulator (gaitfit.sim.simulate, default 0.1 ms jitter,
delta_s 0.01 m); the estimator runs with its defaults (1 s window, 50 ms wobble window).
"""
from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("JAX_PLATFORMS", "cpu")

from gaitfit.io.pulselog import load_pulse_log, save_pulse_log  # noqa: E402
from gaitfit.model.pulses import PulseLog  # noqa: E402
from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run  # noqa: E402
from gaitfit.model.speed import SpeedEstimator, SpeedSettings, analyse_pulses  # noqa: E402


def simulated(schedule, duration_s=20.0, seed=1, **kw) -> PulseLog:
    return simulate_run(sample_runner(seed), schedule, duration_s=duration_s, seed=seed, **kw).pulses


def constant_rows():
    print("| belt speed | stance slowdown | window | max speed error after 1 s | distance error |")
    print("|---|---|---|---|---|")
    for v, slow in ((2.5, 0.0), (3.0, 0.0), (4.5, 0.0), (3.0, 0.03)):
        log = simulated(SpeedSchedule.constant(v), stance_slowdown=slow)
        a = analyse_pulses(log.seq, log.t_s, delta_s_m=log.delta_s_m)
        q = log.t_s[log.t_s > 1.0]
        err = np.abs(a.speed_at(q) / v - 1).max() if slow == 0 else np.nan
        true_m = (log.seq[-1] - log.seq[0]) * log.delta_s_m        # the simulator puts a pulse every delta_s
        note = f"{100 * err:.3f} %" if slow == 0 else "n/a (the belt really slows)"
        print(f"| {v} m/s | {slow} | 1 s | {note} | {a.distance_m - true_m:+.1e} m |")


def dropout_rows(rng):
    print("\n| pulses removed (sensor missed, renumbered) | inferred | distance error |")
    print("|---|---|---|")
    log = simulated(SpeedSchedule.constant(3.0))
    for frac in (0.001, 0.01, 0.05):
        drop = rng.choice(np.arange(5, log.seq.size - 5), int(frac * log.seq.size), replace=False)
        kept = np.setdiff1d(np.arange(log.seq.size), drop)
        a = analyse_pulses(np.arange(kept.size), log.t_s[kept], delta_s_m=log.delta_s_m)
        true_m = (log.seq.size - 1) * log.delta_s_m
        print(f"| {drop.size} of {log.seq.size} | {a.dropouts} | {a.distance_m - true_m:+.3f} m |")


def step_rows():
    print("\n| step | window | stated lag (window + 1 pulse) | steady noise before the step | settle time to band | half-way time |")
    print("|---|---|---|---|---|---|")
    v1, v2, t_step = 2.5, 3.5, 10.0
    log = simulated(SpeedSchedule((0.0, t_step), (v1, v2)))
    for w in (SpeedSettings().window_s, 0.3, SpeedSettings().wobble_window_s):
        a = analyse_pulses(log.seq, log.t_s, delta_s_m=log.delta_s_m, settings=SpeedSettings(window_s=w))
        pre = log.t_s[(log.t_s > 1.0) & (log.t_s <= t_step)]
        noise = np.abs(a.speed_at(pre) / v1 - 1).max()
        band = 0.002 if noise < 0.002 else 0.01
        q = log.t_s[log.t_s > t_step]
        bad = q[np.abs(a.speed_at(q) / v2 - 1) >= band]
        settle = (bad[-1] if bad.size else t_step) - t_step
        half = q[np.argmax(a.speed_at(q) >= 0.5 * (v1 + v2))] - t_step
        print(f"| {v1} -> {v2} m/s | {w} s | {w + log.delta_s_m / v2:.4f} s | {100 * noise:.2f} % | "
              f"{settle:.4f} s (to {100 * band:.1f} %) | {half:.4f} s |")


def wobble_rows():
    print("\n| belt 3.0 m/s, stance slowdown 3 % (true swing 0.090 m/s) | pulse jitter | window | measured swing (peak to peak) |")
    print("|---|---|---|---|")
    q = np.linspace(5.0, 19.0, 20000)
    for jitter in (0.0, 1e-4):
        log = simulated(SpeedSchedule.constant(3.0), stance_slowdown=0.03, pulse_jitter_s=jitter)
        for w in (SpeedSettings().wobble_window_s, SpeedSettings().window_s):
            a = analyse_pulses(log.seq, log.t_s, delta_s_m=log.delta_s_m, settings=SpeedSettings(window_s=w))
            print(f"| | {1e3 * jitter:.1f} ms | {w} s | {np.ptp(a.speed_at(q)):.3f} m/s |")


def throughput_rows():
    n = 1_000_000
    t = np.cumsum(np.full(n, 1 / 300.0)) + np.random.default_rng(2).normal(0, 1e-4, n)
    t = np.maximum.accumulate(t)
    seq = np.arange(n)
    print(f"\n| operation ({n} pulses = {t[-1] / 60:.0f} min at 3 m/s) | time | rate |")
    print("|---|---|---|")
    t0 = time.perf_counter()
    a = analyse_pulses(seq, t, delta_s_m=0.01)
    a.speed_at(np.arange(1.0, t[-1], 1.0))
    dt = time.perf_counter() - t0
    print(f"| analyse_pulses + speed per second | {dt:.2f} s | {n / dt / 1e6:.1f} M pulses/s |")
    est = SpeedEstimator(delta_s_m=0.01)
    m = 200_000
    t0 = time.perf_counter()
    for s, tt in zip(seq[:m].tolist(), t[:m].tolist()):
        est.push(s, tt)
        est.speed_at(tt)
    dt = time.perf_counter() - t0
    print(f"| SpeedEstimator push + speed_at (live) | {1e6 * dt / m:.1f} us per pulse | {m / dt / 1e3:.0f} k pulses/s |")
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        path = save_pulse_log(Path(d) / "big.csv", PulseLog(seq, t, 0.01))
        t1 = time.perf_counter()
        load_pulse_log(path)
        t2 = time.perf_counter()
    print(f"| save_pulse_log / load_pulse_log | {t1 - t0:.2f} s / {t2 - t1:.2f} s | {n / (t2 - t1) / 1e6:.1f} M rows/s read |")


if __name__ == "__main__":
    constant_rows()
    dropout_rows(np.random.default_rng(1))
    step_rows()
    wobble_rows()
    throughput_rows()
