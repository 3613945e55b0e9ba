"""Render marker trajectories into a side-view video, with the true pixel tracks.

Pure NumPy except `render_video`, which hands frames to a writer. The true pixel
position of a marker in frame k is the projection of its centre at t_k = k / fps, the
middle of the exposure; the drawn blob is the average of anti-aliased discs over the
exposure (motion blur), so its intensity centroid matches the truth to second order.
A marker is drawn only when it is wholly visible (see gaitfit.vision.body), so there is
no partial-occlusion bias: hidden samples are NaN in the truth.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from gaitfit.errors import InputError
from gaitfit.model.tracks import MarkerTracks
from gaitfit.vision.body import build_capsules, hidden_mask, own_capsules
from gaitfit.vision.camera import Camera, look_at_side


@dataclass(frozen=True)
class RenderSettings:
    width_px: int = 1280
    height_px: int = 720
    fps: float = 60.0
    seconds: float = 30.0
    marker_diameter_m: float = 0.014
    exposure_s: float = 0.002
    blur_samples: int = 9
    noise_sigma: float = 2.0
    marker_bgr: tuple[int, int, int] = (235, 235, 235)
    body_bgr: tuple[int, int, int] = (55, 45, 40)
    camera_distance_m: float = 4.0
    dist: tuple[float, ...] = (-0.12, 0.06, 0.0005, -0.0003, 0.0)
    draw_body: bool = True
    seed: int = 0


@dataclass(frozen=True)
class RenderTruth:
    """True image tracks: pixels [frame, marker, 2], hidden [frame, marker], radius_px [frame, marker]."""
    times_s: np.ndarray
    pixels: np.ndarray
    hidden: np.ndarray
    radius_px: np.ndarray
    names: tuple[str, ...]
    camera: Camera
    fps: float


def default_camera(tracks: MarkerTracks, settings: RenderSettings) -> Camera:
    """A side camera aimed at the middle of the motion, zoomed so that it fills ~80% of the height."""
    p = tracks.positions_m
    lo, hi = np.nanpercentile(p[:, :, :2].reshape(-1, 2), [0.5, 99.5], axis=0)
    z_mid = float(np.nanmedian(p[:, :, 2]))
    target = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, z_mid])
    scale_px_per_m = 0.8 * settings.height_px / max(hi[1] - lo[1], 0.2)
    fx = scale_px_per_m * settings.camera_distance_m
    return look_at_side(target, settings.camera_distance_m, fx_px=fx, width_px=settings.width_px,
                        height_px=settings.height_px, dist=settings.dist)


def _interpolator(tracks: MarkerTracks):
    """Cubic spline through the samples (gaps bridged linearly only to fit the spline) and a validity test."""
    t, p = tracks.times_s, tracks.positions_m
    valid = ~np.isnan(p).any(axis=2)
    filled = p.copy()
    for m in range(p.shape[1]):
        ok = valid[:, m]
        if ok.sum() >= 2:
            for d in range(3):
                filled[:, m, d] = np.interp(t, t[ok], p[ok, m, d])
        else:
            filled[:, m] = 0.0
    spline = CubicSpline(t, filled, axis=0)

    def valid_at(tq):
        k = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, len(t) - 1)
        k1 = np.minimum(k + 1, len(t) - 1)
        return valid[k] & valid[k1]
    return spline, valid_at


def frame_times(tracks: MarkerTracks, settings: RenderSettings) -> np.ndarray:
    t0, t1 = tracks.times_s[0], tracks.times_s[-1] - settings.exposure_s
    n = int(min(settings.seconds, t1 - t0) * settings.fps)
    if n < 1:
        raise InputError(f"{tracks.source}: {t1 - t0:.3f} s of data, too short for one frame at {settings.fps} fps")
    return t0 + np.arange(n) / settings.fps


def render_truth(tracks: MarkerTracks, settings: RenderSettings, camera: Camera | None = None,
                 body: MarkerTracks | None = None):
    """(truth, blur_pixels [frame, sample, marker, 2]): true tracks and the exposure sub-positions.

    body: the trial whose markers shape the body's capsules (default: `tracks`), for a set
    (like the one-marker-per-landmark set) that draws fewer markers than the body needs.
    """
    if tracks.dim != 3:
        raise InputError(f"{tracks.source}: rendering needs 3-D marker positions, got {tracks.dim}-D")
    camera = camera or default_camera(tracks, settings)
    spline, valid_at = _interpolator(tracks)
    tk = frame_times(tracks, settings)
    pos = spline(tk)
    pos[~valid_at(tk)] = np.nan
    offsets = (np.linspace(-0.5, 0.5, settings.blur_samples) if settings.blur_samples > 1 else np.zeros(1))
    sub_t = tk[:, None] + settings.exposure_s * offsets[None, :]
    blur = camera.project(spline(sub_t))
    pixels = camera.project(pos)
    if body is None:
        caps = build_capsules(pos, tracks.names)
    else:
        body_spline, body_valid = _interpolator(body)
        body_pos = body_spline(tk)
        body_pos[~body_valid(tk)] = np.nan
        caps = build_capsules(body_pos, body.names)
    ignore = None if body is None else own_capsules(tracks.names, caps)
    hidden = hidden_mask(pos, camera.centre_m, caps, settings.marker_diameter_m / 2, ignore)
    depth = camera.to_camera(pos)[..., 2]
    radius = camera.fx_px * (settings.marker_diameter_m / 2) / depth
    w, h = settings.width_px, settings.height_px
    r_pad = np.nan_to_num(radius, nan=0.0)[:, None] + 2
    inside = ((blur[..., 0] >= r_pad) & (blur[..., 0] <= w - 1 - r_pad)
              & (blur[..., 1] >= r_pad) & (blur[..., 1] <= h - 1 - r_pad)).all(axis=1)
    hidden |= ~inside | np.isnan(pixels).any(axis=2)
    pixels = np.where(hidden[..., None], np.nan, pixels)
    truth = RenderTruth(times_s=tk, pixels=pixels, hidden=hidden, radius_px=radius,
                        names=tracks.names, camera=camera, fps=settings.fps)
    return truth, blur, caps, pos


def marker_alpha(centres_px: np.ndarray, radius_px: float):
    """(alpha patch, x0, y0): mean coverage of anti-aliased discs at the sub-positions [sample, 2]."""
    lo = np.floor(centres_px.min(axis=0) - radius_px - 2).astype(int)
    hi = np.ceil(centres_px.max(axis=0) + radius_px + 2).astype(int)
    ys, xs = np.mgrid[lo[1]:hi[1] + 1, lo[0]:hi[0] + 1]
    d = np.hypot(xs[None] - centres_px[:, 0, None, None], ys[None] - centres_px[:, 1, None, None])
    alpha = np.clip(radius_px + 0.5 - d, 0.0, 1.0).mean(axis=0)
    return alpha.astype(np.float32), int(lo[0]), int(lo[1])


def truth_tracks(truth: RenderTruth, source: str = "") -> MarkerTracks:
    """The true pixel tracks as MarkerTracks (pixels only; NaN where hidden)."""
    return MarkerTracks(times_s=truth.times_s - truth.times_s[0], positions_m=np.full(truth.pixels.shape, np.nan),
                        names=truth.names, rate_hz=truth.fps, source=f"rendered from {source}",
                        pixels=truth.pixels, meta={"metric": False})
