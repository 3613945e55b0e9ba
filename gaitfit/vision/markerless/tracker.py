"""Frame-to-frame BlazePose tracking: the region from the previous landmarks, and where to start.

mediapipe starts (and restarts, when the landmark model's pose flag drops below 0.5) from its
person detector, which cv2.dnn cannot load. Here the first region comes from, in order:
- the user's box (`--roi X,Y,W,H`, pixels): a square of side 1.25 x the box's long side on its
  centre, upright;
- otherwise a search: when restarting, the last region (as it was, and 1.3 x larger, upright),
  so that the same person is found again; then upright squares on the motion box (where
  consecutive frames differ, `motion_box`) at a few sizes and shifts. Each candidate is scored
  by the landmark model's own pose flag and the best one above 0.5 is kept.
Then every frame's region is the previous frame's `RoiFromLandmarks` (mediapipe's rule). A
found pose whose region is pushed twice (re-cropped on its own landmarks' region) before the
first frame's landmarks are kept, so that a rough start box does not cost the first frames.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitfit.vision.markerless.blazepose import N_BODY, Landmarks, LandmarkModel, Roi
from gaitfit.vision.markerless.roi import RoiFromLandmarks, expand, alignment_rect

BOX_SCALE = 1.25                       # user's box -> region side
SEARCH_SIDES = (0.35, 0.5, 0.7, 1.0)   # x the motion box's long side (the box may hold more than the runner)
SETTLE_PASSES = 4
SETTLED = 0.1                          # a search's region has settled when its side changes less than this
SETTLED_MAX = 0.25                     # ... and is refused when the last pass still changed it more than this


@dataclass(frozen=True)
class FrameResult:
    """One frame: landmarks [33, 5] normalised (None if no pose), the region used, the pose flag, searched?"""
    landmarks: np.ndarray | None
    roi: Roi | None
    pose_flag: float
    searched: bool


def box_roi(box_px, size_px, scale: float = BOX_SCALE) -> Roi:
    """An upright square region on a pixel box (x, y, w, h)."""
    x, y, w, h = box_px
    side = max(w, h) * scale
    return Roi((x + w / 2) / size_px[0], (y + h / 2) / size_px[1], side / size_px[0], side / size_px[1], 0.0)


def _grid(lo: float, hi: float, side: float) -> np.ndarray:
    """Centres of windows of `side` stepping by half a side over [lo, hi] (one in the middle if it does not fit)."""
    if hi - lo <= side:
        return np.array([(lo + hi) / 2])
    n = int(np.ceil((hi - lo - side) / (side / 2))) + 1
    return np.linspace(lo + side / 2, hi - side / 2, n)


def search_rois(box_px, size_px, last: Roi | None = None) -> list[Roi]:
    """Candidate regions: the last region (as it was, and larger), else upright squares tiling the motion box
    at a few sizes (SEARCH_SIDES x its long side, stepping by half a side)."""
    out = [] if last is None else [last, Roi(last.x_center, last.y_center, last.width * 1.3, last.height * 1.3, 0.0)]
    if box_px is None:
        return out
    x, y, w, h = box_px
    for k in SEARCH_SIDES:
        side = max(w, h) * k
        for cy in _grid(y, y + h, side):
            for cx in _grid(x, x + w, side):
                out.append(Roi(cx / size_px[0], cy / size_px[1], side / size_px[0], side / size_px[1], 0.0))
    return out


def _roi_of(lm: Landmarks, size_px) -> Roi:
    """The region these landmarks give without smoothing (for settling a search's start)."""
    w, h = size_px
    a, b = lm.points[N_BODY], lm.points[N_BODY + 1]
    return expand(alignment_rect((a[0] * w, a[1] * h), (b[0] * w, b[1] * h), size_px), size_px)


class PoseTracker:
    """Tracks one person through frames; `step(frame_rgb)` -> FrameResult."""

    def __init__(self, model: LandmarkModel, size_px, *, start_box=None, motion_box=None, start_roi: Roi | None = None):
        self.model, self.size = model, size_px
        self.start_box, self.motion_box = start_box, motion_box
        self.next = start_roi if start_roi is not None else (
            box_roi(start_box, size_px) if start_box is not None else None)
        self.last: Roi | None = None
        self.smoother = RoiFromLandmarks(size_px)

    def _best(self, frame_rgb, rois) -> tuple[Landmarks | None, Roi | None]:
        best, best_roi = None, None
        for roi in rois:
            lm = self.model.run(frame_rgb, roi)
            if lm.found and (best is None or lm.pose_flag > best.pose_flag):
                best, best_roi = lm, roi
        return best, best_roi

    def _search(self, frame_rgb) -> tuple[Landmarks | None, Roi | None]:
        """The last region first (the same person), then the motion box; the best candidate settled."""
        for rois in (search_rois(None, self.size, self.last), search_rois(self.motion_box, self.size)):
            best, roi = self._best(frame_rgb, rois)
            if best is not None:
                lm, roi = self._settle(frame_rgb, best, roi)
                if lm is not None:
                    return lm, roi
        return None, None

    def _settle(self, frame_rgb, lm: Landmarks, roi: Roi) -> tuple[Landmarks | None, Roi | None]:
        """Re-crop on the pose's own region until its side settles; None when it does not (a poor start)."""
        change = np.inf
        for _ in range(SETTLE_PASSES):
            r = _roi_of(lm, self.size)
            again = self.model.run(frame_rgb, r)
            if not again.found:
                return None, None
            change = abs(r.width / roi.width - 1)
            lm, roi = again, r
            if change < SETTLED:
                break
        return (lm, roi) if change < SETTLED_MAX else (None, None)

    def step(self, frame_rgb: np.ndarray) -> FrameResult:
        if getattr(self, "_lost", False):
            self._lost = False
            self.smoother.tick += 1
            return FrameResult(None, None, 0.0, False)
        searched = self.next is None
        if searched:
            lm, roi = self._search(frame_rgb)
        else:
            roi = self.next
            lm = self.model.run(frame_rgb, roi)
            if not lm.found and self.last is None:          # the user's box: settle as a search would
                lm, roi = self._search(frame_rgb)
            elif lm.found and self.last is None and self.start_box is not None:
                lm, roi = self._settle(frame_rgb, lm, roi)
                if lm is None:
                    lm, roi = self._search(frame_rgb)
        if lm is None or not lm.found:
            self.next = None
            self.smoother.reset()
            self.smoother.tick += 1
            return FrameResult(None, roi, 0.0 if lm is None else lm.pose_flag, searched)
        self.last = roi
        self.next = self.smoother.next_roi(lm.points[N_BODY:N_BODY + 2])
        return FrameResult(lm.points[:N_BODY], roi, lm.pose_flag, searched)

    def restart(self, roi: Roi | None) -> None:
        """Start the next frame on `roi` (as mediapipe's detector would), or have it find nothing (None)."""
        self.smoother.reset()
        self.next = roi
        self.last = None
        self._lost = roi is None

    def step_with(self, frame_rgb: np.ndarray, roi: Roi) -> FrameResult:
        """One frame on a given region (reference tests: mediapipe's own region fed in)."""
        lm = self.model.run(frame_rgb, roi)
        return FrameResult(lm.points[:N_BODY] if lm.found else None, roi, lm.pose_flag, False)
