"""Leg identity (gaitfit.vision.markerless.legs) on simulated side-view gait with BlazePose-like swaps.

The simulated runner: hips fixed, each ankle on a loop (forward in swing, lifted; back along the
ground in stance), the legs half a cycle apart, 1 px noise; BlazePose's swaps are simulated as
runs of 1-2 frames with the left and right leg points exchanged (3-7 per 100 frames), fresh
seeds. A "silent swap" is a kept frame whose left leg lies nearer the true right leg than the
true left one by more than SWAP_PX: there must be none.
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from gaitfit.vision.markerless.legs import LEFT, RIGHT, resolve_legs

FPS = 30.0
STRIDE_S = 0.7
SWAP_PX = 10.0


def simulate(n_frames: int, rng) -> np.ndarray:
    """[frame, 33, 2] pixels of a runner seen from the side (only the leg points are meaningful)."""
    t = np.arange(n_frames) / FPS
    pix = np.zeros((n_frames, 33, 2))
    for idx, phase in ((LEFT, np.pi), (RIGHT, 0.0)):
        a = 2 * np.pi * t / STRIDE_S + phase + rng.uniform(-0.1, 0.1)
        hip = np.stack([600 + 3 * np.sin(a), np.full_like(t, 400.0)], axis=1)
        ankle = np.stack([600 + 160 * np.sin(a), 800 - 70 * np.clip(np.cos(a), 0, None)], axis=1)
        knee = (hip + ankle) / 2 + np.stack([40 + 20 * np.cos(a), 0 * t], axis=1)
        pts = [hip, knee, ankle, ankle + [-25, 30], ankle + [55, 35]]
        for j, p in zip(idx, pts):
            pix[:, j] = p
    return pix + rng.normal(0, 1.0, pix.shape)


def inject_swaps(pix, rng, rate=0.05):
    out = pix.copy()
    swapped = np.zeros(len(pix), bool)
    k = 5
    while k < len(pix) - 3:
        if rng.random() < rate:
            run = int(rng.integers(1, 3))
            swapped[k:k + run] = True
            k += run + 3
        else:
            k += 1
    sel = np.flatnonzero(swapped)
    tmp = out[np.ix_(sel, list(LEFT))].copy()
    out[np.ix_(sel, list(LEFT))] = out[np.ix_(sel, list(RIGHT))]
    out[np.ix_(sel, list(RIGHT))] = tmp
    return out, swapped


def silent_swaps(res, truth) -> int:
    left_true, right_true = truth[:, list(LEFT)], truth[:, list(RIGHT)]
    got = res.legs_px[:, 0]
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)          # all-gap frames
        d_own = np.nanmean(np.linalg.norm(got - left_true, axis=-1), axis=1)
        d_other = np.nanmean(np.linalg.norm(got - right_true, axis=-1), axis=1)
    kept = np.isfinite(d_own)
    return int(np.sum(kept & (d_own - d_other > SWAP_PX)))


@pytest.mark.parametrize("seed", [11, 12, 13, 14])
def test_swaps_repaired_and_none_left(seed):
    rng = np.random.default_rng(seed)
    truth = simulate(300, rng)
    raw, swapped = inject_swaps(truth, rng)
    assert 3 <= 100 * swapped.mean() <= 12
    res = resolve_legs(raw, np.full((300, 33), 0.9))
    assert silent_swaps(res, truth) == 0
    assert res.gaps.mean() < 0.05
    # most of the injected swaps were repaired, not blanked
    assert (res.swapped & swapped).sum() >= 0.6 * swapped.sum()


def test_unmodelled_jump_is_a_gap_not_a_label():
    rng = np.random.default_rng(21)
    truth = simulate(120, rng)
    raw = truth.copy()
    raw[60, list(LEFT) + list(RIGHT)] += [700.0, -300.0]           # both legs jump (another person, a glitch)
    res = resolve_legs(raw, np.full((120, 33), 0.9))
    assert res.gaps[60]
    assert np.isnan(res.legs_px[60]).all()
    assert silent_swaps(res, truth) == 0


def test_low_visibility_points_are_gaps():
    rng = np.random.default_rng(22)
    truth = simulate(60, rng)
    vis = np.full((60, 33), 0.9)
    vis[10:20, LEFT[3]] = 0.2                                        # left heel poorly seen
    res = resolve_legs(truth, vis)
    assert np.isnan(res.legs_px[10:20, 0, 3]).all()
    assert np.isfinite(res.legs_px[25:35, 0, 3]).all()


def test_alternation_orients_a_stretch_after_a_gap():
    """After a gap (no pose for 4 frames) BlazePose keeps the legs swapped for 25 frames: continuity
    cannot see it (the chain restarts), the alternation of strikes across the gap does."""
    rng = np.random.default_rng(23)
    truth = simulate(150, rng)
    raw = truth.copy()
    raw[60:64] = np.nan
    sel = np.arange(64, 89)
    tmp = raw[np.ix_(sel, list(LEFT))].copy()
    raw[np.ix_(sel, list(LEFT))] = raw[np.ix_(sel, list(RIGHT))]
    raw[np.ix_(sel, list(RIGHT))] = tmp
    res = resolve_legs(raw, np.full((150, 33), 0.9))
    assert silent_swaps(res, truth) == 0
    assert res.swapped[64:89].all()
