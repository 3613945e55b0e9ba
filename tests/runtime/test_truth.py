"""Replaying a simulated log with the simulator's true profile reproduces the true joint
trajectories (the simulator's own phase, eq 1-2 integrated independently here)."""
import jax.numpy as jnp
import numpy as np
import pytest

from gaitfit.model.keyframes import Keyframe, lt_interpolate
from gaitfit.model.laws import gait_timing
from gaitfit.model.motion import pose_angles
from gaitfit.runtime.internal import Key as _Key, lerp_key as _lerp_key
from gaitfit.runtime.render import replay_frames
from gaitfit.sim.simulate import SpeedSchedule

WARMUP_S = 1.0   # the speed estimator's window fills and the display clock settles


def _errors_deg(sim, profile, log, schedule, *, mode, fps=120.0):
    stream, _ = replay_frames([profile], log, mode=mode, fps=fps)
    frames = [f[0] for f in stream]
    t = np.array([f.t_s for f in frames])
    truth = np.asarray(pose_angles(profile.profile, jnp.asarray(sim.true_phase(profile, schedule, t))))
    err = np.rad2deg(np.abs(np.stack([f.angles_rad for f in frames]) - truth)).max(axis=1)
    return t, err


def test_exact_mode_within_a_tenth_of_a_degree(sim, runner3, steady_log):
    t, err = _errors_deg(sim, runner3, steady_log, SpeedSchedule.constant(3.0), mode="exact")
    assert err[t >= WARMUP_S].max() < 0.1


def test_lt_error_falls_with_keyframes_per_stride(sim, runner3):
    """Linear interpolation between keyframes Delta phi = 1/N apart: error ~ 1/N^2."""
    v = 3.0
    stride = float(gait_timing(runner3.laws, v, runner3.body).stride_length_m)
    schedule = SpeedSchedule.constant(v)
    worst = {}
    for n in (5, 10, 20, 40):
        log = sim.simulate(runner3, schedule, 3.0, delta_s_m=stride / n, pulse_jitter_s=0.0).pulses
        t, err = _errors_deg(sim, runner3, log, schedule, mode="lt")
        worst[n] = err[t >= WARMUP_S].max()
    assert worst[5] > worst[10] > worst[20] > worst[40]
    assert worst[10] / worst[20] > 2.5 and worst[20] / worst[40] > 2.5
    # bound from the profile's curvature: max |theta''| (1/N)^2 / 8 (plus a little for sampling)
    phi = jnp.linspace(0.0, 1.0, 2001)
    a = np.asarray(pose_angles(runner3.profile, phi))
    curv = np.abs(np.diff(a, 2, axis=0)).max() / (1 / 2000) ** 2
    for n, e in worst.items():
        assert e <= 1.05 * np.rad2deg(curv) / (8 * n * n) + 0.02, (n, e)


def test_runtime_lerp_is_eq_13_14_of_the_core():
    rng = np.random.default_rng(0)
    k0 = _Key(1.0, 0.0, 2.0, 0.3, rng.normal(size=2), rng.normal(size=11))
    k1 = _Key(1.25, 0.25, 2.5, 0.4, rng.normal(size=2), rng.normal(size=11))
    c0 = Keyframe(jnp.float64(1.0), jnp.float64(2.0 + k0.root_xy_m[0]), jnp.float64(k0.root_xy_m[1]),
                  jnp.asarray(k0.theta_rad), jnp.float64(0.3))
    c1 = Keyframe(jnp.float64(1.25), jnp.float64(2.5 + k1.root_xy_m[0]), jnp.float64(k1.root_xy_m[1]),
                  jnp.asarray(k1.theta_rad), jnp.float64(0.4))
    for t in (1.0, 1.1, 1.25):
        mine, core = _lerp_key(k0, k1, t), lt_interpolate(c0, c1, t)
        np.testing.assert_allclose(mine.theta_rad, np.asarray(core.theta_rad), atol=1e-12)
        assert mine.distance_m + mine.root_xy_m[0] == pytest.approx(float(core.L_m), abs=1e-12)
        assert mine.root_xy_m[1] == pytest.approx(float(core.height_m), abs=1e-12)
        assert mine.phase == pytest.approx(float(core.phase), abs=1e-12)


def test_keyframes_per_stride_on_a_fine_belt_matches_a_coarse_belt(sim, runner3):
    """1 cm pulses with one keyframe per 1/10 stride behave like a belt with delta_s = stride / 10."""
    v, schedule = 3.0, SpeedSchedule.constant(3.0)
    stride = float(gait_timing(runner3.laws, v, runner3.body).stride_length_m)
    fine = sim.simulate(runner3, schedule, 3.0, delta_s_m=0.01, pulse_jitter_s=0.0).pulses
    coarse = sim.simulate(runner3, schedule, 3.0, delta_s_m=stride / 10, pulse_jitter_s=0.0).pulses
    errs = []
    for log, kw in ((fine, dict(keyframes_per_stride=10)), (coarse, {})):
        stream, metrics = replay_frames([runner3], log, mode="lt", fps=120.0, **kw)
        frames = [f[0] for f in stream]
        t = np.array([f.t_s for f in frames])
        truth = np.asarray(pose_angles(runner3.profile, jnp.asarray(sim.true_phase(runner3, schedule, t))))
        errs.append(np.rad2deg(np.abs(np.stack([f.angles_rad for f in frames]) - truth))[t > WARMUP_S].max())
        strides = frames[-1].phase - frames[0].phase
        assert metrics[0].runtime.keyframes == pytest.approx(10 * strides, rel=0.1)
    assert errs[0] == pytest.approx(errs[1], rel=0.35)
