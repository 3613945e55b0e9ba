"""Legs that stay legs: left/right identity of BlazePose's leg landmarks in a side view.

In a side view BlazePose often swaps its left and right legs for a frame or a few (its
labels come from a body seen edge-on). The identity here is rebuilt from the positions alone:
1. Continuity: frame by frame, the leg points (hip, knee, ankle, heel, foot index of each side)
   keep or swap their labels, whichever lands nearer the constant-velocity prediction of the
   resolved track (the hips, one point in a side view, do not vote). When the better of the two still jumps further than JUMP_SCALE x the body
   scale (the median hip-to-ankle length) per frame, or the two choices cost nearly the same
   while the legs are apart (AMBIGUOUS_RATIO), the frame's leg points become gaps: never a
   guessed label.
2. Alternation: after a gap the continuity chain restarts, so each stretch between gaps is
   oriented as a whole so that foot strikes alternate across the gap (a strike is the moment
   a heel comes down onto the lowest level the heels reach, `strike_frames`); a stretch
   without strikes on both sides keeps the orientation continuity gives it.
Points whose visibility is below MIN_VISIBILITY are gaps before any of this. Pixels (v down).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LEFT = (23, 25, 27, 29, 31)      # hip, knee, ankle, heel, foot index (BlazePose: odd = left)
RIGHT = (24, 26, 28, 30, 32)
HEEL = 3                          # index into LEFT/RIGHT
MIN_VISIBILITY = 0.5
JUMP_SCALE = 0.6                  # x body scale per frame: beyond it a frame is a gap
AMBIGUOUS_RATIO = 0.6             # cost(best) / cost(other) above this, legs apart: ambiguous
APART_SCALE = 0.15                # legs further apart than this x body scale can be told apart
MIN_DISTAL = 2                    # distal points seen per side needed to tell the legs apart
GROUND_BAND = 0.08                # a heel within this x body scale of the lowest level is down


@dataclass(frozen=True)
class LegResolution:
    """Resolved leg points [frame, 2 sides (L, R), 5, 2] (NaN = gap), the frames swapped and those made gaps."""
    legs_px: np.ndarray
    swapped: np.ndarray
    gaps: np.ndarray
    body_scale_px: float


def leg_points(pixels: np.ndarray, visibility: np.ndarray) -> np.ndarray:
    """[frame, 33, 2] -> [frame, 2, 5, 2] (L, R) with low-visibility points as NaN."""
    out = np.stack([pixels[:, list(LEFT)], pixels[:, list(RIGHT)]], axis=1).astype(float)
    vis = np.stack([visibility[:, list(LEFT)], visibility[:, list(RIGHT)]], axis=1)
    out[vis < MIN_VISIBILITY] = np.nan
    return out


def body_scale(legs: np.ndarray) -> float:
    """Median hip-to-ankle distance in pixels over both sides (NaN-safe); 1 if none."""
    d = np.linalg.norm(legs[:, :, 0] - legs[:, :, 2], axis=-1)
    d = d[np.isfinite(d)]
    return float(np.median(d)) if d.size else 1.0


def _cost(a: np.ndarray, b: np.ndarray) -> float:
    """Mean point distance over the points seen in both (inf if none)."""
    d = np.linalg.norm(a - b, axis=-1)
    d = d[np.isfinite(d)]
    return float(d.mean()) if d.size else np.inf


def _choose(cur, pred, scale) -> int | None:
    """0 keep, 1 swap, None gap. The hips (nearly one point in a side view) carry no identity: the
    distal points (knee, ankle, heel, foot index) seen in both frames decide; with fewer than
    MIN_DISTAL of them on each side nothing can be told and the labels stay."""
    cur, pred = cur[:, 1:], pred[:, 1:]
    both = np.isfinite(cur[..., 0]) & np.isfinite(pred[..., 0])
    if both[0].sum() < MIN_DISTAL or both[1].sum() < MIN_DISTAL:
        return 0
    keep = _cost(cur[0], pred[0]) + _cost(cur[1], pred[1])
    swap = _cost(cur[1], pred[0]) + _cost(cur[0], pred[1])
    best, other = min(keep, swap), max(keep, swap)
    if not np.isfinite(best):
        return 0
    if best / 2 > JUMP_SCALE * scale:
        return None
    apart = _cost(cur[0], cur[1]) > APART_SCALE * scale
    if apart and other > 0 and best / other > AMBIGUOUS_RATIO:
        return None
    return 0 if keep <= swap else 1


def _prediction(out, k):
    """Constant-velocity prediction of frame k from the two resolved frames before it (NaN-tolerant)."""
    a = out[k - 1]
    if k < 2:
        return a
    v = a - out[k - 2]
    return np.where(np.isfinite(v), a + v, a)


def continuity(legs: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(resolved legs, swapped flags, gap flags) by continuity alone; a gap restarts the chain."""
    out = legs.copy()
    swapped = np.zeros(len(legs), bool)
    gaps = np.zeros(len(legs), bool)
    for k in range(1, len(legs)):
        if not np.isfinite(out[k]).any() or not np.isfinite(out[k - 1]).any():
            continue
        c = _choose(legs[k], _prediction(out, k), scale)
        if c is None:
            out[k] = np.nan
            gaps[k] = True
        elif c == 1:
            out[k] = legs[k][::-1]
            swapped[k] = True
    return out, swapped, gaps


def _segments(out: np.ndarray) -> list[tuple[int, int]]:
    seen = np.isfinite(out).any(axis=(1, 2, 3))
    edges = np.flatnonzero(np.diff(np.r_[0, seen.astype(int), 0]))
    return list(zip(edges[::2], edges[1::2]))


def _strikes(out, scale, lo, hi) -> list[tuple[int, int]]:
    both = np.concatenate([out[:, 0, HEEL, 1], out[:, 1, HEEL, 1]])
    lowest = np.nanpercentile(both, 98) if np.isfinite(both).any() else 0.0
    ev = []
    for side in (0, 1):
        v = out[lo:hi, side, HEEL, 1]
        down = np.nan_to_num(v, nan=-np.inf) > lowest - GROUND_BAND * scale
        ev += [(lo + int(f) + 1, side) for f in np.flatnonzero(down[1:] & ~down[:-1])]
    return sorted(ev)


def alternate(out: np.ndarray, swapped: np.ndarray, scale: float) -> None:
    """Orient each stretch between gaps so that strikes alternate across its start (in place)."""
    segs = _segments(out)
    for (lo0, hi0), (lo, hi) in zip(segs[:-1], segs[1:]):
        before, after = _strikes(out, scale, lo0, hi0), _strikes(out, scale, lo, hi)
        if before and after and before[-1][1] == after[0][1]:
            out[lo:hi] = out[lo:hi, ::-1]
            swapped[lo:hi] = ~swapped[lo:hi]


def resolve_legs(pixels: np.ndarray, visibility: np.ndarray, scale_px: float | None = None) -> LegResolution:
    """Leg identity by continuity and strike alternation; ambiguous frames become gaps.

    scale_px: the body scale (hip-to-ankle length, pixels); default measured on the legs."""
    legs = leg_points(pixels, visibility)
    scale = body_scale(legs) if scale_px is None else float(scale_px)
    out, swapped, gaps = continuity(legs, scale)
    alternate(out, swapped, scale)
    if swapped.sum() > (~swapped & np.isfinite(out).any(axis=(1, 2, 3))).sum():
        out, swapped = out[:, ::-1].copy(), ~swapped          # BlazePose's own labels are right most of the time
    return LegResolution(legs_px=out, swapped=swapped, gaps=gaps, body_scale_px=scale)
