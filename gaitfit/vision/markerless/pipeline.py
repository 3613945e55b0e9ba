"""A whole video through the BlazePose tracker: motion box, tracking, leg identity, MarkerTracks.

- `motion_box`: where the first MOTION_S seconds change (grey difference of consecutive frames
  at quarter size above MOTION_GREY, in at least MOTION_SHARE of the frame pairs), padded by a
  quarter of its size: the search's start on a treadmill, where the runner is what moves.
- `track_markerless`: frames decoded in a second thread (cv2 releases the GIL), the
  PoseTracker per frame, then `resolve_legs`. Frame times from the container's timestamps
  when they are not regular (variable frame rate), else frame / fps.
- `markerless_tracks`: the `markerless` landmark set (configs/markersets/video_markerless.toml)
  as MarkerTracks: pixels, plane metres with a calibration, gaps where the leg identity was
  ambiguous or the visibility low.
"""
from __future__ import annotations

import queue
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from gaitfit.errors import InputError
from gaitfit.model.tracks import MarkerTracks
from gaitfit.vision.markerless.blazepose import DEFAULT_MODEL, LandmarkModel
from gaitfit.vision.markerless.legs import MIN_VISIBILITY, LegResolution, resolve_legs
from gaitfit.vision.markerless.tracker import PoseTracker

MOTION_S = 2.0
MOTION_GREY = 15
MOTION_SHARE = 0.05
SHOULDERS = (11, 12)              # L, R
NAMES = ("L.Shoulder", "R.Shoulder", "L.Hip", "R.Hip", "L.Knee", "R.Knee", "L.Ankle", "R.Ankle",
         "L.Heel", "R.Heel", "L.Foot.Index", "R.Foot.Index")
LEG_NAMES = ("Hip", "Knee", "Ankle", "Heel", "Foot.Index")
HIP_ANKLE_PER_ROI = 0.35          # hip-to-ankle length / region side (0.34 on the shipped clip, full model)
SAME_PLACE = 0.75                 # x region side: a pose found again within this of the last one is the same person
SAME_SIZE = 1.5                   # ... and with a region side within this ratio
VFR_TOLERANCE = 0.25              # x frame interval: container timestamps further from k / fps = variable rate


@dataclass(frozen=True)
class MarkerlessResult:
    """pixels [frame, 33, 2], visibility [frame, 33] (NaN = no pose), pose flag [frame], regions [frame, 5]."""
    pixels: np.ndarray
    visibility: np.ndarray
    pose_flag: np.ndarray
    rois: np.ndarray
    searched: np.ndarray
    times_s: np.ndarray
    fps: float
    size_px: tuple[int, int]
    model: str
    elapsed_s: float
    source: str
    frames_in_header: int = 0
    legs: LegResolution | None = None
    notes: list = field(default_factory=list)


def _decoded(reader, limit=None, depth: int = 4):
    """(frame, container time ms) from a background thread; stops cleanly when the consumer stops."""
    q: queue.Queue = queue.Queue(maxsize=depth)
    stop, done = threading.Event(), object()

    def work():
        try:
            for k, f in enumerate(reader):
                item = (f, float(reader.cap.get(0)))      # cv2.CAP_PROP_POS_MSEC == 0
                while not stop.is_set():
                    try:
                        q.put(item, timeout=0.1)
                        break
                    except queue.Full:
                        continue
                if stop.is_set() or (limit is not None and k + 1 >= limit):
                    return
        finally:
            q.put(done)
    th = threading.Thread(target=work, daemon=True)
    th.start()
    try:
        while (item := q.get()) is not done:
            yield item
    finally:
        stop.set()
        while th.is_alive():
            try:
                q.get(timeout=0.1)
            except queue.Empty:
                pass


def motion_box(path, seconds: float = MOTION_S):
    """(x, y, w, h) pixels of what moves in the first seconds, or None when nothing does."""
    import cv2

    from gaitfit.vision.video import VideoReader
    with VideoReader(path) as r:
        n = max(2, int(round(seconds * r.fps)))
        prev, count, pairs = None, None, 0
        for k, frame in enumerate(r):
            g = cv2.resize(cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY), None, fx=0.25, fy=0.25,
                           interpolation=cv2.INTER_AREA).astype(np.int16)
            if prev is not None:
                moved = np.abs(g - prev) > MOTION_GREY
                count = moved.astype(np.int32) if count is None else count + moved
                pairs += 1
            prev = g
            if k + 1 >= n:
                break
    if count is None:
        return None
    ys, xs = np.nonzero(count >= max(1, MOTION_SHARE * pairs))
    if xs.size < 20:
        return None
    x0, x1 = np.percentile(xs, [1, 99]) * 4
    y0, y1 = np.percentile(ys, [1, 99]) * 4
    w, h = x1 - x0, y1 - y0
    return (x0 - w / 4, y0 - h / 4, w * 1.5, h * 1.5)


