"""A synthetic treadmill runner's feet with known strikes and toe-offs (for the event tests)."""
from __future__ import annotations

import numpy as np

from gaitfit.events import TreadmillForces
from gaitfit.model.tracks import MarkerTracks


def foot_xy(t, *, t0, cycle_s, support_s, belt_mps, foot_len_m=0.2, lift_m=0.15):
    """Heel and toe (x, y) of a flat foot: on the belt for support_s from each strike, then a swing."""
    tau = np.mod(t - t0, cycle_s)
    swing = cycle_s - support_s
    x_strike = 0.5 * belt_mps * support_s
    x_off = x_strike - belt_mps * support_s
    u = np.clip((tau - support_s) / swing, 0.0, 1.0)
    x = np.where(tau < support_s, x_strike - belt_mps * tau,
                 x_off + (x_strike - x_off) * (u - np.sin(2 * np.pi * u) / (2 * np.pi)))
    y = np.where(tau < support_s, 0.0, lift_m * np.sin(np.pi * u))
    heel = np.stack([x - 0.5 * foot_len_m, y + 0.03], axis=1)
    toe = np.stack([x + 0.5 * foot_len_m, y + 0.05], axis=1)
    return heel, toe


def synthetic_run(*, duration_s=10.0, rate_hz=150.0, cycle_s=0.72, support_s=0.25, belt_mps=3.0):
    """Tracks with R.heel, R.toe, L.heel, L.toe (model names), and the true events per foot."""
    t = np.arange(0.0, duration_s, 1.0 / rate_hz)
    pos, truth = [], {}
    for side, t0, z in (("R", 0.1, 0.1), ("L", 0.1 + cycle_s / 2, -0.1)):
        heel, toe = foot_xy(t, t0=t0, cycle_s=cycle_s, support_s=support_s, belt_mps=belt_mps)
        for p in (heel, toe):
            pos.append(np.column_stack([p, np.full(t.size, z)]))
        strikes = np.arange(t0, duration_s, cycle_s)
        truth[side] = (strikes, strikes + support_s)
    tracks = MarkerTracks(times_s=t, positions_m=np.stack(pos, axis=1),
                          names=("R.heel", "R.toe", "L.heel", "L.toe"), rate_hz=rate_hz, source="synthetic")
    return tracks, truth


def synthetic_forces(truth, *, duration_s=10.0, rate_hz=300.0, offset_n=18.0, peak_n=1800.0, seed=0):
    """Vertical force: a half-sine per contact on an offset, with noise that alternates sample to sample."""
    t = np.arange(0.0, duration_s, 1.0 / rate_hz)
    fy = np.full(t.size, offset_n)
    for on, off in zip(*[np.concatenate(x) for x in zip(*truth.values())]):
        inside = (t > on) & (t < off)
        fy[inside] += peak_n * np.sin(np.pi * (t[inside] - on) / (off - on))
    rng = np.random.default_rng(seed)
    fy += rng.normal(0, 2.0, t.size) + 4.0 * (-1.0) ** np.arange(t.size)
    zeros = np.zeros((t.size, 3))
    force = zeros.copy()
    force[:, 1] = fy
    return TreadmillForces(times_s=t, force_n=force, cop_m=zeros, free_moment_nm=np.zeros(t.size),
                           rate_hz=rate_hz, source="synthetic forces")
