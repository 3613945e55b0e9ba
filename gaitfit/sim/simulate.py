"""A virtual treadmill runner: pulses, markers and gait events with known truth.

The simulated runner is physically consistent: d1 = 1/2 - c1 and d0 = -c0, so that
2 (t_s + t_f) = T_c. Strikes are at phase n (right) and n + 1/2 (left), toe-offs a
duty factor t_s / T_c later. Pure computation: writing files is gaitfit.intake.simfiles.
"""
from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from gaitfit import _jax, defaults  # noqa: F401
from gaitfit.model.angles import PROFILE_JOINTS
from gaitfit.checks import check_positive
from gaitfit.model.laws import BodySize, GaitLaws, check_speed, gait_timing
from gaitfit.model.motion import JointProfiles, default_profile, pose_points_3d
from gaitfit.model.planting import place_feet, plant_offsets, planted_at, planted_profile
from gaitfit.model.pulses import PulseLog
from gaitfit.model.skeleton import MODEL_POINTS, PAPER_EXTRAS, PAPER_LENGTHS, SEGMENTS, Skeleton, \
    STANDING_HEIGHT_UNITS, skeleton_from_lengths
from gaitfit.model.tracks import MarkerTracks

# A typical recreational runner in the "leg" normalisation (stride ~2.2 m, cadence
# ~165 steps/min, duty ~0.34 at 3 m/s); each simulated runner is drawn around it.
TYPICAL_RUNNER_LAWS = dict(a=1.10, b=0.65, c1=0.30, c0=0.032, normalization="leg")
DEFAULT_DELTA_S_M = defaults.SIM_DELTA_S_M
DEFAULT_MARKER_RATE_HZ = defaults.SIM_MARKER_RATE_HZ
DEFAULT_PULSE_JITTER_S = defaults.SIM_PULSE_JITTER_S
SIM_DT_S = 2e-4


@dataclass(frozen=True)
class Runner:
    laws: GaitLaws
    skeleton: Skeleton
    profile: JointProfiles

    @property
    def body(self) -> BodySize:
        return BodySize(self.skeleton.leg_length_m, self.skeleton.height_m)


@dataclass(frozen=True)
class SpeedSchedule:
    """Belt speed over time: steps at the given times, or linear ramps between them."""

    times_s: tuple[float, ...]
    speeds_mps: tuple[float, ...]
    ramp: bool = False

    def __post_init__(self):
        if len(self.times_s) != len(self.speeds_mps) or not self.times_s:
            raise ValueError(f"a speed schedule needs one speed per time, got {self.times_s} and {self.speeds_mps}")
        if self.times_s[0] != 0 or any(b <= a for a, b in zip(self.times_s, self.times_s[1:])):
            raise ValueError(f"schedule times must start at 0 and increase, got {self.times_s}")
        check_speed(np.asarray(self.speeds_mps, dtype=float))

    @classmethod
    def constant(cls, speed_mps: float) -> "SpeedSchedule":
        return cls((0.0,), (float(speed_mps),))

    def speed_at(self, t_s) -> np.ndarray:
        t = np.asarray(t_s, dtype=float)
        if self.ramp:
            return np.interp(t, self.times_s, self.speeds_mps)
        idx = np.searchsorted(np.asarray(self.times_s), t, side="right") - 1
        return np.asarray(self.speeds_mps)[np.clip(idx, 0, None)]


def sample_skeleton(rng: np.random.Generator, height_m: float) -> Skeleton:
    """The paper's proportions scaled to `height_m`, each segment type 3 % (SD) longer or shorter."""
    scale = height_m / STANDING_HEIGHT_UNITS
    per_type = {name: 1 + 0.03 * rng.standard_normal() for name in ("trunk", "upper_arm", "forearm",
                                                                    "thigh", "shank", "foot", "head")}
    lengths = [scale * p * per_type[s.removeprefix("r_").removeprefix("l_")] for s, p in zip(SEGMENTS, PAPER_LENGTHS)]
    return skeleton_from_lengths(np.asarray(lengths), **{f"{k}_m": scale * v for k, v in PAPER_EXTRAS.items()})


def sample_profile(rng: np.random.Generator, skeleton: Skeleton, *, planted: bool = False) -> JointProfiles:
    """gaitfit's default joint profile (or, planted, gaitfit.model.planting's) with 2 degrees (SD) on each of
    the first five coefficients."""
    base = planted_profile(skeleton) if planted else default_profile(skeleton)
    jitter = np.zeros(base.angle_coef_rad.shape)
    jitter[:, :5] = np.deg2rad(2.0) * rng.standard_normal((len(PROFILE_JOINTS), 5))
    if planted:     # one trunk for both legs: a lean that rocks once per stride makes left and right steps unequal
        jitter[PROFILE_JOINTS.index("trunk_lean"), 1:3] = 0.0
    return JointProfiles(base.angle_coef_rad + jitter, base.root_coef_m)


