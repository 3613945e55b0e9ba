"""gaitfit.evaluation.defaults on a small simulated cohort (16 runners): the cohort's trials and the
one-trial fits that bench/eval_defaults.py scores the population model against."""
from __future__ import annotations

import numpy as np


def test_small_cohort_and_its_one_trial_fits():
    from gaitfit.evaluation.defaults import cohort, own_one_trial_fits
    from gaitfit.population import leave_one_out, one_trial, paper_theta
    crs, durs, runners = cohort(16, 5)
    assert len(crs) == len(durs) == len(runners) == 16
    assert all(r.speed_mps.size == len(d) >= 2 for r, d in zip(runners, durs))
    own = own_one_trial_fits(crs, durs, runners)
    assert set(own) == {r.name for r in runners}
    assert all(v.shape == np.shape(paper_theta()) and np.all(np.isfinite(v)) for v in own.values())
    res = one_trial(runners, own)
    assert res["shrunken"]["n"] > 0 and 0 <= res["shrunken_better_share"] <= 1
    loo = leave_one_out(runners)
    assert loo["defaults"]["median"] >= 0
