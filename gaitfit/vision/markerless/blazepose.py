"""BlazePose landmark model through cv2.dnn, with mediapipe 0.10.14's pre- and post-processing.

Reproduces the legacy pose graph's `PoseLandmarkByRoiCpu` (mediapipe 0.10.14):
- ImageToTensorCalculator (256x256, keep_aspect_ratio, float range [0, 1], border mode
  unspecified = replicate) with its OpenCV converter: the region's four corners
  (cv::RotatedRect::points, float32) mapped onto the tensor's corners (0, 256) (0, 0) (256, 0)
  (256, 256) by getPerspectiveTransform and sampled by warpPerspective (bilinear, uint8 RGB),
  then scaled by 1/255; NCHW for cv2.dnn. OpenCV 5 changed both the corner arithmetic and
  warpPerspective's sampling, so both are replayed here as OpenCV 4 does them (box_points,
  _warp_maps): with OpenCV 5's own calls the landmarks moved by up to 8 px (p95 0.5 px).
- TensorsToLandmarksCalculator: 39 points x (x, y, z, visibility, presence) in tensor pixels,
  divided by 256; sigmoid on visibility and presence. The pose flag is the model's own
  probability (threshold 0.5).
- RefineLandmarksFromHeatmapCalculator (kernel 9, min_confidence_to_refine 0.5): x, y replaced
  by the sigmoid-weighted mean cell of the 9x9 window of the 64x64 heatmap around
  int(x * 64), int(y * 64) (C++ truncation), when the window's peak >= 0.5.
- LandmarkLetterboxRemovalCalculator and LandmarkProjectionCalculator: back to the image,
  normalised: p = centre + R(rotation) (u - 0.5, v - 0.5) * (width, height).
Coordinates are mediapipe's normalised image coordinates (x * width_px gives OpenCV pixels,
pixel centres at integers). The region is `Roi` (normalised centre, size, rotation in radians,
as mediapipe's NormalizedRect).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError

INPUT_PX = 256
HEATMAP_PX = 64
N_POINTS = 39              # 33 body landmarks + 6 auxiliary (33, 34: the region's centre and scale points)
N_BODY = 33
REFINE_KERNEL = 9          # mediapipe 0.10.14's default (later sources use 7)
REFINE_MIN_CONFIDENCE = 0.5
POSE_FLAG_MIN = 0.5
MODELS_DIR = Path(__file__).parent / "models"
MODEL_FILES = {"full": "pose_landmark_full.tflite", "lite": "pose_landmark_lite.tflite"}
DEFAULT_MODEL = "full"


@dataclass(frozen=True)
class Roi:
    """A rotated region, normalised to the image like mediapipe's NormalizedRect (rotation in radians)."""
    x_center: float
    y_center: float
    width: float
    height: float
    rotation: float = 0.0

    def as_array(self) -> np.ndarray:
        return np.array([self.x_center, self.y_center, self.width, self.height, self.rotation])

    def pixels(self, size_px: tuple[int, int]) -> tuple[float, float, float, float]:
        """(centre x, centre y, width, height) in pixels."""
        w, h = size_px
        return self.x_center * w, self.y_center * h, self.width * w, self.height * h


@dataclass(frozen=True)
class Landmarks:
    """One frame's model output: points [39, 5] = (x, y normalised, z, visibility, presence), pose flag."""
    points: np.ndarray
    pose_flag: float

    @property
    def found(self) -> bool:
        return self.pose_flag >= POSE_FLAG_MIN


def model_path(model: str) -> Path:
    if model not in MODEL_FILES:
        raise InputError(f"--model {model!r}: expected one of {sorted(MODEL_FILES)}")
    return MODELS_DIR / MODEL_FILES[model]


