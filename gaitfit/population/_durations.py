"""Measured durations of runners (host side): events -> padded LawData, trial means for the population model.

The stride, contact and flight durations are the fit's own definitions (gaitfit.fit's event
tables), so a law-only fit and a full fit read the same events the same way.
"""
from __future__ import annotations

from dataclasses import dataclass

import jax.numpy as jnp
import numpy as np

from gaitfit.population._lawfit import LawData

PAD = 16


@dataclass(frozen=True)
class TrialDurations:
    speed_mps: float
    cycle_s: np.ndarray
    support_s: np.ndarray
    flight_s: np.ndarray

    def means(self) -> dict:
        return {"speed_mps": self.speed_mps, "cycle_time_s": float(np.mean(self.cycle_s)),
                "support_time_s": float(np.mean(self.support_s)), "flight_time_s": float(np.mean(self.flight_s)),
                "n_strides": int(self.cycle_s.size)}


def trial_durations(events: dict, speed_mps: float) -> TrialDurations:
    from gaitfit.fit import flights, strides, supports   # one definition of each duration
    return TrialDurations(float(speed_mps), strides(events)[1], supports(events)[1], flights(events)[1])


def _pad(parts, n):
    v = np.concatenate([np.full(p[1].size, p[0]) for p in parts]) if parts else np.zeros(0)
    x = np.concatenate([p[1] for p in parts]) if parts else np.zeros(0)
    if x.size > n:
        raise ValueError(f"{x.size} durations do not fit a pad of {n}")
    out_v, out_x, out_w = np.full(n, 3.0), np.zeros(n), np.zeros(n)
    out_v[:x.size], out_x[:x.size], out_w[:x.size] = v, x, 1.0
    return out_v, out_x, out_w


def pad_size(runners) -> int:
    longest = max(max(sum(getattr(t, k).size for t in trials) for trials in runners)
                  for k in ("cycle_s", "support_s", "flight_s"))
    return int(np.ceil(max(longest, 1) / PAD) * PAD)


def stack_law_data(runners: list[list[TrialDurations]], leg_length_m, height_m) -> LawData:
    """LawData with a leading runner axis, every runner padded to one size (one compile)."""
    n = pad_size(runners)
    cols = {k: [] for k in LawData.__dataclass_fields__ if k not in ("leg_length_m", "height_m")}
    for trials in runners:
        for kind in ("cycle", "support", "flight"):
            v, x, w = _pad([(t.speed_mps, getattr(t, f"{kind}_s")) for t in trials], n)
            cols[f"{kind}_v_mps"].append(v), cols[f"{kind}_s"].append(x), cols[f"{kind}_w"].append(w)
    arrays = {k: jnp.asarray(np.stack(v)) for k, v in cols.items()}
    return LawData(**arrays, leg_length_m=jnp.asarray(leg_length_m, float), height_m=jnp.asarray(height_m, float))
