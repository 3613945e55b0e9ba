"""One overlay frame of markerless tracks as a PNG: near side (R) orange, far side (L) blue, the region."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitfit.errors import InputError
from gaitfit.atomic import write_atomic
from gaitfit.vision.video import VideoReader

SIDE_BGR = {"R": (0, 140, 255), "L": (255, 120, 0)}


def _pt(p):
    return tuple(int(round(v)) for v in p)


def draw_markerless(frame, pixels, names, links, *, scale: float = 1.0):
    """The frame with each side's links and points drawn (line widths for `scale` x the frame size)."""
    import cv2
    out = frame.copy()
    index = {n: i for i, n in enumerate(names)}
    t = max(2, int(round(3 / scale)))
    for a, b in links:
        pa, pb = pixels[index[a]], pixels[index[b]]
        if np.isfinite(pa).all() and np.isfinite(pb).all():
            cv2.line(out, _pt(pa), _pt(pb), SIDE_BGR[a[0]], t, cv2.LINE_AA)
    for m, name in enumerate(names):
        if np.isfinite(pixels[m]).all():
            cv2.circle(out, _pt(pixels[m]), 2 * t, SIDE_BGR[name[0]], -1, cv2.LINE_AA)
    return out


def save_overlay_frame(video, tracks, links, path, *, frame: int | None = None, width_px: int = 720) -> Path:
    """Write frame `frame` of `video` with its tracks as a PNG (default: of the frames with most points
    seen, the one with the feet furthest apart)."""
    import cv2
    seen = np.isfinite(tracks.pixels[..., 0]).sum(axis=1)
    heels = [i for i, n in enumerate(tracks.names) if n.endswith(".Heel")]
    apart = np.nan_to_num(np.abs(np.diff(tracks.pixels[:, heels, 0], axis=1))[:, 0], nan=0.0) if len(heels) == 2 else 0
    k = int(np.argmax((seen == seen.max()) * (1 + apart))) if frame is None else frame
    img = None
    with VideoReader(video) as r:
        for i, f in enumerate(r):
            if i == k:
                img = f
                break
    if img is None:
        raise InputError(f"{video}: has no frame {k} to draw")
    scale = width_px / img.shape[1]
    out = cv2.resize(draw_markerless(img, tracks.pixels[k], tracks.names, links, scale=scale), None,
                     fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    ok, png = cv2.imencode(".png", out)
    if not ok:
        raise RuntimeError(f"{path}: PNG encoding failed")
    return write_atomic(path, png.tobytes())
