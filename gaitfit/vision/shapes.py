"""Find a rigid marker group (known 2-D shape) among unlabelled detections.

Every ordered pair of group members is tried against every ordered pair of detections
whose distance agrees; each gives a rotation + translation (+ optional scale) that
places the whole shape, and the placement with the most members landing on detections
(then the smallest residual) wins. Used to re-acquire a group lost behind the body and
to label the first frame from a template.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ShapeMatch:
    assignment: dict          # member index -> detection index
    rotation_rad: float
    scale: float
    residual_px: float
    runner_up: tuple = ()     # (n members, residual) of the best placement with another assignment


def match_shape(shape: np.ndarray, det: np.ndarray, *, tol_px: float, scale_range=(1.0, 1.0),
                max_rotation_rad: float = np.pi, min_members: int = 3,
                rotation_cost_px: float = 2.0) -> ShapeMatch | None:
    """Best placement of shape [k, 2] (NaN rows ignored) on detections [n, 2].

    Placements are ranked by members landed, then by mean residual plus
    rotation_cost_px per radian of rotation (so a symmetric shape keeps its orientation).
    """
    ok = np.flatnonzero(~np.isnan(shape[:, 0]))
    if len(det) < 2 or len(ok) < 2:
        return None
    dd = det[:, None, :] - det[None, :, :]
    dlen = np.linalg.norm(dd, axis=2)
    best, runner = None, None
    for i in ok:
        for j in ok:
            if i == j:
                continue
            v = shape[j] - shape[i]
            length = np.linalg.norm(v)
            ratio = dlen / length
            p, q = np.nonzero((ratio >= scale_range[0] - tol_px / length) & (ratio <= scale_range[1] + tol_px / length)
                              & (dlen > 0))
            for a, b in zip(p, q):
                ang = np.arctan2(dd[b, a, 1], dd[b, a, 0]) - np.arctan2(v[1], v[0])
                ang = (ang + np.pi) % (2 * np.pi) - np.pi
                if abs(ang) > max_rotation_rad:
                    continue
                sc = float(np.clip(ratio[a, b], *scale_range))
                rot = sc * np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
                placed = (shape[ok] - shape[i]) @ rot.T + det[a]
                dist = np.linalg.norm(placed[:, None, :] - det[None, :, :], axis=2)
                near = dist.argmin(axis=1)
                hit = dist[np.arange(len(ok)), near] <= tol_px
                if hit.sum() < min_members or len(set(near[hit])) < hit.sum():
                    continue
                res = float(dist[np.arange(len(ok)), near][hit].mean())
                assign = {int(ok[m]): int(near[m]) for m in np.flatnonzero(hit)}
                cand = (int(hit.sum()), -(res + rotation_cost_px * abs(ang)))
                if best is None or cand > best[0]:
                    if best is not None and best[1] != assign:
                        runner = best[0]
                    best = (cand, assign, ang, sc)
                elif assign != best[1] and (runner is None or cand > runner):
                    runner = cand
    if best is None:
        return None
    return ShapeMatch(assignment=best[1], rotation_rad=float(best[2]), scale=best[3], residual_px=-best[0][1],
                      runner_up=() if runner is None else (runner[0], -runner[1]))
