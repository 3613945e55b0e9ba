"""The next frame's region from this frame's landmarks, as mediapipe 0.10.14's pose graph makes it.

- PoseLandmarkFiltering (auxiliary landmarks, always on): the two auxiliary points 33 (centre)
  and 34 (scale point), in pixels, each coordinate through a one-euro filter (min_cutoff 0.01,
  beta 10, derivative cutoff 1) whose values are divided by the object scale (the side of the
  unsmoothed region, 2 x the centre-to-scale distance, in pixels). The legacy Python solution
  stamps frame k at (k + 1) x 33333 us whatever the video's rate, so the filter runs on a
  30 Hz clock (ROI_CLOCK_HZ); the first frame after a reset passes through.
- PoseLandmarksToRoi: AlignmentPointsRectsCalculator (centre = point 33, side = 2 x |33 -> 34|,
  rotation = 90 deg - atan2(-(y34 - y33), x34 - x33), normalised to [-pi, pi)) then
  RectTransformationCalculator (square on the long side, x 1.25).
OneEuroFilter as mediapipe/util/filtering/one_euro_filter.cc (alpha = 1 / (1 + tau / te),
tau = 1 / (2 pi cutoff), te = 1 / frequency; cutoff = min_cutoff + beta |d value / dt|).
"""
from __future__ import annotations

import math

import numpy as np

from gaitfit.vision.markerless.blazepose import Roi

NEXT_ROI_SCALE = 1.25
ROI_CLOCK_HZ = 30.0
ROI_TICK_US = 33333
AUX_MIN_CUTOFF = 0.01
AUX_BETA = 10.0
AUX_DERIVATE_CUTOFF = 1.0


def normalize_radians(a: float) -> float:
    return a - 2 * math.pi * math.floor((a + math.pi) / (2 * math.pi))


def alignment_rect(centre_px, scale_px, size_px) -> Roi:
    """AlignmentPointsRectsCalculator (target angle 90 deg) of two points in pixels."""
    (x0, y0), (x1, y1) = centre_px, scale_px
    side = 2.0 * math.hypot(x1 - x0, y1 - y0)
    rot = normalize_radians(math.pi / 2 - math.atan2(-(y1 - y0), x1 - x0))
    w, h = size_px
    return Roi(x0 / w, y0 / h, side / w, side / h, rot)


def expand(roi: Roi, size_px, scale: float = NEXT_ROI_SCALE) -> Roi:
    """RectTransformationCalculator: square on the long side (pixels), then scaled."""
    w, h = size_px
    long_px = max(roi.width * w, roi.height * h)
    return Roi(roi.x_center, roi.y_center, long_px / w * scale, long_px / h * scale, roi.rotation)


class _LowPass:
    def __init__(self):
        self.raw = None
        self.stored = None

    def apply(self, value: float, alpha: float) -> float:
        out = value if self.stored is None else alpha * value + (1 - alpha) * self.stored
        self.raw, self.stored = value, out
        return out


class OneEuro:
    """mediapipe's OneEuroFilter for one value; time in integer microseconds."""

    def __init__(self, min_cutoff=AUX_MIN_CUTOFF, beta=AUX_BETA, d_cutoff=AUX_DERIVATE_CUTOFF,
                 frequency_hz=ROI_CLOCK_HZ):
        self.min_cutoff, self.beta, self.d_cutoff, self.frequency = min_cutoff, beta, d_cutoff, frequency_hz
        self.x, self.dx = _LowPass(), _LowPass()
        self.last_us = 0

    def _alpha(self, cutoff: float) -> float:
        te = 1.0 / self.frequency
        tau = 1.0 / (2 * math.pi * cutoff)
        return 1.0 / (1.0 + tau / te)

    def apply(self, t_us: int, value_scale: float, value: float) -> float:
        if self.last_us >= t_us:
            return value
        if self.last_us != 0 and t_us != 0:
            self.frequency = 1.0 / ((t_us - self.last_us) * 1e-6)
        self.last_us = t_us
        dvalue = 0.0 if self.x.raw is None else (value - self.x.raw) * value_scale * self.frequency
        edvalue = self.dx.apply(dvalue, self._alpha(self.d_cutoff))
        cutoff = self.min_cutoff + self.beta * abs(edvalue)
        return self.x.apply(value, self._alpha(cutoff))


class RoiFromLandmarks:
    """Smooths the auxiliary points frame by frame and gives the next region; reset() when the pose is lost."""

    def __init__(self, size_px):
        self.size = size_px
        self.tick = 0
        self.reset()

    def reset(self):
        self.filters = [OneEuro() for _ in range(4)]

    def next_roi(self, aux: np.ndarray) -> Roi:
        """aux [2, >=2] normalised (points 33, 34) of this frame -> the region for the next frame."""
        self.tick += 1
        w, h = self.size
        px = [(float(aux[0, 0]) * w, float(aux[0, 1]) * h), (float(aux[1, 0]) * w, float(aux[1, 1]) * h)]
        raw = alignment_rect(px[0], px[1], self.size)
        scale = 1.0 / ((raw.width * w + raw.height * h) / 2.0)
        t_us = self.tick * ROI_TICK_US
        vals = [px[0][0], px[0][1], px[1][0], px[1][1]]
        sm = [f.apply(t_us, scale, v) for f, v in zip(self.filters, vals)]
        return expand(alignment_rect((sm[0], sm[1]), (sm[2], sm[3]), self.size), self.size)
