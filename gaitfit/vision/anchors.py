"""Markers without a rigid group, found where they peek out: by a partner nearby and a segment length.

A landmark set's far pelvis (iliac crest, greater trochanter) sits behind the near
pelvis and shows for a few frames at a time, when the pelvis turns; it belongs to no
rigid group, so the tracker cannot predict it once it hides. Each time it is not tracked,
it is taken from the free blobs where exactly one blob of marker size lies within
`reach_px` of its partner (the near side's same landmark, seen this frame) and at its
segment's length (within `length_tolerance`) from its anchor (the far knee, seen this
frame). Two such blobs, or none: it stays unseen (NaN), never guessed.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Anchor:
    partner: int               # marker index seen this frame near which it peeks out
    anchor: int                # marker index at one segment's length from it
    reach_px: float            # at most this far from the partner
    length_px: float           # the segment's image length from the anchor
    length_tolerance: float = 0.25


def acquire(anchors: dict[int, Anchor], det: np.ndarray, used: set, out: np.ndarray, diam: np.ndarray,
            size_ratio: float) -> None:
    """Place each untracked anchored marker on its one fitting free blob (in place: out, used)."""
    for m, a in anchors.items():
        if not np.isnan(out[m, 0]) or np.isnan(out[a.partner, 0]) or np.isnan(out[a.anchor, 0]):
            continue
        free = np.array(sorted(set(range(len(det))) - used), dtype=int)
        if len(free) == 0:
            return
        c = det[free]
        near = np.linalg.norm(c[:, :2] - out[a.partner], axis=1) <= a.reach_px
        length = np.abs(np.linalg.norm(c[:, :2] - out[a.anchor], axis=1) - a.length_px) <= a.length_tolerance * a.length_px
        with np.errstate(invalid="ignore"):
            r = c[:, 2] / diam[a.anchor]
        size = np.isnan(r) | ((r >= size_ratio) & (r <= 1 / size_ratio))
        hit = np.flatnonzero(near & length & size)
        if len(hit) == 1:
            out[m] = c[hit[0], :2]
            used.add(int(free[hit[0]]))