class LandmarkModel:
    """The landmark network (cv2.dnn, one thread unless told) with mediapipe's crop and decode."""

    def __init__(self, model: str = DEFAULT_MODEL):
        import cv2
        self.name = model
        self.net = cv2.dnn.readNetFromTFLite(str(model_path(model)))
        self.outputs = self.net.getUnconnectedOutLayersNames()

    def infer(self, blob: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
        """(raw landmarks [195], pose flag, heatmap [39, 64, 64]) of one (1, 3, 256, 256) tensor."""
        self.net.setInput(blob)
        raw, flag, _seg, heat, _world = self.net.forward(self.outputs)
        return raw.reshape(-1), float(flag.reshape(-1)[0]), heat.reshape(N_POINTS, HEATMAP_PX, HEATMAP_PX)

    def run(self, frame_rgb: np.ndarray, roi: Roi) -> Landmarks:
        """The landmarks of one RGB uint8 frame inside `roi`."""
        blob, pad = crop(frame_rgb, roi)
        raw, flag, heat = self.infer(blob)
        size = (frame_rgb.shape[1], frame_rgb.shape[0])
        return Landmarks(points=decode(raw, heat, roi, pad, size), pose_flag=flag)


def padded(roi: Roi, size_px) -> tuple[Roi, tuple[float, float]]:
    """mediapipe's PadRoi for a square tensor: the region widened to square, and the (x, y) padding."""
    _, _, w, h = roi.pixels(size_px)
    if w <= 0 or h <= 0:
        raise InputError(f"region of interest of size {w:.1f}x{h:.1f} px: expected a positive size")
    if h / w < 1.0:
        return Roi(roi.x_center, roi.y_center, roi.width, w / size_px[1], roi.rotation), (0.0, (1 - h / w) / 2)
    return Roi(roi.x_center, roi.y_center, h / size_px[0], roi.height, roi.rotation), ((1 - w / h) / 2, 0.0)


def box_points(roi: Roi, size_px) -> np.ndarray:
    """[4, 2] float32 corners as mediapipe's cv::RotatedRect(centre, size, rotation * 180.f / M_PI).points().

    OpenCV 4's RotatedRect::points in single precision, replayed operation by operation in
    float32 (OpenCV 5's differs in the last bits, which moves the crop's sampling grid)."""
    f = np.float32
    w_img, h_img = f(size_px[0]), f(size_px[1])
    cx, cy = f(roi.x_center) * w_img, f(roi.y_center) * h_img
    sw, sh = f(roi.width) * w_img, f(roi.height) * h_img
    angle_deg = f(float(f(roi.rotation) * f(180.0)) / np.pi)
    rad = float(angle_deg) * np.pi / 180.0
    b, a = f(np.cos(rad)) * f(0.5), f(np.sin(rad)) * f(0.5)
    p0 = (cx - a * sh - b * sw, cy + b * sh - a * sw)
    p1 = (cx + a * sh - b * sw, cy - b * sh - a * sw)
    two = f(2.0)
    return np.array([p0, p1, (two * cx - p0[0], two * cy - p0[1]), (two * cx - p1[0], two * cy - p1[1])],
                    dtype=np.float32)


def _warp_maps(m: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """OpenCV 4's warpPerspective sampling grid for uint8 bilinear: integer source pixels and 1/32 fractions.

    The inverse map, evaluated in double per 64-column block as WarpPerspectiveInvoker does,
    rounded to 1/32 pixel (INTER_BITS = 5); cv2.remap with these fixed-point maps then blends
    with OpenCV's integer bilinear weights."""
    import cv2
    mi = cv2.invert(m.astype(np.float64), flags=cv2.DECOMP_LU)[1].reshape(-1)
    ys = np.arange(n, dtype=np.float64)[:, None]
    xs = np.arange(n)
    xb = ((xs // 64) * 64).astype(np.float64)[None, :]
    x1 = (xs - (xs // 64) * 64).astype(np.float64)
    x0 = mi[0] * xb + mi[1] * ys + mi[2]
    y0 = mi[3] * xb + mi[4] * ys + mi[5]
    w = mi[6] * xb + mi[7] * ys + mi[8] + mi[6] * x1
    scale = np.where(w != 0, 32.0 / np.where(w != 0, w, 1.0), 0.0)
    fx = np.rint(np.clip((x0 + mi[0] * x1) * scale, -2.0**31, 2.0**31 - 1)).astype(np.int64)
    fy = np.rint(np.clip((y0 + mi[3] * x1) * scale, -2.0**31, 2.0**31 - 1)).astype(np.int64)
    xy = np.stack([np.clip(fx >> 5, -32768, 32767), np.clip(fy >> 5, -32768, 32767)], axis=-1).astype(np.int16)
    return xy, ((fy & 31) * 32 + (fx & 31)).astype(np.uint16)


def crop(frame_rgb: np.ndarray, roi: Roi) -> tuple[np.ndarray, tuple[float, float]]:
    """(NCHW float32 tensor [1, 3, 256, 256] in [0, 1], letterbox padding) as ImageToTensorCalculator."""
    import cv2
    size = (frame_rgb.shape[1], frame_rgb.shape[0])
    big, pad = padded(roi, size)
    n = float(INPUT_PX)
    dst = np.array([[0, n], [0, 0], [n, 0], [n, n]], dtype=np.float32)
    m = cv2.getPerspectiveTransform(box_points(big, size), dst)
    xy, frac = _warp_maps(m, INPUT_PX)
    img = cv2.remap(frame_rgb, xy, frac, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    t = img.astype(np.float32) * np.float32(1.0 / 255.0)
    return np.ascontiguousarray(t.transpose(2, 0, 1)[None]), pad


def _sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x))


def refine_from_heatmap(xy: np.ndarray, heat: np.ndarray) -> np.ndarray:
    """RefineLandmarksFromHeatmapCalculator: xy [n, 2] normalised to the tensor; heat [n, 64, 64] raw."""
    out = xy.copy()
    half = (REFINE_KERNEL - 1) // 2
    for i in range(xy.shape[0]):
        col, row = int(xy[i, 0] * HEATMAP_PX), int(xy[i, 1] * HEATMAP_PX)    # truncation toward zero, as C++
        if col < 0 or col >= HEATMAP_PX or row < 0 or row >= HEATMAP_PX:
            continue
        r0, r1 = max(0, row - half), min(HEATMAP_PX, row + half + 1)
        c0, c1 = max(0, col - half), min(HEATMAP_PX, col + half + 1)
        conf = _sigmoid(heat[i, r0:r1, c0:c1].astype(np.float64))
        total = conf.sum()
        if conf.max() >= REFINE_MIN_CONFIDENCE and total > 0:
            out[i, 0] = (conf.sum(axis=0) @ np.arange(c0, c1)) / HEATMAP_PX / total
            out[i, 1] = (conf.sum(axis=1) @ np.arange(r0, r1)) / HEATMAP_PX / total
    return out


def decode(raw: np.ndarray, heat: np.ndarray, roi: Roi, pad, size_px) -> np.ndarray:
    """[39, 5] landmarks (x, y normalised to the image, z, visibility, presence) of the model's outputs."""
    p = raw.reshape(N_POINTS, 5).astype(np.float64)
    xy = refine_from_heatmap(p[:, :2] / INPUT_PX, heat)
    px, py = pad
    u = (xy[:, 0] - px) / (1 - 2 * px) - 0.5
    v = (xy[:, 1] - py) / (1 - 2 * py) - 0.5
    c, s = np.cos(roi.rotation), np.sin(roi.rotation)
    out = np.empty((N_POINTS, 5))
    out[:, 0] = (c * u - s * v) * roi.width + roi.x_center
    out[:, 1] = (s * u + c * v) * roi.height + roi.y_center
    out[:, 2] = p[:, 2] / INPUT_PX / (1 - 2 * px) * roi.width
    out[:, 3] = _sigmoid(p[:, 3])
    out[:, 4] = _sigmoid(p[:, 4])
    return out
