"""Sub-pixel marker centres in one frame: threshold (or HSV colour mask), contours, moments.

A blob is kept when its size fits the marker set (diameter range in pixels) and its
shape is a filled ellipse no longer than `max_elongation` (motion blur stretches
markers along their motion). Its centre is the intensity-weighted centroid of the
pixels above the local background plus a fraction of the blob's contrast, computed in
a small window around the blob, which is sub-pixel and insensitive to the threshold.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitfit.errors import InputError


@dataclass(frozen=True)
class DetectSettings:
    threshold: int = 150                 # grey level a marker's core exceeds (bright mode)
    hsv_low: tuple[int, int, int] | None = None    # colour mode: inclusive HSV range (OpenCV H 0-179)
    hsv_high: tuple[int, int, int] | None = None
    min_diameter_px: float = 3.0
    max_diameter_px: float = 45.0
    max_elongation: float = 3.0
    min_fill: float = 0.6                 # blob area / area of its moment ellipse
    weight_fraction: float = 0.25         # weights start this far up from background to peak

    def __post_init__(self):
        if (self.hsv_low is None) != (self.hsv_high is None):
            raise InputError("detection: give both hsv_low and hsv_high, or neither")
        if not 0 < self.min_diameter_px < self.max_diameter_px:
            raise InputError(f"detection: need 0 < min_diameter_px < max_diameter_px, got "
                             f"{self.min_diameter_px}, {self.max_diameter_px}")


def _mask(frame: np.ndarray, gray: np.ndarray, s: DetectSettings) -> np.ndarray:
    import cv2
    if s.hsv_low is not None:
        hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
        return cv2.inRange(hsv, np.array(s.hsv_low, np.uint8), np.array(s.hsv_high, np.uint8))
    return cv2.threshold(gray, s.threshold, 255, cv2.THRESH_BINARY)[1]


def _shape_ok(area: float, mu20: float, mu02: float, mu11: float, s: DetectSettings) -> bool:
    common = np.sqrt(max((mu20 - mu02) ** 2 + 4 * mu11 ** 2, 0.0))
    l1, l2 = (mu20 + mu02 + common) / 2, (mu20 + mu02 - common) / 2
    if l2 <= 0:
        return area <= 2 and s.min_diameter_px <= 2
    ellipse_area = 4 * np.pi * np.sqrt(l1 * l2) / area if area else 0.0
    elong = np.sqrt(l1 / l2)
    return elong <= s.max_elongation and area / max(ellipse_area, 1e-9) >= s.min_fill


def _refine(gray: np.ndarray, x: int, y: int, w: int, h: int, s: DetectSettings):
    """Intensity-weighted centre [x, y] of the blob in its box grown by 3 px, or None."""
    H, W = gray.shape
    x0, y0, x1, y1 = max(x - 3, 0), max(y - 3, 0), min(x + w + 3, W), min(y + h + 3, H)
    patch = gray[y0:y1, x0:x1].astype(np.float32)
    border = np.concatenate([patch[0], patch[-1], patch[:, 0], patch[:, -1]])
    bg = float(np.median(border))
    peak = float(patch.max())
    wts = patch - (bg + s.weight_fraction * (peak - bg))
    np.maximum(wts, 0, out=wts)
    total = float(wts.sum())
    if total <= 0:
        return None
    ys = np.arange(y0, y1, dtype=np.float32)
    xs = np.arange(x0, x1, dtype=np.float32)
    return (float(wts.sum(axis=0) @ xs) / total, float(wts.sum(axis=1) @ ys) / total)


def detect_markers(frame: np.ndarray, settings: DetectSettings = DetectSettings()) -> np.ndarray:
    """[n, 3] rows (x_px, y_px, diameter_px) of accepted blobs in a BGR or grey uint8 frame."""
    import cv2
    if frame is None or frame.dtype != np.uint8 or frame.ndim not in (2, 3):
        raise InputError(f"detection: expected a uint8 image, got {getattr(frame, 'dtype', None)} "
                         f"with shape {getattr(frame, 'shape', None)}")
    gray = frame if frame.ndim == 2 else cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
    mask = _mask(frame, gray, settings)
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    out = []
    a_min = np.pi * (settings.min_diameter_px / 2) ** 2 * 0.5
    a_max = np.pi * (settings.max_diameter_px / 2) ** 2 * 1.5
    for c in contours:
        x, y, w, h = cv2.boundingRect(c)
        if max(w, h) > settings.max_diameter_px * settings.max_elongation or max(w, h) < settings.min_diameter_px - 1:
            continue
        m = cv2.moments(mask[y:y + h, x:x + w], binaryImage=True)
        area = m["m00"]
        if not a_min <= area <= a_max or not _shape_ok(area, m["mu20"], m["mu02"], m["mu11"], settings):
            continue
        centre = _refine(gray if settings.hsv_low is None else mask, x, y, w, h, settings)
        if centre is not None:
            out.append((centre[0], centre[1], 2 * np.sqrt(area / np.pi)))
    return np.array(out, dtype=float).reshape(-1, 3)
