"""Labelled marker tracking across frames: motion prediction + optimal assignment.

Per frame: (A) markers seen recently are predicted at constant velocity and matched to
detections with scipy's linear_sum_assignment inside a gate that grows with speed;
(B) markers lost for longer are predicted from their rigid group (cluster plate or
foot) when other members are seen, else from their last motion, and may only take
detections that (A) left over, within a wider gate. Then (C) every group's pairwise
distances are checked against the distances seen when it was labelled: a violated
group is repaired when a permutation of its detections fits, else its doubtful
markers are dropped (NaN) and the frame is flagged. Unmatched markers are NaN.

Every stage takes only blobs within its markers' reach and of their own size
(gaitfit.vision.gating: a reflection beside a marker, two markers merged, are refused).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from itertools import permutations

import numpy as np
from scipy.optimize import linear_sum_assignment

from gaitfit.vision.anchors import acquire
from gaitfit.vision.gating import near as _near
from gaitfit.vision.gating import sizes_agree
from gaitfit.vision.groups import GroupModel

BIG = 1e9


@dataclass(frozen=True)
class TrackSettings:
    gate_px: float = 10.0              # gate radius for a marker seen in the previous frame
    gate_speed_factor: float = 0.6     # plus this times its predicted displacement
    recent_frames: int = 2             # lost up to this many frames: still in stage A
    reacquire_gate_px: float = 25.0    # stage B gate around a group-based prediction
    length_tolerance: float = 0.4      # relative change of a group distance counted as broken
    length_tolerance_px: float = 4.0   # ... or this many pixels, whichever is larger
    lost_cost_factor: float = 1.5      # cost weight of markers not seen in the previous frame
    ambiguity_px: float = 3.0          # rival predictions this close to a detection make it ambiguous
    vote_tol_px: float = 4.0           # group shift vote: a member lands when this close to a detection
    repair_margin_px: float = 2.0      # a repairing permutation must sit this close to the predictions
    init_gate_px: float = 40.0         # gate for a marker whose velocity is not known yet (just labelled)
    min_area_fraction: float = 0.15    # triangles flatter than this (area / longest side^2) are not checked
    search_radius_px: float = 150.0    # a wholly lost group is searched for this far from where it was
    shape_tolerance: float = 0.12      # ... as its last seen shape, within this fraction of its size (>= 3 px)
    shape_candidates_per_member: int = 3   # ... among at most this many blobs per member, the nearest (bounded cost)
    size_ratio: float = 0.8            # a marker seen last frame takes a blob within this diameter ratio of its own
    size_ratio_lost: float = 0.5       # ... a marker lost for longer (depth and blur changed meanwhile)


@dataclass
class TrackState:
    names: tuple[str, ...]
    groups: tuple[tuple[int, ...], ...]
    pos: np.ndarray = field(init=False)
    vel: np.ndarray = field(init=False)
    lost: np.ndarray = field(init=False)
    diam: np.ndarray = field(init=False)
    offsets: dict = field(default_factory=dict)  # group -> {marker: reference position}

    def __post_init__(self):
        m = len(self.names)
        self.pos = np.full((m, 2), np.nan)
        self.vel = np.zeros((m, 2))
        self.lost = np.full(m, 10 ** 6)
        self.diam = np.full(m, np.nan)
        self.vel_known = np.zeros(m, dtype=bool)


def _assign(pred: np.ndarray, gate: np.ndarray, det: np.ndarray, weight: np.ndarray | None = None,
            extra: np.ndarray | None = None):
    """Pairs (row, detection) of the optimal assignment inside each row's gate.

    Forbidden pairs cost BIG, so the solver first matches as many rows as the gates
    allow, then minimises the (weighted) distance plus `extra` [row, detection] (pixels).
    """
    if len(pred) == 0 or len(det) == 0:
        return []
    w = np.ones(len(pred)) if weight is None else weight
    d = np.linalg.norm(pred[:, None, :] - det[None, :, :2], axis=2)
    cost = np.where(d <= gate[:, None], d * w[:, None] + (0.0 if extra is None else extra), BIG)
    rows, cols = linear_sum_assignment(cost)
    return [(r, c) for r, c in zip(rows, cols) if cost[r, c] < BIG]


def _rigid_predict(ref: np.ndarray, cur: np.ndarray) -> np.ndarray | None:
    """2-D rigid transform (rotation + translation) fitted from ref[k] -> cur[k] rows with data; applied to all ref."""
    ok = ~np.isnan(cur).any(axis=1) & ~np.isnan(ref).any(axis=1)
    if ok.sum() == 0:
        return None
    if ok.sum() == 1:
        return ref + (cur[ok][0] - ref[ok][0])
    a, b = ref[ok], cur[ok]
    ac, bc = a - a.mean(0), b - b.mean(0)
    u, _, vt = np.linalg.svd(ac.T @ bc)
    r = (u @ vt).T
    if np.linalg.det(r) < 0:
        u[:, -1] *= -1
        r = (u @ vt).T
    return (ref - a.mean(0)) @ r.T + b.mean(0)


def _common_offset(pred: np.ndarray, det: np.ndarray, gate_px: float, tol_px: float) -> np.ndarray:
    """The shift of a group's predictions [k, 2] that lands most members on detections (zero if none is better).

    Candidate shifts are detection - prediction pairs within the gate; a member counts when
    it lands within tol_px of a detection; ties go to the smaller shift.
    """
    off = (det[None, :, :] - pred[:, None, :]).reshape(-1, 2)
    off = np.concatenate([np.zeros((1, 2)), off[np.linalg.norm(off, axis=1) <= gate_px]])
    if len(off) == 1:
        return off[0]
    moved = pred[None, :, :] + off[:, None, :]
    d = np.linalg.norm(moved[:, :, None, :] - det[None, None, :, :], axis=3).min(axis=2)
    score = (d <= tol_px).sum(axis=1) - 1e-4 * np.linalg.norm(off, axis=1)
    best = int(np.argmax(score))
    return off[best] if score[best] >= 2 and score[best] > score[0] + 0.5 else np.zeros(2)


class Tracker:
    """Frame-by-frame labelled tracker. Feed detections with `step`; positions come back per frame."""

    def __init__(self, names, groups, labels: dict[int, dict[int, tuple[float, float]]],
                 settings: TrackSettings = TrackSettings(), anchors: dict | None = None):
        self.s = settings
        self.anchors = anchors or {}  # marker -> gaitfit.vision.anchors.Anchor (no group: found by a partner)
        self.state = TrackState(tuple(names), tuple(tuple(g) for g in groups))
        self.labels = labels          # frame -> {marker index: (x, y)}
        self.frame = 0
        self.repaired = 0
        self.flagged: list[int] = []
        self.model = GroupModel(groups, length_tolerance=settings.length_tolerance,
                                length_tolerance_px=settings.length_tolerance_px,
                                min_area_fraction=settings.min_area_fraction)

    # -- stages -------------------------------------------------------------------------
    def _take_labels(self, det, used, out):
        for m, xy in self.labels.get(self.frame, {}).items():
            if len(det):
                d = np.linalg.norm(det[:, :2] - np.asarray(xy), axis=1)
                d[list(used)] = np.inf
                j = int(np.argmin(d))
                if d[j] <= self.s.gate_px:
                    used.add(j)
                    out[m] = det[j, :2]
                    self.state.diam[m] = det[j, 2]

    def _stage_a(self, det, used, out, max_lost: int):
        """One optimal assignment for every marker seen within max_lost frames.

        Recently seen markers have tight, speed-scaled gates; markers lost for longer have
        wider gates and pay lost_cost_factor per pixel, so that they only take a detection
        no tracked marker explains better.
        """
        st = self.state
        idx = np.flatnonzero((st.lost <= max_lost) & np.isnan(out[:, 0]))
        free = np.array(sorted(set(range(len(det))) - used), dtype=int)
        if len(idx) == 0 or len(free) == 0:
            return
        steps = st.lost[idx] + 1
        pred = st.pos[idx] + st.vel[idx] * steps[:, None]
        if (steps > 1).any():
            self._rigid_for_lost(idx, pred)
        speed = np.linalg.norm(st.vel[idx], axis=1)
        recent = st.lost[idx] <= self.s.recent_frames
        gate = np.where(recent, self.s.gate_px, self.s.reacquire_gate_px) + self.s.gate_speed_factor * speed * steps
        gate = np.where(st.vel_known[idx], gate, np.maximum(gate, self.s.init_gate_px))
        reach = max(2 * float(gate.max()), self.s.init_gate_px) + self.s.vote_tol_px   # the group shift's reach
        free = _near(det, free, pred, reach)
        if len(free) == 0:
            return
        d = np.linalg.norm(pred[:, None, :] - det[None, free, :2], axis=2)
        close = d.min(axis=1) <= self.s.vote_tol_px
        in_idx = {m: r for r, m in enumerate(idx)}
        for g in st.groups:
            rows = [in_idx[m] for m in g if m in in_idx]
            if len(rows) >= 2 and not close[rows].all():
                reach = max(2 * float(gate[rows].max()), self.s.init_gate_px)
                pred[rows] += _common_offset(pred[rows], det[free, :2], reach, self.s.vote_tol_px)
        weight = np.where(st.lost[idx] == 0, 1.0, self.s.lost_cost_factor)
        pairs = _assign(pred, gate, det[free], weight,
                        self._length_cost(idx, det[free, :2]) + self._size_cost(idx, det[free]))
        taken = {r for r, _ in pairs}
        rival = [r for r in range(len(idx)) if r not in taken and st.lost[idx[r]] <= 1]
        for r, c in pairs:
            if rival and self._ambiguous(idx, r, c, rival, pred, det[free, :2]):
                continue
            out[idx[r]] = det[free[c], :2]
            used.add(int(free[c]))

    def _length_cost(self, idx, det) -> np.ndarray:
        """[row, detection]: for a marker coming back after a loss, how far each detection would put
        it from its group partners seen last frame, against the group's learnt distances (pixels,
        summed). A rigid segment's image length changes slowly, so a marker reappearing beside
        an unlabelled look-alike (the far side's landmark, emerging from behind the near side)
        takes the detection that keeps its segment's length, not the one nearer its extrapolation.
        A detection the segment could not reach (its length changed faster than it has been seen
        to change per frame) is refused (BIG): the look-alike alone, while the marker still hides."""
        st, gm = self.state, self.model
        cost = np.zeros((len(idx), len(det)))
        for r, m in enumerate(idx):
            if st.lost[m] == 0:
                continue
            for pair, (a, b, ref) in enumerate(zip(gm.ia, gm.ib, gm.ref)):
                k = b if a == m else a if b == m else None
                if k is None or st.lost[k] != 0 or not np.isfinite(ref):
                    continue
                d = np.linalg.norm(det - (st.pos[k] + st.vel[k]), axis=1)
                cost[r] += np.abs(d - ref)
                cost[r, ~gm.reachable(pair, d, int(st.lost[m]) + 1)] = BIG
        return cost

    def _size_cost(self, idx, det) -> np.ndarray:
        """[row, detection]: BIG where the blob's diameter disagrees with marker idx[row]'s last one, else 0."""
        idx = np.asarray(idx, dtype=int)
        ratio = np.where(self.state.lost[idx] == 0, self.s.size_ratio, self.s.size_ratio_lost)
        return np.where(sizes_agree(self.state.diam[idx], det[:, 2], ratio), 0.0, BIG)

    def _ambiguous(self, idx, r, c, rival, pred, det) -> bool:
        """True when an unmatched marker of another group, seen until just now, explains detection c about as well.

        That is the moment a far-side marker slips behind a near-side one: the detection is
        given to neither, rather than risk a swap.
        """
        mine = np.linalg.norm(pred[r] - det[c])
        for q in rival:
            if not any(idx[r] in g and idx[q] in g for g in self.state.groups):
                if np.linalg.norm(pred[q] - det[c]) < mine + self.s.ambiguity_px:
                    return True
        return False

    def _rigid_for_lost(self, idx, pred) -> None:
        """Predict lost members of a group from its members seen last frame and the group's last full shape."""
        st = self.state
        row = {m: r for r, m in enumerate(idx)}
        for g in st.groups:
            if g not in st.offsets:
                continue
            lost = [m for m in g if m in row and st.lost[m] > 0]
            seen = [m for m in g if st.lost[m] == 0 and st.vel_known[m]]
            if not lost or len(seen) < 2:
                continue
            ref = np.array([st.offsets[g][k] for k in seen + lost])
            cur = np.full_like(ref, np.nan)
            cur[:len(seen)] = st.pos[seen] + st.vel[seen]
            p = _rigid_predict(ref, cur)
            for i, m in enumerate(lost):
                pred[row[m]] = p[len(seen) + i]

    def _group_residual(self, out) -> dict:
        """Group -> mean innovation (measured - predicted) of its members tracked without a break."""
        st = self.state
        ok = (st.lost == 0) & st.vel_known & ~np.isnan(out[:, 0])
        if not ok.any():
            return {}
        innov = out - st.pos - st.vel
        res = {}
        for g in st.groups:
            ks = [k for k in g if ok[k]]
            if ks:
                res[g] = innov[ks].mean(axis=0)
        return res

    def _group_prediction(self, m, out):
        for g in self.state.groups:
            if m in g and g in self.state.offsets:
                ref = np.array([self.state.offsets[g].get(k, (np.nan, np.nan)) for k in g])
                cur = np.array([out[k] for k in g])
                if (~np.isnan(cur[:, 0])).sum() < 2:
                    continue
                p = _rigid_predict(ref, cur)
                if p is not None and not np.isnan(p[g.index(m)]).any():
                    return p[g.index(m)]
        return None

    def _stage_b(self, det, used, out):
        st = self.state
        idx = [m for m in np.flatnonzero(np.isnan(out[:, 0])) if st.lost[m] < 10 ** 6]
        free = np.array(sorted(set(range(len(det))) - used), dtype=int)
        if not idx or len(free) == 0:
            return
        preds, keep = [], []
        for m in idx:
            p = self._group_prediction(m, out)
            if p is not None:
                preds.append(p)
                keep.append(m)
        if not keep:
            return
        gate = np.full(len(keep), self.s.reacquire_gate_px)
        free = _near(det, free, np.array(preds), self.s.reacquire_gate_px)
        if len(free) == 0:
            return
        for r, c in _assign(np.array(preds), gate, det[free], extra=self._size_cost(keep, det[free])):
            out[keep[r]] = det[free[c], :2]
            used.add(int(free[c]))

    def _stage_b_extrapolate(self, det, used, out, max_lost: int, residual: dict):
        st = self.state
        idx = [m for m in np.flatnonzero(np.isnan(out[:, 0])) if self.s.recent_frames < st.lost[m] <= max_lost]
        free = np.array(sorted(set(range(len(det))) - used), dtype=int)
        if not idx or len(free) == 0:
            return
        steps = st.lost[idx] + 1
        pred = st.pos[idx] + st.vel[idx] * steps[:, None]
        for i, m in enumerate(idx):
            for g, r in residual.items():
                if m in g:
                    pred[i] += r
        gate = self.s.reacquire_gate_px + self.s.gate_speed_factor * np.linalg.norm(st.vel[idx], axis=1) * steps
        free = _near(det, free, pred, gate)
        if len(free) == 0:
            return
        extra = self._length_cost(idx, det[free, :2]) + self._size_cost(idx, det[free])
        for r, c in _assign(pred, gate, det[free], extra=extra):
            out[idx[r]] = det[free[c], :2]
            used.add(int(free[c]))

    def _stage_d(self, det, used, out):
        """Re-acquire lost members of groups by the group's last seen shape among the free detections.

        Members already matched this frame must keep their detections in the shape match.
        """
        from gaitfit.vision.shapes import match_shape
        st = self.state
        for g in st.groups:
            missing = np.isnan(out[list(g), 0])
            if g not in st.offsets or not missing.any() or not (st.lost[list(g)] < 10 ** 6).all():
                continue
            taken = {}
            for a, k in enumerate(g):
                if not missing[a]:
                    taken[a] = int(np.flatnonzero((det[:, :2] == out[k]).all(axis=1))[0])
            free = np.array(sorted(set(range(len(det))) - used), dtype=int)
            if len(free) == 0:
                continue
            shape = np.array([st.offsets[g][k] for k in g])
            lost = min(int(st.lost[k]) for k in g)
            centre = np.nanmean(st.pos[list(g)] + st.vel[list(g)] * (lost + 1), axis=0)
            speed = float(np.nanmax(np.linalg.norm(st.vel[list(g)], axis=1)))
            dist = np.linalg.norm(det[free, :2] - centre, axis=1)
            ok = (dist <= self.s.search_radius_px + speed * lost) & (self._size_cost(list(g), det[free]) < BIG).all(axis=0)
            near = free[ok][np.argsort(dist[ok], kind="stable")[:self.s.shape_candidates_per_member * len(g)]]
            cand = np.concatenate([near, np.array(list(taken.values()), dtype=int)])
            size = float(np.max(np.linalg.norm(shape[:, None] - shape[None], axis=2)))
            m = match_shape(shape, det[cand, :2], tol_px=max(3.0, self.s.shape_tolerance * size),
                            min_members=min(3, len(g)))
            if m is None or any(cand[m.assignment.get(a, -1)] != j if a in m.assignment else False
                                for a, j in taken.items()):
                continue
            if any(cand[j] in taken.values() and a not in taken for a, j in m.assignment.items()):
                continue
            for a, j in m.assignment.items():
                if a not in taken:
                    out[g[a]] = det[cand[j], :2]
                    used.add(int(cand[j]))

    # -- consistency ---------------------------------------------------------------------
    def _check_group(self, gi, out) -> bool:
        """Repair (if a permutation fits and sits as close to the predictions) or drop doubtful markers."""
        g = self.state.groups[gi]
        pts = out[list(g)].copy()
        seen = [a for a in range(len(g)) if not np.isnan(pts[a]).any()]
        st = self.state
        pred = np.array([st.pos[k] + st.vel[k] * (st.lost[k] + 1) if st.lost[k] < 10 ** 6 else (np.nan, np.nan)
                         for k in g])
        now = float(np.nansum(np.linalg.norm(pts[seen] - pred[seen], axis=1)))
        best, best_cost = None, now + self.s.repair_margin_px
        for perm in permutations(seen):
            trial = out.copy()
            trial[[g[a] for a in seen]] = pts[list(perm)]
            if self.model.violation_counts(gi, trial):
                continue
            cost = float(np.nansum(np.linalg.norm(pts[list(perm)] - pred[seen], axis=1)))
            if cost < best_cost:
                best, best_cost = perm, cost
        if best is not None:
            out[[g[a] for a in seen]] = pts[list(best)]
            self.repaired += 1
            return True
        count = self.model.violation_counts(gi, out)
        out[list(count)] = np.nan
        return False

    def _learn(self, out):
        st = self.state
        self.model.learn(out)
        for g in st.groups:
            if not np.isnan(out[list(g), 0]).any():
                st.offsets[g] = {k: out[k].copy() for k in g}

    def _update(self, out, max_lost: int):
        st = self.state
        seen = ~np.isnan(out[:, 0])
        fresh = seen & (st.lost == 0)
        st.vel[fresh] = out[fresh] - st.pos[fresh]
        back = seen & ~fresh & (st.lost <= max_lost)
        st.vel[back] = (out[back] - st.pos[back]) / (st.lost[back, None] + 1)
        st.vel[seen & ~fresh & ~back] = 0.0
        st.vel_known[:] = np.where(seen, fresh | back, st.vel_known)
        st.pos[seen] = out[seen]
        st.lost[seen] = 0
        st.lost[~seen & (st.lost < 10 ** 6)] += 1

    def seed_velocity(self, vel: np.ndarray) -> None:
        """Per-frame velocities [marker, 2] known from elsewhere (NaN = unknown), e.g. a backward pass
        from the forward pass's first frames: the first step then gates on motion, not a wide circle."""
        st = self.state
        ok = ~np.isnan(vel[:, 0]) & (st.lost == 0)
        st.vel[ok] = vel[ok]
        st.vel_known[ok] = True

    # -- one frame ------------------------------------------------------------------------
    def step(self, det: np.ndarray, max_extrapolate_frames: int) -> np.ndarray:
        """Detections [n, 3] of the next frame -> [marker, 2] labelled positions (NaN = not seen)."""
        st = self.state
        out = np.full((len(st.names), 2), np.nan)
        used: set[int] = set()
        self._take_labels(det, used, out)
        self._stage_a(det, used, out, max_extrapolate_frames)
        if np.isnan(out[:, 0]).any() and len(used) < len(det):
            self._stage_b_extrapolate(det, used, out, max_extrapolate_frames, self._group_residual(out))
            self._stage_b(det, used, out)
            self._stage_d(det, used, out)
            if self.anchors:
                acquire(self.anchors, det, used, out, self.state.diam, self.s.size_ratio_lost)
        ok = all([self._check_group(int(gi), out) for gi in self.model.broken_groups(out)])
        if not ok:
            self.flagged.append(self.frame)
        self._learn(out)
        self._learn_size(out, det)
        self._update(out, max_extrapolate_frames)
        self.frame += 1
        return out

    def _learn_size(self, out, det) -> None:
        """Each seen marker's diameter: that of the blob it took this frame."""
        if len(det) == 0:
            return
        same = (out[:, None, :] == det[None, :, :2]).all(axis=2)
        m, j = np.nonzero(same)
        self.state.diam[m] = det[j, 2]
