"""Benchmark of the avatar runtime (not a test).

1. Per-frame pose computation: gaitfit's NumPy runtime vs a baseline that evaluates the
   JAX core per frame (jitted pose_angles + planar_points, one dispatch per frame), and a
   jitted batched evaluation of a whole chunk, all in this process; also the runtime with a
   profile's speed slope, at one speed and at a new speed every frame.
2. A real-time replay of a simulated 60 s log (3 m/s, delta_s 1 cm, i.e. 300 pulses/s)
   at 120 Hz, lt mode, gaitfit then baseline: pulse-to-keyframe latency (arrival -> its
   keyframe solved, when the pulse arrives), pulse-to-frame latency (arrival -> the first
   frame drawn with it), the display wait (frame time - pulse time: 0 to one frame, the
   120 Hz display's share of the latter), frames of delay, tick lateness and frame compute.

3. Accuracy (--accuracy): replaying simulated logs with the simulator's true profile,
   the angle error against the true trajectories (pose_angles at the true phase), exact
   and L-theta modes, for 5 ... 80 keyframes per stride, with and without pulse jitter,
   and across speed steps; and the foot sliding per stance with and without pinning.

    .venv/bin/python bench/bench_runtime.py [--duration 60] [--fps 120] [--accuracy]
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import time

import numpy as np


def machine() -> str:
    cpu = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(l.split(":", 1)[1].strip() for l in fh if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    import jax
    return (f"{platform.system()} {platform.machine()}, {cpu}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
            f"numpy {np.__version__}, jax {jax.__version__} ({jax.default_backend()})")


class JaxPoseModel:
    """Baseline: the runtime's model with the pose evaluated by the jitted JAX core per call."""

    def __init__(self, profile, numpy_model):
        import jax
        import jax.numpy as jnp

        from gaitfit.model.motion import speed_pose
        from gaitfit.model.skeleton import planar_points

        self._m, self.name = numpy_model, numpy_model.name + " (JAX per frame)"
        slope = profile.speed_slope
        self._reference_mps = 0.0 if slope is None else float(slope.reference_speed_mps)
        self._pose = jax.jit(lambda p, v: speed_pose(profile.profile, slope, p, v))
        self._points = jax.jit(lambda a, r: planar_points(profile.skeleton, a, r))
        self._jnp = jnp
        self.points_m(self.angles_rad(0.1), self.root_xy_m(0.1))       # compile outside the timings

    def __getattr__(self, name):
        return getattr(self._m, name)

    def _speed(self, speed_mps):
        return self._reference_mps if speed_mps is None else speed_mps

    def angles_rad(self, phase, speed_mps=None):
        return np.asarray(self._pose(phase, self._speed(speed_mps))[0])

    def root_xy_m(self, phase, speed_mps=None):
        return np.asarray(self._pose(phase, self._speed(speed_mps))[1])

    def points_m(self, angles, root):
        return np.array(self._points(self._jnp.asarray(angles), self._jnp.asarray(root)))


