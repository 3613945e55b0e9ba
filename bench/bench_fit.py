"""Benchmark: one 30 s simulated trial, gaitfit (optimistix LM under jit) vs scipy.optimize.least_squares.

Both solve the same whitened residual function from the same start (one pass, no
reweighting). scipy runs twice: with a jitted forward-mode Jacobian of those residuals
(the strongest baseline), and with its own default finite-difference Jacobian ("2-point",
what a scipy user gets from least_squares(fun, x0)); both call the jitted residuals.
Compile and solve times are reported separately; solve times are the best of 3 runs
(on a shared machine other jobs inflate single runs). Markers are subsampled 150 -> 50 Hz
(FitSettings.fit_rate_hz). Run: .venv/bin/python bench/bench_fit.py [--duration 30]
"""
from __future__ import annotations

import argparse
import time

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--speed", type=float, default=3.5)
    args = ap.parse_args()
    import equinox as eqx
    import jax
    import scipy.optimize

    from gaitfit.fit import FitSettings, Trial, trial_data
    from gaitfit.fit.internal import build_problem
    from gaitfit.fit.internal import residuals
    from gaitfit.fit.internal import solve_lm
    from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run

    sim = simulate_run(sample_runner(3), SpeedSchedule.constant(args.speed), duration_s=args.duration, seed=3,
                       marker_noise_m=0.002)
    s = FitSettings()
    trial = Trial(sim.markers.sagittal(), sim.events, pulses=sim.pulses, name="bench")
    d = trial_data(trial, fit_rate_hz=s.fit_rate_hz, pulse_speed_window_s=s.pulse_speed_window_s)
    pb, *_ = build_problem([d], s, [True])
    x0 = pb.base[pb.free_idx]
    n = residuals(x0, pb).size
    print(f"one trial: {args.duration:g} s at {args.speed} m/s, {d.t_s.size} frames at {s.fit_rate_hz:g} Hz, "
          f"{len(d.points)} points, {n} residuals, {x0.size} free parameters; JAX devices {jax.devices()}")

    kw = dict(max_steps=s.max_steps, rtol=s.rtol, atol=s.atol)
    t = time.perf_counter()
    solve_lm.lower(x0, pb, **kw).compile() if hasattr(solve_lm, "lower") else None
    jax.block_until_ready(solve_lm(x0, pb, **kw))
    first = time.perf_counter() - t
    times = []
    for _ in range(3):
        t = time.perf_counter()
        x, res, steps = jax.block_until_ready(solve_lm(x0, pb, **kw))
        times.append(time.perf_counter() - t)
    g_solve = min(times)
    g_cost = 0.5 * float(np.sum(np.asarray(residuals(x, pb)) ** 2))
    print(f"gaitfit (optimistix LM): compile+first {first:.2f} s (compile ~{first - g_solve:.2f} s), "
          f"solve {g_solve:.3f} s, {int(steps)} steps, cost {g_cost:.6g}")

    f = eqx.filter_jit(residuals)
    jac = eqx.filter_jit(jax.jacfwd(residuals))
    t = time.perf_counter()
    jax.block_until_ready(f(x0, pb)), jax.block_until_ready(jac(x0, pb))
    s_compile = time.perf_counter() - t
    fun = lambda z: np.asarray(f(z, pb))
    jf = lambda z: np.asarray(jac(z, pb))
    print(f"scipy: compile of the jitted residuals + jacfwd {s_compile:.2f} s")
    for method, jac_arg in (("trf", jf), ("lm", jf), ("trf", "2-point"), ("lm", "2-point")):
        runs = []
        for _ in range(3):
            t = time.perf_counter()
            sp = scipy.optimize.least_squares(fun, np.asarray(x0), jac=jac_arg, method=method, xtol=1e-10, ftol=1e-10)
            runs.append(time.perf_counter() - t)
        s_solve = min(runs)
        label = f"{method}, {'jitted JAX Jacobian' if callable(jac_arg) else 'finite differences'}"
        print(f"scipy least_squares ({label}): solve {s_solve:.3f} s, {sp.nfev} residual / {sp.njev} Jacobian "
              f"evaluations, cost {sp.cost:.6g}; gaitfit solve speed-up {s_solve / g_solve:.1f}x; "
              f"max |x_gaitfit - x_scipy| = {np.max(np.abs(np.asarray(x) - sp.x)):.2e}")


if __name__ == "__main__":
    main()
