"""A small NumPy evaluation of one runner for the render loop (no per-frame JAX dispatch).

eq 1-4 are the profile's own law objects evaluated on plain floats (gaitfit.model.laws.evaluate_laws);
the joint profiles use gaitfit.model.motion's Fourier basis and side mapping (left side half a
cycle later, each leg its own series where the profile has them: side_coefs) and the model points gaitfit.model.skeleton's rotation-angle chain (eq 10-12), each
with numpy as its array namespace: one definition, no per-frame JAX dispatch.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from gaitfit.model.laws import MIN_LAW_SPEED_MPS, GaitLaws, evaluate_laws, normalization_units
from gaitfit.model.profile import RunnerProfile
from gaitfit.model.motion import angles_from_series, fourier_basis, side_coefs, stride_geared_offset
from gaitfit.model.skeleton import SEGMENTS, chain_points, link_lengths


class _PlainForm:
    """A law form's coefficients as plain float attributes, called through the form class's own
    __call__ (the same code as the fit's; attribute access on an equinox Module costs ~0.6 us)."""

    def __init__(self, form):
        self.__dict__.update({k: float(v) for k, v in form.coefficients().items()})
        self._call = type(form).__call__

    def __call__(self, *args, **kwargs):
        return self._call(self, *args, **kwargs)


def plain_laws(laws: GaitLaws) -> SimpleNamespace:
    """The laws' forms on plain floats, for evaluate_laws in the render loop."""
    return SimpleNamespace(normalization=laws.normalization, **{r: _PlainForm(f) for r, f in laws.forms().items()})


def _slope_fields(slope) -> dict:
    if slope is None:
        return {}
    gear = None
    if slope.gearing is not None:
        lu, tu = normalization_units(slope.gearing.laws.normalization, slope.gearing.body)
        gear = (plain_laws(slope.gearing.laws), float(lu), float(tu))
    return dict(angle_slope_rad=np.asarray(slope.slope.angle_coef_rad, dtype=float),
                delta_slope_rad=_optional(slope.slope.side_delta_rad),
                root_slope_m=np.asarray(slope.slope.root_coef_m, dtype=float),
                reference_speed_mps=float(slope.reference_speed_mps),
                speed_range_mps=(float(slope.speed_min_mps), float(slope.speed_max_mps)), slope_gearing=gear)


def _optional(x):
    return None if x is None else np.asarray(x, dtype=float)


@dataclass(frozen=True)
class RuntimeModel:
    """Plain-float copy of a RunnerProfile: laws at one speed, angles and points at one phase
    (and speed, where the profile has a speed slope)."""

    name: str
    laws: SimpleNamespace        # the profile's law forms on plain floats (plain_laws)
    length_unit_m: float
    time_unit_s: float
    angle_coef_rad: np.ndarray   # [joint, 2H+1], PROFILE_JOINTS order
    root_coef_m: np.ndarray      # [2, 2H+1]
    lengths_m: dict
    heel_back_m: float
    heel_down_m: float
    hip_half_width_m: float
    shoulder_half_width_m: float
    link_lengths_m: np.ndarray   # gaitfit.model.skeleton.LINKS order
    angle_slope_rad: np.ndarray | None = None   # per m/s of dv about reference_speed_mps (RunnerProfile.speed_slope)
    root_slope_m: np.ndarray | None = None
    reference_speed_mps: float = 0.0
    speed_range_mps: tuple[float, float] = (-math.inf, math.inf)   # the slope is held outside it
    slope_gearing: tuple | None = None   # SpeedSlope.gearing: (its laws on plain floats, length unit, time unit)
    angle_delta_rad: np.ndarray | None = None   # right - left series (JointProfiles.side_delta_rad), None: symmetric
    delta_slope_rad: np.ndarray | None = None   # its change per m/s of dv
    _coef_cache: list = field(default_factory=lambda: [None, None, None], repr=False, compare=False)

    @classmethod
    def from_profile(cls, p: RunnerProfile) -> "RuntimeModel":
        lu, tu = normalization_units(p.laws.normalization, p.body)
        sk = p.skeleton
        return cls(name=p.name, laws=plain_laws(p.laws), length_unit_m=float(lu), time_unit_s=float(tu),
                   angle_coef_rad=np.asarray(p.profile.angle_coef_rad, dtype=float),
                   root_coef_m=np.asarray(p.profile.root_coef_m, dtype=float),
                   angle_delta_rad=_optional(p.profile.side_delta_rad),
                   lengths_m=dict(zip(SEGMENTS, np.asarray(sk.lengths_m, dtype=float).tolist())),
                   heel_back_m=float(sk.heel_back_m), heel_down_m=float(sk.heel_down_m),
                   hip_half_width_m=float(sk.hip_half_width_m), shoulder_half_width_m=float(sk.shoulder_half_width_m),
                   link_lengths_m=np.asarray(link_lengths(sk), dtype=float), **_slope_fields(p.speed_slope))

    @property
    def n_harmonics(self) -> int:
        return (self.angle_coef_rad.shape[1] - 1) // 2

    def timing(self, speed_mps: float) -> tuple[float, float, float, float]:
        """Eq 1-4 (gaitfit.model.laws.evaluate_laws) at MIN_LAW_SPEED_MPS or faster: stride m, cycle, support, flight s."""
        v = max(float(speed_mps), MIN_LAW_SPEED_MPS)
        return evaluate_laws(self.laws, v, self.length_unit_m, self.time_unit_s)

    def stride_length_m(self, speed_mps: float) -> float:
        """Eq 1 in metres (at MIN_LAW_SPEED_MPS or faster)."""
        return self.timing(speed_mps)[0]

    def duty_factor(self, speed_mps: float) -> float:
        """Support time (eq 3) over cycle time (eq 2), clipped to [0, 1]."""
        _, cycle_s, support_s, _ = self.timing(speed_mps)
        return min(max(support_s / cycle_s, 0.0), 1.0)

    def coef_at(self, speed_mps: float | None) -> tuple[np.ndarray, np.ndarray]:
        """(angle, root) coefficients at a belt speed: gaitfit.model.motion.speed_pose's profile plus
        dv(v) x slope (gaitfit.model.motion.speed_offset_mps), here on the coefficients (the series are
        linear in them), kept for the last speed asked. None, or a profile without a slope: the
        profile itself. angle: [joint, 2H+1] for a symmetric profile, else [2, joint, 2H+1], the
        right's and the left's (gaitfit.model.motion.side_coefs)."""
        if speed_mps is None or self.angle_slope_rad is None:
            return self._sided(self.angle_coef_rad, self.angle_delta_rad), self.root_coef_m
        cache = self._coef_cache
        if cache[0] != speed_mps:
            lo, hi = self.speed_range_mps
            dv = self._speed_offset_mps(min(max(float(speed_mps), lo), hi))
            delta = self.angle_delta_rad
            if self.delta_slope_rad is not None:
                delta = (0.0 if delta is None else delta) + dv * self.delta_slope_rad
            cache[:] = (speed_mps, self._sided(self.angle_coef_rad + dv * self.angle_slope_rad, delta),
                        self.root_coef_m + dv * self.root_slope_m)
        return cache[1], cache[2]

    @staticmethod
    def _sided(shared: np.ndarray, delta: np.ndarray | None) -> np.ndarray:
        return shared if delta is None else np.stack(side_coefs(shared, delta))

    def _speed_offset_mps(self, v: float) -> float:
        """gaitfit.model.motion.speed_offset_mps at a speed already clipped to the slope's range."""
        v_ref = self.reference_speed_mps
        if self.slope_gearing is None:
            return v - v_ref
        laws, lu, tu = self.slope_gearing
        return stride_geared_offset(v, v_ref, lambda u: evaluate_laws(laws, max(u, MIN_LAW_SPEED_MPS), lu, tu)[0])

    def angles_rad(self, phase: float, speed_mps: float | None = None) -> np.ndarray:
        """POSE_ANGLES (radians) at one phase (and belt speed, for a profile with a speed slope)."""
        basis = fourier_basis(np.array([phase, phase + 0.5]), self.n_harmonics, xp=np)
        coef = self.coef_at(speed_mps)[0]
        if coef.ndim == 2:                         # symmetric: one series for both sides
            series = basis @ coef.T
            return angles_from_series(series[0], series[1], xp=np)
        return angles_from_series(coef[0] @ basis[0], coef[1] @ basis[1], xp=np)

    def root_xy_m(self, phase: float, speed_mps: float | None = None) -> np.ndarray:
        """Pelvis (fore-aft offset, height above the belt) at one phase (and belt speed)."""
        return self.coef_at(speed_mps)[1] @ fourier_basis(phase, self.n_harmonics, xp=np)

    def points_m(self, angles_rad: np.ndarray, root_xy_m) -> np.ndarray:
        """Planar chain (eq 10-12): [point, 2] in MODEL_POINTS order."""
        return chain_points(self.link_lengths_m, angles_rad, root_xy_m, xp=np)
