"""`gaitfit demo` end to end on the embedded sample, in a temporary folder."""
import re

import cv2

from gaitfit.cli import main
from gaitfit.commands.demo import REPLAY_DURATION_S, REPLAY_FPS
from gaitfit.io.profile_file import load_profile
from gaitfit.model.laws import GaitLaws, gait_timing
from gaitfit.sim.simulate import sample_runner


def test_demo_runs_the_whole_path(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    # 1. the paper's laws, computed independently here
    runner = sample_runner(1)
    paper = gait_timing(GaitLaws(), 3.5, runner.body)
    row = re.search(r"3\.50 \| paper\s+([\d.]+)\s+([\d.]+)", out)
    assert row, out
    assert float(row.group(1)) == round(float(paper.stride_length_m), 3)
    assert float(row.group(2)) == round(float(paper.cycle_time_s), 3)
    assert (tmp_path / "stride.png").stat().st_size > 10_000
    # 2. video tracked back to sub-pixel accuracy
    px = float(re.search(r"([\d.]+) px RMS", out).group(1))
    assert px < 0.5
    # 3. the fit converged and its profile reads back
    profile = load_profile(tmp_path / "profile.json")
    assert profile.fit["status"] == "ok"
    for name in ("laws_vs_speed.png", "markers_cycle.png", "summary.txt"):
        assert (tmp_path / "report" / name).stat().st_size > 0, name
    # 6. the replay video has one frame per 1/fps of the pulse log
    cap = cv2.VideoCapture(str(tmp_path / "replay.mp4"))
    frames = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    assert abs(frames - REPLAY_DURATION_S * REPLAY_FPS) <= 2
    assert (tmp_path / "replay.bvh").read_text().startswith("HIERARCHY")
    # 7. the viewer's screenshot beside the MP4, or the reason there is none
    assert (tmp_path / "viewer.png").stat().st_size > 10_000 or "skipped the viewer's screenshot" in out
    # 8. the video-only path: a profile from the landmark videos and pulse logs alone, replayed
    assert "8. Video only" in out
    assert "2b. Markerless" in out and (tmp_path / "markerless_overlay.png").stat().st_size > 10_000
    video = load_profile(tmp_path / "video_profile.json")
    assert video.fit["status"] == "ok"
    t = gait_timing(video.laws, 2.5, video.body)
    assert 0.70 < float(t.cycle_time_s) < 0.83          # the force plate's 0.76 s
    assert (tmp_path / "video_replay.bvh").read_text().startswith("HIERARCHY")
