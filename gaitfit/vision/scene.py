"""Paint rendered frames: cluttered background, body silhouette, blurred markers, sensor noise."""
from __future__ import annotations

import numpy as np

from gaitfit.vision.render import RenderSettings, RenderTruth, marker_alpha

NOISE_BANK = 8


def background(settings: RenderSettings, rng: np.random.Generator) -> np.ndarray:
    """A static cluttered scene (uint8 BGR): shading, walls, a belt, non-marker bright clutter."""
    import cv2
    h, w = settings.height_px, settings.width_px
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    base = 45 + 20 * np.sin(xx / 97.0) * np.cos(yy / 71.0) + 15 * yy / h
    img = np.repeat(base[:, :, None], 3, axis=2) * np.array([1.0, 0.95, 0.85], np.float32)
    img = img.astype(np.uint8)
    for _ in range(12):
        x0, y0 = int(rng.integers(0, w)), int(rng.integers(0, h))
        x1, y1 = x0 + int(rng.integers(20, w // 3)), y0 + int(rng.integers(20, h // 3))
        cv2.rectangle(img, (x0, y0), (x1, y1), tuple(int(c) for c in rng.integers(20, 110, 3)), -1)
    belt_y = int(h * 0.93)
    cv2.rectangle(img, (0, belt_y), (w - 1, h - 1), (30, 30, 30), -1)
    cv2.line(img, (0, belt_y), (w - 1, belt_y), (200, 200, 200), 2)        # bright rail: long, not round
    cv2.circle(img, (int(w * 0.06), int(h * 0.1)), int(h * 0.05), (230, 230, 230), -1)  # lamp: too large
    for _ in range(20):                                                   # hot pixels: too small
        img[int(rng.integers(0, h)), int(rng.integers(0, w))] = 255
    return img


def noise_bank(settings: RenderSettings, rng: np.random.Generator):
    """Signed sensor noise as pairs of uint8 frames (positive part, negative part)."""
    shape = (NOISE_BANK, settings.height_px, settings.width_px, 3)
    n = np.rint(rng.normal(0.0, settings.noise_sigma, shape)).clip(-127, 127)
    return np.maximum(n, 0).astype(np.uint8), np.maximum(-n, 0).astype(np.uint8)


def draw_body(img: np.ndarray, capsules_px, radius_px, colour) -> None:
    """Capsules drawn as thick lines: [capsule, 2 ends, 2] pixels and [capsule] radii in pixels."""
    import cv2
    for (a, b), r in zip(capsules_px, radius_px):
        if np.isfinite(a).all() and np.isfinite(b).all() and np.isfinite(r) and r > 0:
            cv2.line(img, tuple(int(v) for v in a), tuple(int(v) for v in b), colour, max(1, int(2 * r)),
                     cv2.LINE_AA)


def paint_markers(img: np.ndarray, blur_px: np.ndarray, visible: np.ndarray, radius_px: np.ndarray,
                  colour) -> None:
    """Composite each visible marker (sub-positions [sample, marker, 2]) over img in place."""
    col = np.asarray(colour, np.float32)
    for m in np.flatnonzero(visible):
        alpha, x0, y0 = marker_alpha(blur_px[:, m], float(radius_px[m]))
        h, w = alpha.shape
        patch = img[y0:y0 + h, x0:x0 + w].astype(np.float32)
        a = alpha[:, :, None]
        img[y0:y0 + h, x0:x0 + w] = np.rint(patch * (1 - a) + col * a).astype(np.uint8)


class FramePainter:
    """Paints frame k of a rendering; holds the background and noise bank."""

    def __init__(self, settings: RenderSettings, truth: RenderTruth, blur_px, capsules, positions_m):
        rng = np.random.default_rng(settings.seed)
        self.settings, self.truth, self.blur = settings, truth, blur_px
        self.bg = background(settings, rng)
        self.noise_pos, self.noise_neg = noise_bank(settings, rng)
        self.rng = rng
        cam = truth.camera
        self.caps_px = np.stack([cam.project(capsules.a_m), cam.project(capsules.b_m)], axis=2)
        mid = (capsules.a_m + capsules.b_m) / 2
        depth = cam.to_camera(mid)[..., 2]
        self.caps_r_px = cam.fx_px * capsules.radius_m[None, :] / depth

    def frame(self, k: int) -> np.ndarray:
        import cv2
        img = self.bg.copy()
        if self.settings.draw_body:
            draw_body(img, self.caps_px[k], self.caps_r_px[k], self.settings.body_bgr)
        paint_markers(img, self.blur[k], ~self.truth.hidden[k], self.truth.radius_px[k], self.settings.marker_bgr)
        j = int(self.rng.integers(0, NOISE_BANK))
        cv2.add(img, self.noise_pos[j], dst=img)
        cv2.subtract(img, self.noise_neg[j], dst=img)
        return img
