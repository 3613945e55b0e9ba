"""gaitfit.evaluation.sides on small data: the lab's per-side features from the RBDS sample's markers,
and the fitted rows and figure from the session's short fit of two sample trials (3 harmonics, 10 Hz)."""
from __future__ import annotations

import numpy as np
import pytest

from gaitfit.evaluation.law_forms import load as load_cut
from gaitfit.evaluation.sides import N, feature_rows, figure, lab_curves, lab_features


@pytest.fixture(scope="module")
def trial(data_dir):
    return load_cut(data_dir / "rbds_sample", 6.0)["352"]


def test_lab_features_of_the_sample(trial):
    rows, duty = lab_curves(trial, "R")
    assert rows.shape[1:] == (3, N) and rows.shape[0] == duty.size >= 5
    assert np.all((duty > 0.2) & (duty < 0.6))                       # running: stance under half the stride
    f = lab_features(trial, "R")
    assert f["strides"] == rows.shape[0]
    assert f["knee_loading_mean_deg"] <= f["knee_stance_peak_deg"] < f["knee_swing_peak_deg"] < 150


def test_rows_and_figure_from_a_short_fit(sample, sample_fit, tmp_path):
    pytest.importorskip("matplotlib")
    from gaitfit.fit import result_to_profile
    from gaitfit.model.pose_features import SIDE_FEATURES
    trials = [sample[k][0] for k in ("252", "452")]                      # the shared fit's trials
    rows = feature_rows(trials, sample_fit)
    assert [r["side"] for r in rows] == ["right", "left"] * 2
    for r in rows:
        for k in SIDE_FEATURES:
            assert np.isclose(r[k]["error"], r[k]["fit"] - r[k]["lab"])
    figure(result_to_profile(sample_fit, name="sample"), trials, tmp_path / "sides.png")
    assert (tmp_path / "sides.png").stat().st_size > 10_000
