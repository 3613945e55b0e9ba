"""Landmarks of one side-view camera -> model points of the fit, in each landmark's own plane.

Two planes. The calibration maps pixels to the running plane calibrated at the near
side's landmarks. A landmark `depth` metres further from the camera lies on the same
ray; with the camera centre C at distance D from the plane and F its foot point (both
from the plane's homography), its plane position is F + (p - F) (D + depth) / D.
At D = 4 m the far leg (0.17 m behind) would otherwise be 4 % too small.

Model points. Each model point is a landmark plus an offset in its segment's image
frame (axis from one landmark to another): p = l + a u + b n, u the unit axis, n = u
turned +90 degrees (x forward, y up). The offsets are stated in the marker set (the
priors) and measured on the runner's standing trial when one is given
(`offsets_from_static`). A landmark or axis end that is hidden gives NaN.
"""
from __future__ import annotations

import numpy as np

from gaitfit.errors import InputError
from gaitfit.model.tracks import MarkerTracks
from gaitfit.model.markerset import joint_centres
from gaitfit.model.markerset import markerset_from_dict


def plane_geometry(plane_h: np.ndarray) -> tuple[np.ndarray, float]:
    """(foot point F [x, y] m, distance D m) of the camera centre for a plane homography
    (normalised undistorted image coordinates -> plane metres)."""
    m = np.linalg.inv(np.asarray(plane_h, float))       # plane (x, y, 1) -> normalised image, = s [r1 r2 t]
    s = 0.5 * (np.linalg.norm(m[:, 0]) + np.linalg.norm(m[:, 1]))
    r1, r2, t = m[:, 0] / s, m[:, 1] / s, m[:, 2] / s
    if t[2] < 0:
        r1, r2, t = -r1, -r2, -t
    r = np.stack([r1, r2, np.cross(r1, r2)], axis=1)
    c = -r.T @ t                                        # camera centre in plane coordinates
    return c[:2], float(abs(c[2]))


def to_depth(xy_m: np.ndarray, depth_m: float, foot_m: np.ndarray, distance_m: float) -> np.ndarray:
    """Plane positions [..., 2] moved from the calibrated plane to a plane depth_m behind it."""
    return foot_m + (np.asarray(xy_m, float) - foot_m) * ((distance_m + depth_m) / distance_m)


def pixels_to_planes(calibration, pixels: np.ndarray, depths_m) -> np.ndarray:
    """[frame, marker, 2] pixels -> metres, each marker in its own plane (depths_m per marker)."""
    xy = calibration.pixels_to_plane(pixels)
    depths = np.asarray(depths_m, float)
    if not np.any(depths):
        return xy
    foot, dist = plane_geometry(calibration.plane_h)
    return to_depth(xy, depths[None, :, None], foot, dist)


def synthesise_landmarks(trial: MarkerTracks, static: MarkerTracks | None, ms) -> MarkerTracks:
    """A lab trial plus the landmarks of a video set it lacks, made by the set's [synthesis] table."""
    wanted = [n for n in ms.names if n in ms.synthesis and _sources(ms.synthesis[n]) <= set(trial.names)]
    if not wanted:
        return trial
    lab = markerset_from_dict({"points": {n: ms.synthesis[n] for n in wanted}}, where=f"{ms.path} [synthesis]")
    if lab.needs_static() and static is None:
        raise InputError(f"{trial.source}: the landmarks {wanted} of {ms.name} are carried from a standing trial; "
                         "give --static FILE")
    made = joint_centres(trial, lab, static=static, names=wanted)
    keep = [n for n in trial.names if n not in wanted]
    pos = np.concatenate([trial.select(keep).positions_m, made.positions_m], axis=1)
    return MarkerTracks(times_s=trial.times_s, positions_m=pos, names=tuple(keep) + tuple(wanted),
                        rate_hz=trial.rate_hz, source=trial.source, source_units=trial.source_units,
                        meta=dict(trial.meta))


def _sources(spec: dict) -> set:
    return set(spec.get("mean", ())) | set(spec.get("cluster", ()))


def _frame(tracks: MarkerTracks, axis) -> tuple[np.ndarray, np.ndarray]:
    a, b = (tracks.marker(n)[:, :2] for n in axis)
    d = b - a
    with np.errstate(invalid="ignore", divide="ignore"):
        u = d / np.linalg.norm(d, axis=-1, keepdims=True)
    return u, np.stack([-u[:, 1], u[:, 0]], axis=-1)


def model_points(tracks: MarkerTracks, ms, offsets: dict | None = None) -> MarkerTracks:
    """2-D model points (ms.model names) from plane-metre landmark tracks; offsets {point: (a, b)} override."""
    if not ms.model:
        raise InputError(f"{ms.path}: the video marker set has no [model] table mapping landmarks to model points")
    missing = sorted({n for p in ms.model.values() for n in (p.landmark, *p.axis)} - set(tracks.names))
    if missing:
        raise InputError(f"{tracks.source}: landmarks {missing} of marker set {ms.name} are not in the tracks")
    names, cols = [], []
    for name, p in ms.model.items():
        a, b = (offsets or {}).get(name, p.offset_m)
        u, n = _frame(tracks, p.axis)
        cols.append(tracks.marker(p.landmark)[:, :2] + a * u + b * n)
        names.append(name)
    return MarkerTracks(times_s=tracks.times_s, positions_m=np.stack(cols, axis=1), names=tuple(names),
                        rate_hz=tracks.rate_hz, source=f"{tracks.source} (model points, marker set {ms.name})",
                        meta=dict(tracks.meta))


def offsets_from_static(static: MarkerTracks, ms, lab_markerset) -> dict:
    """{model point: (along, left) m}: each landmark-to-joint-centre offset measured on a standing trial.

    Joint centres come from the lab marker set (e.g. rbds: epicondyle midpoints, Harrington
    hip); landmarks from the video set's [synthesis] table; both as sagittal medians.
    """
    lm = synthesise_landmarks(static, static, ms)
    centres = joint_centres(static, lab_markerset, static=static, names=list(ms.model))
    med = lambda tr, n: np.nanmedian(tr.marker(n)[:, :2], axis=0)  # noqa: E731
    out = {}
    for name, p in ms.model.items():
        a, b = med(lm, p.axis[0]), med(lm, p.axis[1])
        u = (b - a) / np.linalg.norm(b - a)
        d = med(centres, name) - med(lm, p.landmark)
        out[name] = (float(d @ u), float(d @ np.array([-u[1], u[0]])))
    return out