def sample_runner(seed: int, *, planted: bool = False) -> Runner:
    """A personal runner drawn around TYPICAL_RUNNER_LAWS and the paper's proportions.

    planted: start from gaitfit.model.planting's profile (a stance foot that can stay on the belt,
    for simulate_run(plant_feet=True)) instead of the default profile inside Table 1."""
    rng = np.random.default_rng([seed, 7])
    skeleton = sample_skeleton(rng, rng.uniform(1.60, 1.90))
    t = TYPICAL_RUNNER_LAWS
    c1 = t["c1"] + 0.02 * rng.standard_normal()
    c0 = t["c0"] + 0.005 * rng.standard_normal()
    laws = GaitLaws.from_coefficients(dict(a=t["a"] * (1 + 0.06 * rng.standard_normal()), b=t["b"] + 0.05 * rng.standard_normal(),
                                           c1=c1, c0=c0, d1=0.5 - c1, d0=-c0), normalization=t["normalization"])
    return Runner(laws, skeleton, sample_profile(rng, skeleton, planted=planted))


ASYM_KNEE_PHASE = 0.62        # the default knee's swing peak (gaitfit.model.motion.DEFAULT_PROFILE_DEG)
ASYM_THIGH_DELTA_M = 0.01     # the asymmetric runner's right thigh this much longer than its left


def knee_side_delta(strike_deg: float, swing_deg: float, n_harmonics: int, peak_phase: float = ASYM_KNEE_PHASE):
    """A right-minus-left knee series (radians) A + B cos 2 pi (phi - peak): strike_deg at the strike
    (phi = 0) and swing_deg at the swing peak; B = (swing - strike) / (1 - cos 2 pi peak), A = swing - B."""
    b = (swing_deg - strike_deg) / (1.0 - np.cos(2 * np.pi * peak_phase))
    coef = np.zeros(2 * n_harmonics + 1)
    coef[0], coef[1], coef[2] = swing_deg - b, b * np.cos(2 * np.pi * peak_phase), b * np.sin(2 * np.pi * peak_phase)
    return np.deg2rad(coef)


def asymmetric_runner(seed: int, *, strike_deg: float = 7.0, swing_deg: float = 10.0) -> Runner:
    """sample_runner(seed) whose legs differ: the right knee strike_deg more flexed at its strike and
    about swing_deg more at its swing peak than the left (knee_side_delta), its thigh
    ASYM_THIGH_DELTA_M longer (each leg its own series and lengths, JointProfiles.side_delta_rad)."""
    r = sample_runner(seed)
    delta = np.zeros(np.shape(r.profile.angle_coef_rad))
    delta[PROFILE_JOINTS.index("knee")] = knee_side_delta(strike_deg, swing_deg, r.profile.n_harmonics)
    lengths = np.asarray(r.skeleton.lengths_m).copy()
    lengths[SEGMENTS.index("r_thigh")] += 0.5 * ASYM_THIGH_DELTA_M
    lengths[SEGMENTS.index("l_thigh")] -= 0.5 * ASYM_THIGH_DELTA_M
    sk = r.skeleton
    skeleton = Skeleton(lengths, sk.hip_half_width_m, sk.shoulder_half_width_m, sk.heel_back_m, sk.heel_down_m)
    return Runner(r.laws, skeleton, JointProfiles(r.profile.angle_coef_rad, r.profile.root_coef_m, delta))


@dataclass(frozen=True)
class Simulation:
    runner: Runner
    schedule: SpeedSchedule
    pulses: PulseLog
    markers: MarkerTracks  # 3D model points, treadmill frame
    events: dict           # foot -> {"strike_s": [...], "toe_off_s": [...]}
    settings: dict


def _phase_grid(runner: Runner, schedule: SpeedSchedule, duration_s: float):
    t = np.arange(0.0, duration_s + 2 * SIM_DT_S, SIM_DT_S)
    v = schedule.speed_at(t)
    timing = gait_timing(runner.laws, jnp.asarray(v), runner.body)
    freq = v / np.asarray(timing.stride_length_m)
    phase = np.concatenate([[0.0], np.cumsum(0.5 * (freq[1:] + freq[:-1]) * SIM_DT_S)])
    return t, v, phase, np.asarray(timing.duty_factor)


