"""Small rendered clips from the real trials, shared by the vision tests (session-cached)."""
from __future__ import annotations

import numpy as np
import pytest

from gaitfit.io.rbds import load_rbds_markers
from gaitfit.io.video_tracks import load_video_markerset


@pytest.fixture(scope="session")
def markerset():
    return load_video_markerset("video_side")


def render_clip(path, trial_file, ms, *, fps=60.0, seconds=2.0, size=(640, 360), seed=0):
    """Render a short clip; returns (truth, video path)."""
    from gaitfit.vision.render import RenderSettings, render_truth
    from gaitfit.vision.scene import FramePainter
    from gaitfit.vision.video import VideoWriter
    tracks = load_rbds_markers(trial_file).select(ms["names"])
    s = RenderSettings(width_px=size[0], height_px=size[1], fps=fps, seconds=seconds,
                       marker_diameter_m=ms["marker_diameter_m"], seed=seed)
    truth, blur, caps, pos = render_truth(tracks, s)
    painter = FramePainter(s, truth, blur, caps, pos)
    with VideoWriter(path, fps, size) as w:
        for k in range(len(truth.times_s)):
            w.write(painter.frame(k))
    return truth, path


@pytest.fixture(scope="session")
def clip452(tmp_path_factory, rbds_dir, markerset):
    """2 s of the 4.5 m/s trial at 60 fps, 960x540 (markers ~5 px across)."""
    path = tmp_path_factory.mktemp("clip") / "t452.avi"
    return render_clip(path, rbds_dir / "RBDS0041runT452.txt", markerset, fps=60.0, seconds=2.0, size=(960, 540))


@pytest.fixture(scope="session")
def clip252_150(tmp_path_factory, rbds_dir, markerset):
    """1.5 s of the 2.5 m/s trial at 150 fps, 960x540."""
    path = tmp_path_factory.mktemp("clip") / "t252.avi"
    return render_clip(path, rbds_dir / "RBDS0041runT252.txt", markerset, fps=150.0, seconds=1.5, size=(960, 540))


def nan_equal(a, b):
    return np.array_equal(np.isnan(a), np.isnan(b))
