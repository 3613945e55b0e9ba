"""Eq 1's form chosen by the power law's lack of fit on the trials' mean stride times (hand-built trials)."""
import numpy as np
import pytest

from gaitfit.fit import Trial
from gaitfit.fit.internal import power_law_lack_of_fit, stride_form_by_lack_of_fit
from gaitfit.model.tracks import MarkerTracks


def _trial(speed_mps, cycle_s, *, sd_s=0.006, duration_s=30.0, seed=0):
    """A trial whose strikes repeat every cycle_s (R at k T, L at (k + 1/2) T) with Gaussian scatter."""
    rng = np.random.default_rng(seed)
    n = int(duration_s / cycle_s) - 1
    events = {}
    for side, phase in (("R", 0.0), ("L", 0.5)):
        on = (np.arange(n) + phase) * cycle_s + 0.1 + rng.normal(0, sd_s / np.sqrt(2), n)
        events[side] = {"strike_s": on, "toe_off_s": on + 0.3 * cycle_s}
    t = np.arange(0.0, duration_s, 0.01)
    tracks = MarkerTracks(times_s=t, positions_m=np.zeros((t.size, 1, 2)), names=("R.hip",), rate_hz=100.0, source="test")
    return Trial(tracks, events, belt_speed_mps=speed_mps, name=f"v{speed_mps}")


def _cycles(law, speeds):
    return [law(v) / v for v in speeds]


SPEEDS = (2.5, 3.5, 4.5)


def test_a_power_law_runner_keeps_the_power_law():
    trials = [_trial(v, T, seed=i) for i, (v, T) in enumerate(zip(SPEEDS, _cycles(lambda v: 0.9 * v ** 0.8, SPEEDS)))]
    form, test = stride_form_by_lack_of_fit(trials)
    assert form == "power" and test.dof == 1 and test.p > 0.05
    assert max(abs(r) for r in test.residual_pct) < 0.3


def test_the_shared_runners_curvature_rejects_the_power_law():
    # the shared runner's mean stride times (30 s trials): local exponent 0.90 then 0.72
    trials = [_trial(v, T, seed=i) for i, (v, T) in enumerate(zip(SPEEDS, (0.7621, 0.7364, 0.6863)))]
    form, test = stride_form_by_lack_of_fit(trials)
    assert form == "saturating" and test.p < 1e-6
    # the power law's best weighted fit misses by +, -, + (concave log-log): hand-checked signs and sizes
    r = test.residual_pct
    assert r[0] > 0.5 and r[1] < -1.0 and r[2] > 0.5


@pytest.mark.parametrize("speeds", [(3.0,), (2.5, 3.5), (3.0, 3.02, 4.0)])
def test_fewer_than_three_speeds_give_no_test(speeds):
    trials = [_trial(v, 0.75 - 0.02 * i, seed=i) for i, v in enumerate(speeds)]
    test = power_law_lack_of_fit(trials)
    assert test.dof == 0 and not test.rejects_power
    assert stride_form_by_lack_of_fit(trials)[0] == "power"
