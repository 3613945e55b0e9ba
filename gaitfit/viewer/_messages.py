"""The viewer's wire format: JSON text messages on the WebSocket (server -> page).

    hello   once per connection: the runners (everything the page's planar chain needs),
            the source, the server clock at source time 0 (wall0_s) and the render rate.
    keys    the L-theta keyframe pairs one event made, one per runner that made one, as the
            runtime made them: K0 (the pose shown at the keyframe pulse) and K1 (the keyframe
            predicted at the next pulse, T_s later). `seq` and `t_pulse_s` are the pulse that
            made them (null when the runtime made them at a render tick, the next pulse
            being overdue).
    status  ~10 Hz: belt speed from the pulses, displayed speed, the state (running,
            stopped, unplugged, ended) and per runner stride, cadence, support and flight time.
    pong    the answer to the page's {"type": "ping", "c": performance.now()}: the server
            clock `s` (time.perf_counter seconds), for the page's clock offset.
A key vector is [t_s, T_s, distance_m, phase, root_x_m, root_y_m, theta_rad x 11]
(POSE_ANGLES order); times are on the source clock (seconds from the start of the stream).
"""
from __future__ import annotations

import json
import math

import numpy as np

from gaitfit.model.angles import POSE_ANGLES
from gaitfit.model.skeleton import MODEL_POINTS

PROTOCOL_VERSION = 1
STOPPED_BELOW_MPS = 0.05          # the same threshold as `gaitfit live`'s status line
_TABLE_SPEEDS_MPS = np.linspace(0.05, 10.0, 996)


def key_vector(k) -> list[float]:
    return [float(k.t_s), float(k.T_s), float(k.distance_m), float(k.phase),
            *map(float, k.root_xy_m), *map(float, k.theta_rad)]


def keys_message(items, seq: int | None, t_pulse_s: float | None) -> str:
    """items: [runner index, K0 vector, K1 vector] of each runner that made a new pair."""
    return json.dumps({"type": "keys", "seq": seq, "t_pulse_s": t_pulse_s, "k": items}, separators=(",", ":"))


class TimingTable:
    """Support and flight time (eq 3-4) of one runner over a grid of speeds, evaluated once by
    the core's gait_timing and interpolated per status message (no JAX call in the stream)."""

    def __init__(self, profile):
        import jax.numpy as jnp

        from gaitfit.model.laws import gait_timing

        g = gait_timing(profile.laws, jnp.asarray(_TABLE_SPEEDS_MPS), profile.body, validate=False)
        self.support_s = np.asarray(g.support_time_s, dtype=float)
        self.flight_s = np.asarray(g.flight_time_s, dtype=float)

    def at(self, speed_mps: float) -> tuple[float, float]:
        v = float(np.clip(speed_mps, _TABLE_SPEEDS_MPS[0], _TABLE_SPEEDS_MPS[-1]))
        return float(np.interp(v, _TABLE_SPEEDS_MPS, self.support_s)), float(np.interp(v, _TABLE_SPEEDS_MPS, self.flight_s))


def runner_description(model, label: str) -> dict:
    """What the page's copy of the planar chain (eq 10-12) needs."""
    return {"label": label, "name": model.name, "lengths_m": model.lengths_m, "heel_back_m": model.heel_back_m,
            "heel_down_m": model.heel_down_m, "hip_half_width_m": model.hip_half_width_m,
            "shoulder_half_width_m": model.shoulder_half_width_m, "stride_length_at_3mps_m": model.stride_length_m(3.0)}


def hello_message(runtimes, labels, *, wall0_s: float, fps: float, source: str, mode: str,
                  duration_s: float | None) -> str:
    return json.dumps({"type": "hello", "version": PROTOCOL_VERSION, "wall0_s": wall0_s, "fps": fps,
                       "source": source, "mode": mode, "duration_s": duration_s, "angles": list(POSE_ANGLES),
                       "points": list(MODEL_POINTS),
                       "runners": [runner_description(rt.model, lab) for rt, lab in zip(runtimes, labels)]})


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def status_message(t_s: float, state: str, belt_mps: float, runtimes, tables) -> str:
    """The panels' numbers at source time t_s (speed NaN -> null: unknown)."""
    runners = []
    v = belt_mps if math.isfinite(belt_mps) else 0.0
    for rt, table in zip(runtimes, tables):
        stride = rt.model.stride_length_m(v)
        support, flight = table.at(v)
        moving = v > STOPPED_BELOW_MPS
        runners.append({"stride_m": stride if moving else None, "cadence_spm": 120.0 * v / stride if moving else None,
                        "support_s": support if moving else None, "flight_s": flight if moving else None,
                        "display_mps": rt.clock.state.rate_mps if rt.clock.state else 0.0})
    return json.dumps({"type": "status", "t_s": t_s, "state": state, "speed_mps": _finite(belt_mps),
                       "runners": runners})
