"""Automatic labels for a landmark set (one marker per landmark): the whole body in kinematic order.

One frame's detections are searched for the body's chain: iliac crest above the
greater trochanter (GTR), two legs hanging from it, each knee below the GTR, its
ankle below the knee, heel and fifth metatarsal around the ankle. Segment lengths are
the standing template's, with one common scale for the whole body (the far leg, a
little further away, may be up to FAR_SCALE smaller); the foot triangle ankle-heel-MT5
keeps the template's orientation (a side view never mirrors it). The frame is taken
only when one assignment is clearly better than every other.

Which leg is the near one is then decided by occlusion, the physical cue: in the
following frames the near side is drawn over the far side, so the far leg's markers
vanish behind the near leg and the near leg's never do. `near_far` tracks both legs
for NEAR_FAR_WINDOW_S with the ordinary tracker and calls the leg that was hidden more
the far leg; when neither was hidden, the leg with the larger markers (nearer the
camera) is the near one.

The markers of one set share one physical size, so their image diameters differ only by
depth (the far leg is < 25 % further) and motion blur: a body whose members' diameters
differ by more than a factor 1 / DIAMETER_RATIO holds a blob that is no marker of it (a
reflection, a background spot) and is not considered.
"""
from __future__ import annotations

import numpy as np

LEG = ("Knee", "Ankle", "Heel", "MT5")
LENGTH_TOL = 0.25           # relative tolerance of a segment length (out-of-plane motion, template vs runner)
FOOT_TOL = 0.4              # short foot distances: looser
FAR_SCALE = 0.85            # the far leg's scale may be down to this fraction of the near leg's
UNIQUE_MARGIN = 0.02        # the runner-up assignment's cost must exceed the best by this much
BODY_MARKERS = 10           # near iliac crest and GTR, two legs of four (the far pelvis is not labelled)
FAR_PELVIS_REACH_M = 0.1   # the far pelvis peeks out at most this far from the near one: pelvis width 0.3 m
#                            times the sine of its turn or tilt (< 20 degrees) in a side view
DIAMETER_RATIO = 0.5        # every member's image diameter >= this fraction of the body's largest


def _tpl(ms, side: str, lm: str) -> np.ndarray:
    x, y = ms["template"][f"{side}.{lm}"]
    return np.array([x, -y])                 # image axes: y down


def _lengths(ms, side: str) -> dict:
    t = {lm: _tpl(ms, side, lm) for lm in ("Iliac.Crest", "GTR") + LEG}
    d = lambda a, b: float(np.linalg.norm(t[a] - t[b]))  # noqa: E731
    return {"pelvis": d("Iliac.Crest", "GTR"), "thigh": d("GTR", "Knee"), "shank": d("Knee", "Ankle"),
            "ah": d("Ankle", "Heel"), "am": d("Ankle", "MT5"), "hm": d("Heel", "MT5"),
            "sign": np.sign(_cross(t["Heel"] - t["Ankle"], t["MT5"] - t["Ankle"]))}


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _rel(d: float, want: float) -> float:
    return d / want - 1.0


def _legs(p: np.ndarray, g: int, L: dict) -> list[tuple[float, float, tuple[int, ...]]]:
    """(cost, scale, (knee, ankle, heel, mt5)) of every leg chain hanging from detection g."""
    n = len(p)
    dist = np.linalg.norm(p[:, None] - p[None], axis=2)
    ratio = L["thigh"] / L["shank"]
    out = []
    for k in range(n):
        if k == g or p[k, 1] <= p[g, 1]:
            continue
        for a in range(n):
            if a in (g, k) or p[a, 1] <= p[k, 1] or abs(_rel(dist[g, k] / dist[k, a], ratio)) > LENGTH_TOL:
                continue
            s = (dist[g, k] + dist[k, a]) / (L["thigh"] + L["shank"])
            for h in range(n):
                if h in (g, k, a) or p[h, 1] <= p[k, 1] or abs(_rel(dist[a, h], s * L["ah"])) > FOOT_TOL:
                    continue
                for m in range(n):
                    if m in (g, k, a, h) or p[m, 1] <= p[k, 1]:
                        continue
                    e = [_rel(dist[a, m], s * L["am"]), _rel(dist[h, m], s * L["hm"])]
                    if max(abs(x) for x in e) > FOOT_TOL or np.sign(_cross(p[h] - p[a], p[m] - p[a])) != L["sign"]:
                        continue
                    cost = _rel(dist[g, k] / dist[k, a], ratio) ** 2 + sum(x * x for x in e) + _rel(dist[a, h], s * L["ah"]) ** 2
                    out.append((cost, s, (k, a, h, m)))
    return out