class WaveOneNumpyModel:
    """Baseline: the runtime's previous per-frame pose, kept here verbatim (its own NumPy copy
    of the Fourier basis, the side mapping and the planar chain), to time against the
    runtime's evaluation of the core's definitions in the same run."""

    def __init__(self, numpy_model):
        from gaitfit.model.angles import POSE_ANGLES, PROFILE_JOINTS
        from gaitfit.model.skeleton import MODEL_POINTS
        self._m, self.name = numpy_model, numpy_model.name + " (wave-1 NumPy copy)"
        j = {name: i for i, name in enumerate(PROFILE_JOINTS)}
        self._A = {name: i for i, name in enumerate(POSE_ANGLES)}
        self._P = {name: i for i, name in enumerate(MODEL_POINTS)}
        src = tuple((n, "trunk_lean" if n == "trunk_lean" else n.split("_", 1)[1], 0.5 if n.startswith("l_") else 0.0)
                    for n in POSE_ANGLES)
        self._side = np.array([1 if off else 0 for _, _, off in src])
        self._joint = np.array([j[jn] for _, jn, _ in src])
        self._n = len(MODEL_POINTS)

    def __getattr__(self, name):
        return getattr(self._m, name)

    def _basis(self, phase):
        h = self._m.n_harmonics
        arg = 2 * np.pi * np.arange(1, h + 1) * phase
        out = np.empty(2 * h + 1)
        out[0], out[1::2], out[2::2] = 1.0, np.cos(arg), np.sin(arg)
        return out

    def angles_rad(self, phase):
        c = self._m.angle_coef_rad
        both = np.stack([c @ self._basis(phase), c @ self._basis(phase + 0.5)])
        return both[self._side, self._joint]

    def root_xy_m(self, phase):
        return self._m.root_coef_m @ self._basis(phase)

    def points_m(self, a, root):
        u = lambda t: np.array([np.cos(t), np.sin(t)])
        A, P, m = self._A, self._P, self._m
        L, out, o = m.lengths_m, np.empty((self._n, 2)), np.asarray(root, dtype=float)
        trunk = np.pi / 2 - a[A["trunk_lean"]]
        neck = o + L["trunk"] * u(trunk)
        for name, p in (("pelvis", o), ("R.hip", o), ("L.hip", o), ("neck", neck), ("R.shoulder", neck),
                        ("L.shoulder", neck), ("head", neck + L["head"] * u(trunk))):
            out[P[name]] = p
        for side, s in (("r", "R"), ("l", "L")):
            thigh = trunk + np.pi + a[A[f"{side}_hip"]]
            shank = thigh - a[A[f"{side}_knee"]]
            foot = shank + np.pi / 2 + a[A[f"{side}_ankle"]]
            upper = trunk + np.pi + a[A[f"{side}_shoulder"]]
            knee = o + L[f"{side}_thigh"] * u(thigh)
            ankle = knee + L[f"{side}_shank"] * u(shank)
            elbow = neck + L[f"{side}_upper_arm"] * u(upper)
            out[P[f"{s}.knee"]], out[P[f"{s}.ankle"]], out[P[f"{s}.elbow"]] = knee, ankle, elbow
            out[P[f"{s}.toe"]] = ankle + L[f"{side}_foot"] * u(foot)
            out[P[f"{s}.heel"]] = ankle - m.heel_back_m * u(foot) - m.heel_down_m * u(foot + np.pi / 2)
            out[P[f"{s}.wrist"]] = elbow + L[f"{side}_forearm"] * u(upper + a[A[f"{side}_elbow"]])
        return out


class AtSpeed:
    """The runtime's model asked at a belt speed per frame (a profile with a speed slope): one speed
    throughout (its coefficients kept), or a new speed every frame (recomputed each time)."""

    def __init__(self, model, speeds_mps):
        self._m, self._v, self._i = model, speeds_mps, 0

    def angles_rad(self, phase):
        self._i += 1
        return self._m.angles_rad(phase, self._v[self._i % self._v.size])

    def root_xy_m(self, phase):
        return self._m.root_xy_m(phase, self._v[self._i % self._v.size])

    def points_m(self, a, root):
        return self._m.points_m(a, root)


def with_harmonics(profile, n_harmonics: int):
    """The profile's series padded with zero coefficients to n_harmonics (the same pose; the cost
    of a profile fitted with that many, as configs/fit.toml's 8)."""
    import dataclasses

    from gaitfit.model.motion import JointProfiles
    pad = 2 * n_harmonics + 1 - profile.profile.angle_coef_rad.shape[1]
    p = profile.profile
    return dataclasses.replace(profile, profile=JointProfiles(np.pad(np.asarray(p.angle_coef_rad), ((0, 0), (0, pad))),
                                                              np.pad(np.asarray(p.root_coef_m), ((0, 0), (0, pad)))))


