"""Pose CSV and the avatar MP4 (the humanoid BVH and glb are tested in tests/export)."""
import numpy as np
import pytest

from gaitfit.export.pose_csv import COLUMNS, load_pose_csv, save_pose_csv
from gaitfit.runtime.render import render_side_by_side, replay_frames
from gaitfit.model.skeleton import MODEL_POINTS

FPS = 30.0


@pytest.fixture(scope="module")
def frames(runner3, steady_log):
    stream, _ = replay_frames([runner3], steady_log, mode="lt", fps=FPS, pin_feet=True)
    return [f[0] for f in stream]


def test_pose_csv_round_trip(tmp_path, frames):
    data = load_pose_csv(save_pose_csv(tmp_path / "pose.csv", frames))
    assert len(data["t [s]"]) == len(frames)
    assert "r_knee [deg]" in COLUMNS and "R.toe x [m]" in COLUMNS
    np.testing.assert_allclose(data["t [s]"], [f.t_s for f in frames], atol=1e-6)
    np.testing.assert_allclose(data["r_knee [deg]"], [np.rad2deg(f.angles_rad[2]) for f in frames], atol=1e-6)
    np.testing.assert_allclose(data["L.heel y [m]"], [f.points_m[MODEL_POINTS.index("L.heel"), 1] for f in frames],
                               atol=1e-6)
    assert set(np.unique(data["R contact"])) <= {0.0, 1.0}


def test_side_by_side_mp4_opens_with_the_stated_frame_count(tmp_path, runner3, steady_log):
    import cv2

    from gaitfit.model.profile import paper_default_profile
    from gaitfit.model.pulses import PulseLog

    short = PulseLog(steady_log.seq[:200], steady_log.t_s[:200], steady_log.delta_s_m)   # ~0.67 s
    path, summaries = render_side_by_side(runner3, paper_default_profile(), short, tmp_path / "both.mp4",
                                          labels=["fitted", "paper"], fps=15.0)
    cap = cv2.VideoCapture(str(path))
    assert cap.isOpened()
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    assert n == summaries[0]["frames"] == summaries[1]["frames"] > 5
    ok, img = cap.read()
    assert ok and img.shape[1] == 2 * img.shape[0]          # two square panels side by side
    count = 1
    while cap.read()[0]:
        count += 1
    assert count == n
    assert not list(tmp_path.glob(".*.mp4"))                 # no temp file left behind
