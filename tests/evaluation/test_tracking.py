"""gaitfit.evaluation.tracking on small data: 1.5 s of the RBDS sample rendered at 30 fps, labelled from
the truth, tracked and compared, through the function bench/eval_tracking.py prints per trial."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("cv2")


def test_one_trial_tracks_its_rendered_video(data_dir, tmp_path):
    from gaitfit.evaluation.tracking import one
    from gaitfit.io.video_tracks import load_video_markerset
    ms = load_video_markerset("video_side")
    st = one(data_dir / "rbds_sample" / "RBDS0041runT352.txt", 30.0, 1.5, 5, ms, tmp_path, False, False)
    assert (tmp_path / "RBDS0041runT352_30fps_1s.avi").is_file()
    assert st["trial"] == "RBDS0041runT352" and st["fps"] == 30.0 and st["frames"] == 45
    assert st["rms_px"] < 0.5 and 0.5 < st["coverage"] <= 1 and st["track_fps"] > 0   # sub-pixel where it reports
    assert np.isnan(st["filled_rms_px"]) or st["filled_rms_px"] <= st["filled_max_px"]
