"""MP4 of the running avatar: stick figure(s) on a moving belt with speed, cadence, stride
and phase overlaid. Matplotlib draws (Agg canvas to an array), OpenCV writes: H.264 ('avc1',
which browsers play) where the OpenCV build has an H.264 encoder, else MPEG-4 Part 2 ('mp4v').
The video goes to a temp file in the target folder, renamed when complete (gaitfit.atomic)."""
from __future__ import annotations

import contextlib
import os
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError
from gaitfit.atomic import clean_stale_partials, commit_partial, partial_path
from gaitfit.plots.stick import STICK_LINES
from gaitfit.model.skeleton import MODEL_POINTS

FOURCCS = ("avc1", "mp4v")  # preferred first; opencv-python-headless's bundled FFmpeg has only mp4v
CODEC_NAMES = {"avc1": "H.264", "mp4v": "MPEG-4 Part 2"}
PANEL_PX = 480
BELT_MARK_SPACING_M = 0.25
last_codec = None         # codec of the last video written, e.g. "MPEG-4 Part 2 (mp4v)"
_IDX = {n: i for i, n in enumerate(MODEL_POINTS)}


def _colour(names: str) -> str:
    return "tab:red" if "R." in names else "tab:blue" if "L." in names else "0.15"


class _Panel:
    """One avatar's axes with its lines and overlay text, updated in place per frame."""

    def __init__(self, ax, label: str, height_m: float):
        self.ax, self.label = ax, label
        ax.set_xlim(-1.1, 1.1)
        ax.set_ylim(-0.15, 1.25 * height_m)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.axhline(0.0, color="0.4", lw=2)
        self.marks, = ax.plot([], [], "|", color="0.4", ms=8, mew=2)
        self.lines = [(a, b, ax.plot([], [], lw=2.5, solid_capstyle="round", color=_colour(a + b))[0])
                      for a, b in STICK_LINES]
        self.text = ax.text(0.02, 0.98, "", transform=ax.transAxes, va="top", ha="left", family="monospace", fontsize=9)

    def update(self, f) -> None:
        p = f.points_m
        for a, b, line in self.lines:
            line.set_data([p[_IDX[a], 0], p[_IDX[b], 0]], [p[_IDX[a], 1], p[_IDX[b], 1]])
        first = -((f.distance_m % BELT_MARK_SPACING_M))
        xs = np.arange(-1.2, 1.3, BELT_MARK_SPACING_M) + first
        self.marks.set_data(xs, np.zeros_like(xs))
        self.text.set_text(f"{self.label}\nspeed   {f.speed_mps:5.2f} m/s\ncadence {f.cadence_spm:5.0f} steps/min\n"
                           f"stride  {f.stride_length_m:5.2f} m\nphase   {f.phase % 1.0:5.2f}   t {f.t_s:6.2f} s")


@contextlib.contextmanager
def _quiet_stderr():
    """FFmpeg prints its failed encoder probes straight to fd 2; hide them while probing."""
    saved = os.dup(2)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def open_video_writer(tmp: Path, fps: float, size) -> tuple[object, str]:
    """The first of FOURCCS this OpenCV build can write; (writer, fourcc)."""
    import cv2
    for fourcc in FOURCCS:
        with _quiet_stderr():
            writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*fourcc), float(fps), size)
        if writer.isOpened():
            return writer, fourcc
        writer.release()
    raise InputError(f"{tmp.name.split('.gaitfit-partial')[0].lstrip('.')}: OpenCV cannot write any of {FOURCCS} "
                     "video here")


def save_avatar_video(path, frame_stream, *, labels, heights_m, fps: float) -> tuple[Path, int]:
    """Write an MP4 from an iterable of frame tuples (one Frame per avatar, side by side).

    Returns (path, frames written). Written to a temp file in the target folder, then renamed;
    the codec used is in `last_codec` (a module attribute) and printed by the replay command.
    """
    global last_codec
    import cv2
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    if path.suffix.lower() != ".mp4":
        raise InputError(f"{path}: the avatar video must be an .mp4 file")
    n_av = len(labels)
    fig, axes = plt.subplots(1, n_av, figsize=(PANEL_PX * n_av / 100, PANEL_PX / 100), dpi=100, squeeze=False)
    fig.subplots_adjust(0.01, 0.01, 0.99, 0.99, 0.02, 0.02)
    panels = [_Panel(ax, lab, h) for ax, lab, h in zip(axes[0], labels, heights_m)]
    path.parent.mkdir(parents=True, exist_ok=True)
    clean_stale_partials(path)
    tmp = partial_path(path)
    size = fig.canvas.get_width_height()
    writer, fourcc = None, None
    n = 0
    try:
        writer, fourcc = open_video_writer(tmp, fps, size)
        for frames in frame_stream:
            for panel, f in zip(panels, frames):
                panel.update(f)
            fig.canvas.draw()
            rgba = np.asarray(fig.canvas.buffer_rgba())
            writer.write(cv2.cvtColor(rgba, cv2.COLOR_RGBA2BGR))
            n += 1
        writer.release()
        if not n:
            raise InputError(f"{path}: no frames to write (is the pulse log empty?)")
        commit_partial(tmp, path)
        last_codec = f"{CODEC_NAMES[fourcc]} ({fourcc})"
    except BaseException:
        if writer is not None:
            writer.release()
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
    finally:
        plt.close(fig)
    return path, n