def sloped_model(profile, geared: bool = False):
    """The profile with a speed slope (2 degrees and 1 cm per m/s on every coefficient, about 3 m/s),
    geared by speed or (geared, as a fit's) by eq 1's stride length."""
    import dataclasses

    from gaitfit.model.motion import JointProfiles, SpeedSlope, StrideGearing
    from gaitfit.runtime.model import RuntimeModel
    p = profile.profile
    slope = SpeedSlope(JointProfiles(np.full(p.angle_coef_rad.shape, np.deg2rad(2.0)), np.full(p.root_coef_m.shape, 0.01)), 3.0,
                       gearing=StrideGearing(profile.laws, profile.body) if geared else None)
    return RuntimeModel.from_profile(dataclasses.replace(profile, speed_slope=slope))


def min_of_repeats(m, phases, repeats: int = 300) -> float:
    """Per-frame time, the fastest of many short runs (steadier than the mean on a loaded machine)."""
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for p in phases:
            m.points_m(m.angles_rad(p), m.root_xy_m(p))
        best = min(best, (time.perf_counter() - t0) / phases.size)
    return best


def per_frame(profile, model, n=3000) -> dict:
    import jax
    import jax.numpy as jnp

    from gaitfit.model.motion import pose_points_2d

    phases = np.linspace(0.0, 5.0, n)
    out = {}
    old = WaveOneNumpyModel(model)
    p0 = 0.37
    gap = np.max(np.abs(old.points_m(old.angles_rad(p0), old.root_xy_m(p0)) - model.points_m(model.angles_rad(p0), model.root_xy_m(p0))))
    print(f"  core definitions on numpy vs the wave-1 copy: max point difference {gap:.1e} m")
    sloped = sloped_model(profile)
    for label, m in (("gaitfit numpy", model), ("baseline JAX per frame", JaxPoseModel(profile, model)),
                     ("wave-1 NumPy copy", old), ("gaitfit numpy (again)", model),
                     ("gaitfit numpy, slope, one speed", AtSpeed(sloped, np.array([3.4]))),
                     ("gaitfit numpy, slope, speed per frame", AtSpeed(sloped, np.linspace(2.0, 5.0, 997))),
                     ("gaitfit numpy, stride-geared slope, speed per frame",
                      AtSpeed(sloped_model(profile, geared=True), np.linspace(2.0, 5.0, 997))),
                     ("gaitfit numpy, 8 harmonics, stride-geared slope, speed per frame",
                      AtSpeed(sloped_model(with_harmonics(profile, 8), geared=True), np.linspace(2.0, 5.0, 997)))):
        t0 = time.perf_counter()
        for p in phases:
            m.points_m(m.angles_rad(p), m.root_xy_m(p))
        out[label] = (time.perf_counter() - t0) / n
        out[label + " [min of repeats]"] = min_of_repeats(m, phases[:40])
    batched = jax.jit(jax.vmap(lambda p: pose_points_2d(profile.skeleton, profile.profile, p)))
    chunk = jnp.asarray(phases[:120])
    batched(chunk).block_until_ready()
    t0 = time.perf_counter()
    for _ in range(n // 120):
        np.asarray(batched(chunk))
    out["JAX jitted chunk of 120 (per frame)"] = (time.perf_counter() - t0) / (n // 120 * 120)
    return out


def realtime(profile, model, log, fps, duration_s) -> dict:
    from gaitfit.runtime.loop import render_realtime
    from gaitfit.runtime.metrics import RunMetrics
    from gaitfit.runtime.pipeline import Runtime
    from gaitfit.runtime.sources import PacedLog

    rt = Runtime(model, delta_s_m=log.delta_s_m, mode="lt")
    metrics = RunMetrics(rt, clock="wall clock")
    for _ in render_realtime([rt], PacedLog(log), fps=fps, duration_s=duration_s, metrics=[metrics]):
        pass
    return metrics.summary()


def _true_phase(profile, schedule, t, dt=1e-4):
    import jax.numpy as jnp

    from gaitfit.model.laws import gait_timing

    grid = np.arange(0.0, float(np.max(t)) + 2 * dt, dt)
    v = schedule.speed_at(grid)
    f = v / np.asarray(gait_timing(profile.laws, jnp.asarray(v), profile.body).stride_length_m)
    return np.interp(t, grid, np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * dt)]))


