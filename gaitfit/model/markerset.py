"""Marker sets: which lab markers define each model joint point, and joint centres from them.

A marker set (configs/markersets/<name>.toml, read by gaitfit.intake.markers.load_markerset)
names model points ("R.knee", "pelvis", ...) and says how each is made:

- `mean = [markers]`: the mean of those markers in every frame (NaN if one is missing);
- `static = [markers]` + `cluster = [markers]`: the mean of the `static` markers in the
  standing static trial (e.g. knee = midpoint of the epicondyles), expressed in the
  technical frame of the `cluster` markers and carried into every frame of a trial by
  a rigid least-squares fit of the cluster (CAST). Needs at least 3 cluster markers;
  an optional `fallback_cluster` takes over in frames where the cluster has fewer;
- `regression = "harrington"` + `cluster`: hip joint centre from the pelvis markers of
  the static trial (Harrington et al. 2007, J Biomech 40:595), carried the same way.

"{S}" in a point or marker name stands for each side ("R", "L"). Pure numpy.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from gaitfit.errors import InputError
from gaitfit.model.tracks import MarkerTracks

SIDES = ("R", "L")
MIN_CLUSTER_MARKERS = 3
REGRESSIONS = ("harrington",)


@dataclass(frozen=True)
class PointDef:
    name: str
    mean: tuple[str, ...] = ()
    static: tuple[str, ...] = ()
    cluster: tuple[str, ...] = ()
    regression: str = ""
    fallback_cluster: tuple[str, ...] = ()     # used in frames where `cluster` has < 3 markers


@dataclass(frozen=True)
class MarkerSet:
    name: str
    points: dict[str, PointDef]
    heel: tuple[str, ...] = ("{S}.heel",)
    forefoot: tuple[str, ...] = ("{S}.toe",)
    toe_extension: float = 0.0
    pelvis_markers: dict = field(default_factory=dict)
    description: str = ""
    axes: tuple[str, str] | None = None      # (forward, up) file axes declared for the dataset
    sole: bool = False                       # heel/forefoot markers sit on the shoe ([events] sole = true):
                                             # a static trial places the sole under them (gaitfit.events)

    def foot_markers(self, side: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """(heel markers, forefoot markers) of one side, for event detection."""
        return _expand(self.heel, side), _expand(self.forefoot, side)

    def trial_markers(self) -> tuple[str, ...]:
        """The markers a running trial must carry: the foot markers, `mean` markers and clusters
        (a static trial's own markers, `static = [...]`, are not needed in a running trial)."""
        names = [n for side in SIDES for group in self.foot_markers(side) for n in group]
        for p in self.points.values():
            names += list(p.mean) + list(p.cluster)
        return tuple(dict.fromkeys(names))

    def needs_static(self) -> bool:
        return any(p.static or p.regression for p in self.points.values())


def _expand(names, side: str) -> tuple[str, ...]:
    return tuple(n.replace("{S}", side) for n in names)


def _point(name: str, spec: dict, where: str) -> PointDef:
    unknown = set(spec) - {"mean", "static", "cluster", "regression", "fallback_cluster"}
    if unknown:
        raise InputError(f"{where}: point {name!r}: unknown keys {sorted(unknown)}; "
                         f"expected mean, static + cluster, or regression + cluster")
    p = PointDef(name, tuple(spec.get("mean", ())), tuple(spec.get("static", ())),
                 tuple(spec.get("cluster", ())), str(spec.get("regression", "")),
                 tuple(spec.get("fallback_cluster", ())))
    kinds = bool(p.mean) + bool(p.static) + bool(p.regression)
    if kinds != 1:
        raise InputError(f"{where}: point {name!r} needs exactly one of mean, static, regression; got {spec}")
    if p.fallback_cluster and len(p.fallback_cluster) < MIN_CLUSTER_MARKERS:
        raise InputError(f"{where}: point {name!r}: fallback_cluster needs at least {MIN_CLUSTER_MARKERS} "
                         f"markers, got {list(p.fallback_cluster)}")
    if (p.static or p.regression) and len(p.cluster) < MIN_CLUSTER_MARKERS:
        raise InputError(f"{where}: point {name!r} needs a cluster of at least {MIN_CLUSTER_MARKERS} "
                         f"markers, got {list(p.cluster)}")
    if p.regression and p.regression not in REGRESSIONS:
        raise InputError(f"{where}: point {name!r}: regression {p.regression!r} unknown; known {REGRESSIONS}")
    return p


def markerset_from_dict(d: dict, *, where: str = "marker set") -> MarkerSet:
    """A MarkerSet from parsed TOML; {S} in point names is expanded to R and L."""
    head = d.get("markerset", {})
    if "points" not in d or not isinstance(d["points"], dict):
        raise InputError(f"{where}: expected a [points] table naming model points")
    points = {}
    for raw, spec in d["points"].items():
        for side in (SIDES if "{S}" in raw else ("",)):
            name = raw.replace("{S}", side)
            sub = {k: (_expand(v, side) if isinstance(v, list) else v) for k, v in spec.items()}
            points[name] = _point(name, sub, where)
    ev = d.get("events", {})
    ax = d.get("axes")
    if ax is not None and not {"forward", "up"} <= set(ax):
        raise InputError(f"{where}: [axes] needs forward and up (e.g. forward = \"+x\", up = \"+y\"), got {ax}")
    return MarkerSet(name=str(head.get("name", where)), points=points,
                     heel=tuple(ev.get("heel", ("{S}.heel",))), forefoot=tuple(ev.get("forefoot", ("{S}.toe",))),
                     toe_extension=float(ev.get("toe_extension", 0.0)), sole=bool(ev.get("sole", False)),
                     pelvis_markers=dict(d.get("pelvis", {})), description=str(head.get("description", "")),
                     axes=None if ax is None else (str(ax["forward"]), str(ax["up"])))


# ---- joint centres --------------------------------------------------------------------

def _static_positions(static: MarkerTracks, names, what: str) -> np.ndarray:
    """[marker, 3] median position of each marker over the static trial."""
    pos = np.stack([static.marker(n) for n in names], axis=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)       # all-NaN markers are reported below
        med = np.nanmedian(pos, axis=0)
    bad = [n for n, row in zip(names, med) if not np.all(np.isfinite(row))]
    if bad:
        raise InputError(f"{static.source}: static trial has no samples of {bad}, needed for {what}")
    return med


def rigid_fit(ref: np.ndarray, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-frame rotation R [T,3,3] and translation d [T,3] with obs ~ ref @ R.T + d (Kabsch).

    ref: [n, 3] cluster in the static trial; obs: [T, n, 3] with NaN for missing markers.
    Frames with fewer than MIN_CLUSTER_MARKERS visible markers get NaN.
    """
    w = np.isfinite(obs).all(axis=2).astype(float)                    # [T, n]
    cnt = w.sum(axis=1)
    o = np.where(w[..., None] > 0, obs, 0.0)
    wsum = np.maximum(cnt, 1.0)[:, None]
    c_obs = np.einsum("tn,tnk->tk", w, o) / wsum
    c_ref = np.einsum("tn,nk->tk", w, ref) / wsum
    a = ref[None] - c_ref[:, None]                                     # [T, n, 3]
    b = o - c_obs[:, None]
    h = np.einsum("tn,tni,tnj->tij", w, a, b)
    u, _, vt = np.linalg.svd(h)
    sign = np.sign(np.linalg.det(np.einsum("tij,tjk->tik", u, vt)))
    vt[:, 2, :] *= sign[:, None]
    rot = np.einsum("tji,tkj->tik", vt, u)                             # R = V U^T
    d = c_obs - np.einsum("tij,tj->ti", rot, c_ref)
    bad = cnt < MIN_CLUSTER_MARKERS
    rot[bad], d[bad] = np.nan, np.nan
    return rot, d, ~bad


def harrington_hip(r_asis, l_asis, r_psis, l_psis, side: str) -> np.ndarray:
    """Hip joint centre (Harrington et al. 2007) from pelvis markers [..., 3], metres, gaitfit axes."""
    mid_asis, mid_psis = 0.5 * (r_asis + l_asis), 0.5 * (r_psis + l_psis)
    z = r_asis - l_asis
    pw = np.linalg.norm(z, axis=-1, keepdims=True)
    z = z / pw
    fwd = mid_asis - mid_psis
    y = np.cross(z, fwd)
    y /= np.linalg.norm(y, axis=-1, keepdims=True)
    x = np.cross(y, z)
    pd = np.linalg.norm(fwd, axis=-1, keepdims=True)
    sgn = 1.0 if side == "R" else -1.0
    return (mid_asis + x * (-0.24 * pd - 0.0099) + y * (-0.30 * pw - 0.0109)
            + z * sgn * (0.33 * pw + 0.0073))


def _static_point(p: PointDef, static: MarkerTracks, ms: MarkerSet) -> np.ndarray:
    if p.static:
        return _static_positions(static, p.static, p.name).mean(axis=0)
    roles = ("r_asis", "l_asis", "r_psis", "l_psis")
    missing = [r for r in roles if r not in ms.pelvis_markers]
    if missing:
        raise InputError(f"marker set {ms.name}: point {p.name!r} uses the Harrington regression, "
                         f"which needs [pelvis] {', '.join(roles)}; missing {missing}")
    pel = _static_positions(static, [ms.pelvis_markers[r] for r in roles], p.name)
    return harrington_hip(*pel, side=p.name.split(".")[0])


def _point_track(p: PointDef, tracks: MarkerTracks, static, ms: MarkerSet) -> np.ndarray:
    if p.mean:
        return np.mean([tracks.marker(n) for n in p.mean], axis=0)
    if static is None:
        raise InputError(f"{tracks.source}: point {p.name!r} of marker set {ms.name} is built from the "
                         f"static trial; pass static=<standing trial tracks>")
    point = _static_point(p, static, ms)
    out = _carry(point, p.cluster, tracks, static, p.name)
    if p.fallback_cluster:
        gap = np.isnan(out).any(axis=1)
        if gap.any():
            out[gap] = _carry(point, p.fallback_cluster, tracks, static, p.name)[gap]
    return out


def _carry(point: np.ndarray, cluster, tracks: MarkerTracks, static: MarkerTracks, name: str) -> np.ndarray:
    """A static-trial point carried into every frame by the rigid fit of `cluster`."""
    ref = _static_positions(static, cluster, f"the cluster of {name}")
    rot, d, _ = rigid_fit(ref, np.stack([tracks.marker(n) for n in cluster], axis=1))
    return np.einsum("tij,j->ti", rot, point) + d


def joint_centres(tracks: MarkerTracks, markerset: MarkerSet, *, static: MarkerTracks | None = None,
                  names=None) -> MarkerTracks:
    """Model points (names of the marker set, e.g. "R.knee") in every frame of `tracks`."""
    if tracks.dim != 3 or (static is not None and static.dim != 3):
        raise InputError(f"{tracks.source}: joint centres need 3-D tracks, got dim {tracks.dim}")
    names = tuple(markerset.points) if names is None else tuple(names)
    pos = np.stack([_point_track(markerset.points[n], tracks, static, markerset) for n in names], axis=1)
    return MarkerTracks(times_s=tracks.times_s, positions_m=pos, names=names, rate_hz=tracks.rate_hz,
                        source=f"{tracks.source} (joint centres, marker set {markerset.name})",
                        source_units=tracks.source_units, meta=dict(tracks.meta))


SEGMENTS = {"thigh": ("hip", "knee"), "shank": ("knee", "ankle"), "foot": ("ankle", "toe"),
            "heel_to_toe": ("heel", "toe")}


def segment_lengths(static: MarkerTracks, markerset: MarkerSet) -> dict[str, float]:
    """Per-side segment lengths (m, median over the standing trial) and hip height above the heel."""
    centres = joint_centres(static, markerset, static=static)
    med = {n: np.nanmedian(centres.marker(n), axis=0) for n in centres.names}
    out = {}
    for side in SIDES:
        for seg, (a, b) in SEGMENTS.items():
            pa, pb = med.get(f"{side}.{a}"), med.get(f"{side}.{b}")
            if pa is not None and pb is not None:
                out[f"{side}.{seg}_m"] = float(np.linalg.norm(pa - pb))
        if f"{side}.hip" in med and f"{side}.heel" in med:
            out[f"{side}.hip_height_m"] = float(med[f"{side}.hip"][1] - med[f"{side}.heel"][1])
    if "R.hip" in med and "L.hip" in med:
        out["hip_width_m"] = float(np.linalg.norm(med["R.hip"] - med["L.hip"]))
    return out
