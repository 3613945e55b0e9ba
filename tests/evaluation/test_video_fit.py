"""gaitfit.evaluation.video_fit on small data: one RBDS sample trial rendered 2 s at 30 fps, labelled
automatically, tracked and scored (plane error included), and the lab snapshot's round trip and the
law table against its intervals, through the functions bench/eval_video_fit.py prints."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("cv2")


def test_render_and_track_one_trial(data_dir, tmp_path):
    from gaitfit.cli import main
    from gaitfit.evaluation.video_fit import data_dir as video_data, render_video, track_and_score
    assert video_data(10.0) == data_dir / "rbds_sample"
    assert main(render_video(data_dir / "rbds_sample", "352", 30.0, 2.0, tmp_path)) == 0
    st = track_and_score(data_dir / "rbds_sample", "352", 30.0, 2.0, tmp_path)
    assert (tmp_path / "T352_30fps.pulses.csv").is_file() and (tmp_path / "T352_30fps.tracks.csv").is_file()
    assert st["rms_px"] < 2.0 and 0 <= st["label_frame"] < 60 and np.isclose(st["label_time_s"], st["label_frame"] / 30)
    assert set(st["plane"]) == {"R", "L"} and st["plane"]["R"] < 50       # mm, the near side


def test_lab_snapshot_round_trip_and_law_table(tmp_path):
    from gaitfit.evaluation.video_fit import LabSnapshot, law_table
    snap = LabSnapshot({"trials": [{"name": "a", "predicted": {"cycle_time_s": 0.7}}], "status": "ok",
                        "ci95": {"a1": [1.0, 2.0], "a2": [0.0, 0.1]}, "values": {"a1": 1.5, "a2": 0.05}, "form": {}})
    snap.save(tmp_path / "lab.json")
    back = LabSnapshot.load(tmp_path / "lab.json")
    assert back.law_values() == [1.5, 0.05] and back.predicted(0) == {"cycle_time_s": 0.7}

    class Video:
        def ci95(self):
            return {"a1": [1.4, 1.8], "a2": [0.1, 0.3], "b": [0, 1]}

        def law_values(self):
            return np.array([1.6, 0.2, 0.5])
    t = law_table(Video(), back)
    assert set(t) == {"a1", "a2"} and t["a1"]["inside"] and not t["a2"]["inside"]   # b: not in the lab fit