def _belt_distance(t, v, phase, duty, stance_slowdown):
    dip = np.zeros_like(t)
    for offset in (0.0, 0.5):
        frac = np.mod(phase - offset, 1.0)
        inside = frac < duty
        dip = np.maximum(dip, np.where(inside, np.sin(np.pi * frac / np.maximum(duty, 1e-9)), 0.0))
    v_belt = v * (1 - stance_slowdown * dip)
    return np.concatenate([[0.0], np.cumsum(0.5 * (v_belt[1:] + v_belt[:-1]) * SIM_DT_S)])


def _pulse_times(t, s, delta_s_m, jitter_s, rng):
    n = int(np.floor(s[-1] / delta_s_m + 1e-9)) + 1
    t_k = np.interp(np.arange(n) * delta_s_m, s, t)
    if jitter_s > 0 and n > 1:
        sigma = min(jitter_s, 0.1 * np.min(np.diff(t_k)))
        t_k = t_k + sigma * np.clip(rng.standard_normal(n), -3, 3)
        t_k = np.maximum.accumulate(np.maximum(t_k, 0.0))
    return t_k


def _events(t, phase, duty, duration_s, *, cut: bool = False):
    """Contacts per foot whose toe-off is within the run (cut: also the last ones, whose toe-off is past
    the end, with the toe-off at the end of the phase grid: for planting their stance)."""
    out = {}
    for foot, offset in (("R", 0.0), ("L", 0.5)):
        starts = np.arange(offset, phase[-1], 1.0)
        strike = np.interp(starts, phase, t)
        toe = np.interp(starts + np.interp(strike, t, duty), phase, t, right=np.inf)
        keep = strike <= duration_s if cut else toe <= duration_s
        toe = np.minimum(toe, t[-1]) if cut else toe
        out[foot] = {"strike_s": strike[keep], "toe_off_s": toe[keep]}
    return out


def simulate_events(runner: Runner, schedule: SpeedSchedule, *, duration_s: float) -> dict:
    """The true gait events of `simulate_run` alone (no pulses, no markers): cheap, for cohorts."""
    check_positive(duration_s, "duration_s", "s")
    t, _, phase, duty = _phase_grid(runner, schedule, duration_s)
    return _events(t, phase, duty, duration_s)


def simulate_run(runner: Runner, schedule: SpeedSchedule, *, duration_s: float, seed: int,
                 delta_s_m: float = DEFAULT_DELTA_S_M, marker_rate_hz: float = DEFAULT_MARKER_RATE_HZ,
                 pulse_jitter_s: float = DEFAULT_PULSE_JITTER_S, stance_slowdown: float = 0.0,
                 marker_noise_m: float = 0.0, plant_feet: bool = False) -> Simulation:
    """Simulate `duration_s` of treadmill running; deterministic for a seed.

    plant_feet: keep each stance foot on the moving belt (gaitfit.model.planting; use a runner from
    sample_runner(seed, planted=True)): the leg joints' excursions are scaled per speed so the
    stance sweep matches the belt, the pelvis is shifted for what is left, and the feet are moved
    (rigid legs) to leave and meet the belt as a real runner's (planting.place_feet). At a constant
    speed the returned runner carries the scaled profile (what the markers follow, but for the
    pelvis shift and, near the contacts, the feet); the scales and the largest shift are in settings."""
    check_positive(duration_s, "duration_s", "s")
    check_positive(delta_s_m, "delta_s_m", "m")
    if plant_feet and not runner.profile.symmetric:
        raise ValueError("plant_feet: planting is simulated for a symmetric runner only (its legs share one series)")
    rng = np.random.default_rng([seed, 11])
    t, v, phase, duty = _phase_grid(runner, schedule, duration_s)
    s = _belt_distance(t, v, phase, duty, stance_slowdown)
    t_k = _pulse_times(t, s, delta_s_m, pulse_jitter_s, rng)
    t_k = t_k[t_k <= duration_s]
    pulses = PulseLog(seq=np.arange(t_k.size), t_s=t_k, delta_s_m=delta_s_m,
                      meta={"device": "gaitfit simulator", "clock": "simulation", "seed": seed})
    t_m = np.arange(0.0, duration_s, 1.0 / marker_rate_hz)
    phase_m = np.interp(t_m, t, phase)
    events = _events(t, phase, duty, duration_s)
    by_speed = (_planted_by_speed(runner, schedule) if plant_feet
                else {v: (runner.profile, 1.0) for v in schedule.speeds_mps})
    if plant_feet:
        pts, shift = _planted_points(runner, schedule, by_speed, duration_s, stance_slowdown, t_m, marker_rate_hz)
    else:
        pts = _points(runner, by_speed, schedule, t_m, phase_m)
    pts = pts + marker_noise_m * rng.standard_normal(pts.shape)
    markers = MarkerTracks(times_s=t_m, positions_m=pts, names=MODEL_POINTS, rate_hz=marker_rate_hz,
                           source="gaitfit simulator")
    settings = dict(duration_s=duration_s, seed=seed, delta_s_m=delta_s_m, marker_rate_hz=marker_rate_hz,
                    pulse_jitter_s=pulse_jitter_s, stance_slowdown=stance_slowdown, marker_noise_m=marker_noise_m,
                    plant_feet=plant_feet)
    if plant_feet:
        settings["swing_scale_by_speed"] = {f"{v:g}": k for v, (_, k) in by_speed.items()}
        settings["plant_shift_max_m"] = [float(np.abs(shift[:, 0]).max()), float(np.abs(shift[:, 1]).max())]
        if len(by_speed) == 1:      # one speed: the profile the markers follow is the runner's truth
            runner = Runner(runner.laws, runner.skeleton, next(iter(by_speed.values()))[0])
    return Simulation(runner, schedule, pulses, markers, events, settings)


