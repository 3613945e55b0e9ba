"""A small NumPy evaluation of one runner for the render loop (no per-frame JAX dispatch).

The same equations as the JAX core, written again in NumPy (tests compare the two):
eq 1-3 of the laws at one speed, the Fourier joint profiles over phase (left side half a
cycle later) and the planar rotation-angle chain (eq 10-12) for the model points.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitfit.angles import POSE_ANGLES, PROFILE_JOINTS
from gaitfit.laws import normalization_units
from gaitfit.profile import RunnerProfile
from gaitfit.skeleton import MODEL_POINTS, SEGMENTS

MIN_LAW_SPEED_MPS = 0.05   # stride length and duty are evaluated at no slower speed than this
_J = {name: i for i, name in enumerate(PROFILE_JOINTS)}
_A = {name: i for i, name in enumerate(POSE_ANGLES)}
_P = {name: i for i, name in enumerate(MODEL_POINTS)}
# (pose angle, profile joint, phase offset): the left side is the right half a cycle later
_ANGLE_SOURCES = tuple((n, "trunk_lean" if n == "trunk_lean" else n.split("_", 1)[1],
                        0.5 if n.startswith("l_") else 0.0) for n in POSE_ANGLES)

_SIDE_IDX = np.array([1 if off else 0 for _, _, off in _ANGLE_SOURCES])
_JOINT_IDX = np.array([_J[j] for _, j, _ in _ANGLE_SOURCES])


@dataclass(frozen=True)
class RuntimeModel:
    """Plain-float copy of a RunnerProfile: laws at one speed, angles and points at one phase."""

    name: str
    a: float
    b: float
    c1: float
    c0: float
    length_unit_m: float
    time_unit_s: float
    angle_coef_rad: np.ndarray   # [joint, 2H+1], PROFILE_JOINTS order
    root_coef_m: np.ndarray      # [2, 2H+1]
    lengths_m: dict
    heel_back_m: float
    heel_down_m: float
    hip_half_width_m: float
    shoulder_half_width_m: float

    @classmethod
    def from_profile(cls, p: RunnerProfile) -> "RuntimeModel":
        lu, tu = normalization_units(p.laws.normalization, p.body)
        sk = p.skeleton
        return cls(name=p.name, a=float(p.laws.a), b=float(p.laws.b), c1=float(p.laws.c1), c0=float(p.laws.c0),
                   length_unit_m=float(lu), time_unit_s=float(tu),
                   angle_coef_rad=np.asarray(p.profile.angle_coef_rad, dtype=float),
                   root_coef_m=np.asarray(p.profile.root_coef_m, dtype=float),
                   lengths_m=dict(zip(SEGMENTS, np.asarray(sk.lengths_m, dtype=float).tolist())),
                   heel_back_m=float(sk.heel_back_m), heel_down_m=float(sk.heel_down_m),
                   hip_half_width_m=float(sk.hip_half_width_m), shoulder_half_width_m=float(sk.shoulder_half_width_m))

    @property
    def n_harmonics(self) -> int:
        return (self.angle_coef_rad.shape[1] - 1) // 2

    def stride_length_m(self, speed_mps: float) -> float:
        """Eq 1 in metres (at MIN_LAW_SPEED_MPS or faster)."""
        v = max(float(speed_mps), MIN_LAW_SPEED_MPS)
        return self.length_unit_m * self.a * (v * self.time_unit_s / self.length_unit_m) ** self.b

    def duty_factor(self, speed_mps: float) -> float:
        """Support time (eq 3) over cycle time (eq 2), clipped to [0, 1]."""
        v = max(float(speed_mps), MIN_LAW_SPEED_MPS)
        cycle_s = self.stride_length_m(v) / v
        return min(max((self.c1 * cycle_s + self.c0 * self.time_unit_s) / cycle_s, 0.0), 1.0)

    def _basis(self, phase: float) -> np.ndarray:
        k = np.arange(1, self.n_harmonics + 1)
        arg = 2 * np.pi * k * phase
        out = np.empty(2 * self.n_harmonics + 1)
        out[0], out[1::2], out[2::2] = 1.0, np.cos(arg), np.sin(arg)
        return out

    def angles_rad(self, phase: float) -> np.ndarray:
        """POSE_ANGLES (radians) at one phase."""
        both = np.stack([self.angle_coef_rad @ self._basis(phase), self.angle_coef_rad @ self._basis(phase + 0.5)])
        return both[_SIDE_IDX, _JOINT_IDX]

    def root_xy_m(self, phase: float) -> np.ndarray:
        """Pelvis (fore-aft offset, height above the belt) at one phase."""
        return self.root_coef_m @ self._basis(phase)

    def points_m(self, angles_rad: np.ndarray, root_xy_m) -> np.ndarray:
        """Planar chain (eq 10-12): [point, 2] in MODEL_POINTS order."""
        return planar_chain(self, angles_rad, root_xy_m)


def _u(theta: float) -> np.ndarray:
    return np.array([np.cos(theta), np.sin(theta)])


def planar_chain(m: RuntimeModel, angles_rad, root_xy_m) -> np.ndarray:
    a, L = angles_rad, m.lengths_m
    out = np.empty((len(MODEL_POINTS), 2))
    o = np.asarray(root_xy_m, dtype=float)
    trunk = np.pi / 2 - a[_A["trunk_lean"]]
    neck = o + L["trunk"] * _u(trunk)
    for name, p in (("pelvis", o), ("R.hip", o), ("L.hip", o), ("neck", neck), ("R.shoulder", neck),
                    ("L.shoulder", neck), ("head", neck + L["head"] * _u(trunk))):
        out[_P[name]] = p
    for side, s in (("r", "R"), ("l", "L")):
        thigh = trunk + np.pi + a[_A[f"{side}_hip"]]
        shank = thigh - a[_A[f"{side}_knee"]]
        foot = shank + np.pi / 2 + a[_A[f"{side}_ankle"]]
        upper = trunk + np.pi + a[_A[f"{side}_shoulder"]]
        knee = o + L[f"{side}_thigh"] * _u(thigh)
        ankle = knee + L[f"{side}_shank"] * _u(shank)
        elbow = neck + L[f"{side}_upper_arm"] * _u(upper)
        out[_P[f"{s}.knee"]], out[_P[f"{s}.ankle"]], out[_P[f"{s}.elbow"]] = knee, ankle, elbow
        out[_P[f"{s}.toe"]] = ankle + L[f"{side}_foot"] * _u(foot)
        out[_P[f"{s}.heel"]] = ankle - m.heel_back_m * _u(foot) - m.heel_down_m * _u(foot + np.pi / 2)
        out[_P[f"{s}.wrist"]] = elbow + L[f"{side}_forearm"] * _u(upper + a[_A[f"{side}_elbow"]])
    return out