def frame_times(ms: np.ndarray, fps: float) -> tuple[np.ndarray, bool]:
    """Frame times: k / fps, or the container's timestamps when they are irregular (variable frame rate)."""
    k = np.arange(ms.size)
    t = ms / 1000.0
    if ms.size < 3 or not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0):
        return k / fps, False
    dev = np.abs((t - t[0]) - k / fps)
    if dev.max() > VFR_TOLERANCE / fps:
        return t - t[0], True
    return k / fps, False


def _frames_to_arrays(rows, size):
    n = len(rows)
    pix, vis = np.full((n, 33, 2), np.nan), np.full((n, 33), np.nan)
    flag, rois, searched = np.zeros(n), np.full((n, 5), np.nan), np.zeros(n, bool)
    for k, r in enumerate(rows):
        flag[k], searched[k] = r.pose_flag, r.searched
        if r.roi is not None:
            rois[k] = r.roi.as_array()
        if r.landmarks is not None:
            pix[k] = r.landmarks[:, :2] * np.array(size)
            vis[k] = np.minimum(r.landmarks[:, 3], r.landmarks[:, 4])
    return pix, vis, flag, rois, searched


def track_markerless(path, *, model: str = DEFAULT_MODEL, roi_box=None, progress=None,
                     max_frames: int | None = None) -> MarkerlessResult:
    """Track one person through a video with BlazePose (see module docstring)."""
    import cv2

    from gaitfit.vision.video import VideoReader
    t0 = time.perf_counter()
    net = LandmarkModel(model)
    box = None if roi_box is not None else motion_box(path)
    rows, stamps = [], []
    with VideoReader(path) as reader:
        size = (reader.width_px, reader.height_px)
        tracker = PoseTracker(net, size, start_box=roi_box, motion_box=box)
        for k, (frame, ms) in enumerate(_decoded(reader, max_frames)):
            rows.append(tracker.step(cv2.cvtColor(frame, cv2.COLOR_BGR2RGB)))
            stamps.append(ms)
            if progress is not None and k % 30 == 0:
                dt = time.perf_counter() - t0
                progress(k + 1, (k + 1) / dt if dt > 0 else 0.0, sum(r.landmarks is None for r in rows))
        fps, expected = reader.fps, reader.frame_count
    if not rows:
        raise InputError(f"{path}: the video has no decodable frames (header says {expected})")
    pix, vis, flag, rois, searched = _frames_to_arrays(rows, size)
    times, vfr = frame_times(np.array(stamps), fps)
    notes = _notes(path, size, box, roi_box, flag, vfr)
    notes += keep_one_person(pix, vis, rois, size)
    legs = resolve_legs(pix, np.nan_to_num(vis, nan=0.0), scale_px=_body_scale(pix, vis, rois, size))
    return MarkerlessResult(pixels=pix, visibility=vis, pose_flag=flag, rois=rois, searched=searched,
                            times_s=times, fps=fps, size_px=size, model=model,
                            elapsed_s=time.perf_counter() - t0, source=str(path),
                            frames_in_header=expected if max_frames is None else 0, legs=legs, notes=notes)


def _same(a: np.ndarray, b: np.ndarray, size) -> bool:
    """Two regions (normalised rows) of one person: near each other and of a similar size."""
    w, h = size
    side_a, side_b = a[2] * w, b[2] * w
    d = np.hypot((a[0] - b[0]) * w, (a[1] - b[1]) * h)
    return d < SAME_PLACE * max(side_a, side_b) and 1 / SAME_SIZE < side_a / side_b < SAME_SIZE