PLANT_DT_S = 1e-3


def _planted_by_speed(runner: Runner, schedule: SpeedSchedule) -> dict:
    """speed -> (profile, swing scale): the runner's profile retimed and scaled for a planted foot there."""
    out = {}
    for v in sorted(set(schedule.speeds_mps)):
        t = gait_timing(runner.laws, v, runner.body)
        out[v] = planted_at(runner.skeleton, runner.profile, float(t.stride_length_m), float(t.duty_factor))
    return out


def _coef_at(by_speed: dict, speed_mps):
    """Profile coefficients [time, ...] at each speed, linear between the schedule's speeds."""
    v = np.asarray(sorted(by_speed))
    ang = np.stack([np.asarray(by_speed[x][0].angle_coef_rad) for x in v])
    root = np.stack([np.asarray(by_speed[x][0].root_coef_m) for x in v])
    w = np.interp(np.asarray(speed_mps, float), v, np.arange(v.size))
    i0 = np.floor(w).astype(int)
    i1 = np.minimum(i0 + 1, v.size - 1)
    f = (w - i0)[:, None, None]
    return ang[i0] * (1 - f) + ang[i1] * f, root[i0] * (1 - f) + root[i1] * f


def _points(runner, by_speed, schedule, t_m, phase_m) -> np.ndarray:
    """The model points [frame, point, 3] of the profile (by speed) at each frame's phase (each leg
    its own series where the runner's profile has them: one side difference at every speed)."""
    ang_m, root_m = _coef_at(by_speed, schedule.speed_at(t_m))
    delta = runner.profile.side_delta_rad
    return np.array(jax.jit(jax.vmap(lambda p, a, r: pose_points_3d(runner.skeleton, JointProfiles(a, r, delta), p)))(
        jnp.asarray(phase_m), jnp.asarray(ang_m), jnp.asarray(root_m)))


PLANT_TAIL_S = 0.5


def _planted_points(runner, schedule, by_speed, duration_s, stance_slowdown, t_m, rate_hz):
    """(points [frame, point, 3], pelvis shift [frame, 2]) of the planted runner at t_m: the stance feet
    planted (`_plant`) and every foot placed (gaitfit.model.planting.place_feet) over a run PLANT_TAIL_S longer,
    so that the contacts the end cuts move as whole ones (the same phase and belt up to the end)."""
    t, v, phase, duty = _phase_grid(runner, schedule, duration_s + PLANT_TAIL_S)
    belt_m = _belt_distance(t, v, phase, duty, stance_slowdown)
    t_all = np.arange(t_m.size + int(PLANT_TAIL_S * rate_hz)) / rate_hz
    events = _events(t, phase, duty, duration_s + PLANT_TAIL_S, cut=True)
    pts = _points(runner, by_speed, schedule, t_all, np.interp(t_all, t, phase))
    shift = _plant(runner, schedule, by_speed, t, phase, belt_m, events, t_all)
    pts[:, :, :2] += shift[:, None, :]
    pts = place_feet(pts, t_all, schedule.speed_at(t_all), events)
    return pts[:t_m.size], shift[:t_m.size]


def _plant(runner, schedule, by_speed, t, phase, belt_m, events, t_m) -> np.ndarray:
    """The pelvis shift [marker frame, (x, y)] of a planted stance foot, on a 1 ms grid."""
    t_f = np.arange(0.0, t[-1], PLANT_DT_S)
    ang, root = _coef_at(by_speed, schedule.speed_at(t_f))
    dx, dy = plant_offsets(runner.skeleton, ang, root, t_f, np.interp(t_f, t, phase), np.interp(t_f, t, belt_m), events)
    return np.stack([np.interp(t_m, t_f, dx), np.interp(t_m, t_f, dy)], axis=-1)
