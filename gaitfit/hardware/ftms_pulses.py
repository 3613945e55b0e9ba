"""From FTMS speed and distance notifications to belt pulses at the configured delta_s (pure).

An FTMS treadmill reports its belt speed v_k (and often its odometer D_k, whole metres)
about once a second, at notification times t_k. The pulse log wants one pulse per
delta_s_m of belt travel, so the belt position s(t) is rebuilt between notifications:

  speed   linear between notifications: v(t) = v_{k-1} + a tau, a = (v_k - v_{k-1}) / dt,
          tau = t - t_{k-1}, dt = t_k - t_{k-1} (no jumps: a speed step shows as a ramp
          over one notification period);
  travel  ds_v = (v_{k-1} + v_k) dt / 2 (trapezoid), s(tau) = v_{k-1} tau + a tau^2 / 2;
  odometer  when D_k is sent, the position is pulled towards D_k - D_ref without ever making
          the speed jump: a correction speed c, linear in time like the speed, is added
          (u = v + c). At notification k the error e = D_k - D_ref - (s_{k-1} + ds_v + c_{k-1} dt)
          beyond `distance_tolerance_m` sets c_k = CORRECTION_GAIN * excess / dt (proportional:
          a speed display that reads 3 % low settles with the pulses a little beyond the
          tolerance from the odometer and c = the 3 %; once the error is back inside, c
          returns to 0). The tolerance, 1.5 m, covers the odometer's whole metres twice (the
          reading and the reference each floor up to 1 m: their difference stays within 1 m)
          and the trapezoid's error over a speed step (under 0.6 m for 4 km/h). An error larger
          than `distance_jump_m`, or D_k < D_{k-1} ("distance going backwards": the treadmill
          reset its odometer or sent garbage), is not followed: the odometer is re-referenced
          at the current position and counted (`distance_backwards`, `distance_jumps`);
  pulses  pulse n (seq n - 1) sits at s = n delta_s, at the tau solving
          u_{k-1} tau + a tau^2 / 2 = x (x the distance into the segment, a = (u_k - u_{k-1}) / dt):
          tau = 2 x / (u_{k-1} + sqrt(u_{k-1}^2 + 2 a x)), stable for a -> 0.

Pulses are known only up to the latest notification: they come one notification
period late (see docs/treadmill.md for what the live runtime does about it).
`rebaseline()` after a reconnect: the next notification starts a new segment (the belt
travel while disconnected is unknown; seq goes on without a jump, as with HID).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

DISTANCE_TOLERANCE_M = 1.5
DISTANCE_JUMP_M = 10.0
CORRECTION_GAIN = 0.5      # of the excess error per notification, into the correction speed


@dataclass
class PulsePlacer:
    delta_s_m: float
    distance_tolerance_m: float = DISTANCE_TOLERANCE_M
    distance_jump_m: float = DISTANCE_JUMP_M
    counts: dict = field(default_factory=lambda: dict.fromkeys(
        ("notifications", "distance_corrections", "distance_backwards", "distance_jumps"), 0))

    def __post_init__(self):
        self.position_m, self.pulses, self.correction_mps = 0.0, 0, 0.0   # the next pulse is at (pulses + 1) delta_s
        self._prev: tuple[float, float] | None = None  # (t_s, speed_mps) of the last notification
        self._d_prev = self._d_ref = None
        self.last_event: str | None = None

    def rebaseline(self) -> None:
        self._prev, self._d_prev, self._d_ref, self.correction_mps = None, None, None, 0.0

    def feed(self, t_s: float, speed_mps: float, distance_m: float | None = None) -> list[tuple[int, float]]:
        """One notification -> the pulses (seq, t_s) between the previous one and this one."""
        self.counts["notifications"] += 1
        prev, self._prev = self._prev, (float(t_s), float(speed_mps))
        if prev is None or t_s <= prev[0]:           # the first one (or one stamped no later): no travel yet
            if self._d_ref is None:
                self._reference(distance_m, self.position_m)
            return []
        t0, v0 = prev
        dt = t_s - t0
        c0 = self.correction_mps
        self.correction_mps = CORRECTION_GAIN * self._excess(0.5 * (v0 + speed_mps) * dt + c0 * dt, distance_m) / dt
        u0, u1 = max(0.0, v0 + c0), max(0.0, speed_mps + self.correction_mps)
        ds = 0.5 * (u0 + u1) * dt
        out = self._place(t0, dt, u0, u1, ds)
        self.position_m += ds
        return out

    def _reference(self, distance_m, at_m: float) -> None:
        if distance_m is not None:
            self._d_ref, self._d_prev = distance_m - at_m, distance_m

    def _excess(self, ds_m: float, distance_m) -> float:
        """The odometer's disagreement with the position after ds_m more, beyond the tolerance."""
        if distance_m is None:
            return 0.0
        if self._d_ref is None:
            self._reference(distance_m, self.position_m + ds_m)
            return 0.0
        backwards = distance_m < self._d_prev
        e = distance_m - self._d_ref - (self.position_m + ds_m)
        if backwards or abs(e) > self.distance_jump_m:
            self.counts["distance_backwards" if backwards else "distance_jumps"] += 1
            self.last_event = (f"distance {'went backwards' if backwards else 'jumped'} from {self._d_prev:g} m "
                               f"to {distance_m:g} m: odometer re-referenced, pulses follow the speed")
            self._reference(distance_m, self.position_m + ds_m)
            return 0.0
        self._d_prev = distance_m
        if abs(e) <= self.distance_tolerance_m:
            return 0.0
        self.counts["distance_corrections"] += 1
        return e - math.copysign(self.distance_tolerance_m, e)

    def _place(self, t0, dt, u0, u1, ds) -> list[tuple[int, float]]:
        n_end = math.floor((self.position_m + ds) / self.delta_s_m + 1e-9)
        a = (u1 - u0) / dt
        out = []
        for n in range(self.pulses + 1, n_end + 1):
            x = n * self.delta_s_m - self.position_m
            root = math.sqrt(max(0.0, u0 * u0 + 2.0 * a * x))
            tau = 2.0 * x / (u0 + root) if u0 + root > 0 else dt
            out.append((n - 1, t0 + min(dt, max(0.0, tau))))
        self.pulses = max(self.pulses, n_end)
        return out
