"""Run detection and tracking over a whole video: decoding in a second thread, one progress callback."""
from __future__ import annotations

import queue
import threading
import time
from contextlib import closing
from dataclasses import dataclass

import numpy as np

from gaitfit.errors import InputError
from gaitfit.vision.detect import DetectSettings, detect_markers
from gaitfit.vision.gaps import fill_gaps
from gaitfit.vision.track import Tracker, TrackSettings
from gaitfit.vision.video import VideoReader
from gaitfit.model.tracks import MarkerTracks

EXTRAPOLATE_S = 0.25      # a lost marker without a seen group member is searched for this long
PROGRESS_EVERY = 100      # frames between progress calls


@dataclass(frozen=True)
class VideoTrackResult:
    """pixels [frame, marker, 2] (NaN = not seen), filled [frame, marker], with the run's statistics."""
    pixels: np.ndarray
    filled: np.ndarray
    names: tuple[str, ...]
    fps: float
    n_detections: np.ndarray
    flagged_frames: tuple[int, ...]
    repaired: int
    elapsed_s: float
    source: str
    frames_in_header: int = 0

    @property
    def truncated(self) -> bool:
        """The file decoded to fewer frames than its header promises (cut short)."""
        return self.frames_in_header > self.pixels.shape[0]


def _decoded(reader: VideoReader, depth: int = 8):
    """Frames from a background thread (cv2 releases the GIL while decoding, so decoding overlaps
    detection and tracking). At most `depth` frames wait in the queue: memory stays flat in the
    video's length. Closing the generator (use contextlib.closing: an error or Ctrl-C in the
    consumer) stops and joins the thread; an error in the reader is raised in the consumer."""
    q: queue.Queue = queue.Queue(maxsize=depth)
    done = object()
    stop = threading.Event()
    failed: list[BaseException] = []

    def put(item) -> bool:
        while not stop.is_set():
            try:
                q.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def work():
        try:
            for f in reader:
                if not put(f):
                    return
        except BaseException as exc:       # handed to the consumer, raised there
            failed.append(exc)
        finally:
            put(done)
    th = threading.Thread(target=work, name="gaitfit-decode", daemon=True)
    th.start()
    try:
        while (item := q.get()) is not done:
            yield item
        if failed:
            raise failed[0]
    finally:
        stop.set()
        th.join()


def _track_backward(pixels, dets, forward: Tracker, labels, settings: TrackSettings, max_extra: int) -> None:
    """Fill the frames before the first label by tracking backward from it (in place, NaN only)."""
    f0 = min(labels) if labels else 0
    if f0 == 0 or f0 >= len(dets):
        return
    start = {m: tuple(pixels[f0, m]) for m in range(pixels.shape[1]) if not np.isnan(pixels[f0, m, 0])}
    back = {0: start}
    for f, lab in labels.items():
        if f < f0:
            back.setdefault(f0 - f, {}).update(lab)
    tracker = Tracker(forward.state.names, forward.state.groups, back, settings, forward.anchors)
    for i, det in enumerate(dets[f0::-1]):
        row = tracker.step(det, max_extra)
        if i == 0 and f0 + 1 < len(pixels):
            tracker.seed_velocity(pixels[f0] - pixels[f0 + 1])     # the forward pass's motion, reversed
        k = f0 - i
        if i:
            gap = np.isnan(pixels[k, :, 0])
            pixels[k, gap] = row[gap]
    forward.flagged.extend(f0 - i for i in tracker.flagged if i)
    forward.repaired += tracker.repaired


def track_video(path, names, groups, labels, *, detect: DetectSettings = DetectSettings(),
                track: TrackSettings = TrackSettings(), max_gap_frames: int = 0,
                progress=None, max_frames: int | None = None, anchors: dict | None = None) -> VideoTrackResult:
    """Track labelled markers through a video file; `progress(frame, fps, n_lost)` is called now and then.

    anchors: markers without a group found where they peek out (gaitfit.vision.anchors)."""
    t0 = time.perf_counter()
    with VideoReader(path, gray=detect.hsv_low is None) as reader, closing(_decoded(reader)) as frames:
        tracker = Tracker(names, groups, labels, track, anchors)
        rows, counts, dets = [], [], []
        max_extra = max(1, int(round(EXTRAPOLATE_S * reader.fps)))
        for k, frame in enumerate(frames):
            det = detect_markers(frame, detect)
            counts.append(len(det))
            dets.append(det)
            rows.append(tracker.step(det, max_extra))
            if progress is not None and (k % PROGRESS_EVERY == 0):
                dt = time.perf_counter() - t0
                progress(k + 1, (k + 1) / dt if dt > 0 else 0.0, int(np.isnan(rows[-1][:, 0]).sum()))
            if max_frames is not None and k + 1 >= max_frames:
                break
        fps = reader.fps
        expected = reader.frame_count
    if not rows:
        raise InputError(f"{path}: the video has no decodable frames (header says {expected})")
    pixels = np.array(rows)
    _track_backward(pixels, dets, tracker, labels, track, max_extra)
    if max_frames is None and expected > len(rows):
        pixels[-1] = np.nan    # truncated file: its last frame is only partly decoded, so it reports nothing
    late = [f for f in labels if f >= len(rows)]
    if late:
        raise InputError(f"{path}: labels given for frame {min(late)} but the video has {len(rows)} frames")
    pixels, filled = fill_gaps(pixels, max_gap_frames)
    return VideoTrackResult(pixels=pixels, filled=filled, names=tuple(names), fps=fps,
                            n_detections=np.array(counts), flagged_frames=tuple(tracker.flagged),
                            repaired=tracker.repaired, elapsed_s=time.perf_counter() - t0, source=str(path),
                            frames_in_header=expected if max_frames is None else 0)


def to_marker_tracks(result: VideoTrackResult, calibration=None, depths_m=None):
    """MarkerTracks: sagittal metres via the calibration's running plane (else no metric data), plus pixels.

    depths_m: per marker, its plane's depth behind the calibrated one (landmark sets: the
    far side; see gaitfit.vision.landmarks); default all in the calibrated plane.
    """
    from gaitfit.vision.landmarks import pixels_to_planes
    n = result.pixels.shape[0]
    metric = calibration is not None and calibration.plane_h is not None
    depths = np.zeros(len(result.names)) if depths_m is None else np.asarray(depths_m, float)
    pos = pixels_to_planes(calibration, result.pixels, depths) if metric else np.full(result.pixels.shape, np.nan)
    meta = {"metric": metric, "flagged_frames": list(result.flagged_frames), "repaired": result.repaired,
            "frames_in_header": result.frames_in_header}
    return MarkerTracks(times_s=np.arange(n) / result.fps, positions_m=pos, names=result.names,
                        rate_hz=result.fps, source=result.source, filled=result.filled,
                        pixels=result.pixels, meta=meta)
