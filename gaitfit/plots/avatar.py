"""MP4 of the running avatar: stick figure(s) on a moving belt with speed, cadence, stride
and phase overlaid. Matplotlib draws (Agg canvas to an array), OpenCV writes ('mp4v')."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError
from gaitfit.plots.stick import STICK_LINES
from gaitfit.skeleton import MODEL_POINTS

FOURCC = "mp4v"           # written and read back by opencv-python-headless's bundled FFmpeg
PANEL_PX = 480
BELT_MARK_SPACING_M = 0.25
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


def save_avatar_video(path, frame_stream, *, labels, heights_m, fps: float) -> tuple[Path, int]:
    """Write an MP4 from an iterable of frame tuples (one Frame per avatar, side by side).

    Returns (path, frames written). Written to a temp file in the target folder, then renamed.
    """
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
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".mp4", dir=path.parent)
    os.close(fd)
    size = fig.canvas.get_width_height()
    writer = cv2.VideoWriter(tmp, cv2.VideoWriter_fourcc(*FOURCC), float(fps), size)
    n = 0
    try:
        if not writer.isOpened():
            raise InputError(f"{path}: OpenCV cannot write {FOURCC!r} video here")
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
        os.replace(tmp, path)
    except BaseException:
        writer.release()
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    finally:
        plt.close(fig)
    return path, n
