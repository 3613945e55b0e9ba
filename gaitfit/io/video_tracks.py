"""Video marker tracks on disk, label files and video marker sets.

Video tracks CSV (one row per frame; empty field = not seen):

    # gaitfit video tracks; format_version = 1; fps = 60.0; metric = true
    frame,time_s,flagged,R.ASIS.u_px,R.ASIS.v_px,R.ASIS.x_m,R.ASIS.y_m,R.ASIS.filled,...

u, v are image pixels (pixel centres at integers, v down); x, y metres in the running
plane (x forward, y up) when a calibration was given, else empty; filled is 1 where
the sample was filled by gap filling; flagged is 1 in frames where a rigid group failed
its check and its doubtful markers were dropped. A `.trc` output holds the metric tracks (z = 0,
the running plane) and the full CSV is written beside it.

Label file CSV (`--labels`): `marker,frame,x_px,y_px`, one row per marker, the frame
where a person clicked it (frames count from 0).
"""
from __future__ import annotations

import csv
import io
from dataclasses import replace
from pathlib import Path

import numpy as np

from gaitfit.io.config_files import read_named_toml
from gaitfit.errors import InputError, where
from gaitfit.io.text import read_text
from gaitfit.atomic import write_atomic
from gaitfit.model.tracks import MarkerTracks
from gaitfit.vision.markerset import video_markerset_from_dict
from gaitfit.io.trc import save_trc

MAGIC = "# gaitfit video tracks"
FIELDS = ("u_px", "v_px", "x_m", "y_m", "filled")


def _num(x: float) -> str:
    return "" if np.isnan(x) else f"{x:.4f}"


def video_tracks_text(tracks: MarkerTracks) -> str:
    pix = tracks.pixels if tracks.pixels is not None else np.full(tracks.positions_m.shape[:2] + (2,), np.nan)
    metric = bool(tracks.meta.get("metric", True))
    buf = io.StringIO()
    buf.write(f"{MAGIC}; format_version = 1; fps = {tracks.rate_hz!r}; metric = {str(metric).lower()}\n")
    buf.write(",".join(["frame", "time_s", "flagged"] + [f"{n}.{f}" for n in tracks.names for f in FIELDS]) + "\n")
    flagged = set(tracks.meta.get("flagged_frames", ()))
    for k in range(tracks.n_frames):
        cells = [str(k), f"{tracks.times_s[k]:.6f}", "1" if k in flagged else "0"]
        for m in range(len(tracks.names)):
            x, y = tracks.positions_m[k, m, :2] if metric else (np.nan, np.nan)
            cells += [_num(pix[k, m, 0]), _num(pix[k, m, 1]), _num(x), _num(y), "1" if tracks.filled[k, m] else "0"]
        buf.write(",".join(cells) + "\n")
    return buf.getvalue()


def save_video_tracks(path, tracks: MarkerTracks) -> Path:
    """Write tracks as CSV (.csv) or as TRC (.trc, metric, z = 0) plus the CSV beside it."""
    path = Path(path)
    if path.suffix.lower() == ".trc":
        if not tracks.meta.get("metric", True):
            raise InputError(f"{path}: TRC needs metric tracks; give --calibration, or write .csv")
        p3 = np.concatenate([tracks.positions_m[:, :, :2], np.zeros(tracks.positions_m.shape[:2] + (1,))], axis=2)
        save_trc(path, replace(tracks, positions_m=p3))
        write_atomic(path.with_suffix(".csv"), video_tracks_text(tracks))
        return path
    if path.suffix.lower() != ".csv":
        raise InputError(f"{path}: track output must end in .csv or .trc")
    return write_atomic(path, video_tracks_text(tracks))


def _header_meta(path, first: str) -> dict:
    if not first.startswith(MAGIC):
        raise InputError(f"{where(path, 1)}: expected a line starting {MAGIC!r}, found {first[:40]!r}")
    meta = {}
    for part in first[len(MAGIC):].split(";"):
        if "=" in part:
            k, v = (s.strip() for s in part.split("=", 1))
            meta[k] = v
    try:
        meta["fps"] = float(meta["fps"])
    except (KeyError, ValueError):
        raise InputError(f"{where(path, 1)}: expected 'fps = <number>' in the header, found {first!r}") from None
    return meta


