"""From FTMS speed and distance notifications to belt pulses at the configured delta_s (pure).

An FTMS treadmill reports its belt speed v_k (and often its odometer D_k, whole metres)
about once a second, at notification times t_k. The pulse log wants one pulse per
delta_s_m of belt travel, so the belt position s(t) is rebuilt between notifications:

  speed   linear between notifications: v(t) = v_{k-1} + a tau, a = (v_k - v_{k-1}) / dt,
          tau = t - t_{k-1}, dt = t_k - t_{k-1} (no jumps: a speed step shows as a ramp
          over one notification period);
  travel  ds_v = (v_{k-1} + v_k) dt / 2 (trapezoid), s(tau) = v_{k-1} tau + a tau^2 / 2;
  odometer  when D_k is sent, the position is kept within `distance_tolerance_m` (the
          odometer's 1 m resolution) of D_k - D_ref: an error e = D_k - D_ref - (s_{k-1} + ds_v)
          beyond the tolerance is taken up in this segment, ds = ds_v + e -/+ tolerance
          (the speed profile scaled by ds / ds_v, so pulses stay ordered). An error larger
          than `distance_jump_m`, or D_k < D_{k-1} ("distance going backwards": the treadmill
          reset its odometer or sent garbage), is not followed: the odometer is re-referenced
          at the current position and counted (`distance_backwards`, `distance_jumps`);
  pulses  pulse n (seq n - 1) sits at s = n delta_s, at the tau solving
          v_{k-1} tau + a tau^2 / 2 = x (x the scaled distance into the segment):
          tau = 2 x / (v_{k-1} + sqrt(v_{k-1}^2 + 2 a x)), stable for a -> 0.

Pulses are known only up to the latest notification: they come one notification
period late (see docs/treadmill.md for what the live runtime does about it).
`rebaseline()` after a reconnect: the next notification starts a new segment (the belt
travel while disconnected is unknown; seq goes on without a jump, as with HID).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

DISTANCE_TOLERANCE_M = 1.0
DISTANCE_JUMP_M = 10.0


@dataclass
class PulsePlacer:
    delta_s_m: float
    distance_tolerance_m: float = DISTANCE_TOLERANCE_M
    distance_jump_m: float = DISTANCE_JUMP_M
    counts: dict = field(default_factory=lambda: dict.fromkeys(
        ("notifications", "distance_corrections", "distance_backwards", "distance_jumps"), 0))

    def __post_init__(self):
        self.position_m, self.pulses = 0.0, 0          # pulses placed so far: the next is at (pulses + 1) delta_s
        self._prev: tuple[float, float] | None = None  # (t_s, speed_mps) of the last notification
        self._d_prev = self._d_ref = None
        self.last_event: str | None = None

    def rebaseline(self) -> None:
        self._prev, self._d_prev, self._d_ref = None, None, None

    def feed(self, t_s: float, speed_mps: float, distance_m: float | None = None) -> list[tuple[int, float]]:
        """One notification -> the pulses (seq, t_s) between the previous one and this one."""
        self.counts["notifications"] += 1
        prev, self._prev = self._prev, (float(t_s), float(speed_mps))
        if prev is None or t_s <= prev[0]:
            self._reference(distance_m, self.position_m)
            return []
        t0, v0 = prev
        dt = t_s - t0
        ds_v = 0.5 * (v0 + speed_mps) * dt
        ds = self._reconcile(ds_v, distance_m)
        out = self._place(t0, dt, v0, speed_mps, ds_v, ds)
        self.position_m += ds
        return out

    def _reference(self, distance_m, at_m: float) -> None:
        if distance_m is not None:
            self._d_ref, self._d_prev = distance_m - at_m, distance_m

    def _reconcile(self, ds_v: float, distance_m) -> float:
        if distance_m is None:
            return ds_v
        if self._d_ref is None:
            self._reference(distance_m, self.position_m + ds_v)
            return ds_v
        backwards = distance_m < self._d_prev
        e = distance_m - self._d_ref - (self.position_m + ds_v)
        if backwards or abs(e) > self.distance_jump_m:
            self.counts["distance_backwards" if backwards else "distance_jumps"] += 1
            self.last_event = (f"distance {'went backwards' if backwards else 'jumped'} from {self._d_prev:g} m "
                               f"to {distance_m:g} m: odometer re-referenced, pulses follow the speed")
            self._reference(distance_m, self.position_m + ds_v)
            return ds_v
        self._d_prev = distance_m
        if abs(e) <= self.distance_tolerance_m:
            return ds_v
        self.counts["distance_corrections"] += 1
        return max(0.0, ds_v + e - math.copysign(self.distance_tolerance_m, e))

    def _place(self, t0, dt, v0, v1, ds_v, ds) -> list[tuple[int, float]]:
        n_end = math.floor((self.position_m + ds) / self.delta_s_m + 1e-9)
        a = (v1 - v0) / dt
        out = []
        for n in range(self.pulses + 1, n_end + 1):
            x = n * self.delta_s_m - self.position_m
            out.append((n - 1, t0 + min(dt, max(0.0, self._tau(x, dt, v0, a, ds_v, ds)))))
        self.pulses = max(self.pulses, n_end)
        return out

    @staticmethod
    def _tau(x: float, dt: float, v0: float, a: float, ds_v: float, ds: float) -> float:
        if ds_v <= 0.0:
            return dt * x / ds                        # the odometer moved with the speed at 0: uniform
        x *= ds_v / ds
        root = math.sqrt(max(0.0, v0 * v0 + 2.0 * a * x))
        return 2.0 * x / (v0 + root) if v0 + root > 0 else dt