def _errors(profile, log, schedule, mode, fps, warmup_s=1.0):
    import jax.numpy as jnp

    from gaitfit.model.motion import pose_angles
    from gaitfit.runtime.render import replay_frames

    stream, metrics = replay_frames([profile], log, mode=mode, fps=fps)
    frames = [f[0] for f in stream]
    t = np.array([f.t_s for f in frames])
    truth = np.asarray(pose_angles(profile.profile, jnp.asarray(_true_phase(profile, schedule, t))))
    err = np.rad2deg(np.abs(np.stack([f.angles_rad for f in frames]) - truth))[t >= warmup_s]
    return float(np.sqrt(np.mean(err ** 2))), float(err.max()), metrics[0].summary()


def accuracy(profile, runner, fps) -> None:
    from gaitfit.model.laws import gait_timing
    from gaitfit.sim.simulate import SpeedSchedule, simulate_run

    v = 3.0
    stride = float(gait_timing(profile.laws, v, profile.body).stride_length_m)
    steady = SpeedSchedule.constant(v)
    print(f"\naccuracy against the simulator's true joint angles ({fps:g} fps, 8 s at {v} m/s, stride {stride:.3f} m, "
          f"first 1 s excluded; deg, rms / max over the 11 angles):")
    print(f"  {'keyframes/stride':>16} {'delta_s m':>9} | {'exact, no jitter':>17} | {'exact, jitter':>17} | "
          f"{'L-theta, no jitter':>18} | {'L-theta, jitter':>17}")
    for n in (5, 10, 20, 40, 80):
        cells = []
        for mode in ("exact", "lt"):
            for jitter in (0.0, 1e-4):
                log = simulate_run(runner, steady, duration_s=8.0, seed=0, delta_s_m=stride / n,
                                   pulse_jitter_s=jitter, marker_rate_hz=1.0).pulses
                rms, mx, _ = _errors(profile, log, steady, mode, fps)
                cells.append(f"{rms:7.3f} / {mx:7.3f}")
        print(f"  {n:16d} {stride / n:9.4f} | " + " | ".join(f"{c:>17}" for c in cells))
    step = SpeedSchedule((0.0, 3.0, 6.0), (2.5, 4.0, 3.0))
    log = simulate_run(runner, step, duration_s=9.0, seed=0, marker_rate_hz=1.0).pulses
    for mode in ("exact", "lt"):
        rms, mx, _ = _errors(profile, log, step, mode, fps)
        print(f"  speed steps 2.5 -> 4.0 -> 3.0 m/s at 3 s and 6 s, delta_s 0.01 m, jitter 1e-4 s, {mode:5s}: "
              f"rms {rms:.3f} / max {mx:.3f} deg")
    print("\nfoot sliding per stance (sole midpoint, world frame), exact mode, 8 s at 3 m/s:")
    from gaitfit.model.profile import paper_default_profile
    from gaitfit.runtime.render import replay_frames
    log = simulate_run(runner, steady, duration_s=8.0, seed=0, marker_rate_hz=1.0).pulses
    for prof in (profile, paper_default_profile()):
        for pin in (False, True):
            stream, metrics = replay_frames([prof], log, mode="exact", fps=fps, pin_feet=pin)
            for _ in stream:
                pass
            s = metrics[0].summary()
            fs = s["foot_sliding_per_stance"]
            shown = fs["pinned_mean_m"] if pin else fs["raw_mean_m"]
            shown_max = fs["pinned_max_m"] if pin else fs["raw_max_m"]
            print(f"  {prof.name:20s} pin {'on ' if pin else 'off'}: {fs['stances']} stances, mean {shown * 100:6.2f} cm, "
                  f"max {shown_max * 100:6.2f} cm; body shift up to {s['max_pin_offset_m'] * 100:5.1f} cm")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0, help="seconds of real-time replay per runtime")
    ap.add_argument("--fps", type=float, default=120.0)
    ap.add_argument("--accuracy", action="store_true", help="only the accuracy tables (no timing)")
    ap.add_argument("--per-frame", action="store_true", help="only the per-frame pose timings")
    args = ap.parse_args()

    from gaitfit.model.profile import RunnerProfile
    from gaitfit.runtime.model import RuntimeModel
    from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run

    r = sample_runner(3)
    profile = RunnerProfile(r.laws, r.skeleton, r.profile, name="simulated runner 3")
    model = RuntimeModel.from_profile(profile)
    if args.accuracy:
        accuracy(profile, r, args.fps)
        return
    print(f"machine: {machine()}, load average {os.getloadavg()[0]:.1f}")
    pf = per_frame(profile, model)
    base = pf["baseline JAX per frame"]
    print("\nper-frame pose computation (angles + root + 19 points):")
    for k, v in pf.items():
        b = pf["baseline JAX per frame [min of repeats]"] if k.endswith("[min of repeats]") else base
        print(f"  {k:56s} {v * 1e6:9.1f} us   ({b / v:5.1f}x faster than the baseline)")
    print(f"  wave-1 copy / gaitfit numpy (best of the two runs): "
          f"{pf['wave-1 NumPy copy'] / min(pf['gaitfit numpy'], pf['gaitfit numpy (again)']):.2f}x")
    if args.per_frame:
        return
    log = simulate_run(r, SpeedSchedule.constant(3.0), duration_s=args.duration + 0.5, seed=0,
                       marker_rate_hz=1.0).pulses
    period_ms = 1e3 / args.fps
    print(f"\nreal-time replay, {args.duration:g} s at {args.fps:g} Hz (frame period {period_ms:.2f} ms), "
          f"{log.t_s.size} pulses, lt mode (p50 / p99 / max):")

    def ms(d, within=True):
        share = f"; {100 * d['fraction_within']:.2f} % within one frame" if within else ""
        return f"{d['p50_ms']:7.3f} / {d['p99_ms']:7.3f} / {d['max_ms']:7.3f} ms{share}"

    rows = {}
    for label, m in (("gaitfit numpy", model), ("baseline JAX per frame", JaxPoseModel(profile, model))):
        s = rows[label] = realtime(profile, m, log, args.fps, args.duration)
        delay = s["frames_of_delay"]
        print(f"  {label}:")
        for name, value in (("pulse-to-keyframe latency", ms(s["pulse_to_keyframe_latency"])),
                            ("pulse-to-frame latency", ms(s["pulse_to_frame_latency"])),
                            ("display wait (tick - pulse)", ms(s["display_wait"], False) + " (0 to one frame)"),
                            ("frames of delay", f"max {delay['max']}, pulses per delay {delay['counts']}"),
                            ("tick lateness", ms(s["tick_lateness"], False)),
                            ("frame compute", ms(s["pose_compute"], False))):
            print(f"    {name:28s} {value}")
    g, b = rows["gaitfit numpy"], rows["baseline JAX per frame"]

    def ratio(key, q):
        return b[key][q] / g[key][q]
    print(f"  ratios baseline/gaitfit: frame compute p50 {ratio('pose_compute', 'p50_ms'):.1f}x, "
          f"keyframe latency p50 {ratio('pulse_to_keyframe_latency', 'p50_ms'):.1f}x, "
          f"p99 {ratio('pulse_to_keyframe_latency', 'p99_ms'):.2f}x; "
          f"frame latency p99 {ratio('pulse_to_frame_latency', 'p99_ms'):.2f}x")


if __name__ == "__main__":
    main()
