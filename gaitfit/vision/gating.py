"""Gating of the tracker's candidates: by place (within a marker's reach) and by size (its own diameter).

Place: each stage of gaitfit.vision.track builds its cost matrix only among the free blobs
within its markers' reach, so a frame's cost follows the blobs near the markers. Among a few
blobs all pairs are compared; among more (DENSE_BLOBS), a k-d tree (scipy.spatial.cKDTree)
finds them. Exact: a stage never pairs a marker with a blob outside its radius.

Size: a marker's image diameter follows its depth and motion blur, which change little from
one frame to the next, so a blob whose diameter differs from the marker's last by more than a
ratio (either way) is another object: a small reflection beside it, or two markers merged
into one blob while they touch (a diameter ratio of about 1.4).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

DENSE_BLOBS = 48      # up to this many free blobs, all pairs; beyond, a k-d tree


def near(det: np.ndarray, free: np.ndarray, centres: np.ndarray, radius_px) -> np.ndarray:
    """The detections of `free` (indices into det [n, >= 2]) within radius_px (one per centre, or one
    for all) of any centre [k, 2]; centres with NaN are ignored."""
    centres = np.asarray(centres, float).reshape(-1, 2)
    radius_px = np.broadcast_to(np.asarray(radius_px, float), len(centres))
    ok = np.isfinite(centres).all(axis=1)
    if len(free) == 0 or not ok.any():
        return free[:0]
    if len(free) <= DENSE_BLOBS:           # a tree costs more than it saves among a few blobs
        d = np.linalg.norm(det[free, None, :2] - centres[ok][None], axis=2)
        return free[(d <= radius_px[ok][None]).any(axis=1)]
    hits = cKDTree(det[free, :2]).query_ball_point(centres[ok], r=radius_px[ok])
    return free[np.array(sorted(set().union(*hits)), dtype=int)]


def sizes_agree(diam_px: np.ndarray, blob_diam_px: np.ndarray, ratio: np.ndarray) -> np.ndarray:
    """[marker, blob]: whether each blob's diameter is within ratio[marker] (< 1, either way) of the
    marker's last diameter; a marker without one (NaN) takes any blob."""
    with np.errstate(invalid="ignore", divide="ignore"):
        r = blob_diam_px[None, :] / diam_px[:, None]
        return np.isnan(r) | ((r >= ratio[:, None]) & (r <= 1 / ratio[:, None]))