def load_video_tracks(path) -> MarkerTracks:
    """Read a video tracks CSV written by save_video_tracks."""
    path = Path(path)
    lines = read_text(path).splitlines()
    if len(lines) < 2:
        raise InputError(f"{path}: expected a header line and a column line, found {len(lines)} lines")
    meta = _header_meta(path, lines[0])
    cols = lines[1].split(",")
    if cols[:3] != ["frame", "time_s", "flagged"] or (len(cols) - 3) % len(FIELDS):
        raise InputError(f"{where(path, 2)}: expected frame,time_s,flagged then {len(FIELDS)} columns per marker")
    names = [c.rsplit(".", 1)[0] for c in cols[3::len(FIELDS)]]
    rows = []
    for lineno, line in enumerate(lines[2:], start=3):
        cells = line.split(",")
        if len(cells) != len(cols):
            raise InputError(f"{where(path, lineno)}: expected {len(cols)} fields, found {len(cells)}")
        try:
            rows.append([float(c) if c else np.nan for c in cells])
        except ValueError as exc:
            raise InputError(f"{where(path, lineno)}: expected numbers, {exc}") from None
    a = np.array(rows, dtype=float).reshape(len(rows), len(cols))
    per = a[:, 3:].reshape(len(rows), len(names), len(FIELDS))
    return MarkerTracks(times_s=a[:, 1], positions_m=per[:, :, 2:4], names=tuple(names), rate_hz=meta["fps"],
                        source=str(path), filled=per[:, :, 4] == 1, pixels=per[:, :, 0:2],
                        meta={"metric": meta.get("metric", "true") == "true",
                              "flagged_frames": [int(k) for k in np.flatnonzero(a[:, 2] == 1)]})


def load_labels(path, names) -> dict[int, dict[int, tuple[float, float]]]:
    """Label file -> {frame: {marker index: (x_px, y_px)}}; names must be in the marker set."""
    path = Path(path)
    names = list(names)
    out: dict[int, dict[int, tuple[float, float]]] = {}
    with io.StringIO(read_text(path), newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header != ["marker", "frame", "x_px", "y_px"]:
            raise InputError(f"{where(path, 1)}: expected header marker,frame,x_px,y_px, found {header}")
        for lineno, row in enumerate(reader, start=2):
            if len(row) != 4:
                raise InputError(f"{where(path, lineno)}: expected 4 fields, found {len(row)}")
            if row[0] not in names:
                raise InputError(f"{where(path, lineno)}: marker {row[0]!r} is not in the marker set {names}")
            try:
                frame, x, y = int(row[1]), float(row[2]), float(row[3])
            except ValueError as exc:
                raise InputError(f"{where(path, lineno)}: expected frame integer and pixel numbers, {exc}") from None
            if frame < 0 or not (np.isfinite(x) and np.isfinite(y)):
                raise InputError(f"{where(path, lineno)}: expected frame >= 0 and finite pixels, got {row[1:]}")
            out.setdefault(frame, {})[names.index(row[0])] = (x, y)
    if not out:
        raise InputError(f"{path}: no labels in the file")
    return out


def labels_text(labels: dict[int, dict[int, tuple[float, float]]], names) -> str:
    rows = ["marker,frame,x_px,y_px"]
    for frame in sorted(labels):
        for m, (x, y) in sorted(labels[frame].items()):
            rows.append(f"{names[m]},{frame},{x:.2f},{y:.2f}")
    return "\n".join(rows) + "\n"


def load_video_markerset(name_or_path):
    """A video marker set (configs/markersets/video_*.toml, or a path) as a validated VideoMarkerSet."""
    p, data = read_named_toml("markersets", name_or_path, what="video marker set", pattern="video_*.toml")
    return video_markerset_from_dict(p, data)


def track_to_tracks(video, ms, calib, *, labels_path=None, max_gap_frames=0, progress=None, frame_times=None):
    """(VideoTrackResult, MarkerTracks) of a video: labels (file or automatic), tracking, plane metres.

    frame_times: a frame-time CSV (gaitfit record --camera) giving each frame's time."""
    from gaitfit.vision.detect import DetectSettings
    from gaitfit.vision.pipeline import to_marker_tracks, track_video
    if labels_path:
        labels = load_labels(labels_path, ms["names"])
    else:
        from gaitfit.vision.autolabel import labels_from_template
        labels = labels_from_template(video, ms)
    try:
        detect = DetectSettings(**ms["detection"])
    except TypeError as exc:
        raise InputError(f"{ms['path']}: [detection] has an unknown key: {exc}") from None
    anchors = None
    if ms.get("near_side"):                  # a landmark set: its far pelvis is found where it peeks out
        from gaitfit.vision.autolabel_body import far_pelvis_anchors
        anchors = far_pelvis_anchors(ms, labels)
    res = track_video(video, ms["names"], ms["groups"], labels, detect=detect,
                      max_gap_frames=max_gap_frames, progress=progress, anchors=anchors)
    tracks = to_marker_tracks(res, calib, ms.depths())
    if frame_times:

        from gaitfit.vision.capture import load_frame_times
        t = load_frame_times(frame_times)
        if t.size < tracks.n_frames:
            raise InputError(f"{frame_times}: {t.size} frame times for {tracks.n_frames} frames of {video}")
        tracks = replace(tracks, times_s=t[:tracks.n_frames])
    return res, tracks
