"""Stick figures of the skeleton over a stride."""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from gaitfit.atomic import write_atomic

# Lines drawn between model points (sagittal view from the runner's right).
STICK_LINES = (("pelvis", "neck"), ("neck", "head"), ("neck", "R.elbow"), ("R.elbow", "R.wrist"),
               ("neck", "L.elbow"), ("L.elbow", "L.wrist"), ("pelvis", "R.knee"), ("R.knee", "R.ankle"),
               ("R.ankle", "R.toe"), ("R.ankle", "R.heel"), ("R.heel", "R.toe"), ("pelvis", "L.knee"),
               ("L.knee", "L.ankle"), ("L.ankle", "L.toe"), ("L.ankle", "L.heel"), ("L.heel", "L.toe"))


def draw_stick(ax, points_xy: np.ndarray, names, *, color_right="tab:red", color_left="tab:blue", alpha=1.0):
    idx = {n: i for i, n in enumerate(names)}
    for a, b in STICK_LINES:
        if a in idx and b in idx:
            side = "L." in a + b
            ax.plot(*np.stack([points_xy[idx[a]], points_xy[idx[b]]]).T,
                    color=color_left if side else (color_right if "R." in a + b else "0.2"), lw=1.5, alpha=alpha)


def save_stride_figure(path, frames_xy: np.ndarray, names, *, title: str, spacing_m: float) -> Path:
    """A row of stick figures over one stride, each shifted by spacing_m; PNG written atomically."""

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(12, 3.6))
    for k, pts in enumerate(frames_xy):
        draw_stick(ax, pts + np.array([k * spacing_m, 0.0]), names)
    ax.axhline(0.0, color="0.6", lw=1)
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color="tab:red", lw=1.5, label="right side"),
               Line2D([], [], color="tab:blue", lw=1.5, label="left side"),
               Line2D([], [], color="0.2", lw=1.5, label="trunk, head"), Line2D([], [], color="0.6", lw=1, label="belt")]
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.005, 1.0), borderaxespad=0)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (figures spaced along the stride)")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return write_atomic(path, buf.getvalue())
