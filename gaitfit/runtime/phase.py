"""The display clock of the avatar: belt distance and gait phase that never run backwards
and never jump, whatever the pulses do.

At each render tick the integrator knows the estimator's belt distance D at the last
pulse (time t_k) and its speed v. The target distance is D + v (t - t_k), capped at one
pulse beyond D (the belt cannot have passed the next pulse unseen). The displayed
distance s moves at a rate r >= 0 that follows u = max(0, v + (target - s) / tau_position)
through a first-order lag tau_rate, so r never steps:

    r <- r + (u - r) (1 - exp(-dt / tau_rate)),   s <- s + r dt,   phi <- phi + r dt / L_c(r)

With no pulse for a while the speed reads 0 and the target stays put, so the avatar
glides to a stop; with the speed unknown (treadmill unplugged) it decelerates to a stop
the same way. A distance jump of more than `reanchor_m` (pulses counted across a gap)
is absorbed into an offset instead of being chased. Phase rate is r / L_c(r): cadence
follows the displayed speed, and at a steady belt the phase equals distance / stride.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class PhaseSettings:
    """The one place of the display clock's defaults."""

    tau_position_s: float = 0.12
    tau_rate_s: float = 0.08
    reanchor_m: float = 0.5
    max_rate_factor: float = 1.5     # catch-up rate at most this times the speed, plus max_rate_extra_mps
    max_rate_extra_mps: float = 0.5


@dataclass
class PhaseState:
    t_s: float
    distance_m: float   # displayed belt distance
    rate_mps: float     # displayed speed
    phase: float        # unwrapped gait phase (strides)


class PhaseIntegrator:
    """Advance (distance, rate, phase) to each render tick; see the module docstring."""

    def __init__(self, stride_length_m, *, settings: PhaseSettings = PhaseSettings()):
        self.stride_length_m, self.s = stride_length_m, settings
        self.state: PhaseState | None = None
        self.offset_m = 0.0

    def start(self, t_s: float, distance_m: float, speed_mps: float) -> PhaseState:
        """Begin at a known distance and speed; phase = distance / stride (phi = 0 at distance 0)."""
        v = max(speed_mps, 0.0)
        self.state = PhaseState(t_s, distance_m, v, distance_m / self.stride_length_m(v))
        return self.state

    def target_m(self, t_s: float, pulse_t_s: float, pulse_distance_m: float, speed_mps: float,
                 delta_s_m: float) -> float:
        ahead = min(max(speed_mps, 0.0) * max(t_s - pulse_t_s, 0.0), delta_s_m)
        return pulse_distance_m + self.offset_m + ahead

    def advance(self, t_s: float, target_m: float | None, speed_mps: float) -> PhaseState:
        """One tick. target_m None or speed NaN: the belt is unknown, glide to a stop."""
        st, cfg = self.state, self.s
        dt = t_s - st.t_s
        if dt <= 0:
            return st
        if target_m is None or math.isnan(speed_mps):
            u = 0.0
        else:
            err = target_m - (st.distance_m + st.rate_mps * dt)   # where we would be by now
            if abs(err) > cfg.reanchor_m:
                self.offset_m -= err
                err = 0.0
            v = max(speed_mps, 0.0)
            u = min(max(0.0, v + err / cfg.tau_position_s), cfg.max_rate_factor * v + cfg.max_rate_extra_mps)
        r = st.rate_mps + (u - st.rate_mps) * (1.0 - math.exp(-dt / cfg.tau_rate_s))
        step_m = 0.5 * (st.rate_mps + r) * dt
        mid = 0.5 * (st.rate_mps + r)
        self.state = PhaseState(t_s, st.distance_m + step_m, r, st.phase + step_m / self.stride_length_m(mid))
        return self.state

    def predict(self, t_s: float) -> PhaseState:
        """The state at t_s >= the last tick, at the current rate (no update)."""
        st = self.state
        step = st.rate_mps * max(t_s - st.t_s, 0.0)
        return PhaseState(t_s, st.distance_m + step, st.rate_mps, st.phase + step / self.stride_length_m(st.rate_mps))
