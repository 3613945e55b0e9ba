"""gaitfit.evaluation.law_forms on the 10 s RBDS sample, few harmonics at 10 Hz: a form's
joint fit and one hold-out, through the function bench/compare_law_forms.py prints."""
from __future__ import annotations

import numpy as np

from gaitfit.evaluation.law_forms import KEYS, compare_form, load, measured


def test_load_cuts_the_trials(data_dir):
    trials = load(data_dir / "rbds_sample", 6.0)
    assert sorted(trials) == ["252", "352", "452"]
    assert all(float(t.tracks.times_s[-1] - t.tracks.times_s[0]) <= 6.0 + 1e-9 for t in trials.values())


def test_compare_form_on_the_sample(data_dir, small_settings):
    trials, s = load(data_dir / "rbds_sample", None), small_settings     # the shared fit's shapes: its compiles
    out = compare_form(trials, "power", s, holdouts=((("252", "452"), "352"),), speeds=("252", "452"))
    j = out["joint"]
    assert {"aic", "bic", "k"} <= set(j) and j["aic"] - j["bic"] < 0          # BIC's log n penalty is the larger
    assert 0 < j["marker_rmse_m"] < 0.05 and set(j["stride_error_pct"]) == {t.name for t in (trials["252"], trials["452"])}
    (h,) = out["holdout"]
    m = measured(trials["352"], s)
    for k in KEYS:
        assert h[k]["measured"] == m[k]
        assert np.isclose(h[k]["error_pct"], 100 * (h[k]["predicted"] - m[k]) / m[k])
