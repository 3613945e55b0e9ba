"""gaitfit.evaluation.rbds on the repository's 10 s RBDS sample (data/rbds_sample), 3 harmonics at 10 Hz:
the table's errors are the fit's and the paper's predictions less the measured means, and the hold-out
predicts the speed it left out."""
from __future__ import annotations

import numpy as np

from gaitfit.evaluation.rbds import KEYS, holdout, table


def test_load_attaches_forces_where_present(sample):
    assert sorted(sample) == ["252", "352", "452"]
    methods = {k: m for k, (_, m) in sample.items()}
    assert methods["252"] != methods["352"] == methods["452"]          # plates at 2.5 m/s only


def test_table_and_holdout_on_the_sample(sample, small_settings, sample_fit):
    s, res = small_settings, sample_fit
    assert s.stance_sd_mps == 0.028 and s.n_harmonics == 3              # configs/fit.toml under the override
    rows = table(res, [sample[k][1] for k in ("252", "452")])
    assert [round(r["speed_mps"], 1) for r in rows] == [2.5, 4.5]
    for r in rows:
        for k in KEYS:
            c = r[k]
            assert np.isclose(c["fit_error"], c["fit"] - c["measured"])
            assert np.isclose(c["paper_error"], c["paper"] - c["measured"]) and c["measured"] > 0
    h = holdout(sample, ("252", "452"), "352", s)
    assert h["predict"] == "352" and 3.0 < h["speed_mps"] < 4.0
    for k in KEYS:
        e = h[k]
        assert np.isclose(e["error_pct"], 100 * (e["predicted"] - e["measured"]) / e["measured"])
    assert abs(h["cycle_time_s"]["error_pct"]) < 10                   # interpolating between two speeds