def _bodies(p: np.ndarray, L: dict):
    """(cost, ic, g, leg A, leg B) of every whole-body assignment, best first."""
    dist = np.linalg.norm(p[:, None] - p[None], axis=2)
    found = []
    for g in range(len(p)):
        legs = _legs(p, g, L)
        for i, (ca, sa, la) in enumerate(legs):
            for cb, sb, lb in legs[i + 1:]:
                if set(la) & set(lb) or not FAR_SCALE < min(sa, sb) / max(sa, sb):
                    continue
                s = max(sa, sb)
                ics = [ic for ic in range(len(p)) if ic not in (g, *la, *lb) and p[ic, 1] < p[g, 1]
                       and abs(_rel(dist[ic, g], s * L["pelvis"])) < FOOT_TOL]
                for ic in ics:
                    cost = ca + cb + _rel(dist[ic, g], s * L["pelvis"]) ** 2 + _rel(sa, sb) ** 2
                    found.append((cost, ic, g, la, lb))
    return sorted(found, key=lambda f: f[0])


def label_body(det: np.ndarray, ms) -> dict[int, tuple[float, float]] | None:
    """Tentative labels {marker index: (x, y)} of one frame (legs not yet told near/far), or None when unsure."""
    near = ms["near_side"]
    far = "L" if near == "R" else "R"
    if len(det) < BODY_MARKERS:             # both legs, the near pelvis; the far pelvis is usually hidden
        return None
    L = _lengths(ms, near)
    found = [f for f in _bodies(det[:, :2], L) if _sizes_agree(det[[f[1], f[2], *f[3], *f[4]], 2])]
    if not found:
        return None
    best = found[0]
    rivals = [f for f in found[1:] if {f[1], f[2], *f[3], *f[4]} != {best[1], best[2], *best[3], *best[4]}
              or set(f[3]) != set(best[3]) and set(f[3]) != set(best[4])]
    if rivals and rivals[0][0] < best[0] + UNIQUE_MARGIN:
        return None
    names = list(ms["names"])
    _, ic, g, la, lb = best
    out = {names.index(f"{near}.Iliac.Crest"): ic, names.index(f"{near}.GTR"): g}
    for side, leg in ((near, la), (far, lb)):
        for lm, j in zip(LEG, leg):
            out[names.index(f"{side}.{lm}")] = j
    return {m: (float(det[j, 0]), float(det[j, 1])) for m, j in out.items()} | {"_diam": {
        m: float(det[j, 2]) for m, j in out.items()}}


def _sizes_agree(diam_px: np.ndarray) -> bool:
    return bool(diam_px.min() >= DIAMETER_RATIO * diam_px.max())


def _swap_legs(labels: dict, ms) -> dict:
    names = list(ms["names"])
    out = dict(labels)
    for lm in LEG:
        r, l_ = names.index(f"R.{lm}"), names.index(f"L.{lm}")
        out[r], out[l_] = labels[l_], labels[r]
    return out


def near_far(labels: dict, dets: list, ms, fps: float) -> dict[int, tuple[float, float]]:
    """The tentative labels with the legs named so that the leg hidden more often is the far one."""
    from gaitfit.vision.track import Tracker
    diam = labels.pop("_diam")
    names = list(ms["names"])
    near = ms["near_side"]
    far = "L" if near == "R" else "R"
    tracker = Tracker(names, ms["groups"], {0: labels})
    rows = np.array([tracker.step(d, max(1, int(round(0.25 * fps)))) for d in dets])
    idx = {s: [names.index(f"{s}.{lm}") for lm in LEG] for s in (near, far)}
    lost = {s: int(np.isnan(rows[:, idx[s], 0]).sum()) for s in (near, far)}
    if lost[near] != lost[far]:
        return labels if lost[near] < lost[far] else _swap_legs(labels, ms)
    size = {s: np.mean([diam[m] for m in idx[s]]) for s in (near, far)}
    return labels if size[near] >= size[far] else _swap_legs(labels, ms)


def far_pelvis_anchors(ms, labels: dict) -> dict:
    """{marker: Anchor} for the far pelvis landmarks the labels leave out (gaitfit.vision.anchors): each found
    near the near side's same landmark, at its template distance from the far knee (scaled by the labelled
    near thigh). Empty when the labels do not hold the near GTR and knee in one frame."""
    from gaitfit.vision.anchors import Anchor
    names = list(ms["names"])
    near = ms["near_side"]
    far = "L" if near == "R" else "R"
    g, k = names.index(f"{near}.GTR"), names.index(f"{near}.Knee")
    frame = next((f for f, lab in sorted(labels.items()) if g in lab and k in lab), None)
    if frame is None:
        return {}
    L = _lengths(ms, near)
    scale = float(np.linalg.norm(np.subtract(labels[frame][g], labels[frame][k]))) / L["thigh"]
    labelled = {m for lab in labels.values() for m in lab}
    out = {}
    for lm in ("Iliac.Crest", "GTR"):
        m = names.index(f"{far}.{lm}")
        if m in labelled:
            continue
        length_m = float(np.linalg.norm(_tpl(ms, far, lm) - _tpl(ms, far, "Knee")))
        out[m] = Anchor(partner=names.index(f"{near}.{lm}"), anchor=names.index(f"{far}.Knee"),
                        reach_px=FAR_PELVIS_REACH_M * scale, length_px=length_m * scale, length_tolerance=LENGTH_TOL)
    return out