def identities(found: np.ndarray, rois: np.ndarray, size) -> np.ndarray:
    """Per frame, which person (0, 1, ...; -1 = no pose): a stretch found after a loss joins the person
    whose last region it continues, else it is a new one."""
    who = np.full(found.size, -1)
    last: list[np.ndarray] = []
    cur = -1
    for k in np.flatnonzero(found):
        if k == 0 or not found[k - 1]:
            cur = next((i for i, r in enumerate(last) if _same(rois[k], r, size)), len(last))
            if cur == len(last):
                last.append(rois[k])
        who[k] = cur
        last[cur] = rois[k]
    return who


def keep_one_person(pix, vis, rois, size) -> list[str]:
    """One runner per clip: the person seen in most frames is kept, other people's frames become gaps (in place)."""
    found = np.isfinite(pix[:, 0, 0])
    who = identities(found, rois, size)
    if who.max() < 1:
        return []
    keep = np.bincount(who[who >= 0]).argmax()
    other = (who >= 0) & (who != keep)
    pix[other], vis[other] = np.nan, np.nan
    frames = np.flatnonzero(other)
    return [f"a pose found elsewhere in {frames.size} frames ({frames[0]}-{frames[-1]}; another person?) "
            f"left as gaps: the runner is the one seen in most frames"]


def _notes(path, size, box, roi_box, flag, vfr) -> list[str]:
    notes = []
    if roi_box is None and box is None:
        notes.append(f"{path}: nothing moves in the first {MOTION_S:g} s; the search ran on the last region only")
    if size[1] > size[0]:
        notes.append(f"{path}: portrait video ({size[0]}x{size[1]}): the runner must stand upright in the picture")
    if vfr:
        notes.append(f"{path}: variable frame rate: frame times from the file's timestamps, not frame / fps")
    found = flag >= 0.5
    if not found.any():
        raise InputError(f"{path}: no person found in any of its {flag.size} frames (the landmark model's pose "
                         f"flag stayed below 0.5); give --roi X,Y,W,H around the runner if there is one")
    if found.mean() < 0.9:
        notes.append(f"{path}: the pose was found in {100 * found.mean():.0f}% of the frames; the rest are gaps")
    return notes


def _body_scale(pix, vis, rois, size) -> float | None:
    """Hip-to-ankle length in pixels: measured where both are well seen in 10+ frames, else
    HIP_ANKLE_PER_ROI x the median region side (the region is ~2.9 hip-to-ankle lengths across)."""
    from gaitfit.vision.markerless.legs import body_scale, leg_points
    legs = leg_points(pix, np.nan_to_num(vis, nan=0.0))
    n = np.isfinite(np.linalg.norm(legs[:, :, 0] - legs[:, :, 2], axis=-1)).sum()
    if n >= 10:
        return body_scale(legs)
    side = rois[:, 2] * size[0]
    return HIP_ANKLE_PER_ROI * float(np.nanmedian(side)) if np.isfinite(side).any() else None


def markerless_pixels(result: MarkerlessResult) -> np.ndarray:
    """[frame, 12, 2] pixels of the `markerless` set (NAMES order), NaN = gap."""
    legs = result.legs.legs_px                               # [frame, 2 (L, R), 5, 2]
    out = np.full((result.pixels.shape[0], len(NAMES), 2), np.nan)
    for s, idx in enumerate(SHOULDERS):
        seen = np.nan_to_num(result.visibility[:, idx], nan=0.0) >= MIN_VISIBILITY
        out[seen, s] = result.pixels[seen, idx]
    for j in range(len(LEG_NAMES)):
        out[:, 2 + 2 * j] = legs[:, 0, j]
        out[:, 3 + 2 * j] = legs[:, 1, j]
    return out


def markerless_tracks(result: MarkerlessResult, calibration=None, depths_m=None):
    """MarkerTracks of the `markerless` set: pixels, plane metres via the calibration (else NaN)."""
    from gaitfit.vision.landmarks import pixels_to_planes
    pix = markerless_pixels(result)
    metric = calibration is not None and calibration.plane_h is not None
    depths = np.zeros(len(NAMES)) if depths_m is None else np.asarray(depths_m, float)
    pos = pixels_to_planes(calibration, pix, depths) if metric else np.full(pix.shape, np.nan)
    gaps = [int(k) for k in np.flatnonzero(result.legs.gaps)]
    meta = {"metric": metric, "flagged_frames": gaps, "markerless_model": result.model,
            "frames_in_header": result.frames_in_header}
    return MarkerTracks(times_s=result.times_s, positions_m=pos, names=NAMES, rate_hz=result.fps,
                        source=result.source, pixels=pix, meta=meta)
