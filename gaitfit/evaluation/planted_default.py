"""The planted default profile's constants (gaitfit/model/planted_default.py): their solver and their check.

The default runner (the paper's laws, its 1.75 m skeleton) gets hip, knee and ankle series and a pelvis
that carry its stance foot back with the belt at every speed of PLANTED_DEFAULT_SPEEDS_LEG_PER_S, as a
reference profile plus a speed slope (gaitfit.model.motion.SpeedSlope, drawn by gaitfit.model.motion.speed_pose as the
runtime draws it). Least squares (optimistix Levenberg-Marquardt) over the 13 speeds of the range, from
gaitfit.model.planting's planted profile retimed to the paper's duty factor and scaled to its stance sweep at
the reference speed. Residuals (gaitfit/model/planted_default.py's docstring): the rolling contact point's
steps against the belt and its height in stance (planting.pivot_steps), the swing foot's clearance
(planting.SWING_CLEARANCE_M away from the contacts, 0 near them), the knee and ankle above JOINT_FLOOR_DEG, and a weak
pull to the starting course and to a small slope. `constants` gives the stored constants
of a solution; `check_rows` replays the stored ones through the runtime; bench/solve_planted_default.py
prints both (the constants as Python, to paste into gaitfit/model/planted_default.py);
tests/cli/test_planted_default.py checks them through the runtime.

"""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from gaitfit.model import planting
from gaitfit.model.angles import POSE_ANGLES, PROFILE_JOINTS
from gaitfit.model.laws import BodySize, GaitLaws, gait_timing
from gaitfit.model.motion import JointProfiles, SpeedSlope, default_profile, speed_pose
from gaitfit.model.planted_default import JOINT_FLOOR_DEG, PLANTED_DEFAULT_REF_SPEED_LEG_PER_S as U_REF, \
    PLANTED_DEFAULT_SPEEDS_LEG_PER_S as U_RANGE, pelvis_harmonics, peaks_from_series
from gaitfit.model.profile import DEFAULT_HEIGHT_M
from gaitfit.model.skeleton import MODEL_POINTS, planar_points, skeleton_from_height
from gaitfit.model.pulses import PulseLog
from gaitfit.model.profile import paper_default_profile
from gaitfit.runtime.internal import HEEL as _HEEL, TOE as _TOE
from gaitfit.runtime.render import replay_frames

N_SPEEDS, N_STANCE, N_SWING = 13, 40, 90
HEEL, TOE = MODEL_POINTS.index("R.heel"), MODEL_POINTS.index("R.toe")
ROWS = np.array([PROFILE_JOINTS.index(j) for j in planting.SWING_JOINTS])      # of the profile's series
POSE = [POSE_ANGLES.index(f"r_{j}") for j in planting.SWING_JOINTS]             # of speed_pose's angles
# Residual scales: 1 per 1/3 mm step slip, 1 mm height, 0.1 mm clearance missing, 0.01 rad below a joint floor;
# the prior: 1 per REG_ANGLE_DEG from the start, REG_SLOPE_DEG per leg/s, REG_PELVIS_LEG (fore-aft held closer:
# a real pelvis surges by a few cm).
REG_ANGLE_DEG, REG_SLOPE_DEG, REG_PELVIS_LEG = 15.0, 10.0, np.array([0.005, 0.015])    # pelvis: fore-aft, height


