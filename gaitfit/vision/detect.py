"""Sub-pixel marker centres in one frame: threshold (or HSV colour mask), contours, moments.

A blob is kept when its size fits the marker set (diameter range in pixels) and its
shape is a filled ellipse no longer than `max_elongation` (motion blur stretches
markers along their motion). Its centre is the intensity-weighted centroid of the
pixels above the local background plus a fraction of the blob's contrast, computed in
a small window around the blob, which is sub-pixel and insensitive to the threshold.

A marker is lit: its core exceeds both `threshold` and its surroundings (the mean of a
box about twice the largest marker wide, from 8-pixel cell means) by `min_contrast` grey
levels. The second rule keeps the sensor noise of a background that sits near the
threshold (a bright wall or sky: hundreds of one-pixel specks a frame) out of the
candidate list, so the work per frame follows the number of lit blobs, not the noise.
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
    min_contrast: int = 40                # grey levels above the surroundings' mean (0 = threshold only);
    #                                       10 sigma of an 8-bit sensor's noise (~4 levels)

    def __post_init__(self):
        if (self.hsv_low is None) != (self.hsv_high is None):
            raise InputError("detection: give both hsv_low and hsv_high, or neither")
        if not 0 < self.min_diameter_px < self.max_diameter_px:
            raise InputError(f"detection: need 0 < min_diameter_px < max_diameter_px, got "
                             f"{self.min_diameter_px}, {self.max_diameter_px}")


BG_CELL_PX = 8      # the surroundings' mean is taken on a grid of cells this wide (then a box of cells)


def _surroundings(gray: np.ndarray, box_px: int) -> np.ndarray:
    """Mean of a box about box_px wide around each pixel: cell means (cv2.INTER_AREA), a box of cells
    (cv2.blur), back to full size. A tenth of the work of a box filter at full size, and a background
    estimate is smooth anyway."""
    import cv2
    h, w = gray.shape
    ch, cw = max(1, h // BG_CELL_PX), max(1, w // BG_CELL_PX)
    cells = cv2.resize(gray, (cw, ch), interpolation=cv2.INTER_AREA)
    k = 2 * (box_px // (2 * BG_CELL_PX)) + 1
    return cv2.resize(cv2.blur(cells, (k, k)), (w, h), interpolation=cv2.INTER_NEAREST)


def _lit(gray: np.ndarray, s: DetectSettings, box_px: int) -> tuple[np.ndarray, np.ndarray | None]:
    """(mask of pixels above the threshold and min_contrast above their surroundings' mean, that mean or None)."""
    import cv2
    mask = cv2.threshold(gray, s.threshold, 255, cv2.THRESH_BINARY)[1]
    if s.min_contrast <= 0:
        return mask, None
    bg = _surroundings(gray, box_px)
    return cv2.bitwise_and(mask, cv2.compare(gray, cv2.add(bg, s.min_contrast), cv2.CMP_GT)), bg


def _box_px(s: DetectSettings, scale: float = 1.0) -> int:
    return 2 * int(np.ceil(s.max_diameter_px * scale)) + 1


def _mask(frame: np.ndarray, gray: np.ndarray, s: DetectSettings) -> np.ndarray:
    import cv2
    if s.hsv_low is not None:
        hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
        return cv2.inRange(hsv, np.array(s.hsv_low, np.uint8), np.array(s.hsv_high, np.uint8))
    return _lit(gray, s, _box_px(s))[0]


def _shape_ok(area: float, mu20: float, mu02: float, mu11: float, s: DetectSettings) -> bool:
    common = np.sqrt(max((mu20 - mu02) ** 2 + 4 * mu11 ** 2, 0.0))
    l1, l2 = (mu20 + mu02 + common) / 2, (mu20 + mu02 - common) / 2
    if l2 <= 0:
        return area <= 2 and s.min_diameter_px <= 2
    ellipse_area = 4 * np.pi * np.sqrt(l1 * l2) / area if area else 0.0
    elong = np.sqrt(l1 / l2)
    return elong <= s.max_elongation and area / max(ellipse_area, 1e-9) >= s.min_fill


def _weighted_centre(patch: np.ndarray, blob: np.ndarray, s: DetectSettings):
    """Intensity-weighted centre (x, y) in patch coordinates of the blob whose pixels `blob` marks, or None.

    Weights are the excess over bg + weight_fraction (peak - bg), bg the median of the
    window's border, peak the blob's brightest pixel; only the pixels above that level and
    connected to the blob count, so a bright neighbour inside the window (a belt line, another
    blob) cannot pull the centre."""
    import cv2
    border = np.concatenate([patch[0], patch[-1], patch[1:-1, 0], patch[1:-1, -1]])
    bg = float(np.partition(border, border.size // 2)[border.size // 2])
    inside = blob > 0
    if not inside.any():
        return None
    level = bg + s.weight_fraction * (float(patch[inside].max()) - bg)
    wts = cv2.subtract(patch.astype(np.float32), level)
    cv2.max(wts, 0.0, dst=wts)
    above = (wts > 0).view(np.uint8)
    if above[0].any() or above[-1].any() or above[:, 0].any() or above[:, -1].any():   # something reaches in
        n, lab = cv2.connectedComponents(above, connectivity=8)
        if n > 2:
            own = np.zeros(n, bool)
            own[lab[inside]] = True
            own[0] = False
            wts[~own[lab]] = 0.0
    m = cv2.moments(wts)
    if m["m00"] <= 0:
        return None
    return m["m10"] / m["m00"], m["m01"] / m["m00"]


def _refine(gray: np.ndarray, mask: np.ndarray, x: int, y: int, w: int, h: int, s: DetectSettings):
    """Intensity-weighted centre [x, y] of the blob (box x, y, w, h of mask) in its box grown by 3 px, or None."""
    H, W = gray.shape
    x0, y0, x1, y1 = max(x - 3, 0), max(y - 3, 0), min(x + w + 3, W), min(y + h + 3, H)
    blob = np.zeros((y1 - y0, x1 - x0), np.uint8)
    blob[y - y0:y - y0 + h, x - x0:x - x0 + w] = mask
    c = _weighted_centre(gray[y0:y1, x0:x1], blob, s)
    return None if c is None else (x0 + c[0], y0 + c[1])


def _blobs(mask: np.ndarray, source: np.ndarray, s: DetectSettings, x_off: int = 0, y_off: int = 0):
    """Accepted blobs (x, y, diameter) of a binary mask; source holds the intensities for the centres."""
    import cv2
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        return []
    rects = np.array([cv2.boundingRect(c) for c in contours]).reshape(-1, 4)
    side = rects[:, 2:].max(axis=1)
    keep = (side >= s.min_diameter_px - 1) & (side <= s.max_diameter_px * s.max_elongation)
    a_min = np.pi * (s.min_diameter_px / 2) ** 2 * 0.5
    a_max = np.pi * (s.max_diameter_px / 2) ** 2 * 1.5
    out = []
    for x, y, w, h in rects[keep]:
        m = cv2.moments(mask[y:y + h, x:x + w], binaryImage=True)
        area = m["m00"]
        if not a_min <= area <= a_max or not _shape_ok(area, m["mu20"], m["mu02"], m["mu11"], s):
            continue
        centre = _refine(source, mask[y:y + h, x:x + w], int(x + x_off), int(y + y_off), int(w), int(h), s)
        if centre is not None:
            out.append((centre[0], centre[1], 2 * np.sqrt(area / np.pi)))
    return out


def _one_blob(patch: np.ndarray, pm: np.ndarray, s: DetectSettings):
    """(x, y, diameter) in patch coordinates of the single blob of mask pm, or None when rejected."""
    import cv2
    m = cv2.moments(pm, binaryImage=True)
    area = m["m00"]
    a_min = np.pi * (s.min_diameter_px / 2) ** 2 * 0.5
    a_max = np.pi * (s.max_diameter_px / 2) ** 2 * 1.5
    if not a_min <= area <= a_max or not _shape_ok(area, m["mu20"], m["mu02"], m["mu11"], s):
        return None
    c = _weighted_centre(patch, pm, s)
    return None if c is None else (c[0], c[1], 2 * np.sqrt(area / np.pi))


def _coarse_then_fine(gray: np.ndarray, s: DetectSettings):
    """Find candidates on a half-size image, then measure each at full size in its own window.

    The window's mask takes the candidate's level: the threshold, or its surroundings' mean
    plus min_contrast where that is higher (no background specks inside the window)."""
    import cv2
    small = np.ascontiguousarray(gray[:gray.shape[0] // 2 * 2:2, :gray.shape[1] // 2 * 2:2])   # nearest, half size
    mask, bg = _lit(small, s, _box_px(s, 0.5))
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    H, W = gray.shape
    out = []
    for c in contours:
        x, y, w, h = cv2.boundingRect(c)
        if max(w, h) * 2 > s.max_diameter_px * s.max_elongation + 4:
            continue
        x0, y0 = max(2 * x - 3, 0), max(2 * y - 3, 0)
        x1, y1 = min(2 * (x + w) + 3, W), min(2 * (y + h) + 3, H)
        patch = gray[y0:y1, x0:x1]
        level = s.threshold if bg is None else max(s.threshold, int(bg[y + h // 2, x + w // 2]) + s.min_contrast)
        pm = cv2.threshold(patch, level, 255, cv2.THRESH_BINARY)[1]
        bx, by, bw, bh = cv2.boundingRect(pm)
        if bw == 0 or bx == 0 or by == 0 or bx + bw == pm.shape[1] or by + bh == pm.shape[0]:
            out += _blobs(pm, gray, s, x0, y0)      # touches the window: a neighbour may be inside
            continue
        blob = _one_blob(patch, pm, s)
        if blob is not None:
            out.append((blob[0] + x0, blob[1] + y0, blob[2]))
    if len(out) < 2:
        return out
    a = np.array(out)
    d = np.linalg.norm(a[:, None, :2] - a[None, :, :2], axis=2) + np.tril(np.full((len(a),) * 2, np.inf))
    return [tuple(r) for r, dup in zip(a, (d < 1.0).any(axis=0)) if not dup]


def detect_markers(frame: np.ndarray, settings: DetectSettings = DetectSettings()) -> np.ndarray:
    """[n, 3] rows (x_px, y_px, diameter_px) of accepted blobs in a BGR or grey uint8 frame.

    Large grey frames with markers >= 4 px are searched on a half-size copy first (same
    blobs, a quarter of the pixels to scan); colour masks and small frames at full size.
    """
    import cv2
    if frame is None or frame.dtype != np.uint8 or frame.ndim not in (2, 3):
        raise InputError(f"detection: expected a uint8 image, got {getattr(frame, 'dtype', None)} "
                         f"with shape {getattr(frame, 'shape', None)}")
    if settings.hsv_low is not None and frame.ndim != 3:
        raise InputError("detection: colour (HSV) markers need colour frames, got a grey image")
    gray = frame if frame.ndim == 2 else cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
    if settings.hsv_low is None and settings.min_diameter_px >= 3 and gray.shape[1] >= 640:
        out = _coarse_then_fine(gray, settings)
    else:
        mask = _mask(frame, gray, settings)
        out = _blobs(mask, gray if settings.hsv_low is None else mask, settings)
    return np.array(out, dtype=float).reshape(-1, 3)
