"""The paper's runtime: pulses -> speed and distance -> phase -> a keyframe per pulse ->
in-between frames at the render clock, for one runner.

Modes:
  "lt"     eq 13-14: at each keyframe pulse the pose there (K0, the pose being shown, so
           nothing jumps) and the keyframe at the next pulse, predicted from the current
           speed (T = pulses_per_keyframe * delta_s / v, phase and distance from the
           display clock), are linearly interpolated over T; a late pulse holds K1.
  "exact"  the profile evaluated at the display clock's phase at every frame.
Foot pinning (optional) shifts the body fore-aft so that the stance foot's sole point
stays put in the world (moves backwards with the belt in the treadmill frame); the shift
blends back to zero over the flight phase, so it never jumps.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from gaitfit.errors import InputError
from gaitfit.model.keyframes import lt_lerp
from gaitfit.runtime.model import RuntimeModel
from gaitfit.runtime.phase import PhaseIntegrator, PhaseSettings
from gaitfit.model.skeleton import MODEL_POINTS
from gaitfit.model.speed import SpeedEstimator, SpeedSettings

MODES = ("lt", "exact")
DEFAULT_MODE = "lt"
DEFAULT_SPEED_WINDOW_S = 0.2
OVERDUE_FACTOR = 1.5       # a row later than this many expected intervals bounds the speed
KEY_DT_GAIN = 0.2          # running mean gain of the interval between keyframe rows
MIN_KEY_SPEED_MPS = 0.02   # below this a keyframe interval is not predicted: the pose holds
_HEEL = {f: MODEL_POINTS.index(f"{f}.heel") for f in "RL"}
_TOE = {f: MODEL_POINTS.index(f"{f}.toe") for f in "RL"}


@dataclass(frozen=True)
class Frame:
    """One rendered pose. points_m: [point, 2] treadmill frame (x forward, y up), pin included."""

    index: int
    t_s: float
    phase: float              # unwrapped strides since the start
    distance_m: float         # displayed belt distance (world travel)
    speed_mps: float          # displayed speed
    stride_length_m: float
    angles_rad: np.ndarray    # POSE_ANGLES order
    points_m: np.ndarray
    pin_offset_m: float
    contact: tuple            # (right on belt, left on belt)
    compute_s: float          # time to compute this pose

    @property
    def cadence_spm(self) -> float:
        return 120.0 * self.speed_mps / self.stride_length_m

    def sole_x_m(self, foot: str) -> float:
        """Treadmill-frame x of the sole midpoint (heel-toe) of foot 'R' or 'L'."""
        return 0.5 * float(self.points_m[_HEEL[foot], 0] + self.points_m[_TOE[foot], 0])


@dataclass
class _Key:
    t_s: float
    T_s: float
    distance_m: float
    phase: float
    root_xy_m: np.ndarray
    theta_rad: np.ndarray


def _lerp_key(k0: _Key, k1: _Key, t_s: float) -> _Key:
    u = 1.0 if k1.T_s <= 0 else min(max((t_s - k0.t_s) / k1.T_s, 0.0), 1.0)
    return _Key(t_s, 0.0, lt_lerp(k0.distance_m, k1.distance_m, u), lt_lerp(k0.phase, k1.phase, u),
                lt_lerp(k0.root_xy_m, k1.root_xy_m, u), lt_lerp(k0.theta_rad, k1.theta_rad, u))


@dataclass
class _Pin:
    anchor: dict = field(default_factory=dict)   # foot -> world x of the sole while pinned
    offset_m: float = 0.0
    release: tuple | None = None                  # (offset at release, phase at release)


class Runtime:
    """Feed pulses with push() (and gap() when the treadmill goes away), ask frame(t)."""

    def __init__(self, model: RuntimeModel, *, delta_s_m: float, mode: str = DEFAULT_MODE, pin_feet: bool = False,
                 pulses_per_keyframe: int = 1, keyframes_per_stride: int | None = None, speed_window_s: float = DEFAULT_SPEED_WINDOW_S,
                 speed_settings: SpeedSettings = SpeedSettings(), phase_settings: PhaseSettings = PhaseSettings()):
        if mode not in MODES:
            raise InputError(f"mode = {mode!r}; expected one of {MODES}")
        if pulses_per_keyframe < 1:
            raise InputError(f"pulses_per_keyframe = {pulses_per_keyframe}; expected an integer >= 1")
        self.model, self.mode, self.pin_feet, self.delta_s_m = model, mode, pin_feet, float(delta_s_m)
        if keyframes_per_stride is not None and keyframes_per_stride < 1:
            raise InputError(f"keyframes_per_stride = {keyframes_per_stride}; expected an integer >= 1")
        self.ppk, self.keyframes_per_stride = int(pulses_per_keyframe), keyframes_per_stride
        self.est = SpeedEstimator(delta_s_m=delta_s_m, settings=speed_settings, window_s=speed_window_s)
        self.clock = PhaseIntegrator(model.stride_length_m, settings=phase_settings)
        self.last_pulse: tuple | None = None   # (t_s, estimator distance)
        self.keys: tuple[_Key, _Key] | None = None
        self._pulses_since_key, self._pin, self._index, self._t_prev = 0, _Pin(), 0, -math.inf
        self.keyframes, self._key_dt_s, self._t_last_key, self._row_dt_s, self._t_last_row = 0, 0.0, None, 0.0, None

    def push(self, seq: int, t_s: float) -> None:
        """One pulse row from the treadmill (timestamps never decrease)."""
        before = self.est.distance_m, self.est.pulses
        self.est.push(seq, t_s)
        if (self.est.distance_m, self.est.pulses) == before and self.last_pulse is not None:
            return                                   # duplicate or bounce: nothing new
        self.last_pulse = (t_s, self.est.distance_m)
        self._row_dt_s = self._running_interval(self._row_dt_s, self._t_last_row, t_s)
        self._t_last_row = t_s
        self._pulses_since_key += 1
        if self.mode == "lt" and self.clock.state is not None and self._pulses_since_key >= self._pulses_per_key():
            self._pulses_since_key = 0
            self._key_dt_s = self._running_interval(self._key_dt_s, self._t_last_key, t_s)
            self._t_last_key = t_s
            self._new_key(max(t_s, self._t_prev))

    def gap(self, t_start_s: float, t_end_s: float = math.inf) -> None:
        """No data from t_start_s (unplugged): the speed is unknown and the avatar glides to a stop."""
        self.est.mark_gap(t_start_s, t_end_s)

    def _speed(self, t_s: float) -> float:
        if self.last_pulse is None:
            return math.nan
        return self.est.speed_at(max(t_s, self.last_pulse[0]))

    def _pose_key(self, t_s, distance_m, phase, speed_mps=None) -> _Key:
        """The pose at a phase and belt speed (None: the profile's reference speed)."""
        m = self.model
        return _Key(t_s, 0.0, distance_m, phase, m.root_xy_m(phase, speed_mps), m.angles_rad(phase, speed_mps))

    def _new_key(self, t_key: float, T_s: float | None = None) -> None:
        """K0 = the pose shown at t_key; K1 = the keyframe at the next keyframe event, expected
        after T = max(keyframe distance / speed, typical interval between keyframe rows)
        (or after T_s: an overdue pulse makes the keyframes follow the display clock)."""
        now = max(t_key, self.clock.state.t_s)
        pred = self.clock.predict(now)
        k0 = _lerp_key(*self.keys, t_key) if self.keys else self._pose_key(t_key, pred.distance_m, pred.phase, pred.rate_mps)
        if T_s is None:
            v = self._speed(now)
            if not v > MIN_KEY_SPEED_MPS:
                self.keys = (k0, _Key(t_key, 0.0, k0.distance_m, k0.phase, k0.root_xy_m, k0.theta_rad))
                return
            T_s = max(self._pulses_per_key() * self.delta_s_m / v, self._key_dt_s)
        T = T_s
        r = pred.rate_mps
        phase1 = max(k0.phase, pred.phase + r * T / self.model.stride_length_m(r))
        k1 = self._pose_key(now + T, max(k0.distance_m, pred.distance_m + r * T), phase1, r)
        k1.T_s = now + T - t_key
        self.keys, self.keyframes = (k0, k1), self.keyframes + 1

    def _pulses_per_key(self) -> int:
        """pulses_per_keyframe, or (with keyframes_per_stride N) the pulses in 1/N of the current stride."""
        if self.keyframes_per_stride is None:
            return self.ppk
        stride = self.model.stride_length_m(self.clock.state.rate_mps if self.clock.state else 0.0)
        return max(1, round(stride / (self.keyframes_per_stride * self.delta_s_m)))

    def _running_interval(self, mean_s: float, t_last_s: float | None, t_s: float) -> float:
        """Running mean of the time between rows (rows may carry several pulses); stops excluded."""
        if t_last_s is None or not 0 < t_s - t_last_s < self.est.timeout_s:
            return mean_s
        dt = t_s - t_last_s
        return dt if mean_s == 0 else mean_s + KEY_DT_GAIN * (dt - mean_s)

    def _speed_bound(self, t_s: float, v: float) -> float:
        """No pulse for longer than expected: the belt is at most as fast as one more row would say."""
        expected = max(self.delta_s_m / v, self._row_dt_s) if v > 0 else 0.0
        waited = t_s - self.last_pulse[0]
        return v if waited <= OVERDUE_FACTOR * expected else v * OVERDUE_FACTOR * expected / waited

    def _tick_clock(self, t_s: float):
        v = self._speed(t_s)
        if self.clock.state is None:
            if not v > 0:
                return None, v
            t_k, d_k = self.last_pulse
            self.clock.start(t_s, self.clock.target_m(t_s, t_k, d_k, v, self.delta_s_m), v)
            if self.mode == "lt":
                self._new_key(t_s)
            return self.clock.state, v
        if self.last_pulse is None or math.isnan(v):
            return self.clock.advance(t_s, None, v), v
        t_k, d_k = self.last_pulse
        v = self._speed_bound(t_s, v)
        return self.clock.advance(t_s, self.clock.target_m(t_s, t_k, d_k, v, self.delta_s_m), v), v

    def frame(self, t_s: float) -> Frame:
        """The pose at render time t_s (render times must not decrease)."""
        c0 = time.perf_counter()
        t_s, t_prev = max(float(t_s), self._t_prev), self._t_prev
        st, _ = self._tick_clock(t_s)
        self._t_prev = t_s
        rate = st.rate_mps if st else 0.0
        if st is None:
            key = self._pose_key(t_s, 0.0, 0.0)
        elif self.mode == "lt" and self.keys:
            if t_s > self.keys[1].t_s:          # next pulse overdue: keep going with the display clock
                self._new_key(self.keys[1].t_s, T_s=max(t_s - t_prev, 1e-3))
            key = _lerp_key(*self.keys, t_s)
        else:
            key = self._pose_key(t_s, st.distance_m, st.phase, st.rate_mps)
        m = self.model
        duty = m.duty_factor(rate)
        contact = (key.phase % 1.0 < duty, (key.phase - 0.5) % 1.0 < duty)
        points = m.points_m(key.theta_rad, key.root_xy_m)
        pin = self._pin_offset(points, key, contact, duty) if self.pin_feet else 0.0
        points[:, 0] += pin
        f = Frame(self._index, t_s, key.phase, key.distance_m, rate, m.stride_length_m(rate), key.theta_rad,
                  points, pin, contact, time.perf_counter() - c0)
        self._index += 1
        return f

    def _pin_offset(self, points, key: _Key, contact, duty: float) -> float:
        p = self._pin
        for foot, down in zip("RL", contact):
            sole_world = 0.5 * (points[_HEEL[foot], 0] + points[_TOE[foot], 0]) + key.distance_m
            if down and foot not in p.anchor:
                p.anchor[foot] = sole_world + p.offset_m
            elif not down and foot in p.anchor:
                del p.anchor[foot]
                p.release = (p.offset_m, key.phase)
            if down:
                p.offset_m = p.anchor[foot] - sole_world
        if not p.anchor and p.release is not None:
            c_rel, ph_rel = p.release
            flight = max(0.5 - duty, 1e-3)
            p.offset_m = c_rel * max(0.0, 1.0 - (key.phase - ph_rel) / flight)
        return p.offset_m