class Problem:
    """The skeleton, the speeds and their laws, the starting profile and the parameter layout."""

    def __init__(self):
        self.sk = skeleton_from_height(DEFAULT_HEIGHT_M)
        self.leg = float(self.sk.leg_length_m)
        laws = GaitLaws()
        self.body = BodySize(self.sk.leg_length_m, self.sk.height_m)
        self.v = np.linspace(*U_RANGE, N_SPEEDS) * self.leg
        t = gait_timing(laws, self.v, self.body)
        self.L, self.duty, self.T = (np.asarray(x) for x in (t.stride_length_m, t.duty_factor, t.cycle_time_s))
        self.v_ref = U_REF * self.leg
        t_ref = gait_timing(laws, self.v_ref, self.body)
        start, self.k = planting.planted_at(self.sk, planting.planted_profile(self.sk), float(t_ref.stride_length_m),
                                            float(t_ref.duty_factor))
        self.base = np.asarray(default_profile(self.sk).angle_coef_rad).copy()     # trunk and arms: the builder's
        self.base[ROWS] = np.asarray(start.angle_coef_rad)[ROWS]
        self.rows, self.cols = ROWS, np.array(pelvis_harmonics(start.n_harmonics))
        root0 = np.asarray(start.root_coef_m)[:, self.cols].copy()
        root0[0] = 0.0
        self.theta0 = np.concatenate([self.base[self.rows].ravel(), root0.ravel(), np.zeros(self.base[self.rows].size + root0.size)])
        self.na, self.nr, self.H = self.base[self.rows].size, root0.size, start.n_harmonics

    def profiles(self, th) -> tuple[JointProfiles, SpeedSlope]:
        """(reference profile, SpeedSlope without a held range) of a parameter vector."""
        na, nr, H = self.na, self.nr, self.H
        part = lambda i, n, shape: th[i:i + n].reshape(shape)
        ang = jnp.asarray(self.base).at[self.rows].set(part(0, na, (3, -1)))
        root = jnp.zeros((2, 2 * H + 1)).at[:, self.cols].set(part(na, nr, (2, -1)))
        s_ang = jnp.zeros_like(ang).at[self.rows].set(part(na + nr, na, (3, -1)))
        s_root = jnp.zeros((2, 2 * H + 1)).at[:, self.cols].set(part(2 * na + nr, nr, (2, -1)))
        return JointProfiles(ang, root), SpeedSlope(JointProfiles(s_ang, s_root), self.v_ref)

    def points(self, th, phase, v):
        prof, slope = self.profiles(th)
        angles, root = speed_pose(prof, slope, phase, v)
        return planar_points(self.sk, angles, root)

    def speed_residuals(self, th, v, L, duty, T):
        ph = jnp.linspace(0.0, duty, N_STANCE)
        pts = self.points(th, ph, v)
        dx, height = planting.pivot_steps(pts[:, HEEL], pts[:, TOE], xp=jnp)
        slip = (dx + L * jnp.diff(ph)) * 3e3
        ends = jnp.array([duty + planting.CLEAR_AWAY_S / T, 1 - planting.CLEAR_AWAY_S / T])   # where the clearance starts
        sw = jnp.concatenate([duty + (1 - duty) * jnp.arange(1, N_SWING + 1) / (N_SWING + 1), ends])
        pw = self.points(th, sw, v)
        low = jnp.minimum(pw[:, HEEL, 1], pw[:, TOE, 1])
        need = jnp.where(jnp.minimum(sw - duty, 1 - sw) * T >= planting.CLEAR_AWAY_S - 1e-9, planting.SWING_CLEARANCE_M, 0.0)
        prof, slope = self.profiles(th)
        ang = speed_pose(prof, slope, jnp.linspace(0.0, 1.0, 64, endpoint=False), v)[0]
        floors = [jax.nn.relu(jnp.deg2rad(lo) - ang[:, POSE_ANGLES.index(f"r_{j}")]) * 100 for j, lo in JOINT_FLOOR_DEG.items()]
        return jnp.concatenate([slip, height * 1e3, jax.nn.relu(need - low) * 1e4, *floors])

    def residuals(self, th, _=None):
        na, nr, t0 = self.na, self.nr, self.theta0
        pelvis = np.repeat(REG_PELVIS_LEG, nr // 2)
        prior = [jnp.rad2deg(th[:na] - t0[:na]) / REG_ANGLE_DEG, (th[na:na + nr] - t0[na:na + nr]) / self.leg / pelvis,
                 jnp.rad2deg(th[na + nr:2 * na + nr]) * self.leg / REG_SLOPE_DEG, th[2 * na + nr:] / pelvis]
        return jnp.concatenate([self.speed_residuals(th, *x) for x in zip(self.v, self.L, self.duty, self.T)] + prior)


def solve(steps: int):
    pb = Problem()
    sol = optx.least_squares(pb.residuals, optx.LevenbergMarquardt(rtol=1e-9, atol=1e-9), jnp.asarray(pb.theta0),
                             max_steps=steps, throw=False)
    return pb, np.asarray(sol.value), int(sol.stats["num_steps"])


def constants(pb: Problem, th) -> dict:
    """The stored constants (gaitfit/model/planted_default.py's units: degrees, leg lengths, per leg/s)."""
    prof, slope = pb.profiles(jnp.asarray(th))
    a, sa = np.rad2deg(np.asarray(prof.angle_coef_rad)), np.rad2deg(np.asarray(slope.slope.angle_coef_rad)) * pb.leg
    r, sr = np.asarray(prof.root_coef_m) / pb.leg, np.asarray(slope.slope.root_coef_m)
    return {"PLANTED_DEFAULT_DEG": {j: peaks_from_series(a[i]) for j, i in zip(planting.SWING_JOINTS, pb.rows)},
            "PLANTED_DEFAULT_SLOPE_DEG": {j: peaks_from_series(sa[i]) for j, i in zip(planting.SWING_JOINTS, pb.rows)},
            "PLANTED_DEFAULT_PELVIS_LEG": {c: peaks_from_series(r[i], 6) for i, c in enumerate("xy")},
            "PLANTED_DEFAULT_PELVIS_SLOPE_LEG": {c: peaks_from_series(sr[i], 6) for i, c in enumerate("xy")}}


CHECK_SPEEDS_MPS = (2.5, 3.0, 3.5, 4.0, 4.5)
CHECK_DURATION_S, CHECK_SETTLE_S, CHECK_FPS = 8.0, 1.0, 120.0


def check_rows(height_m: float, mode: str, speeds_mps=CHECK_SPEEDS_MPS, duration_s: float = CHECK_DURATION_S) -> list[dict]:
    """The stored constants replayed through the runtime (gaitfit.model.profile.paper_default_profile, constant-speed
    pulses 1 cm apart, no pinning, 120 fps, the first second left out): per speed the contact point's slide
    per stance (gaitfit.model.contact, as bench/bench_sliding.py), the stance foot's height, the swing foot's
    lowest point away from its contacts, the pelvis's ranges and the leg joints' ranges, one row per speed."""
    prof = paper_default_profile(height_m)
    rows = []
    for v in (x * height_m / DEFAULT_HEIGHT_M for x in speeds_mps):
        n = int(duration_s * v / 0.01)
        stream, metrics = replay_frames([prof], PulseLog(np.arange(n), np.arange(n) * 0.01 / v, 0.01), mode=mode,
                                        fps=CHECK_FPS, pin_feet=False)
        frames = [f[0] for f in stream if f[0].t_s > CHECK_SETTLE_S]
        slide = np.array([s["slide_contact_m"] for s in metrics[0].slide.stances if s["t_start_s"] > CHECK_SETTLE_S])
        t = np.array([f.t_s for f in frames])
        stance_h, swing_low = 0.0, np.inf
        for k, foot in enumerate("RL"):
            low = np.array([min(f.points_m[_HEEL[foot], 1], f.points_m[_TOE[foot], 1]) for f in frames])
            down = np.array([f.contact[k] for f in frames])
            edges = t[np.flatnonzero(np.diff(down.astype(int)))]
            away = np.array([np.abs(edges - x).min() for x in t]) >= planting.CLEAR_AWAY_S + 1 / CHECK_FPS
            away &= (t > edges[0]) & (t < edges[-1])
            stance_h, swing_low = max(stance_h, np.abs(low[down]).max()), min(swing_low, low[~down & away].min())
        pelvis = np.array([f.points_m[MODEL_POINTS.index("pelvis")] for f in frames])
        ang = np.rad2deg(np.array([f.angles_rad for f in frames]))
        rows.append({"name": prof.name, "speed_mps": v, "slide_m": slide, "stance_height_m": float(stance_h),
                     "swing_low_m": float(swing_low), "pelvis_range_m": (float(np.ptp(pelvis[:, 0])), float(np.ptp(pelvis[:, 1]))),
                     "joint_range_deg": {j: (float(ang[:, i].min()), float(ang[:, i].max()))
                                         for j, i in zip(planting.SWING_JOINTS, POSE)}})
    return rows
