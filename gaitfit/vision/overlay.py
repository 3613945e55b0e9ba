"""Overlay video for a person to check tracks: markers, labels, skeleton lines, filled samples hollow."""
from __future__ import annotations

import numpy as np

from gaitfit.vision.video import VideoReader, VideoWriter

MEASURED_BGR = (0, 220, 0)
FILLED_BGR = (0, 200, 255)
LINK_BGR = (255, 160, 0)


def draw_overlay(frame: np.ndarray, pixels: np.ndarray, filled: np.ndarray, names, links) -> np.ndarray:
    import cv2
    out = frame.copy()
    index = {n: i for i, n in enumerate(names)}
    for a, b in links:
        pa, pb = pixels[index[a]], pixels[index[b]]
        if np.isfinite(pa).all() and np.isfinite(pb).all():
            cv2.line(out, tuple(int(round(v)) for v in pa), tuple(int(round(v)) for v in pb), LINK_BGR, 1, cv2.LINE_AA)
    for m, name in enumerate(names):
        p = pixels[m]
        if not np.isfinite(p).all():
            continue
        c = tuple(int(round(v)) for v in p)
        cv2.circle(out, c, 6, FILLED_BGR if filled[m] else MEASURED_BGR, 1 if filled[m] else 2, cv2.LINE_AA)
        cv2.putText(out, name, (c[0] + 8, c[1] - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.35, MEASURED_BGR, 1, cv2.LINE_AA)
    return out


def write_overlay(video_in, video_out, tracks, links) -> None:
    with VideoReader(video_in) as r, VideoWriter(video_out, r.fps, (r.width_px, r.height_px)) as w:
        for k, frame in enumerate(r):
            if k >= tracks.n_frames:
                break
            w.write(draw_overlay(frame, tracks.pixels[k], tracks.filled[k], tracks.names, links))
