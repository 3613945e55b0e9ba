"""Rigid-group consistency: pairwise image distances and triangle orientations, learned and checked.

A side view never mirrors a group, so the orientation (sign of the signed area) of
each non-flat triangle of a group is fixed; a swap of two members flips it. Distances
may change (plates turn out of the image plane), so they are checked loosely.
"""
from __future__ import annotations

from itertools import combinations

import numpy as np


def flatness(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Signed area of triangles (a, b, c) [..., 2] over their longest side squared (NaN if missing)."""
    ab, ac, bc = b - a, c - a, c - b
    cross = ab[..., 0] * ac[..., 1] - ab[..., 1] * ac[..., 0]
    longest = np.maximum(np.maximum((ab ** 2).sum(-1), (ac ** 2).sum(-1)), (bc ** 2).sum(-1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(longest > 0, cross / np.where(longest > 0, longest, 1.0), np.nan)


class GroupModel:
    def __init__(self, groups, *, length_tolerance: float, length_tolerance_px: float, min_area_fraction: float,
                 learn_rate: float = 0.1):
        self.groups = tuple(tuple(g) for g in groups)
        pairs = [(a, b, gi) for gi, g in enumerate(self.groups) for a, b in combinations(g, 2)]
        tris = [(a, b, c, gi) for gi, g in enumerate(self.groups) for a, b, c in combinations(g, 3)]
        p = np.array(pairs, dtype=int).reshape(-1, 3)
        t = np.array(tris, dtype=int).reshape(-1, 4)
        self.ia, self.ib, self.pg = p[:, 0], p[:, 1], p[:, 2]
        self.ta, self.tb, self.tc, self.tg = t[:, 0], t[:, 1], t[:, 2], t[:, 3]
        self.ref = np.full(len(p), np.nan)
        self.last = np.full(len(p), np.nan)      # each pair's distance when last seen together
        self.prev = np.full(len(p), np.nan)      # ... in the previous frame (NaN unless seen together then)
        self.rate = np.zeros(len(p))             # the fastest change per frame seen while tracked
        self.sign = np.zeros(len(t))
        self.tol, self.tol_px, self.min_area, self.learn_rate = length_tolerance, length_tolerance_px, min_area_fraction, learn_rate

    def _pair_bad(self, pts, sel=slice(None)):
        d = np.linalg.norm(pts[self.ia[sel]] - pts[self.ib[sel]], axis=1)
        ref = self.ref[sel]
        with np.errstate(invalid="ignore"):
            return np.abs(d - ref) > np.maximum(self.tol * ref, self.tol_px)

    def _tri_bad(self, pts, sel=slice(None)):
        f = flatness(pts[self.ta[sel]], pts[self.tb[sel]], pts[self.tc[sel]])
        with np.errstate(invalid="ignore"):
            return f * self.sign[sel] < -self.min_area / 2

    def broken_groups(self, pts: np.ndarray) -> np.ndarray:
        """Indices of groups with a violated distance or a flipped triangle in positions pts [marker, 2]."""
        bad = np.concatenate([self.pg[self._pair_bad(pts)], self.tg[self._tri_bad(pts)]])
        return np.unique(bad)

    def violation_counts(self, gi: int, pts: np.ndarray) -> dict:
        """Marker -> number of violated constraints of group gi that involve it."""
        count: dict[int, int] = {}
        ps, ts = self.pg == gi, self.tg == gi
        for a, b in zip(self.ia[ps][self._pair_bad(pts, ps)], self.ib[ps][self._pair_bad(pts, ps)]):
            count[a] = count.get(a, 0) + 1
            count[b] = count.get(b, 0) + 1
        bad = self._tri_bad(pts, ts)
        for k in (self.ta[ts][bad], self.tb[ts][bad], self.tc[ts][bad]):
            for m in k:
                count[m] = count.get(m, 0) + 1
        return count

    def learn(self, pts: np.ndarray) -> None:
        """Follow distances slowly; fix each triangle's orientation the first time it is clearly not flat."""
        d = np.linalg.norm(pts[self.ia] - pts[self.ib], axis=1)
        ok = ~np.isnan(d)
        new = ok & np.isnan(self.ref)
        self.ref[new] = d[new]
        upd = ok & ~new
        self.ref[upd] = (1 - self.learn_rate) * self.ref[upd] + self.learn_rate * d[upd]
        both = ok & ~np.isnan(self.prev)
        self.rate[both] = np.maximum(self.rate[both], np.abs(d[both] - self.prev[both]))
        self.last[ok] = d[ok]
        self.prev = np.where(ok, d, np.nan)
        unknown = self.sign == 0
        if unknown.any():
            f = flatness(pts[self.ta], pts[self.tb], pts[self.tc])
            with np.errstate(invalid="ignore"):
                fix = unknown & (np.abs(f) > self.min_area)
            self.sign[fix] = np.sign(f[fix])

    def reachable(self, pair: int, d_px, frames: int):
        """Whether distance d_px of a pair can follow, after `frames` frames apart, its distance when last
        seen together: it changes by at most its fastest change per frame seen so far (plus the tolerance)."""
        if np.isnan(self.last[pair]):
            return np.ones_like(np.asarray(d_px), dtype=bool)
        return np.abs(np.asarray(d_px) - self.last[pair]) <= self.tol_px + self.rate[pair] * frames
